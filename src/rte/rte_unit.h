// The cycle-level model of the ray traversal engine (thesis 3.1, Figure 3.1):
// an IO unit with ray input/output queues in main memory, 64 hardware threads
// of 4 rays, a pipelined traversal unit and geometry unit, each behind a
// read-only L1 (node cache, vertex cache), an optional shared L2, main memory,
// per-thread traversal stacks with spilling, and treelet ray queues with the
// lazy scheduler. The functional result of every ray is computed from the
// byte image (rte_accel.h), so what the caches see is what the traversal reads.
//
// Driving it (the thesis's simulator loop, line 2573):
//     RteUnit unit(accel, config);
//     unit.submit(ray, tag);                  // primary rays into the input queue
//     while (unit.busy()) {
//         unit.advance();                     // to the next cycle that writes a result
//         for (const RteResult& r : unit.results()) ... unit.submit(newRay, tag, RteQueueEnd::Front);
//         unit.clearResults();
//     }
// tick() advances exactly one cycle; advance() skips cycles in which no
// component can act, with results identical to ticking each one.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "accel/ray.h"
#include "rte/rte_config.h"

// This header is C++17-clean on purpose: the SystemC wrapper's translation
// unit must be compiled with -std=c++17 (SystemC 2.3.4's ABI check).
namespace rl {

struct RteAccel;  // rte/rte_accel.h

constexpr uint32_t kRteRaysPerThread = 4;

// Thrown by the watchdog: rays are pending but no component has acted for config.watchdogCycles.
struct RteDeadlock : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Main memory as the unit sees it: a request issued at `cycle` completes at the
// returned cycle. The default model is latency + optional bandwidth queueing;
// the SystemC wrapper (rte/systemc/rte_module.h) routes requests through a TLM-2.0 socket instead.
struct RteMemoryRequest {
    uint64_t addr = 0;
    uint32_t bytes = 0;
    bool write = false;
    enum class Source : uint8_t { NodeCache, VertexCache, L2, Rays, Stack } source = Source::Rays;
};
class RteMemory {
 public:
    virtual ~RteMemory() = default;
    virtual uint64_t access(const RteMemoryRequest& request, uint64_t cycle) = 0;
};
class RteLatencyMemory final : public RteMemory {
 public:
    RteLatencyMemory(uint32_t latency, double bytesPerCycle) : latency_(latency), bytesPerCycle_(bytesPerCycle) {}
    uint64_t access(const RteMemoryRequest& request, uint64_t cycle) override;

 private:
    uint32_t latency_;
    double bytesPerCycle_;
    double channelFree_ = 0.0;  // the cycle at which the channel can start the next transfer
};

// Cache counters. An access is one line; a merged miss finds its line already
// being fetched (it waits for that fetch, no new request). hitRate = hits / accesses.
struct RteCacheStats {
    uint64_t accesses = 0, hits = 0, mergedMisses = 0, misses = 0;
    uint64_t bytesServed = 0;   // bytes the client read (node / record bytes for an L1, lines for the L2)
    uint64_t bytesFetched = 0;  // line bytes fetched from the level below
    double hitRate() const { return accesses ? double(hits) / double(accesses) : 0.0; }
};

struct RteStats {
    uint64_t cycles = 0;  // from the first submission to the last result
    uint64_t rays = 0, packets = 0;
    RteCacheStats nodeL1, vertexL1;
    RteCacheStats nodeL2, vertexL2;  // the shared L2's traffic by requesting L1
    uint64_t rayBytes = 0;           // rays in, results out, packets parked and resumed at treelet crossings
    uint64_t memoryBytes = 0;        // everything main memory moved: cache fills, ray traffic, stack spills
    uint64_t stackSpillBytes = 0;    // written and read back
    uint64_t latencySum = 0;         // per ray: result cycle - submission cycle
    uint64_t queueSwitches = 0, queueSizeAtSwitchSum = 0;  // treelets: rays in the queue switched to
    uint64_t treeletCrossings = 0;                         // packets whose traversal stopped at a treelet boundary
    uint64_t raysQueued = 0, packetsReformed = 0;  // ray queues: rays written to a queue, packets re-formed there
    uint64_t traversalSteps = 0, geometryOps = 0;  // pipeline issues
    uint64_t instanceTransforms = 0;  // geometry-unit operations that moved rays into an instance (two-level)
    uint64_t traversalIdleCycles = 0, geometryIdleCycles = 0;
    uint64_t maxStackDepth = 0;
    uint64_t cyclesTicked = 0;  // cycles the model processed; advance() skipped the others as idle

    double seconds(double clockGHz) const { return double(cycles) / (clockGHz * 1e9); }
    double gbps(uint64_t bytes, double clockGHz) const {
        return cycles ? double(bytes) / seconds(clockGHz) / 1e9 : 0.0;
    }
    double mraysPerSecond(double clockGHz) const { return cycles ? double(rays) / seconds(clockGHz) / 1e6 : 0.0; }
    double averageLatency() const { return rays ? double(latencySum) / double(rays) : 0.0; }
    double averageQueueSize() const {
        return queueSwitches ? double(queueSizeAtSwitchSum) / double(queueSwitches) : 0.0;
    }
};

enum class RteQueueEnd : uint8_t { Back, Front };

struct RteResult {
    uint32_t tag = 0;  // the submitter's handle
    Hit hit;           // closest hit (hit.valid() false: miss)
    uint64_t submitCycle = 0, doneCycle = 0;
};

class RteUnit {
 public:
    // `accel` must outlive the unit; `memory` (optional) replaces the latency model.
    // `traceThread`: packets' traversals are computed ahead of the clock on a second host
    // thread (rte_packet.h); the results and statistics are the same either way.
    RteUnit(const RteAccel& accel, const RteConfig& config, RteMemory* memory = nullptr, bool traceThread = true);
    ~RteUnit();
    RteUnit(const RteUnit&) = delete;
    RteUnit& operator=(const RteUnit&) = delete;

    // Into the input queue in main memory; Front: ahead of the stored rays (rays spawned by shading).
    void submit(const Ray& ray, uint32_t tag, RteQueueEnd end = RteQueueEnd::Back);
    bool busy() const;  // rays queued, parked or in flight
    void tick();        // one clock cycle
    // Ticks until a cycle writes a result or the unit is idle, skipping cycles in which
    // nothing can happen. Returns the cycles advanced. Throws RteDeadlock.
    uint64_t advance();
    const std::vector<RteResult>& results() const;
    void clearResults();

    uint64_t cycle() const;
    const RteStats& stats() const;
    const RteConfig& config() const;

 private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The shader side of the simulator loop (thesis 3.2.1): a workload submits its
// first rays, then shades each result as the unit writes it, possibly
// submitting more (RteQueueEnd::Front). Tail-recursive and continuation
// shaders are workloads (rte_workload.h).
class RteWorkload {
 public:
    virtual ~RteWorkload() = default;
    virtual void start(RteUnit& unit) = 0;
    virtual void consume(const RteResult& result, RteUnit& unit) = 0;
};

// The plain loop: start, then advance and hand every result to consume until the unit is idle.
void runRteWorkload(RteUnit& unit, RteWorkload& workload);

}  // namespace rl
