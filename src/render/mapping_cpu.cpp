// The CPU back end of the mappings: a warp is 32 consecutive lanes run in
// lock step by one TBB task (CpuWarp), a launch is a parallelFor over warps,
// device memory is host memory. The progressive loop around PtMappingRunner.
#include <chrono>
#include <memory>
#include <stdexcept>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "core/parallel.h"
#include "render/mapping/cpu_backend.h"
#include "render/mapping/pt_driver.h"
#include "render/mapping/pt_mapping_renderer.h"

namespace rl {

namespace {

using CpuBackend = CpuMappingBackend;

using Clock = std::chrono::steady_clock;

template <class Tracer>
RenderResult renderWith(const Scene& scene, const SceneView& view, const Tracer& tracer, const RenderSettings& st,
                        const ProgressCallback& progress) {
    const uint64_t pixels = uint64_t(view.camera.width) * uint64_t(view.camera.height);
    const MappingConfig cfg = resolvePtMapping(st.mapping, pixels);
    CpuBackend backend;
    std::vector<double> film(pixels * 3, 0.0);
    backend.memory.push_back({"film (double)", uint64_t(film.size()) * 8});
    PtMappingRunner<CpuBackend> runner(backend, cfg);

    PtFrame f;
    f.scene = view;
    f.params = pathTracerParams(scene, st);
    f.numPixels = uint32_t(pixels);
    const uint64_t target = uint64_t(st.iterations) * pixels;  // 0: until the time limit
    uint64_t done = 0, dropped = 0;
    RenderResult result;
    RenderStats& stats = result.stats;
    auto resolve = [&]() {
        Image img(view.camera.width, view.camera.height);
        for (uint64_t p = 0; p < pixels; ++p) {
            const uint64_t c = pixelSampleCount(done, pixels, p);
            for (int ch = 0; ch < 3; ++ch) img.rgb[p * 3 + ch] = c ? float(film[p * 3 + ch] / double(c)) : 0.f;
        }
        return img;
    };
    double nextLog = 0.05, rendering = 0.0;
    for (uint32_t frame = 0;; ++frame) {
        if (target ? done >= target : rendering >= st.timeLimit) break;
        f.firstPath = done;
        f.numPaths = uint32_t(target ? std::min<uint64_t>(cfg.pathsPerFrame, target - done) : cfg.pathsPerFrame);
        auto t0 = Clock::now();
        runner.frame(f, tracer);
        // The film adds each pixel's paths in path order, as the reference adds its iterations.
        std::atomic<uint64_t> frameDropped{0};
        const float* res = runner.results();
        parallelForChunks(
            int64_t(pixels),
            [&](int64_t b, int64_t e) {
                uint64_t local = 0;
                for (int64_t p = b; p < e; ++p)
                    for (uint64_t j = firstPathOfPixel(done, pixels, p); j < f.numPaths; j += pixels) {
                        bool d;
                        Vec3 r = finishedRadiance(Vec3(res[3 * j], res[3 * j + 1], res[3 * j + 2]), &d);
                        local += d;
                        film[p * 3] += r.x;
                        film[p * 3 + 1] += r.y;
                        film[p * 3 + 2] += r.z;
                    }
                frameDropped += local;
            },
            256);
        rendering += std::chrono::duration<double>(Clock::now() - t0).count();
        done += f.numPaths;
        dropped += frameDropped.load();
        stats.iterations = frame + 1;
        stats.seconds = rendering;
        stats.droppedSamples = dropped;
        stats.rays = stats.shadowRays = 0;
        for (const LaunchRecord& r : backend.records()) stats.rays += r.rays, stats.shadowRays += r.shadowRays;
        if (st.reference && rendering >= nextLog) {
            stats.curve.push_back({rendering, stats.iterations, diffImages(resolve(), *st.reference).rmse});
            while (nextLog <= rendering) nextLog *= 1.25;
        }
        if (progress) progress(stats, st);
    }
    result.image = resolve();
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});

    MappingStats& ms = stats.mapping;
    ms.mapping = cfg.name;
    ms.kernelCount = runner.kernels();
    ms.pathsPerFrame = cfg.pathsPerFrame;
    ms.poolSize = cfg.poolSize;
    ms.frames = stats.iterations;
    ms.memory = backend.memory;
    for (const auto& m : ms.memory) ms.memoryBytes += m.second;
    ms.liveAfterStep = runner.liveAfterStep();
    collectMappingStats(runner.kernelNames(), runner.launches(), backend.records(), ms);
    return result;
}

}  // namespace

RenderResult renderPtMapping(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress) {
    if (st.algorithm != "pt") validateMapping(st.algorithm, st.mapping.name, st.mapping.kernels);
    SceneView view = scene.view();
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
