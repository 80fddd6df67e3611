// Tables 3.1-3.3 statistics (rte_report.h). Bandwidths are bytes over simulated
// time at config.clockGHz; L1 bandwidth is what the units read from their L1s,
// L2 bandwidth what the L2 delivered to each L1, ray bandwidth the IO unit's
// traffic, memory bandwidth everything main memory moved (thesis Table 3.1 caption).
#include "rte/rte_report.h"

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

namespace rl {
namespace {

double mergedRate(const RteCacheStats& c) { return c.accesses ? double(c.mergedMisses) / double(c.accesses) : 0.0; }

std::string fmt(const char* f, double a) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, a);
    return buf;
}
std::string pair(const char* f, double vertices, double nodes) { return fmt(f, vertices) + "/" + fmt(f, nodes); }

}  // namespace

nlohmann::json rteStatsJson(const RteStats& s, const RteConfig& c) {
    const double ghz = c.clockGHz;
    nlohmann::json j;
    j["rays"] = s.rays;
    j["packets"] = s.packets;
    j["cycles"] = s.cycles;
    j["seconds_simulated"] = s.seconds(ghz);
    j["mrays_per_s"] = s.mraysPerSecond(ghz);
    j["l1_node_hit_rate"] = s.nodeL1.hitRate();
    j["l1_vertex_hit_rate"] = s.vertexL1.hitRate();
    j["l1_node_merged_miss_rate"] = mergedRate(s.nodeL1);
    j["l1_vertex_merged_miss_rate"] = mergedRate(s.vertexL1);
    j["l2_node_hit_rate"] = s.nodeL2.hitRate();
    j["l2_vertex_hit_rate"] = s.vertexL2.hitRate();
    j["l2_node_merged_miss_rate"] = mergedRate(s.nodeL2);
    j["l2_vertex_merged_miss_rate"] = mergedRate(s.vertexL2);
    j["l1_node_bandwidth_gbps"] = s.gbps(s.nodeL1.bytesServed, ghz);
    j["l1_vertex_bandwidth_gbps"] = s.gbps(s.vertexL1.bytesServed, ghz);
    j["l1_bandwidth_gbps"] = s.gbps(s.nodeL1.bytesServed + s.vertexL1.bytesServed, ghz);
    j["l2_node_bandwidth_gbps"] = s.gbps(s.nodeL2.bytesServed, ghz);
    j["l2_vertex_bandwidth_gbps"] = s.gbps(s.vertexL2.bytesServed, ghz);
    j["l2_bandwidth_gbps"] = s.gbps(s.nodeL2.bytesServed + s.vertexL2.bytesServed, ghz);
    j["ray_bandwidth_gbps"] = s.gbps(s.rayBytes, ghz);
    j["mem_bandwidth_gbps"] = s.gbps(s.memoryBytes, ghz);
    j["ray_latency_cycles"] = s.averageLatency();
    j["queue_switches"] = s.queueSwitches;
    j["avg_queue_size"] = s.averageQueueSize();
    j["treelet_crossings"] = s.treeletCrossings;
    j["treelet_queues"] = rteTreeletQueuesName(c.treeletQueues);
    j["rays_queued"] = s.raysQueued;
    j["packets_reformed"] = s.packetsReformed;
    j["stack_spill_bytes"] = s.stackSpillBytes;
    j["max_stack_depth"] = s.maxStackDepth;
    j["ray_bytes"] = s.rayBytes;
    j["memory_bytes"] = s.memoryBytes;
    j["traversal_steps"] = s.traversalSteps;
    j["geometry_ops"] = s.geometryOps;
    j["instance_transforms"] = s.instanceTransforms;
    j["traversal_idle_cycles"] = s.traversalIdleCycles;
    j["geometry_idle_cycles"] = s.geometryIdleCycles;
    auto cache = [](const RteCacheStats& x) {
        return nlohmann::json{{"accesses", x.accesses},          {"hits", x.hits},
                              {"merged_misses", x.mergedMisses}, {"misses", x.misses},
                              {"bytes_served", x.bytesServed},   {"bytes_fetched", x.bytesFetched}};
    };
    j["caches"] = {{"l1_node", cache(s.nodeL1)},
                   {"l1_vertex", cache(s.vertexL1)},
                   {"l2_node", cache(s.nodeL2)},
                   {"l2_vertex", cache(s.vertexL2)}};
    return j;
}

std::string rteStatsTable(const RteStats& s, const RteConfig& c,
                          const std::vector<std::pair<std::string, std::string>>& extraRows) {
    const double ghz = c.clockGHz;
    auto gb = [&](uint64_t bytes) { return s.gbps(bytes, ghz); };
    std::vector<std::pair<std::string, std::string>> rows = {
        {"L1 hit rate [%] (vertices/nodes)", pair("%.1f", 100 * s.vertexL1.hitRate(), 100 * s.nodeL1.hitRate())},
        {"L1 merged misses [%] (vertices/nodes)",
         pair("%.1f", 100 * mergedRate(s.vertexL1), 100 * mergedRate(s.nodeL1))},
        {"L1 bandwidth [GB/s] (vertices/nodes)", pair("%.2f", gb(s.vertexL1.bytesServed), gb(s.nodeL1.bytesServed))},
    };
    if (c.l2) {
        rows.push_back(
            {"L2 hit rate [%] (vertices/nodes)", pair("%.1f", 100 * s.vertexL2.hitRate(), 100 * s.nodeL2.hitRate())});
        rows.push_back({"L2 merged misses [%] (vertices/nodes)",
                        pair("%.1f", 100 * mergedRate(s.vertexL2), 100 * mergedRate(s.nodeL2))});
        rows.push_back({"L2 bandwidth [GB/s] (vertices/nodes)",
                        pair("%.2f", gb(s.vertexL2.bytesServed), gb(s.nodeL2.bytesServed))});
    } else {
        rows.push_back({"L2 hit rate [%] (vertices/nodes)", "-"});
        rows.push_back({"L2 bandwidth [GB/s] (vertices/nodes)", "-"});
    }
    rows.push_back({"Ray bandwidth [GB/s]", fmt("%.3f", gb(s.rayBytes))});
    rows.push_back({"Mem bandwidth [GB/s]", fmt("%.2f", gb(s.memoryBytes))});
    rows.push_back({"Latency [cycles]", fmt("%.0f", s.averageLatency())});
    rows.push_back({"Queue switches", c.treelets ? std::to_string(s.queueSwitches) : "-"});
    rows.push_back({"Avg. queue size", c.treelets ? fmt("%.1f", s.averageQueueSize()) : "-"});
    rows.push_back({"Treelet crossings (rays queued / packets re-formed)",
                    c.treelets ? std::to_string(s.treeletCrossings) + " (" + std::to_string(s.raysQueued) + " / " +
                                     std::to_string(s.packetsReformed) + ")"
                               : "-"});
    rows.push_back({"Throughput [MRays/s]", fmt("%.2f", s.mraysPerSecond(ghz))});
    rows.push_back({"Rays", std::to_string(s.rays)});
    rows.push_back({"Cycles", std::to_string(s.cycles)});
    rows.push_back({"Stack spill [bytes]", std::to_string(s.stackSpillBytes)});
    rows.push_back({"Instance transforms (packets)", std::to_string(s.instanceTransforms)});
    rows.insert(rows.end(), extraRows.begin(), extraRows.end());
    size_t width = 0;
    for (auto& r : rows) width = std::max(width, r.first.size());
    std::string out;
    for (auto& r : rows) out += "  " + r.first + std::string(width + 2 - r.first.size(), ' ') + r.second + "\n";
    out +=
        "  hit rate = hits / line accesses; a merged miss (its line already being fetched) is neither a hit\n"
        "  nor a new fetch. Bandwidths at " +
        fmt("%.1f", ghz) + " GHz.\n";
    return out;
}

}  // namespace rl
