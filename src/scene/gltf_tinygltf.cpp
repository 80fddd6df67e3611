// The tinygltf implementation, alone in its TU: it is large (JSON parsing included) and compiles once.
#define TINYGLTF_IMPLEMENTATION
#include "scene/gltf_tinygltf.h"
