// Internals of the Mitsuba 3 XML loader (scene/mitsuba_loader.h), shared by its source files:
//   mitsuba_properties.cpp  the XML document: line numbers, $name substitution, ids, typed property values
//   mitsuba_transforms.cpp  <transform> elements and matrix helpers
//   mitsuba_materials.cpp   BSDFs, textures, the IOR and conductor tables
//   mitsuba_shapes.cpp      shapes, meshes, shape groups and instances
//   mitsuba_loader.cpp      the scene's top-level elements: integrator, sensor, emitters
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <pugixml.hpp>
#include <set>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace rl::mitsuba {

namespace fs = std::filesystem;
using Node = pugi::xml_node;

std::string lower(std::string s);

// Column c of m's upper 3x4 part.
inline Vec3 column(const Mat4& m, int c) { return {m.m[0][c], m.m[1][c], m.m[2][c]}; }

// Rows of the inverse of m's linear part, Gram-Schmidt orthonormalized.
Frame inverseRotationFrame(const Mat4& m);

// The XML file with the values of its properties. Errors throw SceneError naming the file and line.
class Document {
 public:
    Document(const std::string& path, const std::map<std::string, std::string>& defines)
        : path_(path), params_(defines) {}

    // Reads and parses the file; returns its <scene> root.
    Node open();
    // Throws (file:line) when elements nest deeper than the recursive walks may go.
    void checkNesting(Node root) const;
    // Adds the file's <default> parameters (the caller's defines win), substitutes $name in the
    // attributes and indexes the ids.
    void prepare(Node root);
    const std::string& path() const { return path_; }

    // ---- diagnostics
    int lineAt(ptrdiff_t offset) const;
    std::string where(Node n) const { return path_ + ":" + std::to_string(lineAt(n.offset_debug())); }
    [[noreturn]] void fail(Node n, const std::string& msg) const;
    void warnAt(Node n, const std::string& msg) const;
    static std::string typeOf(Node n);

    // ---- ids
    Node resolve(Node n) const;  // the element a <ref> names; any other element itself

    // ---- values
    float parseNumber(Node n, std::string s, const std::string& what) const;
    std::vector<float> parseList(Node n, const std::string& s, const std::string& what) const;
    Vec3 parseVec3(Node n, const std::string& s, const std::string& what) const;
    // Child property element named `name` (any tag), or null.
    static Node prop(Node n, const char* name);
    float getFloat(Node n, const char* name, float def) const;
    int getInt(Node n, const char* name, int def) const;
    bool getBool(Node n, const char* name, bool def) const;
    std::string getString(Node n, const char* name, const std::string& def) const;
    Vec3 pointValue(Node p) const;
    std::optional<Vec3> getPoint(Node n, const char* name) const;
    // rgb / spectrum / float as an RGB value.
    Vec3 colorValue(Node p) const;
    Vec3 getColor(Node n, const char* name, Vec3 def) const;
    // A file name relative to the scene file's folder; it must exist.
    std::string resolveFile(Node n, const std::string& file, const char* what) const;

    // ---- transforms (each operation is applied after the previous ones)
    Mat4 getTransform(Node n, const char* name = "to_world") const;
    Mat4 transformOp(Node op) const;

 private:
    void substitute(Node n);
    void collectIds(Node n);

    std::string path_;
    fs::path dir_;
    std::map<std::string, std::string> params_;
    std::string text_;
    std::vector<size_t> newlines_;
    pugi::xml_document doc_;
    std::map<std::string, Node> ids_;
};

struct ColorOrTexture {
    Vec3 value;
    int32_t texture = -1;
};

struct ShapeSink {
    std::vector<MeshInstance>* instances;
    std::vector<SphereShape>* spheres;
};

struct ShapeGroup {
    std::vector<MeshInstance> instances;
    std::vector<SphereShape> spheres;
};

// Builds raylab's scene from the plug-ins of a Document.
class Loader : private Document {
 public:
    Loader(const std::string& path, Scene& scene, const std::map<std::string, std::string>& defines)
        : Document(path, defines), scene_(scene) {}

    void load();

 private:
    // ---- integrator, sensor (mitsuba_loader.cpp)
    std::optional<int> findMaxDepth(Node n) const;
    void parseIntegrator(Node n);
    void parseSensor(Node n);
    void parseRFilter(Node rfilter, Camera& camera);  // <rfilter> of the film: the camera's pixel filter

    // ---- emitters outside shapes (mitsuba_loader.cpp)
    void parseEmitter(Node n);

    // ---- textures and materials (mitsuba_materials.cpp)
    float getIor(Node n, const char* name, float def) const;
    ColorOrTexture getColorOrTexture(Node n, const char* name, Vec3 def);
    int32_t loadTexture(Node n, const std::string& file);
    int32_t texture(Node t);
    Node nestedBsdf(Node n, bool warnSecond) const;
    void setRoughness(Node n, Material& m, float def);
    void setConductor(Node n, Material& m);
    Material parseBsdf(Node n, int depth = 0);
    uint32_t materialFor(Node n);
    uint32_t defaultMaterial();

    // ---- shapes (mitsuba_shapes.cpp)
    uint32_t addMesh(Mesh mesh);
    uint32_t primitiveMesh(const std::string& type);
    uint32_t fileMesh(Node n, const std::string& type);
    Vec3 areaEmission(Node shape);
    SphereShape transformSphere(Node n, SphereShape s, const Mat4& m) const;
    void parseShape(Node n, ShapeSink sink);

    Scene& scene_;
    std::map<void*, uint32_t> materials_;
    std::map<void*, ShapeGroup> groups_;
    std::set<void*> groupsBeingBuilt_;  // an instance of one of these inside it is a cycle
    std::map<std::string, uint32_t> meshes_;
    std::map<std::string, int32_t> texturesByFile_;
    int defaultMaterial_ = -1;
};

}  // namespace rl::mitsuba
