// The progressive driver (render/driver/driver.h).
#include "render/driver/driver.h"

#include <chrono>
#include <string>

#include "core/parallel.h"
#include "gpu/cuda_integrators.h"

namespace rl {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kFirstRmseSample = 0.05;  // seconds; then every x1.25 (log-spaced, thesis 4.7)
constexpr double kRmseSampleGrowth = 1.25;

}  // namespace

RenderResult renderProgressive(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress,
                               const std::vector<LoopHook>& hooks) {
    validateSettings(st);
    const int width = scene.camera.width, height = scene.camera.height;
    if (st.reference && (st.reference->width != width || st.reference->height != height))
        throw std::invalid_argument("reference image is " + std::to_string(st.reference->width) + "x" +
                                    std::to_string(st.reference->height) + ", the render " + std::to_string(width) +
                                    "x" + std::to_string(height));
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

    Film film(width, height);
    const uint64_t targetPaths = uint64_t(st.iterations) * film.pixels();  // 0: until the time limit
    auto rmseNow = [&]() {
        integrator->syncFilm(film);
        return diffImages(film.resolve(), *st.reference).rmse;
    };
    double nextSample = kFirstRmseSample, rendering = 0.0;
    std::vector<double> nextHook;  // rendering time of each hook's next call
    for (const LoopHook& h : hooks) nextHook.push_back(h.periodSeconds > 0 ? h.periodSeconds : -1.0);
    auto callHooks = [&](bool last) {
        bool synced = false;
        for (size_t i = 0; i < hooks.size(); ++i) {
            const bool due = last || (nextHook[i] >= 0 && rendering >= nextHook[i]);
            if (!due || !hooks[i].onFilm) continue;
            if (!synced) integrator->syncFilm(film), synced = true;
            hooks[i].onFilm(film, stats, last);
            while (nextHook[i] >= 0 && nextHook[i] <= rendering) nextHook[i] += hooks[i].periodSeconds;
        }
    };
    for (uint32_t it = 0;; ++it) {
        if (targetPaths ? film.paths >= targetPaths : rendering >= st.timeLimit) break;
        if (st.stop && st.stop->load() && it > 0) {  // at least one iteration: an image to keep
            stats.interrupted = true;
            break;
        }
        t0 = Clock::now();
        integrator->iterate(it, film, stats);
        rendering += since(t0);
        stats.iterations = it + 1;
        stats.seconds = rendering;
        if (st.reference && rendering >= nextSample) {
            stats.curve.push_back({rendering, stats.iterations, rmseNow()});
            while (nextSample <= rendering) nextSample *= kRmseSampleGrowth;
        }
        if (progress) progress(stats, st);
        callHooks(false);
    }
    integrator->syncFilm(film);
    callHooks(true);
    result.image = film.resolve();
    if (st.reference && (stats.curve.empty() || stats.curve.back().iterations != stats.iterations))
        stats.curve.push_back({rendering, stats.iterations, diffImages(result.image, *st.reference).rmse});
    integrator->finish(stats);
    return result;
}

}  // namespace rl
