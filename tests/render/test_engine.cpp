// The engine's one of each: the catalog's name tables, the settings' validation, the film, and the one
// progressive driver running every algorithm and mapping through the one integrator interface.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

std::string errorOf(const RenderSettings& st) {
    try {
        validateSettings(st);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

TEST(Catalog, EveryNameParsesBackToItsValue) {
    std::set<std::string> names;
    for (const AlgorithmInfo& a : algorithmCatalog()) {
        EXPECT_EQ(parseAlgorithm(a.name), a.id);
        EXPECT_STREQ(nameOf(a.id), a.name);
        EXPECT_TRUE(a.devices & deviceBit(Device::Cpu)) << a.name;
    }
    for (const MappingInfo& m : mappingCatalog()) {
        EXPECT_TRUE(names.insert(m.name).second) << "mapping names are unique: " << m.name;
        EXPECT_EQ(parseMapping(m.name), m.id);
        EXPECT_STREQ(nameOf(m.id), m.name);
        EXPECT_NE(m.family, MappingFamily::None) << m.name;
        EXPECT_TRUE(m.devices & deviceBit(Device::Cpu)) << m.name;
    }
    EXPECT_EQ(parseMapping(""), Mapping::None);
    for (const auto& g : photonGridNames()) EXPECT_EQ(parsePhotonGrid(g.name), g.value);
    for (const auto& q : photonQueryNames()) EXPECT_EQ(parsePhotonQuery(q.name), q.value);
    for (const auto& a : accelNames()) EXPECT_EQ(parseAccel(a.name), a.value);
    for (const auto& d : deviceNames()) EXPECT_EQ(parseDevice(d.name), d.value);
    for (const auto& h : misNames()) EXPECT_EQ(parseMis(h.name), h.value);
}

TEST(Catalog, UnknownNamesListTheValidOnes) {
    try {
        parsePhotonGrid("octree");
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()),
                  "--photon-grid 'octree': expected one of full, stochastic-rectified, stochastic-original, kdtree");
    }
    EXPECT_THROW(parseAlgorithm("PT"), std::invalid_argument);
    EXPECT_THROW(parseDevice("gpu"), std::invalid_argument);
}

TEST(Settings, ValidationNamesTheOption) {
    RenderSettings st;
    EXPECT_EQ(errorOf(st), "give a number of iterations or a time");
    st.iterations = 1;
    EXPECT_EQ(errorOf(st), "");
    st.mapping.kernels = 2;
    EXPECT_NE(errorOf(st).find("need --mapping"), std::string::npos);
    st.mapping.id = Mapping::RegenerationMk;
    EXPECT_EQ(errorOf(st), "");  // the mapping implies pt
    st.mapping.kernels = 4;
    EXPECT_NE(errorOf(st).find("--kernels 4"), std::string::npos) << errorOf(st);
    st.mapping = MappingConfig{};
    st.algorithm = Algorithm::Vcm;
    st.device = Device::Cuda;
    EXPECT_NE(errorOf(st).find("does not run on --device cuda"), std::string::npos) << errorOf(st);
    st.device = Device::Cpu;
    st.radius = std::nanf("");
    EXPECT_NE(errorOf(st).find("--radius"), std::string::npos);
    st.radius = 0.01f;
    st.timeLimit = -1;
    EXPECT_NE(errorOf(st).find("--time"), std::string::npos);
}

TEST(Settings, MappingImpliesItsAlgorithm) {
    RenderSettings st;
    for (const MappingInfo& m : mappingCatalog()) {
        st.mapping.id = m.id;
        EXPECT_EQ(algorithmOf(st), m.algorithm) << m.name;
    }
    st.mapping.id = Mapping::None;
    EXPECT_EQ(algorithmOf(st), Algorithm::Pt);
    // The implied algorithm renders exactly what the explicit one renders.
    Scene s = smallScene("smallvcm:1", 16);
    st.iterations = 2;
    st.mapping.id = Mapping::VcmSk;
    const Image implied = renderProgressive(s, st).image;
    st.algorithm = Algorithm::Vcm;
    const Image explicitly = renderProgressive(s, st).image;
    EXPECT_EQ(implied.rgb, explicitly.rgb);
}

// Pixel p of a film of `paths` paths holds paths / pixels of them, plus one for the first paths % pixels.
TEST(Film, ResolveDividesEachPixelByItsOwnPathCount) {
    Film f(3, 1);
    for (double& v : f.sum) v = 6.0;
    f.paths = 3 * 2 + 1;  // pixel 0 has 3 paths, pixels 1 and 2 have 2
    const Image img = f.resolve();
    EXPECT_EQ(img.rgb[0], 2.f);
    EXPECT_EQ(img.rgb[3], 3.f);
    EXPECT_EQ(img.rgb[6], 3.f);
    EXPECT_EQ(Film(2, 2).resolve().rgb, std::vector<float>(12, 0.f));  // no paths: black, not NaN
}

// The driver: an iteration budget is exact; a time budget stops after its time; the RMSE curve is sampled
// at increasing, roughly log-spaced times and ends at the final image.
TEST(Driver, BudgetsAndRmseCurve) {
    Scene s = smallScene("smallvcm:1", 24);
    RenderSettings st;
    st.iterations = 5;
    RenderResult r = renderProgressive(s, st);
    EXPECT_EQ(r.stats.iterations, 5u);
    EXPECT_GT(r.stats.rays, 0u);
    EXPECT_FALSE(r.stats.device.empty());

    const Image reference = r.image;
    st.iterations = 0;
    st.timeLimit = 0.3;
    st.reference = &reference;
    r = renderProgressive(s, st);
    EXPECT_GE(r.stats.seconds, 0.3);
    ASSERT_GE(r.stats.curve.size(), 2u);
    for (size_t i = 1; i < r.stats.curve.size(); ++i) {
        EXPECT_GT(r.stats.curve[i].seconds, r.stats.curve[i - 1].seconds);
        EXPECT_GT(r.stats.curve[i].iterations, r.stats.curve[i - 1].iterations);
    }
    EXPECT_EQ(r.stats.curve.back().iterations, r.stats.iterations);
    EXPECT_NEAR(r.stats.curve.back().rmse, diffImages(r.image, reference).rmse, 1e-12);

    Image wrong(3, 3);
    st.reference = &wrong;
    EXPECT_THROW(renderProgressive(s, st), std::invalid_argument);
}

// Every algorithm and every mapping goes through the one driver and reports what it ran.
TEST(Driver, RunsEveryAlgorithmAndMapping) {
    Scene s = smallScene("smallvcm:1", 16);
    for (const AlgorithmInfo& a : algorithmCatalog()) {
        RenderSettings st;
        st.algorithm = a.id;
        st.iterations = 1;
        RenderResult r = renderProgressive(s, st);
        EXPECT_EQ(r.stats.iterations, 1u) << a.name;
        EXPECT_TRUE(r.stats.mapping.empty()) << a.name;
        EXPECT_EQ(r.stats.bidir.size(), a.bidirectional ? 1u : 0u) << a.name;
    }
    for (const MappingInfo& m : mappingCatalog()) {
        RenderSettings st;
        st.mapping.id = m.id;
        st.mapping.poolSize = 128;
        st.iterations = 1;
        RenderResult r = renderProgressive(s, st);
        EXPECT_EQ(r.stats.mapping.mapping, m.name);
        EXPECT_GT(r.stats.mapping.memoryBytes, 0u) << m.name;
        EXPECT_GT(r.stats.rays, 0u) << m.name;
    }
}

}  // namespace
}  // namespace rl
