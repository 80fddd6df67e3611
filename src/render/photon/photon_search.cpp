// PhotonSearch: picks and builds one photon search structure and fills its view and statistics.
#include "render/photon/photon_search.h"

#include <chrono>

namespace rl {

void PhotonSearch::build(PhotonGridType type, PhotonQueryMode mode, const Vec3* positions, uint32_t count, float radius,
                         uint32_t seed, uint32_t iteration, KdTreeBuild kdBuild) {
    auto start = std::chrono::steady_clock::now();
    view_ = {};
    view_.type = type;
    view_.mode = mode;
    stats_ = {};
    if (type == PhotonGridType::KdTree)
        buildKdTree(positions, count, kdBuild);
    else
        buildGrid(positions, count, radius, seed, iteration);
    stats_.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void PhotonSearch::buildGrid(const Vec3* positions, uint32_t count, float radius, uint32_t seed, uint32_t iteration) {
    HashGridView& g = view_.grid;
    g.stochastic = view_.type != PhotonGridType::Full;
    // Finite cells; nothing is within radius 0, so such a grid stays empty.
    g.radius = radius > 0.f ? minf(radius, 1e30f) : 0.f;
    if (g.radius == 0.f || count == 0) return;
    g.cellSize = 2.f * g.radius;
    g.invCellSize = 1.f / g.cellSize;
    g.tableSize = 1;
    while (g.tableSize < count) g.tableSize *= 2;
    stats_.cells = g.tableSize;
    if (!g.stochastic) {
        g.indexCount = buildFullHashGrid(g, positions, count, cells_, indices_, scratchSlots_);
        stats_.storedPhotons = g.indexCount;
        stats_.bytes = 4ull * (uint64_t(g.tableSize) + g.indexCount);
        g.cells = cells_.data();
        g.indices = indices_.data();
    } else {
        // Index order is the arrival order; the same insert as a light pass's (stochastic_grid.h).
        StochasticGridWriter w = beginStochastic(view_.type, view_.mode, radius, g.tableSize, seed, iteration, 0);
        for (uint32_t i = 0; i < count; ++i) w.insert(positions[i], i);
        for (unsigned long long c : stochasticCells_) stats_.storedPhotons += stochasticCount(c) != 0;
    }
}

StochasticGridWriter PhotonSearch::beginStochastic(PhotonGridType type, PhotonQueryMode mode, float radius,
                                                   uint32_t tableSize, uint32_t seed, uint32_t iteration,
                                                   uint32_t perPath) {
    view_ = {};
    view_.type = type;
    view_.mode = mode;
    stats_ = {};
    stochasticCells_.assign(tableSize, 0ull);
    StochasticGridWriter w =
        stochasticGridWriter(stochasticCells_.data(), tableSize, radius, type == PhotonGridType::StochasticRectified,
                             seed, iteration, perPath);
    view_.grid = stochasticGridView(w, radius, nullptr);
    if (w.active()) {
        stats_.cells = tableSize;
        stats_.bytes = 8ull * tableSize;  // count and kept key per cell
    }
    return w;
}

void PhotonSearch::buildKdTree(const Vec3* positions, uint32_t count, KdTreeBuild kdBuild) {
    KdTreeView& kd = view_.kd;
    kd.build = kdBuild;
    indices_.clear();
    for (uint32_t i = 0; i < count; ++i)
        if (isFiniteVec(positions[i])) indices_.push_back(i);
    stats_.storedPhotons = uint32_t(indices_.size());
    if (kdBuild == KdTreeBuild::MedianSplit) {
        buildMedianKdTree(positions, indices_, cells_);
        kd.nodeCount = uint32_t(cells_.size());
        kd.heap = cells_.data();
        stats_.bytes = 4ull * kd.nodeCount;
    } else {
        buildSlidingMidpointKdTree(positions, indices_, nodes_);
        kd.nodeCount = uint32_t(nodes_.size());
        kd.leafIndexCount = uint32_t(indices_.size());
        kd.nodes = nodes_.data();
        kd.leafIndices = indices_.data();
        stats_.bytes = 8ull * kd.nodeCount + 4ull * kd.leafIndexCount;
    }
    stats_.cells = kd.nodeCount;
}

}  // namespace rl
