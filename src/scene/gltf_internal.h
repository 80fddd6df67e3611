// Internals of the glTF 2.0 loader (scene/gltf_loader.h), shared by its source files:
//   gltf_accessors.cpp  accessors as float / index arrays: every component type, strides, sparse, bounds
//   gltf_meshes.cpp     mesh primitives as raylab meshes
//   gltf_materials.cpp  metallic-roughness materials, emission
//   gltf_images.cpp     images and textures (file bytes decoded by raylab, sRGB to linear)
//   gltf_loader.cpp     the file (.gltf / .glb), the node tree, instances, cameras, punctual lights
//   gltf_tinygltf.cpp   tinygltf's implementation
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "scene/gltf_tinygltf.h"
#include "scene/scene.h"

namespace rl::gltf {

// The model being converted and what has been converted of it. Errors throw SceneError as
// "file: json.path: message".
struct Context {
    std::string path;  // the .gltf / .glb file, as given
    std::string dir;   // its folder, for external images
    tinygltf::Model model;
    Scene& scene;

    std::map<int, std::vector<uint32_t>> meshes;  // glTF mesh -> raylab meshes (one per kept primitive)
    std::map<int, uint32_t> materials;            // glTF material (-1: the default one) -> raylab material
    std::map<int, Vec3> emission;                 // glTF material -> emitted radiance
    std::map<int, int32_t> textures;              // glTF image -> raylab texture (-1: could not be used)

    Context(std::string p, Scene& s);
    [[noreturn]] void fail(const std::string& where, const std::string& msg) const;
    void warnAt(const std::string& where, const std::string& msg) const;
};

// "name[i]", the JSON path of an array element.
inline std::string at(const char* name, int i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

// ---- accessors (gltf_accessors.cpp). `where` names the use (e.g. "meshes[0].primitives[1].attributes.NORMAL").
// The accessor's values as floats, `components` per element (its type must have that many: 1 SCALAR, 2 VEC2,
// 3 VEC3, 4 VEC4); integer components are converted as the accessor's `normalized` says.
std::vector<float> readFloats(const Context& c, int accessor, int components, const std::string& where);
// A SCALAR accessor of unsigned integers (indices).
std::vector<uint32_t> readIndices(const Context& c, int accessor, const std::string& where);

// ---- meshes (gltf_meshes.cpp): the raylab meshes of glTF mesh `mesh`, converted on first use.
const std::vector<uint32_t>& meshFor(Context& c, int mesh);

// ---- materials (gltf_materials.cpp): glTF material `material` (-1: the glTF default material).
uint32_t materialFor(Context& c, int material);
// Radiance emitted by surfaces of `material` (emissiveFactor x KHR_materials_emissive_strength).
Vec3 emissionOf(Context& c, int material);

// ---- images (gltf_images.cpp)
// The raylab texture of glTF texture `texture` (sRGB decoded), or -1 with a warning where it cannot be used.
int32_t textureFor(Context& c, int texture, const std::string& where);
// Stores an image's bytes undecoded (tinygltf's image callback): they are decoded only when used.
bool keepImageBytes(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int, int,
                    const unsigned char* bytes, int size, void* model);
// The mean of a texture's texels (for models that take one colour where glTF has a texture).
Vec3 meanTexel(const Scene& scene, int32_t texture);

}  // namespace rl::gltf
