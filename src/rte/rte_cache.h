// A read-only set-associative cache with LRU replacement, as the RTE's L1s
// and L2 (thesis line 2470, 2537). Each line remembers the cycle its data
// arrives, which models the miss-status registers: an access to a line still
// being fetched is a merged miss and waits for that fetch, no new request.
//
// Host-side layout: a set keeps its tags, LRU stamps and arrival cycles side by
// side (one 64-byte host line for 4 ways), and the 4-way lookup is a branch-free
// SSE compare, since the simulator does tens of lookups per simulated ray.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>
#if defined(__SSE4_1__)
#include <immintrin.h>
#endif

#include "rte/rte_config.h"
#include "rte/rte_unit.h"

namespace rl {

class RteCache {
 public:
    // `compact`: 4-way caches take the compact form (tests compare it with the general one).
    explicit RteCache(const RteCacheConfig& c, bool compact = true)
        : ways_(c.ways), lineBytes_(c.lineBytes), compact4_(compact && c.ways == 4) {
        lineShift_ = 0;
        while ((1u << lineShift_) < c.lineBytes) ++lineShift_;
        sets_ = c.sizeBytes / (c.ways * c.lineBytes);
        if (compact4_) {  // the thesis's caches: the compact form below
            tag4_.assign(size_t(sets_) * 4, kEmpty), order4_.assign(sets_, kOrder0), pending4_.assign(sets_, 0);
            ready4_.assign(size_t(sets_) * 4, 0);
            return;
        }
        stride_ = ways_ * 4;  // u32 words per set: tags, stamps, then arrival cycles (2 words each)
        words_.assign(size_t(sets_) * stride_, 0u);
        for (uint32_t s = 0; s < sets_; ++s) std::fill_n(&words_[size_t(s) * stride_], ways_, kEmpty);
    }

    uint32_t lineBytes() const { return lineBytes_; }
    // Tests: start the general form's LRU clock at `c`, to exercise its renumbering at the wrap.
    void startClockAt(uint32_t c) { clock_ = c; }

    // Accesses the line holding `addr` at cycle `now`; returns the cycle its data is
    // available. `fill(lineAddress, now)` fetches a missing line from the level below
    // and returns its arrival cycle.
    template <class Fill>
    uint64_t access(uint64_t addr, uint64_t now, RteCacheStats& st, Fill&& fill) {
        const uint32_t line = uint32_t(addr >> lineShift_);  // images are below 4 GiB (rte_accel.h)
        if (compact4_) return access4(line, now, st, fill);
        uint32_t* tag = &words_[size_t(line & (sets_ - 1)) * stride_];
        uint32_t* used = tag + ways_;
        uint64_t* ready = reinterpret_cast<uint64_t*>(used + ways_);
        ++st.accesses;
        if (++clock_ == ~0u) renumber();
        const int w = find(tag, line);
        if (w >= 0) {
            used[w] = clock_;
            if (ready[w] <= now) {
                ++st.hits;
                return now;
            }
            ++st.mergedMisses;
            return ready[w];
        }
        const int v = leastRecent(used);  // empty ways have stamp 0: taken first
        ++st.misses;
        st.bytesFetched += lineBytes_;
        tag[v] = line, used[v] = clock_;
        ready[v] = fill(uint64_t(line) << lineShift_, now);
        return ready[v];
    }

 private:
    static constexpr uint32_t kEmpty = ~0u;  // no line index reaches it
    uint32_t ways_, lineBytes_;
    bool compact4_;
    uint32_t lineShift_ = 0, sets_ = 1, stride_ = 4;
    uint32_t clock_ = 0;
    std::vector<uint32_t> words_;

    // 4 ways, 10 bytes a set where the lookup runs (2 KB per 128 sets, so that both L1s stay in
    // the host's L1): the tags, the LRU order as a permutation byte (2 bits a way, least recent
    // first; untouched ways keep their index order, as equal stamps of 0 break ties above), and
    // which ways are still being filled; arrival cycles are read only for those.
    static constexpr uint8_t kOrder0 = 0b11'10'01'00;  // ways 0, 1, 2, 3 from least to most recent
    std::vector<uint32_t> tag4_;
    std::vector<uint8_t> order4_, pending4_;
    std::vector<uint64_t> ready4_;

    // The permutation with way `w` moved to most recent, from a table (no branches).
    static constexpr uint8_t touchSlow(uint8_t order, uint32_t w) {
        uint32_t out = 0, k = 0;
        for (uint32_t i = 0; i < 4; ++i) {
            const uint32_t x = uint32_t(order) >> (2 * i) & 3u;
            if (x != w) out |= x << (2 * k++);
        }
        return uint8_t(out | w << 6);
    }
    struct TouchTable {
        uint8_t next[256][4] = {};
        constexpr TouchTable() {
            for (uint32_t o = 0; o < 256; ++o)
                for (uint32_t w = 0; w < 4; ++w) next[o][w] = touchSlow(uint8_t(o), w);
        }
    };
    static uint8_t touch(uint8_t order, uint32_t w) {
        static constexpr TouchTable kTable{};
        return kTable.next[order][w];
    }
    template <class Fill>
    uint64_t access4(uint32_t line, uint64_t now, RteCacheStats& st, Fill& fill) {
        const uint32_t set = line & (sets_ - 1);
        uint32_t* tag = &tag4_[size_t(set) * 4];
        ++st.accesses;
        const int w = find(tag, line);
        if (w >= 0) {
            order4_[set] = touch(order4_[set], uint32_t(w));
            if (pending4_[set] >> w & 1) {
                const uint64_t r = ready4_[size_t(set) * 4 + uint32_t(w)];
                if (r > now) {
                    ++st.mergedMisses;
                    return r;
                }
                pending4_[set] &= uint8_t(~(1u << w));
            }
            ++st.hits;
            return now;
        }
        const uint32_t v = order4_[set] & 3u;
        ++st.misses;
        st.bytesFetched += lineBytes_;
        tag[v] = line, order4_[set] = touch(order4_[set], v);
        const uint64_t r = fill(uint64_t(line) << lineShift_, now);
        ready4_[size_t(set) * 4 + v] = r;
        if (r > now)
            pending4_[set] |= uint8_t(1u << v);
        else
            pending4_[set] &= uint8_t(~(1u << v));
        return r;
    }

    int find(const uint32_t* tag, uint32_t line) const {
#if defined(__SSE4_1__)
        if (ways_ == 4) {
            const __m128i eq =
                _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(tag)), _mm_set1_epi32(int(line)));
            const int m = _mm_movemask_ps(_mm_castsi128_ps(eq));
            return m ? __builtin_ctz(unsigned(m)) : -1;
        }
#endif
        for (uint32_t w = 0; w < ways_; ++w)
            if (tag[w] == line) return int(w);
        return -1;
    }
    // The first way with the smallest stamp.
    int leastRecent(const uint32_t* used) const {
        uint32_t v = 0;
        for (uint32_t w = 1; w < ways_; ++w)
            if (used[w] < used[v]) v = w;
        return int(v);
    }
    // The LRU clock is about to wrap: renumber each set's stamps 1..ways in their order of use
    // (empty ways stay 0), so replacement continues exactly as with an unbounded clock.
    void renumber() {
        std::vector<uint32_t*> order;
        for (size_t b = 0; b < words_.size(); b += stride_) {
            uint32_t* used = &words_[b] + ways_;
            order.clear();
            for (uint32_t w = 0; w < ways_; ++w)
                if (used[w]) order.push_back(used + w);
            std::sort(order.begin(), order.end(), [](const uint32_t* x, const uint32_t* y) { return *x < *y; });
            for (uint32_t i = 0; i < order.size(); ++i) *order[i] = i + 1;
        }
        clock_ = ways_ + 1;
    }
};

}  // namespace rl
