// Thesis Table 5.1 (lines 5693-5706, stages described at 5783-5788): per scene the numbers of global lights,
// visibility clusters and local lights of gll, and the time of its stages (row render, visibility
// clustering, global render, local render, total) for one image, from the driver's VplIterationStats (the
// figures `raylab bench vpl` prints). The thesis's scenes (Kitchen 1, Tableau, Disney, Kitchen 2) are not
// available; raylab's are the glossy scenes of scenes/glossy, its columns beside the thesis's.
#include "tools/experiment/experiments_vpl.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "render/driver/driver.h"
#include "tools/experiment/methodology.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

using nlohmann::json;

// <checkout>/<relative>, the checkout being the one the binary was built in (its folder or one above).
std::string projectFile(const std::string& relative) {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    for (std::filesystem::path d = exe.parent_path(); !ec && !d.empty() && d != d.root_path(); d = d.parent_path())
        if (std::filesystem::exists(d / relative)) return (d / relative).string();
    throw std::runtime_error("table-5.1: " + relative + " not found above the raylab binary");
}

// Table 5.1's rows, the thesis's values per scene (Kitchen 1, Tableau, Disney, Kitchen 2; lines 5693-5703).
struct StageRow {
    const char* label;
    const char* thesis[4];
};
const StageRow kRows[8] = {{"# global lights", {"300k", "200k", "200k", "100k"}},
                           {"# vis. clusters", {"10k", "5k", "15k", "10k"}},
                           {"# local lights", {"17.1M", "55.6M", "13.5M", "25.1M"}},
                           {"Row render [s]", {"18.6", "22.6", "11.3", "15.4"}},
                           {"Vis. clustering [s]", {"19.0", "13.0", "28.6", "12.5"}},
                           {"Global render [s]", {"249.6", "145.6", "90.8", "170.5"}},
                           {"Local render [s]", {"40.6", "162.1", "33.0", "57.5"}},
                           {"Total [s]", {"327.8", "343.3", "163.7", "255.9"}}};

}  // namespace

void runTable51(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const std::vector<std::string> scenes =
        o.quick ? std::vector<std::string>{"scenes/glossy/cornell-glossy.xml"}
                : std::vector<std::string>{"scenes/glossy/cornell-glossy.xml", "scenes/glossy/bitterli-glossy.xml",
                                           "scenes/glossy/sponza-glossy.xml"};
    const std::string size = o.quick ? "96x72" : "800x600";
    out.setting("scenes", scenes);
    out.setting("size", size);
    out.setting("algorithm", "gll");
    out.setting("vpl",
                "VplParams defaults (docs/vpl.md): 1024 light paths, 256 clusters, 256 rows, 4 local "
                "lights per pixel, 3x3 interleaved antialiasing");
    std::vector<std::vector<double>> stats;  // per scene, Table 5.1's eight rows: medians over the repeats
    bool totalsAddUp = true;
    std::string detail;
    for (const std::string& relative : scenes) {
        const std::string spec = projectFile(relative);
        const Scene scene = loadExperimentScene(spec, size);
        RenderSettings st = experimentSettings(o);
        st.algorithm = Algorithm::Gll;
        st.iterations = 1;  // one image, as the thesis's timings
        std::vector<std::vector<double>> perRepeat(8);
        const std::vector<RenderResult> runs = repeatedRenders(scene, st, o);
        for (const RenderResult& r : runs) {
            if (r.stats.vpl.empty()) throw std::runtime_error("table-5.1: gll reported no stage statistics");
            const VplIterationStats& v = r.stats.vpl.front();
            const double values[8] = {double(v.globalLights), double(v.clusters),  double(v.localLights),
                                      v.rowSeconds,           v.clusteringSeconds, v.globalSeconds,
                                      v.localSeconds,         v.totalSeconds};
            for (int k = 0; k < 8; ++k) perRepeat[k].push_back(values[k]);
            // The stages are sequential on the CPU: their sum cannot exceed the total.
            const double stages = v.rowSeconds + v.clusteringSeconds + v.globalSeconds + v.localSeconds;
            if (stages > v.totalSeconds * 1.0001) totalsAddUp = false;
            char d[200];
            std::snprintf(d, sizeof d, " %s: stages %.3f s, total %.3f s;", sceneFileStem(spec).c_str(), stages,
                          v.totalSeconds);
            detail += d;
        }
        std::vector<double> column;
        for (int k = 0; k < 8; ++k) column.push_back(median(perRepeat[k]));
        stats.push_back(column);
        out.image({sceneFileStem(spec) + "-gll", "gll, one image", spec, "gll", sceneFileStem(spec), ""},
                  runs.front().image);
        std::printf("  %s: total %.3f s\n", relative.c_str(), column[7]);
        std::fflush(stdout);
    }
    ExperimentTable t;
    t.id = "table-5.1";
    t.title = "Timings and statistics of global and local virtual point lights (gll)";
    t.columns = {""};
    for (const std::string& s : scenes) t.columns.push_back(sceneFileStem(s));
    for (const char* s : {"Kitchen 1", "Tableau", "Disney", "Kitchen 2"})
        t.columns.push_back(std::string("thesis ") + s);
    for (int k = 0; k < 8; ++k) {
        std::vector<json> row = {kRows[k].label};
        for (const std::vector<double>& column : stats) row.push_back(column[k]);
        for (const char* v : kRows[k].thesis) row.push_back(v);
        t.rows.push_back(row);
    }
    t.note = "raylab: gll on the CPU, one " + size +
             " image per scene (3x3 interleaved antialiasing), medians over the repeats; stage times from "
             "VplIterationStats. The thesis's (Table 5.1, lines 5693-5706) are on a GPU with local light "
             "generation on the CPU running concurrently, so its local render includes waiting for it "
             "(lines 5783-5788), with far more lights (its scenes are 100k-300k global lights).";
    out.table(t);
    out.claim("The stage times add up to no more than the total (stages run one after another on the CPU)", totalsAddUp,
              "per scene and repeat:" + detail);
}

}  // namespace rl
