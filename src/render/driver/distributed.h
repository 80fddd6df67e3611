// Distributed rendering on MPI (docs/distributed.md): the ranks of `mpirun -n N raylab render ...` share
// the iterations, rank 0 adds every iteration's frame to the film in iteration order, so the image equals
// one process's with the same iterations bit for bit. Without mpirun (or in a build with RAYLAB_MPI off)
// the job is one rank and MPI is never initialized.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rl {

struct JobInfo {
    int rank = 0, size = 1;
};

// This process's place in the job. Initializes MPI on the first call when mpirun started the process
// (OMPI_COMM_WORLD_SIZE is set), with MPI_ERRORS_RETURN so that a lost rank is an error code, not an abort.
const JobInfo& distributedJob();
inline bool isRootRank() { return distributedJob().rank == 0; }

// After a distributed render, on rank 0: why the job ended before its iterations ("rank 2 lost: ..."),
// or empty. Set by the driver.
const std::string& distributedFailure();
void setDistributedFailure(const std::string& why);

// Where rank 0's time went in the last distributed render (the benchmark's figures, --stats): rendering its
// own iterations, gathering (receiving the other ranks' frames and adding every frame to the film), and
// waiting for frames that had not come.
struct DistributedTimes {
    int ranks = 1;
    uint64_t frames = 0;  // in the film
    double render = 0.0, gather = 0.0, wait = 0.0;
};
const DistributedTimes& distributedTimes();
void setDistributedTimes(const DistributedTimes& t);

// Ends the job after a lost rank, once rank 0 has written what it has (MPI_Finalize would wait for the lost
// rank); without MPI, exits with `code`. Does not return.
[[noreturn]] void abortDistributed(int code);

// One iteration's frame as it travels from a rank to rank 0: the iteration index, the film's path count
// after it, the counters it added and the frame's sums (width x height x 3, added from zero).
struct FrameMessage {
    uint32_t iteration = 0;
    uint64_t paths = 0, rays = 0, shadowRays = 0, dropped = 0;
    std::vector<double> sum;
};

// The messages of a distributed render between rank 0 and the others (only in a job of several ranks).
// Frames are tagged with their iteration, so rank 0 takes a rank's frames in order and only as far ahead
// as its window; a rank has at most kMaxInFlight frames on their way, and waits beyond that.
class FrameExchange {
 public:
    static constexpr int kMaxInFlight = 3;
    // values: width x height x 3; timeout: the longest wait for a message once it has begun to arrive, or
    // (a rank but 0) for rank 0 to take a frame, after which the peer is lost.
    FrameExchange(size_t values, double timeout);
    void setTimeout(double seconds) { timeout_ = seconds; }
    ~FrameExchange();
    FrameExchange(const FrameExchange&) = delete;
    FrameExchange& operator=(const FrameExchange&) = delete;

    // Any rank but 0.
    void send(const FrameMessage& m);  // throws std::runtime_error when MPI reports an error
    bool stopReceived();               // rank 0 asked the job to stop
    void sendDone(uint32_t frames);    // after the last frame: waits until every frame is taken and the stop came
    // Rank 0.
    enum class Probe { Nothing, Frame, Done, Error };
    // What rank `from` sent next; a frame is received into m only when its iteration is below `window`
    // (else Nothing: it stays queued at the sender). Done gives the sender's frame count in m.iteration.
    Probe poll(int from, uint32_t window, FrameMessage& m);
    // Once, when its loop ends, to every other rank, without waiting (a lost rank must not block it).
    void requestStop();

 private:
    struct Outgoing;
    std::vector<Outgoing*> outgoing_;
    std::vector<double> buffer_;
    size_t values_;
    double timeout_;
    bool stopped_ = false;  // a worker: the stop came; rank 0: it was sent
};

}  // namespace rl
