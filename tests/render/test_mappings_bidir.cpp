// The bidirectional mappings (render/mapping/bidir_sk.h, bidir_mk.h). Single-kernel: each
// runs the reference's per-path kernels with the reference's random numbers
// and the host adds splats and camera colours in the reference's order, so
// every image equals the reference renderer's bit for bit, for any pool size;
// multi-kernel: the same samples up to rounding, and the same estimator by block z-tests;
// a mapping of another --algo is rejected; naive-bpt's lanes idle as its
// sub-paths end (utilization falling with depth), the persistent lanes of
// lvc-bpt-sk / vcm-sk stay busy.
#include <gtest/gtest.h>

#include <stdexcept>

#include "core/log.h"
#include "render/driver/driver.h"
#include "scene/scene_loader.h"
#include "stats_util.h"

namespace rl {
namespace {

RenderResult render(const Scene& s, const char* algo, const char* mapping, uint32_t pool = 0, uint32_t its = 3) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(algo);
    st.accel = parseAccel("bvh");
    st.iterations = its;
    st.seed = 5;
    st.mapping.id = parseMapping(mapping ? mapping : "");
    st.mapping.poolSize = pool;
    return renderProgressive(s, st);
}

void expectSame(const RenderResult& ref, const RenderResult& r, const std::string& what) {
    ASSERT_EQ(ref.image.rgb.size(), r.image.rgb.size());
    size_t differing = 0;
    for (size_t i = 0; i < ref.image.rgb.size(); ++i) differing += ref.image.rgb[i] != r.image.rgb[i];
    EXPECT_EQ(differing, 0u) << what << ": values differing from the reference renderer";
    EXPECT_EQ(ref.stats.rays, r.stats.rays) << what;
    EXPECT_EQ(ref.stats.shadowRays, r.stats.shadowRays) << what;
    EXPECT_EQ(ref.stats.droppedSamples, r.stats.droppedSamples) << what;
    ASSERT_EQ(ref.stats.bidir.size(), r.stats.bidir.size()) << what;
    for (size_t i = 0; i < ref.stats.bidir.size(); ++i) {
        EXPECT_EQ(ref.stats.bidir[i].connections, r.stats.bidir[i].connections) << what;
        EXPECT_EQ(ref.stats.bidir[i].merges, r.stats.bidir[i].merges) << what;
    }
}

struct Case {
    const char* algo;
    const char* mapping;
};
const Case kCases[] = {{"bpt", "naive-bpt"}, {"lvc-bpt", "lvc-bpt-sk"}, {"ppm", "ppm"},
                       {"sppm", "sppm"},     {"pbpm", "pbpm"},          {"vcm", "vcm-sk"}};

// smallvcm:1 (area light, mirror and glass) and smallvcm:0 (point light: delta vertices, splats), 32x24;
// the default pool (one lane per path) and a pool of 96 lanes that regenerate many times per pass.
TEST(MappingsBidir, EverySingleKernelMappingReproducesTheReferenceBitwise) {
    warningsQuiet() = true;
    for (const char* name : {"smallvcm:1", "smallvcm:0"}) {
        Scene s = loadScene(name);
        s.camera.width = 32;
        s.camera.height = 24;
        for (const Case& c : kCases) {
            const RenderResult ref = render(s, c.algo, nullptr);
            ASSERT_GT(ref.stats.rays, 0u);
            for (uint32_t pool : {0u, 96u}) {
                const RenderResult r = render(s, c.algo, c.mapping, pool);
                expectSame(ref, r, std::string(name) + " " + c.mapping + " pool " + std::to_string(pool));
                EXPECT_EQ(r.stats.mapping.mapping, c.mapping);
                EXPECT_GT(r.stats.mapping.memoryBytes, 0u);
                ASSERT_FALSE(r.stats.mapping.kernels.empty());
            }
        }
    }
}

// Per pixel and channel over `renders` single-iteration renders with seeds first, first + 1, ...: the mean
// and the variance of the mean (every render an independent sample of iteration 0's estimator).
PixelEstimate seedEstimate(const Scene& s, const char* algo, const char* mapping, uint32_t first, uint32_t renders) {
    PixelEstimate e;
    e.width = s.camera.width;
    e.height = s.camera.height;
    e.iterations = renders;
    const size_t n = size_t(e.width) * e.height * 3;
    std::vector<double> sum(n, 0.0), sum2(n, 0.0);
    for (uint32_t k = 0; k < renders; ++k) {
        RenderSettings st;
        st.algorithm = parseAlgorithm(algo);
        st.accel = parseAccel("bvh");
        st.iterations = 1;
        st.seed = first + k;
        st.mapping.id = parseMapping(mapping ? mapping : "");
        const Image img = renderProgressive(s, st).image;
        for (size_t i = 0; i < n; ++i) sum[i] += img.rgb[i], sum2[i] += double(img.rgb[i]) * img.rgb[i];
    }
    e.mean.resize(n);
    e.varianceOfMean.resize(n);
    for (size_t i = 0; i < n; ++i) {
        e.mean[i] = sum[i] / renders;
        e.varianceOfMean[i] = std::max(0.0, sum2[i] / renders - e.mean[i] * e.mean[i]) / (renders - 1.0);
    }
    return e;
}

// The multi-kernel camera pass stores the contributions of NEE and the connections before it adds them,
// so g++ cannot fuse their multiply-adds as it does inside traceCameraPath: the same samples, rounded
// differently. Same seed: the same rays, values within rounding; other seeds: block z-tests against the
// reference from per-pixel variances (Sidak threshold at family-wise alpha 1e-3).
TEST(MappingsBidir, MultiKernelMappingsComputeTheReferenceEstimator) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 32;
    s.camera.height = 24;
    for (const Case& c : {Case{"lvc-bpt", "lvc-bpt-mk"}, Case{"vcm", "vcm-mk"}}) {
        const RenderResult ref = render(s, c.algo, nullptr);
        for (uint32_t pool : {0u, 96u}) {
            const RenderResult r = render(s, c.algo, c.mapping, pool);
            const std::string what = std::string(c.mapping) + " pool " + std::to_string(pool);
            EXPECT_EQ(ref.stats.rays, r.stats.rays) << what;
            EXPECT_EQ(ref.stats.shadowRays, r.stats.shadowRays) << what;
            size_t apart = 0;
            for (size_t i = 0; i < ref.image.rgb.size(); ++i) {
                const float a = ref.image.rgb[i], b = r.image.rgb[i];
                apart += std::fabs(a - b) > 1e-4f * (std::fabs(a) + std::fabs(b)) + 1e-7f;
            }
            EXPECT_EQ(apart, 0u) << what << ": values beyond rounding of the reference";
        }
        const uint32_t renders = 48;
        const PixelEstimate a = seedEstimate(s, c.algo, nullptr, 1000, renders);
        const PixelEstimate b = seedEstimate(s, c.algo, c.mapping, 5000, renders);
        const BlockTestResult t = blockZTest(a.mean, a.varianceOfMean, b.mean, &b.varianceOfMean, a.width, a.height, 8);
        ASSERT_GT(t.blocks, 0);
        EXPECT_LT(t.maxAbsZ, sidakThreshold(1e-3, t.blocks)) << c.mapping << ": " << t.worst;
    }
}

void validateMapping(const char* algorithm, const char* mapping, uint32_t kernels) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(algorithm);
    st.mapping.id = parseMapping(mapping);
    st.mapping.kernels = kernels;
    st.iterations = 1;
    validateSettings(st);
}

TEST(MappingsBidir, MappingOfAnotherAlgorithmIsRejected) {
    EXPECT_THROW(validateMapping("bpt", "vcm-sk", 0), std::invalid_argument);
    EXPECT_THROW(validateMapping("vcm", "naive-bpt", 0), std::invalid_argument);
    EXPECT_THROW(validateMapping("pt", "ppm", 0), std::invalid_argument);
    EXPECT_THROW(validateMapping("lvc-bpt", "lvc-bpt-sk", 2), std::invalid_argument);
    EXPECT_THROW(validateMapping("vcm", "lvc-bpt-mk", 0), std::invalid_argument);
    EXPECT_NO_THROW(validateMapping("sppm", "sppm", 0));
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 16;
    s.camera.height = 16;
    RenderSettings st;
    st.algorithm = parseAlgorithm("vcm");
    st.iterations = 1;
    st.mapping.id = parseMapping("vcm-sk");
    st.mapping.pathsPerFrame = 100;  // a frame is one iteration of 256 paths
    EXPECT_THROW(renderProgressive(s, st), std::invalid_argument);
}

const KernelStats& kernel(const MappingStats& m, const std::string& name) {
    for (const KernelStats& k : m.kernels)
        if (k.name == name) return k;
    throw std::runtime_error("no kernel " + name);
}

// NaiveBPT's two loops (thesis line 4190): a warp's loop lasts until its longest sub-path ends, so the
// lanes alive at depth d fall with d; the persistent lanes of LVC-BPTsk / VCMsk take a new path when theirs
// ends and stay near 100 % until the queue drains (RegenerationPTsk).
TEST(MappingsBidir, NaiveBptUtilizationFallsWithDepth) {
    warningsQuiet() = true;
    Scene s = loadScene("smallvcm:1");
    s.camera.width = 64;
    s.camera.height = 64;
    const RenderResult naive = render(s, "bpt", "naive-bpt", 0, 1);
    const RenderResult lvc = render(s, "lvc-bpt", "lvc-bpt-sk", 1024, 1);
    const RenderResult vcm = render(s, "vcm", "vcm-sk", 1024, 1);
    for (const char* loop : {"bpt:light", "bpt:camera"}) {
        const KernelStats& k = kernel(naive.stats.mapping, loop);
        ASSERT_GE(k.perStep.size(), 5u) << loop;
        EXPECT_DOUBLE_EQ(KernelStats::utilization(k.perStep[0]), 1.0) << loop;
        for (size_t d = 1; d < 5; ++d)
            EXPECT_LE(KernelStats::utilization(k.perStep[d]), KernelStats::utilization(k.perStep[d - 1])) << loop;
        EXPECT_LT(KernelStats::utilization(k.perStep[4]), 0.75) << loop;
    }
    const double naiveCamera = KernelStats::utilization(kernel(naive.stats.mapping, "bpt:camera").total);
    const double naiveLight = KernelStats::utilization(kernel(naive.stats.mapping, "bpt:light").total);
    for (const RenderResult* r : {&lvc, &vcm}) {
        EXPECT_GT(KernelStats::utilization(kernel(r->stats.mapping, "camera").total), naiveCamera + 0.1);
        EXPECT_GT(KernelStats::utilization(kernel(r->stats.mapping, "light").total), naiveLight + 0.1);
        EXPECT_EQ(kernel(r->stats.mapping, "light").launches, 1u);
        EXPECT_EQ(kernel(r->stats.mapping, "prepare").launches, 1u);
    }
}

}  // namespace
}  // namespace rl
