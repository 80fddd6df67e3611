// The integrators of the CUDA back end, one per family of the catalog (plain C++ interface: the factory,
// render/driver/integrator_factory.cpp, includes it without CUDA headers). Each checks for a device first and
// throws DeviceUnavailable without a usable GPU; in a build without CUDA, src/gpu/no_cuda.cpp defines them all
// that way.
#pragma once

#include <memory>
#include <string>

#include "render/integrator.h"

namespace rl {

// pt (no mapping; one thread per pixel), the PT mappings, the reference bidirectional estimators' mappings,
// streaming-bpt and multi-bpt, over raylab's BVH in device memory.
std::unique_ptr<Integrator> makePtIntegratorCuda(const Scene& scene, const RenderSettings& settings);
std::unique_ptr<Integrator> makePtMappingIntegratorCuda(const Scene& scene, const RenderSettings& settings);
std::unique_ptr<Integrator> makeBidirMappingIntegratorCuda(const Scene& scene, const RenderSettings& settings);
std::unique_ptr<Integrator> makeOwnBptMappingIntegratorCuda(const Scene& scene, const RenderSettings& settings);

// Name, compute capability and memory of the current device; throws DeviceUnavailable.
std::string cudaDeviceDescription();

// `raylab device-check`, the first step of scripts/gpu-check: driver and runtime versions, the device, a tiny
// kernel's result checked on the host (so a broken environment fails in seconds), and the registers and
// resident lanes (occupancy) of the PT mapping kernels. Throws DeviceUnavailable without a GPU.
struct CudaSelfCheck {
    std::string report;
    bool ok = false;  // the tiny kernel computed what the host expected
};
CudaSelfCheck cudaSelfCheck();
// Lines "kernel registers/thread local-bytes resident-lanes" for the PT mapping kernels (pt_cuda.cu).
std::string ptMappingKernelOccupancy();

}  // namespace rl
