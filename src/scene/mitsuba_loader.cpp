// Mitsuba 3 XML scenes: the scene's top-level elements (integrator, sensor, BSDFs, shapes, emitters).
#include "scene/mitsuba_loader.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <string>

#include "scene/mitsuba_internal.h"

namespace rl {
namespace mitsuba {
namespace {

const char* const kKnownIntegrators[] = {"path", "volpath", "volpathmis", "direct", "ptracer", "bdpt", "prb"};

}  // namespace

void Loader::load() {
    Node root = open();
    scene_.name = fs::path(path()).stem().string();

    prepare(root);

    for (Node n : root.children()) {
        if (n.type() != pugi::node_element) continue;
        std::string tag = n.name();
        if (tag == "default")
            continue;
        else if (tag == "integrator")
            parseIntegrator(n);
        else if (tag == "sensor")
            parseSensor(n);
        else if (tag == "bsdf")
            materialFor(n);
        else if (tag == "texture")
            continue;  // loaded when referenced
        else if (tag == "shape")
            parseShape(n, ShapeSink{&scene_.instances, &scene_.spheres});
        else if (tag == "emitter")
            parseEmitter(n);
        else
            warnAt(n, "unsupported element <" + tag + "> " + typeOf(n) + " ignored");
    }
}

// ---- integrator, sensor
std::optional<int> Loader::findMaxDepth(Node n) const {
    for (Node c : n.children("integer"))
        if (std::string(c.attribute("name").value()) == "max_depth") {
            const int d = getInt(n, "max_depth", -1);
            if (d != -1 && (d < 1 || d > (1 << 20))) fail(c, "max_depth must be -1 (unbounded) or in [1, 1048576]");
            return d;
        }
    for (Node c : n.children("integrator"))
        if (auto d = findMaxDepth(c)) return d;
    return std::nullopt;
}

void Loader::parseIntegrator(Node n) {
    std::string type = n.attribute("type").value();
    if (std::find_if(std::begin(kKnownIntegrators), std::end(kKnownIntegrators),
                     [&](const char* k) { return type == k; }) == std::end(kKnownIntegrators))
        warnAt(n, "unknown integrator '" + type + "' ignored (its max_depth is still used)");
    if (auto d = findMaxDepth(n)) scene_.maxDepth = *d;
}

// <rfilter> with Mitsuba 3's parameters: box (radius 0.5), tent (radius, 1), gaussian (stddev, 0.5; cut at 4
// stddev), mitchell (B, C, 1/3; radius 2). A film without one keeps raylab's box (Mitsuba's own default is
// gaussian), so that renders of files that never asked for a filter stay as they were.
void Loader::parseRFilter(Node rf, Camera& cam) {
    const std::string type = rf.attribute("type").value();
    try {
        if (type == "box")
            cam.filter = makePixelFilter(FilterType::Box, 0.5f);
        else if (type == "tent")
            cam.filter = makePixelFilter(FilterType::Tent, getFloat(rf, "radius", 1.f));
        else if (type == "gaussian") {
            const float stddev = getFloat(rf, "stddev", 0.5f);
            cam.filter = makePixelFilter(FilterType::Gaussian, 4.f * stddev, stddev);
        } else if (type == "mitchell")
            cam.filter = makePixelFilter(FilterType::Mitchell, 2.f, 0.5f, getFloat(rf, "B", 1.f / 3.f),
                                         getFloat(rf, "C", 1.f / 3.f));
        else
            warnAt(rf, "rfilter '" + type + "' is not supported (box, tent, gaussian, mitchell), using a box");
    } catch (const std::invalid_argument& e) {
        fail(rf, std::string("rfilter '") + type + "': " + e.what());
    }
}

void Loader::parseSensor(Node n) {
    std::string type = n.attribute("type").value();
    if (type != "perspective" && type != "thinlens") {
        warnAt(n, "unsupported sensor '" + type + "' ignored");
        return;
    }
    if (scene_.hasCamera) {
        warnAt(n, "only the first sensor is used");
        return;
    }
    if (type == "thinlens") warnAt(n, "thinlens is rendered as a pinhole (no depth of field)");
    Camera& cam = scene_.camera;
    Node film = n.child("film");
    cam.width = film ? getInt(film, "width", 768) : 768;
    cam.height = film ? getInt(film, "height", 576) : 576;
    if (const std::string problem = imageSizeProblem(cam.width, cam.height); !problem.empty())
        fail(film, "film " + problem);
    if (Node rf = film ? film.child("rfilter") : Node()) parseRFilter(rf, cam);
    Mat4 m = getTransform(n);
    // Mitsuba camera space: looks along +z, +y up, +x to the image's LEFT.
    Vec3 f = column(m, 2), up = column(m, 1), right = -column(m, 0);
    if (!(lengthSquared(f) > 0.f)) fail(n, "degenerate camera to_world");
    f = normalize(f);
    up = normalize(up - f * dot(up, f));
    right = normalize(right - f * dot(right, f) - up * dot(right, up));
    if (!isFiniteVec(up) || !isFiniteVec(right)) fail(n, "degenerate camera to_world");
    cam.position = column(m, 3), cam.forward = f, cam.up = up, cam.right = right;

    float w = float(cam.width), h = float(cam.height);
    float tanHalf = 0.f;
    std::string axis = lower(getString(n, "fov_axis", "x"));
    if (prop(n, "fov")) {
        tanHalf = tanf(0.5f * getFloat(n, "fov", 39.6f) * kPi / 180.f);
    } else {  // focal_length in 35 mm equivalent, measured on the film diagonal
        std::string fl = getString(n, "focal_length", "50mm");
        if (fl.size() > 2 && fl.substr(fl.size() - 2) == "mm") fl.resize(fl.size() - 2);
        tanHalf = std::sqrt(36.f * 36.f + 24.f * 24.f) / (2.f * parseNumber(n, fl, "'focal_length'"));
        axis = "diagonal";
    }
    if (axis == "x")
        cam.tanHalfFovX = tanHalf;
    else if (axis == "y")
        cam.tanHalfFovX = tanHalf * w / h;
    else if (axis == "smaller")
        cam.tanHalfFovX = w <= h ? tanHalf : tanHalf * w / h;
    else if (axis == "larger")
        cam.tanHalfFovX = w >= h ? tanHalf : tanHalf * w / h;
    else if (axis == "diagonal")
        cam.tanHalfFovX = tanHalf * w / std::sqrt(w * w + h * h);
    else
        fail(prop(n, "fov_axis"), "unknown fov_axis '" + axis + "'");
    if (!(cam.tanHalfFovX > 0.f) || !std::isfinite(cam.tanHalfFovX)) fail(n, "invalid field of view");
    scene_.hasCamera = true;
}

// ---- emitters outside shapes
void Loader::parseEmitter(Node n) {
    std::string type = n.attribute("type").value();
    Mat4 m = getTransform(n);
    Light l;
    if (type == "point") {
        l.type = LightType::Point;
        l.position = getPoint(n, "position").value_or(column(m, 3));
        l.radiance = getColor(n, "intensity", Vec3(1.f));
    } else if (type == "spot") {
        l.type = LightType::Spot;
        l.position = column(m, 3);
        l.direction = normalize(column(m, 2));
        l.radiance = getColor(n, "intensity", Vec3(1.f));
        float cutoff = getFloat(n, "cutoff_angle", 20.f), beam = getFloat(n, "beam_width", cutoff * 0.75f);
        if (!(cutoff > 0.f && cutoff < 180.f)) fail(n, "spot cutoff_angle must be in (0, 180) degrees");
        if (!(beam >= 0.f)) fail(n, "spot beam_width must be >= 0 degrees (above cutoff_angle it is cutoff_angle)");
        l.cosCutoff = cosf(cutoff * kPi / 180.f);
        l.cosFalloffStart = cosf(std::min(beam, cutoff) * kPi / 180.f);
    } else if (type == "directional") {
        l.type = LightType::Directional;
        std::optional<Vec3> d = getPoint(n, "direction");
        l.direction = normalize(d ? *d : column(m, 2));
        l.radiance = getColor(n, "irradiance", Vec3(1.f));
    } else if (type == "constant") {
        l.type = LightType::Constant;
        l.radiance = getColor(n, "radiance", Vec3(1.f));
    } else if (type == "envmap") {
        l.type = LightType::EnvMap;
        l.envTexture = loadTexture(n, resolveFile(n, getString(n, "filename", ""), "environment map"));
        l.radiance = Vec3(getFloat(n, "scale", 1.f));
        l.frame = inverseRotationFrame(m);
    } else {
        warnAt(n,
               type == "area" ? "area emitter outside a shape ignored" : "unsupported emitter '" + type + "' ignored");
        return;
    }
    if (!isFiniteVec(l.direction) || !isFiniteVec(l.position)) fail(n, "degenerate emitter direction or position");
    scene_.lights.push_back(l);
}

}  // namespace mitsuba

void loadMitsuba(const std::string& path, Scene& scene, const std::map<std::string, std::string>& defines) {
    mitsuba::Loader(path, scene, defines).load();
}

}  // namespace rl
