// The kernels of the path-tracing mappings (thesis 4.3, Algorithms NaivePTmk,
// RegenerationPTmk, StreamingPTmk, NaivePTsk, RegenerationPTsk), written once
// in the SIMT model of simt.h and compiled for the CPU (CpuWarp) and CUDA
// (GpuWarp). Every kernel runs the per-vertex steps of render/integrators/path_tracer.h
// (startPath, shadeVertex, the shadow test), so all mappings compute
// tracePath's estimator with tracePath's random numbers: path g of the run
// (g = frame.firstPath + path index) is pixel g % pixels of iteration
// g / pixels, and its Sampler is keyed exactly as pixelSampler keys it.
#pragma once

#include "render/mapping/path_state.h"
#include "render/mapping/simt.h"

namespace rl {

// Atomic counters of a frame (one uint32 each, in the back end's memory).
enum PtCounter : uint32_t { kQueueHead = 0, kLiveCount = 1, kDirectCount = 2, kRayHead = 3, kNumPtCounters = 4 };

struct PtFrame {
    SceneView scene;
    PathTracerParams params;
    uint64_t firstPath = 0;  // run-wide index of this frame's path 0
    uint32_t numPaths = 0;   // paths in this frame
    uint32_t numPixels = 0;
    float* results = nullptr;      // 3 floats per path: its finished radiance (the film adds them in path order)
    uint32_t* counters = nullptr;  // kNumPtCounters words
};

// First path index within a frame that belongs to pixel p (path g of the run belongs to pixel g % pixels).
RL_HD inline uint64_t firstPathOfPixel(uint64_t firstPath, uint64_t pixels, uint64_t p) {
    return (p + pixels - firstPath % pixels) % pixels;
}

RL_HD inline Sampler pathSampler(const PtFrame& f, uint32_t path, uint32_t dimension) {
    const uint64_t g = f.firstPath + path;
    return Sampler(f.params.seed, uint32_t(g / f.numPixels), uint32_t(g % f.numPixels), dimension, f.params.sampler);
}

// Step "Generate": the camera ray of a path.
RL_HD inline PathVertexState generatePath(const PtFrame& f, uint32_t path) {
    Sampler rng = pathSampler(f, path, 0);
    const uint32_t pixel = uint32_t((f.firstPath + path) % f.numPixels), width = uint32_t(f.scene.camera.width);
    return startPath(f.scene, rng, pixel % width, pixel / width);
}

// Step "Extend path" after the ray cast: shade, next-event estimation up to its shadow ray, roulette, BSDF sample.
RL_HD inline bool shadePath(const PtFrame& f, uint32_t path, PathVertexState& st, bool found, const Hit& hit,
                            ShadowQuery& q) {
    Sampler rng = pathSampler(f, path, st.dimension);
    const bool more = shadeVertex(f.scene, f.params, st, found, hit, rng, q);
    st.dimension = rng.dimension;
    return more;
}

// Step "Extend path": trace, then shade.
template <class Tracer>
RL_HD bool extendPath(const PtFrame& f, const Tracer& tracer, uint32_t path, PathVertexState& st, ShadowQuery& q,
                      LaneTraffic& t) {
    Hit hit;
    ++t.rays;
    const bool found = tracer.intersect(st.ray, hit);
    return shadePath(f, path, st, found, hit, q);
}

// Step "Shadow test": whether the light sample is visible.
template <class Tracer>
RL_HD bool shadowVisible(const Tracer& tracer, const ShadowQuery& q, LaneTraffic& t) {
    ++t.shadowRays;
    return !tracer.occluded(q.ray);
}

RL_HD inline void writeResult(const PtFrame& f, uint32_t path, const Vec3& r) {
    float* o = f.results + size_t(path) * 3;
    o[0] = r.x;
    o[1] = r.y;
    o[2] = r.z;
}

// NaivePTmk (a): path i in slot i.
struct GenerateKernel {
    PtFrame f;
    PathSlots slots;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            if (!act[l]) continue;
            slots.store(w.index(l), w.index(l), generatePath(f, w.index(l)));
            t[l].stored += PathSlots::kBytes;
        }
        w.record(rec, w.ballot(act), t);
    }
};

// RegenerationPTmk (a): idle slots take the next paths of the queue (one atomic per warp).
struct RegenerateKernel {
    PtFrame f;
    PathSlots slots;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        LaneTraffic t[W::kLanes];
        bool idle[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            idle[l] = w.valid(l) && slots.path(w.index(l)) == kNoPath;
            if (w.valid(l)) t[l].loaded += PathSlots::kPathBytes;
        }
        const uint32_t idleMask = w.ballot(idle);
        const uint32_t base = w.fetchAdd(f.counters + kQueueHead, popCount(idleMask));
        bool got[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t p = base + laneRank(idleMask, w.bit(l));
            got[l] = idle[l] && p < f.numPaths;
            if (!got[l]) continue;
            slots.store(w.index(l), p, generatePath(f, p));
            t[l].stored += PathSlots::kBytes;
        }
        w.record(rec, w.ballot(got), t);
    }
};

// NaivePTmk (b) / RegenerationPTmk (b) over path slots that stay in place. With `regenerate`
// (RegenerationPTmk with 2 kernels) idle slots first take a path as kernel (a) does; with
// `inlineShadow` (1 kernel) the shadow ray is traced here instead of by kernel (c).
struct ExtendKernel {
    PtFrame f;
    PathSlots slots;
    ShadowSlots shadow;
    LaunchRecord* rec = nullptr;
    bool regenerate = false, inlineShadow = false;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        uint32_t path[W::kLanes];
        bool idle[W::kLanes], fresh[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            path[l] = w.valid(l) ? slots.path(w.index(l)) : kNoPath;
            if (w.valid(l)) t[l].loaded += PathSlots::kPathBytes;
            idle[l] = regenerate && w.valid(l) && path[l] == kNoPath;
            fresh[l] = false;
        }
        if (regenerate) {
            const uint32_t idleMask = w.ballot(idle);
            const uint32_t base = w.fetchAdd(f.counters + kQueueHead, popCount(idleMask));
            for (int l = 0; l < W::kLanes; ++l) {
                const uint32_t p = base + laneRank(idleMask, w.bit(l));
                if (idle[l] && p < f.numPaths) path[l] = p, fresh[l] = true;
            }
        }
        bool act[W::kLanes], alive[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = path[l] != kNoPath;
            alive[l] = false;
            if (!act[l]) continue;
            const uint32_t i = w.index(l);
            PathVertexState st;
            if (fresh[l]) {
                st = generatePath(f, path[l]);
            } else {
                st = slots.load(i);
                t[l].loaded += PathSlots::kBytes - PathSlots::kPathBytes;
            }
            ShadowQuery q;
            alive[l] = extendPath(f, tracer, path[l], st, q, t[l]);
            if (q.valid && inlineShadow && shadowVisible(tracer, q, t[l])) st.radiance = q.radianceIfVisible;
            if (q.valid && !inlineShadow) {
                shadow.store(i, path[l], alive[l] ? i : kNoPath, q);
                t[l].stored += ShadowSlots::kBytes;
            }
            if (alive[l]) {
                slots.store(i, path[l], st);
                t[l].stored += PathSlots::kBytes;
            } else {
                writeResult(f, path[l], st.radiance);  // a pending shadow ray may still add to it
                slots.setPath(i, kNoPath);
                t[l].stored += PathSlots::kPathBytes;
            }
        }
        w.fetchAdd(f.counters + kLiveCount, popCount(w.ballot(alive)));
        w.record(rec, w.ballot(act), t);
    }
};

// NaivePTmk (c) / RegenerationPTmk (c): the shadow ray of each slot that has one.
struct ShadowKernel {
    PtFrame f;
    PathSlots slots;
    ShadowSlots shadow;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l) && shadow.path(w.index(l)) != kNoPath;
            if (w.valid(l)) t[l].loaded += ShadowSlots::kFlagBytes;
            if (!act[l]) continue;
            const uint32_t i = w.index(l);
            uint32_t path, slot;
            ShadowQuery q;
            shadow.load(i, path, slot, q);
            t[l].loaded += ShadowSlots::kBytes - ShadowSlots::kFlagBytes;
            if (shadowVisible(tracer, q, t[l])) {
                if (slot != kNoPath) {
                    slots.setRadiance(slot, q.radianceIfVisible);
                    t[l].stored += 12;
                } else {
                    writeResult(f, path, q.radianceIfVisible);
                }
            }
            shadow.clear(i);
            t[l].stored += ShadowSlots::kFlagBytes;
        }
        w.record(rec, w.ballot(act), t);
    }
};

// StreamingPTmk (a): the first `count` free slots after the `liveBefore` compacted paths get the
// next paths of the queue, whose head the host knows (no atomic needed: slots and paths are contiguous).
struct StreamRegenerateKernel {
    PtFrame f;
    PathSlots out;
    uint32_t liveBefore = 0, queueHead = 0;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer&) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            if (!act[l]) continue;
            const uint32_t p = queueHead + w.index(l);
            out.store(liveBefore + w.index(l), p, generatePath(f, p));
            t[l].stored += PathSlots::kBytes;
        }
        w.record(rec, w.ballot(act), t);
    }
};

// The ray-casting kernel of the thesis's four-kernel StreamingPTmk (line 3781: kernel (b) split to use
// the dedicated ray casting kernels of Aila et al.), in Aila and Laine's persistent-threads style:
// a launch of at most kPersistentTraceLanes lanes whose warps fetch batches of 32 rays from a global
// counter (one atomic per batch) until the pool [0, count) is exhausted, each lane running
// BvhTracer's while-while traversal (an interior-node loop, then a leaf loop) on its ray
// (kPersistentTraceLanes: render/mapping/simt_target.h).
struct PersistentTraceKernel {
    PtFrame f;
    PathSlots in;
    HitSlots hits;
    uint32_t count = 0;  // rays: in[0, count)
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        if (!warpHasLanes(w)) return;  // a block's tail warp: its batches would go unreported
        for (;;) {
            const uint32_t base = w.fetchAdd(f.counters + kRayHead, kWarpSize);  // the warp's batch
            if (base >= count) break;
            LaneTraffic t[W::kLanes];
            bool act[W::kLanes];
            for (int l = 0; l < W::kLanes; ++l) {
                const uint32_t i = base + laneRank(0xffffffffu, w.bit(l));  // the lane's ray of the batch
                act[l] = i < count;
                if (!act[l]) continue;
                Hit hit;
                const bool found = tracer.intersect(in.ray(i), hit);
                hits.store(i, found, hit);
                ++t[l].rays;
                t[l].loaded += 32;
                t[l].stored += HitSlots::kBytes;
            }
            w.record(rec, w.ballot(act), t);
        }
    }
};

// StreamingPTmk (b): extends the paths of `in` (lanes [0, liveIn)) and compacts the survivors into
// `out` and their shadow rays into `shadow` with warp-aggregated atomics (one per warp and
// queue). With `regenerate` (2 and 1 kernels) lanes from liveIn on start the queue's next paths in
// registers, as kernel (a) would; with `inlineShadow` (1 kernel) shadow rays are traced here.
struct StreamExtendKernel {
    PtFrame f;
    PathSlots in, out;
    ShadowSlots shadow;
    uint32_t liveIn = 0, queueHead = 0;
    bool regenerate = false, inlineShadow = false;
    LaunchRecord* rec = nullptr;
    HitSlots hits{};  // four kernels: the hits of PersistentTraceKernel (no ray cast here)
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        PathVertexState st[W::kLanes];
        ShadowQuery q[W::kLanes];
        uint32_t path[W::kLanes];
        bool act[W::kLanes], alive[W::kLanes], direct[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = alive[l] = direct[l] = false;
            if (!w.valid(l)) continue;
            const uint32_t i = w.index(l);
            if (i < liveIn) {
                path[l] = in.path(i);
                st[l] = in.load(i);
                t[l].loaded += PathSlots::kBytes;
            } else if (regenerate) {
                path[l] = queueHead + (i - liveIn);
                st[l] = generatePath(f, path[l]);
            } else {
                continue;
            }
            act[l] = true;
            if (hits.v.words) {
                Hit hit;
                const bool found = hits.load(i, hit);
                t[l].loaded += HitSlots::kBytes;
                alive[l] = shadePath(f, path[l], st[l], found, hit, q[l]);
            } else {
                alive[l] = extendPath(f, tracer, path[l], st[l], q[l], t[l]);
            }
            if (q[l].valid && inlineShadow && shadowVisible(tracer, q[l], t[l]))
                st[l].radiance = q[l].radianceIfVisible;
            direct[l] = q[l].valid && !inlineShadow;
            if (!alive[l]) writeResult(f, path[l], st[l].radiance);  // a pending shadow ray may still add to it
        }
        const uint32_t aliveMask = w.ballot(alive), directMask = w.ballot(direct);
        const uint32_t pathBase = w.fetchAdd(f.counters + kLiveCount, popCount(aliveMask));
        const uint32_t directBase = w.fetchAdd(f.counters + kDirectCount, popCount(directMask));
        for (int l = 0; l < W::kLanes; ++l) {
            const uint32_t o = pathBase + laneRank(aliveMask, w.bit(l));
            if (alive[l]) {
                out.store(o, path[l], st[l]);
                t[l].stored += PathSlots::kBytes;
            }
            if (direct[l]) {
                shadow.store(directBase + laneRank(directMask, w.bit(l)), path[l], alive[l] ? o : kNoPath, q[l]);
                t[l].stored += ShadowSlots::kBytes;
            }
        }
        w.record(rec, w.ballot(act), t);
    }
};

// StreamingPTmk (c): the compacted shadow rays [0, directCount).
struct StreamShadowKernel {
    PtFrame f;
    PathSlots out;
    ShadowSlots shadow;
    LaunchRecord* rec = nullptr;
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        LaneTraffic t[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = w.valid(l);
            if (!act[l]) continue;
            uint32_t path, slot;
            ShadowQuery q;
            shadow.load(w.index(l), path, slot, q);
            t[l].loaded += ShadowSlots::kBytes;
            if (!shadowVisible(tracer, q, t[l])) continue;
            if (slot != kNoPath) {
                out.setRadiance(slot, q.radianceIfVisible);
                t[l].stored += 12;
            } else {
                writeResult(f, path, q.radianceIfVisible);
            }
        }
        w.record(rec, w.ballot(act), t);
    }
};

// NaivePTsk (one launch, one lane per path) and RegenerationPTsk (persistent lanes pulling paths
// from the queue, one atomic per warp): the path state stays in registers / local memory; each
// warp loops until all its lanes are done. Records: rec[step] per loop iteration of the warp
// (lanes with a path), and for regeneration regen[step] (lanes that took a new path).
struct SingleKernel {
    PtFrame f;
    LaunchRecord* rec = nullptr;
    LaunchRecord* regen = nullptr;  // null: NaivePTsk
    template <class W, class Tracer>
    RL_HD void run(W& w, const Tracer& tracer) const {
        PathVertexState st[W::kLanes];
        uint32_t path[W::kLanes];
        bool act[W::kLanes];
        for (int l = 0; l < W::kLanes; ++l) {
            act[l] = !regen && w.valid(l);
            path[l] = act[l] ? w.index(l) : kNoPath;
            if (act[l]) st[l] = generatePath(f, path[l]);  // NaivePTsk (a)
        }
        // A block's tail warp has no lane to take paths with, so it could never see the queue exhausted.
        if (!warpHasLanes(w)) return;
        bool exhausted = !regen;
        for (uint32_t step = 0;; ++step) {
            LaunchRecord* r = rec + (step < kMaxSteps ? step : kMaxSteps - 1);
            LaneTraffic t[W::kLanes];
            if (!exhausted) {  // RegenerationPTsk (a)
                bool idle[W::kLanes], got[W::kLanes];
                for (int l = 0; l < W::kLanes; ++l) idle[l] = w.valid(l) && !act[l];
                const uint32_t idleMask = w.ballot(idle);
                const uint32_t base = w.fetchAdd(f.counters + kQueueHead, popCount(idleMask));
                if (idleMask && base + popCount(idleMask) >= f.numPaths) exhausted = true;
                for (int l = 0; l < W::kLanes; ++l) {
                    const uint32_t p = base + laneRank(idleMask, w.bit(l));
                    got[l] = idle[l] && p < f.numPaths;
                    if (got[l]) act[l] = true, path[l] = p, st[l] = generatePath(f, p);
                }
                w.record(regen + (step < kMaxSteps ? step : kMaxSteps - 1), w.ballot(got), t);
            }
            const uint32_t activeMask = w.ballot(act);
            if (!activeMask && exhausted) break;
            for (int l = 0; l < W::kLanes; ++l) {
                if (!act[l]) continue;
                ShadowQuery q;
                const bool more = extendPath(f, tracer, path[l], st[l], q, t[l]);
                if (q.valid && shadowVisible(tracer, q, t[l])) st[l].radiance = q.radianceIfVisible;  // (c)
                if (!more) {                                                                          // (b)
                    writeResult(f, path[l], st[l].radiance);
                    act[l] = false;
                }
            }
            w.record(r, activeMask, t);
        }
    }
};

}  // namespace rl
