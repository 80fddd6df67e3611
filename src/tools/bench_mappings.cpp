// `raylab bench mappings SCENE --algo pt`: rays per second of every mapping of
// the algorithm (thesis 4.3.4, Table 4.1 and Figure 4.3) as a ratio to a
// baseline mapping measured in the same run, for several paths-per-frame
// sizes; each figure the median of repeated time-limited renders.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/log.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "tools/commands.h"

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
    std::string baseline = "naive-mk";
    std::string accel = "bvh";
    std::string json;
};

struct Config {
    std::string mapping;
    uint32_t kernels;
    std::string label() const { return kernels ? mapping + " #" + std::to_string(kernels) : mapping; }
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// One timed repeat's settings (seed = repeat); the caller adds the mapping.
RenderSettings benchSettings(const MappingBenchArgs& a, int repeat) {
    RenderSettings st;
    st.algorithm = a.algorithm;
    st.accel = a.accel;
    st.threads = a.threads;
    st.timeLimit = a.seconds;
    st.seed = uint32_t(repeat);
    return st;
}

void runMappingBench(const MappingBenchArgs& a) {
    warningsQuiet() = true;
    SceneArgs sa = a.scene;
    if (sa.size.empty()) sa.size = "640x360";
    Scene scene;
    loadSceneForCommand(sa, scene, /*defaultSunIfUnlit=*/true);
    std::vector<Config> configs;
    for (const MappingInfo& m : mappingCatalog()) {
        if (a.algorithm != m.algorithm) continue;
        const std::string name = m.name;
        if (name == "regeneration-mk")
            for (uint32_t k : {1u, 2u, 3u}) configs.push_back({name, k});
        else if (name == "streaming-mk")
            for (uint32_t k : {1u, 2u, 3u, 4u}) configs.push_back({name, k});
        else
            configs.push_back({name, 0});
    }
    if (configs.empty()) throw std::invalid_argument("no mappings of --algo " + a.algorithm);
    auto base = std::find_if(configs.begin(), configs.end(), [&](const Config& c) { return c.mapping == a.baseline; });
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
            std::vector<double> rates;
            uint64_t memory = 0;
            double utilization = 0.0;
            for (int rep = 0; rep < a.repeats; ++rep) {
                RenderSettings st = benchSettings(a, rep);
                st.mapping.name = c.mapping;
                st.mapping.kernels = c.kernels;
                st.mapping.pathsPerFrame = a.pathsPerFrame[i];
                st.mapping.poolSize = a.poolSize;
                RenderResult r = renderProgressive(scene, st);
                rates.push_back(r.stats.raysPerSecond());
                memory = r.stats.mapping.memoryBytes;
                const KernelStats* ext = nullptr;  // the kernel that extends paths
                for (const KernelStats& k : r.stats.mapping.kernels)
                    if (k.name.find("extend") != std::string::npos || k.name == "path" || k.name == "shade")
                        ext = ext ? ext : &k;
                utilization = ext ? KernelStats::utilization(ext->total) : 0.0;
            }
            const double m = median(rates);
            if (&c == &configs.front()) baseline[i] = m;
            const double ratio = baseline[i] > 0 ? m / baseline[i] : 0.0;
            std::printf(" %8.2f (%4.2f) u%3.0f%%", m * 1e-6, ratio, 100 * utilization);
            std::fflush(stdout);
            out.push_back({{"mapping", c.mapping},
                           {"kernels", c.kernels},
                           {"paths_per_frame", a.pathsPerFrame[i]},
                           {"rays_per_second", m},
                           {"ratio_to_baseline", ratio},
                           {"baseline", a.baseline},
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
                a.baseline.c_str());
    if (!a.json.empty()) {
        std::ofstream f(a.json);
        if (!f) throw std::runtime_error("cannot write " + a.json);
        f << out.dump(2) << "\n";
    }
}

}  // namespace

void addMappingBenchCommand(CLI::App* bench) {
    static MappingBenchArgs args;
    CLI::App* c = bench->add_subcommand("mappings", "Rays/s of every wide-SIMD mapping relative to a baseline");
    c->add_option("scene", args.scene.spec, "Scene file or built-in name")->required();
    c->add_option("--algo", args.algorithm, "Algorithm whose mappings are compared (pt)");
    c->add_option("--seconds", args.seconds, "Seconds per render");
    c->add_option("--repeats", args.repeats, "Renders per figure; the median is reported");
    c->add_option("--threads", args.threads, "Threads (0: all cores)");
    c->add_option("--paths-per-frame", args.pathsPerFrame, "Frame sizes (paths)");
    c->add_option("--pool-size", args.poolSize, "Persistent lanes of regeneration/streaming (0: default)");
    c->add_option("--baseline", args.baseline, "Mapping the ratios refer to");
    c->add_option("--accel", args.accel, "Ray caster: bvh (raylab's own, as on the GPU) or embree");
    c->add_option("--json", args.json, "Write the results as JSON");
    addSceneOptions(c, args.scene);  // --size defaults to 640x360 here
    c->callback([]() { runMappingBench(args); });
}

}  // namespace rl
