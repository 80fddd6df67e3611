// Binned SAH builders of the binary trees the RTE layouts derive from.
// The Node and Child BVH use the classic SAH over the children's boxes. A B-KD
// tree (Woop et al. 2006) keeps, per inner node, only the children's extents
// along the split axis, so a child's region is its parent's region clipped on
// that one axis, not its tight box: the B-KD build prices a split by the area of
// those clipped regions, the space in which traversal really meets the ray.
// The unit traverses B-KD trees (thesis line 2456); both builders store tight
// node boxes, so either tree serializes as any layout.
#include <algorithm>
#include <stdexcept>

#include "rte/rte_accel.h"

namespace rl {
namespace {

float halfArea(const Vec3& lo, const Vec3& hi) {
    Vec3 e = vmax(hi - lo, Vec3(0.f));
    return e.x * e.y + e.y * e.z + e.z * e.x;
}

// The B-KD region of a child: the parent's region [rlo, rhi] clipped to [lo, hi] along `axis`.
void clipRegion(Vec3& rlo, Vec3& rhi, int axis, float lo, float hi) {
    rlo[axis] = std::max(rlo[axis], lo), rhi[axis] = std::min(rhi[axis], hi);
}
float clippedHalfArea(Vec3 rlo, Vec3 rhi, int axis, float lo, float hi) {
    clipRegion(rlo, rhi, axis, lo, hi);
    return halfArea(rlo, rhi);
}

struct Builder {
    const RteBuildOptions& opt;
    std::vector<Vec3> triLo, triHi, centroid;
    const std::vector<uint8_t>& alone;  // per item: must be a leaf of its own (an instance)
    std::vector<uint32_t>& ids;
    RteTree& tree;
    bool bkd = false;  // price splits by B-KD regions (Woop et al. 2006) instead of child boxes

    void makeLeaf(uint32_t node, uint32_t begin, uint32_t end) {
        RteBuildNode& n = tree.nodes[node];
        n.leaf = true, n.first = begin, n.count = end - begin;
    }

    // Builds ids[begin, end) into node `node` (already pushed); [rlo, rhi] is its B-KD region,
    // the parent's clipped on `axis` (-1 at the root: the root box) to the node's extent.
    void build(uint32_t node, uint32_t begin, uint32_t end, int depth, Vec3 rlo, Vec3 rhi, int parentAxis) {
        tree.depth = std::max(tree.depth, depth + 1);
        Vec3 lo(kInfinity), hi(-kInfinity), clo(kInfinity), chi(-kInfinity);
        for (uint32_t i = begin; i < end; ++i) {
            uint32_t t = ids[i];
            lo = vmin(lo, triLo[t]), hi = vmax(hi, triHi[t]);
            clo = vmin(clo, centroid[t]), chi = vmax(chi, centroid[t]);
        }
        tree.nodes[node].lo = lo, tree.nodes[node].hi = hi;
        if (parentAxis < 0)
            rlo = lo, rhi = hi;
        else
            clipRegion(rlo, rhi, parentAxis, lo[parentAxis], hi[parentAxis]);
        const int maxLeafSize = bkd ? opt.bkdMaxLeafSize : opt.maxLeafSize;
        const int maxSahLeafSize = bkd ? opt.bkdMaxSahLeafSize : opt.maxSahLeafSize;
        const float traversalCost = bkd ? opt.bkdTraversalCost : opt.traversalCost;
        uint32_t n = end - begin;
        bool mayLeaf = n == 1;
        if (!mayLeaf) {
            mayLeaf = true;
            for (uint32_t i = begin; i < end && mayLeaf; ++i) mayLeaf = !alone[ids[i]];
        }
        const int maxDepth = std::min(opt.maxDepth, kRteMaxDepth);
        if (mayLeaf && (n <= uint32_t(std::max(maxLeafSize, 1)) || depth + 1 >= maxDepth)) {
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
            // B-KD: the child's region is this node's clipped to the child's extent along a.
            auto area = [&](const Vec3& l, const Vec3& h) {
                return bkd ? clippedHalfArea(rlo, rhi, a, l[a], h[a]) : halfArea(l, h);
            };
            for (int b = kb - 1; b > 0; --b) {
                l = vmin(l, bLo[b]), h = vmax(h, bHi[b]), c += bCount[b];
                rArea[b] = area(l, h), rCount[b] = c;
            }
            l = Vec3(kInfinity), h = Vec3(-kInfinity), c = 0;
            for (int b = 0; b + 1 < kb; ++b) {
                l = vmin(l, bLo[b]), h = vmax(h, bHi[b]), c += bCount[b];
                if (c == 0 || rCount[b + 1] == 0) continue;
                float cost = area(l, h) * float(c) + rArea[b + 1] * float(rCount[b + 1]);
                if (cost < bestCost) bestCost = cost, bestAxis = a, bestBin = b;
            }
        }
        float area = bkd ? halfArea(rlo, rhi) : halfArea(lo, hi);
        bool sahLeaf = bestAxis >= 0 && traversalCost + bestCost / std::max(area, 1e-30f) >= float(n);
        if ((bestAxis < 0 || sahLeaf) && mayLeaf && n <= uint32_t(maxSahLeafSize)) {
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
        build(left, begin, mid, depth + 1, rlo, rhi, axis);
        build(right, mid, end, depth + 1, rlo, rhi, axis);
    }
};

// Adds the B-KD cost of node n with region [rlo, rhi] and its subtree to `sum`.
void bkdCost(const RteTree& t, uint32_t n, Vec3 rlo, Vec3 rhi, float traversalCost, double& sum) {
    const RteBuildNode& b = t.nodes[n];
    if (b.leaf) {
        sum += double(b.count) * halfArea(rlo, rhi);
        return;
    }
    sum += double(traversalCost) * halfArea(rlo, rhi);
    for (uint32_t c : {b.left, b.right}) {
        Vec3 lo = rlo, hi = rhi;
        clipRegion(lo, hi, b.axis, t.nodes[c].lo[b.axis], t.nodes[c].hi[b.axis]);
        bkdCost(t, c, lo, hi, traversalCost, sum);
    }
}

RteTree buildFromBoxes(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi, const std::vector<uint8_t>& alone,
                       const RteBuildOptions& options, bool bkd) {
    uint32_t count = uint32_t(lo.size());
    RteTree tree;
    tree.triOrder.resize(count);
    for (uint32_t i = 0; i < count; ++i) tree.triOrder[i] = i;
    Builder b{options, lo, hi, std::vector<Vec3>(count), alone, tree.triOrder, tree, bkd};
    for (uint32_t i = 0; i < count; ++i) b.centroid[i] = (lo[i] + hi[i]) * 0.5f;
    tree.nodes.emplace_back();
    if (count == 0) {
        tree.nodes[0].lo = tree.nodes[0].hi = Vec3(0.f);
        tree.nodes[0].leaf = true;
        tree.depth = 1;
        return tree;
    }
    b.build(0, 0, count, 0, Vec3(0.f), Vec3(0.f), -1);
    return tree;
}

RteTree buildFromScene(const SceneView& scene, const RteBuildOptions& options, bool bkd) {
    if (scene.numSpheres != 0) throw std::invalid_argument("RTE structures hold triangles only");
    std::vector<Vec3> lo(scene.numTriangles), hi(scene.numTriangles);
    for (uint32_t i = 0; i < scene.numTriangles; ++i) {
        Vec3 p0 = scene.positions[scene.indices[3 * i]], p1 = scene.positions[scene.indices[3 * i + 1]];
        Vec3 p2 = scene.positions[scene.indices[3 * i + 2]];
        lo[i] = vmin(p0, vmin(p1, p2)), hi[i] = vmax(p0, vmax(p1, p2));
    }
    return buildFromBoxes(lo, hi, std::vector<uint8_t>(scene.numTriangles, 0), options, bkd);
}

}  // namespace

RteTree buildRteTreeFromBoxes(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi,
                              const std::vector<uint8_t>& alone, const RteBuildOptions& options) {
    return buildFromBoxes(lo, hi, alone, options, false);
}
RteTree buildRteBkdTreeFromBoxes(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi,
                                 const std::vector<uint8_t>& alone, const RteBuildOptions& options) {
    return buildFromBoxes(lo, hi, alone, options, true);
}
RteTree buildRteTree(const SceneView& scene, const RteBuildOptions& options) {
    return buildFromScene(scene, options, false);
}
RteTree buildRteBkdTree(const SceneView& scene, const RteBuildOptions& options) {
    return buildFromScene(scene, options, true);
}
RteTree buildRteTreeFor(const SceneView& scene, RteAccelKind kind, const RteBuildOptions& options) {
    bool bkd = kind == RteAccelKind::BKd && options.bkdBuilder == RteBkdBuilder::Sah;
    return buildFromScene(scene, options, bkd);
}

double rteBkdSahCost(const RteTree& tree, float traversalCost) {
    if (tree.nodes.empty()) return 0.0;
    const RteBuildNode& root = tree.nodes[0];
    double sum = 0.0;
    bkdCost(tree, 0, root.lo, root.hi, traversalCost, sum);
    return sum / std::max(double(halfArea(root.lo, root.hi)), 1e-30);
}

const char* rteBkdBuilderName(RteBkdBuilder builder) { return builder == RteBkdBuilder::Sah ? "sah" : "bvh"; }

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
