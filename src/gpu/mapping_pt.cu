// The CUDA back end of the PT mappings: device memory through DeviceBuffer
// (cudaMalloc, every call checked), a launch is one kernel of whole warps,
// counters are read back with cudaMemcpy (the multi-kernel mappings pass
// queue lengths to the host, as the thesis's do).
#include <chrono>
#include <memory>

#include "accel/bvh_builder.h"
#include "gpu/device_buffer.h"
#include "gpu/device_scene.h"
#include "gpu/gpu_renderer.h"
#include "gpu/launch.cuh"
#include "gpu/mapping_pt.h"
#include "gpu/mapping_backend.cuh"
#include "gpu/mapping_warp.cuh"
#include "render/mapping/pt_driver.h"

namespace rl {

namespace mapping_gpu {

using GpuBackend = GpuMappingBackend;

// The film adds each pixel's paths of the frame in path order (as the CPU back end does); one
// thread per pixel, so no atomics on the film. NaN/Inf results are dropped and counted.
void resolveFrame(const PtFrame& f, const float* results, float* film, unsigned long long* dropped) {
    const uint64_t pixels = f.numPixels, first = f.firstPath, n = f.numPaths;
    gpuParallelFor(int64_t(pixels), [=] __device__(int64_t p) {
        uint32_t d = 0;
        for (uint64_t j = firstPathOfPixel(first, pixels, uint64_t(p)); j < n; j += pixels) {
            bool bad;
            Vec3 r = finishedRadiance(Vec3(results[3 * j], results[3 * j + 1], results[3 * j + 2]), &bad);
            d += bad;
            film[3 * p] += r.x;
            film[3 * p + 1] += r.y;
            film[3 * p + 2] += r.z;
        }
        if (d) atomicAdd(dropped, (unsigned long long)d);
    });
}

struct Event {
    cudaEvent_t event = nullptr;
    Event() { RL_CUDA_CHECK(cudaEventCreate(&event)); }
    ~Event() { RL_CUDA_CHECK_NOTHROW(cudaEventDestroy(event)); }
    Event(const Event&) = delete;
    Event& operator=(const Event&) = delete;
};

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace mapping_gpu

GpuMappingResult renderPtMappingGpu(const Scene& scene, const PathTracerParams& params, const MappingConfig& mapping,
                                    uint32_t iterations) {
    using namespace mapping_gpu;
    if (iterations == 0) throw std::invalid_argument("renderPtMappingGpu: 0 iterations");
    if (!scene.finalized()) throw std::invalid_argument("renderPtMappingGpu: the scene is not finalized");
    const uint64_t pixels = uint64_t(scene.camera.width) * uint64_t(scene.camera.height);
    if (!pixels) throw std::invalid_argument("renderPtMappingGpu: empty image");
    const MappingConfig cfg = resolvePtMapping(mapping, pixels);

    GpuMappingResult result;
    result.device = gpuDeviceDescription();
    RL_CUDA_CHECK(cudaFree(nullptr));
    auto t0 = std::chrono::steady_clock::now();
    Bvh bvh = buildBvh(scene.view());
    result.bvhBuildMs = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    DeviceScene deviceScene(scene, bvh);
    RL_CUDA_CHECK(cudaDeviceSynchronize());
    result.uploadMs = msSince(t0);

    GpuBackend backend;
    DeviceBuffer<float> film(pixels * 3);
    film.zero();
    DeviceBuffer<unsigned long long> dropped(1);
    dropped.zero();
    backend.memory.push_back({"film (float)", film.bytes()});
    PtMappingRunner<GpuBackend> runner(backend, cfg);
    const BvhTracer tracer{deviceScene.bvh()};

    PtFrame f;
    f.scene = deviceScene.view();
    f.params = params;
    f.numPixels = uint32_t(pixels);
    const uint64_t target = uint64_t(iterations) * pixels;
    auto frame = [&](uint64_t first) {
        f.firstPath = first;
        f.numPaths = uint32_t(std::min<uint64_t>(cfg.pathsPerFrame, target - first));
        runner.frame(f, tracer);
        resolveFrame(f, runner.results(), film.data(), dropped.data());
        return f.numPaths;
    };
    // Untimed warm-up frame (lazy module loading), then everything it counted is reset.
    frame(0);
    RL_CUDA_CHECK(cudaDeviceSynchronize());
    film.zero();
    dropped.zero();
    backend.zeroRecords();
    runner.resetCounts();

    Event start, stop;
    RL_CUDA_CHECK(cudaEventRecord(start.event));
    uint32_t frames = 0;
    for (uint64_t done = 0; done < target; ++frames) done += frame(done);
    RL_CUDA_CHECK(cudaEventRecord(stop.event));
    RL_CUDA_CHECK(cudaEventSynchronize(stop.event));
    float ms = 0.f;
    RL_CUDA_CHECK(cudaEventElapsedTime(&ms, start.event, stop.event));

    std::vector<float> sum = film.download();
    result.image = Image(scene.camera.width, scene.camera.height);
    for (uint64_t p = 0; p < pixels; ++p) {
        const uint64_t c = pixelSampleCount(target, pixels, p);
        for (int ch = 0; ch < 3; ++ch) result.image.rgb[p * 3 + ch] = c ? float(double(sum[p * 3 + ch]) / c) : 0.f;
    }
    const std::vector<LaunchRecord> records = backend.records();
    for (const LaunchRecord& r : records) result.rays += r.rays, result.shadowRays += r.shadowRays;
    unsigned long long droppedCount = 0;
    dropped.download(&droppedCount, 1);
    result.droppedSamples = droppedCount;
    result.frames = frames;
    result.kernelMs = ms;
    result.msPerFrame = ms / frames;
    result.raysPerSecond = ms > 0 ? double(result.rays + result.shadowRays) / (ms * 1e-3) : 0.0;

    MappingStats& s = result.stats;
    s.mapping = cfg.name;
    s.kernelCount = runner.kernels();
    s.pathsPerFrame = cfg.pathsPerFrame;
    s.poolSize = cfg.poolSize;
    s.frames = frames;
    s.memory = backend.memory;
    for (const auto& m : s.memory) s.memoryBytes += m.second;
    s.liveAfterStep = runner.liveAfterStep();
    collectMappingStats(runner.kernelNames(), runner.launches(), records, s);
    return result;
}

}  // namespace rl
