// The CUDA warp of the SIMT model (render/mapping/simt.h): one thread is one
// lane (kLanes = 1); votes, warp-aggregated atomics and the statistics'
// reductions are warp intrinsics. Launches cover whole warps, and every lane
// of a launched warp runs the kernel (invalid lanes vote false), so the
// full-mask intrinsics are safe.
#pragma once

#include <cuda_runtime.h>

#include "render/mapping/simt.h"

namespace rl {

struct GpuWarp {
    static constexpr int kLanes = 1;
    uint32_t i = 0, count = 0;  // this lane's index; lanes launched

    RL_HD uint32_t index(int) const { return i; }
    RL_HD bool valid(int) const { return i < count; }
    RL_HD static uint32_t bit(int) {
#if defined(__CUDA_ARCH__)
        return 1u << (threadIdx.x & 31u);
#else
        return 1u;
#endif
    }
    RL_HD static uint32_t ballot(const bool* pred) {
#if defined(__CUDA_ARCH__)
        return __ballot_sync(0xffffffffu, pred[0]);
#else
        return pred[0] ? 1u : 0u;
#endif
    }
    // One atomicAdd by lane 0 for the warp's total n, the old value broadcast to all lanes.
    RL_HD static uint32_t fetchAdd(uint32_t* counter, uint32_t n) {
#if defined(__CUDA_ARCH__)
        uint32_t base = 0;
        if ((threadIdx.x & 31u) == 0 && n) base = atomicAdd(counter, n);
        return __shfl_sync(0xffffffffu, base, 0);
#else
        return n ? atomicFetchAdd(counter, n) : 0u;
#endif
    }
    // Warp sums by __reduce_add_sync (sm_80+), one atomic per counter by lane 0. Warps past the
    // launch's lanes (the block's tail) are not counted, as the CPU launches none.
    RL_HD void record(LaunchRecord* r, uint32_t activeMask, const LaneTraffic* t) const {
#if defined(__CUDA_ARCH__)
        const uint32_t loaded = __reduce_add_sync(0xffffffffu, t[0].loaded);
        const uint32_t stored = __reduce_add_sync(0xffffffffu, t[0].stored);
        const uint32_t rays = __reduce_add_sync(0xffffffffu, t[0].rays);
        const uint32_t shadowRays = __reduce_add_sync(0xffffffffu, t[0].shadowRays);
        if ((threadIdx.x & 31u) != 0 || (i & ~31u) >= count) return;
        LaneTraffic sum;
        sum.loaded = loaded;
        sum.stored = stored;
        sum.rays = rays;
        sum.shadowRays = shadowRays;
        CpuWarp::addRecord(r, activeMask, sum);
#else
        (void)r, (void)activeMask, (void)t;
#endif
    }
};

}  // namespace rl
