// pbrt-v4 camera and film, and light sources: point, spot, distant, infinite (constant, or an equal-area
// image resampled to raylab's lat-long environment map).
#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/image.h"
#include "scene/pbrt_internal.h"

namespace rl::pbrt {
namespace {

Vec3 column(const Mat4& m, int c) { return {m.m[0][c], m.m[1][c], m.m[2][c]}; }

// pbrt-v4's equal-area octahedral mapping (Clarberg 2008) of a unit direction to [0, 1]^2; +z is the centre,
// -z the corners.
Vec2 equalAreaSphereToSquare(Vec3 d) {
    float x = std::fabs(d.x), y = std::fabs(d.y), z = std::fabs(d.z);
    float r = std::sqrt(std::max(0.f, 1.f - z));
    float a = std::max(x, y), b = std::min(x, y);
    b = a == 0.f ? 0.f : b / a;
    float phi = std::atan(b) * 2.f / kPi;
    if (x < y) phi = 1.f - phi;
    float v = phi * r, u = r - v;
    if (d.z < 0.f) {
        std::swap(u, v);
        u = 1.f - u, v = 1.f - v;
    }
    u = std::copysign(u, d.x), v = std::copysign(v, d.y);
    return {0.5f * (u + 1.f), 0.5f * (v + 1.f)};
}

Vec3 equalAreaSquareToSphereApprox(float u, float v) {  // for the illuminance sum only: centre of a texel
    u = 2.f * u - 1.f, v = 2.f * v - 1.f;
    float up = std::fabs(u), vp = std::fabs(v);
    float sd = 1.f - (up + vp), d = std::fabs(sd), r = 1.f - d;
    float phi = (r == 0.f ? 1.f : (vp - up) / r + 1.f) * kPi / 4.f;
    float z = std::copysign(1.f - r * r, sd);
    float cosPhi = std::copysign(std::cos(phi), u), sinPhi = std::copysign(std::sin(phi), v);
    float s = r * std::sqrt(std::max(0.f, 2.f - r * r));
    return {cosPhi * s, sinPhi * s, z};
}

}  // namespace

void Loader::film(const std::string& type, const Params& p, const Loc& loc) {
    if (type == "gbuffer" || type == "spectral")
        warnOnce("film", loc, "Film \"" + type + "\" is rendered as an RGB film");
    else if (type != "rgb")
        fail(loc, "unknown film \"" + type + "\" (pbrt-v4 has rgb, gbuffer, spectral)");
    int w = p.getInt("xresolution", 1280), h = p.getInt("yresolution", 720);
    if (const std::string problem = imageSizeProblem(w, h); !problem.empty()) fail(loc, "film " + problem);
    scene_.camera.width = w, scene_.camera.height = h;
    p.getString("filename", "");  // raylab writes where -o says
    for (const char* k : {"cropwindow", "pixelbounds", "iso", "exposuretime", "whitebalance", "sensor", "savefp16",
                          "maxcomponentvalue", "diagonal"})
        if (p.has(k)) {
            p.find(k, "float integer string bool");
            warnOnce(std::string("film-") + k, loc, std::string("Film \"") + k + "\" is not supported, ignored");
        }
    reportUnused(p, "Film \"" + type + "\"");
}

// PixelFilter with pbrt-v4's defaults: box (radius 0.5), triangle (2), gaussian (1.5, sigma 0.5), mitchell (2,
// B = C = 1/3). raylab's filters are square: xradius is used, a different yradius is warned about.
bool Loader::pixelFilter(const std::string& type, const Params& p, const Loc& loc) {
    const FilterType t = type == "box"        ? FilterType::Box
                         : type == "triangle" ? FilterType::Tent
                         : type == "gaussian" ? FilterType::Gaussian
                                              : FilterType::Mitchell;
    if (t == FilterType::Mitchell && type != "mitchell") return false;
    const float defaults[] = {0.5f, 2.f, 1.5f, 2.f};
    const float r = p.getFloat("xradius", defaults[uint32_t(t)]);
    if (p.getFloat("yradius", r) != r) warnOnce("filter-yradius", loc, "PixelFilter yradius != xradius: using xradius");
    try {
        scene_.camera.filter =
            makePixelFilter(t, r, p.getFloat("sigma", 0.5f), p.getFloat("B", 1.f / 3.f), p.getFloat("C", 1.f / 3.f));
    } catch (const std::invalid_argument& e) {
        fail(loc, "PixelFilter \"" + type + "\": " + e.what());
    }
    reportUnused(p, "PixelFilter \"" + type + "\"");
    return true;
}

void Loader::buildCamera() {
    if (!camera_.given) return;  // raylab's default camera frames the scene (pbrt's would sit at the origin)
    const Loc& loc = camera_.loc;
    const Params& p = camera_.params;
    if (camera_.type != "perspective")
        fail(loc, "camera \"" + camera_.type + "\" is not supported (raylab has a pinhole perspective camera)");
    Camera& cam = scene_.camera;
    float fov = p.getFloat("fov", 90.f);
    if (!(fov > 0.f && fov < 180.f)) fail(loc, "camera fov must be in (0, 180) degrees");
    if (p.getFloat("lensradius", 0.f) > 0.f)
        warnOnce("dof", loc, "camera lensradius: rendered as a pinhole (no depth of field)");
    p.getFloat("focaldistance", 1e6f), p.getFloat("shutteropen", 0.f), p.getFloat("shutterclose", 1.f);
    const float w = float(cam.width), h = float(cam.height);
    // pbrt: the screen window spans the shorter image axis over [-1, 1], fov is that axis' angle.
    float frame = p.getFloat("frameaspectratio", w / h);
    if (!(frame > 0.f)) fail(loc, "frameaspectratio must be > 0");
    float sx0 = frame > 1.f ? -frame : -1.f, sx1 = -sx0, sy0 = frame > 1.f ? -1.f : -1.f / frame, sy1 = -sy0;
    std::vector<float> sw = p.getFloats("screenwindow");
    if (!sw.empty()) {
        if (sw.size() != 4) fail(p.find("screenwindow", "float")->loc, "screenwindow needs 4 values");
        sx0 = sw[0], sx1 = sw[1], sy0 = sw[2], sy1 = sw[3];
    }
    // raylab's camera has a centred window and square pixels: the simple windows only.
    if (!(sx1 > 0.f && sy1 > 0.f) || std::fabs(sx0 + sx1) > 1e-5f * sx1 || std::fabs(sy0 + sy1) > 1e-5f * sy1)
        fail(loc, "camera: only a screen window centred on the view axis is supported");
    if (std::fabs((sx1 / sy1) / (w / h) - 1.f) > 1e-3f)
        fail(loc, "camera: the screen window's aspect (" + std::to_string(sx1 / sy1) + ") differs from the image's (" +
                      std::to_string(w / h) + "); raylab's pixels are square");
    cam.tanHalfFovX = std::tan(0.5f * fov * kPi / 180.f) * sx1;

    // pbrt's camera space: +z forward, +y up, +x the image's right (left-handed). Its columns in world space
    // give raylab's basis as they are, so a right-handed world seen through a plain LookAt is mirrored
    // exactly as pbrt mirrors it (pbrt exporters prepend Scale -1 1 1).
    Mat4 worldFromCamera = inverseAffine(camera_.cameraFromWorld);
    Vec3 f = column(worldFromCamera, 2), up = column(worldFromCamera, 1), right = column(worldFromCamera, 0);
    if (!(lengthSquared(f) > 0.f)) fail(loc, "degenerate camera transform");
    f = normalize(f);
    up = normalize(up - f * dot(up, f));
    right = normalize(right - f * dot(right, f) - up * dot(right, up));
    if (!isFiniteVec(up) || !isFiniteVec(right) || !isFiniteVec(column(worldFromCamera, 3)))
        fail(loc, "degenerate camera transform");
    cam.position = column(worldFromCamera, 3), cam.forward = f, cam.up = up, cam.right = right;
    scene_.hasCamera = true;
    reportUnused(p, "Camera \"perspective\"");
}

void Loader::lightSource(const std::string& type, const Params& p, const Loc& loc) {
    const Mat4& m = gs_.ctm;
    const std::string where = "LightSource \"" + type + "\"";
    auto colour = [&](const char* name) {
        const Param* q = p.find(name, "rgb blackbody spectrum");
        return q ? illuminantOf(*q) : Vec3(1.f);  // pbrt's default: the colour space's illuminant, white
    };
    const float scale = p.getFloat("scale", 1.f), power = p.getFloat("power", -1.f);
    if (!(scale >= 0.f)) fail(loc, where + ": scale must be >= 0");
    Light l;
    if (type == "point" || type == "spot") {
        Vec3 from = p.getPoint3("from").value_or(Vec3(0.f));
        l.position = m.transformPoint(from);
        l.radiance = colour("I") * scale;
        float kE = 4.f * kPi;
        if (type == "spot") {
            l.type = LightType::Spot;
            Vec3 to = p.getPoint3("to").value_or(Vec3(0.f, 0.f, 1.f));
            l.direction = m.transformVector(to - from);
            if (!(length(l.direction) > 0.f)) fail(loc, where + ": from and to are the same point");
            l.direction = normalize(l.direction);
            float cone = p.getFloat("coneangle", 30.f), delta = p.getFloat("conedeltaangle", 5.f);
            if (!(cone > 0.f && cone <= 180.f)) fail(loc, where + ": coneangle must be in (0, 180] degrees");
            if (!(delta >= 0.f && delta <= cone)) fail(loc, where + ": conedeltaangle must be in [0, coneangle]");
            l.cosCutoff = std::cos(cone * kPi / 180.f);
            l.cosFalloffStart = std::cos((cone - delta) * kPi / 180.f);
            kE = 2.f * kPi * ((1.f - l.cosFalloffStart) + (l.cosFalloffStart - l.cosCutoff) / 2.f);
            if (delta > 0.f)
                warnOnce("spotfalloff", loc,
                         where +
                             ": the falloff between coneangle - conedeltaangle and coneangle is "
                             "raylab's (linear in the angle), not pbrt's smoothstep");
        } else {
            l.type = LightType::Point;
        }
        if (power > 0.f) l.radiance *= power / kE;
    } else if (type == "distant") {
        l.type = LightType::Directional;
        Vec3 from = p.getPoint3("from").value_or(Vec3(0.f)), to = p.getPoint3("to").value_or(Vec3(0.f, 0.f, 1.f));
        l.direction = m.transformVector(to - from);  // light travels from -> to
        if (!(length(l.direction) > 0.f)) fail(loc, where + ": from and to are the same point");
        l.direction = normalize(l.direction);
        float ev = p.getFloat("illuminance", -1.f);
        l.radiance = colour("L") * scale * (ev > 0.f ? ev : 1.f);
    } else if (type == "infinite") {
        infiniteLight(p, loc);
        return;
    } else if (type == "goniometric" || type == "projection") {
        warnOnce("light:" + type, loc, where + " is not supported, skipped");
        for (const Param& q : p.list) q.used = true;
        return;
    } else {
        fail(loc,
             "unknown light \"" + type + "\" (pbrt-v4 has point, spot, distant, infinite, goniometric, projection)");
    }
    if (!isFiniteVec(l.radiance) || minComponent(l.radiance) < 0.f || !isFiniteVec(l.position))
        fail(loc, where + ": emission must be finite and >= 0");
    reportUnused(p, where);
    scene_.lights.push_back(l);
}

void Loader::infiniteLight(const Params& p, const Loc& loc) {
    const std::string where = "LightSource \"infinite\"";
    const Param* L = p.find("L", "rgb blackbody spectrum");
    const std::string name = p.getString("filename", "");
    const float scale = p.getFloat("scale", 1.f), ev = p.getFloat("illuminance", -1.f);
    if (!(scale >= 0.f)) fail(loc, where + ": scale must be >= 0");
    if (p.has("portal")) {
        p.find("portal", "point3");
        warnOnce("portal", loc, where + ": \"portal\" only guides pbrt's sampling; ignored");
    }
    if (L && !name.empty()) fail(loc, where + ": give \"L\" or \"filename\", not both");
    reportUnused(p, where);
    Light l;
    if (name.empty()) {
        l.type = LightType::Constant;
        l.radiance = (L ? illuminantOf(*L) : Vec3(1.f)) * scale * (ev > 0.f ? ev / kPi : 1.f);
        if (!isFiniteVec(l.radiance) || minComponent(l.radiance) < 0.f)
            fail(loc, where + ": L must be finite and >= 0");
        scene_.lights.push_back(l);
        return;
    }
    const std::string file = resolveFile(loc, name, "environment map");
    Image img;
    try {
        img = loadImage(file);
    } catch (const std::exception& e) {
        fail(loc, e.what());
    }
    if (img.width != img.height)
        fail(loc, where + ": '" + file + "' is " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                      "; pbrt-v4 environment maps are square (equal-area octahedral)");
    for (float v : img.rgb)
        if (!std::isfinite(v) || v < 0.f) fail(loc, where + ": '" + file + "' has non-finite or negative pixels");
    const int n = img.width;
    float factor = scale;
    if (ev > 0.f) {  // pbrt-v4's upper-hemisphere (+z) illuminance of the map, in the same sum
        double e = 0.0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                Vec3 w = equalAreaSquareToSphereApprox((float(x) + 0.5f) / float(n), (float(y) + 0.5f) / float(n));
                if (w.z <= 0.f) continue;
                const float* px = img.pixel(x, y);
                e += double(luminance(Vec3(px[0], px[1], px[2])) * w.z);
            }
        e *= 2.0 * double(kPi) / (double(n) * n);
        if (!(e > 0.0)) fail(loc, where + ": \"illuminance\" given for a black map");
        factor *= float(double(ev) / e);
    }
    // Resampled to raylab's lat-long map (frame identity: the map's axes are the world's), 2 x 2 nearest-texel
    // samples per texel, the light's transform applied to each direction.
    const Mat4 lightFromWorld = inverseAffine(gs_.ctm);
    const int H = std::clamp(n, 8, 1024), W = 2 * H;
    Texture t;
    t.name = file + " (lat-long of the equal-area map)";
    t.width = uint32_t(W), t.height = uint32_t(H);
    t.rgb.assign(size_t(W) * size_t(H) * 3, 0.f);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float* out = &t.rgb[(size_t(y) * size_t(W) + size_t(x)) * 3];
            for (int s = 0; s < 4; ++s) {
                float theta = (float(y) + 0.25f + 0.5f * float(s / 2)) / float(H) * kPi;
                float phi = (float(x) + 0.25f + 0.5f * float(s % 2)) / float(W) * kTwoPi;
                // The inverse of envMapLookup's u = atan2(v.x, -v.z) / 2 pi, v = acos(v.y) / pi.
                Vec3 world(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
                Vec2 uv = equalAreaSphereToSquare(normalize(lightFromWorld.transformVector(world)));
                int px = std::min(int(uv.x * float(n)), n - 1), py = std::min(int(uv.y * float(n)), n - 1);
                const float* src = img.pixel(std::max(px, 0), std::max(py, 0));
                for (int c = 0; c < 3; ++c) out[c] += 0.25f * src[c];
            }
        }
    l.type = LightType::EnvMap;
    l.envTexture = int32_t(scene_.addTexture(std::move(t)));
    l.radiance = Vec3(factor);
    scene_.lights.push_back(l);
}

}  // namespace rl::pbrt
