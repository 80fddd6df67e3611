// Kernels of van Antwerpen's streaming BPT (thesis Algorithm StreamingBPT,
// lines 3999-4059): a pool of S threads, each holding one camera and one
// light sub-path (a pair) with up to L stored vertices each (SoA, vertex j
// of slot s at j * S + s: Table 4.2's 2 S L B). Both sub-paths are extended
// one vertex per step over compacted queues of the live sub-paths; when more
// than 60 % of the pool's pairs have both sub-paths terminated, every vertex
// pair of the terminated threads is connected by one lane per pair, formed
// implicitly from a prefix sum over the pairs per thread. Pair g of a frame
// is pixel g's camera path and light path g, keyed as --algo bpt keys them.
#pragma once

#include "render/bidir/subpath_steps.h"
#include "render/mapping/simt.h"

namespace rl {

enum SbptCounter : uint32_t { kSbHead = 0, kSbLightLen, kSbCameraLen, kSbTerminated, kSbCount };
enum SbptSlotState : uint32_t { kSbIdle = 0, kSbRunning = 1, kSbTerminatedPair = 2 };

// Per thread: state, pair index, camera / light vertices stored, live sub-paths.
struct PairSlots {
    static constexpr uint32_t kWords = 5;
    SoaView v;
};

struct SbptFrame {
    SceneView scene;
    VcmParams params;
    uint32_t iteration = 0, numPairs = 0, pool = 0, maxVertices = 0;
    PairSlots pairs;
    SubpathSlots camera, light;
    VertexSlots cameraVertices, lightVertices;  // capacity pool * maxVertices
    uint32_t *lightIn = nullptr, *lightOut = nullptr, *cameraIn = nullptr, *cameraOut = nullptr;
    uint32_t* pairStart = nullptr;  // pool + 1: exclusive prefix sum of the vertex pairs per thread
    uint32_t* counters = nullptr;
    float* film = nullptr;  // this frame's image (W H 3)
};

// Warp-aggregated append of the lanes in `push` to queue q (counter c): one atomic per warp.
template <class W>
RL_HD void appendToQueue(W& w, const bool* push, const uint32_t* value, uint32_t* q, uint32_t* c) {
    const uint32_t m = w.ballot(push);
    const uint32_t base = w.fetchAdd(c, popCount(m));
    for (int l = 0; l < W::kLanes; ++l)
        if (push[l]) q[base + laneRank(m, w.bit(l))] = value[l];
}

// "if thread is idle: setup camera path, setup light path": idle and connected threads take the next pair.
struct SbptRegenerateKernel {
    SbptFrame f;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        LaneTraffic t[W::kLanes];
        bool idle[W::kLanes], got[W::kLanes], lightLive[W::kLanes];
        uint32_t slot[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            slot[l] = w.index(l);
            idle[l] = w.valid(l) && f.pairs.v.at(0, slot[l]) != kSbRunning;
            if (w.valid(l)) t[l].loaded += 4;
        }
        const uint32_t idleMask = w.ballot(idle);
        const uint32_t base = w.fetchAdd(f.counters + kSbHead, popCount(idleMask));
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t g = base + laneRank(idleMask, w.bit(l));
            got[l] = idle[l] && g < f.numPairs;
            lightLive[l] = false;
            if (!idle[l]) continue;
            f.pairs.v.at(0, slot[l]) = got[l] ? kSbRunning : kSbIdle;
            t[l].stored += 4;
            if (!got[l]) continue;
            SubpathStep c, li;
            startCameraSubpath(f.scene, f.params, cameraKey(f.params), g, f.iteration, c);
            lightLive[l] = startLightSubpath(f.scene, f.params, lightKey(f.params), g, f.iteration, li);
            f.camera.store(slot[l], c);
            if (lightLive[l]) f.light.store(slot[l], li);
            f.pairs.v.at(1, slot[l]) = g;
            f.pairs.v.at(2, slot[l]) = 0;
            f.pairs.v.at(3, slot[l]) = 0;
            f.pairs.v.at(4, slot[l]) = lightLive[l] ? 2u : 1u;
            t[l].stored += SubpathSlots::kBytes * (lightLive[l] ? 2 : 1) + 16;
        }
        appendToQueue(w, got, slot, f.cameraIn, f.counters + kSbCameraLen);
        appendToQueue(w, lightLive, slot, f.lightIn, f.counters + kSbLightLen);
        w.record(rec, w.ballot(got), t);
    }
};

// "Extend thread.light / thread.camera, thread.*Vertices += vertex": one vertex of each queued sub-path;
// survivors are compacted into the out queue; a thread whose second sub-path ends is counted terminated.
struct SbptExtendKernel {
    SbptFrame f;
    bool lightSide = true;
    uint32_t lanes = 0;  // queue length
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes], more[W::kLanes], ended[W::kLanes];
        uint32_t slot[W::kLanes];
        const SubpathSlots& sub = lightSide ? f.light : f.camera;
        const VertexSlots& verts = lightSide ? f.lightVertices : f.cameraVertices;
        const uint32_t* in = lightSide ? f.lightIn : f.cameraIn;
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            more[l] = ended[l] = false;
            if (!act[l]) continue;
            slot[l] = in[w.index(l)];
            SubpathStep s = sub.load(slot[l]);
            t[l].loaded += 4 + SubpathSlots::kBytes;
            BidirCounters c;
            LightVertex v;
            bool stored = false;
            if (lightSide) {
                auto splat = [&](uint32_t pixel, const Vec3& val) { addToFilm(f.film, pixel, val); };
                more[l] = extendLightSubpath(f.scene, tracer, f.params, f.iteration, s, v, stored, c, &splat);
            } else {
                Vec3 radiance(0.f);
                more[l] =
                    extendCameraSubpath(f.scene, tracer, f.params, f.iteration, s, true, {radiance, v, stored}, c);
                addToFilm(f.film, s.index, radiance);
            }
            t[l].rays += uint32_t(c.rays);
            t[l].shadowRays += uint32_t(c.shadowRays);
            const uint32_t countWord = lightSide ? 3 : 2;
            if (stored) {
                const uint32_t n = f.pairs.v.at(countWord, slot[l]);
                if (n < f.maxVertices) {  // never full: a sub-path stores at most maxDepth - 1 vertices
                    verts.store(n * f.pool + slot[l], v);
                    f.pairs.v.at(countWord, slot[l]) = n + 1;
                    t[l].stored += VertexSlots::kBytes + 4;
                }
                t[l].loaded += 4;
            }
            if (more[l]) {
                sub.store(slot[l], s);
                t[l].stored += SubpathSlots::kBytes;
            } else {
                // The light and camera halves run in separate launches, so this read-modify-write is race-free.
                const uint32_t live = f.pairs.v.at(4, slot[l]) - 1;
                f.pairs.v.at(4, slot[l]) = live;
                if (live == 0) f.pairs.v.at(0, slot[l]) = kSbTerminatedPair;
                ended[l] = live == 0;
                t[l].loaded += 4;
                t[l].stored += live == 0 ? 8 : 4;
            }
        }
        appendToQueue(w, more, slot, lightSide ? f.lightOut : f.cameraOut,
                      f.counters + (lightSide ? kSbLightLen : kSbCameraLen));
        w.fetchAdd(f.counters + kSbTerminated, popCount(w.ballot(ended)));
        w.record(rec, w.ballot(act), t);
    }
};

// "foreach thread in all terminated threads: generate all vertex pairs": their count per thread (the scan's input).
struct SbptConnectSelectKernel {
    SbptFrame f;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l) && f.pairs.v.at(0, w.index(l)) == kSbTerminatedPair;
            if (!w.valid(l)) continue;
            t[l].loaded += 4;
            uint32_t n = 0;
            if (act[l]) {
                n = f.pairs.v.at(2, w.index(l)) * f.pairs.v.at(3, w.index(l));
                t[l].loaded += 8;
            }
            f.pairStart[w.index(l)] = n;
            t[l].stored += 4;
        }
        w.record(rec, w.ballot(act), t);
    }
};

// "foreach vertex pair: shadowRay = pair.light to pair.camera; accumulate": one lane per pair; lane g finds its
// thread by binary search in the prefix sum, then its camera vertex i and light vertex j.
struct SbptConnectKernel {
    SbptFrame f;
    uint32_t lanes = 0;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            if (!act[l]) continue;
            const uint32_t g = w.index(l);
            uint32_t lo = 0, hi = f.pool;  // last slot with pairStart <= g
            while (hi - lo > 1) {
                const uint32_t mid = (lo + hi) / 2;
                if (f.pairStart[mid] <= g)
                    lo = mid;
                else
                    hi = mid;
            }
            while (f.pairStart[lo + 1] <= g) ++lo;  // skip threads without pairs
            const uint32_t r = g - f.pairStart[lo], nl = f.pairs.v.at(3, lo);
            const uint32_t i = r / nl, j = r - i * nl;
            const LightVertex cam = f.cameraVertices.load(i * f.pool + lo);
            const LightVertex lv = f.lightVertices.load(j * f.pool + lo);
            t[l].loaded += 2 * VertexSlots::kBytes + 12;
            BidirCounters c;
            const Vec3 contrib = connectStoredVertices(f.scene, tracer, f.params, cam, lv, c);
            addToFilm(f.film, f.pairs.v.at(1, lo), contrib);
            t[l].shadowRays += uint32_t(c.shadowRays);
        }
        w.record(rec, w.ballot(act), t);
    }
};

}  // namespace rl
