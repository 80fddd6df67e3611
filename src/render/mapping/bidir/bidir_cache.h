// The step between the light and camera passes of the bidirectional mappings
// (bidir_runner.h, both back ends; no TBB, so nvcc can include it): the light
// vertex cache put in path order and the photon search over it, in back-end
// memory (ResidentCache: kernels, no host round trip) or, for the kd-tree, on
// the host (PathOrderedCache).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/bidir/bidir_params.h"
#include "render/bidir/vcm_common.h"
#include "render/photon/grid_build.h"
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
    uint32_t stochasticTable = 0;  // stochastic grids: the slots of the grid the light pass filled
};

// The light-vertex cache in path order, on the host (both back ends): the staged vertices copied in path
// order, at most `capacity` of them (0: all; thesis LVC-BPT: the cache grows by kCacheHeadroom after an
// overflow); then the photon search over them when the iteration merges, unless it is a stochastic grid (the
// light pass filled it while tracing; its keys name vertices through pathStart). Returns the vertices stored.
struct PathOrderedCache {
    std::vector<LightVertex> cache;
    std::vector<Vec3> positions;
    std::vector<uint32_t> pathStart;

    uint64_t build(const StagedLightPass& in, uint64_t& capacity, const VcmParams& p, PhotonSearchChoice choice,
                   PhotonSearch& search, BidirIterationStats& is) {
        const uint64_t stored = capacity ? std::min(in.produced, capacity) : in.produced;
        is.cacheCapacity = capacity;
        is.lightVertices = stored;
        is.droppedVertices = in.produced - stored;
        cache.resize(stored);
        positions.resize(stored);
        pathStart.resize(size_t(in.paths) + 1);
        uint64_t o = 0;  // path i's first vertex in path order
        for (uint32_t i = 0; i < in.paths; ++i) {
            pathStart[i] = uint32_t(std::min(o, stored));
            for (uint32_t k = 0; k < in.pathVertices[2 * i] && o + k < stored; ++k) {
                cache[o + k] = in.staged[in.pathVertices[2 * i + 1] + k];
                positions[o + k] = cache[o + k].position;
            }
            o += in.pathVertices[2 * i];
        }
        pathStart[in.paths] = uint32_t(stored);
        if (is.droppedVertices) capacity = lightCacheCapacity(double(in.produced), sizeof(LightVertex), true);
        const bool stochastic = isStochastic(choice.grid);
        if (p.useVM && !stochastic)
            search.build(choice.grid, choice.query, positions.data(), uint32_t(stored), p.radius, p.seed, in.iteration);
        is.lightVertexBytes = stored * sizeof(LightVertex);
        is.photonBytes = p.useVM ? stored * sizeof(Vec3) : 0;
        is.gridBytes = !p.useVM ? 0 : stochastic ? 8ull * choice.stochasticTable : search.stats().bytes;
        return stored;
    }
};

// Path-order compaction in back-end memory. pathStart[i] = path i's vertex count, then the back end's
// exclusive scan makes it path i's first entry in path order.
struct PathCountsKernel {
    const uint32_t* pathVertices;  // per path: count, offset into the staged vertices
    uint32_t* pathStart;
    uint32_t paths;

    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        for (int l = 0; l < W::kLanes; ++l)
            if (w.index(l) < paths) pathStart[w.index(l)] = pathVertices[2 * w.index(l)];
    }
};

// Path i's staged vertices copied to their path-order entries, at most `stored` in all (the capacity);
// its start then clamped to `stored`, as PathOrderedCache does (each path reads and writes only its own).
struct PathOrderKernel {
    const LightVertex* staged;
    const uint32_t* pathVertices;
    uint32_t* pathStart;
    LightVertex* cache;
    Vec3* positions;
    uint32_t paths, stored;

    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t i = w.index(l);
            if (i >= paths) continue;
            const uint32_t o = pathStart[i], n = pathVertices[2 * i], from = pathVertices[2 * i + 1];
            for (uint32_t k = 0; k < n && o + k < stored; ++k) {
                cache[o + k] = staged[from + k];
                positions[o + k] = staged[from + k].position;
            }
            pathStart[i] = o < stored ? o : stored;
        }
    }
};

// PathOrderedCache's result, built by kernels of back end B where the light pass left its output: the
// scan of the per-path counts, the path-order copy, and the full grid (count, scan, scatter, sort), so on
// CUDA nothing but two counters crosses to the host between the light and the camera pass. Stochastic
// grids were filled by the light pass; the kd-tree is PathOrderedCache's (host) build.
template <class B>
struct ResidentCache {
    typename B::template Buffer<LightVertex> cache;
    typename B::template Buffer<Vec3> positions;
    typename B::template Buffer<uint32_t> pathStart;
    ResidentFullGrid<B> grid;
    HashGridView fullGrid;  // valid until the next build; empty unless the iteration merges with a full grid

    template <class Tracer>
    uint64_t build(B& b, const Tracer& tracer, const LightVertex* staged, const uint32_t* pathVertices, uint32_t paths,
                   uint64_t produced, uint64_t& capacity, const VcmParams& p, PhotonSearchChoice choice,
                   BidirIterationStats& is) {
        const uint64_t stored = capacity ? std::min(produced, capacity) : produced;
        is.cacheCapacity = capacity;
        is.lightVertices = stored;
        is.droppedVertices = produced - stored;
        if (cache.size() < std::max<uint64_t>(stored, 1)) cache.allocate(size_t(std::max<uint64_t>(stored, 1)));
        if (positions.size() < cache.size()) positions.allocate(cache.size());
        if (pathStart.size() < size_t(paths) + 1) pathStart.allocate(size_t(paths) + 1);
        b.launch(PathCountsKernel{pathVertices, pathStart.data(), paths}, paths, tracer);
        b.exclusiveScan(pathStart.data(), paths);
        b.launch(PathOrderKernel{staged, pathVertices, pathStart.data(), cache.data(), positions.data(), paths,
                                 uint32_t(stored)},
                 paths, tracer);
        b.write(pathStart.data() + paths, uint32_t(stored));
        if (is.droppedVertices) capacity = lightCacheCapacity(double(produced), sizeof(LightVertex), true);
        fullGrid = {};
        if (p.useVM && choice.grid == PhotonGridType::Full)
            fullGrid = grid.build(b, tracer, positions.data(), uint32_t(stored), p.radius);
        is.lightVertexBytes = stored * sizeof(LightVertex);
        is.photonBytes = p.useVM ? stored * sizeof(Vec3) : 0;
        is.gridBytes = !p.useVM ? 0 : isStochastic(choice.grid) ? 8ull * choice.stochasticTable : grid.bytes(fullGrid);
        return stored;
    }
};

}  // namespace rl::bidirmap
