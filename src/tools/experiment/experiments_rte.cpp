// Thesis Tables 3.1-3.3 (lines 2683-2947): the RTE's cache, bandwidth, latency and throughput figures for
// ao16 (16 ambient occlusion rays per pixel) with continuation and tail-recursive shaders, L2 off and on,
// without (3.1) and with treelets (3.2), and three acceleration structures (3.3). Every run is the
// simulation `raylab rte` runs (rteSimulationOptionsOf, simulateRte, rteResultJson: the JSON keys of
// docs/rte.md), validated ray by ray against Embree. The thesis's scenes (Conference, Fairy forest, Kitchen)
// are not among the shared scenes; raylab's are Sibenik and Sponza, as in scripts/rte-tables, whose scenes,
// cameras and cell formats these tables follow.
#include "tools/experiment/experiments_rte.h"

#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>

#include "rte/rte_simulation.h"
#include "scene/scene.h"
#include "tools/experiment/methodology.h"
#include "tools/rte_args.h"

namespace rl {

namespace {

using nlohmann::json;

struct RteScene {
    const char* name;
    const char* relative;  // under shared/scenes
    std::vector<float> lookat;
};
const RteScene kScenes[2] = {{"Sibenik", "sibenik/sibenik.obj", {-17, -11, 0, 10, -9, 0}},
                             {"Sponza", "dabrovic-sponza/sponza.obj", {-13, 3, 0, 10, 5, 0}}};
const char* const kThesisScenes[3] = {"Conference", "Fairy forest", "Kitchen"};

// One configuration of the unit.
struct RteRun {
    std::string shader = "tail", treelets = "off", l2 = "off", accel = "bkd", bkdBuilder = "sah";
};

struct RteSetup {
    std::vector<const RteScene*> scenes;
    std::string size;
};

RteSetup rteSetup(const ExperimentOptions& o) {
    if (o.quick) return {{&kScenes[0]}, "32x32"};
    return {{&kScenes[0], &kScenes[1]}, "192x192"};  // scripts/rte-tables' default, about 630k rays per run
}

// Runs the configuration on a scene; the result's JSON as `raylab rte --json` writes it. Counts a failed
// validation in `invalid`.
json simulate(const ExperimentOptions& o, const RteScene& s, const std::string& size, const RteRun& run,
              std::string& invalid) {
    RteArgs a;
    a.scene.spec = sharedScene(s.relative);
    if (a.scene.spec.empty()) throw std::runtime_error(std::string("shared scene ") + s.relative + " not found");
    a.scene.lookat = s.lookat;
    a.scene.fov = 70.f;
    a.scene.size = size;
    a.workload = "ao16";
    a.shader = run.shader, a.treelets = run.treelets, a.l2 = run.l2, a.accel = run.accel;
    a.bkdBuilder = run.bkdBuilder;
    a.seed = o.seed;
    const RteSimulationOptions so = rteSimulationOptionsOf(a);
    Scene scene;
    loadSceneForCommand(a.scene, scene);
    const RteSimulationResult r = simulateRte(scene, so);
    if (!r.valid()) invalid += " " + std::string(s.name) + "/" + run.accel + "/" + run.shader + "/L2 " + run.l2;
    std::printf("  %-8s %-4s %-12s treelets %-3s L2 %-3s %7.1f MRays/s\n", s.name, run.accel.c_str(),
                run.shader.c_str(), run.treelets.c_str(), run.l2.c_str(), r.stats.mraysPerSecond(so.config.clockGHz));
    std::fflush(stdout);
    return rteResultJson(a, so, r);
}

std::string pct(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f", 100 * x);
    return b;
}

std::string pair1(double a, double b) {
    char s[64];
    std::snprintf(s, sizeof s, "%.1f/%.1f", a, b);
    return s;
}

// Table 3.1 / 3.2's rows: label, the cell of one run, needs L2, treelets only.
struct MetricRow {
    const char* label;
    std::function<json(const json&)> cell;
    bool needsL2, treeletsOnly;
};
const std::vector<MetricRow>& metricRows() {
    static const std::vector<MetricRow> rows = {
        {"L1 hit rate [%]",
         [](const json& j) { return json(pct(j["l1_vertex_hit_rate"]) + "/" + pct(j["l1_node_hit_rate"])); }, false,
         false},
        {"L1 bandwidth [GB/s]",
         [](const json& j) { return json(pair1(j["l1_vertex_bandwidth_gbps"], j["l1_node_bandwidth_gbps"])); }, false,
         false},
        {"L2 hit rate [%]",
         [](const json& j) { return json(pct(j["l2_vertex_hit_rate"]) + "/" + pct(j["l2_node_hit_rate"])); }, true,
         false},
        {"L2 bandwidth [GB/s]",
         [](const json& j) { return json(pair1(j["l2_vertex_bandwidth_gbps"], j["l2_node_bandwidth_gbps"])); }, true,
         false},
        {"Ray bandwidth [GB/s]", [](const json& j) { return j["ray_bandwidth_gbps"]; }, false, false},
        {"Mem bandwidth [GB/s]", [](const json& j) { return j["mem_bandwidth_gbps"]; }, false, false},
        {"Latency [cycles]", [](const json& j) { return j["ray_latency_cycles"]; }, false, false},
        {"Queue switches [-]", [](const json& j) { return j["queue_switches"]; }, false, true},
        {"Avg. queue size [-]", [](const json& j) { return j["avg_queue_size"]; }, false, true},
        {"Throughput [MRays/s]", [](const json& j) { return j["mrays_per_s"]; }, false, false},
    };
    return rows;
}

// The thesis's cells, per shader and row label: Conference, Fairy forest, Kitchen x L2 off / on.
using ThesisCells = std::map<std::string, std::vector<const char*>>;
// Table 3.1, lines 2699-2722.
const std::map<std::string, ThesisCells> kThesis31 = {
    {"continuation",
     {{"L1 hit rate [%]", {"68/53", "69/55", "55/44", "56/45", "83/77", "89/85"}},
      {"L1 bandwidth [GB/s]", {"6.7/4.7", "15.7/11.0", "5.0/3.4", "11.7/7.9", "11.2/7.6", "16.7/11.3"}},
      {"L2 hit rate [%]", {"-", "95/84", "-", "88/73", "-", "90/80"}},
      {"L2 bandwidth [GB/s]", {"-", "4.8/4.9", "-", "5.2/4.3", "-", "1.8/1.7"}},
      {"Ray bandwidth [GB/s]", {"0.14", "0.14", "0.14", "0.14", "0.14", "0.14"}},
      {"Mem bandwidth [GB/s]", {"4.4", "4.2", "4.3", "7.5", "3.7", "2.1"}},
      {"Latency [cycles]", {"6.0 M", "2.7 M", "12.0 M", "5.4 M", "3.3 M", "2.3 M"}},
      {"Throughput [MRays/s]", {"47.8", "112.4", "20.8", "48.1", "66.6", "100"}}}},
    {"tail",
     {{"L1 hit rate [%]", {"76/64", "78/67", "63/53", "64/55", "87/82", "85/80"}},
      {"L1 bandwidth [GB/s]", {"8.3/5.8", "16.3/11.2", "6.0/4.1", "12.5/8.4", "12.6/8.5", "16.8/11.4"}},
      {"L2 hit rate [%]", {"-", "93/79", "-", "86/71", "-", "93/86"}},
      {"L2 bandwidth [GB/s]", {"-", "3.6/3.7", "-", "4.5/3.8", "-", "2.6/2.3"}},
      {"Ray bandwidth [GB/s]", {"0.14", "0.14", "0.14", "0.14", "0.14", "0.14"}},
      {"Mem bandwidth [GB/s]", {"4.4", "4.1", "4.1", "6.2", "3.3", "2.1"}},
      {"Latency [cycles]", {"4.9 M", "2.6 M", "10.0 M", "5.0 M", "3.0 M", "2.3 M"}},
      {"Throughput [MRays/s]", {"61.1", "117.4", "25.0", "52.3", "75.4", "99.2"}}}}};
// Table 3.2, lines 2797-2826.
const std::map<std::string, ThesisCells> kThesis32 = {
    {"continuation",
     {{"L1 hit rate [%]", {"83/70", "86/73", "79/65", "81/66", "89/82", "91/85"}},
      {"L1 bandwidth [GB/s]", {"9.3/6.5", "14.0/9.8", "8.0/5.4", "12.1/8.1", "11.7/7.9", "15.3/10.3"}},
      {"L2 hit rate [%]", {"-", "79/62", "-", "72/57", "-", "76/66"}},
      {"L2 bandwidth [GB/s]", {"-", "2.0/2.7", "-", "2.3/2.8", "-", "1.4/1.6"}},
      {"Ray bandwidth [GB/s]", {"1.3", "1.3", "2.2", "2.2", "1.4", "1.4"}},
      {"Mem bandwidth [GB/s]", {"5.5", "7.1", "5.8", "9.5", "4.2", "4.8"}},
      {"Latency [cycles]", {"2.8 M", "2.2 M", "5.8 M", "4.6 M", "3.6 M", "3.1 M"}},
      {"Queue switches [-]", {"104718", "103067", "196828", "199421", "130285", "129507"}},
      {"Avg. queue size [-]", {"87", "88", "86", "85", "79", "79"}},
      {"Throughput [MRays/s]", {"67.2", "101.2", "33.0", "49.3", "69.1", "90.4"}}}},
    {"tail",
     {{"L1 hit rate [%]", {"96.2/92.3", "97/93", "95/89", "96/89", "97/95", "98/95"}},
      {"L1 bandwidth [GB/s]", {"14.0/9.8", "15.4/10.7", "13.9/9.3", "15.5/10.3", "15.0/10.2", "16.1/10.9"}},
      {"L2 hit rate [%]", {"-", "73/61", "-", "70/64", "-", "70/62"}},
      {"L2 bandwidth [GB/s]", {"-", "0.4/0.7", "-", "0.6/1.1", "-", "0.4/0.5"}},
      {"Ray bandwidth [GB/s]", {"1.2", "1.2", "2.0", "2.0", "1.3", "1.3"}},
      {"Mem bandwidth [GB/s]", {"2.5", "2.8", "3.7", "4.4", "2.3", "2.5"}},
      {"Latency [cycles]", {"15.8 M", "15.4 M", "30.0 M", "28.7 M", "24.3 M", "23.7 M"}},
      {"Queue switches [-]", {"13220", "13176", "19118", "19252", "15092", "15255"}},
      {"Avg. queue size [-]", {"659", "661", "829", "823", "653", "647"}},
      {"Throughput [MRays/s]", {"103.6", "112.8", "57.8", "64.4", "90.2", "96.7"}}}}};

std::vector<std::string> sceneColumns(const RteSetup& s, std::vector<std::string> first) {
    for (const RteScene* sc : s.scenes)
        for (const char* l2 : {"off", "on"}) first.push_back(std::string(sc->name) + " L2 " + l2);
    for (const char* t : kThesisScenes)
        for (const char* l2 : {"off", "on"}) first.push_back(std::string("thesis ") + t + " L2 " + l2);
    return first;
}

void recordSetup(ExperimentOutput& out, const RteSetup& s) {
    std::vector<std::string> names;
    for (const RteScene* sc : s.scenes) names.push_back(sc->relative);
    out.setting("scenes", names);
    out.setting("size", s.size);
    out.setting("workload", "ao16");
}

// Tables 3.1 and 3.2: both shaders x L2 off / on on every scene, B-KD tree.
void shaderTable(ExperimentOutput& out, const std::string& id, const std::string& treelets,
                 const std::map<std::string, ThesisCells>& thesis, const std::string& title, const std::string& lines) {
    const ExperimentOptions& o = out.options();
    const RteSetup s = rteSetup(o);
    recordSetup(out, s);
    out.setting("treelets", treelets);
    ExperimentTable t;
    t.id = id;
    t.title = title;
    t.columns = sceneColumns(s, {"shader", "row"});
    std::string invalid, slower;
    for (const char* shader : {"continuation", "tail"}) {
        std::vector<json> runs;  // per scene, L2 off then on
        for (const RteScene* sc : s.scenes)
            for (const char* l2 : {"off", "on"})
                runs.push_back(simulate(o, *sc, s.size, {shader, treelets, l2}, invalid));
        for (size_t k = 0; k + 1 < runs.size(); k += 2)
            if (!(runs[k + 1]["mrays_per_s"].get<double>() > runs[k]["mrays_per_s"].get<double>()))
                slower += std::string(" ") + s.scenes[k / 2]->name + "/" + shader;
        for (const MetricRow& m : metricRows()) {
            if (m.treeletsOnly && treelets == "off") continue;
            std::vector<json> row = {shader, m.label};
            for (size_t k = 0; k < runs.size(); ++k)
                row.push_back(m.needsL2 && k % 2 == 0 ? json("-") : m.cell(runs[k]));
            const auto& cells = thesis.at(shader);
            const auto it = cells.find(m.label);
            for (int c = 0; c < 6; ++c) row.push_back(it == cells.end() ? json() : json(it->second[c]));
            t.rows.push_back(row);
        }
    }
    t.note = "ao16 at " + s.size + " pixels, B-KD tree (its own SAH build), treelets " + treelets +
             "; hit rates and bandwidths are vertices/nodes, hit rate = hits / line accesses, clock 2 GHz "
             "(docs/rte.md). Thesis values: " +
             lines + "; its scenes are Conference, Fairy forest and Kitchen.";
    out.table(t);
    out.claim("Every ray the unit traced agrees with Embree, and so does the image", invalid.empty(),
              invalid.empty() ? "all runs validated" : "failed:" + invalid);
    out.claim("The L2 cache raises the throughput in every scene (thesis: 1.3-2.3x, lines 2686-2688)", slower.empty(),
              slower.empty() ? "L2 on faster in every scene and shader" : "not faster:" + slower);
}

}  // namespace

void runTable31(ExperimentOutput& out) {
    shaderTable(out, "table-3.1", "off", kThesis31, "RTE results without treelets (B-KD tree)",
                "Table 3.1, lines 2699-2725");
}

void runTable32(ExperimentOutput& out) {
    shaderTable(out, "table-3.2", "on", kThesis32, "RTE results with treelets (B-KD tree)",
                "Table 3.2, lines 2797-2827");
}

void runTable33(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const RteSetup s = rteSetup(o);
    recordSetup(out, s);
    out.setting("shader", "tail");
    out.setting("treelets", "on");
    struct Accel {
        const char* label;
        RteRun run;
        const char* thesis[2];  // Fairy forest L2 off / on (Table 3.3, lines 2897-2901)
    };
    const Accel accels[4] = {{"B-KD tree [MRays/s]", {"tail", "on", "", "bkd", "sah"}, {"57.7", "64.4"}},
                             {"B-KD tree (from BVH) [MRays/s]", {"tail", "on", "", "bkd", "bvh"}, {nullptr, nullptr}},
                             {"Node BVH [MRays/s]", {"tail", "on", "", "node-bvh", "sah"}, {"50.0", "54.9"}},
                             {"Child BVH [MRays/s]", {"tail", "on", "", "child-bvh", "sah"}, {"65.0", "73.5"}}};
    ExperimentTable t;
    t.id = "table-3.3";
    t.title = "RTE acceleration structures: throughput with tail-recursive shaders and treelets";
    t.columns = sceneColumns(s, {"row"});
    std::string invalid;
    std::vector<std::vector<double>> mrays(4);
    for (int a = 0; a < 4; ++a) {
        std::vector<json> row = {accels[a].label};
        for (const RteScene* sc : s.scenes)
            for (const char* l2 : {"off", "on"}) {
                RteRun run = accels[a].run;
                run.l2 = l2;
                const json j = simulate(o, *sc, s.size, run, invalid);
                mrays[a].push_back(j["mrays_per_s"].get<double>());
                row.push_back(j["mrays_per_s"]);
            }
        for (int sc = 0; sc < 3; ++sc)
            for (int l2 = 0; l2 < 2; ++l2)
                row.push_back(sc == 1 && accels[a].thesis[l2] ? json(accels[a].thesis[l2]) : json());
        t.rows.push_back(row);
    }
    t.note = "ao16 at " + s.size +
             " pixels, tail-recursive shaders, treelets. B-KD tree: its own SAH build over "
             "B-KD regions; B-KD tree (from BVH): serialized from the BVH build the Node / Child BVH use (no "
             "thesis row). Thesis values: Table 3.3, lines 2897-2903, Fairy forest only.";
    out.table(t);
    out.claim("Every ray the unit traced agrees with Embree, and so does the image", invalid.empty(),
              invalid.empty() ? "all runs validated" : "failed:" + invalid);
    bool childFastest = true;
    for (size_t k = 0; k < mrays[3].size(); ++k) childFastest = childFastest && mrays[3][k] > mrays[2][k];
    out.claim(
        "The Child BVH is faster than the Node BVH (thesis: treelet transitions of the Node BVH, "
        "lines 2890-2893)",
        childFastest,
        "MRays/s per scene and L2 setting, Child vs Node: " + json(mrays[3]).dump() + " vs " + json(mrays[2]).dump());
}

}  // namespace rl
