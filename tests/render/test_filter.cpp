// Pixel reconstruction filters (core/filter.h): the camera's filter importance sampling integrates the filter,
// light-tracing splats sum to one where the filter is a partition of unity, a constant (white furnace) image
// stays constant with every filter and estimator, pt, lt and bpt converge to the same tent-filtered image, and
// a tent image differs from a box image (the negative control). Tolerances from the estimators' variances.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/filter.h"
#include "render/bidir/light_subpath.h"
#include "render/driver/driver.h"
#include "stats_util.h"

namespace rl {
namespace {

std::vector<PixelFilter> everyFilter() {
    return {makePixelFilter(FilterType::Box),      makePixelFilter(FilterType::Box, 1.5f),
            makePixelFilter(FilterType::Tent),     makePixelFilter(FilterType::Tent, 2.f),
            makePixelFilter(FilterType::Gaussian), makePixelFilter(FilterType::Gaussian, 2.f, 0.5f),
            makePixelFilter(FilterType::Mitchell), makePixelFilter(FilterType::Mitchell, 1.5f)};
}

// E[w] = 1 and E[w x^2] = integral f1 x^2 / integral f1 under u ~ U[0, 1). Stratified midpoint sums over N
// strata of a function of bounded variation V err by at most V / N. On each half x^2 is monotone in u and w is
// nearly constant (|w| ~ integral |f1| / integral f1 < 1.2, small jumps at the table's bins), so V < 2 * 1.2 *
// r^2 + 2 < 20 for these radii (<= 2): N = 2^16 bounds the error by 3e-4, under the 1e-3 asserted.
TEST(PixelFilter, ImportanceSamplingIntegratesTheFilter) {
    constexpr int kN = 1 << 16;
    for (const PixelFilter& f : everyFilter()) {
        double w = 0.0, wx2 = 0.0, negative = 0.0;
        for (int i = 0; i < kN; ++i) {
            float weight = 0.f;
            const float x = f.sample1((float(i) + 0.5f) / kN, weight);
            ASSERT_LE(std::fabs(x), f.radius) << nameOf(f.type);
            w += weight, wx2 += double(weight) * x * x, negative += weight < 0.f;
        }
        double fx2 = 0.0, fsum = 0.0;  // the filter's own second moment, by a fine midpoint sum
        const int m = 1 << 20;
        for (int i = 0; i < m; ++i) {
            const double x = -f.radius + (i + 0.5) * 2.0 * f.radius / m, v = f.eval1(float(x));
            fx2 += v * x * x, fsum += v;
        }
        EXPECT_NEAR(w / kN, 1.0, 1e-3) << nameOf(f.type) << " radius " << f.radius;
        EXPECT_NEAR(wx2 / kN, fx2 / fsum, 1e-3) << nameOf(f.type) << " radius " << f.radius;
        EXPECT_EQ(negative > 0, f.type == FilterType::Mitchell) << nameOf(f.type) << ": negative lobes";
    }
    // Box and tent are sampled exactly: every weight is 1.
    for (FilterType t : {FilterType::Box, FilterType::Tent}) {
        const PixelFilter f = makePixelFilter(t);
        for (float u : {0.f, 0.1f, 0.5f, 0.77f, 0.99999f}) {
            float weight = 0.f;
            f.sample1(u, weight);
            EXPECT_EQ(weight, 1.f) << nameOf(t);
        }
    }
}

// Box, tent and Mitchell-Netravali are partitions of unity: the splat weights of any point sum to 1.
TEST(PixelFilter, SplatWeightsSumToOne) {
    Camera cam;
    cam.width = cam.height = 16;
    for (const PixelFilter& f :
         {makePixelFilter(FilterType::Box), makePixelFilter(FilterType::Box, 1.f), makePixelFilter(FilterType::Tent),
          makePixelFilter(FilterType::Tent, 2.f), makePixelFilter(FilterType::Mitchell)}) {
        cam.filter = f;
        for (Vec2 r : {Vec2(8.f, 8.f), Vec2(7.3f, 8.61f), Vec2(5.01f, 9.99f), Vec2(8.25f, 8.75f)}) {
            double sum = 0.0;
            int pixels = 0;
            auto splat = [&](uint32_t, const Vec3& v) { sum += v.x, ++pixels; };
            splatFiltered(cam, r, Vec3(1.f), splat);
            EXPECT_NEAR(sum, 1.0, 1e-5) << nameOf(f.type) << " radius " << f.radius << " at " << r.x << "," << r.y;
            EXPECT_LE(pixels, int(std::pow(2.f * f.radius + 1.f, 2.f))) << nameOf(f.type);
        }
    }
}

TEST(PixelFilter, RefusesRadiiOutOfRange) {
    EXPECT_THROW(makePixelFilter(FilterType::Tent, 9.f), std::invalid_argument);
    EXPECT_THROW(makePixelFilter(FilterType::Gaussian, 1.f, 0.f), std::invalid_argument);
    EXPECT_THROW(makePixelFilter(FilterType::Tent, NAN), std::invalid_argument);
}

// Per iteration, each frame's block sums (block x block pixels): their mean and the variance of that mean from
// the iterations' spread, so that splats shared by neighbouring pixels (correlated pixels) are accounted for.
PixelEstimate blockEstimate(const Scene& s, RenderSettings st, uint32_t iterations, int block) {
    st.threads = 0;
    IterationRenderer r(s, st);
    PixelMoments moments(r.width() / block, r.height() / block);
    std::vector<float> frame;
    std::vector<double> blocks(size_t(r.width() / block) * (r.height() / block) * 3);
    for (uint32_t it = 0; it < iterations; ++it) {
        r.iterate(it, frame);
        std::fill(blocks.begin(), blocks.end(), 0.0);
        for (int y = 0; y < r.height() / block * block; ++y)
            for (int x = 0; x < r.width() / block * block; ++x)
                for (int c = 0; c < 3; ++c)
                    blocks[(size_t(y / block) * (r.width() / block) + x / block) * 3 + c] +=
                        frame[(size_t(y) * r.width() + x) * 3 + c];
        moments.add(blocks);
    }
    return moments.estimate();
}

RenderSettings algo(const char* name, uint32_t seed) {
    RenderSettings st;
    st.algorithm = parseAlgorithm(name);
    st.seed = seed;
    return st;
}

// Largest |z| between two block estimates (each block and channel one test).
double maxAbsZ(const PixelEstimate& a, const PixelEstimate& b, int& tests) {
    const BlockTestResult r = blockZTest(a.mean, a.varianceOfMean, b.mean, &b.varianceOfMean, a.width, a.height, 1);
    tests = r.blocks;
    return r.maxAbsZ;
}

// Per iteration, the mean of the image's border ring (one pixel wide) and of its interior: their means over
// the iterations and the variances of those means from the iterations' spread.
PixelEstimate borderAndInterior(const Scene& s, RenderSettings st, uint32_t iterations) {
    st.threads = 0;
    IterationRenderer r(s, st);
    PixelMoments moments(2, 1);
    std::vector<float> frame;
    for (uint32_t it = 0; it < iterations; ++it) {
        r.iterate(it, frame);
        std::vector<double> sums(6, 0.0);
        double count[2] = {0, 0};
        for (int y = 0; y < r.height(); ++y)
            for (int x = 0; x < r.width(); ++x) {
                const int region = x == 0 || y == 0 || x == r.width() - 1 || y == r.height() - 1 ? 0 : 1;
                ++count[region];
                for (int c = 0; c < 3; ++c) sums[region * 3 + c] += frame[(size_t(y) * r.width() + x) * 3 + c];
            }
        for (int i = 0; i < 6; ++i) sums[i] /= count[i / 3];
        moments.add(sums);
    }
    return moments.estimate();
}

// White furnace of albedo 1/2 and at most D = 4 segments: L = sum_{k < D} a^k in every pixel, on the border
// as inside (a border pixel's filter reaches outside the image: light tracing must splat from there too).
TEST(PixelFilter, WhiteFurnaceStaysConstant) {
    Scene s = smallScene("furnace:0.5", 12);
    const uint32_t depth = 4;
    double expected = 0.0;
    for (uint32_t k = 0; k < depth; ++k) expected += std::pow(0.5, k);
    // filters x estimators x (region, channel), and pt with throughput roulette (Mitchell's negative weights)
    const double threshold = sidakThreshold(1e-3, (3 * 3 + 1) * 6);
    for (FilterType t : {FilterType::Tent, FilterType::Gaussian, FilterType::Mitchell})
        for (const char* a : {"pt", "lt", "bpt", "pt-throughput-rr"}) {
            const bool throughputRr = std::string(a) == "pt-throughput-rr";
            if (throughputRr && t != FilterType::Mitchell) continue;
            s.camera.filter = makePixelFilter(t);
            RenderSettings st = algo(throughputRr ? "pt" : a, 5);
            st.maxDepth = depth;
            if (throughputRr) st.rr = RouletteRule::Throughput, st.rrDepth = 1;
            const PixelEstimate e = borderAndInterior(s, st, 128);
            for (size_t i = 0; i < e.mean.size(); ++i) {
                const double se = std::sqrt(e.varianceOfMean[i]), d = std::fabs(e.mean[i] - expected);
                EXPECT_TRUE(se > 0 ? d / se < threshold : d < 1e-5)
                    << a << " with " << nameOf(t) << (i < 3 ? ": border " : ": interior ") << e.mean[i] << " vs "
                    << expected << " (standard error " << se << ")";
            }
        }
}

// The diffuse Cornell box of SmallVCM scene 1 (area light): light tracing cannot see specular surfaces.
Scene diffuseBox(int size) {
    Scene s = smallScene("smallvcm:1", size);
    for (Material& m : s.materials)
        if (isPurelySpecular(m)) {
            m.type = BsdfType::Diffuse;
            m.diffuse = Vec3(0.5f);
        }
    return s;
}

// pt (filter importance sampling), lt (splatting) and bpt (both) reconstruct the same tent-filtered image;
// the same test tells a box image from it (its negative control: the filter is not ignored).
TEST(PixelFilter, PtLtBptAgreeWithTent) {
    Scene s = diffuseBox(24);
    const int block = 2;
    s.camera.filter = makePixelFilter(FilterType::Tent);
    const PixelEstimate pt = blockEstimate(s, algo("pt", 3), 1024, block);
    const PixelEstimate lt = blockEstimate(s, algo("lt", 4), 1024, block);
    const PixelEstimate bpt = blockEstimate(s, algo("bpt", 5), 256, block);
    int tests = 0;
    const double zLt = maxAbsZ(lt, pt, tests), threshold = sidakThreshold(1e-3, tests);
    EXPECT_LT(zLt, threshold) << "lt vs pt, tent";
    EXPECT_LT(maxAbsZ(bpt, pt, tests), threshold) << "bpt vs pt, tent";
    s.camera.filter = makePixelFilter(FilterType::Box);
    const PixelEstimate ptBox = blockEstimate(s, algo("pt", 6), 1024, block);
    EXPECT_GT(maxAbsZ(ptBox, pt, tests), threshold) << "a box image passes for a tent image";
    std::printf("max z: lt vs pt %.2f, threshold %.2f over %d tests\n", zLt, threshold, tests);
}

}  // namespace
}  // namespace rl
