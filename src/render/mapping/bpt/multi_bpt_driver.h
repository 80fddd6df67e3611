// Host side of MultiBPT (multi_bpt_kernels.h) over a back end B (the
// interface of pt/pt_runner.h): per step, idle threads take new samples
// (regenerate), then every working thread extends one vertex (extend).
// Even iterations trace one camera sub-path per light vertex, odd ones the
// dual (thesis line 4181: "we alternate between the two algorithms").
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "render/mapping/bpt/multi_bpt_kernels.h"
#include "render/mapping/launch_log.h"
#include "render/mapping/mapping.h"

namespace rl {

template <class B>
class MultiBptRunner : public LaunchLog<B> {
 public:
    MultiBptRunner(B& b, uint32_t numSamples, uint32_t pool) : LaunchLog<B>(b), pool_(pool) {
        f_.numSamples = numSamples;
        f_.threads = SoaView{b.allocWords(size_t(pool) * 6, "threads", 0), pool};
        f_.primary = SubpathSlots{{b.allocWords(size_t(pool) * SubpathSlots::kWords, "primary sub-paths", 0), pool}};
        f_.secondary =
            SubpathSlots{{b.allocWords(size_t(pool) * SubpathSlots::kWords, "secondary sub-paths", 0), pool}};
        f_.vertex = VertexSlots{{b.allocWords(size_t(pool) * VertexSlots::kWords, "primary vertex (S)", 0), pool}};
        q_[0] = b.allocWords(pool, "thread queue (in)", 0);
        q_[1] = b.allocWords(pool, "thread queue (out)", 0);
        f_.counters = b.allocWords(kMbCount, "counters", 0);
        this->initLog(kNames.size());
    }
    static inline const std::vector<std::string> kNames = {"regenerate", "extend", "extend:light", "extend:camera"};

    template <class Tracer>
    void frame(const SceneView& scene, const VcmParams& params, uint32_t iteration, float* film, const Tracer& tracer) {
        f_.scene = scene;
        f_.params = params;
        f_.iteration = iteration;
        f_.lightDriven = iteration % 2 == 0;
        f_.film = film;
        for (uint32_t c = 0; c < kMbCount; ++c) this->b_.write(f_.counters + c, 0);
        uint32_t n = 0;
        for (uint32_t step = 0;; ++step) {
            if (this->b_.read(f_.counters + kMbHead) < f_.numSamples) {  // idle threads append behind the working ones
                f_.queueIn = q_[0];
                this->b_.write(f_.counters + kMbQueueLen, n);
                this->launch(0, MbptRegenerateKernel{f_, this->rec(0, step)}, pool_, tracer);
                n = this->b_.read(f_.counters + kMbQueueLen);
            }
            if (n == 0) break;
            f_.queueIn = q_[0];
            f_.queueOut = q_[1];
            f_.recLight = this->rec(2, step);
            f_.recCamera = this->rec(3, step);
            this->b_.write(f_.counters + kMbQueueLen, 0);
            this->launch(1, MbptExtendKernel{f_, this->rec(1, step)}, n, tracer);
            ++this->launches_[2];
            ++this->launches_[3];
            n = this->b_.read(f_.counters + kMbQueueLen);
            std::swap(q_[0], q_[1]);
            this->noteLive(step, n);
        }
    }

 private:
    uint32_t pool_;
    MbptFrame f_;
    uint32_t* q_[2] = {nullptr, nullptr};
};

}  // namespace rl
