// Mappings of an algorithm onto wide-SIMD hardware (thesis chapter 4): their
// settings and the SIMT statistics every back end reports for them (the names
// and which algorithm each maps are the catalog's, render/catalog.h).
// Host-only header (no kernel code): docs/mappings.md.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "render/catalog.h"
#include "render/mapping/simt.h"
#include "render/mapping/simt_target.h"

namespace rl {

struct MappingConfig {
    Mapping id = Mapping::None;  // None: no mapping (the reference renderer)
    uint32_t kernels = 0;        // regeneration-mk: 1, 2 or 3; streaming-mk: 1 to 4 (0: 3, the thesis's pseudo-code)
    uint64_t pathsPerFrame = 0;  // 0: one path per pixel
    uint32_t poolSize = 0;       // 0: the back end's resident lanes, at most a quarter of a frame (lanePool)
};

// The thesis runs its pooled mappings with many more paths per frame than threads in the pool (10^6 and
// more paths, lines 3824-3851 and 4217, on GPUs of some 10^4 resident threads): that is what regeneration
// and streaming are for. A default pool therefore holds at most 1 / kPathsPerDefaultLane of a frame's paths
// (in whole warps), so that every lane takes new work several times a frame, even on small images.
constexpr uint32_t kPathsPerDefaultLane = 4;

// SIMT counters of one kernel, summed over its launches (perStep: by launch
// index within the frame for multi-kernel mappings, by warp loop iteration for single-kernel ones).
struct KernelStats {
    std::string name;
    uint64_t launches = 0;
    LaunchRecord total{};
    std::vector<LaunchRecord> perStep;
    // Active lanes / 32 over the warps that executed (had an active lane).
    static double utilization(const LaunchRecord& r) {
        return r.activeWarps ? double(r.activeLanes) / (double(kWarpSize) * double(r.activeWarps)) : 0.0;
    }
    // Active lanes / lanes launched (idle warps included).
    static double occupancy(const LaunchRecord& r) {
        return r.launchedLanes ? double(r.activeLanes) / double(r.launchedLanes) : 0.0;
    }
};

struct MappingStats {
    std::string mapping;
    uint32_t kernelCount = 0;
    uint64_t pathsPerFrame = 0, poolSize = 0, frames = 0;  // poolSize: the lanes launched
    std::vector<KernelStats> kernels;
    std::vector<std::pair<std::string, uint64_t>> memory;  // allocations (thesis Table 4.2)
    uint64_t memoryBytes = 0;
    std::vector<double> liveAfterStep;  // paths in flight after each extend launch, summed over frames
    // streaming-bpt: at each connection stage, terminated pairs / pool and whether no sub-path was live.
    std::vector<std::pair<double, bool>> connectionStages;
    bool empty() const { return mapping.empty(); }
};

// The resolved settings of a PT mapping for an image of `pixels` pixels (throws on bad values); defaultPool:
// the pool without --pool-size (lanePool).
MappingConfig resolvePtMapping(const MappingConfig& c, uint64_t pixels, uint32_t defaultPool = kDefaultPoolSize);

// What a mapping may allocate in per-lane memory (path state, per-lane vertex stores, scratch).
constexpr double kLaneMemoryBudgetBytes = 2.0 * (1u << 30);
// What a PT mapping may allocate per path of a frame (path results; naive-mk's path state and shadow rays):
// checked by resolvePtMapping before anything is allocated.
constexpr double kFrameMemoryBudgetBytes = 4.0 * (1u << 30);

// The lanes of a pooled mapping, the one rule for all of them: --pool-size (default `defaultPool`: the lanes
// of the mapping's persistent kernel resident on the device, B::residentLanes; kDefaultPoolSize on the CPU,
// and at most paths / kPathsPerDefaultLane), at most `paths` (a frame's) rounded up to whole warps. The
// default shrinks, in whole warps, until bytesPerLane x lanes fits kLaneMemoryBudgetBytes (the estimate does
// not depend on the pool); a --pool-size that does not fit, or a lane that alone does not, is an error naming
// the options to change. `what` says what a lane holds. Warns (degenerateMappingWarning) when the pool holds
// every path of the frame.
uint32_t lanePool(const MappingConfig& c, uint64_t paths, double bytesPerLane, const std::string& what,
                  uint32_t defaultPool = kDefaultPoolSize);

// The warning for a pool of `pool` lanes or slots over frames of `paths` paths when no lane can take a second
// path, so that a mapping's schedule degenerates into another's (regeneration-mk into naive-mk, ...); empty
// when the schedule is intact or the mapping has no pool to regenerate (naive-mk, naive-sk, naive-bpt).
std::string degenerateMappingWarning(Mapping id, uint64_t pool, uint64_t paths);

// Human-readable SIMT table (one line per kernel, then memory).
std::string formatMappingStats(const MappingStats& s);

}  // namespace rl
