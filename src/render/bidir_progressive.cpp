// renderProgressive for the bidirectional algorithms: iterations of
// BidirRenderer accumulated in double precision, the RMSE curve and the
// per-iteration statistics.
#include <chrono>

#include "core/parallel.h"
#include "render/bidir/bidir_renderer.h"
#include "render/mapping/streaming_bpt_renderer.h"

namespace rl {

namespace {

Image resolveAccum(const std::vector<double>& accum, int width, int height, uint32_t iterations) {
    Image img(width, height);
    double inv = iterations ? 1.0 / iterations : 0.0;
    for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = float(accum[i] * inv);
    return img;
}

}  // namespace

RenderResult renderBidirProgressive(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress) {
    if (isStreamingBptMapping(st.mapping.name)) return renderStreamingBptMapping(scene, st, progress);
    ThreadLimit limit(st.threads);
    BidirRenderer renderer(scene, st);
    const int width = renderer.width(), height = renderer.height();
    std::vector<double> accum(size_t(width) * height * 3, 0.0);
    std::vector<float> frame;
    RenderResult result;
    RenderStats& stats = result.stats;
    stats.averageLightPathLength = renderer.averageLightPathLength();
    double nextLog = 0.05, rendering = 0.0;
    for (uint32_t it = 0;; ++it) {
        if (st.iterations && it >= st.iterations) break;
        if (!st.iterations && st.timeLimit > 0 && rendering >= st.timeLimit) break;
        auto t0 = std::chrono::steady_clock::now();
        BidirIterationStats is = renderer.iterate(it, frame);
        for (size_t i = 0; i < accum.size(); ++i) accum[i] += frame[i];
        rendering += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        stats.bidir.push_back(is);
        stats.iterations = it + 1;
        stats.seconds = rendering;
        stats.rays = renderer.totals().rays;
        stats.shadowRays = renderer.totals().shadowRays;
        stats.droppedSamples = renderer.totals().dropped;
        if (st.reference && rendering >= nextLog) {
            Image current = resolveAccum(accum, width, height, stats.iterations);
            stats.curve.push_back({rendering, stats.iterations, diffImages(current, *st.reference).rmse});
            while (nextLog <= rendering) nextLog *= 1.25;
        }
        if (progress) progress(stats, st);
    }
    result.image = resolveAccum(accum, width, height, stats.iterations);
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});
    return result;
}

}  // namespace rl
