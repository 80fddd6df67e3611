// Thesis Figure 4.8: on the Cornell box with albedo-0.99 walls (built-in
// albedo-box), PPM with the original stochastic hash grid (one photon per
// cell, the last writer stays; photons of longer paths arrive last on a GPU)
// is biased, while the rectified grid (reservoir sampling) estimates exactly
// what the full grid does. The paired measurement is measureGridBias
// (render/driver/photon_grid_bias.h), which `raylab experiment figure-4.8`
// runs too.
#include <gtest/gtest.h>

#include <cmath>

#include "core/log.h"
#include "render/catalog.h"
#include "render/driver/driver.h"
#include "render/driver/photon_grid_bias.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

TEST(StochasticHashGrid, RectifiedMatchesFullOriginalIsBiased) {
    warningsQuiet() = true;
    Scene s = loadScene("albedo-box");
    s.camera.width = s.camera.height = 32;
    GridBiasOptions o;  // 40 seeds of 8 iterations, radius 0.02
    GridBiasCurve rect = measureGridBias(s, PhotonGridType::StochasticRectified, o);
    GridBiasCurve orig = measureGridBias(s, PhotonGridType::StochasticOriginal, o);
    ASSERT_EQ(rect.relativeDifference.size(), o.iterations);
    ASSERT_EQ(orig.relativeDifference.size(), o.iterations);
    // Two-sided test at level 1e-3 that the rectified grid's difference is zero; the original's must be far
    // outside (5 standard errors), so that the test cannot pass by a lack of power.
    double z = sidakThreshold(1e-3, 1);
    EXPECT_LT(rect.zScore(), z) << "rectified - full = " << rect.relativeDifference.back() << " +- "
                                << rect.standardError.back() << " (relative)";
    EXPECT_GT(orig.zScore(), 5.0) << "original - full = " << orig.relativeDifference.back() << " +- "
                                  << orig.standardError.back() << " (relative)";
}

// The stochastic grids are filled while the photons are traced, so on several threads the kept photons
// depend on the threads' timing; with --threads 1 the arrival order is fixed and two renders are bit-equal,
// for the reference (ppm) and its mapping (ppm over the CPU back end, lock-step lanes).
TEST(StochasticHashGrid, OneThreadRendersAreBitEqual) {
    warningsQuiet() = true;
    Scene s = loadScene("albedo-box");
    s.camera.width = s.camera.height = 24;
    for (PhotonGridType grid : {PhotonGridType::StochasticRectified, PhotonGridType::StochasticOriginal})
        for (Mapping m : {Mapping::None, Mapping::Ppm}) {
            RenderSettings st;
            st.algorithm = Algorithm::Ppm;
            st.mapping.id = m;
            st.iterations = 2;
            st.threads = 1;
            st.radius = 0.02f;
            st.photonGrid = grid;
            const RenderResult a = renderProgressive(s, st), b = renderProgressive(s, st);
            ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size());
            EXPECT_TRUE(a.image.rgb == b.image.rgb) << nameOf(grid) << " " << nameOf(m);
            double sum = 0;
            for (float v : a.image.rgb) sum += v;
            EXPECT_GT(sum, 0.0);
        }
}

}  // namespace
}  // namespace rl
