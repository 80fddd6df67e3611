// `raylab bench mappings SCENE --algo pt`: rays per second of every mapping of
// the algorithm (thesis 4.3.4, Table 4.1 and Figure 4.3) as a ratio to a
// baseline mapping measured in the same run, for several paths-per-frame
// sizes; each figure the median of repeated time-limited renders.
// `--algo bpt|pm|vcm`: time to a fixed RMSE against a long reference render
// (thesis Tables 4.3 and 4.7), as the baseline's time over the mapping's.
#include "tools/bench_mappings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/experiment/methodology.h"

namespace rl {

namespace {

struct MappingBenchArgs {
    SceneArgs scene;
    std::string algorithm = "pt";
    double seconds = 1.0;  // per render
    int repeats = 3;
    int threads = 0;
    std::vector<uint64_t> pathsPerFrame = {1 << 16, 1 << 18, 1 << 20};
    uint32_t poolSize = 0;
    std::string baseline;     // default: naive-mk (pt), the first mapping of the group otherwise
    double refSeconds = 0.0;  // bpt / pm / vcm: the reference render (0: 10 x seconds)
    bool pathsPerFrameGiven = false;
    std::string accel = "bvh";
    std::string json;
};

using Config = MappingKernelConfig;

// One timed repeat's settings (seed = repeat); the caller adds the mapping.
RenderSettings benchSettings(const MappingBenchArgs& a, int repeat) {
    RenderSettings st;
    if (a.algorithm == "pt") st.algorithm = Algorithm::Pt;  // bpt, pm, vcm: each mapping's algorithm
    st.accel = parseAccel(a.accel);
    st.threads = a.threads;
    st.timeLimit = a.seconds;
    st.seed = uint32_t(repeat);
    return st;
}

void runTimeToRmseBench(const MappingBenchArgs& a);

void runMappingBench(const MappingBenchArgs& a) {
    checkWritable(a.json, "--json");
    warningsQuiet() = true;
    if (a.algorithm != "pt") return runTimeToRmseBench(a);
    SceneArgs sa = a.scene;
    if (sa.size.empty()) sa.size = "640x360";
    Scene scene;
    loadSceneForCommand(sa, scene, /*defaultSunIfUnlit=*/true);
    std::vector<Config> configs = kernelConfigsOf(parseAlgorithm(a.algorithm));
    if (configs.empty()) throw std::invalid_argument("no mappings of --algo " + a.algorithm);
    const std::string baselineName = a.baseline.empty() ? "naive-mk" : a.baseline;
    auto base =
        std::find_if(configs.begin(), configs.end(), [&](const Config& c) { return c.mapping == baselineName; });
    if (base == configs.end()) throw std::invalid_argument("baseline mapping '" + a.baseline + "' not of this algo");
    std::rotate(configs.begin(), base, base + 1);  // the baseline first

    std::printf("raylab bench mappings %s: %s %dx%d, %s, %d threads, %.2g s x %d repeats per figure (median)\n",
                a.scene.spec.c_str(), a.algorithm.c_str(), scene.camera.width, scene.camera.height, a.accel.c_str(),
                a.threads, a.seconds, a.repeats);
    std::printf("%-20s", "Mrays/s (ratio)");
    for (uint64_t n : a.pathsPerFrame) std::printf(" %22llu", (unsigned long long)n);
    std::printf("   paths per frame\n");
    nlohmann::json out = nlohmann::json::array();
    std::vector<double> baseline(a.pathsPerFrame.size(), 0.0);
    for (const Config& c : configs) {
        std::printf("%-20s", c.label().c_str());
        std::fflush(stdout);
        for (size_t i = 0; i < a.pathsPerFrame.size(); ++i) {
            const PtMappingMeasurement pm =
                measurePtMapping(scene, benchSettings(a, 0), c, a.pathsPerFrame[i], a.poolSize, a.repeats);
            const std::vector<double>& rates = pm.repeats;
            const uint64_t memory = pm.mapping.memoryBytes;
            const double utilization = pm.extendUtilization;
            const double m = pm.raysPerSecond;
            if (&c == &configs.front()) baseline[i] = m;
            const double ratio = baseline[i] > 0 ? m / baseline[i] : 0.0;
            std::printf(" %8.2f (%4.2f) u%3.0f%%", m * 1e-6, ratio, 100 * utilization);
            std::fflush(stdout);
            out.push_back({{"mapping", c.mapping},
                           {"kernels", c.kernels},
                           {"paths_per_frame", a.pathsPerFrame[i]},
                           {"rays_per_second", m},
                           {"ratio_to_baseline", ratio},
                           {"baseline", baselineName},
                           {"extend_lane_utilization", utilization},
                           {"memory_bytes", memory},
                           {"repeats", rates}});
        }
        std::printf("\n");
    }
    // Context: the renderer without a mapping (tracePath per pixel, one iteration per pass).
    std::vector<double> refRates;
    for (int rep = 0; rep < a.repeats; ++rep) {
        refRates.push_back(renderProgressive(scene, benchSettings(a, rep)).stats.raysPerSecond());
    }
    const double ref = median(refRates);
    out.push_back({{"mapping", "none"}, {"rays_per_second", ref}, {"repeats", refRates}});
    std::printf("%-20s %8.2f Mrays/s (the renderer without a mapping)\n", "reference", ref * 1e-6);
    std::printf("ratio: to %s at the same paths per frame; u: lane utilization of the extend kernel\n",
                baselineName.c_str());
    if (!a.json.empty()) {
        writeFileAtomically(a.json, out.dump(2) + "\n");
    }
}

// Time to the RMSE that the baseline reaches in --seconds (the median of its repeats), against a reference
// rendered for --ref-seconds in the same run (bpt for --algo bpt, vcm otherwise, another seed).
void runTimeToRmseBench(const MappingBenchArgs& a) {
    std::vector<MappingInfo> maps = groupMappings(a.algorithm);
    const std::string baselineName = a.baseline.empty() ? maps.front().name : a.baseline;
    auto base = std::find_if(maps.begin(), maps.end(), [&](const MappingInfo& m) { return m.name == baselineName; });
    if (base == maps.end()) throw std::invalid_argument("baseline mapping '" + baselineName + "' not of this group");
    std::rotate(maps.begin(), base, base + 1);
    SceneArgs sa = a.scene;
    if (sa.size.empty()) sa.size = "640x360";
    Scene scene;
    loadSceneForCommand(sa, scene, /*defaultSunIfUnlit=*/true);
    const double aspect = double(scene.camera.width) / scene.camera.height;
    std::vector<uint64_t> sizes = a.pathsPerFrame;
    if (!a.pathsPerFrameGiven) sizes = {uint64_t(scene.camera.width) * uint64_t(scene.camera.height)};
    const std::string refAlgo = a.algorithm == "bpt" ? "bpt" : "vcm";
    const double refSeconds = a.refSeconds > 0 ? a.refSeconds : 10 * a.seconds;
    std::printf(
        "raylab bench mappings %s --algo %s: time to the RMSE %s reaches in %.2g s (median of %d), "
        "reference %s %.3g s, %s, %d threads\n",
        a.scene.spec.c_str(), a.algorithm.c_str(), baselineName.c_str(), a.seconds, a.repeats, refAlgo.c_str(),
        refSeconds, a.accel.c_str(), a.threads);
    nlohmann::json out = nlohmann::json::array();
    for (uint64_t n : sizes) {
        Scene sc = scene;
        sc.camera.height = std::max(1, int(std::lround(std::sqrt(double(n) / aspect))));
        sc.camera.width = std::max(1, int(std::lround(double(n) / sc.camera.height)));
        RenderSettings rs = benchSettings(a, 1000);
        rs.algorithm = parseAlgorithm(refAlgo);
        rs.timeLimit = refSeconds;
        const Image reference = renderProgressive(sc, rs).image;
        std::printf("%dx%d (%llu paths per frame):\n", sc.camera.width, sc.camera.height,
                    (unsigned long long)(uint64_t(sc.camera.width) * sc.camera.height));
        double target = 0.0, baseTime = 0.0;
        for (const MappingInfo& m : maps) {
            const bool isBase = &m == &maps.front();
            std::vector<RenderResult> runs;
            try {
                for (int rep = 0; rep < a.repeats; ++rep) {
                    RenderSettings st = benchSettings(a, rep);
                    st.mapping.id = m.id;
                    st.mapping.poolSize = a.poolSize;
                    st.reference = &reference;
                    st.timeLimit = isBase ? a.seconds : 3 * a.seconds;  // others: until 3 x the baseline's time
                    runs.push_back(renderProgressive(sc, st));
                }
            } catch (const std::exception& e) {
                if (isBase) throw;
                std::printf("  %-14s %-8s failed: %s\n", m.name, nameOf(m.algorithm), e.what());
                continue;
            }
            if (isBase) {
                std::vector<double> finals;
                for (const RenderResult& r : runs) finals.push_back(r.stats.curve.back().rmse);
                target = median(finals);
            }
            std::vector<double> times;
            for (const RenderResult& r : runs) times.push_back(timeToRmse(r.stats.curve, target));
            const double t = median(times);
            if (isBase) baseTime = t;
            const double ratio = std::isfinite(t) && t > 0 ? baseTime / t : 0.0;
            const double u = cameraUtilization(runs.front().stats.mapping);
            std::printf("  %-14s %-8s %8.3f s  (%4.2fx)  camera-side lane utilization %3.0f%%  %7.1f MiB\n", m.name,
                        nameOf(m.algorithm), t, ratio, 100 * u,
                        double(runs.front().stats.mapping.memoryBytes) / (1 << 20));
            std::fflush(stdout);
            out.push_back({{"mapping", m.name},
                           {"algorithm", nameOf(m.algorithm)},
                           {"paths_per_frame", uint64_t(sc.camera.width) * sc.camera.height},
                           {"target_rmse", target},
                           {"seconds_to_target", std::isfinite(t) ? t : -1.0},
                           {"speedup_to_baseline", ratio},
                           {"baseline", baselineName},
                           {"camera_lane_utilization", u},
                           {"memory_bytes", runs.front().stats.mapping.memoryBytes},
                           {"repeats", times}});
        }
    }
    std::printf("speedup: the baseline's time to the target over the mapping's (infinite time: not reached in 3 x)\n");
    if (!a.json.empty()) {
        writeFileAtomically(a.json, out.dump(2) + "\n");
    }
}

}  // namespace

std::vector<MappingKernelConfig> kernelConfigsOf(Algorithm algorithm) {
    std::vector<MappingKernelConfig> configs;
    for (const MappingInfo& m : mappingCatalog()) {
        if (m.algorithm != algorithm) continue;
        if (!m.kernelConfigs) configs.push_back({m.name, 0});
        for (uint32_t k = 1; k < 32; ++k)
            if (m.kernelConfigs & (1u << k)) configs.push_back({m.name, k});
    }
    return configs;
}

PtMappingMeasurement measurePtMapping(const Scene& scene, const RenderSettings& base, const MappingKernelConfig& c,
                                      uint64_t pathsPerFrame, uint32_t poolSize, int repeats) {
    PtMappingMeasurement out;
    for (int rep = 0; rep < repeats; ++rep) {
        RenderSettings st = base;
        st.seed = base.seed + uint32_t(rep);
        st.mapping.id = parseMapping(c.mapping);
        st.mapping.kernels = c.kernels;
        st.mapping.pathsPerFrame = pathsPerFrame;
        st.mapping.poolSize = poolSize;
        RenderResult r = renderProgressive(scene, st);
        out.repeats.push_back(r.stats.raysPerSecond());
        const KernelStats* ext = nullptr;  // the kernel that extends paths
        for (const KernelStats& k : r.stats.mapping.kernels)
            if (k.name.find("extend") != std::string::npos || k.name == "path" || k.name == "shade")
                ext = ext ? ext : &k;
        out.extendUtilization = ext ? KernelStats::utilization(ext->total) : 0.0;
        out.mapping = std::move(r.stats.mapping);
    }
    out.raysPerSecond = median(out.repeats);
    return out;
}

// The mappings compared by --algo bpt (with lvc-bpt: thesis Table 4.3), pm (ppm, sppm, pbpm) or vcm (Table 4.7).
std::vector<MappingInfo> groupMappings(const std::string& g) {
    std::vector<MappingInfo> r;
    for (const MappingInfo& m : mappingCatalog()) {
        const std::string al = nameOf(m.algorithm);
        if ((g == "bpt" && (al == "bpt" || al == "lvc-bpt")) ||
            (g == "pm" && (al == "ppm" || al == "sppm" || al == "pbpm")) || (g == "vcm" && al == "vcm"))
            r.push_back(m);
    }
    if (r.empty()) throw std::invalid_argument("--algo must be pt, bpt, pm or vcm");
    return r;
}

// The camera-side kernel whose lane utilization is printed.
double cameraUtilization(const MappingStats& m) {
    for (const char* name : {"bpt:camera", "camera", "extend"})
        for (const KernelStats& k : m.kernels)
            if (k.name == name) return KernelStats::utilization(k.total);
    for (const KernelStats& k : m.kernels)
        if (k.name.find("extend") != std::string::npos) return KernelStats::utilization(k.total);
    return 0.0;
}

void addMappingBenchCommand(CLI::App* bench) {
    static MappingBenchArgs args;
    CLI::App* c = bench->add_subcommand("mappings", "Rays/s of every wide-SIMD mapping relative to a baseline");
    c->add_option("scene", args.scene.spec, "Scene file or built-in name")->required();
    c->add_option("--algo", args.algorithm, "Mappings compared: pt, bpt (with lvc-bpt), pm (ppm, sppm, pbpm) or vcm");
    c->add_option("--seconds", args.seconds, "Seconds per render")->check(finiteIn(0, 1e6, true));
    addBenchRunOptions(c, args.threads, args.repeats, args.json);
    c->add_option("--paths-per-frame", args.pathsPerFrame,
                  "Frame sizes (paths; bpt / pm / vcm: image sizes, a frame being one iteration)")
        ->check(integerIn(1, 2147483647))
        ->each([](const std::string&) { args.pathsPerFrameGiven = true; });
    c->add_option("--ref-seconds", args.refSeconds,
                  "bpt / pm / vcm: seconds of the reference render (0: 10 x --seconds)")
        ->check(finiteIn(0, 1e7));
    c->add_option("--pool-size", args.poolSize, "Persistent lanes of regeneration/streaming (0: default)")
        ->check(integerIn(0, 1 << 30));
    c->add_option("--baseline", args.baseline, "Mapping the ratios refer to (naive-mk; else the group's first)");
    c->add_option("--accel", args.accel, "Ray caster: bvh (raylab's own, as on the GPU) or embree");
    addSceneOptions(c, args.scene);  // --size defaults to 640x360 here
    c->callback([]() { runMappingBench(args); });
}

}  // namespace rl
