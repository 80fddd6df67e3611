// glTF metallic-roughness materials as raylab's models (docs/scene-formats.md, glTF). raylab has no blend of
// a conductor and a dielectric, so a material is one or the other: metallic >= 0.5 a GGX rough conductor whose
// reflectance is the base colour, below a GGX plastic (a dielectric coat of IOR 1.5 over a Lambertian base of
// the base colour), the glTF BRDF's two limits (glTF 2.0 appendix B); glTF's alpha is roughness squared.
#include <cmath>
#include <string>

#include "scene/gltf_internal.h"

namespace rl::gltf {
namespace {

Vec3 colour3(const Context& c, const std::vector<double>& v, size_t n, const std::string& where) {
    if (v.size() != n) c.fail(where, "expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    const Vec3 r{float(v[0]), float(v[1]), float(v[2])};
    if (!isFiniteVec(r) || minComponent(r) < 0.f) c.fail(where, "must be finite and >= 0");
    return r;
}

float unitNumber(const Context& c, double v, const std::string& where) {
    if (!(v >= 0.0 && v <= 1.0)) c.fail(where, std::to_string(v) + " must lie in [0, 1]");
    return float(v);
}

// A number of a material extension's object ("KHR_materials_ior": {"ior": 1.4}), or `def`.
double extensionNumber(const tinygltf::Material& m, const char* extension, const char* key, double def) {
    auto it = m.extensions.find(extension);
    if (it == m.extensions.end() || !it->second.IsObject() || !it->second.Has(key)) return def;
    const tinygltf::Value& v = it->second.Get(key);
    return v.IsNumber() ? v.GetNumberAsDouble() : std::nan("");
}

Material convert(Context& c, const tinygltf::Material& gm, const std::string& where) {
    const tinygltf::PbrMetallicRoughness& pbr = gm.pbrMetallicRoughness;
    const std::string pw = where + ".pbrMetallicRoughness";
    const Vec3 base = colour3(c, pbr.baseColorFactor, 4, pw + ".baseColorFactor");
    const float metallic = unitNumber(c, pbr.metallicFactor, pw + ".metallicFactor");
    const float roughness = unitNumber(c, pbr.roughnessFactor, pw + ".roughnessFactor");
    const double ior = extensionNumber(gm, "KHR_materials_ior", "ior", 1.5);
    if (!(ior >= 1.0) || !std::isfinite(ior)) c.fail(where + ".extensions.KHR_materials_ior", "ior must be >= 1");
    int32_t texture = -1;
    if (pbr.baseColorTexture.index >= 0) {
        texture = textureFor(c, pbr.baseColorTexture.index, pw + ".baseColorTexture");
        if (pbr.baseColorTexture.texCoord != 0)
            c.warnAt(pw + ".baseColorTexture",
                     "texCoord " + std::to_string(pbr.baseColorTexture.texCoord) + " not supported, TEXCOORD_0 used");
    }
    if (pbr.metallicRoughnessTexture.index >= 0)
        c.warnAt(pw + ".metallicRoughnessTexture", "ignored: metallicFactor and roughnessFactor used throughout");
    if (gm.normalTexture.index >= 0 || gm.occlusionTexture.index >= 0)
        c.warnAt(where, "normal and occlusion textures ignored");
    if (gm.alphaMode != "OPAQUE") c.warnAt(where, "alphaMode " + gm.alphaMode + " ignored: rendered opaque");

    const bool metal = metallic >= 0.5f;
    if (metallic > 0.f && metallic < 1.f)
        c.warnAt(pw, "metallicFactor " + std::to_string(metallic) + " rendered as " +
                         (metal ? "a conductor (metallic 1)" : "a plastic (metallic 0)") +
                         ": raylab has no blend of the two");
    Material m;
    m.distribution = MicrofacetDistribution::GGX;
    m.alphaU = m.alphaV = roughness * roughness;
    m.twoSided = gm.doubleSided ? 1 : 0;  // single-sided glTF faces are culled from behind; raylab's are black
    if (metal) {
        // Fresnel is taken constant at the base colour (glTF's F0; Schlick's brightening towards grazing is
        // left out), since raylab's conductors take no texture a textured metal reflects the texture's mean.
        m.type = m.alphaU > 0.f ? BsdfType::RoughConductor : BsdfType::Mirror;
        m.conductorFresnel = 0;
        m.specular = base;
        if (texture >= 0) {
            c.warnAt(pw + ".baseColorTexture", "a conductor takes no texture: its mean colour is used");
            m.specular = base * meanTexel(c.scene, texture);
        }
    } else {
        m.type = BsdfType::Plastic;  // alpha 0 is raylab's smooth (delta) coat
        m.diffuse = base;
        m.diffuseTexture = texture;
        m.specular = Vec3(1.f);
        m.eta = float(ior);
    }
    if (const std::string problem = materialProblem(m); !problem.empty()) c.fail(where, problem);
    return m;
}

}  // namespace

uint32_t materialFor(Context& c, int index) {
    if (auto it = c.materials.find(index); it != c.materials.end()) return it->second;
    if (index < -1 || (index >= 0 && size_t(index) >= c.model.materials.size()))
        c.fail(at("materials", index), "does not exist (" + std::to_string(c.model.materials.size()) + " materials)");
    // No material: glTF's default material (3.9.6), all properties at their defaults: metallic 1, roughness 1.
    const tinygltf::Material none;
    const tinygltf::Material& gm = index < 0 ? none : c.model.materials[index];
    const std::string where = index < 0 ? std::string("default material") : at("materials", index);
    const Material m = convert(c, gm, where);
    return c.materials[index] = c.scene.addMaterial(m, gm.name.empty() ? where : gm.name);
}

Vec3 emissionOf(Context& c, int index) {
    if (index < 0) return Vec3(0.f);
    if (auto it = c.emission.find(index); it != c.emission.end()) return it->second;
    const tinygltf::Material& gm = c.model.materials.at(size_t(index));  // materialFor checked the index
    const std::string where = at("materials", index);
    Vec3 e = gm.emissiveFactor.empty() ? Vec3(0.f) : colour3(c, gm.emissiveFactor, 3, where + ".emissiveFactor");
    const double strength = extensionNumber(gm, "KHR_materials_emissive_strength", "emissiveStrength", 1.0);
    if (!(strength >= 0.0) || !std::isfinite(strength))
        c.fail(where + ".extensions.KHR_materials_emissive_strength", "emissiveStrength must be finite and >= 0");
    e *= float(strength);
    if (gm.emissiveTexture.index >= 0 && !isBlack(e)) {
        // raylab's area lights emit one radiance per triangle: the texture's mean stands for it.
        const int32_t t = textureFor(c, gm.emissiveTexture.index, where + ".emissiveTexture");
        if (t >= 0) {
            c.warnAt(where + ".emissiveTexture", "emission is uniform per triangle: the texture's mean is used");
            e *= meanTexel(c.scene, t);
        }
    }
    if (!isFiniteVec(e)) c.fail(where, "emission is not finite");
    return c.emission[index] = e;
}

}  // namespace rl::gltf
