// The host side of the PT mappings (thesis 4.3): which kernel of
// pt_kernels.h is launched when, over how many lanes, for Algorithms
// NaivePTmk, RegenerationPTmk, StreamingPTmk (1, 2, 3 or 4 kernels), NaivePTsk
// and RegenerationPTsk. One source for both back ends: a template over the
// back end, which allocates memory, launches a kernel over a number of lanes
// and reads or writes an atomic counter (the multi-kernel mappings
// communicate counts to the host, as the thesis's do).
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>

#include "render/mapping/launch_log.h"
#include "render/mapping/mapping.h"
#include "render/mapping/pt/pt_kernels.h"
#include "render/mapping/simt_target.h"

namespace rl {

// Backend B provides
//   uint32_t* allocWords(size_t n, const char* what, uint32_t fill);   // counted in the memory table
//   float* allocFloats(size_t n, const char* what);
//   LaunchRecord* allocRecords(size_t n);                               // zeroed, not counted
//   template <class K, class T> void launch(const K&, uint32_t lanes, const T& tracer);
//   uint32_t read(const uint32_t* counter);  void write(uint32_t* counter, uint32_t v);
template <class B>
class PtMappingRunner : public LaunchLog<B> {
 public:
    PtMappingRunner(B& b, const MappingConfig& c) : LaunchLog<B>(b), cfg_(c), kind_(c.id) {
        const uint32_t k = c.kernels ? c.kernels : 3;
        const uint32_t n = uint32_t(c.pathsPerFrame), pool = c.poolSize;
        switch (kind_) {
            case Mapping::NaiveMk:
                names_ = {"generate", "extend", "shadow"};
                slotsA_ = PathSlots{{b.allocWords(size_t(n) * PathSlots::kWords, "path state", kNoPath), n}};
                shadow_ = ShadowSlots{{b.allocWords(size_t(n) * ShadowSlots::kWords, "shadow rays", kNoPath), n}};
                break;
            case Mapping::RegenerationMk:
            case Mapping::StreamingMk: {
                const bool streaming = kind_ == Mapping::StreamingMk;
                if (k == 4)
                    names_ = {"regenerate", "trace", "shade", "shadow"};
                else if (k == 3)
                    names_ = {"regenerate", "extend", "shadow"};
                else if (k == 2)
                    names_ = {"regenerate+extend", "shadow"};
                else
                    names_ = {"regenerate+extend+shadow"};
                slotsA_ = PathSlots{{b.allocWords(size_t(pool) * PathSlots::kWords,
                                                  streaming ? "path state (threadsIn)" : "path state", kNoPath),
                                     pool}};
                if (streaming)
                    slotsB_ = PathSlots{
                        {b.allocWords(size_t(pool) * PathSlots::kWords, "path state (threadsOut)", kNoPath), pool}};
                if (k == 4) {
                    hits_ = HitSlots{{b.allocWords(size_t(pool) * HitSlots::kWords, "hits", 0), pool}};
                    traceLanes_ = b.template residentLanes<PersistentTraceKernel>(kPersistentTraceLanes);
                }
                if (k > 1)
                    shadow_ =
                        ShadowSlots{{b.allocWords(size_t(pool) * ShadowSlots::kWords, "shadow rays", kNoPath), pool}};
                break;
            }
            case Mapping::NaiveSk:
                names_ = {"path"};
                break;
            case Mapping::RegenerationSk:
                names_ = {"path", "path:regenerate"};
                break;
            default:
                throw std::invalid_argument(std::string("not a PT mapping: '") + nameOf(kind_) + "'");
        }
        // Kernels per step: NaivePTmk has three, the single-kernel mappings one.
        kernels_ = kind_ == Mapping::NaiveMk                                         ? 3
                   : (kind_ == Mapping::NaiveSk || kind_ == Mapping::RegenerationSk) ? 1
                                                                                     : k;
        results_ = b.allocFloats(size_t(n) * 3, "path results");
        counters_ = b.allocWords(kNumPtCounters, "counters", 0);
        this->initLog(names_.size());
    }

    float* results() const { return results_; }
    LaunchRecord* records() const { return this->records_; }
    const std::vector<std::string>& kernelNames() const { return names_; }
    uint32_t kernels() const { return kernels_; }

    // All paths [0, numPaths) of one frame; their radiance ends in results().
    template <class Tracer>
    void frame(PtFrame f, const Tracer& tracer) {
        f.results = results_;
        f.counters = counters_;
        for (uint32_t c = 0; c < kNumPtCounters; ++c) this->b_.write(counters_ + c, 0);
        const uint32_t n = f.numPaths, pool = std::min(cfg_.poolSize, n);
        const uint32_t k = kernels_;  // regeneration-mk / streaming-mk only
        switch (kind_) {
            case Mapping::NaiveMk: {  // Algorithm NaivePTmk
                this->launch(0, GenerateKernel{f, slotsA_, this->rec(0, 0)}, n, tracer);
                for (uint32_t step = 0;; ++step) {
                    this->b_.write(counters_ + kLiveCount, 0);
                    this->launch(1, ExtendKernel{f, slotsA_, shadow_, this->rec(1, step)}, n, tracer);
                    const uint32_t live = this->b_.read(counters_ + kLiveCount);
                    this->noteLive(step, live);
                    this->launch(2, ShadowKernel{f, slotsA_, shadow_, this->rec(2, step)}, n, tracer);
                    if (live == 0) break;
                }
                break;
            }
            case Mapping::RegenerationMk: {  // Algorithm RegenerationPTmk
                bool queueDone = false;
                for (uint32_t step = 0;; ++step) {
                    uint32_t id = 0;
                    if (k == 3) {
                        if (!queueDone) this->launch(0, RegenerateKernel{f, slotsA_, this->rec(0, step)}, pool, tracer);
                        id = 1;
                    }
                    this->b_.write(counters_ + kLiveCount, 0);
                    ExtendKernel e{f, slotsA_, shadow_, this->rec(id, step)};
                    e.regenerate = k < 3 && !queueDone;
                    e.inlineShadow = k == 1;
                    this->launch(id, e, pool, tracer);
                    const uint32_t live = this->b_.read(counters_ + kLiveCount);
                    this->noteLive(step, live);
                    if (k > 1)
                        this->launch(id + 1, ShadowKernel{f, slotsA_, shadow_, this->rec(id + 1, step)}, pool, tracer);
                    queueDone = this->b_.read(counters_ + kQueueHead) >= n;
                    if (live == 0 && queueDone) break;
                }
                break;
            }
            case Mapping::StreamingMk: {  // Algorithm StreamingPTmk (k = 4: its ray cast split off)
                PathSlots in = slotsA_, out = slotsB_;
                uint32_t liveOut = 0, head = 0;
                for (uint32_t step = 0;; ++step) {
                    const uint32_t m = std::min(pool - liveOut, n - head);  // regenerated this step
                    uint32_t id = 0, liveIn = liveOut, lanes = liveOut;
                    if (k >= 3) {
                        if (m)
                            this->launch(0, StreamRegenerateKernel{f, out, liveOut, head, this->rec(0, step)}, m,
                                         tracer);
                        liveIn = lanes = liveOut + m;
                        id = 1;
                    } else {
                        lanes = liveOut + m;
                    }
                    std::swap(in, out);  // threadsIn <-> threadsOut
                    this->b_.write(counters_ + kLiveCount, 0);
                    this->b_.write(counters_ + kDirectCount, 0);
                    StreamExtendKernel e{f, in, out, shadow_, liveIn, head};
                    e.regenerate = k < 3;
                    e.inlineShadow = k == 1;
                    if (k == 4) {  // the ray cast as a kernel of its own, persistent threads
                        this->b_.write(counters_ + kRayHead, 0);
                        this->launch(1, PersistentTraceKernel{f, in, hits_, liveIn, this->rec(1, step)},
                                     std::min(liveIn, traceLanes_), tracer);
                        e.hits = hits_;
                        id = 2;
                    }
                    e.rec = this->rec(id, step);
                    this->launch(id, e, lanes, tracer);
                    head += m;
                    liveOut = this->b_.read(counters_ + kLiveCount);
                    this->noteLive(step, liveOut);
                    if (k > 1) {
                        const uint32_t d = this->b_.read(counters_ + kDirectCount);
                        if (d)
                            this->launch(id + 1, StreamShadowKernel{f, out, shadow_, this->rec(id + 1, step)}, d,
                                         tracer);
                    }
                    if (liveOut == 0 && head >= n) break;
                }
                break;
            }
            case Mapping::NaiveSk:  // Algorithm NaivePTsk: one lane per path
                this->launch(0, SingleKernel{f, this->rec(0, 0)}, n, tracer);
                break;
            case Mapping::RegenerationSk:  // Algorithm RegenerationPTsk: persistent lanes
                this->launch(0, SingleKernel{f, this->rec(0, 0), this->rec(1, 0)}, pool, tracer);
                ++this->launches_[1];
                break;
            default:
                break;
        }
    }

 private:
    MappingConfig cfg_;
    Mapping kind_;
    uint32_t kernels_ = 3;
    uint32_t traceLanes_ = kPersistentTraceLanes;  // the persistent ray cast's launch (streaming-mk, 4 kernels)
    std::vector<std::string> names_;
    PathSlots slotsA_{}, slotsB_{};
    ShadowSlots shadow_{};
    HitSlots hits_{};
    float* results_ = nullptr;
    uint32_t* counters_ = nullptr;
};

// Collects the runner's counters (records downloaded by the back end into `records`) into MappingStats.
inline void collectMappingStats(const std::vector<std::string>& names, const std::vector<uint64_t>& launches,
                                const std::vector<LaunchRecord>& records, MappingStats& s) {
    s.kernels.clear();
    for (size_t k = 0; k < names.size(); ++k) {
        KernelStats ks;
        ks.name = names[k];
        ks.launches = launches[k];
        uint32_t last = 0;
        for (uint32_t st = 0; st < kMaxSteps; ++st)
            if (records[k * kMaxSteps + st].launchedLanes) last = st + 1;
        for (uint32_t st = 0; st < last; ++st) {
            const LaunchRecord& r = records[k * kMaxSteps + st];
            ks.perStep.push_back(r);
            ks.total.activeLanes += r.activeLanes;
            ks.total.activeWarps += r.activeWarps;
            ks.total.launchedLanes += r.launchedLanes;
            ks.total.bytesLoaded += r.bytesLoaded;
            ks.total.bytesStored += r.bytesStored;
            ks.total.rays += r.rays;
            ks.total.shadowRays += r.shadowRays;
        }
        s.kernels.push_back(ks);
    }
}

}  // namespace rl
