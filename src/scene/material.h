// Material description: one plain struct for every BSDF model, selected by
// `type` and evaluated by the switch in render/shading/bsdf.h (no virtual dispatch, so
// the same code runs on the GPU).
#pragma once

#include <cmath>
#include <string>

#include "core/vec.h"

namespace rl {

enum class BsdfType : uint32_t {
    Diffuse,          // Lambertian, constant or textured `diffuse`
    Phong,            // SmallVCM's material: diffuse + energy-normalized Phong lobe (`diffuse`, `specular`, `exponent`)
    Ward,             // anisotropic Ward (Walter 2005 normalization): `diffuse` + `specular`, `alphaU`, `alphaV`
    Mirror,           // perfect specular reflection; conductor Fresnel when `conductorFresnel` is set
    Dielectric,       // smooth glass with Fresnel, relative IOR `eta` (inside / outside)
    RoughConductor,   // microfacet conductor: `distribution`, `alphaU`, `alphaV`, complex IOR condEta + i condK
    RoughDielectric,  // microfacet dielectric (Walter et al. 2007), `eta`
    Plastic,          // Fresnel-weighted diffuse + specular coat (`alphaU` 0: smooth delta coat), `eta`
};

enum class MicrofacetDistribution : uint32_t { Beckmann, GGX };

struct Material {
    BsdfType type = BsdfType::Diffuse;
    MicrofacetDistribution distribution = MicrofacetDistribution::GGX;
    int32_t diffuseTexture = -1;         // index into SceneView::textures; multiplies `diffuse`
    uint32_t twoSided = 1;               // opaque BSDFs: 1 = same response from both sides, 0 = black from behind
    uint32_t conductorFresnel = 0;       // Mirror / RoughConductor: 1 = use condEta/condK, 0 = `specular` only
    Vec3 diffuse{0.8f};                  // diffuse reflectance (albedo)
    Vec3 specular{0.f};                  // Phong / Ward rho_s; reflectance scale of mirror, conductor, dielectric, coat
    Vec3 transmittance{1.f};             // dielectric transmittance scale
    float exponent = 1.f;                // Phong exponent n
    float alphaU = 0.1f, alphaV = 0.1f;  // roughness (Ward alpha; microfacet alpha along tangent / bitangent)
    float eta = 1.5f;                    // interior IOR / exterior IOR
    Vec3 condEta{0.2f}, condK{3.f};      // conductor complex index of refraction
};

// Empty if every parameter of m lies in its domain, else which does not: reflectances, transmittance and the
// conductor's complex IOR finite and >= 0, the Phong exponent and the roughnesses finite and >= 0, the
// dielectric IOR ratio finite and > 0. Every loader's materials pass through it (Scene::finalize; the Mitsuba
// loader also at the BSDF's line), so a negative or NaN parameter is an error, not a negative pixel.
inline std::string materialProblem(const Material& m) {
    auto colour = [](const Vec3& c, const char* what) -> std::string {
        for (int i = 0; i < 3; ++i)
            if (!std::isfinite(c[i]) || c[i] < 0.f)
                return std::string(what) + " (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " +
                       std::to_string(c.z) + ") must be finite and >= 0";
        return {};
    };
    for (const std::string& p :
         {colour(m.diffuse, "diffuse reflectance"), colour(m.specular, "specular reflectance"),
          colour(m.transmittance, "transmittance"), colour(m.condEta, "conductor eta"), colour(m.condK, "conductor k")})
        if (!p.empty()) return p;
    auto scalar = [](float v, const char* what, bool positive) -> std::string {
        if (std::isfinite(v) && (positive ? v > 0.f : v >= 0.f)) return {};
        return std::string(what) + " " + std::to_string(v) +
               (positive ? " must be finite and > 0" : " must be finite and >= 0");
    };
    for (const std::string& p :
         {scalar(m.exponent, "Phong exponent", false), scalar(m.alphaU, "roughness alpha_u", false),
          scalar(m.alphaV, "roughness alpha_v", false), scalar(m.eta, "index of refraction", true)})
        if (!p.empty()) return p;
    return {};
}

}  // namespace rl
