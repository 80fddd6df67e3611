// The SIMT statistics of a mapping as JSON, the same for `raylab render
// --stats` and `raylab render --stats` (header-only: nlohmann_json is linked by the commands).
#pragma once

#include <nlohmann/json.hpp>

#include "render/mapping/mapping.h"

namespace rl {

// Adds mapping, paths_per_frame, pool_size, frames, memory_bytes, memory, paths_in_flight_per_step
// and the list `kernels` (name, launches, lane_utilization, bytes_loaded, bytes_stored, ...) to j.
inline void addMappingStatsJson(const MappingStats& m, nlohmann::json& j) {
    j["mapping"] = m.mapping;
    j["mapping_kernels"] = m.kernelCount;
    j["paths_per_frame"] = m.pathsPerFrame;
    j["pool_size"] = m.poolSize;
    j["frames"] = m.frames;
    j["memory_bytes"] = m.memoryBytes;
    nlohmann::json mem = nlohmann::json::object();
    for (const auto& a : m.memory) mem[a.first] = a.second;
    j["memory"] = mem;
    j["paths_in_flight_per_step"] = m.liveAfterStep;
    nlohmann::json ks = nlohmann::json::array();
    const double frames = m.frames ? double(m.frames) : 1.0;
    for (const KernelStats& k : m.kernels) {
        nlohmann::json util = nlohmann::json::array(), active = nlohmann::json::array();
        for (const LaunchRecord& r : k.perStep) {
            util.push_back(KernelStats::utilization(r));
            active.push_back(double(r.activeLanes) / frames);
        }
        ks.push_back({{"name", k.name},
                      {"launches", k.launches},
                      {"lane_utilization", KernelStats::utilization(k.total)},
                      {"occupancy", KernelStats::occupancy(k.total)},
                      {"active_lanes", k.total.activeLanes},
                      {"executed_warps", k.total.activeWarps},
                      {"launched_lanes", k.total.launchedLanes},
                      {"bytes_loaded", k.total.bytesLoaded},
                      {"bytes_stored", k.total.bytesStored},
                      {"bytes_loaded_per_frame", k.total.bytesLoaded / frames},
                      {"bytes_stored_per_frame", k.total.bytesStored / frames},
                      {"rays", k.total.rays},
                      {"shadow_rays", k.total.shadowRays},
                      {"lane_utilization_per_step", util},
                      {"active_lanes_per_step", active}});
    }
    j["kernels"] = ks;
    if (!m.connectionStages.empty()) {  // streaming-bpt: when each connection stage began
        nlohmann::json stages = nlohmann::json::array();
        for (const auto& [finished, draining] : m.connectionStages)
            stages.push_back({{"finished_fraction", finished}, {"draining", draining}});
        j["connection_stages"] = stages;
    }
}

}  // namespace rl
