// The ray casters raylab has (--accel); the factory is accel/ray_caster.h.
#pragma once

#include <cstdint>

namespace rl {

enum class Accel : uint32_t { Embree, Bvh };

}  // namespace rl
