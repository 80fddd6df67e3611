// The Full Hash Grid build (thesis Algorithm 1) in back-end memory, as kernels
// of the mapping back ends (render/mapping/cpu_backend.h, gpu/mapping_backend.cuh):
// count, exclusive scan (the back end's: serial on the CPU, thrust/CUB on the
// GPU), scatter, and a per-cell sort, one source for both. The result equals
// buildFullHashGrid (hash_grid.cpp) bit for bit: the same cells, the same end
// offsets and, because each cell is sorted, the same index order.
#pragma once

#include <cstdint>

#include "render/mapping/simt.h"
#include "render/photon/hash_grid.h"

namespace rl {

// Pass 1: each photon's slot (kInvalidId for a non-finite one) and the count of its cell.
struct GridCountKernel {
    HashGridView grid;
    const Vec3* positions;
    uint32_t count;
    uint32_t *slots, *cellEnds;

    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t i = w.index(l);
            if (i >= count) continue;
            const Vec3 x = positions[i];
            slots[i] = isFiniteVec(x) ? grid.slotOf(x) : kInvalidId;
            if (slots[i] != kInvalidId) atomicFetchAdd(cellEnds + slots[i], 1u);
        }
    }
};

// Pass 3: each photon takes its counter's old value as its position; the counters end at their cells' ends.
struct GridScatterKernel {
    const uint32_t* slots;
    uint32_t count;
    uint32_t *cellEnds, *indices;

    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t i = w.index(l);
            if (i < count && slots[i] != kInvalidId) indices[atomicFetchAdd(cellEnds + slots[i], 1u)] = i;
        }
    }
};

// Pass 4 (ours, as in buildFullHashGrid): pass 3 leaves the order within a cell to the scheduler; an
// insertion sort per cell (a thread per cell; cells hold about one photon on average, so quadratic cost
// only shows in very dense cells) makes it the host build's ascending order.
struct GridSortKernel {
    const uint32_t* cellEnds;
    uint32_t tableSize;
    uint32_t* indices;

    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t s = w.index(l);
            if (s >= tableSize) continue;
            const uint32_t begin = s ? cellEnds[s - 1] : 0u, end = cellEnds[s];
            for (uint32_t k = begin + 1; k < end; ++k) {
                const uint32_t v = indices[k];
                uint32_t j = k;
                for (; j > begin && indices[j - 1] > v; --j) indices[j] = indices[j - 1];
                indices[j] = v;
            }
        }
    }
};

// The full grid over `count` positions in back-end memory; the host reads back only the number stored.
template <class B>
struct ResidentFullGrid {
    typename B::template Buffer<uint32_t> cellEnds, indices, slots;

    template <class Tracer>
    HashGridView build(B& b, const Tracer& tracer, const Vec3* positions, uint32_t count, float radius) {
        HashGridView g;
        g.radius = gridRadius(radius);
        if (g.radius == 0.f || count == 0) return g;
        g.cellSize = 2.f * g.radius;
        g.invCellSize = 1.f / g.cellSize;
        g.tableSize = 1;
        while (g.tableSize < count) g.tableSize *= 2;
        grow(cellEnds, size_t(g.tableSize) + 1);
        grow(slots, count);
        grow(indices, count);
        b.fillWords(cellEnds.data(), g.tableSize, 0u);
        b.launch(GridCountKernel{g, positions, count, slots.data(), cellEnds.data()}, count, tracer);
        b.exclusiveScan(cellEnds.data(), g.tableSize);
        g.indexCount = b.read(cellEnds.data() + g.tableSize);
        b.launch(GridScatterKernel{slots.data(), count, cellEnds.data(), indices.data()}, count, tracer);
        b.launch(GridSortKernel{cellEnds.data(), g.tableSize, indices.data()}, g.tableSize, tracer);
        g.cells = cellEnds.data();
        g.indices = indices.data();
        return g;
    }
    uint64_t bytes(const HashGridView& g) const { return 4ull * (uint64_t(g.tableSize) + g.indexCount); }

 private:
    template <class Buf>
    static void grow(Buf& buf, size_t n) {
        if (buf.size() < n) buf.allocate(n);
    }
};

}  // namespace rl
