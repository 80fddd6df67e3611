// `raylab reference SCENE --time H`: a long reference render in independent batches with its per-pixel
// variance and noise floor (tools/reference_batches.h, docs/experiments.md "References"); SIGINT stops it
// after the current iteration with the batch in progress checkpointed, and the same command resumes it.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "render/catalog.h"
#include "render/settings.h"
#include "scene/scene.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/reference_batches.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

struct ReferenceOptions {
    SceneArgs scene;
    std::string algorithm = "vcm", output;
    double hours = 0, seconds = 0, checkpointEvery = 60;
    uint32_t spp = 0, seed = 0;
    int batches = 8, threads = 0;
};

std::atomic<bool> gStop{false};
void requestStop(int sig) {
    gStop = true;
    std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

void runReference(const CLI::App* cmd, const ReferenceOptions& o) {
    const int budgets = int(cmd->count("--time") > 0) + int(cmd->count("--seconds") > 0) + int(o.spp > 0);
    if (budgets != 1) throw std::invalid_argument("give exactly one of --time HOURS, --seconds S and --spp N");
    if (o.spp > 0 && o.spp < uint32_t(o.batches))
        throw std::invalid_argument("--spp " + std::to_string(o.spp) + " is fewer than --batches " +
                                    std::to_string(o.batches) + " (each batch needs an iteration)");
    RenderSettings st;
    st.algorithm = parseAlgorithm(o.algorithm, "--algo");
    st.threads = o.threads;
    st.seed = o.seed;
    const double total = cmd->count("--time") ? o.hours * 3600.0 : o.seconds;
    st.timeLimit = total / o.batches;  // a batch's budget: what validateSettings checks before the work
    st.iterations = o.spp / uint32_t(o.batches);
    validateSettings(st);
    std::string stem = o.output.empty() ? "refs/" + sceneFileStem(o.scene.spec) + "_" + o.algorithm : o.output;
    if (std::filesystem::path(stem).extension() == ".exr") stem = stem.substr(0, stem.size() - 4);
    const std::filesystem::path parent = std::filesystem::path(stem).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    checkWritable(stem + ".exr", "--output");
    checkWritable(stem + ".variance.exr", "--output");

    Scene scene;
    loadSceneForCommand(o.scene, scene);
    ReferenceJob job;
    job.stem = stem;
    job.batches = o.batches;
    job.secondsPerBatch = st.timeLimit;
    job.iterationsPerBatch = st.iterations;
    job.checkpointEvery = o.checkpointEvery;
    job.stop = &gStop;
    job.description = {{"scene", o.scene.spec},
                       {"size", std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height)},
                       {"algorithm", o.algorithm}};
    std::printf("reference: %s, %s, %d batches of %s -> %s.exr\n", o.scene.spec.c_str(), o.algorithm.c_str(), o.batches,
                o.spp ? (std::to_string(job.iterationsPerBatch) + " iterations").c_str()
                      : (std::to_string(job.secondsPerBatch) + " s").c_str(),
                stem.c_str());
    std::fflush(stdout);
    std::signal(SIGINT, requestStop);
    std::signal(SIGTERM, requestStop);
    const BatchedReference ref = renderBatchedReference(scene, st, job);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (ref.interrupted)
        throw RenderInterrupted("interrupted: the finished batches and a checkpoint of the current one are in " + stem +
                                ".batches/ (run the same command again to resume)");
    std::printf("reference: %.1f s in %d batches, noise floor: relative RMSE %.4g, RMSE %.4g -> %s, %s, %s.json\n",
                ref.info.seconds, ref.info.batches, ref.info.noiseFloorRmse, ref.info.noiseFloorAbsoluteRmse,
                ref.info.exr.c_str(), ref.info.varianceExr.c_str(), stem.c_str());
}

}  // namespace

void addReferenceCommand(CLI::App& app) {
    static ReferenceOptions o;
    CLI::App* cmd = app.add_subcommand(
        "reference", "Render a long reference in independent batches with its per-pixel variance (resumable)");
    cmd->add_option("scene", o.scene.spec, "Scene file or built-in name")->required();
    addSceneOptions(cmd, o.scene);
    cmd->add_option("--algo", o.algorithm,
                    "Algorithm (default vcm, the most robust): " + joinNames(algorithmCatalog()));
    cmd->add_option("--time", o.hours, "Total rendering time in hours (fractions allowed)")
        ->check(finiteIn(0, 1e4, true));
    cmd->add_option("--seconds", o.seconds, "Total rendering time in seconds (instead of --time)")
        ->check(finiteIn(0, 1e8, true));
    cmd->add_option("--spp", o.spp, "Total iterations, split over the batches (instead of a time)")
        ->check(integerIn(1, 1ll << 30));
    cmd->add_option("--batches", o.batches, "Independent batches (each its own seeds) for the variance")
        ->check(integerIn(2, 1024));
    cmd->add_option("-o,--output", o.output,
                    "Output stem: STEM.exr, STEM.variance.exr, STEM.json, STEM.batches/ (default refs/SCENE_ALGO)");
    cmd->add_option("--seed", o.seed, "Seed of the reference (batch b uses seed + 1000 (b + 1))");
    cmd->add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(threadCount());
    cmd->add_option("--checkpoint-every", o.checkpointEvery, "Seconds between checkpoints of the batch in progress")
        ->check(finiteIn(0, 1e6, true));
    cmd->callback([cmd] { runReference(cmd, o); });
}

}  // namespace rl
