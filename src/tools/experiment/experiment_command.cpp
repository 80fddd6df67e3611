// `raylab experiment list | NAME`: runs one entry of the experiment catalog into its output folder
// (docs/experiments.md).
#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "core/log.h"
#include "gpu/cuda_integrators.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/experiment/experiment.h"

namespace rl {

namespace {

void listExperiments() {
    int titleWidth = 5, thesisWidth = 6;  // the columns as wide as their longest entry
    for (const Experiment& e : experimentCatalog()) {
        titleWidth = std::max(titleWidth, int(e.title.size()));
        thesisWidth = std::max(thesisWidth, int(e.thesisRef.size()));
    }
    std::printf("%-12s %-*s %-*s %8s %8s\n", "name", titleWidth, "title", thesisWidth, "thesis", "quick", "full");
    for (const Experiment& e : experimentCatalog())
        std::printf("%-12s %-*s %-*s %6.1f m %6.0f m\n", e.name.c_str(), titleWidth, e.title.c_str(), thesisWidth,
                    e.thesisRef.c_str(), e.quickMinutes, e.fullMinutes);
    std::printf("expected minutes on 2 cores: quick (--quick) and full settings\n");
}

void runExperiment(const std::string& name, const ExperimentOptions& options, const std::string& command) {
    if (name == "list") return listExperiments();
    const Experiment* found = nullptr;
    std::string names;
    for (const Experiment& e : experimentCatalog()) {
        if (e.name == name) found = &e;
        names += (names.empty() ? "" : ", ") + e.name;
    }
    if (!found) throw std::invalid_argument("experiment '" + name + "' is not in the catalog (list, " + names + ")");
    if (options.device != "cpu" && options.device != "cuda")
        throw std::invalid_argument("--device must be cpu or cuda, got '" + options.device + "'");
    // Before any work: a CUDA run without a usable device (or in a build without CUDA) is a clear error.
    if (options.device == "cuda") cudaDeviceDescription();
    warningsQuiet() = true;
    ExperimentOutput out(found->name, options);
    out.describe(found->title, found->thesisRef, command);
    std::printf("raylab experiment %s (%s; %s) into %s\n", found->name.c_str(), found->title.c_str(),
                found->thesisRef.c_str(), out.options().outDir.c_str());
    std::fflush(stdout);
    found->run(out);
    out.finish();
    std::printf("wrote %s\n", out.path("experiment.json").c_str());
}

}  // namespace

void addExperimentCommand(CLI::App& app) {
    static std::string name;
    static ExperimentOptions options;
    static std::string command;
    CLI::App* c = app.add_subcommand("experiment",
                                     "Re-run one of the thesis's tables or figures (`experiment list`: all of them)");
    c->add_option("name", name, "Experiment name, or list")->required();
    c->add_flag("--quick", options.quick, "Minutes on 2 cores (CI) instead of the thesis's settings");
    c->add_option("--device", options.device, "cpu or cuda (the CUDA back end; needs a GPU)")
        ->check(CLI::IsMember({"cpu", "cuda"}));
    c->add_option("--out", options.outDir, "Output folder (default: experiments/NAME)");
    c->add_option("--threads", options.threads, "Threads (0: all cores)")->check(threadCount());
    c->add_option("--repeats", options.repeats, "Repeated runs, seed + r (0: 1 with --quick, else 3)")
        ->check(integerIn(0, 1000));
    c->add_option("--seed", options.seed, "Seed of the first repeat");
    c->add_option("--ref-dir", options.refDir, "Cache of reference renders (default: OUT/../refs)");
    c->callback([c]() {
        command = "raylab experiment " + name;
        for (const std::string& a : c->remaining()) command += " " + a;
        if (options.quick) command += " --quick";
        if (options.device != "cpu") command += " --device " + options.device;
        if (!options.outDir.empty()) command += " --out " + options.outDir;
        if (options.threads) command += " --threads " + std::to_string(options.threads);
        if (options.repeats) command += " --repeats " + std::to_string(options.repeats);
        if (options.seed) command += " --seed " + std::to_string(options.seed);
        runExperiment(name, options, command);
    });
}

}  // namespace rl
