// streaming-bpt on the CPU back end (thesis Algorithm StreamingBPT) and the
// progressive loop of both BPT mappings (streaming-bpt, multi-bpt).
#include <chrono>
#include <stdexcept>

#include "render/mapping/pt_driver.h"
#include "render/mapping/streaming_bpt_cpu.h"
#include "render/mapping/streaming_bpt_driver.h"

namespace rl {

bool isStreamingBptMapping(const std::string& name) { return name == "streaming-bpt" || name == "multi-bpt"; }

namespace {

constexpr double kMaxVertexStoreGiB = 8.0;  // beyond it a missing --max-depth (1024 by default) is the likely cause

template <class Tracer>
struct StreamingBptImpl : CpuBptImpl<Tracer, StreamingBptRunner<CpuBptBackend>> {
    uint32_t maxVertices = 0;
    StreamingBptImpl(const SceneView& v, const Tracer& t, const RenderSettings& st, uint32_t maxDepth)
        : CpuBptImpl<Tracer, StreamingBptRunner<CpuBptBackend>>("streaming-bpt", v, t, st, maxDepth) {
        const uint32_t pairs = uint32_t(this->width) * uint32_t(this->height), pool = this->pool;
        // A sub-path stores at most maxDepth - 1 vertices (traceLightPath / traceCameraPath end there): L.
        maxVertices = std::max(1u, maxDepth - 1);
        // The vertex store 2 S L B (thesis Table 4.2) needs the user-set maximum path length.
        const double gib = 2.0 * pool * maxVertices * VertexSlots::kBytes / double(1u << 30);
        if (uint64_t(pool) * maxVertices >= (uint64_t(1) << 31) || gib > kMaxVertexStoreGiB)
            throw std::invalid_argument("streaming-bpt stores 2 x " + std::to_string(pool) + " threads x " +
                                        std::to_string(maxVertices) + " vertices (" + std::to_string(gib) +
                                        " GiB): set --max-depth or --pool-size");
        this->runner = std::make_unique<StreamingBptRunner<CpuBptBackend>>(this->backend, pairs, pool, maxVertices);
        this->backend.memory.push_back({"film (float)", uint64_t(pairs) * 12});
    }
    MappingStats stats() const override {
        MappingStats ms = CpuBptImpl<Tracer, StreamingBptRunner<CpuBptBackend>>::stats();
        ms.connectionStages = this->runner->stages();
        return ms;
    }
};

}  // namespace

BptMappingRenderer::BptMappingRenderer(const Scene& scene, const RenderSettings& st) {
    if (st.algorithm != "bpt") validateMapping(st.algorithm, st.mapping.name, st.mapping.kernels);
    validateMapping("bpt", st.mapping.name, st.mapping.kernels);
    SceneView view = scene.view();
    const uint64_t pixels = uint64_t(view.camera.width) * view.camera.height;
    if (st.mapping.pathsPerFrame && st.mapping.pathsPerFrame != pixels)
        throw std::invalid_argument(st.mapping.name + ": a frame is one BPT iteration, --paths-per-frame " +
                                    std::to_string(pixels) + " (W x H)");
    if (st.mapping.name == "multi-bpt") {
        impl_ = makeMultiBptImpl(scene, st);
        return;
    }
    impl_ = makeCpuBptImpl<StreamingBptImpl>(scene, st);
}

BptMappingRenderer::~BptMappingRenderer() = default;
void BptMappingRenderer::iterate(uint32_t it, std::vector<float>& frame) { impl_->iterate(it, frame); }
MappingStats BptMappingRenderer::stats() const { return impl_->stats(); }
uint64_t BptMappingRenderer::rays() const {
    uint64_t n = 0;
    for (const KernelStats& k : stats().kernels) n += k.total.rays;
    return n;
}
uint64_t BptMappingRenderer::shadowRays() const {
    uint64_t n = 0;
    for (const KernelStats& k : stats().kernels) n += k.total.shadowRays;
    return n;
}
int BptMappingRenderer::width() const { return impl_->width; }
int BptMappingRenderer::height() const { return impl_->height; }

RenderResult renderStreamingBptMapping(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress) {
    ThreadLimit limit(st.threads);
    BptMappingRenderer r(scene, st);
    const int width = r.width(), height = r.height();
    std::vector<double> accum(size_t(width) * height * 3, 0.0);
    std::vector<float> frame;
    RenderResult result;
    RenderStats& stats = result.stats;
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
        auto t0 = std::chrono::steady_clock::now();
        r.iterate(it, frame);
        for (size_t i = 0; i < accum.size(); ++i) accum[i] += frame[i];
        rendering += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        stats.iterations = it + 1;
        stats.seconds = rendering;
        stats.rays = r.rays();
        stats.shadowRays = r.shadowRays();
        if (st.reference && rendering >= nextLog) {
            stats.curve.push_back({rendering, stats.iterations, diffImages(resolve(), *st.reference).rmse});
            while (nextLog <= rendering) nextLog *= 1.25;
        }
        if (progress) progress(stats, st);
    }
    result.image = resolve();
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});
    stats.mapping = r.stats();
    return result;
}

}  // namespace rl
