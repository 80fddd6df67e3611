// raylab::version() (include/raylab/raylab.h), from the CMake project version.
#include "raylab/raylab.h"

#ifndef RAYLAB_VERSION
#error "RAYLAB_VERSION is set by CMakeLists.txt"
#endif

namespace raylab {

const char* version() { return RAYLAB_VERSION; }

}  // namespace raylab
