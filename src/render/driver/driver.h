// The one progressive driver: runs any integrator of the catalog for a number
// of iterations or a time budget, records the RMSE against a reference at
// log-spaced times (the thesis's time-to-quality method, section 4.7), reports
// progress and collects the statistics. Features of the render loop
// (checkpoints, distributed reduction, report hooks) belong here.
#pragma once

#include <functional>
#include <vector>

#include "render/integrator.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace rl {

// A feature of the loop (checkpoint, live preview, distributed reduction) that is handed the film at a period
// of rendering time and once when the loop ends, so that it is written once and works for every algorithm,
// mapping and device. The film is up to date (Integrator::syncFilm) whenever a hook sees it.
struct LoopHook {
    double periodSeconds = 0.0;  // <= 0: only when the loop ends
    // last: the loop is over (iterations done, time up, or interrupted by RenderSettings::stop).
    std::function<void(const Film& film, const RenderStats& stats, bool last)> onFilm;
};

// Where a render resumes (a checkpoint, render/driver/checkpoint.h): the film after `iterations`
// iterations (its state is the integrator's carried state), the rendering time so far and the statistics'
// counters. RenderSettings::iterations and timeLimit then count these in.
struct RenderStart {
    Film film;
    uint32_t iterations = 0;
    double seconds = 0.0;
    uint64_t rays = 0, shadowRays = 0, droppedSamples = 0;
    std::vector<ConvergencePoint> curve;
};

struct LoopOptions {
    const RenderStart* start = nullptr;  // null: a fresh render
    // A distributed render (mpirun, render/driver/distributed.h): a rank whose next frame rank 0 has
    // waited for this long, with no message from it, is reported lost and the image so far is kept.
    double rankTimeoutSeconds = 60.0;
};

// Validates the settings (std::invalid_argument naming the option), prepares the integrator and runs it.
// A CUDA render without a GPU, or in a build without CUDA, throws DeviceUnavailable. Under mpirun the
// iterations are shared among the ranks (docs/distributed.md): rank 0 returns the image, progress and hooks
// run there only, and the other ranks return an empty image.
RenderResult renderProgressive(const Scene& scene, const RenderSettings& settings,
                               const ProgressCallback& progress = {}, const std::vector<LoopHook>& hooks = {},
                               const LoopOptions& options = {});

}  // namespace rl
