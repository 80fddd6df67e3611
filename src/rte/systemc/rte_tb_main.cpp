// rte-systemc-tb: the example SystemC testbench of the RTE (issue 5 item 7).
// Runs a workload (default: AO, 16 rays per pixel) through RteModule (clocked by
// an sc_clock, memory through TLM-2.0 to RteMemoryTarget), then the same
// workload through the plain loop (runRteWorkload), and compares the statistics,
// the rays and their results, and the images; exits non-zero on any difference.
//
// Compiled with -std=c++17 (SystemC 2.3.4's ABI check); scene loading and the
// workloads are behind rte_tb_case.h (C++20 TU).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <systemc>
#include <utility>
#include <vector>

#include "rte/systemc/rte_module.h"
#include "rte/systemc/rte_tb_case.h"

namespace {

using namespace rl;

std::vector<std::pair<std::string, uint64_t>> flatten(const RteStats& s) {
    std::vector<std::pair<std::string, uint64_t>> f = {{"cycles", s.cycles}, {"rays", s.rays}, {"packets", s.packets}};
    auto cache = [&f](const char* name, const RteCacheStats& c) {
        std::string n = name;
        f.push_back({n + ".accesses", c.accesses});
        f.push_back({n + ".hits", c.hits});
        f.push_back({n + ".merged_misses", c.mergedMisses});
        f.push_back({n + ".misses", c.misses});
        f.push_back({n + ".bytes_served", c.bytesServed});
        f.push_back({n + ".bytes_fetched", c.bytesFetched});
    };
    cache("l1_node", s.nodeL1);
    cache("l1_vertex", s.vertexL1);
    cache("l2_node", s.nodeL2);
    cache("l2_vertex", s.vertexL2);
    f.push_back({"ray_bytes", s.rayBytes});
    f.push_back({"memory_bytes", s.memoryBytes});
    f.push_back({"stack_spill_bytes", s.stackSpillBytes});
    f.push_back({"latency_sum", s.latencySum});
    f.push_back({"queue_switches", s.queueSwitches});
    f.push_back({"queue_size_at_switch_sum", s.queueSizeAtSwitchSum});
    f.push_back({"treelet_crossings", s.treeletCrossings});
    f.push_back({"traversal_steps", s.traversalSteps});
    f.push_back({"geometry_ops", s.geometryOps});
    f.push_back({"traversal_idle_cycles", s.traversalIdleCycles});
    f.push_back({"geometry_idle_cycles", s.geometryIdleCycles});
    f.push_back({"max_stack_depth", s.maxStackDepth});
    return f;
}

void printDerived(const char* label, const RteStats& s, double ghz) {
    std::printf(
        "%s: %.3f M rays/s at %.1f GHz, L1 hit rate node %.4f vertex %.4f, L2 node %.4f vertex %.4f, "
        "avg latency %.1f cycles, avg queue %.1f, memory %.2f GB/s, rays %.2f GB/s\n",
        label, s.mraysPerSecond(ghz), ghz, s.nodeL1.hitRate(), s.vertexL1.hitRate(), s.nodeL2.hitRate(),
        s.vertexL2.hitRate(), s.averageLatency(), s.averageQueueSize(), s.gbps(s.memoryBytes, ghz),
        s.gbps(s.rayBytes, ghz));
}

double seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

bool onOff(const std::string& v, const char* option) {
    if (v == "on") return true;
    if (v == "off") return false;
    throw std::invalid_argument(std::string(option) + ": expected on or off");
}

std::string defaultScene() {
    std::string sibenik = std::string(RAYLAB_SHARED_SCENES) + "/sibenik/sibenik.obj";
    return std::ifstream(sibenik).good() ? sibenik : "smallvcm:1";
}

}  // namespace

int sc_main(int argc, char* argv[]) {
    CLI::App app{"rte-systemc-tb: the RTE model in SystemC (sc_clock, TLM-2.0 memory) against the plain loop"};
    RteTbOptions options;
    options.scene = defaultScene();
    std::string size = "32x32", treelets = "off", l2 = "off", configPath, mode = "tick", output;
    double bandwidth = -1.0;
    uint64_t watchdog = 0;
    bool stuckMemory = false, systemcOnly = false;
    app.add_option("scene", options.scene, "Scene (default: the shared Sibenik, else smallvcm:1)");
    app.add_option("--size", size, "Image size WxH")->capture_default_str();
    app.add_option("--accel", options.accel, "bkd | node-bvh | child-bvh")->capture_default_str();
    app.add_option("--shader", options.shader, "tail | continuation")->capture_default_str();
    app.add_option("--workload", options.workload, "ao16 | pt")->capture_default_str();
    app.add_option("--treelets", treelets, "on | off")->capture_default_str();
    app.add_option("--l2", l2, "on | off")->capture_default_str();
    app.add_option("--config", configPath, "RTE parameters (JSON, keys as RteConfig's fields)");
    app.add_option("--lookat", options.lookat, "Camera: position (3), target (3), optionally up (3)")->expected(6, 9);
    app.add_option("--fov", options.fov, "Camera: horizontal field of view in degrees (with --lookat; default 45)");
    app.add_option("--seed", options.seed, "Sampler seed")->capture_default_str();
    app.add_option("--spp", options.spp, "Camera samples per pixel")->capture_default_str();
    app.add_option("--bandwidth", bandwidth, "Memory bytes per cycle (0: unlimited; overrides the config)");
    app.add_option("--watchdog", watchdog, "Watchdog cycles (overrides the config)");
    app.add_option("--mode", mode, "tick: one unit.tick() per clock edge; advance: unit.advance() per activation")
        ->capture_default_str();
    app.add_option("-o,--output", output, "Write the SystemC run's image (.exr, .png, .pfm)");
    app.add_flag("--stuck-memory", stuckMemory,
                 "A memory that never answers (shows the deadlock report); SystemC only");
    app.add_flag("--systemc-only", systemcOnly, "Skip the plain run and the comparison");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }

    RteConfig config;
    std::unique_ptr<RteTbCase> tbCase;
    try {
        if (!configPath.empty()) loadRteConfig(configPath, config);
        config.treelets = onOff(treelets, "--treelets");
        config.l2 = onOff(l2, "--l2");
        if (bandwidth >= 0.0) config.memoryBytesPerCycle = bandwidth;
        if (watchdog > 0) config.watchdogCycles = watchdog;
        validateRteConfig(config);
        char x = 0, extra = 0;
        if (std::sscanf(size.c_str(), "%d%c%d%c", &options.width, &x, &options.height, &extra) != 3 ||
            (x != 'x' && x != 'X'))
            throw std::invalid_argument("--size '" + size + "': expected WxH");
        if (mode != "tick" && mode != "advance") throw std::invalid_argument("--mode: expected tick or advance");
        tbCase = std::make_unique<RteTbCase>(options, config);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rte-systemc-tb: %s\n", e.what());
        return 2;
    }
    std::printf("%s\n", tbCase->description().c_str());

    // --- SystemC: sc_clock -> RteModule -> TLM-2.0 -> RteMemoryTarget
    const sc_core::sc_time period = rteClockPeriod(config);
    auto workloadSc = tbCase->makeWorkload();
    sc_core::sc_clock clk("clk", period);
    RteModule rte("rte", tbCase->accel(), config, workloadSc.get(),
                  mode == "tick" ? RteModule::Mode::Tick : RteModule::Mode::Advance);
    RteMemoryTarget memory("memory", config, period);
    if (stuckMemory) memory.extraLatencyCycles = uint64_t(1) << 40;
    rte.clk(clk);
    rte.memory.bind(memory.socket);

    auto t0 = std::chrono::steady_clock::now();
    sc_core::sc_start();
    double scSeconds = seconds(std::chrono::steady_clock::now() - t0);
    const RteStats scStats = rte.unit().stats();
    std::printf("SystemC: stopped at %s (period %s), %" PRIu64 " clock activations, %" PRIu64
                " TLM transactions, host %.3f s\n",
                sc_core::sc_time_stamp().to_string().c_str(), period.to_string().c_str(), rte.activations(),
                rte.transactions(), scSeconds);
    if (!rte.error().empty()) {
        std::printf("SystemC: %s\n", rte.error().c_str());
        std::printf("RESULT: %s\n", rte.deadlocked() ? "deadlock reported" : "simulation failed");
        return 3;
    }
    if (!rte.finished() || rte.unit().busy()) {
        std::printf("RESULT: the SystemC simulation ended before the workload finished\n");
        return 3;
    }
    const RteMemoryTarget::Counters& mc = memory.counters();
    std::printf("TLM memory target: %" PRIu64 " reads (%" PRIu64 " B), %" PRIu64 " writes (%" PRIu64
                " B), avg latency %.1f cycles; by source:",
                mc.reads, mc.readBytes, mc.writes, mc.writeBytes,
                mc.transactions ? double(mc.latencyCyclesSum) / double(mc.transactions) : 0.0);
    for (int i = 0; i < kRteMemorySources; ++i)
        std::printf(" %s %" PRIu64 " B%s", rteMemorySourceName(RteMemoryRequest::Source(i)), mc.bytesBySource[i],
                    i + 1 < kRteMemorySources ? "," : "\n");
    if (!output.empty()) tbCase->saveImage(workloadSc->image(), output);
    if (systemcOnly) {
        printDerived("SystemC", scStats, config.clockGHz);
        return 0;
    }

    // --- The plain loop
    auto workloadPlain = tbCase->makeWorkload();
    t0 = std::chrono::steady_clock::now();
    RteStats plainStats;
    try {
        RteUnit unit(tbCase->accel(), config);
        runRteWorkload(unit, *workloadPlain);
        plainStats = unit.stats();
    } catch (const std::exception& e) {
        std::printf("plain: %s\nRESULT: simulation failed\n", e.what());
        return 3;
    }
    double plainSeconds = seconds(std::chrono::steady_clock::now() - t0);

    // --- Comparison
    int differences = 0;
    auto a = flatten(scStats), b = flatten(plainStats);
    std::printf("\n%-28s %16s %16s\n", "statistic", "SystemC", "plain");
    for (size_t i = 0; i < a.size(); ++i) {
        bool same = a[i].second == b[i].second;
        differences += same ? 0 : 1;
        std::printf("%-28s %16" PRIu64 " %16" PRIu64 "%s\n", a[i].first.c_str(), a[i].second, b[i].second,
                    same ? "" : "   <-- differs");
    }
    printDerived("SystemC", scStats, config.clockGHz);
    printDerived("plain  ", plainStats, config.clockGHz);

    auto check = [&differences](const char* what, bool ok) {
        std::printf("%-52s %s\n", what, ok ? "equal" : "DIFFERENT");
        differences += ok ? 0 : 1;
    };
    check("memory bytes through the TLM socket vs memory_bytes", mc.bytes() == scStats.memoryBytes);
    check("rays submitted / returned", workloadSc->raysSubmitted() == workloadPlain->raysSubmitted() &&
                                           workloadSc->raysReturned() == workloadPlain->raysReturned());
    uint64_t rayDiff = workloadSc->rayDifferences(*workloadPlain);
    check("every ray and its result (bitwise)", rayDiff == 0);
    if (rayDiff) std::printf("  %" PRIu64 " rays differ\n", rayDiff);
    const std::vector<float> imageSc = workloadSc->image(), imagePlain = workloadPlain->image();
    check("images (bitwise)", imageSc.size() == imagePlain.size() &&
                                  std::memcmp(imageSc.data(), imagePlain.data(), imageSc.size() * sizeof(float)) == 0);
    // The software renderer (same shading, immediate ray casts): informative, not part of the verdict.
    const std::vector<float> imageSw = tbCase->softwareImage();
    bool swEqual = imageSw.size() == imageSc.size() &&
                   std::memcmp(imageSw.data(), imageSc.data(), imageSc.size() * sizeof(float)) == 0;
    std::printf("%-52s %s\n", "image vs software renderer (informative)", swEqual ? "equal" : "different");

    std::printf(
        "\nhost time: SystemC %.3f s (%.0f simulated cycles/s), plain %.3f s (%.0f cycles/s); "
        "SystemC / plain = %.1fx\n",
        scSeconds, scSeconds > 0 ? double(scStats.cycles) / scSeconds : 0.0, plainSeconds,
        plainSeconds > 0 ? double(plainStats.cycles) / plainSeconds : 0.0,
        plainSeconds > 0 ? scSeconds / plainSeconds : 0.0);
    std::printf("RESULT: %s\n", differences ? "MISMATCH between SystemC and plain" : "SystemC and plain match");
    return differences ? 1 : 0;
}
