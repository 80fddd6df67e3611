// `raylab bench algorithms`: iterations per second of every algorithm on the
// SmallVCM scenes and the time each needs to reach one RMSE against a long
// raylab reference (the thesis's time-to-quality method, section 4.7).
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/image.h"
#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/experiment/methodology.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

struct AlgoBenchArgs {
    std::vector<std::string> scenes = {"smallvcm:0", "smallvcm:1", "smallvcm:2", "smallvcm:3"};
    std::vector<std::string> algorithms = {"pt", "lt", "bpt", "lvc-bpt", "ppm", "sppm", "pbpm", "vcm"};
    int size = 512;
    int threads = 2;
    double seconds = 10.0;      // per algorithm and scene
    double refSeconds = 120.0;  // the reference render (vcm), cached in refDir
    std::string refAlgorithm = "vcm";
    std::string refDir = "bench/refs";
    std::string json;
    double targetRmse = 0.0;  // 0: the worst final RMSE of pt, bpt, vcm, ppm per scene
    // Thesis-style photon search comparison on one scene (empty: skipped).
    std::string photonScene;
    std::string photonAlgorithm = "ppm";
};

Image referenceFor(const AlgoBenchArgs& a, const std::string& spec, const Scene& scene) {
    const ReferenceKey key{
        spec, std::to_string(a.size) + "x" + std::to_string(a.size), a.refAlgorithm, a.refSeconds, a.threads, 1000};
    return cachedReference(a.refDir, key, [&] {
        RenderSettings rs;
        rs.algorithm = parseAlgorithm(a.refAlgorithm, "--ref-algo");
        rs.threads = a.threads;
        rs.timeLimit = a.refSeconds;
        rs.seed = key.seed;
        return renderProgressive(scene, rs).image;
    });
}

struct Run {
    std::string label;
    RenderResult result;
};

// Prints iterations/s and the time to one RMSE: `target` if positive, else the worst final RMSE of the runs
// labelled pt, bpt, vcm or ppm (SmallVCM's four algorithms; lt and sppm miss some light paths, so they may never
// reach it) or, without those, of all runs. -1: not reached.
void report(const std::string& title, const std::string& spec, std::vector<Run>& runs, double target,
            nlohmann::json& out) {
    if (!(target > 0)) {
        for (const Run& r : runs)
            if ((r.label == "pt" || r.label == "bpt" || r.label == "vcm" || r.label == "ppm") &&
                !r.result.stats.curve.empty())
                target = std::max(target, r.result.stats.curve.back().rmse);
        if (!(target > 0))
            for (const Run& r : runs)
                if (!r.result.stats.curve.empty()) target = std::max(target, r.result.stats.curve.back().rmse);
    }
    std::printf("%s: time to RMSE %.4g\n", title.c_str(), target);
    for (const Run& r : runs) {
        const RenderStats& s = r.result.stats;
        double ips = s.seconds > 0 ? s.iterations / s.seconds : 0.0;
        double t = timeToRmse(s.curve, target);  // methodology.h (thesis 4.7)
        if (!std::isfinite(t)) t = -1.0;         // not reached
        double finalRmse = s.curve.empty() ? 0.0 : s.curve.back().rmse;
        std::printf("  %-22s %7.3f it/s  %5u it  final RMSE %.4g  time to RMSE %.3g s\n", r.label.c_str(), ips,
                    s.iterations, finalRmse, t);
        out.push_back({{"scene", spec},
                       {"run", r.label},
                       {"iterations_per_second", ips},
                       {"iterations", s.iterations},
                       {"final_rmse", finalRmse},
                       {"target_rmse", target},
                       {"seconds_to_target", t}});
    }
    std::fflush(stdout);
}

void runAlgorithmBench(const AlgoBenchArgs& a) {
    checkWritable(a.json, "--json");
    warningsQuiet() = true;
    nlohmann::json out = nlohmann::json::array();
    mkdir(a.refDir.c_str(), 0755);
    auto sceneOf = [&](const std::string& spec) {
        Scene scene = loadScene(spec);
        scene.camera.width = scene.camera.height = a.size;
        return scene;
    };
    for (const std::string& spec : a.scenes) {
        Scene scene = sceneOf(spec);
        Image ref = referenceFor(a, spec, scene);
        std::vector<Run> runs;
        for (const std::string& algo : a.algorithms) {
            RenderSettings st;
            st.algorithm = parseAlgorithm(algo, "--algos");
            st.threads = a.threads;
            st.timeLimit = a.seconds;
            st.reference = &ref;
            runs.push_back({algo, renderProgressive(scene, st)});
        }
        char title[256];
        std::snprintf(title, sizeof title, "%s %dx%d, %d threads, %.0f s each", spec.c_str(), a.size, a.size, a.threads,
                      a.seconds);
        report(title, spec, runs, a.targetRmse, out);
    }
    if (!a.photonScene.empty()) {
        Scene scene = sceneOf(a.photonScene);
        Image ref = referenceFor(a, a.photonScene, scene);
        std::vector<Run> runs;
        const std::pair<const char*, const char*> configs[] = {{"full", "while"},
                                                               {"full", "naive"},
                                                               {"stochastic-rectified", "while"},
                                                               {"stochastic-rectified", "naive"},
                                                               {"stochastic-original", "while"},
                                                               {"kdtree", "while"}};
        for (const auto& c : configs) {
            RenderSettings st;
            st.algorithm = parseAlgorithm(a.photonAlgorithm, "--photon-algo");
            st.threads = a.threads;
            st.timeLimit = a.seconds;
            st.reference = &ref;
            st.photonGrid = parsePhotonGrid(c.first);
            st.photonQuery = parsePhotonQuery(c.second);
            runs.push_back({std::string(c.first) + "/" + c.second, renderProgressive(scene, st)});
        }
        report("photon search (" + a.photonAlgorithm + ", " + a.photonScene + ")", a.photonScene, runs, 0.0, out);
    }
    if (!a.json.empty()) writeFileAtomically(a.json, out.dump(2) + "\n");
}

}  // namespace

void addAlgorithmBenchCommand(CLI::App* bench) {
    static AlgoBenchArgs args;
    CLI::App* c = bench->add_subcommand("algorithms", "Iterations/s and time to equal RMSE of every algorithm");
    c->add_option("--scenes", args.scenes, "Scenes");
    c->add_option("--algos", args.algorithms, "Algorithms");
    c->add_option("--size", args.size, "Square image size")->check(integerIn(1, 8192));
    c->add_option("--threads", args.threads, "Threads (0: all cores)")->check(threadCount());
    c->add_option("--seconds", args.seconds, "Seconds per algorithm and scene")->check(finiteIn(0, 1e6, true));
    c->add_option("--ref-seconds", args.refSeconds, "Seconds of the reference render (cached by all its settings)")
        ->check(finiteIn(0, 1e7, true));
    c->add_option("--ref-algo", args.refAlgorithm, "Algorithm of the reference");
    c->add_option("--ref-dir", args.refDir, "Folder of cached references");
    c->add_option("--json", args.json, "Write the results as JSON");
    c->add_option("--target-rmse", args.targetRmse, "RMSE for the time-to-quality column (0: automatic)")
        ->check(finiteIn(0, 1e30));
    c->add_option("--photon-scene", args.photonScene, "Also compare the photon search structures on this scene");
    c->add_option("--photon-algo", args.photonAlgorithm, "Algorithm of that comparison (ppm, pbpm, vcm, sppm)");
    c->callback([]() { runAlgorithmBench(args); });
}

}  // namespace rl
