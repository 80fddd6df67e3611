// A packet's traversal, recorded for the timing model (rte_packet.h). The
// arithmetic is rte_traverse.cpp's, step for step, so the unit's hits equal the
// reference traversal's: a B-KD node clips the rays' intervals by each child's
// slab along one axis (Woop et al. 2006), a Node BVH node tests its own box when
// fetched, a Child BVH node its two children's boxes (thesis 3.3.3).
#include "rte/rte_packet.h"

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "accel/bvh.h"         // intersectTriangle: the same test as raylab's BVH and rteIntersect
#include "rte/rte_traverse.h"  // rteSlabTest, kRteWiden

namespace rl::rte_detail {

namespace {

namespace nd = rte_node;

class Tracer {
 public:
    Tracer(const RteAccel& a, const uint32_t* treeletOf, bool rayQueues, uint32_t maxStackDepth, Packet& p)
        : accel_(a),
          img_(a.bytes.data()),
          treeletOf_(treeletOf),
          rayQueues_(rayQueues),
          maxDepth_(maxStackDepth),
          p_(p) {}

    void run() {
        p_.ops.clear();
        if (p_.fromInput) p_.cur = rootEntry(), p_.fromInput = false;
        if (!p_.cur.mask) return emit(Op::End);  // every ray missed the scene box
        emit(Op::Node, p_.cur.node);
        while (visit()) {
        }
    }

 private:
    const RteAccel& accel_;
    const uint8_t* img_;
    const uint32_t* treeletOf_;
    bool rayQueues_;
    uint32_t maxDepth_;
    Packet& p_;

    bool pushed_ = false;  // a push waits for the op it precedes
    uint32_t popped_ = 0;  // and so do pops
    void emit(Op op, uint32_t a = 0, uint32_t b = 0, bool instance = false) {
        TraceOp o{op, uint8_t(instance ? TraceOp::kInstance : 0), uint16_t(b), a};
        if (op != Op::Leaf)
            o.flags = uint8_t(pushed_ ? TraceOp::kPush : 0), o.b = uint16_t(popped_);
        else if (pushed_ || popped_)  // a leaf's op follows the visit of its node, never a pop
            throw std::logic_error("RTE tracer: stack operations before a leaf");
        pushed_ = false, popped_ = 0;
        p_.ops.push_back(o);
    }
    Vec3 vec(uint32_t addr) const {
        return {rteLoadF32(img_, addr), rteLoadF32(img_, addr + 4), rteLoadF32(img_, addr + 8)};
    }
    bool box(uint32_t addr, const Vec3& o, const Vec3& inv, float lo, float hi, float& tEntry) const {
        return rteSlabTest(vec(addr), vec(addr + 12), o, inv, lo, hi, tEntry);
    }

    // A packet from the input queue starts at the root, each ray's interval clipped to the root's box.
    Entry rootEntry() const {
        Entry e;
        e.node = 0;
        for (uint32_t i = 0; i < p_.count; ++i) {
            const Lane& l = p_.lane[i];
            float lo = l.tmin, hi = l.tmax;
            if (accel_.kind != RteAccelKind::NodeBvh) rteClipToRoot(img_, l.o, l.inv, lo, hi);
            e.lo[i] = lo, e.hi[i] = hi;
            if (lo <= hi) e.mask |= uint8_t(1u << i);
        }
        return e;
    }
    // Continues at `e`, or stops at a treelet boundary (thesis 3.2.2). False: the trace ends.
    bool enter(const Entry& e) {
        p_.cur = e;
        if (treeletOf_ && treeletOf_[e.node] != p_.treelet) {
            if (rayQueues_) {
                p_.cross = e;
                emit(Op::Cross);
                return false;
            }
            p_.treelet = treeletOf_[e.node];
            emit(Op::Park, p_.treelet);
        }
        emit(Op::Node, e.node);
        return true;
    }
    // Pops the next entry a ray still needs (entries beyond a ray's closest hit are culled).
    bool popNext() {
        while (!p_.stack.empty()) {
            ++popped_;
            const Entry& e = p_.stack.back();
            uint32_t culled = 0;  // lanes (masked or not) whose closest hit is before the entry
            for (uint32_t i = 0; i < kRteRaysPerThread; ++i) culled |= uint32_t(e.lo[i] > p_.tmax[i]) << i;
            const uint8_t mask = uint8_t(e.mask & ~culled);
            if (mask) {
                p_.cur = e, p_.cur.mask = mask;
                p_.stack.pop_back();
                return enter(p_.cur);
            }
            p_.stack.pop_back();
        }
        emit(Op::End);
        return false;
    }
    void push(const Entry& e) {
        if (p_.stack.size() >= maxDepth_)
            throw std::runtime_error("RTE traversal stack overflow (maxStackDepth " + std::to_string(maxDepth_) +
                                     "): a two-level hierarchy deeper than the stack");
        pushed_ = true;
        p_.stack.push_back(e);
    }
    // Near child first by the packet's majority direction along the split axis.
    bool leftFirst(uint8_t mask, uint32_t axis, bool bottom) const {
        return 2 * std::popcount(unsigned(mask & p_.dirPos[bottom][axis])) >= std::popcount(unsigned(mask));
    }

    // The node p.cur as the traversal unit sees it once fetched. False: the trace ends.
    bool visit() {
        const Entry& cur = p_.cur;  // read only until the traversal moves on (enter, popNext)
        const bool bottom = cur.bottom;
        const uint32_t addr = accel_.nodeAddress(cur.node);
        const uint32_t info = rteLoadU32(img_, addr + nd::kInfoOff), ref = rteLoadU32(img_, addr + nd::kRefOff);
        const uint32_t axis = info & 3u, pay = addr + nd::kPayloadOff;
        uint8_t mask = cur.mask;
        float entryT[kRteRaysPerThread] = {};
        if (accel_.kind == RteAccelKind::NodeBvh) {  // the node's own box decides, after the fetch
            for (uint32_t i = 0; i < p_.count; ++i) {
                if (!(mask >> i & 1)) continue;
                const Lane& l = p_.lane[i];
                if (!box(pay, bottom ? l.ob : l.o, bottom ? l.invb : l.inv, l.tmin, l.tmax, entryT[i]))
                    mask &= uint8_t(~(1u << i));
            }
            if (!mask) return popNext();
        }
        if (axis == nd::kLeafAxis) return leaf(info, ref, mask);
        // Host-side: the next visit is one of the two (adjacent) children; fetch them while this one is decided.
        __builtin_prefetch(img_ + accel_.nodeAddress(ref));
        __builtin_prefetch(img_ + accel_.nodeAddress(ref + 2) - 1);
        Entry child[2];
        uint8_t hitMask[2] = {0, 0};
        if (accel_.kind == RteAccelKind::BKd) {  // clip the inherited intervals by each child's slab
            // The four lanes at once: SSE's min and max are minf's and maxf's (a < b ? a : b, a > b ? a : b,
            // NaN and signed zeros included), and sub and mul cannot contract, so every lane's result
            // equals rte_traverse.cpp's scalar step bit for bit.
            static_assert(kRteRaysPerThread == 4);
            const __m128 o = _mm_loadu_ps(p_.org[bottom][axis]), inv = _mm_loadu_ps(p_.rinv[bottom][axis]);
            const __m128 inLo = _mm_loadu_ps(cur.lo), inHi = _mm_min_ps(_mm_loadu_ps(cur.hi), _mm_loadu_ps(p_.tmax));
            for (int c = 0; c < 2; ++c) {
                child[c].node = ref + uint32_t(c), child[c].bottom = cur.bottom;
                const __m128 smin = _mm_set1_ps(rteLoadF32(img_, pay + 8 * uint32_t(c))),
                             smax = _mm_set1_ps(rteLoadF32(img_, pay + 8 * uint32_t(c) + 4));
                const __m128 t0 = _mm_mul_ps(_mm_sub_ps(smin, o), inv), t1 = _mm_mul_ps(_mm_sub_ps(smax, o), inv);
                const __m128 lo = _mm_max_ps(inLo, _mm_min_ps(t0, t1));
                const __m128 hi = _mm_min_ps(inHi, _mm_mul_ps(_mm_max_ps(t0, t1), _mm_set1_ps(kRteWiden)));
                _mm_storeu_ps(child[c].lo, lo), _mm_storeu_ps(child[c].hi, hi);
                hitMask[c] = uint8_t(uint32_t(_mm_movemask_ps(_mm_cmple_ps(lo, hi))) & mask);
            }
        } else {  // the BVHs, ray by ray
            for (int c = 0; c < 2; ++c) child[c].node = ref + uint32_t(c), child[c].bottom = cur.bottom;
            for (uint32_t i = 0; i < p_.count; ++i) {
                if (!(mask >> i & 1)) continue;
                const Lane& l = p_.lane[i];
                const Vec3& o = bottom ? l.ob : l.o;
                const Vec3& inv = bottom ? l.invb : l.inv;
                for (int c = 0; c < 2; ++c) {
                    bool hit = true;
                    if (accel_.kind == RteAccelKind::NodeBvh) {  // both children, their boxes tested when fetched
                        child[c].lo[i] = entryT[i];
                    } else {  // Child BVH: both children's boxes
                        hit = box(pay + 24 * uint32_t(c), o, inv, l.tmin, l.tmax, child[c].lo[i]);
                    }
                    child[c].hi[i] = l.tmax;
                    if (hit) hitMask[c] |= uint8_t(1u << i);
                }
            }
        }
        child[0].mask = hitMask[0], child[1].mask = hitMask[1];
        const int nearC = leftFirst(mask, axis, bottom) ? 0 : 1, farC = 1 - nearC;
        if (hitMask[nearC] && hitMask[farC]) {
            push(child[farC]);
            return enter(child[nearC]);
        }
        if (hitMask[nearC] | hitMask[farC]) return enter(child[hitMask[nearC] ? nearC : farC]);
        return popNext();
    }

    bool leaf(uint32_t info, uint32_t ref, uint8_t mask) {
        const bool bottom = p_.cur.bottom, isInstance = info & nd::kInstanceBit;
        const uint32_t count = isInstance ? (bottom ? 0u : 1u) : info >> nd::kCountShift;
        if (count == 0) return popNext();
        if (count > 0xffffu)
            throw std::runtime_error("RTE leaf of " + std::to_string(count) + " triangles (at most 65535)");
        emit(Op::Leaf, ref, count, isInstance);
        if (isInstance) return enterInstance(ref, mask);
        for (uint32_t k = 0; k < count; ++k) __builtin_prefetch(img_ + accel_.triAddress(ref + k) + 16);
        for (uint32_t k = 0; k < count; ++k) intersect(ref + k, mask);
        return popNext();
    }
    void intersect(uint32_t tri, uint8_t mask) {
        const uint32_t addr = accel_.triAddress(tri);
        const Vec3 v0 = vec(addr), e1 = vec(addr + 16) - v0, e2 = vec(addr + 32) - v0;
        const bool bottom = p_.cur.bottom;
        for (uint32_t i = 0; i < p_.count; ++i) {
            if (!(mask >> i & 1)) continue;
            Lane& l = p_.lane[i];
            float t, u, v;
            if (!intersectTriangle(bottom ? l.ob : l.o, bottom ? l.db : l.d, v0, e1, e2, l.tmin, l.tmax, t, u, v))
                continue;
            l.tmax = p_.tmax[i] = t;
            l.hit.t = t, l.hit.u = u, l.hit.v = v, l.hit.ng = cross(e1, e2);
            l.hit.prim = rteLoadU32(img_, addr + 12);
            if (bottom) bottomHitToWorld(l.hit);
        }
    }
    // World id and normal of a bottom-tree hit (as rte_traverse.cpp's instance()).
    void bottomHitToWorld(Hit& h) const {
        const uint32_t addr = accel_.instAddress(p_.instance);
        h.prim += rteLoadU32(img_, addr + 52);
        h.ng = RteInstanceMatrix::load(img_, addr).normalToWorld(h.ng);
    }
    // The geometry unit's other operation: rays into the instance's object space (thesis line 2535).
    bool enterInstance(uint32_t instance, uint8_t mask) {
        const uint32_t addr = accel_.instAddress(instance);
        const RteInstanceMatrix m = RteInstanceMatrix::load(img_, addr);
        Entry e;
        e.node = rteLoadU32(img_, addr + 48), e.mask = mask, e.bottom = 1;
        for (uint32_t i = 0; i < p_.count; ++i) {
            Lane& l = p_.lane[i];
            if (!(e.mask >> i & 1)) continue;
            l.ob = m.apply(l.o, 1.f), l.db = m.apply(l.d, 0.f), l.invb = rteSafeInverse(l.db);
            for (int a = 0; a < 3; ++a) {
                p_.org[1][a][i] = l.ob[a], p_.rinv[1][a][i] = l.invb[a];
                p_.setDir(1, a, i, l.db[a]);
            }
            e.lo[i] = l.tmin, e.hi[i] = l.tmax;
        }
        p_.instance = instance;
        return enter(e);
    }
};

}  // namespace

void tracePacket(const RteAccel& accel, const uint32_t* treeletOf, bool rayQueues, uint32_t maxStackDepth, Packet& p) {
    Tracer(accel, treeletOf, rayQueues, maxStackDepth, p).run();
}

}  // namespace rl::rte_detail
