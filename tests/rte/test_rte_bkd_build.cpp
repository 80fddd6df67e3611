// The B-KD tree's own SAH builder (issue 12 item 3; Woop et al. 2006): every
// triangle in exactly one leaf, depth and treelet budgets respected, a lower
// B-KD region cost than the tree converted from the BVH (recomputed from the
// image), fewer triangles per ray reaching the geometry unit, every unit result
// matching Embree, and buildRteAccel choosing the builder RteBuildOptions names.
// (tests/rte/test_rte.cpp runs the image against Embree over random rays and its layout invariants.)
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../common/shared_scene.h"
#include "accel/embree_tracer.h"
#include "rte/rte_accel.h"
#include "rte/rte_ray_stream.h"
#include "rte/rte_traverse.h"
#include "rte/rte_unit.h"
#include "rte/rte_validate.h"

namespace rl {
namespace {

namespace nd = rte_node;

const char* const kSibenik = "sibenik/sibenik.obj";
const char* const kCornell = "cornell-box-mcguire/CornellBox-Original.obj";

float halfArea(const Vec3& lo, const Vec3& hi) {
    Vec3 e = vmax(hi - lo, Vec3(0.f));
    return e.x * e.y + e.y * e.z + e.z * e.x;
}

// The B-KD region cost read back from the image: each node's region is the header's root box
// clipped by the stored child intervals on the way down (the region traversal clips rays to).
double imageBkdCost(const RteAccel& a, float traversalCost) {
    const uint8_t* b = a.bytes.data();
    auto vec = [&](uint32_t addr) {
        return Vec3(rteLoadF32(b, addr), rteLoadF32(b, addr + 4), rteLoadF32(b, addr + 8));
    };
    struct Item {
        uint32_t node;
        Vec3 lo, hi;
    };
    const Vec3 rootLo = vec(rte_header::kRootMinOff), rootHi = vec(rte_header::kRootMaxOff);
    std::vector<Item> todo{{0, rootLo, rootHi}};
    double sum = 0.0;
    while (!todo.empty()) {
        Item it = todo.back();
        todo.pop_back();
        uint32_t addr = a.nodeAddress(it.node), info = rteLoadU32(b, addr), ref = rteLoadU32(b, addr + 4);
        uint32_t axis = info & 3u;
        if (axis == nd::kLeafAxis) {
            sum += double(info >> nd::kCountShift) * halfArea(it.lo, it.hi);
            continue;
        }
        sum += double(traversalCost) * halfArea(it.lo, it.hi);
        for (uint32_t c = 0; c < 2; ++c) {
            Item child{ref + c, it.lo, it.hi};
            uint32_t p = addr + nd::kPayloadOff + 8 * c;
            child.lo[axis] = std::max(child.lo[axis], rteLoadF32(b, p));
            child.hi[axis] = std::min(child.hi[axis], rteLoadF32(b, p + 4));
            todo.push_back(child);
        }
    }
    return sum / halfArea(rootLo, rootHi);
}

// Each triangle in exactly one leaf reachable from the root; node boxes tight around their triangles.
void expectEveryTriangleOnce(const RteTree& t, const SceneView& v, int maxDepth) {
    ASSERT_EQ(t.triOrder.size(), v.numTriangles);
    std::vector<int> slot(v.numTriangles, 0), tri(v.numTriangles, 0);
    struct Item {
        uint32_t node;
        int depth;
    };
    std::vector<Item> todo{{0, 1}};
    int deepest = 0;
    while (!todo.empty()) {
        auto [n, depth] = todo.back();
        todo.pop_back();
        ASSERT_LT(n, t.nodes.size());
        deepest = std::max(deepest, depth);
        const RteBuildNode& b = t.nodes[n];
        Vec3 lo(kInfinity), hi(-kInfinity);
        if (b.leaf) {
            ASSERT_GT(b.count, 0u);
            ASSERT_LE(b.first + b.count, v.numTriangles);
            for (uint32_t i = b.first; i < b.first + b.count; ++i) {
                uint32_t id = t.triOrder[i];
                ASSERT_LT(id, v.numTriangles);
                ++slot[i], ++tri[id];
                for (int k = 0; k < 3; ++k) {
                    Vec3 p = v.positions[v.indices[3 * id + k]];
                    lo = vmin(lo, p), hi = vmax(hi, p);
                }
            }
        } else {
            const RteBuildNode &l = t.nodes[b.left], &r = t.nodes[b.right];
            lo = vmin(l.lo, r.lo), hi = vmax(l.hi, r.hi);
            todo.push_back({b.left, depth + 1}), todo.push_back({b.right, depth + 1});
        }
        for (int a = 0; a < 3; ++a) ASSERT_TRUE(b.lo[a] == lo[a] && b.hi[a] == hi[a]) << "node " << n << " not tight";
    }
    for (uint32_t i = 0; i < v.numTriangles; ++i) ASSERT_EQ(slot[i], 1) << "slot " << i;
    for (uint32_t i = 0; i < v.numTriangles; ++i) ASSERT_EQ(tri[i], 1) << "triangle " << i;
    EXPECT_EQ(deepest, t.depth);
    EXPECT_LE(deepest, maxDepth);
}

// A primary ray per pixel of the rte-tables Sibenik camera (else the scene's own), then 16 short AO
// rays per hit, as bench/bench_rte_sim.cpp streams them.
std::vector<Ray> aoRays(const Scene& scene, const SceneView& v, bool sibenikCamera, int width) {
    Camera cam = scene.camera;
    cam.width = cam.height = width;
    if (sibenikCamera) cam.setLookDirection(Vec3(-17, -11, 0), Vec3(27, 2, 0), Vec3(0, 1, 0), 70.f);
    return rteAoRayStream(v, cam);
}

struct UnitRun {
    RteStats stats;
    std::vector<Hit> hits;  // by ray
};
UnitRun runUnit(const RteAccel& a, const RteConfig& c, const std::vector<Ray>& rays) {
    RteUnit unit(a, c);
    for (uint32_t i = 0; i < rays.size(); ++i) unit.submit(rays[i], i);
    UnitRun run;
    run.hits.resize(rays.size());
    while (unit.busy()) {
        unit.advance();
        for (const RteResult& r : unit.results()) run.hits[r.tag] = r.hit;
        unit.clearResults();
    }
    run.stats = unit.stats();
    return run;
}

TEST(RteBkdBuild, EveryTriangleInExactlyOneLeaf) {
    for (const char* file : {kSibenik, kCornell}) {
        SCOPED_TRACE(file);
        auto scene = loadSharedScene(file);
        SceneView v = scene->view();
        expectEveryTriangleOnce(buildRteBkdTree(v), v, kRteMaxDepth);
    }
}

TEST(RteBkdBuild, RespectsDepthCapAndTreeletBudget) {
    auto scene = loadSharedScene(kSibenik);
    SceneView v = scene->view();
    RteBuildOptions o;
    o.maxDepth = 12;  // far below the SAH tree's natural depth on 75k triangles
    o.treeletBytes = 2048;
    RteTree t = buildRteBkdTree(v, o);
    EXPECT_EQ(t.depth, 12);
    expectEveryTriangleOnce(t, v, 12);
    RteAccel a = serializeRte(t, v, RteAccelKind::BKd, o);
    EXPECT_EQ(a.depth, 12);
    ASSERT_GT(a.treeletBytes.size(), 1u);
    for (uint32_t bytes : a.treeletBytes) EXPECT_LE(bytes, o.treeletBytes);
    // The unit's own derivation: a 32-entry stack caps the depth at 33.
    RteConfig c;
    c.treelets = true;
    EXPECT_LE(buildRteBkdTree(v, rteBuildOptionsFor(c)).depth, int(c.maxStackDepth) + 1);
}

TEST(RteBkdBuild, LowerBkdCostThanTheTreeFromTheBvh) {
    for (const char* file : {kSibenik, kCornell}) {
        SCOPED_TRACE(file);
        auto scene = loadSharedScene(file);
        SceneView v = scene->view();
        const RteTree own = buildRteBkdTree(v), fromBvh = buildRteTree(v);
        const RteAccel ownImage = serializeRte(own, v, RteAccelKind::BKd),
                       bvhImage = serializeRte(fromBvh, v, RteAccelKind::BKd);
        for (float ct : {RteBuildOptions{}.bkdTraversalCost, 1.f}) {
            const double costOwn = rteBkdSahCost(own, ct), costBvh = rteBkdSahCost(fromBvh, ct);
            std::printf("[ %s ] B-KD region cost (traversal %.1f): own SAH %.2f (%u nodes), from BVH %.2f (%u nodes)\n",
                        file, ct, costOwn, ownImage.numNodes, costBvh, bvhImage.numNodes);
            // The builder's cost is the image's: the regions it priced are those traversal clips to.
            EXPECT_NEAR(imageBkdCost(ownImage, ct), costOwn, 1e-4 * costOwn);
            EXPECT_NEAR(imageBkdCost(bvhImage, ct), costBvh, 1e-4 * costBvh);
            EXPECT_LT(costOwn, costBvh);  // the claim: its cost is lower (measured 0.78x on Sibenik)
        }
    }
}

// AO rays through the cycle model on both trees: fewer triangles per ray reach the geometry unit with
// the own build, and every unit result matches Embree (validateRteRays: zero mismatches, zero against
// the reference traversal).
TEST(RteBkdBuild, FewerTrianglesPerRayAndEveryRayMatchesEmbree) {
    for (const char* file : {kSibenik, kCornell}) {
        SCOPED_TRACE(file);
        auto scene = loadSharedScene(file);
        SceneView v = scene->view();
        const bool sibenik = std::string(file) == kSibenik;
        const std::vector<Ray> rays = aoRays(*scene, v, sibenik, sibenik ? 40 : 24);
        EmbreeScene embree(v);
        RteConfig c;
        c.treelets = true;
        RteBuildOptions own = rteBuildOptionsFor(c), fromBvh = own;
        fromBvh.bkdBuilder = RteBkdBuilder::Bvh;
        double trisPerRay[2], stepsPerRay[2];
        for (int k = 0; k < 2; ++k) {
            const RteAccel a = buildRteAccel(v, RteAccelKind::BKd, k == 0 ? own : fromBvh);
            const UnitRun run = runUnit(a, c, rays);
            const RteValidation val = validateRteRays(v, embree.tracer(), a, rays, run.hits);
            EXPECT_EQ(val.rays, rays.size());
            EXPECT_EQ(val.mismatches, 0u);
            EXPECT_EQ(val.referenceMismatches, 0u);
            EXPECT_GT(val.hits, rays.size() / 8);
            for (const std::string& e : val.examples) ADD_FAILURE() << e;
            trisPerRay[k] = double(run.stats.geometryOps) / double(rays.size());
            stepsPerRay[k] = double(run.stats.traversalSteps) / double(rays.size());
            std::printf("[ %s %s ] %zu rays: %.2f triangles/ray, %.2f steps/ray, %.1f MRays/s\n", file,
                        k == 0 ? "own SAH" : "from BVH", rays.size(), trisPerRay[k], stepsPerRay[k],
                        run.stats.mraysPerSecond(c.clockGHz));
        }
        // Fewer triangles reach the geometry unit (measured Sibenik 4.7 vs 7.1, the Cornell box 3.2 vs 3.4).
        EXPECT_LT(trisPerRay[0], trisPerRay[1]);
        if (sibenik) {
            EXPECT_LT(stepsPerRay[0], stepsPerRay[1]);
        }
    }
}

TEST(RteBkdBuild, BuildRteAccelUsesTheBuilderTheOptionsName) {
    auto scene = loadSharedScene(kCornell);
    SceneView v = scene->view();
    RteBuildOptions sah, bvh;
    bvh.bkdBuilder = RteBkdBuilder::Bvh;
    EXPECT_EQ(sah.bkdBuilder, RteBkdBuilder::Sah);  // the default for B-KD
    const RteTree own = buildRteBkdTree(v), fromBvh = buildRteTree(v);
    EXPECT_EQ(buildRteAccel(v, RteAccelKind::BKd, sah).bytes, serializeRte(own, v, RteAccelKind::BKd).bytes);
    EXPECT_EQ(buildRteAccel(v, RteAccelKind::BKd, bvh).bytes, serializeRte(fromBvh, v, RteAccelKind::BKd).bytes);
    EXPECT_NE(serializeRte(own, v, RteAccelKind::BKd).bytes, serializeRte(fromBvh, v, RteAccelKind::BKd).bytes);
    // The BVH layouts always come from the BVH build.
    for (RteAccelKind kind : {RteAccelKind::NodeBvh, RteAccelKind::ChildBvh})
        EXPECT_EQ(buildRteAccel(v, kind, sah).bytes, serializeRte(fromBvh, v, kind).bytes);
    EXPECT_STREQ(rteBkdBuilderName(RteBkdBuilder::Sah), "sah");
    EXPECT_STREQ(rteBkdBuilderName(RteBkdBuilder::Bvh), "bvh");
}

}  // namespace
}  // namespace rl
