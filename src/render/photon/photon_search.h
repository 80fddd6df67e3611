// Photon (light vertex) search structures for density estimation (thesis
// 2.4.2, 4.5.1-4.5.3): a point kd-tree, the Full Hash Grid (Algorithm 1), the
// Rectified Stochastic Hash Grid and the original stochastic hash grid. Built
// on the host (the stochastic grids also while photons are traced), queried by
// kernels through a plain view (host and device).
// docs/photon-search.md describes the structures, their memory and the bias
// of the original stochastic grid.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "render/photon/hash_grid.h"
#include "render/photon/kdtree.h"

namespace rl {

enum class PhotonGridType : uint32_t { Full, StochasticRectified, StochasticOriginal, KdTree };
enum class PhotonQueryMode : uint32_t { Naive, While };

// The grids that keep one photon per cell: filled while photons are traced, not built afterwards.
inline bool isStochastic(PhotonGridType t) {
    return t == PhotonGridType::StochasticRectified || t == PhotonGridType::StochasticOriginal;
}

struct PhotonSearchStats {
    uint64_t bytes = 0;          // the structure the queries read (build scratch excluded)
    uint32_t cells = 0;          // grids: table size; kd-trees: nodes
    uint32_t storedPhotons = 0;  // photons a query can return: stochastic grids keep one per occupied cell
    double buildSeconds = 0;
};

// Device-copyable view. query() calls visit(uint32_t photonIndex, float weight):
// kd-tree and full grid: every photon with |x - p| < radius, weight 1, once each;
// stochastic grids: per cell the one photon kept, when in range, weighted by
// the number of photons that fell in the cell (for the rectified grid an
// unbiased estimate of the cell's sum). Grids clamp radius to the build radius.
struct PhotonSearchView {
    PhotonGridType type = PhotonGridType::Full;
    PhotonQueryMode mode = PhotonQueryMode::While;  // grids only: the kd-tree has one query
    HashGridView grid;
    KdTreeView kd;

    template <class Visitor>
    RL_HD void query(const Vec3& p, float radius, const Vec3* photonPositions, Visitor&& visit) const {
        if (type == PhotonGridType::KdTree)
            kd.query(p, radius, photonPositions, visit);
        else if (mode == PhotonQueryMode::Naive)
            grid.queryNaive(p, radius, photonPositions, visit);
        else
            grid.queryWhile(p, radius, photonPositions, visit);
    }

    // The same view over copies of its arrays, e.g. in device memory: `copy`
    // is called as copy(const T* host, size_t count) for every non-empty array
    // and returns the copy's address (const T*). A grid filled during tracing
    // names its path starts itself (keys.pathStart, not copied).
    template <class Copy>
    PhotonSearchView relocated(Copy&& copy) const {
        PhotonSearchView v = *this;
        auto relocate = [&](auto*& ptr, size_t count) {
            if (ptr && count) ptr = copy(ptr, count);
        };
        relocate(v.grid.cells, grid.tableSize);
        relocate(v.grid.indices, grid.indexCount);
        relocate(v.grid.stochasticCells, grid.tableSize);  // a stochastic grid's keys.pathStart stays the caller's
        relocate(v.kd.heap, kd.build == KdTreeBuild::MedianSplit ? kd.nodeCount : 0);
        relocate(v.kd.nodes, kd.build == KdTreeBuild::SlidingMidpoint ? kd.nodeCount : 0);
        relocate(v.kd.leafIndices, kd.leafIndexCount);
        return v;
    }
};

class PhotonSearch {  // host
 public:
    // Builds over `count` photon positions for query radius `radius`: grid
    // cells have edge 2 * radius, so a query touches the 2x2x2 cells around p;
    // the table has the power of two >= count slots. Stochastic grids: the
    // photons are inserted one after the other in index order (the arrival
    // order; keys = indices), with the reservoir's random numbers keyed by
    // (seed, iteration, index); the original grid then keeps the highest index.
    // Photons with non-finite positions are skipped; radius <= 0 (or NaN) gives
    // empty grids. At most 2^30 photons.
    void build(PhotonGridType type, PhotonQueryMode mode, const Vec3* positions, uint32_t count, float radius,
               uint32_t seed, uint32_t iteration, KdTreeBuild kdBuild = KdTreeBuild::MedianSplit);
    // A stochastic grid filled while photons are traced (stochastic_grid.h): empties a grid of `tableSize`
    // host cells and returns the writer the light pass inserts with (keys vertex k of light path i as
    // i * perPath + k). finishStochastic then names the cache's path starts, which turn keys into photon
    // indices; the view is valid from then until the next build.
    StochasticGridWriter beginStochastic(PhotonGridType type, PhotonQueryMode mode, float radius, uint32_t tableSize,
                                         uint32_t seed, uint32_t iteration, uint32_t perPath);
    void finishStochastic(const uint32_t* pathStart) { view_.grid.keys.pathStart = pathStart; }
    PhotonSearchView view() const { return view_; }
    const PhotonSearchStats& stats() const { return stats_; }

 private:
    void buildGrid(const Vec3* positions, uint32_t count, float radius, uint32_t seed, uint32_t iteration);
    void buildKdTree(const Vec3* positions, uint32_t count, KdTreeBuild kdBuild);

    // Kept between builds so that per-iteration rebuilds reuse their memory.
    std::vector<uint32_t> cells_, indices_;            // read by queries
    std::vector<unsigned long long> stochasticCells_;  // read by queries
    std::vector<uint32_t> scratchSlots_;               // build only
    std::vector<KdNode> nodes_;
    PhotonSearchView view_;
    PhotonSearchStats stats_;
};

}  // namespace rl
