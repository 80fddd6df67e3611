// `raylab render SCENE ...`: progressive rendering with optional time-to-quality log and statistics.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"
#include "core/image.h"
#include "render/driver/checkpoint.h"
#include "render/driver/distributed.h"
#include "render/driver/driver.h"
#include "render/mapping/mapping_json.h"
#include "scene/scene.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/preview/live_preview.h"
#include "tools/render_args.h"
#include "tools/vpl_stats_json.h"

namespace rl {

namespace {

std::string replaceExtension(const std::string& path, const std::string& ext) {
    size_t dot = path.find_last_of('.');
    size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ext;
    return path.substr(0, dot) + ext;
}

void printProgress(const RenderStats& s, const RenderSettings& st) {
    double remaining = 0.0;
    if (st.iterations)
        remaining = s.iterations ? s.seconds / s.iterations * (st.iterations - s.iterations) : 0.0;
    else
        remaining = st.timeLimit - s.seconds;
    std::fprintf(stderr, "\r  iteration %u  %.1f s  %.2f Mrays/s  %.1f s left   ", s.iterations, s.seconds,
                 s.raysPerSecond() * 1e-6, remaining > 0 ? remaining : 0.0);
    std::fflush(stderr);
}

void writeCurve(const std::string& path, const RenderStats& s) {
    std::ostringstream f;
    f << "seconds,iterations,rmse\n";
    for (const ConvergencePoint& c : s.curve) f << c.seconds << "," << c.iterations << "," << c.rmse << "\n";
    writeFileAtomically(path, f.str());
}

}  // namespace

nlohmann::json renderStatsJson(const RenderOptions& o, const RenderSettings& st, const Scene& scene,
                               const RenderStats& s) {
    const PathTracerParams params = pathTracerParams(scene, st);
    nlohmann::json j;
    j["algo"] = nameOf(algorithmOf(st));
    j["accel"] = st.device == Device::Cuda ? "bvh" : nameOf(st.accel);  // the CUDA back end has raylab's BVH only
    j["device"] = nameOf(st.device);
    j["device_description"] = s.device;
    j["prepare_seconds"] = s.prepareSeconds;
    j["scene"] = o.scene.spec;
    j["width"] = scene.camera.width;
    j["height"] = scene.camera.height;
    j["filter"] = nameOf(scene.camera.filter.type);  // the pixel filter (docs/render.md)
    j["filter_radius"] = scene.camera.filter.radius;
    j["iterations"] = s.iterations;
    j["interrupted"] = s.interrupted;  // ended by SIGINT / SIGTERM before its --spp or --time
    if (distributedJob().size > 1) {   // where rank 0's time went (docs/distributed.md)
        const DistributedTimes& t = distributedTimes();
        j["ranks"] = t.ranks;
        j["rank0_render_seconds"] = t.render;
        j["rank0_gather_seconds"] = t.gather;
        j["rank0_wait_seconds"] = t.wait;
    }
    j["seconds"] = s.seconds;
    j["closest_hit_rays"] = s.rays;
    j["shadow_rays"] = s.shadowRays;
    j["rays_per_second"] = s.raysPerSecond();
    j["nan_inf_dropped"] = s.droppedSamples;
    j["seed"] = o.seed;
    j["threads"] = o.threads;
    j["max_depth"] = params.maxDepth;
    j["mis"] = o.mis;
    j["sampler"] = nameOf(params.sampler);
    j["rr"] = nameOf(params.rr);
    j["rr_depth"] = params.rrDepth;
    j["light_select"] = nameOf(params.lightSelect);
    if (!s.bidir.empty()) {
        j["radius"] = o.radius;
        j["alpha"] = o.alpha;
        j["photon_grid"] = o.photonGrid;
        j["photon_query"] = o.photonQuery;
        j["average_light_path_length"] = s.averageLightPathLength;
        nlohmann::json its = nlohmann::json::array();
        for (const BidirIterationStats& b : s.bidir)
            its.push_back({{"radius", b.radius},
                           {"light_vertex_cache_bytes", b.lightVertexBytes},
                           {"photon_bytes", b.photonBytes},
                           {"grid_bytes", b.gridBytes},
                           {"light_vertices", b.lightVertices},
                           {"cache_capacity", b.cacheCapacity},
                           {"dropped_vertices", b.droppedVertices},
                           {"connections", b.connections},
                           {"merges", b.merges},
                           {"light_pass_seconds", b.lightPassSeconds},
                           {"build_seconds", b.buildSeconds},
                           {"camera_pass_seconds", b.cameraPassSeconds}});
        j["per_iteration"] = its;
    }
    if (!s.mapping.empty()) addMappingStatsJson(s.mapping, j);
    if (!s.vpl.empty()) addVplStatsJson(st.vpl, s.vpl, j);
    if (!s.curve.empty()) {
        nlohmann::json curve = nlohmann::json::array();
        for (const ConvergencePoint& c : s.curve)
            curve.push_back({{"seconds", c.seconds}, {"iterations", c.iterations}, {"rmse", c.rmse}});
        j["rmse_curve"] = curve;
    }
    return j;
}

RenderSettings renderSettingsOf(const RenderOptions& o) {
    if (o.spp && o.seconds > 0) throw std::invalid_argument("give either --spp or --time, not both");
    if (!(o.seconds >= 0) || !std::isfinite(o.seconds)) throw std::invalid_argument("--time must be >= 0 seconds");
    if (!o.log.empty() && o.reference.empty()) throw std::invalid_argument("--log needs --reference");
    if (!std::isfinite(o.exposure)) throw std::invalid_argument("--exposure must be a finite number of stops");
    RenderSettings st;
    if (!o.algorithm.empty()) st.algorithm = parseAlgorithm(o.algorithm);  // else implied by --mapping
    st.device = parseDevice(o.device);
    st.accel = parseAccel(o.accel);
    st.heuristic = parseMis(o.mis);
    st.sampler = parseSampler(o.sampler);
    if (!o.rr.empty()) st.rr = parseRoulette(o.rr);
    st.rrDepth = o.rrDepth;
    st.lightSelect = parseLightSelection(o.lightSelect);
    st.photonGrid = parsePhotonGrid(o.photonGrid);
    st.photonQuery = parsePhotonQuery(o.photonQuery);
    st.maxDepth = o.maxDepth;
    st.seed = o.seed;
    st.threads = o.threads;
    st.radius = o.radius;
    st.alpha = o.alpha;
    st.mapping.id = parseMapping(o.mapping);
    st.mapping.kernels = o.kernels;
    st.mapping.pathsPerFrame = o.pathsPerFrame;
    st.mapping.poolSize = o.poolSize;
    st.vpl = vplParamsOf(o.vpl);
    st.iterations = o.spp;
    st.timeLimit = o.seconds;
    if (!o.spp && !(o.seconds > 0)) st.iterations = 16;
    validateSettings(st);
    return st;
}

namespace {

// The catalog's algorithms with a property, as "a, b and c".
template <class Pred>
std::string algorithmsWhere(Pred pred) {
    std::vector<std::string> names;
    for (const AlgorithmInfo& i : algorithmCatalog())
        if (pred(i)) names.push_back(i.name);
    std::string out;
    for (size_t k = 0; k < names.size(); ++k) out += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + names[k];
    return out;
}

}  // namespace

void refuseInapplicable(const CLI::App* cmd, const RenderSettings& st) {
    const Algorithm a = algorithmOf(st);
    if (!info(a).merges)
        for (const char* option : {"--radius", "--alpha", "--photon-grid", "--photon-query"})
            if (cmd->count(option))
                throw std::invalid_argument(std::string(option) + " applies to the photon-merging algorithms " +
                                            algorithmsWhere([](const AlgorithmInfo& i) { return i.merges; }) +
                                            ", not to --algo " + nameOf(a));
    if (!info(a).manyLight)
        for (const CLI::Option* option : cmd->get_options())
            if (option->get_group() == kVplOptionsGroup && option->count())
                throw std::invalid_argument(option->get_name() + " applies to the many-light methods " +
                                            algorithmsWhere([](const AlgorithmInfo& i) { return i.manyLight; }) +
                                            ", not to --algo " + nameOf(a));
}

namespace {

// SIGINT / SIGTERM end the render after the current iteration, and what was rendered is written; a second
// signal ends the process at once (the default action, restored by the first).
std::atomic<bool> gStopRequested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
extern "C" void requestStop(int sig) {
    gStopRequested.store(true);
    std::signal(sig, SIG_DFL);
}

void runRender(const CLI::App* cmd, const RenderOptions& o) {
    RenderSettings st = renderSettingsOf(o);  // before loading the scene
    refuseInapplicable(cmd, st);
    if (o.checkpoint.empty() && cmd->count("--checkpoint-every"))
        throw std::invalid_argument("--checkpoint-every needs --checkpoint FILE");
    const bool root = isRootRank();  // under mpirun rank 0 writes the job's files (docs/distributed.md)
    const std::string png = o.png.empty() ? replaceExtension(o.output, ".png") : o.png;
    checkWritable(o.output, "--output");
    checkWritable(png, "--png");
    checkWritable(o.log, "--log");
    checkWritable(o.stats, "--stats");
    if (root) checkWritable(o.checkpoint, "--checkpoint");
    Scene scene;
    loadSceneForCommand(o.scene, scene);
    Image reference;
    if (!o.reference.empty()) {
        reference = loadImage(o.reference);
        if (reference.width != scene.camera.width || reference.height != scene.camera.height)
            throw std::invalid_argument("--reference " + o.reference + " is " + std::to_string(reference.width) + "x" +
                                        std::to_string(reference.height) + ", the render " +
                                        std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height));
        st.reference = &reference;
    }
    bool tty = (isatty(2) || distributedJob().size > 1) && !o.quiet && root;
    // Under mpirun rank 0 alone shows the job's gathered film (the others would contend for the port).
    LivePreview preview(root ? o.preview : PreviewOptions{}, {o.scene.spec + ", " + nameOf(algorithmOf(st)),
                                                              scene.camera.width, scene.camera.height, o.exposure});
    st.stop = &gStopRequested;
    std::signal(SIGINT, requestStop);
    std::signal(SIGTERM, requestStop);
    std::vector<LoopHook> hooks = preview.hooks();
    const CheckpointIdentity identity = checkpointIdentity(scene, st);
    LoopOptions loop;
    loop.rankTimeoutSeconds = o.rankTimeout;
    Checkpoint resumed;
    if (!o.resume.empty()) {  // --spp / --time then count the checkpoint's iterations / seconds in
        resumed = readCheckpoint(o.resume);
        checkSameRender(o.resume, resumed.identity, identity);
        loop.start = &resumed.start;
    }
    if (root && !o.checkpoint.empty()) hooks.push_back(checkpointHook(o.checkpoint, o.checkpointEvery, identity));
    RenderResult r =
        renderProgressive(scene, st, tty ? ProgressCallback(printProgress) : ProgressCallback(), hooks, loop);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (!root) return;
    if (tty) std::fprintf(stderr, "\n");

    saveImage(r.image, o.output);
    if (png != o.output) saveImage(r.image, png, o.exposure);
    if (!o.log.empty()) writeCurve(o.log, r.stats);
    if (!o.stats.empty()) writeFileAtomically(o.stats, renderStatsJson(o, st, scene, r.stats).dump(2) + "\n");
    const RenderStats& s = r.stats;
    std::printf("%s: %s%s%s %dx%d on %s, %u %s in %.2f s, %.2f Mrays/s, %llu NaN/Inf dropped -> %s\n",
                o.scene.spec.c_str(), nameOf(algorithmOf(st)), st.mapping.id == Mapping::None ? "" : " mapping ",
                nameOf(st.mapping.id), scene.camera.width, scene.camera.height, s.device.c_str(), s.iterations,
                s.mapping.empty() ? "iterations" : "frames", s.seconds, s.raysPerSecond() * 1e-6,
                (unsigned long long)s.droppedSamples, o.output.c_str());
    if (!s.mapping.empty()) std::printf("%s", formatMappingStats(s.mapping).c_str());
    if (!s.curve.empty()) std::printf("  final RMSE vs reference: %.6g\n", s.curve.back().rmse);
    if (!s.interrupted) {  // --preview-hold; SIGINT / SIGTERM end it
        std::signal(SIGINT, requestStop);
        std::signal(SIGTERM, requestStop);
        preview.hold(&gStopRequested);
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
    }
    const std::string kept = std::to_string(s.iterations) + " iterations rendered so far to " + o.output +
                             (o.checkpoint.empty() ? ""
                                                   : " and the checkpoint " + o.checkpoint +
                                                         " (continue with --resume " + o.checkpoint + ")");
    if (!distributedFailure().empty()) {
        std::fprintf(stderr, "raylab: error: %s; wrote the %s\n", distributedFailure().c_str(), kept.c_str());
        abortDistributed(4);  // MPI_Finalize would wait for the lost rank
    }
    if (s.interrupted) throw RenderInterrupted("interrupted: wrote the " + kept);
}

}  // namespace

void addRenderCommand(CLI::App& app, RenderOptions& o) {
    CLI::App* cmd = app.add_subcommand("render", "Render a scene progressively");
    cmd->add_option("scene", o.scene.spec, "Scene file (.obj, .ply, .xml) or built-in name (smallvcm:0..3, furnace:A)")
        ->required();
    cmd->add_option("--algo", o.algorithm,
                    "Algorithm: " + joinNames(algorithmCatalog()) +
                        " (default: the mapping's, else pt; `raylab list` shows the catalog)");
    cmd->add_option("--device", o.device, "Device: " + joinNames(deviceNames()));
    cmd->add_option("--radius", o.radius, "Initial merge radius, fraction of the scene's bounding-sphere radius")
        ->check(finiteIn(0, 10, true));
    cmd->add_option("--alpha", o.alpha, "Radius reduction alpha (r_i = r_0 / (i+1)^((1-alpha)/2))")
        ->check(finiteIn(0, 1, true));
    cmd->add_option("--photon-grid", o.photonGrid, "Photon search: " + joinNames(photonGridNames()));
    cmd->add_option("--photon-query", o.photonQuery, "Photon query: " + joinNames(photonQueryNames()));
    cmd->add_option("--mapping", o.mapping,
                    "Wide-SIMD mapping (docs/mappings.md; it implies its --algo): " + mappingNamesOf());
    cmd->add_option("--kernels", o.kernels, "Kernels per step: " + kernelConfigsText())->check(integerIn(1, 4));
    cmd->add_option("--paths-per-frame", o.pathsPerFrame, "Paths per frame of a mapping (default: one per pixel)")
        ->check(integerIn(1, (1ll << 31) - 1));
    cmd->add_option("--pool-size", o.poolSize, "Persistent lanes / path-state slots of regeneration and streaming")
        ->check(integerIn(1, 1ll << 30));
    cmd->add_option("--accel", o.accel, "CPU ray caster: " + joinNames(accelNames()));
    cmd->add_option("--mis", o.mis, "MIS heuristic: " + joinNames(misNames()));
    cmd->add_option("--sampler", o.sampler, "Random numbers: " + joinNames(samplerNames()) + " (default tea)");
    cmd->add_option("--rr", o.rr,
                    "Russian roulette: " + joinNames(rouletteNames()) +
                        " (default: albedo for built-in scenes, throughput for scene files; pt only for throughput)");
    cmd->add_option("--rr-depth", o.rrDepth,
                    "First vertex where roulette may end a path (default: 1 for albedo, 5 for throughput)")
        ->check(integerIn(1, kMaxRouletteDepth));
    cmd->add_option("--light-select", o.lightSelect,
                    "Light selection: " + joinNames(lightSelectionNames()) + " (default uniform)");
    cmd->add_option("--spp", o.spp, "Iterations (one path per pixel each; default 16 without --time)")
        ->check(integerIn(1, 1ll << 30));
    cmd->add_option("--time", o.seconds, "Render for this many seconds")->check(finiteIn(0, 1e7, true));
    cmd->add_option("--max-depth", o.maxDepth,
                    "Maximum path segments (camera to first hit is one; default: the scene's, else unbounded)")
        ->check(integerIn(1, 1 << 20));
    cmd->add_option("--seed", o.seed, "Random seed");
    cmd->add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(threadCount());
    cmd->add_option("-o,--output", o.output, "Output image (.exr, .pfm, .png)");
    cmd->add_option("--png", o.png, "Also write this PNG (default: the output name with .png)");
    cmd->add_option("--exposure", o.exposure, "PNG exposure in stops")->check(finiteIn(-64, 64));
    cmd->add_option("--reference", o.reference, "Reference image for the RMSE log");
    cmd->add_option("--log", o.log, "CSV of (seconds, iterations, rmse) at log-spaced times");
    cmd->add_option("--stats", o.stats, "JSON statistics");
    cmd->add_option("--checkpoint", o.checkpoint,
                    "Write the render's state to this file at the end, on SIGINT / SIGTERM and every "
                    "--checkpoint-every seconds");
    cmd->add_option("--checkpoint-every", o.checkpointEvery, "Seconds of rendering between checkpoints (> 0)")
        ->check(finiteIn(0, 1e7, true));
    cmd->add_option("--resume", o.resume,
                    "Continue the render of this checkpoint (--spp / --time then count its iterations / seconds)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--rank-timeout", o.rankTimeout,
                    "Under mpirun: seconds rank 0 waits for a rank's frame before it reports the rank lost (> 0)")
        ->check(finiteIn(0, 1e6, true));
    addVplOptions(cmd, o.vpl);
    addSceneOptions(cmd, o.scene);
    addPreviewOptions(cmd, o.preview);
    cmd->add_flag("-q,--quiet", o.quiet, "No progress line");
    cmd->callback([&o, cmd]() { runRender(cmd, o); });
}

}  // namespace rl
