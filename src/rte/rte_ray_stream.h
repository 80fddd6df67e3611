// The AO ray stream of the RTE benchmark and tests: a primary ray per pixel of
// `camera`, then 16 cosine-distributed rays of 0.1 x the scene diagonal from
// each primary hit (found with Embree), all at once, as the thesis's
// tail-recursive AO submits them (3.2.1). Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <vector>

#include "accel/ray.h"
#include "scene/scene_view.h"

namespace rl {

std::vector<Ray> rteAoRayStream(const SceneView& scene, const Camera& camera, uint32_t seed = 1);

}  // namespace rl
