// The RTE cache model's two forms (rte_cache.h): the compact 4-way form the
// thesis's caches take and the general one answer every access of a long random
// stream with the same cycle and the same counters; the general form's LRU clock
// renumbering at its wrap changes nothing; and the unit gives the same results
// whether packets are traced on a second host thread or on the clock's.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "../common/shared_scene.h"
#include "rte/rte_accel.h"
#include "rte/rte_cache.h"
#include "rte/rte_ray_stream.h"
#include "rte/rte_unit.h"

namespace rl {
namespace {

struct Access {
    uint64_t addr, now;
};

// Addresses from a working set somewhat larger than the cache, times that advance and
// sometimes revisit a line still being fetched (merged misses).
std::vector<Access> accessStream(uint32_t cacheBytes, size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<uint32_t> addr(0, 3 * cacheBytes), step(0, 40);
    std::vector<Access> out;
    uint64_t now = 0;
    for (size_t i = 0; i < n; ++i) out.push_back({addr(rng), now += step(rng) / 8});
    return out;
}

void expectSameAnswers(RteCache& a, RteCache& b, const std::vector<Access>& stream, const char* what) {
    RteCacheStats sa, sb;
    auto fill = [](uint64_t line, uint64_t now) { return now + 50 + (line >> 4) % 7; };
    for (size_t i = 0; i < stream.size(); ++i) {
        const uint64_t ra = a.access(stream[i].addr, stream[i].now, sa, fill);
        const uint64_t rb = b.access(stream[i].addr, stream[i].now, sb, fill);
        ASSERT_EQ(ra, rb) << what << ": access " << i;
    }
    EXPECT_EQ(sa.hits, sb.hits) << what;
    EXPECT_EQ(sa.misses, sb.misses) << what;
    EXPECT_EQ(sa.mergedMisses, sb.mergedMisses) << what;
    EXPECT_GT(sa.hits, stream.size() / 10) << what << ": the stream should hit";
    EXPECT_GT(sa.misses, stream.size() / 10) << what << ": and miss";
    EXPECT_GT(sa.mergedMisses, 0u) << what << ": and merge";
}

TEST(RteCache, CompactFourWayFormAnswersAsTheGeneralOne) {
    const RteCacheConfig l1{32 * 1024, 4, 16}, l2{1024 * 1024, 4, 64};
    for (const RteCacheConfig& c : {l1, l2}) {
        RteCache compact(c), general(c, false);
        expectSameAnswers(compact, general, accessStream(c.sizeBytes, 400000, 3), "4-way");
    }
}

TEST(RteCache, LruClockWrapChangesNothing) {
    const RteCacheConfig c{8 * 1024, 2, 16};
    RteCache wrapping(c), plain(c);
    wrapping.startClockAt(~0u - 5000);  // wraps a fifth of the way in
    expectSameAnswers(wrapping, plain, accessStream(c.sizeBytes, 25000, 5), "2-way across the wrap");
}

TEST(RteUnit, TraceThreadGivesTheSameResultsAsTracingInline) {
    auto scene = loadSharedScene("cornell-box-mcguire/CornellBox-Original.obj");
    SceneView v = scene->view();
    Camera cam = v.camera;
    cam.width = cam.height = 24;
    const std::vector<Ray> rays = rteAoRayStream(v, cam);
    for (int mode = 0; mode < 3; ++mode) {
        RteConfig c;
        c.treelets = mode > 0, c.treeletBytes = 256;
        c.treeletQueues = mode == 2 ? RteTreeletQueues::Packets : RteTreeletQueues::Rays;
        RteAccel a = buildRteAccel(v, RteAccelKind::BKd, rteBuildOptionsFor(c));
        std::vector<RteResult> out[2];
        RteStats st[2];
        for (int inlineTrace = 0; inlineTrace < 2; ++inlineTrace) {
            RteUnit unit(a, c, nullptr, !inlineTrace);
            for (uint32_t i = 0; i < rays.size(); ++i) unit.submit(rays[i], i);
            out[inlineTrace].resize(rays.size());
            while (unit.busy()) {
                unit.advance();
                for (const RteResult& r : unit.results()) out[inlineTrace][r.tag] = r;
                unit.clearResults();
            }
            st[inlineTrace] = unit.stats();
        }
        SCOPED_TRACE(mode);
        EXPECT_EQ(st[0].cycles, st[1].cycles);
        EXPECT_EQ(st[0].memoryBytes, st[1].memoryBytes);
        EXPECT_EQ(st[0].nodeL1.hits, st[1].nodeL1.hits);
        EXPECT_EQ(st[0].queueSwitches, st[1].queueSwitches);
        EXPECT_EQ(st[0].rays, rays.size());
        for (size_t i = 0; i < rays.size(); ++i) {
            ASSERT_EQ(out[0][i].doneCycle, out[1][i].doneCycle) << "ray " << i;
            ASSERT_EQ(out[0][i].hit.prim, out[1][i].hit.prim) << "ray " << i;
        }
    }
}

}  // namespace
}  // namespace rl
