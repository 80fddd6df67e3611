// RteConfig from and to JSON (nlohmann-json); keys are the field names.
#include "rte/rte_config.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>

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
            {"treeletQueues", rteTreeletQueuesName(c.treeletQueues)},
            {"rayBytes", c.rayBytes},
            {"resultBytes", c.resultBytes},
            {"rayStateBytes", c.rayStateBytes},
            {"ioBufferPackets", c.ioBufferPackets},
            {"clockGHz", c.clockGHz},
            {"watchdogCycles", c.watchdogCycles}};
}

// nlohmann's get<uint32_t>() wraps -2147483648 to 2 GiB: integers are range-checked against T first, and a
// fraction where an integer belongs is an error too.
template <class T>
void read(const json& j, const char* key, T& out, const std::string& where) {
    const std::string at = where + ": key \"" + key + "\": ";
    try {
        const json& v = j.at(key);
        if constexpr (std::is_same_v<T, bool>) {
            out = v.get<bool>();
        } else if constexpr (std::is_integral_v<T>) {
            if (!v.is_number_integer()) throw std::invalid_argument(at + "expected an integer, got " + v.dump());
            const bool negative = v.is_number_integer() && !v.is_number_unsigned() && v.get<int64_t>() < 0;
            if (negative ? v.get<int64_t>() < int64_t(std::numeric_limits<T>::min())
                         : v.get<uint64_t>() > uint64_t(std::numeric_limits<T>::max()))
                throw std::invalid_argument(at + v.dump() + " is out of range [" +
                                            std::to_string(std::numeric_limits<T>::min()) + ", " +
                                            std::to_string(std::numeric_limits<T>::max()) + "]");
            out = v.get<T>();
        } else if constexpr (std::is_floating_point_v<T>) {
            if (!v.is_number()) throw std::invalid_argument(at + "expected a number, got " + v.dump());
            out = v.get<T>();
            if (!std::isfinite(out)) throw std::invalid_argument(at + "must be finite");
        } else {
            out = v.get<T>();
        }
    } catch (const json::exception& e) {
        throw std::invalid_argument(at + e.what());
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

void loadRteConfig(const std::string& path, RteConfig& config) {
    RteConfig c = config;  // the caller's config changes only when the whole file is valid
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
        else if (key == "treeletQueues") {
            if (!value.is_string())
                throw std::invalid_argument(path + ": key \"treeletQueues\": expected \"rays\" or \"packets\", got " +
                                            value.dump());
            c.treeletQueues = parseRteTreeletQueues(value.get<std::string>(), path + ": key \"treeletQueues\"");
        }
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
    config = c;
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
    if (c.stackEntryBytes < 4) throw std::invalid_argument("stackEntryBytes must be >= 4 (a node address)");
    if (c.maxStackDepth == 0 || c.maxStackDepth > 47) throw std::invalid_argument("maxStackDepth must be in [1, 47]");
    if (c.treelets && c.treeletBytes == 0) throw std::invalid_argument("treeletBytes must be >= 1");
    if (c.ioBufferPackets == 0) throw std::invalid_argument("ioBufferPackets must be >= 1");
    if (!(c.clockGHz > 0.0)) throw std::invalid_argument("clockGHz must be > 0");
    if (c.watchdogCycles < 1000) throw std::invalid_argument("watchdogCycles must be >= 1000");
}

std::string rteConfigJson(const RteConfig& config) { return configJson(config).dump(2); }

const char* rteTreeletQueuesName(RteTreeletQueues q) { return q == RteTreeletQueues::Rays ? "rays" : "packets"; }
RteTreeletQueues parseRteTreeletQueues(const std::string& name, const std::string& where) {
    if (name == "rays") return RteTreeletQueues::Rays;
    if (name == "packets") return RteTreeletQueues::Packets;
    throw std::invalid_argument(where + ": \"" + name + "\" is not a treelet queue model (rays | packets)");
}

}  // namespace rl
