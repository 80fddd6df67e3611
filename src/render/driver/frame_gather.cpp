// Rank 0's side of a distributed render (render/driver/frame_gather.h).
#include "render/driver/frame_gather.h"

namespace rl {

FrameGather::FrameGather(FrameExchange& ex, Film& film, uint32_t first, uint32_t total, uint32_t ranks)
    : ex_(ex),
      film_(film),
      first_(first),
      total_(total),
      ranks_(ranks),
      next_(first),
      heard_(ranks, 0.0),
      doneFrames_(ranks, -1),
      received_(ranks, 0),
      lost_(ranks, false) {}

void FrameGather::addOwn(FrameMessage&& frame) {
    const uint32_t it = frame.iteration;
    pending_.emplace(it, std::move(frame));
    fold();
}

// The same additions, in the same order, as one process makes (Film::addIteration, or the integrator's own
// per-pixel adds of one path each): sum + (0 + x) is sum + x.
void FrameGather::fold() {
    for (auto f = pending_.find(next_); f != pending_.end(); f = pending_.find(next_)) {
        const FrameMessage& m = f->second;
        for (size_t i = 0; i < film_.sum.size(); ++i) film_.sum[i] += m.sum[i];
        film_.paths = m.paths;
        rays += m.rays, shadowRays += m.shadowRays, dropped += m.dropped;
        pending_.erase(f);
        ++next_;
    }
}

void FrameGather::lose(int rank, const std::string& why) {
    lost_[size_t(rank)] = true;
    if (failure_.empty()) failure_ = "rank " + std::to_string(rank) + " lost: " + why;
}

void FrameGather::take(uint32_t window, double now, double timeout) {
    ex_.setTimeout(timeout);
    for (uint32_t r = 1; r < ranks_; ++r) {
        while (doneFrames_[r] < 0 && !lost_[r]) {
            FrameMessage in;
            const FrameExchange::Probe p = ex_.poll(int(r), window, in);
            if (p == FrameExchange::Probe::Nothing) break;
            heard_[r] = now;
            if (p == FrameExchange::Probe::Error)
                lose(int(r),
                     "a message from it failed or stalled for more than " + std::to_string(int(timeout)) + " s");
            else if (p == FrameExchange::Probe::Done)
                doneFrames_[r] = in.iteration;
            else
                ++received_[r], pending_.emplace(in.iteration, std::move(in));
        }
    }
    fold();
}

bool FrameGather::pump(uint32_t window, double now, double timeout) {
    take(window, now, timeout);
    if (!failure_.empty()) return false;
    if (next_ >= total_) return true;
    const uint32_t owner = (next_ - first_) % ranks_;
    if (owner == 0) return true;
    if (doneFrames_[owner] >= 0 && received_[owner] >= doneFrames_[owner] && !pending_.count(next_)) {
        failure_ = "rank " + std::to_string(owner) + " stopped before iteration " + std::to_string(next_);
        return false;
    }
    if (doneFrames_[owner] < 0 && now - heard_[owner] > timeout) {
        lose(int(owner), "no message from it for " + std::to_string(int(now - heard_[owner])) + " s while iteration " +
                             std::to_string(next_) + " was due from it");
        return false;
    }
    return true;
}

bool FrameGather::allDone() const {
    for (uint32_t r = 1; r < ranks_; ++r)
        if (!lost_[r] && !(doneFrames_[r] >= 0 && received_[r] >= doneFrames_[r])) return false;
    return true;
}

// The ranks stop where they are: an iteration they did not render is no failure, a silent rank is.
void FrameGather::drain(double now, double timeout) {
    take(UINT32_MAX, now, timeout);
    for (uint32_t r = 1; r < ranks_; ++r)
        if (!lost_[r] && doneFrames_[r] < 0 && now - heard_[r] > timeout)
            lose(int(r), "no message from it for " + std::to_string(int(now - heard_[r])) + " s at the end");
}

}  // namespace rl
