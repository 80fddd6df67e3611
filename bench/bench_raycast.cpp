// Single-ray throughput of Embree and raylab's BVH on sibenik (Google Benchmark):
// incoherent rays (origins uniform in the bounds, directions uniform) and
// camera rays from the centre of the nave. One thread; rays/s is items_per_second.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "accel/raycast_bench.h"
#include "core/log.h"
#include "scene/scene_loader.h"

#ifndef RAYLAB_SHARED_SCENES
#define RAYLAB_SHARED_SCENES "../shared/scenes"
#endif

namespace rl {
namespace {

struct Fixture {
    Scene scene;
    SceneView view;
    std::unique_ptr<EmbreeScene> embree;
    Bvh bvh;
    std::vector<Ray> random, camera;

    Fixture() {
        warningsQuiet() = true;
        scene = loadScene(std::string(RAYLAB_SHARED_SCENES) + "/sibenik/sibenik.obj");
        view = scene.view();
        embree = std::make_unique<EmbreeScene>(view);
        bvh = buildBvh(view);
        std::mt19937 rng(99);
        std::uniform_real_distribution<float> u(0.f, 1.f);
        Vec3 e = view.boundsMax - view.boundsMin;
        random.resize(1 << 18);
        for (Ray& r : random) {
            r.origin = view.boundsMin + Vec3(u(rng) * e.x, u(rng) * e.y, u(rng) * e.z);
            float z = 1.f - 2.f * u(rng), phi = kTwoPi * u(rng), s = safeSqrt(1.f - z * z);
            r.dir = Vec3(s * cosf(phi), s * sinf(phi), z);
        }
        Camera cam;
        cam.width = 512, cam.height = 512;  // a power of two of rays, for the index mask
        cam.setLookDirection((view.boundsMin + view.boundsMax) * 0.5f, Vec3(1, 0, 0), Vec3(0, 1, 0), 60.f);
        camera = pixelCentreRays(cam);
    }
};

Fixture& fixture() {
    static Fixture f;
    return f;
}

template <class Tracer>
void cast(benchmark::State& state, const Tracer& tracer, const std::vector<Ray>& rays, bool shadow) {
    size_t i = 0;
    for (auto _ : state) {
        const Ray& r = rays[i++ & (rays.size() - 1)];
        Hit h;
        benchmark::DoNotOptimize(shadow ? tracer.occluded(r) : tracer.intersect(r, h));
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
}

void embreeRandom(benchmark::State& s) { cast(s, fixture().embree->tracer(), fixture().random, false); }
void bvhRandom(benchmark::State& s) { cast(s, BvhTracer{fixture().bvh.view()}, fixture().random, false); }
void embreeRandomShadow(benchmark::State& s) { cast(s, fixture().embree->tracer(), fixture().random, true); }
void bvhRandomShadow(benchmark::State& s) { cast(s, BvhTracer{fixture().bvh.view()}, fixture().random, true); }
void embreeCamera(benchmark::State& s) { cast(s, fixture().embree->tracer(), fixture().camera, false); }
void bvhCamera(benchmark::State& s) { cast(s, BvhTracer{fixture().bvh.view()}, fixture().camera, false); }

BENCHMARK(embreeRandom);
BENCHMARK(bvhRandom);
BENCHMARK(embreeRandomShadow);
BENCHMARK(bvhRandomShadow);
BENCHMARK(embreeCamera);
BENCHMARK(bvhCamera);

}  // namespace
}  // namespace rl

BENCHMARK_MAIN();
