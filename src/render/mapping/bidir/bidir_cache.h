// The host step between the light and camera passes of the bidirectional
// mappings (bidir_runner.h, both back ends; no TBB, so nvcc can include it).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/bidir/bidir_params.h"
#include "render/bidir/vcm_common.h"
#include "render/photon/photon_search.h"

namespace rl::bidirmap {

// What the light pass left in back-end memory, seen from the host: path i's `pathVertices[2 i]` vertices start
// at staged[pathVertices[2 i + 1]] (the lanes appended them in any order), `produced` in all.
struct StagedLightPass {
    const LightVertex* staged = nullptr;
    const uint32_t* pathVertices = nullptr;
    uint32_t paths = 0;
    uint64_t produced = 0;
    uint32_t iteration = 0;
};

// How the photon search over the cache is built (--photon-grid, --photon-query).
struct PhotonSearchChoice {
    PhotonGridType grid = PhotonGridType::Full;
    PhotonQueryMode query = PhotonQueryMode::While;
};

// The light-vertex cache in path order, on the host (both back ends): the staged vertices copied in path
// order, at most `capacity` of them (0: all; thesis LVC-BPT: the cache grows by kCacheHeadroom after an
// overflow); then the photon search over them when the iteration merges. Returns the vertices stored.
struct PathOrderedCache {
    std::vector<LightVertex> cache;
    std::vector<Vec3> positions;
    std::vector<uint32_t> arrival, pathStart;

    uint64_t build(const StagedLightPass& in, uint64_t& capacity, const VcmParams& p, PhotonSearchChoice choice,
                   PhotonSearch& search, BidirIterationStats& is) {
        const uint64_t stored = capacity ? std::min(in.produced, capacity) : in.produced;
        is.cacheCapacity = capacity;
        is.lightVertices = stored;
        is.droppedVertices = in.produced - stored;
        cache.resize(stored);
        positions.resize(stored);
        arrival.resize(stored);
        pathStart.resize(size_t(in.paths) + 1);
        uint64_t o = 0;  // path i's first vertex in path order
        for (uint32_t i = 0; i < in.paths; ++i) {
            pathStart[i] = uint32_t(std::min(o, stored));
            for (uint32_t k = 0; k < in.pathVertices[2 * i] && o + k < stored; ++k) {
                cache[o + k] = in.staged[in.pathVertices[2 * i + 1] + k];
                positions[o + k] = cache[o + k].position;
                arrival[o + k] = cache[o + k].pathLength;
            }
            o += in.pathVertices[2 * i];
        }
        pathStart[in.paths] = uint32_t(stored);
        if (is.droppedVertices) capacity = lightCacheCapacity(double(in.produced), sizeof(LightVertex), true);
        search.setArrivalKeys(arrival.data());
        if (p.useVM)
            search.build(choice.grid, choice.query, positions.data(), uint32_t(stored), p.radius, p.seed, in.iteration);
        is.lightVertexBytes = stored * sizeof(LightVertex);
        is.photonBytes = p.useVM ? stored * sizeof(Vec3) : 0;
        is.gridBytes = p.useVM ? search.stats().bytes : 0;
        return stored;
    }
};

}  // namespace rl::bidirmap
