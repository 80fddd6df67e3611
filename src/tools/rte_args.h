// The options of `raylab rte`, shared by the command (rte_command.cpp) and the Python module's raylab.rte()
// (python/bind_rte.cpp), so that both parse, validate and report a simulation the same way.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "rte/rte_simulation.h"
#include "tools/commands.h"

namespace rl {

struct RteArgs {
    SceneArgs scene;
    std::string workload = "ao16", shader = "tail", treelets, l2, accel = "bkd", bkdBuilder = "sah", treeletQueues;
    std::string config, json, output, instances = "auto";
    float aoRadius = kRteDefaultAoRadius;
    uint32_t seed = 0, spp = 1, maxDepth = 0;
    int threads = 0;
    // RteConfig overrides, applied after --config when given.
    uint32_t threadsHw = 0, traversalLatency = 0, geometryLatency = 0, memoryLatency = 0, l2Latency = 0;
    uint32_t stackMemory = 0, stackDepth = 0, treeletBytes = 0;
    double memBytesPerCycle = 0.0, clockGHz = 0.0;
    std::vector<std::pair<CLI::Option*, std::function<void(RteConfig&)>>> overrides;
};

// Adds the options (and the scene positional) to `cmd`, bound to `a`, which must outlive it.
void addRteOptions(CLI::App* cmd, RteArgs& a);
// The simulation the parsed options ask for: names parsed, the RteConfig of --config with the overrides
// applied, validated (std::invalid_argument naming the option).
RteSimulationOptions rteSimulationOptionsOf(const RteArgs& a);
// The statistics `raylab rte --json` writes.
nlohmann::json rteResultJson(const RteArgs& a, const RteSimulationOptions& so, const RteSimulationResult& r);

}  // namespace rl
