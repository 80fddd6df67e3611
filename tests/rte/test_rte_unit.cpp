// The RTE cycle model (issue 5 item 2): every ray's result equals the
// reference traversal of the same image; advance() (skipping idle cycles)
// equals ticking every cycle; the structural effects of L2, treelets and stack
// spilling; configuration files; the watchdog.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../common/shared_scene.h"
#include "accel/bvh.h"
#include "core/log.h"
#include "rte/rte_accel.h"
#include "rte/rte_traverse.h"
#include "rte/rte_unit.h"
#include "scene/scene_loader.h"
#include "two_level_scene.h"

namespace rl {
namespace {

std::unique_ptr<Scene> loadFile(const std::string& relative) { return loadSharedScene(relative); }

// Rays from a box around the scene toward points inside it (coherent-ish, like
// primary rays), and short random rays from inside (like AO rays).
std::vector<Ray> testRays(const SceneView& v, size_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.f, 1.f);
    Vec3 lo = v.boundsMin, e = v.boundsMax - v.boundsMin;
    auto inside = [&] { return lo + Vec3(u01(rng) * e.x, u01(rng) * e.y, u01(rng) * e.z); };
    std::vector<Ray> rays(count);
    Vec3 eye = v.boundsMax + e * 0.5f;
    for (size_t i = 0; i < count; ++i) {
        Ray& r = rays[i];
        if (i % 2 == 0) {
            r.origin = eye, r.dir = inside() - eye;
        } else {
            r.origin = inside();
            float z = 1.f - 2.f * u01(rng), phi = kTwoPi * u01(rng), s = safeSqrt(1.f - z * z);
            r.dir = Vec3(s * cosf(phi), s * sinf(phi), z) * length(e);
            r.tmax = 0.1f;
        }
    }
    return rays;
}

struct SimRun {
    std::vector<RteResult> results;  // by tag
    RteStats stats;
};

SimRun simulate(const RteAccel& a, const RteConfig& c, const std::vector<Ray>& rays, bool tickEveryCycle = false) {
    RteUnit unit(a, c);
    for (uint32_t i = 0; i < rays.size(); ++i) unit.submit(rays[i], i);
    SimRun run;
    run.results.resize(rays.size());
    std::vector<uint8_t> seen(rays.size(), 0);
    while (unit.busy()) {
        if (tickEveryCycle) {
            unit.tick();
        } else {
            unit.advance();
        }
        for (const RteResult& r : unit.results()) {
            EXPECT_LT(r.tag, rays.size());
            EXPECT_FALSE(seen[r.tag]) << "ray " << r.tag << " reported twice";
            seen[r.tag] = 1;
            run.results[r.tag] = r;
        }
        unit.clearResults();
    }
    for (size_t i = 0; i < rays.size(); ++i) EXPECT_TRUE(seen[i]) << "ray " << i << " never returned";
    run.stats = unit.stats();
    return run;
}

RteConfig config(bool treelets, bool l2) {
    RteConfig c;
    c.treelets = treelets, c.l2 = l2;
    return c;
}
RteAccel build(const SceneView& v, RteAccelKind kind, bool treelets, RteConfig c) {
    c.treelets = treelets;
    return buildRteAccel(v, kind, rteBuildOptionsFor(c));
}

// Whether `ray` hits the image's triangle record with global id `prim` at exactly `t`
// (record ids are global ids in single-level images; in a two-level image a tie inside a
// bottom tree is not found here and fails the test, the conservative side).
bool hitsTriangleAt(const RteAccel& a, uint32_t prim, const Ray& ray, float t) {
    for (uint32_t r = 0; r < a.numTriangles; ++r) {
        const uint32_t addr = a.triAddress(r);
        if (rteLoadU32(a.bytes.data(), addr + 12) != prim) continue;
        auto vec = [&](uint32_t o) {
            return Vec3(rteLoadF32(a.bytes.data(), o), rteLoadF32(a.bytes.data(), o + 4),
                        rteLoadF32(a.bytes.data(), o + 8));
        };
        Vec3 v0 = vec(addr), e1 = vec(addr + 16) - v0, e2 = vec(addr + 32) - v0;
        float th, u, v;
        return intersectTriangle(ray.origin, ray.dir, v0, e1, e2, ray.tmin, ray.tmax, th, u, v) && th == t;
    }
    return false;
}

// Exact agreement with rteIntersect: the same triangle test on the same bytes gives
// the same t; a different primitive is only allowed at exactly that t (a tie).
void expectSameHits(const RteAccel& a, const std::vector<Ray>& rays, const SimRun& run, const std::string& what) {
    uint64_t hits = 0, bad = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        Hit ref;
        bool h = rteIntersect(a.bytes.data(), a.bytes.size(), rays[i], ref);
        const Hit& got = run.results[i].hit;
        if (h != got.valid() || (h && ref.t != got.t)) {
            if (++bad <= 3)
                ADD_FAILURE() << what << " ray " << i << ": reference prim " << ref.prim << " t " << ref.t
                              << ", unit prim " << got.prim << " t " << got.t;
            continue;
        }
        hits += h;
        // Another triangle at exactly that t: the ray must hit the unit's triangle at that t too.
        if (h && ref.prim != got.prim && !hitsTriangleAt(a, got.prim, rays[i], got.t) && ++bad <= 3)
            ADD_FAILURE() << what << " ray " << i << ": unit prim " << got.prim << " is not hit at t " << got.t;
    }
    EXPECT_EQ(bad, 0u) << what;
    EXPECT_GT(hits, rays.size() / 10) << what << ": the test rays should hit";
}

TEST(RteUnit, EveryRayMatchesTheReferenceTraversal) {
    auto scene = loadFile("stanford-bunny/bunny.obj");
    SceneView v = scene->view();
    std::vector<Ray> rays = testRays(v, 3000, 7);
    // Treelets off, with ray queues (the thesis's), with packets parked whole.
    for (RteAccelKind kind : {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh})
        for (int mode = 0; mode < 3; ++mode)
            for (bool l2 : {false, true}) {
                const bool treelets = mode > 0;
                RteConfig c = config(treelets, l2);
                c.treeletQueues = mode == 2 ? RteTreeletQueues::Packets : RteTreeletQueues::Rays;
                RteAccel a = build(v, kind, treelets, c);
                SimRun run = simulate(a, c, rays);
                std::string what =
                    std::string(rteAccelName(kind)) +
                    (treelets ? std::string(" treelets, queues of ") + rteTreeletQueuesName(c.treeletQueues)
                              : std::string()) +
                    (l2 ? " L2" : "");
                expectSameHits(a, rays, run, what);
                // Ray queues move rays, not packets: every crossing queues rays, which re-form packets.
                if (mode == 1) {
                    EXPECT_GE(run.stats.raysQueued, run.stats.treeletCrossings) << what;
                    EXPECT_GT(run.stats.packetsReformed, 0u) << what;
                    EXPECT_LE(run.stats.packetsReformed, run.stats.raysQueued) << what;
                } else {
                    EXPECT_EQ(run.stats.raysQueued + run.stats.packetsReformed, 0u) << what;
                }
                EXPECT_EQ(run.stats.rays, rays.size()) << what;
                EXPECT_GT(run.stats.cycles, 0u);
                if (!l2) {
                    EXPECT_EQ(run.stats.nodeL2.accesses + run.stats.vertexL2.accesses, 0u) << what;
                }
                if (treelets) {
                    EXPECT_GT(run.stats.queueSwitches, 0u) << what;
                } else {
                    EXPECT_EQ(run.stats.queueSwitches + run.stats.treeletCrossings, 0u) << what;
                }
            }
}

// The geometry unit's second operation: rays transformed into bottom trees.
TEST(RteUnit, TwoLevelHierarchyMatchesTheReferenceTraversal) {
    TwoLevelTestScene scene;
    std::vector<Ray> rays = testRays(scene.flat, 3000, 21);
    for (RteAccelKind kind : {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh})
        for (int mode = 0; mode < 3; ++mode) {
            const bool treelets = mode > 0;
            RteConfig c = config(treelets, true);
            c.treeletBytes = 2048;
            c.treeletQueues = mode == 2 ? RteTreeletQueues::Packets : RteTreeletQueues::Rays;
            RteBuildOptions o;
            o.treeletBytes = treelets ? c.treeletBytes : 0;
            RteAccel a = scene.build(kind, o);
            ASSERT_EQ(a.numInstances, 24u);
            SimRun run = simulate(a, c, rays);
            std::string what = std::string("two-level ") + rteAccelName(kind) +
                               (treelets ? std::string(" treelets, queues of ") + rteTreeletQueuesName(c.treeletQueues)
                                         : std::string());
            expectSameHits(a, rays, run, what);
            // Some hits are in bottom trees (ids past the world triangles), and their normals are the reference's.
            uint64_t bottomHits = 0;
            for (size_t i = 0; i < rays.size(); ++i) {
                const Hit& h = run.results[i].hit;
                if (!h.valid() || h.prim < scene.wv.numTriangles) continue;
                ++bottomHits;
                Hit ref;
                rteIntersect(a.bytes.data(), a.bytes.size(), rays[i], ref);
                if (ref.prim == h.prim) {
                    EXPECT_GT(dot(normalize(ref.ng), normalize(h.ng)), 0.9999f) << what;
                }
            }
            EXPECT_GT(bottomHits, rays.size() / 20) << what;
        }
}

TEST(RteUnit, AdvanceEqualsTickingEveryCycle) {
    auto scene = loadFile("cornell-box-mcguire/CornellBox-Original.obj");
    SceneView v = scene->view();
    std::vector<Ray> rays = testRays(v, 400, 3);
    for (int mode = 0; mode < 3; ++mode) {
        const bool treelets = mode > 0;
        RteConfig c = config(treelets, true);
        c.treeletQueues = mode == 2 ? RteTreeletQueues::Packets : RteTreeletQueues::Rays;
        c.treeletBytes = 96;           // the box has ~20 nodes: force several treelets
        c.stackMemoryBytes = 64 * 36;  // one entry per thread: spills
        RteAccel a = build(v, RteAccelKind::BKd, treelets, c);
        SimRun fast = simulate(a, c, rays), slow = simulate(a, c, rays, true);
        const RteStats &f = fast.stats, &s = slow.stats;
        EXPECT_EQ(f.cycles, s.cycles);
        EXPECT_EQ(f.latencySum, s.latencySum);
        EXPECT_EQ(f.memoryBytes, s.memoryBytes);
        EXPECT_EQ(f.nodeL1.hits, s.nodeL1.hits);
        EXPECT_EQ(f.vertexL1.mergedMisses, s.vertexL1.mergedMisses);
        EXPECT_EQ(f.nodeL2.hits, s.nodeL2.hits);
        EXPECT_EQ(f.queueSwitches, s.queueSwitches);
        EXPECT_EQ(f.stackSpillBytes, s.stackSpillBytes);
        EXPECT_EQ(f.traversalIdleCycles, s.traversalIdleCycles);
        EXPECT_EQ(f.raysQueued, s.raysQueued);
        EXPECT_EQ(f.rayBytes, s.rayBytes);
        for (size_t i = 0; i < rays.size(); ++i) ASSERT_EQ(fast.results[i].doneCycle, slow.results[i].doneCycle);
        if (treelets) {
            EXPECT_GT(f.queueSwitches, 1u)
                << a.treeletBytes.size() << " treelets, " << f.treeletCrossings << " crossings, nodes " << a.numNodes;
        }
    }
}

TEST(RteUnit, CachesTreeletsAndStackShowTheirEffects) {
    auto scene = loadFile("stanford-bunny/bunny.obj");
    SceneView v = scene->view();
    std::vector<Ray> rays = testRays(v, 4000, 11);
    RteConfig off = config(false, false), on = config(false, true);
    RteAccel a = build(v, RteAccelKind::BKd, false, off);
    SimRun noL2 = simulate(a, off, rays), withL2 = simulate(a, on, rays);
    // The bunny's structure (~2 MB) exceeds the 32 kB L1s: a 1 MB L2 at 100 cycles beats memory at 600.
    EXPECT_GT(a.bytes.size(), 20u * 32 * 1024);
    EXPECT_LT(withL2.stats.cycles, noL2.stats.cycles);
    EXPECT_LT(withL2.stats.memoryBytes - withL2.stats.rayBytes, noL2.stats.memoryBytes - noL2.stats.rayBytes);
    EXPECT_GT(withL2.stats.nodeL2.hits, 0u);
    // Treelets move packets through memory at every crossing.
    RteConfig tl = config(true, false);
    RteAccel at = build(v, RteAccelKind::BKd, true, tl);
    SimRun treelets = simulate(at, tl, rays);
    EXPECT_GT(treelets.stats.treeletCrossings, 0u);
    EXPECT_GT(treelets.stats.rayBytes, noL2.stats.rayBytes);
    // Stack: without stack memory every push spills; with plenty none does; the hits are the same.
    RteConfig none = off, lots = off;
    none.stackMemoryBytes = 0, lots.stackMemoryBytes = 64 * 36 * 32;
    SimRun spill = simulate(a, none, rays), noSpill = simulate(a, lots, rays);
    EXPECT_GT(spill.stats.stackSpillBytes, 0u);
    EXPECT_EQ(noSpill.stats.stackSpillBytes, 0u);
    EXPECT_GT(spill.stats.cycles, noSpill.stats.cycles);
    for (size_t i = 0; i < rays.size(); ++i) ASSERT_EQ(spill.results[i].hit.t, noSpill.results[i].hit.t);
}

struct StuckMemory final : RteMemory {
    uint64_t access(const RteMemoryRequest&, uint64_t cycle) override { return cycle + 1'000'000'000'000ull; }
};

TEST(RteUnit, WatchdogReportsADeadlockInsteadOfHanging) {
    auto scene = loadFile("cornell-box-mcguire/CornellBox-Original.obj");
    SceneView v = scene->view();
    RteConfig c;
    c.watchdogCycles = 100000;
    RteAccel a = build(v, RteAccelKind::BKd, false, c);
    StuckMemory stuck;
    RteUnit unit(a, c, &stuck);
    unit.submit(testRays(v, 1, 1)[0], 0);
    EXPECT_THROW(unit.advance(), RteDeadlock);
    RteUnit ticking(a, c, &stuck);
    ticking.submit(testRays(v, 1, 1)[0], 0);
    EXPECT_THROW(
        {
            for (int i = 0; i < 200000; ++i) ticking.tick();
        },
        RteDeadlock);
}

TEST(RteConfig, JsonFileOverridesDefaultsAndRejectsMistakes) {
    std::string path = ::testing::TempDir() + "/rte_config_test.json";
    auto write = [&](const char* text) { std::ofstream(path) << text; };
    write(R"({"memoryLatency": 300, "l2": true, "nodeCache": {"sizeBytes": 16384}, "treelets": true})");
    RteConfig c;
    loadRteConfig(path, c);
    EXPECT_EQ(c.memoryLatency, 300u);
    EXPECT_TRUE(c.l2);
    EXPECT_TRUE(c.treelets);
    EXPECT_EQ(c.nodeCache.sizeBytes, 16384u);
    EXPECT_EQ(c.nodeCache.ways, 4u);
    EXPECT_EQ(c.traversalLatency, 14u);
    write(R"({"memoryLatncy": 300})");
    EXPECT_THROW(loadRteConfig(path, c), std::invalid_argument);
    write(R"({"memoryLatency": 77, "nodeCache": {"sizeBytes": 3000}})");
    EXPECT_THROW(loadRteConfig(path, c), std::invalid_argument);
    EXPECT_EQ(c.memoryLatency, 300u);  // a refused file changes nothing, not even its valid keys
    write(R"({"threads": "many"})");
    EXPECT_THROW(loadRteConfig(path, c), std::invalid_argument);
    write(R"({"treeletQueues": 3})");
    EXPECT_THROW(loadRteConfig(path, c), std::invalid_argument);
    write(R"({"treeletQueues": "warps"})");
    EXPECT_THROW(loadRteConfig(path, c), std::invalid_argument);
    write(R"({"treeletQueues": "packets"})");
    loadRteConfig(path, c);
    EXPECT_EQ(c.treeletQueues, RteTreeletQueues::Packets);
    EXPECT_EQ(c.memoryLatency, 300u);
    write("{ not json");
    EXPECT_THROW(loadRteConfig(path, c), std::invalid_argument);
    EXPECT_THROW(loadRteConfig(path + ".missing", c), std::invalid_argument);
    std::remove(path.c_str());
}

TEST(RteUnit, RejectsATreeDeeperThanTheStack) {
    auto scene = loadFile("stanford-bunny/bunny.obj");
    RteConfig c;
    RteAccel a = buildRteAccel(scene->view(), RteAccelKind::BKd);  // default depth cap 48
    c.maxStackDepth = 8;
    EXPECT_THROW(RteUnit(a, c), std::invalid_argument);
}

}  // namespace
}  // namespace rl
