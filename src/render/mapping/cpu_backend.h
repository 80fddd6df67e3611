// The CPU back end of the mappings: a warp is 32 consecutive lanes run in lock
// step by one TBB task (CpuWarp), a launch is a parallelFor over warps, device
// memory is host memory (allocations listed for the memory table, thesis
// Table 4.2). Its interface is the CUDA back end's (gpu/mapping_backend.cuh);
// the runners of render/mapping are written once against it.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/parallel.h"
#include "render/integrator.h"
#include "render/mapping/host_buffer.h"
#include "render/mapping/pt/pt_kernels.h"
#include "render/mapping/simt.h"
#include "render/photon/photon_search.h"

namespace rl {

class CpuMappingBackend {
 public:
    template <class T>
    using Buffer = HostBuffer<T>;

    uint32_t* allocWords(size_t n, const char* what, uint32_t fill) {
        words_.push_back(std::make_unique<std::vector<uint32_t>>(n, fill));
        memory.push_back({what, uint64_t(n) * 4});
        return words_.back()->data();
    }
    float* allocFloats(size_t n, const char* what) {
        floats_.push_back(std::make_unique<std::vector<float>>(n, 0.f));
        memory.push_back({what, uint64_t(n) * 4});
        return floats_.back()->data();
    }
    LaunchRecord* allocRecords(size_t n) {
        records_.assign(n, LaunchRecord{});
        return records_.data();
    }
    template <class K, class Tracer>
    void launch(const K& k, uint32_t lanes, const Tracer& tracer) {
        if (!lanes) return;
        const int64_t warps = int64_t(launchedWarps(lanes));  // whole blocks, as on the GPU
        parallelFor(
            warps,
            [&](int64_t wi) {
                CpuWarp w{uint32_t(wi) * kWarpSize, lanes};
                k.run(w, tracer);
            },
            1);
    }
    // The lanes of kernel K resident at once on the GPU the CPU back end models: `model`, the H100 figure of
    // render/mapping/simt_target.h (the CUDA back end asks the device instead).
    template <class K>
    uint32_t residentLanes(uint32_t model) const {
        return model;
    }
    // A launch has returned before these run (parallelFor joins), so plain accesses see every atomic.
    uint32_t read(const uint32_t* c) const { return *c; }
    void write(uint32_t* c, uint32_t v) const { *c = v; }
    void fillWords(uint32_t* a, size_t n, uint32_t v) const { std::fill(a, a + n, v); }
    void zeroFloats(float* a, size_t n) const { std::fill(a, a + n, 0.f); }
    // a[0..n) -> exclusive prefix sums, a[n] = total (a device scan on a GPU).
    void exclusiveScan(uint32_t* a, uint32_t n) const {
        uint32_t s = 0;
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t x = a[i];
            a[i] = s;
            s += x;
        }
        a[n] = s;
    }

    // Host views of back-end arrays (no copy here; the CUDA back end downloads into `scratch`).
    template <class T>
    const T* hostView(const Buffer<T>& b, size_t, std::vector<T>&) const {
        return b.data();
    }
    // Back-end views of host arrays (no copy here; the CUDA back end uploads into `b`).
    template <class T>
    const T* deviceView(Buffer<T>&, const T* host, size_t) const {
        return host;
    }
    PhotonSearchView deviceView(const PhotonSearch& search) { return search.view(); }

    // The film of the PT mappings: each pixel adds its paths of the frame in path order, as the reference
    // adds its iterations. Returns the NaN/Inf results dropped.
    void allocPtFilm(uint64_t pixels) { memory.push_back({"film (double)", pixels * 3 * 8}); }
    uint64_t addPaths(const PtFrame& f, const float* res, Film& film) const {
        const uint64_t pixels = f.numPixels, first = f.firstPath;
        std::atomic<uint64_t> dropped{0};
        parallelForChunks(
            int64_t(pixels),
            [&](int64_t b, int64_t e) {
                uint64_t local = 0;
                for (int64_t p = b; p < e; ++p)
                    for (uint64_t j = firstPathOfPixel(first, pixels, p); j < f.numPaths; j += pixels) {
                        bool d;
                        Vec3 r = finishedRadiance(Vec3(res[3 * j], res[3 * j + 1], res[3 * j + 2]), &d);
                        local += d;
                        film.sum[p * 3] += r.x;
                        film.sum[p * 3 + 1] += r.y;
                        film.sum[p * 3 + 2] += r.z;
                    }
                dropped += local;
            },
            256);
        return dropped.load();
    }
    // One iteration's image (width * height * 3 floats in back-end memory) added to the film.
    void addFrame(const float* frame, Film& film) const {
        for (size_t i = 0; i < film.sum.size(); ++i) film.sum[i] += frame[i];
    }
    void syncFilm(Film&) const {}  // the film is host memory
    void resetFilm() const {}
    void loadFilm(const Film&) const {}  // the film is host memory
    void synchronize() const {}

    const std::vector<LaunchRecord>& records() const { return records_; }
    void zeroRecords() { std::fill(records_.begin(), records_.end(), LaunchRecord{}); }
    std::vector<std::pair<std::string, uint64_t>> memory;

 private:
    std::vector<std::unique_ptr<std::vector<uint32_t>>> words_;
    std::vector<std::unique_ptr<std::vector<float>>> floats_;
    std::vector<LaunchRecord> records_;
};

}  // namespace rl
