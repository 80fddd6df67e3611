// The framework of `raylab experiment` and the quick forms of the chapter-4 PT / BPT / VCM experiments
// (docs/experiments.md): each runs through the binary into a fresh folder, and its experiment.json is checked:
// the files it names exist, the rows and columns are the thesis's, every number raylab measured is finite, and
// the claims that hold on any machine hold.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment_json.h"
#include "run_raylab.h"

namespace {

namespace fs = std::filesystem;
using experiment_test::runQuick;
using experiment_test::tableOf;
using nlohmann::json;

fs::path folderOf(const std::string& name) { return processTempDir("exp_pt") / name; }

std::vector<std::string> columnsOf(const json& t) { return t["columns"].get<std::vector<std::string>>(); }

// Rows whose source (column 1) starts with `prefix`.
std::vector<json> rowsFrom(const json& t, const std::string& prefix) {
    std::vector<json> r;
    for (const json& row : t["rows"])
        if (row[1].get<std::string>().rfind(prefix, 0) == 0) r.push_back(row);
    return r;
}

bool positive(const json& v) { return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0; }

void expectClaimHolds(const json& j, const std::string& prefix) {
    for (const json& c : j["claims"])
        if (c["text"].get<std::string>().rfind(prefix, 0) == 0) {
            EXPECT_TRUE(c["holds"].get<bool>()) << c["text"] << ": " << c["detail"];
            return;
        }
    ADD_FAILURE() << "no claim starting '" << prefix << "'";
}

const std::vector<std::string> kThesisScenes = {"CoronaRoom", "CoronaWatch",  "LivingRoom",
                                                "BiolitFull", "CrytekSponza", "GrandCentral"};
const std::vector<std::string> kBptColumns = {"scene",    "source",    "StreamingBPT", "NaiveBPT",
                                              "MultiBPT", "LVC-BPTsk", "LVC-BPTmk"};

// The thesis's rows of a speedup table: `blocks` blocks of five scenes (no LivingRoom, line 4223) and Average.
void expectThesisBptRows(const json& t, size_t blocks) {
    const std::vector<json> rows = rowsFrom(t, "thesis");
    ASSERT_EQ(rows.size(), 6 * blocks);
    const std::vector<std::string> scenes = {"CoronaRoom",   "CoronaWatch",  "BiolitFull",
                                             "CrytekSponza", "GrandCentral", "Average"};
    for (size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i][0], scenes[i % 6]);
    EXPECT_DOUBLE_EQ(rows[5][6].get<double>(), 1.33);  // GTX 580 average of LVC-BPTmk (line 4241)
}

}  // namespace

TEST(Experiment, ListShowsEveryEntryWithItsTimes) {
    const RunResult r = runRaylab("experiment list");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const char* name :
         {"table-4.1", "figure-4.3", "table-4.2", "table-4.3", "table-a.1", "table-4.7", "figure-4.10"})
        EXPECT_NE(r.output.find(name), std::string::npos) << name;
    EXPECT_NE(r.output.find("Table 4.1, lines 3733-3882"), std::string::npos);
}

TEST(Experiment, BadInputIsAClearErrorBeforeAnyWork) {
    RunResult r = runRaylab("experiment table-9.9 --quick");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("'table-9.9' is not in the catalog"), std::string::npos) << r.output;
    r = runRaylab("experiment table-4.2 --quick --out /proc/raylab-no-such/x");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
    r = runRaylab("experiment table-4.2 --quick --device tpu");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("--device"), std::string::npos) << r.output;
    r = runRaylab("experiment table-4.2 --quick --repeats -1");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("--repeats"), std::string::npos) << r.output;
    // Without a usable GPU (this machine; a build without CUDA) --device cuda fails before writing anything.
    const fs::path dir = folderOf("cuda");
    r = runRaylab("experiment table-4.2 --quick --device cuda --out " + dir.string());
    if (r.exitCode != 0) {
        EXPECT_EQ(r.exitCode, 3) << r.output;
        EXPECT_FALSE(fs::exists(dir / "experiment.json"));
    }
}

TEST(Experiment, Table41KernelConfigurationsQuick) {
    const json j = runQuick("table-4.1");
    const json& t = tableOf(j, "table-4.1");
    EXPECT_EQ(columnsOf(t), (std::vector<std::string>{"scene", "source", "RegenerationPTmk #1", "RegenerationPTmk #2",
                                                      "RegenerationPTmk #3", "StreamingPTmk #1", "StreamingPTmk #2",
                                                      "StreamingPTmk #3", "StreamingPTmk #4"}));
    const std::vector<json> ours = rowsFrom(t, "raylab"), thesis = rowsFrom(t, "thesis");
    ASSERT_EQ(ours.size(), 1u);
    EXPECT_EQ(ours[0][0], "smallvcm_1");
    for (size_t c = 2; c < ours[0].size(); ++c) EXPECT_TRUE(positive(ours[0][c])) << c;
    ASSERT_EQ(thesis.size(), 12u);
    for (size_t i = 0; i < 12; ++i) EXPECT_EQ(thesis[i][0], kThesisScenes[i % 6]);
    EXPECT_DOUBLE_EQ(thesis[4][4].get<double>(), 73.4);  // CrytekSponza, GTX 580, RegenerationPTmk #3 (line 3750)
    EXPECT_TRUE(thesis[0][8].is_null());                 // the thesis has no 4-kernel column
    for (const json& row : tableOf(j, "table-4.1-utilization")["rows"])
        for (size_t c = 1; c < row.size(); ++c) EXPECT_TRUE(positive(row[c]) && row[c].get<double>() <= 1.0);
    expectClaimHolds(j, "every StreamingPTmk configuration has a higher extend-kernel lane utilization");
}

TEST(Experiment, Figure43PathsPerFrameQuick) {
    const json j = runQuick("figure-4.3");
    ASSERT_EQ(j["figures"].size(), 1u);
    const json& f = j["figures"][0];
    EXPECT_TRUE(f["log_x"].get<bool>());
    std::vector<std::string> labels;
    for (const json& s : f["series"]) {
        labels.push_back(s["label"]);
        ASSERT_EQ(s["x"].size(), 2u) << s["label"];
        for (size_t i = 0; i < 2; ++i) {
            EXPECT_TRUE(positive(s["y"][i]));
            EXPECT_LE(s["y_low"][i].get<double>(), s["y"][i].get<double>());
            EXPECT_GE(s["y_high"][i].get<double>(), s["y"][i].get<double>());
        }
    }
    EXPECT_EQ(labels, (std::vector<std::string>{"NaivePTmk", "NaivePTsk", "RegenerationPTmk #3", "RegenerationPTsk",
                                                "StreamingPTmk #2"}));
    expectClaimHolds(j, "StreamingPTmk has a higher extend-kernel lane utilization than NaivePTmk");
    expectClaimHolds(j, "RegenerationPTmk's extend-kernel lane utilization is at least NaivePTmk's");
    expectClaimHolds(j, "RegenerationPTsk's lane utilization is at least NaivePTsk's");
}

TEST(Experiment, Table42MemoryQuick) {
    const json j = runQuick("table-4.2");
    const json& t = tableOf(j, "table-4.2");
    std::vector<std::string> mappings;
    std::map<std::string, double> total;
    for (const json& row : t["rows"]) {
        mappings.push_back(row[0]);
        EXPECT_TRUE(positive(row[4])) << row[0];
        EXPECT_TRUE(positive(row[5])) << row[0];
        total[row[0]] = row[4].get<double>();
    }
    EXPECT_EQ(mappings, (std::vector<std::string>{"naive-mk", "naive-sk", "regeneration-mk", "regeneration-sk",
                                                  "streaming-mk", "streaming-bpt", "multi-bpt", "naive-bpt",
                                                  "lvc-bpt-sk", "lvc-bpt-mk", "vcm-sk", "vcm-mk"}));
    // The multi-kernel mappings keep their kernels' inputs in memory (thesis lines 3763-3768, 4203-4205).
    EXPECT_GT(total["naive-mk"], total["naive-sk"]);
    EXPECT_GT(total["streaming-mk"], total["regeneration-mk"]);  // two path-state buffers for compaction
    EXPECT_GT(total["lvc-bpt-mk"], total["lvc-bpt-sk"]);
    EXPECT_GT(total["vcm-sk"], total["lvc-bpt-sk"]);  // + the photon grid
    EXPECT_EQ(rowsFrom(t, "").size(), 12u);
}

TEST(Experiment, Table43BptSpeedupsQuick) {
    const json j = runQuick("table-4.3");
    const json& t = tableOf(j, "table-4.3");
    EXPECT_EQ(columnsOf(t), kBptColumns);
    const std::vector<json> ours = rowsFrom(t, "raylab");
    ASSERT_EQ(ours.size(), 2u);  // smallvcm_2 and the average
    EXPECT_EQ(ours[0][0], "smallvcm_2");
    EXPECT_EQ(ours[1][0], "Average");
    EXPECT_DOUBLE_EQ(ours[0][2].get<double>(), 1.0);  // the baseline
    for (const json& row : ours)
        for (size_t c = 2; c < row.size(); ++c) EXPECT_TRUE(positive(row[c])) << row[0] << " " << c;
    expectThesisBptRows(t, 2);
    EXPECT_EQ(j["references"].size(), 1u);
    expectClaimHolds(j, "every BPT mapping reaches the baseline's target RMSE");
}

TEST(Experiment, TableA1TwoFrameSizesQuick) {
    const json j = runQuick("table-a.1");
    const json& t = tableOf(j, "table-a.1");
    EXPECT_EQ(columnsOf(t), kBptColumns);
    const std::vector<json> ours = rowsFrom(t, "raylab");
    ASSERT_EQ(ours.size(), 4u);  // per size: smallvcm_2 and the average
    for (const json& row : ours)
        for (size_t c = 2; c < row.size(); ++c) EXPECT_TRUE(positive(row[c])) << row[0] << " " << c;
    expectThesisBptRows(t, 4);
    EXPECT_EQ(j["references"].size(), 2u);  // one per frame size
}

TEST(Experiment, Table47VcmSkMkQuick) {
    const json j = runQuick("table-4.7");
    const json& t = tableOf(j, "table-4.7");
    EXPECT_EQ(columnsOf(t), (std::vector<std::string>{"scene", "source", "VCMsk", "VCMmk"}));
    const std::vector<json> ours = rowsFrom(t, "raylab"), thesis = rowsFrom(t, "thesis");
    ASSERT_EQ(ours.size(), 2u);
    for (const json& row : ours) EXPECT_TRUE(positive(row[3])) << row[0];
    ASSERT_EQ(thesis.size(), 14u);  // six scenes and the average on each GPU (lines 4781-4790)
    EXPECT_EQ(thesis[2][0], "LivingRoom");
    EXPECT_DOUBLE_EQ(thesis[13][3].get<double>(), 0.83);
}

TEST(Experiment, Figure410EveryAlgorithmQuick) {
    const json j = runQuick("figure-4.10");
    const std::vector<std::string> algos = {"pt", "lt", "bpt", "lvc-bpt", "ppm", "sppm", "pbpm", "vcm"};
    ASSERT_EQ(j["figures"].size(), 4u);  // the four SmallVCM boxes
    for (const json& f : j["figures"]) {
        EXPECT_TRUE(f["log_x"].get<bool>() && f["log_y"].get<bool>());
        ASSERT_EQ(f["series"].size(), algos.size());
        for (size_t a = 0; a < algos.size(); ++a) {
            const json& s = f["series"][a];
            EXPECT_EQ(s["label"], algos[a]);
            ASSERT_FALSE(s["y"].empty()) << f["id"] << " " << algos[a];
            for (const json& y : s["y"]) EXPECT_TRUE(positive(y)) << f["id"] << " " << algos[a];
        }
    }
    const json& t = tableOf(j, "figure-4.10-time-to-rmse");
    std::vector<std::string> cols = {"scene", "target"};
    cols.insert(cols.end(), algos.begin(), algos.end());
    EXPECT_EQ(columnsOf(t), cols);
    ASSERT_EQ(t["rows"].size(), 4u);
    for (const json& row : t["rows"]) {
        EXPECT_TRUE(positive(row[1]));
        for (size_t c : {2, 4, 6, 9}) EXPECT_TRUE(positive(row[c])) << row[0] << " " << cols[c];  // the target's own
    }
    EXPECT_EQ(j["images"].size(), 4u * (algos.size() + 1));  // each algorithm's render and the reference
    EXPECT_EQ(j["references"].size(), 4u);
    expectClaimHolds(j, "on the caustic scene (smallvcm:0) vcm reaches the target RMSE");
}
