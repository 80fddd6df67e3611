// What every mapping runner records of its launches, on either back end B: per kernel the number of launches
// and a block of kMaxSteps LaunchRecords (one per step of a frame; later steps share the last record), and
// the paths in flight after each step, summed over the frames (SIMT statistics, mapping.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "render/mapping/simt.h"

namespace rl {

template <class B>
class LaunchLog {
 public:
    const std::vector<uint64_t>& launches() const { return launches_; }
    const std::vector<double>& liveAfterStep() const { return live_; }
    // Forgets the launches and queue lengths counted so far (after a warm-up; the back end zeroes the records).
    void resetCounts() {
        std::fill(launches_.begin(), launches_.end(), 0);
        live_.clear();
    }

 protected:
    explicit LaunchLog(B& b) : b_(b) {}
    void initLog(size_t kernels) {
        records_ = b_.allocRecords(kernels * kMaxSteps);
        launches_.assign(kernels, 0);
    }
    LaunchRecord* rec(uint32_t kernel, uint32_t step) const {
        return records_ + kernel * kMaxSteps + std::min(step, kMaxSteps - 1);
    }
    template <class K, class Tracer>
    void launch(uint32_t kernel, const K& k, uint32_t lanes, const Tracer& tracer) {
        ++launches_[kernel];
        b_.launch(k, lanes, tracer);
    }
    void noteLive(uint32_t step, double live) {
        if (live_.size() <= step) live_.resize(step + 1, 0.0);
        live_[step] += live;
    }

    B& b_;
    LaunchRecord* records_ = nullptr;
    std::vector<uint64_t> launches_;
    std::vector<double> live_;
};

}  // namespace rl
