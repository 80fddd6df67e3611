// Hash grids for photon range queries (thesis 2.4.2 and 4.5.1-4.5.3): the
// Full Hash Grid (Algorithm 1) and the two stochastic grids that keep one
// photon per cell (filled while photons are traced: stochastic_grid.h). Cells
// have edge 2r, so a query of radius r touches the 2x2x2 cells around p; cell
// coordinates are hashed into a power-of-two table. The query part is RL_HD
// (host and device); the full grid's host build is in hash_grid.cpp.
#pragma once

#include <cstdint>
#include <vector>

#include "render/photon/photon_range.h"
#include "render/photon/stochastic_grid.h"

namespace rl {

constexpr int kGridMaxCellsPerAxis = 3;  // 2 for r = build radius; 3 covers rounding at cell boundaries
constexpr int kGridMaxCells = kGridMaxCellsPerAxis * kGridMaxCellsPerAxis * kGridMaxCellsPerAxis;

struct HashGridView {
    bool stochastic = false;
    float radius = 0.f;  // the build radius; queries are clamped to it
    float cellSize = 0.f, invCellSize = 0.f;
    uint32_t tableSize = 0;   // a power of two; 0: empty grid
    uint32_t indexCount = 0;  // full grid: entries of `indices`
    // Full grid: the end offset of every cell into `indices` (Algorithm 1: cell
    // c holds indices[cells[c-1], cells[c]), cells[-1] = 0), 4 bytes per cell.
    const uint32_t* cells = nullptr;
    // Full grid: photon indices grouped by cell, ascending within a cell.
    const uint32_t* indices = nullptr;
    // Stochastic grids: per cell, count << 32 | key of the one photon kept (stochastic_grid.h), 8 bytes.
    const unsigned long long* stochasticCells = nullptr;
    PhotonKeys keys;  // stochastic grids: kept key -> photon index

    RL_HD uint32_t slot(int32_t x, int32_t y, int32_t z) const { return jenkinsCellHash(x, y, z) & (tableSize - 1); }
    RL_HD uint32_t slotOf(const Vec3& p) const { return gridSlot(p, invCellSize, tableSize); }
    // Stochastic grids: the photons that fell into slot s and the index of the one kept (kInvalidId: none).
    RL_HD uint32_t cellCount(uint32_t s) const { return stochasticCount(stochasticCells[s]); }
    RL_HD uint32_t keptPhoton(uint32_t s) const {
        return cellCount(s) ? keys.photonOf(stochasticKey(stochasticCells[s])) : kInvalidId;
    }

    // The entries a cell owns and the weight of each: a stochastic cell's one
    // photon stands for all `count` photons of the cell.
    RL_HD void cellRange(uint32_t s, uint32_t& begin, uint32_t& end, float& weight) const {
        if (stochastic) {
            begin = s;
            end = cellCount(s) ? s + 1 : s;
            weight = float(cellCount(s));
        } else {
            begin = s ? cells[s - 1] : 0u;
            end = cells[s];
            weight = 1.f;
        }
    }
    // The photon of entry k of a cellRange (kInvalidId: a kept photon the cache dropped).
    RL_HD uint32_t photonAt(uint32_t k) const { return stochastic ? keptPhoton(k) : indices[k]; }

    // "cellsInRange" of Algorithm 2: the distinct non-empty slots of the cells
    // that the box [p - r, p + r] overlaps (2x2x2 cells for r = build radius).
    // fl(p - r) <= x for every float x > p - r, so the box's cells contain every
    // photon that photonInRange accepts. Two cells can hash to one slot; it is
    // listed once, or its photons would be visited twice.
    RL_HD int cellsInRange(const Vec3& p, float r, uint32_t* slots) const {
        int32_t lo[3], span[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = gridCoord(p[a] - r, invCellSize);
            int32_t s = gridCoord(p[a] + r, invCellSize) - lo[a] + 1;
            span[a] = s < kGridMaxCellsPerAxis ? s : kGridMaxCellsPerAxis;
        }
        int count = 0;
        for (int32_t z = 0; z < span[2]; ++z)
            for (int32_t y = 0; y < span[1]; ++y)
                for (int32_t x = 0; x < span[0]; ++x) {
                    uint32_t s = slot(lo[0] + x, lo[1] + y, lo[2] + z);
                    bool skip = stochastic ? cellCount(s) == 0 : cells[s] == (s ? cells[s - 1] : 0u);
                    for (int k = 0; k < count && !skip; ++k) skip = slots[k] == s;
                    if (!skip) slots[count++] = s;
                }
        return count;
    }

    // NaiveQuery (Algorithm 2): cell after cell, photon after photon. On a GPU
    // every lane of a warp waits at the end of each cell for the fullest one.
    template <class Visitor>
    RL_HD void queryNaive(const Vec3& p, float radius, const Vec3* positions, Visitor&& visit) const {
        float r = minf(radius, this->radius);
        if (!(r > 0.f) || tableSize == 0) return;
        uint32_t slots[kGridMaxCells];
        int cellCount = cellsInRange(p, r, slots);
        float r2 = r * r;
        for (int c = 0; c < cellCount; ++c) {
            uint32_t begin, end;
            float weight;
            cellRange(slots[c], begin, end, weight);
            for (uint32_t k = begin; k < end; ++k) {
                uint32_t j = photonAt(k);
                if (j != kInvalidId && photonInRange(positions[j], p, r2)) visit(j, weight);
            }
        }
    }

    // WhileQuery (Algorithm 2, after the while-while loop of Aila and Laine
    // 2009): one loop whose state (cell, photon) first advances to the next
    // photon in range, across cell ends, and only then processes it, so a warp
    // diverges on the number of photons in range, not on how cells split them.
    // Visits exactly what queryNaive visits, in the same order.
    template <class Visitor>
    RL_HD void queryWhile(const Vec3& p, float radius, const Vec3* positions, Visitor&& visit) const {
        float r = minf(radius, this->radius);
        if (!(r > 0.f) || tableSize == 0) return;
        uint32_t slots[kGridMaxCells];
        int cellCount = cellsInRange(p, r, slots);
        float r2 = r * r, weight = 0.f;
        int cell = 0;
        uint32_t k = 0, end = 0;
        while (true) {
            uint32_t photon = kInvalidId;
            do {
                if (k == end) {  // the active cell is exhausted: take the next one
                    if (cell == cellCount) return;
                    cellRange(slots[cell++], k, end, weight);
                    continue;
                }
                uint32_t j = photonAt(k++);
                if (j != kInvalidId && photonInRange(positions[j], p, r2)) photon = j;
            } while (photon == kInvalidId);
            visit(photon, weight);
        }
    }
};

// A stochastic grid over `tableSize` zeroed cells for merge radius `radius` (finite cells; nothing is within
// radius <= 0, so such a grid stays empty): the writer that a light pass fills it with, and the view that
// queries read it through once `pathStart` (the cache's path starts, perPath > 0) exists.
inline float gridRadius(float radius) { return radius > 0.f ? minf(radius, 1e30f) : 0.f; }
inline StochasticGridWriter stochasticGridWriter(unsigned long long* cells, uint32_t tableSize, float radius,
                                                 bool rectified, uint32_t seed, uint32_t iteration, uint32_t perPath) {
    StochasticGridWriter w;
    if (gridRadius(radius) == 0.f || tableSize == 0) return w;
    w.cells = cells;
    w.tableSize = tableSize;
    w.invCellSize = 1.f / (2.f * gridRadius(radius));
    w.rectified = rectified;
    w.seed = seed;
    w.iteration = iteration;
    w.keys.perPath = perPath;
    return w;
}
inline HashGridView stochasticGridView(const StochasticGridWriter& w, float radius, const uint32_t* pathStart) {
    HashGridView g;
    g.stochastic = true;
    g.radius = gridRadius(radius);
    if (!w.active()) return g;
    g.cellSize = 2.f * g.radius;
    g.invCellSize = w.invCellSize;
    g.tableSize = w.tableSize;
    g.stochasticCells = w.cells;
    g.keys = {pathStart, w.keys.perPath};
    return g;
}

// Host build (hash_grid.cpp). Photons with non-finite
// positions are skipped: photonInRange never accepts them.

// Algorithm 1 over the grid geometry of `grid` (cell size, table size):
// count with atomic counters, exclusive prefix sum, scatter; then each cell's
// indices are sorted so the layout does not depend on thread scheduling.
// Returns the number of photons stored. `slots` is scratch.
uint32_t buildFullHashGrid(const HashGridView& grid, const Vec3* positions, uint32_t count,
                           std::vector<uint32_t>& cellEnds, std::vector<uint32_t>& indices,
                           std::vector<uint32_t>& slots);

}  // namespace rl
