// Two-level scenes through simulateRte (issue 12 item 2, thesis line 2452): a Mitsuba scene with shapegroup
// instances of the Stanford bunny (one mirrored, one flipped) and a rectangle placed twice runs on the
// two-level image, whose geometry unit moves rays into object space (line 2535), with zero mismatches
// against Embree over the flattened scene, and gives the flattened run's hits and image.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>

#include "core/log.h"
#include "rte/rte_simulation.h"
#include "rte/rte_traverse.h"
#include "rte/rte_two_level.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

constexpr uint32_t kBunnyTriangles = 69451;

// Floor, bunny, bunny mirrored, the cube (placed once: world triangles, its ids between instances'), the bunny
// with flip_normals (same mesh, other vertex order: a bottom tree of its own), bunny, wall. 32 x 24 pixels.
const Scene& instancedScene() {
    static std::unique_ptr<Scene> scene;
    if (scene) return *scene;
    const std::string bunny = std::string(RAYLAB_SHARED_SCENES) + "/stanford-bunny/bunny.obj";
    const std::string path = ::testing::TempDir() + "/rte_instances.xml";
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    auto instance = [&](const char* group, const char* scale, float angle, float x, float z) {
        std::fprintf(f,
                     "<shape type=\"instance\"><ref id=\"%s\"/><transform name=\"to_world\"><scale value=\"%s\"/>"
                     "<rotate y=\"1\" angle=\"%g\"/><translate x=\"%g\" y=\"-0.49\" z=\"%g\"/></transform></shape>\n",
                     group, scale, angle, x, z);
    };
    std::fprintf(f,
                 "<scene version=\"3.0.0\">\n"
                 "<sensor type=\"perspective\"><float name=\"fov\" value=\"55\"/><transform name=\"to_world\">"
                 "<lookat origin=\"0, 4, 8\" target=\"0, 1, 0\" up=\"0, 1, 0\"/></transform>"
                 "<film type=\"hdrfilm\"><integer name=\"width\" value=\"32\"/><integer name=\"height\" "
                 "value=\"24\"/></film></sensor>\n"
                 "<shape type=\"rectangle\"><transform name=\"to_world\"><rotate x=\"1\" angle=\"-90\"/>"
                 "<scale value=\"6\"/></transform></shape>\n"
                 "<shape type=\"shapegroup\" id=\"B\"><shape type=\"obj\"><string name=\"filename\" "
                 "value=\"%s\"/></shape></shape>\n"
                 "<shape type=\"shapegroup\" id=\"F\"><shape type=\"obj\"><string name=\"filename\" "
                 "value=\"%s\"/><boolean name=\"flip_normals\" value=\"true\"/></shape></shape>\n",
                 bunny.c_str(), bunny.c_str());
    instance("B", "1", 20, -2.5f, 0);
    instance("B", "-1.1, 1, 1", 140, 0, -1.5f);
    std::fprintf(f,
                 "<shape type=\"cube\"><transform name=\"to_world\"><scale value=\"0.5\"/>"
                 "<translate x=\"0\" y=\"0.5\" z=\"2\"/></transform></shape>\n");
    instance("F", "0.8", 250, 2.5f, 0);
    instance("B", "0.9, 1.2, 0.9", 300, 1, 2.5f);
    std::fprintf(f,
                 "<shape type=\"rectangle\"><transform name=\"to_world\"><scale x=\"6\" y=\"3\" z=\"1\"/>"
                 "<translate x=\"0\" y=\"3\" z=\"-4\"/></transform></shape>\n</scene>\n");
    std::fclose(f);
    bool quiet = warningsQuiet();
    warningsQuiet() = true;  // no light: ao16 needs none
    scene = std::make_unique<Scene>(loadScene(path));
    warningsQuiet() = quiet;
    return *scene;
}

RteSimulationResult run(const std::string& instances, RteAccelKind kind, bool treelets) {
    RteSimulationOptions o;
    o.accel = kind;
    o.config.treelets = treelets;
    o.instances = instances;
    o.keepRays = true;
    return simulateRte(instancedScene(), o);
}

TEST(RteInstances, SceneMapsToInstancesWithTheFlattenedIds) {
    const Scene& s = instancedScene();
    ASSERT_EQ(s.numTriangles(), 4 * kBunnyTriangles + 2 + 2 + 12);
    EXPECT_TRUE(rteSceneHasInstancing(s));
    const RteSceneTwoLevel two = buildRteSceneTwoLevel(s, RteAccelKind::BKd);
    EXPECT_EQ(two.accel.numInstances, 6u);  // four bunnies, two rectangles
    EXPECT_EQ(two.bottomTrees, 3u);         // bunny, flipped bunny, rectangle
    EXPECT_EQ(two.worldTriangles, 12u);     // the cube
    EXPECT_EQ(two.accel.numTriangles, 2 * kBunnyTriangles + 2 + 12);
    // World records carry the flattened ids and vertices; instance records the id of their first triangle.
    const SceneView v = s.view();
    const uint8_t* b = two.accel.bytes.data();
    for (uint32_t r = 0; r < two.worldTriangles; ++r) {
        uint32_t addr = two.accel.triAddress(r), id = rteLoadU32(b, addr + 12);
        ASSERT_LT(id, v.numTriangles);
        EXPECT_EQ(rteLoadF32(b, addr), v.positions[v.indices[3 * id]].x);
        EXPECT_EQ(rteLoadF32(b, addr + 16 + 4), v.positions[v.indices[3 * id + 1]].y);
    }
    const uint32_t cubeFirst = 2 + 2 * kBunnyTriangles, firsts[] = {0,
                                                                    2,
                                                                    2 + kBunnyTriangles,
                                                                    cubeFirst + 12,
                                                                    cubeFirst + 12 + kBunnyTriangles,
                                                                    cubeFirst + 12 + 2 * kBunnyTriangles};
    for (uint32_t first : firsts) {
        bool found = false;
        for (uint32_t i = 0; i < two.accel.numInstances; ++i)
            found |= rteLoadU32(b, two.accel.instAddress(i) + 52) == first;
        EXPECT_TRUE(found) << "no instance starts at id " << first;
    }

    Scene plain = loadScene(std::string(RAYLAB_SHARED_SCENES) + "/cornell-box-mcguire/CornellBox-Original.obj");
    EXPECT_FALSE(rteSceneHasInstancing(plain));
    RteSimulationOptions o;
    o.validate = false;
    EXPECT_FALSE(simulateRte(plain, o).twoLevel);  // auto flattens a scene without instancing
}

class RteInstancesRun : public ::testing::TestWithParam<std::tuple<RteAccelKind, bool>> {};

TEST_P(RteInstancesRun, TwoLevelMatchesEmbreeAndTheFlattenedRun) {
    const auto [kind, treelets] = GetParam();
    const RteSimulationResult two = run("auto", kind, treelets), flat = run("flatten", kind, treelets);
    ASSERT_TRUE(two.twoLevel);
    ASSERT_FALSE(flat.twoLevel);
    EXPECT_EQ(two.instances, 6u);
    EXPECT_EQ(two.bottomTrees, 3u);
    EXPECT_GT(two.stats.instanceTransforms, 0u);
    EXPECT_EQ(flat.stats.instanceTransforms, 0u);
    EXPECT_LT(2 * two.accelBytes, flat.accelBytes);  // one bunny's records, not four
    for (const RteSimulationResult* r : {&two, &flat}) {
        const RteValidation& v = r->validation;
        EXPECT_GT(v.rays, 10000u);
        EXPECT_EQ(v.mismatches, 0u) << (v.examples.empty() ? "" : v.examples[0]);
        EXPECT_EQ(v.referenceMismatches, 0u);
        EXPECT_LE(v.edgeRounding, 1 + v.rays / 10000);
        EXPECT_EQ(r->differingPixels, 0u);
    }
    // Ray by ray. Rays are recorded in submission order, which follows the unit's timing, except that all
    // primary rays go in first (thesis line 2588): those are the same rays in both runs. Every ray of the
    // two-level run, cast through the flattened image by the reference traversal, gets the unit's hit.
    const SceneView view = instancedScene().view();
    const size_t primaries = size_t(two.width) * two.height;
    ASSERT_GE(flat.rays.size(), primaries);
    const RteAccel flatImage = buildRteAccel(view, kind, rteBuildOptionsFor([&] {
                                                 RteConfig c;
                                                 c.treelets = treelets;
                                                 return c;
                                             }()));
    uint64_t differ = 0, primaryHits = 0;
    for (size_t i = 0; i < two.rays.size(); ++i) {
        const Ray& r = two.rays[i];
        Hit b;
        if (i < primaries) {
            ASSERT_EQ(std::memcmp(&r, &flat.rays[i], sizeof r), 0) << "primary ray " << i;
            b = flat.hits[i];
            primaryHits += b.valid();
        } else {
            rteIntersect(flatImage.bytes.data(), flatImage.bytes.size(), r, b);
        }
        const Hit& a = two.hits[i];
        bool same =
            a.valid() == b.valid() && (!a.valid() || (a.prim == b.prim && rteSameHitT(view, r, a.prim, a.t, b.t)));
        differ += !same;
        if (!same && differ <= 3)
            ADD_FAILURE() << "ray " << i << ": two-level " << a.prim << " t " << a.t << ", flattened " << b.prim
                          << " t " << b.t;
    }
    EXPECT_GT(primaryHits, primaries / 2);
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(countDifferingPixels(two.image, flat.image), 0u);
}

std::string runName(const ::testing::TestParamInfo<std::tuple<RteAccelKind, bool>>& info) {
    const char* names[] = {"Bkd", "NodeBvh", "ChildBvh"};
    return std::string(names[int(std::get<0>(info.param))]) + (std::get<1>(info.param) ? "Treelets" : "NoTreelets");
}

INSTANTIATE_TEST_SUITE_P(KindsAndTreelets, RteInstancesRun,
                         ::testing::Combine(::testing::Values(RteAccelKind::BKd, RteAccelKind::NodeBvh,
                                                              RteAccelKind::ChildBvh),
                                            ::testing::Bool()),
                         runName);

// The unit's one stack holds a top and a bottom path: buildRteTwoLevel caps the bottom trees so that both fit.
TEST(RteInstances, TwoLevelPathsFitASmallStack) {
    RteSimulationOptions o;
    o.config.maxStackDepth = 10;  // the bunny's tree alone is deeper
    const RteSimulationResult r = simulateRte(instancedScene(), o);
    EXPECT_TRUE(r.twoLevel);
    EXPECT_LE(r.stats.maxStackDepth, 10u);
    EXPECT_TRUE(r.valid()) << r.validation.mismatches << " mismatches";
}

TEST(RteInstances, RejectsABadInstancesValue) {
    RteSimulationOptions o;
    o.instances = "two-level";
    try {
        simulateRte(instancedScene(), o);
        FAIL() << "accepted --instances two-level";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("--instances 'two-level': expected auto or flatten"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace rl
