// pbrt-v4 shapes: trianglemesh, plymesh, bilinearmesh (split into triangles), disk (tessellated), sphere
// (raylab's analytic sphere); pbrt's front side (the winding, flipped by ReverseOrientation and by mirroring
// transforms, or the normals N where given); diffuse area lights on them.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include "scene/pbrt_internal.h"
#include "scene/ply_reader.h"

namespace rl::pbrt {
namespace {

// Checks the vertex references of a mesh parameter list against the point count.
void checkIndices(const Param* ip, size_t points, const char* shape) {
    for (size_t i = 0; i < ip->numbers.size(); ++i) {
        double v = ip->numbers[i];
        if (v < 0 || v >= double(points))
            fail(ip->loc, std::string(shape) + ": indices[" + std::to_string(i) + "] = " + std::to_string(int64_t(v)) +
                              " is out of range (P has " + std::to_string(points) + " points)");
    }
}

float worldArea(const Mesh& mesh, const Mat4& m) {
    double a = 0.0;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        Vec3 p0 = m.transformPoint(mesh.positions[mesh.indices[t]]);
        Vec3 p1 = m.transformPoint(mesh.positions[mesh.indices[t + 1]]);
        Vec3 p2 = m.transformPoint(mesh.positions[mesh.indices[t + 2]]);
        a += 0.5 * double(length(cross(p1 - p0, p2 - p0)));
    }
    return float(a);
}

// Reads P, N, uv of a trianglemesh or bilinearmesh with their counts checked.
void readVertices(const Params& p, const Loc& loc, const char* shape, Mesh& mesh) {
    mesh.positions = p.getVec3s("P", "point3");
    if (mesh.positions.empty()) fail(loc, std::string(shape) + " needs \"point3 P\"");
    mesh.normals = p.getVec3s("N", "normal3");
    if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
        fail(p.find("N", "normal3")->loc, std::string(shape) + ": " + std::to_string(mesh.normals.size()) +
                                              " normals for " + std::to_string(mesh.positions.size()) + " points");
    mesh.uvs = p.getPoint2s("uv");
    if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size())
        fail(p.find("uv", "point2 float")->loc, std::string(shape) + ": " + std::to_string(mesh.uvs.size()) +
                                                    " uvs for " + std::to_string(mesh.positions.size()) + " points");
    for (const char* ignored : {"S", "faceIndices"})  // tangents and face ids: nothing in raylab uses them
        if (p.has(ignored)) p.find(ignored, "vector3 integer");
}

Mesh triangleMesh(const Params& p, const Loc& loc) {
    Mesh mesh;
    readVertices(p, loc, "trianglemesh", mesh);
    const Param* ip = p.find("indices", "integer");
    if (!ip) {
        if (mesh.positions.size() != 3)
            fail(loc, "trianglemesh needs \"integer indices\" (only a single triangle's 3 points may go without)");
        mesh.indices = {0, 1, 2};
        return mesh;
    }
    if (ip->numbers.empty() || ip->numbers.size() % 3)
        fail(ip->loc, "trianglemesh: the number of indices (" + std::to_string(ip->numbers.size()) +
                          ") must be a non-zero multiple of 3");
    checkIndices(ip, mesh.positions.size(), "trianglemesh");
    for (double v : ip->numbers) mesh.indices.push_back(uint32_t(v));
    return mesh;
}

// pbrt's bilinear patch (p00, p10, p01, p11) as the triangles (p00, p10, p11) and (p00, p11, p01): the same
// front side (cross(dp/du, dp/dv)) and, for planar patches, the same surface. Without uvs each patch gets
// pbrt's own parametrization, (0,0) .. (1,1), on vertices of its own.
Mesh bilinearMesh(const Params& p, const Loc& loc) {
    Mesh in;
    readVertices(p, loc, "bilinearmesh", in);
    std::vector<uint32_t> quads;
    const Param* ip = p.find("indices", "integer");
    if (!ip) {
        if (in.positions.size() != 4)
            fail(loc, "bilinearmesh needs \"integer indices\" (only a single patch's 4 points may go without)");
        quads = {0, 1, 2, 3};
    } else {
        if (ip->numbers.empty() || ip->numbers.size() % 4)
            fail(ip->loc, "bilinearmesh: the number of indices (" + std::to_string(ip->numbers.size()) +
                              ") must be a non-zero multiple of 4");
        checkIndices(ip, in.positions.size(), "bilinearmesh");
        for (double v : ip->numbers) quads.push_back(uint32_t(v));
    }
    Mesh mesh;
    const bool ownUvs = in.uvs.empty();
    if (!ownUvs) mesh = in, mesh.indices.clear();
    const Vec2 corner[4] = {{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}, {1.f, 1.f}};
    for (size_t q = 0; q < quads.size(); q += 4) {
        uint32_t v[4];
        for (int k = 0; k < 4; ++k) {
            v[k] = quads[q + size_t(k)];
            if (ownUvs) {
                mesh.positions.push_back(in.positions[v[k]]);
                if (!in.normals.empty()) mesh.normals.push_back(in.normals[v[k]]);
                mesh.uvs.push_back(corner[k]);
                v[k] = uint32_t(mesh.positions.size() - 1);
            }
        }
        for (uint32_t k : {v[0], v[1], v[3], v[0], v[3], v[2]}) mesh.indices.push_back(k);
    }
    return mesh;
}

// pbrt's disk (z = height, radius, innerradius, phimax) tessellated: raylab has no analytic disk. Segments
// every 360/64 degrees or finer; front side +z (counter-clockwise seen from +z), pbrt's uv: u = phi / phimax,
// v = 0 on the outer rim and 1 on the inner one.
Mesh diskMesh(const Params& p, const Loc& loc) {
    const float h = p.getFloat("height", 0.f), r = p.getFloat("radius", 1.f), ri = p.getFloat("innerradius", 0.f);
    const float phimax = p.getFloat("phimax", 360.f);
    if (!(r > 0.f)) fail(loc, "disk radius must be > 0");
    if (!(ri >= 0.f && ri < r)) fail(loc, "disk innerradius must be in [0, radius)");
    if (!(phimax > 0.f && phimax <= 360.f)) fail(loc, "disk phimax must be in (0, 360] degrees");
    const int n = std::max(3, int(std::ceil(64.f * phimax / 360.f)));
    Mesh m;
    for (int i = 0; i <= n; ++i) {
        float u = float(i) / float(n), phi = u * phimax * kPi / 180.f;
        Vec3 dir(std::cos(phi), std::sin(phi), 0.f);
        m.positions.push_back(dir * r + Vec3(0.f, 0.f, h));
        m.positions.push_back(dir * ri + Vec3(0.f, 0.f, h));
        m.uvs.push_back({u, 0.f}), m.uvs.push_back({u, 1.f});
    }
    for (uint32_t i = 0; i < uint32_t(n); ++i) {
        uint32_t o0 = 2 * i, i0 = o0 + 1, o1 = o0 + 2, i1 = o0 + 3;
        for (uint32_t k : {i0, o0, o1}) m.indices.push_back(k);
        if (ri > 0.f)
            for (uint32_t k : {i0, o1, i1}) m.indices.push_back(k);
    }
    return m;
}

// Similarity transforms only: raylab's spheres are analytic (centre, radius).
SphereShape placeSphere(const Loc& loc, SphereShape s, const Mat4& m) {
    Vec3 c0(m.m[0][0], m.m[1][0], m.m[2][0]), c1(m.m[0][1], m.m[1][1], m.m[2][1]), c2(m.m[0][2], m.m[1][2], m.m[2][2]);
    float l0 = length(c0), l1 = length(c1), l2 = length(c2), lmax = std::max({l0, l1, l2});
    float tol = 1e-4f * lmax * lmax;
    if (!(lmax > 0.f) || std::fabs(l0 - l1) > 1e-4f * lmax || std::fabs(l0 - l2) > 1e-4f * lmax ||
        std::fabs(dot(c0, c1)) > tol || std::fabs(dot(c0, c2)) > tol || std::fabs(dot(c1, c2)) > tol)
        fail(loc,
             "sphere: the transform must be a uniform scale, rotation and translation (raylab's spheres are "
             "analytic)");
    s.center = m.transformPoint(s.center);
    s.radius *= (l0 + l1 + l2) / 3.f;
    return s;
}

}  // namespace

// With normals, pbrt's front side is the side of N (the geometric normal is flipped towards it), while
// raylab's emitting side is the winding's: each triangle is wound to agree with its normals in world space.
// The world winding of a mirroring transform (det < 0) is reversed relative to the normals, which transform
// by the inverse transpose, so the test carries det's sign.
uint32_t Loader::addMesh(Mesh mesh, bool hasNormals, bool detNegative) {
    if (hasNormals)
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            uint32_t* v = &mesh.indices[t];
            Vec3 c = cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]);
            float d = dot(c, mesh.normals[v[0]] + mesh.normals[v[1]] + mesh.normals[v[2]]);
            if (detNegative ? d > 0.f : d < 0.f) std::swap(v[1], v[2]);
        }
    mesh.triangleMaterial.assign(mesh.numTriangles(), 0);
    scene_.meshes.push_back(std::move(mesh));
    return uint32_t(scene_.meshes.size() - 1);
}

void Loader::shape(const std::string& type, const Params& p, const Loc& loc) {
    const Mat4& m = gs_.ctm;
    const float det = determinant3(m);
    if (!(std::fabs(det) > 0.f)) fail(loc, "Shape \"" + type + "\": the current transform is singular");
    const bool instanced = !currentObject_.empty();
    ShapeRecord r;
    r.loc = loc;
    r.toWorld = m;
    r.material = gs_.material;
    r.reverse = gs_.reverseOrientation;
    if (p.has("alpha")) {
        p.find("alpha", "float texture");
        warnOnce("alpha", loc, "Shape \"alpha\" (cut-outs) is not supported, ignored");
    }
    for (const char* ignored : {"displacement", "edgelength", "emissionfilename"})
        if (p.has(ignored)) {
            p.find(ignored, "float texture string");
            warnOnce(std::string("shape-") + ignored, loc,
                     std::string("Shape \"") + ignored + "\" is not supported, ignored");
        }

    float area = 0.f;
    if (type == "sphere") {
        r.sphere = true;
        float radius = p.getFloat("radius", 1.f);
        if (!(radius > 0.f)) fail(loc, "sphere radius must be > 0");
        float zmin = p.getFloat("zmin", -radius), zmax = p.getFloat("zmax", radius),
              phimax = p.getFloat("phimax", 360.f);
        if (zmin > -radius || zmax < radius || phimax < 360.f)
            fail(loc, "partial spheres (zmin, zmax, phimax) are not supported: raylab's spheres are whole");
        r.sphereShape.radius = radius;
        area = 4.f * kPi * radius * radius * std::pow(std::fabs(det), 2.f / 3.f);
        if (r.reverse != (det < 0.f))
            warnOnce("sphere-inside", loc,
                     "sphere: ReverseOrientation / a mirroring transform would turn its "
                     "normals inwards; raylab's spheres face outwards");
    } else if (type == "trianglemesh" || type == "bilinearmesh" || type == "plymesh" || type == "disk") {
        Mesh mesh;
        std::string key;
        bool cached = false;
        if (type == "plymesh") {
            std::string file = resolveFile(loc, p.getString("filename", ""), "PLY file");
            key = file + (det < 0.f ? "|mirrored" : "");
            auto it = plyMeshes_.find(key);
            if (it != plyMeshes_.end()) {
                cached = true;
                r.mesh = it->second;
                r.hasNormals = !scene_.meshes[r.mesh].normals.empty();
            } else {
                try {
                    mesh = readPly(file);
                } catch (const SceneError& e) {
                    throw SceneError(std::string(e.what()) + " (referenced at " + loc.str() + ")");
                }
                mesh.name = std::filesystem::path(file).stem().string();
            }
        } else {
            mesh = type == "trianglemesh" ? triangleMesh(p, loc)
                   : type == "disk"       ? diskMesh(p, loc)
                                          : bilinearMesh(p, loc);
            mesh.name = type + "@" + std::to_string(loc.line);
        }
        if (!cached) {
            r.hasNormals = !mesh.normals.empty();
            r.mesh = addMesh(std::move(mesh), r.hasNormals, det < 0.f);
            if (!key.empty()) plyMeshes_[key] = r.mesh;
        }
        if (gs_.area && !instanced && gs_.area->power > 0.f) area = worldArea(scene_.meshes[r.mesh], m);
    } else {
        warnOnce("shape:" + type, loc, "unsupported shape \"" + type + "\" skipped");
        for (const Param& q : p.list) q.used = true;
        return;
    }
    reportUnused(p, "Shape \"" + type + "\"");

    if (gs_.area) {
        const AreaLight& a = *gs_.area;
        if (instanced) {
            warnOnce("instanced-area", loc,
                     "area lights inside ObjectBegin are not supported (as in pbrt-v4), the "
                     "instance does not emit");
        } else {
            r.emission = a.radiance;
            if (a.power > 0.f) {
                if (!(area > 0.f)) fail(a.loc, "area light \"power\" on a shape without area");
                r.emission *= a.power / ((a.twoSided ? 2.f : 1.f) * area * kPi);
            }
            if (a.twoSided) warnOnce("twosided", a.loc, "two-sided area lights: raylab's emit on the front side only");
            if (r.sphere && r.reverse != (det < 0.f))
                fail(loc,
                     "an emitting sphere turned inside out (ReverseOrientation or a mirroring transform) is not "
                     "supported: raylab's sphere lights emit outwards");
        }
    }
    (instanced ? objects_[currentObject_] : world_).push_back(r);
}

void Loader::placeRecord(const ShapeRecord& r, const Mat4& outer, bool instanced) {
    std::optional<uint32_t> mat = materialId(r.material);
    if (!mat) {
        warnOnce("interface", r.loc, "shapes with the \"interface\" material (medium boundaries) are skipped");
        return;
    }
    const Mat4 m = instanced ? outer * r.toWorld : r.toWorld;
    if (r.sphere) {
        SphereShape s = placeSphere(r.loc, r.sphereShape, m);
        s.material = *mat;
        s.emission = r.emission;
        scene_.spheres.push_back(s);
        return;
    }
    MeshInstance inst;
    inst.mesh = r.mesh;
    inst.toWorld = m;
    inst.materialOverride = int32_t(*mat);
    inst.emission = r.emission;
    // Without normals pbrt's front side is the winding's, reversed by ReverseOrientation and by a mirroring
    // transform (pbrt keeps the object-space orientation); with normals the mesh is already wound to them
    // and ReverseOrientation flips both (pbrt negates N).
    inst.flipNormals = r.hasNormals ? r.reverse : (r.reverse != (determinant3(m) < 0.f));
    scene_.instances.push_back(inst);
}

}  // namespace rl::pbrt
