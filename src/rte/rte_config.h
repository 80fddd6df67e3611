// Parameters of the simulated ray traversal engine (thesis 3.1.1, Figure 3.1).
// The defaults are the thesis's values; every field can be set from a JSON
// file (`--config rte.json`, keys as the field names) and from the CLI.
#pragma once

#include <cstdint>
#include <string>

namespace rl {

struct RteCacheConfig {
    uint32_t sizeBytes = 32 * 1024;
    uint32_t ways = 4;
    uint32_t lineBytes = 16;  // one fetch of the bus below: 128 bit without L2 (thesis line 2540)
};

// What waits in a treelet's queue (thesis 3.2.2, line 2628): single rays, each with its own
// traversal stack, re-formed into packets of one entry node when the treelet is scheduled
// (the thesis's "it is put into the corresponding treelet's input queue"); or whole 4-ray
// packets parked with their shared stack (raylab's first model, kept for comparison).
enum class RteTreeletQueues : uint8_t { Rays, Packets };

struct RteConfig {
    // Fine-grained multithreading: up to 64 threads of 4 rays, switched at no cost (line 2462).
    uint32_t threads = 64;
    // Pipelined units: one thread enters per cycle, its result leaves `latency` cycles later.
    uint32_t traversalLatency = 14, geometryLatency = 36;  // line 2560
    RteCacheConfig nodeCache{}, vertexCache{};             // the two read-only L1s
    bool l2 = false;                                       // optional 1 MB L2 shared by both L1s
    RteCacheConfig l2Cache{1024 * 1024, 4, 64};            // 512-bit fetches from memory
    uint32_t l2Latency = 100;                              // an L2 miss pays l2Latency + memoryLatency
    uint32_t memoryLatency = 600;
    double memoryBytesPerCycle = 0.0;  // 0: unlimited (bytes are counted either way)
    // Traversal stack: entries of node address + near/far of 4 rays (line 2501).
    uint32_t stackEntryBytes = 36, maxStackDepth = 32;
    // On-chip stack memory shared by all threads; what does not fit spills to memory.
    uint32_t stackMemoryBytes = 32 * 1024;
    // Treelets (thesis 3.2.2) of this many node bytes, with the lazy scheduler.
    bool treelets = false;
    uint32_t treeletBytes = 32 * 1024;
    RteTreeletQueues treeletQueues = RteTreeletQueues::Rays;
    // Ray traffic through the IO unit: a ray (origin, direction, tmin, tmax) in, a result out,
    // the ray state buffer entry (closest t, triangle id, barycentrics) when a packet is parked.
    uint32_t rayBytes = 32, resultBytes = 16, rayStateBytes = 16;
    // The IO unit reads packets of the active queue ahead into an on-chip buffer, so a
    // thread that frees up starts at once instead of waiting a memory latency (not in
    // the thesis, which leaves the IO unit unspecified; 64 = one packet per thread).
    uint32_t ioBufferPackets = 64;
    double clockGHz = 2.0;
    // Cycles without any unit making progress while rays are pending: reported as a deadlock.
    uint64_t watchdogCycles = 10'000'000;

    uint32_t onChipStackEntriesPerThread() const { return stackMemoryBytes / stackEntryBytes / threads; }
    // One ray's share of a stack entry: the node address and its near/far (4 + 4 + 4 bytes of 36).
    uint32_t rayStackEntryBytes() const { return 4 + (stackEntryBytes - 4) / kRaysPerEntry; }
    static constexpr uint32_t kRaysPerEntry = 4;
};

// Reads the fields present in a JSON object file over `config` (unknown keys are errors); on any error
// `config` is left as it was.
void loadRteConfig(const std::string& path, RteConfig& config);
// Checks ranges (powers of two for cache geometry, non-zero latencies, ...); throws std::invalid_argument.
void validateRteConfig(const RteConfig& config);
std::string rteConfigJson(const RteConfig& config);
const char* rteTreeletQueuesName(RteTreeletQueues q);  // "rays" | "packets"
// "rays" | "packets"; throws std::invalid_argument naming `where` otherwise.
RteTreeletQueues parseRteTreeletQueues(const std::string& name, const std::string& where);

}  // namespace rl
