// Thesis section 4.3.4: PT mappings' rays per second by kernel configuration (Table 4.1) and by paths per
// frame (Figure 4.3), and the memory of each mapping's pools (Table 4.2), measured through bench mappings'
// functions (tools/bench_mappings.h) so that the bench and the experiments measure one way.
#include "tools/experiment/experiments_pt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "render/driver/driver.h"
#include "tools/bench_mappings.h"
#include "tools/experiment/methodology.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

// The scenes, image size, seconds per render, paths per frame and pool of a run. The thesis's six scenes
// (CoronaRoom ... GrandCentral) are not available; full runs use the shared scenes of the checkout.
struct PtSetup {
    std::vector<std::string> scenes;
    std::string size;
    double seconds = 0.0;
    std::vector<uint64_t> pathsPerFrame;  // Figure 4.3's x axis
    uint32_t poolSize = 0;                // 0: the H100's resident lanes (render/mapping/simt_target.h)
};

PtSetup ptSetup(const ExperimentOptions& o) {
    // --quick: one scene, frames and pool scaled down together so that regeneration still regenerates.
    if (o.quick) return {{"smallvcm:1"}, "128x128", 0.25, {1u << 15, 1u << 17}, 1u << 13};
    PtSetup s{{"smallvcm:1"}, "1280x720", 2.0, {330000, 1000000, 3300000, 10000000}, 0};
    for (const char* rel : {"sibenik/sibenik.obj", "dabrovic-sponza/sponza.obj", "bitterli-cornell-box/scene.xml"})
        if (const std::string p = sharedScene(rel); !p.empty()) s.scenes.push_back(p);
    return s;
}

RenderSettings ptBase(const ExperimentOptions& o, const PtSetup& s) {
    RenderSettings st = experimentSettings(o);
    st.algorithm = Algorithm::Pt;
    st.accel = Accel::Bvh;  // raylab's own BVH, as the CUDA back end traces
    st.timeLimit = s.seconds;
    return st;
}

void recordSetup(ExperimentOutput& out, const PtSetup& s) {
    out.setting("scenes", s.scenes);
    out.setting("size", s.size);
    out.setting("seconds_per_render", s.seconds);
    out.setting("pool_size", s.poolSize ? nlohmann::json(s.poolSize) : nlohmann::json("H100 resident lanes"));
    out.setting("accel", "bvh");
}

// Thesis Table 4.1 (lines 3744-3756), Mrays/s: RegenerationPTmk #1-#3 then StreamingPTmk #1-#3.
struct ThesisRow {
    const char* scene;
    double gtx580[6], gtx680[6];
};
constexpr ThesisRow kTable41[] = {
    {"CoronaRoom", {23.3, 36.4, 42.7, 50.0, 55.9, 52.4}, {20.8, 31.3, 29.5, 48.9, 51.4, 40.6}},
    {"CoronaWatch", {52.3, 54.8, 55.9, 71.9, 78.1, 68.3}, {35.8, 34.5, 34.0, 51.6, 49.5, 42.6}},
    {"LivingRoom", {30.4, 39.1, 43.9, 55.0, 59.6, 55.7}, {27.6, 34.1, 33.5, 56.0, 57.1, 49.0}},
    {"BiolitFull", {27.9, 41.0, 49.5, 60.5, 68.9, 66.0}, {24.5, 35.0, 33.5, 61.0, 65.0, 53.0}},
    {"CrytekSponza", {36.8, 58.8, 73.4, 95.1, 95.4, 88.2}, {31.9, 48.3, 44.6, 74.5, 74.8, 52.8}},
    {"GrandCentral", {20.1, 33.0, 37.9, 43.4, 49.1, 46.4}, {19.2, 29.3, 28.1, 44.0, 47.3, 38.6}},
};

// Figure 4.3's mappings with the thesis's chosen kernel configurations (lines 3826-3830).
const std::vector<std::pair<MappingKernelConfig, std::string>>& figure43Mappings() {
    static const std::vector<std::pair<MappingKernelConfig, std::string>> m = {
        {{"naive-mk", 0}, "NaivePTmk"},
        {{"naive-sk", 0}, "NaivePTsk"},
        {{"regeneration-mk", 3}, "RegenerationPTmk #3"},
        {{"regeneration-sk", 0}, "RegenerationPTsk"},
        {{"streaming-mk", 2}, "StreamingPTmk #2"}};
    return m;
}

std::string fixed(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

std::string pct(double u) {
    char b[16];
    std::snprintf(b, sizeof b, "%.1f%%", 100 * u);
    return b;
}

}  // namespace

void runTable41(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const PtSetup s = ptSetup(o);
    recordSetup(out, s);
    const RenderSettings base = ptBase(o, s);
    std::vector<MappingKernelConfig> configs;
    for (const MappingKernelConfig& c : kernelConfigsOf(Algorithm::Pt))
        if (c.mapping == "regeneration-mk" || c.mapping == "streaming-mk") configs.push_back(c);
    ExperimentTable t{"table-4.1",
                      "Rays per second of RegenerationPTmk and StreamingPTmk by kernel configuration",
                      {"scene", "source"},
                      {},
                      ""};
    ExperimentTable u{
        "table-4.1-utilization", "Lane utilization of the extend kernel by kernel configuration", {"scene"}, {}, ""};
    for (const MappingKernelConfig& c : configs) {
        t.columns.push_back(info(parseMapping(c.mapping)).thesis + std::string(" #") + std::to_string(c.kernels));
        u.columns.push_back(t.columns.back());
    }
    double worstStreaming = 1.0, bestRegeneration = 0.0;
    for (const std::string& spec : s.scenes) {
        const Scene scene = loadExperimentScene(spec, s.size);
        const uint64_t paths = uint64_t(scene.camera.width) * scene.camera.height;  // one path per pixel
        std::vector<nlohmann::json> row = {sceneFileStem(spec), "raylab " + o.device}, urow = {sceneFileStem(spec)};
        for (const MappingKernelConfig& c : configs) {
            const PtMappingMeasurement m = measurePtMapping(scene, base, c, paths, s.poolSize, repeatsOf(o));
            row.push_back(m.raysPerSecond * 1e-6);
            urow.push_back(m.extendUtilization);
            if (c.mapping == "streaming-mk") worstStreaming = std::min(worstStreaming, m.extendUtilization);
            if (c.mapping == "regeneration-mk") bestRegeneration = std::max(bestRegeneration, m.extendUtilization);
            std::printf("  %s %s: %.2f Mrays/s, extend utilization %s\n", sceneFileStem(spec).c_str(),
                        c.label().c_str(), m.raysPerSecond * 1e-6, pct(m.extendUtilization).c_str());
            std::fflush(stdout);
        }
        t.rows.push_back(row);
        u.rows.push_back(urow);
    }
    for (int gpu = 0; gpu < 2; ++gpu)
        for (const ThesisRow& r : kTable41) {
            std::vector<nlohmann::json> row = {r.scene, gpu ? "thesis GTX 680" : "thesis GTX 580"};
            for (const MappingKernelConfig& c : configs) {
                const int col = (c.mapping == "streaming-mk" ? 3 : 0) + int(c.kernels) - 1;
                row.push_back(c.kernels <= 3 ? nlohmann::json(gpu ? r.gtx680[col] : r.gtx580[col]) : nlohmann::json());
            }
            t.rows.push_back(row);
        }
    t.note = "Millions of rays (closest-hit and shadow) per second, median of " + std::to_string(repeatsOf(o)) +
             " repeats of " + fixed(s.seconds) + " s renders at one path per pixel (" + s.size +
             "). The thesis's rows are its Table 4.1 (lines 3744-3756) on its own scenes, which raylab does not "
             "have; it gives no 4-kernel column (StreamingPTmk #4 is raylab's ray casting in its own kernel, "
             "which the thesis reports below 40% of #3, lines 3776-3781).";
    u.note = "Active lanes / 32 over the warps that executed the extend kernel (the thesis gives no such table).";
    out.table(t);
    out.table(u);
    out.claim(
        "every StreamingPTmk configuration has a higher extend-kernel lane utilization than every "
        "RegenerationPTmk configuration (compaction, thesis 4.3.2)",
        worstStreaming > bestRegeneration,
        "lowest StreamingPTmk " + pct(worstStreaming) + ", highest RegenerationPTmk " + pct(bestRegeneration));
}

void runFigure43(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const PtSetup s = ptSetup(o);
    recordSetup(out, s);
    out.setting("paths_per_frame", s.pathsPerFrame);
    const RenderSettings base = ptBase(o, s);
    std::vector<Scene> scenes;
    for (const std::string& spec : s.scenes) scenes.push_back(loadExperimentScene(spec, s.size));
    ExperimentFigure f{"figure-4.3",
                       "Path tracing performance against paths per frame (mean over the scenes)",
                       "paths per frame",
                       "Mrays/s",
                       true,
                       false,
                       {}};
    ExperimentTable u{
        "figure-4.3-utilization", "Lane utilization of the extend kernel against paths per frame", {"mapping"}, {}, ""};
    for (uint64_t n : s.pathsPerFrame) u.columns.push_back(std::to_string(n));
    std::map<std::string, std::vector<double>> util;  // per mapping, per size
    const int repeats = repeatsOf(o);
    for (const auto& [config, label] : figure43Mappings()) {
        FigureSeries series{label, {}, {}, {}, {}};
        std::vector<nlohmann::json> urow = {label};
        for (uint64_t n : s.pathsPerFrame) {
            std::vector<double> perRepeat(repeats, 0.0);  // mean over the scenes of each repeat
            double utilization = 0.0;
            bool ok = true;
            for (const Scene& scene : scenes) {
                try {
                    const PtMappingMeasurement m = measurePtMapping(scene, base, config, n, s.poolSize, repeats);
                    for (int r = 0; r < repeats; ++r) perRepeat[r] += m.repeats[r] * 1e-6 / double(scenes.size());
                    utilization += m.extendUtilization / double(scenes.size());
                } catch (const std::exception& e) {  // NaivePTmk's per-path memory (thesis line 3846)
                    out.note(label + " at " + std::to_string(n) + " paths per frame: " + e.what());
                    ok = false;
                    break;
                }
            }
            urow.push_back(ok ? nlohmann::json(utilization) : nlohmann::json());
            util[config.mapping].push_back(ok ? utilization : std::nan(""));
            if (!ok) continue;
            const Spread sp = spreadOf(perRepeat);
            series.x.push_back(double(n));
            series.y.push_back(sp.median);
            series.yLow.push_back(sp.low);
            series.yHigh.push_back(sp.high);
            std::printf("  %s, %llu paths per frame: %.2f Mrays/s, extend utilization %s\n", label.c_str(),
                        (unsigned long long)n, sp.median, pct(utilization).c_str());
            std::fflush(stdout);
        }
        f.series.push_back(series);
        u.rows.push_back(urow);
    }
    u.note = "Active lanes / 32 over the warps that executed the extend kernel, mean over the scenes; pool: " +
             (s.poolSize ? std::to_string(s.poolSize) + " lanes (scaled down with the frames for --quick)"
                         : std::string("the H100's resident lanes")) +
             ". The thesis's Figure 4.3 is a plot on GTX 580/680 (lines 3866-3868) whose values the text "
             "extraction lost; its text: StreamingPTmk fastest on GTX 580, about 50% above RegenerationPTsk "
             "and RegenerationPTmk (lines 3848-3852).";
    out.figure(f);
    out.table(u);
    auto compare = [&](const char* better, const char* worse, bool strict, const std::string& text) {
        bool holds = true;
        std::string detail;
        for (size_t i = 0; i < s.pathsPerFrame.size(); ++i) {
            const double a = util[better][i], b = util[worse][i];
            if (std::isnan(a) || std::isnan(b)) continue;
            holds = holds && (strict ? a > b : a >= b);
            detail +=
                (detail.empty() ? "" : "; ") + std::to_string(s.pathsPerFrame[i]) + ": " + pct(a) + " vs " + pct(b);
        }
        out.claim(text, holds, detail);
    };
    compare("streaming-mk", "naive-mk", true,
            "StreamingPTmk has a higher extend-kernel lane utilization than NaivePTmk at every frame size");
    compare("regeneration-mk", "naive-mk", false,
            "RegenerationPTmk's extend-kernel lane utilization is at least NaivePTmk's at every frame size");
    compare("regeneration-sk", "naive-sk", false,
            "RegenerationPTsk's lane utilization is at least NaivePTsk's at every frame size");
}

void runTable42(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    // Thesis Table 4.2 (lines 4146-4160): the pools of the BPT mappings and their totals on the thesis's
    // configuration; raylab reports the same per mapping from its own allocations (MappingStats::memory).
    struct Row {
        const char* mapping;
        const char* formula;  // the thesis's formula: storage / path extension / shadow test / other
        const char* total;    // "on our configuration"
    };
    const Row rows[] = {
        {"streaming-bpt", "2·S·L·B / 4·S·64 B / S·44 B / S·100 B", "1.1 GB"},
        {"multi-bpt", "S·100 B / 2·S·64 B / S·44 B / —", "108 MB"},
        {"naive-bpt", "L·E·100 B / — / — / —", "8–10 MB"},
        {"lvc-bpt-sk", "P·AL·100 B / — / — / —", "16–164 MB"},
        {"lvc-bpt-mk", "P·AL·100 B / 2·S·64 B / S·(V+1)·44 B / —", "148–316 MB"},
        {"vcm-sk", "as LVC-BPTsk + the Full Hash Grid", "17–171 MB (+3.5 MB grid)"},
        {"vcm-mk", "as LVC-BPTmk + the Full Hash Grid", "+137–158 MB over VCMsk"},
    };
    const std::string size = o.quick ? "160x90" : "1280x720";
    const std::string spec = "smallvcm:1";
    const Scene scene = loadExperimentScene(spec, size);
    out.setting("scene", spec);
    out.setting("size", size);
    ExperimentTable t{"table-4.2",
                      "Memory of each mapping: raylab's allocations beside the thesis's formulas",
                      {"mapping", "thesis formula (vertex storage / path extension / shadow test / other)",
                       "thesis total", "raylab allocations", "raylab total MiB", "raylab bytes per path"},
                      {},
                      ""};
    auto addRow = [&](const std::string& mapping, const std::string& formula, const std::string& total,
                      const RenderSettings& st) {
        RenderSettings one = st;
        one.iterations = 1;  // the pools are allocated for the first frame; one frame measures them
        const RenderResult r = renderProgressive(scene, one);
        std::string parts;
        for (const auto& [name, bytes] : r.stats.mapping.memory) {
            char b[96];
            std::snprintf(b, sizeof b, "%s%s %.2f MiB", parts.empty() ? "" : "; ", name.c_str(),
                          double(bytes) / (1 << 20));
            parts += b;
        }
        const double paths = double(r.stats.mapping.pathsPerFrame ? r.stats.mapping.pathsPerFrame
                                                                  : uint64_t(scene.camera.width) * scene.camera.height);
        t.rows.push_back({mapping, formula, total, parts, double(r.stats.mapping.memoryBytes) / (1 << 20),
                          double(r.stats.mapping.memoryBytes) / paths});
        std::printf("  %s: %.2f MiB\n", mapping.c_str(), double(r.stats.mapping.memoryBytes) / (1 << 20));
        std::fflush(stdout);
    };
    RenderSettings base = experimentSettings(o);
    base.accel = Accel::Bvh;
    for (const auto& [config, label] : figure43Mappings()) {
        RenderSettings st = base;
        st.mapping.id = parseMapping(config.mapping);
        st.mapping.kernels = config.kernels;
        addRow(config.mapping, "— (PT: the thesis gives no table; < 100 MB per frame, lines 3763-3768)", "", st);
    }
    for (const Row& r : rows) {
        RenderSettings st = base;
        st.mapping.id = parseMapping(r.mapping);
        addRow(r.mapping, r.formula, r.total, st);
    }
    t.note =
        "raylab: the sizes its mapping code allocates (MappingStats::memory: each pool's bytes from sizeof of "
        "its SoA structs and the configured counts) on " +
        spec + " at " + size +
        ", one path per pixel, the default pool (the H100's resident lanes). Thesis: Table 4.2 (lines "
        "4146-4160; S thread pool, E concurrently executed threads, L maximum path length, P paths per "
        "frame, AL average light sub-path length, V, B as there) and VCM's sizes from the text (lines "
        "4776-4780, 4808-4810).";
    out.table(t);
}

}  // namespace rl
