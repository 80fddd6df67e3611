// pbrt-v4 directives: the graphics state (AttributeBegin / End, materials, area lights, ReverseOrientation),
// transforms, Include / Import, object definitions and instances; loadPbrt.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/log.h"
#include "scene/pbrt_internal.h"
#include "scene/pbrt_loader.h"

namespace rl::pbrt {
namespace {

namespace fs = std::filesystem;

std::vector<float> numbers(Tokenizer& tok, const Token& d, size_t n) {
    std::vector<float> v;
    for (size_t i = 0; i < n; ++i) {
        Token t = tok.next();
        if (!t.isNumber())
            fail(t.loc, d.text + " expects " + std::to_string(n) + " numbers, got '" +
                            (t.kind == TokenKind::End ? std::string("end of file") : t.text) + "'");
        char* end = nullptr;
        double x = std::strtod(t.text.c_str(), &end);
        if (end != t.text.c_str() + t.text.size()) fail(t.loc, d.text + ": malformed number '" + t.text + "'");
        if (!std::isfinite(x) || std::fabs(x) > 3.4e38) fail(t.loc, "'" + t.text + "' is not a finite number");
        v.push_back(std::strtof(t.text.c_str(), nullptr));  // rounded once, as Mitsuba's reader rounds
    }
    return v;
}

// Transform [ 16 numbers ] (brackets optional): pbrt lists the matrix column by column.
Mat4 matrixArg(Tokenizer& tok, const Token& d) {
    bool bracket = tok.peek().kind == TokenKind::Open;
    if (bracket) tok.next();
    std::vector<float> v = numbers(tok, d, 16);
    if (bracket) {
        Token c = tok.next();
        if (c.kind != TokenKind::Close) fail(c.loc, d.text + " expects ']' after 16 numbers");
    }
    Mat4 m;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) m.m[j][i] = v[size_t(4 * i + j)];
    if (m.m[3][0] != 0.f || m.m[3][1] != 0.f || m.m[3][2] != 0.f || m.m[3][3] != 1.f)
        fail(d.loc, d.text + ": projective matrices are not supported (the last column must be 0 0 0 1)");
    return m;
}

std::string stringArg(Tokenizer& tok, const Token& d, const char* what) {
    Token t = tok.next();
    if (t.kind != TokenKind::String)
        fail(t.loc, d.text + " expects a quoted " + what + ", got " +
                        (t.kind == TokenKind::End ? std::string("end of file") : "'" + t.text + "'"));
    return t.text;
}

}  // namespace

void Loader::warnOnce(const std::string& kind, const Loc& loc, const std::string& msg) {
    if (warned_.insert(kind).second) warnAt(loc, msg);
}

std::string Loader::resolveFile(const Loc& loc, const std::string& name, const char* what) const {
    if (name.empty()) fail(loc, std::string(what) + ": empty file name");
    std::error_code ec;
    fs::path p(name);
    if (p.is_absolute()) {
        if (!fs::is_regular_file(p, ec)) fail(loc, std::string("cannot find ") + what + " '" + name + "'");
        return p.lexically_normal().string();
    }
    fs::path here = fs::path(fileStack_.empty() ? dir_ : fileStack_.back()) / p;
    if (fs::is_regular_file(here, ec)) return here.lexically_normal().string();
    fs::path main = fs::path(dir_) / p;
    if (fs::is_regular_file(main, ec)) return main.lexically_normal().string();
    fail(loc,
         std::string("cannot find ") + what + " '" + name + "' (looked for " + here.lexically_normal().string() +
             (main.lexically_normal() != here.lexically_normal() ? " and " + main.lexically_normal().string() : "") +
             ")");
}

void Loader::reportUnused(const Params& p, const std::string& directive) {
    for (const Param& q : p.list)
        if (!q.used) warnAt(q.loc, directive + ": parameter " + q.decl() + " is not used by raylab, ignored");
}

void Loader::load() {
    dir_ = fs::path(path_).parent_path().string();
    scene_.name = fs::path(path_).stem().string();
    gs_.loc = Loc{path_, 1, 1};
    scene_.camera.width = 1280, scene_.camera.height = 720;  // pbrt's film without a Film directive
    parseFile(path_, nullptr);
    if (!currentObject_.empty()) fail(currentObjectLoc_, "ObjectBegin \"" + currentObject_ + "\" without ObjectEnd");
    if (!stack_.empty()) warnAt(stack_.back().loc, "AttributeBegin without AttributeEnd");
    finish();
}

void Loader::parseFile(const std::string& path, const Loc* from) {
    std::error_code ec;
    std::string canonical = fs::weakly_canonical(path, ec).string();
    if (ec) canonical = path;
    for (const std::string& f : includeStack_)
        if (f == canonical) fail(*from, "include cycle: '" + path + "' is already being read");
    if (includeStack_.size() >= 64) fail(*from, "includes nested more than 64 deep");
    Tokenizer tok(path, from);
    includeStack_.push_back(canonical);
    fileStack_.push_back(fs::path(path).parent_path().string());
    for (;;) {
        Token t = tok.next();
        if (t.kind == TokenKind::End) break;
        if (t.kind != TokenKind::Word || t.isNumber())
            fail(t.loc, "expected a directive (such as Shape or WorldBegin), got " +
                            (t.kind == TokenKind::String ? "\"" + t.text + "\"" : "'" + t.text + "'"));
        directive(tok, t);
    }
    includeStack_.pop_back();
    fileStack_.pop_back();
}

void Loader::requireWorld(const Token& t, bool world) const {
    if (world && !inWorld_) fail(t.loc, t.text + " is only allowed after WorldBegin");
    if (!world && inWorld_) fail(t.loc, t.text + " is not allowed after WorldBegin");
}

void Loader::applyTransform(const Loc& loc, const Mat4& m, bool replace) {
    if (!gs_.transformStart) {
        warnOnce("motion", loc, "ActiveTransform EndTime: motion blur is not supported, the end transform is ignored");
        return;
    }
    gs_.ctm = replace ? m : gs_.ctm * m;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (!std::isfinite(gs_.ctm.m[i][j])) fail(loc, "the transform overflows (non-finite values)");
}

void Loader::attributeBegin(const Loc& loc) {
    stack_.push_back(gs_);
    stack_.back().loc = loc;
}

void Loader::attributeEnd(const Loc& loc) {
    if (stack_.empty()) fail(loc, "AttributeEnd without AttributeBegin");
    Loc begin = stack_.back().loc;
    gs_ = stack_.back();
    gs_.loc = begin;
    stack_.pop_back();
}

void Loader::directive(Tokenizer& tok, const Token& t) {
    const std::string& d = t.text;
    const Loc& loc = t.loc;
    // ---- transforms (anywhere)
    if (d == "Identity") {
        applyTransform(loc, Mat4(), true);
    } else if (d == "Translate") {
        auto v = numbers(tok, t, 3);
        applyTransform(loc, translation(Vec3(v[0], v[1], v[2])), false);
    } else if (d == "Scale") {
        auto v = numbers(tok, t, 3);
        Mat4 m;
        m.m[0][0] = v[0], m.m[1][1] = v[1], m.m[2][2] = v[2];
        applyTransform(loc, m, false);
    } else if (d == "Rotate") {
        auto v = numbers(tok, t, 4);
        applyTransform(loc, rotation(loc, v[0], Vec3(v[1], v[2], v[3])), false);
    } else if (d == "LookAt") {
        auto v = numbers(tok, t, 9);
        applyTransform(loc, lookAt(loc, Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]), Vec3(v[6], v[7], v[8])), false);
    } else if (d == "Transform" || d == "ConcatTransform") {
        Mat4 m = matrixArg(tok, t);
        applyTransform(loc, m, d == "Transform");
    } else if (d == "CoordinateSystem") {
        coordSystems_[stringArg(tok, t, "name")] = gs_.ctm;
    } else if (d == "CoordSysTransform") {
        std::string name = stringArg(tok, t, "name");
        auto it = coordSystems_.find(name);
        if (it == coordSystems_.end()) fail(loc, "unknown coordinate system \"" + name + "\"");
        applyTransform(loc, it->second, true);
    } else if (d == "ActiveTransform") {
        Token w = tok.next();
        if (w.text == "StartTime")
            gs_.transformStart = true, gs_.transformEnd = false;
        else if (w.text == "EndTime")
            gs_.transformStart = false, gs_.transformEnd = true;
        else if (w.text == "All")
            gs_.transformStart = gs_.transformEnd = true;
        else
            fail(w.loc, "ActiveTransform expects StartTime, EndTime or All, got '" + w.text + "'");
    } else if (d == "TransformTimes") {
        numbers(tok, t, 2);
        warnOnce("motion", loc, "TransformTimes: motion blur is not supported, ignored");
    } else if (d == "ReverseOrientation") {
        gs_.reverseOrientation = !gs_.reverseOrientation;
    } else if (d == "TransformBegin") {
        warnOnce("TransformBegin", loc, "TransformBegin / TransformEnd are deprecated in pbrt-v4 (still accepted)");
        transformStack_.push_back({gs_.ctm, loc});
    } else if (d == "TransformEnd") {
        if (transformStack_.empty()) fail(loc, "TransformEnd without TransformBegin");
        gs_.ctm = transformStack_.back().first;
        transformStack_.pop_back();
        // ---- files
    } else if (d == "Include" || d == "Import") {
        std::string file = resolveFile(loc, stringArg(tok, t, "file name"), "included file");
        parseFile(file, &loc);
        // ---- options block
    } else if (d == "Camera") {
        requireWorld(t, false);
        std::string type = stringArg(tok, t, "camera type");
        camera_ = CameraDef{true, type, Params::parse(tok), gs_.ctm, loc};
        if (!(std::fabs(determinant3(gs_.ctm)) > 0.f)) fail(loc, "the camera transform is singular");
        coordSystems_["camera"] = inverseAffine(gs_.ctm);  // pbrt names the camera's space for CoordSysTransform
    } else if (d == "Film") {
        requireWorld(t, false);
        std::string type = stringArg(tok, t, "film type");
        film(type, Params::parse(tok), loc);
    } else if (d == "Sampler" || d == "PixelFilter" || d == "Accelerator" || d == "ColorSpace" || d == "Option") {
        std::string arg = stringArg(tok, t, "name");
        if (d == "Option") {  // its value: one token or a bracketed list
            if (tok.next().kind == TokenKind::Open)
                for (Token v = tok.next(); v.kind != TokenKind::Close; v = tok.next())
                    if (v.kind == TokenKind::End) fail(loc, "Option: unterminated '['");
        }
        Params p = Params::parse(tok);
        if (d == "ColorSpace" && arg == "srgb") return;
        if (d == "PixelFilter" && pixelFilter(arg, p, loc)) return;
        warnOnce(d, loc,
                 d + " \"" + arg + "\" ignored (" +
                     (d == "Sampler"       ? "raylab's integrators choose their own random numbers"
                      : d == "PixelFilter" ? "raylab has box, triangle, gaussian and mitchell; using a box"
                      : d == "ColorSpace"  ? "raylab renders linear sRGB"
                                           : "not used by raylab") +
                     ")");
    } else if (d == "Integrator") {
        requireWorld(t, false);
        std::string type = stringArg(tok, t, "integrator type");
        Params p = Params::parse(tok);
        int depth = p.getInt("maxdepth", -2);
        if (depth != -2) {
            if (depth < 0 || depth >= (1 << 20))
                fail(p.find("maxdepth", "integer")->loc, "maxdepth must be in [0, 2^20)");
            scene_.maxDepth = depth + 1;  // pbrt counts bounces, raylab (as Mitsuba) path segments
        }
        warnOnce("Integrator", loc, "Integrator \"" + type + "\": only maxdepth is used (raylab's --algo chooses)");
    } else if (d == "MakeNamedMedium" || d == "MediumInterface") {
        stringArg(tok, t, "medium name");
        if (d == "MediumInterface" && tok.peek().kind == TokenKind::String) tok.next();
        Params::parse(tok);
        warnOnce("medium", loc, d + " ignored: raylab has no participating media");
    } else if (d == "WorldBegin") {
        requireWorld(t, false);
        inWorld_ = true;
        gs_.ctm = Mat4();
        coordSystems_["world"] = Mat4();
    } else if (d == "WorldEnd") {
        warnOnce("WorldEnd", loc, "WorldEnd is pbrt-v3 syntax, ignored");
        // ---- world block
    } else if (d == "AttributeBegin") {
        requireWorld(t, true);
        attributeBegin(loc);
    } else if (d == "AttributeEnd") {
        requireWorld(t, true);
        attributeEnd(loc);
    } else if (d == "Attribute") {
        requireWorld(t, true);
        std::string target = stringArg(tok, t, "target (shape, light, material, medium, texture)");
        Params::parse(tok);
        warnOnce("Attribute", loc, "Attribute \"" + target + "\" (default parameters) is not supported, ignored");
    } else if (d == "Shape") {
        requireWorld(t, true);
        std::string type = stringArg(tok, t, "shape type");
        shape(type, Params::parse(tok), loc);
    } else if (d == "LightSource") {
        requireWorld(t, true);
        std::string type = stringArg(tok, t, "light type");
        Params p = Params::parse(tok);
        if (!currentObject_.empty()) fail(loc, "LightSource inside ObjectBegin: lights cannot be instanced");
        lightSource(type, p, loc);
    } else if (d == "AreaLightSource") {
        requireWorld(t, true);
        std::string type = stringArg(tok, t, "area light type");
        Params p = Params::parse(tok);
        if (type != "diffuse") fail(loc, "unknown area light \"" + type + "\" (pbrt-v4 has \"diffuse\")");
        AreaLight a;
        a.loc = loc;
        if (p.has("filename")) fail(loc, "image area lights (\"filename\") are not supported");
        const Param* L = p.find("L", "rgb blackbody spectrum");
        a.radiance = L ? illuminantOf(*L) : Vec3(1.f);
        a.radiance *= p.getFloat("scale", 1.f);
        a.twoSided = p.getBool("twosided", false);
        a.power = p.getFloat("power", -1.f);
        if (!isFiniteVec(a.radiance) || minComponent(a.radiance) < 0.f)
            fail(loc, "area light radiance must be finite and >= 0");
        reportUnused(p, "AreaLightSource \"diffuse\"");
        gs_.area = a;
    } else if (d == "Material" || d == "MakeNamedMaterial") {
        requireWorld(t, true);
        MaterialDef def;
        def.loc = loc;
        if (d == "Material") {
            def.type = stringArg(tok, t, "material type");
            def.params = Params::parse(tok);
        } else {
            def.name = stringArg(tok, t, "material name");
            def.params = Params::parse(tok);
            def.type = def.params.getString("type", "");
            if (def.type.empty()) fail(loc, "MakeNamedMaterial \"" + def.name + "\" needs a \"string type\"");
            auto it = namedMaterials_.find(def.name);
            if (it != namedMaterials_.end())
                fail(loc, "named material \"" + def.name + "\" redefined (first at " +
                              materials_[size_t(it->second)].loc.str() + ")");
            namedMaterials_[def.name] = int(materials_.size());
        }
        materials_.push_back(std::move(def));
        if (d == "Material") gs_.material = MaterialRef{int(materials_.size() - 1), "", loc};
    } else if (d == "NamedMaterial") {
        requireWorld(t, true);
        gs_.material = MaterialRef{-1, stringArg(tok, t, "material name"), loc};
    } else if (d == "Texture") {
        requireWorld(t, true);
        std::string name = stringArg(tok, t, "texture name");
        TextureDef def;
        def.cls = stringArg(tok, t, "texture class (\"spectrum\" or \"float\")");
        def.type = stringArg(tok, t, "texture type");
        def.params = Params::parse(tok);
        def.loc = loc;
        if (def.type == "imagemap") def.file = resolveFile(loc, def.params.getString("filename", ""), "texture image");
        if (def.cls != "spectrum" && def.cls != "float")
            fail(loc, "texture class must be \"spectrum\" or \"float\", got \"" + def.cls + "\"");
        auto it = textures_.find(name);
        if (it != textures_.end() && it->second.cls == def.cls)
            fail(loc, "texture \"" + name + "\" redefined (first at " + it->second.loc.str() + ")");
        if (def.cls == "spectrum")
            textures_[name] = std::move(def);  // float textures: see reflectance()
        else
            warnOnce("floattexture", loc, "float textures are not supported (their parameters use the default)");
    } else if (d == "ObjectBegin") {
        requireWorld(t, true);
        std::string name = stringArg(tok, t, "object name");
        if (!currentObject_.empty())
            fail(loc, "ObjectBegin inside ObjectBegin \"" + currentObject_ + "\" (started at " +
                          currentObjectLoc_.str() + ")");
        if (objects_.count(name))
            fail(loc, "object \"" + name + "\" redefined (first at " + objectLocs_[name].str() + ")");
        attributeBegin(loc);
        currentObject_ = name, currentObjectLoc_ = loc;
        objects_[name];
        objectLocs_[name] = loc;
    } else if (d == "ObjectEnd") {
        requireWorld(t, true);
        if (currentObject_.empty()) fail(loc, "ObjectEnd without ObjectBegin");
        currentObject_.clear();
        attributeEnd(loc);
    } else if (d == "ObjectInstance") {
        requireWorld(t, true);
        std::string name = stringArg(tok, t, "object name");
        if (!currentObject_.empty()) fail(loc, "ObjectInstance inside ObjectBegin is not allowed");
        ShapeRecord r;
        r.instanceOf = name;
        r.toWorld = gs_.ctm;
        r.loc = loc;
        world_.push_back(r);
    } else {
        fail(loc, "unknown directive '" + d + "'");
    }
}

// After parsing: materials (named ones may be defined after their use), world shapes and instances.
void Loader::finish() {
    buildCamera();
    for (const ShapeRecord& r : world_) {
        if (r.instanceOf.empty()) {
            placeRecord(r, Mat4(), false);
            continue;
        }
        auto it = objects_.find(r.instanceOf);
        if (it == objects_.end()) fail(r.loc, "ObjectInstance of undefined object \"" + r.instanceOf + "\"");
        if (!(std::fabs(determinant3(r.toWorld)) > 0.f)) fail(r.loc, "ObjectInstance transform is singular");
        for (const ShapeRecord& s : it->second) placeRecord(s, r.toWorld, true);
    }
}

}  // namespace rl::pbrt

namespace rl {

void loadPbrt(const std::string& path, Scene& scene) { pbrt::Loader(path, scene).load(); }

}  // namespace rl
