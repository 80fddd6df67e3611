// Reference traversal of an RTE memory image (rte_accel.h): reads only the byte
// array and records every node and triangle fetch, so the cycle model can replay
// the addresses through its caches. Hits follow accel/ray.h.
#pragma once

#include <cstddef>
#include <vector>

#include "accel/ray.h"

namespace rl {

// The far-plane widening of the slab tests, 1 + 2 gamma(3) (pbrt), as in accel/bvh.h: the unit (rte_unit.cpp)
// and the reference traversal find the same hits.
constexpr float kRteWiden = 1.0000004f;

// Slab test of the box [bmin, bmax] for a ray o + t d (inv = 1 / d) within [lo, hi]; the entry distance into
// tEntry. The unit and the reference traversal run this same arithmetic.
inline bool rteSlabTest(const Vec3& bmin, const Vec3& bmax, const Vec3& o, const Vec3& inv, float lo, float hi,
                        float& tEntry) {
    for (int a = 0; a < 3; ++a) {
        float t0 = (bmin[a] - o[a]) * inv[a], t1 = (bmax[a] - o[a]) * inv[a];
        if (t0 > t1) swapValues(t0, t1);
        lo = maxf(lo, t0), hi = minf(hi, t1 * kRteWiden);
    }
    tEntry = lo;
    return lo <= hi;
}

enum class RteAccessKind : uint8_t { Node = 0, Triangle = 1, Instance = 2 };

// One fetch: a whole node (node size bytes), triangle record (48 bytes) or instance record (64 bytes).
// The header is not recorded: the unit holds it in registers.
struct RteAccess {
    uint32_t addr = 0;
    uint32_t bytes = 0;
    RteAccessKind kind = RteAccessKind::Node;
};

// Closest hit in [ray.tmin, ray.tmax]; overwrites `hit`. `trace`, when given, gets the fetches appended.
bool rteIntersect(const uint8_t* image, size_t size, const Ray& ray, Hit& hit, std::vector<RteAccess>* trace = nullptr);
// Any hit in [ray.tmin, ray.tmax].
bool rteOccluded(const uint8_t* image, size_t size, const Ray& ray, std::vector<RteAccess>* trace = nullptr);

}  // namespace rl
