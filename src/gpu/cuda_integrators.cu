// The CUDA back end's device check (gpu/cuda_integrators.h, cuda_scene.h).
#include <string>

#include "gpu/cuda_check.h"
#include "gpu/cuda_integrators.h"
#include "gpu/cuda_scene.h"

namespace rl {

std::string cudaDeviceDescription() {
    int count = 0;
    cudaError_t err = cudaGetDeviceCount(&count);
    if (err != cudaSuccess) {
        (void)cudaGetLastError();  // clear it, so that later calls do not report it again
        throw DeviceUnavailable(std::string("--device cuda: no CUDA device: ") + cudaGetErrorString(err));
    }
    if (count == 0) throw DeviceUnavailable("--device cuda: no CUDA device (cudaGetDeviceCount found none)");
    int device = 0;
    RL_CUDA_CHECK(cudaGetDevice(&device));
    cudaDeviceProp prop{};
    RL_CUDA_CHECK(cudaGetDeviceProperties(&prop, device));
    return std::string(prop.name) + " (sm_" + std::to_string(prop.major) + std::to_string(prop.minor) + ", " +
           std::to_string(prop.multiProcessorCount) + " SMs, " + std::to_string(prop.totalGlobalMem >> 20) + " MiB)";
}

void prepareCudaDevice() {
    cudaDeviceDescription();           // DeviceUnavailable before any upload
    RL_CUDA_CHECK(cudaFree(nullptr));  // creates the context now, not inside the first timed iteration
}

}  // namespace rl
