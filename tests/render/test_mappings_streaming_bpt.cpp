// The BPT mappings with estimators of their own (streaming-bpt, multi-bpt):
// block z-tests against --algo bpt of another seed, the per-block variance
// from independent iterations (Šidák threshold at family-wise 1e-3); the
// white furnace; the 60 % rule from the statistics; and a negative control
// (another --max-depth) showing the test rejects a different image.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

constexpr int kSize = 32, kBlock = 8;
constexpr uint32_t kIterations = 512;

RenderSettings bptSettings(uint32_t seed, const std::string& mapping = "", uint32_t pool = 0) {
    RenderSettings st;
    st.algorithm = parseAlgorithm("bpt");
    st.seed = seed;
    st.mapping.id = parseMapping(mapping);
    st.mapping.poolSize = pool;
    return st;
}

PixelEstimate bptEstimate(const Scene& s, const RenderSettings& st, uint32_t iterations) {
    return iterationEstimate(s, st, iterations);
}

// The mapping's iterations: all of them, and the even / odd ones apart (multi-bpt's two phases).
struct MappingRun {
    PixelEstimate all, even, odd;
    MappingStats stats;
};

MappingRun mappingRun(const Scene& s, const RenderSettings& st, uint32_t iterations) {
    IterationRenderer r(s, st);
    PixelMoments all(r.width(), r.height()), even(r.width(), r.height()), odd(r.width(), r.height());
    std::vector<float> frame;
    for (uint32_t it = 0; it < iterations; ++it) {
        r.iterate(it, frame);
        all.add(frame);
        (it % 2 ? odd : even).add(frame);
    }
    return {all.estimate(), even.estimate(), odd.estimate(), r.mappingStats()};
}

BlockTestResult zTest(const PixelEstimate& a, const PixelEstimate& b) {
    return blockZTest(a.mean, a.varianceOfMean, b.mean, &b.varianceOfMean, a.width, a.height, kBlock);
}

void expectAgree(const PixelEstimate& a, const PixelEstimate& b, const std::string& what) {
    BlockTestResult r = zTest(a, b);
    ASSERT_GT(r.blocks, 0) << what;
    const double threshold = sidakThreshold(1e-3, r.blocks);
    EXPECT_LT(r.maxAbsZ, threshold) << what << ": " << r.worst;
    std::printf("%s: max |z| %.2f of %d blocks (threshold %.2f)\n", what.c_str(), r.maxAbsZ, r.blocks, threshold);
}

TEST(StreamingBptMapping, AgreesWithBpt) {
    Scene s = smallScene("smallvcm:1");
    PixelEstimate ref = bptEstimate(s, bptSettings(7), kIterations);
    // A pool of a quarter of the pairs: threads are regenerated after each connection stage.
    MappingRun run = mappingRun(s, bptSettings(1, "streaming-bpt", kSize * kSize / 4), kIterations);
    expectAgree(run.all, ref, "streaming-bpt vs bpt (seed 7)");
}

// StreamingBPT computes BPT's estimator with BPT's random numbers (thesis line 4286: it "only limits the
// maximum path length"), so with the same seed each pixel is bpt's up to the order of the float additions:
// a sum of n non-negative terms in another order differs by at most (n - 1) 2^-24 of it, n < 4096 here.
TEST(StreamingBptMapping, SameSeedIsBptSampleForSample) {
    Scene s = smallScene("smallvcm:1");
    IterationRenderer ref(s, bptSettings(5));
    IterationRenderer map(s, bptSettings(5, "streaming-bpt", kSize * kSize / 4));
    std::vector<float> a, b;
    const double bound = 4096.0 * std::ldexp(1.0, -24);
    for (uint32_t it = 0; it < 4; ++it) {
        ref.iterate(it, b);
        map.iterate(it, a);
        size_t off = 0;
        for (size_t i = 0; i < a.size(); ++i) off += std::fabs(a[i] - b[i]) > bound * (a[i] + b[i]) + 1e-30;
        EXPECT_EQ(off, 0u) << "iteration " << it;
    }
}

TEST(MultiBptMapping, BothPhasesAgreeWithBpt) {
    Scene s = smallScene("smallvcm:1");
    PixelEstimate ref = bptEstimate(s, bptSettings(7), kIterations);
    MappingRun run = mappingRun(s, bptSettings(1, "multi-bpt", kSize * kSize / 4), 2 * kIterations);
    expectAgree(run.even, ref, "multi-bpt, camera sub-path per light vertex, vs bpt (seed 7)");
    expectAgree(run.odd, ref, "multi-bpt, light sub-path per camera vertex, vs bpt (seed 7)");
    expectAgree(run.all, ref, "multi-bpt, both alternating, vs bpt (seed 7)");
}

// The control: bpt with another maximum path length is another image, and the same test must say so.
TEST(StreamingBptMapping, NegativeControlOtherMaxDepthIsRejected) {
    Scene s = smallScene("smallvcm:1");
    RenderSettings shallow = bptSettings(1, "streaming-bpt", kSize * kSize / 4);
    shallow.maxDepth = 3;
    MappingRun run = mappingRun(s, shallow, kIterations);
    BlockTestResult r = zTest(run.all, bptEstimate(s, bptSettings(7), kIterations));
    EXPECT_GT(r.maxAbsZ, sidakThreshold(1e-3, r.blocks)) << r.worst;
    std::printf("max depth 3 vs 10: max |z| %.2f (threshold %.2f)\n", r.maxAbsZ, sidakThreshold(1e-3, r.blocks));
}

// Thesis lines 4021, 4049: the connection stage starts when more than 60 % of the threads have both sub-paths
// terminated, or when no sub-path is left to extend (the frame's tail).
TEST(StreamingBptMapping, ConnectionStageOnlyAfterSixtyPercentTerminated) {
    Scene s = smallScene("smallvcm:1");
    const uint32_t pool = kSize * kSize / 8;
    MappingRun run = mappingRun(s, bptSettings(1, "streaming-bpt", pool), 4);
    const MappingStats& ms = run.stats;
    ASSERT_FALSE(ms.connectionStages.empty());
    size_t regular = 0;
    for (const auto& stage : ms.connectionStages) {
        if (!stage.second) {
            EXPECT_GT(stage.first, 0.6);
            ++regular;
        }
        EXPECT_LE(stage.first, 1.0);
    }
    EXPECT_GE(regular, 4u * 4u);  // 1024 pairs through 128 threads: several stages per frame
    // The connect-select kernel's active lanes are those terminated threads.
    ASSERT_EQ(ms.kernels.size(), 5u);
    EXPECT_EQ(ms.kernels[3].name, "connect-select");
    EXPECT_EQ(ms.kernels[3].launches, ms.connectionStages.size());
    EXPECT_EQ(ms.kernels[4].name, "connect");
    EXPECT_GT(ms.kernels[4].total.shadowRays, 0u);
    EXPECT_EQ(ms.poolSize, pool);
}

// White furnace of albedo 1/2, paths of at most D = 8 segments: L = sum_{k < D} a^k everywhere.
TEST(StreamingBptMapping, WhiteFurnace) {
    Scene s = smallScene("furnace:0.5", 16);
    const uint32_t depth = 8;
    double expected = 0.0;
    for (uint32_t k = 0; k < depth; ++k) expected += std::pow(0.5, k);
    for (const char* m : {"streaming-bpt", "multi-bpt"}) {
        RenderSettings st = bptSettings(3, m, 64);
        st.maxDepth = depth;
        st.iterations = 16;
        RenderResult r = renderProgressive(s, st);
        for (int c = 0; c < 3; ++c) {
            MeanAndError e = pixelMeanAndError(r.image, c);
            EXPECT_NEAR(e.mean, expected, sidakThreshold(1e-3, 6) * e.standardError) << m << " channel " << c;
        }
        EXPECT_EQ(r.stats.mapping.mapping, m);
    }
}

}  // namespace
}  // namespace rl
