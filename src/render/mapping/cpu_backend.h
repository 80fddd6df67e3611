// The CPU back end of the mappings: a warp is 32 consecutive lanes run in lock
// step by one TBB task (CpuWarp), a launch is a parallelFor over warps, device
// memory is host memory (allocations listed for the memory table, thesis Table 4.2).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/parallel.h"
#include "render/mapping/simt.h"

namespace rl {

class CpuMappingBackend {
 public:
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
        const int64_t warps = (int64_t(lanes) + kWarpSize - 1) / kWarpSize;
        parallelFor(
            warps,
            [&](int64_t wi) {
                CpuWarp w{uint32_t(wi) * kWarpSize, lanes};
                k.run(w, tracer);
            },
            1);
    }
    // A launch has returned before these run (parallelFor joins), so plain accesses see every atomic.
    uint32_t read(const uint32_t* c) const { return *c; }
    void write(uint32_t* c, uint32_t v) const { *c = v; }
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

    const std::vector<LaunchRecord>& records() const { return records_; }
    std::vector<std::pair<std::string, uint64_t>> memory;

 private:
    std::vector<std::unique_ptr<std::vector<uint32_t>>> words_;
    std::vector<std::unique_ptr<std::vector<float>>> floats_;
    std::vector<LaunchRecord> records_;
};

}  // namespace rl
