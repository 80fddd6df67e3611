// Single-kernel mappings of the bidirectional family (thesis 4.4.4, 4.5, 4.6.2):
// NaiveBPT (two NaivePTsk loops in one kernel of persistent threads, line 4190),
// LVC-BPTsk / VCMsk and the photon-mapping passes (RegenerationPTsk-style
// persistent lanes, lines 4146-4149). Each lane runs the reference's per-path
// kernels (traceLightPath, traceCameraPath), so the estimator is the reference's.
// The lock-step SIMT counters come from each lane's loop iterations (rays of
// its sub-path): a warp's inner loop runs until its last lane's path ends.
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
};

// Per-lane outcome of one sub-path: its loop iterations (>= 1: the lane was busy at least one step).
struct LaneWork {
    uint32_t iterations = 0, vertices = 0, splats = 0;
};

RL_HD inline void addTotals(const BidirFrame& f, const BidirCounters& c) {
    if (c.connections) atomicAdd64(f.totals + kTotalConnections, c.connections);
    if (c.merges) atomicAdd64(f.totals + kTotalMerges, c.merges);
    if (c.dropped) atomicAdd64(f.totals + kTotalDropped, c.dropped);
}

// Light path `path` traced by lane `lane` into its scratch (vertices and splats in path order).
template <class Tracer>
RL_HD LaneWork runLightPath(const BidirFrame& f, const Tracer& tracer, uint32_t lane, uint32_t path, LaneTraffic& t) {
    BidirCounters c;
    LaneWork r;
    LightVertex* tmp = f.laneVertices + size_t(lane) * f.perPath;
    SplatRecord* sp = f.laneSplats + size_t(lane) * f.perPath;
    auto splat = [&](uint32_t pixel, const Vec3& v) {
        if (r.splats < f.perPath) sp[r.splats++] = SplatRecord{pixel, v};
    };
    uint32_t n = traceLightPath(f.scene, tracer, f.p, path, f.iteration, tmp, f.perPath, c, splat);
    r.vertices = n < f.perPath ? n : f.perPath;
    r.iterations = c.rays > 0 ? uint32_t(c.rays) : 1u;
    t.rays += uint32_t(c.rays);
    t.shadowRays += uint32_t(c.shadowRays);
    addTotals(f, c);
    return r;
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

// The largest of the lanes' values (the trip count of a lock-step loop), the same in every lane.
template <class W>
RL_HD uint32_t warpMax(W&, const uint32_t* v) {
    if constexpr (W::kLanes == 1) {
#if defined(__CUDA_ARCH__)
        return __reduce_max_sync(0xffffffffu, v[0]);
#else
        return v[0];
#endif
    } else {
        uint32_t m = 0;
        for (int l = 0; l < W::kLanes; ++l) m = v[l] > m ? v[l] : m;
        return m;
    }
}

// Appends the lanes' scratch vertices and splats (lanes with work[l].iterations > 0) at offsets from
// appendOffsets; counts and offsets per path.
template <class W>
RL_HD void appendLightOutput(W& w, const BidirFrame& f, const LaneWork* work, const uint32_t* path, LaneTraffic* t) {
    uint32_t nv[W::kLanes], ns[W::kLanes], vo[W::kLanes], so[W::kLanes];
    for (int l = 0; l < W::kLanes; ++l) {
        nv[l] = work[l].iterations ? work[l].vertices : 0u;
        ns[l] = work[l].iterations ? work[l].splats : 0u;
    }
    appendOffsets(w, f.counters + kBidirVertexCount, nv, vo);
    appendOffsets(w, f.counters + kBidirSplatCount, ns, so);
    for (int l = 0; l < W::kLanes; ++l) {
        if (!work[l].iterations) continue;
        const uint32_t lane = w.index(l);
        for (uint32_t k = 0; k < nv[l]; ++k)
            if (vo[l] + k < f.vertexCapacity) f.vertices[vo[l] + k] = f.laneVertices[size_t(lane) * f.perPath + k];
        for (uint32_t k = 0; k < ns[l]; ++k)
            if (so[l] + k < f.splatCapacity) f.splats[so[l] + k] = f.laneSplats[size_t(lane) * f.perPath + k];
        f.pathVertices[2 * path[l]] = nv[l];
        f.pathVertices[2 * path[l] + 1] = vo[l];
        f.pathSplats[2 * path[l]] = ns[l];
        f.pathSplats[2 * path[l] + 1] = so[l];
        // The vertices, the splats and the path's two (count, offset) pairs.
        t[l].stored += nv[l] * uint32_t(sizeof(LightVertex)) + ns[l] * uint32_t(sizeof(SplatRecord)) +
                       4u * uint32_t(sizeof(uint32_t));
    }
}

// Camera path of pixel `pixel` against the light vertices `lv`; its colour goes to f.results.
template <class Tracer>
RL_HD uint32_t runCameraPath(const BidirFrame& f, const Tracer& tracer, const LightVertexSet& lv, uint32_t pixel,
                             LaneTraffic& t) {
    BidirCounters c;
    const uint32_t width = uint32_t(f.scene.camera.width);
    Vec3 col = traceCameraPath(f.scene, tracer, f.p, pixel % width, pixel / width, f.iteration, lv, f.gv, c);
    f.results[3 * size_t(pixel)] = col.x;
    f.results[3 * size_t(pixel) + 1] = col.y;
    f.results[3 * size_t(pixel) + 2] = col.z;
    t.rays += uint32_t(c.rays);
    t.shadowRays += uint32_t(c.shadowRays);
    t.stored += 12u;
    addTotals(f, c);
    return c.rays > 0 ? uint32_t(c.rays) : 1u;
}

RL_HD inline LaunchRecord* stepRecord(LaunchRecord* base, uint32_t step) {
    return base + (step < kMaxSteps ? step : kMaxSteps - 1);
}

// RegenerationPTsk's schedule (thesis lines 3681-3715) for whole sub-paths: at every loop iteration of the
// warp its idle lanes take paths from the queue (one atomic), a lane stays busy for its path's iterations.
// rec[step]: lanes with a path; regen[step]: lanes that took one. Light pass (light = true) or camera pass.
template <class Tracer>
struct PersistentPassKernel {
    BidirFrame f;
    bool light = true;
    LaunchRecord* rec = nullptr;
    LaunchRecord* regen = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        uint32_t left[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) left[l] = 0;
        bool exhausted = false;
        for (uint32_t step = 0;; ++step) {
            LaneTraffic t[W::kLanes];
            if (!exhausted) {
                bool idle[W::kLanes], got[W::kLanes];
                for (int l = 0; l < W::kLanes; ++l) idle[l] = w.valid(l) && left[l] == 0;
                const uint32_t idleMask = w.ballot(idle);
                const uint32_t base = w.fetchAdd(f.counters + kBidirQueueHead, popCount(idleMask));
                if (idleMask && base + popCount(idleMask) >= f.numPaths) exhausted = true;
                LaneWork work[W::kLanes];
                uint32_t path[W::kLanes];
                for (int l = 0; l < W::kLanes; ++l) {
                    path[l] = base + laneRank(idleMask, w.bit(l));
                    got[l] = idle[l] && path[l] < f.numPaths;
                    if (!got[l]) continue;
                    if (light) {
                        work[l] = runLightPath(f, tracer, w.index(l), path[l], t[l]);
                    } else {
                        work[l].iterations = runCameraPath(f, tracer, f.lv, path[l], t[l]);
                    }
                    left[l] = work[l].iterations;
                }
                if (light) appendLightOutput(w, f, work, path, t);
                LaneTraffic none[W::kLanes];
                w.record(stepRecord(regen, step), w.ballot(got), none);
            }
            bool act[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) act[l] = left[l] > 0;
            const uint32_t activeMask = w.ballot(act);
            if (!activeMask) break;
            w.record(stepRecord(rec, step), activeMask, t);
            for (int l = 0; l < W::kLanes; ++l)
                if (left[l]) --left[l];
        }
    }
};

// NaiveBPT (line 4190): persistent warps take 32 pixels at a time (one atomic); each lane traces light
// path i into its scratch, then camera path i connecting to those vertices; the warp's light loop and
// then its camera loop last until their longest path ends. lightRec / cameraRec[depth]: lanes alive.
template <class Tracer>
struct NaiveBptKernel {
    BidirFrame f;
    LaunchRecord* lightRec = nullptr;
    LaunchRecord* cameraRec = nullptr;
    template <class W>
    RL_HD void run(W& w, const Tracer& tracer) const {
        for (;;) {
            bool valid[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) valid[l] = w.valid(l);
            const uint32_t mask = w.ballot(valid);
            const uint32_t base = w.fetchAdd(f.counters + kBidirQueueHead, popCount(mask));
            if (!mask || base >= f.numPaths) break;
            LaneWork work[W::kLanes];
            uint32_t path[W::kLanes], lightIt[W::kLanes], camIt[W::kLanes];
            LaneTraffic lt[W::kLanes], ct[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) {
                path[l] = base + laneRank(mask, w.bit(l));
                lightIt[l] = camIt[l] = 0;
                if (!valid[l] || path[l] >= f.numPaths) continue;
                work[l] = runLightPath(f, tracer, w.index(l), path[l], lt[l]);
                LightVertexSet own{f.laneVertices + size_t(w.index(l)) * f.perPath, nullptr, nullptr, work[l].vertices};
                camIt[l] = runCameraPath(f, tracer, own, path[l], ct[l]);
                lightIt[l] = work[l].iterations;
            }
            const uint32_t lightLen = warpMax(w, lightIt), cameraLen = warpMax(w, camIt);
            // Only the splats leave the lane (the film adds them in path order); its vertices stay local.
            for (int l = 0; l < W::kLanes; ++l) work[l].vertices = 0;
            appendLightOutput(w, f, work, path, lt);
            recordLoop(w, lightRec, lightLen, lt, [&](int l) { return lightIt[l]; });
            recordLoop(w, cameraRec, cameraLen, ct, [&](int l) { return camIt[l]; });
        }
    }
    // The lock-step loop of `len` iterations: at depth d the lanes whose path has more than d iterations.
    template <class W, class Len>
    RL_HD static void recordLoop(W& w, LaunchRecord* rec, uint32_t len, LaneTraffic* t, Len&& iterations) {
        LaneTraffic none[W::kLanes];
        for (uint32_t d = 0; d < len; ++d) {
            bool act[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) act[l] = iterations(l) > d;
            w.record(stepRecord(rec, d), w.ballot(act), d == 0 ? t : none);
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
