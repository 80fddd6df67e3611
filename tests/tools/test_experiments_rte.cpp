// The RTE experiments' quick forms (docs/experiments.md): Tables 3.1-3.3 with the thesis's rows and columns,
// raylab's throughputs finite and positive, every ray validated against Embree, and the thesis's claims that
// the simulator (deterministic for a seed) reproduces at the quick size.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "experiment_json.h"

namespace {

using nlohmann::json;
using namespace experiment_test;

const std::vector<std::string> kColumns = {"Sibenik L2 off",
                                           "Sibenik L2 on",
                                           "thesis Conference L2 off",
                                           "thesis Conference L2 on",
                                           "thesis Fairy forest L2 off",
                                           "thesis Fairy forest L2 on",
                                           "thesis Kitchen L2 off",
                                           "thesis Kitchen L2 on"};

std::vector<std::string> columns(std::vector<std::string> first) {
    first.insert(first.end(), kColumns.begin(), kColumns.end());
    return first;
}

// Per shader the row labels of thesis Table 3.1 (3.2 adds the two queue rows before the throughput).
std::vector<std::string> metricLabels(const json& t, const std::string& shader) {
    std::vector<std::string> l;
    for (const json& row : t["rows"])
        if (row[0] == shader) l.push_back(row[1].get<std::string>());
    return l;
}

void expectThroughputsPositive(const json& t, size_t labelColumn) {
    int seen = 0;
    for (const json& row : t["rows"]) {
        const std::string label = row[labelColumn].get<std::string>();
        if (label.find("MRays/s") == std::string::npos) continue;
        for (size_t c = labelColumn + 1; c < labelColumn + 3; ++c) {
            EXPECT_TRUE(row[c].is_number() && std::isfinite(row[c].get<double>()) && row[c].get<double>() > 0)
                << label << " column " << c;
            ++seen;
        }
    }
    EXPECT_GT(seen, 0);
}

void expectShaderTable(const std::string& name, bool treelets) {
    const json j = runQuick(name);
    const json& t = tableOf(j, name);
    EXPECT_EQ(columnsOf(t), columns({"shader", "row"}));
    std::vector<std::string> labels = {"L1 hit rate [%]",     "L1 bandwidth [GB/s]",  "L2 hit rate [%]",
                                       "L2 bandwidth [GB/s]", "Ray bandwidth [GB/s]", "Mem bandwidth [GB/s]",
                                       "Latency [cycles]"};
    if (treelets) labels.insert(labels.end(), {"Queue switches [-]", "Avg. queue size [-]"});
    labels.push_back("Throughput [MRays/s]");
    EXPECT_EQ(metricLabels(t, "continuation"), labels);
    EXPECT_EQ(metricLabels(t, "tail"), labels);
    expectThroughputsPositive(t, 1);
    EXPECT_TRUE(claimHolds(j, "Every ray the unit traced agrees with Embree"));
    EXPECT_TRUE(claimHolds(j, "The L2 cache raises the throughput"));
}

TEST(Experiment, Table31RteQuick) { expectShaderTable("table-3.1", false); }

TEST(Experiment, Table32RteTreeletsQuick) { expectShaderTable("table-3.2", true); }

TEST(Experiment, Table33RteAccelsQuick) {
    const json j = runQuick("table-3.3");
    const json& t = tableOf(j, "table-3.3");
    EXPECT_EQ(columnsOf(t), columns({"row"}));
    EXPECT_EQ(rowLabels(t), (std::vector<std::string>{"B-KD tree [MRays/s]", "B-KD tree (from BVH) [MRays/s]",
                                                      "Node BVH [MRays/s]", "Child BVH [MRays/s]"}));
    expectThroughputsPositive(t, 0);
    EXPECT_EQ(t["rows"][3][5], "65.0");  // the thesis's Fairy forest, Child BVH, L2 off (line 2899)
    EXPECT_TRUE(claimHolds(j, "Every ray the unit traced agrees with Embree"));
}

}  // namespace
