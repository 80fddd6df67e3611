// glTF 2.0 scenes: the file (text or binary, chosen by its content), the node tree as instances, the first
// perspective camera and KHR_lights_punctual lights. Meshes, materials and images: gltf_meshes.cpp,
// gltf_materials.cpp, gltf_images.cpp.
#include "scene/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/log.h"
#include "scene/gltf_internal.h"

namespace rl {
namespace gltf {

Context::Context(std::string p, Scene& s)
    : path(std::move(p)), dir(std::filesystem::path(path).parent_path().string()), scene(s) {}

void Context::fail(const std::string& where, const std::string& msg) const {
    throw SceneError(path + ": " + (where.empty() ? std::string() : where + ": ") + msg);
}

void Context::warnAt(const std::string& where, const std::string& msg) const {
    warn(path + ": " + (where.empty() ? std::string() : where + ": ") + msg);
}

namespace {

// Extensions whose content the loader reads (KHR_mesh_quantization: accessors of every component type are read).
const char* const kSupportedExtensions[] = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                            "KHR_materials_ior", "KHR_mesh_quantization"};

bool supported(const std::string& e) {
    return std::any_of(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                       [&](const char* s) { return e == s; });
}

// tinygltf's messages are lines; one line each in raylab's messages.
std::vector<std::string> lines(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);)
        if (!l.empty()) out.push_back(l);
    return out;
}

void parse(Context& c) {
    std::ifstream in(c.path, std::ios::binary);
    if (!in) c.fail("", "cannot open file");
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) c.fail("", "read error");
    if (bytes.empty()) c.fail("", "empty file");
    if (bytes.size() > size_t(UINT32_MAX)) c.fail("", "larger than 4 GiB, the limit of glTF");
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    std::string ext = std::filesystem::path(c.path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    if (ext == ".glb" && !binary) c.fail("", "not a binary glTF file (no 'glTF' magic at its start)");
    if (binary && bytes.size() >= 12) {  // tinygltf's own message for this is "Invalid glTF binary."
        uint32_t declared = 0;
        std::memcpy(&declared, bytes.data() + 8, 4);
        if (declared > bytes.size())
            c.fail("", "truncated: its GLB header declares " + std::to_string(declared) + " bytes, the file has " +
                           std::to_string(bytes.size()));
    }

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&keepImageBytes, &c.model);
    std::string err, warnings;
    bool ok = false;
    try {  // tinygltf reports most problems in `err`, a few as exceptions (std::vector::at on empty data)
        ok = binary
                 ? loader.LoadBinaryFromMemory(&c.model, &err, &warnings, bytes.data(), unsigned(bytes.size()), c.dir)
                 : loader.LoadASCIIFromString(&c.model, &err, &warnings, reinterpret_cast<const char*>(bytes.data()),
                                              unsigned(bytes.size()), c.dir);
    } catch (const std::exception& e) {
        c.fail("", std::string("malformed glTF: ") + e.what());
    }
    for (const std::string& l : lines(warnings)) c.warnAt("", l);
    if (!ok) {
        std::string msg;
        for (const std::string& l : lines(err)) msg += (msg.empty() ? "" : "; ") + l;
        c.fail("", msg.empty() ? "malformed glTF" : msg);
    }
    for (const std::string& l : lines(err)) c.warnAt("", l);  // what tinygltf reports and still loads
    for (size_t i = 0; i < c.model.extensionsRequired.size(); ++i)
        if (!supported(c.model.extensionsRequired[i]))
            c.fail(at("extensionsRequired", int(i)),
                   "extension " + c.model.extensionsRequired[i] + " is required and raylab does not support it");
    std::string ignored;
    for (const std::string& e : c.model.extensionsUsed)
        if (!supported(e)) ignored += (ignored.empty() ? "" : ", ") + e;
    if (!ignored.empty()) c.warnAt("extensionsUsed", "not supported, ignored: " + ignored);
    if (!c.model.animations.empty()) c.warnAt("animations", "ignored: the scene is rendered at rest");
}

// ---- transforms
Mat4 localTransform(const Context& c, const tinygltf::Node& n, const std::string& where) {
    Mat4 m;
    auto finite = [&](const std::vector<double>& v, size_t size, const char* name) {
        if (v.size() != size)
            c.fail(where, std::string(name) + " has " + std::to_string(v.size()) + " numbers, expected " +
                              std::to_string(size));
        for (double d : v)
            if (!std::isfinite(d)) c.fail(where, std::string(name) + " is not finite");
    };
    if (!n.matrix.empty()) {
        finite(n.matrix, 16, "matrix");
        for (int i = 0; i < 16; ++i) m.m[i % 4][i / 4] = float(n.matrix[i]);  // glTF stores columns
        if (n.matrix[3] != 0.0 || n.matrix[7] != 0.0 || n.matrix[11] != 0.0 || n.matrix[15] != 1.0)
            c.fail(where, "matrix is not affine (its last row must be 0 0 0 1)");
        return m;
    }
    Vec3 t(0.f), s(1.f);
    double q[4] = {0, 0, 0, 1};  // x, y, z, w
    if (!n.translation.empty()) {
        finite(n.translation, 3, "translation");
        t = Vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2]));
    }
    if (!n.scale.empty()) {
        finite(n.scale, 3, "scale");
        s = Vec3(float(n.scale[0]), float(n.scale[1]), float(n.scale[2]));
    }
    if (!n.rotation.empty()) {
        finite(n.rotation, 4, "rotation");
        const double len = std::sqrt(n.rotation[0] * n.rotation[0] + n.rotation[1] * n.rotation[1] +
                                     n.rotation[2] * n.rotation[2] + n.rotation[3] * n.rotation[3]);
        if (!(len > 0.0)) c.fail(where, "rotation is a zero quaternion");
        for (int i = 0; i < 4; ++i) q[i] = n.rotation[i] / len;  // glTF asks for unit quaternions; normalize
    }
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    for (int i = 0; i < 3; ++i) {  // T * R * S
        for (int j = 0; j < 3; ++j) m.m[i][j] = float(r[i][j]) * s[j];
        m.m[i][3] = t[i];
    }
    return m;
}

Vec3 columnOf(const Mat4& m, int j) { return {m.m[0][j], m.m[1][j], m.m[2][j]}; }

float determinant3(const Mat4& m) { return dot(columnOf(m, 0), cross(columnOf(m, 1), columnOf(m, 2))); }

// ---- camera: glTF's looks along -Z with +Y up in its node's frame (3.10.1).
void setCamera(Context& c, int index, const Mat4& world, const std::string& where) {
    const std::string cw = at("cameras", index);
    if (index < 0 || size_t(index) >= c.model.cameras.size())
        c.fail(where, "camera " + std::to_string(index) + " does not exist");
    const tinygltf::Camera& gc = c.model.cameras[index];
    if (gc.type == "orthographic") {
        c.warnAt(cw, "orthographic cameras not supported, camera skipped");
        return;
    }
    if (gc.type != "perspective") c.fail(cw, "unknown camera type '" + gc.type + "'");
    const double yfov = gc.perspective.yfov, aspect = gc.perspective.aspectRatio;
    if (!(yfov > 0.0 && yfov < kPi)) c.fail(cw + ".perspective", "yfov must lie in (0, pi)");
    if (!(aspect >= 0.0) || !std::isfinite(aspect)) c.fail(cw + ".perspective", "aspectRatio must be > 0");
    Camera& cam = c.scene.camera;
    // glTF gives no image size: 512 rows, as many columns as the aspect ratio asks (square without one).
    cam.height = 512;
    cam.width = aspect > 0.0 ? int(std::lround(512.0 * aspect)) : 512;
    if (const std::string problem = imageSizeProblem(cam.width, cam.height); !problem.empty())
        c.fail(cw + ".perspective", "aspectRatio gives an image of " + problem);
    cam.tanHalfFovX = float(std::tan(0.5 * yfov) * cam.width / cam.height);
    Vec3 f = -columnOf(world, 2), up = columnOf(world, 1);
    if (!(lengthSquared(f) > 0.f)) c.fail(where, "degenerate camera transform");
    f = normalize(f);
    up = up - f * dot(up, f);
    if (!(lengthSquared(up) > 0.f)) c.fail(where, "degenerate camera transform");
    up = normalize(up);
    cam.position = columnOf(world, 3), cam.forward = f, cam.up = up, cam.right = cross(f, up);
    if (!isFiniteVec(cam.position) || !isFiniteVec(cam.right)) c.fail(where, "degenerate camera transform");
    c.scene.hasCamera = true;
}

// ---- KHR_lights_punctual: intensities in candela (point, spot) and lux (directional) are taken 1:1 as raylab's
// intensity and irradiance (docs/scene-formats.md: raylab's units are then photometric, in nits).
void addLight(Context& c, int index, const Mat4& world, const std::string& where) {
    if (index < 0 || size_t(index) >= c.model.lights.size())
        c.fail(where + ".extensions.KHR_lights_punctual", "light " + std::to_string(index) + " does not exist");
    const tinygltf::Light& gl = c.model.lights[index];
    const std::string lw = "extensions.KHR_lights_punctual." + at("lights", index);
    Vec3 colour(1.f);
    if (!gl.color.empty()) {
        if (gl.color.size() != 3) c.fail(lw, "color must have 3 numbers");
        colour = Vec3(float(gl.color[0]), float(gl.color[1]), float(gl.color[2]));
    }
    if (!(gl.intensity >= 0.0) || !std::isfinite(gl.intensity)) c.fail(lw, "intensity must be finite and >= 0");
    Light l;
    l.radiance = colour * float(gl.intensity);
    if (!isFiniteVec(l.radiance) || minComponent(l.radiance) < 0.f) c.fail(lw, "color must be finite and >= 0");
    if (gl.range > 0.0) c.warnAt(lw, "range ignored: raylab's lights fall off with the inverse square alone");
    l.position = columnOf(world, 3);
    l.direction = world.transformVector(Vec3(0.f, 0.f, -1.f));  // lights shine along -Z of their node
    if (gl.type == "point") {
        l.type = LightType::Point;
    } else if (gl.type == "spot") {
        l.type = LightType::Spot;
        const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
        if (!(inner >= 0.0 && inner < outer && outer <= 0.5 * kPi))
            c.fail(lw + ".spot", "cone angles must satisfy 0 <= innerConeAngle < outerConeAngle <= pi/2");
        l.cosCutoff = float(std::cos(outer));
        l.cosFalloffStart = float(std::cos(inner));
    } else if (gl.type == "directional") {
        l.type = LightType::Directional;
    } else {
        c.fail(lw, "unknown light type '" + gl.type + "'");
    }
    if (!isFiniteVec(l.position) || !(lengthSquared(l.direction) > 0.f) || !isFiniteVec(l.direction))
        c.fail(where, "degenerate light transform");
    l.direction = normalize(l.direction);
    c.scene.lights.push_back(l);
}

// ---- the node tree, depth first in the order glTF lists the nodes (so "the first camera" is well defined).
void addNodes(Context& c, const std::vector<int>& roots, const std::string& rootsWhere) {
    const tinygltf::Model& m = c.model;
    std::vector<char> reached(m.nodes.size(), 0);
    struct Pending {
        int node;
        Mat4 parent;
        std::string referrer;  // the JSON path that names the node
    };
    std::vector<Pending> stack;  // explicit: a deep chain of nodes must not exhaust the C++ stack
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, Mat4{}, rootsWhere});
    int extraCameras = 0;
    bool skinned = false;
    while (!stack.empty()) {
        const Pending p = stack.back();
        stack.pop_back();
        const int index = p.node;
        if (index < 0 || size_t(index) >= m.nodes.size())
            c.fail(p.referrer,
                   "node " + std::to_string(index) + " does not exist (" + std::to_string(m.nodes.size()) + " nodes)");
        const std::string where = at("nodes", index);
        if (reached[index]) c.fail(where, "reached twice: glTF nodes form a tree (a cycle, or two parents)");
        reached[index] = 1;
        const tinygltf::Node& n = m.nodes[index];
        const Mat4 world = p.parent * localTransform(c, n, where);
        if (n.mesh >= 0) {
            skinned |= n.skin >= 0;
            const std::vector<uint32_t>& ids = meshFor(c, n.mesh);
            if (!(std::fabs(determinant3(world)) > 0.f))  // a zero scale hides a node (glTF allows it)
                c.warnAt(where, "zero scale: mesh not placed");
            else
                for (uint32_t id : ids) c.scene.instances.push_back(MeshInstance{id, world, -1, Vec3(0.f), false});
        }
        if (n.camera >= 0) {
            if (c.scene.hasCamera)
                ++extraCameras;
            else
                setCamera(c, n.camera, world, where);
        }
        if (auto e = n.extensions.find("KHR_lights_punctual"); e != n.extensions.end()) {
            if (!e->second.IsObject() || !e->second.Has("light") || !e->second.Get("light").IsInt())
                c.fail(where + ".extensions.KHR_lights_punctual", "expected an object with an integer 'light'");
            addLight(c, e->second.Get("light").GetNumberAsInt(), world, where);
        }
        for (auto it = n.children.rbegin(); it != n.children.rend(); ++it)
            stack.push_back({*it, world, where + ".children"});
    }
    if (extraCameras > 0) c.warnAt("", std::to_string(extraCameras) + " more camera(s) after the first one ignored");
    if (skinned) c.warnAt("skins", "skinning ignored: skinned meshes are placed by their node, in the bind pose");
}

void load(Context& c) {
    parse(c);
    const tinygltf::Model& m = c.model;
    c.scene.name = std::filesystem::path(c.path).stem().string();
    if (m.scenes.empty()) {  // glTF allows a file without scenes: render every node without a parent
        std::vector<char> child(m.nodes.size(), 0);
        for (const tinygltf::Node& n : m.nodes)
            for (int k : n.children)
                if (k >= 0 && size_t(k) < child.size()) child[k] = 1;
        std::vector<int> roots;
        for (size_t i = 0; i < m.nodes.size(); ++i)
            if (!child[i]) roots.push_back(int(i));
        if (!roots.empty()) c.warnAt("", "no scenes: every node without a parent is rendered");
        addNodes(c, roots, "nodes");
    } else {
        const int s = m.defaultScene >= 0 ? m.defaultScene : 0;  // no `scene`: the first (glTF leaves it open)
        if (size_t(s) >= m.scenes.size())
            c.fail("scene",
                   "scene " + std::to_string(s) + " does not exist (" + std::to_string(m.scenes.size()) + " scenes)");
        addNodes(c, m.scenes[s].nodes, at("scenes", s) + ".nodes");
    }
    if (!c.scene.hasCamera) c.warnAt("", "no perspective camera: raylab's default camera is used");
}

}  // namespace
}  // namespace gltf

void loadGltf(const std::string& path, Scene& scene) {
    gltf::Context c(path, scene);
    gltf::load(c);
}

}  // namespace rl
