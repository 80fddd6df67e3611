// Binned SAH builder of the binary tree that all three RTE layouts derive from.
// A B-KD tree is a binary BVH that keeps, per inner node, only the children's
// extents along the split axis (Woop et al. 2006), so one build serves the
// B-KD tree, the Node BVH and the Child BVH of thesis 3.3.3 alike, and Table 3.3
// compares layouts rather than builders.
#include <algorithm>
#include <stdexcept>

#include "rte/rte_accel.h"

namespace rl {
namespace {

float halfArea(const Vec3& lo, const Vec3& hi) {
    Vec3 e = vmax(hi - lo, Vec3(0.f));
    return e.x * e.y + e.y * e.z + e.z * e.x;
}

struct Builder {
    const RteBuildOptions& opt;
    std::vector<Vec3> triLo, triHi, centroid;
    const std::vector<uint8_t>& alone;  // per item: must be a leaf of its own (an instance)
    std::vector<uint32_t>& ids;
    RteTree& tree;

    void makeLeaf(uint32_t node, uint32_t begin, uint32_t end) {
        RteBuildNode& n = tree.nodes[node];
        n.leaf = true, n.first = begin, n.count = end - begin;
    }

    // Builds ids[begin, end) into node `node` (already pushed).
    void build(uint32_t node, uint32_t begin, uint32_t end, int depth) {
        tree.depth = std::max(tree.depth, depth + 1);
        Vec3 lo(kInfinity), hi(-kInfinity), clo(kInfinity), chi(-kInfinity);
        for (uint32_t i = begin; i < end; ++i) {
            uint32_t t = ids[i];
            lo = vmin(lo, triLo[t]), hi = vmax(hi, triHi[t]);
            clo = vmin(clo, centroid[t]), chi = vmax(chi, centroid[t]);
        }
        tree.nodes[node].lo = lo, tree.nodes[node].hi = hi;
        uint32_t n = end - begin;
        bool mayLeaf = n == 1;
        if (!mayLeaf) {
            mayLeaf = true;
            for (uint32_t i = begin; i < end && mayLeaf; ++i) mayLeaf = !alone[ids[i]];
        }
        const int maxDepth = std::min(opt.maxDepth, kRteMaxDepth);
        if (mayLeaf && (n <= uint32_t(opt.maxLeafSize) || depth + 1 >= maxDepth)) {
            return makeLeaf(node, begin, end);
        }
        if (depth + 1 >= maxDepth) throw std::length_error("RTE tree deeper than RteBuildOptions::maxDepth");

        const int kb = opt.bins;
        float bestCost = kInfinity;
        int bestAxis = -1, bestBin = 0;
        std::vector<Vec3> bLo(kb), bHi(kb), rLo(kb), rHi(kb);
        std::vector<uint32_t> bCount(kb);
        for (int a = 0; a < 3; ++a) {
            float ext = chi[a] - clo[a];
            if (!(ext > 0.f)) continue;
            std::fill(bLo.begin(), bLo.end(), Vec3(kInfinity));
            std::fill(bHi.begin(), bHi.end(), Vec3(-kInfinity));
            std::fill(bCount.begin(), bCount.end(), 0u);
            float scale = float(kb) / ext;
            for (uint32_t i = begin; i < end; ++i) {
                uint32_t t = ids[i];
                int b = std::min(kb - 1, int((centroid[t][a] - clo[a]) * scale));
                ++bCount[b], bLo[b] = vmin(bLo[b], triLo[t]), bHi[b] = vmax(bHi[b], triHi[t]);
            }
            // Right-to-left sweep for the right side's areas, then left-to-right for the cost.
            Vec3 l(kInfinity), h(-kInfinity);
            std::vector<float> rArea(kb);
            std::vector<uint32_t> rCount(kb);
            uint32_t c = 0;
            for (int b = kb - 1; b > 0; --b) {
                l = vmin(l, bLo[b]), h = vmax(h, bHi[b]), c += bCount[b];
                rArea[b] = halfArea(l, h), rCount[b] = c;
            }
            l = Vec3(kInfinity), h = Vec3(-kInfinity), c = 0;
            for (int b = 0; b + 1 < kb; ++b) {
                l = vmin(l, bLo[b]), h = vmax(h, bHi[b]), c += bCount[b];
                if (c == 0 || rCount[b + 1] == 0) continue;
                float cost = halfArea(l, h) * float(c) + rArea[b + 1] * float(rCount[b + 1]);
                if (cost < bestCost) bestCost = cost, bestAxis = a, bestBin = b;
            }
        }
        float area = halfArea(lo, hi);
        bool sahLeaf = bestAxis >= 0 && opt.traversalCost + bestCost / std::max(area, 1e-30f) >= float(n);
        if ((bestAxis < 0 || sahLeaf) && mayLeaf && n <= uint32_t(opt.maxSahLeafSize)) {
            return makeLeaf(node, begin, end);
        }
        uint32_t mid;
        int axis;
        if (bestAxis >= 0) {
            axis = bestAxis;
            float scale = float(kb) / (chi[axis] - clo[axis]);
            auto it = std::partition(ids.begin() + begin, ids.begin() + end, [&](uint32_t t) {
                return std::min(kb - 1, int((centroid[t][axis] - clo[axis]) * scale)) <= bestBin;
            });
            mid = uint32_t(it - ids.begin());
        } else {
            // Coincident centroids: an index split still terminates.
            Vec3 e = hi - lo;
            axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
            mid = begin + n / 2;
        }
        uint32_t left = uint32_t(tree.nodes.size());
        tree.nodes.emplace_back();
        uint32_t right = uint32_t(tree.nodes.size());
        tree.nodes.emplace_back();
        tree.nodes[node].axis = axis, tree.nodes[node].left = left, tree.nodes[node].right = right;
        build(left, begin, mid, depth + 1);
        build(right, mid, end, depth + 1);
    }
};

}  // namespace

RteTree buildRteTreeFromBoxes(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi,
                              const std::vector<uint8_t>& alone, const RteBuildOptions& options) {
    uint32_t count = uint32_t(lo.size());
    RteTree tree;
    tree.triOrder.resize(count);
    for (uint32_t i = 0; i < count; ++i) tree.triOrder[i] = i;
    Builder b{options, lo, hi, std::vector<Vec3>(count), alone, tree.triOrder, tree};
    for (uint32_t i = 0; i < count; ++i) b.centroid[i] = (lo[i] + hi[i]) * 0.5f;
    tree.nodes.emplace_back();
    if (count == 0) {
        tree.nodes[0].lo = tree.nodes[0].hi = Vec3(0.f);
        tree.nodes[0].leaf = true;
        tree.depth = 1;
        return tree;
    }
    b.build(0, 0, count, 0);
    return tree;
}

RteTree buildRteTree(const SceneView& scene, const RteBuildOptions& options) {
    if (scene.numSpheres != 0) throw std::invalid_argument("RTE structures hold triangles only");
    std::vector<Vec3> lo(scene.numTriangles), hi(scene.numTriangles);
    for (uint32_t i = 0; i < scene.numTriangles; ++i) {
        Vec3 p0 = scene.positions[scene.indices[3 * i]], p1 = scene.positions[scene.indices[3 * i + 1]];
        Vec3 p2 = scene.positions[scene.indices[3 * i + 2]];
        lo[i] = vmin(p0, vmin(p1, p2)), hi[i] = vmax(p0, vmax(p1, p2));
    }
    return buildRteTreeFromBoxes(lo, hi, std::vector<uint8_t>(scene.numTriangles, 0), options);
}

const char* rteAccelName(RteAccelKind kind) {
    switch (kind) {
        case RteAccelKind::BKd:
            return "bkd";
        case RteAccelKind::NodeBvh:
            return "node-bvh";
        case RteAccelKind::ChildBvh:
            return "child-bvh";
    }
    return "?";
}

}  // namespace rl
