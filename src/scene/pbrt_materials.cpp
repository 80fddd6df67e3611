// pbrt-v4 materials as raylab's models (one warning per kind where they differ), imagemap textures for
// reflectances, pbrt's named spectra for metals and glasses, and RGB from spectra and blackbodies.
#include <cmath>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>

#include "core/image.h"
#include "scene/pbrt_internal.h"

namespace rl::pbrt {
namespace {

// RGB complex IOR of pbrt's "metal-*" spectra: the same measured data integrated to linear sRGB as the
// Mitsuba loader's presets (Tungsten's ComplexIorData).
struct NamedConductor {
    const char* name;
    Vec3 eta, k;
};
const NamedConductor kConductors[] = {
    {"Ag", {0.1552646489f, 0.1167232965f, 0.1383806959f}, {4.8283433224f, 3.1222459278f, 2.1469504455f}},
    {"Al", {1.6574599595f, 0.8803689579f, 0.5212287346f}, {9.2238691996f, 6.2695232477f, 4.8370012281f}},
    {"Au", {0.1431189557f, 0.3749570432f, 1.4424785571f}, {3.9831604247f, 2.3857207478f, 1.6032152899f}},
    {"Cu", {0.2004376970f, 0.9240334304f, 1.1022119527f}, {3.9129485033f, 2.4528477015f, 2.1421879552f}},
};

// pbrt's "glass-*" spectra at the Fraunhofer d line (587.6 nm): raylab's dielectric has one IOR, so the
// dispersion the spectra describe is dropped (warned). Values: the Schott catalogue's n_d.
const std::pair<const char*, float> kGlasses[] = {
    {"glass-BK7", 1.5168f}, {"glass-BAF10", 1.6700f}, {"glass-FK51A", 1.4866f}, {"glass-LASF9", 1.8503f},
    {"glass-F5", 1.6727f},  {"glass-F10", 1.7283f},   {"glass-F11", 1.7847f},
};

// A spectrum given as (wavelength, value) pairs: raylab renders RGB, so only a constant one has a meaning.
float constantSpectrum(const Param& p) {
    for (size_t i = 3; i < p.numbers.size(); i += 2)
        if (p.floats[i] != p.floats[1])
            fail(p.loc, p.decl() +
                            ": raylab renders in RGB and takes only constant spectra (all values equal); give "
                            "an \"rgb\" value instead");
    return p.floats[1];
}

Vec3 conductorSpectrum(const Param& p, bool eta) {
    if (p.strings.empty()) return unboundedOf(p);
    const std::string& s = p.strings[0];
    const std::string suffix = eta ? "-eta" : "-k";
    for (const NamedConductor& c : kConductors)
        if (s == std::string("metal-") + c.name + suffix) return eta ? c.eta : c.k;
    fail(p.loc, p.decl() + ": named spectrum \"" + s +
                    "\" is not tabulated (have metal-Ag, metal-Al, metal-Au, "
                    "metal-Cu with -eta and -k); give an \"rgb\" value");
}

float srgbEncode(float x) { return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.f / 2.4f) - 0.055f; }

}  // namespace

Vec3 unboundedOf(const Param& p) {
    if (p.type == "rgb") return Vec3(p.floats[0], p.floats[1], p.floats[2]);
    if (p.type == "spectrum" && p.strings.empty()) return Vec3(constantSpectrum(p));
    if (p.type == "spectrum")
        fail(p.loc, p.decl() + ": named or file spectrum \"" + p.strings[0] +
                        "\" is not supported here; give an "
                        "\"rgb\" value");
    fail(p.loc, p.decl() + ": a blackbody is an emission spectrum; give an \"rgb\" value");
}

Vec3 illuminantOf(const Param& p) {
    if (p.type == "rgb") return unboundedOf(p);
    if (p.type == "blackbody") {
        float t = p.floats[0];
        if (!(t > 0.f)) fail(p.loc, p.decl() + ": the temperature must be > 0 kelvin");
        return blackbodyRgb(t);
    }
    // pbrt-v4 scales every light's spectrum to 1 nit, so a constant spectrum's value cancels: white.
    if (p.strings.empty()) return constantSpectrum(p) > 0.f ? Vec3(1.f) : Vec3(0.f);
    if (p.strings[0] == "stdillum-D65") return Vec3(1.f);  // sRGB's white point
    fail(p.loc, p.decl() + ": named or file spectrum \"" + p.strings[0] +
                    "\" is not supported for lights (have "
                    "stdillum-D65); give \"rgb\" or \"blackbody\"");
}

void Loader::buildTexture(const std::string& name, TextureDef& t) {
    t.built = true;
    const Params& p = t.params;
    const std::string where = "Texture \"" + name + "\"";
    if (t.type == "constant") {
        const Param* v = p.find("value", "rgb spectrum");
        t.scale = v ? unboundedOf(*v) : Vec3(1.f);
        reportUnused(p, where);
        return;
    }
    if (t.type != "imagemap") {
        warnOnce("texture:" + t.type, t.loc,
                 where + ": texture type \"" + t.type + "\" is not supported, the material's default value is used");
        t.scale = Vec3(-1.f);  // marks "use the default"
        return;
    }
    t.scale = Vec3(p.getFloat("scale", 1.f));
    if (p.getBool("invert", false)) fail(t.loc, where + ": \"invert\" is not supported");
    std::string encoding = p.getString("encoding", "sRGB");
    for (const char* k : {"uscale", "vscale", "udelta", "vdelta"})
        if (p.has(k) && p.getFloat(k, 0.f) != (k[1] == 's' ? 1.f : 0.f))
            warnOnce("uvmapping", t.loc, where + ": uscale / vscale / udelta / vdelta are not supported, ignored");
    std::string mapping = p.getString("mapping", "uv"), wrap = p.getString("wrap", "repeat");
    if (mapping != "uv") warnOnce("mapping", t.loc, where + ": mapping \"" + mapping + "\" is not supported, uv used");
    if (wrap != "repeat") warnOnce("wrap", t.loc, where + ": wrap \"" + wrap + "\" is not supported, repeat used");
    p.getString("filter", ""), p.getFloat("maxanisotropy", 8.f), p.getString("filename", "");
    reportUnused(p, where);

    auto it = imageTextures_.find(t.file + "|" + encoding);
    if (it != imageTextures_.end()) {
        t.texture = it->second;
        return;
    }
    Image img;
    try {
        img = loadImage(t.file);
    } catch (const std::exception& e) {
        fail(t.loc, e.what());
    }
    // raylab decodes 8-bit files as sRGB, pbrt's default; other encodings re-encode first.
    std::string ext = std::filesystem::path(t.file).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    const bool eightBit = ext == ".png" || ext == ".jpg" || ext == ".jpeg";
    if (eightBit && encoding != "sRGB") {
        float gamma = 1.f;
        if (encoding.rfind("gamma ", 0) == 0) {
            gamma = std::strtof(encoding.c_str() + 6, nullptr);
            if (!(gamma > 0.f) || !std::isfinite(gamma)) fail(t.loc, where + ": bad encoding \"" + encoding + "\"");
        } else if (encoding != "linear") {
            fail(t.loc, where + ": encoding must be sRGB, linear or \"gamma <g>\", got \"" + encoding + "\"");
        }
        for (float& v : img.rgb) v = std::pow(srgbEncode(v), gamma);
    }
    Texture tex;
    tex.name = t.file;
    tex.width = uint32_t(img.width), tex.height = uint32_t(img.height);
    tex.rgb = std::move(img.rgb);
    t.texture = int32_t(scene_.addTexture(std::move(tex)));
    imageTextures_[t.file + "|" + encoding] = t.texture;
}

Loader::Reflectance Loader::reflectance(const Params& p, const char* name, Vec3 def, const std::string& where) {
    const Param* q = p.find(name, "rgb spectrum texture blackbody");
    if (!q) return {def, -1};
    if (q->type != "texture") return {unboundedOf(*q), -1};
    const std::string& tn = q->strings[0];
    auto it = textures_.find(tn);
    if (it == textures_.end())
        fail(q->loc, where + ": \"" + tn + "\" is not a defined spectrum texture (float textures are not supported)");
    if (!it->second.built) buildTexture(tn, it->second);
    const TextureDef& t = it->second;
    if (t.scale.x < 0.f) return {def, -1};
    return {t.scale, t.texture};
}

// pbrt's Trowbridge-Reitz (GGX) roughness; remaproughness (default) maps it to alpha = sqrt(roughness).
void Loader::setRoughness(const Params& p, Material& m, const std::string& where) {
    auto value = [&](const char* name, float def) {
        const Param* q = p.find(name, "float texture");
        if (!q) return def;
        if (q->type == "texture") {
            warnOnce("roughtex", q->loc,
                     where + ": textured roughness is not supported, " + std::to_string(def) + " used");
            return def;
        }
        float v = p.getFloat(name, def);
        if (!(v >= 0.f) || !std::isfinite(v)) fail(q->loc, where + ": " + name + " must be finite and >= 0");
        return v;
    };
    float r = value("roughness", 0.f);
    float u = value("uroughness", r), v = value("vroughness", r);
    bool remap = p.getBool("remaproughness", true);
    m.distribution = MicrofacetDistribution::GGX;
    m.alphaU = remap ? std::sqrt(u) : u;
    m.alphaV = remap ? std::sqrt(v) : v;
}

Material Loader::buildMaterial(MaterialDef& def) {
    const Params& p = def.params;
    const std::string where =
        (def.name.empty() ? "Material \"" : "MakeNamedMaterial \"" + def.name + "\" \"") + def.type + "\"";
    const std::string& type = def.type;
    Material m;
    m.twoSided = 1;  // pbrt's BSDFs answer on both sides of a surface
    for (const char* k : {"displacement", "normalmap"})
        if (p.has(k)) {
            p.find(k, "float texture string");
            warnOnce(std::string("mat-") + k, def.loc, where + ": \"" + k + "\" is not supported, ignored");
        }
    auto effectivelySmooth = [](const Material& x) { return std::max(x.alphaU, x.alphaV) < 1e-3f; };
    if (type == "diffuse") {
        Reflectance r = reflectance(p, "reflectance", Vec3(0.5f), where);
        m.type = BsdfType::Diffuse, m.diffuse = r.value, m.diffuseTexture = r.texture;
    } else if (type == "coateddiffuse") {
        Reflectance r = reflectance(p, "reflectance", Vec3(0.5f), where);
        m.type = BsdfType::Plastic, m.diffuse = r.value, m.diffuseTexture = r.texture;
        m.specular = Vec3(1.f);
        const Param* e = p.find("eta", "float spectrum");
        m.eta = !e ? 1.5f : e->type == "float" ? p.getFloat("eta", 1.5f) : unboundedOf(*e).x;
        setRoughness(p, m, where);
        if (effectivelySmooth(m)) m.alphaU = m.alphaV = 0.f;  // raylab's smooth (delta) coat
        for (const char* k : {"thickness", "albedo", "g", "maxdepth", "nsamples"})
            if (p.has(k)) p.find(k, "float integer rgb spectrum texture");
        warnOnce("coateddiffuse", def.loc,
                 where +
                     " is rendered as raylab's plastic (Fresnel-weighted diffuse under a dielectric coat); pbrt's "
                     "layer thickness, albedo, g and random-walk interreflections are not modelled");
    } else if (type == "diffusetransmission") {
        Reflectance r = reflectance(p, "reflectance", Vec3(0.25f), where);
        m.type = BsdfType::Diffuse, m.diffuse = r.value * p.getFloat("scale", 1.f), m.diffuseTexture = r.texture;
        if (p.has("transmittance")) p.find("transmittance", "rgb spectrum texture");
        warnOnce("diffusetransmission", def.loc,
                 where + " is rendered as a diffuse reflector: raylab has no diffuse transmission");
    } else if (type == "conductor") {
        setRoughness(p, m, where);
        m.type = effectivelySmooth(m) ? BsdfType::Mirror : BsdfType::RoughConductor;
        m.conductorFresnel = 1;
        m.specular = Vec3(1.f);
        if (const Param* r = p.find("reflectance", "rgb spectrum texture")) {
            if (r->type == "texture") fail(r->loc, where + ": a textured conductor reflectance is not supported");
            // pbrt-v4: eta = 1 and k = 2 sqrt(r) / sqrt(1 - r), a Fresnel curve that starts at r.
            Vec3 rv = unboundedOf(*r);
            m.condEta = Vec3(1.f);
            for (int c = 0; c < 3; ++c) {
                float x = clampf(rv[c], 0.f, 0.9999f);
                m.condK[c] = 2.f * std::sqrt(x) / std::sqrt(1.f - x);
            }
        } else {
            const Param* e = p.find("eta", "rgb spectrum");
            const Param* k = p.find("k", "rgb spectrum");
            m.condEta = e ? conductorSpectrum(*e, true) : kConductors[3].eta;  // default metal-Cu
            m.condK = k ? conductorSpectrum(*k, false) : kConductors[3].k;
        }
    } else if (type == "dielectric" || type == "thindielectric") {
        setRoughness(p, m, where);
        m.type = effectivelySmooth(m) ? BsdfType::Dielectric : BsdfType::RoughDielectric;
        const Param* e = p.find("eta", "float spectrum");
        m.eta = 1.5f;
        if (e && e->type == "float") {
            m.eta = p.getFloat("eta", 1.5f);
        } else if (e && !e->strings.empty()) {
            bool found = false;
            for (const auto& [name, n] : kGlasses)
                if (e->strings[0] == name) m.eta = n, found = true;
            if (!found)
                fail(e->loc, where + ": named spectrum \"" + e->strings[0] +
                                 "\" is not tabulated (have glass-BK7, "
                                 "glass-BAF10, glass-FK51A, glass-LASF9, glass-F5, glass-F10, glass-F11)");
            warnOnce("dispersion", e->loc, where + ": dispersion is not modelled, eta at 587.6 nm used");
        } else if (e) {
            m.eta = constantSpectrum(*e);
        }
        if (type == "thindielectric")
            warnOnce("thindielectric", def.loc, where + " is approximated by a solid dielectric");
    } else {
        warnOnce("material:" + type, def.loc, where + ": unsupported material, a diffuse 0.5 is used");
        for (const Param& q : p.list) q.used = true;
        m.type = BsdfType::Diffuse, m.diffuse = Vec3(0.5f);
    }
    reportUnused(p, where);
    if (const std::string problem = materialProblem(m); !problem.empty()) fail(def.loc, where + ": " + problem);
    return m;
}

std::optional<uint32_t> Loader::materialId(const MaterialRef& ref) {
    int d = ref.def;
    if (!ref.named.empty()) {
        auto it = namedMaterials_.find(ref.named);
        if (it == namedMaterials_.end())
            fail(ref.loc, "NamedMaterial \"" + ref.named + "\" is not defined (no MakeNamedMaterial of that name)");
        d = it->second;
    }
    if (d < 0) {
        if (defaultMaterial_ < 0) {
            Material m;  // pbrt-v4's default: diffuse, reflectance 0.5
            m.diffuse = Vec3(0.5f);
            defaultMaterial_ = int(scene_.addMaterial(m, "default"));
        }
        return uint32_t(defaultMaterial_);
    }
    MaterialDef& def = materials_[size_t(d)];
    if (def.type == "interface" || def.type == "" || def.type == "none") return std::nullopt;
    if (def.id < 0) {
        Material m = buildMaterial(def);
        std::string name = def.name.empty() ? def.type + "@" + def.loc.str() : def.name;
        def.id = int32_t(scene_.addMaterial(m, name));
    }
    return uint32_t(def.id);
}

// ---- blackbody
// CIE 1931 colour matching functions by the multi-lobe Gaussian fit of Wyman, Sloan and Shirley (JCGT 2013,
// within about 1 % of the tables), Planck's law integrated over 360-830 nm in 1 nm steps, XYZ to linear
// sRGB, normalized to Y = 1 (pbrt-v4 scales light spectra to 1 nit); negative components (outside the sRGB
// gamut) are clamped to 0.
Vec3 blackbodyRgb(float kelvin) {
    auto g = [](double x, double mu, double s1, double s2) {
        double t = (x - mu) / (x < mu ? s1 : s2);
        return std::exp(-0.5 * t * t);
    };
    double X = 0, Y = 0, Z = 0;
    const double h = 6.62606957e-34, c = 299792458.0, kb = 1.3806488e-23;
    for (int nm = 360; nm <= 830; ++nm) {
        double l = nm * 1e-9;
        double b = (2 * h * c * c) / (std::pow(l, 5) * (std::exp(h * c / (l * kb * double(kelvin))) - 1));
        if (!std::isfinite(b)) continue;
        X += b *
             (1.056 * g(nm, 599.8, 37.9, 31.0) + 0.362 * g(nm, 442.0, 16.0, 26.7) - 0.065 * g(nm, 501.1, 20.4, 26.2));
        Y += b * (0.821 * g(nm, 568.8, 46.9, 40.5) + 0.286 * g(nm, 530.9, 16.3, 31.1));
        Z += b * (1.217 * g(nm, 437.0, 11.8, 36.0) + 0.681 * g(nm, 459.0, 26.0, 13.8));
    }
    if (!(Y > 0)) return Vec3(0.f);
    X /= Y, Z /= Y, Y = 1;
    Vec3 rgb(float(3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z),
             float(-0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z),
             float(0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z));
    return vmax(rgb, Vec3(0.f));
}

}  // namespace rl::pbrt
