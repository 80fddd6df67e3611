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

// Emitted power (luminance, W up to a constant) of each light of the flattened scene; infinite lights
// emit through the disk of radius sceneRadius tangent to the bounding sphere (pbrt-v4's Phi).
double lightPower(const Light& light, const std::vector<Texture>& textures, float sceneRadius);
// Fills Light::powerPmf / powerCdf: probabilities proportional to lightPower (uniform when every
// light has zero power), accumulated in double.
void assignPowerSelection(std::vector<Light>& lights, const std::vector<Texture>& textures, float sceneRadius);

}  // namespace rl
