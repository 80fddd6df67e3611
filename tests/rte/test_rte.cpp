// RTE acceleration structures (issue 5 item 1): the byte-image traversal of the
// B-KD tree, Node BVH and Child BVH, with and without treelets, against Embree;
// layout invariants read back from the image; address traces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "../common/shared_scene.h"
#include "accel/bvh.h"
#include "accel/embree_tracer.h"
#include "core/log.h"
#include "core/parallel.h"
#include "rte/rte_accel.h"
#include "rte/rte_traverse.h"
#include "rte/rte_two_level.h"
#include "scene/scene_loader.h"
#include "two_level_scene.h"

namespace rl {
namespace {

namespace nd = rte_node;
constexpr RteAccelKind kKinds[] = {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh};
// Treelets off, Aila-Karras treelets of 32 kB with small subtrees packed, and one subtree per treelet.
struct TreeletCase {
    uint32_t bytes;
    bool pack;
};
constexpr TreeletCase kTreelets[] = {{0, true}, {kRteDefaultTreeletBytes, true}, {kRteDefaultTreeletBytes, false}};
std::string label(RteAccelKind kind, const TreeletCase& c) {
    return std::string(rteAccelName(kind)) + " treelets " + std::to_string(c.bytes) + (c.pack ? "" : " unpacked");
}
RteBuildOptions options(const TreeletCase& c) {
    RteBuildOptions o;
    o.treeletBytes = c.bytes, o.packTreelets = c.pack;
    return o;
}

std::unique_ptr<Scene> loadFile(const std::string& relative) { return loadSharedScene(relative); }

// Origins uniform in the scene bounds, directions uniform on the sphere.
std::vector<Ray> randomRays(const SceneView& v, size_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.f, 1.f);
    std::vector<Ray> rays(count);
    Vec3 e = v.boundsMax - v.boundsMin;
    for (Ray& r : rays) {
        r.origin = v.boundsMin + Vec3(u01(rng) * e.x, u01(rng) * e.y, u01(rng) * e.z);
        float z = 1.f - 2.f * u01(rng), phi = kTwoPi * u01(rng), s = safeSqrt(1.f - z * z);
        r.dir = {s * cosf(phi), s * sinf(phi), z};
    }
    return rays;
}

float edgeDistance(const Hit& h) { return std::min({h.u, h.v, 1.f - h.u - h.v}); }
bool sameT(float a, float b) { return fabsf(a - b) <= 1e-4f * std::max(fabsf(a), fabsf(b)); }

// Distance along `r` to triangle `prim` (ignoring tmax), or -1 when missed.
float triangleT(const SceneView& v, uint32_t prim, const Ray& r) {
    Vec3 p0 = v.positions[v.indices[3 * prim]], p1 = v.positions[v.indices[3 * prim + 1]];
    Vec3 p2 = v.positions[v.indices[3 * prim + 2]];
    float t, u, w;
    return intersectTriangle(r.origin, r.dir, p0, p1 - p0, p2 - p0, r.tmin, kInfinity, t, u, w) ? t : -1.f;
}

Vec3 unitNormal(const SceneView& v, uint32_t prim) {
    Vec3 p0 = v.positions[v.indices[3 * prim]];
    return normalize(cross(v.positions[v.indices[3 * prim + 1]] - p0, v.positions[v.indices[3 * prim + 2]] - p0));
}

// As in tests/accel: rounding by an edge is counted and bounded; coplanar duplicates
// (sibenik's overlapping triangles) are verified; anything else is a mismatch.
struct Agreement {
    uint64_t rays = 0, hits = 0, rounding = 0, overlapTies = 0, mismatches = 0;
    std::vector<std::string> examples;
    void fail(const char* what, const Ray& r, const Hit& e, const Hit& b) {
        ++mismatches;
        if (examples.size() >= 4) return;
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s: o (%g %g %g) d (%g %g %g) | embree %u t %.9g | rte %u t %.9g", what,
                      r.origin.x, r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z, e.prim, e.t, b.prim, b.t);
        examples.push_back(buf);
    }
    void add(const Agreement& o) {
        rays += o.rays, hits += o.hits, rounding += o.rounding, overlapTies += o.overlapTies;
        mismatches += o.mismatches;
        for (auto& e : o.examples)
            if (examples.size() < 8) examples.push_back(e);
    }
};

Agreement compare(const SceneView& v, const EmbreeTracer& et, const RteAccel& a, const std::vector<Ray>& rays) {
    float diameter = length(v.boundsMax - v.boundsMin);
    Agreement total;
    std::mutex mutex;
    const uint8_t* img = a.bytes.data();
    size_t size = a.bytes.size();
    parallelForChunks(int64_t(rays.size()), [&](int64_t begin, int64_t end) {
        Agreement g;
        for (int64_t i = begin; i < end; ++i) {
            const Ray& r = rays[i];
            ++g.rays;
            Hit he, hb;
            bool ae = et.intersect(r, he), ab = rteIntersect(img, size, r, hb);
            if (ae && ab && sameT(he.t, hb.t)) {
                ++g.hits;
                if (he.prim == hb.prim) {
                    if (fabsf(he.u - hb.u) > 1e-3f || fabsf(he.v - hb.v) > 1e-3f) g.fail("barycentrics", r, he, hb);
                    if (dot(normalize(he.ng), normalize(hb.ng)) < 0.9999f) g.fail("normal", r, he, hb);
                } else if (edgeDistance(he) < 1e-5f || edgeDistance(hb) < 1e-5f) {
                    ++g.rounding;
                } else if (float te = triangleT(v, he.prim, r), tb = triangleT(v, hb.prim, r);
                           te >= 0.f && tb >= 0.f && sameT(te, tb) &&
                           length(cross(unitNormal(v, he.prim), unitNormal(v, hb.prim))) < 1e-3f) {
                    // Both primitives are hit at the same t on one plane: both answers are closest hits.
                    ++g.overlapTies;
                } else {
                    g.fail("primitive", r, he, hb);
                }
            } else if (ae && ab && fabsf(he.t - hb.t) * length(r.dir) < 1e-6f * diameter) {
                ++g.rounding;
            } else if (ae || ab) {
                const Hit& nearer = ae && (!ab || he.t < hb.t) ? he : hb;
                if (edgeDistance(nearer) < 1e-5f) {
                    ++g.rounding;
                } else {
                    g.fail("closest hit", r, he, hb);
                }
            }
            // Occlusion, half of the rays shortened to a pseudo-random length.
            Ray s = r;
            if (i & 1) s.tmax = diameter * (0.001f + 0.999f * float((uint64_t(i) * 2654435761u) % 10007u) / 10007.f);
            bool oe = et.occluded(s), ob = rteOccluded(img, size, s);
            if (oe != ob) {
                Hit h;
                bool any = et.intersect(s, h) || rteIntersect(img, size, s, h);
                if (any && (sameT(h.t, s.tmax) || edgeDistance(h) < 1e-5f)) {
                    ++g.rounding;
                } else {
                    g.fail("occlusion", s, h, h);
                }
            }
        }
        std::lock_guard<std::mutex> lock(mutex);
        total.add(g);
    });
    return total;
}

TEST(RteAgreesWithEmbree, RandomRays) {
    const std::pair<const char*, const char*> scenes[] = {{"sibenik", "sibenik/sibenik.obj"},
                                                          {"cornell", "cornell-box-mcguire/CornellBox-Original.obj"}};
    Agreement all;
    for (const auto& [name, file] : scenes) {
        auto scene = loadFile(file);
        SceneView v = scene->view();
        ASSERT_GT(v.numTriangles, 0u);
        EmbreeScene embree(v);
        EmbreeTracer et = embree.tracer();
        // The three layouts from the BVH build, and the B-KD tree from its own SAH build.
        const RteTree bvhTree = buildRteTree(v), bkdTree = buildRteBkdTree(v);
        std::vector<Ray> rays = randomRays(v, 100000, 4321);
        for (int k = 0; k < 4; ++k)
            for (const TreeletCase& c : kTreelets) {
                const RteAccelKind kind = k < 3 ? kKinds[k] : RteAccelKind::BKd;
                const std::string what = label(kind, c) + (k == 3 ? " (B-KD SAH)" : "");
                RteAccel a = serializeRte(k < 3 ? bvhTree : bkdTree, v, kind, options(c));
                SCOPED_TRACE(std::string(name) + " " + what);
                Agreement g = compare(v, et, a, rays);
                std::printf(
                    "[ %s %s ] %u nodes, %zu treelets, depth %d, %.1f MB; %llu hits, rounding %llu,"
                    " overlap ties %llu\n",
                    name, what.c_str(), a.numNodes, a.treeletBytes.size(), a.depth, double(a.bytes.size()) / 1e6,
                    (unsigned long long)g.hits, (unsigned long long)g.rounding, (unsigned long long)g.overlapTies);
                for (auto& e : g.examples) std::printf("  %s\n", e.c_str());
                EXPECT_EQ(g.mismatches, 0u);
                EXPECT_GT(g.hits, g.rays / 10);
                all.add(g);
            }
    }
    // The same bound as tests/accel: edge rounding below 1e-5 of all rays (closest + occlusion).
    EXPECT_LE(double(all.rounding), 1e-5 * double(2 * all.rays) + 2.0);
}

// ---- Layout invariants, read back from the image ----

struct Box {
    Vec3 lo, hi;
    bool contains(const Vec3& l, const Vec3& h) const {
        return l.x >= lo.x && l.y >= lo.y && l.z >= lo.z && h.x <= hi.x && h.y <= hi.y && h.z <= hi.z;
    }
};

Vec3 loadVec(const std::vector<uint8_t>& b, uint32_t addr) {
    return {rteLoadF32(b.data(), addr), rteLoadF32(b.data(), addr + 4), rteLoadF32(b.data(), addr + 8)};
}

// Walks the tree from the root with each node's known box (the header's for the
// root, then the stored child boxes or, for B-KD, the parent's box with the
// split-axis interval replaced) and checks containment, leaf contents and treelets.
void checkInvariants(const RteAccel& a, const SceneView& v, uint32_t budget) {
    const std::vector<uint8_t>& b = a.bytes;
    ASSERT_EQ(rteLoadU32(b.data(), rte_header::kMagicOff), rte_header::kMagic);
    ASSERT_EQ(rteLoadU32(b.data(), rte_header::kNodeSizeOff), a.nodeSize);
    ASSERT_EQ(a.treeletOf.size(), a.numNodes);
    std::vector<int> visits(a.numNodes, 0), triRefs(v.numTriangles, 0), slotRefs(a.numTriangles, 0);
    std::vector<std::pair<uint32_t, Box>> todo{
        {0, {loadVec(b, rte_header::kRootMinOff), loadVec(b, rte_header::kRootMaxOff)}}};
    while (!todo.empty()) {
        auto [n, box] = todo.back();
        todo.pop_back();
        ASSERT_LT(n, a.numNodes);
        ++visits[n];
        uint32_t addr = a.nodeAddress(n), info = rteLoadU32(b.data(), addr), ref = rteLoadU32(b.data(), addr + 4);
        uint32_t p = addr + nd::kPayloadOff;
        if (a.kind == RteAccelKind::NodeBvh) {
            Box own{loadVec(b, p), loadVec(b, p + 12)};
            ASSERT_TRUE(box.contains(own.lo, own.hi)) << "node " << n;
            box = own;
        }
        if ((info & 3u) == nd::kLeafAxis) {
            uint32_t count = info >> nd::kCountShift;
            ASSERT_LE(ref + count, a.numTriangles);
            for (uint32_t i = ref; i < ref + count; ++i) {
                uint32_t t = a.triAddress(i), id = rteLoadU32(b.data(), t + 12);
                ASSERT_LT(id, v.numTriangles);
                ++slotRefs[i], ++triRefs[id];
                for (uint32_t k = 0; k < 3; ++k) {
                    Vec3 p3 = loadVec(b, t + 16 * k);
                    EXPECT_TRUE(box.contains(p3, p3)) << "triangle " << id << " outside leaf " << n;
                    Vec3 s = v.positions[v.indices[3 * id + k]];
                    EXPECT_TRUE(p3.x == s.x && p3.y == s.y && p3.z == s.z);
                }
            }
            continue;
        }
        uint32_t axis = info & 3u;
        ASSERT_LT(ref + 1, a.numNodes);
        EXPECT_EQ(a.treeletOf[ref], a.treeletOf[ref + 1]) << "siblings share a treelet";
        for (uint32_t c = 0; c < 2; ++c) {
            Box child = box;
            if (a.kind == RteAccelKind::ChildBvh) {
                child = {loadVec(b, p + 24 * c), loadVec(b, p + 24 * c + 12)};
                ASSERT_TRUE(box.contains(child.lo, child.hi)) << "node " << n;
            } else if (a.kind == RteAccelKind::BKd) {
                float lo = rteLoadF32(b.data(), p + 8 * c), hi = rteLoadF32(b.data(), p + 8 * c + 4);
                ASSERT_LE(lo, hi);
                ASSERT_TRUE(lo >= box.lo[axis] && hi <= box.hi[axis]) << "node " << n << " child " << c;
                child.lo[axis] = lo, child.hi[axis] = hi;
            }
            todo.push_back({ref + c, child});
        }
    }
    for (uint32_t i = 0; i < a.numNodes; ++i) ASSERT_EQ(visits[i], 1) << "node " << i;
    for (uint32_t i = 0; i < v.numTriangles; ++i) ASSERT_EQ(triRefs[i], 1) << "triangle " << i;
    for (uint32_t i = 0; i < a.numTriangles; ++i) ASSERT_EQ(slotRefs[i], 1) << "record " << i;

    // Treelets: contiguous ranges in the table, each within the budget, together covering every node once.
    uint32_t numTreelets = rteLoadU32(b.data(), rte_header::kNumTreeletsOff);
    uint32_t table = rteLoadU32(b.data(), rte_header::kTreeletBaseOff);
    ASSERT_EQ(numTreelets, a.treeletBytes.size());
    uint32_t next = 0;
    for (uint32_t t = 0; t < numTreelets; ++t) {
        uint32_t first = rteLoadU32(b.data(), table + 8 * t), count = rteLoadU32(b.data(), table + 8 * t + 4);
        ASSERT_EQ(first, next);
        ASSERT_GT(count, 0u);
        EXPECT_EQ(count * a.nodeSize, a.treeletBytes[t]);
        if (budget) {
            EXPECT_LE(a.treeletBytes[t], budget);
        }
        for (uint32_t i = first; i < first + count; ++i) ASSERT_EQ(a.treeletOf[i], t);
        next = first + count;
    }
    EXPECT_EQ(next, a.numNodes);
    if (!budget) {
        EXPECT_EQ(numTreelets, 1u);
    }
}

TEST(RteLayout, Invariants) {
    auto scene = loadFile("sibenik/sibenik.obj");
    SceneView v = scene->view();
    const RteTree bvhTree = buildRteTree(v), bkdTree = buildRteBkdTree(v);  // the B-KD SAH build: k == 3
    EXPECT_LE(bvhTree.depth, kRteMaxDepth);
    EXPECT_LE(bkdTree.depth, kRteMaxDepth);
    for (int k = 0; k < 4; ++k)
        for (TreeletCase c :
             {TreeletCase{0, true}, TreeletCase{2048, true}, TreeletCase{2048, false},
              TreeletCase{kRteDefaultTreeletBytes, true}, TreeletCase{kRteDefaultTreeletBytes, false}}) {
            const RteAccelKind kind = k < 3 ? kKinds[k] : RteAccelKind::BKd;
            SCOPED_TRACE(label(kind, c) + (k == 3 ? " (B-KD SAH)" : ""));
            RteAccel a = serializeRte(k < 3 ? bvhTree : bkdTree, v, kind, options(c));
            checkInvariants(a, v, c.bytes);
            uint32_t budget = c.bytes;
            if (budget) {
                EXPECT_GT(a.treeletBytes.size(), 1u);
            }
            // Greedy growth plus packing leaves treelets nearly full: on average over half the budget.
            if (budget && c.pack) {
                uint64_t sum = 0;
                for (uint32_t t : a.treeletBytes) sum += t;
                EXPECT_GT(double(sum) / double(a.treeletBytes.size()), 0.5 * budget);
            }
        }
}

TEST(RteLayout, NodeSizes) {
    auto scene = loadFile("cornell-box-mcguire/CornellBox-Original.obj");
    SceneView v = scene->view();
    EXPECT_EQ(buildRteAccel(v, RteAccelKind::BKd).nodeSize, 24u);
    EXPECT_EQ(buildRteAccel(v, RteAccelKind::NodeBvh).nodeSize, 32u);
    EXPECT_EQ(buildRteAccel(v, RteAccelKind::ChildBvh).nodeSize, 64u);
    RteAccel a = buildRteAccel(v, RteAccelKind::ChildBvh);
    EXPECT_EQ(a.nodeBase % 64, 0u);
    EXPECT_EQ(a.triBase % 64, 0u);
    EXPECT_EQ(a.bytes.size(), size_t(a.triBase) + size_t(a.numTriangles) * kRteTriSize);
}

// ---- Address traces ----

TEST(RteTrace, AddressesInsideImage) {
    auto scene = loadFile("sibenik/sibenik.obj");
    SceneView v = scene->view();
    RteTree tree = buildRteTree(v);
    std::vector<Ray> rays = randomRays(v, 64, 99);
    for (RteAccelKind kind : kKinds)
        for (const TreeletCase& c : kTreelets) {
            SCOPED_TRACE(label(kind, c));
            RteAccel a = serializeRte(tree, v, kind, options(c));
            int hits = 0;
            for (const Ray& r : rays) {
                std::vector<RteAccess> trace, shadowTrace;
                Hit h, plain;
                bool hit = rteIntersect(a.bytes.data(), a.bytes.size(), r, h, &trace);
                rteIntersect(a.bytes.data(), a.bytes.size(), r, plain);
                EXPECT_EQ(plain.prim, h.prim);  // recording does not change the result
                ASSERT_FALSE(trace.empty());
                EXPECT_EQ(trace[0].addr, a.nodeBase);  // every ray starts at the root
                bool sawTriangleOfHit = !hit;
                for (const RteAccess& x : trace) {
                    ASSERT_LE(size_t(x.addr) + x.bytes, a.bytes.size());
                    if (x.kind == RteAccessKind::Node) {
                        ASSERT_EQ(x.bytes, a.nodeSize);
                        ASSERT_GE(x.addr, a.nodeBase);
                        ASSERT_EQ((x.addr - a.nodeBase) % a.nodeSize, 0u);
                        ASSERT_LT((x.addr - a.nodeBase) / a.nodeSize, a.numNodes);
                    } else {
                        ASSERT_EQ(x.bytes, kRteTriSize);
                        ASSERT_GE(x.addr, a.triBase);
                        ASSERT_EQ((x.addr - a.triBase) % kRteTriSize, 0u);
                        if (rteLoadU32(a.bytes.data(), x.addr + 12) == h.prim) sawTriangleOfHit = true;
                    }
                }
                EXPECT_TRUE(sawTriangleOfHit);
                hits += hit;
                rteOccluded(a.bytes.data(), a.bytes.size(), r, &shadowTrace);
                ASSERT_FALSE(shadowTrace.empty());
                EXPECT_EQ(shadowTrace[0].addr, a.nodeBase);
            }
            EXPECT_GT(hits, 16);
        }
}

// Hit convention of accel/ray.h on one triangle, for every layout.
TEST(RteTraverse, HitConvention) {
    std::vector<Vec3> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    std::vector<uint32_t> idx = {0, 1, 2};
    SceneView v;
    v.positions = pos.data(), v.indices = idx.data(), v.numTriangles = 1;
    v.boundsMin = Vec3(0.f), v.boundsMax = Vec3(1.f, 1.f, 0.f);
    for (RteAccelKind kind : kKinds) {
        SCOPED_TRACE(rteAccelName(kind));
        RteAccel a = buildRteAccel(v, kind);
        Ray r;
        r.origin = {0.25f, 0.5f, 1.f}, r.dir = {0, 0, -2};
        Hit h;
        ASSERT_TRUE(rteIntersect(a.bytes.data(), a.bytes.size(), r, h));
        EXPECT_EQ(h.prim, 0u);
        EXPECT_FLOAT_EQ(h.t, 0.5f);
        EXPECT_FLOAT_EQ(h.u, 0.25f);
        EXPECT_FLOAT_EQ(h.v, 0.5f);
        EXPECT_FLOAT_EQ(h.ng.z, 1.f);
        EXPECT_TRUE(rteOccluded(a.bytes.data(), a.bytes.size(), r));
        r.tmax = 0.4f;
        EXPECT_FALSE(rteOccluded(a.bytes.data(), a.bytes.size(), r));
        r.origin = {0.75f, 0.75f, 1.f}, r.tmax = kInfinity;
        EXPECT_FALSE(rteIntersect(a.bytes.data(), a.bytes.size(), r, h));
        EXPECT_FALSE(h.valid());
    }
}

// ---- Two-level hierarchy ----

// Rotation about a unit axis (Rodrigues), then per-axis scale, then translation.
// Two meshes instanced 24 times (one instance mirrored) around world triangles,
// against Embree over the same scene flattened to world space.
TEST(RteTwoLevel, AgreesWithFlattenedScene) {
    TwoLevelTestScene scene;
    const SceneView& wv = scene.wv;
    const SceneView* mv = scene.mv;
    const SceneView& flat = scene.flat;
    EmbreeScene embree(flat);
    std::vector<Ray> rays = randomRays(flat, 50000, 11);
    Agreement all;
    for (RteAccelKind kind : kKinds)
        for (uint32_t budget : {0u, 2048u}) {
            SCOPED_TRACE(std::string(rteAccelName(kind)) + " treelets " + std::to_string(budget));
            RteBuildOptions o;
            o.treeletBytes = budget;
            RteAccel a = scene.build(kind, o);
            EXPECT_EQ(a.numInstances, 24u);
            EXPECT_EQ(a.numTriangles, wv.numTriangles + mv[0].numTriangles + mv[1].numTriangles);
            Agreement g = compare(flat, embree.tracer(), a, rays);
            std::printf("[ two-level %s treelets %u ] %u nodes, %zu treelets; %llu hits, rounding %llu\n",
                        rteAccelName(kind), budget, a.numNodes, a.treeletBytes.size(), (unsigned long long)g.hits,
                        (unsigned long long)g.rounding);
            for (auto& e : g.examples) std::printf("  %s\n", e.c_str());
            EXPECT_EQ(g.mismatches, 0u);
            EXPECT_GT(g.hits, g.rays / 10);
            all.add(g);
            for (uint32_t t : a.treeletBytes) {
                if (budget) {
                    EXPECT_LE(t, budget);
                }
            }
            // Traces: instance fetches on record boundaries, inside the image.
            int instanceFetches = 0;
            for (int i = 0; i < 200; ++i) {
                std::vector<RteAccess> trace;
                Hit h;
                rteIntersect(a.bytes.data(), a.bytes.size(), rays[i], h, &trace);
                for (const RteAccess& x : trace) {
                    ASSERT_LE(size_t(x.addr) + x.bytes, a.bytes.size());
                    if (x.kind != RteAccessKind::Instance) continue;
                    ++instanceFetches;
                    ASSERT_GE(x.addr, a.instBase);
                    ASSERT_EQ((x.addr - a.instBase) % kRteInstanceSize, 0u);
                    ASSERT_EQ(x.bytes, kRteInstanceSize);
                }
            }
            EXPECT_GT(instanceFetches, 0);
        }
    // Object-space intersection rounds differently from Embree's world-space one: edge cases stay rare.
    EXPECT_LE(double(all.rounding), 1e-4 * double(2 * all.rays) + 2.0);
}

}  // namespace
}  // namespace rl
