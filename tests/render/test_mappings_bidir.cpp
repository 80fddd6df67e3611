// The bidirectional mappings (render/mapping/bidir_sk.h, bidir_mk.h). Single-kernel: each
// runs the reference's per-path kernels with the reference's random numbers
// and the host adds splats and camera colours in the reference's order, so
// every image equals the reference renderer's bit for bit, for any pool size;
// multi-kernel: the same samples up to rounding, and the same estimator by block z-tests;
// a mapping of another --algo is rejected; naive-bpt's lanes idle as its
// sub-paths end (utilization falling with depth), the persistent lanes of
// lvc-bpt-sk / vcm-sk stay busy.
#include <gtest/gtest.h>

#include <stdexcept>

#include "core/log.h"
#include "render/driver/driver.h"
#include "render_compare.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

RenderResult render(const Scene& s, const char* algo, const char* mapping, uint32_t pool = 0, uint32_t its = 3) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(algo);
    st.accel = parseAccel("bvh");
    st.iterations = its;
    st.seed = 5;
    st.mapping.id = parseMapping(mapping ? mapping : "");
    st.mapping.poolSize = pool;
    return renderProgressive(s, st);
}

struct Case {
    const char* algo;
    const char* mapping;
};
// Each runs the reference's sub-path steps, the multi-kernel ones storing NEE and connection contributions
// before adding them: bit for bit the reference's image, counters and all, in a RAYLAB_STRICT_FP build. In
// a default build g++ fuses multiply-adds by inlining context, so the same samples round differently and a
// photon at the edge of the merge radius may count in one and not the other (seen: 1 merge in 1.25 million,
// 9 of 65536 pixels, vcm-sk at 256x256): no tolerance would hold for every scene, so the test needs the
// strict build (`make test-strict`, which CI runs).
const Case kCases[] = {{"bpt", "naive-bpt"}, {"lvc-bpt", "lvc-bpt-sk"}, {"lvc-bpt", "lvc-bpt-mk"}, {"ppm", "ppm"},
                       {"sppm", "sppm"},     {"pbpm", "pbpm"},          {"vcm", "vcm-sk"},         {"vcm", "vcm-mk"}};

// smallvcm:1 (area light, mirror and glass) and smallvcm:0 (point light: delta vertices, splats), 32x24;
// the default pool (one lane per path) and a pool of 96 lanes that regenerate many times per pass.
TEST(MappingsBidir, EveryMappingReproducesTheReferenceBitwise) {
    if (!kStrictFp) GTEST_SKIP() << "bitwise equality needs a RAYLAB_STRICT_FP build: make test-strict";
    warningsQuiet() = true;
    for (const char* name : {"smallvcm:1", "smallvcm:0"}) {
        Scene s = loadScene(name);
        s.camera.width = 32;
        s.camera.height = 24;
        for (const Case& c : kCases) {
            const RenderResult ref = render(s, c.algo, nullptr);
            ASSERT_GT(ref.stats.rays, 0u);
            for (uint32_t pool : {0u, 96u}) {
                const RenderResult r = render(s, c.algo, c.mapping, pool);
                expectSameRender(ref, r, std::string(name) + " " + c.mapping + " pool " + std::to_string(pool));
                EXPECT_EQ(r.stats.mapping.mapping, c.mapping);
                EXPECT_GT(r.stats.mapping.memoryBytes, 0u);
                ASSERT_FALSE(r.stats.mapping.kernels.empty());
            }
        }
    }
}

void validateMappingOf(const char* algorithm, const char* mapping, uint32_t kernels) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(algorithm);
    st.mapping.id = parseMapping(mapping);
    st.mapping.kernels = kernels;
    st.iterations = 1;
    validateSettings(st);
}

TEST(MappingsBidir, MappingOfAnotherAlgorithmIsRejected) {
    EXPECT_THROW(validateMappingOf("bpt", "vcm-sk", 0), std::invalid_argument);
    EXPECT_THROW(validateMappingOf("vcm", "naive-bpt", 0), std::invalid_argument);
    EXPECT_THROW(validateMappingOf("pt", "ppm", 0), std::invalid_argument);
    EXPECT_THROW(validateMappingOf("lvc-bpt", "lvc-bpt-sk", 2), std::invalid_argument);
    EXPECT_THROW(validateMappingOf("vcm", "lvc-bpt-mk", 0), std::invalid_argument);
    EXPECT_NO_THROW(validateMappingOf("sppm", "sppm", 0));
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 16;
    s.camera.height = 16;
    RenderSettings st;
    st.algorithm = parseAlgorithm("vcm");
    st.iterations = 1;
    st.mapping.id = parseMapping("vcm-sk");
    st.mapping.pathsPerFrame = 100;  // a frame is one iteration of 256 paths
    EXPECT_THROW(renderProgressive(s, st), std::invalid_argument);
}

const KernelStats& kernel(const MappingStats& m, const std::string& name) {
    for (const KernelStats& k : m.kernels)
        if (k.name == name) return k;
    throw std::runtime_error("no kernel " + name);
}

// NaiveBPT's two loops (thesis line 4190): a warp's loop lasts until its longest sub-path ends, so the
// lanes alive at depth d fall with d; the persistent lanes of LVC-BPTsk / VCMsk take a new path when theirs
// ends and stay near 100 % until the queue drains (RegenerationPTsk).
TEST(MappingsBidir, NaiveBptUtilizationFallsWithDepth) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 64;
    s.camera.height = 64;
    const RenderResult naive = render(s, "bpt", "naive-bpt", 0, 1);
    const RenderResult lvc = render(s, "lvc-bpt", "lvc-bpt-sk", 1024, 1);
    const RenderResult vcm = render(s, "vcm", "vcm-sk", 1024, 1);
    for (const char* loop : {"bpt:light", "bpt:camera"}) {
        const KernelStats& k = kernel(naive.stats.mapping, loop);
        ASSERT_GE(k.perStep.size(), 5u) << loop;
        EXPECT_DOUBLE_EQ(KernelStats::utilization(k.perStep[0]), 1.0) << loop;
        for (size_t d = 1; d < 5; ++d)
            EXPECT_LE(KernelStats::utilization(k.perStep[d]), KernelStats::utilization(k.perStep[d - 1])) << loop;
        EXPECT_LT(KernelStats::utilization(k.perStep[4]), 0.75) << loop;
    }
    const double naiveCamera = KernelStats::utilization(kernel(naive.stats.mapping, "bpt:camera").total);
    const double naiveLight = KernelStats::utilization(kernel(naive.stats.mapping, "bpt:light").total);
    for (const RenderResult* r : {&lvc, &vcm}) {
        EXPECT_GT(KernelStats::utilization(kernel(r->stats.mapping, "camera").total), naiveCamera + 0.1);
        EXPECT_GT(KernelStats::utilization(kernel(r->stats.mapping, "light").total), naiveLight + 0.1);
        EXPECT_EQ(kernel(r->stats.mapping, "light").launches, 1u);
        EXPECT_EQ(kernel(r->stats.mapping, "prepare").launches, 1u);
    }
}

// LVC-BPTmk / VCMmk's camera pass on StreamingPTmk: each extend launch runs over the live camera paths
// compacted by the previous one and the pixels regenerated behind them, each shadow launch over the queued
// rays, so no launch leaves more than one partial warp (RegenerationPTmk's pool, before, launched every slot,
// idle or not); the paths left at a vertex are what the next launches run over.
TEST(MappingsBidir, StreamingCameraPoolLeavesAtMostOnePartialWarpPerLaunch) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 64;
    s.camera.height = 64;
    for (const char* m : {"lvc-bpt-mk", "vcm-mk"}) {
        const RenderResult r = render(s, m[0] == 'l' ? "lvc-bpt" : "vcm", m, 512, 1);
        const MappingStats& ms = r.stats.mapping;
        for (const char* name : {"extend", "shadow"}) {
            const KernelStats& k = kernel(ms, name);
            ASSERT_GE(k.perStep.size(), 8u) << m << " " << name;
            ASSERT_LT(k.perStep.size(), size_t(kMaxSteps)) << "one record per launch";
            for (size_t i = 0; i < k.perStep.size(); ++i) {
                const LaunchRecord& x = k.perStep[i];
                EXPECT_LT(x.activeWarps * kWarpSize - x.activeLanes, kWarpSize) << m << " " << name << " launch " << i;
            }
        }
        // Launch i + 1 of extend runs the paths launch i left at a vertex plus the regenerated ones: every
        // pixel is started once, so the lanes of all launches are the pixels plus the live paths carried.
        const KernelStats& e = kernel(ms, "extend");
        uint64_t lanes = 0, carried = 0;
        for (const LaunchRecord& x : e.perStep) lanes += x.activeLanes;
        for (size_t i = 0; i + 1 < ms.liveAfterStep.size(); ++i) carried += uint64_t(ms.liveAfterStep[i]);
        EXPECT_EQ(lanes, 64u * 64u + carried) << m;
    }
}

}  // namespace
}  // namespace rl
