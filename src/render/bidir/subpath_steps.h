// Per-vertex steps of BPT's sub-paths for the BPT mappings (streaming-bpt,
// multi-bpt; thesis 4.4.2, lines 3955-4059): the loops of traceLightPath
// (bidir/vcm_light.h) and traceCameraPath (bidir/vcm_camera.h, bpt mode)
// cut into one vertex per call, with the state between calls made explicit
// so it can live in struct-of-arrays global memory. Same random numbers,
// same MIS quantities (Georgiev's dVCM/dVC/dVM), same connections.
#pragma once

#include "render/bidir/vcm_camera.h"
#include "render/bidir/vcm_light.h"
#include "render/mapping/path_state.h"

namespace rl {

// Sampler keys of bpt (bidir_renderer.cpp): camera path of pixel i, light path i.
RL_HD inline uint32_t cameraKey(const VcmParams& p) { return p.seed; }
RL_HD inline uint32_t lightKey(const VcmParams& p) { return p.seed ^ 0x6c8e9cf5u; }

// One sub-path between two steps: the ray to trace next (its segment is st.pathLength).
struct SubpathStep {
    Ray ray;
    SubpathState st;
    uint32_t key = 0, index = 0, dimension = 0;  // Sampler(key, iteration, index) at `dimension`
    uint32_t light = 0;                          // light sub-paths: the emitter, the point on it and its directPdfA
    Vec3 origin{0.f};
    float directPdfA = 0.f;
};

// Light sub-path start (traceLightPath's prologue); false when nothing is emitted.
RL_HD inline bool startLightSubpath(const SceneView& s, const VcmParams& p, uint32_t key, uint32_t index,
                                    uint32_t iteration, SubpathStep& L) {
    if (s.numLights == 0) return false;
    Sampler rng(key, iteration, index);
    const float pick = lightSelectionPdf(s);
    L.light = selectLight(s, rng.next());
    const Light& light = s.lights[L.light];
    float u0 = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
    EmissionSample es;
    if (!emitLight(s, light, u0, u1, u2, u3, es)) return false;
    const bool finite = !isInfiniteLight(light), delta = isDeltaLight(light);
    const float emissionPdfW = es.emissionPdfW * pick;
    L.directPdfA = es.directPdfA * pick;
    L.origin = es.position;
    L.st = SubpathState();
    L.st.throughput = es.radiance / emissionPdfW;
    L.st.dVCM = p.mis(L.directPdfA / emissionPdfW);
    L.st.dVC = delta ? 0.f : p.mis((finite ? es.cosAtLight : 1.f) / emissionPdfW);
    L.st.dVM = L.st.dVC * p.misVcWeightFactor;
    if (light.type == LightType::Triangle)
        L.ray = spawnRay(es.position, light.normal, es.direction);
    else if (light.type == LightType::Sphere)
        L.ray = spawnRay(es.position, normalize(es.position - light.position), es.direction);
    else {
        L.ray = Ray();
        L.ray.origin = es.position;
        L.ray.dir = es.direction;
    }
    L.key = key;
    L.index = index;
    L.dimension = rng.dimension;
    return true;
}

// One light vertex: trace, store it in v when non-delta (stored), splat its connection to the camera when
// `splat` is given; false when the sub-path ends here.
template <class Tracer, class Splat>
RL_HD bool extendLightSubpath(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t iteration,
                              SubpathStep& L, LightVertex& v, bool& stored, BidirCounters& c, Splat* splat) {
    stored = false;
    Sampler rng(L.key, iteration, L.index, L.dimension);
    const Light& light = s.lights[L.light];
    SubpathState& st = L.st;
    Hit hit;
    ++c.rays;
    if (!tracer.intersect(L.ray, hit)) return false;
    SurfaceHit sh = computeSurfaceHit(s, L.ray, hit);
    Vec3 dir = normalize(L.ray.dir);
    float dist = hit.t * length(L.ray.dir);
    const Material& mat = s.materials[sh.material];
    Vec3 kd = diffuseReflectance(s, mat, sh.uv);
    VertexBsdf b = makeVertexBsdf(mat, kd, sh.shadingNormal, sh.geometricNormal, -dir, TransportMode::Importance);
    if ((dot(b.woWorld, sh.geometricNormal) > 0.f) != (b.wo.z > 0.f)) return false;
    if (st.pathLength == 1 && light.type == LightType::Sphere) {
        float truePdfA = areaLightDirectPdfA(light, L.origin, sh.position) * lightSelectionPdf(s);
        st.dVCM *= p.mis(truePdfA / L.directPdfA);
    }
    misAtArrival(p, st, dist * dist, fabsf(dot(dir, sh.geometricNormal)), st.pathLength > 1 || !isInfiniteLight(light));
    if (!isPurelySpecular(mat)) {
        v.position = sh.position;
        v.throughput = st.throughput;
        v.shadingNormal = sh.shadingNormal;
        v.geometricNormal = sh.geometricNormal;
        v.wo = b.woWorld;
        v.kd = kd;
        v.material = sh.material;
        v.pathLength = st.pathLength;
        v.dVCM = st.dVCM;
        v.dVC = st.dVC;
        v.dVM = st.dVM;
        stored = true;
        CameraProjection cp;  // connection to the camera (report eq. 44)
        if (splat && st.pathLength + 1 <= p.maxDepth && projectToCamera(s, p, sh.position, cp)) {
            VertexEval e;
            if (evalVertex(b, cp.dirToCam, e)) {
                float imageToSurface = cp.imageToSolidAngle * e.cosGeo / cp.dist2;
                float w = misLightTrace(p, st, imageToSurface, e.pdfRev);
                Vec3 val = st.throughput * e.f * (w * cp.imageToSolidAngle / (cp.dist2 * p.numLightPaths));
                ++c.connections;
                splatToCamera(s, tracer, sh.position, sh.geometricNormal, val, cp.dist, cp.dirToCam, cp.raster, c,
                              *splat);
            }
        }
    }
    if (st.pathLength + 2 > p.maxDepth) return false;
    Vec3 wi;
    if (!scatter(p, b, rng, st, wi)) return false;
    L.ray = spawnRay(sh.position, sh.geometricNormal, wi);
    ++st.pathLength;
    L.dimension = rng.dimension;
    return true;
}

// Camera sub-path start for pixel `index` (traceCameraPath's prologue).
RL_HD inline void startCameraSubpath(const SceneView& s, const VcmParams& p, uint32_t key, uint32_t index,
                                     uint32_t iteration, SubpathStep& C) {
    Sampler rng(key, iteration, index);
    const uint32_t width = uint32_t(s.camera.width);
    C.ray = cameraRay(s, rng, index % width, index / width);
    C.st = SubpathState();
    C.st.dVCM = p.mis(p.numLightPaths / cameraPdfW(p, dot(s.camera.forward, C.ray.dir)));
    C.key = key;
    C.index = index;
    C.dimension = rng.dimension;
}

// One camera vertex: emission found and next-event estimation when `unidirectional` (added to radiance),
// the vertex for connections in v when it may connect (eligible); false when the sub-path ends here.
template <class Tracer>
RL_HD bool extendCameraSubpath(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t iteration,
                               SubpathStep& C, bool unidirectional, Vec3& radiance, LightVertex& v, bool& eligible,
                               BidirCounters& c) {
    eligible = false;
    Sampler rng(C.key, iteration, C.index, C.dimension);
    SubpathState& st = C.st;
    const float pick = lightSelectionPdf(s);
    Hit hit;
    ++c.rays;
    Vec3 dir = normalize(C.ray.dir);
    if (!tracer.intersect(C.ray, hit)) {
        for (uint32_t i = 0; unidirectional && i < s.numBackgroundLights; ++i) {
            float directPdfW = 0.f, emissionPdfW = 0.f;
            Vec3 le = backgroundRadiance(s, s.lights[s.backgroundLights[i]], dir, &directPdfW, &emissionPdfW);
            if (!isBlack(le)) radiance += st.throughput * le * misCameraHit(p, st, directPdfW, emissionPdfW, pick);
        }
        return false;
    }
    SurfaceHit sh = computeSurfaceHit(s, C.ray, hit);
    float dist = hit.t * length(C.ray.dir);
    const Material& mat = s.materials[sh.material];
    Vec3 kd = diffuseReflectance(s, mat, sh.uv);
    VertexBsdf b = makeVertexBsdf(mat, kd, sh.shadingNormal, sh.geometricNormal, -dir, TransportMode::Radiance);
    misAtArrival(p, st, dist * dist, fabsf(dot(dir, sh.geometricNormal)), true);
    if (sh.light >= 0 && unidirectional) {
        float directPdfA = 0.f, emissionPdfW = 0.f;
        Vec3 le = areaLightRadiance(s, s.lights[sh.light], sh.position, C.ray.dir, &directPdfA, &emissionPdfW,
                                    &C.ray.origin);
        if (!isBlack(le)) radiance += st.throughput * le * misCameraHit(p, st, directPdfA, emissionPdfW, pick);
    }
    if (st.pathLength >= p.maxDepth) return false;
    if ((dot(b.woWorld, sh.geometricNormal) > 0.f) != (b.wo.z > 0.f)) return false;
    if (!isPurelySpecular(mat)) {
        if (unidirectional) radiance += st.throughput * directIllumination(s, tracer, p, b, sh.position, st, rng, c);
        v.position = sh.position;
        v.throughput = st.throughput;
        v.shadingNormal = sh.shadingNormal;
        v.geometricNormal = sh.geometricNormal;
        v.wo = b.woWorld;
        v.kd = kd;
        v.material = sh.material;
        v.pathLength = st.pathLength;
        v.dVCM = st.dVCM;
        v.dVC = st.dVC;
        v.dVM = st.dVM;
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
