// `raylab rte SCENE`: a workload (ao16 | pt) through the cycle-level model of
// the ray traversal engine (docs/rte.md), the statistics of thesis Tables
// 3.1-3.3, and the validation of every ray against Embree plus, for AO, of the
// image against the software renderer. Validation failures exit non-zero.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/parallel.h"
#include "rte/rte_report.h"
#include "rte/rte_simulation.h"
#include "scene/scene.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/rte_args.h"

namespace rl {
namespace {

RteAccelKind parseRteAccel(const std::string& s) {
    for (RteAccelKind k : {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh})
        if (s == rteAccelName(k)) return k;
    throw std::invalid_argument("--accel '" + s + "': expected bkd, node-bvh or child-bvh");
}
RteBkdBuilder parseRteBkdBuilder(const std::string& s) {
    for (RteBkdBuilder b : {RteBkdBuilder::Sah, RteBkdBuilder::Bvh})
        if (s == rteBkdBuilderName(b)) return b;
    throw std::invalid_argument("--bkd-builder '" + s + "': expected sah or bvh");
}
bool parseOnOff(const std::string& s, const char* option) {
    if (s == "on") return true;
    if (s == "off") return false;
    throw std::invalid_argument(std::string(option) + " '" + s + "': expected on or off");
}

// The tree the image was serialized from: B-KD's own SAH build, or the binned-SAH BVH.
const char* rteBuilderName(const RteSimulationOptions& so) {
    return so.accel == RteAccelKind::BKd && so.bkdBuilder == RteBkdBuilder::Sah ? "bkd-sah" : "bvh-sah";
}

RteConfig makeConfig(const RteArgs& a) {
    RteConfig c;
    if (!a.config.empty()) loadRteConfig(a.config, c);
    if (!a.treelets.empty()) c.treelets = parseOnOff(a.treelets, "--treelets");
    if (!a.l2.empty()) c.l2 = parseOnOff(a.l2, "--l2");
    if (!a.treeletQueues.empty()) c.treeletQueues = parseRteTreeletQueues(a.treeletQueues, "--treelet-queues");
    for (auto& [option, apply] : a.overrides)
        if (option->count()) apply(c);
    validateRteConfig(c);
    return c;
}

}  // namespace

RteSimulationOptions rteSimulationOptionsOf(const RteArgs& a) {
    RteSimulationOptions so;
    so.workload = a.workload;
    if (a.shader == "tail")
        so.workloadOptions.shader = RteShader::TailRecursive;
    else if (a.shader == "continuation")
        so.workloadOptions.shader = RteShader::Continuation;
    else
        throw std::invalid_argument("--shader '" + a.shader + "': expected tail or continuation");
    so.accel = parseRteAccel(a.accel);
    so.instances = a.instances;  // validated by simulateRte
    so.bkdBuilder = parseRteBkdBuilder(a.bkdBuilder);
    so.config = makeConfig(a);
    so.workloadOptions.seed = a.seed, so.workloadOptions.spp = a.spp, so.workloadOptions.aoRadius = a.aoRadius;
    so.workloadOptions.maxDepth = a.maxDepth;
    if (a.workload != "ao16" && a.workload != "pt")
        throw std::invalid_argument("--workload '" + a.workload + "': expected ao16 or pt");
    return so;
}

nlohmann::json rteResultJson(const RteArgs& a, const RteSimulationOptions& so, const RteSimulationResult& r) {
    const RteStats& st = r.stats;
    const RteValidation& v = r.validation;
    const RteWorkloadOptions& wo = so.workloadOptions;
    const double raysPerHostSecond = r.simSeconds > 0 ? double(st.rays) / r.simSeconds : 0.0;
    const double cyclesPerHostSecond = r.simSeconds > 0 ? double(st.cycles) / r.simSeconds : 0.0;
    nlohmann::json j = rteStatsJson(st, so.config);
    j["mismatches"] = v.mismatches;
    j["ties"] = v.ties;
    j["edge_rounding"] = v.edgeRounding;
    j["interval_rounding"] = v.intervalRounding;
    j["reference_mismatches"] = v.referenceMismatches;
    j["reference_ties"] = v.referenceTies;
    j["validated_rays"] = v.rays;
    j["image_differing_pixels"] = r.differingPixels;
    j["sim_rays_per_host_s"] = raysPerHostSecond;
    j["sim_cycles_per_host_s"] = cyclesPerHostSecond;
    j["sim_host_seconds"] = r.simSeconds;
    j["build_host_seconds"] = r.buildSeconds;
    j["validate_host_seconds"] = r.validateSeconds;
    j["config"] = nlohmann::json::parse(rteConfigJson(so.config));
    j["scene"] = a.scene.spec;
    j["triangles"] = r.triangles;
    j["builder"] = rteBuilderName(so);
    j["accel_nodes"] = r.accelNodes;
    j["accel_bytes"] = r.accelBytes;
    j["treelets"] = r.treelets;
    j["two_level"] = r.twoLevel;
    j["instances"] = r.instances;
    j["bottom_trees"] = r.bottomTrees;
    j["world_triangles"] = r.worldTriangles;
    j["image_triangles"] = r.imageTriangles;
    j["options"] = {{"workload", a.workload},
                    {"shader", rteShaderName(wo.shader)},
                    {"accel", rteAccelName(so.accel)},
                    {"instances", a.instances},
                    {"bkd_builder", rteBkdBuilderName(so.bkdBuilder)},
                    {"width", r.width},
                    {"height", r.height},
                    {"spp", wo.spp},
                    {"seed", wo.seed},
                    {"ao_radius", wo.aoRadius},
                    {"max_depth", r.maxDepth},
                    {"dropped_contributions", r.droppedContributions}};
    return j;
}

namespace {

void runRte(const RteArgs& a) {
    checkWritable(a.json, "--json");
    checkWritable(a.output, "--output");
    const RteSimulationOptions so = rteSimulationOptionsOf(a);
    ThreadLimit limit(a.threads);

    Scene scene;
    loadSceneForCommand(a.scene, scene, /*defaultSunIfUnlit=*/a.workload == "pt");
    scene.name = a.scene.spec;
    const RteSimulationResult r = simulateRte(scene, so);
    const RteStats& st = r.stats;
    const RteConfig& cfg = so.config;
    const RteValidation& v = r.validation;
    const RteWorkloadOptions& wo = so.workloadOptions;
    const RteAccelKind kind = so.accel;
    const char* builder = rteBuilderName(so);
    const uint64_t differing = r.differingPixels;
    const double simSeconds = r.simSeconds;
    const double raysPerHostSecond = simSeconds > 0 ? double(st.rays) / simSeconds : 0.0;
    const double cyclesPerHostSecond = simSeconds > 0 ? double(st.cycles) / simSeconds : 0.0;
    const std::string treelets =
        cfg.treelets ? std::string("on (queues of ") + rteTreeletQueuesName(cfg.treeletQueues) + ")" : "off";
    std::printf("raylab rte: %s, %s, %s shader, %s (%s build), treelets %s, L2 %s, %dx%d, %u spp\n",
                a.scene.spec.c_str(), a.workload.c_str(), rteShaderName(wo.shader), rteAccelName(kind), builder,
                treelets.c_str(), cfg.l2 ? "on" : "off", int(r.width), int(r.height), wo.spp);
    const std::string twoLevel = r.twoLevel ? std::to_string(r.instances) + " / " + std::to_string(r.bottomTrees) +
                                                  " / " + std::to_string(r.worldTriangles)
                                            : "no (flattened)";
    char speed[128];
    std::snprintf(speed, sizeof speed, "%.3g rays/s, %.3g cycles/s (%.2f s)", raysPerHostSecond, cyclesPerHostSecond,
                  simSeconds);
    std::printf(
        "%s", rteStatsTable(st, cfg,
                            {{"Mismatches vs Embree", std::to_string(v.mismatches)},
                             {"Ties (same t, both triangles hit)", std::to_string(v.ties)},
                             {"Edge rounding (unit = reference traversal)", std::to_string(v.edgeRounding)},
                             {"Interval-end rounding (unit = reference traversal)", std::to_string(v.intervalRounding)},
                             {"Mismatches vs reference traversal", std::to_string(v.referenceMismatches)},
                             {"Ties with the reference traversal", std::to_string(v.referenceTies)},
                             {"Image pixels differing from software", std::to_string(differing)},
                             {"Two-level (instances / bottom trees / world triangles)", twoLevel},
                             {"Image bytes (triangle records)",
                              std::to_string(r.accelBytes) + " (" + std::to_string(r.imageTriangles) + ")"},
                             {"Simulator speed (host)", speed}})
                  .c_str());
    for (const std::string& e : v.examples) std::printf("  mismatch: %s\n", e.c_str());

    if (!a.json.empty()) writeFileAtomically(a.json, rteResultJson(a, so, r).dump(2) + "\n");
    if (!a.output.empty()) saveImage(r.image, a.output);
    if (v.mismatches > 0 || v.referenceMismatches > 0 || differing > 0)
        throw std::runtime_error("validation failed: " + std::to_string(v.mismatches) + " rays differ from Embree, " +
                                 std::to_string(v.referenceMismatches) + " from the reference traversal, " +
                                 std::to_string(differing) + " pixels from the software renderer");
}

}  // namespace

void addRteCommand(CLI::App& app) {
    auto a = std::make_shared<RteArgs>();
    CLI::App* cmd =
        app.add_subcommand("rte", "Run a workload through the simulated ray traversal engine (docs/rte.md)");
    addRteOptions(cmd, *a);
    cmd->callback([a] { runRte(*a); });
}

void addRteOptions(CLI::App* cmd, RteArgs& args) {
    RteArgs* a = &args;
    cmd->add_option("scene", a->scene.spec, "Scene file or built-in name (triangles only)")->required();
    addSceneOptions(cmd, a->scene);
    cmd->add_option("--workload", a->workload, "ao16 (16 AO rays per pixel) or pt (path tracing with NEE)")
        ->capture_default_str();
    cmd->add_option("--shader", a->shader, "Shader model: tail (tail-recursive) or continuation")
        ->capture_default_str();
    cmd->add_option("--treelets", a->treelets, "Treelets with the lazy scheduler: on|off (default: config, off)");
    cmd->add_option("--l2", a->l2, "The 1 MB L2 cache: on|off (default: config, off)");
    cmd->add_option("--treelet-queues", a->treeletQueues,
                    "What waits in a treelet's queue: rays (the thesis's, default) or packets (parked whole)");
    cmd->add_option("--accel", a->accel, "bkd, node-bvh or child-bvh")->capture_default_str();
    cmd->add_option("--bkd-builder", a->bkdBuilder,
                    "B-KD tree builder: sah (its own SAH over B-KD regions) or bvh (converted from the BVH)")
        ->capture_default_str();
    cmd->add_option("--instances", a->instances,
                    "auto (the two-level hierarchy when a mesh is placed more than once) or flatten")
        ->capture_default_str();
    cmd->add_option("--config", a->config, "RteConfig JSON file (keys as in rte_config.h)");
    cmd->add_option("--json", a->json, "Write the statistics as JSON");
    cmd->add_option("-o,--output", a->output, "Write the AO (or PT) image (.exr, .pfm, .png)");
    cmd->add_option("--ao-radius", a->aoRadius,
                    "AO ray length, fraction of the bounding-box diagonal (the thesis gives none)")
        ->capture_default_str()
        ->check(finiteIn(0, 1e3, true));
    cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
    cmd->add_option("--spp", a->spp, "Camera samples per pixel")->capture_default_str()->check(integerIn(1, 1 << 20));
    cmd->add_option("--max-depth", a->maxDepth, "pt: maximum path segments (0: the scene's, else 1024)")
        ->check(integerIn(0, 1 << 20));
    cmd->add_option("--threads", a->threads, "Host threads for validation (0: all)")->check(threadCount());
    // The domains are validateRteConfig's, stated here too so that --help shows them and a bad value names its
    // option.
    auto over = [&](const char* name, auto& field, const char* help, auto apply, const CLI::Validator& domain) {
        CLI::Option* o = cmd->add_option(name, field, help)->check(domain);
        a->overrides.emplace_back(o, [&field, apply](RteConfig& c) { apply(c, field); });
    };
    over(
        "--threads-hw", a->threadsHw, "Hardware threads of 4 rays (default 64)",
        [](RteConfig& c, uint32_t v) { c.threads = v; }, integerIn(1, 4096));
    over(
        "--traversal-latency", a->traversalLatency, "Traversal unit latency [cycles] (14)",
        [](RteConfig& c, uint32_t v) { c.traversalLatency = v; }, integerIn(1, 1 << 20));
    over(
        "--geometry-latency", a->geometryLatency, "Geometry unit latency [cycles] (36)",
        [](RteConfig& c, uint32_t v) { c.geometryLatency = v; }, integerIn(1, 1 << 20));
    over(
        "--memory-latency", a->memoryLatency, "Main memory latency [cycles] (600)",
        [](RteConfig& c, uint32_t v) { c.memoryLatency = v; }, integerIn(1, 1 << 20));
    over(
        "--l2-latency", a->l2Latency, "L2 latency [cycles] (100)", [](RteConfig& c, uint32_t v) { c.l2Latency = v; },
        integerIn(1, 1 << 20));
    over(
        "--mem-bytes-per-cycle", a->memBytesPerCycle, "Memory bandwidth limit [bytes/cycle] (0: unlimited)",
        [](RteConfig& c, double v) { c.memoryBytesPerCycle = v; }, finiteIn(0, 1e12));
    over(
        "--stack-memory", a->stackMemory, "On-chip stack memory [bytes] (32768); the rest spills",
        [](RteConfig& c, uint32_t v) { c.stackMemoryBytes = v; }, integerIn(0, 1 << 30));
    over(
        "--stack-depth", a->stackDepth, "Maximum traversal stack depth (32)",
        [](RteConfig& c, uint32_t v) { c.maxStackDepth = v; }, integerIn(1, 47));
    over(
        "--treelet-bytes", a->treeletBytes, "Treelet size [node bytes] (32768)",
        [](RteConfig& c, uint32_t v) { c.treeletBytes = v; }, integerIn(1, 1 << 30));
    over(
        "--clock-ghz", a->clockGHz, "Clock converting cycles to seconds (2.0)",
        [](RteConfig& c, double v) { c.clockGHz = v; }, finiteIn(0, 1e3, true));
}

}  // namespace rl
