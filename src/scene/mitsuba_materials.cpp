// Mitsuba BSDFs and textures as raylab materials, with Mitsuba's tables of named indices of refraction
// and conductor presets.
#include <exception>
#include <string>
#include <utility>

#include "core/image.h"
#include "scene/mitsuba_internal.h"

namespace rl::mitsuba {
namespace {

// Mitsuba's named indices of refraction (dielectric int_ior / ext_ior), plus "glass".
const std::pair<const char*, float> kIors[] = {
    {"vacuum", 1.f},       {"helium", 1.000036f},        {"hydrogen", 1.000132f},
    {"air", 1.000277f},    {"carbon dioxide", 1.00045f}, {"water", 1.333f},
    {"acetone", 1.36f},    {"ethanol", 1.361f},          {"carbon tetrachloride", 1.461f},
    {"glycerol", 1.4729f}, {"benzene", 1.501f},          {"silicone oil", 1.52045f},
    {"bromine", 1.661f},   {"water ice", 1.31f},         {"fused quartz", 1.458f},
    {"pyrex", 1.47f},      {"acrylic glass", 1.49f},     {"polypropylene", 1.49f},
    {"bk7", 1.5046f},      {"sodium chloride", 1.544f},  {"amber", 1.55f},
    {"pet", 1.575f},       {"diamond", 2.419f},          {"glass", 1.5f},
};

// RGB complex IOR of Mitsuba's conductor presets (spectral data integrated to
// linear sRGB, as tabulated by Tungsten's ComplexIorData).
struct ConductorIor {
    const char* name;
    Vec3 eta, k;
};
const ConductorIor kConductors[] = {
    {"Ag", {0.1552646489f, 0.1167232965f, 0.1383806959f}, {4.8283433224f, 3.1222459278f, 2.1469504455f}},
    {"Al", {1.6574599595f, 0.8803689579f, 0.5212287346f}, {9.2238691996f, 6.2695232477f, 4.8370012281f}},
    {"Au", {0.1431189557f, 0.3749570432f, 1.4424785571f}, {3.9831604247f, 2.3857207478f, 1.6032152899f}},
    {"Cr", {4.3696828663f, 2.9167024892f, 1.6547005413f}, {5.2064337956f, 4.2313645277f, 3.7549467933f}},
    {"Cu", {0.2004376970f, 0.9240334304f, 1.1022119527f}, {3.9129485033f, 2.4528477015f, 2.1421879552f}},
};

}  // namespace

// A number, or one of Mitsuba's named indices of refraction.
float Loader::getIor(Node n, const char* name, float def) const {
    Node p = prop(n, name);
    if (!p) return def;
    if (std::string(p.name()) != "string") return parseNumber(p, p.attribute("value").value(), name);
    std::string s = lower(p.attribute("value").value());
    for (const auto& [k, v] : kIors)
        if (s == k) return v;
    fail(p, "unknown index of refraction '" + s + "'");
}

// ---- textures
ColorOrTexture Loader::getColorOrTexture(Node n, const char* name, Vec3 def) {
    Node p = prop(n, name);
    if (!p) {  // an unnamed <ref> to a texture also counts for the main parameter
        return {def, -1};
    }
    Node t = resolve(p);
    if (std::string(t.name()) == "texture") {
        int32_t id = texture(t);
        return id >= 0 ? ColorOrTexture{Vec3(1.f), id} : ColorOrTexture{def, -1};
    }
    return {colorValue(t), -1};
}

int32_t Loader::loadTexture(Node n, const std::string& file) {
    auto it = texturesByFile_.find(file);
    if (it != texturesByFile_.end()) return it->second;
    Image img;
    try {
        img = loadImage(file);
    } catch (const std::exception& e) {
        fail(n, e.what());
    }
    Texture t;
    t.name = file;
    t.width = uint32_t(img.width);
    t.height = uint32_t(img.height);
    t.rgb = std::move(img.rgb);
    return texturesByFile_[file] = int32_t(scene_.addTexture(std::move(t)));
}

int32_t Loader::texture(Node t) {
    std::string type = t.attribute("type").value();
    if (type != "bitmap") {
        warnAt(t, "unsupported texture '" + type + "', using a constant");
        return -1;
    }
    if (prop(t, "to_uv")) warnAt(t, "texture to_uv is not supported, ignored");
    return loadTexture(t, resolveFile(t, getString(t, "filename", ""), "texture file"));
}

// ---- BSDFs
Node Loader::nestedBsdf(Node n, bool warnSecond) const {
    Node found;
    for (Node c : n.children()) {
        if (c.type() != pugi::node_element) continue;
        std::string tag = c.name();
        if (tag != "bsdf" && !(tag == "ref" && std::string(resolve(c).name()) == "bsdf")) continue;
        if (!found)
            found = c;
        else if (warnSecond)
            warnAt(c, "second BSDF of '" + std::string(n.attribute("type").value()) +
                          "' not supported, the first is used on both sides");
    }
    return found;
}

void Loader::setRoughness(Node n, Material& m, float def) {
    float a = getFloat(n, "alpha", def);
    m.alphaU = getFloat(n, "alpha_u", a);
    m.alphaV = getFloat(n, "alpha_v", a);
    std::string d = lower(getString(n, "distribution", "beckmann"));
    if (d == "ggx")
        m.distribution = MicrofacetDistribution::GGX;
    else if (d == "beckmann")
        m.distribution = MicrofacetDistribution::Beckmann;
    else
        fail(prop(n, "distribution"), "unknown microfacet distribution '" + d + "'");
}

void Loader::setConductor(Node n, Material& m) {
    m.specular = getColor(n, "specular_reflectance", Vec3(1.f));
    std::string name = getString(n, "material", "none");
    if (prop(n, "eta") || prop(n, "k")) {
        m.conductorFresnel = 1;
        m.condEta = getColor(n, "eta", Vec3(0.f));
        m.condK = getColor(n, "k", Vec3(1.f));
        return;
    }
    if (name == "none") {
        m.conductorFresnel = 0;  // Mitsuba's ideal 100% mirror
        return;
    }
    for (const ConductorIor& c : kConductors)
        if (name == c.name) {
            m.conductorFresnel = 1, m.condEta = c.eta, m.condK = c.k;
            return;
        }
    warnAt(prop(n, "material"), "conductor preset '" + name +
                                    "' not tabulated (have Ag Al Au Cr Cu none); "
                                    "using an ideal mirror");
    m.conductorFresnel = 0;
}

Material Loader::parseBsdf(Node n, int depth) {
    if (depth > 16) fail(n, "BSDF nesting too deep (cyclic references?)");
    n = resolve(n);
    std::string type = n.attribute("type").value();
    Material m;
    m.twoSided = 0;  // Mitsuba BSDFs are one-sided unless wrapped in twosided
    if (type == "twosided" || type == "mask" || type == "bumpmap" || type == "normalmap") {
        Node inner = nestedBsdf(n, type == "twosided");
        if (!inner) fail(n, "'" + type + "' without a nested BSDF");
        if (type != "twosided") warnAt(n, "'" + type + "' is not supported, using its nested BSDF");
        m = parseBsdf(inner, depth + 1);
        if (type == "twosided") m.twoSided = 1;
        return m;
    }
    if (type == "diffuse") {
        m.type = BsdfType::Diffuse;
        ColorOrTexture r = getColorOrTexture(n, "reflectance", Vec3(0.5f));
        m.diffuse = r.value, m.diffuseTexture = r.texture;
    } else if (type == "conductor" || type == "roughconductor") {
        m.type = type == "conductor" ? BsdfType::Mirror : BsdfType::RoughConductor;
        setConductor(n, m);
        if (type == "roughconductor") setRoughness(n, m, 0.1f);
    } else if (type == "dielectric" || type == "thindielectric" || type == "roughdielectric") {
        m.type = type == "roughdielectric" ? BsdfType::RoughDielectric : BsdfType::Dielectric;
        if (type == "thindielectric") warnAt(n, "thindielectric is approximated by a solid dielectric");
        m.eta = getIor(n, "int_ior", 1.5046f) / getIor(n, "ext_ior", 1.000277f);
        m.specular = getColor(n, "specular_reflectance", Vec3(1.f));
        m.transmittance = getColor(n, "specular_transmittance", Vec3(1.f));
        if (type == "roughdielectric") setRoughness(n, m, 0.1f);
    } else if (type == "plastic" || type == "roughplastic") {
        m.type = BsdfType::Plastic;
        ColorOrTexture r = getColorOrTexture(n, "diffuse_reflectance", Vec3(0.5f));
        m.diffuse = r.value, m.diffuseTexture = r.texture;
        m.specular = getColor(n, "specular_reflectance", Vec3(1.f));
        m.eta = getIor(n, "int_ior", 1.49f) / getIor(n, "ext_ior", 1.000277f);
        if (type == "roughplastic")
            setRoughness(n, m, 0.1f);
        else
            m.alphaU = m.alphaV = 0.f;
    } else if (type == "phong") {  // Mitsuba 0.6
        m.type = BsdfType::Phong;
        ColorOrTexture r = getColorOrTexture(n, "diffuseReflectance", Vec3(0.5f));
        m.diffuse = r.value, m.diffuseTexture = r.texture;
        m.specular = getColor(n, "specularReflectance", Vec3(0.2f));
        m.exponent = getFloat(n, "exponent", 30.f);
    } else {
        warnAt(n, "unsupported BSDF '" + type + "', using a diffuse 0.5");
        m.type = BsdfType::Diffuse;
        m.diffuse = Vec3(0.5f);
    }
    return m;
}

uint32_t Loader::materialFor(Node n) {
    n = resolve(n);
    auto it = materials_.find(n.internal_object());
    if (it != materials_.end()) return it->second;
    Material m = parseBsdf(n);
    if (const std::string problem = materialProblem(m); !problem.empty()) fail(n, problem);
    std::string name = n.attribute("id").value();
    if (name.empty()) name = std::string(n.attribute("type").value()) + "@" + std::to_string(lineAt(n.offset_debug()));
    return materials_[n.internal_object()] = scene_.addMaterial(m, name);
}

uint32_t Loader::defaultMaterial() {
    if (defaultMaterial_ < 0) {
        Material m;  // Mitsuba's implicit BSDF: one-sided diffuse 0.5
        m.diffuse = Vec3(0.5f);
        m.twoSided = 0;
        defaultMaterial_ = int(scene_.addMaterial(m, "default"));
    }
    return uint32_t(defaultMaterial_);
}

}  // namespace rl::mitsuba
