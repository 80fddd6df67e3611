// Photon search structures (render/photon/photon_search.h): exact range queries of the kd-trees and the full
// grid against brute force, the unbiasedness and uniform choice of the Rectified Stochastic Hash Grid (thesis
// 4.5.2), the order bias of the original stochastic grid, statistics and edge cases. Deterministic: fixed seeds;
// tolerances come from sample variances and Sidak-corrected quantiles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "render/photon/photon_search.h"
#include "stats_util.h"

namespace rl {
namespace {

constexpr float kRadius = 0.05f;  // build radius: cells of 0.1

struct Visit {
    uint32_t photon;
    float weight;
    bool operator<(const Visit& o) const { return photon < o.photon; }
    bool operator==(const Visit& o) const { return photon == o.photon && weight == o.weight; }
    friend std::ostream& operator<<(std::ostream& os, const Visit& v) { return os << v.photon << ":" << v.weight; }
};

std::vector<Visit> collect(const PhotonSearchView& v, const Vec3& p, float r, const std::vector<Vec3>& pos) {
    std::vector<Visit> out;
    v.query(p, r, pos.data(), [&](uint32_t j, float w) { out.push_back({j, w}); });
    return out;
}

std::vector<Visit> bruteForce(const Vec3& p, float r, const std::vector<Vec3>& pos) {
    std::vector<Visit> out;
    for (uint32_t j = 0; j < pos.size(); ++j)
        if (photonInRange(pos[j], p, r * r)) out.push_back({j, 1.f});
    return out;
}

float uniform(std::mt19937& g, float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(g); }
Vec3 uniformPoint(std::mt19937& g, float lo, float hi) {
    return {uniform(g, lo, hi), uniform(g, lo, hi), uniform(g, lo, hi)};
}

struct Cloud {
    std::string name;
    float radius = kRadius;
    std::vector<Vec3> photons, queries;
};

// Uniform, clustered (blobs down to far below a cell), duplicated points, and photons and queries on the cell
// lattice (multiples of 2r, and half-way: distances of exactly r), photons within ulps of distance r, a sparse cloud
// (an 8-slot table: the 8 cells of a query often share slots, which must be visited once), plus a few non-finite
// photons.
std::vector<Cloud> testClouds() {
    std::mt19937 g(7);
    std::vector<Cloud> clouds(6);
    clouds[0].name = "uniform";
    for (int i = 0; i < 20000; ++i) clouds[0].photons.push_back(uniformPoint(g, -1.f, 1.f));
    clouds[1].name = "clustered";
    for (int c = 0; c < 12; ++c) {
        Vec3 centre = uniformPoint(g, -1.f, 1.f);
        float sigma = kRadius * std::pow(10.f, uniform(g, -3.f, 0.5f));
        std::normal_distribution<float> n(0.f, sigma);
        for (int i = 0; i < 1500; ++i) clouds[1].photons.push_back(centre + Vec3(n(g), n(g), n(g)));
    }
    clouds[2].name = "duplicated";
    for (int i = 0; i < 40; ++i) {
        Vec3 x = uniformPoint(g, -0.3f, 0.3f);
        for (int k = 0; k < 100; ++k) clouds[2].photons.push_back(x);
    }
    clouds[3].name = "lattice";
    const float a = 2.f * kRadius;
    for (int x = -6; x <= 6; ++x)
        for (int y = -6; y <= 6; ++y)
            for (int z = -6; z <= 6; ++z) {
                clouds[3].photons.push_back(Vec3(x * a, y * a, z * a));
                clouds[3].photons.push_back(Vec3(x * a, (y + 0.5f) * a, z * a));
                clouds[3].queries.push_back(Vec3((x + 0.5f) * a, (y + 0.5f) * a, z * a));
                clouds[3].queries.push_back(Vec3(x * a, y * a, (z + 0.5f) * a));
            }
    // Queries whose box [p - r, p + r], rounded, reaches 3 cells on an axis, with photons within 4 ulps of
    // p +- r there, kept where photonInRange accepts one in an end cell: 2 cells per axis would miss it. (Such
    // cases exist at this radius, at cell centres far from the origin; none at kRadius.)
    clouds[4].name = "rounding";
    clouds[4].radius = 0.3f;
    const float r4 = clouds[4].radius, invCell4 = 1.f / (2.f * r4);
    while (clouds[4].queries.size() < 40) {
        Vec3 p = uniformPoint(g, -600.f, 600.f);
        int axis = int(g() % 3);
        p[axis] = (int(g() % 2001) - 1000 + 0.5f) * 2.f * r4;
        int32_t lo = gridCoord(p[axis] - r4, invCell4), hi = gridCoord(p[axis] + r4, invCell4);
        if (hi - lo != 2) continue;
        std::vector<Vec3> near;
        bool endCell = false;
        for (float side : {-r4, r4}) {
            Vec3 x = p;
            x[axis] += side;
            for (int k = 0; k < 4; ++k) x[axis] = std::nextafter(x[axis], -kInfinity);
            for (int k = 0; k < 9; ++k, x[axis] = std::nextafter(x[axis], kInfinity)) {
                near.push_back(x);
                int32_t c = gridCoord(x[axis], invCell4);
                endCell |= (c == lo || c == hi) && photonInRange(x, p, r4 * r4);
            }
        }
        if (!endCell) continue;
        clouds[4].queries.push_back(p);
        clouds[4].photons.insert(clouds[4].photons.end(), near.begin(), near.end());
    }
    clouds[5].name = "sparse";
    for (int i = 0; i < 4; ++i) {
        Vec3 x = uniformPoint(g, -1.f, 1.f);
        clouds[5].photons.push_back(x);
        clouds[5].photons.push_back(x + uniformPoint(g, -kRadius, kRadius));
    }
    for (Cloud& c : clouds) {
        for (int i = 0; i < 300; ++i) c.queries.push_back(uniformPoint(g, -1.1f, 1.1f));
        for (int i = 0; i < 300; ++i) c.queries.push_back(c.photons[g() % c.photons.size()]);
        for (int i = 0; i < 100; ++i) c.queries.push_back(c.photons[g() % c.photons.size()] + Vec3(kRadius, 0, 0));
        c.photons.push_back(Vec3(NAN, 0.f, 0.f));
        c.photons.push_back(Vec3(0.f, kInfinity, 0.f));
    }
    return clouds;
}

struct Config {
    PhotonGridType type;
    PhotonQueryMode mode;
    KdTreeBuild kd;
    const char* name;
};
const Config kExactConfigs[] = {
    {PhotonGridType::Full, PhotonQueryMode::Naive, KdTreeBuild::MedianSplit, "full/naive"},
    {PhotonGridType::Full, PhotonQueryMode::While, KdTreeBuild::MedianSplit, "full/while"},
    {PhotonGridType::KdTree, PhotonQueryMode::While, KdTreeBuild::MedianSplit, "kd/median"},
    {PhotonGridType::KdTree, PhotonQueryMode::While, KdTreeBuild::SlidingMidpoint, "kd/sliding"},
};

// (1) Exactly the brute-force set, each photon once. Grids clamp larger radii to the build radius.
TEST(PhotonSearch, ExactStructuresMatchBruteForce) {
    for (const Cloud& cloud : testClouds())
        for (const Config& c : kExactConfigs) {
            PhotonSearch s;
            s.build(c.type, c.mode, cloud.photons.data(), uint32_t(cloud.photons.size()), cloud.radius, 1, 0, c.kd);
            PhotonSearchView v = s.view();
            size_t found = 0;
            for (float r : {cloud.radius, 0.37f * cloud.radius, 2.5f * cloud.radius}) {
                float expected = c.type == PhotonGridType::KdTree ? r : std::min(r, cloud.radius);
                for (const Vec3& q : cloud.queries) {
                    std::vector<Visit> got = collect(v, q, r, cloud.photons);
                    std::sort(got.begin(), got.end());
                    std::vector<Visit> want = bruteForce(q, expected, cloud.photons);
                    ASSERT_EQ(got, want) << cloud.name << " " << c.name << " r " << r << " at " << q.x << " " << q.y
                                         << " " << q.z;
                    found += got.size();
                }
            }
            EXPECT_GT(found, cloud.queries.size() / 2) << cloud.name << " " << c.name;  // the queries do find photons
        }
}

// Algorithm 2: both query modes visit the same photons with the same weights in the same order.
TEST(PhotonSearch, NaiveAndWhileQueriesAgree) {
    for (const Cloud& cloud : testClouds())
        for (PhotonGridType t :
             {PhotonGridType::Full, PhotonGridType::StochasticRectified, PhotonGridType::StochasticOriginal}) {
            PhotonSearch s;
            s.build(t, PhotonQueryMode::Naive, cloud.photons.data(), uint32_t(cloud.photons.size()), cloud.radius, 3,
                    5);
            PhotonSearchView naive = s.view(), loop = s.view();
            loop.mode = PhotonQueryMode::While;
            for (const Vec3& q : cloud.queries)
                ASSERT_EQ(collect(naive, q, cloud.radius, cloud.photons), collect(loop, q, cloud.radius, cloud.photons))
                    << cloud.name << " type " << int(t);
        }
}

// Sliding midpoint on photons that halve their spacing 200 times: nodes at kKdMaxDepth become leaves.
TEST(PhotonSearch, DeepSlidingMidpointTreeStaysExact) {
    std::vector<Vec3> pos;
    for (int k = 0; k < 200; ++k) pos.push_back(Vec3(std::ldexp(1.f, -k), 0.f, 0.f));
    for (int k = 0; k < 50; ++k) pos.push_back(Vec3(0.f));
    PhotonSearch s;
    s.build(PhotonGridType::KdTree, PhotonQueryMode::While, pos.data(), uint32_t(pos.size()), 0.1f, 0, 0,
            KdTreeBuild::SlidingMidpoint);
    for (float r : {1e-30f, 1e-6f, 0.01f, 0.3f, 2.f})
        for (float x : {0.f, 1e-20f, 1e-5f, 0.1f, 0.5f, 1.f}) {
            std::vector<Visit> got = collect(s.view(), Vec3(x, 0, 0), r, pos);
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, bruteForce(Vec3(x, 0, 0), r, pos)) << "r " << r << " x " << x;
        }
}

// ---------------------------------------------------------------------------------------------------
// Stochastic grids

double photonValue(uint32_t j) { return 1.0 + 0.5 * std::sin(0.7 * j); }

// Upper alpha-quantile of chi-square with k degrees of freedom (Wilson-Hilferty; conservative in the far tail).
double chiSquareQuantile(int k, double alpha) {
    double z = normalTwoSidedQuantile(2.0 * alpha), h = 2.0 / (9.0 * k);
    return k * std::pow(1.0 - h + z * std::sqrt(h), 3.0);
}

struct SlotTally {
    uint32_t slot;
    std::vector<uint32_t> members;  // photons of the slot, ascending
    std::vector<uint32_t> chosen;   // times each member was kept
    double sum = 0, sum2 = 0;       // of count * f(kept)
};

struct ChoiceTest {
    int slots = 0, chiFailures = 0, meanFailures = 0, queryFailures = 0;
    double worstQueryZ = 0;
    double rankZ = 0;  // pooled z of the kept photon's arrival rank in its cell: order bias shows here first
};

// Over `iterations` rebuilds of one cloud: per slot, chi-square of the kept photon against uniform and a
// z-test of mean(count * f(kept)) against the slot's exact sum of f; per query, a z-test of the mean of
// sum(weight * f) against the exact range sum; over all slots, the standardized arrival rank of the kept
// photon (uniform on 1..n: mean (n + 1) / 2, variance (n^2 - 1) / 12), pooled.
// concurrent: the photons are inserted by a parallelFor of one photon per task (the light pass's order on
// several threads, which depends on their timing) instead of one after the other.
void fillGrid(PhotonSearch& s, PhotonGridType type, const std::vector<Vec3>& pos, uint32_t it, bool concurrent) {
    if (!concurrent) {
        s.build(type, PhotonQueryMode::While, pos.data(), uint32_t(pos.size()), kRadius, 9, it);
        return;
    }
    uint32_t table = 1;
    while (table < pos.size()) table *= 2;
    const StochasticGridWriter w = s.beginStochastic(type, PhotonQueryMode::While, kRadius, table, 9, it, 0);
    parallelFor(
        int64_t(pos.size()), [&](int64_t i) { w.insert(pos[size_t(i)], uint32_t(i)); }, 1);
}

ChoiceTest runChoiceTest(PhotonGridType type, uint32_t iterations, bool concurrent = false) {
    std::mt19937 g(11);
    std::vector<Vec3> pos;
    for (int i = 0; i < 3000; ++i) pos.push_back(uniformPoint(g, -0.2f, 0.2f));
    std::vector<Vec3> queries;
    for (int i = 0; i < 10; ++i) queries.push_back(uniformPoint(g, -0.15f, 0.15f));

    PhotonSearch s;
    s.build(type, PhotonQueryMode::While, pos.data(), uint32_t(pos.size()), kRadius, 9, 0);
    std::vector<SlotTally> tallies;
    std::vector<uint32_t> slotIndex(s.view().grid.tableSize, kInvalidId);
    for (uint32_t j = 0; j < pos.size(); ++j) {
        uint32_t sl = s.view().grid.slotOf(pos[j]);
        if (slotIndex[sl] == kInvalidId) {
            slotIndex[sl] = uint32_t(tallies.size());
            tallies.push_back({sl, {}, {}});
        }
        tallies[slotIndex[sl]].members.push_back(j);
    }
    for (SlotTally& t : tallies) t.chosen.assign(t.members.size(), 0);
    std::vector<double> qSum(queries.size(), 0.0), qSum2(queries.size(), 0.0);

    for (uint32_t it = 0; it < iterations; ++it) {
        fillGrid(s, type, pos, it, concurrent);
        const HashGridView& grid = s.view().grid;
        for (SlotTally& t : tallies) {
            uint32_t kept = grid.keptPhoton(t.slot);
            auto at = std::lower_bound(t.members.begin(), t.members.end(), kept);
            EXPECT_TRUE(at != t.members.end() && *at == kept);
            EXPECT_EQ(grid.cellCount(t.slot), t.members.size());
            t.chosen[at - t.members.begin()]++;
            double e = grid.cellCount(t.slot) * photonValue(kept);
            t.sum += e;
            t.sum2 += e * e;
        }
        for (size_t q = 0; q < queries.size(); ++q) {
            double e = 0;
            s.view().query(queries[q], kRadius, pos.data(), [&](uint32_t j, float w) { e += w * photonValue(j); });
            qSum[q] += e;
            qSum2[q] += e * e;
        }
    }

    ChoiceTest r;
    double rankSum = 0, rankSamples = 0;
    for (const SlotTally& t : tallies) {
        double n = double(t.members.size());
        if (n < 2) continue;
        for (size_t k = 0; k < t.chosen.size(); ++k)
            rankSum += t.chosen[k] * (k + 1 - (n + 1) / 2) / std::sqrt((n * n - 1) / 12);
        rankSamples += iterations;
    }
    r.rankZ = rankSum / std::sqrt(rankSamples);
    std::vector<SlotTally*> tested;
    for (SlotTally& t : tallies)
        if (t.members.size() >= 4 && t.members.size() * 20 <= iterations) tested.push_back(&t);
    r.slots = int(tested.size());
    double alphaSlot = 1.0 - std::pow(1.0 - 1e-3, 1.0 / (2.0 * r.slots));  // family: chi-square and z per slot
    double zSlot = normalTwoSidedQuantile(alphaSlot);
    for (SlotTally* t : tested) {
        double expect = double(iterations) / t->members.size(), chi2 = 0, exact = 0;
        for (uint32_t c : t->chosen) chi2 += (c - expect) * (c - expect) / expect;
        if (chi2 > chiSquareQuantile(int(t->members.size()) - 1, alphaSlot)) r.chiFailures++;
        for (uint32_t j : t->members) exact += photonValue(j);
        double mean = t->sum / iterations, var = (t->sum2 / iterations - mean * mean) * iterations / (iterations - 1);
        double se = std::sqrt(std::max(var, 0.0) / iterations);
        if (!(std::fabs(mean - exact) <= zSlot * se)) r.meanFailures++;
    }
    double zQuery = sidakThreshold(1e-3, int(queries.size()));
    for (size_t q = 0; q < queries.size(); ++q) {
        double exact = 0;
        for (const Visit& v : bruteForce(queries[q], kRadius, pos)) exact += photonValue(v.photon);
        double mean = qSum[q] / iterations, var = (qSum2[q] / iterations - mean * mean) * iterations / (iterations - 1);
        double z = std::fabs(mean - exact) / std::sqrt(std::max(var, 0.0) / iterations);
        r.worstQueryZ = std::max(r.worstQueryZ, std::isnan(z) ? kInfinity : z);
        if (!(z <= zQuery)) r.queryFailures++;
    }
    return r;
}

// (2) Reservoir sampling keeps each photon of a cell with probability 1/count: unbiased cell and query sums.
TEST(PhotonSearch, RectifiedStochasticGridIsUniformAndUnbiased) {
    ChoiceTest r = runChoiceTest(PhotonGridType::StochasticRectified, 2000);
    ASSERT_GE(r.slots, 20);
    EXPECT_EQ(r.chiFailures, 0);
    EXPECT_EQ(r.meanFailures, 0);
    EXPECT_EQ(r.queryFailures, 0) << "worst |z| " << r.worstQueryZ;
    EXPECT_LT(std::fabs(r.rankZ), normalTwoSidedQuantile(1e-3));
}

// The same when the photons arrive concurrently, in an order set by the threads' timing (as in a light pass
// on several threads): reservoir sampling is unbiased for any arrival order.
TEST(PhotonSearch, RectifiedStochasticGridFilledConcurrentlyStaysUniformAndUnbiased) {
    ChoiceTest r = runChoiceTest(PhotonGridType::StochasticRectified, 2000, true);
    ASSERT_GE(r.slots, 20);
    EXPECT_EQ(r.chiFailures, 0);
    EXPECT_EQ(r.meanFailures, 0);
    EXPECT_EQ(r.queryFailures, 0) << "worst |z| " << r.worstQueryZ;
}

// A light pass keys vertex k of light path i as i * perPath + k; the cache's path starts turn the kept key
// into a cache entry, and a vertex the cache dropped is no photon. The original grid keeps the photon of the
// latest vertex step (the lock-step light loop's last writer), whatever the order of the inserts.
TEST(PhotonSearch, StochasticKeysNameCacheEntriesByPathAndVertex) {
    const uint32_t perPath = 4;
    const std::vector<uint32_t> pathStart = {0, 2, 5, 5};  // paths of 2, 3 and 1 vertices; path 2's was dropped
    const std::vector<Vec3> cache(5, Vec3(0.01f, 0.02f, 0.03f));
    const uint32_t keys[] = {1 * 4 + 2, 0 * 4 + 0, 1 * 4 + 0, 2 * 4 + 0, 0 * 4 + 1, 1 * 4 + 1};
    for (PhotonGridType t : {PhotonGridType::StochasticOriginal, PhotonGridType::StochasticRectified}) {
        uint32_t keptDropped = 0, rounds = t == PhotonGridType::StochasticOriginal ? 1 : 600;
        for (uint32_t it = 0; it < rounds; ++it) {
            PhotonSearch s;
            const StochasticGridWriter w = s.beginStochastic(t, PhotonQueryMode::While, kRadius, 8, 3, it, perPath);
            for (uint32_t k : keys) w.insert(cache[0], k);
            s.finishStochastic(pathStart.data());
            const HashGridView& g = s.view().grid;
            const uint32_t slot = g.slotOf(cache[0]);
            ASSERT_EQ(g.cellCount(slot), 6u);
            const uint32_t kept = g.keptPhoton(slot);
            const std::vector<Visit> found = collect(s.view(), cache[0], kRadius, cache);
            if (t == PhotonGridType::StochasticOriginal) {
                EXPECT_EQ(kept, 4u);  // path 1, vertex 2: step 2
            }
            if (kept == kInvalidId) {
                ++keptDropped;
                EXPECT_TRUE(found.empty());
            } else {
                ASSERT_LT(kept, 5u);
                EXPECT_EQ(found, (std::vector<Visit>{{kept, 6.f}}));
            }
        }
        if (t == PhotonGridType::StochasticRectified) {  // the dropped vertex is kept 1/6 of the time
            const double p = 1.0 / 6.0, se = std::sqrt(p * (1 - p) / rounds);
            EXPECT_LT(std::fabs(keptDropped / double(rounds) - p), normalTwoSidedQuantile(1e-3) * se);
        }
    }
}

// The original grid keeps the last writer, the same photon every time: the uniformity test fails everywhere.
TEST(PhotonSearch, OriginalStochasticGridFailsTheUniformityTest) {
    ChoiceTest r = runChoiceTest(PhotonGridType::StochasticOriginal, 2000);
    ASSERT_GE(r.slots, 20);
    EXPECT_EQ(r.chiFailures, r.slots);
    EXPECT_GT(r.rankZ, 5.0);
}

// (3) Photons later in the array (longer light paths, written last on a GPU) carry more power: the original
// grid's estimate of a query's sum is biased upward, the rectified one's is not. D = estimate - exact over
// fresh clouds; z = mean(D) / standard error.
double orderBiasZ(PhotonGridType type, uint32_t iterations) {
    double sum = 0, sum2 = 0;
    const Vec3 p(0.01f, -0.02f, 0.03f);
    std::vector<Vec3> pos(400);
    PhotonSearch s;
    for (uint32_t it = 0; it < iterations; ++it) {
        std::mt19937 g(1000 + it);
        for (Vec3& x : pos) x = p + uniformPoint(g, -2.f * kRadius, 2.f * kRadius);
        auto power = [&](uint32_t j) { return j < pos.size() / 2 ? 1.0 : 3.0; };
        s.build(type, PhotonQueryMode::While, pos.data(), uint32_t(pos.size()), kRadius, 4, it);
        double d = 0;
        s.view().query(p, kRadius, pos.data(), [&](uint32_t j, float w) { d += w * power(j); });
        for (const Visit& v : bruteForce(p, kRadius, pos)) d -= power(v.photon);
        sum += d;
        sum2 += d * d;
    }
    double mean = sum / iterations, var = (sum2 / iterations - mean * mean) * iterations / (iterations - 1);
    return mean / std::sqrt(var / iterations);
}

TEST(PhotonSearch, OriginalStochasticGridIsBiasedByArrivalOrder) {
    double rectified = orderBiasZ(PhotonGridType::StochasticRectified, 1500);
    double original = orderBiasZ(PhotonGridType::StochasticOriginal, 1500);
    EXPECT_LT(std::fabs(rectified), sidakThreshold(1e-3, 1)) << "rectified z " << rectified;
    EXPECT_GT(original, 5.0) << "original z " << original;
}

// ---------------------------------------------------------------------------------------------------
// (4) Statistics and layout

TEST(PhotonSearch, StatsCountBytesAndCells) {
    std::vector<Vec3> pos = testClouds()[1].photons;  // clustered, with two non-finite photons
    const uint32_t n = uint32_t(pos.size()), finite = n - 2;
    uint32_t table = 1;
    while (table < n) table *= 2;
    PhotonSearch s;

    s.build(PhotonGridType::Full, PhotonQueryMode::While, pos.data(), n, kRadius, 0, 0);
    EXPECT_EQ(s.stats().cells, table);
    EXPECT_EQ(s.stats().storedPhotons, finite);
    EXPECT_EQ(s.stats().bytes, 4ull * table + 4ull * finite);
    const HashGridView& g = s.view().grid;
    std::vector<int> seen(n, 0);
    for (uint32_t c = 0; c < table; ++c) {
        uint32_t begin = c ? g.cells[c - 1] : 0;
        ASSERT_LE(begin, g.cells[c]);
        for (uint32_t k = begin; k < g.cells[c]; ++k) {
            EXPECT_EQ(g.slotOf(pos[g.indices[k]]), c);
            EXPECT_TRUE(k == begin || g.indices[k - 1] < g.indices[k]);  // sorted within the cell
            seen[g.indices[k]]++;
        }
    }
    EXPECT_EQ(g.cells[table - 1], finite);
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), finite);

    std::vector<uint32_t> occupied;
    for (uint32_t j = 0; j < finite; ++j) occupied.push_back(g.slotOf(pos[j]));
    std::sort(occupied.begin(), occupied.end());
    uint32_t distinct = uint32_t(std::unique(occupied.begin(), occupied.end()) - occupied.begin());
    for (PhotonGridType t : {PhotonGridType::StochasticRectified, PhotonGridType::StochasticOriginal}) {
        s.build(t, PhotonQueryMode::While, pos.data(), n, kRadius, 0, 0);
        EXPECT_EQ(s.stats().cells, table);
        EXPECT_EQ(s.stats().storedPhotons, distinct);
        EXPECT_EQ(s.stats().bytes, 8ull * table);
    }

    s.build(PhotonGridType::KdTree, PhotonQueryMode::While, pos.data(), n, kRadius, 0, 0);
    EXPECT_EQ(s.stats().cells, finite);
    EXPECT_EQ(s.stats().storedPhotons, finite);
    EXPECT_EQ(s.stats().bytes, 4ull * finite);

    s.build(PhotonGridType::KdTree, PhotonQueryMode::While, pos.data(), n, kRadius, 0, 0, KdTreeBuild::SlidingMidpoint);
    const KdTreeView& kd = s.view().kd;
    EXPECT_EQ(s.stats().cells, kd.nodeCount);
    EXPECT_LE(kd.nodeCount, 2 * finite - 1);
    EXPECT_EQ(s.stats().bytes, 8ull * kd.nodeCount + 4ull * finite);
    uint32_t inLeaves = 0;
    for (uint32_t i = 0; i < kd.nodeCount; ++i)
        if (kd.nodes[i].isLeaf()) inLeaves += kd.nodes[i].meta >> 2;
    EXPECT_EQ(inLeaves, finite);
    EXPECT_GT(s.stats().buildSeconds, 0.0);
}

// A relocated view (here: copies in other host vectors, as a device upload would make) answers the same.
TEST(PhotonSearch, RelocatedViewAnswersTheSame) {
    Cloud cloud = testClouds()[1];
    for (const Config& c : kExactConfigs) {
        PhotonSearch s;
        s.build(c.type, c.mode, cloud.photons.data(), uint32_t(cloud.photons.size()), kRadius, 1, 0, c.kd);
        std::vector<std::vector<char>> copies;
        PhotonSearchView moved = s.view().relocated([&](auto* ptr, size_t count) {
            copies.emplace_back(reinterpret_cast<const char*>(ptr), reinterpret_cast<const char*>(ptr + count));
            return reinterpret_cast<decltype(ptr)>(copies.back().data());
        });
        for (const Vec3& q : cloud.queries)
            ASSERT_EQ(collect(moved, q, kRadius, cloud.photons), collect(s.view(), q, kRadius, cloud.photons));
    }
}

// ---------------------------------------------------------------------------------------------------
// (5) Edge cases

const Config kAllConfigs[] = {
    kExactConfigs[0],
    kExactConfigs[1],
    kExactConfigs[2],
    kExactConfigs[3],
    {PhotonGridType::StochasticRectified, PhotonQueryMode::Naive, KdTreeBuild::MedianSplit, "rectified/naive"},
    {PhotonGridType::StochasticOriginal, PhotonQueryMode::While, KdTreeBuild::MedianSplit, "original/while"},
};

TEST(PhotonSearch, EmptyInputFindsNothing) {
    for (const Config& c : kAllConfigs) {
        PhotonSearch s;
        s.build(c.type, c.mode, nullptr, 0, kRadius, 0, 0, c.kd);
        EXPECT_EQ(s.stats().bytes, 0u) << c.name;
        EXPECT_EQ(s.stats().cells, 0u) << c.name;
        EXPECT_EQ(s.stats().storedPhotons, 0u) << c.name;
        EXPECT_TRUE(collect(s.view(), Vec3(0.f), kRadius, {}).empty()) << c.name;
    }
}

TEST(PhotonSearch, OnePhotonIsFoundWithWeightOne) {
    std::vector<Vec3> pos = {Vec3(0.3f, -0.2f, 0.1f)};
    for (const Config& c : kAllConfigs) {
        PhotonSearch s;
        s.build(c.type, c.mode, pos.data(), 1, kRadius, 0, 0, c.kd);
        EXPECT_EQ(s.stats().storedPhotons, 1u) << c.name;
        EXPECT_EQ(collect(s.view(), pos[0], kRadius, pos), (std::vector<Visit>{{0, 1.f}})) << c.name;
        EXPECT_EQ(collect(s.view(), pos[0] + Vec3(0.99f * kRadius, 0, 0), kRadius, pos).size(), 1u) << c.name;
        EXPECT_TRUE(collect(s.view(), pos[0] + Vec3(1.01f * kRadius, 0, 0), kRadius, pos).empty()) << c.name;
    }
}

TEST(PhotonSearch, RadiusZeroFindsNothing) {
    std::vector<Vec3> pos(100, Vec3(0.25f));
    for (const Config& c : kAllConfigs) {
        PhotonSearch s;
        s.build(c.type, c.mode, pos.data(), uint32_t(pos.size()), kRadius, 0, 0, c.kd);
        EXPECT_TRUE(collect(s.view(), pos[0], 0.f, pos).empty()) << c.name;
        // Built for radius 0: grids stay empty; a kd-tree does not depend on the radius.
        s.build(c.type, c.mode, pos.data(), uint32_t(pos.size()), 0.f, 0, 0, c.kd);
        EXPECT_TRUE(collect(s.view(), pos[0], 0.f, pos).empty()) << c.name;
        if (c.type == PhotonGridType::KdTree) continue;
        EXPECT_EQ(s.stats().bytes, 0u) << c.name;
        EXPECT_TRUE(collect(s.view(), pos[0], kRadius, pos).empty()) << c.name;
    }
}

}  // namespace
}  // namespace rl
