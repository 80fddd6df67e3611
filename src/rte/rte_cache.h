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
        way_.assign(size_t(sets_) * ways_, Way{});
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
        Way* set = &way_[base];
        Way* victim = set;
        for (Way* w = set; w < set + ways_; ++w) {
            if (w->tag == line) {
                w->used = clock_;
                if (w->ready <= now) {
                    ++st.hits;
                    return now;
                }
                ++st.mergedMisses;
                return w->ready;
            }
            if (w->used < victim->used) victim = w;  // empty ways have used 0: taken first
        }
        ++st.misses;
        st.bytesFetched += lineBytes_;
        victim->tag = line, victim->used = clock_;
        victim->ready = fill(line << lineShift_, now);
        return victim->ready;
    }

 private:
    struct Way {  // one host cache line holds most of a set
        uint64_t tag = ~uint64_t(0), ready = 0, used = 0;
    };
    uint32_t ways_, lineBytes_, lineShift_ = 0, sets_ = 1;
    uint64_t clock_ = 0;
    std::vector<Way> way_;
};

}  // namespace rl
