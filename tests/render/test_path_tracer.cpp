// Path tracer: analytic cases (constant environment, white furnace),
// determinism, and agreement with SmallVCM's reference of smallvcm:1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "core/image.h"
#include "core/image_ops.h"
#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

// A closed cube [-1,1]^3 whose faces point inward, all of one diffuse
// material of albedo `albedo` and uniform emission `le`.
Scene furnaceCube(float albedo, float le, int size) {
    Scene s;
    s.name = "furnace";
    Material m;
    m.type = BsdfType::Diffuse;
    m.diffuse = Vec3(albedo);
    m.twoSided = 0;
    s.addMaterial(m, "white");
    Mesh mesh;
    mesh.name = "cube";
    // Corners, then two triangles per face wound so that the normal points inside.
    for (int i = 0; i < 8; ++i)
        mesh.positions.push_back(Vec3(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f));
    const uint32_t quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (auto& q : quads) {
        for (uint32_t k : {q[0], q[1], q[2], q[0], q[2], q[3]}) mesh.indices.push_back(k);
    }
    mesh.triangleMaterial.assign(12, 0);
    s.meshes.push_back(mesh);
    MeshInstance inst;
    inst.emission = Vec3(le);
    s.instances.push_back(inst);
    s.camera.width = s.camera.height = size;
    s.camera.setLookDirection(Vec3(0.1f, -0.2f, 0.05f), Vec3(0.3f, 1.f, 0.2f), Vec3(0, 0, 1), 70.f);
    s.finalize();
    return s;
}

TEST(PathTracer, FurnaceCubeWindingPointsInside) {
    warningsQuiet() = true;
    Scene s = furnaceCube(0.5f, 1.f, 8);
    SceneView v = s.view();
    ASSERT_EQ(v.numLights, 12u);
    for (uint32_t i = 0; i < v.numLights; ++i) {
        const Light& l = v.lights[i];
        Vec3 centroid = l.p0 + (l.e1 + l.e2) / 3.f;
        EXPECT_LT(dot(l.normal, centroid), 0.f) << "light " << i << " faces outward";
    }
}

// White furnace: inside a closed enclosure of albedo a and emission Le the
// radiance is Le / (1 - a) everywhere (Neumann series of the rendering
// equation). The tolerance is 4.5 standard errors of the image mean, the
// standard error estimated from the per-pixel spread.
void expectFurnace(float albedo, MisHeuristic heuristic) {
    warningsQuiet() = true;
    Scene s = furnaceCube(albedo, 1.f, 64);
    RenderSettings st;
    st.iterations = 16;
    st.heuristic = heuristic;
    RenderResult r = renderProgressive(s, st);
    const double expected = 1.0 / (1.0 - albedo);
    for (int c = 0; c < 3; ++c) {
        MeanAndError m = pixelMeanAndError(r.image, c);
        EXPECT_NEAR(m.mean, expected, 4.5 * m.standardError)
            << "albedo " << albedo << " channel " << c << " standard error " << m.standardError;
    }
    EXPECT_EQ(r.stats.droppedSamples, 0u);
}

TEST(PathTracer, WhiteFurnaceAlbedoHalfPower) { expectFurnace(0.5f, MisHeuristic::Power); }
TEST(PathTracer, WhiteFurnaceAlbedoHalfBalance) { expectFurnace(0.5f, MisHeuristic::Balance); }
TEST(PathTracer, WhiteFurnaceAlbedo09) { expectFurnace(0.9f, MisHeuristic::Power); }

// A camera in empty space under a constant environment sees exactly it.
TEST(PathTracer, ConstantEnvironmentInsideNothing) {
    warningsQuiet() = true;
    Scene s;
    s.name = "empty";
    Light env;
    env.type = LightType::Constant;
    env.radiance = Vec3(0.25f, 0.5f, 2.f);
    s.lights.push_back(env);
    s.camera.width = 16;
    s.camera.height = 12;
    s.finalize();
    RenderSettings st;
    st.iterations = 3;
    RenderResult r = renderProgressive(s, st);
    for (size_t i = 0; i < r.image.rgb.size(); i += 3) {
        ASSERT_FLOAT_EQ(r.image.rgb[i], 0.25f);
        ASSERT_FLOAT_EQ(r.image.rgb[i + 1], 0.5f);
        ASSERT_FLOAT_EQ(r.image.rgb[i + 2], 2.f);
    }
}

// The image depends only on the seed and the iteration count.
TEST(PathTracer, DeterministicAcrossThreadCounts) {
    Scene s = smallScene("smallvcm:0", 64);
    RenderSettings st;
    st.iterations = 4;
    st.seed = 7;
    st.threads = 1;
    Image a = renderProgressive(s, st).image;
    st.threads = 2;
    Image b = renderProgressive(s, st).image;
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    EXPECT_EQ(0, std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)));
    st.seed = 8;
    Image c = renderProgressive(s, st).image;
    EXPECT_NE(0, std::memcmp(a.rgb.data(), c.rgb.data(), a.rgb.size() * sizeof(float)));
}

// Independent estimates with Embree and with raylab's own BVH (different
// seeds) agree block by block within their standard errors.
TEST(PathTracer, EmbreeAndOwnBvhAgree) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = s.camera.height = 64;
    SceneView v = s.view();
    RenderSettings st;
    PathTracerParams pa = pathTracerParams(s, st), pb = pa;
    pb.seed = 1234;
    EmbreeScene embree(v);
    EmbreeTracer et = embree.tracer();
    Bvh bvh = buildBvh(v);
    BvhTracer bt{bvh.view()};
    const uint32_t n = 64;
    PixelEstimate a = estimatePixels(
        64, 64, 0, n, [&](uint32_t x, uint32_t y, uint32_t it) { return tracePath(v, et, pa, x, y, it).radiance; });
    PixelEstimate b = estimatePixels(
        64, 64, 0, n, [&](uint32_t x, uint32_t y, uint32_t it) { return tracePath(v, bt, pb, x, y, it).radiance; });
    BlockTestResult r = blockZTest(a.mean, a.varianceOfMean, b.mean, &b.varianceOfMean, 64, 64, 8);
    ASSERT_GT(r.blocks, 100);
    EXPECT_LT(r.maxAbsZ, sidakThreshold(1e-3, r.blocks)) << r.worst;
}

// smallvcm:1 rendered by PT agrees with SmallVCM's own VCM reference, block by
// block, within the combined standard error of both. The mirror sphere makes
// caustics that PT finds only by BSDF sampling: a heavy-tailed estimator whose
// sample variance is trustworthy only with enough samples per block, hence
// 64x64-pixel blocks and 64 iterations (2.6e5 paths per block).
TEST(PathTracer, AgreesWithSmallVcmReference) {
    warningsQuiet() = true;
    Image ref = loadImage(std::string(RAYLAB_SHARED_SCENES) + "/smallvcm-cornell/ref-smallvcm1-vcm.hdr");
    Scene s = loadScene("smallvcm:1");
    ASSERT_EQ(ref.width, s.camera.width);
    ASSERT_EQ(ref.height, s.camera.height);
    SceneView v = s.view();
    RenderSettings st;
    st.maxDepth = 10;  // SmallVCM's setting for its reference
    PathTracerParams p = pathTracerParams(s, st);
    EmbreeScene embree(v);
    EmbreeTracer tracer = embree.tracer();
    PixelEstimate e = estimatePixels(v.camera.width, v.camera.height, 0, 64, [&](uint32_t x, uint32_t y, uint32_t it) {
        return tracePath(v, tracer, p, x, y, it).radiance;
    });
    std::vector<double> refMean(ref.rgb.begin(), ref.rgb.end());
    std::vector<double> refVar = residualNoiseVariance(ref);
    BlockTestResult r = blockZTest(e.mean, e.varianceOfMean, refMean, &refVar, ref.width, ref.height, 64);
    ASSERT_GT(r.blocks, 150);
    EXPECT_LT(r.maxAbsZ, sidakThreshold(1e-3, r.blocks)) << r.worst;
}

// Bitterli's Cornell box (Mitsuba XML) agrees with Tungsten's reference render
// (1024x1024, 64 bounces = max_depth 65), compared at 128x128: our pixels
// cover 8x8 reference pixels, so the reference is box-downsampled to match.
// Tungsten used a tent filter; its blur moves energy only across the few
// pixels at edges, which 32x32-pixel blocks average out.
TEST(PathTracer, AgreesWithTungstenReferenceOfBitterliBox) {
    warningsQuiet() = true;
    Image full = loadImage(std::string(RAYLAB_SHARED_SCENES) + "/bitterli-cornell-box/TungstenRender.exr");
    ASSERT_EQ(full.width, 1024);
    Image ref = downsample(full, 8);
    Scene s = loadScene(std::string(RAYLAB_SHARED_SCENES) + "/bitterli-cornell-box/scene.xml");
    s.camera.width = s.camera.height = 128;
    SceneView v = s.view();
    RenderSettings st;
    st.maxDepth = 65;
    PathTracerParams p = pathTracerParams(s, st);
    EmbreeScene embree(v);
    EmbreeTracer tracer = embree.tracer();
    PixelEstimate e = estimatePixels(128, 128, 0, 256, [&](uint32_t x, uint32_t y, uint32_t it) {
        return tracePath(v, tracer, p, x, y, it).radiance;
    });
    std::vector<double> refMean(ref.rgb.begin(), ref.rgb.end());
    std::vector<double> refVar = residualNoiseVariance(ref);
    BlockTestResult r = blockZTest(e.mean, e.varianceOfMean, refMean, &refVar, 128, 128, 32);
    ASSERT_EQ(r.blocks, 48);
    EXPECT_LT(r.maxAbsZ, sidakThreshold(1e-3, r.blocks)) << r.worst;
}

}  // namespace
}  // namespace rl
