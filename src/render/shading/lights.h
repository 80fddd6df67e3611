// Light sampling for every LightType, with the interface of SmallVCM's lights
// (Georgiev et al. 2012): direct-lighting samples toward a point ("Illuminate"),
// light-path origins ("Emit"), and the radiance a ray finds on an area light or
// in the background, each with the direct and the emission pdfs that MIS and
// VCM need. Header-only, host and device (no containers, virtuals or recursion).
//
// Conventions (docs/lights.md has the derivations):
//  - Light selection probability is never included: the integrator divides by it.
//  - emitLight uses (u0, u1) for the position and (u2, u3) for the direction, and
//    illuminateLight samples positions on a triangle with the same (u0, u1) warp.
//  - EmissionSample::radiance is the emitted quantity along `direction` in the
//    measure of emissionPdfW: L cos for area lights (SmallVCM's Emit), intensity
//    for point/spot, irradiance or radiance for infinite lights. A light path
//    therefore starts with throughput = radiance / emissionPdfW for every type.
//  - IlluminationSample::radiance for point and spot lights is intensity / distance^2
//    with directPdfW = 1 (SmallVCM instead returns the intensity with directPdfW =
//    distance^2); for directional lights it is the irradiance.
//  - Infinite lights emit from a disk of radius sceneRadius perpendicular to the
//    direction, tangent to the scene's bounding sphere: area pdf 1 / (pi R^2).
#pragma once

#include "core/sampling.h"
#include "scene/scene_view.h"
#include "scene/texture.h"

namespace rl {

struct IlluminationSample {
    Vec3 dirToLight{0.f};      // unit, from the receiving point toward the light
    float distance = 0.f;      // to the sampled point; kInfinity for infinite lights
    Vec3 radiance{0.f};        // arriving along -dirToLight, not divided by any pdf
    float directPdfW = 0.f;    // solid-angle density at the receiver (1 for delta lights)
    float emissionPdfW = 0.f;  // density of emitLight producing the same ray (area or disk pdf x direction pdf)
    float cosAtLight = 0.f;    // cosine at the light between its normal and -dirToLight (1: no surface)
};

struct EmissionSample {
    Vec3 position{0.f};
    Vec3 direction{0.f};       // unit, away from the light
    Vec3 radiance{0.f};        // includes cosAtLight: throughput = radiance / emissionPdfW
    float emissionPdfW = 0.f;  // joint density (area x solid angle; 1 for the position of delta lights)
    float directPdfA = 0.f;    // area density of illuminateLight choosing `position` (infinite: solid angle)
    float cosAtLight = 0.f;    // cosine between the light's normal and `direction` (1: no surface)
};

// --- Light selection ----------------------------------------------------------------------------------
// One light per sample (--light-select): uniformly (SmallVCM's rule, kept for exact comparisons with it)
// or in proportion to the light's emitted power (Light::powerPmf, scene/distribution.cpp). Every
// integrator selects through these functions, and the same probability of the same light enters every
// MIS weight (next-event estimation, emission found by BSDF sampling, light sub-path origins).
enum class LightSelection : uint32_t { Uniform, Power };

// The uniform rule (the many-light methods, src/vpl, use it alone).
RL_HD inline float lightSelectionPdf(const SceneView& s) { return s.numLights ? 1.f / float(s.numLights) : 0.f; }
RL_HD inline uint32_t selectLight(const SceneView& s, float u) {
    return uint32_t(minf(float(s.numLights - 1), floorf(u * float(s.numLights))));
}

RL_HD inline float lightSelectionPdf(const SceneView& s, LightSelection rule, uint32_t light) {
    return rule == LightSelection::Power ? s.lights[light].powerPmf : lightSelectionPdf(s);
}
// Power: the largest i with powerCdf[i] <= u, by bisection over the light array (u < 1 never reaches
// a light after the last of non-zero power, whose powerCdf is 2).
RL_HD inline uint32_t selectLight(const SceneView& s, LightSelection rule, float u) {
    if (rule == LightSelection::Uniform) return selectLight(s, u);
    uint32_t lo = 0, hi = s.numLights - 1;
    while (lo < hi) {
        uint32_t mid = (lo + hi + 1) >> 1;
        if (s.lights[mid].powerCdf <= u)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

// --- Helpers -------------------------------------------------------------------------------------------

// Spot profile (Mitsuba's spot emitter): 1 inside cosFalloffStart, 0 outside cosCutoff, linear in the
// angle between them: (theta_cutoff - theta) / (theta_cutoff - theta_start).
RL_HD inline float spotFalloff(const Light& l, float cosTheta) {
    if (cosTheta <= l.cosCutoff) return 0.f;
    if (cosTheta >= l.cosFalloffStart) return 1.f;
    float thetaCutoff = acosf(clampf(l.cosCutoff, -1.f, 1.f));
    float thetaStart = acosf(clampf(l.cosFalloffStart, -1.f, 1.f));
    return clampf((thetaCutoff - acosf(clampf(cosTheta, -1.f, 1.f))) / (thetaCutoff - thetaStart), 0.f, 1.f);
}

// Visible cap of a sphere light from a point at squared distance d2 from its centre: 1 - cos(theta_max)
// computed as sin^2 / (1 + cos) (no cancellation for small caps). False when the point is inside (or on)
// the sphere: the outward emitting side is then invisible.
RL_HD inline bool sphereLightCap(const Light& l, float d2, float& sin2Max, float& cosMax, float& oneMinusCosMax) {
    float r2 = l.radius * l.radius;
    if (!(d2 > r2 * (1.f + 1e-5f))) return false;
    sin2Max = r2 / d2;
    cosMax = safeSqrt(1.f - sin2Max);
    oneMinusCosMax = sin2Max / (1.f + cosMax);
    return true;
}

// Area density with which illuminateLight, called at `receiver`, picks `pointOnLight` on an area light
// (Triangle: 1 / area on the front side; Sphere: uniform cone pdf 1 / (2 pi (1 - cos theta_max)) times
// cos / dist^2). VCM needs it at the first vertex of a light path, where emitLight cannot know it.
RL_HD inline float areaLightDirectPdfA(const Light& l, const Vec3& pointOnLight, const Vec3& receiver) {
    if (l.type == LightType::Triangle) return dot(l.normal, receiver - pointOnLight) > 0.f ? 1.f / l.area : 0.f;
    if (l.type != LightType::Sphere) return 0.f;
    float sin2Max, cosMax, oneMinusCosMax;
    if (!sphereLightCap(l, lengthSquared(l.position - receiver), sin2Max, cosMax, oneMinusCosMax)) return 0.f;
    Vec3 n = normalize(pointOnLight - l.position);
    Vec3 w = pointOnLight - receiver;
    float dist2 = lengthSquared(w);
    float cosAtLight = -dot(n, w) / sqrtf(dist2);
    if (!(cosAtLight > 0.f) || !(dist2 > 0.f)) return 0.f;
    return cosAtLight / (kTwoPi * oneMinusCosMax * dist2);
}

// Largest i in [0, n) with cdf[i] <= u (cdf[0] = 0, cdf[n] = 1, u < 1): never an entry of zero mass.
RL_HD inline uint32_t searchCdf(const float* cdf, uint32_t n, float u) {
    uint32_t lo = 0, hi = n - 1;
    while (lo < hi) {
        uint32_t mid = (lo + hi + 1) >> 1;
        if (cdf[mid] <= u)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

// Environment map: radiance (nearest texel x light.radiance) along the world direction `dir` leaving the
// scene, and the solid-angle pdf of sampling it, p(w) = W H m[y] c_y[x] / (2 pi^2 sin theta) with the
// tables of scene/distribution.cpp. Map coordinates (Mitsuba 3): v = frame.toLocal(dir),
// u = atan2(v.x, -v.z) / (2 pi) in [0, 1), v_coord = acos(v.y) / pi, row 0 at v.y = +1.
RL_HD inline Vec3 envMapLookup(const SceneView& s, const Light& l, const Vec3& dir, float* pdfW) {
    const float* t = s.distributionData + l.envDistOffset;
    uint32_t w = uint32_t(t[0]), h = uint32_t(t[1]);
    Vec3 v = l.frame.toLocal(normalize(dir));
    float cosTheta = clampf(v.y, -1.f, 1.f);
    float sinTheta = sqrtf(v.x * v.x + v.z * v.z);
    float uc = atan2f(v.x, -v.z) * kInvTwoPi;
    if (uc < 0.f) uc += 1.f;
    float vc = acosf(cosTheta) * kInvPi;
    uint32_t x = uint32_t(minf(uc * float(w), float(w - 1)));
    uint32_t y = uint32_t(minf(vc * float(h), float(h - 1)));
    if (pdfW) {
        const float* rowPmf = t + 3 + 2 * h + size_t(y) * (2 * w + 1);
        float pdfUv = float(w) * float(h) * t[2 + y] * rowPmf[x];
        *pdfW = sinTheta > 0.f ? pdfUv / (2.f * kPi * kPi * sinTheta) : 0.f;
    }
    return fetchTexel(s, l.envTexture, int(x), int(y)) * l.radiance;
}

// Importance-samples a world direction from the environment map's tables (row from u0, column from u1,
// uniform inside the texel); returns the radiance of the sampled texel and its pdf. Radiance and pdf come
// from the sampled texel itself, not from a lookup of the direction, so a sample that rounding puts on a
// texel boundary is never lost (envMapLookup agrees everywhere else).
RL_HD inline Vec3 envMapSample(const SceneView& s, const Light& l, float u0, float u1, Vec3& dir, float& pdfW) {
    const float* t = s.distributionData + l.envDistOffset;
    uint32_t w = uint32_t(t[0]), h = uint32_t(t[1]);
    const float kOneMinusEps = 0.99999994f;
    u0 = clampf(u0, 0.f, kOneMinusEps);
    u1 = clampf(u1, 0.f, kOneMinusEps);
    const float* margCdf = t + 2 + h;
    uint32_t y = searchCdf(margCdf, h, u0);
    // dv > 0 keeps theta off the pole (u0 = 0 happens with probability 2^-24), where the pdf is infinite.
    float dv = clampf((u0 - margCdf[y]) / (margCdf[y + 1] - margCdf[y]), 1e-7f, kOneMinusEps);
    const float* rowPmf = t + 3 + 2 * h + size_t(y) * (2 * w + 1);
    const float* rowCdf = rowPmf + w;
    uint32_t x = searchCdf(rowCdf, w, u1);
    float du = clampf((u1 - rowCdf[x]) / (rowCdf[x + 1] - rowCdf[x]), 0.f, kOneMinusEps);
    float theta = kPi * (float(y) + dv) / float(h);
    float phi = kTwoPi * (float(x) + du) / float(w);
    float sinTheta = sinf(theta);
    Vec3 local(sinTheta * sinf(phi), cosf(theta), -sinTheta * cosf(phi));
    dir = normalize(l.frame.toWorld(local));
    pdfW = sinTheta > 0.f ? float(w) * float(h) * t[2 + y] * rowPmf[x] / (2.f * kPi * kPi * sinTheta) : 0.f;
    return fetchTexel(s, l.envTexture, int(x), int(y)) * l.radiance;
}

// Samples a direction toward a background light (Constant: uniform sphere; EnvMap: the tables), with its
// radiance and solid-angle pdf.
RL_HD inline Vec3 backgroundSample(const SceneView& s, const Light& l, float u0, float u1, Vec3& dirToLight,
                                   float& pdfW) {
    if (l.type == LightType::Constant) {
        dirToLight = sampleUniformSphere(u0, u1);
        pdfW = uniformSpherePdf();
        return l.radiance;
    }
    return envMapSample(s, l, u0, u1, dirToLight, pdfW);
}

// --- The four entry points ------------------------------------------------------------------------------

// Direct-lighting sample toward p (SmallVCM Illuminate). False when p cannot be lit by the light (back side,
// inside an emitting sphere, outside the spot cone, zero radiance).
RL_HD inline bool illuminateLight(const SceneView& s, const Light& l, const Vec3& p, float u0, float u1,
                                  IlluminationSample& out) {
    out = IlluminationSample();
    const float invDiskArea = 1.f / (kPi * s.sceneRadius * s.sceneRadius);
    switch (l.type) {
        case LightType::Triangle: {
            Vec2 b = sampleUniformTriangle(u0, u1);
            Vec3 q = l.p0 + l.e1 * b.x + l.e2 * b.y;
            Vec3 d = q - p;
            float dist2 = lengthSquared(d);
            if (!(dist2 > 0.f)) return false;
            out.distance = sqrtf(dist2);
            out.dirToLight = d / out.distance;
            out.cosAtLight = -dot(l.normal, out.dirToLight);
            if (!(out.cosAtLight > 0.f)) return false;
            out.radiance = l.radiance;
            out.directPdfW = pdfAtoW(1.f / l.area, out.distance, out.cosAtLight);  // dist^2 / (A cos)
            out.emissionPdfW = out.cosAtLight * kInvPi / l.area;
            break;
        }
        case LightType::Sphere: {
            // Uniform cone over the visible cap; the point follows from the angle alpha at the centre,
            // alpha = asin(sin(theta) / sin(theta_max)) - theta (pbrt-v4's construction, more precise
            // than intersecting the sampled ray with the sphere).
            Vec3 toCenter = l.position - p;
            float d2 = lengthSquared(toCenter);
            float sin2Max, cosMax, oneMinusCosMax;
            if (!sphereLightCap(l, d2, sin2Max, cosMax, oneMinusCosMax)) return false;
            float oneMinusCos = u0 * oneMinusCosMax;
            float cosTheta = 1.f - oneMinusCos;
            float sinTheta = safeSqrt(oneMinusCos * (2.f - oneMinusCos));
            float ratio = clampf(sinTheta / sqrtf(sin2Max), 0.f, 1.f);
            float alpha = maxf(asinf(ratio) - atan2f(sinTheta, cosTheta), 0.f);
            float phi = kTwoPi * u1;
            Frame f(toCenter / sqrtf(d2));  // z toward the centre; the normal has local z = -cos(alpha)
            Vec3 n = f.toWorld(Vec3(sinf(alpha) * cosf(phi), sinf(alpha) * sinf(phi), -cosf(alpha)));
            Vec3 q = l.position + n * l.radius;
            Vec3 d = q - p;
            out.distance = length(d);
            if (!(out.distance > 0.f)) return false;
            out.dirToLight = d / out.distance;
            // Front-facing by construction; rounding at the rim of the cap (u0 -> 1) can give cos <= 0.
            out.cosAtLight = maxf(-dot(n, out.dirToLight), 1e-6f);
            out.radiance = l.radiance;
            out.directPdfW = 1.f / (kTwoPi * oneMinusCosMax);
            out.emissionPdfW = out.cosAtLight * kInvPi / (4.f * kPi * l.radius * l.radius);
            break;
        }
        case LightType::Point:
        case LightType::Spot: {
            Vec3 d = l.position - p;
            float dist2 = lengthSquared(d);
            if (!(dist2 > 0.f)) return false;
            out.distance = sqrtf(dist2);
            out.dirToLight = d / out.distance;
            out.cosAtLight = 1.f;
            out.directPdfW = 1.f;
            if (l.type == LightType::Point) {
                out.radiance = l.radiance / dist2;
                out.emissionPdfW = uniformSpherePdf();
            } else {
                float falloff = spotFalloff(l, -dot(normalize(l.direction), out.dirToLight));
                out.radiance = l.radiance * (falloff / dist2);
                out.emissionPdfW = uniformConePdf(l.cosCutoff);
            }
            break;
        }
        case LightType::Directional:
            out.dirToLight = -normalize(l.direction);
            out.distance = kInfinity;
            out.radiance = l.radiance;
            out.directPdfW = 1.f;
            out.emissionPdfW = invDiskArea;
            out.cosAtLight = 1.f;
            break;
        case LightType::Constant:
        case LightType::EnvMap: {
            out.radiance = backgroundSample(s, l, u0, u1, out.dirToLight, out.directPdfW);
            if (!(out.directPdfW > 0.f)) return false;
            out.distance = kInfinity;
            out.emissionPdfW = out.directPdfW * invDiskArea;
            out.cosAtLight = 1.f;
            break;
        }
    }
    return !isBlack(out.radiance);
}

// Light-path origin (SmallVCM Emit); (u0, u1) choose the position, (u2, u3) the direction.
RL_HD inline bool emitLight(const SceneView& s, const Light& l, float u0, float u1, float u2, float u3,
                            EmissionSample& out) {
    out = EmissionSample();
    const float invDiskArea = 1.f / (kPi * s.sceneRadius * s.sceneRadius);
    switch (l.type) {
        case LightType::Triangle:
        case LightType::Sphere: {
            // Uniform area (triangle: square-root warp; sphere: uniform normal), cosine-weighted direction.
            Vec3 n;
            float invArea;
            if (l.type == LightType::Triangle) {
                Vec2 b = sampleUniformTriangle(u0, u1);
                out.position = l.p0 + l.e1 * b.x + l.e2 * b.y;
                n = l.normal;
                invArea = 1.f / l.area;
                out.directPdfA = invArea;
            } else {
                n = sampleUniformSphere(u0, u1);
                out.position = l.position + n * l.radius;
                invArea = 1.f / (4.f * kPi * l.radius * l.radius);
                // Cone sampling depends on the receiver: the uniform-area density stands in here; the true value
                // at the first hit x1 is areaLightDirectPdfA(l, position, x1).
                out.directPdfA = invArea;
            }
            Vec3 local = sampleCosineHemisphere(u2, u3);
            if (!(local.z > 0.f)) return false;
            out.direction = Frame(n).toWorld(local);
            out.cosAtLight = local.z;
            out.emissionPdfW = invArea * cosineHemispherePdf(local.z);
            out.radiance = l.radiance * local.z;
            break;
        }
        case LightType::Point:
            out.position = l.position;
            out.direction = sampleUniformSphere(u2, u3);
            out.emissionPdfW = uniformSpherePdf();
            out.directPdfA = 1.f;
            out.cosAtLight = 1.f;
            out.radiance = l.radiance;
            break;
        case LightType::Spot: {
            Vec3 axis = normalize(l.direction);
            Vec3 local = sampleUniformCone(u2, u3, l.cosCutoff);
            out.position = l.position;
            out.direction = Frame(axis).toWorld(local);
            out.emissionPdfW = uniformConePdf(l.cosCutoff);
            out.directPdfA = 1.f;
            out.cosAtLight = 1.f;
            out.radiance = l.radiance * spotFalloff(l, local.z);
            break;
        }
        case LightType::Directional: {
            Vec3 dir = normalize(l.direction);
            Frame f(dir);
            Vec2 disk = sampleConcentricDisk(u0, u1);
            out.position = s.sceneCenter + (f.x * disk.x + f.y * disk.y - dir) * s.sceneRadius;
            out.direction = dir;
            out.emissionPdfW = invDiskArea;
            out.directPdfA = 1.f;
            out.cosAtLight = 1.f;
            out.radiance = l.radiance;
            break;
        }
        case LightType::Constant:
        case LightType::EnvMap: {
            Vec3 toLight;
            float pdfW;
            out.radiance = backgroundSample(s, l, u2, u3, toLight, pdfW);
            if (!(pdfW > 0.f)) return false;
            Frame f(toLight);
            Vec2 disk = sampleConcentricDisk(u0, u1);
            out.position = s.sceneCenter + (f.x * disk.x + f.y * disk.y + toLight) * s.sceneRadius;
            out.direction = -toLight;
            out.emissionPdfW = pdfW * invDiskArea;
            out.directPdfA = pdfW;
            out.cosAtLight = 1.f;
            break;
        }
    }
    return !isBlack(out.radiance);
}

// Radiance of an area light (Triangle, Sphere) seen along rayDir at hitPoint on it; zero from the back.
// directPdfA: area density of illuminateLight choosing hitPoint from the ray origin. Sphere lights need
// rayOrigin for it (their cone pdf depends on the receiver); without it the uniform-area density is reported,
// which does NOT match illuminateLight.
RL_HD inline Vec3 areaLightRadiance(const SceneView& s, const Light& l, const Vec3& hitPoint, const Vec3& rayDir,
                                    float* directPdfA, float* emissionPdfW, const Vec3* rayOrigin = nullptr) {
    (void)s;
    if (directPdfA) *directPdfA = 0.f;
    if (emissionPdfW) *emissionPdfW = 0.f;
    if (l.type != LightType::Triangle && l.type != LightType::Sphere) return Vec3(0.f);
    Vec3 n = l.type == LightType::Triangle ? l.normal : normalize(hitPoint - l.position);
    float invArea = l.type == LightType::Triangle ? 1.f / l.area : 1.f / (4.f * kPi * l.radius * l.radius);
    float cosAtLight = -dot(n, normalize(rayDir));
    if (!(cosAtLight > 0.f)) return Vec3(0.f);
    if (directPdfA) {
        if (l.type == LightType::Triangle)
            *directPdfA = invArea;
        else
            *directPdfA = rayOrigin ? areaLightDirectPdfA(l, hitPoint, *rayOrigin) : invArea;
    }
    if (emissionPdfW) *emissionPdfW = invArea * cosAtLight * kInvPi;
    return l.radiance;
}

// Radiance of a background light (Constant, EnvMap) along a direction rayDir that left the scene.
RL_HD inline Vec3 backgroundRadiance(const SceneView& s, const Light& l, const Vec3& rayDir, float* directPdfW,
                                     float* emissionPdfW) {
    float pdfW = 0.f;
    Vec3 le(0.f);
    if (l.type == LightType::Constant) {
        pdfW = uniformSpherePdf();
        le = l.radiance;
    } else if (l.type == LightType::EnvMap) {
        le = envMapLookup(s, l, rayDir, &pdfW);
    }
    if (directPdfW) *directPdfW = pdfW;
    if (emissionPdfW) *emissionPdfW = pdfW * (1.f / (kPi * s.sceneRadius * s.sceneRadius));
    return le;
}

}  // namespace rl
