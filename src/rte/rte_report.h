// The statistics of thesis Tables 3.1-3.3 from a run's RteStats: as JSON keys
// (`raylab rte --json`, docs/rte.md) and as the table `raylab rte` prints.
// Hit rate = hits / line accesses (a fraction in JSON, percent in the table);
// a merged miss finds its line already being fetched and is reported on its own.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "rte/rte_unit.h"

namespace rl {

nlohmann::json rteStatsJson(const RteStats& stats, const RteConfig& config);
// `extraRows`: further (label, value) rows appended to the table (validation, simulator speed).
std::string rteStatsTable(const RteStats& stats, const RteConfig& config,
                          const std::vector<std::pair<std::string, std::string>>& extraRows = {});

}  // namespace rl
