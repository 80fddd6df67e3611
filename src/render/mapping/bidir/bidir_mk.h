// Multi-kernel camera pass of LVC-BPTmk and VCMmk (thesis lines 4146-4149,
// 4783-4797) on StreamingPTmk (lines 3498-3551): camera sub-paths in two
// struct-of-arrays pools (threadsIn, threadsOut), the live ones compacted and
// new pixels regenerated behind them, one launch per kernel per step over the
// live paths: extend (finish the previous vertex: BSDF sampling; trace; emission),
// connect (next-event estimation and the connections to the light vertex
// cache, their shadow rays compacted into a queue), shadow (one lane per
// shadow ray) and, for VCM, merge. The steps are traceCameraPath's (vcm_camera.h)
// in its order, with its random numbers (the sampler's dimension is stored
// with the slot) and its order of additions, so the image is the reference's.
#pragma once

#include "render/mapping/bidir/bidir_sk.h"
#include "render/mapping/path_state.h"

namespace rl {

constexpr uint32_t kMaxMkShadowRays = 32;  // per camera vertex: NEE + the cache connections
enum CameraFlags : uint32_t { kAtVertex = 1, kGathered = 2 };
enum MkCounter : uint32_t { kMkLive = kNumBidirCounters, kMkShadowCount, kNumMkCounters };

struct CameraPathState {
    uint32_t pixel = kNoPath;
    Ray ray;
    SubpathState st;
    Vec3 color{0.f};
    uint32_t dimension = 0;
    Vec3 position, ns, ng, wo, kd;  // the vertex the extend kernel found (kAtVertex)
    uint32_t material = 0, flags = 0;
};

struct CameraSlots {  // 38 words (152 B) a slot
    static constexpr uint32_t kWords = 38, kBytes = kWords * 4;
    SoaView v;
    RL_HD uint32_t pixel(uint32_t i) const { return v.at(0, i); }
    RL_HD CameraPathState load(uint32_t i) const {
        CameraPathState s;
        s.pixel = v.at(0, i);
        s.ray = v.getRay(1, i);
        s.st.throughput = v.getVec(9, i);
        s.st.pathLength = v.at(12, i);
        s.st.dVCM = bitsFloat(v.at(13, i));
        s.st.dVC = bitsFloat(v.at(14, i));
        s.st.dVM = bitsFloat(v.at(15, i));
        s.st.specularPath = v.at(16, i) != 0;
        s.color = v.getVec(17, i);
        s.dimension = v.at(20, i);
        s.position = v.getVec(21, i);
        s.ns = v.getVec(24, i);
        s.ng = v.getVec(27, i);
        s.wo = v.getVec(30, i);
        s.kd = v.getVec(33, i);
        s.material = v.at(36, i);
        s.flags = v.at(37, i);
        return s;
    }
    RL_HD void store(uint32_t i, const CameraPathState& s) const {
        v.at(0, i) = s.pixel;
        v.putRay(1, i, s.ray);
        v.putVec(9, i, s.st.throughput);
        v.at(12, i) = s.st.pathLength;
        v.at(13, i) = floatBits(s.st.dVCM);
        v.at(14, i) = floatBits(s.st.dVC);
        v.at(15, i) = floatBits(s.st.dVM);
        v.at(16, i) = s.st.specularPath ? 1u : 0u;
        v.putVec(17, i, s.color);
        v.at(20, i) = s.dimension;
        v.putVec(21, i, s.position);
        v.putVec(24, i, s.ns);
        v.putVec(27, i, s.ng);
        v.putVec(30, i, s.wo);
        v.putVec(33, i, s.kd);
        v.at(36, i) = s.material;
        v.at(37, i) = s.flags;
    }
};

// Per slot: the contributions of its vertex before visibility (0: NEE, 1 + k: cache connection k) and
// the mask of those the reference adds (its `continue` skips a connection of too long a path).
struct ContributionSlots {
    SoaView v;
    uint32_t entries = 1;  // 1 + connections per vertex
    RL_HD Vec3 get(uint32_t i, uint32_t j) const { return v.getVec(3 * j, i); }
    RL_HD void put(uint32_t i, uint32_t j, const Vec3& c) const { v.putVec(3 * j, i, c); }
    RL_HD uint32_t& mask(uint32_t i) const { return v.at(3 * entries, i); }
    static uint32_t words(uint32_t entries) { return 3 * entries + 1; }
};

struct ShadowQueue {  // entry: slot, contribution index, ray (40 B)
    static constexpr uint32_t kWords = 10, kBytes = kWords * 4;
    SoaView v;
};

struct MkFrame {
    BidirFrame f;
    CameraSlots slots;
    ContributionSlots contrib;
    ShadowQueue queue;
    RL_HD VertexBsdf bsdf(const CameraPathState& s) const {
        return makeVertexBsdf(f.scene.materials[s.material], s.kd, s.ns, s.ng, s.wo, TransportMode::Radiance);
    }
    RL_HD Sampler sampler(const CameraPathState& s) const {
        Sampler rng(cameraKey(f.p), f.iteration, s.pixel, 0, f.p.sampler);
        rng.skipTo(s.dimension);
        return rng;
    }
    RL_HD void finish(CameraPathState& s, BidirCounters& c) const {
        Vec3 col = s.color;
        if (!isFiniteVec(col)) {
            ++c.dropped;
            col = Vec3(0.f);
        }
        f.results[3 * size_t(s.pixel)] = col.x;
        f.results[3 * size_t(s.pixel) + 1] = col.y;
        f.results[3 * size_t(s.pixel) + 2] = col.z;
        s.pixel = kNoPath;
        s.flags = 0;
    }
    // The NEE and connection sums of the vertex, in traceCameraPath's order.
    RL_HD void gather(uint32_t i, CameraPathState& s) const {
        const uint32_t m = contrib.mask(i);
        if (m & 1u) s.color += s.st.throughput * contrib.get(i, 0);
        if ((m & 1u) && f.lv.count > 0) {
            Vec3 sum(0.f);
            for (uint32_t k = 0; k < f.p.lvcConnections; ++k)
                if (m & (2u << k)) sum += contrib.get(i, 1 + k);
            s.color += s.st.throughput * sum * f.p.lvcScale;
        }
        s.flags |= kGathered;
    }
};

// traceCameraPath's set-up of a camera path.
RL_HD inline CameraPathState generateCameraPath(const MkFrame& m, uint32_t pixel) {
    const SceneView& s = m.f.scene;
    CameraPathState c;
    c.pixel = pixel;
    Sampler rng(cameraKey(m.f.p), m.f.iteration, pixel, 0, m.f.p.sampler);
    c.ray = startCameraPath(s, m.f.p, rng, pixel, c.st);
    c.dimension = rng.dimension;
    return c;
}

// The top of traceCameraPath's loop: the ray cast, emission, the termination tests; true when the path has a
// vertex to connect from.
template <class Tracer>
RL_HD bool extendCameraPath(const MkFrame& m, const Tracer& tracer, CameraPathState& c, BidirCounters& cnt) {
    CameraVertex cv;
    if (arriveAtCameraVertex(m.f.scene, tracer, m.f.p, c.ray, c.st, true, c.color, cv, cnt) != CameraArrival::AtVertex)
        return false;
    const SurfaceHit& sh = cv.sh;
    const VertexBsdf& b = cv.b;
    c.position = sh.position;
    c.ns = sh.shadingNormal;
    c.ng = sh.geometricNormal;
    c.wo = b.woWorld;
    c.kd = b.kd;
    c.material = sh.material;
    c.flags = kAtVertex;
    return true;
}

// Kernel extend (StreamingPTmk's kernels (a) and (b) folded, lines 3498-3551): lanes [0, liveIn) continue
// the camera paths compacted into m.slots (threadsIn) by the previous launch: first the sums of the vertex
// (LVC-BPTmk has no merge kernel to add them), then BSDF sampling; lanes [liveIn, lanes) start the pixels
// queueHead + (lane - liveIn), regenerated behind the live paths; every lane then traces its ray. Paths at a
// vertex are compacted into `out` (threadsOut) at base + laneRank, one atomic per warp on kMkLive, so the
// kernels after it launch over the live paths alone, with at most one partial warp.
template <class Tracer>
struct MkExtendKernel {
    MkFrame m;
    CameraSlots out;
    uint32_t liveIn = 0, queueHead = 0;
    LaunchRecord* rec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        CameraPathState s[W::kLanes];
        bool act[W::kLanes], live[W::kLanes];
        LaneTraffic t[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            live[l] = false;
            if (!act[l]) continue;
            const uint32_t i = w.index(l);
            if (i < liveIn) {
                s[l] = m.slots.load(i);
                t[l].loaded += CameraSlots::kBytes;
            } else {
                s[l] = generateCameraPath(m, queueHead + (i - liveIn));
            }
        }
        for (int l = 0; l < W::kLanes; ++l) {
            if (!act[l]) continue;
            BidirCounters c;
            CameraPathState& cs = s[l];
            bool more = true;
            if (cs.flags & kAtVertex) {
                if (!(cs.flags & kGathered)) m.gather(w.index(l), cs), t[l].loaded += (3 * m.contrib.entries + 1) * 4;
                Sampler rng = m.sampler(cs);
                Vec3 wi;
                more = scatter(m.f.p, m.bsdf(cs), rng, cs.st, wi);
                cs.dimension = rng.dimension;
                if (more) cs.ray = spawnRay(cs.position, cs.ng, wi), ++cs.st.pathLength;
            }
            cs.flags = 0;
            if (more) more = extendCameraPath(m, tracer, cs, c);
            if (!more) m.finish(cs, c), t[l].stored += 12u;
            live[l] = more;
            t[l].rays += uint32_t(c.rays);
            addTotals(m.f, c);
        }
        const uint32_t liveMask = w.ballot(live);
        const uint32_t base = w.fetchAdd(m.f.counters + kMkLive, popCount(liveMask));
        for (int l = 0; l < W::kLanes; ++l) {
            if (!live[l]) continue;
            out.store(base + laneRank(liveMask, w.bit(l)), s[l]);
            t[l].stored += CameraSlots::kBytes;
        }
        w.record(rec, w.ballot(act), t);
    }
};

// Kernel connect: at each non-delta vertex, NEE and the connections to cache vertices chosen uniformly
// (thesis Algorithm LVC-BPT), contributions kept per slot, their shadow rays appended to the queue.
template <class Tracer>
struct MkConnectKernel {
    MkFrame m;
    LaunchRecord* rec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer&) const {
        const SceneView& sv = m.f.scene;
        const VcmParams& p = m.f.p;
        bool act[W::kLanes];
        uint32_t n[W::kLanes];
        uint32_t which[W::kLanes][kMaxMkShadowRays];
        Ray rays[W::kLanes][kMaxMkShadowRays];
        LaneTraffic t[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            n[l] = 0;
            act[l] = false;
            if (!w.valid(l) || m.slots.pixel(w.index(l)) == kNoPath) continue;
            const uint32_t i = w.index(l);
            CameraPathState s = m.slots.load(i);
            t[l].loaded += CameraSlots::kBytes;
            if (!(s.flags & kAtVertex)) continue;
            uint32_t mask = 0;
            if (!isPurelySpecular(sv.materials[s.material]) && p.useVC) {
                act[l] = true;
                BidirCounters c;
                VertexBsdf b = m.bsdf(s);
                Sampler rng = m.sampler(s);
                Ray sh;
                Vec3 nee = neeContribution(sv, p, b, s.position, s.st, rng, c, sh);
                m.contrib.put(i, 0, nee);
                mask |= 1u;
                if (!isBlack(nee)) which[l][n[l]] = 0, rays[l][n[l]++] = sh;
                for (uint32_t k = 0; m.f.lv.count > 0 && k < p.lvcConnections; ++k) {
                    uint32_t vi = uint32_t(minf(float(m.f.lv.count - 1), floorf(rng.next() * float(m.f.lv.count))));
                    const LightVertex& v = m.f.lv.vertices[vi];
                    t[l].loaded += uint32_t(sizeof(LightVertex));
                    if (v.pathLength + s.st.pathLength + 1 > p.maxDepth) continue;
                    Vec3 cc = connectionContribution(sv, p, b, s.position, s.st, v, c, sh);
                    m.contrib.put(i, 1 + k, cc);
                    mask |= 2u << k;
                    if (!isBlack(cc)) which[l][n[l]] = 1 + k, rays[l][n[l]++] = sh;
                }
                m.slots.v.at(20, i) = rng.dimension;
                // The sampler dimension and one contribution per connection (NEE and the cache's).
                t[l].stored += uint32_t(sizeof(uint32_t) + sizeof(Vec3) * (1 + p.lvcConnections));
                t[l].shadowRays += uint32_t(c.shadowRays);
                addTotals(m.f, c);
            }
            m.contrib.mask(i) = mask;
            m.slots.v.at(37, i) = s.flags & ~uint32_t(kGathered);
            t[l].stored += 8u;
        }
        uint32_t offset[W::kLanes];
        appendOffsets(w, m.f.counters + kMkShadowCount, n, offset);
        for (int l = 0; l < W::kLanes; ++l)
            for (uint32_t j = 0; j < n[l]; ++j) {
                m.queue.v.at(0, offset[l] + j) = w.index(l);
                m.queue.v.at(1, offset[l] + j) = which[l][j];
                m.queue.v.putRay(2, offset[l] + j, rays[l][j]);
                t[l].stored += ShadowQueue::kBytes;
            }
        w.record(rec, w.ballot(act), t);
    }
};

// Kernel shadow: one lane per queued shadow ray; an occluded one zeroes its contribution.
template <class Tracer>
struct MkShadowKernel {
    MkFrame m;
    uint32_t count = 0;
    LaunchRecord* rec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        bool act[W::kLanes];
        LaneTraffic t[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l) && w.index(l) < count;
            if (!act[l]) continue;
            const uint32_t e = w.index(l);
            t[l].loaded += ShadowQueue::kBytes;
            if (tracer.occluded(m.queue.v.getRay(2, e))) {
                m.contrib.put(m.queue.v.at(0, e), m.queue.v.at(1, e), Vec3(0.f));
                t[l].stored += 12u;
            }
        }
        w.record(rec, w.ballot(act), t);
    }
};

// Kernel merge (VCMmk): at each vertex the sums of the connect kernel, then merging with the light
// vertices in range (PBPM's query, MIS-weighted: report eqs. 38-39).
template <class Tracer>
struct MkMergeKernel {
    MkFrame m;
    LaunchRecord* rec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer&) const {
        const VcmParams& p = m.f.p;
        bool act[W::kLanes];
        LaneTraffic t[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = false;
            if (!w.valid(l) || m.slots.pixel(w.index(l)) == kNoPath) continue;
            const uint32_t i = w.index(l);
            CameraPathState s = m.slots.load(i);
            t[l].loaded += CameraSlots::kBytes + (3 * m.contrib.entries + 1) * 4;
            if (!(s.flags & kAtVertex)) continue;
            act[l] = true;
            m.gather(i, s);
            if (!isPurelySpecular(m.f.scene.materials[s.material]) && p.useVM) {
                VertexBsdf mb = m.bsdf(s);
                const SubpathState& st = s.st;
                const LightVertexSet& lv = m.f.lv;
                Vec3 sum(0.f);
                uint32_t merges = 0;
                m.f.gv.query(s.position, p.radius, lv.positions, [&](uint32_t idx, float weight) {
                    const LightVertex& v = lv.vertices[idx];
                    if (v.pathLength + st.pathLength > p.maxDepth) return;
                    VertexEval e;
                    if (!evalVertex(mb, v.wo, e)) return;
                    Vec3 f = e.f * (1.f / fabsf(mb.frame.toLocal(v.wo).z));
                    float wgt = misMerge(p, st, v, e.pdfDir, e.pdfRev);
                    sum += f * v.throughput * (wgt * weight);
                    ++merges;
                });
                if (merges) atomicAdd64(m.f.totals + kTotalMerges, merges);
                t[l].loaded += merges * uint32_t(sizeof(LightVertex));
                s.color += st.throughput * sum * p.vmNormalization;
            }
            m.slots.v.putVec(17, i, s.color);
            m.slots.v.at(37, i) = s.flags;
            t[l].stored += uint32_t(sizeof(Vec3) + sizeof(uint32_t));  // color and flags
        }
        w.record(rec, w.ballot(act), t);
    }
};

}  // namespace rl
