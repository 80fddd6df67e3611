// Reference traversal of an RTE memory image (rte_accel.h): reads only the byte
// array and records every node and triangle fetch, so the cycle model can replay
// the addresses through its caches. Hits follow accel/ray.h.
#pragma once

#include <cstddef>
#include <vector>

#include "accel/ray.h"
#include "rte/rte_accel.h"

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

// 1 / d with components kept at least 1e-20 from zero, so a slab test never computes 0 * inf.
inline Vec3 rteSafeInverse(const Vec3& d) {
    Vec3 inv;
    for (int a = 0; a < 3; ++a) {
        float da = d[a];
        if (fabsf(da) < 1e-20f) da = da < 0.f ? -1e-20f : 1e-20f;
        inv[a] = 1.f / da;
    }
    return inv;
}

// The ray's interval [lo, hi] clipped to the root's box in the header (rte_accel.h): B-KD and Child
// BVH nodes hold no box of their own. lo > hi afterwards: the ray misses the scene.
inline void rteClipToRoot(const uint8_t* img, const Vec3& o, const Vec3& inv, float& lo, float& hi) {
    const uint32_t mn = rte_header::kRootMinOff, mx = rte_header::kRootMaxOff;
    for (int a = 0; a < 3; ++a) {
        float t0 = (rteLoadF32(img, mn + 4 * uint32_t(a)) - o[a]) * inv[a];
        float t1 = (rteLoadF32(img, mx + 4 * uint32_t(a)) - o[a]) * inv[a];
        if (t0 > t1) swapValues(t0, t1);
        lo = maxf(lo, t0), hi = minf(hi, t1 * kRteWiden);
    }
}

// An instance record's object-from-world rows (rte_accel.h): what the geometry unit fetches to move
// rays into the bottom tree (thesis line 2535), and the normal of a bottom-tree hit back in world space.
struct RteInstanceMatrix {
    float m[3][4];
    static RteInstanceMatrix load(const uint8_t* img, uint32_t addr) {
        RteInstanceMatrix x;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) x.m[r][c] = rteLoadF32(img, addr + 16 * uint32_t(r) + 4 * uint32_t(c));
        return x;
    }
    Vec3 apply(const Vec3& v, float w) const {  // w = 1: a point, 0: a direction
        return Vec3(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z + m[0][3] * w,
                    m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z + m[1][3] * w,
                    m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z + m[2][3] * w);
    }
    // World ng = cross(A e1, A e2) = det(A) A^-T (e1 x e2), with A^-1 = m: det(A) = 1 / det(m).
    Vec3 normalToWorld(const Vec3& n) const {
        const float det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        return Vec3(m[0][0] * n.x + m[1][0] * n.y + m[2][0] * n.z, m[0][1] * n.x + m[1][1] * n.y + m[2][1] * n.z,
                    m[0][2] * n.x + m[1][2] * n.y + m[2][2] * n.z) *
               (1.f / det);
    }
};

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
