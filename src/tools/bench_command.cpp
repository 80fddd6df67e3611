// `raylab bench raycast SCENE`: how much of raw ray-casting speed the path
// tracer keeps. The rays of a few PT iterations are recorded (primary, bounce
// and shadow rays separately), replayed through raw Embree and through
// raylab's own BVH, and compared with the path tracer's own rate (all rays it
// traced divided by its wall time, same thread count).
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "accel/raycast_bench.h"
#include "core/atomic_file.h"
#include "core/parallel.h"
#include "render/settings.h"
#include "scene/scene.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"

namespace rl {

namespace {

struct RecordedRays {
    std::vector<Ray> primary, bounce, shadow;
};

// Wraps a tracer and files every ray it is asked to trace; the first
// closest-hit ray of a path is its primary ray. One per path.
template <class Inner>
struct RecordingTracer {
    const Inner& inner;
    RecordedRays& out;
    mutable bool first = true;
    bool intersect(const Ray& r, Hit& h) const {
        (first ? out.primary : out.bounce).push_back(r);
        first = false;
        return inner.intersect(r, h);
    }
    bool occluded(const Ray& r) const {
        out.shadow.push_back(r);
        return inner.occluded(r);
    }
};

struct BenchArgs {
    SceneArgs scene;
    uint32_t iterations = 2;
    int threads = 0;
    int repeats = 5;
    std::string json;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

void runRaycastBench(const BenchArgs& a) {
    checkWritable(a.json, "--json");
    SceneArgs sa = a.scene;
    if (sa.size.empty()) sa.size = "640x360";
    Scene scene;
    loadSceneForCommand(sa, scene, /*defaultSunIfUnlit=*/true);
    SceneView view = scene.view();
    ThreadLimit limit(a.threads);
    int threads = a.threads > 0 ? a.threads : int(tbb::this_task_arena::max_concurrency());
    EmbreeScene embree(view);
    EmbreeTracer et = embree.tracer();
    Bvh bvh = buildBvh(view);
    RenderSettings st;
    PathTracerParams params = pathTracerParams(scene, st);
    const int64_t pixels = int64_t(view.camera.width) * view.camera.height;

    // 1. The path tracer's own rate: median wall time of the same iterations.
    std::vector<double> times;
    uint64_t ptRays = 0;
    for (int rep = 0; rep < a.repeats; ++rep) {
        std::atomic<uint64_t> rays{0};
        auto t0 = std::chrono::steady_clock::now();
        for (uint32_t it = 0; it < a.iterations; ++it)
            parallelForChunks(
                pixels,
                [&](int64_t b, int64_t e) {
                    uint64_t local = 0;
                    for (int64_t i = b; i < e; ++i) {
                        PathResult r = tracePath(view, et, params, uint32_t(i % view.camera.width),
                                                 uint32_t(i / view.camera.width), it);
                        local += r.rays + r.shadowRays;
                    }
                    rays += local;
                },
                256);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        ptRays = rays.load();
    }
    double inPt = double(ptRays) / median(times);

    // 2. Record the same rays.
    tbb::enumerable_thread_specific<RecordedRays> perThread;
    for (uint32_t it = 0; it < a.iterations; ++it)
        parallelForChunks(
            pixels,
            [&](int64_t b, int64_t e) {
                RecordedRays& out = perThread.local();
                for (int64_t i = b; i < e; ++i) {
                    RecordingTracer<EmbreeTracer> rec{et, out};
                    tracePath(view, rec, params, uint32_t(i % view.camera.width), uint32_t(i / view.camera.width), it);
                }
            },
            256);
    RecordedRays all;
    for (RecordedRays& r : perThread) {
        all.primary.insert(all.primary.end(), r.primary.begin(), r.primary.end());
        all.bounce.insert(all.bounce.end(), r.bounce.begin(), r.bounce.end());
        all.shadow.insert(all.shadow.end(), r.shadow.begin(), r.shadow.end());
    }

    // 3. Replay each set; "all" is every ray in the order primary, bounce, shadow.
    struct Row {
        std::string name;
        const std::vector<Ray>* rays;
        bool shadow;
    };
    std::vector<Row> rows = {
        {"primary", &all.primary, false}, {"bounce", &all.bounce, false}, {"shadow", &all.shadow, true}};
    nlohmann::json j;
    j["scene"] = a.scene.spec;
    j["width"] = view.camera.width;
    j["height"] = view.camera.height;
    j["iterations"] = a.iterations;
    j["threads"] = threads;
    j["triangles"] = view.numTriangles;
    std::printf("raylab bench raycast %s: %dx%d, %u PT iterations, %d threads, %u triangles\n", a.scene.spec.c_str(),
                view.camera.width, view.camera.height, a.iterations, threads, view.numTriangles);
    std::printf("%-8s %12s %14s %14s %14s %10s %10s\n", "rays", "count", "embree Mr/s", "own_bvh Mr/s", "in_pt Mr/s",
                "bvh/embree", "pt/embree");
    double embreeTime = 0.0, bvhTime = 0.0;
    uint64_t total = 0;
    for (const Row& row : rows) {
        if (row.rays->empty()) continue;
        RaySetRate e = replayRays(embree, *row.rays, row.shadow, threads, a.repeats);
        RaySetRate b = replayRays(bvh, *row.rays, row.shadow, threads, a.repeats);
        embreeTime += double(row.rays->size()) / e.raysPerSecond;
        bvhTime += double(row.rays->size()) / b.raysPerSecond;
        total += row.rays->size();
        std::printf("%-8s %12zu %14.2f %14.2f %14.2f %10.2f %10.2f\n", row.name.c_str(), row.rays->size(),
                    e.raysPerSecond * 1e-6, b.raysPerSecond * 1e-6, inPt * 1e-6, b.raysPerSecond / e.raysPerSecond,
                    inPt / e.raysPerSecond);
        j[row.name] = {
            {"rays", row.rays->size()}, {"embree", e.raysPerSecond}, {"own_bvh", b.raysPerSecond}, {"in_pt", inPt}};
    }
    double embreeAll = total / embreeTime, bvhAll = total / bvhTime;
    std::printf("%-8s %12llu %14.2f %14.2f %14.2f %10.2f %10.2f\n", "all", (unsigned long long)total, embreeAll * 1e-6,
                bvhAll * 1e-6, inPt * 1e-6, bvhAll / embreeAll, inPt / embreeAll);
    j["all"] = {{"rays", total}, {"embree", embreeAll}, {"own_bvh", bvhAll}, {"in_pt", inPt}};
    std::printf(
        "in_pt / embree = %.2f (share of raw Embree speed the path tracer keeps); "
        "embree / own_bvh = %.2f\n",
        inPt / embreeAll, embreeAll / bvhAll);
    if (!a.json.empty()) {
        writeFileAtomically(a.json, j.dump(2) + "\n");
    }
}

}  // namespace

void addBenchRunOptions(CLI::App* cmd, int& threads, int& repeats, std::string& json) {
    cmd->add_option("--threads", threads, "Threads (0: all cores)")->check(threadCount());
    cmd->add_option("--repeats", repeats, "Timed repetitions per figure; the median is reported")
        ->check(integerIn(1, 1000));
    cmd->add_option("--json", json, "Write the results as JSON");
}

void addBenchCommands(CLI::App& app) {
    static BenchArgs args;  // CLI11 binds options to it for the whole run
    CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
    bench->require_subcommand(1);
    CLI::App* rc = bench->add_subcommand("raycast", "Raw ray casting (Embree, own BVH) vs the path tracer's rate");
    rc->add_option("scene", args.scene.spec, "Scene file or built-in name")->required();
    rc->add_option("--spp", args.iterations, "PT iterations recorded")->check(integerIn(1, 1 << 20));
    addBenchRunOptions(rc, args.threads, args.repeats, args.json);
    addSceneOptions(rc, args.scene);  // --size defaults to 640x360 here
    rc->callback([]() { runRaycastBench(args); });
    void addAlgorithmBenchCommand(CLI::App * bench);  // src/tools/bench_algorithms.cpp
    addAlgorithmBenchCommand(bench);
    void addMappingBenchCommand(CLI::App * bench);  // src/tools/bench_mappings.cpp
    addMappingBenchCommand(bench);
    void addVplBenchCommand(CLI::App * bench);  // src/tools/bench_vpl.cpp
    addVplBenchCommand(bench);
}

}  // namespace rl
