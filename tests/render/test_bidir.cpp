// Bidirectional algorithms: the unbiased ones (lt, bpt, lvc-bpt, vcm without
// merging) agree with each other and with PT block by block, tolerances from
// the per-pixel variances (Šidák-corrected); determinism under --seed.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "accel/embree_tracer.h"
#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

constexpr int kSize = 32;

// Per-pixel mean and variance of the mean over `iterations` independent iterations.
PixelEstimate bidirEstimate(const Scene& s, RenderSettings st, uint32_t iterations) {
    st.threads = 0;
    return iterationEstimate(s, st, iterations);
}

PixelEstimate ptEstimate(const Scene& s, uint32_t iterations, uint32_t seed) {
    SceneView v = s.view();
    RenderSettings st;
    st.seed = seed;
    PathTracerParams p = pathTracerParams(s, st);
    EmbreeScene embree(v);
    EmbreeTracer tracer = embree.tracer();
    return estimatePixels(v.camera.width, v.camera.height, 0, iterations, [&](uint32_t x, uint32_t y, uint32_t it) {
        return tracePath(v, tracer, p, x, y, it).radiance;
    });
}

void expectAgree(const PixelEstimate& a, const PixelEstimate& b, int block, const std::string& what) {
    BlockTestResult r = blockZTest(a.mean, a.varianceOfMean, b.mean, &b.varianceOfMean, a.width, a.height, block);
    ASSERT_GT(r.blocks, 0) << what;
    EXPECT_LT(r.maxAbsZ, sidakThreshold(1e-3, r.blocks)) << what << ": " << r.worst;
    std::printf("%s: max z %.2f of %d blocks (threshold %.2f)\n", what.c_str(), r.maxAbsZ, r.blocks,
                sidakThreshold(1e-3, r.blocks));
}

RenderSettings algo(const std::string& name, uint32_t seed = 1) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(name);
    st.seed = seed;
    return st;
}

// Scenes with an area light or a sky: PT is a valid reference. With delta lights (scenes 0, 2) PT cannot see
// caustics of the glass sphere, so bpt is the reference there.
void checkUnbiased(const std::string& spec, bool ptValid, uint32_t iterations) {
    Scene s = smallScene(spec);
    PixelEstimate ref = ptValid ? ptEstimate(s, iterations, 7) : bidirEstimate(s, algo("bpt", 7), iterations);
    if (!ptValid) expectAgree(bidirEstimate(s, algo("bpt"), iterations), ref, 16, spec + " bpt vs bpt (seed 7)");
    if (ptValid) expectAgree(bidirEstimate(s, algo("bpt"), iterations), ref, 16, spec + " bpt");
    expectAgree(bidirEstimate(s, algo("lvc-bpt"), iterations), ref, 16, spec + " lvc-bpt");
    RenderSettings noMerge = algo("vcm");
    noMerge.vcmMerging = false;
    expectAgree(bidirEstimate(s, noMerge, iterations), ref, 16, spec + " vcm without merging");
}

TEST(Bidir, UnbiasedAgreeSmallVcm0) { checkUnbiased("smallvcm:0", false, 512); }
TEST(Bidir, UnbiasedAgreeSmallVcm1) { checkUnbiased("smallvcm:1", true, 512); }
TEST(Bidir, UnbiasedAgreeSmallVcm2) { checkUnbiased("smallvcm:2", false, 512); }
TEST(Bidir, UnbiasedAgreeSmallVcm3) { checkUnbiased("smallvcm:3", true, 512); }
TEST(Bidir, UnbiasedAgreeBitterliBox) {
    checkUnbiased(std::string(RAYLAB_SHARED_SCENES) + "/bitterli-cornell-box/scene.xml", true, 256);
}

// Light tracing cannot see specular surfaces directly (a pinhole never receives L..S-E paths), so it is tested
// with the spheres made diffuse: then it must agree with PT (area light) and with BPT (point light).
Scene diffuseOnly(const std::string& spec) {
    Scene s = smallScene(spec);
    for (Material& m : s.materials)
        if (isPurelySpecular(m)) {
            m.type = BsdfType::Diffuse;
            m.diffuse = Vec3(0.5f);
        }
    return s;
}

TEST(Bidir, LightTracingAgreesWithPtAreaLight) {
    Scene s = diffuseOnly("smallvcm:1");
    expectAgree(bidirEstimate(s, algo("lt"), 512), ptEstimate(s, 512, 3), 16, "lt vs pt");
}

TEST(Bidir, LightTracingAgreesWithBptPointLight) {
    Scene s = diffuseOnly("smallvcm:2");
    expectAgree(bidirEstimate(s, algo("lt"), 512), bidirEstimate(s, algo("bpt", 9), 512), 16, "lt vs bpt");
}

TEST(Bidir, DeterministicAcrossThreadCounts) {
    Scene s = smallScene("smallvcm:0");
    for (const char* a : {"vcm", "bpt", "lt", "ppm"}) {
        RenderSettings st = algo(a);
        st.iterations = 3;
        st.threads = 1;
        RenderResult one = renderProgressive(s, st);
        st.threads = 2;
        RenderResult two = renderProgressive(s, st);
        ASSERT_EQ(one.image.rgb.size(), two.image.rgb.size());
        EXPECT_TRUE(one.image.rgb == two.image.rgb) << a;
        st.seed = 2;
        RenderResult other = renderProgressive(s, st);
        EXPECT_FALSE(one.image.rgb == other.image.rgb) << a << ": the seed changes nothing";
    }
}

TEST(Bidir, StatisticsAreReported) {
    Scene s = smallScene("smallvcm:1");
    RenderSettings st = algo("vcm");
    st.iterations = 2;
    RenderResult r = renderProgressive(s, st);
    ASSERT_EQ(r.stats.bidir.size(), 2u);
    const BidirIterationStats& b = r.stats.bidir[1];
    EXPECT_GT(b.lightVertexBytes, 0u);
    EXPECT_GT(b.gridBytes, 0u);
    EXPECT_GT(b.connections, 0u);
    EXPECT_GT(b.merges, 0u);
    EXPECT_GT(r.stats.averageLightPathLength, 0.0);
    EXPECT_LT(b.radius, r.stats.bidir[0].radius);
}

// An undersized cache drops vertices: they are counted, and the cache grows so that the next iteration keeps all.
TEST(Bidir, CacheOverflowIsCountedAndGrows) {
    Scene s = smallScene("smallvcm:1");
    RenderSettings st = algo("lvc-bpt");
    IterationRenderer r(s, st);
    std::vector<float> frame;
    uint64_t dropped = 0;
    BidirIterationStats last;
    for (uint32_t it = 0; it < 40; ++it) {
        last = r.iterate(it, frame);
        dropped += last.droppedVertices;
        if (last.droppedVertices) {
            BidirIterationStats next = r.iterate(it + 1, frame);
            EXPECT_GT(next.cacheCapacity, last.cacheCapacity);
        }
    }
    SUCCEED() << dropped << " vertices dropped over 40 iterations";
}

}  // namespace
}  // namespace rl
