// The progressive loop of the bidirectional mappings on the CPU back end
// (frames of render/mapping/bidir_cpu_runner.h accumulated as
// renderBidirProgressive accumulates its iterations), the RMSE curve, the
// per-iteration and SIMT statistics.
#include <chrono>
#include <stdexcept>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "render/mapping/bidir_cpu_runner.h"
#include "render/mapping/bidir_mapping_renderer.h"

namespace rl {

static_assert(PreparationKernel<BvhTracer>::kLvcPreparationIterationKey == kLvcPreparationIteration);

bool isBidirMapping(const std::string& n) {
    return n == "naive-bpt" || n == "lvc-bpt-sk" || n == "lvc-bpt-mk" || n == "ppm" || n == "sppm" || n == "pbpm" ||
           n == "vcm-sk" || n == "vcm-mk";
}

namespace {

using bidirmap::BidirMappingRunner;
using bidirmap::since;
using Clock = bidirmap::Clock;

template <class Tracer>
RenderResult renderWith(const SceneView& view, const Tracer& tracer, const RenderSettings& st, uint32_t maxDepth,
                        const ProgressCallback& progress) {
    BidirMappingRunner<Tracer> runner(view, tracer, st, maxDepth);
    runner.mappingName_ = st.mapping.name;
    const int width = view.camera.width, height = view.camera.height;
    std::vector<double> accum(size_t(width) * height * 3, 0.0);
    std::vector<float> frame;
    RenderResult result;
    RenderStats& stats = result.stats;
    BidirTotals totals;
    stats.averageLightPathLength = runner.averageLength();
    auto resolve = [&]() {
        Image img(width, height);
        const double inv = stats.iterations ? 1.0 / stats.iterations : 0.0;
        for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = float(accum[i] * inv);
        return img;
    };
    double nextLog = 0.05, rendering = 0.0;
    for (uint32_t it = 0;; ++it) {
        if (st.iterations && it >= st.iterations) break;
        if (!st.iterations && st.timeLimit > 0 && rendering >= st.timeLimit) break;
        auto t0 = Clock::now();
        stats.bidir.push_back(runner.iterate(it, frame, totals));
        for (size_t i = 0; i < accum.size(); ++i) accum[i] += frame[i];
        rendering += since(t0);
        stats.iterations = it + 1;
        stats.seconds = rendering;
        stats.rays = totals.rays;
        stats.shadowRays = totals.shadowRays;
        stats.droppedSamples = totals.dropped;
        if (st.reference && rendering >= nextLog) {
            stats.curve.push_back({rendering, stats.iterations, diffImages(resolve(), *st.reference).rmse});
            while (nextLog <= rendering) nextLog *= 1.25;
        }
        if (progress) progress(stats, st);
    }
    result.image = resolve();
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});
    runner.collect(stats.mapping, stats.iterations);
    return result;
}

}  // namespace

RenderResult renderBidirMapping(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress) {
    validateMapping(st.algorithm, st.mapping.name, st.mapping.kernels);
    SceneView view = scene.view();
    const uint64_t pixels = uint64_t(view.camera.width) * uint64_t(view.camera.height);
    if (st.mapping.pathsPerFrame && st.mapping.pathsPerFrame != pixels)
        throw std::invalid_argument("--paths-per-frame: a frame of " + st.mapping.name +
                                    " is one iteration, width x height = " + std::to_string(pixels) + " paths");
    if (st.photonQuery != "while" && st.photonQuery != "naive")
        throw std::invalid_argument("--photon-query must be naive or while");
    ThreadLimit limit(st.threads);
    const uint32_t maxDepth = pathTracerParams(scene, st).maxDepth;
    if (st.accel == "embree") {
        EmbreeScene embree(view);
        return renderWith(view, embree.tracer(), st, maxDepth, progress);
    }
    if (st.accel == "bvh") {
        Bvh bvh = buildBvh(view);
        return renderWith(view, BvhTracer{bvh.view()}, st, maxDepth, progress);
    }
    throw std::invalid_argument("unknown accelerator '" + st.accel + "' (embree, bvh)");
}

}  // namespace rl
