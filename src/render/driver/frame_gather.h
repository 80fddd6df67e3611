// Rank 0's side of a distributed render (docs/distributed.md): the frames of every rank, added to the film
// in iteration order; which rank is done, which is lost.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "render/driver/distributed.h"
#include "render/integrator.h"

namespace rl {

class FrameGather {
 public:
    // The film holds iterations [first, next()); iteration it comes from rank (it - first) % ranks.
    FrameGather(FrameExchange& ex, Film& film, uint32_t first, uint32_t total, uint32_t ranks);

    void addOwn(FrameMessage&& frame);  // rank 0's own
    // Takes what the other ranks sent below iteration `window` and adds what continues the film. False
    // once the job cannot go on: the rank owing the next iteration was lost (an MPI error, a transfer
    // stalled, or no message for `timeout` seconds) or stopped before it (failure() says which).
    bool pump(uint32_t window, double now, double timeout);
    // After FrameExchange::requestStop: takes everything until every rank not lost is done.
    void drain(double now, double timeout);
    bool allDone() const;

    uint32_t next() const { return next_; }
    const std::string& failure() const { return failure_; }
    uint64_t rays = 0, shadowRays = 0, dropped = 0;  // of the iterations in the film (set by the caller first)

 private:
    void take(uint32_t window, double now, double timeout);  // receives and folds
    void fold();
    void lose(int rank, const std::string& why);

    FrameExchange& ex_;
    Film& film_;
    uint32_t first_, total_, ranks_, next_;
    std::map<uint32_t, FrameMessage> pending_;
    std::vector<double> heard_;                   // when each rank's last message came (the caller's clock)
    std::vector<int64_t> doneFrames_, received_;  // doneFrames_: its frame count once done, else -1
    std::vector<bool> lost_;
    std::string failure_;
};

}  // namespace rl
