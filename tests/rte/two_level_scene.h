// A two-level test scene shared by the RTE suites: McGuire's CornellBox-Original
// as world triangles plus 24 instances (rotated, non-uniformly scaled, one
// mirrored) of two Cornell-box meshes, and the same scene flattened to world
// space with the ids the two-level image reports.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/log.h"
#include "rte/rte_two_level.h"
#include "scene/scene_loader.h"

namespace rl {

inline Mat4 rteTestAffine(Vec3 axis, float angle, Vec3 scale, Vec3 move) {
    axis = normalize(axis);
    float c = cosf(angle), s = sinf(angle), k = 1.f - c;
    float r[3][3] = {{c + axis.x * axis.x * k, axis.x * axis.y * k - axis.z * s, axis.x * axis.z * k + axis.y * s},
                     {axis.y * axis.x * k + axis.z * s, c + axis.y * axis.y * k, axis.y * axis.z * k - axis.x * s},
                     {axis.z * axis.x * k - axis.y * s, axis.z * axis.y * k + axis.x * s, c + axis.z * axis.z * k}};
    Mat4 m;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m.m[i][j] = r[i][j] * scale[j];
        m.m[i][3] = move[i];
    }
    return m;
}

struct TwoLevelTestScene {
    std::unique_ptr<Scene> world, cornell, sphere;
    SceneView wv, mv[2];
    std::vector<RteMesh> meshes;
    std::vector<RteInstance> instances;
    std::vector<Vec3> pos;  // the flattened scene: world triangles unshared (ids 0..n-1), then each instance
    std::vector<uint32_t> idx;
    SceneView flat;

    TwoLevelTestScene() {
        auto load = [](const char* rel) {
            bool quiet = warningsQuiet();
            warningsQuiet() = true;
            auto s = std::make_unique<Scene>(loadScene(std::string(RAYLAB_SHARED_SCENES) + "/" + rel));
            warningsQuiet() = quiet;
            return s;
        };
        world = load("cornell-box-mcguire/CornellBox-Original.obj");
        cornell = load("cornell-box-mcguire/CornellBox-Original.obj");
        sphere = load("cornell-box-mcguire/CornellBox-Sphere.obj");
        wv = world->view(), mv[0] = cornell->view(), mv[1] = sphere->view();
        for (const SceneView& m : mv) meshes.push_back({m.positions, m.indices, m.numTriangles});
        pos.resize(3 * size_t(wv.numTriangles));
        for (uint32_t i = 0; i < 3 * wv.numTriangles; ++i) pos[i] = wv.positions[wv.indices[i]], idx.push_back(i);
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> u(-1.f, 1.f), sc(0.3f, 1.2f);
        for (int i = 0; i < 24; ++i) {
            RteInstance inst;
            inst.mesh = uint32_t(i % 2);
            Vec3 scale(sc(rng), sc(rng), sc(rng));
            if (i == 5) scale.x = -scale.x;  // mirrored: ng must follow the world-space winding
            inst.toWorld =
                rteTestAffine({u(rng), u(rng), u(rng)}, 3.f * u(rng), scale, Vec3(u(rng), u(rng), u(rng)) * 6.f);
            inst.firstId = uint32_t(idx.size() / 3);
            const SceneView& m = mv[inst.mesh];
            for (uint32_t k = 0; k < 3 * m.numTriangles; ++k) {
                idx.push_back(uint32_t(pos.size()));
                pos.push_back(inst.toWorld.transformPoint(m.positions[m.indices[k]]));
            }
            instances.push_back(inst);
        }
        flat.positions = pos.data(), flat.indices = idx.data(), flat.numTriangles = uint32_t(idx.size() / 3);
        flat.boundsMin = Vec3(kInfinity), flat.boundsMax = Vec3(-kInfinity);
        for (const Vec3& p : pos) flat.boundsMin = vmin(flat.boundsMin, p), flat.boundsMax = vmax(flat.boundsMax, p);
    }
    RteAccel build(RteAccelKind kind, const RteBuildOptions& o) const {
        return buildRteTwoLevel(wv, meshes, instances, kind, o);
    }
};

}  // namespace rl
