// The light vertex cache and the full hash grid built by the mapping back end's kernels against the host
// build. Its own file: tests/render/test_photon_search.cpp is also built alone for the sanitizers, with the
// photon sources only, and this test needs the bidirectional mappings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include "render/mapping/bidir/bidir_cache.h"
#include "render/mapping/cpu_backend.h"
#include "render/photon/photon_search.h"

namespace rl {
namespace {

constexpr float kRadius = 0.05f;  // build radius: cells of 0.1

Vec3 uniformPoint(std::mt19937& g, float lo, float hi) {
    std::uniform_real_distribution<float> u(lo, hi);
    const float x = u(g), y = u(g), z = u(g);
    return {x, y, z};
}

// The device-resident build (kernels of the mapping back end: path-order compaction, then the full grid by
// count, scan, scatter and sort) run on the CPU back end equals the host build (PathOrderedCache and
// PhotonSearch) bit for bit: cache, positions, path starts, cell ends and indices, and the statistics.
// On CUDA the same kernels run through GpuMappingBackend (not run here: no GPU).
TEST(PhotonSearch, ResidentCacheAndGridEqualTheHostBuildBitForBit) {
    struct NoTracer {};
    std::mt19937 g(5);
    const uint32_t paths = 500;
    std::vector<uint32_t> pathVertices(2 * paths);
    std::vector<LightVertex> staged;
    std::vector<uint32_t> order(paths);
    for (uint32_t i = 0; i < paths; ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), g);  // lanes append paths in any order
    for (uint32_t i : order) {
        const uint32_t n = g() % 6;
        pathVertices[2 * i] = n;
        pathVertices[2 * i + 1] = uint32_t(staged.size());
        for (uint32_t k = 0; k < n; ++k) {
            LightVertex v{};
            v.position = uniformPoint(g, -0.3f, 0.3f);
            if (g() % 97 == 0) v.position.x = kInfinity;  // skipped by the grid, kept in the cache
            v.pathLength = k + 1;
            v.dVM = float(g() % 1000);
            staged.push_back(v);
        }
    }
    const uint64_t produced = staged.size();
    VcmParams p;
    p.useVM = true;
    p.radius = kRadius;
    for (uint64_t cap : {uint64_t(0), produced * 2 / 3}) {  // unlimited, and a cache that drops a third
        uint64_t capHost = cap, capResident = cap;
        BidirIterationStats hs, rs;
        bidirmap::PathOrderedCache host;
        PhotonSearch search;
        const uint64_t stored = host.build({staged.data(), pathVertices.data(), paths, produced, 0}, capHost, p,
                                           {PhotonGridType::Full, PhotonQueryMode::While}, search, hs);
        CpuMappingBackend b;
        bidirmap::ResidentCache<CpuMappingBackend> res;
        ASSERT_EQ(res.build(b, NoTracer{}, staged.data(), pathVertices.data(), paths, produced, capResident, p,
                            {PhotonGridType::Full, PhotonQueryMode::While}, rs),
                  stored);
        EXPECT_EQ(capResident, capHost);
        EXPECT_EQ(rs.lightVertices, hs.lightVertices);
        EXPECT_EQ(rs.droppedVertices, hs.droppedVertices);
        EXPECT_EQ(rs.gridBytes, hs.gridBytes);
        EXPECT_EQ(0, std::memcmp(res.cache.data(), host.cache.data(), stored * sizeof(LightVertex)));
        EXPECT_EQ(0, std::memcmp(res.positions.data(), host.positions.data(), stored * sizeof(Vec3)));
        EXPECT_EQ(std::vector<uint32_t>(res.pathStart.data(), res.pathStart.data() + paths + 1), host.pathStart);
        const HashGridView& hg = search.view().grid;
        const HashGridView& rg = res.fullGrid;
        ASSERT_EQ(rg.tableSize, hg.tableSize);
        ASSERT_EQ(rg.indexCount, hg.indexCount);
        EXPECT_EQ(rg.invCellSize, hg.invCellSize);
        EXPECT_EQ(std::vector<uint32_t>(rg.cells, rg.cells + rg.tableSize),
                  std::vector<uint32_t>(hg.cells, hg.cells + hg.tableSize));
        EXPECT_EQ(std::vector<uint32_t>(rg.indices, rg.indices + rg.indexCount),
                  std::vector<uint32_t>(hg.indices, hg.indices + hg.indexCount));
    }
}

}  // namespace
}  // namespace rl
