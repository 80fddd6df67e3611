// The progressive rendering loop on the CPU back end: one path per pixel per
// iteration, accumulated; stops after a number of iterations or a time
// budget; optionally records RMSE against a reference at roughly log-spaced
// times (the thesis's time-to-quality method, section 4.7).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/image.h"
#include "render/mapping/mapping.h"
#include "render/path_tracer.h"
#include "scene/scene.h"

namespace rl {

struct RenderSettings {
    std::string algorithm = "pt";  // pt | eye | lt | bpt | lvc-bpt | ppm | sppm | pbpm | vcm
    std::string accel = "embree";  // embree | bvh (raylab's own)
    uint32_t maxDepth = 0;         // 0: the scene file's value, else unlimited (safety cap kDefaultMaxDepth)
    MisHeuristic heuristic = MisHeuristic::Power;
    uint32_t seed = 0;
    int threads = 0;          // 0: all cores
    uint32_t iterations = 0;  // 0: run until timeLimit
    double timeLimit = 0.0;   // seconds; 0: run until `iterations`
    const Image* reference = nullptr;
    // Bidirectional and photon-mapping algorithms (docs/bidirectional.md).
    float radius = 0.003f;              // initial merge radius, a fraction of the scene's bounding-sphere radius
    float alpha = 0.75f;                // Knaus-Zwicker radius reduction: r_i = r_0 / (i + 1)^((1 - alpha) / 2)
    std::string photonGrid = "full";    // full | stochastic-rectified | stochastic-original | kdtree
    std::string photonQuery = "while";  // naive | while
    bool vcmMerging = true;             // vcm without merging: LVC-BPT with VCM's code path (a test of it)
    MappingConfig mapping;              // a wide-SIMD mapping of the algorithm (docs/mappings.md); empty name: none
};

// Per-iteration figures of the bidirectional algorithms (thesis Tables 4.2 and 4.6).
struct BidirIterationStats {
    uint64_t lightVertexBytes = 0, photonBytes = 0, gridBytes = 0;
    uint64_t lightVertices = 0, droppedVertices = 0, connections = 0, merges = 0;
    uint64_t cacheCapacity = 0;  // lvc-bpt / vcm: vertices reserved for this iteration
    float radius = 0.f;
    double lightPassSeconds = 0.0, buildSeconds = 0.0, cameraPassSeconds = 0.0;
};

struct ConvergencePoint {
    double seconds = 0.0;
    uint32_t iterations = 0;
    double rmse = 0.0;
};

struct RenderStats {
    uint32_t iterations = 0;
    double seconds = 0.0;  // rendering time, without the RMSE evaluations
    uint64_t rays = 0, shadowRays = 0;
    uint64_t droppedSamples = 0;  // NaN/Inf path contributions discarded
    std::vector<ConvergencePoint> curve;
    std::vector<BidirIterationStats> bidir;  // one per iteration (bidirectional algorithms only)
    double averageLightPathLength = 0.0;     // lvc-bpt / vcm: the preparation pass's estimate
    MappingStats mapping;                    // SIMT statistics when a mapping ran
    double raysPerSecond() const { return seconds > 0 ? double(rays + shadowRays) / seconds : 0.0; }
};

struct RenderResult {
    Image image;
    RenderStats stats;
};

// Called after every iteration with the statistics so far.
using ProgressCallback = std::function<void(const RenderStats&, const RenderSettings&)>;

// Algorithms known to the CPU renderer.
const std::vector<std::string>& cpuAlgorithms();

// Throws std::invalid_argument for unknown algorithms, accelerators or a
// reference of the wrong size.
RenderResult renderProgressive(const Scene& scene, const RenderSettings& settings,
                               const ProgressCallback& progress = {});

// The path tracer's parameters for these settings and this scene.
PathTracerParams pathTracerParams(const Scene& scene, const RenderSettings& settings);

}  // namespace rl
