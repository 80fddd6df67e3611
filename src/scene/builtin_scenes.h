// Scenes defined in code: SmallVCM's four Cornell boxes (smallvcm:0 .. 3, as
// specified in shared/scenes/smallvcm-cornell/SCENE.md), a white furnace and
// the albedo-0.99 box of thesis Figure 4.8.
// Also the unit primitives (Mitsuba's rectangle, cube, disk) that the Mitsuba
// loader instances.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace rl {

struct BuiltinSceneInfo {
    std::string name;         // as accepted by loadBuiltinScene (furnace takes an optional ":albedo")
    std::string description;  // one line, for `raylab info` / --help
};

// Every built-in scene, in a stable order.
const std::vector<BuiltinSceneInfo>& builtinScenes();

// True when `spec` names a built-in scene family ("smallvcm:..." or "furnace[:...]"),
// valid or not; loadBuiltinScene then reports a bad variant.
bool isBuiltinSceneName(const std::string& spec);

// Fills `scene` (not finalized). smallvcm:N: 512x512, maxDepth 10 (SmallVCM's
// path length). furnace[:a]: closed cube [-1,1]^3 of two-sided diffuse albedo
// a (default 0.5) emitting L_e = 1 towards its inside, camera at the centre; a
// converged render is L_e / (1 - a) in every pixel. albedo-box[:a]: smallvcm:1
// with every diffuse and glossy surface grey diffuse of albedo a in [0, 1)
// (default 0.99), the mirror sphere kept. Throws SceneError for an
// unknown name or variant.
void loadBuiltinScene(const std::string& spec, Scene& scene);

// Unit primitives with triangleMaterial 0 and no normals. UVs follow raylab's
// convention (v = 0 at the bottom of the image); the rectangle's map textures
// as Mitsuba's do, the cube's span [0,1]^2 per face.
Mesh makeRectangleMesh();         // [-1,1]^2 in z = 0, front normal +z
Mesh makeCubeMesh();              // [-1,1]^3, front normals outward, 24 vertices
Mesh makeDiskMesh(int segments);  // unit disk in z = 0, front normal +z (no UVs)

}  // namespace rl
