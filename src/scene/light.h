// Light description: one plain struct for every emitter, selected by `type`.
// The sampling routines a bidirectional integrator needs (illuminate, emit,
// radiance on hit, with direct and emission pdfs) are in render/shading/lights.h.
#pragma once

#include "core/vec.h"

namespace rl {

enum class LightType : uint32_t {
    Triangle,     // area light on one triangle; emits `radiance` on the side of `normal`
    Sphere,       // area light on a sphere (outward side)
    Point,        // `radiance` holds the intensity (W/sr)
    Spot,         // point light restricted to a cone around `direction`; `radiance` = intensity
    Directional,  // `radiance` holds the irradiance on a surface facing the light; travels along `direction`
    Constant,     // environment of constant `radiance`
    EnvMap,       // lat-long environment map (Mitsuba 3 convention), importance sampled; `radiance` scales it
};

struct Light {
    LightType type = LightType::Point;
    Vec3 radiance{0.f};
    // Triangle: vertices p0, p0+e1, p0+e2; unit front normal; area.
    Vec3 p0{0.f}, e1{0.f}, e2{0.f}, normal{0.f, 0.f, 1.f};
    float area = 0.f;
    // Point, Spot: position. Sphere: centre and radius.
    Vec3 position{0.f};
    float radius = 0.f;
    // Directional: the direction light travels. Spot: cone axis.
    Vec3 direction{0.f, 0.f, -1.f};
    float cosCutoff = 0.f, cosFalloffStart = 1.f;  // Spot: total cone and start of the smooth falloff
    // EnvMap: world-to-map rotation (rows of `frame` are the map's x, y, z axes in world space).
    Frame frame;
    int32_t envTexture = -1;      // texture with the lat-long radiance
    uint32_t envDistOffset = 0;   // offset into SceneView::distributionData (marginal + conditional CDFs)
    uint32_t shape = kInvalidId;  // Triangle: triangle index; Sphere: sphere index
    // Selection by power (--light-select power, render/shading/lights.h): this light's probability,
    // proportional to its emitted power, and the sum of the probabilities of the lights before it
    // (a CDF strided through the light array; 2 after the last light of non-zero power, never
    // reached). Filled by Scene::finalize (assignPowerSelection, scene/distribution.h).
    float powerPmf = 0.f, powerCdf = 0.f;
};

RL_HD inline bool isDeltaLight(const Light& l) {
    return l.type == LightType::Point || l.type == LightType::Spot || l.type == LightType::Directional;
}
RL_HD inline bool isInfiniteLight(const Light& l) {
    return l.type == LightType::Directional || l.type == LightType::Constant || l.type == LightType::EnvMap;
}

}  // namespace rl
