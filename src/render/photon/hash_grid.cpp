// Host build of the Full Hash Grid (thesis Algorithm 1). The passes run with
// TBB and std::atomic_ref counters, as a GPU runs them with atomicAdd.
#include "render/photon/hash_grid.h"

#include <algorithm>
#include <atomic>

#include "core/parallel.h"

namespace rl {

uint32_t buildFullHashGrid(const HashGridView& grid, const Vec3* positions, uint32_t count,
                           std::vector<uint32_t>& cellEnds, std::vector<uint32_t>& indices,
                           std::vector<uint32_t>& slots) {
    slots.resize(count);
    cellEnds.assign(grid.tableSize, 0u);
    // Pass 1: every photon increments its cell's counter.
    parallelFor(
        count,
        [&](int64_t i) {
            const Vec3& x = positions[i];
            slots[i] = isFiniteVec(x) ? grid.slotOf(x) : kInvalidId;
            if (slots[i] != kInvalidId)
                std::atomic_ref<uint32_t>(cellEnds[slots[i]]).fetch_add(1u, std::memory_order_relaxed);
        },
        4096);
    // Pass 2: exclusive prefix sum; each counter becomes its cell's first
    // position. Serial: one add per cell, bound by memory bandwidth.
    uint32_t stored = 0;
    for (uint32_t& c : cellEnds) {
        uint32_t n = c;
        c = stored;
        stored += n;
    }
    // Pass 3: scatter. Each photon takes the counter's old value as its
    // position, so every counter ends at its cell's end offset.
    indices.resize(stored);
    parallelFor(
        count,
        [&](int64_t i) {
            if (slots[i] == kInvalidId) return;
            uint32_t at = std::atomic_ref<uint32_t>(cellEnds[slots[i]]).fetch_add(1u, std::memory_order_relaxed);
            indices[at] = uint32_t(i);
        },
        4096);
    // Pass 4 (ours): pass 3 leaves the order within a cell to the scheduler;
    // sorting makes visit order, and the sums of whoever visits, reproducible.
    parallelFor(
        grid.tableSize,
        [&](int64_t s) {
            uint32_t begin = s ? cellEnds[s - 1] : 0u;
            if (cellEnds[s] - begin > 1) std::sort(indices.begin() + begin, indices.begin() + cellEnds[s]);
        },
        1024);
    return stored;
}

}  // namespace rl
