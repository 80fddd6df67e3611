// The one progressive driver: runs any integrator of the catalog for a number
// of iterations or a time budget, records the RMSE against a reference at
// log-spaced times (the thesis's time-to-quality method, section 4.7), reports
// progress and collects the statistics. Features of the render loop
// (checkpoints, distributed reduction, report hooks) belong here.
#pragma once

#include "render/integrator.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace rl {

// Validates the settings (std::invalid_argument naming the option), prepares the integrator and runs it.
// A CUDA render without a GPU, or in a build without CUDA, throws DeviceUnavailable.
RenderResult renderProgressive(const Scene& scene, const RenderSettings& settings,
                               const ProgressCallback& progress = {});

}  // namespace rl
