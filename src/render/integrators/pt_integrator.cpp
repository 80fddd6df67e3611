// pt and eye on the CPU: every pixel traces one path per iteration (path_tracer.h); the pixel's sum in the
// film belongs to exactly one task, so no atomics are needed.
#include <atomic>

#include "accel/ray_caster.h"
#include "core/parallel.h"
#include "render/integrators/cpu_integrators.h"

namespace rl {

namespace {

template <class Tracer>
class PtIntegrator : public Integrator {
 public:
    PtIntegrator(const Tracer& tracer, const Scene& scene, const RenderSettings& st)
        : tracer_(tracer),
          view_(scene.view()),
          params_(pathTracerParams(scene, st)),
          eyeLight_(algorithmOf(st) == Algorithm::Eye) {}

    void iterate(uint32_t it, Film& film, RenderStats& stats) override {
        const int width = view_.camera.width;
        std::atomic<uint64_t> rays{0}, shadowRays{0}, dropped{0};
        parallelForChunks(
            int64_t(film.pixels()),
            [&](int64_t begin, int64_t end) {
                uint64_t r = 0, s = 0, d = 0;
                for (int64_t i = begin; i < end; ++i) {
                    const uint32_t px = uint32_t(i % width), py = uint32_t(i / width);
                    PathResult p = eyeLight_ ? traceEyeLight(view_, tracer_, params_, px, py, it)
                                             : tracePath(view_, tracer_, params_, px, py, it);
                    double* a = &film.sum[size_t(i) * 3];
                    a[0] += p.radiance.x;
                    a[1] += p.radiance.y;
                    a[2] += p.radiance.z;
                    r += p.rays;
                    s += p.shadowRays;
                    d += p.dropped ? 1 : 0;
                }
                rays += r;
                shadowRays += s;
                dropped += d;
            },
            256);
        film.paths += film.pixels();
        stats.rays += rays;
        stats.shadowRays += shadowRays;
        stats.droppedSamples += dropped;
    }

 private:
    Tracer tracer_;
    SceneView view_;
    PathTracerParams params_;
    bool eyeLight_;
};

}  // namespace

std::unique_ptr<Integrator> makePtIntegrator(const Scene& scene, const RenderSettings& st) {
    return makeOverRayCaster<Integrator, PtIntegrator>(scene.view(), st.accel, scene, st);
}

}  // namespace rl
