// Host side of Algorithm StreamingBPT (thesis lines 3999-4059) over a back
// end B (the PtMappingRunner interface of pt/pt_runner.h plus
// `void exclusiveScan(uint32_t* a, uint32_t n)`, a[n] = total): one frame is
// one BPT iteration of W x H pairs through a pool of S threads.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include "render/mapping/bpt/streaming_bpt_kernels.h"
#include "render/mapping/launch_log.h"
#include "render/mapping/mapping.h"

namespace rl {

constexpr double kConnectFraction = 0.6;  // "CompletedPaths < 60 %" (line 3989)

template <class B>
class StreamingBptRunner : public LaunchLog<B> {
 public:
    // pool: threads (S); maxVertices: per sub-path (L).
    StreamingBptRunner(B& b, uint32_t numPairs, uint32_t pool, uint32_t maxVertices)
        : LaunchLog<B>(b), pool_(pool), maxVertices_(maxVertices) {
        f_.numPairs = numPairs;
        f_.pool = pool;
        f_.maxVertices = maxVertices;
        const size_t s = pool, v = size_t(pool) * maxVertices;
        f_.cameraVertices =
            VertexSlots{{b.allocWords(v * VertexSlots::kWords, "camera vertices (S L)", 0), uint32_t(v)}};
        f_.lightVertices = VertexSlots{{b.allocWords(v * VertexSlots::kWords, "light vertices (S L)", 0), uint32_t(v)}};
        f_.camera = SubpathSlots{{b.allocWords(s * SubpathSlots::kWords, "camera sub-paths", 0), pool}};
        f_.light = SubpathSlots{{b.allocWords(s * SubpathSlots::kWords, "light sub-paths", 0), pool}};
        f_.pairs = PairSlots{{b.allocWords(s * PairSlots::kWords, "threads", kSbIdle), pool}};
        qLight_[0] = b.allocWords(s, "light queue (in)", 0);
        qLight_[1] = b.allocWords(s, "light queue (out)", 0);
        qCamera_[0] = b.allocWords(s, "camera queue (in)", 0);
        qCamera_[1] = b.allocWords(s, "camera queue (out)", 0);
        f_.pairStart = b.allocWords(s + 1, "pair prefix sum", 0);
        f_.counters = b.allocWords(kSbCount, "counters", 0);
        this->initLog(kNames.size());
    }
    static inline const std::vector<std::string> kNames = {"regenerate", "extend-light", "extend-camera",
                                                           "connect-select", "connect"};
    const std::vector<std::pair<double, bool>>& stages() const { return stages_; }

    // One iteration of the numPairs pairs; contributions are added to film (W H 3 floats).
    template <class Tracer>
    void frame(const SceneView& scene, const VcmParams& params, uint32_t iteration, float* film, const Tracer& tracer) {
        f_.scene = scene;
        f_.params = params;
        f_.iteration = iteration;
        f_.film = film;
        for (uint32_t c = 0; c < kSbCount; ++c) this->b_.write(f_.counters + c, 0);
        uint32_t nL = 0, nC = 0, occupied = 0, stage = 0;
        regenerate(stage, nL, nC, occupied, tracer);
        for (uint32_t step = 0;; ++step) {
            extend(true, step, nL, tracer);
            extend(false, step, nC, tracer);
            this->noteLive(step, nL + nC);
            const uint32_t done = this->b_.read(f_.counters + kSbTerminated);
            const bool drain = nL == 0 && nC == 0;
            if (!(double(done) > kConnectFraction * pool_) && !drain) continue;
            // Connection stage: every vertex pair of the terminated threads, one lane each.
            stages_.push_back({double(done) / pool_, drain});
            this->launch(3, SbptConnectSelectKernel{f_, this->rec(3, stage)}, pool_, tracer);
            this->b_.exclusiveScan(f_.pairStart, pool_);
            const uint32_t pairs = this->b_.read(f_.pairStart + pool_);
            if (pairs) this->launch(4, SbptConnectKernel{f_, pairs, this->rec(4, stage)}, pairs, tracer);
            occupied -= done;
            this->b_.write(f_.counters + kSbTerminated, 0);
            ++stage;
            // Connected threads take new pairs, or go idle once the path queue is empty (not connected again).
            regenerate(stage, nL, nC, occupied, tracer);
            if (occupied == 0) break;
        }
    }

 private:
    template <class Tracer>
    void regenerate(uint32_t stage, uint32_t& nL, uint32_t& nC, uint32_t& occupied, const Tracer& tracer) {
        f_.lightIn = qLight_[0];
        f_.cameraIn = qCamera_[0];
        this->b_.write(f_.counters + kSbLightLen, nL);
        this->b_.write(f_.counters + kSbCameraLen, nC);
        const uint32_t before = std::min(this->b_.read(f_.counters + kSbHead), f_.numPairs);
        this->launch(0, SbptRegenerateKernel{f_, this->rec(0, stage)}, pool_, tracer);
        const uint32_t after = std::min(this->b_.read(f_.counters + kSbHead), f_.numPairs);
        this->b_.write(f_.counters + kSbHead, after);  // past-the-end fetches are not pairs
        occupied += after - before;
        nL = this->b_.read(f_.counters + kSbLightLen);
        nC = this->b_.read(f_.counters + kSbCameraLen);
    }
    template <class Tracer>
    void extend(bool lightSide, uint32_t step, uint32_t& n, const Tracer& tracer) {
        if (!n) return;
        uint32_t** q = lightSide ? qLight_ : qCamera_;
        f_.lightIn = qLight_[0];
        f_.lightOut = qLight_[1];
        f_.cameraIn = qCamera_[0];
        f_.cameraOut = qCamera_[1];
        const uint32_t c = lightSide ? kSbLightLen : kSbCameraLen;
        this->b_.write(f_.counters + c, 0);
        SbptExtendKernel k{f_, lightSide, n, this->rec(lightSide ? 1 : 2, step)};
        this->launch(lightSide ? 1 : 2, k, n, tracer);
        n = this->b_.read(f_.counters + c);
        std::swap(q[0], q[1]);  // the survivors are the next step's input
    }

    uint32_t pool_, maxVertices_;
    SbptFrame f_;
    uint32_t* qLight_[2] = {nullptr, nullptr};
    uint32_t* qCamera_[2] = {nullptr, nullptr};
    std::vector<std::pair<double, bool>> stages_;
};

}  // namespace rl
