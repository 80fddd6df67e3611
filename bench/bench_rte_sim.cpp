// Speed of the RTE cycle model: simulated rays per host second (wall and CPU)
// for an AO ray stream (a primary ray per pixel, then 16 cosine-distributed
// rays of 0.1 x the scene diagonal per hit, all submitted up front) on Sibenik,
// for every structure x treelets x L2. The simulator loop alone: no shading,
// no validation (`raylab rte` reports the whole run).
// Packets' traversals run on a second host thread unless --trace inline (rte_packet.h).
//   build/bench_rte_sim [--width 128] [--scene sibenik.obj] [--repeats 1: the median host rate]
//                       [--rows bkd/off/off: rows whose "accel/treelets/l2" contains it] [--trace thread|inline|both]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

#include "core/log.h"
#include "rte/rte_accel.h"
#include "rte/rte_ray_stream.h"
#include "rte/rte_unit.h"
#include "scene/scene_loader.h"

int main(int argc, char** argv) {
    using namespace rl;
    int width = 128, repeats = 1;
    std::string scenePath = std::string(RAYLAB_SHARED_SCENES) + "/sibenik/sibenik.obj", only, traceMode = "thread";
    CLI::App app{"Speed of the RTE cycle model (simulated rays per host second)"};
    app.add_option("--width", width, "image width and height")->check(CLI::Range(1, 4096));
    app.add_option("--scene", scenePath, "scene file")->check(CLI::ExistingFile);
    app.add_option("--repeats", repeats, "runs per row; the median host rate is reported")->check(CLI::Range(1, 99));
    app.add_option("--rows", only, "only rows whose accel/treelets/l2 contains this, e.g. bkd/off/off");
    app.add_option("--trace", traceMode, "where packets are traced")
        ->check(CLI::IsMember({"thread", "inline", "both"}));
    CLI11_PARSE(app, argc, argv);
    std::vector<bool> traceThreads;
    if (traceMode != "inline") traceThreads.push_back(true);
    if (traceMode != "thread") traceThreads.push_back(false);
    warningsQuiet() = true;
    Scene scene = loadScene(scenePath);
    SceneView v = scene.view();
    Camera cam;
    cam.width = cam.height = width;
    cam.setLookDirection(Vec3(-17, -11, 0), Vec3(27, 2, 0), Vec3(0, 1, 0), 70.f);
    std::vector<Ray> rays = rteAoRayStream(v, cam);
    std::printf(
        "%s, %dx%d, %zu rays, median of %d runs\n%-9s %-7s %-3s %-6s %9s %8s %12s %12s %8s %7s %8s %8s %7s %7s\n",
        scenePath.c_str(), width, width, rays.size(), repeats, "accel", "tl", "l2", "trace", "cycles", "MRays/s",
        "Mrays/wall-s", "Mrays/cpu-s", "steps/r", "geom/r", "rayGB/s", "switches", "avg-q", "ticks/r");
    // Treelets off, with the thesis's ray queues, and with packets parked whole (rte_config.h).
    const char* treeletModes[] = {"off", "rays", "packets"};
    for (RteAccelKind kind : {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh})
        for (const char* tl : treeletModes)
            for (bool l2 : {false, true})
                for (bool traceThread : traceThreads) {
                    const std::string row = std::string(rteAccelName(kind)) + "/" + tl + "/" + (l2 ? "on" : "off");
                    if (!only.empty() && row.find(only) == std::string::npos) continue;
                    RteConfig c;
                    c.treelets = std::string(tl) != "off", c.l2 = l2;
                    c.treeletQueues = std::string(tl) == "packets" ? RteTreeletQueues::Packets : RteTreeletQueues::Rays;
                    RteAccel a = buildRteAccel(v, kind, rteBuildOptionsFor(c));
                    std::vector<double> wallRates, cpuRates;
                    RteStats st;
                    for (int rep = 0; rep < repeats; ++rep) {
                        auto t0 = std::chrono::steady_clock::now();
                        std::clock_t c0 = std::clock();
                        RteUnit unit(a, c, nullptr, traceThread);
                        for (uint32_t i = 0; i < rays.size(); ++i) unit.submit(rays[i], i);
                        while (unit.busy()) {
                            unit.advance();
                            unit.clearResults();
                        }
                        double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                        double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
                        wallRates.push_back(double(rays.size()) / wall / 1e6),
                            cpuRates.push_back(double(rays.size()) / cpu / 1e6);
                        st = unit.stats();
                    }
                    auto median = [](std::vector<double> x) {
                        std::sort(x.begin(), x.end());
                        return x[x.size() / 2];
                    };
                    double n = double(rays.size());
                    std::printf("%-9s %-7s %-3s %-6s %9llu %8.1f %12.3f %12.3f %8.1f %7.1f %8.2f %8llu %7.1f %7.1f\n",
                                rteAccelName(kind), tl, l2 ? "on" : "off", traceThread ? "thread" : "inline",
                                (unsigned long long)st.cycles, st.mraysPerSecond(c.clockGHz), median(wallRates),
                                median(cpuRates), double(st.traversalSteps) / n, double(st.geometryOps) / n,
                                st.gbps(st.rayBytes, c.clockGHz), (unsigned long long)st.queueSwitches,
                                st.averageQueueSize(), double(st.cyclesTicked) / n);
                    std::fflush(stdout);
                }
    return 0;
}
