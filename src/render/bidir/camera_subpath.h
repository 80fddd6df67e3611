// The camera sub-path's per-vertex steps shared by every bidirectional
// algorithm and mapping: its start (the camera ray and its MIS quantity) and
// the arrival at a vertex (the ray cast, the background or area-light
// emission with its MIS weight, the vertex's BSDF, the MIS update of report
// eqs. 34-36, and the termination tests). The reference loop
// (traceCameraPath, vcm_camera.h), the BPT mappings' steps (subpath_steps.h)
// and the multi-kernel camera pass (mapping/bidir/bidir_mk.h) all call them.
#pragma once

#include "render/bidir/vcm_common.h"

namespace rl {

// The camera ray of pixel `pixel` and the sub-path's initial MIS quantity; rng continues the path.
RL_HD inline Ray startCameraPath(const SceneView& s, const VcmParams& p, Sampler& rng, uint32_t pixel,
                                 SubpathState& st) {
    const uint32_t width = uint32_t(s.camera.width);
    float filterWeight = 1.f;
    Ray ray = cameraRay(s, rng, pixel % width, pixel / width, &filterWeight);
    st = SubpathState();
    st.throughput = Vec3(filterWeight);  // the pixel filter's weight (1 for box and tent)
    st.dVCM = p.mis(p.numLightPaths / cameraPdfW(p, dot(s.camera.forward, ray.dir)));
    return ray;
}

enum class CameraArrival : uint32_t { Missed, Ended, AtVertex };

struct CameraVertex {
    SurfaceHit sh;
    VertexBsdf b;  // b.mat, b.kd: the material and its diffuse reflectance at the hit
};

// Traces `ray` (segment st.pathLength) and arrives at the next camera vertex: Missed (background emission
// added), Ended (the path is at its maximum length, or the shading and geometric normals disagree on wo's
// side), AtVertex (v holds the vertex). Emission found, background or area light, is added to `emitted` with
// its MIS weight when `withEmission` (the techniques that count it: all but BPT's secondary sub-paths).
template <class Tracer>
RL_HD CameraArrival arriveAtCameraVertex(const SceneView& s, const Tracer& tracer, const VcmParams& p, const Ray& ray,
                                         SubpathState& st, bool withEmission, Vec3& emitted, CameraVertex& v,
                                         BidirCounters& c) {
    Hit hit;
    ++c.rays;
    Vec3 dir = normalize(ray.dir);
    if (!tracer.intersect(ray, hit)) {
        for (uint32_t i = 0; withEmission && i < s.numBackgroundLights; ++i) {
            float directPdfW = 0.f, emissionPdfW = 0.f;
            Vec3 le = backgroundRadiance(s, s.lights[s.backgroundLights[i]], dir, &directPdfW, &emissionPdfW);
            const float pick = lightSelectionPdf(s, p.lightSelect, s.backgroundLights[i]);
            if (!isBlack(le)) emitted += st.throughput * le * misCameraHit(p, st, directPdfW, emissionPdfW, pick);
        }
        return CameraArrival::Missed;
    }
    v.sh = computeSurfaceHit(s, ray, hit);
    const SurfaceHit& sh = v.sh;
    float dist = hit.t * length(ray.dir);
    const Material& mat = s.materials[sh.material];
    Vec3 kd = diffuseReflectance(s, mat, sh.uv);
    v.b = makeVertexBsdf(mat, kd, sh.shadingNormal, sh.geometricNormal, -dir, TransportMode::Radiance);
    misAtArrival(p, st, dist * dist, fabsf(dot(dir, sh.geometricNormal)), true);
    if (sh.light >= 0 && withEmission) {
        float directPdfA = 0.f, emissionPdfW = 0.f;
        Vec3 le =
            areaLightRadiance(s, s.lights[sh.light], sh.position, ray.dir, &directPdfA, &emissionPdfW, &ray.origin);
        const float pick = lightSelectionPdf(s, p.lightSelect, uint32_t(sh.light));
        if (!isBlack(le)) emitted += st.throughput * le * misCameraHit(p, st, directPdfA, emissionPdfW, pick);
    }
    if (st.pathLength >= p.maxDepth) return CameraArrival::Ended;
    if ((dot(v.b.woWorld, sh.geometricNormal) > 0.f) != (v.b.wo.z > 0.f)) return CameraArrival::Ended;
    return CameraArrival::AtVertex;
}

}  // namespace rl
