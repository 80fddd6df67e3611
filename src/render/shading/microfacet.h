// Anisotropic Beckmann and GGX microfacet distributions in the local shading frame (z = macro normal):
// the normal distribution D, the exact Smith Lambda of each, and the sampling of microfacet normals.
// References: Walter et al. 2007 "Microfacet Models for Refraction through Rough Surfaces" (D, G1, eqs.
// 25-34); Heitz 2014 "Understanding the Masking-Shadowing Function" (anisotropic Lambda, eqs. 72, 86);
// Heitz 2018 "Sampling the GGX Distribution of Visible Normals" (GGX sampling).
#pragma once

#include "core/vec.h"
#include "scene/material.h"

namespace rl {

// Below this roughness the lobes become numerically delta-like in single precision; clamping keeps the
// models finite (an alpha of 0 is not a smooth surface here: use Mirror / Dielectric for that).
constexpr float kMinMicrofacetAlpha = 1e-4f;

struct Microfacet {
    MicrofacetDistribution type = MicrofacetDistribution::GGX;
    float ax = 0.1f, ay = 0.1f;

    RL_HD Microfacet(MicrofacetDistribution t, float alphaU, float alphaV)
        : type(t), ax(maxf(alphaU, kMinMicrofacetAlpha)), ay(maxf(alphaV, kMinMicrofacetAlpha)) {}

    // D(h), normalized as int D(h) cos(theta_h) dw_h = 1. e = tan^2(theta) (cos^2(phi)/ax^2 + sin^2(phi)/ay^2).
    RL_HD float D(const Vec3& h) const {
        if (h.z <= 0.f) return 0.f;
        float z2 = h.z * h.z;
        float e = (sqr(h.x / ax) + sqr(h.y / ay)) / z2;
        float norm = kPi * ax * ay * z2 * z2;
        if (type == MicrofacetDistribution::Beckmann) return expf(-e) / norm;
        return 1.f / (norm * sqr(1.f + e));
    }

    // Smith Lambda(w) with the direction-dependent alpha(phi)^2 tan^2(theta) = (wx^2 ax^2 + wy^2 ay^2) / wz^2.
    // GGX: (-1 + sqrt(1 + alpha^2 tan^2)) / 2. Beckmann, with a = 1 / (alpha tan):
    // (erf(a) - 1) / 2 + exp(-a^2) / (2 a sqrt(pi)), written with erfc to avoid the cancellation at large a.
    RL_HD float lambda(const Vec3& w) const {
        float s2 = sqr(w.x * ax) + sqr(w.y * ay);
        if (s2 <= 0.f) return 0.f;
        float z2 = w.z * w.z;
        if (type == MicrofacetDistribution::GGX) return 0.5f * (-1.f + sqrtf(1.f + s2 / z2));
        float a = fabsf(w.z) / sqrtf(s2);
        const float kInvSqrtPi = 0.56418958354775628695f;
        return 0.5f * (expf(-a * a) * kInvSqrtPi / a - erfcf(a));
    }

    // Masking of direction w for microfacet normal h, with the chi+ of back-facing microfacets.
    RL_HD float G1(const Vec3& w, const Vec3& h) const {
        if (w.z == 0.f || dot(w, h) * w.z <= 0.f) return 0.f;
        return 1.f / (1.f + lambda(w));
    }
    // Separable masking-shadowing G = G1(wo) G1(wi) (Walter et al. 2007, eq. 23).
    RL_HD float G(const Vec3& wo, const Vec3& wi, const Vec3& h) const { return G1(wo, h) * G1(wi, h); }

    // Samples a microfacet normal (h.z > 0) for a direction w with w.z > 0. GGX: the visible normals,
    // density D_w(h) = G1(w, h) max(0, w.h) D(h) / w.z (Heitz 2018). Beckmann: D(h) cos(theta_h), the slope
    // being a 2D Gaussian of standard deviations ax / sqrt(2), ay / sqrt(2) (Walter 2005 / Ward 1992 warp).
    RL_HD Vec3 sampleH(const Vec3& w, float u0, float u1) const {
        if (type == MicrofacetDistribution::GGX) {
            // Stretch w to the alpha = 1 configuration, sample the projected hemisphere disk, unstretch.
            Vec3 v = normalize(Vec3(ax * w.x, ay * w.y, w.z));
            float len2 = v.x * v.x + v.y * v.y;
            Vec3 t1 = len2 > 0.f ? Vec3(-v.y, v.x, 0.f) * (1.f / sqrtf(len2)) : Vec3(1.f, 0.f, 0.f);
            Vec3 t2 = cross(v, t1);
            float r = sqrtf(u0), phi = kTwoPi * u1;
            float p1 = r * cosf(phi), p2 = r * sinf(phi);
            float s = 0.5f * (1.f + v.z);
            p2 = (1.f - s) * safeSqrt(1.f - p1 * p1) + s * p2;
            Vec3 n = p1 * t1 + p2 * t2 + safeSqrt(1.f - p1 * p1 - p2 * p2) * v;
            return normalize(Vec3(ax * n.x, ay * n.y, maxf(0.f, n.z)));
        }
        float r = sqrtf(-logf(1.f - u0)), phi = kTwoPi * u1;
        return normalize(Vec3(-r * ax * cosf(phi), -r * ay * sinf(phi), 1.f));
    }

    // Solid-angle density of sampleH(w, .) producing h (w.z > 0).
    RL_HD float pdfH(const Vec3& w, const Vec3& h) const {
        if (type == MicrofacetDistribution::GGX) {
            if (w.z <= 0.f) return 0.f;
            return G1(w, h) * maxf(0.f, dot(w, h)) * D(h) / w.z;
        }
        return D(h) * h.z;
    }
};

RL_HD inline Microfacet microfacetOf(const Material& m) { return Microfacet(m.distribution, m.alphaU, m.alphaV); }

}  // namespace rl
