// The light sub-path of the reference bidirectional algorithms as one loop
// over the per-vertex steps of light_subpath.h: every non-delta vertex stored,
// each connected to the camera (light tracing, report eq. 44). Splats go
// through a callback so the host decides how they are accumulated
// (deterministically, keyed by path index).
#pragma once

#include "render/bidir/light_subpath.h"

namespace rl {

// Traces light path `pathIndex`, stores its non-delta vertices in out[0 .. maxOut) (returns how many were
// produced; those past maxOut are counted in c.dropped) and splats light-tracing contributions.
template <class Tracer, class Splat>
RL_HD uint32_t traceLightPath(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t pathIndex,
                              uint32_t iteration, LightVertex* out, uint32_t maxOut, BidirCounters& c, Splat&& splat) {
    SubpathStep L;
    EmissionSample es;
    if (!startLightSubpath(s, p, lightKey(p), pathIndex, iteration, L, &es)) return 0;
    const bool lightTraceOnly = p.mode == BidirMode::LightTrace;
    const Light& light = s.lights[L.light];

    // Light tracing alone must also carry emitters seen directly (no other technique in lt samples them).
    if (lightTraceOnly && (light.type == LightType::Triangle || light.type == LightType::Sphere)) {
        CameraProjection cp;
        if (projectToCamera(s, p, es.position, cp)) {
            const float pick = lightSelectionPdf(s, p.lightSelect, L.light);
            Vec3 le = areaLightRadiance(s, light, es.position, -cp.dirToCam, nullptr, nullptr);
            Vec3 n = light.type == LightType::Triangle ? light.normal : normalize(es.position - light.position);
            float invArea =
                light.type == LightType::Triangle ? 1.f / light.area : 1.f / (4.f * kPi * light.radius * light.radius);
            float imageToSurface = cp.imageToSolidAngle * fabsf(dot(n, cp.dirToCam)) / cp.dist2;
            Vec3 v = le * (imageToSurface / (invArea * pick * p.numLightPaths));
            splatToCamera(s, tracer, es.position, n, v, cp, c, splat);
        }
    }

    // Vertices are kept for connections (not by light tracing alone) and merging; connections to the camera
    // are made by every technique that connects, and by light tracing.
    const bool keep = p.useVM || (p.useVC && !lightTraceOnly);
    auto* toCamera = p.useVC || lightTraceOnly ? &splat : nullptr;
    uint32_t stored = 0;
    for (bool more = true; more;) {
        LightVertex v;
        bool isVertex = false;
        more = extendLightSubpath(s, tracer, p, iteration, L, v, isVertex, c, toCamera);
        if (!isVertex || !keep) continue;
        if (stored < maxOut)
            out[stored] = v;
        else
            ++c.dropped;
        ++stored;
    }
    return stored;
}

}  // namespace rl
