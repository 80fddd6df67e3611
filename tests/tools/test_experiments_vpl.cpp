// The many-light experiment's quick form (docs/experiments.md): Table 5.1's rows, raylab's column beside the
// thesis's four scenes, finite counts and times, and the stage times within the total.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "experiment_json.h"

namespace {

using nlohmann::json;
using namespace experiment_test;

TEST(Experiment, Table51VplStagesQuick) {
    const json j = runQuick("table-5.1");
    const json& t = tableOf(j, "table-5.1");
    EXPECT_EQ(columnsOf(t), (std::vector<std::string>{"", "cornell-glossy", "thesis Kitchen 1", "thesis Tableau",
                                                      "thesis Disney", "thesis Kitchen 2"}));
    EXPECT_EQ(rowLabels(t),
              (std::vector<std::string>{"# global lights", "# vis. clusters", "# local lights", "Row render [s]",
                                        "Vis. clustering [s]", "Global render [s]", "Local render [s]", "Total [s]"}));
    for (const json& row : t["rows"]) {
        ASSERT_TRUE(row[1].is_number()) << row[0];
        EXPECT_TRUE(std::isfinite(row[1].get<double>()) && row[1].get<double>() >= 0) << row[0];
    }
    EXPECT_GT(t["rows"][0][1].get<double>(), 0);  // global lights
    EXPECT_GT(t["rows"][7][1].get<double>(), 0);  // total time
    EXPECT_EQ(t["rows"][7][2], "327.8");          // the thesis's Kitchen 1 total (line 5703)
    EXPECT_TRUE(claimHolds(j, "The stage times add up to no more than the total"));
    EXPECT_EQ(j["images"].size(), 1u);
}

}  // namespace
