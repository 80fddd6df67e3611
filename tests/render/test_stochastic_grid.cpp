// Thesis Figure 4.8: on a Cornell box with albedo-0.99 walls, PPM with the
// original stochastic hash grid (one photon per cell, the last writer stays;
// photons of longer paths arrive last on a GPU) is biased, while the
// rectified grid (reservoir sampling) estimates exactly what the full grid
// does. Paired comparisons: the same seed gives the same light and camera
// paths with every grid, so the per-seed difference has expectation zero
// for an unbiased grid; its standard error comes from the spread over seeds.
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

Scene whiteBox() {
    Scene s = loadScene("smallvcm:1");
    for (Material& m : s.materials)
        if (m.type == BsdfType::Diffuse && maxComponent(m.diffuse) > 0.f)
            m.diffuse = Vec3(0.99f);
        else if (m.type == BsdfType::Phong)
            m = Material{BsdfType::Diffuse, m.distribution, -1, 1, 0, Vec3(0.99f)};
    s.camera.width = s.camera.height = 32;
    return s;
}

double imageMean(const Image& img) {
    double sum = 0;
    for (float v : img.rgb) sum += v;
    return sum / img.rgb.size();
}

struct PairedDifference {
    double mean = 0, standardError = 0;
};

PairedDifference pairedDifference(const Scene& s, const std::string& grid, int seeds, uint32_t iterations) {
    std::vector<double> d;
    for (int seed = 1; seed <= seeds; ++seed) {
        RenderSettings st;
        st.algorithm = parseAlgorithm("ppm");
        st.iterations = iterations;
        st.seed = uint32_t(seed);
        st.radius = 0.02f;  // many photons per cell, so the choice of one matters
        st.photonGrid = parsePhotonGrid("full");
        double full = imageMean(renderProgressive(s, st).image);
        st.photonGrid = parsePhotonGrid(grid);
        d.push_back(imageMean(renderProgressive(s, st).image) - full);
    }
    PairedDifference r;
    for (double x : d) r.mean += x;
    r.mean /= d.size();
    double var = 0;
    for (double x : d) var += (x - r.mean) * (x - r.mean);
    r.standardError = std::sqrt(var / (d.size() - 1) / d.size());
    return r;
}

TEST(StochasticHashGrid, RectifiedMatchesFullOriginalIsBiased) {
    warningsQuiet() = true;
    Scene s = whiteBox();
    const int seeds = 40;
    PairedDifference rect = pairedDifference(s, "stochastic-rectified", seeds, 8);
    PairedDifference orig = pairedDifference(s, "stochastic-original", seeds, 8);
    double z = sidakThreshold(1e-3, 1);
    EXPECT_LT(std::fabs(rect.mean), z * rect.standardError)
        << "rectified - full = " << rect.mean << " +- " << rect.standardError;
    EXPECT_GT(std::fabs(orig.mean), 5.0 * orig.standardError)
        << "original - full = " << orig.mean << " +- " << orig.standardError;
}

}  // namespace
}  // namespace rl
