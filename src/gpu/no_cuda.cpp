// The CUDA entry points of a build without nvcc: --device cuda is a clear error, not a missing symbol.
#include "gpu/cuda_integrators.h"
#include "gpu/vpl_cuda.h"

namespace rl {

std::string cudaDeviceDescription() {
    throw DeviceUnavailable(
        "--device cuda: this raylab was built without the CUDA back end (configured with RAYLAB_CUDA=OFF or without "
        "nvcc)");
}
CudaSelfCheck cudaSelfCheck() {
    cudaDeviceDescription();
    return {};
}
std::string ptMappingKernelOccupancy() { return cudaDeviceDescription(); }
std::unique_ptr<Integrator> makePtIntegratorCuda(const Scene&, const RenderSettings&) {
    cudaDeviceDescription();
    return nullptr;
}
std::unique_ptr<Integrator> makePtMappingIntegratorCuda(const Scene&, const RenderSettings&) {
    cudaDeviceDescription();
    return nullptr;
}
std::unique_ptr<Integrator> makeBidirMappingIntegratorCuda(const Scene&, const RenderSettings&) {
    cudaDeviceDescription();
    return nullptr;
}
std::unique_ptr<Integrator> makeOwnBptMappingIntegratorCuda(const Scene&, const RenderSettings&) {
    cudaDeviceDescription();
    return nullptr;
}
std::unique_ptr<VplGpuShader> makeVplGpuShader(const Scene&) {
    cudaDeviceDescription();
    return nullptr;
}

}  // namespace rl
