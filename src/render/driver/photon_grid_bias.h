// The bias of a photon search structure against the Full Hash Grid (thesis Figure 4.8, lines 4505-4520):
// the original stochastic hash grid keeps the last photon written to a cell, and photons of longer paths
// arrive last, so it is biased; the rectified grid's reservoir choice is not. Measured by paired renders:
// with one seed every grid sees the same light and camera paths, so the per-seed difference of the image
// means (grid - full) has expectation zero for an unbiased grid, and its standard error comes from the
// spread over seeds. One measurement for tests/render/test_stochastic_grid.cpp and `raylab experiment
// figure-4.8`.
#pragma once

#include <cstdint>
#include <vector>

#include "render/photon/photon_search.h"
#include "scene/scene.h"

namespace rl {

struct GridBiasOptions {
    uint32_t seeds = 40;  // independent paired renders (seeds firstSeed, firstSeed + 1, ...)
    uint32_t firstSeed = 1;
    uint32_t iterations = 8;  // per render
    float radius = 0.02f;     // large, so that a cell holds many photons and the choice of one matters
    int threads = 0;
};

// Per iteration count 1..iterations: the mean over seeds of (image mean of `grid` - image mean of the full
// grid), relative to the full grid's mean over seeds, and the standard error of that mean.
struct GridBiasCurve {
    std::vector<double> relativeDifference, standardError;
    double fullMean = 0.0;  // the full grid's image mean after all iterations, over seeds
    // The final difference in standard errors (|d| / se; 0 when se is 0).
    double zScore() const;
};

// PPM on `scene` with `grid` and with PhotonGridType::Full, paired by seed.
GridBiasCurve measureGridBias(const Scene& scene, PhotonGridType grid, const GridBiasOptions& options);

}  // namespace rl
