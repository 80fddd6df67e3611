// One run of the ray traversal engine simulator (thesis chapter 3): a shading
// workload (ao16 | pt) through the cycle-level unit over an acceleration
// structure in the RTE's byte layout, then the validation of every ray against
// Embree and of the image against the same shading with an immediate ray
// caster. `raylab rte` and the public API (include/raylab/raylab.h) call it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "rte/rte_accel.h"
#include "rte/rte_config.h"
#include "rte/rte_unit.h"
#include "rte/rte_validate.h"
#include "rte/rte_workload.h"
#include "scene/scene.h"

namespace rl {

struct RteSimulationOptions {
    std::string workload = "ao16";  // ao16 | pt
    RteAccelKind accel = RteAccelKind::BKd;
    RteBkdBuilder bkdBuilder = RteBkdBuilder::Sah;  // B-KD only: its own SAH tree or the BVH's (rte_accel.h)
    RteConfig config;                               // the thesis's unit by default (rte_config.h)
    // Shader, seed, spp, AO radius; pt's maxDepth 0: the scene's, else kDefaultMaxDepth (as `raylab render`).
    RteWorkloadOptions workloadOptions = [] {
        RteWorkloadOptions w;
        w.maxDepth = 0;
        return w;
    }();
    bool validate = true;
    // auto: the two-level hierarchy (thesis line 2452, rte_two_level.h) when some mesh is placed more than
    // once; flatten: one tree over the flattened scene. Both report the flattened view's triangle ids.
    std::string instances = "auto";
    bool keepRays = false;  // copy every ray and the unit's hit into the result (tests)
};

struct RteSimulationResult {
    RteStats stats;
    Image image;
    RteValidation validation;      // empty when not validated
    uint64_t differingPixels = 0;  // image vs the immediate ray caster's
    uint32_t width = 0, height = 0, triangles = 0;
    uint64_t accelNodes = 0, accelBytes = 0, treelets = 0, droppedContributions = 0;
    uint32_t maxDepth = 0;
    bool twoLevel = false;
    uint32_t instances = 0, bottomTrees = 0, worldTriangles = 0;  // two-level only
    uint64_t imageTriangles = 0;                                  // triangle records in the image
    std::vector<Ray> rays;                                        // keepRays: by ray id
    std::vector<Hit> hits;
    double buildSeconds = 0, simSeconds = 0, validateSeconds = 0;  // host time
    bool valid() const {
        return validation.mismatches == 0 && validation.referenceMismatches == 0 && differingPixels == 0;
    }
};

// Throws std::invalid_argument for scenes the unit cannot hold (spheres, no triangles) or bad options.
RteSimulationResult simulateRte(const Scene& scene, const RteSimulationOptions& options);

}  // namespace rl
