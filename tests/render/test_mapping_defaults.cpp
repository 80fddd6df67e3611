// Default frame and pool sizes of the mappings (issue 11, item 5): with no
// --paths-per-frame and --pool-size every pooled mapping must regenerate, so
// that its SIMT statistics show its own schedule and not a naive one's; a pool
// that holds every path of a frame is warned about. Before, --pool-size
// defaulted to the H100's 270336 resident lanes, at most the paths per frame
// (one per pixel), so below 520x520 pixels regeneration-mk ran as naive-mk:
// the first test failed then (the same pool, the same utilization).
#include <gtest/gtest.h>

#include "core/log.h"
#include "render/driver/driver.h"
#include "render/mapping/mapping.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

RenderResult renderDefaults(const Scene& s, const char* algo, const char* mapping, uint32_t iterations) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(algo);
    st.accel = parseAccel("bvh");
    st.iterations = iterations;
    st.seed = 3;
    st.mapping.id = parseMapping(mapping);
    return renderProgressive(s, st);
}

const KernelStats& kernel(const MappingStats& m, const std::string& name) {
    for (const KernelStats& k : m.kernels)
        if (k.name == name) return k;
    throw std::runtime_error("no kernel " + name);
}

// The issue's own command: raylab render smallvcm:1 --mapping regeneration-mk --spp 2 --size 256x256.
TEST(MappingDefaults, RegenerationMkRegeneratesWithDefaultSettings) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 256;
    s.camera.height = 256;
    const int warningsBefore = warningCount().load();
    const RenderResult naive = renderDefaults(s, "pt", "naive-mk", 2);
    const RenderResult regen = renderDefaults(s, "pt", "regeneration-mk", 2);
    EXPECT_EQ(warningCount().load(), warningsBefore) << "defaults must not degenerate";
    const MappingStats& n = naive.stats.mapping;
    const MappingStats& r = regen.stats.mapping;
    // Frames of one path per pixel, a pool of a quarter of them.
    EXPECT_EQ(r.pathsPerFrame, 256u * 256u);
    EXPECT_EQ(r.frames, 2u);
    EXPECT_EQ(r.poolSize, r.pathsPerFrame / kPathsPerDefaultLane);
    // Every slot is regenerated: the regenerate kernel hands out each path once, 4 per slot and frame.
    EXPECT_EQ(kernel(r, "regenerate").total.activeLanes, 2 * r.pathsPerFrame);
    // naive-mk's extend lanes idle as paths die; regeneration's stay busy until the queue drains.
    const double un = KernelStats::utilization(kernel(n, "extend").total);
    const double ur = KernelStats::utilization(kernel(r, "extend").total);
    EXPECT_GT(ur, un + 0.2) << "naive-mk " << un << ", regeneration-mk " << ur;
}

// A frame of the bidirectional mappings is one iteration (width x height paths): the default pool is at
// most a quarter of it, so the persistent lanes take about four light and camera paths each.
TEST(MappingDefaults, PersistentBidirLanesTakeSeveralPathsWithDefaultSettings) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 64;
    s.camera.height = 64;
    const int warningsBefore = warningCount().load();
    for (const char* m : {"lvc-bpt-sk", "vcm-sk"}) {
        const RenderResult r = renderDefaults(s, m[0] == 'l' ? "lvc-bpt" : "vcm", m, 1);
        const MappingStats& ms = r.stats.mapping;
        EXPECT_EQ(ms.pathsPerFrame, 64u * 64u) << m;
        EXPECT_EQ(ms.poolSize, 64u * 64u / kPathsPerDefaultLane) << m;
        EXPECT_EQ(kernel(ms, "light:regenerate").total.activeLanes, ms.pathsPerFrame) << m;
        EXPECT_EQ(kernel(ms, "camera:regenerate").total.activeLanes, ms.pathsPerFrame) << m;
    }
    EXPECT_EQ(warningCount().load(), warningsBefore);
}

TEST(MappingDefaults, PoolHoldingEveryPathIsWarnedAbout) {
    EXPECT_EQ(degenerateMappingWarning(Mapping::RegenerationMk, 4096, 4097), "");
    const std::string w = degenerateMappingWarning(Mapping::RegenerationMk, 4096, 4096);
    EXPECT_NE(w.find("--pool-size"), std::string::npos) << w;
    EXPECT_NE(w.find("naive-mk"), std::string::npos) << w;
    EXPECT_NE(degenerateMappingWarning(Mapping::RegenerationSk, 8192, 100).find("naive-sk"), std::string::npos);
    EXPECT_NE(degenerateMappingWarning(Mapping::VcmSk, 4096, 4096), "");
    EXPECT_NE(degenerateMappingWarning(Mapping::LvcBptMk, 4096, 4096), "");
    // The naive mappings have no pool to regenerate.
    EXPECT_EQ(degenerateMappingWarning(Mapping::NaiveMk, 4096, 4096), "");
    EXPECT_EQ(degenerateMappingWarning(Mapping::NaiveBpt, 4096, 4096), "");

    // Through a render: an explicit pool of every path of the frame warns once.
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 32;
    s.camera.height = 32;
    RenderSettings st;
    st.accel = parseAccel("bvh");
    st.iterations = 1;
    st.mapping.id = Mapping::RegenerationSk;
    st.mapping.poolSize = 1024;
    const int before = warningCount().load();
    renderProgressive(s, st);
    EXPECT_EQ(warningCount().load(), before + 1);
}

}  // namespace
}  // namespace rl
