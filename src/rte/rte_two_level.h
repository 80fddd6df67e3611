// Two-level RTE hierarchy (thesis line 2452): each leaf of the top tree holds
// either triangles or one instance, a transformation and a pointer to a bottom
// tree. All trees go into one image (layout in rte_accel.h and docs/rte.md).
#pragma once

#include <vector>

#include "rte/rte_accel.h"
#include "scene/scene.h"

namespace rl {

struct RteMesh {  // object-space triangles of a bottom tree
    const Vec3* positions = nullptr;
    const uint32_t* indices = nullptr;
    uint32_t numTriangles = 0;
};

struct RteInstance {
    uint32_t mesh = 0;     // index into the meshes
    Mat4 toWorld;          // affine, invertible
    uint32_t firstId = 0;  // global id of the mesh's triangle 0 in this instance
};

// Top tree over the world triangles of `world` (ids as there, or worldIds[i] for triangle i when given) and the
// instances; one bottom tree per mesh, shared by its instances. Bottom trees are capped so that a top path
// plus a bottom path fit a stack of options.maxDepth - 1 entries (the unit's stack holds both levels).
RteAccel buildRteTwoLevel(const SceneView& world, const std::vector<RteMesh>& meshes,
                          const std::vector<RteInstance>& instances, RteAccelKind kind,
                          const RteBuildOptions& options = {}, const uint32_t* worldIds = nullptr);

// Whether a finalized scene places some mesh (with triangles) more than once: a Mitsuba shapegroup
// instanced several times, or one OBJ/PLY file or primitive shape used by several shapes.
bool rteSceneHasInstancing(const Scene& scene);

struct RteSceneTwoLevel {
    RteAccel accel;
    uint32_t bottomTrees = 0, worldTriangles = 0;  // instances: accel.numInstances
};
// The two-level image of a finalized scene: every placement of a mesh placed more than once is an
// instance (its kept triangles in Scene::finalize's order, so hit ids are scene.view()'s primitive ids);
// the triangles of meshes placed once are world triangles of the top tree.
RteSceneTwoLevel buildRteSceneTwoLevel(const Scene& scene, RteAccelKind kind, const RteBuildOptions& options = {});

}  // namespace rl
