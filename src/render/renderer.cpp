#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "core/parallel.h"
#include "render/bidir/bidir_renderer.h"
#include "render/mapping/bidir_mapping_renderer.h"
#include "render/mapping/pt_mapping_renderer.h"
#include "render/mapping/streaming_bpt_renderer.h"

namespace rl {

namespace {

using Clock = std::chrono::steady_clock;

struct IterationCounters {
    uint64_t rays = 0, shadowRays = 0, dropped = 0;
};

// One iteration of `algorithm`: every pixel traces one path; the pixel's sum
// in `accum` belongs to exactly one task, so no atomics are needed.
template <class Tracer>
IterationCounters runIteration(bool eyeLight, const SceneView& view, const Tracer& tracer,
                               const PathTracerParams& params, uint32_t iteration, std::vector<double>& accum) {
    const int width = view.camera.width, height = view.camera.height;
    std::atomic<uint64_t> rays{0}, shadowRays{0}, dropped{0};
    parallelForChunks(
        int64_t(width) * height,
        [&](int64_t begin, int64_t end) {
            IterationCounters local;
            for (int64_t i = begin; i < end; ++i) {
                uint32_t px = uint32_t(i % width), py = uint32_t(i / width);
                PathResult r = eyeLight ? traceEyeLight(view, tracer, params, px, py, iteration)
                                        : tracePath(view, tracer, params, px, py, iteration);
                double* a = &accum[size_t(i) * 3];
                a[0] += r.radiance.x;
                a[1] += r.radiance.y;
                a[2] += r.radiance.z;
                local.rays += r.rays;
                local.shadowRays += r.shadowRays;
                local.dropped += r.dropped ? 1 : 0;
            }
            rays += local.rays;
            shadowRays += local.shadowRays;
            dropped += local.dropped;
        },
        256);
    return {rays.load(), shadowRays.load(), dropped.load()};
}

Image resolve(const std::vector<double>& accum, int width, int height, uint32_t iterations) {
    Image img(width, height);
    double inv = iterations ? 1.0 / iterations : 0.0;
    for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = float(accum[i] * inv);
    return img;
}

template <class Tracer>
RenderResult renderWith(const Scene& scene, const SceneView& view, const Tracer& tracer, const RenderSettings& st,
                        const ProgressCallback& progress) {
    const int width = view.camera.width, height = view.camera.height;
    bool eyeLight = st.algorithm == "eye";
    PathTracerParams params = pathTracerParams(scene, st);
    std::vector<double> accum(size_t(width) * height * 3, 0.0);
    RenderResult result;
    RenderStats& stats = result.stats;
    double nextLog = 0.05;  // first RMSE sample after 50 ms, then every x1.25 (log-spaced)
    double rendering = 0.0;
    for (uint32_t it = 0;; ++it) {
        if (st.iterations && it >= st.iterations) break;
        if (!st.iterations && st.timeLimit > 0 && rendering >= st.timeLimit) break;
        auto t0 = Clock::now();
        IterationCounters c = runIteration(eyeLight, view, tracer, params, it, accum);
        rendering += std::chrono::duration<double>(Clock::now() - t0).count();
        stats.iterations = it + 1;
        stats.seconds = rendering;
        stats.rays += c.rays;
        stats.shadowRays += c.shadowRays;
        stats.droppedSamples += c.dropped;
        if (st.reference && rendering >= nextLog) {
            Image current = resolve(accum, width, height, stats.iterations);
            stats.curve.push_back({rendering, stats.iterations, diffImages(current, *st.reference).rmse});
            while (nextLog <= rendering) nextLog *= 1.25;
        }
        if (progress) progress(stats, st);
    }
    result.image = resolve(accum, width, height, stats.iterations);
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});
    return result;
}

}  // namespace

const std::vector<std::string>& cpuAlgorithms() {
    static const std::vector<std::string> names = {"pt", "eye", "lt", "bpt", "lvc-bpt", "ppm", "sppm", "pbpm", "vcm"};
    return names;
}

PathTracerParams pathTracerParams(const Scene& scene, const RenderSettings& st) {
    PathTracerParams p;
    p.heuristic = st.heuristic;
    p.seed = st.seed;
    if (st.maxDepth > 0)
        p.maxDepth = st.maxDepth;
    else if (scene.maxDepth > 0)
        p.maxDepth = uint32_t(scene.maxDepth);
    else
        p.maxDepth = kDefaultMaxDepth;
    return p;
}

RenderResult renderProgressive(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress) {
    if (std::find(cpuAlgorithms().begin(), cpuAlgorithms().end(), st.algorithm) == cpuAlgorithms().end())
        throw std::invalid_argument("unknown algorithm '" + st.algorithm + "'");
    if (!st.iterations && !(st.timeLimit > 0)) throw std::invalid_argument("give a number of iterations or a time");
    if (!(st.radius > 0.f) || !std::isfinite(st.radius))
        throw std::invalid_argument("--radius must be a positive fraction of the scene's bounding-sphere radius");
    if (!(st.alpha > 0.f && st.alpha <= 1.f)) throw std::invalid_argument("--alpha must be in (0, 1]");
    SceneView view = scene.view();
    if (st.reference && (st.reference->width != view.camera.width || st.reference->height != view.camera.height))
        throw std::invalid_argument("reference image is " + std::to_string(st.reference->width) + "x" +
                                    std::to_string(st.reference->height) + ", the render " +
                                    std::to_string(view.camera.width) + "x" + std::to_string(view.camera.height));
    if (!st.mapping.name.empty()) {
        validateMapping(st.algorithm, st.mapping.name, st.mapping.kernels);
        if (isBidirMapping(st.mapping.name)) return renderBidirMapping(scene, st, progress);
        if (isStreamingBptMapping(st.mapping.name)) return renderStreamingBptMapping(scene, st, progress);
        return renderPtMapping(scene, st, progress);
    }
    if (isBidirAlgorithm(st.algorithm)) return renderBidirProgressive(scene, st, progress);
    ThreadLimit limit(st.threads);
    if (st.accel == "embree") {
        EmbreeScene embree(view);
        return renderWith(scene, view, embree.tracer(), st, progress);
    }
    if (st.accel == "bvh") {
        Bvh bvh = buildBvh(view);
        return renderWith(scene, view, BvhTracer{bvh.view()}, st, progress);
    }
    throw std::invalid_argument("unknown accelerator '" + st.accel + "' (embree, bvh)");
}

}  // namespace rl
