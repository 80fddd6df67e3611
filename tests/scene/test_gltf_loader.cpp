// The glTF 2.0 loader on small files written by the tests: the three containers (.gltf + .bin, data: URI, .glb)
// give the same scene; node transforms, shared meshes, materials, lights and the camera map as
// docs/scene-formats.md says; malformed files give errors naming the file and the JSON path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../common/scene_messages.h"
#include "../common/temp_dir_test.h"
#include "core/image.h"
#include "core/log.h"
#include "scene/gltf_loader.h"
#include "scene/scene_loader.h"

using namespace rl;
using json = nlohmann::json;

namespace {

bool near3(Vec3 a, Vec3 b, float eps = 1e-5f) { return length(a - b) <= eps; }

std::string base64(const std::vector<unsigned char>& b) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < b.size(); i += 3) {
        uint32_t v = uint32_t(b[i]) << 16 | (i + 1 < b.size() ? uint32_t(b[i + 1]) << 8 : 0) |
                     (i + 2 < b.size() ? uint32_t(b[i + 2]) : 0);
        out += k[v >> 18 & 63];
        out += k[v >> 12 & 63];
        out += i + 1 < b.size() ? k[v >> 6 & 63] : '=';
        out += i + 2 < b.size() ? k[v & 63] : '=';
    }
    return out;
}

std::vector<unsigned char> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& b) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

void writeText(const std::string& path, const std::string& s) { std::ofstream(path, std::ios::binary) << s; }

// A glTF document and its one binary buffer, written in any of the three containers.
struct Gltf {
    json doc = {{"asset", {{"version", "2.0"}}}};
    std::vector<unsigned char> bin;

    // Appends raw values (4-byte aligned) as a buffer view; returns its index.
    template <class T>
    int view(const std::vector<T>& values, int stride = 0) {
        while (bin.size() % 4) bin.push_back(0);
        const size_t offset = bin.size(), n = values.size() * sizeof(T);
        bin.resize(offset + n);
        std::memcpy(bin.data() + offset, values.data(), n);
        json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", n}};
        if (stride) v["byteStride"] = stride;
        doc["bufferViews"].push_back(v);
        return int(doc["bufferViews"].size()) - 1;
    }
    int accessor(int view, int componentType, size_t count, const char* type, size_t offset = 0) {
        doc["accessors"].push_back(
            {{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}});
        if (offset) doc["accessors"].back()["byteOffset"] = offset;
        return int(doc["accessors"].size()) - 1;
    }
    int floats(const std::vector<float>& v, const char* type, int n) {
        return accessor(view(v), 5126, v.size() / size_t(n), type);
    }

    json withBuffer(const std::string& uri) const {
        json d = doc;
        d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        if (!uri.empty()) d["buffers"][0]["uri"] = uri;
        return d;
    }
    // .gltf with `stem`.bin beside it.
    std::string writeExternal(const std::filesystem::path& dir, const std::string& stem) const {
        writeBytes((dir / (stem + ".bin")).string(), bin);
        writeText((dir / (stem + ".gltf")).string(), withBuffer(stem + ".bin").dump(1));
        return (dir / (stem + ".gltf")).string();
    }
    std::string writeDataUri(const std::filesystem::path& dir, const std::string& stem) const {
        writeText((dir / (stem + ".gltf")).string(),
                  withBuffer("data:application/octet-stream;base64," + base64(bin)).dump(1));
        return (dir / (stem + ".gltf")).string();
    }
    // The GLB container (glTF 2.0, 4.4): 12-byte header, JSON chunk padded with spaces, BIN chunk with zeros.
    std::vector<unsigned char> glbBytes() const {
        std::string js = withBuffer("").dump();
        while (js.size() % 4) js += ' ';
        std::vector<unsigned char> b = bin;
        while (b.size() % 4) b.push_back(0);
        std::vector<unsigned char> out;
        auto u32 = [&](uint32_t v) {
            for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
        };
        u32(0x46546C67);  // "glTF"
        u32(2);
        u32(uint32_t(12 + 8 + js.size() + 8 + b.size()));
        u32(uint32_t(js.size()));
        u32(0x4E4F534A);  // "JSON"
        out.insert(out.end(), js.begin(), js.end());
        u32(uint32_t(b.size()));
        u32(0x004E4942);  // "BIN\0"
        out.insert(out.end(), b.begin(), b.end());
        return out;
    }
    std::string writeGlb(const std::filesystem::path& dir, const std::string& stem) const {
        writeBytes((dir / (stem + ".glb")).string(), glbBytes());
        return (dir / (stem + ".glb")).string();
    }
};

// A unit quad in z = 0 (normal +z, counter-clockwise), indexed with unsigned shorts, with normals and uvs, as
// mesh 0 of material 0; the accessors are 0 (POSITION), 1 (NORMAL), 2 (TEXCOORD_0), 3 (indices).
void addQuad(Gltf& g, int material = 0) {
    g.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3);
    g.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3);
    g.floats({0, 0, 1, 0, 1, 1, 0, 1}, "VEC2", 2);
    g.accessor(g.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), 5123, 6, "SCALAR");
    json prim = {{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}}, {"indices", 3}};
    if (material >= 0) prim["material"] = material;
    g.doc["meshes"].push_back({{"name", "quad"}, {"primitives", json::array({prim})}});
}

// The quad placed by two nodes, a camera, a point light and an emissive plastic material.
Gltf sampleScene() {
    Gltf g;
    addQuad(g);
    g.doc["materials"] =
        json::array({{{"name", "red"},
                      {"pbrMetallicRoughness",
                       {{"baseColorFactor", {0.8, 0.1, 0.1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}},
                      {"emissiveFactor", {0.5, 0.5, 0.5}}}});
    g.doc["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}}}}});
    g.doc["extensionsUsed"] = {"KHR_lights_punctual"};
    g.doc["extensions"]["KHR_lights_punctual"]["lights"] =
        json::array({{{"type", "point"}, {"color", {1, 0.5, 0.25}}, {"intensity", 20}}});
    g.doc["nodes"] =
        json::array({{{"mesh", 0}, {"translation", {-1, 0, 0}}},
                     {{"mesh", 0}, {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 0, 0, 1}}},
                     {{"camera", 0}, {"translation", {0, 0, 6}}},
                     {{"translation", {0, 3, 1}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}});
    g.doc["scenes"] = json::array({{{"nodes", {0, 1, 2, 3}}}});
    g.doc["scene"] = 0;
    return g;
}

Scene load(const std::string& path) {
    warningsQuiet() = true;
    Scene s = loadScene(path, LoadOptions{});
    warningsQuiet() = false;
    return s;
}

Scene loadRaw(const std::string& path) {  // without finalize, so meshes and instances are as the loader made them
    Scene s;
    warningsQuiet() = true;
    loadGltf(path, s);
    warningsQuiet() = false;
    return s;
}

class GltfLoader : public TempDirTest {};

TEST_F(GltfLoader, ExternalBinDataUriAndGlbGiveTheSameScene) {
    const Gltf g = sampleScene();
    const Scene a = load(g.writeExternal(dir, "ext"));
    const Scene b = load(g.writeDataUri(dir, "uri"));
    const Scene c = load(g.writeGlb(dir, "bin"));
    ASSERT_EQ(a.numTriangles(), 4u);
    ASSERT_EQ(a.allLights().size(), 5u);  // 4 emissive triangles + the point light
    for (const Scene* s : {&b, &c}) {
        ASSERT_EQ(s->flatPositions_.size(), a.flatPositions_.size());
        for (size_t i = 0; i < a.flatPositions_.size(); ++i) {
            EXPECT_EQ(s->flatPositions_[i].x, a.flatPositions_[i].x);
            EXPECT_EQ(s->flatPositions_[i].y, a.flatPositions_[i].y);
            EXPECT_EQ(s->flatPositions_[i].z, a.flatPositions_[i].z);
            EXPECT_EQ(s->flatUvs_[i].y, a.flatUvs_[i].y);
            EXPECT_EQ(s->flatNormals_[i].z, a.flatNormals_[i].z);
        }
        EXPECT_EQ(s->flatIndices_, a.flatIndices_);
        EXPECT_EQ(s->flatTriangleMaterial_, a.flatTriangleMaterial_);
        ASSERT_EQ(s->materials.size(), a.materials.size());
        EXPECT_EQ(std::memcmp(s->materials.data(), a.materials.data(), sizeof(Material) * a.materials.size()), 0);
        ASSERT_EQ(s->allLights().size(), a.allLights().size());
        for (size_t i = 0; i < a.allLights().size(); ++i) {
            EXPECT_EQ(s->allLights()[i].type, a.allLights()[i].type);
            EXPECT_TRUE(near3(s->allLights()[i].radiance, a.allLights()[i].radiance, 0.f));
            EXPECT_TRUE(near3(s->allLights()[i].position, a.allLights()[i].position, 0.f));
        }
        EXPECT_TRUE(near3(s->camera.position, a.camera.position, 0.f));
        EXPECT_EQ(s->camera.tanHalfFovX, a.camera.tanHalfFovX);
        EXPECT_TRUE(s->hasCamera);
    }
    EXPECT_EQ(a.name, "ext");
}

TEST_F(GltfLoader, NodeHierarchyTrsAndMatrices) {
    Gltf g;
    addQuad(g, -1);
    const float h = std::sqrt(0.5f);
    // root: translate (10, 0, 0) * rotate 90 degrees about z * scale 2; child: translate (1, 0, 0), the mesh.
    // A grandchild given as a column-major matrix translating by (0, 0, 3).
    g.doc["nodes"] =
        json::array({{{"translation", {10, 0, 0}}, {"rotation", {0, 0, h, h}}, {"scale", {2, 2, 2}}, {"children", {1}}},
                     {{"translation", {1, 0, 0}}, {"mesh", 0}, {"children", {2}}},
                     {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 3, 1}}, {"mesh", 0}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    const Scene s = loadRaw(g.writeExternal(dir, "trs"));
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.instances.size(), 2u);
    // Child: (10, 0, 0) + R(2 * ((1, 0, 0) + p)): the origin lands at (10, 2, 0), x goes to +y, y to -x.
    EXPECT_TRUE(near3(s.instances[0].toWorld.transformPoint(Vec3(0.f)), Vec3(10, 2, 0)));
    EXPECT_TRUE(near3(s.instances[0].toWorld.transformPoint(Vec3(1, 0, 0)), Vec3(10, 4, 0)));
    EXPECT_TRUE(near3(s.instances[0].toWorld.transformPoint(Vec3(0, 1, 0)), Vec3(8, 2, 0)));
    // Grandchild: also (0, 0, 3) in the child's frame, scaled by 2.
    EXPECT_TRUE(near3(s.instances[1].toWorld.transformPoint(Vec3(0.f)), Vec3(10, 2, 6)));
}

TEST_F(GltfLoader, MeshUsedByTwoNodesIsOneMeshPlacedTwice) {
    const Scene s = loadRaw(sampleScene().writeGlb(dir, "shared"));
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.instances.size(), 2u);
    EXPECT_EQ(s.instances[0].mesh, 0u);
    EXPECT_EQ(s.instances[1].mesh, 0u);
    EXPECT_TRUE(near3(s.instances[0].toWorld.transformPoint(Vec3(1, 1, 0)), Vec3(0, 1, 0)));
    EXPECT_TRUE(near3(s.instances[1].toWorld.transformPoint(Vec3(1, 1, 0)), Vec3(3, 2, 0)));
    // glTF's uv (0, 0) is the image's top-left corner: v is flipped to raylab's bottom-up convention.
    EXPECT_EQ(s.meshes[0].uvs[0].y, 1.f);
    EXPECT_EQ(s.meshes[0].uvs[2].y, 0.f);
}

TEST_F(GltfLoader, MetallicRoughnessMaterialsAndEmission) {
    Gltf g;
    addQuad(g);
    auto pbr = [](std::vector<double> base, double metal, double rough) {
        return json{{"baseColorFactor", base}, {"metallicFactor", metal}, {"roughnessFactor", rough}};
    };
    Image tex(2, 1);
    tex.pixel(0, 0)[0] = 1.f, tex.pixel(1, 0)[2] = 0.5f;
    saveImage(tex, file("my tex.png"));
    g.doc["images"] = json::array({{{"uri", "my%20tex.png"}}});  // a URI: escapes decoded
    g.doc["textures"] = json::array({{{"source", 0}}});
    g.doc["materials"] = json::array(
        {{{"pbrMetallicRoughness", pbr({0.9, 0.6, 0.2, 1}, 1.0, 0.5)}},                         // 0: gold, rough
         {{"pbrMetallicRoughness", pbr({0.2, 0.4, 0.6, 1}, 0.0, 0.0)}, {"doubleSided", true}},  // 1: smooth plastic
         {{"pbrMetallicRoughness", pbr({1, 1, 1, 1}, 0.3, 1.0)},                                // 2: in between
          {"extensions", {{"KHR_materials_ior", {{"ior", 1.33}}}}}},
         {{"pbrMetallicRoughness",
           {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}, {"baseColorFactor", {0.5, 1, 1, 1}}}},
          {"emissiveFactor", {1, 0.5, 0.25}},
          {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}}});
    json prims = json::array();
    for (int m = 0; m < 5; ++m) {  // the fifth primitive has no material: glTF's default one
        json p = {{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 2}}}, {"indices", 3}};
        if (m < 4) p["material"] = m;
        prims.push_back(p);
    }
    g.doc["meshes"][0]["primitives"] = prims;
    g.doc["nodes"] = json::array({{{"mesh", 0}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    Scene s;
    const std::string warnings = stderrOf([&] { loadGltf(g.writeExternal(dir, "mat"), s); });
    ASSERT_EQ(s.materials.size(), 5u);
    const Material& gold = s.materials[0];
    EXPECT_EQ(gold.type, BsdfType::RoughConductor);
    EXPECT_EQ(gold.distribution, MicrofacetDistribution::GGX);
    EXPECT_FLOAT_EQ(gold.alphaU, 0.25f);
    EXPECT_TRUE(near3(gold.specular, Vec3(0.9f, 0.6f, 0.2f)));
    EXPECT_EQ(gold.conductorFresnel, 0u);
    EXPECT_EQ(gold.twoSided, 0u);  // glTF's default: single-sided
    const Material& plastic = s.materials[1];
    EXPECT_EQ(plastic.type, BsdfType::Plastic);
    EXPECT_EQ(plastic.alphaU, 0.f);  // roughness 0: the smooth coat
    EXPECT_TRUE(near3(plastic.diffuse, Vec3(0.2f, 0.4f, 0.6f)));
    EXPECT_FLOAT_EQ(plastic.eta, 1.5f);
    EXPECT_EQ(plastic.twoSided, 1u);
    EXPECT_EQ(s.materials[2].type, BsdfType::Plastic);  // metallic 0.3: the nearer model, with a warning
    EXPECT_FLOAT_EQ(s.materials[2].eta, 1.33f);
    EXPECT_NE(warnings.find("materials[2].pbrMetallicRoughness: metallicFactor 0.3"), std::string::npos) << warnings;
    const Material& textured = s.materials[3];
    ASSERT_EQ(textured.diffuseTexture, 0);
    EXPECT_TRUE(near3(textured.diffuse, Vec3(0.5f, 1, 1)));
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 2u);
    EXPECT_EQ(s.textures[0].rgb, loadImage(file("my tex.png")).rgb);
    // The default material (no "material"): metallic 1, roughness 1, white.
    EXPECT_EQ(s.materials[4].type, BsdfType::RoughConductor);
    EXPECT_FLOAT_EQ(s.materials[4].alphaU, 1.f);
    EXPECT_TRUE(near3(s.materials[4].specular, Vec3(1.f)));
    // Emission: emissiveFactor x emissiveStrength on the triangles of material 3 only.
    ASSERT_EQ(s.meshes.size(), 5u);
    EXPECT_TRUE(s.meshes[0].triangleEmission.empty());
    ASSERT_EQ(s.meshes[3].triangleEmission.size(), 2u);
    EXPECT_TRUE(near3(s.meshes[3].triangleEmission[0], Vec3(4, 2, 1)));
}

TEST_F(GltfLoader, EmbeddedImageInGlbMatchesTheFile) {
    Gltf g;
    addQuad(g);
    Image tex(3, 2);
    for (size_t i = 0; i < tex.rgb.size(); ++i) tex.rgb[i] = float(i) / 17.f;
    saveImage(tex, file("t.png"));
    const int v = g.view(readBytes(file("t.png")));
    g.doc["images"] = json::array({{{"bufferView", v}, {"mimeType", "image/png"}}});
    g.doc["textures"] = json::array({{{"source", 0}}});
    g.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0}}}}});
    g.doc["nodes"] = json::array({{{"mesh", 0}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    const Scene s = loadRaw(g.writeGlb(dir, "img"));
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].rgb, loadImage(file("t.png")).rgb);  // sRGB-decoded as rl::loadImage does
}

TEST_F(GltfLoader, PunctualLightsAndCameraBasis) {
    Gltf g;
    addQuad(g, -1);
    const float h = std::sqrt(0.5f);
    g.doc["cameras"] = json::array(
        {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"aspectRatio", 1.5}, {"znear", 0.1}}}}});
    g.doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array(
        {{{"type", "spot"}, {"intensity", 100}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
         {{"type", "directional"}, {"color", {1, 1, 0.5}}, {"intensity", 3}}});
    auto light = [](int i) { return json{{"KHR_lights_punctual", {{"light", i}}}}; };
    // Camera at (0, 0, 5) turned 90 degrees about +y: glTF's -z (its view) becomes -x, +x (its right) -z.
    g.doc["nodes"] = json::array({{{"camera", 0}, {"translation", {0, 0, 5}}, {"rotation", {0, h, 0, h}}},
                                  {{"translation", {0, 4, 0}}, {"rotation", {-h, 0, 0, h}}, {"extensions", light(0)}},
                                  {{"extensions", light(1)}}});
    g.doc["scenes"] = json::array({{{"nodes", {0, 1, 2}}}});
    const Scene s = loadRaw(g.writeExternal(dir, "cam"));
    ASSERT_TRUE(s.hasCamera);
    const Camera& c = s.camera;
    EXPECT_EQ(c.width, 768);
    EXPECT_EQ(c.height, 512);
    EXPECT_NEAR(c.tanHalfFovY(), std::tan(0.4f), 1e-6f);
    EXPECT_TRUE(near3(c.position, Vec3(0, 0, 5)));
    EXPECT_TRUE(near3(c.forward, Vec3(-1, 0, 0)));
    EXPECT_TRUE(near3(c.right, Vec3(0, 0, -1)));
    EXPECT_TRUE(near3(c.up, Vec3(0, 1, 0)));
    Vec2 r;
    ASSERT_TRUE(c.rasterize(c.position + c.forward * 5.f + Vec3(0, 0, -1), r));  // the camera's +x side
    EXPECT_GT(r.x, c.width / 2.f);
    ASSERT_TRUE(c.rasterize(c.position + c.forward * 5.f + Vec3(0, 1, 0), r));  // its +y side: the upper half
    EXPECT_LT(r.y, c.height / 2.f);

    ASSERT_EQ(s.lights.size(), 2u);
    const Light& spot = s.lights[0];  // rotated -90 degrees about x: shines along -y
    EXPECT_EQ(spot.type, LightType::Spot);
    EXPECT_TRUE(near3(spot.position, Vec3(0, 4, 0)));
    EXPECT_TRUE(near3(spot.direction, Vec3(0, -1, 0)));
    EXPECT_TRUE(near3(spot.radiance, Vec3(100.f)));  // candela taken as raylab's intensity
    EXPECT_FLOAT_EQ(spot.cosCutoff, std::cos(0.5f));
    EXPECT_FLOAT_EQ(spot.cosFalloffStart, std::cos(0.2f));
    const Light& sun = s.lights[1];
    EXPECT_EQ(sun.type, LightType::Directional);
    EXPECT_TRUE(near3(sun.direction, Vec3(0, 0, -1)));
    EXPECT_TRUE(near3(sun.radiance, Vec3(3, 3, 1.5f)));  // lux taken as irradiance
}

TEST_F(GltfLoader, NoCameraWarnsAndGetsTheDefault) {
    Gltf g;
    addQuad(g, -1);
    g.doc["nodes"] = json::array({{{"mesh", 0}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    const std::string path = g.writeExternal(dir, "nocam");
    Scene s;
    const std::string w = stderrOf([&] { s = loadScene(path, LoadOptions{}); });
    EXPECT_NE(w.find("nocam.gltf: no perspective camera"), std::string::npos) << w;
    EXPECT_FALSE(s.hasCamera);
    EXPECT_TRUE(near3(s.camera.forward, Vec3(0, 0, -1)));
}

TEST_F(GltfLoader, AccessorsStridesComponentTypesAndSparse) {
    Gltf g;
    // Positions and normals interleaved (stride 24), uvs as normalized unsigned bytes (padded to 4 per element),
    // indices as unsigned bytes, the third position replaced by a sparse accessor.
    const int v = g.view(std::vector<float>{0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 9, 9, 9, 0, 0, 1}, 24);
    const int pos = g.accessor(v, 5126, 3, "VEC3"), nrm = g.accessor(v, 5126, 3, "VEC3", 12);
    const int uv = g.accessor(g.view(std::vector<uint8_t>{0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0}, 4), 5121, 3, "VEC2");
    g.doc["accessors"][uv]["normalized"] = true;
    const int idx = g.accessor(g.view(std::vector<uint8_t>{0, 1, 2, 0}), 5121, 3, "SCALAR");
    g.doc["accessors"][pos]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", g.view(std::vector<uint16_t>{2, 0})}, {"componentType", 5123}}},
        {"values", {{"bufferView", g.view(std::vector<float>{0, 1, 0})}}}};
    g.doc["meshes"] = json::array(
        {{{"primitives", json::array({{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}},
                                       {"indices", idx}}})}}});
    g.doc["nodes"] = json::array({{{"mesh", 0}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    const Scene s = loadRaw(g.writeGlb(dir, "acc"));
    ASSERT_EQ(s.meshes.size(), 1u);
    const Mesh& m = s.meshes[0];
    ASSERT_EQ(m.positions.size(), 3u);
    EXPECT_TRUE(near3(m.positions[1], Vec3(1, 0, 0)));
    EXPECT_TRUE(near3(m.positions[2], Vec3(0, 1, 0)));  // the sparse value, not (9, 9, 9)
    EXPECT_TRUE(near3(m.normals[2], Vec3(0, 0, 1)));
    EXPECT_EQ(m.uvs[1].x, 1.f);
    EXPECT_EQ(m.uvs[1].y, 1.f);  // v = 0 flipped
    EXPECT_EQ(m.uvs[2].y, 0.f);  // v = 255 / 255 flipped
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST_F(GltfLoader, StripsAndFansAreTrianglesOtherModesAreSkipped) {
    Gltf g;
    addQuad(g, -1);
    json strip = {{"attributes", {{"POSITION", 0}}}, {"mode", 5}};  // 0 1 2 3: (0 1 2), (2 1 3)
    json fan = {{"attributes", {{"POSITION", 0}}}, {"mode", 6}};    // (1 2 0), (2 3 0)
    json lines = {{"attributes", {{"POSITION", 0}}}, {"mode", 1}};
    g.doc["meshes"][0]["primitives"] = json::array({strip, fan, lines});
    g.doc["nodes"] = json::array({{{"mesh", 0}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    const std::string path = g.writeExternal(dir, "modes");
    Scene s;
    const std::string w = stderrOf([&] { loadGltf(path, s); });
    EXPECT_NE(w.find("modes.gltf: meshes[0].primitives[2]: mode LINES is not a surface, primitive skipped"),
              std::string::npos)
        << w;
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3}));
    EXPECT_EQ(s.meshes[1].indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0}));
}

TEST_F(GltfLoader, MalformedFilesGiveClearErrors) {
    auto simple = [] {
        Gltf g;
        addQuad(g, -1);
        g.doc["nodes"] = json::array({{{"mesh", 0}}});
        g.doc["scenes"] = json::array({{{"nodes", {0}}}});
        return g;
    };
    auto errorLoading = [&](const std::string& path) {
        return errorOf([&] {
            Scene s;
            warningsQuiet() = true;
            loadGltf(path, s);
            warningsQuiet() = false;
        });
    };
    {  // an index beyond the vertices
        Gltf g = simple();
        g.bin[g.doc["bufferViews"][3]["byteOffset"].get<size_t>() + 2] = 7;  // second index: 7
        EXPECT_EQ(errorLoading(g.writeExternal(dir, "range")),
                  file("range.gltf") + ": meshes[0].primitives[0]: index 7 out of range (4 vertices)");
    }
    {  // a truncated .glb
        std::vector<unsigned char> b = simple().glbBytes();
        b.resize(b.size() - 20);
        writeBytes(file("cut.glb"), b);
        const std::string e = errorLoading(file("cut.glb"));
        EXPECT_NE(e.find(file("cut.glb") + ": truncated"), std::string::npos) << e;
        b.resize(10);  // not even a header
        writeBytes(file("cut.glb"), b);
        EXPECT_NE(errorLoading(file("cut.glb")).find(file("cut.glb") + ": "), std::string::npos);
    }
    {  // the .bin is missing
        const std::string path = simple().writeExternal(dir, "nobin");
        std::filesystem::remove(file("nobin.bin"));
        const std::string e = errorLoading(path);
        EXPECT_EQ(e.rfind(path + ": ", 0), 0u) << e;
        EXPECT_NE(e.find("nobin.bin"), std::string::npos) << e;
    }
    {  // an accessor running past its buffer view
        Gltf g = simple();
        g.doc["accessors"][0]["count"] = 5;
        const std::string e = errorLoading(g.writeExternal(dir, "overrun"));
        EXPECT_NE(e.find("overrun.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): 5 elements"),
                  std::string::npos)
            << e;
    }
    {  // a buffer view running past its buffer
        Gltf g = simple();
        g.doc["bufferViews"][1]["byteLength"] = 4000;
        const std::string e = errorLoading(g.writeExternal(dir, "view"));
        EXPECT_NE(e.find("view.gltf: bufferViews[1]: bytes [48, 4048) outside buffer 0"), std::string::npos) << e;
    }
    {  // a NaN position
        Gltf g = simple();
        const float nan = std::nanf("");
        std::memcpy(g.bin.data() + 16, &nan, 4);  // vertex 1, y
        const std::string e = errorLoading(g.writeGlb(dir, "nan"));
        EXPECT_NE(e.find("nan.glb: meshes[0].primitives[0].attributes.POSITION: element 1 is not finite"),
                  std::string::npos)
            << e;
    }
    {  // float indices
        Gltf g = simple();
        g.doc["accessors"][3]["componentType"] = 5126;
        g.doc["accessors"][3]["count"] = 3;
        const std::string e = errorLoading(g.writeExternal(dir, "findex"));
        EXPECT_NE(e.find("findex.gltf: meshes[0].primitives[0].indices (accessors[3]): indices must be UNSIGNED"),
                  std::string::npos)
            << e;
    }
    {  // sparse indices out of order
        Gltf g = simple();
        g.doc["accessors"][0]["sparse"] = {
            {"count", 2},
            {"indices", {{"bufferView", g.view(std::vector<uint16_t>{2, 1})}, {"componentType", 5123}}},
            {"values", {{"bufferView", g.view(std::vector<float>{0, 0, 0, 0, 0, 0})}}}};
        const std::string e = errorLoading(g.writeGlb(dir, "sparse"));
        EXPECT_NE(e.find("sparse.glb: meshes[0].primitives[0].attributes.POSITION (accessors[0]).sparse.indices: "
                         "index 1 at 1 is not increasing"),
                  std::string::npos)
            << e;
    }
    {  // nodes that are not a tree
        Gltf g = simple();
        g.doc["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}});
        EXPECT_NE(errorLoading(g.writeExternal(dir, "cycle")).find("cycle.gltf: nodes[0]: reached twice"),
                  std::string::npos);
    }
    {  // a child that does not exist
        Gltf g = simple();
        g.doc["nodes"][0]["children"] = {5};
        EXPECT_NE(errorLoading(g.writeExternal(dir, "child"))
                      .find("child.gltf: nodes[0].children: node 5 does not exist (1 nodes)"),
                  std::string::npos);
    }
    {  // a required extension raylab lacks
        Gltf g = simple();
        g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
        g.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
        EXPECT_NE(errorLoading(g.writeExternal(dir, "draco"))
                      .find("draco.gltf: extensionsRequired[0]: extension KHR_draco_mesh_compression is required"),
                  std::string::npos);
    }
    {  // not JSON at all
        writeText(file("junk.gltf"), "{ this is not json");
        EXPECT_EQ(errorLoading(file("junk.gltf")).rfind(file("junk.gltf") + ": ", 0), 0u);
    }
    {  // through loadScene: the extension dispatches, finalize's errors carry the file too
        Gltf g = simple();
        g.doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"roughnessFactor", 2}}}}});
        g.doc["meshes"][0]["primitives"][0]["material"] = 0;
        const std::string path = g.writeGlb(dir, "rough");
        EXPECT_EQ(errorOf([&] { loadScene(path, LoadOptions{}); }),
                  path + ": materials[0].pbrMetallicRoughness.roughnessFactor: 2.000000 must lie in [0, 1]");
    }
}

}  // namespace
