#include "accel/raycast_bench.h"

#include <algorithm>
#include <atomic>
#include <chrono>

#include "core/parallel.h"

namespace rl {
namespace {

template <class Tracer>
RaySetRate replay(const Tracer& tracer, const std::vector<Ray>& rays, bool shadow, int threads, int repeats) {
    ThreadLimit limit(threads);
    RaySetRate rate;
    rate.rays = rays.size();
    if (rays.empty()) return rate;
    std::vector<double> seconds;
    for (int r = 0; r < std::max(repeats, 1); ++r) {
        std::atomic<uint64_t> hits{0};
        auto start = std::chrono::steady_clock::now();
        parallelForChunks(
            int64_t(rays.size()),
            [&](int64_t begin, int64_t end) {
                uint64_t n = 0;
                for (int64_t i = begin; i < end; ++i) {
                    if (shadow) {
                        n += tracer.occluded(rays[i]) ? 1 : 0;
                    } else {
                        Hit h;
                        n += tracer.intersect(rays[i], h) ? 1 : 0;
                    }
                }
                hits += n;
            },
            256);
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        rate.hits = hits.load();
    }
    std::nth_element(seconds.begin(), seconds.begin() + seconds.size() / 2, seconds.end());
    rate.raysPerSecond = double(rays.size()) / seconds[seconds.size() / 2];
    return rate;
}

}  // namespace

RaySetRate replayRays(const EmbreeScene& scene, const std::vector<Ray>& rays, bool shadow, int threads, int repeats) {
    return replay(scene.tracer(), rays, shadow, threads, repeats);
}

RaySetRate replayRays(const Bvh& bvh, const std::vector<Ray>& rays, bool shadow, int threads, int repeats) {
    return replay(BvhTracer{bvh.view()}, rays, shadow, threads, repeats);
}

std::vector<Ray> pixelCentreRays(const Camera& camera) {
    std::vector<Ray> rays;
    rays.reserve(size_t(camera.width) * size_t(camera.height));
    for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
            Ray r;
            r.origin = camera.position;
            r.dir = camera.directionThrough(float(x) + 0.5f, float(y) + 0.5f);
            rays.push_back(r);
        }
    return rays;
}

}  // namespace rl
