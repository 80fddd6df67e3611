// Mitsuba shapes: OBJ and PLY meshes, primitive meshes, spheres, area emitters, shape groups and instances.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "scene/builtin_scenes.h"
#include "scene/mitsuba_internal.h"
#include "scene/obj_loader.h"
#include "scene/ply_reader.h"

namespace rl::mitsuba {
namespace {

// Angle-weighted vertex normals (Mitsuba recomputes them for meshes without
// normals unless face_normals is set); vertices at the same position share one.
void computeSmoothNormals(Mesh& mesh) {
    struct Key {
        float x, y, z;
        bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
    };
    struct Hash {
        size_t operator()(const Key& k) const {
            return std::hash<float>()(k.x) * 73856093u ^ std::hash<float>()(k.y) * 19349663u ^
                   std::hash<float>()(k.z) * 83492791u;
        }
    };
    std::unordered_map<Key, uint32_t, Hash> ids;
    std::vector<uint32_t> group(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3& p = mesh.positions[i];
        group[i] = ids.try_emplace(Key{p.x, p.y, p.z}, uint32_t(ids.size())).first->second;
    }
    std::vector<Vec3> acc(ids.size(), Vec3(0.f));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t* v = &mesh.indices[t];
        Vec3 n = cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]);
        if (!(lengthSquared(n) > 0.f)) continue;
        n = normalize(n);
        for (int k = 0; k < 3; ++k) {
            Vec3 a = mesh.positions[v[(k + 1) % 3]] - mesh.positions[v[k]];
            Vec3 b = mesh.positions[v[(k + 2) % 3]] - mesh.positions[v[k]];
            float la = length(a), lb = length(b);
            if (la <= 0.f || lb <= 0.f) continue;
            acc[group[v[k]]] += n * acosf(clampf(dot(a, b) / (la * lb), -1.f, 1.f));
        }
    }
    mesh.normals.resize(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        Vec3 n = acc[group[i]];
        mesh.normals[i] = lengthSquared(n) > 0.f ? normalize(n) : Vec3(0.f, 0.f, 1.f);
    }
}

}  // namespace

uint32_t Loader::addMesh(Mesh mesh) {
    scene_.meshes.push_back(std::move(mesh));
    return uint32_t(scene_.meshes.size() - 1);
}

uint32_t Loader::primitiveMesh(const std::string& type) {
    auto it = meshes_.find(type);
    if (it != meshes_.end()) return it->second;
    Mesh m = type == "rectangle" ? makeRectangleMesh() : type == "cube" ? makeCubeMesh() : makeDiskMesh(64);
    return meshes_[type] = addMesh(std::move(m));
}

uint32_t Loader::fileMesh(Node n, const std::string& type) {
    std::string file = resolveFile(n, getString(n, "filename", ""), type == "obj" ? "OBJ file" : "PLY file");
    bool faceNormals = getBool(n, "face_normals", false);
    bool flipTex = type == "obj" ? getBool(n, "flip_tex_coords", true) : false;
    std::string key = file + (faceNormals ? "|fn" : "") + (flipTex ? "|flip" : "");
    auto it = meshes_.find(key);
    if (it != meshes_.end()) return it->second;
    Mesh m;
    try {
        m = type == "obj" ? loadObjGeometry(file) : readPly(file);
    } catch (const SceneError& e) {
        throw SceneError(std::string(e.what()) + " (referenced at " + where(n) + ")");
    }
    // raylab's v points up the image (OBJ's convention); Mitsuba's points down,
    // and its OBJ reader flips v unless flip_tex_coords is false.
    if (!flipTex)
        for (Vec2& uv : m.uvs) uv.y = 1.f - uv.y;
    if (faceNormals)
        m.normals.clear();
    else if (m.normals.empty())
        computeSmoothNormals(m);
    return meshes_[key] = addMesh(std::move(m));
}

Vec3 Loader::areaEmission(Node shape) {
    Vec3 e(0.f);
    for (Node c : shape.children()) {
        if (c.type() != pugi::node_element) continue;
        Node em = resolve(c);
        if (std::string(em.name()) != "emitter") continue;
        std::string type = em.attribute("type").value();
        if (type != "area") {
            warnAt(em, "emitter '" + type + "' inside a shape is not supported, ignored");
            continue;
        }
        e = getColor(em, "radiance", Vec3(1.f));
    }
    return e;
}

SphereShape Loader::transformSphere(Node n, SphereShape s, const Mat4& m) const {
    Vec3 c0 = column(m, 0), c1 = column(m, 1), c2 = column(m, 2);
    float l0 = length(c0), l1 = length(c1), l2 = length(c2), lmax = std::max({l0, l1, l2});
    float tol = 1e-4f * lmax * lmax;
    if (!(lmax > 0.f) || fabsf(l0 - l1) > 1e-4f * lmax || fabsf(l0 - l2) > 1e-4f * lmax || fabsf(dot(c0, c1)) > tol ||
        fabsf(dot(c0, c2)) > tol || fabsf(dot(c1, c2)) > tol)
        fail(n, "sphere to_world must be a uniform scale, rotation and translation");
    s.center = m.transformPoint(s.center);
    s.radius *= (l0 + l1 + l2) / 3.f;
    return s;
}

void Loader::parseShape(Node n, ShapeSink sink) {
    std::string type = n.attribute("type").value();
    if (type == "shapegroup") {
        if (groups_.count(n.internal_object())) return;  // already built for an earlier instance
        groupsBeingBuilt_.insert(n.internal_object());
        ShapeGroup g;  // filled apart from groups_, so that nothing appends to what is being read
        for (Node c : n.children())
            if (c.type() == pugi::node_element && std::string(resolve(c).name()) == "shape")
                parseShape(resolve(c), ShapeSink{&g.instances, &g.spheres});
        groupsBeingBuilt_.erase(n.internal_object());
        groups_[n.internal_object()] = std::move(g);
        return;
    }
    Mat4 toWorld = getTransform(n);
    if (type == "instance") {
        Node ref = n.child("ref");
        Node target = ref ? resolve(ref) : Node();
        if (!target || std::string(target.attribute("type").value()) != "shapegroup")
            fail(n, "instance needs a <ref> to a shapegroup");
        // Found by fuzz_mitsuba: a group holding an instance of itself grew without end.
        if (groupsBeingBuilt_.count(target.internal_object()))
            fail(n, "shapegroup '" + std::string(target.attribute("id").value()) +
                        "' contains an instance of itself (directly or through another group)");
        parseShape(target, sink);  // builds the group once, even when it is defined later
        const ShapeGroup& g = groups_[target.internal_object()];
        for (MeshInstance inst : g.instances) {
            inst.toWorld = toWorld * inst.toWorld;
            sink.instances->push_back(inst);
        }
        for (const SphereShape& s : g.spheres) sink.spheres->push_back(transformSphere(n, s, toWorld));
        return;
    }
    bool isMesh = type == "obj" || type == "ply" || type == "rectangle" || type == "cube" || type == "disk";
    if (!isMesh && type != "sphere") {
        warnAt(n, "unsupported shape '" + type + "' ignored");
        return;
    }
    Node bsdf = nestedBsdf(n, false);
    uint32_t material = bsdf ? materialFor(bsdf) : defaultMaterial();
    Vec3 emission = areaEmission(n);
    bool flip = getBool(n, "flip_normals", false);
    if (type == "sphere") {
        if (flip) warnAt(n, "flip_normals on a sphere is not supported, ignored");
        SphereShape s;
        s.center = getPoint(n, "center").value_or(Vec3(0.f));
        s.radius = getFloat(n, "radius", 1.f);
        if (!(s.radius > 0.f)) fail(n, "sphere radius must be positive");
        s.material = material;
        s.emission = emission;
        sink.spheres->push_back(transformSphere(n, s, toWorld));
        return;
    }
    MeshInstance inst;
    inst.mesh = type == "obj" || type == "ply" ? fileMesh(n, type) : primitiveMesh(type);
    inst.toWorld = toWorld;
    inst.materialOverride = int32_t(material);
    inst.emission = emission;
    inst.flipNormals = flip;
    sink.instances->push_back(inst);
}

}  // namespace rl::mitsuba
