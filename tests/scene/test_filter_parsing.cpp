// Pixel filters from scene files: Mitsuba 3's <rfilter> with its parameters and pbrt-v4's PixelFilter with its
// defaults become the camera's filter; an unknown type renders with the box; a film without one keeps the box.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "../common/scene_messages.h"
#include "../common/temp_dir_test.h"
#include "core/log.h"
#include "render/catalog.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

class FilterParsingTest : public TempDirTest {
 protected:
    void SetUp() override {
        TempDirTest::SetUp();
        warningsQuiet() = true;
    }
    void TearDown() override {
        warningsQuiet() = false;
        TempDirTest::TearDown();
    }
    // A Mitsuba scene of one sphere and a sensor whose film holds `rfilter`.
    PixelFilter mitsuba(const std::string& rfilter) {
        const std::string path = file("s.xml");
        std::ofstream(path) << "<scene version=\"3.0.0\"><sensor type=\"perspective\"><film type=\"hdrfilm\">"
                               "<integer name=\"width\" value=\"8\"/><integer name=\"height\" value=\"8\"/>"
                            << rfilter
                            << "</film></sensor><shape type=\"sphere\"/>"
                               "<emitter type=\"constant\"/></scene>";
        return loadScene(path).camera.filter;
    }
    PixelFilter pbrt(const std::string& directive) {
        const std::string path = file("s.pbrt");
        std::ofstream(path) << directive << "\nCamera \"perspective\"\nWorldBegin\nShape \"sphere\"\n";
        return loadScene(path).camera.filter;
    }
};

TEST_F(FilterParsingTest, MitsubaRFilter) {
    EXPECT_TRUE(mitsuba("").isUnitBox());
    EXPECT_TRUE(mitsuba("<rfilter type=\"box\"/>").isUnitBox());
    PixelFilter f = mitsuba("<rfilter type=\"tent\"/>");
    EXPECT_EQ(f.type, FilterType::Tent);
    EXPECT_EQ(f.radius, 1.f);
    EXPECT_EQ(mitsuba("<rfilter type=\"tent\"><float name=\"radius\" value=\"1.5\"/></rfilter>").radius, 1.5f);
    f = mitsuba("<rfilter type=\"gaussian\"><float name=\"stddev\" value=\"0.25\"/></rfilter>");
    EXPECT_EQ(f.type, FilterType::Gaussian);
    EXPECT_EQ(f.sigma, 0.25f);
    EXPECT_EQ(f.radius, 1.f);  // Mitsuba's cut at 4 standard deviations
    f = mitsuba("<rfilter type=\"mitchell\"><float name=\"B\" value=\"0.5\"/></rfilter>");
    EXPECT_EQ(f.type, FilterType::Mitchell);
    EXPECT_EQ(f.radius, 2.f);
    EXPECT_EQ(f.b, 0.5f);
    EXPECT_TRUE(mitsuba("<rfilter type=\"lanczos\"/>").isUnitBox());
    const std::string e =
        errorOf([&] { mitsuba("<rfilter type=\"tent\"><float name=\"radius\" value=\"20\"/></rfilter>"); });
    EXPECT_NE(e.find("s.xml:"), std::string::npos) << e;
    EXPECT_NE(e.find("rfilter 'tent'"), std::string::npos) << e;
}

TEST_F(FilterParsingTest, PbrtPixelFilter) {
    EXPECT_TRUE(pbrt("").isUnitBox());
    PixelFilter f = pbrt("PixelFilter \"triangle\"");
    EXPECT_EQ(f.type, FilterType::Tent);
    EXPECT_EQ(f.radius, 2.f);
    f = pbrt("PixelFilter \"gaussian\" \"float xradius\" 2 \"float yradius\" 2 \"float sigma\" 0.6");
    EXPECT_EQ(f.type, FilterType::Gaussian);
    EXPECT_EQ(f.radius, 2.f);
    EXPECT_EQ(f.sigma, 0.6f);
    EXPECT_EQ(pbrt("PixelFilter \"mitchell\"").type, FilterType::Mitchell);
    EXPECT_TRUE(pbrt("PixelFilter \"lanczos\"").isUnitBox());
}

}  // namespace
}  // namespace rl
