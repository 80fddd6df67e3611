#include "scene/obj_loader.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/image.h"
#include "core/log.h"

namespace rl {
namespace {

namespace fs = std::filesystem;

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot open OBJ file");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// tinyobjloader silently reads "nan" or garbage as 0 and reports index errors
// without a useful line, so the text is checked first (cheap next to parsing).
class ObjValidator {
 public:
    ObjValidator(const std::string& text, const std::string& path) : text_(text), path_(path) {}

    std::vector<std::string> run() {
        const char* p = text_.data();
        const char* end = p + text_.size();
        while (p < end) {
            ++line_;
            const char* eol = static_cast<const char*>(memchr(p, '\n', size_t(end - p)));
            if (!eol) eol = end;
            checkLine(p, eol);
            p = eol + 1;
        }
        for (const Pending& f : forward_)
            if (f.index > counts_[f.kind]) fail(f.line, rangeMessage(f.kind, f.index));
        return mtllibs_;
    }

 private:
    struct Pending {
        int line, kind;
        long index;
    };

    [[noreturn]] void fail(int line, const std::string& msg) const {
        throw SceneError(path_ + ":" + std::to_string(line) + ": " + msg);
    }
    std::string rangeMessage(int kind, long index) const {
        static const char* names[3] = {"vertex", "texture coordinate", "normal"};
        return std::string(names[kind]) + " index " + std::to_string(index) + " out of range (file has " +
               std::to_string(counts_[kind]) + ")";
    }
    static void skipBlank(const char*& p, const char* e) {
        while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    }

    int readFloats(const char* p, const char* e, int want, const char* what) {
        int n = 0;
        for (; n < want; ++n) {
            skipBlank(p, e);
            if (p >= e) break;
            if (*p == '+') ++p;
            double v = 0.0;
            auto r = std::from_chars(p, e, v);
            if (r.ec != std::errc()) fail(line_, std::string("malformed ") + what + " coordinate");
            if (!std::isfinite(v)) fail(line_, std::string("non-finite ") + what + " coordinate");
            p = r.ptr;
        }
        return n;
    }

    // tinyobjloader's ear-clipping triangulation takes time quadratic in a face's vertex count (a face of
    // 200,000 vertices ran for minutes): faces beyond kMaxFaceVertices are refused with their line.
    static constexpr int kMaxFaceVertices = 4096;

    void checkFace(const char* p, const char* e) {
        for (int vertices = 0;; ++vertices) {
            skipBlank(p, e);
            if (p >= e) break;
            if (vertices == kMaxFaceVertices)
                fail(line_, "face with more than " + std::to_string(kMaxFaceVertices) +
                                " vertices (raylab triangulates faces of at most that many)");
            for (int kind = 0; kind < 3 && p < e && *p != ' ' && *p != '\t' && *p != '\r'; ++kind) {
                if (*p == '/') {  // empty component, as in 1//3
                    ++p;
                    continue;
                }
                if (*p == '+') ++p;
                long idx = 0;
                auto r = std::from_chars(p, e, idx);
                if (r.ec != std::errc()) fail(line_, "malformed face index");
                p = r.ptr;
                if (idx == 0) fail(line_, "face index 0 (OBJ indices start at 1)");
                if (idx < 0 && counts_[kind] + idx < 0) fail(line_, rangeMessage(kind, idx));
                if (idx > counts_[kind]) forward_.push_back({line_, kind, idx});
                if (p < e && *p == '/') ++p;
            }
        }
    }

    void checkLine(const char* p, const char* e) {
        skipBlank(p, e);
        if (p + 1 >= e) return;
        auto is = [&](const char* kw, size_t n) {
            return size_t(e - p) > n && std::equal(kw, kw + n, p) && (p[n] == ' ' || p[n] == '\t');
        };
        if (is("v", 1)) {
            if (readFloats(p + 2, e, 3, "vertex") < 3) fail(line_, "vertex with fewer than 3 coordinates");
            ++counts_[0];
        } else if (is("vt", 2)) {
            readFloats(p + 3, e, 2, "texture");
            ++counts_[1];
        } else if (is("vn", 2)) {
            if (readFloats(p + 3, e, 3, "normal") < 3) fail(line_, "normal with fewer than 3 coordinates");
            ++counts_[2];
        } else if (is("f", 1)) {
            checkFace(p + 2, e);
        } else if (is("mtllib", 6)) {
            std::istringstream ls(std::string(p + 7, e));
            for (std::string s; ls >> s;) mtllibs_.push_back(s);
        }
    }

    const std::string& text_;
    const std::string& path_;
    int line_ = 0;
    long counts_[3] = {0, 0, 0};
    std::vector<Pending> forward_;
    std::vector<std::string> mtllibs_;
};

// tinyobjloader reads "nan" or "abc" in an MTL as 0: the numeric statements of each MTL the OBJ names are
// checked first, with their line (a missing MTL is tinyobjloader's warning, not an error).
void checkMtl(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return;
    static const char* const kNumeric[] = {"Ka", "Kd", "Ks", "Ke", "Kt", "Tf", "Ns", "Ni", "d", "Tr", "Pr", "Pm"};
    int lineNo = 0;
    for (std::string line; std::getline(in, line);) {
        ++lineNo;
        if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);  // a comment
        std::istringstream ls(line);
        std::string kw;
        if (!(ls >> kw) || std::find(std::begin(kNumeric), std::end(kNumeric), kw) == std::end(kNumeric)) continue;
        for (std::string word; ls >> word;) {
            if (word == "spectral" || word == "xyz") break;  // other forms: tinyobjloader's business
            double v = 0.0;
            const char* b = word.data() + (word[0] == '+' ? 1 : 0);
            const auto r = std::from_chars(b, word.data() + word.size(), v);
            if (r.ec != std::errc() || r.ptr != word.data() + word.size() || !std::isfinite(v))
                throw SceneError(path + ":" + std::to_string(lineNo) + ": " + kw + ": '" + word.substr(0, 40) +
                                 "' is not a finite number");
        }
    }
}

struct ParsedObj {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::vector<std::string> mtllibs;
    std::string dir;
};

void forwardWarnings(const std::string& path, const std::string& warnings, const std::vector<std::string>& mtllibs,
                     bool geometryOnly) {
    std::set<std::string> seen;
    std::istringstream ls(warnings);
    bool mtlMissing = warnings.find("Failed to load material file") != std::string::npos;
    int shown = 0, hidden = 0;
    for (std::string w; std::getline(ls, w);) {
        if (w.empty() || !seen.insert(w).second) continue;
        // Noise: d beside Tr (d wins, as intended), and the per-usemtl and
        // per-file lines of a missing MTL, which one summary replaces.
        if (w.find("Both `d` and `Tr`") != std::string::npos) continue;
        if (w.find("not found in .mtl") != std::string::npos && (mtlMissing || geometryOnly)) continue;
        if (w.find("Material file [") != std::string::npos) continue;
        if (w.find("Failed to load material file") != std::string::npos) {
            std::string names;
            for (const std::string& m : mtllibs) names += (names.empty() ? "" : ", ") + m;
            w = "MTL file " + names + " not found, faces use the default white diffuse material";
        }
        if (shown < 8)
            rl::warn(path + ": " + w), ++shown;
        else
            ++hidden;
    }
    if (hidden) rl::warn(path + ": " + std::to_string(hidden) + " more tinyobjloader warnings");
}

ParsedObj parseObj(const std::string& path, bool withMaterials) {
    std::string text = readText(path);
    ParsedObj obj;
    obj.mtllibs = ObjValidator(text, path).run();
    obj.dir = fs::path(path).parent_path().string();
    if (obj.dir.empty()) obj.dir = ".";
    if (withMaterials)
        for (const std::string& lib : obj.mtllibs) checkMtl((fs::path(obj.dir) / lib).string());
    std::istringstream in(std::move(text));
    tinyobj::MaterialFileReader reader(obj.dir);
    std::string warn, err;
    bool ok = tinyobj::LoadObj(&obj.attrib, &obj.shapes, &obj.materials, &warn, &err, &in,
                               withMaterials ? &reader : nullptr, true, false);
    if (!err.empty() && err.back() == '\n') err.pop_back();
    if (!ok) throw SceneError(path + ": " + (err.empty() ? "cannot parse OBJ" : err));
    if (!err.empty()) warn += err + "\n";
    forwardWarnings(path, warn, obj.mtllibs, !withMaterials);
    return obj;
}

struct VertexKey {
    int v, n, t;
    bool operator==(const VertexKey& o) const { return v == o.v && n == o.n && t == o.t; }
};
struct VertexKeyHash {
    size_t operator()(const VertexKey& k) const {
        return (size_t(uint32_t(k.v)) * 73856093u) ^ (size_t(uint32_t(k.n)) * 19349663u) ^
               (size_t(uint32_t(k.t)) * 83492791u);
    }
};

// De-indexes tinyobj's separate v / vn / vt streams into one index stream per
// unique (v, vn, vt) triple; normals / uvs only when every vertex has them.
class MeshBuilder {
 public:
    MeshBuilder(const std::string& path, const tinyobj::attrib_t& a) : path_(path), a_(a) {}

    // Attributes of a face: bit 0 every corner has a normal, bit 1 every corner a uv.
    static int faceSignature(const tinyobj::shape_t& s, size_t offset, size_t nv) {
        bool n = true, t = true;
        for (size_t k = 0; k < nv; ++k) {
            n &= s.mesh.indices[offset + k].normal_index >= 0;
            t &= s.mesh.indices[offset + k].texcoord_index >= 0;
        }
        return (n ? 1 : 0) | (t ? 2 : 0);
    }

    // Starts `mesh`; it keeps normals / uvs only where signature has them.
    void begin(int signature, size_t expectedCorners, Mesh& mesh) {
        useN_ = signature & 1;
        useT_ = signature & 2;
        map_.clear();
        map_.reserve(expectedCorners);
        mesh_ = &mesh;
    }

    // Appends the shape's faces whose signature passes `select`, fan-triangulated;
    // material(faceMaterialId) is called once per triangle.
    template <class SelectFn, class MaterialFn>
    void add(const tinyobj::shape_t& s, SelectFn&& select, MaterialFn&& material) {
        size_t offset = 0;
        uint32_t corner[3];
        for (size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f) {
            size_t nv = s.mesh.num_face_vertices[f];
            if (!select(faceSignature(s, offset, nv))) {
                offset += nv;
                continue;
            }
            int mid = f < s.mesh.material_ids.size() ? s.mesh.material_ids[f] : -1;
            for (size_t k = 1; k + 1 < nv; ++k) {
                corner[0] = vertex(s.mesh.indices[offset]);
                corner[1] = vertex(s.mesh.indices[offset + k]);
                corner[2] = vertex(s.mesh.indices[offset + k + 1]);
                mesh_->indices.insert(mesh_->indices.end(), corner, corner + 3);
                material(mid);
            }
            offset += nv;
        }
    }

 private:
    uint32_t vertex(const tinyobj::index_t& i) {
        VertexKey key{i.vertex_index, useN_ ? i.normal_index : -1, useT_ ? i.texcoord_index : -1};
        auto [it, inserted] = map_.try_emplace(key, uint32_t(mesh_->positions.size()));
        if (!inserted) return it->second;
        if (key.v < 0 || size_t(key.v) * 3 + 2 >= a_.vertices.size() + 0 ||
            (useN_ && size_t(key.n) * 3 + 2 >= a_.normals.size()) ||
            (useT_ && size_t(key.t) * 2 + 1 >= a_.texcoords.size()))
            throw SceneError(path_ + ": face index out of range");
        const float* v = &a_.vertices[size_t(key.v) * 3];
        mesh_->positions.push_back(Vec3(v[0], v[1], v[2]));
        if (useN_) {
            const float* n = &a_.normals[size_t(key.n) * 3];
            mesh_->normals.push_back(Vec3(n[0], n[1], n[2]));
        }
        if (useT_) {
            const float* t = &a_.texcoords[size_t(key.t) * 2];
            mesh_->uvs.push_back(Vec2(t[0], t[1]));
        }
        return it->second;
    }

    const std::string& path_;
    const tinyobj::attrib_t& a_;
    std::unordered_map<VertexKey, uint32_t, VertexKeyHash> map_;
    Mesh* mesh_ = nullptr;
    bool useN_ = false, useT_ = false;
};

Vec3 toVec(const float* c) { return Vec3(c[0], c[1], c[2]); }

Material convertMaterial(const tinyobj::material_t& mt) {
    Material m;
    m.twoSided = 1;  // OBJ has no notion of sidedness
    Vec3 kd = toVec(mt.diffuse), ks = toVec(mt.specular);
    if (mt.illum == 4 || mt.illum == 6 || mt.illum == 7 || mt.dissolve < 1.f) {
        m.type = BsdfType::Dielectric;
        m.eta = mt.ior > 0.f ? mt.ior : 1.5f;
        m.specular = Vec3(1.f);
        m.transmittance = Vec3(1.f);  // Tf is ignored: archive files use it inconsistently
    } else if (mt.illum == 3 || mt.illum == 5) {
        m.type = BsdfType::Mirror;
        m.specular = isBlack(ks) ? Vec3(1.f) : ks;
    } else if (!isBlack(ks)) {
        m.type = BsdfType::Phong;
        // Kd + Ks above 1 creates energy: a path caught between such surfaces
        // (or inside a closed mesh) grows without bound. Scale both down so
        // the brightest channel reflects at most all it receives.
        float total = maxComponent(kd + ks);
        if (total > 1.f) {
            warn("material '" + mt.name + "': Kd + Ks = " + std::to_string(total) +
                 " exceeds 1 and would create energy; scaled by " + std::to_string(1.f / total));
            kd = kd / total;
            ks = ks / total;
        }
        m.diffuse = kd;
        m.specular = ks;
        m.exponent = mt.shininess > 0.f ? mt.shininess : 1.f;
    } else {
        m.type = BsdfType::Diffuse;
        m.diffuse = kd;
    }
    return m;
}

// "file.mtl:line" of the map_Kd naming `tex`, for error messages.
std::string locateTexture(const ParsedObj& obj, const std::string& tex) {
    for (const std::string& lib : obj.mtllibs) {
        std::string mtl = (fs::path(obj.dir) / lib).string();
        std::ifstream in(mtl);
        int line = 0;
        for (std::string s; std::getline(in, s);) {
            ++line;
            if (s.find("map_Kd") != std::string::npos && s.find(tex) != std::string::npos)
                return mtl + ":" + std::to_string(line);
        }
    }
    return obj.dir;
}

class ObjSceneBuilder {
 public:
    ObjSceneBuilder(const std::string& path, Scene& scene) : path_(path), scene_(scene) {}

    void build() {
        obj_ = parseObj(path_, true);
        for (const tinyobj::material_t& mt : obj_.materials) materialIds_.push_back(addMaterial(mt));
        MeshBuilder builder(path_, obj_.attrib);
        for (const tinyobj::shape_t& s : obj_.shapes) {
            // Faces with and without normals / uvs go to separate meshes, so a
            // shape mixing them keeps the attributes where they exist.
            bool present[4] = {false, false, false, false};
            size_t offset = 0;
            for (unsigned char nv : s.mesh.num_face_vertices) {
                present[MeshBuilder::faceSignature(s, offset, nv)] = true;
                offset += nv;
            }
            for (int sig = 0; sig < 4; ++sig)
                if (present[sig]) addMesh(builder, s, sig);
        }
    }

 private:
    void addMesh(MeshBuilder& builder, const tinyobj::shape_t& s, int sig) {
        Mesh mesh;
        mesh.name = s.name;
        builder.begin(sig, s.mesh.indices.size(), mesh);
        bool emissive = false;
        builder.add(
            s, [&](int faceSig) { return faceSig == sig; },
            [&](int mid) {
                mesh.triangleMaterial.push_back(material(mid));
                Vec3 e =
                    mid >= 0 && size_t(mid) < obj_.materials.size() ? toVec(obj_.materials[mid].emission) : Vec3(0.f);
                emissive |= !isBlack(e);
                mesh.triangleEmission.push_back(e);
            });
        if (mesh.indices.empty()) return;
        if (!emissive) mesh.triangleEmission.clear();
        MeshInstance inst;
        inst.mesh = uint32_t(scene_.meshes.size());
        scene_.meshes.push_back(std::move(mesh));
        scene_.instances.push_back(inst);
    }

    uint32_t material(int mid) {
        if (mid >= 0 && size_t(mid) < materialIds_.size()) return materialIds_[mid];
        if (defaultMaterial_ < 0) {
            Material m;
            m.diffuse = Vec3(0.8f);
            defaultMaterial_ = int(scene_.addMaterial(m, "default"));
        }
        return uint32_t(defaultMaterial_);
    }

    uint32_t addMaterial(const tinyobj::material_t& mt) {
        Material m = convertMaterial(mt);
        if (!mt.diffuse_texname.empty() && (m.type == BsdfType::Diffuse || m.type == BsdfType::Phong)) {
            m.diffuseTexture = texture(mt.diffuse_texname, mt.name);
            if (isBlack(m.diffuse)) m.diffuse = Vec3(1.f);  // some exporters write Kd 0 beside map_Kd
        }
        return scene_.addMaterial(m, mt.name);
    }

    int32_t texture(std::string name, const std::string& material) {
        for (char& c : name)
            if (c == '\\') c = '/';
        std::string file = (fs::path(obj_.dir) / name).lexically_normal().string();
        auto it = textures_.find(file);
        if (it != textures_.end()) return it->second;
        Image img;
        try {
            img = loadImage(file);
        } catch (const std::exception& e) {
            throw SceneError(locateTexture(obj_, name) + ": texture '" + file + "' of material '" + material +
                             "' (used by " + path_ + "): " + e.what());
        }
        Texture t;
        t.name = file;
        t.width = uint32_t(img.width);
        t.height = uint32_t(img.height);
        t.rgb = std::move(img.rgb);
        int32_t id = int32_t(scene_.addTexture(std::move(t)));
        textures_[file] = id;
        return id;
    }

    std::string path_;
    Scene& scene_;
    ParsedObj obj_;
    std::vector<uint32_t> materialIds_;
    std::map<std::string, int32_t> textures_;
    int defaultMaterial_ = -1;
};

}  // namespace

void loadObj(const std::string& path, Scene& scene) { ObjSceneBuilder(path, scene).build(); }

Mesh loadObjGeometry(const std::string& path) {
    ParsedObj obj = parseObj(path, false);
    Mesh mesh;
    mesh.name = fs::path(path).stem().string();
    int common = 3;  // attributes every face has
    size_t corners = 0;
    for (const tinyobj::shape_t& s : obj.shapes) {
        size_t offset = 0;
        for (unsigned char nv : s.mesh.num_face_vertices) {
            common &= MeshBuilder::faceSignature(s, offset, nv);
            offset += nv;
        }
        corners += s.mesh.indices.size();
    }
    MeshBuilder builder(path, obj.attrib);
    builder.begin(common, corners, mesh);
    for (const tinyobj::shape_t& s : obj.shapes)
        builder.add(
            s, [](int) { return true; }, [&](int) { mesh.triangleMaterial.push_back(0); });
    return mesh;
}

}  // namespace rl
