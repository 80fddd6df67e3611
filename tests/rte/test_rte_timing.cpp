// Exact latencies of the RTE cycle model (issue 12 item 4): single rays through
// a hand-built three-node B-KD tree take exactly the cycles the thesis's
// latencies predict (memory 600, traversal 14, geometry 36, L2 100; lines 2540,
// 2560), with cold caches, warm caches, L2 misses and hits, and a spilled stack
// entry; and the lazy treelet scheduler (line 2632) switches to the largest
// queue when the active one empties. Each expected value is the sum of the
// stages the ray passes, written out beside the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "rte/rte_accel.h"
#include "rte/rte_unit.h"

namespace rl {
namespace {

constexpr uint64_t kMem = 600, kTrav = 14, kGeom = 36, kL2 = 100;

// Two triangles side by side along x: tri 0 in the plane z = 0.5 over x in [0, 0.4],
// tri 1 in z = 0.6 over x in [0.6, 1]. The root splits x; each child is a one-triangle leaf.
struct TinyScene {
    std::vector<Vec3> pos{{0.f, 0.f, 0.5f},  {0.4f, 0.f, 0.5f}, {0.2f, 1.f, 0.5f},
                          {0.6f, 0.f, 0.6f}, {1.f, 0.f, 0.6f},  {1.f, 1.f, 0.6f}};
    std::vector<uint32_t> idx{0, 1, 2, 3, 4, 5};
    SceneView view;
    RteTree tree;
    RteAccel accel;
    TinyScene() {
        view.positions = pos.data(), view.indices = idx.data(), view.numTriangles = 2;
        view.boundsMin = Vec3(0.f, 0.f, 0.5f), view.boundsMax = Vec3(1.f, 1.f, 0.6f);
        RteBuildNode root, left, right;
        root.lo = view.boundsMin, root.hi = view.boundsMax, root.axis = 0, root.left = 1, root.right = 2;
        left.lo = Vec3(0.f, 0.f, 0.5f), left.hi = Vec3(0.4f, 1.f, 0.5f), left.leaf = true, left.first = 0;
        right.lo = Vec3(0.6f, 0.f, 0.6f), right.hi = Vec3(1.f, 1.f, 0.6f), right.leaf = true, right.first = 1;
        left.count = right.count = 1;
        tree.nodes = {root, left, right};
        tree.triOrder = {0, 1};
        tree.depth = 2;
        accel = serializeRte(tree, view, RteAccelKind::BKd);
    }
};

Ray ray(Vec3 o, Vec3 d) {
    Ray r;
    r.origin = o, r.dir = d;
    return r;
}
const Ray kLeft = ray({0.2f, 0.5f, -1.f}, {0.f, 0.f, 1.f});   // the left leaf only; hits tri 0
const Ray kRight = ray({0.9f, 0.5f, -1.f}, {0.f, 0.f, 1.f});  // the right leaf only; hits tri 1
const Ray kBoth = ray({-1.f, 0.5f, 0.55f}, {1.f, 0.f, 0.f});  // both leaves (far one pushed), parallel: misses
const Ray kOutside = ray({5.f, 5.f, 5.f}, {1.f, 0.f, 0.f});   // misses the root box

// Runs `rays` one after the other (each submitted when the previous result is out) and
// returns every ray's latency; also checks that ticking every cycle gives the same.
std::vector<uint64_t> latencies(const RteAccel& a, const RteConfig& c, const std::vector<Ray>& rays,
                                RteStats* stats = nullptr) {
    std::vector<uint64_t> out[2];
    for (int ticking = 0; ticking < 2; ++ticking) {
        RteUnit unit(a, c);
        for (uint32_t i = 0; i < rays.size(); ++i) {
            unit.submit(rays[i], i);
            while (unit.busy()) {
                if (ticking)
                    unit.tick();
                else
                    unit.advance();
                for (const RteResult& r : unit.results()) out[ticking].push_back(r.doneCycle - r.submitCycle);
                unit.clearResults();
            }
        }
        if (stats && !ticking) *stats = unit.stats();
    }
    EXPECT_EQ(out[0], out[1]) << "advance() and tick() disagree";
    return out[0];
}

// The derivations below name the 16-byte L1 lines and 64-byte L2 lines each stage touches.
void expectLayout(const RteAccel& a) {
    ASSERT_EQ(a.nodeSize, 24u);
    ASSERT_EQ(a.nodeBase, 128u) << "layout changed: re-derive the expected cycles";
    ASSERT_EQ(a.triBase, 256u) << "layout changed: re-derive the expected cycles";
}

TEST(RteTiming, ColdAndWarmCachesWithoutL2) {
    TinyScene s;
    expectLayout(s.accel);
    RteConfig c;
    // Cold: the ray from the input queue (memory); root at 128..152 (lines 128, 144: memory);
    // traversal; left leaf at 152..176 (line 144 is there, 160 from memory); traversal;
    // tri 0 at 256..304 (three lines, fetched together); geometry.
    const uint64_t cold = kMem + kMem + kTrav + kMem + kTrav + kMem + kGeom;
    // Warm: the same ray again: only the input queue is in memory.
    const uint64_t warm = kMem + kTrav + kTrav + kGeom;
    EXPECT_EQ(latencies(s.accel, c, {kLeft, kLeft}), (std::vector<uint64_t>{cold, warm}));
    EXPECT_EQ(cold, 2464u);
    // A ray that misses the root box ends when its packet is delivered.
    EXPECT_EQ(latencies(s.accel, c, {kOutside}), (std::vector<uint64_t>{kMem}));
}

TEST(RteTiming, L2MissesAndHits) {
    TinyScene s;
    RteConfig c;
    c.l2 = true;
    // Cold: an L1 miss asks the L2 (100) which misses to memory (600). The root's lines and the
    // left leaf's line 160 share the L2 line 128, which has arrived when the leaf is read: 100.
    // Tri 0's lines share L2 line 256: one L2 miss.
    const uint64_t cold = kMem + (kL2 + kMem) + kTrav + kL2 + kTrav + (kL2 + kMem) + kGeom;
    EXPECT_EQ(latencies(s.accel, c, {kLeft}), (std::vector<uint64_t>{cold}));
    // L1s of one 16-byte line evict each other's lines; the L2 keeps them. The second ray's
    // root, leaf and triangle reads all miss the L1 and hit the L2: 100 each.
    c.nodeCache = c.vertexCache = RteCacheConfig{16, 1, 16};
    const uint64_t l2Hits = kMem + kL2 + kTrav + kL2 + kTrav + kL2 + kGeom;
    EXPECT_EQ(latencies(s.accel, c, {kLeft, kLeft}), (std::vector<uint64_t>{cold, l2Hits}));
}

TEST(RteTiming, StackEntryOnChipAndSpilled) {
    TinyScene s;
    RteConfig c;
    // Both children are hit: the right one is pushed, the left leaf's triangle is tested (missed),
    // the right one is popped, then its leaf at 176..200 (lines 176, 192) and tri 1 (304..352).
    const uint64_t onChip = kMem + kMem + kTrav + kMem + kTrav + kMem + kGeom + kMem + kTrav + kMem + kGeom;
    RteStats st;
    EXPECT_EQ(latencies(s.accel, c, {kBoth}, &st), (std::vector<uint64_t>{onChip}));
    EXPECT_EQ(st.stackSpillBytes, 0u);
    EXPECT_EQ(st.maxStackDepth, 1u);
    // Without stack memory the push goes to memory (a write: no wait) and the pop reads it back.
    c.stackMemoryBytes = 0;
    EXPECT_EQ(latencies(s.accel, c, {kBoth}, &st), (std::vector<uint64_t>{onChip + kMem}));
    EXPECT_EQ(st.stackSpillBytes, 2u * c.stackEntryBytes);
}

// One thread and a one-packet IO buffer make the order of events explicit. Treelets by hand:
// the root alone (0), the right leaf (1), the left leaf (2). Packets, 4 rays each: R (right),
// L, L, O (outside). R parks in 1 first, then both L packets in 2; O ends in the root treelet,
// which empties it: the scheduler must take treelet 2 (8 rays) before treelet 1 (4 rays),
// although R waited longest and its treelet comes first.
TEST(RteTiming, LazySchedulerSwitchesToTheLargestQueue) {
    TinyScene s;
    RteAccel a = s.accel;
    a.treeletOf = {0, 2, 1};
    a.treeletBytes = {24, 24, 24};
    for (bool rayQueues : {true, false}) {
        RteConfig c;
        c.treelets = true, c.threads = 1, c.ioBufferPackets = 1;
        c.treeletQueues = rayQueues ? RteTreeletQueues::Rays : RteTreeletQueues::Packets;
        std::vector<Ray> rays;
        for (const Ray& r : {kRight, kLeft, kLeft, kOutside}) rays.insert(rays.end(), 4, r);
        std::vector<uint32_t> order[2];
        RteStats st;
        for (int ticking = 0; ticking < 2; ++ticking) {
            RteUnit unit(a, c);
            for (uint32_t i = 0; i < rays.size(); ++i) unit.submit(rays[i], i);
            while (unit.busy()) {
                if (ticking)
                    unit.tick();
                else
                    unit.advance();
                for (const RteResult& r : unit.results()) order[ticking].push_back(r.tag / 4);
                unit.clearResults();
            }
            if (!ticking) st = unit.stats();
        }
        const char* mode = rayQueues ? "ray queues" : "packet queues";
        EXPECT_EQ(order[0], order[1]) << mode << ": advance() and tick() disagree";
        EXPECT_EQ(order[0], (std::vector<uint32_t>{3, 3, 3, 3, 1, 1, 1, 1, 2, 2, 2, 2, 0, 0, 0, 0})) << mode;
        EXPECT_EQ(st.queueSwitches, 2u) << mode;
        EXPECT_DOUBLE_EQ(st.averageQueueSize(), 6.0) << mode;  // 8 rays, then 4
        EXPECT_EQ(st.treeletCrossings, 3u) << mode;
    }
}

}  // namespace
}  // namespace rl
