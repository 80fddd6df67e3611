// The progressive loop of the bidirectional mappings on the CUDA back end: the frames of
// GpuBidirRunner (mapping_bidir_runner.cuh) accumulated in double on the host as
// render/mapping_bidir_cpu.cpp accumulates the CPU runner's, so the same seed gives the same image up
// to float rounding. Also the device instantiation of every kernel of bidir_sk.h and bidir_mk.h.
#include <chrono>
#include <stdexcept>

#include "accel/bvh_builder.h"
#include "gpu/device_scene.h"
#include "gpu/gpu_renderer.h"
#include "gpu/mapping_bidir.h"
#include "gpu/mapping_bidir_runner.cuh"
#include "render/mapping/bidir_mapping_renderer.h"

namespace rl {

GpuMappingResult renderBidirMappingGpu(const Scene& scene, const RenderSettings& st, uint32_t iterations) {
    validateMapping(st.algorithm, st.mapping.name, st.mapping.kernels);
    if (!isBidirMapping(st.mapping.name))
        throw std::invalid_argument("not a bidirectional mapping: '" + st.mapping.name + "'");
    if (iterations == 0) throw std::invalid_argument("renderBidirMappingGpu: 0 iterations");
    if (!scene.finalized()) throw std::invalid_argument("renderBidirMappingGpu: the scene is not finalized");
    const SceneView host = scene.view();
    const uint64_t pixels = uint64_t(host.camera.width) * uint64_t(host.camera.height);
    if (st.mapping.pathsPerFrame && st.mapping.pathsPerFrame != pixels)
        throw std::invalid_argument("--paths-per-frame: a frame of " + st.mapping.name +
                                    " is one iteration, width x height = " + std::to_string(pixels) + " paths");
    if (st.photonQuery != "while" && st.photonQuery != "naive")
        throw std::invalid_argument("--photon-query must be naive or while");
    GpuMappingResult result;
    result.device = gpuDeviceDescription();
    const uint32_t maxDepth = pathTracerParams(scene, st).maxDepth;
    auto t0 = std::chrono::steady_clock::now();
    Bvh bvh = buildBvh(host);
    result.bvhBuildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    DeviceScene deviceScene(scene, bvh);
    result.uploadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    GpuMappingBackend backend;
    const BvhTracer tracer{deviceScene.bvh()};
    bidirgpu::GpuBidirRunner runner(backend, host, deviceScene.view(), tracer, st, maxDepth);

    std::vector<double> accum(size_t(pixels) * 3, 0.0);
    std::vector<float> frame;
    BidirTotals totals;
    // Wall time of the frames: kernels, the transfers and the host's cache and photon-search build.
    RL_CUDA_CHECK(cudaDeviceSynchronize());
    t0 = std::chrono::steady_clock::now();
    for (uint32_t it = 0; it < iterations; ++it) {
        runner.iterate(it, frame, totals);
        for (size_t i = 0; i < accum.size(); ++i) accum[i] += frame[i];
    }
    RL_CUDA_CHECK(cudaDeviceSynchronize());
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    result.image = Image(host.camera.width, host.camera.height);
    const double inv = 1.0 / iterations;
    for (size_t i = 0; i < result.image.rgb.size(); ++i) result.image.rgb[i] = float(accum[i] * inv);
    runner.rays(result.rays, result.shadowRays);
    result.droppedSamples = totals.dropped;
    result.frames = iterations;
    result.kernelMs = ms;
    result.msPerFrame = ms / iterations;
    result.raysPerSecond = ms > 0 ? double(result.rays + result.shadowRays) / (ms * 1e-3) : 0.0;
    runner.collect(result.stats, iterations);
    return result;
}

}  // namespace rl
