// The measurements of `raylab bench mappings` (bench_mappings.cpp), shared with the experiments of thesis
// Tables 4.1-4.3 and 4.7 (tools/experiment): one copy of what is measured and how.
#pragma once

#include <string>
#include <vector>

#include "render/settings.h"

namespace rl {

// One mapping with one kernel configuration (kernels 0: the mapping has none to choose).
struct MappingKernelConfig {
    std::string mapping;
    uint32_t kernels = 0;
    std::string label() const { return kernels ? mapping + " #" + std::to_string(kernels) : mapping; }
};

// Every mapping of the algorithm with every kernel configuration it accepts, in catalog order.
std::vector<MappingKernelConfig> kernelConfigsOf(Algorithm algorithm);

// Rays per second of a PT mapping (median over repeats; repeat r has seed base.seed + r) and the lane
// utilization of its extend kernel; base gives the scene-independent settings (time limit, threads, device).
struct PtMappingMeasurement {
    double raysPerSecond = 0.0;
    std::vector<double> repeats;     // rays per second of each repeat
    double extendUtilization = 0.0;  // active lanes / 32 over executing warps of the extend kernel
    MappingStats mapping;            // of the last repeat (kernels, memory)
};
PtMappingMeasurement measurePtMapping(const Scene& scene, const RenderSettings& base, const MappingKernelConfig& c,
                                      uint64_t pathsPerFrame, uint32_t poolSize, int repeats);

// The mappings compared by a group: bpt (with lvc-bpt: thesis Table 4.3), pm (ppm, sppm, pbpm), vcm (Table 4.7).
std::vector<MappingInfo> groupMappings(const std::string& group);

// The lane utilization of the camera-side kernel of a bidirectional mapping.
double cameraUtilization(const MappingStats& m);

}  // namespace rl
