// pbrt-v4 scenes (the subset listed in docs/scene-formats.md), parsed by hand.
#pragma once

#include <string>

#include "scene/scene.h"

namespace rl {

// Fills `scene` from a pbrt-v4 file and the files it Includes / Imports: camera, film resolution, shapes
// (trianglemesh, plymesh, bilinearmesh, sphere), object instances, materials mapped to raylab's models,
// imagemap textures, lights and area lights, Integrator maxdepth. Unsupported directives' features are
// warned about (file:line:column) and skipped; malformed text, bad values and missing files throw
// SceneError naming the file, line and column.
void loadPbrt(const std::string& path, Scene& scene);

}  // namespace rl
