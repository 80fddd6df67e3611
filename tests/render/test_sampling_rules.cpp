// --sampler, --rr / --rr-depth and --light-select (docs/render.md, docs/lights.md): every rule converges
// to the same image (block z-tests with variances from independent iterations or seeds, Šidák-corrected),
// the non-default rules lower the error at equal samples where they should (by more than the noise of
// the variance estimates), images are independent of the thread count, and the options are refused
// where they are not implemented.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/driver/driver.h"
#include "scene/distribution.h"
#include "stats_util.h"

using namespace rl;

namespace {

// A grey floor lit by four emitters whose powers span two orders of magnitude: two spheres, a small
// quad and a point light (Mitsuba 3 XML, written into the test's temporary folder); with `oneLight`, by
// the bright sphere alone (direct light only: the simple scene of the sampler comparison).
Scene lightsScene(int size = 16, bool oneLight = false) {
    const std::string path = ::testing::TempDir() + "/raylab_lights_scene.xml";
    const std::string others = R"(
  <shape type="sphere"><point name="center" x="1.2" y="0.8" z="0.5"/><float name="radius" value="0.3"/>
    <emitter type="area"><rgb name="radiance" value="0.5"/></emitter></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/>
    <translate x="0" y="1.5" z="-1"/></transform><emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
  <emitter type="point"><point name="position" x="0.5" y="1" z="1.5"/><rgb name="intensity" value="0.3"/></emitter>)";
    std::ofstream(path) << R"(<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="50"/>
    <transform name="to_world"><lookat origin="0, 3, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/></film>
  </sensor>
  <bsdf type="diffuse" id="grey"><rgb name="reflectance" value="0.6"/></bsdf>
  <shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
    <ref id="grey"/></shape>
  <shape type="sphere"><point name="center" x="-0.3" y="0.6" z="0"/><float name="radius" value="0.15"/>
    <emitter type="area"><rgb name="radiance" value="100"/></emitter></shape>)"
                        << (oneLight ? "" : others) << "\n</scene>\n";
    Scene s = smallScene(path, size);
    std::filesystem::remove(path);
    return s;
}

RenderSettings settingsFor(Algorithm a) {
    RenderSettings st;
    st.algorithm = a;
    st.iterations = 1;
    return st;
}

// Per-pixel means over `seeds` independent renders of `spp` iterations each, with the variance of that
// mean from the spread between seeds: the honest error of a quasi-Monte Carlo estimate, whose iterations
// within one seed are not independent.
PixelEstimate seedReplicates(const Scene& scene, RenderSettings st, uint32_t seeds, uint32_t spp) {
    PixelMoments moments(scene.camera.width, scene.camera.height);
    std::vector<float> frame;
    for (uint32_t k = 0; k < seeds; ++k) {
        st.seed = 1000 + k;
        IterationRenderer r(scene, st);
        std::vector<double> sum;
        for (uint32_t it = 0; it < spp; ++it) {
            r.iterate(it, frame);
            sum.resize(frame.size(), 0.0);
            for (size_t i = 0; i < frame.size(); ++i) sum[i] += frame[i];
        }
        for (double& v : sum) v /= spp;
        moments.add(sum);
    }
    return moments.estimate();
}

void expectSameImage(const PixelEstimate& a, const PixelEstimate& b, int block, const std::string& what) {
    BlockTestResult r = blockZTest(a.mean, a.varianceOfMean, b.mean, &b.varianceOfMean, a.width, a.height, block);
    ASSERT_GT(r.blocks, 0) << what;
    EXPECT_LT(r.maxAbsZ, sidakThreshold(1e-3, r.blocks)) << what << ": " << r.worst;
}

// `better` has less variance than `base`, by a sign test over the pixels (green channel): with equal
// variances each pixel's two variance estimates (same sample count) are equally likely to be the smaller,
// so `better` must win in more than n/2 + 5 sqrt(n)/2 pixels (5 standard deviations of the binomial).
// Robust to the heavy tails of variance estimates, which a test on the summed variance is not.
void expectLowerVariance(const PixelEstimate& better, const PixelEstimate& base, const std::string& what) {
    double sumBetter = 0.0, sumBase = 0.0;
    int wins = 0, n = 0;
    for (size_t i = 1; i < better.varianceOfMean.size(); i += 3) {
        const double b = better.varianceOfMean[i], a = base.varianceOfMean[i];
        sumBetter += b, sumBase += a;
        if (a == b) continue;  // both zero (a pixel that sees nothing lit)
        ++n;
        wins += b < a;
    }
    std::printf("%s: summed variance of the mean %.4g vs %.4g (ratio %.3f), lower in %d of %d pixels\n", what.c_str(),
                sumBetter, sumBase, sumBetter / sumBase, wins, n);
    ASSERT_GT(n, 0) << what;
    EXPECT_GT(wins, 0.5 * n + 2.5 * std::sqrt(double(n))) << what;
}

}  // namespace

TEST(SamplerSobol, AgreesWithTeaAndLowersTheErrorAtEqualSamples) {
    // A floor under one sphere light: the pixel and the light sample are the two 2-D integrals that
    // Sobol stratifies. On SmallVCM's box it must agree with TEA too (docs/render.md has its figures).
    struct Case {
        Scene scene;
        uint32_t spp;
        bool lowerError;
    };
    Case cases[] = {{lightsScene(16, true), 32, true}, {smallScene("smallvcm:0", 16), 16, false}};
    for (const Case& c : cases) {
        RenderSettings st = settingsFor(Algorithm::Pt);
        const PixelEstimate tea = seedReplicates(c.scene, st, 16, c.spp);
        st.sampler = SamplerKind::Sobol;
        const PixelEstimate sobol = seedReplicates(c.scene, st, 16, c.spp);
        const std::string what = "pt " + c.scene.name + ", " + std::to_string(c.spp) + " spp, sobol against tea";
        expectSameImage(sobol, tea, 4, what);
        if (c.lowerError) expectLowerVariance(sobol, tea, what);
    }
}

TEST(SamplerSobol, BidirectionalFamilyAgreesWithTea) {
    const Scene s = smallScene("smallvcm:1", 16);
    for (Algorithm a : {Algorithm::Bpt, Algorithm::Vcm}) {
        RenderSettings st = settingsFor(a);
        const PixelEstimate tea = seedReplicates(s, st, 16, 4);
        st.sampler = SamplerKind::Sobol;
        const PixelEstimate sobol = seedReplicates(s, st, 16, 4);
        expectSameImage(sobol, tea, 4, std::string(nameOf(a)) + " sobol against tea");
    }
}

TEST(SamplerSobol, ImagesIndependentOfTheThreadCount) {
    const Scene s = lightsScene(24);
    for (Algorithm a : {Algorithm::Pt, Algorithm::Vcm}) {
        RenderSettings st = settingsFor(a);
        st.iterations = 3;
        st.sampler = SamplerKind::Sobol;
        st.lightSelect = LightSelection::Power;
        st.threads = 1;
        const Image one = renderProgressive(s, st).image;
        st.threads = 2;
        const Image two = renderProgressive(s, st).image;
        EXPECT_EQ(one.rgb, two.rgb) << nameOf(a);
    }
}

TEST(Roulette, EveryRuleConvergesToTheFurnace) {
    // furnace:0.5 emits 1 inside a closed cube of albedo 0.5: every pixel converges to 1 / (1 - 0.5) = 2.
    const Scene s = smallScene("furnace:0.5", 16);
    struct Rule {
        RouletteRule rule;
        uint32_t depth;
    };
    for (Rule r : {Rule{RouletteRule::Albedo, 0}, Rule{RouletteRule::Throughput, 1}, Rule{RouletteRule::Throughput, 0},
                   Rule{RouletteRule::Albedo, 4}}) {
        RenderSettings st = settingsFor(Algorithm::Pt);
        st.rr = r.rule;
        st.rrDepth = r.depth;
        const PixelEstimate e = iterationEstimate(s, st, 32);
        double mean = 0.0, var = 0.0;
        for (size_t i = 0; i < e.mean.size(); ++i) mean += e.mean[i], var += e.varianceOfMean[i];
        const double n = double(e.mean.size());
        EXPECT_LT(std::fabs(mean / n - 2.0), sidakThreshold(1e-3, 4) * std::sqrt(var) / n)
            << nameOf(r.rule) << " from vertex " << r.depth << ": " << mean / n;
    }
}

TEST(Roulette, ThroughputAgreesWithAlbedoOnGlossyAndSpecularScenes) {
    for (const char* spec : {"smallvcm:1", "smallvcm:3"}) {
        const Scene s = smallScene(spec, 16);
        RenderSettings st = settingsFor(Algorithm::Pt);
        st.rr = RouletteRule::Albedo;
        const PixelEstimate albedo = iterationEstimate(s, st, 96);
        st.rr = RouletteRule::Throughput;
        st.rrDepth = 2;
        const PixelEstimate throughput = iterationEstimate(s, st, 96);
        expectSameImage(throughput, albedo, 4, std::string(spec) + ": throughput from vertex 2 against albedo");
    }
}

TEST(Roulette, DefaultsFollowTheSceneType) {
    const Scene builtin = smallScene("smallvcm:1", 8), file = lightsScene(8);
    const RenderSettings pt = settingsFor(Algorithm::Pt), bpt = settingsFor(Algorithm::Bpt);
    EXPECT_EQ(pathTracerParams(builtin, pt).rr, RouletteRule::Albedo);
    EXPECT_EQ(pathTracerParams(builtin, pt).rrDepth, 1u);
    EXPECT_EQ(pathTracerParams(file, pt).rr, RouletteRule::Throughput);
    EXPECT_EQ(pathTracerParams(file, pt).rrDepth, kDefaultThroughputRouletteDepth);
    EXPECT_EQ(pathTracerParams(file, bpt).rr, RouletteRule::Albedo);
    Scene handMade = builtin;
    handMade.name.clear();
    EXPECT_EQ(pathTracerParams(handMade, pt).rr, RouletteRule::Albedo);
}

TEST(SamplingOptions, RefusedWhereNotImplemented) {
    RenderSettings st = settingsFor(Algorithm::Vcm);
    st.rr = RouletteRule::Throughput;
    EXPECT_THROW(validateSettings(st), std::invalid_argument);
    st.rr.reset();
    st.rrDepth = 3;
    EXPECT_THROW(validateSettings(st), std::invalid_argument);
    st.rrDepth = kMaxRouletteDepth + 1;
    st.algorithm = Algorithm::Pt;
    EXPECT_THROW(validateSettings(st), std::invalid_argument);
    for (auto set : {+[](RenderSettings& r) { r.sampler = SamplerKind::Sobol; },
                     +[](RenderSettings& r) { r.lightSelect = LightSelection::Power; }}) {
        RenderSettings v = settingsFor(Algorithm::Vpl);
        set(v);
        EXPECT_THROW(validateSettings(v), std::invalid_argument);
    }
    EXPECT_EQ(parseSampler("sobol"), SamplerKind::Sobol);
    EXPECT_THROW(parseSampler("halton"), std::invalid_argument);
    EXPECT_THROW(parseLightSelection("bvh"), std::invalid_argument);
    EXPECT_THROW(parseRoulette("none"), std::invalid_argument);
}

TEST(LightSelectionPower, TablesFollowThePowerAndSamplingMatchesThem) {
    const Scene s = lightsScene(8);
    const SceneView v = s.view();
    ASSERT_EQ(v.numLights, 5u);  // the quad is two triangle lights
    double total = 0.0, sum = 0.0;
    for (const Light& l : s.allLights()) total += lightPower(l, s.textures, v.sceneRadius);
    for (uint32_t i = 0; i < v.numLights; ++i) {
        const double expected = lightPower(v.lights[i], s.textures, v.sceneRadius) / total;
        EXPECT_NEAR(lightSelectionPdf(v, LightSelection::Power, i), expected, 1e-6);
        EXPECT_NEAR(v.lights[i].powerCdf, sum, 1e-6);
        sum += expected;
    }
    // Chi-square of 2^18 selections (TEA numbers) against the pmf: z < 5.
    const int n = 1 << 18;
    std::vector<long> count(v.numLights, 0);
    Sampler rng(3, 0, 0);
    for (int i = 0; i < n; ++i) count[selectLight(v, LightSelection::Power, rng.next())]++;
    double chi2 = 0.0;
    for (uint32_t i = 0; i < v.numLights; ++i) {
        const double e = n * double(v.lights[i].powerPmf);
        chi2 += (count[i] - e) * (count[i] - e) / e;
    }
    const double k = v.numLights - 1.0, a = 2.0 / (9.0 * k);
    EXPECT_LT((std::cbrt(chi2 / k) - (1.0 - a)) / std::sqrt(a), 5.0) << "chi-square " << chi2;
    // A light of zero power is never chosen; all zero falls back to uniform.
    std::vector<Light> lights(3);
    lights[0].radiance = Vec3(1.f), lights[2].radiance = Vec3(2.f);
    assignPowerSelection(lights, {}, 1.f);
    EXPECT_EQ(lights[1].powerPmf, 0.f);
    EXPECT_NEAR(lights[2].powerPmf, 2.f / 3.f, 1e-6);
    for (Light& l : lights) l.radiance = Vec3(0.f);
    assignPowerSelection(lights, {}, 1.f);
    EXPECT_NEAR(lights[1].powerPmf, 1.f / 3.f, 1e-6);
}

TEST(LightSelectionPower, PtAgreesWithUniformAndLowersTheError) {
    const Scene s = lightsScene(16);
    RenderSettings st = settingsFor(Algorithm::Pt);
    const PixelEstimate uniform = iterationEstimate(s, st, 128);
    st.lightSelect = LightSelection::Power;
    const PixelEstimate power = iterationEstimate(s, st, 128);
    expectSameImage(power, uniform, 4, "pt power against uniform");
    expectLowerVariance(power, uniform, "pt four lights, power against uniform");
}

TEST(LightSelectionPower, BidirectionalMisWeightsStayConsistent) {
    // The selection pdf enters every technique's MIS weight; a technique that used another would bias the
    // sum. bpt and lt (unbiased) against pt with uniform selection; vcm with power against vcm uniform.
    const Scene s = lightsScene(16);
    RenderSettings st = settingsFor(Algorithm::Pt);
    const PixelEstimate pt = iterationEstimate(s, st, 128);
    for (Algorithm a : {Algorithm::Bpt, Algorithm::Lt, Algorithm::Vcm}) {
        st = settingsFor(a);
        st.lightSelect = LightSelection::Power;
        const PixelEstimate e = iterationEstimate(s, st, a == Algorithm::Lt ? 128 : 48);
        expectSameImage(e, pt, 4, std::string(nameOf(a)) + " power against pt uniform");
    }
}
