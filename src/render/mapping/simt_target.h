// The GPU the mappings' default launch sizes are chosen for: an NVIDIA H100
// (thesis chapter 4 targets the GPU of its day; raylab's test machine is an
// H100). Kernels and runners take every size as a parameter (--pool-size);
// only these defaults name the device.
#pragma once

#include <cstdint>

#include "render/mapping/simt.h"

namespace rl {

struct SimtTarget {
    uint32_t multiprocessors;
    uint32_t residentThreadsPerSm;
    uint32_t persistentTraceWarpsPerSm;  // warps of the persistent-threads ray cast (register-limited)
};

// 132 SMs x 2048 threads; the ray cast's 56 registers let 32 warps fit an SM (57344 of 65536 registers).
constexpr SimtTarget kH100{132, 2048, 32};

// Persistent lanes / path-state slots of the regeneration and streaming mappings: the resident threads.
constexpr uint32_t kDefaultPoolSize = kH100.multiprocessors * kH100.residentThreadsPerSm;
// Lanes of StreamingPTmk's persistent-threads ray cast (its four-kernel configuration).
constexpr uint32_t kPersistentTraceLanes = kH100.multiprocessors * kH100.persistentTraceWarpsPerSm * kWarpSize;

}  // namespace rl
