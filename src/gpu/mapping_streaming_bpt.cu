// The CUDA back end of streaming-bpt and multi-bpt: device memory through
// DeviceBuffer (every call checked), one kernel of whole warps per launch,
// counters read back with cudaMemcpy, the prefix sum of StreamingBPT's
// connection stage by thrust::exclusive_scan on the device; the film takes
// atomicAdds (streaming_bpt_steps.h) and is averaged over the iterations.
#include <thrust/execution_policy.h>
#include <thrust/scan.h>

#include <chrono>
#include <memory>
#include <stdexcept>

#include "accel/bvh_builder.h"
#include "gpu/device_buffer.h"
#include "gpu/device_scene.h"
#include "gpu/gpu_renderer.h"
#include "gpu/launch.cuh"
#include "gpu/mapping_streaming_bpt.h"
#include "gpu/mapping_backend.cuh"
#include "gpu/mapping_warp.cuh"
#include "render/mapping/multi_bpt_driver.h"
#include "render/mapping/pt_driver.h"
#include "render/mapping/streaming_bpt_driver.h"
#include "render/mapping/streaming_bpt_params.h"

namespace rl {

namespace sbpt_gpu {

using GpuBptBackend = GpuMappingBackend;

template <class Runner>
GpuMappingResult run(const Scene& scene, const RenderSettings& st, uint32_t iterations, bool streaming) {
    GpuMappingResult result;
    result.device = gpuDeviceDescription();
    const uint32_t pixels = uint32_t(scene.camera.width) * uint32_t(scene.camera.height);
    const uint32_t maxDepth = pathTracerParams(scene, st).maxDepth;
    const uint32_t pool = bptPoolSize(st.mapping, pixels);
    auto t0 = std::chrono::steady_clock::now();
    Bvh bvh = buildBvh(scene.view());
    result.bvhBuildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    DeviceScene deviceScene(scene, bvh);
    const VcmParams params = bptParams(deviceScene.view(), st, maxDepth);
    GpuBptBackend backend;
    std::unique_ptr<Runner> runner;
    if constexpr (std::is_same_v<Runner, StreamingBptRunner<GpuBptBackend>>)
        runner = std::make_unique<Runner>(backend, pixels, pool, std::max(1u, maxDepth - 1));
    else
        runner = std::make_unique<Runner>(backend, pixels, pool);
    DeviceBuffer<float> film(size_t(pixels) * 3);
    film.zero();
    backend.memory.push_back({"film (float)", film.bytes()});
    const BvhTracer tracer{deviceScene.bvh()};
    cudaEvent_t start, stop;
    RL_CUDA_CHECK(cudaEventCreate(&start));
    RL_CUDA_CHECK(cudaEventCreate(&stop));
    RL_CUDA_CHECK(cudaEventRecord(start));
    for (uint32_t it = 0; it < iterations; ++it) runner->frame(deviceScene.view(), params, it, film.data(), tracer);
    RL_CUDA_CHECK(cudaEventRecord(stop));
    RL_CUDA_CHECK(cudaEventSynchronize(stop));
    float ms = 0.f;
    RL_CUDA_CHECK(cudaEventElapsedTime(&ms, start, stop));
    RL_CUDA_CHECK(cudaEventDestroy(start));
    RL_CUDA_CHECK(cudaEventDestroy(stop));

    const std::vector<float> sum = film.download();
    result.image = Image(scene.camera.width, scene.camera.height);
    for (size_t i = 0; i < sum.size(); ++i) result.image.rgb[i] = sum[i] / float(iterations);
    const std::vector<LaunchRecord> records = backend.records();
    for (const LaunchRecord& r : records) result.rays += r.rays, result.shadowRays += r.shadowRays;
    result.frames = iterations;
    result.kernelMs = ms;
    result.msPerFrame = ms / iterations;
    result.raysPerSecond = ms > 0 ? double(result.rays + result.shadowRays) / (ms * 1e-3) : 0.0;
    MappingStats& s = result.stats;
    s.mapping = st.mapping.name;
    s.kernelCount = streaming ? 5 : 2;
    s.pathsPerFrame = pixels;
    s.poolSize = pool;
    s.frames = iterations;
    s.memory = backend.memory;
    for (const auto& m : s.memory) s.memoryBytes += m.second;
    s.liveAfterStep = runner->liveAfterStep();
    if constexpr (std::is_same_v<Runner, StreamingBptRunner<GpuBptBackend>>) s.connectionStages = runner->stages();
    collectMappingStats(Runner::kNames, runner->launches(), records, s);
    return result;
}

}  // namespace sbpt_gpu

GpuMappingResult renderStreamingBptMappingGpu(const Scene& scene, const RenderSettings& st, uint32_t iterations) {
    using namespace sbpt_gpu;
    validateMapping("bpt", st.mapping.name, st.mapping.kernels);
    if (iterations == 0) throw std::invalid_argument("renderStreamingBptMappingGpu: 0 iterations");
    if (!scene.finalized()) throw std::invalid_argument("renderStreamingBptMappingGpu: the scene is not finalized");
    if (st.mapping.name == "streaming-bpt")
        return run<StreamingBptRunner<GpuBptBackend>>(scene, st, iterations, true);
    if (st.mapping.name == "multi-bpt") return run<MultiBptRunner<GpuBptBackend>>(scene, st, iterations, false);
    throw std::invalid_argument("not a BPT mapping of its own estimator: '" + st.mapping.name + "'");
}

}  // namespace rl
