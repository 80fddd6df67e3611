// The built-in albedo-box (thesis Figure 4.8's Cornell box with walls of albedo 0.99): smallvcm:1's geometry,
// lights and camera, every diffuse or glossy surface grey diffuse of the given albedo, the mirror kept.
#include <gtest/gtest.h>

#include "scene/scene.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

TEST(AlbedoBox, SmallVcm1WithGreyWalls) {
    const Scene box = loadScene("albedo-box"), original = loadScene("smallvcm:1");
    EXPECT_EQ(box.numTriangles(), original.numTriangles());
    EXPECT_EQ(box.spheres.size(), original.spheres.size());
    EXPECT_EQ(box.allLights().size(), original.allLights().size());
    EXPECT_EQ(box.maxDepth, original.maxDepth);
    int grey = 0, mirrors = 0;
    for (const Material& m : box.materials) {
        if (m.type == BsdfType::Mirror) ++mirrors;
        if (m.type == BsdfType::Phong) ADD_FAILURE() << "a glossy surface is left";
        if (m.type == BsdfType::Diffuse && maxComponent(m.diffuse) > 0.f) {
            EXPECT_FLOAT_EQ(m.diffuse.x, 0.99f);
            EXPECT_FLOAT_EQ(m.diffuse.y, 0.99f);
            EXPECT_FLOAT_EQ(m.diffuse.z, 0.99f);
            ++grey;
        }
    }
    EXPECT_EQ(mirrors, 1);
    EXPECT_EQ(grey, 5);  // floor, back, white, left, right (the light box is white)
    for (const Material& m : loadScene("albedo-box:0.5").materials)
        if (m.type == BsdfType::Diffuse && maxComponent(m.diffuse) > 0.f) {
            EXPECT_FLOAT_EQ(m.diffuse.x, 0.5f);
        }
}

TEST(AlbedoBox, BadAlbedoNamesTheScene) {
    for (const char* bad : {"albedo-box:1", "albedo-box:-0.1", "albedo-box:x", "albedo-box:0.5x"}) {
        try {
            loadScene(bad);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const SceneError& e) {
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace rl
