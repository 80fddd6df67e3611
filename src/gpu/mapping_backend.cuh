// The CUDA back end of the mappings: device memory through DeviceBuffer
// (cudaMalloc, every call checked), a launch is one kernel of whole warps,
// counters are read back with cudaMemcpy (the multi-kernel mappings pass queue
// lengths to the host, as the thesis's do), prefix sums by thrust on the device.
#pragma once

#include <thrust/execution_policy.h>
#include <thrust/scan.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "accel/bvh.h"
#include "gpu/cuda_check.h"
#include "gpu/device_buffer.h"
#include "gpu/launch.cuh"
#include "gpu/mapping_warp.cuh"

namespace rl {

template <class K>
__global__ void mappingWarpKernel(K k, uint32_t lanes, BvhTracer tracer) {
    GpuWarp w{blockIdx.x * blockDim.x + threadIdx.x, lanes};
    k.run(w, tracer);
}

class GpuMappingBackend {
 public:
    uint32_t* allocWords(size_t n, const char* what, uint32_t fill) {
        words_.push_back(std::make_unique<DeviceBuffer<uint32_t>>(n));
        DeviceBuffer<uint32_t>& b = *words_.back();
        // Only 0 and kNoPath (all bits set) are asked for: both are byte patterns.
        RL_CUDA_CHECK(cudaMemset(b.data(), fill ? 0xff : 0, b.bytes()));
        memory.push_back({what, b.bytes()});
        return b.data();
    }
    float* allocFloats(size_t n, const char* what) {
        floats_.push_back(std::make_unique<DeviceBuffer<float>>(n));
        floats_.back()->zero();
        memory.push_back({what, floats_.back()->bytes()});
        return floats_.back()->data();
    }
    LaunchRecord* allocRecords(size_t n) {
        records_.allocate(n);
        records_.zero();
        return records_.data();
    }
    template <class K>
    void launch(const K& k, uint32_t lanes, const BvhTracer& tracer) {
        if (!lanes) return;
        const uint32_t threads = (lanes + kWarpSize - 1) / kWarpSize * kWarpSize;
        const uint32_t blocks = (threads + kGpuBlockSize - 1) / kGpuBlockSize;
        mappingWarpKernel<<<blocks, kGpuBlockSize>>>(k, lanes, tracer);
        RL_CUDA_CHECK_LAUNCH();
    }
    uint32_t read(const uint32_t* c) const {
        uint32_t v = 0;
        RL_CUDA_CHECK(cudaMemcpy(&v, c, 4, cudaMemcpyDeviceToHost));
        return v;
    }
    void write(uint32_t* c, uint32_t v) const { RL_CUDA_CHECK(cudaMemcpy(c, &v, 4, cudaMemcpyHostToDevice)); }
    // a[0..n) -> exclusive prefix sums, a[n] = total (thrust scans in place).
    void exclusiveScan(uint32_t* a, uint32_t n) const {
        write(a + n, 0);
        thrust::exclusive_scan(thrust::device, a, a + n + 1, a);
        RL_CUDA_CHECK(cudaGetLastError());
    }

    std::vector<LaunchRecord> records() const { return records_.download(); }
    void zeroRecords() { records_.zero(); }
    std::vector<std::pair<std::string, uint64_t>> memory;

 private:
    std::vector<std::unique_ptr<DeviceBuffer<uint32_t>>> words_;
    std::vector<std::unique_ptr<DeviceBuffer<float>>> floats_;
    DeviceBuffer<LaunchRecord> records_;
};

}  // namespace rl
