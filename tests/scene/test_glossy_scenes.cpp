// The glossy test scenes of scenes/glossy/ (Mitsuba XML over the shared meshes): each loads without
// loader warnings, has a camera, emitters and glossy (non-delta) materials on its triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <string>

#include "../common/scene_messages.h"
#include "core/log.h"
#include "render/shading/bsdf.h"
#include "scene/scene_loader.h"

using namespace rl;

namespace {

const std::string kGlossy = RAYLAB_PROJECT_DIR "/scenes/glossy/";

bool near3(Vec3 a, Vec3 b, float eps = 1e-4f) { return length(a - b) <= eps; }

// Delta (perfectly specular) reflection or transmission, which the scenes avoid.
bool isDelta(const Material& m) {
    return m.type == BsdfType::Mirror || m.type == BsdfType::Dielectric ||
           (m.type == BsdfType::Plastic && !(m.alphaU > 0.f && m.alphaV > 0.f));
}

uint32_t countLights(const Scene& s, LightType t) {
    uint32_t n = 0;
    for (const Light& l : s.allLights()) n += l.type == t;
    return n;
}

// Materials used by at least one (non-degenerate, flattened) triangle.
std::set<uint32_t> triangleMaterials(const Scene& s) {
    return std::set<uint32_t>(s.flatTriangleMaterial_.begin(), s.flatTriangleMaterial_.end());
}

// Loads a scene of scenes/glossy, failing the test on loader warnings other than
// finalize()'s note on dropped degenerate triangles (Sponza has one).
Scene loadGlossy(const std::string& file) {
    Scene s;
    std::string err = stderrOf([&] { s = loadScene(kGlossy + file); });
    std::string rest;
    size_t pos = 0;
    while (pos < err.size()) {
        size_t end = err.find('\n', pos);
        if (end == std::string::npos) end = err.size();
        std::string line = err.substr(pos, end - pos);
        if (!line.empty() && line.find("degenerate triangle") == std::string::npos) rest += line + "\n";
        pos = end + 1;
    }
    EXPECT_EQ(rest, "") << file;
    return s;
}

// What every glossy scene must have.
void checkCommon(const Scene& s) {
    ASSERT_TRUE(s.finalized());
    EXPECT_GT(s.numTriangles(), 0u);

    // camera: given by the file, finite, 4:3 at the default size
    ASSERT_TRUE(s.hasCamera);
    const Camera& c = s.camera;
    EXPECT_EQ(c.width, 400);
    EXPECT_EQ(c.height, 300);
    EXPECT_TRUE(isFiniteVec(c.position));
    EXPECT_TRUE(isFiniteVec(c.forward) && isFiniteVec(c.right) && isFiniteVec(c.up));
    EXPECT_NEAR(length(c.forward), 1.f, 1e-4f);
    EXPECT_NEAR(dot(c.forward, c.up), 0.f, 1e-4f);
    EXPECT_TRUE(std::isfinite(c.tanHalfFovX) && c.tanHalfFovX > 0.f);
    // it looks at the scene: the centre of the bounds lies in front of it
    Vec3 centre = (s.boundsMin_ + s.boundsMax_) * 0.5f;
    EXPECT_GT(dot(centre - c.position, c.forward), 0.f);
    EXPECT_EQ(s.maxDepth, 8);

    // emitters
    EXPECT_FALSE(s.allLights().empty());
    for (const Light& l : s.allLights()) {
        EXPECT_TRUE(isFiniteVec(l.radiance));
        EXPECT_GT(luminance(l.radiance), 0.f);
    }

    // glossy materials on triangles, no delta BSDFs anywhere, microfacet roughness in [0.05, 0.3]
    uint32_t glossyUsed = 0;
    for (uint32_t id : triangleMaterials(s)) {
        ASSERT_LT(id, s.materials.size());
        glossyUsed += isGlossy(s.materials[id]);
    }
    EXPECT_GE(glossyUsed, 1u);
    for (size_t i = 0; i < s.materials.size(); ++i) {
        const Material& m = s.materials[i];
        SCOPED_TRACE(s.materialNames[i]);
        EXPECT_FALSE(isDelta(m));
        if (m.type == BsdfType::RoughConductor || m.type == BsdfType::Plastic) {
            EXPECT_GE(m.alphaU, 0.05f - 1e-6f);
            EXPECT_LE(m.alphaU, 0.3f + 1e-6f);
        }
    }
}

// Index of the material named `name` (materials.size() when there is none).
uint32_t materialNamed(const Scene& s, const std::string& name) {
    return uint32_t(std::find(s.materialNames.begin(), s.materialNames.end(), name) - s.materialNames.begin());
}

}  // namespace

TEST(GlossyScenes, CornellGlossy) {
    Scene s = loadGlossy("cornell-glossy.xml");
    checkCommon(s);
    // the whole McGuire OBJ (1112 triangles) plus four rectangles
    EXPECT_EQ(s.numTriangles(), 1112u + 4u * 2u);
    // the OBJ's light quad stays an emitter: a rectangle just below it, shining down with the MTL's Ke
    EXPECT_EQ(countLights(s, LightType::Triangle), 2u);
    for (const Light& l : s.allLights()) {
        EXPECT_TRUE(near3(l.radiance, Vec3(10.f)));
        EXPECT_TRUE(near3(l.normal, Vec3(0.f, -1.f, 0.f)));
        EXPECT_NEAR(l.p0.y, 1.5795f, 1e-4f);
    }
    uint32_t floor = materialNamed(s, "FloorPhong"), white = materialNamed(s, "WhitePlastic");
    ASSERT_LT(floor, s.materials.size());
    ASSERT_LT(white, s.materials.size());
    EXPECT_EQ(s.materials[floor].type, BsdfType::Phong);
    EXPECT_EQ(s.materials[white].type, BsdfType::Plastic);
    std::set<uint32_t> used = triangleMaterials(s);
    EXPECT_TRUE(used.count(floor) && used.count(white));
    // the glossy sphere: analytic, around the OBJ's tessellated one
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_EQ(s.materials[s.spheres[0].material].type, BsdfType::RoughConductor);
    EXPECT_GT(s.spheres[0].radius, 0.3161f);
}

TEST(GlossyScenes, BitterliGlossy) {
    Scene s = loadGlossy("bitterli-glossy.xml");
    checkCommon(s);
    EXPECT_EQ(s.numTriangles(), 5u * 2 + 1 * 2 + 2 * 12);  // the original's shapes
    EXPECT_EQ(countLights(s, LightType::Triangle), 2u);
    for (const Light& l : s.allLights()) {
        EXPECT_TRUE(near3(l.radiance, Vec3(17.f, 12.f, 4.f)));
        EXPECT_TRUE(near3(l.normal, Vec3(0.f, -1.f, 0.f)));
    }
    uint32_t conductors = 0, plastics = 0;
    for (uint32_t id : triangleMaterials(s)) {
        conductors += s.materials[id].type == BsdfType::RoughConductor;
        plastics += s.materials[id].type == BsdfType::Plastic;
    }
    EXPECT_GE(conductors, 2u);  // floor, tall box
    EXPECT_GE(plastics, 3u);    // walls, short box
    uint32_t floor = materialNamed(s, "FloorBSDF");
    ASSERT_LT(floor, s.materials.size());
    EXPECT_TRUE(isGlossy(s.materials[floor]));
    EXPECT_EQ(s.materials[floor].twoSided, 1u);
}

TEST(GlossyScenes, SponzaGlossy) {
    Scene s = loadGlossy("sponza-glossy.xml");
    checkCommon(s);
    // Dabrovic's Sponza (66454 triangles, one degenerate) plus the floor rectangle
    EXPECT_EQ(s.numTriangles() + s.droppedTriangles, 66454u + 2u);
    // sun and sky
    EXPECT_EQ(countLights(s, LightType::Directional), 1u);
    EXPECT_EQ(countLights(s, LightType::Constant), 1u);
    EXPECT_EQ(s.allLights().size(), 2u);
    for (const Light& l : s.allLights()) {
        if (l.type == LightType::Directional) {
            EXPECT_LT(l.direction.y, -0.5f);  // from above
        }
    }
    // every triangle is glossy: the building's rough plastic and the floor's
    for (uint32_t id : triangleMaterials(s)) EXPECT_TRUE(isGlossy(s.materials[id])) << s.materialNames[id];
    // the camera stands in the courtyard, above the floor
    EXPECT_GT(s.camera.position.y, 0.095f);
    EXPECT_LT(std::fabs(s.camera.position.z), 3.f);
}
