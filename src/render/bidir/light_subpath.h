// The light sub-path as per-vertex steps, shared by every bidirectional
// algorithm and mapping: start (a light sample), extend (one vertex: trace,
// store, connect to the camera, scatter with Russian roulette). The state
// between steps is explicit (SubpathStep), so the reference's per-path loop
// (vcm_light.h), the per-lane kernels and the streaming and multi-kernel
// mappings (which keep it in struct-of-arrays memory) run the same code with
// the same random numbers. Host and device.
#pragma once

#include "render/bidir/vcm_common.h"

namespace rl {

// Geometry of a point seen from the camera; false when behind it or outside the image.
struct CameraProjection {
    Vec2 raster;
    Vec3 dirToCam;
    float dist, dist2, imageToSolidAngle;
};

RL_HD inline bool projectToCamera(const SceneView& s, const VcmParams& p, const Vec3& x, CameraProjection& cp) {
    if (!s.camera.rasterize(x, cp.raster, s.camera.filter.margin())) return false;
    Vec3 d = s.camera.position - x;
    cp.dist2 = lengthSquared(d);
    cp.dist = sqrtf(cp.dist2);
    if (!(cp.dist > 0.f)) return false;
    cp.dirToCam = d / cp.dist;
    float cosAtCamera = -dot(s.camera.forward, cp.dirToCam);
    if (!(cosAtCamera > 0.f)) return false;
    cp.imageToSolidAngle = cameraPdfW(p, cosAtCamera);
    return true;
}

// Adds a film sample at raster point r to the pixels of the pixel filter's support, each with the filter's
// weight f(r - c_p) / integral f (core/filter.h), so that light tracing reconstructs the image the camera
// paths' filter importance sampling does. The unit box: the one pixel r falls in, with weight 1.
template <class Splat>
RL_HD void splatFiltered(const Camera& cam, const Vec2& r, const Vec3& value, Splat& splat) {
    const PixelFilter& f = cam.filter;
    if (f.isUnitBox()) {
        uint32_t px = uint32_t(r.x), py = uint32_t(r.y);
        if (px >= uint32_t(cam.width) || py >= uint32_t(cam.height)) return;
        splat(py * uint32_t(cam.width) + px, value);
        return;
    }
    // Pixel i's centre is i + 0.5: the pixels with |r - i - 0.5| < radius.
    int x0 = int(floorf(r.x - 0.5f - f.radius)) + 1, x1 = int(floorf(r.x - 0.5f + f.radius));
    int y0 = int(floorf(r.y - 0.5f - f.radius)) + 1, y1 = int(floorf(r.y - 0.5f + f.radius));
    x0 = x0 < 0 ? 0 : x0, y0 = y0 < 0 ? 0 : y0;
    x1 = x1 >= cam.width ? cam.width - 1 : x1, y1 = y1 >= cam.height ? cam.height - 1 : y1;
    for (int y = y0; y <= y1; ++y) {
        const float wy = f.splatWeight1(r.y, float(y) + 0.5f);
        if (wy == 0.f) continue;
        for (int x = x0; x <= x1; ++x) {
            const float w = wy * f.splatWeight1(r.x, float(x) + 0.5f);
            if (w != 0.f) splat(uint32_t(y) * uint32_t(cam.width) + uint32_t(x), value * w);
        }
    }
}

// Splats the connection of a point (already weighted throughput x BSDF term) to the camera at its projection.
template <class Tracer, class Splat>
RL_HD void splatToCamera(const SceneView& s, const Tracer& tracer, const Vec3& x, const Vec3& ng, const Vec3& value,
                         const CameraProjection& cp, BidirCounters& c, Splat& splat) {
    if (isBlack(value) || !isFiniteVec(value)) return;
    Ray shadow = spawnShadowRay(x, ng, cp.dirToCam, cp.dist);
    ++c.shadowRays;
    if (tracer.occluded(shadow)) return;
    splatFiltered(s.camera, cp.raster, value, splat);
}

// One sub-path between two steps: the ray to trace next (its segment is st.pathLength).
struct SubpathStep {
    Ray ray;
    SubpathState st;
    uint32_t key = 0, index = 0, dimension = 0;  // Sampler(key, iteration, index) at `dimension`
    uint32_t light = 0;                          // light sub-paths: the emitter, the point on it and its directPdfA
    Vec3 origin{0.f};
    float directPdfA = 0.f;
};

// Light sub-path start: a light sample (report eqs. 31-33); false when nothing is emitted. The emission
// sample goes to *emission when asked for (light tracing splats the emitter itself).
RL_HD inline bool startLightSubpath(const SceneView& s, const VcmParams& p, uint32_t key, uint32_t index,
                                    uint32_t iteration, SubpathStep& L, EmissionSample* emission = nullptr) {
    if (s.numLights == 0) return false;
    Sampler rng(key, iteration, index, 0, p.sampler);
    L.light = selectLight(s, p.lightSelect, rng.next());
    const float pick = lightSelectionPdf(s, p.lightSelect, L.light);
    const Light& light = s.lights[L.light];
    float u0, u1, u2, u3;
    rng.next2D(u0, u1);
    rng.next2D(u2, u3);
    EmissionSample es;
    if (!emitLight(s, light, u0, u1, u2, u3, es)) return false;
    if (emission) *emission = es;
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

// One light vertex: trace with Russian roulette, the vertex in v when non-delta (stored), its connection to
// the camera (light tracing, report eq. 44) splatted when `splat` is given; false when the sub-path ends here.
template <class Tracer, class Splat>
RL_HD bool extendLightSubpath(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t iteration,
                              SubpathStep& L, LightVertex& v, bool& stored, BidirCounters& c, Splat* splat) {
    stored = false;
    Sampler rng(L.key, iteration, L.index, L.dimension, p.sampler);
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
        float truePdfA =
            areaLightDirectPdfA(light, L.origin, sh.position) * lightSelectionPdf(s, p.lightSelect, L.light);
        st.dVCM *= p.mis(truePdfA / L.directPdfA);
    }
    misAtArrival(p, st, dist * dist, fabsf(dot(dir, sh.geometricNormal)), st.pathLength > 1 || !isInfiniteLight(light));
    if (!isPurelySpecular(mat)) {
        v = storedVertex(sh, st, b);
        stored = true;
        CameraProjection cp;  // connection to the camera (report eq. 44)
        if (splat && st.pathLength + 1 <= p.maxDepth && projectToCamera(s, p, sh.position, cp)) {
            VertexEval e;
            if (evalVertex(b, cp.dirToCam, e)) {
                float imageToSurface = cp.imageToSolidAngle * e.cosGeo / cp.dist2;
                // Light tracing alone has no other technique: weight 1.
                float w = p.mode == BidirMode::LightTrace ? 1.f : misLightTrace(p, st, imageToSurface, e.pdfRev);
                Vec3 val = st.throughput * e.f * (w * cp.imageToSolidAngle / (cp.dist2 * p.numLightPaths));
                ++c.connections;
                splatToCamera(s, tracer, sh.position, sh.geometricNormal, val, cp, c, *splat);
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

}  // namespace rl
