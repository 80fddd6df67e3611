// The ray casters raylab has (--accel); the factory is accel/ray_caster.h.
#pragma once

#include <cstdint>

namespace rl {

enum class Accel : uint32_t { Embree, Bvh };

// The CPU ray caster without --accel: Embree, or raylab's BVH in a build without Embree (RAYLAB_EMBREE=OFF).
#if !defined(RAYLAB_HAVE_EMBREE) || RAYLAB_HAVE_EMBREE
constexpr Accel kDefaultAccel = Accel::Embree;
#else
constexpr Accel kDefaultAccel = Accel::Bvh;
#endif

}  // namespace rl
