// The photon-mapping experiments' quick forms (docs/experiments.md): `raylab experiment NAME --quick` writes
// its folder, the tables have the thesis's rows and columns, every number raylab measured is finite, and the
// claims that hold on any machine hold.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "experiment_json.h"

namespace {

using nlohmann::json;
using namespace experiment_test;

const std::vector<std::string> kThesisRows = {"Average",
                                              "CoronaRoom (thesis)",
                                              "CoronaWatch (thesis)",
                                              "LivingRoom (thesis)",
                                              "BiolitFull (thesis)",
                                              "CrytekSponza (thesis)",
                                              "GrandCentral (thesis)"};

std::vector<std::string> withScenes(std::vector<std::string> scenes) {
    scenes.insert(scenes.end(), kThesisRows.begin(), kThesisRows.end());
    return scenes;
}

TEST(Experiment, Table44WhileQueryQuick) {
    const json j = runQuick("table-4.4");
    const json& t = tableOf(j, "table-4.4");
    EXPECT_EQ(columnsOf(t), (std::vector<std::string>{"scene", "PPM", "SPPM", "PBPM", "thesis GTX 580 PPM",
                                                      "thesis 580 SPPM", "thesis 580 PBPM", "thesis GTX 680 PPM",
                                                      "thesis 680 SPPM", "thesis 680 PBPM"}));
    EXPECT_EQ(rowLabels(t), withScenes({"smallvcm:0", "smallvcm:1"}));
    expectRaylabCellsFinite(t, 1, 4);
    // The thesis's average row, typed from lines 4619-4626.
    EXPECT_DOUBLE_EQ(t["rows"][2][4].get<double>(), 1.09);
    EXPECT_TRUE(claimHolds(j, "WhileQuery visits the photons NaiveQuery visits"));
}

TEST(Experiment, Table45SearchStructuresQuick) {
    const json j = runQuick("table-4.5");
    const json& t = tableOf(j, "table-4.5");
    EXPECT_EQ(columnsOf(t),
              (std::vector<std::string>{"scene", "Full", "Stoch.", "kD", "thesis GTX 580 Full", "thesis 580 Stoch.",
                                        "thesis 580 kD", "thesis GTX 680 Full", "thesis 680 Stoch.", "thesis 680 kD"}));
    EXPECT_EQ(rowLabels(t), withScenes({"smallvcm:1"}));
    expectRaylabCellsFinite(t, 1, 4);
    EXPECT_DOUBLE_EQ(t["rows"][0][1].get<double>(), 1.0);  // the baseline
    const json& m = tableOf(j, "table-4.5-memory");
    expectRaylabCellsFinite(m, 1, 7);
    EXPECT_EQ(j["references"].size(), 1u);
    EXPECT_GT(j["references"][0]["noise_floor_rmse"].get<double>(), 0.0);
}

TEST(Experiment, Table46PassTimesQuick) {
    const json j = runQuick("table-4.6");
    const json& t = tableOf(j, "table-4.6");
    EXPECT_EQ(columnsOf(t).size(), 11u);
    const std::vector<std::string> labels = rowLabels(t);
    ASSERT_EQ(labels.size(), 8u);
    EXPECT_EQ(labels[2], "CoronaRoom (thesis GTX 580)");
    expectRaylabCellsFinite(t, 1, 11);
    // The build-time comparison is a timing on a shared machine: recorded as a claim, asserted only to exist
    // (a benchmark, not a test; the full form's medians are where it is judged).
    bool found = false;
    for (const json& c : j["claims"])
        if (c["text"].get<std::string>().rfind("Building the kD-tree takes longer", 0) == 0)
            found = c["holds"].is_boolean();
    EXPECT_TRUE(found) << "no kD-tree build claim";
}

TEST(Experiment, Figure48StochasticGridBiasQuick) {
    const json j = runQuick("figure-4.8");
    ASSERT_EQ(j["figures"].size(), 1u);
    const json& series = j["figures"][0]["series"];
    ASSERT_EQ(series.size(), 2u);
    for (const json& s : series) {
        EXPECT_EQ(s["x"].size(), 8u);
        for (const json& y : s["y"]) EXPECT_TRUE(y.is_number() && std::isfinite(y.get<double>()));
    }
    EXPECT_EQ(j["images"].size(), 3u);
    EXPECT_TRUE(claimHolds(j, "The original stochastic hash grid is biased"));
    EXPECT_TRUE(claimHolds(j, "The rectified stochastic hash grid is unbiased"));
}

}  // namespace
