// The host step between the light and camera passes of the bidirectional
// mappings, shared by the CPU and CUDA runners (no TBB, so nvcc can include it).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/bidir/bidir_params.h"
#include "render/bidir/vcm_common.h"
#include "render/photon/photon_search.h"

namespace rl::bidirmap {

// The light-vertex cache in path order, on the host (both back ends): path i's staged vertices
// (appended anywhere by the lanes) are copied in path order, at most `capacity` of them (0: all,
// thesis LVC-BPT: the cache grows by 10 % after an overflow); then the photon search over them.
struct PathOrderedCache {
    std::vector<LightVertex> cache;
    std::vector<Vec3> positions;
    std::vector<uint32_t> arrival, pathStart;
};
inline uint64_t buildPathOrderedCache(const LightVertex* staged, const uint32_t* pathVertices, uint32_t paths,
                                      uint64_t produced, uint64_t& capacity, const VcmParams& p, uint32_t iteration,
                                      PhotonGridType gridType, PhotonQueryMode queryMode, PhotonSearch& grid,
                                      PathOrderedCache& out, BidirIterationStats& is) {
    const uint64_t stored = capacity ? std::min(produced, capacity) : produced;
    is.cacheCapacity = capacity;
    is.lightVertices = stored;
    is.droppedVertices = produced - stored;
    out.cache.resize(stored);
    out.positions.resize(stored);
    out.arrival.resize(stored);
    out.pathStart.resize(size_t(paths) + 1);
    uint64_t o = 0;  // path i's first vertex in path order
    for (uint32_t i = 0; i < paths; ++i) {
        out.pathStart[i] = uint32_t(std::min(o, stored));
        for (uint32_t k = 0; k < pathVertices[2 * i] && o + k < stored; ++k) {
            out.cache[o + k] = staged[pathVertices[2 * i + 1] + k];
            out.positions[o + k] = out.cache[o + k].position;
            out.arrival[o + k] = out.cache[o + k].pathLength;
        }
        o += pathVertices[2 * i];
    }
    out.pathStart[paths] = uint32_t(stored);
    if (is.droppedVertices) capacity = uint64_t(std::ceil(double(produced) * 1.1));
    grid.setArrivalKeys(out.arrival.data());
    if (p.useVM) grid.build(gridType, queryMode, out.positions.data(), uint32_t(stored), p.radius, p.seed, iteration);
    is.lightVertexBytes = stored * sizeof(LightVertex);
    is.photonBytes = p.useVM ? stored * sizeof(Vec3) : 0;
    is.gridBytes = p.useVM ? grid.stats().bytes : 0;
    return stored;
}

}  // namespace rl::bidirmap
