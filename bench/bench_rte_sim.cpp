// Speed of the RTE cycle model: simulated rays per host second (wall and CPU)
// for an AO ray stream (a primary ray per pixel, then 16 cosine-distributed
// rays of 0.1 x the scene diagonal per hit, all submitted up front) on Sibenik,
// for every structure x treelets x L2. The simulator loop alone: no shading,
// no validation (`raylab rte` reports the whole run).
//   build/bench_rte_sim [width (128)] [scene (sibenik)] [repeats (1): the median host rate is reported]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

#include "accel/embree_tracer.h"
#include "core/log.h"
#include "rte/rte_accel.h"
#include "rte/rte_unit.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

std::vector<Ray> aoRays(const SceneView& v, const Camera& cam) {
    EmbreeScene es(v);
    EmbreeTracer et = es.tracer();
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u01(0.f, 1.f);
    const float diag = length(v.boundsMax - v.boundsMin);
    std::vector<Ray> rays;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            Ray r;
            r.origin = cam.position, r.dir = cam.directionThrough(float(x) + 0.5f, float(y) + 0.5f);
            rays.push_back(r);
            Hit h;
            if (!et.intersect(r, h)) continue;
            Vec3 n = normalize(h.ng);
            if (dot(n, r.dir) > 0.f) n = -n;
            Vec3 p = r.origin + r.dir * h.t + n * (1e-4f * diag);
            Vec3 t = normalize(fabsf(n.x) > 0.5f ? cross(n, Vec3(0, 1, 0)) : cross(n, Vec3(1, 0, 0))), b = cross(n, t);
            for (int k = 0; k < 16; ++k) {
                float phi = kTwoPi * u01(rng), s = sqrtf(u01(rng));
                Ray q;
                q.origin = p, q.dir = t * (s * cosf(phi)) + b * (s * sinf(phi)) + n * safeSqrt(1.f - s * s);
                q.tmax = 0.1f * diag;
                rays.push_back(q);
            }
        }
    return rays;
}

}  // namespace
}  // namespace rl

int main(int argc, char** argv) {
    using namespace rl;
    const int width = argc > 1 ? std::atoi(argv[1]) : 128;
    const std::string scenePath = argc > 2 ? argv[2] : std::string(RAYLAB_SHARED_SCENES) + "/sibenik/sibenik.obj";
    const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 1;
    warningsQuiet() = true;
    Scene scene = loadScene(scenePath);
    SceneView v = scene.view();
    Camera cam;
    cam.width = cam.height = width;
    cam.setLookDirection(Vec3(-17, -11, 0), Vec3(27, 2, 0), Vec3(0, 1, 0), 70.f);
    std::vector<Ray> rays = aoRays(v, cam);
    std::printf("%s, %dx%d, %zu rays, median of %d runs\n%-9s %-7s %-3s %9s %8s %12s %12s %8s %7s %8s %8s %7s\n",
                scenePath.c_str(), width, width, rays.size(), repeats, "accel", "tl", "l2", "cycles", "MRays/s",
                "Mrays/wall-s", "Mrays/cpu-s", "steps/r", "geom/r", "rayGB/s", "switches", "avg-q");
    // Treelets off, with the thesis's ray queues, and with packets parked whole (rte_config.h).
    const char* treeletModes[] = {"off", "rays", "packets"};
    for (RteAccelKind kind : {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh})
        for (const char* tl : treeletModes)
            for (bool l2 : {false, true}) {
                RteConfig c;
                c.treelets = std::string(tl) != "off", c.l2 = l2;
                c.treeletQueues = std::string(tl) == "packets" ? RteTreeletQueues::Packets : RteTreeletQueues::Rays;
                RteAccel a = buildRteAccel(v, kind, rteBuildOptionsFor(c));
                std::vector<double> wallRates, cpuRates;
                RteStats st;
                for (int rep = 0; rep < repeats; ++rep) {
                    auto t0 = std::chrono::steady_clock::now();
                    std::clock_t c0 = std::clock();
                    RteUnit unit(a, c);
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
                std::printf("%-9s %-7s %-3s %9llu %8.1f %12.3f %12.3f %8.1f %7.1f %8.2f %8llu %7.1f\n",
                            rteAccelName(kind), tl, l2 ? "on" : "off", (unsigned long long)st.cycles,
                            st.mraysPerSecond(c.clockGHz), median(wallRates), median(cpuRates),
                            double(st.traversalSteps) / n, double(st.geometryOps) / n, st.gbps(st.rayBytes, c.clockGHz),
                            (unsigned long long)st.queueSwitches, st.averageQueueSize());
                std::fflush(stdout);
            }
    return 0;
}
