// The experiment framework of `raylab experiment NAME` (docs/experiments.md): one entry per table and figure of
// the thesis in one catalog, each writing its tables, figures, images, references, checked claims and
// provenance into one folder (experiment.json, read by `raylab report`).
#pragma once

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.h"

namespace rl {

struct ReferenceInfo;  // tools/reference_batches.h

struct ExperimentOptions {
    std::string device = "cpu";  // cpu | cuda (--device); cuda in a build without CUDA: a clear error
    bool quick = false;          // --quick: minutes on 2 cores (CI); else the thesis's full settings
    std::string outDir;          // --out DIR (default: experiments/<name>); created if missing
    int threads = 0;             // --threads (0: all cores)
    int repeats = 0;             // --repeats (0: 1 with --quick, 3 otherwise); medians and spread over them
    uint32_t seed = 0;           // --seed (repeat r uses seed + r)
    std::string refDir;          // --ref-dir: cache of reference renders (default: <outDir>/../refs)
};

struct ExperimentTable {    // laid out like the thesis's table
    std::string id, title;  // id: file stem, e.g. "table-4.1"
    std::vector<std::string> columns;
    std::vector<std::vector<nlohmann::json>> rows;  // cells: numbers or strings (null: not measured)
    std::string note;  // what the columns mean; where the thesis's values come from (line numbers)
};

struct FigureSeries {
    std::string label;
    std::vector<double> x, y, yLow, yHigh;  // yLow/yHigh: spread (may be empty)
};

struct ExperimentFigure {
    std::string id, title, xLabel, yLabel;
    bool logX = false, logY = false;
    std::vector<FigureSeries> series;
};

struct ExperimentImage {
    std::string id, label, scene, algorithm;
    std::string group;        // images of one group are shown side by side (e.g. one scene)
    std::string referenceId;  // id of the reference image it is compared with ("" for none)
};

// One experiment's folder; every path recorded is relative to it.
class ExperimentOutput {
 public:
    // Creates outDir, checks it is writable (throws std::invalid_argument naming --out).
    ExperimentOutput(const std::string& name, const ExperimentOptions& options);
    void setting(const std::string& key, nlohmann::json value);  // settings of the run (provenance)
    void table(const ExperimentTable& t);                        // writes <id>.csv and <id>.md, records it
    void figure(const ExperimentFigure& f);                      // writes <id>.csv and <id>.svg, records it
    void image(const ExperimentImage& meta, const Image& img);   // images/<id>.exr and images/<id>.png
    void reference(const std::string& scene, const std::string& imageId, const ReferenceInfo& info);
    void claim(const std::string& text, bool holds, const std::string& detail);  // qualitative claim checked
    void note(const std::string& text);
    const ExperimentOptions& options() const { return options_; }
    std::string path(const std::string& relative) const;  // outDir/relative
    void finish();  // writes experiment.json (provenance: commit, machine, wall time)

    // For the command: the catalog entry's title and thesis reference, and the command line.
    void describe(const std::string& title, const std::string& thesisRef, const std::string& command);

 private:
    std::string name_;
    ExperimentOptions options_;
    nlohmann::json doc_;
    std::string started_;
    std::chrono::steady_clock::time_point start_;
};

struct Experiment {
    std::string name, title, thesisRef;  // "table-4.1", "PT mappings: kernel configurations", "Table 4.1, ..."
    double quickMinutes, fullMinutes;    // expected running time on 2 cores, shown by `experiment list`
    void (*run)(ExperimentOutput& out);
};

const std::vector<Experiment>& experimentCatalog();  // the one list (experiment_catalog.cpp)

// The repeats an experiment runs: --repeats, else 1 with --quick and 3 otherwise.
inline int repeatsOf(const ExperimentOptions& o) { return o.repeats > 0 ? o.repeats : (o.quick ? 1 : 3); }

}  // namespace rl
