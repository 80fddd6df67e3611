// The progressive driver (render/driver/driver.h).
#include "render/driver/driver.h"

#include <chrono>
#include <string>
#include <thread>

#include "core/parallel.h"
#include "gpu/cuda_integrators.h"
#include "render/driver/distributed.h"
#include "render/driver/frame_gather.h"

namespace rl {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kFirstRmseSample = 0.05;  // seconds; then every x1.25 (log-spaced, thesis 4.7)
constexpr double kRmseSampleGrowth = 1.25;

struct Counters {
    uint64_t rays = 0, shadowRays = 0, dropped = 0;
};

// The driver's loop state shared by the one-process and the distributed loops: the film, the statistics,
// the RMSE samples, the hooks and the progress callback.
struct Loop {
    Loop(const RenderSettings& s, const ProgressCallback& p, const std::vector<LoopHook>& h, Integrator& i,
         RenderStats& r, Film f)
        : st(s), progress(p), hooks(h), integrator(i), stats(r), film(std::move(f)) {}
    const RenderSettings& st;
    const ProgressCallback& progress;
    const std::vector<LoopHook>& hooks;
    Integrator& integrator;
    RenderStats& stats;
    Film film;
    double rendering = 0.0, nextSample = kFirstRmseSample;
    std::vector<double> nextHook;  // rendering time of each hook's next call
    // What the integrator has counted in this process (an integrator may set rather than add its totals),
    // apart from the reported counters: those of a checkpoint, or rank 0's sums over the folded frames.
    Counters session;
    bool filmOnHost = false;  // rank 0 of a distributed render: the integrator holds a frame, not the film

    void startHooks() {
        for (const LoopHook& h : hooks)  // a period from now: a resumed render starts at its saved time
            nextHook.push_back(h.periodSeconds > 0 ? rendering + h.periodSeconds : -1.0);
    }
    void callHooks(bool last) {
        bool synced = false;
        for (size_t i = 0; i < hooks.size(); ++i) {
            const bool due = last || (nextHook[i] >= 0 && rendering >= nextHook[i]);
            if (!due || !hooks[i].onFilm) continue;
            if (!synced) {
                if (!filmOnHost) integrator.syncFilm(film);
                film.state = integrator.carriedState();
                synced = true;
            }
            hooks[i].onFilm(film, stats, last);
            while (nextHook[i] >= 0 && nextHook[i] <= rendering) nextHook[i] += hooks[i].periodSeconds;
        }
    }
    // Statistics, RMSE, progress and hooks after an iteration is in the film.
    void afterIteration(uint32_t iterations) {
        stats.iterations = iterations;
        stats.seconds = rendering;
        if (st.reference && rendering >= nextSample) {
            if (!filmOnHost) integrator.syncFilm(film);
            stats.curve.push_back({rendering, stats.iterations, diffImages(film.resolve(), *st.reference).rmse});
            while (nextSample <= rendering) nextSample *= kRmseSampleGrowth;
        }
        if (progress) progress(stats, st);
        callHooks(false);
    }
    // One iteration added to `into` by the integrator; returns what it counted, which is added to the
    // reported counters.
    Counters iterate(uint32_t it, Film& into) {
        const Counters reported{stats.rays, stats.shadowRays, stats.droppedSamples};
        stats.rays = session.rays, stats.shadowRays = session.shadowRays, stats.droppedSamples = session.dropped;
        integrator.iterate(it, into, stats);
        const Counters d{stats.rays - session.rays, stats.shadowRays - session.shadowRays,
                         stats.droppedSamples - session.dropped};
        session = {stats.rays, stats.shadowRays, stats.droppedSamples};
        stats.rays = reported.rays + d.rays, stats.shadowRays = reported.shadowRays + d.shadowRays;
        stats.droppedSamples = reported.dropped + d.dropped;
        return d;
    }
};

void singleProcessLoop(Loop& L, uint32_t first, uint64_t targetPaths) {
    for (uint32_t it = first;; ++it) {
        if (targetPaths ? L.film.paths >= targetPaths : L.rendering >= L.st.timeLimit) break;
        if (L.st.stop && L.st.stop->load() && it > first) {  // at least one iteration: an image to keep
            L.stats.interrupted = true;
            break;
        }
        const auto t0 = Clock::now();
        L.iterate(it, L.film);
        L.rendering += since(t0);
        L.afterIteration(it + 1);
    }
}

#if RAYLAB_HAVE_MPI
// Iteration it is rendered by rank (it - first) % size into a frame of its own, from zero; rank 0 adds the
// frames to the film in iteration order, which is the order one process adds them in, so the sums are the
// same bit for bit (docs/distributed.md).
void distributedLoop(Loop& L, uint32_t first, uint64_t targetPaths, uint64_t perIteration, double rankTimeout) {
    const JobInfo& job = distributedJob();
    const uint32_t n = uint32_t(job.size);
    const uint64_t pixels = L.film.pixels();
    if (perIteration > pixels)
        throw std::invalid_argument("a distributed render adds each frame from zero, so a frame of " +
                                    std::to_string(perIteration) +
                                    " paths (more than one per pixel) would round "
                                    "differently from one process: give --paths-per-frame <= width x height");
    // Iterations in all (a time budget: until rank 0 stops the job).
    const uint64_t startPaths = L.film.paths;  // a resumed PT mapping's last frame may have been cut short
    const uint64_t left = targetPaths > startPaths ? targetPaths - startPaths : 0;
    const uint64_t total64 = targetPaths ? first + (left + perIteration - 1) / perIteration : uint64_t(1) << 31;
    const uint32_t total = uint32_t(std::min<uint64_t>(total64, uint64_t(1) << 31));
    auto pathsBefore = [&](uint32_t it) {
        const uint64_t p = startPaths + uint64_t(it - first) * perIteration;
        return targetPaths ? std::min(p, targetPaths) : p;
    };
    FrameExchange ex(L.film.sum.size(), rankTimeout);
    Film frame(L.film.width, L.film.height);
    FrameMessage m;
    auto render = [&](uint32_t it) {  // into m
        std::fill(frame.sum.begin(), frame.sum.end(), 0.0);
        frame.paths = pathsBefore(it);
        L.integrator.loadFilm(frame);
        const Counters d = L.iterate(it, frame);
        L.integrator.syncFilm(frame);
        m.iteration = it;
        m.paths = frame.paths;
        m.rays = d.rays, m.shadowRays = d.shadowRays, m.dropped = d.dropped;
        m.sum = frame.sum;
    };

    if (job.rank != 0) {
        uint32_t sent = 0;
        double longest = 0.0;  // rank 0 may take a few of this rank's iterations to take a frame
        // Twice rank 0's patience (below): while rank 0 waits out a lost rank, the film cannot move on and
        // this rank's frames wait; it must not take rank 0 for lost before rank 0 has given up on the other.
        ex.setTimeout(2.0 * rankTimeout);
        for (uint32_t it = first + uint32_t(job.rank); it < total; it += n) {
            if (ex.stopReceived() || (L.st.stop && L.st.stop->load())) break;
            const auto t0 = Clock::now();
            render(it);
            longest = std::max(longest, since(t0));
            ex.setTimeout(2.0 * std::max(rankTimeout, 8.0 * longest));
            ex.send(m);
            ++sent;
        }
        ex.sendDone(sent);
        return;
    }

    // Rank 0 renders its share too and gathers the frames; it runs at most kMaxInFlight rounds ahead of the
    // film, as the others do.
    const auto start = Clock::now();
    const double startSeconds = L.rendering;
    FrameGather gather(ex, L.film, first, total, n);
    gather.rays = L.stats.rays, gather.shadowRays = L.stats.shadowRays, gather.dropped = L.stats.droppedSamples;
    L.filmOnHost = true;   // rank 0's own frames come and go through the integrator
    double longest = 0.0;  // rank 0's longest iteration: the timeout is at least 4 of those
    auto timeout = [&] { return std::max(rankTimeout, 4.0 * longest); };
    auto report = [&]() {  // the film's counters are those of the folded frames
        L.stats.rays = gather.rays, L.stats.shadowRays = gather.shadowRays, L.stats.droppedSamples = gather.dropped;
        L.rendering = startSeconds + since(start);
        if (gather.next() > L.stats.iterations) L.afterIteration(gather.next());
    };
    const uint32_t ahead = uint32_t(FrameExchange::kMaxInFlight) * n;
    DistributedTimes times;
    times.ranks = int(n);
    auto timed = [](double& seconds, auto&& f) {
        const auto t0 = Clock::now();
        f();
        seconds += since(t0);
    };
    auto pause = [&] { timed(times.wait, [] { std::this_thread::sleep_for(std::chrono::microseconds(200)); }); };
    bool ok = true;
    for (uint32_t it = first; it < total && ok; it += n) {
        if (!targetPaths && startSeconds + since(start) >= L.st.timeLimit) break;
        if (L.st.stop && L.st.stop->load() && gather.next() > first) {
            L.stats.interrupted = true;
            break;
        }
        while (ok && it >= gather.next() + ahead) {
            timed(times.gather, [&] { ok = gather.pump(gather.next() + ahead, since(start), timeout()); });
            report();
            if (ok && it >= gather.next() + ahead) pause();
        }
        if (!ok) break;
        const auto t0 = Clock::now();
        render(it);
        longest = std::max(longest, since(t0));
        times.render += since(t0);
        timed(times.gather, [&] {
            gather.addOwn(std::move(m));
            ok = gather.pump(gather.next() + ahead, since(start), timeout());
        });
        report();
    }
    // A time budget, an interruption or a failure stops the others after their current iteration; with a
    // number of iterations each renders its whole share (rank 0 may be done first). Each rank waits for the
    // stop after its last frame, so it is sent in any case, once all are in.
    const bool signalled = L.st.stop && L.st.stop->load();
    if (!targetPaths || L.stats.interrupted || signalled || !ok) ex.requestStop();
    // The others send what they have. After SIGINT / SIGTERM briefly: mpirun, which forwards them, kills
    // the job a second or two later, and the image must be written first.
    while (!gather.allDone()) {
        timed(times.gather, [&] { gather.drain(since(start), signalled ? std::min(timeout(), 0.5) : timeout()); });
        report();
        if (!gather.allDone()) pause();
    }
    ex.requestStop();  // no-op when sent above
    times.frames = gather.next() - first;
    setDistributedTimes(times);
    std::string failure = gather.failure();
    if (failure.empty() && targetPaths && gather.next() < total && !L.stats.interrupted)
        failure = "the job stopped at iteration " + std::to_string(gather.next());
    if (!failure.empty()) {
        L.stats.interrupted = true;
        setDistributedFailure(failure);
    }
    L.integrator.loadFilm(L.film);  // what rank 0 returns is the film, not its last frame
    report();
    L.stats.iterations = gather.next();
}
#endif

}  // namespace

RenderResult renderProgressive(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress,
                               const std::vector<LoopHook>& hooks, const LoopOptions& options) {
    validateSettings(st);
    const int width = scene.camera.width, height = scene.camera.height;
    if (st.reference && (st.reference->width != width || st.reference->height != height))
        throw std::invalid_argument("reference image is " + std::to_string(st.reference->width) + "x" +
                                    std::to_string(st.reference->height) + ", the render " + std::to_string(width) +
                                    "x" + std::to_string(height));
    const RenderStart* start = options.start;
    if (start && (start->film.width != width || start->film.height != height || start->iterations == 0))
        throw std::invalid_argument("the start film is " + std::to_string(start->film.width) + "x" +
                                    std::to_string(start->film.height) + ", the render " + std::to_string(width) + "x" +
                                    std::to_string(height));
    ThreadLimit limit(st.threads);
    RenderResult result;
    RenderStats& stats = result.stats;
    auto t0 = Clock::now();
    std::unique_ptr<Integrator> integrator = makeIntegrator(scene, st);
    stats.prepareSeconds = since(t0);
    stats.device =
        st.device == Device::Cuda
            ? "cuda: " + cudaDeviceDescription()
            : "cpu: " +
                  std::to_string(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)) +
                  " threads";

    Loop L(st, progress, hooks, *integrator, stats, Film(width, height));
    const uint64_t perIteration = integrator->pathsPerIteration(L.film.pixels());
    uint32_t first = 0;
    if (start) {
        const uint64_t most = uint64_t(start->iterations) * perIteration;
        if (start->film.paths > most || start->film.paths + perIteration <= most)
            throw std::invalid_argument(std::to_string(start->iterations) + " iterations of " +
                                        std::to_string(perIteration) + " paths cannot have given " +
                                        std::to_string(start->film.paths) + " paths");
        L.film = start->film;
        integrator->restoreState(start->film.state);
        integrator->loadFilm(L.film);
        first = start->iterations;
        L.rendering = start->seconds;
        stats.iterations = start->iterations;
        stats.seconds = start->seconds;
        stats.rays = start->rays;
        stats.shadowRays = start->shadowRays;
        stats.droppedSamples = start->droppedSamples;
        stats.curve = start->curve;
    }
    L.startHooks();
    const uint64_t targetPaths = uint64_t(st.iterations) * L.film.pixels();  // 0: until the time limit
#if RAYLAB_HAVE_MPI
    if (distributedJob().size > 1) {
        distributedLoop(L, first, targetPaths, perIteration, options.rankTimeoutSeconds);
        if (distributedJob().rank != 0) return result;  // rank 0 has the image
    } else
#endif
        singleProcessLoop(L, first, targetPaths);
    integrator->syncFilm(L.film);
    result.image = L.film.resolve();
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({L.rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});
    L.callHooks(true);  // after the last RMSE point: the hooks' last call sees the final statistics
    integrator->finish(stats);
    return result;
}

}  // namespace rl
