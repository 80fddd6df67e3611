// The Owen-scrambled Sobol sampler (core/sobol.h, --sampler sobol): the generator against Sobol's
// recurrence, the (0, m, 2)-net property of every power-of-two prefix of a pixel's points (an exact
// test), uniformity across pixels and independence of dimension pairs (chi-square, correlation).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"

using namespace rl;

namespace {

// Sobol's recurrence for direction numbers m_k from a primitive polynomial of degree s with inner
// coefficients a (bits) and initial m_1..m_s, as Joe and Kuo's files give them; 0.32 fixed point.
std::vector<uint32_t> directionNumbers(uint32_t s, uint32_t a, std::vector<uint32_t> m) {
    for (uint32_t k = s; k < 32; ++k) {
        uint32_t next = m[k - s] ^ (m[k - s] << s);
        for (uint32_t j = 1; j < s; ++j)
            if ((a >> (s - 1 - j)) & 1u) next ^= m[k - j] << j;
        m.push_back(next);
    }
    std::vector<uint32_t> v(32);
    for (uint32_t k = 0; k < 32; ++k) v[k] = m[k] << (31 - k);
    return v;
}

Sampler sobolAt(uint32_t seed, uint32_t iteration, uint32_t pixel, uint32_t dimension) {
    return Sampler(seed, iteration, pixel, dimension, SamplerKind::Sobol);
}

// Wilson-Hilferty: chi-square with k degrees of freedom as a standard normal z.
double chiSquareZ(double chi2, double k) {
    const double a = 2.0 / (9.0 * k);
    return (std::cbrt(chi2 / k) - (1.0 - a)) / std::sqrt(a);
}

}  // namespace

TEST(Sobol, SecondDimensionFollowsJoeKuoRecurrence) {
    // new-joe-kuo-6.21201, dimension 2: s = 1, a = 0, m = {1}.
    const std::vector<uint32_t> v = directionNumbers(1, 0, {1});
    for (uint32_t i = 0; i < 4096; ++i) {
        uint32_t x = 0;
        for (uint32_t k = 0; k < 32; ++k)
            if ((i >> k) & 1u) x ^= v[k];
        ASSERT_EQ(sobolDimension1(i), x) << "index " << i;
    }
    // The textbook values of the unscrambled sequence.
    const double expected[8] = {0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
    for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(sobolDimension1(i) / 4294967296.0, expected[i]);
    EXPECT_EQ(reverseBits32(1u), 0x80000000u);
    EXPECT_EQ(reverseBits32(0x12345678u), 0x1e6a2c48u);
}

TEST(Sobol, ScrambleIsABijectionThatKeepsPrefixes) {
    // Owen scrambling maps each dyadic interval [j 2^-k, (j+1) 2^-k) onto one of the same length: the top
    // k bits of the output depend on the top k bits of the input alone, and the map is one to one.
    for (uint32_t seed : {1u, 0xdeadbeefu}) {
        std::vector<bool> seen(1u << 12, false);
        for (uint32_t x = 0; x < (1u << 12); ++x) {
            uint32_t y = nestedUniformScramble(x << 20, seed);
            uint32_t top = y >> 20;
            EXPECT_FALSE(seen[top]);
            seen[top] = true;
            // Low bits of the input never change the top 12 bits of the output.
            EXPECT_EQ(nestedUniformScramble((x << 20) | 0xfffffu, seed) >> 20, top);
        }
    }
}

TEST(Sobol, EveryPowerOfTwoPrefixIsStratifiedInEveryElementaryInterval) {
    // The first 2^m points of one pixel's dimension pair put exactly one point in each of the 2^m cells of
    // every grid 2^a x 2^(m-a): the (0, m, 2)-net property that shuffling and scrambling must keep.
    for (uint32_t pixel : {0u, 77u, 123456u})
        for (uint32_t pair : {0u, 1u, 5u})
            for (uint32_t m = 1; m <= 10; ++m) {
                const uint32_t n = 1u << m;
                std::vector<uint32_t> xs(n), ys(n);
                for (uint32_t i = 0; i < n; ++i) {
                    Sampler s = sobolAt(3, i, pixel, 2 * pair);
                    const float x = s.next(), y = s.next();
                    ASSERT_TRUE(x >= 0.f && x < 1.f && y >= 0.f && y < 1.f);
                    xs[i] = uint32_t(x * 16777216.f), ys[i] = uint32_t(y * 16777216.f);  // the 24 bits
                }
                for (uint32_t a = 0; a <= m; ++a) {
                    std::vector<int> count(n, 0);
                    for (uint32_t i = 0; i < n; ++i)
                        count[(xs[i] >> (24 - a)) << (m - a) | (ys[i] >> (24 - (m - a)))]++;
                    for (uint32_t c = 0; c < n; ++c)
                        ASSERT_EQ(count[c], 1) << "pixel " << pixel << " pair " << pair << " m " << m << " grid 2^" << a
                                               << " x 2^" << m - a << " cell " << c;
                }
            }
}

TEST(Sobol, UniformAcrossPixelsAndIndependentAcrossPairs) {
    // One iteration over many pixels: each pixel's scramble is independent, so the points are i.i.d.
    // uniform; the bound z < 5 flags structure (a shared scramble gives z in the thousands).
    const int bins = 32, n = 1 << 17;
    for (uint32_t iteration : {0u, 1u, 1000u}) {
        std::vector<long> count(size_t(bins) * bins, 0);
        for (int p = 0; p < n; ++p) {
            Sampler s = sobolAt(9, iteration, uint32_t(p), 4);
            const float x = s.next(), y = s.next();
            count[size_t(int(x * bins)) * bins + size_t(int(y * bins))]++;
        }
        const double e = double(n) / (bins * bins);
        double chi2 = 0;
        for (long c : count) chi2 += (c - e) * (c - e) / e;
        EXPECT_LT(chiSquareZ(chi2, bins * bins - 1), 5.0) << "iteration " << iteration;
    }
    // Within one pixel, dimension 0 against dimension 2 (different pairs) and 1 against 3 over 4096
    // iterations: Pearson correlation within 5 standard errors (1 / sqrt(n)) of 0.
    const int iters = 4096;
    for (uint32_t pixel : {5u, 999u}) {
        double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
        for (int i = 0; i < iters; ++i) {
            Sampler s = sobolAt(1, uint32_t(i), pixel, 0);
            const double x = s.next();
            s.next();
            const double y = s.next();
            sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
        }
        const double cov = sxy / iters - sx / iters * sy / iters;
        const double r =
            cov / std::sqrt((sxx / iters - sx * sx / iters / iters) * (syy / iters - sy * sy / iters / iters));
        EXPECT_LT(std::fabs(r), 5.0 / std::sqrt(double(iters))) << "pixel " << pixel;
    }
}

TEST(Sobol, PureFunctionOfTheKeyAndPairedByNext2D) {
    // Starting at a dimension gives what walking there gives (the mappings store only the dimension).
    Sampler walk = sobolAt(4, 17, 321, 0);
    for (uint32_t d = 0; d < 40; ++d) {
        const float w = walk.next();
        EXPECT_EQ(sobolAt(4, 17, 321, d).next(), w) << "dimension " << d;
    }
    // next2D skips to an even dimension with Sobol and keeps TEA's sequence unchanged.
    Sampler s = sobolAt(4, 17, 321, 3);
    float u0, u1;
    s.next2D(u0, u1);
    EXPECT_EQ(s.dimension, 6u);
    EXPECT_EQ(u0, sobolAt(4, 17, 321, 4).next());
    Sampler t(4, 17, 321, 3), t2(4, 17, 321, 3);
    t.next2D(u0, u1);
    EXPECT_EQ(t.dimension, 5u);
    EXPECT_EQ(u0, t2.next());
    EXPECT_EQ(u1, t2.next());
    // Each key component changes the numbers.
    EXPECT_NE(sobolAt(4, 17, 321, 2).next(), sobolAt(5, 17, 321, 2).next());
    EXPECT_NE(sobolAt(4, 17, 321, 2).next(), sobolAt(4, 18, 321, 2).next());
    EXPECT_NE(sobolAt(4, 17, 321, 2).next(), sobolAt(4, 17, 322, 2).next());
    EXPECT_NE(sobolAt(4, 17, 321, 2).next(), sobolAt(4, 17, 321, 4).next());
}
