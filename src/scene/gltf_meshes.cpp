// glTF mesh primitives as raylab meshes: one raylab Mesh per primitive (a primitive has its own material and its
// own set of attributes, while a raylab Mesh has one vertex layout), shared by every node that uses the glTF mesh.
#include <string>
#include <vector>

#include "scene/gltf_internal.h"

namespace rl::gltf {
namespace {

const char* modeName(int mode) {
    static const char* const names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    return mode >= 0 && mode < 4 ? names[mode] : "unknown";
}

int attribute(const tinygltf::Primitive& p, const char* name) {
    auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
}

// Triangles of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive, in glTF's winding (3.7.2.1: front faces
// counter-clockwise, as raylab's).
std::vector<uint32_t> triangles(const Context& c, int mode, const std::vector<uint32_t>& v, const std::string& where) {
    std::vector<uint32_t> t;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (v.size() % 3 != 0)
            c.fail(where, std::to_string(v.size()) + " vertex indices for TRIANGLES, not a multiple of 3");
        return v;
    }
    if (v.size() < 3) return t;
    t.reserve((v.size() - 2) * 3);
    for (size_t i = 0; i + 2 < v.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
            t.insert(t.end(), {v[i + 1], v[i + 2], v[0]});
        else if (i % 2 == 0)
            t.insert(t.end(), {v[i], v[i + 1], v[i + 2]});
        else  // odd strip triangles swap their first two vertices to keep the winding
            t.insert(t.end(), {v[i + 1], v[i], v[i + 2]});
    }
    return t;
}

// The primitive as a mesh; false (warned) when it has no triangles to render.
bool convertPrimitive(Context& c, const tinygltf::Primitive& p, const std::string& where, Mesh& mesh) {
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;  // glTF's default mode
    if (mode >= 0 && mode < TINYGLTF_MODE_TRIANGLES) {
        c.warnAt(where, std::string("mode ") + modeName(mode) + " is not a surface, primitive skipped");
        return false;
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
        c.fail(where, "unknown primitive mode " + std::to_string(mode));
    const int position = attribute(p, "POSITION");
    if (position < 0) c.fail(where, "no POSITION attribute");

    const std::vector<float> pos = readFloats(c, position, 3, where + ".attributes.POSITION");
    const size_t n = pos.size() / 3;
    if (n > size_t(UINT32_MAX)) c.fail(where, "more than 2^32 vertices");
    for (size_t i = 0; i < n; ++i) mesh.positions.emplace_back(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    auto sameCount = [&](size_t count, const char* name) {
        if (count != n)
            c.fail(where,
                   std::string(name) + " has " + std::to_string(count) + " elements, POSITION " + std::to_string(n));
    };
    if (const int normal = attribute(p, "NORMAL"); normal >= 0) {
        const std::vector<float> v = readFloats(c, normal, 3, where + ".attributes.NORMAL");
        sameCount(v.size() / 3, "NORMAL");
        for (size_t i = 0; i < n; ++i) mesh.normals.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
    if (const int uv = attribute(p, "TEXCOORD_0"); uv >= 0) {
        const std::vector<float> v = readFloats(c, uv, 2, where + ".attributes.TEXCOORD_0");
        sameCount(v.size() / 2, "TEXCOORD_0");
        // glTF's (0, 0) is the image's top-left corner, raylab's its bottom-left.
        for (size_t i = 0; i < n; ++i) mesh.uvs.emplace_back(v[2 * i], 1.f - v[2 * i + 1]);
    }
    if (attribute(p, "COLOR_0") >= 0) c.warnAt(where, "vertex colours (COLOR_0) ignored");
    if (!p.targets.empty()) c.warnAt(where, "morph targets ignored: the base shape is rendered");

    std::vector<uint32_t> vertices;
    if (p.indices >= 0) {
        vertices = readIndices(c, p.indices, where + ".indices");
        for (uint32_t i : vertices)
            if (i >= n)
                c.fail(where, "index " + std::to_string(i) + " out of range (" + std::to_string(n) + " vertices)");
    } else {
        vertices.resize(n);
        for (size_t i = 0; i < n; ++i) vertices[i] = uint32_t(i);
    }
    mesh.indices = triangles(c, mode, vertices, where);
    if (mesh.indices.empty()) {
        c.warnAt(where, "no triangles, primitive skipped");
        return false;
    }
    mesh.triangleMaterial.assign(mesh.numTriangles(), materialFor(c, p.material));
    const Vec3 e = emissionOf(c, p.material);
    if (!isBlack(e)) mesh.triangleEmission.assign(mesh.numTriangles(), e);
    return true;
}

}  // namespace

const std::vector<uint32_t>& meshFor(Context& c, int index) {
    if (auto it = c.meshes.find(index); it != c.meshes.end()) return it->second;
    if (index < 0 || size_t(index) >= c.model.meshes.size())
        c.fail(at("meshes", index), "does not exist (" + std::to_string(c.model.meshes.size()) + " meshes)");
    const tinygltf::Mesh& gm = c.model.meshes[index];
    std::vector<uint32_t> ids;
    for (size_t j = 0; j < gm.primitives.size(); ++j) {
        const std::string where = at("meshes", index) + "." + at("primitives", int(j));
        Mesh mesh;
        mesh.name = (gm.name.empty() ? at("meshes", index) : gm.name) +
                    (gm.primitives.size() > 1 ? "/" + std::to_string(j) : std::string());
        if (!convertPrimitive(c, gm.primitives[j], where, mesh)) continue;
        ids.push_back(uint32_t(c.scene.meshes.size()));
        c.scene.meshes.push_back(std::move(mesh));
    }
    return c.meshes[index] = std::move(ids);
}

}  // namespace rl::gltf
