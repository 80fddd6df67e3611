// The PT mappings (render/mapping/, docs/mappings.md) on the CUDA back end:
// the kernels of render/mapping/pt_kernels.h launched by the same host driver
// (PtMappingRunner) as on the CPU, over raylab's BVH in device memory.
// Plain C++ interface: the CLI includes it without CUDA headers.
#pragma once

#include <string>

#include "core/image.h"
#include "render/mapping/mapping.h"
#include "render/path_tracer.h"
#include "scene/scene.h"

namespace rl {

struct GpuMappingResult {
    Image image;
    MappingStats stats;  // the same counters as the CPU back end's
    uint32_t frames = 0;
    double kernelMs = 0.0, msPerFrame = 0.0;  // cudaEvents around the frames (after an untimed warm-up frame)
    uint64_t rays = 0, shadowRays = 0, droppedSamples = 0;
    double raysPerSecond = 0.0;
    double bvhBuildMs = 0.0, uploadMs = 0.0;
    std::string device;
};

// `iterations` paths per pixel in frames of mapping.pathsPerFrame paths (resolvePtMapping's defaults).
// Throws GpuUnavailable (gpu/gpu_renderer.h) without a device, std::invalid_argument for bad settings.
GpuMappingResult renderPtMappingGpu(const Scene& scene, const PathTracerParams& params, const MappingConfig& mapping,
                                    uint32_t iterations);

}  // namespace rl
