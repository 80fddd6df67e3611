// Shader models and workloads through the cycle-level RTE (issue 5 items 3-4):
// every ray of every combination agrees with Embree and, bit for bit, with the
// reference traversal; the AO image equals the software renderer's; the path
// tracer's image equals tracePath's; and tail vs continuation, treelets and the
// L2 show their effects in the statistics.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "accel/embree_tracer.h"
#include "core/log.h"
#include "rte/rte_accel.h"
#include "rte/rte_traverse.h"
#include "rte/rte_validate.h"
#include "rte/rte_workload.h"
#include "scene/scene.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

// McGuire's Cornell box (an area light, for pt) and Sibenik (75k triangles: far larger than an L1).
struct TestScene {
    std::unique_ptr<Scene> scene;
    std::unique_ptr<EmbreeScene> embree;
};
// McGuire's Cornell box moved by `offset` in x, y and z (camera too), through a Mitsuba file: far from the
// origin, coordinates lose resolution that a t-relative tolerance does not see.
std::unique_ptr<Scene> translatedCornell(float offset) {
    const std::string obj = std::string(RAYLAB_SHARED_SCENES) + "/cornell-box-mcguire/CornellBox-Original.obj";
    const std::string o = std::to_string(offset);
    const std::string path = ::testing::TempDir() + "/cornell_" + std::to_string(int(offset)) + ".xml";
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fprintf(f,
                 "<scene version=\"3.0.0\">\n"
                 "  <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/>\n"
                 "    <transform name=\"to_world\"><lookat origin=\"%s, %s, %s\" target=\"%s, %s, %s\" "
                 "up=\"0, 1, 0\"/></transform></sensor>\n"
                 "  <shape type=\"obj\"><string name=\"filename\" value=\"%s\"/>\n"
                 "    <transform name=\"to_world\"><translate x=\"%s\" y=\"%s\" z=\"%s\"/></transform></shape>\n"
                 "</scene>\n",
                 o.c_str(), std::to_string(offset + 1.f).c_str(), std::to_string(offset + 3.9f).c_str(), o.c_str(),
                 std::to_string(offset + 1.f).c_str(), o.c_str(), obj.c_str(), o.c_str(), o.c_str(), o.c_str());
    std::fclose(f);
    return std::make_unique<Scene>(loadScene(path));
}

TestScene& testScene(const std::string& which) {
    static TestScene cornell, sibenik, far1000, far10000;
    TestScene& t = which == "cornell"   ? cornell
                   : which == "sibenik" ? sibenik
                   : which == "far1000" ? far1000
                                        : far10000;
    if (!t.scene && which.rfind("far", 0) == 0) {
        bool quiet = warningsQuiet();
        warningsQuiet() = true;
        t.scene = translatedCornell(which == "far1000" ? 1e3f : 1e4f);
        warningsQuiet() = quiet;
        t.embree = std::make_unique<EmbreeScene>(t.scene->view());
    }
    if (!t.scene) {
        bool quiet = warningsQuiet();
        warningsQuiet() = true;
        LoadOptions o;
        if (which == "cornell") {
            t.scene = std::make_unique<Scene>(
                loadScene(std::string(RAYLAB_SHARED_SCENES) + "/cornell-box-mcguire/CornellBox-Original.obj", o));
        } else {
            o.sun = std::make_pair(Vec3(0.3f, -1.f, -0.4f), Vec3(5.f));  // a light for pt
            o.envRadiance = Vec3(0.2f);
            t.scene = std::make_unique<Scene>(loadScene(std::string(RAYLAB_SHARED_SCENES) + "/sibenik/sibenik.obj", o));
            t.scene->camera.setLookDirection(Vec3(-17.f, -11.f, 0.f), Vec3(27.f, 2.f, 0.f), Vec3(0.f, 1.f, 0.f), 70.f);
        }
        warningsQuiet() = quiet;
        t.embree = std::make_unique<EmbreeScene>(t.scene->view());
    }
    return t;
}
SceneView viewAt(const std::string& which, int w, int h) {
    SceneView v = testScene(which).scene->view();
    v.camera.width = w, v.camera.height = h;
    return v;
}

struct SimRun {
    std::unique_ptr<RteShadingWorkload> workload;
    RteStats stats;
    RteValidation validation;
};
SimRun run(const SceneView& v, const std::string& which, const std::string& workload, RteAccelKind kind,
           RteShader shader, bool treelets, bool l2, uint32_t maxDepth = 8) {
    RteConfig cfg;
    cfg.treelets = treelets, cfg.l2 = l2;
    RteBuildOptions bo;
    if (treelets) bo.treeletBytes = cfg.treeletBytes;
    RteAccel accel = buildRteAccel(v, kind, bo);
    RteWorkloadOptions o;
    o.shader = shader, o.seed = 7, o.maxDepth = maxDepth;
    SimRun r;
    r.workload = makeRteWorkload(workload, v, o);
    RteUnit unit(accel, cfg);
    runRteWorkload(unit, *r.workload);
    r.stats = unit.stats();
    r.validation = validateRteRays(v, testScene(which).embree->tracer(), accel, r.workload->rays(), r.workload->hits());
    if (workload == "ao16") {  // the software renderer: same shading, immediate ray caster
        auto sw = makeRteWorkload(workload, v, o);
        sw->runImmediate(accel);
        EXPECT_EQ(countDifferingPixels(r.workload->image(), sw->image()), 0u);
    }
    return r;
}

constexpr RteAccelKind kKinds[] = {RteAccelKind::BKd, RteAccelKind::NodeBvh, RteAccelKind::ChildBvh};
constexpr RteShader kShaders[] = {RteShader::TailRecursive, RteShader::Continuation};

void everyCombination(const std::string& which, int w, int h) {
    SceneView v = viewAt(which, w, h);
    for (const char* workload : {"ao16", "pt"})
        for (RteAccelKind kind : kKinds)
            for (RteShader shader : kShaders)
                for (bool treelets : {false, true})
                    for (bool l2 : {false, true}) {
                        SCOPED_TRACE(which + " " + workload + " " + rteAccelName(kind) + " " + rteShaderName(shader) +
                                     (treelets ? " treelets" : "") + (l2 ? " l2" : ""));
                        SimRun r = run(v, which, workload, kind, shader, treelets, l2);
                        const RteValidation& val = r.validation;
                        EXPECT_EQ(val.rays, r.workload->raysSubmitted());
                        EXPECT_EQ(r.stats.rays, r.workload->raysSubmitted());
                        EXPECT_EQ(r.workload->raysReturned(), r.workload->raysSubmitted());
                        EXPECT_EQ(val.mismatches, 0u) << (val.examples.empty() ? "" : val.examples[0]);
                        EXPECT_EQ(val.referenceMismatches, 0u) << (val.examples.empty() ? "" : val.examples[0]);
                        EXPECT_LE(val.edgeRounding, 1 + val.rays / 10000);
                        EXPECT_GT(val.hits, 0u);
                    }
}

TEST(RteWorkload, EveryCombinationMatchesEmbreeCornell) { everyCombination("cornell", 24, 24); }
TEST(RteWorkload, EveryCombinationMatchesEmbreeSibenik) { everyCombination("sibenik", 16, 16); }

// Far from the origin (issue 12 item 7): AO rays of t about 0.01 start at coordinates of 10^3 and 10^4, where
// a float step is 6e-5 and 1e-3; Embree and the unit agree within the coordinates' resolution, and the
// validation's tolerance must scale with it, not with t.
TEST(RteWorkload, ScenesFarFromTheOriginValidate) {
    for (const char* which : {"far1000", "far10000"})
        for (RteAccelKind kind : kKinds) {
            SCOPED_TRACE(std::string(which) + " " + rteAccelName(kind));
            SceneView v = viewAt(which, 24, 24);
            SimRun r = run(v, which, "ao16", kind, RteShader::TailRecursive, false, false);
            const RteValidation& val = r.validation;
            EXPECT_EQ(val.mismatches, 0u) << (val.examples.empty() ? "" : val.examples[0]);
            EXPECT_EQ(val.referenceMismatches, 0u) << (val.examples.empty() ? "" : val.examples[0]);
            EXPECT_LE(val.edgeRounding, 1 + val.rays / 10000);
            std::printf("[ %s %s ] %llu rays, %llu hits, edge rounding %llu, interval rounding %llu\n", which,
                        rteAccelName(kind), (unsigned long long)val.rays, (unsigned long long)val.hits,
                        (unsigned long long)val.edgeRounding, (unsigned long long)val.intervalRounding);
            EXPECT_GT(val.hits, 0u);
            // Interval-end cases are rays whose origin or end lies on a second surface (AO rays from a corner):
            // measured 16 and 1 of 8656 here; a systematic error would be far more.
            EXPECT_LT(val.intervalRounding, val.rays / 100);
        }
}

// AO depends on the rays only, so both shader models give the software renderer's image.
TEST(RteWorkload, AoImageEqualsSoftwareInBothShaderModels) {
    SceneView v = viewAt("sibenik", 24, 16);
    SimRun tail = run(v, "sibenik", "ao16", RteAccelKind::BKd, RteShader::TailRecursive, true, false);
    SimRun cont = run(v, "sibenik", "ao16", RteAccelKind::BKd, RteShader::Continuation, true, false);
    Image a = tail.workload->image(), b = cont.workload->image();
    EXPECT_EQ(countDifferingPixels(a, b), 0u);
    double sum = 0;
    for (float x : a.rgb) {
        EXPECT_GE(x, 0.f);
        EXPECT_LE(x, 1.f);
        sum += x;
    }
    EXPECT_GT(sum, 0.1 * double(a.rgb.size()));  // not black: most of Sibenik is open within 0.1 diagonals
    EXPECT_LT(sum, 0.99 * double(a.rgb.size()));
    EXPECT_EQ(tail.stats.rays, cont.stats.rays);
}

// rteIntersect as a ray caster for tracePath.
struct RteTracer {
    const RteAccel* a;
    bool intersect(const Ray& r, Hit& h) const { return rteIntersect(a->bytes.data(), a->bytes.size(), r, h); }
    bool occluded(const Ray& r) const { return rteOccluded(a->bytes.data(), a->bytes.size(), r); }
};

// The continuation shader sums a path's radiance in tracePath's order: equal bit for bit;
// the tail-recursive one sums per pixel in arrival order: equal to float rounding.
TEST(RteWorkload, PathTracerEqualsTracePath) {
    SceneView v = viewAt("cornell", 24, 24);
    RteAccel accel = buildRteAccel(v, RteAccelKind::BKd);
    PathTracerParams p;
    p.seed = 7, p.maxDepth = 8;
    Image ref(24, 24);
    for (uint32_t y = 0; y < 24; ++y)
        for (uint32_t x = 0; x < 24; ++x) {
            PathResult pr = tracePath(v, RteTracer{&accel}, p, x, y, 0);
            for (int c = 0; c < 3; ++c) ref.pixel(int(x), int(y))[c] = pr.radiance[c];
        }
    SimRun cont = run(v, "cornell", "pt", RteAccelKind::BKd, RteShader::Continuation, false, false);
    SimRun tail = run(v, "cornell", "pt", RteAccelKind::BKd, RteShader::TailRecursive, true, true);
    EXPECT_EQ(countDifferingPixels(cont.workload->image(), ref), 0u);
    EXPECT_EQ(countDifferingPixels(tail.workload->image(), ref, 1e-5f), 0u);
    double sum = 0;
    for (float x : ref.rgb) sum += x;
    EXPECT_GT(sum, 1.0);                       // the light reaches the camera
    EXPECT_GT(tail.stats.rays, 2u * 24 * 24);  // extension and shadow rays beyond the camera rays
}

// Sibenik at 32x32 (17k rays): the effects the thesis's Tables 3.1-3.2 show.
TEST(RteWorkload, StatisticsShowTheEffects) {
    SceneView v = viewAt("sibenik", 32, 32);
    auto stats = [&](RteShader s, bool treelets, bool l2) {
        return run(v, "sibenik", "ao16", RteAccelKind::BKd, s, treelets, l2).stats;
    };
    RteStats plain = stats(RteShader::TailRecursive, false, false);
    RteStats cont = stats(RteShader::Continuation, false, false);
    RteStats treelets = stats(RteShader::TailRecursive, true, false);
    RteStats l2 = stats(RteShader::TailRecursive, false, true);
    // Tail recursion: 16x more rays in flight, more coherence, fewer cycles (Table 3.1).
    EXPECT_EQ(plain.rays, cont.rays);
    EXPECT_LT(plain.cycles, cont.cycles);
    EXPECT_GT(plain.vertexL1.hitRate(), cont.vertexL1.hitRate());
    // Treelets: queue switches, rays parked at crossings, an order of magnitude more ray traffic (Table 3.2).
    EXPECT_EQ(plain.queueSwitches, 0u);
    EXPECT_GT(treelets.queueSwitches, 0u);
    EXPECT_GT(treelets.treeletCrossings, 0u);
    EXPECT_GT(treelets.averageQueueSize(), 1.0);
    EXPECT_GT(treelets.rayBytes, 2 * plain.rayBytes);
    // L2: it serves both L1s, and a scene larger than the L1s runs faster with it (Table 3.1).
    EXPECT_EQ(plain.nodeL2.accesses + plain.vertexL2.accesses, 0u);
    EXPECT_GT(l2.nodeL2.accesses, 0u);
    EXPECT_GT(l2.vertexL2.accesses, 0u);
    EXPECT_GT(l2.nodeL2.hits + l2.vertexL2.hits, 0u);
    EXPECT_LT(l2.cycles, plain.cycles);
    std::printf("[ sibenik 32x32 ao16 ] cycles: tail %llu, continuation %llu, treelets %llu, l2 %llu\n",
                (unsigned long long)plain.cycles, (unsigned long long)cont.cycles, (unsigned long long)treelets.cycles,
                (unsigned long long)l2.cycles);
}

TEST(RteWorkload, RejectsBadInput) {
    SceneView v = viewAt("cornell", 8, 8);
    EXPECT_THROW(makeRteWorkload("ao8", v, {}), std::invalid_argument);
    RteWorkloadOptions o;
    o.spp = 0;
    EXPECT_THROW(makeRteWorkload("ao16", v, o), std::invalid_argument);
    o.spp = 1, o.aoRadius = 0.f;
    EXPECT_THROW(makeRteWorkload("ao16", v, o), std::invalid_argument);
    Sphere sphere;
    v.spheres = &sphere, v.numSpheres = 1;
    EXPECT_THROW(makeRteWorkload("pt", v, {}), std::invalid_argument);
}

}  // namespace
}  // namespace rl
