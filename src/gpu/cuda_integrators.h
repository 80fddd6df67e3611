// The integrators of the CUDA back end (plain C++ interface: the factory includes it without CUDA
// headers). In a build without CUDA, src/gpu/no_cuda.cpp defines these and throws DeviceUnavailable.
#pragma once

#include <memory>
#include <string>

#include "render/integrator.h"

namespace rl {

// pt (one thread per pixel), the PT mappings, the bidirectional mappings, streaming-bpt and multi-bpt, over
// raylab's BVH in device memory. Throws DeviceUnavailable without a usable GPU.
std::unique_ptr<Integrator> makeCudaIntegrator(const Scene& scene, const RenderSettings& settings);

// Name, compute capability and memory of the current device; throws DeviceUnavailable.
std::string cudaDeviceDescription();

}  // namespace rl
