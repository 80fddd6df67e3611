// The comparisons of core/image_stats.h that scripts/gpu-check's verdicts rest on: Student's t tail
// probabilities against known values, the per-path divergence rate, and the seed test's false-alarm rate
// (calibrated also when all pixels of a render share noise, as photons and light vertices make them),
// its power against a bias, and its size check.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/image_stats.h"

namespace rl {
namespace {

TEST(ImageStats, StudentTailProbabilities) {
    EXPECT_NEAR(studentTwoSidedP(1.0, 1.0), 0.5, 1e-12);  // Cauchy: P(|T| > 1) = 1/2
    EXPECT_NEAR(studentTwoSidedP(2.0, 10.0), 0.0733880, 1e-6);
    EXPECT_NEAR(studentTwoSidedP(4.303, 2.0), 0.05, 1e-4);     // t_{0.975, 2}
    EXPECT_NEAR(studentTwoSidedP(1.959964, 1e7), 0.05, 1e-6);  // the normal limit
    EXPECT_NEAR(studentTwoSidedP(0.0, 5.0), 1.0, 1e-12);
    EXPECT_THROW(studentTwoSidedP(1.0, 0.0), std::invalid_argument);
}

TEST(ImageStats, DivergenceRateIsPerPath) {
    Image a(100, 100), b(100, 100);
    for (size_t i = 0; i < a.rgb.size(); ++i) a.rgb[i] = b.rgb[i] = 1.f;
    for (int i = 0; i < 100; ++i) b.rgb[size_t(i) * 3 * 100] = 2.f;  // 100 of 10^4 pixels: 1 %
    const SamePathsComparison r = compareSamePaths(a, b, 16);
    EXPECT_EQ(r.differing, 100u);
    EXPECT_NEAR(r.differingFraction, 0.01, 1e-12);
    EXPECT_NEAR(r.divergenceRate, 1.0 - std::pow(0.99, 1.0 / 16), 1e-12);
    // The same per-path rate at 4x the paths differs in about 4x the pixels: the rate stays put.
    const double f64 = 1.0 - std::pow(1.0 - r.divergenceRate, 64);
    EXPECT_NEAR(f64, 1.0 - std::pow(0.99, 4.0), 1e-12);
    EXPECT_EQ(compareSamePaths(a, a, 16).differing, 0u);
}

// K noisy renders of a 64x64 image whose value is mean(x, y) * gain, each pixel with independent noise
// plus a per-render offset shared by all pixels (correlated noise).
std::vector<Image> renders(std::mt19937& rng, int k, double gain, double shared) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<Image> v;
    for (int s = 0; s < k; ++s) {
        Image img(64, 64);
        const double offset = shared * n(rng);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x)
                for (int c = 0; c < 3; ++c)
                    img.pixel(x, y)[c] = float(gain * (1.0 + 0.01 * x + 0.3 * c) + 0.5 * n(rng) + offset);
        v.push_back(img);
    }
    return v;
}

TEST(ImageStats, SeedTestHoldsItsFalseAlarmRateAndDetectsBias) {
    std::mt19937 rng(7);
    const int trials = 200;
    const double alpha = 0.05;
    for (double shared : {0.0, 0.2}) {
        int falseAlarms = 0;
        for (int t = 0; t < trials; ++t)
            falseAlarms +=
                compareSeeds(renders(rng, 4, 1.0, shared), renders(rng, 4, 1.0, shared), 16, alpha).pass ? 0 : 1;
        // Binomial(200, <= 0.05): mean <= 10, standard deviation 3.1; 4 standard deviations above.
        EXPECT_LE(falseAlarms, 23) << "shared noise " << shared;
    }
    // A 5 % bias (the gpu-check negative control's size), per-pixel noise 50 % of the signal, 4 seeds each.
    int detected = 0;
    for (int t = 0; t < 20; ++t)
        detected += compareSeeds(renders(rng, 4, 1.0, 0.0), renders(rng, 4, 1.0, 0.0), 16, alpha, 1.05).pass ? 0 : 1;
    EXPECT_EQ(detected, 20);
    const SeedComparison same = compareSeeds(renders(rng, 4, 1.0, 0.0), renders(rng, 4, 1.0, 0.0), 16, alpha);
    EXPECT_EQ(same.tests, 3 + 16 * 3);  // whole image and 4 x 4 blocks, 3 channels each
    EXPECT_THROW(compareSeeds(renders(rng, 1, 1.0, 0.0), renders(rng, 4, 1.0, 0.0), 16, alpha), std::invalid_argument);
    std::vector<Image> other = renders(rng, 2, 1.0, 0.0);
    other[1] = Image(32, 32);
    EXPECT_THROW(compareSeeds(renders(rng, 2, 1.0, 0.0), other, 16, alpha), ImageError);
}

}  // namespace
}  // namespace rl
