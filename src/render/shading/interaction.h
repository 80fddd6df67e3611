// From a ray hit to the local surface description the integrators shade:
// position, geometric and shading normals, texture coordinates, material and
// the area light on the surface, plus the rules for spawning rays off it.
#pragma once

#include "accel/ray.h"
#include "core/rng.h"
#include "scene/scene_view.h"
#include "scene/texture.h"

namespace rl {

struct SurfaceHit {
    Vec3 position;
    Vec3 geometricNormal;  // unit, on the same side as the shading normal
    Vec3 shadingNormal;    // unit; front side = the side the material calls "outside"
    Vec2 uv;
    uint32_t material = 0;
    int32_t light = -1;
};

RL_HD RL_FORCE_INLINE SurfaceHit computeSurfaceHit(const SceneView& s, const Ray& ray, const Hit& hit) {
    SurfaceHit sh;
    sh.position = ray.origin + ray.dir * hit.t;
    sh.geometricNormal = normalize(hit.ng);  // from the ray caster: no vertex loads needed
    sh.shadingNormal = sh.geometricNormal;
    if (hit.prim < s.numTriangles) {
        float b0 = 1.f - hit.u - hit.v;
        sh.uv = Vec2(hit.u, hit.v);
        if (s.normals || s.uvs) {
            const uint32_t* idx = s.indices + 3 * hit.prim;
            if (s.normals) {
                Vec3 n = s.normals[idx[0]] * b0 + s.normals[idx[1]] * hit.u + s.normals[idx[2]] * hit.v;
                float len = length(n);
                if (len > 1e-8f) {
                    sh.shadingNormal = n / len;
                    // The winding decides nothing when vertex normals exist: they define the front side.
                    if (dot(sh.geometricNormal, sh.shadingNormal) < 0.f) sh.geometricNormal = -sh.geometricNormal;
                }
            }
            if (s.uvs) sh.uv = s.uvs[idx[0]] * b0 + s.uvs[idx[1]] * hit.u + s.uvs[idx[2]] * hit.v;
        }
        sh.material = s.triangleMaterial[hit.prim];
        sh.light = s.triangleLight[hit.prim];
    } else {
        const Sphere& sp = s.spheres[hit.prim - s.numTriangles];
        // Re-project onto the sphere: removes the error of origin + t * dir.
        sh.position = sp.center + sh.geometricNormal * sp.radius;
        Vec3 n = sh.geometricNormal;
        float phi = atan2f(n.y, n.x);
        sh.uv = Vec2((phi < 0.f ? phi + kTwoPi : phi) * kInvTwoPi, acosf(clampf(n.z, -1.f, 1.f)) * kInvPi);
        sh.material = sp.material;
        sh.light = sp.light;
    }
    return sh;
}

// Camera ray of pixel (px, py) through a film point sampled from the pixel filter (core/filter.h: filter
// importance sampling); *weight gets the sample's filter weight f / (pdf * integral f), 1 for box and tent.
// The unit box jitters uniformly in the pixel, as the thesis's renderers do. Uses dimensions 0 and 1.
RL_HD inline Ray cameraRay(const SceneView& s, Sampler& rng, uint32_t px, uint32_t py, float* weight = nullptr) {
    const PixelFilter& filter = s.camera.filter;
    float fx, fy, wx = 1.f, wy = 1.f;
    if (filter.isUnitBox()) {
        fx = float(px) + rng.next(), fy = float(py) + rng.next();
    } else {
        const float ux = rng.next(), uy = rng.next();
        fx = float(px) + 0.5f + filter.sample1(ux, wx);
        fy = float(py) + 0.5f + filter.sample1(uy, wy);
    }
    if (weight) *weight = wx * wy;
    Ray ray;
    ray.origin = s.camera.position;
    ray.dir = s.camera.directionThrough(fx, fy);
    return ray;
}

// Resolved diffuse reflectance (material colour times texture).
RL_HD inline Vec3 diffuseReflectance(const SceneView& s, const Material& m, const Vec2& uv) {
    return m.diffuseTexture >= 0 ? m.diffuse * sampleTextureBilinear(s, m.diffuseTexture, uv) : m.diffuse;
}

// Offset that moves a ray origin off the surface it starts on: relative to
// the coordinates' magnitude, since float error in a hit point grows with it.
RL_HD inline float surfaceOffset(const Vec3& p) { return 1e-4f * (1.f + maxComponent(vabs(p))); }

// Origin for a ray leaving the surface in direction `dir` (to the side of the geometric normal it points to).
RL_HD inline Vec3 offsetOrigin(const Vec3& p, const Vec3& ng, const Vec3& dir) {
    float e = surfaceOffset(p);
    return dot(dir, ng) >= 0.f ? p + ng * e : p - ng * e;
}

RL_HD inline Ray spawnRay(const Vec3& p, const Vec3& ng, const Vec3& dir) {
    Ray r;
    r.origin = offsetOrigin(p, ng, dir);
    r.dir = dir;
    r.tmin = 0.f;
    r.tmax = kInfinity;
    return r;
}

// Shadow ray from p toward a light sample at `distance` along the unit `dir` (kInfinity for infinite lights).
RL_HD inline Ray spawnShadowRay(const Vec3& p, const Vec3& ng, const Vec3& dir, float distance) {
    Ray r = spawnRay(p, ng, dir);
    if (distance < kInfinity) r.tmax = distance * (1.f - 1e-4f) - 2.f * surfaceOffset(p);
    return r;
}

}  // namespace rl
