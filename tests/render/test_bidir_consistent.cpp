// Consistent estimators (ppm, sppm, pbpm, vcm): their error against a PT
// reference falls as iterations grow; vcm on smallvcm:1 agrees with
// SmallVCM's own VCM reference block by block.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "accel/embree_tracer.h"
#include "core/image.h"
#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

Image ptReference(const Scene& s, uint32_t iterations) {
    RenderSettings st;
    st.iterations = iterations;
    st.seed = 99;
    return renderProgressive(s, st).image;
}

// The expected fall: with alpha = 0.75 the variance of a merging estimator decays as n^-(1+alpha)/2 = n^-0.875
// (Knaus-Zwicker), so 16x the iterations must divide the RMSE by well over 2 while noise dominates; the test
// asks for a factor 1.5, robust to the bias floor of a 64x64 image.
void expectConverges(const std::string& algorithm) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = s.camera.height = 64;
    static Image ref = ptReference(s, 2048);
    RenderSettings st;
    st.algorithm = parseAlgorithm(algorithm);
    st.iterations = 8;
    double early = diffImages(renderProgressive(s, st).image, ref).rmse;
    st.iterations = 128;
    double late = diffImages(renderProgressive(s, st).image, ref).rmse;
    EXPECT_LT(late * 1.5, early) << algorithm << ": RMSE " << early << " after 8 iterations, " << late << " after 128";
}

TEST(BidirConsistent, PpmConverges) { expectConverges("ppm"); }
TEST(BidirConsistent, SppmConverges) { expectConverges("sppm"); }
TEST(BidirConsistent, PbpmConverges) { expectConverges("pbpm"); }
TEST(BidirConsistent, VcmConverges) { expectConverges("vcm"); }

// vcm at 512x512 against SmallVCM's VCM reference: 64x64 blocks, our variance from the spread of 16 iterations,
// the reference's from its neighbour residual; Šidák-corrected threshold at family-wise alpha 1e-3.
TEST(BidirConsistent, VcmAgreesWithSmallVcmReference) {
    warningsQuiet() = true;
    Image ref = loadImage(std::string(RAYLAB_SHARED_SCENES) + "/smallvcm-cornell/ref-smallvcm1-vcm.hdr");
    Scene s = loadScene("smallvcm:1");
    ASSERT_EQ(ref.width, s.camera.width);
    RenderSettings st;
    st.algorithm = parseAlgorithm("vcm");
    st.maxDepth = 10;
    const uint32_t iterations = 16;
    PixelEstimate est = iterationEstimate(s, st, iterations);
    std::vector<double>& mean = est.mean;
    std::vector<double>& var = est.varianceOfMean;
    std::vector<double> refMean(ref.rgb.begin(), ref.rgb.end());
    std::vector<double> refVar = residualNoiseVariance(ref);
    BlockTestResult b = blockZTest(mean, var, refMean, &refVar, ref.width, ref.height, 64);
    ASSERT_GT(b.blocks, 150);
    EXPECT_LT(b.maxAbsZ, sidakThreshold(1e-3, b.blocks)) << b.worst;
    std::printf("vcm vs SmallVCM: max z %.2f of %d blocks (threshold %.2f) %s\n", b.maxAbsZ, b.blocks,
                sidakThreshold(1e-3, b.blocks), b.worst.c_str());
}

}  // namespace
}  // namespace rl
