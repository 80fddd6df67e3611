// Explicit per-path state in global memory as structures of arrays (thesis
// 4.3.2: "each path keeps its current state in global memory"): one array per
// 32-bit word, so that consecutive lanes touch consecutive addresses
// (coalesced). Plain views over memory allocated once per frame size, on the
// host or on the device; loads and stores report their bytes for the SIMT
// statistics.
#pragma once

#include <cstring>

#include "render/integrators/path_tracer.h"

namespace rl {

RL_HD inline uint32_t floatBits(float f) {
    uint32_t u;
    memcpy(&u, &f, 4);
    return u;
}
RL_HD inline float bitsFloat(uint32_t u) {
    float f;
    memcpy(&f, &u, 4);
    return f;
}

// Word w of entry i lives at words[w * capacity + i].
struct SoaView {
    uint32_t* words = nullptr;
    uint32_t capacity = 0;
    RL_HD uint32_t& at(uint32_t w, uint32_t i) const { return words[size_t(w) * capacity + i]; }
    RL_HD void putVec(uint32_t w, uint32_t i, const Vec3& v) const {
        at(w, i) = floatBits(v.x);
        at(w + 1, i) = floatBits(v.y);
        at(w + 2, i) = floatBits(v.z);
    }
    RL_HD Vec3 getVec(uint32_t w, uint32_t i) const {
        return Vec3(bitsFloat(at(w, i)), bitsFloat(at(w + 1, i)), bitsFloat(at(w + 2, i)));
    }
    RL_HD void putRay(uint32_t w, uint32_t i, const Ray& r) const {
        putVec(w, i, r.origin);
        at(w + 3, i) = floatBits(r.tmin);
        putVec(w + 4, i, r.dir);
        at(w + 7, i) = floatBits(r.tmax);
    }
    RL_HD Ray getRay(uint32_t w, uint32_t i) const {
        Ray r;
        r.origin = getVec(w, i);
        r.tmin = bitsFloat(at(w + 3, i));
        r.dir = getVec(w + 4, i);
        r.tmax = bitsFloat(at(w + 7, i));
        return r;
    }
};

// Path slots: the path index (within the frame; kNoPath when idle) and its PathVertexState.
struct PathSlots {
    static constexpr uint32_t kWords = 20;
    static constexpr uint32_t kBytes = kWords * 4;  // one full load or store
    static constexpr uint32_t kPathBytes = 4;       // the idle test reads the path index only
    SoaView v;

    RL_HD uint32_t path(uint32_t i) const { return v.at(0, i); }
    RL_HD void setPath(uint32_t i, uint32_t path) const { v.at(0, i) = path; }
    RL_HD PathVertexState load(uint32_t i) const {
        PathVertexState s;
        s.ray = v.getRay(1, i);
        s.throughput = v.getVec(9, i);
        s.radiance = v.getVec(12, i);
        s.lastPdfW = bitsFloat(v.at(15, i));
        s.depth = v.at(16, i);
        s.dimension = v.at(17, i);
        s.lastSpecular = v.at(18, i);
        return s;
    }
    RL_HD void store(uint32_t i, uint32_t path, const PathVertexState& s) const {
        v.at(0, i) = path;
        v.putRay(1, i, s.ray);
        v.putVec(9, i, s.throughput);
        v.putVec(12, i, s.radiance);
        v.at(15, i) = floatBits(s.lastPdfW);
        v.at(16, i) = s.depth;
        v.at(17, i) = s.dimension;
        v.at(18, i) = s.lastSpecular;
        v.at(19, i) = 0;  // padding to 80 bytes
    }
    RL_HD void setRadiance(uint32_t i, const Vec3& r) const { v.putVec(12, i, r); }
    RL_HD Ray ray(uint32_t i) const { return v.getRay(1, i); }  // 32 bytes
};

// Closest hits of the four-kernel streaming mapping (its trace kernel's output): found, prim, t, u, v, ng.
struct HitSlots {
    static constexpr uint32_t kWords = 8;
    static constexpr uint32_t kBytes = kWords * 4;
    SoaView v;

    RL_HD void store(uint32_t i, bool found, const Hit& h) const {
        v.at(0, i) = found ? 1u : 0u;
        v.at(1, i) = h.prim;
        v.at(2, i) = floatBits(h.t);
        v.at(3, i) = floatBits(h.u);
        v.at(4, i) = floatBits(h.v);
        v.putVec(5, i, h.ng);
    }
    RL_HD bool load(uint32_t i, Hit& h) const {
        h.prim = v.at(1, i);
        h.t = bitsFloat(v.at(2, i));
        h.u = bitsFloat(v.at(3, i));
        h.v = bitsFloat(v.at(4, i));
        h.ng = v.getVec(5, i);
        return v.at(0, i) != 0;
    }
};

// Shadow-ray records (NaivePTmk's path.directIllum, StreamingPTmk's threadsOut[].directIllum):
// the ray, the radiance the path has if it is unoccluded, the path index and the slot that
// holds the path afterwards (kNoPath: the path ended at this vertex, its result is final).
struct ShadowSlots {
    static constexpr uint32_t kWords = 13;
    static constexpr uint32_t kBytes = kWords * 4;
    static constexpr uint32_t kFlagBytes = 4;  // the "has a shadow ray" test reads the path word only
    SoaView v;

    RL_HD uint32_t path(uint32_t i) const { return v.at(0, i); }
    RL_HD void clear(uint32_t i) const { v.at(0, i) = kNoPath; }
    RL_HD void store(uint32_t i, uint32_t path, uint32_t slot, const ShadowQuery& q) const {
        v.at(0, i) = path;
        v.at(1, i) = slot;
        v.putRay(2, i, q.ray);
        v.putVec(10, i, q.radianceIfVisible);
    }
    RL_HD void load(uint32_t i, uint32_t& path, uint32_t& slot, ShadowQuery& q) const {
        path = v.at(0, i);
        slot = v.at(1, i);
        q.ray = v.getRay(2, i);
        q.radianceIfVisible = v.getVec(10, i);
        q.valid = true;
    }
};

}  // namespace rl
