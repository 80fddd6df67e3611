// What a render is asked to do (RenderSettings, names parsed by the catalog)
// and what it reports (RenderStats): one option set and one result type for
// every algorithm, mapping and device.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accel/accel_kind.h"
#include "core/image.h"
#include "render/catalog.h"
#include "render/integrators/path_tracer.h"
#include "render/mapping/mapping.h"
#include "render/photon/photon_search.h"
#include "scene/scene.h"
#include "vpl/vpl_params.h"

namespace rl {

struct RenderSettings {
    std::optional<Algorithm> algorithm;  // unset: the mapping's algorithm, else pt
    Device device = Device::Cpu;
    Accel accel = kDefaultAccel;  // CPU ray caster; the CUDA back end always uses raylab's BVH
    uint32_t maxDepth = 0;        // 0: the scene file's value, else unlimited (safety cap kDefaultMaxDepth)
    MisHeuristic heuristic = MisHeuristic::Power;
    uint32_t seed = 0;
    // Random numbers of pt and the bidirectional family (docs/render.md "Samplers").
    SamplerKind sampler = SamplerKind::Tea;
    // Russian roulette (docs/render.md): unset, albedo for built-in and hand-made scenes (the thesis's
    // experiments), throughput for scene files; rrDepth 0: the rule's default (albedo 1, throughput 5).
    std::optional<RouletteRule> rr;
    uint32_t rrDepth = 0;
    // Light selection of pt and the bidirectional family (docs/lights.md "Light selection").
    LightSelection lightSelect = LightSelection::Uniform;
    int threads = 0;          // 0: all cores
    uint32_t iterations = 0;  // paths per pixel; 0: run until timeLimit
    double timeLimit = 0.0;   // seconds; 0: run until `iterations`
    const Image* reference = nullptr;
    // Set (by a signal handler, another thread) to end the render after the current iteration: the driver
    // returns what it has, with RenderStats::interrupted.
    const std::atomic<bool>* stop = nullptr;
    // Bidirectional and photon-mapping algorithms (docs/bidirectional.md).
    float radius = 0.003f;  // initial merge radius, a fraction of the scene's bounding-sphere radius
    float alpha = 0.75f;    // Knaus-Zwicker radius reduction: r_i = r_0 / (i + 1)^((1 - alpha) / 2)
    PhotonGridType photonGrid = PhotonGridType::Full;
    PhotonQueryMode photonQuery = PhotonQueryMode::While;
    bool vcmMerging = true;  // vcm without merging: LVC-BPT with VCM's code path (a test of it)
    MappingConfig mapping;   // a wide-SIMD mapping of the algorithm (docs/mappings.md); Mapping::None: none
    VplParams vpl;           // the many-light methods (docs/vpl.md)
};

// The algorithm the settings run: the one given, else the mapping's, else pt.
Algorithm algorithmOf(const RenderSettings& settings);

// Throws std::invalid_argument naming the option when a setting is out of its domain or the
// combination is not in the catalog (a mapping of another algorithm, --kernels where it does not
// apply, an algorithm or mapping the device does not run).
void validateSettings(const RenderSettings& settings);
// The many-light parameters' domains (part of validateSettings).
void validateVplParams(const VplParams& params);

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
    uint32_t iterations = 0;      // iterations run (frames of a PT mapping)
    bool interrupted = false;     // ended early by RenderSettings::stop
    double seconds = 0.0;         // rendering time, without preparation and the RMSE evaluations
    double prepareSeconds = 0.0;  // ray caster build, upload, preparation passes
    uint64_t rays = 0, shadowRays = 0;
    uint64_t droppedSamples = 0;  // NaN/Inf path contributions discarded
    std::vector<ConvergencePoint> curve;
    std::vector<BidirIterationStats> bidir;  // one per iteration (bidirectional algorithms only)
    std::vector<VplIterationStats> vpl;      // one per iteration (many-light algorithms only)
    double averageLightPathLength = 0.0;     // lvc-bpt / vcm: the preparation pass's estimate
    MappingStats mapping;                    // SIMT statistics when a mapping ran
    std::string device;                      // what ran it ("cpu: N threads", or the GPU's name)
    double raysPerSecond() const { return seconds > 0 ? double(rays + shadowRays) / seconds : 0.0; }
};

struct RenderResult {
    Image image;
    RenderStats stats;
};

// Called after every iteration with the statistics so far.
using ProgressCallback = std::function<void(const RenderStats&, const RenderSettings&)>;

// --rr-depth's range; throughput roulette starts at vertex 5 unless told (Mitsuba 3's rr_depth).
constexpr uint32_t kMaxRouletteDepth = 65535;
constexpr uint32_t kDefaultThroughputRouletteDepth = 5;
// The roulette rule of a render that sets none: throughput for pt on scenes loaded from a file; albedo
// for built-in and hand-made scenes (the thesis's experiments, SmallVCM's scenes) and other algorithms.
RouletteRule defaultRoulette(const Scene& scene, Algorithm algo);

// The path tracer's parameters for these settings and this scene.
PathTracerParams pathTracerParams(const Scene& scene, const RenderSettings& settings);

}  // namespace rl
