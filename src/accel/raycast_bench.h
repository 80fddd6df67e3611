// Ray-set replay for `raylab bench raycast`: casts a recorded set of rays with
// one ray caster and reports its throughput.
#pragma once

#include <cstdint>
#include <vector>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "scene/camera.h"

namespace rl {

struct RaySetRate {
    double raysPerSecond = 0.0;  // median over the repeats
    uint64_t rays = 0;           // per repeat
    uint64_t hits = 0;           // per repeat: closest hits found, or occluded rays when shadow
};

// Casts every ray `repeats` times (closest hit, or occlusion when `shadow`)
// on `threads` TBB workers (0: all cores), in chunks via parallelForChunks.
RaySetRate replayRays(const EmbreeScene& scene, const std::vector<Ray>& rays, bool shadow, int threads, int repeats);
RaySetRate replayRays(const Bvh& bvh, const std::vector<Ray>& rays, bool shadow, int threads, int repeats);

// The primary rays through every pixel centre of `camera`, row by row (a coherent ray set).
std::vector<Ray> pixelCentreRays(const Camera& camera);

}  // namespace rl
