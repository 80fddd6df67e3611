// Parameters of the bidirectional algorithms (lt, bpt, lvc-bpt, ppm, sppm,
// pbpm, vcm) shared by their reference integrator (bidir_integrator.cpp) and
// their mappings (render/mapping/bidir, render/mapping/bpt), so that all
// compute the same estimator. docs/bidirectional.md.
#pragma once

#include <cstdint>

#include "render/bidir/vcm_common.h"
#include "render/settings.h"

namespace rl {

// The parameters before any iteration (radius schedule not applied yet).
VcmParams bidirBaseParams(const SceneView& view, const RenderSettings& st, uint32_t maxDepth);
// The parameters of iteration `it`: radius r_i = baseRadius / (it + 1)^((1 - alpha) / 2) and the MIS factors.
VcmParams bidirIterationParams(const VcmParams& base, float baseRadius, float alpha, uint32_t it);

// Thesis Algorithm LVC-BPT, preparation: 10,000 light paths estimate the vertices per path (line 4101).
constexpr uint32_t kLvcPreparationPaths = 10000;  // their iteration key is kLvcPreparationIteration
// The light vertex cache holds 10 % more than the estimate and grows by 10 % after an overflow.
constexpr double kCacheHeadroom = 1.1;
// The most a light vertex cache may take; a capacity beyond it is refused before it is allocated.
constexpr double kLightCacheBudgetBytes = 8.0 * (1u << 30);

// The capacity for `vertices` expected vertices of `bytesPerVertex` each (with the headroom). Beyond
// kLightCacheBudgetBytes it throws std::invalid_argument naming the options (before the render), or, when
// growing after an overflow (mid-render), stays at the budget with a warning.
uint64_t lightCacheCapacity(double vertices, double bytesPerVertex, bool afterOverflow = false);
// A capacity saved by a checkpoint (Integrator::carriedState: {capacity}), checked against the one this
// integrator prepared (0: unlimited); throws std::invalid_argument saying what is wrong.
uint64_t restoredCacheCapacity(const std::vector<uint64_t>& state, uint64_t prepared, double bytesPerVertex);

struct BidirTotals {
    uint64_t rays = 0, shadowRays = 0, dropped = 0;
};

}  // namespace rl
