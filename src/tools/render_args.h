// What `raylab render` makes of its parsed options (render_command.cpp), shared with the Python module's
// raylab.render() (python/bind_render.cpp), so that both validate and report a render the same way.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "render/settings.h"
#include "scene/scene.h"
#include "tools/commands.h"

namespace rl {

// The settings of these options, every name parsed by the catalog (std::invalid_argument naming the option).
RenderSettings renderSettingsOf(const RenderOptions& o);
// Options given to `cmd` that do not apply to the settings' algorithm are refused, not silently ignored.
void refuseInapplicable(const CLI::App* cmd, const RenderSettings& st);
// The statistics `raylab render --stats` writes.
nlohmann::json renderStatsJson(const RenderOptions& o, const RenderSettings& st, const Scene& scene,
                               const RenderStats& s);

}  // namespace rl
