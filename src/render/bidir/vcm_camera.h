// The camera sub-path kernel of all bidirectional algorithms: emission found
// by the camera path (report eq. 45 weight), next-event estimation (eq. 46),
// connections to light vertices (eqs. 40-41) of the own light path (classic
// BPT) or uniformly chosen from the light vertex cache (thesis Algorithm
// LVC-BPT), and merging with the light vertices near the vertex (eqs. 38-39).
#pragma once

#include "render/bidir/camera_subpath.h"
#include "render/bidir/vcm_common.h"

namespace rl {

struct LightVertexSet {
    const LightVertex* vertices = nullptr;
    const Vec3* positions = nullptr;      // vertices[i].position, for the photon search
    const uint32_t* pathStart = nullptr;  // path i owns [pathStart[i], pathStart[i+1]) (classic BPT)
    uint32_t count = 0;
    // Classic BPT: the vertices of light path i; without pathStart the set is that one path (naive-bpt's lane).
    RL_HD uint32_t pathBegin(uint32_t i) const { return pathStart ? pathStart[i] : 0u; }
    RL_HD uint32_t pathEnd(uint32_t i) const { return pathStart ? pathStart[i + 1] : count; }
};

// Connection of camera vertex b (state st) to light vertex v before its visibility test (report eqs. 40-41):
// the throughput-free contribution (black: no connection, no shadow ray) and the shadow ray that decides it.
RL_HD inline Vec3 connectionContribution(const SceneView& s, const VcmParams& p, const VertexBsdf& b, const Vec3& x,
                                         const SubpathState& st, const LightVertex& v, BidirCounters& c, Ray& shadow) {
    Vec3 d = v.position - x;
    float dist2 = lengthSquared(d);
    if (!(dist2 > 0.f)) return Vec3(0.f);
    float dist = sqrtf(dist2);
    d = d / dist;
    VertexEval ec, el;
    if (!evalVertex(b, d, ec)) return Vec3(0.f);
    VertexBsdf lb = vertexBsdfOf(s, v);
    if (!evalVertex(lb, -d, el)) return Vec3(0.f);
    float camDirPdfA = pdfWtoA(ec.pdfDir, dist, el.cosGeo);
    float lightDirPdfA = pdfWtoA(el.pdfDir, dist, ec.cosGeo);
    float w = misConnect(p, st, v, camDirPdfA, ec.pdfRev, lightDirPdfA, el.pdfRev);
    Vec3 contrib = ec.f * el.f * (w / dist2) * v.throughput;
    if (isBlack(contrib)) return Vec3(0.f);
    ++c.connections;
    ++c.shadowRays;
    shadow = spawnShadowRay(x, b.ng, d, dist);
    return contrib;
}

// Connection of camera vertex b (state st) to light vertex v: throughput-free contribution (report eqs. 40-41).
template <class Tracer>
RL_HD Vec3 connectVertices(const SceneView& s, const Tracer& tracer, const VcmParams& p, const VertexBsdf& b,
                           const Vec3& x, const SubpathState& st, const LightVertex& v, BidirCounters& c) {
    Ray shadow;
    Vec3 contrib = connectionContribution(s, p, b, x, st, v, c, shadow);
    if (isBlack(contrib) || tracer.occluded(shadow)) return Vec3(0.f);
    return contrib;
}

// Next-event estimation with the running quantities (report eq. 46) before its visibility test: the
// contribution (black: no shadow ray) and its shadow ray.
RL_HD inline Vec3 neeContribution(const SceneView& s, const VcmParams& p, const VertexBsdf& b, const Vec3& x,
                                  const SubpathState& st, Sampler& rng, BidirCounters& c, Ray& shadow) {
    float uL = rng.next(), u0, u1;
    rng.next2D(u0, u1);
    if (s.numLights == 0) return Vec3(0.f);
    const uint32_t li = selectLight(s, p.lightSelect, uL);
    const float pick = lightSelectionPdf(s, p.lightSelect, li);
    const Light& light = s.lights[li];
    IlluminationSample ls;
    if (!illuminateLight(s, light, x, u0, u1, ls)) return Vec3(0.f);
    VertexEval e;
    if (!evalVertex(b, ls.dirToLight, e)) return Vec3(0.f);
    bool delta = isDeltaLight(light);
    // SmallVCM's point lights report directPdfW = distance^2 (docs/lights.md); raylab's report 1.
    float directPdfW = ls.directPdfW;
    if (light.type == LightType::Point || light.type == LightType::Spot) directPdfW = ls.distance * ls.distance;
    float w =
        misNee(p, st, delta ? 0.f : e.pdfDir, e.pdfRev, pick, directPdfW, ls.emissionPdfW, e.cosGeo, ls.cosAtLight);
    Vec3 contrib = ls.radiance * e.f * (w / (pick * ls.directPdfW));
    if (isBlack(contrib)) return Vec3(0.f);
    ++c.shadowRays;
    shadow = spawnShadowRay(x, b.ng, ls.dirToLight, ls.distance);
    return contrib;
}

// Next-event estimation with the running quantities (report eq. 46).
template <class Tracer>
RL_HD Vec3 directIllumination(const SceneView& s, const Tracer& tracer, const VcmParams& p, const VertexBsdf& b,
                              const Vec3& x, const SubpathState& st, Sampler& rng, BidirCounters& c) {
    Ray shadow;
    Vec3 contrib = neeContribution(s, p, b, x, st, rng, c, shadow);
    if (isBlack(contrib) || tracer.occluded(shadow)) return Vec3(0.f);
    return contrib;
}

// sppm: light from delta lights through the glossy part of a split vertex. A continued camera path can never
// hit a delta light, so this is the only technique for it (weight 1); other lights are found by the path.
template <class Tracer>
RL_HD Vec3 deltaLightIllumination(const SceneView& s, const Tracer& tracer, const VcmParams& p, const VertexBsdf& b,
                                  const Vec3& x, Sampler& rng, BidirCounters& c) {
    float uL = rng.next(), u0, u1;
    rng.next2D(u0, u1);
    if (s.numLights == 0) return Vec3(0.f);
    const uint32_t li = selectLight(s, p.lightSelect, uL);
    const float pick = lightSelectionPdf(s, p.lightSelect, li);
    const Light& light = s.lights[li];
    IlluminationSample ls;
    if (!isDeltaLight(light) || !illuminateLight(s, light, x, u0, u1, ls)) return Vec3(0.f);
    VertexEval e;
    if (!evalVertex(b, ls.dirToLight, e)) return Vec3(0.f);
    Vec3 contrib = ls.radiance * e.f * (1.f / (pick * ls.directPdfW));
    if (isBlack(contrib)) return Vec3(0.f);
    ++c.shadowRays;
    if (tracer.occluded(spawnShadowRay(x, b.ng, ls.dirToLight, ls.distance))) return Vec3(0.f);
    return contrib;
}

// sppm's split of a BSDF (thesis Figure 4.6b): the diffuse part is estimated at the vertex, the glossy part
// continues the path. False for models without both parts (they are estimated whole).
RL_HD inline bool splitDiffuseGlossy(const Material& m, const Vec3& kd, Material& diffusePart, Material& glossyPart) {
    bool twoLobes = (m.type == BsdfType::Phong || m.type == BsdfType::Ward || m.type == BsdfType::Plastic) &&
                    !isBlack(kd) && !isBlack(m.specular);
    if (!twoLobes) return false;
    diffusePart = m;
    glossyPart = m;
    diffusePart.specular = Vec3(0.f);  // for Plastic the coat's Fresnel weighting stays on both parts
    glossyPart.diffuse = Vec3(0.f);
    glossyPart.diffuseTexture = -1;
    return true;
}

// traceCameraPath's state between two vertices: the per-vertex loops of the single-kernel mappings
// (mapping/bidir/bidir_sk.h) keep one per lane; the sampler is re-keyed from `dimension` at each vertex.
struct CameraWalk {
    Ray ray;
    SubpathState st;
    Vec3 color{0.f};
    uint32_t pixel = 0, dimension = 0;
};

// The camera ray of pixel `pixel` (the first segment, st.pathLength = 1).
RL_HD inline CameraWalk startCameraWalk(const SceneView& s, const VcmParams& p, uint32_t pixel, uint32_t iteration) {
    CameraWalk w;
    w.pixel = pixel;
    Sampler rng(cameraKey(p), iteration, pixel, 0, p.sampler);
    w.ray = startCameraPath(s, p, rng, pixel, w.st);
    w.st.pathLength = 1;
    w.dimension = rng.dimension;
    return w;
}

// One vertex of the camera path: trace, emission, next-event estimation, connections (own light path or
// cache), merging, BSDF sampling. False when the path ends here. `query(p, r, positions, visit(idx,
// weight))`: the photon search.
template <class Tracer, class Query>
RL_HD bool cameraWalkVertex(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t iteration,
                            const LightVertexSet& lv, const Query& query, CameraWalk& walk, BidirCounters& c) {
    Sampler rng(cameraKey(p), iteration, walk.pixel, walk.dimension, p.sampler);
    SubpathState& st = walk.st;
    Vec3& color = walk.color;
    Ray& ray = walk.ray;
    const uint32_t pixel = walk.pixel;
    const bool sppm = p.mode == BidirMode::Sppm;
    CameraVertex cv;
    if (arriveAtCameraVertex(s, tracer, p, ray, st, true, color, cv, c) != CameraArrival::AtVertex) return false;
    const SurfaceHit& sh = cv.sh;
    const VertexBsdf& b = cv.b;
    const Material& mat = *b.mat;
    const Vec3& kd = b.kd;
    bool nonDelta = !isPurelySpecular(mat);
    if (nonDelta && p.useVC) {
        color += st.throughput * directIllumination(s, tracer, p, b, sh.position, st, rng, c);
        if (!p.lvc) {
            for (uint32_t i = lv.pathBegin(pixel); i < lv.pathEnd(pixel); ++i) {
                const LightVertex& v = lv.vertices[i];
                if (v.pathLength + st.pathLength + 1 > p.maxDepth) continue;
                color += st.throughput * connectVertices(s, tracer, p, b, sh.position, st, v, c);
            }
        } else if (lv.count > 0) {
            Vec3 sum(0.f);
            for (uint32_t k = 0; k < p.lvcConnections; ++k) {
                uint32_t i = uint32_t(minf(float(lv.count - 1), floorf(rng.next() * float(lv.count))));
                const LightVertex& v = lv.vertices[i];
                if (v.pathLength + st.pathLength + 1 > p.maxDepth) continue;
                sum += connectVertices(s, tracer, p, b, sh.position, st, v, c);
            }
            color += st.throughput * sum * p.lvcScale;
        }
    }
    Material diffusePart, glossyPart;
    bool split = sppm && nonDelta && splitDiffuseGlossy(mat, kd, diffusePart, glossyPart);
    if (nonDelta && p.useVM) {
        VertexBsdf mb = split ? makeVertexBsdf(diffusePart, kd, b.ns, b.ng, b.woWorld, TransportMode::Radiance) : b;
        const bool weighted = p.mode == BidirMode::Vcm || p.mode == BidirMode::Pbpm;
        Vec3 sum(0.f);
        uint32_t merges = 0;
        query.query(sh.position, p.radius, lv.positions, [&](uint32_t idx, float weight) {
            const LightVertex& v = lv.vertices[idx];
            if (v.pathLength + st.pathLength > p.maxDepth) return;
            VertexEval e;
            if (!evalVertex(mb, v.wo, e)) return;
            // The merge kernel integrates over the disk: f without the cosine (it is in the light's flux).
            Vec3 f = e.f * (1.f / fabsf(mb.frame.toLocal(v.wo).z));
            float w = 1.f;
            if (weighted) w = misMerge(p, st, v, e.pdfDir, e.pdfRev);
            sum += f * v.throughput * (w * weight);
            ++merges;
        });
        c.merges += merges;
        color += st.throughput * sum * p.vmNormalization;
        if (p.mode == BidirMode::Ppm || (sppm && !split)) return false;
    }
    Vec3 wi;
    if (split) {
        VertexBsdf gb = makeVertexBsdf(glossyPart, Vec3(0.f), b.ns, b.ng, b.woWorld, TransportMode::Radiance);
        color += st.throughput * deltaLightIllumination(s, tracer, p, gb, sh.position, rng, c);
        if (!scatter(p, gb, rng, st, wi)) return false;
        st.specularPath = true;  // sppm: emission after the glossy continuation is not counted elsewhere
    } else if (!scatter(p, b, rng, st, wi)) {
        return false;
    }
    ray = spawnRay(sh.position, sh.geometricNormal, wi);
    ++st.pathLength;
    walk.dimension = rng.dimension;
    return true;
}

// The colour of a finished camera path (a non-finite one is dropped and counted).
RL_HD inline Vec3 cameraWalkColor(const CameraWalk& walk, BidirCounters& c) {
    if (!isFiniteVec(walk.color)) {
        ++c.dropped;
        return Vec3(0.f);
    }
    return walk.color;
}

// One camera path for pixel (px, py), vertex by vertex (cameraWalkVertex).
template <class Tracer, class Query>
RL_HD Vec3 traceCameraPath(const SceneView& s, const Tracer& tracer, const VcmParams& p, uint32_t px, uint32_t py,
                           uint32_t iteration, const LightVertexSet& lv, const Query& query, BidirCounters& c) {
    CameraWalk walk = startCameraWalk(s, p, py * uint32_t(s.camera.width) + px, iteration);
    while (cameraWalkVertex(s, tracer, p, iteration, lv, query, walk, c)) {
    }
    return cameraWalkColor(walk, c);
}

}  // namespace rl
