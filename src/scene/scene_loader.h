// One entry point for every scene source: built-in names, .obj, .ply, .xml (Mitsuba 3), .pbrt, .gltf / .glb.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "scene/scene.h"

namespace rl {

struct LoadOptions {
    std::map<std::string, std::string> defines;  // Mitsuba <default> overrides (name -> value)
    bool requireCamera = false;                  // SceneError when the scene defines no camera
    // Extra lights added after loading and before finalize (the CLI's --env / --sun):
    std::optional<Vec3> envRadiance;             // constant environment radiance
    std::optional<std::pair<Vec3, Vec3>> sun;    // (direction travelled, irradiance)
    std::function<void(Scene&)> beforeFinalize;  // runs after the lights above, before finalize
};

// Loads `spec` (a built-in scene name such as smallvcm:1 or furnace:0.5, or a
// file chosen by its extension, case-insensitive: .obj, .ply, .xml), gives a
// scene without camera a default one framing its bounds (hasCamera stays
// false), adds the optional lights, then calls finalize(). Throws SceneError
// for a missing file, an unknown extension or bad content.
Scene loadScene(const std::string& spec, const LoadOptions& options = {});

// Appends a Constant light and/or a Directional light (direction normalized).
// Call before finalize.
void addDefaultLights(Scene& scene, const std::optional<Vec3>& envRadiance,
                      const std::optional<std::pair<Vec3 /*direction travelled*/, Vec3 /*irradiance*/>>& sun);

// True when the (not yet finalized) scene has any light: a Light, an emissive
// instance, triangle or sphere. For callers deciding on a default light in
// LoadOptions::beforeFinalize.
bool hasEmitters(const Scene& scene);

// Sets a 45-degree camera looking along -z at the front (+z side) of the
// scene's bounds so that they fill the image; keeps the camera's resolution.
void setDefaultCamera(Scene& scene);

}  // namespace rl
