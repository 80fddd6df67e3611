// The stochastic hash grids filled while photons are traced (thesis 4.5.2):
// no construction pass; whoever stores a photon inserts it into its cell.
// A cell is one 64-bit word, (photons that fell into the cell) << 32 | (the
// 4-byte key of the one photon kept), updated by one compare-and-swap, so the
// count and the choice change together and no reader or writer sees half an
// update. Rectified: the n-th photon to arrive replaces the kept one with
// probability 1/n (reservoir sampling, Vitter's Algorithm R), unbiased for any
// arrival order. Original (Hachisuka and Jensen 2010): the last writer stays.
// RL_HD: the same insert runs in CPU lanes and CUDA threads.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/common.h"
#include "core/rng.h"
#include "core/vec.h"

namespace rl {

// Bob Jenkins' one-at-a-time hash (Dr. Dobb's, 1997: the "Jenkins' hash" of
// thesis 4.5.1) over the 12 little-endian bytes of the integer cell coordinates.
RL_HD inline uint32_t jenkinsCellHash(int32_t x, int32_t y, int32_t z) {
    const uint32_t words[3] = {uint32_t(x), uint32_t(y), uint32_t(z)};
    uint32_t h = 0;
    for (int w = 0; w < 3; ++w)
        for (int b = 0; b < 32; b += 8) {
            h += (words[w] >> b) & 0xffu;
            h += h << 10;
            h ^= h >> 6;
        }
    h += h << 3;
    h ^= h >> 11;
    h += h << 15;
    return h;
}

// floor(x / cellSize), clamped so that huge coordinates stay integers. Both the
// build and the query use this one monotone function, which makes the query's
// cell range conservative (see HashGridView::cellsInRange).
constexpr float kGridCoordLimit = 536870912.f;  // 2^29: differences of two coordinates fit an int32
RL_HD inline int32_t gridCoord(float x, float invCellSize) {
    float t = floorf(x * invCellSize);
    return int32_t(fminf(fmaxf(t, -kGridCoordLimit), kGridCoordLimit));  // fmaxf maps NaN to the limit
}

// The table slot of point p (tableSize a power of two).
RL_HD inline uint32_t gridSlot(const Vec3& p, float invCellSize, uint32_t tableSize) {
    return jenkinsCellHash(gridCoord(p.x, invCellSize), gridCoord(p.y, invCellSize), gridCoord(p.z, invCellSize)) &
           (tableSize - 1);
}

// The 42 random bits of a photon's reservoir test, keyed by (seed, iteration, photon key): counter-based,
// so no generator is shared between writers. The dimension is far past any path's, so the choice does not
// correlate with the random numbers of the light path that made the photon.
constexpr uint32_t kReservoirDimension = 3u << 28;  // a multiple of 3: both draws come from one TEA block
RL_HD inline uint64_t reservoirBits(uint32_t seed, uint32_t iteration, uint32_t key) {
    Sampler s(seed, iteration, key, kReservoirDimension);
    uint64_t hi = uint64_t(s.next() * 2097152.f), lo = uint64_t(s.next() * 2097152.f);
    return (hi << 21) | lo;  // uniform on [0, 2^42)
}
// Algorithm R's test: the n-th arrival replaces the kept photon with probability ceil(2^42 / n) / 2^42,
// within 2^-42 of 1/n.
RL_HD inline bool reservoirAccepts(uint64_t bits, uint32_t n) { return bits < ((uint64_t(1) << 42) + n - 1) / n; }

// How a kept key names a photon. perPath = 0: the key is the photon's index. Otherwise the light pass keyed
// vertex k of light path i as i * perPath + k (known while tracing, before the cache is put in path order),
// and the photon is cache entry pathStart[i] + k; one past the path's stored vertices (a cache overflow
// dropped it) is no photon.
struct PhotonKeys {
    const uint32_t* pathStart = nullptr;
    uint32_t perPath = 0;

    RL_HD uint32_t photonOf(uint32_t key) const {
        if (perPath == 0) return key;
        const uint32_t path = key / perPath, j = pathStart[path] + (key - path * perPath);
        return j < pathStart[path + 1] ? j : kInvalidId;
    }
    // The step of the per-vertex light loop at which the photon is written (its vertex along the path).
    RL_HD uint32_t stepOf(uint32_t key) const { return perPath ? key % perPath : 0u; }
};

RL_HD inline unsigned long long atomicCompareSwap64(unsigned long long* p, unsigned long long expected,
                                                    unsigned long long desired) {
#if defined(__CUDA_ARCH__)
    return atomicCAS(p, expected, desired);
#else
    __atomic_compare_exchange_n(p, &expected, desired, false, __ATOMIC_RELAXED, __ATOMIC_RELAXED);
    return expected;  // the value seen: equal to the argument when the swap happened
#endif
}

// An atomic (relaxed) read of a cell other writers change: a plain read would be a data race (TSan reports it).
RL_HD inline unsigned long long atomicLoad64(const unsigned long long* p) {
#if defined(__CUDA_ARCH__)
    return *static_cast<const volatile unsigned long long*>(p);  // 64-bit aligned: one load
#else
    return __atomic_load_n(p, __ATOMIC_RELAXED);
#endif
}

RL_HD inline uint32_t stochasticCount(unsigned long long cell) { return uint32_t(cell >> 32); }
RL_HD inline uint32_t stochasticKey(unsigned long long cell) { return uint32_t(cell); }

// What a light pass needs to insert its photons; inactive (cells null) when the iteration does not merge
// into a stochastic grid.
struct StochasticGridWriter {
    unsigned long long* cells = nullptr;  // tableSize words, zero before the light pass
    uint32_t tableSize = 0;               // a power of two
    float invCellSize = 0.f;              // cells have edge 2 r (r the merge radius)
    bool rectified = true;
    uint32_t seed = 0, iteration = 0;
    PhotonKeys keys;  // its perPath gives the original grid's write order (pathStart unused here)

    RL_HD bool active() const { return cells != nullptr; }

    // One photon arrives at its cell. The loop retries only when another writer changed the cell in between,
    // so the linearised order of the successful swaps is the arrival order that reservoir sampling sees.
    RL_HD void insert(const Vec3& x, uint32_t key) const {
        if (!cells || !isFiniteVec(x)) return;
        unsigned long long* cell = cells + gridSlot(x, invCellSize, tableSize);
        const uint64_t bits = rectified ? reservoirBits(seed, iteration, key) : 0u;
        unsigned long long seen = atomicLoad64(cell);  // a stale first guess only costs one retry
        for (;;) {
            const uint32_t n = stochasticCount(seen) + 1, kept = stochasticKey(seen);
            // Original: last writer wins in the order of the lock-step light loop, vertex step after vertex
            // step (a GPU writes a later vertex later: thesis 4.5.2, the bias towards longer paths); within
            // one step, in the order of arrival.
            const bool replace =
                n == 1 || (rectified ? reservoirAccepts(bits, n) : keys.stepOf(key) >= keys.stepOf(kept));
            const unsigned long long next = (uint64_t(n) << 32) | (replace ? key : kept);
            const unsigned long long was = atomicCompareSwap64(cell, seen, next);
            if (was == seen) return;
            seen = was;
        }
    }
};

// The table size of a grid filled during tracing, fixed before any photon exists: the power of two >= the
// number of light sub-paths, as the thesis sizes its grids (4.5.1).
inline uint32_t stochasticTableSize(uint32_t lightPaths) {
    uint32_t t = 1;
    while (t < lightPaths && t < (1u << 30)) t *= 2;
    return t;
}

// Keys i * perPath + k must stay below kInvalidId for every light path i < paths.
inline void checkPhotonKeys(uint64_t paths, uint32_t perPath) {
    if (paths * perPath >= kInvalidId)
        throw std::invalid_argument("--photon-grid: a stochastic grid keys photons by light path and vertex, and " +
                                    std::to_string(paths) + " light paths x " + std::to_string(perPath) +
                                    " vertices (--max-depth + 1) exceed 2^32; use a smaller image, --max-depth or "
                                    "--photon-grid full");
}

}  // namespace rl
