// Scene loaders: the shared scenes, the built-ins, and error reporting on
// malformed input written to a temporary folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "../common/scene_messages.h"
#include "core/image.h"
#include "core/log.h"
#include "scene/builtin_scenes.h"
#include "scene/mitsuba_loader.h"
#include "scene/obj_loader.h"
#include "scene/ply_reader.h"
#include "scene/scene_loader.h"

namespace fs = std::filesystem;
using namespace rl;

namespace {

const std::string kShared = RAYLAB_SHARED_SCENES;

LoadOptions withDefines(std::map<std::string, std::string> defines) {
    LoadOptions o;
    o.defines = std::move(defines);
    return o;
}

bool near3(Vec3 a, Vec3 b, float eps = 1e-5f) { return length(a - b) <= eps; }

uint32_t countLights(const Scene& s, LightType t) {
    uint32_t n = 0;
    for (const Light& l : s.allLights()) n += l.type == t;
    return n;
}

class LoaderTest : public testing::Test {
 protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("raylab_loaders_" + std::to_string(::getpid()) + "_" +
                                            testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir_);
        warningsQuiet() = true;
    }
    void TearDown() override {
        warningsQuiet() = false;
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    std::string write(const std::string& name, const std::string& text) {
        std::string p = (dir_ / name).string();
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
    fs::path dir_;
};

// ---------------------------------------------------------------- shared scenes

TEST(SharedScenes, McGuireCornellBoxesLoad) {
    warningsQuiet() = true;
    const char* files[] = {"CornellBox-Original",    "CornellBox-Mirror",
                           "CornellBox-Glossy",      "CornellBox-Sphere",
                           "CornellBox-Water",       "CornellBox-Empty-RG",
                           "CornellBox-Empty-CO",    "CornellBox-Empty-Squashed",
                           "CornellBox-Empty-White", "water"};
    for (const char* f : files) {
        SCOPED_TRACE(f);
        Scene s = loadScene(kShared + "/cornell-box-mcguire/" + f + ".obj");
        EXPECT_GE(s.numTriangles(), 12u);
        EXPECT_FALSE(s.hasCamera);
        if (std::string(f) != "water") {
            EXPECT_EQ(countLights(s, LightType::Triangle), 2u);  // the ceiling quad
        }
    }
    Scene orig = loadScene(kShared + "/cornell-box-mcguire/CornellBox-Original.obj");
    EXPECT_EQ(orig.numTriangles(), 36u);
    EXPECT_EQ(orig.materials.size(), 8u);
    for (const Light& l : orig.allLights()) EXPECT_TRUE(near3(l.radiance, Vec3(17.f, 12.f, 4.f)));
    for (const Material& m : orig.materials) EXPECT_EQ(m.twoSided, 1u);

    Scene mirror = loadScene(kShared + "/cornell-box-mcguire/CornellBox-Mirror.obj");
    uint32_t tall = uint32_t(std::find(mirror.materialNames.begin(), mirror.materialNames.end(), "tallBox") -
                             mirror.materialNames.begin());
    ASSERT_LT(tall, mirror.materials.size());
    EXPECT_EQ(mirror.materials[tall].type, BsdfType::Mirror);  // illum 5
    EXPECT_TRUE(near3(mirror.materials[tall].specular, Vec3(0.95f)));

    Scene sphere = loadScene(kShared + "/cornell-box-mcguire/CornellBox-Sphere.obj");
    for (size_t i = 0; i < sphere.materials.size(); ++i)
        if (sphere.materialNames[i] == "rightSphere") {
            EXPECT_EQ(sphere.materials[i].type, BsdfType::Dielectric);  // illum 7
            EXPECT_FLOAT_EQ(sphere.materials[i].eta, 2.5f);
        }
    Scene glossy = loadScene(kShared + "/cornell-box-mcguire/CornellBox-Glossy.obj");
    for (size_t i = 0; i < glossy.materials.size(); ++i)
        if (glossy.materialNames[i] == "floor") {
            EXPECT_EQ(glossy.materials[i].type, BsdfType::Phong);
            EXPECT_FLOAT_EQ(glossy.materials[i].exponent, 80.f);
        }
    Scene water = loadScene(kShared + "/cornell-box-mcguire/CornellBox-Water.obj");
    EXPECT_NE(water.view().normals, nullptr);  // vn present on every face
    warningsQuiet() = false;
}

TEST(SharedScenes, MissingMtlWarnsAndUsesDefault) {
    std::string err = stderrOf([] {
        Scene s = loadScene(kShared + "/cornell-box-mcguire/water.obj");
        ASSERT_EQ(s.materials.size(), 1u);
        EXPECT_EQ(s.materialNames[0], "default");
        EXPECT_TRUE(near3(s.materials[0].diffuse, Vec3(0.8f)));
    });
    EXPECT_NE(err.find("water.obj"), std::string::npos) << err;
    EXPECT_NE(err.find("MTL"), std::string::npos) << err;
}

TEST(SharedScenes, LargeObjTriangleCounts) {
    warningsQuiet() = true;
    struct Case {
        const char* file;
        uint32_t triangles;
    } cases[] = {
        {"/sibenik/sibenik.obj", 75284}, {"/dabrovic-sponza/sponza.obj", 66454}, {"/stanford-bunny/bunny.obj", 69451}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.file);
        Scene s = loadScene(kShared + c.file);
        EXPECT_EQ(s.numTriangles() + s.droppedTriangles, c.triangles);
        EXPECT_LT(s.droppedTriangles, c.triangles / 100);
        EXPECT_EQ(s.materials.size(), 1u);  // geometry only: the default
        EXPECT_FALSE(s.hasCamera);
    }
    warningsQuiet() = false;
}

TEST(SharedScenes, BitterliCornellBox) {
    const std::string xml = kShared + "/bitterli-cornell-box/scene.xml";
    Scene s;
    std::string err = stderrOf([&] { s = loadScene(xml); });
    EXPECT_NE(err.find("path_guiding_integrator"), std::string::npos) << err;
    EXPECT_NE(err.find("scene.xml:11"), std::string::npos) << err;  // the <integrator> line
    ASSERT_TRUE(s.hasCamera);
    EXPECT_EQ(s.camera.width, 1024);
    EXPECT_EQ(s.camera.height, 1024);
    EXPECT_NEAR(s.camera.tanHalfFovX, tanf(0.5f * 19.5f * kPi / 180.f), 1e-6f);
    EXPECT_TRUE(near3(s.camera.position, Vec3(0.f, 1.f, 6.8f)));
    EXPECT_TRUE(near3(s.camera.forward, Vec3(0.f, 0.f, -1.f)));
    EXPECT_TRUE(near3(s.camera.right, Vec3(1.f, 0.f, 0.f)));  // the red wall (x = -1) is on the left
    EXPECT_TRUE(near3(s.camera.up, Vec3(0.f, 1.f, 0.f)));
    EXPECT_EQ(s.materials.size(), 8u);
    for (const Material& m : s.materials) EXPECT_EQ(m.twoSided, 1u);
    EXPECT_EQ(s.maxDepth, 30);
    EXPECT_EQ(s.allLights().size(), 2u);
    EXPECT_EQ(countLights(s, LightType::Triangle), 2u);
    for (const Light& l : s.allLights()) {
        EXPECT_TRUE(near3(l.radiance, Vec3(17.f, 12.f, 4.f)));
        EXPECT_TRUE(near3(l.normal, Vec3(0.f, -1.f, 0.f), 1e-4f));  // shines down
    }
    EXPECT_EQ(s.numTriangles(), 5u * 2 + 1 * 2 + 2 * 12);
    Scene deep = loadScene(xml, withDefines({{"max_depth", "65"}}));
    EXPECT_EQ(deep.maxDepth, 65);
}

// ---------------------------------------------------------------- built-ins

TEST(Builtin, SmallVcmScenes) {
    warningsQuiet() = true;
    const uint32_t triangles[4] = {20, 20, 10, 20}, spheres[4] = {2, 1, 2, 2};
    const LightType types[4] = {LightType::Directional, LightType::Triangle, LightType::Point, LightType::Constant};
    for (int id = 0; id < 4; ++id) {
        SCOPED_TRACE(id);
        Scene s = loadScene("smallvcm:" + std::to_string(id));
        EXPECT_EQ(s.numTriangles(), triangles[id]);
        EXPECT_EQ(s.spheres.size(), spheres[id]);
        EXPECT_EQ(s.allLights().size(), id == 1 ? 2u : 1u);
        EXPECT_EQ(countLights(s, types[id]), id == 1 ? 2u : 1u);
        EXPECT_EQ(s.camera.width, 512);
        EXPECT_EQ(s.camera.height, 512);
        EXPECT_TRUE(near3(s.camera.position, Vec3(-0.0439815f, -4.12529f, 0.222539f)));
        EXPECT_TRUE(near3(s.camera.forward, normalize(Vec3(0.00688625f, 0.998505f, -0.0542161f))));
        EXPECT_NEAR(s.camera.tanHalfFovX, tanf(22.5f * kPi / 180.f), 1e-6f);
        EXPECT_GT(s.camera.right.x, 0.99f);  // red wall (+x) on the right
        EXPECT_GT(s.camera.up.z, 0.99f);     // ceiling at the top
        EXPECT_EQ(s.maxDepth, 10);
    }
    Scene s1 = loadScene("smallvcm:1");
    for (const Light& l : s1.allLights()) {
        EXPECT_TRUE(near3(l.normal, Vec3(0.f, 0.f, -1.f)));  // emits downward
        EXPECT_TRUE(near3(l.radiance, Vec3(25.03329895614464f)));
        EXPECT_NEAR(l.p0.z, 1.26002f, 1e-6f);
    }
    EXPECT_NEAR(s1.spheres[0].radius, 0.8f, 1e-6f);
    EXPECT_EQ(s1.materials[s1.spheres[0].material].type, BsdfType::Mirror);
    Scene s0 = loadScene("smallvcm:0");
    EXPECT_TRUE(near3(s0.allLights()[0].direction, normalize(Vec3(-1.f, 1.5f, -1.f))));
    EXPECT_TRUE(near3(s0.allLights()[0].radiance, Vec3(10.f, 4.f, 0.f)));
    EXPECT_EQ(s0.materials[s0.spheres[1].material].type, BsdfType::Dielectric);
    EXPECT_FLOAT_EQ(s0.materials[s0.spheres[1].material].eta, 1.6f);
    Scene s2 = loadScene("smallvcm:2");
    EXPECT_TRUE(near3(s2.allLights()[0].radiance, Vec3(70.f / (4.f * kPi))));
    Scene s3 = loadScene("smallvcm:3");
    EXPECT_TRUE(near3(s3.allLights()[0].radiance, Vec3(135.f, 206.f, 250.f) / 255.f));
    EXPECT_EQ(s3.view().numBackgroundLights, 1u);
    EXPECT_NE(errorOf([] { loadScene("smallvcm:4"); }).find("smallvcm:4"), std::string::npos);
    warningsQuiet() = false;
}

TEST(Builtin, FurnaceEmitsInward) {
    Scene s = loadScene("furnace:0.25");
    EXPECT_EQ(s.numTriangles(), 12u);
    ASSERT_EQ(s.allLights().size(), 12u);
    for (const Light& l : s.allLights()) {
        Vec3 centroid = l.p0 + (l.e1 + l.e2) / 3.f;
        EXPECT_LT(dot(l.normal, centroid), 0.f);  // front side faces the camera at the centre
        EXPECT_TRUE(near3(l.radiance, Vec3(1.f)));
    }
    EXPECT_TRUE(near3(s.materials[0].diffuse, Vec3(0.25f)));
    EXPECT_EQ(s.materials[0].twoSided, 1u);
    EXPECT_TRUE(near3(loadScene("furnace").materials[0].diffuse, Vec3(0.5f)));
    EXPECT_FALSE(errorOf([] { loadScene("furnace:1.5"); }).empty());
    EXPECT_FALSE(errorOf([] { loadScene("furnace:x"); }).empty());
    EXPECT_EQ(builtinScenes().size(), 6u);  // smallvcm:0-3, furnace, albedo-box
}

// ---------------------------------------------------------------- OBJ

TEST_F(LoaderTest, ObjMaterialsNormalsUvsAndDefault) {
    write("m.mtl",
          "newmtl red\nKd 0.5 0 0\n"
          "newmtl shiny\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nNs 40\n"
          "newmtl lamp\nKd 0 0 0\nKe 3 2 1\n"
          "newmtl glass\nNi 1.33\nillum 7\n");
    std::string obj = write("a.obj",
                            "mtllib m.mtl\n"
                            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                            "vn 0 0 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                            "f 1 2 3\n"  // no material yet: the default
                            "usemtl red\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
                            "usemtl shiny\nf 1 2 4\n"
                            "usemtl lamp\nf 1 3 4\n"
                            "usemtl glass\nf 2 3 4\n");
    Scene s;
    loadObj(obj, s);
    ASSERT_EQ(s.materials.size(), 5u);
    EXPECT_EQ(s.materials[0].type, BsdfType::Diffuse);
    EXPECT_EQ(s.materials[1].type, BsdfType::Phong);
    EXPECT_FLOAT_EQ(s.materials[1].exponent, 40.f);
    EXPECT_EQ(s.materials[3].type, BsdfType::Dielectric);
    EXPECT_FLOAT_EQ(s.materials[3].eta, 1.33f);
    EXPECT_EQ(s.materialNames[4], "default");
    uint32_t quadMesh = s.meshes.size();
    for (uint32_t i = 0; i < s.meshes.size(); ++i)
        if (!s.meshes[i].normals.empty()) quadMesh = i;
    ASSERT_LT(quadMesh, s.meshes.size());  // the fully attributed quad keeps normals and uvs
    EXPECT_EQ(s.meshes[quadMesh].numTriangles(), 2u);
    EXPECT_EQ(s.meshes[quadMesh].uvs.size(), s.meshes[quadMesh].positions.size());
    s.finalize();
    EXPECT_EQ(s.numTriangles(), 6u);
    ASSERT_EQ(s.allLights().size(), 1u);
    EXPECT_TRUE(near3(s.allLights()[0].radiance, Vec3(3.f, 2.f, 1.f)));
}

TEST_F(LoaderTest, ObjTextureAndMissingTexture) {
    Image img(2, 2);
    for (float& v : img.rgb) v = 0.5f;
    saveImage(img, (dir_ / "tex.pfm").string());
    write("t.mtl", "newmtl t\nKd 1 1 1\nmap_Kd tex.pfm\n");
    std::string obj = write("t.obj", "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl t\nf 1 2 3\n");
    Scene s;
    loadObj(obj, s);
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.materials[0].diffuseTexture, 0);
    EXPECT_EQ(s.textures[0].width, 2u);

    write("u.mtl", "newmtl u\nKd 1 1 1\n\nmap_Kd nothere.png\n");
    std::string bad = write("u.obj", "mtllib u.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl u\nf 1 2 3\n");
    std::string msg = errorOf([&] {
        Scene t;
        loadObj(bad, t);
    });
    EXPECT_NE(msg.find("nothere.png"), std::string::npos) << msg;
    EXPECT_NE(msg.find("u.mtl:4"), std::string::npos) << msg;
}

TEST_F(LoaderTest, ObjErrorsNameFileAndLine) {
    std::string nan = write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
    std::string msg = errorOf([&] { loadScene(nan); });
    EXPECT_NE(msg.find("nan.obj:3"), std::string::npos) << msg;
    std::string range = write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n");
    msg = errorOf([&] { loadScene(range); });
    EXPECT_NE(msg.find("range.obj:5"), std::string::npos) << msg;
    std::string neg = write("neg.obj", "v 0 0 0\nf -1 -2 -3\n");
    EXPECT_NE(errorOf([&] { loadScene(neg); }).find("neg.obj:2"), std::string::npos);
    std::string zero = write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    EXPECT_NE(errorOf([&] { loadScene(zero); }).find("zero.obj:4"), std::string::npos);
    EXPECT_NE(errorOf([&] { loadScene((dir_ / "absent.obj").string()); }).find("absent.obj"), std::string::npos);
}

// ---------------------------------------------------------------- PLY

std::string plyHeader(const std::string& format, int nv, int nf) {
    return "ply\nformat " + format + " 1.0\ncomment test\nelement vertex " + std::to_string(nv) +
           "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
           "property float nz\nproperty float s\nproperty float t\nelement face " +
           std::to_string(nf) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

template <class T>
void put(std::string& out, T v, bool bigEndian) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (bigEndian) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
}

std::string binaryPly(bool bigEndian) {
    std::string s = plyHeader(bigEndian ? "binary_big_endian" : "binary_little_endian", 4, 1);
    float v[4][8] = {
        {0, 0, 0, 0, 0, 1, 0, 0}, {1, 0, 0, 0, 0, 1, 1, 0}, {1, 1, 0, 0, 0, 1, 1, 1}, {0, 1, 0, 0, 0, 1, 0, 1}};
    for (auto& row : v)
        for (float f : row) put(s, f, bigEndian);
    put(s, uint8_t(4), bigEndian);
    for (int32_t i : {0, 1, 2, 3}) put(s, i, bigEndian);
    return s;
}

void expectQuad(const Mesh& m) {
    ASSERT_EQ(m.positions.size(), 4u);
    ASSERT_EQ(m.numTriangles(), 2u);
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    ASSERT_EQ(m.normals.size(), 4u);
    ASSERT_EQ(m.uvs.size(), 4u);
    EXPECT_TRUE(near3(m.positions[2], Vec3(1.f, 1.f, 0.f)));
    EXPECT_TRUE(near3(m.normals[3], Vec3(0.f, 0.f, 1.f)));
    EXPECT_FLOAT_EQ(m.uvs[1].x, 1.f);
    EXPECT_FLOAT_EQ(m.uvs[3].y, 1.f);
}

TEST_F(LoaderTest, PlyAsciiAndBinary) {
    std::string ascii =
        plyHeader("ascii", 4, 1) + "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n4 0 1 2 3\n";
    expectQuad(readPly(write("a.ply", ascii)));
    expectQuad(readPly(write("le.ply", binaryPly(false))));
    expectQuad(readPly(write("be.ply", binaryPly(true))));
    Scene s = loadScene(write("UPPER.PLY", binaryPly(false)));
    EXPECT_EQ(s.numTriangles(), 2u);
}

TEST_F(LoaderTest, PlyErrors) {
    std::string full = binaryPly(false);
    std::string msg = errorOf([&] { readPly(write("trunc.ply", full.substr(0, full.size() - 6))); });
    EXPECT_NE(msg.find("trunc.ply"), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    msg = errorOf([&] { readPly(write("fmt.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n")); });
    EXPECT_NE(msg.find("fmt.ply:2"), std::string::npos) << msg;
    std::string badIndex =
        plyHeader("ascii", 4, 1) + "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n3 0 1 9\n";
    msg = errorOf([&] { readPly(write("idx.ply", badIndex)); });
    EXPECT_NE(msg.find("idx.ply:20"), std::string::npos) << msg;
    EXPECT_FALSE(errorOf([&] { readPly(write("nomagic.ply", "plx\n")); }).empty());
}

// ---------------------------------------------------------------- Mitsuba

TEST_F(LoaderTest, MitsubaErrorsNameFileAndLine) {
    std::string bad = write("bad.xml", "<scene version=\"3.0.0\">\n  <shape type=\"sphere\">\n  </shap>\n</scene>\n");
    std::string msg = errorOf([&] { loadScene(bad); });
    EXPECT_NE(msg.find("bad.xml:3"), std::string::npos) << msg;

    std::string missing = write("missing.xml",
                                "<scene version=\"3.0.0\">\n\n  <shape type=\"obj\">\n"
                                "    <string name=\"filename\" value=\"meshes/none.obj\"/>\n  </shape>\n</scene>\n");
    msg = errorOf([&] { loadScene(missing); });
    EXPECT_NE(msg.find("missing.xml:3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("none.obj"), std::string::npos) << msg;

    std::string tex =
        write("tex.xml",
              "<scene version=\"3.0.0\">\n  <bsdf type=\"diffuse\" id=\"d\">\n"
              "    <texture type=\"bitmap\" name=\"reflectance\">\n"
              "      <string name=\"filename\" value=\"gone.png\"/>\n    </texture>\n  </bsdf>\n</scene>\n");
    msg = errorOf([&] { loadScene(tex); });
    EXPECT_NE(msg.find("tex.xml:3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("gone.png"), std::string::npos) << msg;

    std::string num = write("num.xml",
                            "<scene version=\"3.0.0\">\n  <sensor type=\"perspective\">\n"
                            "    <float name=\"fov\" value=\"wide\"/>\n  </sensor>\n</scene>\n");
    EXPECT_NE(errorOf([&] { loadScene(num); }).find("num.xml:3"), std::string::npos);

    std::string undef = write("undef.xml", "<scene version=\"3.0.0\">\n  <integrator type=\"$algo\"/>\n</scene>\n");
    msg = errorOf([&] { loadScene(undef); });
    EXPECT_NE(msg.find("undef.xml:2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("$algo"), std::string::npos) << msg;

    std::string stretched = write("stretch.xml",
                                  "<scene version=\"3.0.0\">\n  <shape type=\"sphere\">\n"
                                  "    <transform name=\"to_world\"><scale x=\"1\" y=\"2\" z=\"1\"/></transform>\n"
                                  "  </shape>\n</scene>\n");
    EXPECT_NE(errorOf([&] { loadScene(stretched); }).find("stretch.xml:2"), std::string::npos);
    EXPECT_NE(errorOf([&] { loadScene(write("x.abc", "")); }).find(".abc"), std::string::npos);
    LoadOptions needCamera;
    needCamera.requireCamera = true;
    std::string cam = write("cam.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_NE(errorOf([&] { loadScene(cam, needCamera); }).find("no camera"), std::string::npos);
}

TEST_F(LoaderTest, MitsubaUnknownPluginWarnsAndContinues) {
    std::string xml = write("unk.xml",
                            "<scene version=\"3.0.0\">\n"
                            "  <shape type=\"cylinder\"/>\n"
                            "  <bsdf type=\"hair\" id=\"h\"/>\n"
                            "  <medium type=\"homogeneous\"/>\n"
                            "  <shape type=\"rectangle\"><ref id=\"h\"/></shape>\n"
                            "  <emitter type=\"constant\"/>\n</scene>\n");
    int before = warningCount();
    Scene s;
    std::string err = stderrOf([&] { s = loadScene(xml); });
    EXPECT_GE(warningCount() - before, 3);
    EXPECT_NE(err.find("unk.xml:2"), std::string::npos) << err;
    EXPECT_NE(err.find("cylinder"), std::string::npos) << err;
    EXPECT_NE(err.find("unk.xml:3"), std::string::npos) << err;
    EXPECT_NE(err.find("unk.xml:4"), std::string::npos) << err;
    EXPECT_EQ(s.numTriangles(), 2u);
    EXPECT_EQ(s.allLights().size(), 1u);
}

TEST_F(LoaderTest, MitsubaDefaultsAndSubstitution) {
    std::string xml = write("sub.xml",
                            "<scene version=\"3.0.0\">\n"
                            "  <default name=\"res\" value=\"64\"/>\n"
                            "  <default name=\"r\" value=\"0.25\"/>\n"
                            "  <sensor type=\"perspective\">\n"
                            "    <float name=\"fov\" value=\"$r$r\"/>\n"  // "0.250.25" unless overridden
                            "    <film type=\"hdrfilm\"><integer name=\"width\" value=\"$res\"/>"
                            "<integer name=\"height\" value=\"32\"/></film>\n  </sensor>\n"
                            "  <shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape>\n</scene>\n");
    EXPECT_NE(errorOf([&] { loadScene(xml); }).find("sub.xml:5"), std::string::npos);
    Scene s = loadScene(xml, withDefines({{"r", "2"}, {"res", "128"}}));
    EXPECT_EQ(s.camera.width, 128);
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 2.f);
    EXPECT_NEAR(s.camera.tanHalfFovX, tanf(11.f * kPi / 180.f), 1e-6f);  // fov "22"
}

TEST_F(LoaderTest, MitsubaCameraTransformsAndFovAxis) {
    std::string xml = write("cam.xml",
                            "<scene version=\"3.0.0\">\n  <sensor type=\"perspective\">\n"
                            "    <float name=\"fov\" value=\"30\"/><string name=\"fov_axis\" value=\"y\"/>\n"
                            "    <transform name=\"to_world\">\n"
                            "      <lookat origin=\"0, 0, 5\" target=\"0, 0, 0\" up=\"0, 1, 0\"/>\n"
                            "      <translate x=\"1\"/>\n    </transform>\n"
                            "    <film type=\"hdrfilm\"><integer name=\"width\" value=\"200\"/>"
                            "<integer name=\"height\" value=\"100\"/></film>\n  </sensor>\n"
                            "  <shape type=\"cube\"/>\n</scene>\n");
    Scene s = loadScene(xml);
    EXPECT_TRUE(near3(s.camera.position, Vec3(1.f, 0.f, 5.f)));
    EXPECT_TRUE(near3(s.camera.forward, Vec3(0.f, 0.f, -1.f)));
    EXPECT_TRUE(near3(s.camera.right, Vec3(1.f, 0.f, 0.f)));
    EXPECT_NEAR(s.camera.tanHalfFovY(), tanf(15.f * kPi / 180.f), 1e-6f);
    Vec2 r;
    ASSERT_TRUE(s.camera.rasterize(Vec3(1.5f, 0.f, 0.f), r));
    EXPECT_GT(r.x, 100.f);  // +x world is right of centre
}

TEST_F(LoaderTest, MitsubaShapesMaterialsAndEmitters) {
    Image env(8, 4);
    for (float& v : env.rgb) v = 1.f;
    saveImage(env, (dir_ / "sky.pfm").string());
    write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0.25\nvt 1 0.25\nvt 0 1\nf 1/1 2/2 3/3\n");
    std::string xml = write(
        "all.xml",
        "<scene version=\"3.0.0\">\n"
        "  <bsdf type=\"conductor\" id=\"gold\"><string name=\"material\" value=\"Au\"/></bsdf>\n"
        "  <bsdf type=\"roughconductor\" id=\"rough\"><float name=\"alpha\" value=\"0.3\"/>"
        "<string name=\"distribution\" value=\"ggx\"/></bsdf>\n"
        "  <bsdf type=\"dielectric\" id=\"water\"><string name=\"int_ior\" value=\"water\"/>"
        "<float name=\"ext_ior\" value=\"1\"/></bsdf>\n"
        "  <bsdf type=\"roughplastic\" id=\"plastic\"><rgb name=\"diffuse_reflectance\" value=\"0.1 0.2 "
        "0.3\"/></bsdf>\n"
        "  <bsdf type=\"twosided\" id=\"two\"><ref id=\"plastic\"/></bsdf>\n"
        "  <bsdf type=\"conductor\" id=\"mirror\"/>\n"
        "  <shape type=\"rectangle\"><ref id=\"gold\"/>\n"
        "    <emitter type=\"area\"><rgb name=\"radiance\" value=\"4\"/></emitter>\n"
        "    <transform name=\"to_world\"><rotate x=\"1\" angle=\"180\"/><translate z=\"2\"/></transform>\n"
        "  </shape>\n"
        "  <shape type=\"disk\"><ref id=\"two\"/><boolean name=\"flip_normals\" value=\"true\"/></shape>\n"
        "  <shape type=\"obj\"><string name=\"filename\" value=\"tri.obj\"/><ref id=\"rough\"/></shape>\n"
        "  <shape type=\"sphere\"><point name=\"center\" x=\"1\" y=\"2\" z=\"3\"/><float name=\"radius\" "
        "value=\"0.5\"/>\n"
        "    <transform name=\"to_world\"><scale value=\"2\"/></transform><ref id=\"water\"/>\n"
        "    <emitter type=\"area\"><spectrum name=\"radiance\" value=\"2\"/></emitter></shape>\n"
        "  <shape type=\"cube\"/>\n"
        "  <emitter type=\"point\"><point name=\"position\" x=\"0\" y=\"3\" z=\"0\"/>"
        "<rgb name=\"intensity\" value=\"5, 6, 7\"/></emitter>\n"
        "  <emitter type=\"spot\"><float name=\"cutoff_angle\" value=\"40\"/>\n"
        "    <transform name=\"to_world\"><lookat origin=\"0,0,0\" target=\"0,-1,0\" "
        "up=\"0,0,1\"/></transform></emitter>\n"
        "  <emitter type=\"directional\"><vector name=\"direction\" x=\"0\" y=\"0\" z=\"-2\"/></emitter>\n"
        "  <emitter type=\"envmap\"><string name=\"filename\" value=\"sky.pfm\"/><float name=\"scale\" value=\"3\"/>\n"
        "    <transform name=\"to_world\"><rotate y=\"1\" angle=\"90\"/></transform></emitter>\n"
        "</scene>\n");
    Scene s = loadScene(xml);
    auto mat = [&](const char* name) {
        for (size_t i = 0; i < s.materials.size(); ++i)
            if (s.materialNames[i] == name) return s.materials[i];
        ADD_FAILURE() << name;
        return Material{};
    };
    EXPECT_EQ(mat("gold").type, BsdfType::Mirror);
    EXPECT_EQ(mat("gold").conductorFresnel, 1u);
    EXPECT_NEAR(mat("gold").condEta.z, 1.4424785571f, 1e-6f);
    EXPECT_EQ(mat("gold").twoSided, 0u);
    EXPECT_EQ(mat("mirror").conductorFresnel, 0u);
    EXPECT_EQ(mat("rough").type, BsdfType::RoughConductor);
    EXPECT_EQ(mat("rough").distribution, MicrofacetDistribution::GGX);
    EXPECT_FLOAT_EQ(mat("rough").alphaV, 0.3f);
    EXPECT_NEAR(mat("water").eta, 1.333f, 1e-6f);
    EXPECT_EQ(mat("plastic").type, BsdfType::Plastic);
    EXPECT_EQ(mat("plastic").distribution, MicrofacetDistribution::Beckmann);
    EXPECT_EQ(mat("plastic").twoSided, 0u);
    EXPECT_EQ(mat("two").twoSided, 1u);
    EXPECT_TRUE(near3(mat("two").diffuse, Vec3(0.1f, 0.2f, 0.3f)));

    EXPECT_EQ(s.numTriangles(), 2u + 64u + 1u + 12u);
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_TRUE(near3(s.spheres[0].center, Vec3(2.f, 4.f, 6.f)));
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 1.f);
    EXPECT_EQ(countLights(s, LightType::Triangle), 2u);
    EXPECT_EQ(countLights(s, LightType::Sphere), 1u);
    for (const Light& l : s.allLights()) {
        if (l.type == LightType::Triangle) {
            EXPECT_TRUE(near3(l.normal, Vec3(0.f, 0.f, -1.f), 1e-5f));  // rotated to face -z
            EXPECT_NEAR(l.p0.z, 2.f, 1e-5f);
        } else if (l.type == LightType::Point) {
            EXPECT_TRUE(near3(l.position, Vec3(0.f, 3.f, 0.f)));
            EXPECT_TRUE(near3(l.radiance, Vec3(5.f, 6.f, 7.f)));
        } else if (l.type == LightType::Spot) {
            EXPECT_TRUE(near3(l.direction, Vec3(0.f, -1.f, 0.f)));
            EXPECT_NEAR(l.cosCutoff, cosf(40.f * kPi / 180.f), 1e-6f);
            EXPECT_NEAR(l.cosFalloffStart, cosf(30.f * kPi / 180.f), 1e-6f);
        } else if (l.type == LightType::Directional) {
            EXPECT_TRUE(near3(l.direction, Vec3(0.f, 0.f, -1.f)));
        } else if (l.type == LightType::EnvMap) {
            EXPECT_TRUE(near3(l.radiance, Vec3(3.f)));
            // The map's local +z is world +x after a 90-degree turn about y.
            EXPECT_TRUE(near3(l.frame.toLocal(Vec3(1.f, 0.f, 0.f)), Vec3(0.f, 0.f, 1.f), 1e-5f));
            EXPECT_TRUE(near3(l.frame.toLocal(Vec3(0.f, 1.f, 0.f)), Vec3(0.f, 1.f, 0.f), 1e-5f));
        }
    }
    EXPECT_EQ(s.allLights().size(), 2u + 1u + 4u);
    // The OBJ's uvs are kept as written (Mitsuba flips them on read, raylab's convention already matches).
    bool found = false;
    for (const Mesh& m : s.meshes)
        if (m.name == "tri") {
            found = true;
            ASSERT_EQ(m.uvs.size(), 3u);
            EXPECT_FLOAT_EQ(m.uvs[0].y, 0.25f);
            EXPECT_EQ(m.normals.size(), 3u);  // smooth normals computed, as Mitsuba does
        }
    EXPECT_TRUE(found);
}

TEST_F(LoaderTest, MitsubaShapeGroupInstancePlyAndSpectrum) {
    write("q.ply", plyHeader("ascii", 4, 1) +
                       "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 0.25\n4 0 1 2 3\n");
    std::string xml =
        write("group.xml",
              "<scene version=\"3.0.0\">\n"
              "  <shape type=\"instance\"><ref id=\"g\"/>\n"  // used before its definition
              "    <transform name=\"to_world\"><translate x=\"-5\"/></transform></shape>\n"
              "  <shape type=\"shapegroup\" id=\"g\">\n"
              "    <shape type=\"ply\"><string name=\"filename\" value=\"q.ply\"/></shape>\n"
              "    <shape type=\"sphere\"><float name=\"radius\" value=\"0.5\"/></shape>\n"
              "  </shape>\n"
              "  <shape type=\"instance\"><ref id=\"g\"/>\n"
              "    <transform name=\"to_world\"><translate x=\"5\"/></transform></shape>\n"
              "  <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/>"
              "<string name=\"fov_axis\" value=\"smaller\"/>\n"
              "    <film type=\"hdrfilm\"><integer name=\"width\" value=\"100\"/>"
              "<integer name=\"height\" value=\"50\"/></film></sensor>\n"
              "  <emitter type=\"constant\"><spectrum name=\"radiance\" value=\"400:2, 700:2\"/></emitter>\n"
              "</scene>\n");
    Scene s = loadScene(xml);
    EXPECT_EQ(s.numTriangles(), 4u);
    ASSERT_EQ(s.spheres.size(), 2u);
    EXPECT_TRUE(near3(s.spheres[0].center, Vec3(-5.f, 0.f, 0.f)));
    EXPECT_TRUE(near3(s.spheres[1].center, Vec3(5.f, 0.f, 0.f)));
    ASSERT_EQ(s.instances.size(), 2u);
    EXPECT_EQ(s.instances[0].mesh, s.instances[1].mesh);  // one PLY mesh, placed twice
    const Mesh& m = s.meshes[s.instances[0].mesh];
    ASSERT_EQ(m.uvs.size(), 4u);
    EXPECT_FLOAT_EQ(m.uvs[3].y, 0.75f);  // Mitsuba's v points down the image, raylab's up
    EXPECT_TRUE(near3(m.normals[0], Vec3(0.f, 0.f, 1.f)));
    EXPECT_NEAR(s.camera.tanHalfFovY(), tanf(20.f * kPi / 180.f), 1e-6f);
    ASSERT_EQ(s.allLights().size(), 1u);
    EXPECT_TRUE(near3(s.allLights()[0].radiance, Vec3(2.f)));
}

// ---------------------------------------------------------------- dispatcher

TEST_F(LoaderTest, DefaultCameraAndLights) {
    std::string obj = write("box.OBJ", "v -1 -1 -1\nv 1 -1 -1\nv 1 1 1\nv -1 1 1\nf 1 2 3 4\n");
    LoadOptions opt;
    opt.envRadiance = Vec3(0.5f);
    opt.sun = std::make_pair(Vec3(0.f, -2.f, 0.f), Vec3(3.f));
    bool hookRan = false;
    opt.beforeFinalize = [&](Scene& s) { hookRan = !s.finalized() && s.lights.size() == 2 && hasEmitters(s); };
    Scene s = loadScene(obj, opt);
    EXPECT_TRUE(hookRan);
    EXPECT_FALSE(s.hasCamera);
    EXPECT_TRUE(near3(s.camera.forward, Vec3(0.f, 0.f, -1.f)));
    EXPECT_GT(s.camera.position.z, 1.f);
    for (float x : {-1.f, 1.f})
        for (float y : {-1.f, 1.f}) {
            Vec2 r;
            EXPECT_TRUE(s.camera.rasterize(Vec3(x * 0.99f, y * 0.99f, 1.f), r));
        }
    EXPECT_EQ(countLights(s, LightType::Constant), 1u);
    ASSERT_EQ(countLights(s, LightType::Directional), 1u);
    for (const Light& l : s.allLights())
        if (l.type == LightType::Directional) {
            EXPECT_TRUE(near3(l.direction, Vec3(0.f, -1.f, 0.f)));
        }
    EXPECT_TRUE(s.finalized());
    Scene unlit;
    loadObj(obj, unlit);
    EXPECT_FALSE(hasEmitters(unlit));
    EXPECT_TRUE(hasEmitters(loadScene("smallvcm:1")));
}

}  // namespace
