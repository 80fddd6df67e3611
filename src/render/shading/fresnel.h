// Fresnel reflectance of smooth interfaces (unpolarized light) and the
// geometric helpers of specular reflection / refraction used by render/shading/bsdf.h.
#pragma once

#include "core/vec.h"

namespace rl {

// Dielectric interface with relative IOR eta = eta_inside / eta_outside; cosI is the signed cosine of the
// incident direction with the interface normal (> 0: the direction lies outside). Returns F and the unsigned
// cosine of the transmitted direction (0 under total internal reflection, where F = 1); etaRatio receives
// eta_transmitted / eta_incident. Exact Fresnel equations, e.g. pbrt-v3 eq. 8.3-8.4.
RL_HD inline float fresnelDielectric(float cosI, float eta, float* cosT = nullptr, float* etaRatio = nullptr) {
    float e = cosI > 0.f ? eta : 1.f / eta;
    float ci = fabsf(cosI);
    if (ci > 1.f) ci = 1.f;
    if (etaRatio) *etaRatio = e;
    float sinT2 = (1.f - ci * ci) / (e * e);
    if (sinT2 >= 1.f) {
        if (cosT) *cosT = 0.f;
        return 1.f;
    }
    float ct = safeSqrt(1.f - sinT2);
    if (cosT) *cosT = ct;
    float rs = (ci - e * ct) / (ci + e * ct);
    float rp = (e * ci - ct) / (e * ci + ct);
    return 0.5f * (rs * rs + rp * rp);
}

// Conductor with complex relative IOR eta + i k, one channel. Exact unpolarized reflectance written with
// a^2 + b^2 = |n^2 - sin^2|, the standard closed form of the complex Fresnel equations (Born & Wolf 14.2;
// the same expression as pbrt-v3 FrConductor / Mitsuba fresnelConductorExact).
RL_HD inline float fresnelConductor1(float cosI, float eta, float k) {
    float c = clampf(fabsf(cosI), 0.f, 1.f);
    float c2 = c * c, s2 = 1.f - c2;
    float t0 = eta * eta - k * k - s2;
    float a2b2 = sqrtf(t0 * t0 + 4.f * eta * eta * k * k);  // a^2 + b^2
    float a = safeSqrt(0.5f * (a2b2 + t0));
    float t1 = a2b2 + c2, t2 = 2.f * a * c;
    float rs = (t1 - t2) / (t1 + t2);
    float t3 = a2b2 * c2 + s2 * s2, t4 = t2 * s2;
    float rp = rs * (t3 - t4) / (t3 + t4);
    return 0.5f * (rs + rp);
}

RL_HD inline Vec3 fresnelConductor(float cosI, const Vec3& eta, const Vec3& k) {
    return {fresnelConductor1(cosI, eta.x, k.x), fresnelConductor1(cosI, eta.y, k.y),
            fresnelConductor1(cosI, eta.z, k.z)};
}

// Hemispherical (cosine-weighted) average of the dielectric Fresnel reflectance for light arriving from the
// outside, Fdr = int F(cos) 2 cos dcos. The classical closed form of that integral for eta > 1 (exact, unlike
// the polynomial fits of d'Eon & Irving 2011 that Mitsuba uses; test_bsdf checks it against quadrature),
// evaluated in double because of the cancellation near eta = 1. For eta < 1
// the reciprocity relation eta^2 (1 - Fdr_int) = 1 - Fdr_ext gives Fdr(eta) = 1 - eta^2 (1 - Fdr(1/eta)).
RL_HD inline float fresnelDiffuseReflectance(float etaF) {
    double n = etaF;
    bool inverted = n < 1.0;
    if (inverted) n = 1.0 / n;
    if (n - 1.0 < 1e-6) return 0.f;
    double n2 = n * n, n4 = n2 * n2;
    double fdr = 0.5 + (n - 1.0) * (3.0 * n + 1.0) / (6.0 * (n + 1.0) * (n + 1.0)) +
                 n2 * (n2 - 1.0) * (n2 - 1.0) / ((n2 + 1.0) * (n2 + 1.0) * (n2 + 1.0)) * log((n - 1.0) / (n + 1.0)) -
                 2.0 * n * n2 * (n2 + 2.0 * n - 1.0) / ((n2 + 1.0) * (n4 - 1.0)) +
                 8.0 * n4 * (n4 + 1.0) / ((n2 + 1.0) * (n4 - 1.0) * (n4 - 1.0)) * log(n);
    if (inverted) fdr = 1.0 - (1.0 - fdr) / n2;
    return float(fdr);
}

// Mirror of w about the unit normal n (w and the result point away from the surface).
RL_HD inline Vec3 reflectAbout(const Vec3& w, const Vec3& n) { return 2.f * dot(w, n) * n - w; }

// Refraction of w through the interface with unit normal n, where cosI = dot(w, n) > 0, cosT the transmitted
// cosine and e = eta_transmitted / eta_incident (Snell's law in vector form, pbrt-v3 eq. 8.8).
RL_HD inline Vec3 refractAbout(const Vec3& w, const Vec3& n, float cosI, float cosT, float e) {
    return (cosI / e - cosT) * n - w / e;
}

}  // namespace rl
