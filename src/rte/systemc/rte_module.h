// A thin SystemC wrapper of the cycle-level RTE model (issue 5 item 7, thesis 3.2):
// RteModule embeds an RteUnit in a SystemC simulation, clocked by an sc_clock,
// and sends its main-memory traffic through a TLM-2.0 initiator socket;
// RteMemoryTarget is the main memory behind it (loosely timed b_transport, the
// configured latency and optional bandwidth limit, byte accounting).
//
//     sc_core::sc_clock clk("clk", rteClockPeriod(config));
//     RteModule rte("rte", accel, config, &workload);
//     RteMemoryTarget mem("mem", config, rteClockPeriod(config));
//     rte.clk(clk);
//     rte.memory.bind(mem.socket);
//     sc_core::sc_start();            // returns when the workload is done and the unit idle
//     if (!rte.error().empty()) ...   // a deadlock (RteDeadlock) or another failure, reported cleanly
//
// Cycle c of the unit is the clock's positive edge at t0 + c * period (t0: the
// first edge, time 0 for a default sc_clock); at 2 GHz the period is 0.5 ns.
//
// This header and its .cpp are compiled with -std=c++17 (SystemC 2.3.4's ABI
// check): include only C++17-clean raylab headers here.
#pragma once

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <memory>
#include <string>
#include <systemc>
#include <tlm>

#include "rte/rte_config.h"
#include "rte/rte_unit.h"

namespace rl {

// The clock period for config.clockGHz, rounded to the time resolution (1 ps by
// default; 2 GHz gives exactly 500 ps).
sc_core::sc_time rteClockPeriod(const RteConfig& config);

// Carries RteMemoryRequest::source with a transaction (the target's per-source byte accounting).
struct RteTlmSourceExtension : tlm::tlm_extension<RteTlmSourceExtension> {
    RteMemoryRequest::Source source = RteMemoryRequest::Source::Rays;
    tlm::tlm_extension_base* clone() const override;
    void copy_from(const tlm::tlm_extension_base& other) override;
};

constexpr int kRteMemorySources = 5;  // RteMemoryRequest::Source values
const char* rteMemorySourceName(RteMemoryRequest::Source source);

// Main memory as a TLM-2.0 target: every b_transport is one request of the unit.
// Loosely timed: the transaction is issued at sc_time_stamp() + delay (the
// initiator's local offset), and the target adds its latency to `delay`
// (config.memoryLatency cycles, plus queueing when config.memoryBytesPerCycle
// limits the bandwidth; the same arithmetic as RteLatencyMemory, whose
// instance does the timing, so the plain simulator and the SystemC one agree
// cycle for cycle). No data is stored: the unit computes every result from the
// acceleration structure's byte image (rte_accel.h); reads return zeros.
class RteMemoryTarget : public sc_core::sc_module {
 public:
    tlm_utils::simple_target_socket<RteMemoryTarget> socket;

    struct Counters {
        uint64_t transactions = 0, reads = 0, writes = 0;
        uint64_t readBytes = 0, writeBytes = 0;
        uint64_t bytesBySource[kRteMemorySources] = {};
        uint64_t latencyCyclesSum = 0;  // completion - issue, summed (queueing included)
        uint64_t bytes() const { return readBytes + writeBytes; }
    };

    RteMemoryTarget(sc_core::sc_module_name name, const RteConfig& config, const sc_core::sc_time& period);
    const Counters& counters() const { return counters_; }

    // Test hook: cycles added to every response (a huge value makes a memory that
    // never answers, which the unit's watchdog reports as a deadlock).
    uint64_t extraLatencyCycles = 0;

 private:
    void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);

    RteLatencyMemory timing_;
    sc_core::sc_time period_;
    Counters counters_;
};

class RteModule : public sc_core::sc_module {
 public:
    // Tick: one unit.tick() per positive edge (the cycle-accurate mode).
    // Advance: at an edge, unit.advance() to the next cycle that writes a result and
    // wake up again at that cycle's edge (temporal decoupling; same statistics, fewer
    // process activations). Requests issued ahead of sc_time_stamp() carry the
    // offset in the b_transport delay.
    enum class Mode { Tick, Advance };

    sc_core::sc_in<bool> clk;
    tlm_utils::simple_initiator_socket<RteModule> memory;

    // `accel` must outlive the module. With a workload, the module calls its start() at
    // the first edge, hands it every result after the edge that wrote it, and stops the
    // simulation (sc_stop) once the unit is idle. Without one, submit rays through unit().
    RteModule(sc_core::sc_module_name name, const RteAccel& accel, const RteConfig& config,
              RteWorkload* workload = nullptr, Mode mode = Mode::Tick);
    ~RteModule() override;

    RteUnit& unit() { return unit_; }
    const RteUnit& unit() const { return unit_; }
    // Empty unless the simulation stopped on an error: the RteDeadlock message
    // (deadlocked() true) or another exception's, with the cycle and time.
    const std::string& error() const { return error_; }
    bool deadlocked() const { return deadlocked_; }
    bool finished() const { return finished_; }              // the workload completed and the unit is idle
    uint64_t activations() const { return activations_; }    // clock-process runs
    uint64_t transactions() const { return transactions_; }  // b_transport calls issued
    // The time of unit cycle `cycle` (t0 + cycle * period).
    sc_core::sc_time cycleTime(uint64_t cycle) const;

    // Stop when the unit is idle even without a workload (default: only with one).
    bool stopWhenIdle = false;

 private:
    class TlmMemory;
    void onClock();
    void deliverResults();
    void stop(bool finished);

    sc_core::sc_time period_;
    sc_core::sc_time t0_ = sc_core::SC_ZERO_TIME;
    bool started_ = false, stopped_ = false, finished_ = false, deadlocked_ = false;
    Mode mode_;
    RteWorkload* workload_;
    uint64_t activations_ = 0, transactions_ = 0;
    std::string error_;
    std::unique_ptr<TlmMemory> tlmMemory_;  // before unit_: the unit is constructed with it
    RteUnit unit_;
};

}  // namespace rl
