// Per-vertex steps of BPT's camera sub-path for the BPT mappings
// (streaming-bpt, multi-bpt; thesis 4.4.2, lines 3955-4059): traceCameraPath
// (bidir/vcm_camera.h, bpt mode) cut into one vertex per call, with the state
// between calls explicit; the light sub-path's steps are light_subpath.h, which
// the reference loop uses too. The struct-of-arrays layouts of vertices and
// sub-path state for global memory. Same random numbers, same MIS quantities
// (Georgiev's dVCM/dVC/dVM), same connections.
#pragma once

#include "render/bidir/camera_subpath.h"
#include "render/bidir/light_subpath.h"
#include "render/bidir/vcm_camera.h"
#include "render/bidir/vcm_light.h"
#include "render/mapping/path_state.h"

namespace rl {

// Camera sub-path start for pixel `index`.
RL_HD inline void startCameraSubpath(const SceneView& s, const VcmParams& p, uint32_t key, uint32_t index,
                                     uint32_t iteration, SubpathStep& C) {
    Sampler rng(key, iteration, index, 0, p.sampler);
    C.ray = startCameraPath(s, p, rng, index, C.st);
    C.key = key;
    C.index = index;
    C.dimension = rng.dimension;
}

// One camera vertex: emission found and next-event estimation when `unidirectional` (added to radiance),
// the vertex for connections in v when it may connect (eligible); false when the sub-path ends here.
// Where one camera vertex's results go: emission and NEE add to radiance; the vertex for connections.
struct CameraVertexOut {
    Vec3& radiance;
    LightVertex& vertex;
    bool& eligible;
};

template <class Tracer>
RL_HD bool extendCameraSubpath(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t iteration,
                               SubpathStep& C, bool unidirectional, const CameraVertexOut& out, BidirCounters& c) {
    Vec3& radiance = out.radiance;
    LightVertex& v = out.vertex;
    bool& eligible = out.eligible;
    eligible = false;
    Sampler rng(C.key, iteration, C.index, C.dimension, p.sampler);
    SubpathState& st = C.st;
    CameraVertex cv;
    if (arriveAtCameraVertex(s, tracer, p, C.ray, st, unidirectional, radiance, cv, c) != CameraArrival::AtVertex)
        return false;
    const SurfaceHit& sh = cv.sh;
    const VertexBsdf& b = cv.b;
    const Material& mat = *b.mat;
    if (!isPurelySpecular(mat)) {
        if (unidirectional) radiance += st.throughput * directIllumination(s, tracer, p, b, sh.position, st, rng, c);
        v = storedVertex(sh, st, b);
        eligible = true;
    }
    Vec3 wi;
    if (!scatter(p, b, rng, st, wi)) return false;
    C.ray = spawnRay(sh.position, sh.geometricNormal, wi);
    ++st.pathLength;
    C.dimension = rng.dimension;
    return true;
}

// Connection of camera vertex cam (stored by extendCameraSubpath) to light vertex lv, throughput included
// (traceCameraPath's own-path loop); its shadow ray is cast here.
template <class Tracer>
RL_HD Vec3 connectStoredVertices(const SceneView& s, const Tracer& tracer, const VcmParams& p, const LightVertex& cam,
                                 const LightVertex& lv, BidirCounters& c) {
    if (lv.pathLength + cam.pathLength + 1 > p.maxDepth) return Vec3(0.f);
    VertexBsdf b = makeVertexBsdf(s.materials[cam.material], cam.kd, cam.shadingNormal, cam.geometricNormal, cam.wo,
                                  TransportMode::Radiance);
    SubpathState st;
    st.throughput = cam.throughput;
    st.pathLength = cam.pathLength;
    st.dVCM = cam.dVCM;
    st.dVC = cam.dVC;
    st.dVM = cam.dVM;
    Vec3 r = cam.throughput * connectVertices(s, tracer, p, b, cam.position, st, lv, c);
    return isFiniteVec(r) ? r : Vec3(0.f);
}

// Stored vertices (camera or light) as structures of arrays: 23 words, 92 bytes (thesis Table 4.2's B).
struct VertexSlots {
    static constexpr uint32_t kWords = 23;
    static constexpr uint32_t kBytes = kWords * 4;
    SoaView v;
    RL_HD void store(uint32_t i, const LightVertex& x) const {
        v.putVec(0, i, x.position);
        v.putVec(3, i, x.throughput);
        v.putVec(6, i, x.shadingNormal);
        v.putVec(9, i, x.geometricNormal);
        v.putVec(12, i, x.wo);
        v.putVec(15, i, x.kd);
        v.at(18, i) = x.material;
        v.at(19, i) = x.pathLength;
        v.at(20, i) = floatBits(x.dVCM);
        v.at(21, i) = floatBits(x.dVC);
        v.at(22, i) = floatBits(x.dVM);
    }
    RL_HD LightVertex load(uint32_t i) const {
        LightVertex x;
        x.position = v.getVec(0, i);
        x.throughput = v.getVec(3, i);
        x.shadingNormal = v.getVec(6, i);
        x.geometricNormal = v.getVec(9, i);
        x.wo = v.getVec(12, i);
        x.kd = v.getVec(15, i);
        x.material = v.at(18, i);
        x.pathLength = v.at(19, i);
        x.dVCM = bitsFloat(v.at(20, i));
        x.dVC = bitsFloat(v.at(21, i));
        x.dVM = bitsFloat(v.at(22, i));
        return x;
    }
};

// Sub-path state as structures of arrays: 24 words, 96 bytes.
struct SubpathSlots {
    static constexpr uint32_t kWords = 24;
    static constexpr uint32_t kBytes = kWords * 4;
    SoaView v;
    RL_HD void store(uint32_t i, const SubpathStep& x) const {
        v.putRay(0, i, x.ray);
        v.putVec(8, i, x.st.throughput);
        v.at(11, i) = x.st.pathLength;
        v.at(12, i) = floatBits(x.st.dVCM);
        v.at(13, i) = floatBits(x.st.dVC);
        v.at(14, i) = floatBits(x.st.dVM);
        v.at(15, i) = x.st.specularPath ? 1u : 0u;
        v.at(16, i) = x.key;
        v.at(17, i) = x.index;
        v.at(18, i) = x.dimension;
        v.at(19, i) = x.light;
        v.putVec(20, i, x.origin);
        v.at(23, i) = floatBits(x.directPdfA);
    }
    RL_HD SubpathStep load(uint32_t i) const {
        SubpathStep x;
        x.ray = v.getRay(0, i);
        x.st.throughput = v.getVec(8, i);
        x.st.pathLength = v.at(11, i);
        x.st.dVCM = bitsFloat(v.at(12, i));
        x.st.dVC = bitsFloat(v.at(13, i));
        x.st.dVM = bitsFloat(v.at(14, i));
        x.st.specularPath = v.at(15, i) != 0;
        x.key = v.at(16, i);
        x.index = v.at(17, i);
        x.dimension = v.at(18, i);
        x.light = v.at(19, i);
        x.origin = v.getVec(20, i);
        x.directPdfA = bitsFloat(v.at(23, i));
        return x;
    }
};

// Film contributions from many lanes: atomic float adds (CAS on the word on the CPU).
RL_HD inline void atomicAddFloat(float* a, float x) {
#if defined(__CUDA_ARCH__)
    atomicAdd(a, x);
#else
    uint32_t* w = reinterpret_cast<uint32_t*>(a);
    uint32_t old = __atomic_load_n(w, __ATOMIC_RELAXED);
    while (!__atomic_compare_exchange_n(w, &old, floatBits(bitsFloat(old) + x), true, __ATOMIC_RELAXED,
                                        __ATOMIC_RELAXED)) {
    }
#endif
}
RL_HD inline void addToFilm(float* film, uint32_t pixel, const Vec3& c) {
    if (isBlack(c) || !isFiniteVec(c)) return;
    atomicAddFloat(film + size_t(pixel) * 3, c.x);
    atomicAddFloat(film + size_t(pixel) * 3 + 1, c.y);
    atomicAddFloat(film + size_t(pixel) * 3 + 2, c.z);
}

}  // namespace rl
