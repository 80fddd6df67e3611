// The SIMT programming model the mappings are written in (thesis 4.2.1):
// a kernel is a functor called once per warp program instance, with a `Warp`
// that says which lanes it runs. On CUDA a thread is one lane (GpuWarp,
// src/gpu/mapping_warp.cuh: kLanes = 1, ballots by __ballot_sync); on the
// CPU one task runs all 32 lanes of a warp in lock step (CpuWarp: kLanes =
// 32, ballots by building the mask). The kernel source is the same: loops
// over `w.kLanes` lanes, warp-wide decisions through w.ballot / w.fetchAdd.
#pragma once

#include "core/common.h"

namespace rl {

constexpr uint32_t kWarpSize = 32;
constexpr uint32_t kNoPath = 0xffffffffu;  // an idle slot (no path assigned)

// The launch geometry of both back ends: a launch over `lanes` lanes runs whole blocks of kLaunchBlockSize
// threads (as CUDA must), so the last block can hold warps with no lane below `lanes` (its tail warps). The
// CPU back end runs those warps too, so a kernel that mishandles them (spins, takes work, counts) fails on
// the CPU as it would on the GPU.
constexpr uint32_t kLaunchBlockSize = 128;
static_assert(kLaunchBlockSize % kWarpSize == 0, "whole warps per block");
RL_HD constexpr uint64_t launchedBlocks(uint64_t lanes) { return (lanes + kLaunchBlockSize - 1) / kLaunchBlockSize; }
RL_HD constexpr uint64_t launchedWarps(uint64_t lanes) {
    return launchedBlocks(lanes) * (kLaunchBlockSize / kWarpSize);
}

RL_HD inline uint32_t popCount(uint32_t x) {
#if defined(__CUDA_ARCH__)
    return uint32_t(__popc(x));
#else
    return uint32_t(__builtin_popcount(x));
#endif
}

// Relaxed atomic add on plain memory (device memory on CUDA), returning the old value.
RL_HD inline uint32_t atomicFetchAdd(uint32_t* p, uint32_t v) {
#if defined(__CUDA_ARCH__)
    return atomicAdd(p, v);
#else
    return __atomic_fetch_add(p, v, __ATOMIC_RELAXED);
#endif
}
RL_HD inline void atomicAdd64(unsigned long long* p, unsigned long long v) {
#if defined(__CUDA_ARCH__)
    atomicAdd(p, v);
#else
    __atomic_fetch_add(p, v, __ATOMIC_RELAXED);
#endif
}

// SIMT counters of one kernel at one step (a launch of a multi-kernel mapping,
// a loop iteration of a single-kernel one), summed over launches and frames.
struct LaunchRecord {
    unsigned long long activeLanes;               // lanes that did the kernel's work
    unsigned long long activeWarps;               // warps with at least one such lane (the ones that execute)
    unsigned long long launchedLanes;             // lanes launched (whole warps)
    unsigned long long bytesLoaded, bytesStored;  // path state moved through global memory
    unsigned long long rays, shadowRays;
};

// Where a warp's counters go: records[kernel * kMaxSteps + min(step, kMaxSteps - 1)].
constexpr uint32_t kMaxSteps = 128;

// Per-lane byte counts of one warp program instance, reported once per warp.
struct LaneTraffic {
    uint32_t loaded = 0, stored = 0, rays = 0, shadowRays = 0;
};

// The CPU warp: 32 consecutive lanes (indices first .. first + 31) run in lock step by one task.
struct CpuWarp {
    static constexpr int kLanes = kWarpSize;
    uint32_t first = 0, count = 0;  // the warp's first lane index; lanes launched in total

    uint32_t index(int l) const { return first + uint32_t(l); }
    bool valid(int l) const { return first + uint32_t(l) < count; }
    static uint32_t bit(int l) { return 1u << l; }
    // Warp-wide vote: bit l set where pred[l].
    static uint32_t ballot(const bool* pred) {
        uint32_t m = 0;
        for (int l = 0; l < kLanes; ++l) m |= pred[l] ? 1u << l : 0u;
        return m;
    }
    // Warp-aggregated atomic: one fetch_add of n (the warp's total) for all lanes; every lane gets the base.
    RL_HD static uint32_t fetchAdd(uint32_t* counter, uint32_t n) { return n ? atomicFetchAdd(counter, n) : 0u; }
    // One atomic per counter and warp: the warp's active mask and its lanes' traffic. A block's tail warp
    // (no lane launched) records nothing, on both back ends.
    void record(LaunchRecord* r, uint32_t activeMask, const LaneTraffic* t) const {
        if (first >= count) return;
        LaneTraffic sum;
        for (int l = 0; l < kLanes; ++l) {
            sum.loaded += t[l].loaded;
            sum.stored += t[l].stored;
            sum.rays += t[l].rays;
            sum.shadowRays += t[l].shadowRays;
        }
        addRecord(r, activeMask, sum);
    }
    RL_HD static void addRecord(LaunchRecord* r, uint32_t activeMask, const LaneTraffic& sum) {
        uint32_t active = popCount(activeMask);
        atomicAdd64(&r->launchedLanes, kLanes);
        if (active) {
            atomicAdd64(&r->activeLanes, active);
            atomicAdd64(&r->activeWarps, 1);
        }
        if (sum.loaded) atomicAdd64(&r->bytesLoaded, sum.loaded);
        if (sum.stored) atomicAdd64(&r->bytesStored, sum.stored);
        if (sum.rays) atomicAdd64(&r->rays, sum.rays);
        if (sum.shadowRays) atomicAdd64(&r->shadowRays, sum.shadowRays);
    }
};

// Whether any lane of warp w was launched (false for a block's tail warps, which must take no work: a
// persistent warp without lanes would otherwise wait forever for work it cannot take, or take work it
// cannot report).
template <class W>
RL_HD bool warpHasLanes(const W& w) {
    bool valid[W::kLanes];
    for (int l = 0; l < W::kLanes; ++l) valid[l] = w.valid(l);
    return w.ballot(valid) != 0;
}

// Rank of lane l among the lanes set in mask (its target offset in a warp-aggregated compaction).
RL_HD inline uint32_t laneRank(uint32_t mask, uint32_t laneBit) { return popCount(mask & (laneBit - 1u)); }

}  // namespace rl
