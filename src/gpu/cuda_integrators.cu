// The CUDA back end's device check (gpu/cuda_integrators.h, cuda_scene.h).
#include <string>
#include <vector>

#include "gpu/cuda_check.h"
#include "gpu/cuda_integrators.h"
#include "gpu/cuda_scene.h"
#include "gpu/device_buffer.h"
#include "gpu/launch.cuh"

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

CudaSelfCheck cudaSelfCheck() {
    CudaSelfCheck r;
    const std::string device = cudaDeviceDescription();
    int driver = 0, runtime = 0;
    RL_CUDA_CHECK(cudaDriverGetVersion(&driver));
    RL_CUDA_CHECK(cudaRuntimeGetVersion(&runtime));
    auto version = [](int v) { return std::to_string(v / 1000) + "." + std::to_string(v % 1000 / 10); };
    r.report =
        "device: " + device + "\ndriver supports CUDA " + version(driver) + ", runtime CUDA " + version(runtime) + "\n";
    // Tiny kernel: x[i] = 3 i + 1 for 2^20 + 3 indices (a partial last block), and their sum by atomics.
    const int64_t n = (int64_t(1) << 20) + 3;
    DeviceBuffer<uint32_t> x(static_cast<size_t>(n));
    DeviceBuffer<unsigned long long> sum(1);
    sum.zero();
    uint32_t* px = x.data();
    unsigned long long* ps = sum.data();
    gpuParallelFor("self-check", n, [=] __device__(int64_t i) {
        px[i] = uint32_t(3 * i + 1);
        atomicAdd(ps, (unsigned long long)(3 * i + 1));
    });
    std::vector<uint32_t> host = x.download();
    unsigned long long total = 0;
    sum.download(&total, 1);
    uint64_t wrong = 0;
    for (int64_t i = 0; i < n; ++i) wrong += host[size_t(i)] != uint32_t(3 * i + 1);
    const unsigned long long expected = 3ull * (unsigned long long)(n * (n - 1) / 2) + (unsigned long long)n;
    r.ok = wrong == 0 && total == expected;
    r.report += "tiny kernel: " + std::to_string(n) + " indices, " + std::to_string(wrong) + " wrong, sum " +
                std::to_string(total) + " (expected " + std::to_string(expected) + "): " + (r.ok ? "ok" : "WRONG") +
                "\n";
    r.report += ptMappingKernelOccupancy();
    return r;
}

void prepareCudaDevice() {
    cudaDeviceDescription();           // DeviceUnavailable before any upload
    RL_CUDA_CHECK(cudaFree(nullptr));  // creates the context now, not inside the first timed iteration
}

}  // namespace rl
