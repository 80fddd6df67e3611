// Checks of an experiment folder for the tests of `raylab experiment NAME --quick` (test_experiments_*.cpp):
// the run, the files experiment.json names, its tables, rows and claims.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_raylab.h"

namespace experiment_test {

using nlohmann::json;
namespace fs = std::filesystem;

// Runs the quick form into a fresh folder and returns its experiment.json, after checking that every file it
// names exists. The folder (and the references cached beside it) is removed unless a check failed.
inline json runQuick(const std::string& name) {
    const fs::path dir = processTempDir("experiment") / name;
    fs::remove_all(dir);
    const RunResult r = runRaylab("experiment " + name + " --quick --threads 2 --out " + dir.string());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    std::ifstream f(dir / "experiment.json");
    EXPECT_TRUE(f.good()) << r.output;
    if (!f.good()) return json::object();
    json j = json::parse(f);
    EXPECT_EQ(j["schema"], 1);
    EXPECT_EQ(j["name"], name);
    EXPECT_TRUE(j["quick"].get<bool>());
    EXPECT_EQ(j["device"], "cpu");
    const json& p = j["provenance"];
    EXPECT_FALSE(p["commit"].get<std::string>().empty());
    EXPECT_GT(p["machine"]["cores"].get<int>(), 0);
    EXPECT_GT(p["wall_seconds"].get<double>(), 0.0);
    EXPECT_NE(p["command"].get<std::string>().find("experiment " + name), std::string::npos);
    for (const json& t : j["tables"]) {
        EXPECT_TRUE(fs::exists(dir / t["csv"].get<std::string>())) << t["csv"];
        EXPECT_TRUE(fs::exists(dir / t["markdown"].get<std::string>())) << t["markdown"];
        for (const json& row : t["rows"]) EXPECT_EQ(row.size(), t["columns"].size()) << t["id"];
    }
    for (const json& fig : j["figures"]) {
        EXPECT_TRUE(fs::exists(dir / fig["csv"].get<std::string>())) << fig["csv"];
        EXPECT_TRUE(fs::exists(dir / fig["svg"].get<std::string>())) << fig["svg"];
    }
    for (const json& im : j["images"]) {
        EXPECT_TRUE(fs::exists(dir / im["png"].get<std::string>())) << im["png"];
        EXPECT_TRUE(fs::exists(dir / im["exr"].get<std::string>())) << im["exr"];
    }
    for (const json& ref : j["references"]) {
        EXPECT_TRUE(fs::exists(dir / ref["exr"].get<std::string>())) << ref["exr"];
        EXPECT_TRUE(fs::exists(dir / ref["variance_exr"].get<std::string>())) << ref["variance_exr"];
        EXPECT_GT(ref["noise_floor_rmse"].get<double>(), 0.0);  // K independent batches never agree exactly
    }
    if (!::testing::Test::HasFailure()) fs::remove_all(dir.parent_path());  // kept for a look when something failed
    return j;
}

inline const json& tableOf(const json& j, const std::string& id) {
    for (const json& t : j["tables"])
        if (t["id"] == id) return t;
    static const json none = {{"columns", json::array()}, {"rows", json::array()}};
    ADD_FAILURE() << "no table " << id;
    return none;
}

inline std::vector<std::string> columnsOf(const json& t) { return t.value("columns", std::vector<std::string>{}); }

// The first cells of the rows.
inline std::vector<std::string> rowLabels(const json& t) {
    std::vector<std::string> l;
    for (const json& row : t.value("rows", json::array())) l.push_back(row[0].get<std::string>());
    return l;
}

// Cells [first, last) of the rows whose label does not name a thesis scene are finite numbers.
inline void expectRaylabCellsFinite(const json& t, size_t first, size_t last) {
    for (const json& row : t.value("rows", json::array())) {
        const std::string label = row[0].get<std::string>();
        if (label.find("thesis") != std::string::npos) continue;
        for (size_t c = first; c < last && c < row.size(); ++c)
            EXPECT_TRUE(row[c].is_number() && std::isfinite(row[c].get<double>())) << label << " column " << c;
    }
}

inline bool claimHolds(const json& j, const std::string& prefix) {
    for (const json& c : j["claims"])
        if (c["text"].get<std::string>().rfind(prefix, 0) == 0) return c["holds"].get<bool>();
    ADD_FAILURE() << "no claim starting '" << prefix << "'";
    return false;
}

}  // namespace experiment_test
