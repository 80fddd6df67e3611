// A scene of ../shared/scenes loaded for a test (RAYLAB_SHARED_SCENES), quietly: geometry-only OBJs warn about
// their missing materials.
#pragma once

#include <memory>
#include <string>

#include "core/log.h"
#include "scene/scene_loader.h"

namespace rl {

inline std::unique_ptr<Scene> loadSharedScene(const std::string& relative) {
    const bool quiet = warningsQuiet();
    warningsQuiet() = true;
    auto s = std::make_unique<Scene>(loadScene(std::string(RAYLAB_SHARED_SCENES) + "/" + relative));
    warningsQuiet() = quiet;
    return s;
}

}  // namespace rl
