// glTF 2.0 scenes (.gltf with external or data: buffers, binary .glb), via tinygltf: the subset and the mapping
// to raylab's models are listed in docs/scene-formats.md.
#pragma once

#include <string>

#include "scene/scene.h"

namespace rl {

// Fills `scene` from a glTF 2.0 file: the default scene's node tree as mesh instances (one raylab mesh per
// triangle primitive, shared by the nodes that use its glTF mesh), metallic-roughness materials, emissive
// materials as area lights, KHR_lights_punctual lights and the first perspective camera. Unsupported features
// are warned about; malformed input throws SceneError naming the file and the JSON path.
void loadGltf(const std::string& path, Scene& scene);

}  // namespace rl
