// The SystemC wrapper of the RTE model (rte_module.h). Compiled with -std=c++17.
#include "rte/systemc/rte_module.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rl {

using sc_core::sc_time;
using sc_core::sc_time_stamp;

namespace {

const char* kReportType = "/raylab/rte";

std::string timeString(const sc_time& t) {
    std::ostringstream s;
    s << t;
    return s.str();
}

}  // namespace

sc_time rteClockPeriod(const RteConfig& config) {
    if (!(config.clockGHz > 0.0)) throw std::invalid_argument("RteConfig::clockGHz must be positive");
    sc_time period(1.0 / config.clockGHz, sc_core::SC_NS);  // rounded to the time resolution
    if (period == sc_core::SC_ZERO_TIME)
        throw std::invalid_argument("RteConfig::clockGHz: the clock period is below SystemC's time resolution");
    return period;
}

tlm::tlm_extension_base* RteTlmSourceExtension::clone() const {
    auto* e = new RteTlmSourceExtension;
    e->source = source;
    return e;
}

void RteTlmSourceExtension::copy_from(const tlm::tlm_extension_base& other) {
    source = static_cast<const RteTlmSourceExtension&>(other).source;
}

const char* rteMemorySourceName(RteMemoryRequest::Source source) {
    switch (source) {
        case RteMemoryRequest::Source::NodeCache:
            return "node cache";
        case RteMemoryRequest::Source::VertexCache:
            return "vertex cache";
        case RteMemoryRequest::Source::L2:
            return "L2";
        case RteMemoryRequest::Source::Rays:
            return "rays";
        case RteMemoryRequest::Source::Stack:
            return "stack";
    }
    return "?";
}

// ---------------------------------------------------------------------------
// Main memory target

RteMemoryTarget::RteMemoryTarget(sc_core::sc_module_name name, const RteConfig& config, const sc_time& period)
    : sc_core::sc_module(name),
      socket("socket"),
      timing_(config.memoryLatency, config.memoryBytesPerCycle),
      period_(period) {
    socket.register_b_transport(this, &RteMemoryTarget::b_transport);
}

void RteMemoryTarget::b_transport(tlm::tlm_generic_payload& trans, sc_time& delay) {
    const tlm::tlm_command command = trans.get_command();
    const unsigned length = trans.get_data_length();
    if (command != tlm::TLM_READ_COMMAND && command != tlm::TLM_WRITE_COMMAND) {
        trans.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
        return;
    }
    if (trans.get_byte_enable_ptr()) {
        trans.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
        return;
    }
    if (trans.get_streaming_width() < length) {
        trans.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
        return;
    }

    RteMemoryRequest request;
    request.addr = trans.get_address();
    request.bytes = length;
    request.write = command == tlm::TLM_WRITE_COMMAND;
    if (auto* ext = trans.get_extension<RteTlmSourceExtension>()) request.source = ext->source;

    // Loosely timed: the request is issued at the initiator's local time, now + delay.
    const sc_time now = sc_time_stamp();
    const uint64_t p = period_.value();
    const uint64_t issue = (now + delay).value();
    const uint64_t cycle = issue / p, phase = issue % p;  // phase 0 for a clock starting at a multiple of the period
    const uint64_t done = timing_.access(request, cycle) + extraLatencyCycles;
    if (done < cycle) {
        trans.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
        return;
    }
    delay = sc_time::from_value(done * p + phase) - now;

    if (!request.write && trans.get_data_ptr()) std::memset(trans.get_data_ptr(), 0, length);
    ++counters_.transactions;
    (request.write ? counters_.writes : counters_.reads) += 1;
    (request.write ? counters_.writeBytes : counters_.readBytes) += length;
    counters_.bytesBySource[int(request.source)] += length;
    counters_.latencyCyclesSum += done - cycle;
    trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

// ---------------------------------------------------------------------------
// The unit's RteMemory, through the initiator socket

class RteModule::TlmMemory final : public RteMemory {
 public:
    explicit TlmMemory(RteModule& module) : module_(module) { trans_.set_extension(&source_); }
    ~TlmMemory() override { trans_.clear_extension(&source_); }

    uint64_t access(const RteMemoryRequest& request, uint64_t cycle) override {
        const sc_time now = sc_time_stamp();
        const sc_time issue = module_.cycleTime(cycle);
        if (issue < now) {
            std::ostringstream s;
            s << "RteModule: a memory request for cycle " << cycle << " (" << issue << ") was issued at " << now
              << ", after it";
            throw std::logic_error(s.str());
        }
        if (data_.size() < request.bytes) data_.resize(request.bytes);
        trans_.set_command(request.write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
        trans_.set_address(request.addr);
        trans_.set_data_ptr(data_.data());
        trans_.set_data_length(request.bytes);
        trans_.set_streaming_width(request.bytes);
        trans_.set_byte_enable_ptr(nullptr);
        trans_.set_byte_enable_length(0);
        trans_.set_dmi_allowed(false);
        trans_.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
        source_.source = request.source;

        sc_time delay = issue - now;  // the initiator's local time offset
        module_.memory->b_transport(trans_, delay);
        ++module_.transactions_;
        if (trans_.is_response_error()) {
            std::ostringstream s;
            s << "RteModule: memory transaction failed (" << trans_.get_response_string() << ") at address 0x"
              << std::hex << request.addr << std::dec << ", " << request.bytes << " bytes";
            throw std::runtime_error(s.str());
        }
        const sc_time done = now + delay;
        const uint64_t p = module_.period_.value();
        const uint64_t since = (done - module_.t0_).value();
        // A completion between two edges is seen at the next edge.
        return since / p + (since % p ? 1 : 0);
    }

 private:
    RteModule& module_;
    tlm::tlm_generic_payload trans_;
    RteTlmSourceExtension source_;
    std::vector<unsigned char> data_;
};

// ---------------------------------------------------------------------------
// The module

RteModule::RteModule(sc_core::sc_module_name name, const RteAccel& accel, const RteConfig& config,
                     RteWorkload* workload, Mode mode)
    : sc_core::sc_module(name),
      clk("clk"),
      memory("memory"),
      period_(rteClockPeriod(config)),
      mode_(mode),
      workload_(workload),
      tlmMemory_(std::make_unique<TlmMemory>(*this)),
      unit_(accel, config, tlmMemory_.get()) {
    SC_HAS_PROCESS(RteModule);
    SC_METHOD(onClock);
    sensitive << clk.pos();
    dont_initialize();
}

RteModule::~RteModule() = default;

sc_time RteModule::cycleTime(uint64_t cycle) const { return t0_ + sc_time::from_value(cycle * period_.value()); }

void RteModule::stop(bool finished) {
    stopped_ = true;
    finished_ = finished;
    sc_core::sc_stop();
}

void RteModule::deliverResults() {
    if (unit_.results().empty()) return;
    if (workload_)
        for (const RteResult& r : unit_.results()) workload_->consume(r, unit_);
    // Without a workload the results stay for the owner until the next edge.
    if (workload_) unit_.clearResults();
}

void RteModule::onClock() {
    ++activations_;
    if (stopped_) return;
    const bool stopIdle = workload_ || stopWhenIdle;
    try {
        if (!started_) {
            started_ = true;
            // The edge of the unit's current cycle is now.
            const sc_time back = sc_time::from_value(unit_.cycle() * period_.value());
            if (back > sc_time_stamp()) throw std::logic_error("RteModule: the unit is ahead of the simulation time");
            t0_ = sc_time_stamp() - back;
            if (workload_) workload_->start(unit_);
        }
        if (stopIdle && !unit_.busy()) {
            stop(true);
            return;
        }
        if (!workload_) unit_.clearResults();
        if (mode_ == Mode::Tick || !unit_.busy()) {
            unit_.tick();  // also when idle (no workload): keeps unit cycles on the clock's edges
            deliverResults();
        } else {
            unit_.advance();
            deliverResults();
            // Wake up at the edge of the unit's new current cycle (the static sensitivity otherwise).
            const sc_time next = cycleTime(unit_.cycle()), now = sc_time_stamp();
            if (next > now + period_) next_trigger(next - now);
        }
        if (stopIdle && !unit_.busy()) stop(true);
    } catch (const RteDeadlock& e) {
        std::ostringstream s;
        s << e.what() << " [SystemC time " << timeString(sc_time_stamp()) << "]";  // "RTE deadlock at cycle ..."
        error_ = s.str();
        deadlocked_ = true;
        SC_REPORT_WARNING(kReportType, error_.c_str());
        stop(false);
    } catch (const std::exception& e) {
        std::ostringstream s;
        s << "RTE simulation failed at cycle " << unit_.cycle() << " (" << timeString(sc_time_stamp())
          << "): " << e.what();
        error_ = s.str();
        SC_REPORT_WARNING(kReportType, error_.c_str());
        stop(false);
    }
}

}  // namespace rl
