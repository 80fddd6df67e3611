// raylab.rte(scene, **options) -> dict: a workload through the ray traversal engine simulator (rte_simulation.h)
// with the options of `raylab rte` and the statistics of `raylab rte --json`, from the command's own
// functions (src/tools/rte_args.h).
#include <set>

#include "bind.h"
#include "cli_args.h"
#include "core/parallel.h"
#include "rte/rte_report.h"
#include "rte/rte_simulation.h"
#include "tools/commands.h"
#include "tools/rte_args.h"

namespace rlpy {

namespace {

// The options of `raylab rte` that rte() applies. Not keywords: the files the CLI writes (--json,
// --output), since rte() returns the statistics; nor an option added to the CLI later, until it is handled.
bool isRteKeyword(const CLI::Option& o) {
    // clang-format off
    static const std::set<std::string> handled = {
        "size", "env", "sun", "lookat", "fov", "workload", "shader", "treelets", "l2", "treelet-queues", "accel",
        "bkd-builder", "instances", "config", "ao-radius", "seed", "spp", "max-depth", "threads", "threads-hw",
        "traversal-latency", "geometry-latency", "memory-latency", "l2-latency", "mem-bytes-per-cycle",
        "stack-memory", "stack-depth", "treelet-bytes", "clock-ghz"};
    // clang-format on
    return handled.count(o.get_lnames().front()) > 0;
}

// The `rte` sub-command with the CLI's options bound to `args` and no callback.
CLI::App* rteCommand(CLI::App& app, rl::RteArgs& args) {
    CLI::App* cmd = app.add_subcommand("rte");
    rl::addRteOptions(cmd, args);
    return cmd;
}

py::object rte(const py::object& sceneArg, const py::kwargs& kwargs) {
    CLI::App app;
    rl::RteArgs args;
    CLI::App* cmd = rteCommand(app, args);
    const std::string spec = pathOf(sceneArg);
    parseKeywords(app, cmd, spec, kwargs, isRteKeyword, "raylab.rte");
    const rl::RteSimulationOptions so = rl::rteSimulationOptionsOf(args);
    requireScene(spec);
    nlohmann::json stats;
    {
        py::gil_scoped_release nogil;
        rl::ThreadLimit limit(args.threads);
        rl::Scene scene;
        rl::loadSceneForCommand(args.scene, scene, /*defaultSunIfUnlit=*/so.workload == "pt");
        scene.name = spec;
        const rl::RteSimulationResult r = rl::simulateRte(scene, so);
        // `raylab rte --json`'s keys, plus "valid": rte() reports a failed validation there instead of
        // raising, so that the statistics stay readable.
        stats = rl::rteResultJson(args, so, r);
        stats["valid"] = r.valid();
    }
    return pythonOf(stats);
}

}  // namespace

void bindRte(py::module_& m) {
    m.def("rte", &rte, py::arg("scene"),
          "rte(scene, **options) -> dict\n\n"
          "Runs a workload (workload='ao16' or 'pt') through the cycle-level model of the ray traversal engine "
          "and validates every ray. The keywords are the options of `raylab rte` in snake_case (size=(w, h), "
          "accel='bkd', treelets='on', config='unit.json', memory_latency=600, ...; rte_options() lists them). "
          "Returns the statistics of `raylab rte --json` under its keys, plus 'valid' (rays and image agree "
          "with Embree and the software renderer).");
    m.def(
        "rte_options",
        [] {
            CLI::App app;
            rl::RteArgs args;
            return keywordTable(rteCommand(app, args), isRteKeyword);
        },
        "The keywords of rte(): [{keyword, option, help, domain, group}], from the CLI's definitions.");
}

}  // namespace rlpy
