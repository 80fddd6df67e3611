// The CUDA back end of the mappings: device memory through DeviceBuffer
// (cudaMalloc, every call checked), a launch is one kernel of whole warps,
// counters are read back with cudaMemcpy (the multi-kernel mappings pass queue
// lengths to the host, as the thesis's do), prefix sums by thrust on the device.
// Its interface is the CPU back end's (render/mapping/cpu_backend.h): the
// runners of render/mapping are written once against both.
#pragma once

#include <thrust/execution_policy.h>
#include <thrust/scan.h>

#include <array>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "accel/bvh.h"
#include "gpu/cuda_check.h"
#include "gpu/device_buffer.h"
#include "gpu/launch.cuh"
#include "gpu/mapping_warp.cuh"
#include "render/integrator.h"
#include "render/mapping/pt/pt_kernels.h"
#include "render/photon/photon_search.h"

namespace rl {

template <class K>
__global__ void mappingWarpKernel(K k, uint32_t lanes, BvhTracer tracer) {
    GpuWarp w{blockIdx.x * blockDim.x + threadIdx.x, lanes};
    k.run(w, tracer);
}

// The film of the PT mappings on the device (one thread per pixel adds the pixel's paths of a frame in path
// order, as the CPU back end does; NaN/Inf results are dropped and counted).
void addPathsOnDevice(const PtFrame& f, const float* results, double* film, unsigned long long* dropped);

class GpuMappingBackend {
 public:
    template <class T>
    using Buffer = DeviceBuffer<T>;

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
        mappingWarpKernel<<<unsigned(launchedBlocks(lanes)), kLaunchBlockSize>>>(k, lanes, tracer);
        RL_CUDA_CHECK_KERNEL(kernelName<K>());
    }
    // The lanes of kernel K that fit the device at once (cudaOccupancyMaxActiveBlocksPerMultiprocessor from its
    // register and shared-memory use, times the SMs): the size of a persistent launch. `model`, the CPU back
    // end's answer, is not used.
    template <class K>
    uint32_t residentLanes(uint32_t /*model*/) const {
        int device = 0, sms = 0, blocksPerSm = 0;
        RL_CUDA_CHECK(cudaGetDevice(&device));
        RL_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
        RL_CUDA_CHECK(
            cudaOccupancyMaxActiveBlocksPerMultiprocessor(&blocksPerSm, mappingWarpKernel<K>, kLaunchBlockSize, 0));
        return uint32_t(blocksPerSm > 0 ? blocksPerSm : 1) * uint32_t(sms) * kLaunchBlockSize;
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

    void zeroFloats(float* a, size_t n) const { RL_CUDA_CHECK(cudaMemset(a, 0, n * 4)); }
    void fillWords(uint32_t* a, size_t n, uint32_t v) const {
        if (v != 0 && v != ~0u) throw std::invalid_argument("fillWords: byte patterns only (0 or all bits set)");
        RL_CUDA_CHECK(cudaMemset(a, v ? 0xff : 0, n * 4));
    }
    void synchronize() const { RL_CUDA_CHECK(cudaDeviceSynchronize()); }

    // Host views of device arrays: downloads into `scratch`.
    template <class T>
    const T* hostView(const Buffer<T>& b, size_t n, std::vector<T>& scratch) const {
        scratch.resize(n);
        b.download(scratch.data(), n);
        return scratch.data();
    }
    // Device views of host arrays: uploads into `b` (grown as needed); null for none.
    template <class T>
    const T* deviceView(Buffer<T>& b, const T* host, size_t n) const {
        if (n > b.size()) b.allocate(n);
        if (n) RL_CUDA_CHECK(cudaMemcpy(b.data(), host, n * sizeof(T), cudaMemcpyHostToDevice));
        return n ? b.data() : nullptr;
    }
    // The host-built photon search with its arrays uploaded, each into a device buffer of its own.
    PhotonSearchView deviceView(const PhotonSearch& search) {
        size_t slot = 0;
        return search.view().relocated([&](const auto* host, size_t count) {
            using T = std::remove_cv_t<std::remove_pointer_t<decltype(host)>>;
            DeviceBuffer<unsigned char>& d = gridArrays_.at(slot++);
            const size_t bytes = count * sizeof(T);
            if (bytes > d.size()) d.allocate(bytes);
            RL_CUDA_CHECK(cudaMemcpy(d.data(), host, bytes, cudaMemcpyHostToDevice));
            return reinterpret_cast<const T*>(d.data());
        });
    }

    // The PT mappings' film, in device memory (double: the sum of many frames).
    void allocPtFilm(uint64_t pixels) {
        film_.allocate(pixels * 3);
        film_.zero();
        dropped_.allocate(1);
        dropped_.zero();
        memory.push_back({"film (double)", film_.bytes()});
    }
    uint64_t addPaths(const PtFrame& f, const float* results, Film&) {
        addPathsOnDevice(f, results, film_.data(), dropped_.data());
        unsigned long long d = 0;
        dropped_.download(&d, 1);
        dropped_.zero();
        return d;
    }
    void resetFilm() {
        if (!film_.empty()) film_.zero();
    }
    // The device film becomes film's sum (a resumed checkpoint, a distributed rank's frame).
    void loadFilm(const Film& film) {
        if (!film_.empty()) film_.upload(film.sum.data(), film.sum.size());
    }
    // Brings the host film up to date: the PT film is on the device.
    void syncFilm(Film& film) const {
        if (film_.empty()) return;
        film_.download(film.sum.data(), film.sum.size());
    }
    // One iteration's image (width * height * 3 floats on the device) added to the host film.
    void addFrame(const float* frame, Film& film) {
        frameHost_.resize(film.sum.size());
        RL_CUDA_CHECK(cudaMemcpy(frameHost_.data(), frame, frameHost_.size() * 4, cudaMemcpyDeviceToHost));
        for (size_t i = 0; i < film.sum.size(); ++i) film.sum[i] += frameHost_[i];
    }

    std::vector<LaunchRecord> records() const { return records_.download(); }
    void zeroRecords() { records_.zero(); }
    std::vector<std::pair<std::string, uint64_t>> memory;

 private:
    std::vector<std::unique_ptr<DeviceBuffer<uint32_t>>> words_;
    std::vector<std::unique_ptr<DeviceBuffer<float>>> floats_;
    DeviceBuffer<LaunchRecord> records_;
    std::array<DeviceBuffer<unsigned char>, 5> gridArrays_;  // PhotonSearchView::relocated's arrays
    DeviceBuffer<double> film_;
    DeviceBuffer<unsigned long long> dropped_;
    std::vector<float> frameHost_;
};

}  // namespace rl
