// `raylab compare`: the statistical verdicts of scripts/gpu-check (core/image_stats.h).
//   raylab compare same-paths A B --paths-per-pixel N [--noise C]   renders with the same random numbers
//   raylab compare seeds --a A1 A2 ... --b B1 B2 ... [--block 32]   estimators with different random numbers
// Both print one JSON object (and write it to --json).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/image.h"
#include "core/image_stats.h"
#include "tools/commands.h"

namespace rl {

namespace {

struct CompareArgs {
    std::string a, b, noise, json;
    std::vector<std::string> seedsA, seedsB;
    double pathsPerPixel = 1.0, alpha = 0.01, scaleB = 1.0;
    int block = 32;
};

void emit(const nlohmann::json& j, const std::string& path) {
    const std::string text = j.dump(2);
    std::printf("%s\n", text.c_str());
    if (path.empty()) return;
    writeFileAtomically(path, text + "\n");
}

double number(double x) { return std::isfinite(x) ? x : (x > 0 ? 1e300 : -1e300); }

}  // namespace

void addCompareCommand(CLI::App& app) {
    static CompareArgs args;  // CLI11 binds options to it for the whole run
    CLI::App* cmd = app.add_subcommand("compare", "Statistical comparison of renders (the verdicts of gpu-check)");
    cmd->require_subcommand(1);

    CLI::App* same = cmd->add_subcommand(
        "same-paths", "Two renders with the same random numbers: differing pixels and per-path divergence rate");
    same->add_option("a", args.a, "Image A (the GPU's)")->required()->check(CLI::ExistingFile);
    same->add_option("b", args.b, "Image B (the CPU's)")->required()->check(CLI::ExistingFile);
    same->add_option("--paths-per-pixel", args.pathsPerPixel, "Paths per pixel in each render (>= 1)")
        ->required()
        ->check(CLI::Range(1.0, 1e12));
    same->add_option("--noise", args.noise, "B's renderer with another seed: R = rmse(A,B) / rmse(noise,B)")
        ->check(CLI::ExistingFile);
    same->add_option("--json", args.json, "Also write the result here");
    same->callback([]() {
        const Image a = loadImage(args.a), b = loadImage(args.b);
        const SamePathsComparison r = compareSamePaths(a, b, args.pathsPerPixel);
        nlohmann::json j{{"test", "same-paths"},
                         {"pixels", r.pixels},
                         {"differing", r.differing},
                         {"differing_fraction", r.differingFraction},
                         {"paths_per_pixel", args.pathsPerPixel},
                         {"divergence_rate", r.divergenceRate},
                         {"rmse", r.rmse},
                         {"mean_a", diffImages(a, b).meanA},
                         {"mean_b", diffImages(a, b).meanB}};
        if (!args.noise.empty()) {
            const double noise = diffImages(loadImage(args.noise), b).rmse;
            j["noise_rmse"] = noise;
            j["ratio"] = number(noise > 0 ? r.rmse / noise : (r.rmse > 0 ? INFINITY : 0.0));
        }
        emit(j, args.json);
    });

    CLI::App* seeds = cmd->add_subcommand(
        "seeds", "Independent renders of two estimators (a seed each): block and whole-image Welch t-tests");
    seeds->add_option("--a", args.seedsA, "Renders of estimator A, one seed each (>= 2)")
        ->required()
        ->check(CLI::ExistingFile);
    seeds->add_option("--b", args.seedsB, "Renders of estimator B, one seed each (>= 2)")
        ->required()
        ->check(CLI::ExistingFile);
    seeds->add_option("--block", args.block, "Block size in pixels (>= 1)")->check(CLI::Range(1, 1 << 16));
    seeds->add_option("--alpha", args.alpha, "Family-wise false-alarm rate (0 < alpha < 1)")
        ->check(CLI::Range(1e-12, 0.5));
    seeds->add_option("--scale-b", args.scaleB, "Multiply B by this (a negative control: a known bias)")
        ->check(CLI::Range(1e-6, 1e6));
    seeds->add_option("--json", args.json, "Also write the result here");
    seeds->callback([]() {
        std::vector<Image> a, b;
        for (const std::string& f : args.seedsA) a.push_back(loadImage(f));
        for (const std::string& f : args.seedsB) b.push_back(loadImage(f));
        const SeedComparison r = compareSeeds(a, b, args.block, args.alpha, args.scaleB);
        emit(nlohmann::json{{"test", "seeds"},
                            {"seeds_a", a.size()},
                            {"seeds_b", b.size()},
                            {"block", args.block},
                            {"alpha", args.alpha},
                            {"scale_b", args.scaleB},
                            {"tests", r.tests},
                            {"min_p", r.minP},
                            {"threshold", r.threshold},
                            {"worst_t", number(r.worstT)},
                            {"worst", r.worst},
                            {"mean_a", r.meanA},
                            {"mean_b", r.meanB},
                            {"pass", r.pass}},
             args.json);
    });
}

}  // namespace rl
