// The PT mappings of render/mapping/ (thesis 4.3): each computes tracePath's
// estimator with tracePath's random numbers, so its image must equal the
// reference renderer's bit for bit (the film adds each pixel's paths in path
// order, as the reference adds its iterations); a wrong --mapping for the
// algorithm is rejected; the SIMT statistics show naive PT's utilization
// falling with depth (the thesis's 100 % / 50 % / 25 % argument).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/log.h"
#include "render/driver/driver.h"
#include "render_compare.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

struct Case {
    const char* mapping;
    uint32_t kernels;
};
const Case kCases[] = {{"naive-mk", 0},        {"naive-sk", 0},        {"regeneration-mk", 1}, {"regeneration-mk", 2},
                       {"regeneration-mk", 3}, {"regeneration-sk", 0}, {"streaming-mk", 1},    {"streaming-mk", 2},
                       {"streaming-mk", 3},    {"streaming-mk", 4}};

RenderResult render(const Scene& s, const char* mapping, uint32_t kernels, uint64_t pathsPerFrame, uint32_t pool,
                    const char* accel = "bvh") {
    RenderSettings st;
    st.accel = parseAccel(accel);
    st.iterations = 3;
    st.seed = 11;
    st.mapping.id = parseMapping(mapping ? mapping : "");
    st.mapping.kernels = kernels;
    st.mapping.pathsPerFrame = pathsPerFrame;
    st.mapping.poolSize = pool;
    return renderProgressive(s, st);
}

// smallvcm:1 (mirror and glass spheres: delta BSDFs, paths of very different lengths).
// Frames of one path per pixel (the reference's iterations), and frames of 700 paths with a
// 96-lane pool: frames straddle iterations, the pool regenerates many times per frame.
TEST(Mappings, EveryPtMappingReproducesTheReferenceBitwise) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 64;
    s.camera.height = 48;
    const RenderResult ref = render(s, nullptr, 0, 0, 0);
    ASSERT_GT(ref.stats.shadowRays, 0u);
    for (const Case& c : kCases)
        for (uint64_t ppf : {uint64_t(0), uint64_t(700)}) {
            const RenderResult r = render(s, c.mapping, c.kernels, ppf, ppf ? 96 : 0);
            expectSameRender(ref, r,
                             std::string(c.mapping) + " kernels " + std::to_string(c.kernels) + " paths/frame " +
                                 std::to_string(ppf));
            uint64_t rays = 0, shadowRays = 0;
            for (const KernelStats& k : r.stats.mapping.kernels) rays += k.total.rays, shadowRays += k.total.shadowRays;
            EXPECT_EQ(rays, ref.stats.rays) << c.mapping;
            EXPECT_EQ(shadowRays, ref.stats.shadowRays) << c.mapping;
        }
}

// Embree as the ray caster: the same holds (the mappings are templates over it).
TEST(Mappings, StreamingWithEmbreeReproducesTheReference) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:0");
    s.camera.width = s.camera.height = 24;
    expectSameRender(render(s, nullptr, 0, 0, 0, "embree"), render(s, "streaming-mk", 2, 500, 64, "embree"),
                     "streaming-mk/embree");
}

TEST(Mappings, MappingOfAnotherAlgorithmIsRejected) {
    Scene s = smallScene("smallvcm:0", 8);
    RenderSettings st;
    st.iterations = 1;
    st.algorithm = parseAlgorithm("bpt");
    st.mapping.id = parseMapping("naive-mk");
    try {
        renderProgressive(s, st);
        FAIL() << "naive-mk accepted for --algo bpt";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("maps --algo pt, not --algo bpt"), std::string::npos) << e.what();
    }
    st.algorithm = parseAlgorithm("pt");
    EXPECT_THROW(parseMapping("streaming-bpt-nonexistent"), std::invalid_argument);
    st.mapping.id = parseMapping("naive-mk");
    st.mapping.kernels = 2;  // --kernels belongs to regeneration-mk and streaming-mk
    EXPECT_THROW(renderProgressive(s, st), std::invalid_argument);
    st.mapping.id = parseMapping("streaming-mk");
    st.mapping.kernels = 5;
    EXPECT_THROW(renderProgressive(s, st), std::invalid_argument);
    st.mapping.id = parseMapping("regeneration-mk");
    st.mapping.kernels = 4;  // the split-off ray cast exists for streaming-mk only
    EXPECT_THROW(renderProgressive(s, st), std::invalid_argument);
}

const KernelStats& kernelNamed(const MappingStats& m, const std::string& name) {
    for (const KernelStats& k : m.kernels)
        if (k.name == name) return k;
    throw std::runtime_error("no kernel " + name + " in " + m.mapping);
}

// White furnace of albedo 1/2: every camera ray hits, and Russian roulette by
// albedo ends each path at each vertex with probability 1/2, so before the
// extend launch of step d a lane of naive-mk is live with probability
// q = 2^-d. A warp executes when one of its 32 lanes is live, so the expected
// lane utilization is u_d = q / (1 - (1 - q)^32): 1, 1/2, 1/4, 0.125, 0.072,
// 0.049 (the thesis's 100 % / 50 % / 25 %). The measured values lie within
// 4.5 standard errors (binomial, sqrt(u (1 - u) / lanes of executed warps))
// of u_d, and consecutive u_d differ by more than 4.5 of them at this size.
TEST(Mappings, NaiveUtilizationFallsWithDepthAndRegenerationKeepsItUp) {
    warningsQuiet() = true;
    Scene s = loadScene("furnace:0.5");
    s.camera.width = s.camera.height = 64;
    RenderSettings st;
    st.accel = parseAccel("bvh");
    st.iterations = 4;
    st.mapping.id = parseMapping("naive-mk");
    const RenderResult naive = renderProgressive(s, st);
    const KernelStats& extend = kernelNamed(naive.stats.mapping, "extend");
    ASSERT_GE(extend.perStep.size(), 6u);
    for (int d = 0; d < 6; ++d) {
        const double q = std::ldexp(1.0, -d);
        const double expected = q / (1.0 - std::pow(1.0 - q, 32.0));
        const LaunchRecord& r = extend.perStep[d];
        const double u = KernelStats::utilization(r);
        const double se = std::sqrt(expected * (1 - expected) / (32.0 * double(r.activeWarps)));
        if (d == 0)
            EXPECT_EQ(u, 1.0);
        else
            EXPECT_NEAR(u, expected, 4.5 * se) << "step " << d;
        if (d > 0) {
            EXPECT_LE(u, KernelStats::utilization(extend.perStep[d - 1])) << "step " << d;
        }
    }
    const double naiveUtil = KernelStats::utilization(extend.total);
    // With a pool much smaller than the frame, regeneration refills lanes until the queue runs dry.
    st.mapping.poolSize = 512;
    st.mapping.id = parseMapping("regeneration-mk");
    const RenderResult regen = renderProgressive(s, st);
    st.mapping.id = parseMapping("streaming-mk");
    const RenderResult stream = renderProgressive(s, st);
    const double regenUtil = KernelStats::utilization(kernelNamed(regen.stats.mapping, "extend").total);
    const double streamUtil = KernelStats::utilization(kernelNamed(stream.stats.mapping, "extend").total);
    EXPECT_LT(naiveUtil, regenUtil);
    EXPECT_LT(regenUtil, streamUtil);
    // Compaction leaves the live paths in lanes [0, n): at most one partial warp per launch
    // (one extend launch per step and frame).
    for (const LaunchRecord& r : kernelNamed(stream.stats.mapping, "extend").perStep)
        EXPECT_LT(r.activeWarps * 32 - r.activeLanes, 32u * st.iterations);
    // Path-state traffic: the multi-kernel mappings store and load it, the single-kernel ones keep it in registers.
    EXPECT_GT(extend.total.bytesLoaded, 0u);
    EXPECT_GT(extend.total.bytesStored, 0u);
    st.mapping.id = parseMapping("regeneration-sk");
    const RenderResult sk = renderProgressive(s, st);
    EXPECT_EQ(kernelNamed(sk.stats.mapping, "path").total.bytesLoaded, 0u);
    EXPECT_EQ(kernelNamed(sk.stats.mapping, "path").launches, 4u);  // one launch per frame
    EXPECT_GT(naive.stats.mapping.memoryBytes, sk.stats.mapping.memoryBytes);
}

// Launches are whole blocks of kLaunchBlockSize threads on both back ends, so a pool or a live count that is
// not a multiple of 128 leaves tail warps without lanes in the last block. They must take no work:
// RegenerationPTsk's tail warp once waited forever for a path it had no lane for (a 100 x 100 image, a pool
// of 200), and StreamingPTmk's persistent ray cast let tail warps trace batches whose counts were dropped.
TEST(Mappings, TailWarpsOfTheLastBlockTakeNoWork) {
    EXPECT_EQ(launchedWarps(200), 8u);  // two blocks: 7 warps hold the 200 lanes, the 8th holds none
    EXPECT_EQ(launchedWarps(128), 4u);
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = s.camera.height = 100;
    const RenderResult ref = render(s, nullptr, 0, 0, 0);
    for (const Case& c : {Case{"regeneration-sk", 0}, Case{"streaming-mk", 4}}) {
        const RenderResult r = render(s, c.mapping, c.kernels, 0, 200);
        expectSameRender(ref, r, c.mapping);
        uint64_t rays = 0;
        for (const KernelStats& k : r.stats.mapping.kernels) rays += k.total.rays;
        EXPECT_EQ(rays, ref.stats.rays) << c.mapping << ": rays traced by tail warps went uncounted";
    }
    // Every warp with lanes asks the queue for paths in its first loop iteration: the 7 warps (224 lanes, the
    // pool in whole warps) are counted there in each of the 3 frames, the tail warp is not.
    const RenderResult sk = render(s, "regeneration-sk", 0, 0, 200);
    EXPECT_EQ(kernelNamed(sk.stats.mapping, "path:regenerate").perStep.at(0).launchedLanes, 3u * 224u);
}

// naive-mk and naive-sk group the same 32 consecutive paths into a warp, so
// at every step the same lanes are live: their per-step counters agree exactly
// (the multi-kernel extend launches and the single kernel's loop iterations).
TEST(Mappings, NaiveMultiAndSingleKernelCountTheSameLanes) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = s.camera.height = 32;
    const RenderResult mk = render(s, "naive-mk", 0, 0, 0), sk = render(s, "naive-sk", 0, 0, 0);
    const KernelStats& a = kernelNamed(mk.stats.mapping, "extend");
    const KernelStats& b = kernelNamed(sk.stats.mapping, "path");
    ASSERT_EQ(a.perStep.size(), b.perStep.size());
    for (size_t d = 0; d < a.perStep.size(); ++d) {
        EXPECT_EQ(a.perStep[d].activeLanes, b.perStep[d].activeLanes) << "step " << d;
        EXPECT_EQ(a.perStep[d].activeWarps, b.perStep[d].activeWarps) << "step " << d;
        EXPECT_EQ(a.perStep[d].rays, b.perStep[d].rays) << "step " << d;
    }
    EXPECT_EQ(b.total.bytesLoaded + b.total.bytesStored, 0u);  // NaivePTsk keeps the state in registers
}

}  // namespace
}  // namespace rl
