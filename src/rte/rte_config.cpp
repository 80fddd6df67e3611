// RteConfig from and to JSON (nlohmann-json); keys are the field names.
#include "rte/rte_config.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rl {
namespace {

using nlohmann::json;

json cacheJson(const RteCacheConfig& c) {
    return {{"sizeBytes", c.sizeBytes}, {"ways", c.ways}, {"lineBytes", c.lineBytes}};
}

json configJson(const RteConfig& c) {
    return {{"threads", c.threads},
            {"traversalLatency", c.traversalLatency},
            {"geometryLatency", c.geometryLatency},
            {"nodeCache", cacheJson(c.nodeCache)},
            {"vertexCache", cacheJson(c.vertexCache)},
            {"l2", c.l2},
            {"l2Cache", cacheJson(c.l2Cache)},
            {"l2Latency", c.l2Latency},
            {"memoryLatency", c.memoryLatency},
            {"memoryBytesPerCycle", c.memoryBytesPerCycle},
            {"stackEntryBytes", c.stackEntryBytes},
            {"maxStackDepth", c.maxStackDepth},
            {"stackMemoryBytes", c.stackMemoryBytes},
            {"treelets", c.treelets},
            {"treeletBytes", c.treeletBytes},
            {"rayBytes", c.rayBytes},
            {"resultBytes", c.resultBytes},
            {"rayStateBytes", c.rayStateBytes},
            {"ioBufferPackets", c.ioBufferPackets},
            {"clockGHz", c.clockGHz},
            {"watchdogCycles", c.watchdogCycles}};
}

template <class T>
void read(const json& j, const char* key, T& out, const std::string& where) {
    try {
        out = j.at(key).get<T>();
    } catch (const json::exception& e) {
        throw std::invalid_argument(where + ": key \"" + key + "\": " + e.what());
    }
}

void readCache(const json& j, RteCacheConfig& c, const std::string& where) {
    if (!j.is_object()) throw std::invalid_argument(where + ": expected an object");
    for (const auto& [key, value] : j.items()) {
        if (key == "sizeBytes")
            read(j, "sizeBytes", c.sizeBytes, where);
        else if (key == "ways")
            read(j, "ways", c.ways, where);
        else if (key == "lineBytes")
            read(j, "lineBytes", c.lineBytes, where);
        else
            throw std::invalid_argument(where + ": unknown key \"" + key + "\" (sizeBytes, ways, lineBytes)");
    }
}

bool isPow2(uint32_t x) { return x != 0 && (x & (x - 1)) == 0; }

void checkCache(const RteCacheConfig& c, const char* name) {
    std::string n = name;
    if (!isPow2(c.lineBytes) || c.lineBytes < 4)
        throw std::invalid_argument(n + ".lineBytes must be a power of two >= 4");
    if (c.ways == 0) throw std::invalid_argument(n + ".ways must be >= 1");
    if (c.sizeBytes % (c.ways * c.lineBytes) != 0 || !isPow2(c.sizeBytes / (c.ways * c.lineBytes)))
        throw std::invalid_argument(n + ": sizeBytes / (ways * lineBytes) must be a power of two (the set count)");
}

}  // namespace

void loadRteConfig(const std::string& path, RteConfig& c) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument("cannot open RTE config " + path);
    json j;
    try {
        j = json::parse(in);
    } catch (const json::parse_error& e) {
        throw std::invalid_argument(path + ": " + e.what());
    }
    if (!j.is_object()) throw std::invalid_argument(path + ": expected a JSON object");
    for (const auto& [key, value] : j.items()) {
        const std::string where = path;
        if (key == "nodeCache")
            readCache(value, c.nodeCache, path + ": nodeCache");
        else if (key == "vertexCache")
            readCache(value, c.vertexCache, path + ": vertexCache");
        else if (key == "l2Cache")
            readCache(value, c.l2Cache, path + ": l2Cache");
// clang-format off
#define RL_FIELD(f) else if (key == #f) read(j, #f, c.f, where);
        RL_FIELD(threads)
        RL_FIELD(traversalLatency)
        RL_FIELD(geometryLatency)
        RL_FIELD(l2)
        RL_FIELD(l2Latency)
        RL_FIELD(memoryLatency)
        RL_FIELD(memoryBytesPerCycle)
        RL_FIELD(stackEntryBytes)
        RL_FIELD(maxStackDepth)
        RL_FIELD(stackMemoryBytes)
        RL_FIELD(treelets)
        RL_FIELD(treeletBytes)
        RL_FIELD(rayBytes)
        RL_FIELD(resultBytes)
        RL_FIELD(rayStateBytes)
        RL_FIELD(ioBufferPackets)
        RL_FIELD(clockGHz)
        RL_FIELD(watchdogCycles)
#undef RL_FIELD
        else throw std::invalid_argument(path + ": unknown key \"" + key + "\"");
        // clang-format on
    }
    try {
        validateRteConfig(c);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(path + ": " + e.what());
    }
}

void validateRteConfig(const RteConfig& c) {
    if (c.threads == 0 || c.threads > 4096) throw std::invalid_argument("threads must be in [1, 4096]");
    if (c.traversalLatency == 0 || c.geometryLatency == 0) throw std::invalid_argument("unit latencies must be >= 1");
    if (c.memoryLatency == 0) throw std::invalid_argument("memoryLatency must be >= 1");
    if (c.l2 && c.l2Latency == 0) throw std::invalid_argument("l2Latency must be >= 1");
    checkCache(c.nodeCache, "nodeCache");
    checkCache(c.vertexCache, "vertexCache");
    if (c.l2) {
        checkCache(c.l2Cache, "l2Cache");
        if (c.l2Cache.lineBytes < c.nodeCache.lineBytes || c.l2Cache.lineBytes < c.vertexCache.lineBytes)
            throw std::invalid_argument("l2Cache.lineBytes must be at least the L1 line size");
    }
    if (c.memoryBytesPerCycle < 0.0) throw std::invalid_argument("memoryBytesPerCycle must be >= 0");
    if (c.stackEntryBytes == 0) throw std::invalid_argument("stackEntryBytes must be >= 1");
    if (c.maxStackDepth == 0 || c.maxStackDepth > 47) throw std::invalid_argument("maxStackDepth must be in [1, 47]");
    if (c.treelets && c.treeletBytes == 0) throw std::invalid_argument("treeletBytes must be >= 1");
    if (c.ioBufferPackets == 0) throw std::invalid_argument("ioBufferPackets must be >= 1");
    if (!(c.clockGHz > 0.0)) throw std::invalid_argument("clockGHz must be > 0");
    if (c.watchdogCycles < 1000) throw std::invalid_argument("watchdogCycles must be >= 1000");
}

std::string rteConfigJson(const RteConfig& config) { return configJson(config).dump(2); }

}  // namespace rl
