// Piecewise-constant 1D / 2D distributions stored in a flat float pool, used
// to importance-sample lat-long environment maps (layout documented in
// scene/distribution.cpp; the sampling side is in render/shading/lights.h).
#pragma once

#include <vector>

#include "scene/scene.h"

namespace rl {

// Appends the sampling tables of an environment map (luminance x sin(theta)
// per texel) to `pool`; returns the offset of the tables in the pool.
uint32_t appendEnvMapDistribution(const Texture& texture, std::vector<float>& pool);

}  // namespace rl
