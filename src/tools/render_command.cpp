// `raylab render SCENE ...`: progressive rendering with optional time-to-quality log and statistics.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/image.h"
#include "render/mapping/mapping_json.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "tools/commands.h"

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
    std::ofstream f(path);
    if (!f) throw std::runtime_error("cannot write " + path);
    f << "seconds,iterations,rmse\n";
    for (const ConvergencePoint& c : s.curve) f << c.seconds << "," << c.iterations << "," << c.rmse << "\n";
}

void writeStats(const std::string& path, const RenderOptions& o, const Scene& scene, const RenderStats& s,
                const PathTracerParams& params) {
    nlohmann::json j;
    j["algo"] = o.algorithm;
    j["accel"] = o.accel;
    j["scene"] = o.scene.spec;
    j["width"] = scene.camera.width;
    j["height"] = scene.camera.height;
    j["iterations"] = s.iterations;
    j["seconds"] = s.seconds;
    j["closest_hit_rays"] = s.rays;
    j["shadow_rays"] = s.shadowRays;
    j["rays_per_second"] = s.raysPerSecond();
    j["nan_inf_dropped"] = s.droppedSamples;
    j["seed"] = o.seed;
    j["threads"] = o.threads;
    j["max_depth"] = params.maxDepth;
    j["mis"] = o.mis;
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
    if (!s.curve.empty()) {
        nlohmann::json curve = nlohmann::json::array();
        for (const ConvergencePoint& c : s.curve)
            curve.push_back({{"seconds", c.seconds}, {"iterations", c.iterations}, {"rmse", c.rmse}});
        j["rmse_curve"] = curve;
    }
    std::ofstream f(path);
    if (!f) throw std::runtime_error("cannot write " + path);
    f << j.dump(2) << "\n";
}

void runRender(const RenderOptions& o) {
    if (o.spp && o.seconds > 0) throw std::invalid_argument("give either --spp or --time, not both");
    if (!o.log.empty() && o.reference.empty()) throw std::invalid_argument("--log needs --reference");
    if (o.mapping.empty() && (o.kernels || o.pathsPerFrame || o.poolSize))
        throw std::invalid_argument("--kernels, --paths-per-frame and --pool-size need --mapping");
    if (!o.mapping.empty()) validateMapping(o.algorithm, o.mapping, o.kernels);  // before loading the scene
    Scene scene;
    loadSceneForCommand(o.scene, scene);

    RenderSettings st;
    st.algorithm = o.algorithm;
    st.accel = o.accel;
    st.maxDepth = o.maxDepth;
    st.seed = o.seed;
    st.threads = o.threads;
    if (o.mis == "power")
        st.heuristic = MisHeuristic::Power;
    else if (o.mis == "balance")
        st.heuristic = MisHeuristic::Balance;
    else
        throw std::invalid_argument("--mis must be power or balance");
    st.radius = o.radius;
    st.alpha = o.alpha;
    st.photonGrid = o.photonGrid;
    st.photonQuery = o.photonQuery;
    st.mapping.name = o.mapping;
    st.mapping.kernels = o.kernels;
    st.mapping.pathsPerFrame = o.pathsPerFrame;
    st.mapping.poolSize = o.poolSize;
    st.iterations = o.spp;
    st.timeLimit = o.seconds;
    if (!o.spp && !(o.seconds > 0)) st.iterations = 16;
    Image reference;
    if (!o.reference.empty()) {
        reference = loadImage(o.reference);
        st.reference = &reference;
    }
    bool tty = isatty(2) && !o.quiet;
    RenderResult r = renderProgressive(scene, st, tty ? ProgressCallback(printProgress) : ProgressCallback());
    if (tty) std::fprintf(stderr, "\n");

    saveImage(r.image, o.output);
    std::string png = o.png.empty() ? replaceExtension(o.output, ".png") : o.png;
    if (png != o.output) saveImage(r.image, png, o.exposure);
    if (!o.log.empty()) writeCurve(o.log, r.stats);
    if (!o.stats.empty()) writeStats(o.stats, o, scene, r.stats, pathTracerParams(scene, st));
    const RenderStats& s = r.stats;
    std::printf("%s: %s %dx%d, %u %s in %.2f s, %.2f Mrays/s, %llu NaN/Inf dropped -> %s\n",
                o.scene.spec.c_str(), o.algorithm.c_str(), scene.camera.width, scene.camera.height, s.iterations,
                s.mapping.empty() ? "iterations" : "frames",
                s.seconds, s.raysPerSecond() * 1e-6, (unsigned long long)s.droppedSamples, o.output.c_str());
    if (!s.mapping.empty()) std::printf("%s", formatMappingStats(s.mapping).c_str());
    if (!s.curve.empty()) std::printf("  final RMSE vs reference: %.6g\n", s.curve.back().rmse);
}

}  // namespace

void addRenderCommand(CLI::App& app, RenderOptions& o) {
    CLI::App* cmd = app.add_subcommand("render", "Render a scene progressively");
    cmd->add_option("scene", o.scene.spec, "Scene file (.obj, .ply, .xml) or built-in name (smallvcm:0..3, furnace:A)")
        ->required();
    cmd->add_option("--algo", o.algorithm,
                    "Algorithm: pt (path tracing), eye (eye-light preview), lt, bpt, lvc-bpt, ppm, sppm, pbpm, vcm");
    cmd->add_option("--radius", o.radius,
                    "Initial merge radius, fraction of the scene's bounding-sphere radius");
    cmd->add_option("--alpha", o.alpha, "Radius reduction alpha (r_i = r_0 / (i+1)^((1-alpha)/2))");
    cmd->add_option("--photon-grid", o.photonGrid,
                    "Photon search: full, stochastic-rectified, stochastic-original, kdtree");
    cmd->add_option("--photon-query", o.photonQuery, "Photon query: naive or while");
    cmd->add_option("--mapping", o.mapping,
                    "Wide-SIMD mapping (docs/mappings.md). pt: naive-mk, naive-sk, regeneration-mk, regeneration-sk, "
                    "streaming-mk; bpt: naive-bpt, streaming-bpt, multi-bpt; lvc-bpt: lvc-bpt-sk, lvc-bpt-mk; "
                    "ppm, sppm, pbpm: the algorithm's name; vcm: vcm-sk, vcm-mk");
    cmd->add_option("--kernels", o.kernels,
                    "Kernels per step of regeneration-mk / streaming-mk: 1, 2, 3 (4: streaming-mk)");
    cmd->add_option("--paths-per-frame", o.pathsPerFrame, "Paths per frame of a mapping (default: one per pixel)");
    cmd->add_option("--pool-size", o.poolSize, "Persistent lanes / path-state slots of regeneration and streaming");
    cmd->add_option("--accel", o.accel, "Ray caster: embree or bvh (raylab's own)");
    cmd->add_option("--mis", o.mis, "MIS heuristic: power or balance");
    cmd->add_option("--spp", o.spp, "Iterations (one path per pixel each)");
    cmd->add_option("--time", o.seconds, "Render for this many seconds");
    cmd->add_option("--max-depth", o.maxDepth, "Maximum path segments (camera to first hit is one)");
    cmd->add_option("--seed", o.seed, "Random seed");
    cmd->add_option("--threads", o.threads, "Worker threads (0: all cores)");
    cmd->add_option("-o,--output", o.output, "Output image (.exr, .pfm, .png)");
    cmd->add_option("--png", o.png, "Also write this PNG (default: the output name with .png)");
    cmd->add_option("--exposure", o.exposure, "PNG exposure in stops");
    cmd->add_option("--reference", o.reference, "Reference image for the RMSE log");
    cmd->add_option("--log", o.log, "CSV of (seconds, iterations, rmse) at log-spaced times");
    cmd->add_option("--stats", o.stats, "JSON statistics");
    addSceneOptions(cmd, o.scene);
    cmd->add_flag("-q,--quiet", o.quiet, "No progress line");
    cmd->callback([&o]() { runRender(o); });
}

}  // namespace rl
