// Kernels of MultiBPT (thesis lines 3969-3990 and 4176-4182; van Antwerpen
// 2011c): one complete camera sub-path for each light sub-path vertex,
// alternating by iteration with its dual, one light sub-path for each camera
// sub-path vertex. A thread holds the primary sub-path (light, or camera in
// the dual), one secondary sub-path and the one vertex of the primary that
// the secondary connects to (Table 4.2: S x 100 B of vertices, 2 S path
// states). Per step each live thread extends one vertex of whichever
// sub-path it is tracing, so light and camera code interleave in a warp.
//
// The estimator, per sample g (pixel g, light path g): the primary is
// --algo bpt's sub-path g; secondary j of it is an independent sub-path
// (Sampler key mixed with j, j = 0 keeps bpt's key). Secondary j connects
// each of its vertices to primary vertex j only. Secondary 0 is traced even
// when the primary stores no vertex, and only the camera sub-path among
// primary / secondary 0 adds emission and next-event estimation, only the
// light sub-path among them splats to the camera. Each technique (s, t) is
// then sampled once per sample with bpt's density p(light prefix) p(camera
// prefix) (sub-paths of different j are independent), so every phase is
// unbiased with bpt's MIS weights, and so is their alternation.
#pragma once

#include "render/bidir/subpath_steps.h"
#include "render/mapping/simt.h"

namespace rl {

enum MbptCounter : uint32_t { kMbHead = 0, kMbQueueLen, kMbCount };

struct MbptFrame {
    SceneView scene;
    VcmParams params;
    uint32_t iteration = 0, numSamples = 0;
    bool lightDriven = true;  // primary = light sub-path (MultiBPT); false: its dual
    SoaView threads;  // words: running, sample, tracing secondary, secondaries started, primary live, has vertex
    SubpathSlots primary, secondary;
    VertexSlots vertex;
    uint32_t *queueIn = nullptr, *queueOut = nullptr, *counters = nullptr;
    float* film = nullptr;
    LaunchRecord *recLight = nullptr, *recCamera = nullptr;  // the lanes running light / camera code
};

RL_HD inline uint32_t secondaryKey(uint32_t key, uint32_t j) { return key ^ (0x9e3779b9u * j); }

// Starts secondary j of thread i (false when a light sub-path emits nothing: it ends at once).
RL_HD inline bool startSecondary(const MbptFrame& f, uint32_t i, uint32_t g, uint32_t j) {
    SubpathStep q;
    bool ok = true;
    if (f.lightDriven)
        startCameraSubpath(f.scene, f.params, secondaryKey(cameraKey(f.params), j), g, f.iteration, q);
    else
        ok = startLightSubpath(f.scene, f.params, secondaryKey(lightKey(f.params), j), g, f.iteration, q);
    if (ok) f.secondary.store(i, q);
    f.threads.at(3, i) = j + 1;
    return ok;
}

// Idle threads take the next samples from the queue (one atomic per warp) and start their primary.
struct MbptRegenerateKernel {
    MbptFrame f;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        LaneTraffic t[W::kLanes];
        bool idle[W::kLanes], got[W::kLanes];
        uint32_t slot[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            slot[l] = w.index(l);
            idle[l] = w.valid(l) && f.threads.at(0, slot[l]) == 0;
            if (w.valid(l)) t[l].loaded += 4;
        }
        const uint32_t idleMask = w.ballot(idle);
        const uint32_t base = w.fetchAdd(f.counters + kMbHead, popCount(idleMask));
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t g = base + laneRank(idleMask, w.bit(l));
            got[l] = idle[l] && g < f.numSamples;
            if (!got[l]) continue;
            const uint32_t i = slot[l];
            SubpathStep p;
            bool live = true;
            if (f.lightDriven)
                live = startLightSubpath(f.scene, f.params, lightKey(f.params), g, f.iteration, p);
            else
                startCameraSubpath(f.scene, f.params, cameraKey(f.params), g, f.iteration, p);
            if (live) f.primary.store(i, p);
            f.threads.at(0, i) = 1;
            f.threads.at(1, i) = g;
            f.threads.at(2, i) = live ? 0u : 1u;  // nothing emitted: secondary 0 at once, with no vertex
            f.threads.at(3, i) = 0;
            f.threads.at(4, i) = live ? 1u : 0u;
            f.threads.at(5, i) = 0;
            if (!live) startSecondary(f, i, g, 0);  // a camera secondary: always starts
            t[l].stored += SubpathSlots::kBytes + 24;
        }
        const uint32_t m = w.ballot(got);
        const uint32_t qb = w.fetchAdd(f.counters + kMbQueueLen, popCount(m));
        for (int l = 0; l < W::kLanes; ++l)
            if (got[l]) f.queueIn[qb + laneRank(m, w.bit(l))] = slot[l];
        w.record(rec, m, t);
    }
};

// One vertex of each queued thread's current sub-path; threads still working are compacted into queueOut.
struct MbptExtendKernel {
    MbptFrame f;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes], keep[W::kLanes], lightLane[W::kLanes], cameraLane[W::kLanes];
        uint32_t slot[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            keep[l] = lightLane[l] = cameraLane[l] = false;
            if (!act[l]) continue;
            const uint32_t i = slot[l] = f.queueIn[w.index(l)];
            const uint32_t g = f.threads.at(1, i), j = f.threads.at(3, i);
            const bool tracingSecondary = f.threads.at(2, i) != 0;
            t[l].loaded += 4 + 16;
            BidirCounters c;
            auto splat = [&](uint32_t pixel, const Vec3& val) { addToFilm(f.film, pixel, val); };
            const bool light = f.lightDriven != tracingSecondary;  // this step runs light code
            lightLane[l] = light;
            cameraLane[l] = !light;
            const SubpathSlots& sub = tracingSecondary ? f.secondary : f.primary;
            SubpathStep s = sub.load(i);
            t[l].loaded += SubpathSlots::kBytes;
            LightVertex v;
            bool gotVertex = false, more;
            Vec3 radiance(0.f);
            // Secondary 0 and the primary are bpt's pair: the camera one estimates emission and NEE, the
            // light one splats; later secondaries only connect.
            const bool first = !tracingSecondary || j == 1;
            if (light)
                more = extendLightSubpath(f.scene, tracer, f.params, f.iteration, s, v, gotVertex, c,
                                          first ? &splat : static_cast<decltype(&splat)>(nullptr));
            else
                more =
                    extendCameraSubpath(f.scene, tracer, f.params, f.iteration, s, first, {radiance, v, gotVertex}, c);
            if (more) {
                sub.store(i, s);
                t[l].stored += SubpathSlots::kBytes;
            }
            bool done = false;
            if (tracingSecondary) {
                if (gotVertex && f.threads.at(5, i)) {  // connect to the primary's vertex j - 1
                    const LightVertex pv = f.vertex.load(i);
                    t[l].loaded += VertexSlots::kBytes;
                    radiance += light ? connectStoredVertices(f.scene, tracer, f.params, pv, v, c)
                                      : connectStoredVertices(f.scene, tracer, f.params, v, pv, c);
                }
                if (!more) {
                    f.threads.at(2, i) = 0;
                    done = f.threads.at(4, i) == 0;
                }
            } else {
                f.threads.at(4, i) = more ? 1u : 0u;
                if (gotVertex || (!more && j == 0)) {  // secondary j for this vertex (0 is always traced)
                    f.threads.at(5, i) = gotVertex ? 1u : 0u;
                    if (gotVertex) {
                        f.vertex.store(i, v);
                        t[l].stored += VertexSlots::kBytes;
                    }
                    if (startSecondary(f, i, g, j)) {
                        f.threads.at(2, i) = 1;
                        t[l].stored += SubpathSlots::kBytes;
                    } else {
                        done = !more;
                    }
                } else {
                    done = !more;
                }
            }
            addToFilm(f.film, g, radiance);
            if (done) f.threads.at(0, i) = 0;
            keep[l] = !done;
            t[l].stored += 12;
            t[l].rays += uint32_t(c.rays);
            t[l].shadowRays += uint32_t(c.shadowRays);
        }
        const uint32_t m = w.ballot(keep);
        const uint32_t qb = w.fetchAdd(f.counters + kMbQueueLen, popCount(m));
        for (int l = 0; l < W::kLanes; ++l)
            if (keep[l]) f.queueOut[qb + laneRank(m, w.bit(l))] = slot[l];
        w.record(rec, w.ballot(act), t);
        const LaneTraffic none[W::kLanes] = {};
        w.record(f.recLight, w.ballot(lightLane), none);
        w.record(f.recCamera, w.ballot(cameraLane), none);
    }
};

}  // namespace rl
