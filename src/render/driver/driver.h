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

// Validates the settings (std::invalid_argument naming the option), prepares the integrator and runs it.
// A CUDA render without a GPU, or in a build without CUDA, throws DeviceUnavailable.
RenderResult renderProgressive(const Scene& scene, const RenderSettings& settings,
                               const ProgressCallback& progress = {}, const std::vector<LoopHook>& hooks = {});

}  // namespace rl
