// Host builds of the point kd-trees (thesis 2.4.2, Figure 2.17).
#include "render/photon/kdtree.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>

namespace rl {
namespace {

struct Bounds {
    Vec3 lo = Vec3(kInfinity), hi = Vec3(-kInfinity);
};

Bounds pointBounds(const Vec3* positions, const uint32_t* ids, uint32_t n) {
    Bounds b;
    for (uint32_t k = 0; k < n; ++k) {
        b.lo = vmin(b.lo, positions[ids[k]]);
        b.hi = vmax(b.hi, positions[ids[k]]);
    }
    return b;
}

int longestAxis(const Vec3& extent) {
    return extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
}

// Size of the left subtree of a complete binary tree with n nodes whose last
// level fills from the left: that keeps the heap of buildMedian gap-free.
uint32_t leftBalancedLeftSize(uint32_t n) {
    if (n <= 1) return 0;
    uint64_t full = 1;  // 2^floor(log2 n): nodes of the last level when it is full
    while (full * 2 <= n) full *= 2;
    uint64_t lastLevel = n - (full - 1);
    return uint32_t(full / 2 - 1 + std::min<uint64_t>(lastLevel, full / 2));
}

// Median split: the node's photons are partitioned along the longest axis of
// their bounds around the photon at the left-balanced position (the median
// when the subtree is full); that photon is stored in heap node `node`.
void buildMedian(const Vec3* positions, uint32_t* ids, uint32_t n, uint32_t node, uint32_t* heap) {
    if (n == 0) return;
    Bounds b = pointBounds(positions, ids, n);
    int axis = longestAxis(b.hi - b.lo);
    uint32_t left = leftBalancedLeftSize(n);
    std::nth_element(ids, ids + left, ids + n,
                     [&](uint32_t a, uint32_t c) { return positions[a][axis] < positions[c][axis]; });
    heap[node] = ids[left] | uint32_t(axis) << 30;
    auto buildLeft = [&] { buildMedian(positions, ids, left, 2 * node + 1, heap); };
    auto buildRight = [&] { buildMedian(positions, ids + left + 1, n - left - 1, 2 * node + 2, heap); };
    if (n > 16384) {
        tbb::parallel_invoke(buildLeft, buildRight);
    } else {
        buildLeft();
        buildRight();
    }
}

// Sliding midpoint over photons ids[begin, end) inside the cell [lo, hi].
// Serial: the depth-first node order depends on the left subtree's size.
struct SlidingBuilder {
    const Vec3* positions;
    uint32_t* ids;
    std::vector<KdNode>& nodes;

    void build(uint32_t begin, uint32_t end, Vec3 lo, Vec3 hi, uint32_t depth) {
        uint32_t me = uint32_t(nodes.size());
        nodes.push_back({});
        Bounds b = pointBounds(positions, ids + begin, end - begin);
        // The cell's longest side among the axes where the photons spread.
        int axis = -1;
        for (int a = 0; a < 3; ++a)
            if (b.hi[a] > b.lo[a] && (axis < 0 || hi[a] - lo[a] > hi[axis] - lo[axis])) axis = a;
        if (end - begin <= kKdLeafSize || depth >= kKdMaxDepth || axis < 0) {  // leaf (axis < 0: all coincide)
            nodes[me] = {begin, (end - begin) << 2 | 3u};
            return;
        }
        float cut = 0.5f * lo[axis] + 0.5f * hi[axis];
        auto coord = [&](uint32_t id) { return positions[id][axis]; };
        uint32_t* mid;
        if (cut <= b.lo[axis]) {  // slide up onto the lowest photons: they alone go left
            cut = b.lo[axis];
            mid = std::partition(ids + begin, ids + end, [&](uint32_t id) { return coord(id) <= cut; });
        } else {  // photons at or above the cut go right; slide down onto the highest if none is
            cut = std::min(cut, b.hi[axis]);
            mid = std::partition(ids + begin, ids + end, [&](uint32_t id) { return coord(id) < cut; });
        }
        uint32_t split = uint32_t(mid - ids);
        Vec3 leftHi = hi, rightLo = lo;
        leftHi[axis] = cut;
        rightLo[axis] = cut;
        build(begin, split, lo, leftHi, depth + 1);
        uint32_t word;
        memcpy(&word, &cut, sizeof word);
        nodes[me] = {word, uint32_t(nodes.size()) << 2 | uint32_t(axis)};
        build(split, end, rightLo, hi, depth + 1);
    }
};

}  // namespace

void buildMedianKdTree(const Vec3* positions, std::vector<uint32_t>& photons, std::vector<uint32_t>& heap) {
    heap.resize(photons.size());
    buildMedian(positions, photons.data(), uint32_t(photons.size()), 0, heap.data());
}

void buildSlidingMidpointKdTree(const Vec3* positions, std::vector<uint32_t>& photons, std::vector<KdNode>& nodes) {
    nodes.clear();
    if (photons.empty()) return;
    nodes.reserve(photons.size() / 2 + 1);
    Bounds b = pointBounds(positions, photons.data(), uint32_t(photons.size()));
    SlidingBuilder{positions, photons.data(), nodes}.build(0, uint32_t(photons.size()), b.lo, b.hi, 0);
}

}  // namespace rl
