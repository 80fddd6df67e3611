// Single-kernel mappings of the bidirectional family (thesis 4.4.4, 4.5, 4.6.2):
// NaiveBPT (two NaivePTsk loops in one kernel of persistent threads, line 4190),
// LVC-BPTsk / VCMsk and the photon-mapping passes (RegenerationPTsk's persistent
// lanes, lines 3681-3715 and 4146-4149). Every kernel is a per-vertex loop: at
// each iteration of its warp a lane advances its sub-path by one vertex
// (extendLightSubpath of light_subpath.h, cameraWalkVertex of vcm_camera.h, the
// reference's own steps with its random numbers), and the lanes active at that
// iteration are what the SIMT counters record, on both back ends.
#pragma once

#include "render/bidir/vcm_camera.h"
#include "render/bidir/vcm_light.h"
#include "render/mapping/simt.h"
#include "render/photon/photon_search.h"

namespace rl {

struct SplatRecord {  // a light-tracing contribution to the film (report eq. 44)
    uint32_t pixel;
    Vec3 value;
};

enum BidirCounter : uint32_t { kBidirQueueHead, kBidirVertexCount, kBidirSplatCount, kNumBidirCounters };
enum BidirTotal : uint32_t { kTotalConnections, kTotalMerges, kTotalDropped, kTotalPrepared, kNumBidirTotals };

// Everything a kernel of one frame (= one iteration of the reference) sees.
struct BidirFrame {
    SceneView scene;
    VcmParams p;
    uint32_t iteration = 0, numPaths = 0;  // light paths = camera paths = pixels
    uint32_t perPath = 0;                  // vertices (and splats) a light path can keep: maxDepth + 1
    LightVertex* laneVertices = nullptr;   // per-lane scratch, lane * perPath (Table 4.2's L E 100 B)
    SplatRecord* laneSplats = nullptr;
    // Light pass output, appended with warp-aggregated atomics (LVCache[vertexCount++], line 4117).
    LightVertex* vertices = nullptr;
    SplatRecord* splats = nullptr;
    uint32_t vertexCapacity = 0, splatCapacity = 0;
    uint32_t* pathVertices = nullptr;      // per light path: count, offset into `vertices`
    uint32_t* pathSplats = nullptr;        // per light path: count, offset into `splats`
    uint32_t* counters = nullptr;          // BidirCounter
    unsigned long long* totals = nullptr;  // BidirTotal
    // Camera pass input / output.
    LightVertexSet lv;
    PhotonSearchView gv;
    float* results = nullptr;  // per pixel rgb
    // Stochastic grids: filled by the light pass as it stores each vertex (photon_search.h); else inactive.
    StochasticGridWriter photonGrid;
};

RL_HD inline void addTotals(const BidirFrame& f, const BidirCounters& c) {
    if (c.connections) atomicAdd64(f.totals + kTotalConnections, c.connections);
    if (c.merges) atomicAdd64(f.totals + kTotalMerges, c.merges);
    if (c.dropped) atomicAdd64(f.totals + kTotalDropped, c.dropped);
}

// A lane's light sub-path between two iterations of its loop; its vertices and splats go to the lane's
// scratch (f.laneVertices, f.laneSplats + lane * perPath), in path order.
struct LightLane {
    SubpathStep L;
    uint32_t path = kNoPath, vertices = 0, splats = 0;
};

// Starts light path `path` in s; false when the light emits nothing (the path ends without a vertex).
RL_HD inline bool startLightLane(const BidirFrame& f, uint32_t path, LightLane& s) {
    s.path = path;
    s.vertices = s.splats = 0;
    return startLightSubpath(f.scene, f.p, lightKey(f.p), path, f.iteration, s.L);
}

// One vertex of the lane's light sub-path: traceLightPath's loop body (vcm_light.h); false when it ends.
template <class Tracer>
RL_HD bool stepLightLane(const BidirFrame& f, const Tracer& tracer, uint32_t lane, LightLane& s, LaneTraffic& t) {
    BidirCounters c;
    LightVertex* vertices = f.laneVertices + size_t(lane) * f.perPath;
    SplatRecord* splats = f.laneSplats + size_t(lane) * f.perPath;
    auto splat = [&](uint32_t pixel, const Vec3& v) {
        if (s.splats < f.perPath) splats[s.splats++] = SplatRecord{pixel, v};
    };
    // These mappings map bpt, lvc-bpt and the photon-mapping family, never light tracing alone.
    const bool keep = f.p.useVM || f.p.useVC;
    auto* toCamera = f.p.useVC ? &splat : nullptr;
    LightVertex v;
    bool isVertex = false;
    const bool more = extendLightSubpath(f.scene, tracer, f.p, f.iteration, s.L, v, isVertex, c, toCamera);
    if (isVertex && keep) {
        if (s.vertices < f.perPath) {
            f.photonGrid.insert(v.position, s.path * f.perPath + s.vertices);  // key: (path, vertex)
            vertices[s.vertices++] = v;
        } else
            ++c.dropped;
    }
    t.rays += uint32_t(c.rays);
    t.shadowRays += uint32_t(c.shadowRays);
    addTotals(f, c);
    return more;
}

// Offsets of the lanes' n[l] entries in one buffer: CpuWarp takes one atomic for the warp's total and
// hands out exclusive sums; GpuWarp (a thread per lane) takes one atomic per lane.
template <class W>
RL_HD void appendOffsets(W& w, uint32_t* counter, const uint32_t* n, uint32_t* offset) {
    if constexpr (W::kLanes == 1) {
        offset[0] = n[0] ? atomicFetchAdd(counter, n[0]) : 0u;
    } else {
        uint32_t total = 0;
        for (int l = 0; l < W::kLanes; ++l) total += n[l];
        uint32_t base = w.fetchAdd(counter, total);
        for (int l = 0; l < W::kLanes; ++l) offset[l] = base, base += n[l];
    }
}

// Appends the scratch of the lanes whose light path ended (done[l]) at offsets from appendOffsets, and each
// such path's (count, offset) pairs; withVertices false keeps the vertices in the lane (naive-bpt). Every
// lane of the warp calls it.
template <class W>
RL_HD void appendLightOutput(W& w, const BidirFrame& f, const bool* done, const LightLane* s, bool withVertices,
                             LaneTraffic* t) {
    uint32_t nv[W::kLanes], ns[W::kLanes], vo[W::kLanes], so[W::kLanes];
    for (int l = 0; l < W::kLanes; ++l) {
        nv[l] = done[l] && withVertices ? s[l].vertices : 0u;
        ns[l] = done[l] ? s[l].splats : 0u;
    }
    appendOffsets(w, f.counters + kBidirVertexCount, nv, vo);
    appendOffsets(w, f.counters + kBidirSplatCount, ns, so);
    for (int l = 0; l < W::kLanes; ++l) {
        if (!done[l]) continue;
        const size_t scratch = size_t(w.index(l)) * f.perPath;
        for (uint32_t k = 0; k < nv[l]; ++k)
            if (vo[l] + k < f.vertexCapacity) f.vertices[vo[l] + k] = f.laneVertices[scratch + k];
        for (uint32_t k = 0; k < ns[l]; ++k)
            if (so[l] + k < f.splatCapacity) f.splats[so[l] + k] = f.laneSplats[scratch + k];
        const uint32_t path = s[l].path;
        f.pathVertices[2 * path] = nv[l];
        f.pathVertices[2 * path + 1] = vo[l];
        f.pathSplats[2 * path] = ns[l];
        f.pathSplats[2 * path + 1] = so[l];
        // The vertices, the splats and the path's two (count, offset) pairs.
        t[l].stored += nv[l] * uint32_t(sizeof(LightVertex)) + ns[l] * uint32_t(sizeof(SplatRecord)) +
                       4u * uint32_t(sizeof(uint32_t));
    }
}

// One vertex of a lane's camera path against the light vertices `lv`; when the path ends its colour goes to
// f.results. False when it ends.
template <class Tracer>
RL_HD bool stepCameraLane(const BidirFrame& f, const Tracer& tracer, const LightVertexSet& lv, CameraWalk& walk,
                          LaneTraffic& t) {
    BidirCounters c;
    const bool more = cameraWalkVertex(f.scene, tracer, f.p, f.iteration, lv, f.gv, walk, c);
    if (!more) {
        const Vec3 col = cameraWalkColor(walk, c);
        f.results[3 * size_t(walk.pixel)] = col.x;
        f.results[3 * size_t(walk.pixel) + 1] = col.y;
        f.results[3 * size_t(walk.pixel) + 2] = col.z;
        t.stored += 12u;
    }
    t.rays += uint32_t(c.rays);
    t.shadowRays += uint32_t(c.shadowRays);
    addTotals(f, c);
    return more;
}

RL_HD inline LaunchRecord* stepRecord(LaunchRecord* base, uint32_t step) {
    return base + (step < kMaxSteps ? step : kMaxSteps - 1);
}

// RegenerationPTsk's loop (thesis lines 3681-3715) over sub-paths of one kind: at every iteration of the
// warp its idle lanes take paths from the queue (one atomic for the warp), then every lane with a path
// advances it by one vertex. rec[step]: the lanes that advanced (measured, iteration by iteration);
// regen[step]: the lanes that took a path. Pass: State; start(path, state), false when the path ends at its
// start; step(lane, state, traffic), false when it ends; ended(w, done, states, traffic), called by every
// lane at every iteration with the lanes whose path ended in it.
template <class W, class Pass>
RL_HD void persistentLoop(W& w, const BidirFrame& f, LaunchRecord* rec, LaunchRecord* regen, const Pass& pass) {
    // A block's tail warp has no lane to take paths with, so it could never see the queue exhausted.
    if (!warpHasLanes(w)) return;
    typename Pass::State s[W::kLanes];
    bool act[W::kLanes];
    for (int l = 0; l < W::kLanes; ++l) act[l] = false;
    bool exhausted = false;
    for (uint32_t step = 0;; ++step) {
        LaneTraffic t[W::kLanes];
        bool done[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) done[l] = false;
        if (!exhausted) {
            bool idle[W::kLanes], got[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) idle[l] = w.valid(l) && !act[l];
            const uint32_t idleMask = w.ballot(idle);
            const uint32_t base = w.fetchAdd(f.counters + kBidirQueueHead, popCount(idleMask));
            if (idleMask && base + popCount(idleMask) >= f.numPaths) exhausted = true;
            for (int l = 0; l < W::kLanes; ++l) {
                const uint32_t path = base + laneRank(idleMask, w.bit(l));
                got[l] = idle[l] && path < f.numPaths;
                if (!got[l]) continue;
                act[l] = pass.start(path, s[l]);
                done[l] = !act[l];
            }
            LaneTraffic none[W::kLanes];
            w.record(stepRecord(regen, step), w.ballot(got), none);
        }
        const uint32_t activeMask = w.ballot(act);
        for (int l = 0; l < W::kLanes; ++l)
            if (act[l] && !pass.step(w.index(l), s[l], t[l])) act[l] = false, done[l] = true;
        pass.ended(w, done, s, t);
        if (!activeMask) {
            if (exhausted) break;
            continue;
        }
        w.record(stepRecord(rec, step), activeMask, t);
    }
}

// The light pass of LVC-BPT, VCM and the photon-mapping mappings (LVCache[vertexCount++], line 4117): a
// finished path's vertices and splats are appended with one atomic per warp; the host orders them by path.
template <class Tracer>
struct LightPass {
    using State = LightLane;
    const BidirFrame& f;
    const Tracer& tracer;
    RL_HD bool start(uint32_t path, LightLane& s) const { return startLightLane(f, path, s); }
    RL_HD bool step(uint32_t lane, LightLane& s, LaneTraffic& t) const { return stepLightLane(f, tracer, lane, s, t); }
    template <class W>
    RL_HD void ended(W& w, const bool* done, const LightLane* s, LaneTraffic* t) const {
        appendLightOutput(w, f, done, s, true, t);
    }
};

// The camera pass: camera paths over the pixels, connecting to and merging with f.lv.
template <class Tracer>
struct CameraPass {
    using State = CameraWalk;
    const BidirFrame& f;
    const Tracer& tracer;
    RL_HD bool start(uint32_t pixel, CameraWalk& s) const {
        s = startCameraWalk(f.scene, f.p, pixel, f.iteration);
        return true;
    }
    RL_HD bool step(uint32_t, CameraWalk& s, LaneTraffic& t) const { return stepCameraLane(f, tracer, f.lv, s, t); }
    template <class W>
    RL_HD void ended(W&, const bool*, const CameraWalk*, LaneTraffic*) const {}
};

template <class Tracer>
struct LightPassKernel {
    BidirFrame f;
    LaunchRecord* rec = nullptr;
    LaunchRecord* regen = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        persistentLoop(w, f, rec, regen, LightPass<Tracer>{f, tracer});
    }
};

template <class Tracer>
struct CameraPassKernel {
    BidirFrame f;
    LaunchRecord* rec = nullptr;
    LaunchRecord* regen = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        persistentLoop(w, f, rec, regen, CameraPass<Tracer>{f, tracer});
    }
};

// NaiveBPT (line 4190): persistent warps take 32 pixels at a time (one atomic); lane l traces light path i
// into its scratch, one vertex per iteration of the warp's light loop, then camera path i, connecting to
// those vertices, one vertex per iteration of the camera loop. A lane whose sub-path ended idles until the
// warp's longest ends (NaivePTsk); lightRec / cameraRec[depth]: the lanes that advanced at that depth.
template <class Tracer>
struct NaiveBptKernel {
    BidirFrame f;
    LaunchRecord* lightRec = nullptr;
    LaunchRecord* cameraRec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        if (!warpHasLanes(w)) return;
        for (;;) {
            bool valid[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) valid[l] = w.valid(l);
            const uint32_t mask = w.ballot(valid);
            const uint32_t base = w.fetchAdd(f.counters + kBidirQueueHead, popCount(mask));
            if (base >= f.numPaths) break;
            LightLane s[W::kLanes];
            bool has[W::kLanes], act[W::kLanes], done[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) {
                const uint32_t path = base + laneRank(mask, w.bit(l));
                has[l] = valid[l] && path < f.numPaths;
                act[l] = has[l] && startLightLane(f, path, s[l]);
                done[l] = has[l] && !act[l];
            }
            // Only the splats leave the lane (the film adds them in path order); its vertices stay local.
            for (uint32_t d = 0;; ++d) {
                const uint32_t activeMask = w.ballot(act);
                LaneTraffic t[W::kLanes];
                for (int l = 0; l < W::kLanes; ++l)
                    if (act[l] && !stepLightLane(f, tracer, w.index(l), s[l], t[l])) act[l] = false, done[l] = true;
                appendLightOutput(w, f, done, s, false, t);
                for (int l = 0; l < W::kLanes; ++l) done[l] = false;
                if (!activeMask) break;
                w.record(stepRecord(lightRec, d), activeMask, t);
            }
            CameraWalk walk[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) {
                act[l] = has[l];
                if (has[l]) walk[l] = startCameraWalk(f.scene, f.p, s[l].path, f.iteration);
            }
            for (uint32_t d = 0;; ++d) {
                const uint32_t activeMask = w.ballot(act);
                if (!activeMask) break;
                LaneTraffic t[W::kLanes];
                for (int l = 0; l < W::kLanes; ++l) {
                    if (!act[l]) continue;
                    const LightVertexSet own{f.laneVertices + size_t(w.index(l)) * f.perPath, nullptr, nullptr,
                                             s[l].vertices};
                    act[l] = stepCameraLane(f, tracer, own, walk[l], t[l]);
                }
                w.record(stepRecord(cameraRec, d), activeMask, t);
            }
        }
    }
};

// LVC-BPT's preparation phase (line 4101): light paths that only count the vertices they would store.
template <class Tracer>
struct PreparationKernel {
    BidirFrame f;  // f.p: iteration 0's parameters, f.numPaths: 10,000
    LaunchRecord* rec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        bool act[W::kLanes];
        LaneTraffic t[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l) && w.index(l) < f.numPaths;
            if (!act[l]) continue;
            BidirCounters c;
            auto noSplat = [](uint32_t, const Vec3&) {};
            uint32_t n =
                traceLightPath(f.scene, tracer, f.p, w.index(l), kLvcPreparationIteration, nullptr, 0, c, noSplat);
            atomicAdd64(f.totals + kTotalPrepared, n);
            t[l].rays = uint32_t(c.rays);
            t[l].shadowRays = uint32_t(c.shadowRays);
        }
        w.record(rec, w.ballot(act), t);
    }
};

}  // namespace rl
