// Per-ray stack traversal of the three RTE layouts, reading only the image.
// The control flow is the traversal unit's (thesis line 2520 on): fetch the
// node; a leaf goes to the geometry unit; an inner node either continues with
// one child, or with the nearer child while the farther one is pushed, or pops.
#include "rte/rte_traverse.h"

#include "accel/bvh.h"  // intersectTriangle
#include "rte/rte_accel.h"

namespace rl {
namespace {

namespace hd = rte_header;
namespace nd = rte_node;

constexpr float kWiden = kRteWiden;

struct Walker {
    const uint8_t* img;
    std::vector<RteAccess>* trace;
    RteAccelKind kind;
    uint32_t nodeSize, nodeBase, triBase, instBase;
    Vec3 o, d, inv;
    float tmin;
    uint32_t idBase = 0;  // added to record ids: an instance's first global id in a bottom tree
    bool bottom = false;  // inside a bottom tree: instance leaves are not followed (two levels)

    void setRay(const Vec3& origin, const Vec3& dir) { o = origin, d = dir, inv = rteSafeInverse(dir); }

    uint32_t fetchNode(uint32_t index) const {
        uint32_t addr = nodeBase + index * nodeSize;
        if (trace) trace->push_back({addr, nodeSize, RteAccessKind::Node});
        return addr;
    }
    Vec3 vec(uint32_t addr) const {
        return {rteLoadF32(img, addr), rteLoadF32(img, addr + 4), rteLoadF32(img, addr + 8)};
    }
    // Slab test of the box at addr (min xyz, max xyz) within [lo, hi]; entry distance into tEntry.
    bool box(uint32_t addr, float lo, float hi, float& tEntry) const {
        return rteSlabTest(vec(addr), vec(addr + 12), o, inv, lo, hi, tEntry);
    }
    // Triangles [first, first + count) of a leaf; true when one is hit in [tmin, tmax].
    template <bool AnyHit>
    bool leaf(uint32_t first, uint32_t count, float& tmax, Hit& hit) const {
        bool found = false;
        for (uint32_t i = first; i < first + count; ++i) {
            uint32_t addr = triBase + i * kRteTriSize;
            if (trace) trace->push_back({addr, kRteTriSize, RteAccessKind::Triangle});
            Vec3 v0 = vec(addr), e1 = vec(addr + 16) - v0, e2 = vec(addr + 32) - v0;
            float t, u, v;
            if (!intersectTriangle(o, d, v0, e1, e2, tmin, tmax, t, u, v)) continue;
            found = true;
            if (AnyHit) return true;
            tmax = t;
            hit.t = t, hit.u = u, hit.v = v, hit.prim = idBase + rteLoadU32(img, addr + 12), hit.ng = cross(e1, e2);
        }
        return found;
    }
};

struct Entry {
    uint32_t node;
    float lo, hi;  // the ray's parameter interval inside the node (B-KD), or its entry distance (BVHs)
};

template <bool AnyHit>
bool walk(const Walker& w, Entry cur, float& tmax, Hit& hit);

// Two-level hierarchy: the geometry unit transforms the ray into the instance's
// object space (thesis line 2535) and the bottom tree is traversed with it; the
// direction is not renormalized, so t is the same in both spaces.
template <bool AnyHit>
bool instance(const Walker& w, uint32_t index, float& tmax, Hit& hit) {
    uint32_t addr = w.instBase + index * kRteInstanceSize;
    if (w.trace) w.trace->push_back({addr, kRteInstanceSize, RteAccessKind::Instance});
    const RteInstanceMatrix m = RteInstanceMatrix::load(w.img, addr);
    Walker b = w;
    b.setRay(m.apply(w.o, 1.f), m.apply(w.d, 0.f));
    b.idBase = rteLoadU32(w.img, addr + 52), b.bottom = true;
    Hit h = hit;
    float tm = tmax;
    bool found = walk<AnyHit>(b, Entry{rteLoadU32(w.img, addr + 48), w.tmin, tmax}, tm, h);
    if (!found || AnyHit) return found;
    h.ng = m.normalToWorld(h.ng);
    hit = h, tmax = tm;
    return true;
}

template <bool AnyHit>
bool walk(const Walker& w, Entry cur, float& tmax, Hit& hit) {
    const uint8_t* img = w.img;
    const float tmin = w.tmin;
    bool found = false;
    Entry stack[kRteStackSize];
    int sp = 0;
    while (true) {
        uint32_t addr = w.fetchNode(cur.node);
        uint32_t info = rteLoadU32(img, addr + nd::kInfoOff), ref = rteLoadU32(img, addr + nd::kRefOff);
        uint32_t axis = info & 3u;
        const uint32_t p = addr + nd::kPayloadOff;
        bool descend = false;
        float t;
        if (w.kind == RteAccelKind::NodeBvh && !w.box(p, tmin, tmax, t)) {
            // Node BVH: the node's own box decides, after the fetch (the thesis's extra treelet transitions).
        } else if (axis == nd::kLeafAxis) {
            bool h = (info & nd::kInstanceBit) ? !w.bottom && instance<AnyHit>(w, ref, tmax, hit)
                                               : w.leaf<AnyHit>(ref, info >> nd::kCountShift, tmax, hit);
            if (h) {
                found = true;
                if (AnyHit) return true;
            }
        } else {
            // Near child first: left holds the lower split-axis coordinates.
            bool leftFirst = w.d[axis] >= 0.f;
            Entry near{ref + (leftFirst ? 0u : 1u), 0.f, 0.f}, far{ref + (leftFirst ? 1u : 0u), 0.f, 0.f};
            bool hitNear = true, hitFar = true;
            if (w.kind == RteAccelKind::NodeBvh) {
                near.lo = far.lo = t;  // both children are visited; their boxes are tested when fetched
            } else if (w.kind == RteAccelKind::ChildBvh) {
                hitNear = w.box(p + 24 * (near.node - ref), tmin, tmax, near.lo);
                hitFar = w.box(p + 24 * (far.node - ref), tmin, tmax, far.lo);
                if (hitNear && hitFar && far.lo < near.lo) swapValues(near, far);
            } else {
                // B-KD: clip the inherited interval by each child's slab along the split axis.
                for (Entry* e : {&near, &far}) {
                    uint32_t c = p + 8 * (e->node - ref);
                    float t0 = (rteLoadF32(img, c) - w.o[axis]) * w.inv[axis];
                    float t1 = (rteLoadF32(img, c + 4) - w.o[axis]) * w.inv[axis];
                    if (t0 > t1) swapValues(t0, t1);
                    e->lo = maxf(cur.lo, t0), e->hi = minf(minf(cur.hi, tmax), t1 * kWiden);
                }
                hitNear = near.lo <= near.hi, hitFar = far.lo <= far.hi;
            }
            if (hitNear && hitFar) {
                if (sp >= kRteStackSize) return found;  // cannot happen: depth <= kRteMaxDepth
                stack[sp++] = far;
            }
            if (hitNear || hitFar) {
                cur = hitNear ? near : far;
                descend = true;
            }
        }
        if (descend) continue;
        do {
            if (sp == 0) return found;
            cur = stack[--sp];
        } while (cur.lo > tmax);
    }
}

template <bool AnyHit>
bool traverse(const uint8_t* img, size_t size, const Ray& ray, Hit& hit, std::vector<RteAccess>* trace) {
    if (size < hd::kSize || rteLoadU32(img, hd::kMagicOff) != hd::kMagic) return false;
    if (rteLoadU32(img, hd::kNumNodesOff) == 0) return false;
    Walker w{img,
             trace,
             RteAccelKind(rteLoadU32(img, hd::kKindOff)),
             rteLoadU32(img, hd::kNodeSizeOff),
             rteLoadU32(img, hd::kNodeBaseOff),
             rteLoadU32(img, hd::kTriBaseOff),
             rteLoadU32(img, hd::kInstBaseOff),
             {},
             {},
             {},
             ray.tmin};
    w.setRay(ray.origin, ray.dir);
    float tmax = ray.tmax;
    Entry cur{0, ray.tmin, tmax};
    // B-KD and Child BVH nodes hold no box of their own: the root's comes from the header.
    if (w.kind != RteAccelKind::NodeBvh) {
        rteClipToRoot(w.img, w.o, w.inv, cur.lo, cur.hi);
        if (cur.lo > cur.hi) return false;
    }
    return walk<AnyHit>(w, cur, tmax, hit);
}

}  // namespace

bool rteIntersect(const uint8_t* image, size_t size, const Ray& ray, Hit& hit, std::vector<RteAccess>* trace) {
    hit = Hit{};
    return traverse<false>(image, size, ray, hit, trace);
}

bool rteOccluded(const uint8_t* image, size_t size, const Ray& ray, std::vector<RteAccess>* trace) {
    Hit hit;
    return traverse<true>(image, size, ray, hit, trace);
}

}  // namespace rl
