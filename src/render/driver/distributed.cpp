// The MPI job and the frame messages of a distributed render (render/driver/distributed.h).
#include "render/driver/distributed.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>

#if RAYLAB_HAVE_MPI
#include <mpi.h>
#endif

namespace rl {

namespace {

std::string gFailure;

#if RAYLAB_HAVE_MPI
constexpr int kStopTag = 1, kDoneTag = 2, kFrameTag0 = 16;  // a frame's tag: kFrameTag0 + its iteration
constexpr size_t kHeaderWords = 5;                          // iteration, paths, rays, shadow rays, dropped

bool gMpi = false;

void finalizeAtExit() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
}

// Waits for a request, at most `timeout` seconds: a message matched from a rank that then died never
// completes (MPI_Wait would block for ever). Sleeps between tests to leave the cores to the render.
bool waitFor(MPI_Request& request, double timeout) {
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
        int done = 0;
        if (MPI_Test(&request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) return false;
        if (done) return true;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeout) return false;
        std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
}

// A rank other than 0 that has lost rank 0 ends itself: nothing it has can be written.
void lostRoot(const char* what, double timeout) {
    std::fprintf(stderr, "raylab: error: rank %d: rank 0 lost: %s took more than %g s\n", distributedJob().rank, what,
                 timeout);
    abortDistributed(4);
}

void check(int rc, const char* what) {
    if (rc == MPI_SUCCESS) return;
    char text[MPI_MAX_ERROR_STRING];
    int n = 0;
    MPI_Error_string(rc, text, &n);
    throw std::runtime_error(std::string("MPI: ") + what + ": " + std::string(text, size_t(n)));
}
#endif

}  // namespace

const JobInfo& distributedJob() {
    static const JobInfo job = [] {
        JobInfo j;
#if RAYLAB_HAVE_MPI
        if (!std::getenv("OMPI_COMM_WORLD_SIZE")) return j;  // not started by mpirun: behave as ever
        int provided = 0;
        // Only the driver's thread calls MPI; TBB's workers never do.
        if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
            throw std::runtime_error("MPI_Init_thread failed");
        gMpi = true;
        MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
        MPI_Comm_rank(MPI_COMM_WORLD, &j.rank);
        MPI_Comm_size(MPI_COMM_WORLD, &j.size);
        std::atexit(finalizeAtExit);
#endif
        return j;
    }();
    return job;
}

static DistributedTimes gTimes;
const DistributedTimes& distributedTimes() { return gTimes; }
void setDistributedTimes(const DistributedTimes& t) { gTimes = t; }

const std::string& distributedFailure() { return gFailure; }
void setDistributedFailure(const std::string& why) { gFailure = why; }

void abortDistributed(int code) {
    std::fflush(stdout);
    std::fflush(stderr);
#if RAYLAB_HAVE_MPI
    if (gMpi) MPI_Abort(MPI_COMM_WORLD, code);
#endif
    std::_Exit(code);
}

#if RAYLAB_HAVE_MPI

struct FrameExchange::Outgoing {
    std::vector<double> data;
    MPI_Request request = MPI_REQUEST_NULL;
};

FrameExchange::FrameExchange(size_t values, double timeout)
    : buffer_(kHeaderWords + values), values_(values), timeout_(timeout) {}

FrameExchange::~FrameExchange() {
    for (Outgoing* o : outgoing_) {
        if (o->request != MPI_REQUEST_NULL) MPI_Request_free(&o->request);  // rank 0 lost: nothing to wait for
        delete o;
    }
}

void FrameExchange::send(const FrameMessage& m) {
    while (outgoing_.size() >= size_t(kMaxInFlight)) {  // the oldest must be taken before another is queued
        if (!waitFor(outgoing_.front()->request, timeout_)) lostRoot("taking a frame", timeout_);
        delete outgoing_.front();
        outgoing_.erase(outgoing_.begin());
    }
    auto* o = new Outgoing;
    o->data.resize(kHeaderWords + values_);
    const uint64_t head[kHeaderWords] = {m.iteration, m.paths, m.rays, m.shadowRays, m.dropped};
    std::memcpy(o->data.data(), head, sizeof head);
    std::memcpy(o->data.data() + kHeaderWords, m.sum.data(), values_ * sizeof(double));
    outgoing_.push_back(o);
    check(MPI_Isend(o->data.data(), int(o->data.size() * sizeof(double)), MPI_BYTE, 0, kFrameTag0 + int(m.iteration),
                    MPI_COMM_WORLD, &o->request),
          "sending a frame to rank 0");
}

bool FrameExchange::stopReceived() {
    if (stopped_) return true;
    int flag = 0;
    check(MPI_Iprobe(0, kStopTag, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE), "waiting for rank 0");
    if (flag) check(MPI_Recv(nullptr, 0, MPI_BYTE, 0, kStopTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "stop");
    stopped_ = flag != 0;
    return stopped_;
}

void FrameExchange::sendDone(uint32_t frames) {
    for (Outgoing* o : outgoing_)
        if (!waitFor(o->request, timeout_)) lostRoot("taking a frame", timeout_);
    for (Outgoing* o : outgoing_) delete o;
    outgoing_.clear();
    MPI_Request done;
    check(MPI_Isend(&frames, 1, MPI_UINT32_T, 0, kDoneTag, MPI_COMM_WORLD, &done), "telling rank 0 it is done");
    if (!waitFor(done, timeout_)) lostRoot("taking the end of the frames", timeout_);
    // Rank 0 sends every rank one stop when its loop ends; it is taken, so that none is left at MPI_Finalize.
    // No timeout: rank 0 may have much of its share left (a slower machine), and an idle wait cannot tell
    // that from a lost rank 0 (which mpirun, without --enable-recovery, ends the job for).
    if (!stopped_) {
        MPI_Request stop;
        check(MPI_Irecv(nullptr, 0, MPI_BYTE, 0, kStopTag, MPI_COMM_WORLD, &stop), "waiting for rank 0");
        if (!waitFor(stop, std::numeric_limits<double>::infinity())) lostRoot("the end of the job", timeout_);
    }
    stopped_ = true;
}

FrameExchange::Probe FrameExchange::poll(int from, uint32_t window, FrameMessage& m) {
    int flag = 0;
    MPI_Status status;
    if (MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status) != MPI_SUCCESS) return Probe::Error;
    if (!flag) return Probe::Nothing;
    MPI_Request request;
    if (status.MPI_TAG == kDoneTag) {
        if (MPI_Irecv(&m.iteration, 1, MPI_UINT32_T, from, kDoneTag, MPI_COMM_WORLD, &request) != MPI_SUCCESS ||
            !waitFor(request, timeout_))
            return Probe::Error;
        return Probe::Done;
    }
    if (status.MPI_TAG < kFrameTag0) return Probe::Error;
    if (uint32_t(status.MPI_TAG - kFrameTag0) >= window) return Probe::Nothing;
    int bytes = 0;
    MPI_Get_count(&status, MPI_BYTE, &bytes);
    if (size_t(bytes) != buffer_.size() * sizeof(double)) return Probe::Error;
    // The sender may die between the match and the transfer: then the receive never completes.
    if (MPI_Irecv(buffer_.data(), bytes, MPI_BYTE, from, status.MPI_TAG, MPI_COMM_WORLD, &request) != MPI_SUCCESS ||
        !waitFor(request, timeout_))
        return Probe::Error;
    uint64_t head[kHeaderWords];
    std::memcpy(head, buffer_.data(), sizeof head);
    m.iteration = uint32_t(head[0]);
    m.paths = head[1], m.rays = head[2], m.shadowRays = head[3], m.dropped = head[4];
    m.sum.assign(buffer_.begin() + kHeaderWords, buffer_.end());
    return Probe::Frame;
}

void FrameExchange::requestStop() {
    if (stopped_) return;
    stopped_ = true;
    for (int r = 1; r < distributedJob().size; ++r) {
        MPI_Request req;
        if (MPI_Isend(nullptr, 0, MPI_BYTE, r, kStopTag, MPI_COMM_WORLD, &req) == MPI_SUCCESS) MPI_Request_free(&req);
    }
}

#else  // a build without MPI: the job is always one rank, so the driver never exchanges frames

struct FrameExchange::Outgoing {};
FrameExchange::FrameExchange(size_t values, double timeout) : values_(values), timeout_(timeout) {
    throw std::logic_error("a distributed render in a build without MPI");
}
FrameExchange::~FrameExchange() = default;
void FrameExchange::send(const FrameMessage&) {}
bool FrameExchange::stopReceived() { return false; }
void FrameExchange::sendDone(uint32_t) {}
FrameExchange::Probe FrameExchange::poll(int, uint32_t, FrameMessage&) { return Probe::Error; }
void FrameExchange::requestStop() {}

#endif

}  // namespace rl
