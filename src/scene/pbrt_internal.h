// Internals of the pbrt-v4 loader (scene/pbrt_loader.h), shared by its source files:
//   pbrt_tokenizer.h/.cpp  tokens with file:line:column; the typed parameter lists ("float fov" [ 45 ])
//   pbrt_parser.cpp        directives, graphics state, Include / Import, objects; loadPbrt
//   pbrt_transforms.cpp    Translate, Rotate, LookAt matrices; determinant and affine inverse
//   pbrt_shapes.cpp        trianglemesh, plymesh, bilinearmesh, sphere; orientation; area lights
//   pbrt_materials.cpp     materials, imagemap textures, named spectra, blackbody
//   pbrt_lights.cpp        camera and film, light sources, equal-area environment maps
// Written by hand: Debian 12 packages no pbrt parser library (pbrt-v4 itself is not packaged).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scene/pbrt_tokenizer.h"
#include "scene/scene.h"

namespace rl::pbrt {

// Which material a shape uses: a definition of Loader::materials_ (-1: pbrt's default diffuse 0.5) or a
// name given to NamedMaterial (resolved after parsing: pbrt-v4 allows the definition to follow the use).
struct MaterialRef {
    int def = -1;
    std::string named;
    Loc loc;
};

struct MaterialDef {
    std::string type;
    Params params;
    Loc loc;
    std::string name;  // MakeNamedMaterial's name, or "" for an anonymous Material
    int32_t id = -1;   // raylab material, once built
    bool interface = false;
};

struct TextureDef {
    std::string type, cls;  // "imagemap" ..., "spectrum" / "float"
    Params params;
    std::string file;  // imagemap: the file, resolved where the Texture directive is
    Loc loc;
    bool built = false;
    int32_t texture = -1;  // raylab texture (imagemap)
    Vec3 scale{1.f};       // constant factor (imagemap "scale", or a "constant" texture's value)
};

struct AreaLight {
    Vec3 radiance{1.f};
    bool twoSided = false;
    float power = -1.f;  // > 0: scale the radiance so that the shape emits this power
    Loc loc;
};

// One shape as parsed, placed later (world shapes at the end of the load, object shapes per instance).
struct ShapeRecord {
    bool sphere = false;
    uint32_t mesh = 0;
    SphereShape sphereShape;  // object-space centre and radius
    Mat4 toWorld;
    bool reverse = false;     // ReverseOrientation was in effect
    bool hasNormals = false;  // the mesh has N: the normals, not the winding, give pbrt's front side
    Vec3 emission{0.f};
    MaterialRef material;
    Loc loc;
    std::string instanceOf;  // non-empty: an ObjectInstance of this name (the other fields unused but loc)
};

struct GraphicsState {
    Mat4 ctm;
    bool reverseOrientation = false;
    bool transformStart = true, transformEnd = true;  // ActiveTransform
    MaterialRef material;
    std::optional<AreaLight> area;
    Loc loc;  // where the AttributeBegin / ObjectBegin that pushed it is
};

struct CameraDef {
    bool given = false;
    std::string type = "perspective";
    Params params;
    Mat4 cameraFromWorld;
    Loc loc;
};

// Builds raylab's scene from the directives of a pbrt-v4 file and its includes.
class Loader {
 public:
    Loader(const std::string& path, Scene& scene) : path_(path), scene_(scene) {}
    void load();

    // ---- diagnostics shared by the parts (pbrt_parser.cpp)
    // A warning once per kind (its first place), so that a file of a million shapes does not print a million.
    void warnOnce(const std::string& kind, const Loc& loc, const std::string& msg);
    // A file named by a parameter: relative to the file that names it, else (pbrt-v4's rule) to the main
    // scene file's folder; it must exist.
    std::string resolveFile(const Loc& loc, const std::string& name, const char* what) const;
    // The parameters a directive did not use, warned about (pbrt-v4 stops on them; raylab carries on).
    void reportUnused(const Params& p, const std::string& directive);

 private:
    // ---- parser (pbrt_parser.cpp)
    void parseFile(const std::string& path, const Loc* from);
    void directive(Tokenizer& tok, const Token& t);
    void applyTransform(const Loc& loc, const Mat4& m, bool replace);
    void attributeBegin(const Loc& loc);
    void attributeEnd(const Loc& loc);
    void requireWorld(const Token& t, bool world) const;
    void finish();

    // ---- shapes (pbrt_shapes.cpp)
    void shape(const std::string& type, const Params& p, const Loc& loc);
    uint32_t addMesh(Mesh mesh, bool hasNormals, bool detNegative);
    void placeRecord(const ShapeRecord& r, const Mat4& outer, bool instanced);

    // ---- materials and textures (pbrt_materials.cpp)
    std::optional<uint32_t> materialId(const MaterialRef& ref);  // nullopt: "interface" (no surface)
    Material buildMaterial(MaterialDef& def);
    struct Reflectance {
        Vec3 value;
        int32_t texture = -1;
    };
    Reflectance reflectance(const Params& p, const char* name, Vec3 def, const std::string& where);
    void buildTexture(const std::string& name, TextureDef& t);
    void setRoughness(const Params& p, Material& m, const std::string& where);

    // ---- camera, film, lights (pbrt_lights.cpp)
    void buildCamera();
    void film(const std::string& type, const Params& p, const Loc& loc);
    bool pixelFilter(const std::string& type, const Params& p, const Loc& loc);  // false: not one raylab has
    void lightSource(const std::string& type, const Params& p, const Loc& loc);
    void infiniteLight(const Params& p, const Loc& loc);

    std::string path_;  // the main file
    std::string dir_;   // its folder (pbrt-v4's search directory)
    Scene& scene_;
    std::vector<std::string> includeStack_;  // canonical paths of the files being read (cycle check)
    std::vector<std::string> fileStack_;     // their folders, for relative names
    bool inWorld_ = false;
    GraphicsState gs_;
    std::vector<GraphicsState> stack_;
    std::vector<std::pair<Mat4, Loc>> transformStack_;  // TransformBegin / TransformEnd (deprecated)
    std::map<std::string, Mat4> coordSystems_;
    CameraDef camera_;
    std::vector<MaterialDef> materials_;
    std::map<std::string, int> namedMaterials_;
    std::map<std::string, TextureDef> textures_;
    std::vector<ShapeRecord> world_;  // world shapes and instance uses, in file order
    std::map<std::string, std::vector<ShapeRecord>> objects_;
    std::map<std::string, Loc> objectLocs_;
    std::string currentObject_;  // inside ObjectBegin: its name
    Loc currentObjectLoc_;
    std::map<std::string, uint32_t> plyMeshes_;
    std::map<std::string, int32_t> imageTextures_;
    std::set<std::string> warned_;
    int defaultMaterial_ = -1;
};

// Helpers of the parts (pbrt_transforms.cpp).
Mat4 translation(Vec3 t);
// pbrt's Rotate: `degrees` about `axis`, counter-clockwise looking down the axis (right-handed).
Mat4 rotation(const Loc& loc, float degrees, Vec3 axis);
// pbrt's LookAt: the camera-from-world matrix of a camera at `eye` looking at `look`.
Mat4 lookAt(const Loc& loc, Vec3 eye, Vec3 look, Vec3 up);
float determinant3(const Mat4& m);
Mat4 inverseAffine(const Mat4& m);  // m must be invertible
// Linear sRGB of a blackbody at `kelvin`, normalized to luminance 1 (pbrt-v4 normalizes every light's
// spectrum to 1 nit).
Vec3 blackbodyRgb(float kelvin);
// The RGB of a light's spectrum parameter (rgb, blackbody, a constant or pbrt's "stdillum-D65" spectrum).
Vec3 illuminantOf(const Param& p);
// The RGB of a reflectance-like spectrum parameter (rgb, or a constant spectrum).
Vec3 unboundedOf(const Param& p);

}  // namespace rl::pbrt
