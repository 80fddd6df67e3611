// Sub-commands of the `raylab` tool; each file registers one with CLI11.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "accel/accel_kind.h"
#include "core/vec.h"
#include "render/catalog.h"
#include "tools/preview/preview_options.h"
#include "vpl/vpl_params.h"

namespace rl {

class Scene;

// Scene selection shared by the commands: the scene and the options that
// complete it (--env / --sun lights, --size, --lookat / --fov camera).
struct SceneArgs {
    std::string spec;
    std::vector<float> env, sun;
    std::string size;
    std::vector<float> lookat;  // camera position (3) and target (3), optionally up (3)
    float fov = 0.f;            // horizontal field of view in degrees (0: keep the scene's)
    std::string filter;         // --filter box|tent|gaussian|mitchell (empty: the scene file's, else box)
    float filterRadius = 0.f;   // --filter-radius in pixels (0: the filter's default)
};

// Registers the options of SceneArgs (not the positional scene) on a command.
void addSceneOptions(CLI::App* cmd, SceneArgs& args);

// Loads args.spec; adds --env / --sun lights (and a default sun and sky when
// the scene has no light and defaultSunIfUnlit is set); applies --size and the camera options.
void loadSceneForCommand(const SceneArgs& args, Scene& scene, bool defaultSunIfUnlit = false);

// The many-light options (gll, mrcs, vsl, vpl, vpl-kk), shared by render and bench vpl (vpl_options.cpp).
struct VplOptions {
    VplParams params;
    std::string clamp, localClamp, visibility;  // empty: VplParams' defaults
};
void addVplOptions(CLI::App* cmd, VplOptions& options);
// A render ended by SIGINT / SIGTERM after writing its partial result (exit code 130).
struct RenderInterrupted : std::runtime_error {
    using std::runtime_error::runtime_error;
};
// The --help group of those options (a render refuses them for the other algorithms).
constexpr const char* kVplOptionsGroup = "Many-light methods (gll, mrcs, vsl, vpl, vpl-kk; docs/vpl.md)";
// The parameters of these options; throws std::invalid_argument naming the option.
VplParams vplParamsOf(const VplOptions& options);

struct RenderOptions {
    SceneArgs scene;
    std::string algorithm;  // empty: the mapping's, else pt
    std::string device = "cpu";
    std::string accel = nameOf(kDefaultAccel);  // embree, or bvh in a build without Embree
    std::string mis = "power";
    std::string sampler = "tea", rr, lightSelect = "uniform";  // rr empty: the scene type's default
    uint32_t rrDepth = 0;                                      // 0: the rule's default
    uint32_t spp = 0;
    double seconds = 0.0;
    uint32_t maxDepth = 0;
    uint32_t seed = 0;
    int threads = 0;
    std::string output = "out.exr";
    std::string png;
    float exposure = 0.f;
    std::string reference, log, stats;
    // Checkpoints (docs/render.md) and the MPI job's lost-rank timeout (docs/distributed.md).
    std::string checkpoint, resume;
    double checkpointEvery = 0.0, rankTimeout = 60.0;
    bool quiet = false;
    // Bidirectional and photon-mapping algorithms.
    float radius = 0.003f, alpha = 0.75f;
    std::string photonGrid = "full", photonQuery = "while";
    // Wide-SIMD mapping (docs/mappings.md).
    std::string mapping;
    uint32_t kernels = 0;
    uint64_t pathsPerFrame = 0;
    uint32_t poolSize = 0;
    VplOptions vpl;
    PreviewOptions preview;  // --display, --preview (docs/preview.md)
};

// --threads, --repeats (the median is reported) and --json, which the benchmarks share (bench_command.cpp).
void addBenchRunOptions(CLI::App* cmd, int& threads, int& repeats, std::string& json);

void addRenderCommand(CLI::App& app, RenderOptions& options);
void addInfoCommand(CLI::App& app);
void addDiffCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);  // compare_command.cpp
void addConvertCommand(CLI::App& app);
void addBenchCommands(CLI::App& app);
void addRteCommand(CLI::App& app);         // rte_command.cpp
void addListCommand(CLI::App& app);        // list_command.cpp
void addExperimentCommand(CLI::App& app);  // experiment/experiment_command.cpp
void addReferenceCommand(CLI::App& app);   // reference_command.cpp
void addReportCommand(CLI::App& app);      // report/report_command.cpp

}  // namespace rl
