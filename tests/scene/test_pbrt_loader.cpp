// The pbrt-v4 loader on small files written by the tests (each directive, the camera's handedness, instances,
// named materials, includes, errors with file:line:column), and on the hand conversion of a shared scene
// (scenes/pbrt/bitterli-cornell-box.pbrt) compared exactly with the scene loaded from its Mitsuba original.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../common/scene_messages.h"
#include "../common/temp_dir_test.h"
#include "core/image.h"
#include "core/log.h"
#include "scene/pbrt_loader.h"
#include "scene/scene_loader.h"

using namespace rl;

namespace {

size_t count(const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
}

bool near3(Vec3 a, Vec3 b, float eps = 1e-5f) { return length(a - b) <= eps; }

const char* const kTriangle = R"(Shape "trianglemesh" "point3 P" [ 0 0 0  1 0 0  0 1 0 ] "integer indices" [ 0 1 2 ])";

class PbrtLoaderTest : public TempDirTest {
 protected:
    void SetUp() override {
        TempDirTest::SetUp();
        warningsQuiet() = true;
    }
    void TearDown() override {
        warningsQuiet() = false;
        TempDirTest::TearDown();
    }
    std::string write(const std::string& name, const std::string& text) {
        std::filesystem::create_directories((dir / name).parent_path());
        std::ofstream(file(name), std::ios::binary) << text;
        return file(name);
    }
    // A world block after a camera looking down +z from the origin.
    Scene world(const std::string& body, const std::string& name = "s.pbrt") {
        return loadScene(write(name, "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\"\nWorldBegin\n" + body));
    }
    std::string worldError(const std::string& body, const std::string& name = "e.pbrt") {
        return errorOf([&] { world(body, name); });
    }
};

// ---------------------------------------------------------------- camera

// pbrt's camera space is left-handed (+x right, +y up, +z forward): with LookAt along +z and up +y, world +x
// is on the image's right. Along -z the same LookAt puts world +x on the LEFT, as pbrt renders it.
TEST_F(PbrtLoaderTest, PbrtCameraHandednessAsPbrt) {
    Scene s = loadScene(write("c.pbrt", R"(LookAt 0 0 0  0 0 1  0 1 0
Camera "perspective" "float fov" [ 60 ]
Film "rgb" "integer xresolution" [ 64 ] "integer yresolution" [ 32 ]
WorldBegin
)"));
    ASSERT_TRUE(s.hasCamera);
    EXPECT_EQ(s.camera.width, 64);
    EXPECT_EQ(s.camera.height, 32);
    Vec2 r;
    ASSERT_TRUE(s.camera.rasterize(Vec3(1.f, 0.f, 5.f), r));
    EXPECT_GT(r.x, 32.f);  // right half
    ASSERT_TRUE(s.camera.rasterize(Vec3(0.f, 1.f, 5.f), r));
    EXPECT_LT(r.y, 16.f);  // top half
    // fov is the shorter (vertical) axis' angle.
    EXPECT_NEAR(s.camera.tanHalfFovY(), std::tan(30.f * kPi / 180.f), 1e-5f);
    EXPECT_NEAR(s.camera.tanHalfFovX, 2.f * std::tan(30.f * kPi / 180.f), 1e-5f);

    Scene mirrored = loadScene(write("m.pbrt", "LookAt 0 0 0  0 0 -1  0 1 0\nCamera \"perspective\"\nWorldBegin\n"));
    ASSERT_TRUE(mirrored.camera.rasterize(Vec3(1.f, 0.f, -5.f), r));
    EXPECT_LT(r.x, mirrored.camera.width / 2.f);  // pbrt's LookAt mirrors a right-handed world
    Scene fixed =
        loadScene(write("f.pbrt", "Scale -1 1 1\nLookAt 0 0 0  0 0 -1  0 1 0\nCamera \"perspective\"\nWorldBegin\n"));
    ASSERT_TRUE(fixed.camera.rasterize(Vec3(1.f, 0.f, -5.f), r));
    EXPECT_GT(r.x, fixed.camera.width / 2.f);  // the exporters' Scale -1 1 1 undoes it
    ASSERT_TRUE(fixed.camera.rasterize(Vec3(0.f, 1.f, -5.f), r));
    EXPECT_LT(r.y, fixed.camera.height / 2.f);

    // A simple screen window: [-0.5, 0.5]^2 halves the tangent.
    Scene win = loadScene(write("w.pbrt",
                                "Camera \"perspective\" \"float fov\" 90 \"float screenwindow\" [-.5 .5 -.5 .5]\n"
                                "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n"
                                "WorldBegin\n"));
    EXPECT_NEAR(win.camera.tanHalfFovX, 0.5f, 1e-6f);
    EXPECT_NEAR(win.camera.forward.z, 1.f, 1e-6f);  // identity camera: +z forward
    // No Camera: raylab frames the scene, at pbrt's default film size.
    Scene none = loadScene(write("n.pbrt", std::string("WorldBegin\n") + kTriangle + "\n"));
    EXPECT_FALSE(none.hasCamera);
    EXPECT_EQ(none.camera.width, 1280);
    EXPECT_EQ(none.camera.height, 720);
}

// ---------------------------------------------------------------- transforms

TEST_F(PbrtLoaderTest, PbrtTransformsCompose) {
    Scene s = world(std::string(R"(AttributeBegin
  Translate 1 2 3
  Scale 2 2 2
)") + kTriangle + R"(
AttributeEnd
AttributeBegin
  Rotate 90 0 0 1
)" + kTriangle + R"(
AttributeEnd
AttributeBegin
  Transform [ 1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1 ]
  CoordinateSystem "moved"
  Identity
  ConcatTransform [ 1 0 0 0  0 1 0 0  0 0 1 0  1 0 0 1 ]
  CoordSysTransform "moved"
)" + kTriangle + R"(
AttributeEnd
AttributeBegin
  LookAt 0 0 0  0 0 1  0 1 0
  CoordSysTransform "camera"
)" + kTriangle + R"(
AttributeEnd
)");
    ASSERT_EQ(s.flatPositions_.size(), 12u);
    EXPECT_TRUE(near3(s.flatPositions_[0], Vec3(1, 2, 3)));
    EXPECT_TRUE(near3(s.flatPositions_[1], Vec3(3, 2, 3)));
    EXPECT_TRUE(near3(s.flatPositions_[2], Vec3(1, 4, 3)));
    EXPECT_TRUE(near3(s.flatPositions_[4], Vec3(0, 1, 0)));   // x rotated onto y
    EXPECT_TRUE(near3(s.flatPositions_[5], Vec3(-1, 0, 0)));  // y onto -x
    EXPECT_TRUE(near3(s.flatPositions_[7], Vec3(6, 6, 7)));   // the named system, not the later ConcatTransform
    EXPECT_TRUE(near3(s.flatPositions_[10], Vec3(1, 0, 0)));  // camera space = world here
}

// ---------------------------------------------------------------- shapes

TEST_F(PbrtLoaderTest, PbrtShapesTriangleBilinearSpherePly) {
    write("quad.ply",
          "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
          "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
    Scene s = world(R"(
Shape "trianglemesh" "point3 P" [ 0 0 0  1 0 0  1 1 0  0 1 0 ] "integer indices" [ 0 1 2  0 2 3 ]
    "normal N" [ 0 0 1  0 0 1  0 0 1  0 0 1 ] "point2 uv" [ 0 0  1 0  1 1  0 1 ]
Shape "bilinearmesh" "point3 P" [ 0 0 1  1 0 1  0 1 1  1 1 1 ]
AttributeBegin
  Translate 0 0 5
  Scale 2 2 2
  Shape "sphere" "float radius" 0.5
AttributeEnd
Shape "plymesh" "string filename" "quad.ply"
)");
    EXPECT_EQ(s.numTriangles(), 6u);
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_TRUE(near3(s.spheres[0].center, Vec3(0, 0, 5)));
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 1.f);
    ASSERT_EQ(s.meshes.size(), 3u);
    EXPECT_EQ(s.meshes[0].normals.size(), 4u);
    EXPECT_EQ(s.meshes[0].uvs.size(), 4u);
    // The bilinear patch p00 p10 p01 p11 as (p00, p10, p11), (p00, p11, p01) with pbrt's (u, v) per corner.
    const Mesh& b = s.meshes[1];
    ASSERT_EQ(b.indices.size(), 6u);
    EXPECT_TRUE(near3(b.positions[b.indices[2]], Vec3(1, 1, 1)));
    EXPECT_TRUE(near3(b.positions[b.indices[5]], Vec3(0, 1, 1)));
    EXPECT_FLOAT_EQ(b.uvs[b.indices[2]].x, 1.f);
    EXPECT_FLOAT_EQ(b.uvs[b.indices[2]].y, 1.f);
    EXPECT_GT(cross(b.positions[b.indices[1]] - b.positions[b.indices[0]],
                    b.positions[b.indices[2]] - b.positions[b.indices[0]])
                  .z,
              0.f);  // front side = cross(dp/du, dp/dv) = +z
    EXPECT_EQ(s.meshes[2].name, "quad");

    // A disk is tessellated; as an area light it emits along +z (its front), and its area is about pi r^2.
    Scene d = world(
        "AttributeBegin\nTranslate 0 0 2\nAreaLightSource \"diffuse\"\n"
        "Shape \"disk\" \"float radius\" 2 \"float innerradius\" 1\nAttributeEnd\n");
    double area = 0;
    for (const Light& l : d.allLights()) {
        area += l.area;
        EXPECT_TRUE(near3(l.normal, Vec3(0, 0, 1))) << l.normal.x << " " << l.normal.y << " " << l.normal.z;
        EXPECT_FLOAT_EQ(l.p0.z, 2.f);
    }
    EXPECT_EQ(d.allLights().size(), 128u);
    EXPECT_NEAR(area, kPi * (4.f - 1.f), 0.01 * kPi * 3.f);
}

// pbrt's front side: the winding, reversed by ReverseOrientation and by a mirroring transform; with normals,
// the side of N. raylab's triangle lights emit on their front side, so the light's normal shows it.
TEST_F(PbrtLoaderTest, PbrtAreaLightsFaceAsPbrt) {
    auto lightNormal = [&](const std::string& prefix, const std::string& shape) {
        Scene s = world("AttributeBegin\n" + prefix + "\nAreaLightSource \"diffuse\" \"rgb L\" [ 2 3 4 ]\n" + shape +
                        "\nAttributeEnd\n");
        EXPECT_EQ(s.allLights().size(), 1u);
        EXPECT_TRUE(near3(s.allLights()[0].radiance, Vec3(2, 3, 4)));
        return s.allLights()[0].normal;
    };
    const std::string withN = R"(Shape "trianglemesh" "point3 P" [ 0 0 0  1 0 0  0 1 0 ] "integer indices" [ 0 1 2 ]
        "normal N" [ 0 0 -1  0 0 -1  0 0 -1 ])";
    EXPECT_TRUE(near3(lightNormal("", kTriangle), Vec3(0, 0, 1)));
    EXPECT_TRUE(near3(lightNormal("ReverseOrientation", kTriangle), Vec3(0, 0, -1)));
    EXPECT_TRUE(near3(lightNormal("Scale 1 1 -1", kTriangle), Vec3(0, 0, -1)));  // mirrored: object side kept
    EXPECT_TRUE(near3(lightNormal("ReverseOrientation Scale 1 1 -1", kTriangle), Vec3(0, 0, 1)));
    EXPECT_TRUE(near3(lightNormal("", withN), Vec3(0, 0, -1)));  // N decides
    EXPECT_TRUE(near3(lightNormal("ReverseOrientation", withN), Vec3(0, 0, 1)));

    // scale and power: power = L pi area (one-sided), area 0.5.
    Scene p =
        world(std::string("AreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ] \"float scale\" 3 \"float power\" 10\n") +
              kTriangle);
    EXPECT_NEAR(p.allLights()[0].radiance.x, 3.f * 10.f / (kPi * 0.5f), 1e-4f);
    Scene sp = world("AreaLightSource \"diffuse\" \"blackbody L\" 6500\nShape \"sphere\"\n");
    ASSERT_EQ(sp.allLights().size(), 1u);
    EXPECT_EQ(sp.allLights()[0].type, LightType::Sphere);
    std::string err =
        stderrOf([&] { world(std::string("AreaLightSource \"diffuse\" \"bool twosided\" true\n") + kTriangle); });
    EXPECT_NE(err.find("front side only"), std::string::npos) << err;
}

// ---------------------------------------------------------------- materials and textures

TEST_F(PbrtLoaderTest, PbrtMaterialsMapWithOneWarningPerKind) {
    Image tex(2, 2);
    for (float& v : tex.rgb) v = 0.25f;
    saveImage(tex, file("tex.png"));
    std::string body = R"(
Texture "checks" "spectrum" "imagemap" "string filename" "tex.png" "float scale" 0.5
MakeNamedMaterial "later" "string type" "dielectric" "float eta" 1.33
Material "diffuse" "texture reflectance" "checks"
)" + std::string(kTriangle) +
                       R"(
Material "conductor"
)" + kTriangle + R"(
Material "conductor" "float roughness" 0.01 "spectrum eta" "metal-Au-eta" "spectrum k" "metal-Au-k"
)" + kTriangle + R"(
Material "conductor" "rgb reflectance" [ 0.5 0.5 0.5 ] "float roughness" 0.04 "bool remaproughness" false
)" + kTriangle + R"(
Material "coateddiffuse" "rgb reflectance" [ 0.2 0.3 0.4 ] "float roughness" 0.09
)" + kTriangle + R"(
Material "coateddiffuse"
)" + kTriangle + R"(
Material "diffusetransmission" "rgb reflectance" [ 0.1 0.2 0.3 ]
)" + kTriangle + R"(
Material "dielectric" "spectrum eta" "glass-BK7"
)" + kTriangle + R"(
NamedMaterial "later"
)" + kTriangle + R"(
Material "interface"
)" + kTriangle + R"(
Material "hair"
)" + kTriangle + "\n";
    Scene s;
    std::string err = stderrOf([&] { s = world(body, "mats.pbrt"); });
    EXPECT_EQ(count(err, "rendered as raylab's plastic"), 1u) << err;  // one per kind, with file:line:col
    EXPECT_NE(err.find("mats.pbrt:15:1: Material \"coateddiffuse\""), std::string::npos) << err;
    EXPECT_NE(err.find("no diffuse transmission"), std::string::npos) << err;
    EXPECT_NE(err.find("\"interface\""), std::string::npos) << err;
    EXPECT_NE(err.find("unsupported material"), std::string::npos) << err;
    ASSERT_EQ(s.numTriangles(), 10u);  // the interface shape is skipped
    auto mat = [&](uint32_t t) { return s.materials[s.flatTriangleMaterial_[t]]; };
    EXPECT_EQ(mat(0).type, BsdfType::Diffuse);
    EXPECT_GE(mat(0).diffuseTexture, 0);
    EXPECT_FLOAT_EQ(mat(0).diffuse.x, 0.5f);
    EXPECT_EQ(mat(1).type, BsdfType::Mirror);  // smooth, pbrt's default metal-Cu
    EXPECT_EQ(mat(1).conductorFresnel, 1u);
    EXPECT_NEAR(mat(1).condK.x, 3.9129485f, 1e-5f);
    EXPECT_EQ(mat(2).type, BsdfType::RoughConductor);
    EXPECT_NEAR(mat(2).alphaU, 0.1f, 1e-6f);  // remapped: sqrt(0.01)
    EXPECT_NEAR(mat(2).condEta.z, 1.4424786f, 1e-5f);
    EXPECT_NEAR(mat(3).alphaU, 0.04f, 1e-6f);
    EXPECT_NEAR(mat(3).condK.x, 2.f, 1e-5f);  // 2 sqrt(0.5) / sqrt(0.5)
    EXPECT_FLOAT_EQ(mat(3).condEta.x, 1.f);
    EXPECT_EQ(mat(4).type, BsdfType::Plastic);
    EXPECT_NEAR(mat(4).alphaU, 0.3f, 1e-6f);
    EXPECT_FLOAT_EQ(mat(4).eta, 1.5f);
    EXPECT_FLOAT_EQ(mat(5).alphaU, 0.f);  // smooth coat
    EXPECT_FLOAT_EQ(mat(5).diffuse.y, 0.5f);
    EXPECT_EQ(mat(6).type, BsdfType::Diffuse);
    EXPECT_FLOAT_EQ(mat(6).diffuse.z, 0.3f);
    EXPECT_EQ(mat(7).type, BsdfType::Dielectric);
    EXPECT_FLOAT_EQ(mat(7).eta, 1.5168f);
    EXPECT_FLOAT_EQ(mat(8).eta, 1.33f);  // named material defined before, used by name
    EXPECT_FLOAT_EQ(mat(9).diffuse.x, 0.5f);
    for (const Material& m : s.materials) EXPECT_EQ(m.twoSided, 1u);
    // A NamedMaterial may precede its definition (pbrt-v4 resolves names after parsing).
    Scene fwd = world(std::string("NamedMaterial \"m\"\n") + kTriangle +
                      "\nMakeNamedMaterial \"m\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 0.1 0.2 0.3 ]\n");
    EXPECT_FLOAT_EQ(fwd.materials[fwd.flatTriangleMaterial_[0]].diffuse.y, 0.2f);
    std::string msg = worldError(std::string("NamedMaterial \"nope\"\n") + kTriangle + "\n", "undef.pbrt");
    EXPECT_NE(msg.find("undef.pbrt:4:1: NamedMaterial \"nope\" is not defined"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- includes and instances

TEST_F(PbrtLoaderTest, PbrtIncludesRelativeToTheIncludingFile) {
    write("parts/a.pbrt", "Include \"b.pbrt\"\n");  // parts/b.pbrt, next to a.pbrt
    write("parts/b.pbrt", std::string("Translate 0 0 1\n") + kTriangle + "\n");
    Scene s = world("Import \"parts/a.pbrt\"\n" + std::string(kTriangle) + "\n");
    ASSERT_EQ(s.numTriangles(), 2u);
    EXPECT_FLOAT_EQ(s.flatPositions_[3].z, 1.f);  // the include shares the graphics state
    EXPECT_FLOAT_EQ(s.flatPositions_[0].z, 1.f);

    write("loop/x.pbrt", "Include \"y.pbrt\"\n");
    write("loop/y.pbrt", "\n  Include \"x.pbrt\"\n");
    std::string msg = worldError("Include \"loop/x.pbrt\"\n");
    EXPECT_NE(msg.find("y.pbrt:2:3: include cycle"), std::string::npos) << msg;
    msg = worldError("Include \"missing.pbrt\"\n", "inc.pbrt");
    EXPECT_NE(msg.find("inc.pbrt:4:1: cannot find included file 'missing.pbrt'"), std::string::npos) << msg;
}

TEST_F(PbrtLoaderTest, PbrtObjectInstancesShareMeshes) {
    Scene s = world(std::string("ObjectBegin \"tri\"\n") + kTriangle + R"(
  Shape "sphere" "float radius" 0.25
ObjectEnd
AttributeBegin Translate 10 0 0 ObjectInstance "tri" AttributeEnd
AttributeBegin Translate 20 0 0 ObjectInstance "tri" AttributeEnd
ObjectInstance "tri"
)");
    EXPECT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.instances.size(), 3u);
    EXPECT_EQ(s.numTriangles(), 3u);
    ASSERT_EQ(s.spheres.size(), 3u);
    EXPECT_FLOAT_EQ(s.spheres[1].center.x, 20.f);
    EXPECT_FLOAT_EQ(s.instances[0].toWorld.m[0][3], 10.f);
    std::string msg = worldError("AttributeBegin\n  ObjectInstance \"ghost\"\nAttributeEnd\n", "ghost.pbrt");
    EXPECT_NE(msg.find("ghost.pbrt:5:3: ObjectInstance of undefined object \"ghost\""), std::string::npos) << msg;
    msg = worldError("ObjectBegin \"a\"\nObjectBegin \"b\"\n");
    EXPECT_NE(msg.find(":5:1: ObjectBegin inside ObjectBegin"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- lights

TEST_F(PbrtLoaderTest, PbrtLightSources) {
    Scene s = world(R"(
LightSource "point" "point3 from" [ 1 2 3 ] "rgb I" [ 1 2 3 ] "float scale" 2
AttributeBegin
  Translate 0 0 10
  LightSource "spot" "point3 from" [ 0 0 0 ] "point3 to" [ 0 -1 0 ] "float coneangle" 40 "float conedeltaangle" 10
    "float power" 5
AttributeEnd
AttributeBegin
  Rotate 90 1 0 0
  LightSource "distant" "point3 from" [ 0 0 0 ] "point3 to" [ 0 0 1 ] "blackbody L" 2000 "float scale" 3
AttributeEnd
LightSource "infinite" "rgb L" [ 0.1 0.2 0.3 ] "float scale" 2
)");
    const std::vector<Light>& L = s.lights;
    ASSERT_EQ(L.size(), 4u);
    EXPECT_EQ(L[0].type, LightType::Point);
    EXPECT_TRUE(near3(L[0].position, Vec3(1, 2, 3)));
    EXPECT_TRUE(near3(L[0].radiance, Vec3(2, 4, 6)));
    EXPECT_EQ(L[1].type, LightType::Spot);
    EXPECT_TRUE(near3(L[1].position, Vec3(0, 0, 10)));
    EXPECT_TRUE(near3(L[1].direction, Vec3(0, -1, 0)));
    EXPECT_NEAR(L[1].cosCutoff, std::cos(40.f * kPi / 180.f), 1e-6f);
    EXPECT_NEAR(L[1].cosFalloffStart, std::cos(30.f * kPi / 180.f), 1e-6f);
    const float cs = std::cos(30.f * kPi / 180.f), ce = std::cos(40.f * kPi / 180.f);
    EXPECT_NEAR(L[1].radiance.x, 5.f / (2.f * kPi * ((1.f - cs) + (cs - ce) / 2.f)), 1e-4f);
    EXPECT_EQ(L[2].type, LightType::Directional);
    EXPECT_TRUE(near3(L[2].direction, Vec3(0, -1, 0)));  // +z rotated about x by 90 degrees
    EXPECT_NEAR(luminance(L[2].radiance), 3.f, 0.05f);   // a blackbody of 1 nit, scaled
    EXPECT_GT(L[2].radiance.x, L[2].radiance.y);         // 2000 K is orange
    EXPECT_GT(L[2].radiance.y, L[2].radiance.z);
    EXPECT_EQ(L[3].type, LightType::Constant);
    EXPECT_TRUE(near3(L[3].radiance, Vec3(0.2f, 0.4f, 0.6f)));
    // 6504 K (D65's temperature) is close to sRGB white.
    Scene w = world("LightSource \"distant\" \"blackbody L\" 6504\n");
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(w.lights[0].radiance[c], 1.f, 0.08f) << c;
}

// An equal-area (octahedral) map resampled to raylab's lat-long map: its centre (pbrt light space +z) is red,
// the rest blue; the light's transform turns the map.
TEST_F(PbrtLoaderTest, PbrtImageInfiniteLightIsResampled) {
    Image eq(4, 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            bool centre = x >= 1 && x <= 2 && y >= 1 && y <= 2;
            float* p = eq.pixel(x, y);
            p[0] = centre ? 1.f : 0.f, p[2] = centre ? 0.f : 1.f;
        }
    saveImage(eq, file("sky.pfm"));
    auto texel = [](const Scene& s, float u, float v) {
        const Texture& t = s.textures[size_t(s.lights[0].envTexture)];
        size_t x = std::min(size_t(u * float(t.width)), size_t(t.width - 1));
        size_t y = std::min(size_t(v * float(t.height)), size_t(t.height - 1));
        return Vec3(t.rgb[(y * t.width + x) * 3], t.rgb[(y * t.width + x) * 3 + 1], t.rgb[(y * t.width + x) * 3 + 2]);
    };
    Scene s = world("LightSource \"infinite\" \"string filename\" \"sky.pfm\" \"float scale\" 2\n");
    ASSERT_EQ(s.lights[0].type, LightType::EnvMap);
    EXPECT_TRUE(near3(s.lights[0].radiance, Vec3(2.f)));
    // raylab's map: u = atan2(x, -z) / 2 pi, v = acos(y) / pi. World +z is (0.5, 0.5), -z (0, 0.5).
    EXPECT_TRUE(near3(texel(s, 0.5f, 0.5f), Vec3(1, 0, 0)));
    EXPECT_TRUE(near3(texel(s, 0.01f, 0.5f), Vec3(0, 0, 1)));
    Scene r = world(
        "AttributeBegin Rotate 90 1 0 0\nLightSource \"infinite\" \"string filename\" \"sky.pfm\"\nAttributeEnd\n");
    EXPECT_TRUE(near3(texel(r, 0.5f, 0.999f), Vec3(1, 0, 0)));  // light +z is world -y: the bottom row
    EXPECT_TRUE(near3(texel(r, 0.5f, 0.5f), Vec3(0, 0, 1)));
    saveImage(Image(4, 2), file("wide.pfm"));
    std::string msg = worldError("LightSource \"infinite\" \"string filename\" \"wide.pfm\"\n");
    EXPECT_NE(msg.find("square (equal-area octahedral)"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- options and warnings

TEST_F(PbrtLoaderTest, PbrtOptionsWarnAndMaxDepth) {
    Scene s;
    std::string err = stderrOf([&] {
        s = loadScene(write("o.pbrt", R"(Sampler "halton" "integer pixelsamples" 16
Integrator "volpath" "integer maxdepth" [ 7 ]
PixelFilter "gaussian"
Camera "perspective" "float fov" 45 "float lensradius" 0.1 "float focaldistance" 3
WorldBegin
Attribute "shape" "float radius" 2
Shape "sphere" "float radius" 1 "float bogus" 3
Shape "cylinder"
)"));
    });
    EXPECT_EQ(s.maxDepth, 8);  // 7 bounces = 8 segments
    EXPECT_NE(err.find("o.pbrt:1:1: Sampler \"halton\" ignored"), std::string::npos) << err;
    EXPECT_NE(err.find("no depth of field"), std::string::npos) << err;
    EXPECT_NE(err.find("o.pbrt:6:1: Attribute \"shape\""), std::string::npos) << err;
    EXPECT_NE(err.find("o.pbrt:7:33: Shape \"sphere\": parameter 'float bogus' is not used"), std::string::npos) << err;
    EXPECT_NE(err.find("unsupported shape \"cylinder\" skipped"), std::string::npos) << err;
}

// TransformBegin / TransformEnd restore the CTM; transforms under ActiveTransform EndTime are ignored (no motion
// blur); Option, MediumInterface, WorldEnd are skipped; 8-bit textures may be declared linear.
TEST_F(PbrtLoaderTest, PbrtDeprecatedAndIgnoredDirectives) {
    Image tex(1, 1);
    tex.rgb = {0.5f, 0.5f, 0.5f};
    saveImage(tex, file("grey.png"));
    Scene s = loadScene(write("d.pbrt", std::string(R"(Option "bool disablepixeljitter" true
Option "string rendercoordsys" [ "world" ]
Camera "perspective"
WorldBegin
MakeNamedMedium "fog" "string type" "homogeneous"
MediumInterface "" "fog"
TransformBegin
  Translate 5 0 0
TransformEnd
ActiveTransform EndTime
Translate 0 7 0
ActiveTransform All
Texture "lin" "spectrum" "imagemap" "string filename" "grey.png" "string encoding" "linear"
Material "diffuse" "texture reflectance" "lin"
)") + kTriangle + "\nWorldEnd\n"));
    ASSERT_EQ(s.flatPositions_.size(), 3u);
    EXPECT_TRUE(near3(s.flatPositions_[1], Vec3(1, 0, 0)));  // neither the popped nor the end-time translation
    const Texture& t = s.textures.at(0);
    // The file holds 0.5 sRGB-encoded (byte 188): "linear" takes the byte value, not its decoding 0.5.
    EXPECT_NEAR(t.rgb[0], 188.f / 255.f, 1e-3f);
    std::string msg = worldError(
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n"
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n",
        "redef.pbrt");
    EXPECT_NE(msg.find("redef.pbrt:5:1: named material \"a\" redefined (first at"), std::string::npos) << msg;
    msg = worldError("TransformEnd\n");
    EXPECT_NE(msg.find(":4:1: TransformEnd without TransformBegin"), std::string::npos) << msg;
    msg = worldError("Translate 0 1x 0\n");
    EXPECT_NE(msg.find(":4:13: Translate: malformed number '1x'"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- errors

TEST_F(PbrtLoaderTest, PbrtErrorsNameFileLineColumn) {
    struct Case {
        std::string text, expected;
    };
    const std::string head = "Camera \"perspective\"\nWorldBegin\n";  // the body starts on line 3
    const Case cases[] = {
        {head + "Shape \"sphere\" \"float radius\" [ 1 ]\nShape \"tri", "bad.pbrt:4:7: unterminated string"},
        {head + "Shape \"sph\nere\"", "bad.pbrt:3:7: unterminated string (end of line"},
        {head + "Sphere \"x\"", "bad.pbrt:3:1: unknown directive 'Sphere'"},
        {head + "Shape \"sphere\" \"integer radius\" 2",
         "bad.pbrt:3:16: parameter 'radius' must be of type float, got 'integer'"},
        {head + "Shape \"sphere\" \"float radius\" [ 1 2 ]", "bad.pbrt:3:16: 'float radius' needs 1 value(s), got 2"},
        {head + "LightSource \"point\" \"rgb I\" [ 1 2 ]", "bad.pbrt:3:21: 'rgb I' needs 3 values, got 2"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"integer indices\" [ 0 1 3 ]",
         "bad.pbrt:3:55: trianglemesh: indices[2] = 3 is out of range (P has 3 points)"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"integer indices\" [ 0 1 99999999999 ]",
         "bad.pbrt:3:79: 'integer indices' expects integers, got '99999999999'"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [ 0 0 nan 1 0 0 0 1 0 ]",
         "bad.pbrt:3:39: 'point3 P' expects numbers, got 'nan'"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [ 0 0 1e999 1 0 0 0 1 0 ]",
         "bad.pbrt:3:39: '1e999' in 'point3 P' is not a finite"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0", "bad.pbrt:3:33: unterminated '[' of 'point3 P'"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 ]",
         "bad.pbrt:3:22: 'point3 P' needs a multiple of 3"},
        {head + "Shape \"plymesh\" \"string filename\" \"nowhere.ply\"",
         "bad.pbrt:3:1: cannot find PLY file 'nowhere.ply'"},
        {head + "Shape \"sphere\" \"float zmax\" 0.5", "bad.pbrt:3:1: partial spheres"},
        {head + "Scale 1 2 1\nShape \"sphere\"", "bad.pbrt:4:1: sphere: the transform must be a uniform scale"},
        {head + "Scale 1 0 1\nShape \"sphere\"", "bad.pbrt:4:1: Shape \"sphere\": the current transform is singular"},
        {head + "Translate 1 x 2", "bad.pbrt:3:13: Translate expects 3 numbers, got 'x'"},
        {head + "Rotate 30 0 0 0", "bad.pbrt:3:1: Rotate axis is zero"},
        {head + "AttributeEnd", "bad.pbrt:3:1: AttributeEnd without AttributeBegin"},
        {head + "Camera \"perspective\"", "bad.pbrt:3:1: Camera is not allowed after WorldBegin"},
        {"Shape \"sphere\"", "bad.pbrt:1:1: Shape is only allowed after WorldBegin"},
        {head + "Material \"diffuse\" \"spectrum reflectance\" [ 400 0.5 700 0.8 ]\nShape \"sphere\"",
         "bad.pbrt:3:20: 'spectrum reflectance': raylab renders in RGB and takes only constant spectra"},
        {head + "Material \"diffuse\" \"blackbody reflectance\" 3000\nShape \"sphere\"",
         "bad.pbrt:3:20: 'blackbody reflectance': a blackbody is an emission spectrum"},
        {head + "Material \"diffuse\" \"rgb reflectance\" [ -1 0 0 ]\nShape \"sphere\"",
         "bad.pbrt:3:1: Material \"diffuse\": diffuse reflectance (-1.000000, 0.000000, 0.000000) must be finite and "
         ">= 0"},
        {head + "Material \"conductor\" \"spectrum eta\" \"metal-CuZn-eta\"\nShape \"sphere\"",
         "bad.pbrt:3:22: 'spectrum eta': named spectrum \"metal-CuZn-eta\" is not tabulated"},
        {head + "Material \"diffuse\" \"texture reflectance\" \"none\"\nShape \"sphere\"",
         "bad.pbrt:3:20: Material \"diffuse\": \"none\" is not a defined spectrum texture"},
        {head + "LightSource \"spot\" \"float coneangle\" 200",
         "bad.pbrt:3:1: LightSource \"spot\": coneangle must be in (0, 180]"},
        {head + "\"float x\" 1", "bad.pbrt:3:1: expected a directive (such as Shape or WorldBegin), got \"float x\""},
        {head + "Shape \"sphere\" \"flot radius\" 1", "bad.pbrt:3:16: unknown parameter type 'flot'"},
        {head + "Shape \"sphere\" \"radius\" 1", "bad.pbrt:3:16: expected a parameter declaration \"type name\""},
        {"Camera \"orthographic\"\nWorldBegin", "bad.pbrt:1:1: camera \"orthographic\" is not supported"},
        {"Camera \"perspective\" \"float screenwindow\" [ 0 1 -1 1 ]\nWorldBegin", "only a screen window centred"},
        {"Film \"rgb\" \"integer xresolution\" 0\n", "bad.pbrt:1:1: film 0 x 720: each side must be in [1, 65536]"},
        {"Transform [ 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 2 ]", "bad.pbrt:1:1: Transform: projective matrices"},
        {head + "Shape", "bad.pbrt:3:6: Shape expects a quoted shape type, got end of file"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.text);
        std::string msg = errorOf([&] { loadScene(write("bad.pbrt", c.text)); });
        EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
    }
    // Truncated at every byte: an error or a scene, never a crash.
    const std::string full = head +
                             "Texture \"t\" \"spectrum\" \"constant\" \"rgb value\" [ .5 .5 .5 ]\n"
                             "AttributeBegin AreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ]\n" +
                             kTriangle +
                             "\nAttributeEnd\nObjectBegin \"o\" Shape \"sphere\" ObjectEnd ObjectInstance \"o\"\n";
    for (size_t n = 0; n < full.size(); n += 3) {
        try {
            loadScene(write("cut.pbrt", full.substr(0, n)));
        } catch (const SceneError&) {
        }
    }
}

// ---------------------------------------------------------------- a shared scene converted by hand

// scenes/pbrt/bitterli-cornell-box.pbrt against ../shared/scenes/bitterli-cornell-box/scene.xml: the same
// camera, triangles (positions, uvs, winding), materials per triangle, lights and path depth.
TEST(PbrtSharedScene, BitterliCornellBoxEqualsMitsubaOriginal) {
    warningsQuiet() = true;
    Scene x = loadScene(std::string(RAYLAB_SHARED_SCENES) + "/bitterli-cornell-box/scene.xml");
    Scene p = loadScene(std::string(RAYLAB_PROJECT_DIR) + "/scenes/pbrt/bitterli-cornell-box.pbrt");
    warningsQuiet() = false;
    EXPECT_EQ(p.maxDepth, x.maxDepth);
    ASSERT_TRUE(p.hasCamera);
    EXPECT_EQ(p.camera.width, x.camera.width);
    EXPECT_EQ(p.camera.height, x.camera.height);
    EXPECT_TRUE(near3(p.camera.position, x.camera.position, 1e-6f));
    EXPECT_TRUE(near3(p.camera.forward, x.camera.forward, 1e-6f));
    EXPECT_TRUE(near3(p.camera.right, x.camera.right, 1e-6f));
    EXPECT_TRUE(near3(p.camera.up, x.camera.up, 1e-6f));
    EXPECT_NEAR(p.camera.tanHalfFovX, x.camera.tanHalfFovX, 1e-7f);
    ASSERT_EQ(p.numTriangles(), x.numTriangles());
    ASSERT_EQ(p.flatIndices_.size(), x.flatIndices_.size());
    for (size_t i = 0; i < p.flatIndices_.size(); ++i) {
        EXPECT_EQ(p.flatPositions_[p.flatIndices_[i]].x, x.flatPositions_[x.flatIndices_[i]].x) << i;
        EXPECT_EQ(p.flatPositions_[p.flatIndices_[i]].y, x.flatPositions_[x.flatIndices_[i]].y) << i;
        EXPECT_EQ(p.flatPositions_[p.flatIndices_[i]].z, x.flatPositions_[x.flatIndices_[i]].z) << i;
        EXPECT_EQ(p.flatUvs_[p.flatIndices_[i]].x, x.flatUvs_[x.flatIndices_[i]].x) << i;
        EXPECT_EQ(p.flatUvs_[p.flatIndices_[i]].y, x.flatUvs_[x.flatIndices_[i]].y) << i;
    }
    for (uint32_t t = 0; t < p.numTriangles(); ++t) {
        const Material& a = p.materials[p.flatTriangleMaterial_[t]];
        const Material& b = x.materials[x.flatTriangleMaterial_[t]];
        EXPECT_EQ(a.type, b.type) << t;
        EXPECT_EQ(a.twoSided, b.twoSided) << t;
        EXPECT_EQ(a.diffuse.x, b.diffuse.x) << t;
        EXPECT_EQ(a.diffuse.y, b.diffuse.y) << t;
        EXPECT_EQ(a.diffuse.z, b.diffuse.z) << t;
        EXPECT_EQ(p.flatTriangleLight_[t] >= 0, x.flatTriangleLight_[t] >= 0) << t;
    }
    ASSERT_EQ(p.allLights().size(), x.allLights().size());
    for (size_t i = 0; i < p.allLights().size(); ++i) {
        EXPECT_EQ(p.allLights()[i].type, x.allLights()[i].type);
        EXPECT_TRUE(near3(p.allLights()[i].radiance, x.allLights()[i].radiance, 0.f));
        EXPECT_TRUE(near3(p.allLights()[i].normal, x.allLights()[i].normal, 0.f));
    }
}

}  // namespace
