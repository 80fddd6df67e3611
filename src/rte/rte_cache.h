// A read-only set-associative cache with LRU replacement, as the RTE's L1s
// and L2 (thesis line 2470, 2537). Each line remembers the cycle its data
// arrives, which models the miss-status registers: an access to a line still
// being fetched is a merged miss and waits for that fetch, no new request.
#pragma once

#include <cstdint>
#include <vector>

#include "rte/rte_config.h"
#include "rte/rte_unit.h"

namespace rl {

class RteCache {
public:
    explicit RteCache(const RteCacheConfig& c) : ways_(c.ways), lineBytes_(c.lineBytes) {
        lineShift_ = 0;
        while ((1u << lineShift_) < c.lineBytes) ++lineShift_;
        sets_ = c.sizeBytes / (c.ways * c.lineBytes);
        tags_.assign(size_t(sets_) * ways_, kEmpty);
        ready_.assign(tags_.size(), 0);
        used_.assign(tags_.size(), 0);
    }

    uint32_t lineBytes() const { return lineBytes_; }
    uint64_t lineOf(uint64_t addr) const { return addr >> lineShift_; }

    // Accesses the line holding `addr` at cycle `now`; returns the cycle its data is
    // available. `fill(lineAddress, now)` fetches a missing line from the level below
    // and returns its arrival cycle.
    template <class Fill>
    uint64_t access(uint64_t addr, uint64_t now, RteCacheStats& st, Fill&& fill) {
        uint64_t line = addr >> lineShift_;
        size_t base = size_t(line & (sets_ - 1)) * ways_;
        ++st.accesses;
        ++clock_;
        size_t victim = base;
        for (size_t w = base; w < base + ways_; ++w) {
            if (tags_[w] == line) {
                used_[w] = clock_;
                if (ready_[w] <= now) {
                    ++st.hits;
                    return now;
                }
                ++st.mergedMisses;
                return ready_[w];
            }
            if (used_[w] < used_[victim]) victim = w;  // empty ways have used_ 0: taken first
        }
        ++st.misses;
        st.bytesFetched += lineBytes_;
        tags_[victim] = line;
        used_[victim] = clock_;
        ready_[victim] = fill(line << lineShift_, now);
        return ready_[victim];
    }

private:
    static constexpr uint64_t kEmpty = ~uint64_t(0);
    uint32_t ways_, lineBytes_, lineShift_ = 0, sets_ = 1;
    uint64_t clock_ = 0;
    std::vector<uint64_t> tags_, ready_, used_;
};

}  // namespace rl
