// Statistical comparisons of two renderers' images (`raylab compare`, scripts/gpu-check): whether two
// renders with the same random numbers followed the same paths, and whether two estimators with different
// random numbers converge to the same image (block t-tests over independent seeds).
#pragma once

#include <string>
#include <vector>

#include "core/image.h"

namespace rl {

// Two renders that consume the same random numbers per path (CPU and GPU with the same seed): a pixel
// differs only where one of its paths took another branch (float rounding flipping a discrete decision).
// If each of the N paths of a pixel diverges independently with probability p, a fraction f = 1 - (1-p)^N
// of pixels differs, so p = 1 - (1-f)^(1/N) is the same for any sample count, unlike f.
struct SamePathsComparison {
    uint64_t pixels = 0, differing = 0;  // differing: a channel off by > 1e-3 relative, or not finite
    double differingFraction = 0.0;
    double divergenceRate = 0.0;  // p, per path
    double rmse = 0.0;
};
SamePathsComparison compareSamePaths(const Image& a, const Image& b, double pathsPerPixel);

// Pixels of a and b whose colour differs beyond float rounding (1e-3 relative + 1e-6 absolute), or not finite.
uint64_t countDifferingBeyondRounding(const Image& a, const Image& b);

// K_a renders of estimator A and K_b of estimator B, each with its own seed. Per block (blockSize^2 pixels,
// per channel) and for the whole image (per channel): the means over seeds, Welch's t with the variance from
// the spread of the per-seed means (so pixels correlated by shared photons or light vertices do not make it
// too small), and its two-sided p-value from Student's t. The test fails when the smallest p-value is below
// the Sidak-corrected level 1 - (1 - alpha)^(1/tests). scaleB multiplies B (a negative control: a known
// bias the test must detect).
struct SeedComparison {
    int tests = 0;                    // blocks x 3 + 3 whole-image channels, those with any variance
    double minP = 1.0;                // the smallest two-sided p-value
    double threshold = 0.0;           // Sidak-corrected per-test level
    double worstT = 0.0;              // t of that test
    double meanA = 0.0, meanB = 0.0;  // whole image, over seeds and channels
    std::string worst;                // which test
    bool pass = true;
};
SeedComparison compareSeeds(const std::vector<Image>& a, const std::vector<Image>& b, int blockSize, double alpha,
                            double scaleB = 1.0);

// P(|T| > t) for Student's t with nu degrees of freedom (nu > 0, not necessarily integer).
double studentTwoSidedP(double t, double nu);

}  // namespace rl
