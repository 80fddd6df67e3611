// The per-path kernel of the progressive path tracer (thesis 2.4.1 / 4.3):
// next-event estimation combined with BSDF sampling by multiple importance
// sampling, Russian roulette by albedo or throughput. One source for every back end: a
// template over the ray caster, host and device code, no allocation.
#pragma once

#include "core/rng.h"
#include "core/sampling.h"
#include "render/shading/bsdf.h"
#include "render/shading/interaction.h"
#include "render/shading/lights.h"

namespace rl {

enum class MisHeuristic : uint32_t { Power, Balance };

// Russian roulette (--rr, docs/render.md "Russian roulette"): Albedo continues from every vertex with
// the BSDF's albedo toward wo (the thesis's and SmallVCM's rule); Throughput continues with
// min(max component of the path throughput, 0.95) (Mitsuba 3's rule). Either starts at vertex rrDepth.
enum class RouletteRule : uint32_t { Albedo, Throughput };
constexpr float kThroughputRouletteCap = 0.95f;  // ends paths in albedo-1 enclosures

struct PathTracerParams {
    uint32_t maxDepth = 1024;  // maximum number of path segments (camera to first hit is one)
    MisHeuristic heuristic = MisHeuristic::Power;
    uint32_t seed = 0;
    SamplerKind sampler = SamplerKind::Tea;
    RouletteRule rr = RouletteRule::Albedo;
    uint32_t rrDepth = 1;  // the first vertex (1: the camera ray's hit) where roulette may end the path
    LightSelection lightSelect = LightSelection::Uniform;
};

// The probability of continuing from a vertex at `depth` (segments so far) toward wo. It enters the
// BSDF-sampling pdf of MIS: a function of the vertex and the path prefix, the same for both strategies.
RL_HD inline float roulette(const PathTracerParams& p, uint32_t depth, const Vec3& throughput, float albedoProb) {
    if (depth < p.rrDepth) return albedoProb > 0.f ? 1.f : 0.f;  // 0: wo cannot scatter (back side)
    if (p.rr == RouletteRule::Albedo) return albedoProb;
    // |throughput|: a Mitchell filter's negative lobes start paths with negative weights.
    return albedoProb > 0.f ? minf(maxComponent(vabs(throughput)), kThroughputRouletteCap) : 0.f;
}

// Safety cap on the path length when the user sets none: roulette ends paths
// long before it except in albedo-1 enclosures.
constexpr uint32_t kDefaultMaxDepth = 1024;

struct PathResult {
    Vec3 radiance{0.f};
    uint32_t rays = 0;        // closest-hit rays traced
    uint32_t shadowRays = 0;  // occlusion rays traced
    bool dropped = false;     // the contribution was NaN/Inf and was discarded
};

RL_HD inline float misWeight(MisHeuristic h, float pdfUsed, float pdfOther) {
    return h == MisHeuristic::Power ? powerHeuristic(pdfUsed, pdfOther) : balanceHeuristic(pdfUsed, pdfOther);
}

// Radiance arriving along a ray that left the scene, MIS-weighted against
// light sampling of the background lights (lastPdfW: solid-angle pdf of the
// BSDF sample that produced the ray; specular: it was a delta sample or the camera ray).
RL_HD inline Vec3 escapedRadiance(const SceneView& s, const PathTracerParams& p, const Vec3& dir, float lastPdfW,
                                  bool specular) {
    Vec3 sum(0.f);
    for (uint32_t i = 0; i < s.numBackgroundLights; ++i) {
        float directPdfW = 0.f, emissionPdfW = 0.f;
        float selectPdf = lightSelectionPdf(s, p.lightSelect, s.backgroundLights[i]);
        Vec3 le = backgroundRadiance(s, s.lights[s.backgroundLights[i]], dir, &directPdfW, &emissionPdfW);
        if (isBlack(le)) continue;
        float w = specular ? 1.f : misWeight(p.heuristic, lastPdfW, directPdfW * selectPdf);
        sum += le * w;
    }
    return sum;
}

// The random numbers of one pixel in one iteration.
RL_HD inline Sampler pixelSampler(const SceneView& s, const PathTracerParams& p, uint32_t px, uint32_t py,
                                  uint32_t iteration) {
    return Sampler(p.seed, iteration, py * uint32_t(s.camera.width) + px, 0, p.sampler);
}

// The state a path carries from one vertex to the next: what tracePath keeps
// in registers and the multi-kernel GPU mappings (render/mapping/, thesis 4.3)
// keep in global memory between launches.
struct PathVertexState {
    Ray ray;  // the ray that finds the next vertex
    Vec3 throughput{1.f}, radiance{0.f};
    float lastPdfW = 1.f;       // solid-angle pdf of the BSDF sample that produced `ray`
    uint32_t depth = 1;         // segments of the path up to the vertex `ray` finds
    uint32_t dimension = 0;     // the path Sampler's next dimension
    uint32_t lastSpecular = 1;  // `ray` is the camera ray or a delta BSDF sample
};

// Next-event estimation of one vertex, not yet tested for occlusion: if the
// shadow ray is unoccluded, the path's radiance becomes radianceIfVisible
// (the sum is formed by shadeVertex, so every mapping adds in the same order).
struct ShadowQuery {
    Ray ray;
    Vec3 radianceIfVisible{0.f};
    bool valid = false;
};

// Step "Generate" (thesis NaivePTmk (a)): the camera ray; dimensions 0 and 1.
RL_HD inline PathVertexState startPath(const SceneView& s, Sampler& rng, uint32_t px, uint32_t py) {
    PathVertexState st;
    float filterWeight = 1.f;
    st.ray = cameraRay(s, rng, px, py, &filterWeight);
    st.throughput = Vec3(filterWeight);  // the pixel filter's weight (1 for box and tent)
    st.dimension = rng.dimension;
    return st;
}

// Step "Extend path" after the ray cast (thesis NaivePTmk (b)): emission with
// its MIS weight, next-event estimation up to the shadow ray (into `q`),
// Russian roulette, BSDF sampling. `found`/`hit`: the result of intersecting
// st.ray. Returns whether the path continues (with st.ray the next ray).
RL_HD inline bool shadeVertex(const SceneView& s, const PathTracerParams& p, PathVertexState& st, bool found,
                              const Hit& hit, Sampler& rng, ShadowQuery& q) {
    q.valid = false;
    Ray& ray = st.ray;
    if (!found) {
        st.radiance += st.throughput * escapedRadiance(s, p, ray.dir, st.lastPdfW, st.lastSpecular != 0);
        return false;
    }
    SurfaceHit sh = computeSurfaceHit(s, ray, hit);

    // Emission found by BSDF sampling (or by the camera ray).
    if (sh.light >= 0) {
        float directPdfA = 0.f, emissionPdfW = 0.f;
        const Light& light = s.lights[sh.light];
        Vec3 le = areaLightRadiance(s, light, sh.position, ray.dir, &directPdfA, &emissionPdfW, &ray.origin);
        if (!isBlack(le)) {
            float w = 1.f;
            if (!st.lastSpecular) {
                float dist2 = hit.t * hit.t * lengthSquared(ray.dir);
                float cosLight = fabsf(dot(sh.geometricNormal, normalize(ray.dir)));
                float selectPdf = lightSelectionPdf(s, p.lightSelect, uint32_t(sh.light));
                float lightPdfW = directPdfA * selectPdf * dist2 / maxf(cosLight, 1e-12f);
                w = misWeight(p.heuristic, st.lastPdfW, lightPdfW);
            }
            st.radiance += st.throughput * le * w;
        }
    }
    if (st.depth >= p.maxDepth) return false;

    const Material& mat = s.materials[sh.material];
    Vec3 kd = diffuseReflectance(s, mat, sh.uv);
    Frame frame(sh.shadingNormal);
    Vec3 woWorld = -normalize(ray.dir);
    Vec3 wo = frame.toLocal(woWorld);
    // An interpolated normal can put the arriving ray on the other side than
    // the geometry does; shading it would let the path cross the surface
    // (into closed meshes). Such grazing arrivals end the path.
    if ((dot(woWorld, sh.geometricNormal) > 0.f) != (wo.z > 0.f)) return false;
    float contProb = roulette(p, st.depth, st.throughput, continuationProbability(mat, kd, wo));

    // Next-event estimation: one light chosen by the selection rule.
    float uLight = rng.next(), uL0, uL1;
    rng.next2D(uL0, uL1);
    const uint32_t lightIndex = s.numLights > 0 ? selectLight(s, p.lightSelect, uLight) : 0u;
    const float selectPdf = s.numLights > 0 ? lightSelectionPdf(s, p.lightSelect, lightIndex) : 0.f;
    if (selectPdf > 0.f && !isPurelySpecular(mat)) {
        const Light& light = s.lights[lightIndex];
        IlluminationSample ls;
        if (illuminateLight(s, light, sh.position, uL0, uL1, ls)) {
            Vec3 wi = frame.toLocal(ls.dirToLight);
            // Reject directions whose side disagrees between shading and geometric normal (light leaks).
            bool sameSide = (dot(ls.dirToLight, sh.geometricNormal) > 0.f) == (wi.z > 0.f);
            BsdfEval e = evaluateBsdf(mat, kd, wo, wi, TransportMode::Radiance);
            if (sameSide && !isBlack(e.f)) {
                q.ray = spawnShadowRay(sh.position, sh.geometricNormal, ls.dirToLight, ls.distance);
                float w =
                    isDeltaLight(light) ? 1.f : misWeight(p.heuristic, ls.directPdfW * selectPdf, e.pdf * contProb);
                q.radianceIfVisible =
                    st.radiance + st.throughput * ls.radiance * e.f * (fabsf(wi.z) * w / (ls.directPdfW * selectPdf));
                q.valid = true;
            }
        }
    }

    // Russian roulette, then continue by BSDF sampling.
    if (rng.next() >= contProb) return false;
    float u0, u1;
    rng.next2D(u0, u1);
    float u2 = rng.next();
    BsdfSample bs;
    if (!sampleBsdf(mat, kd, wo, u0, u1, u2, TransportMode::Radiance, bs)) return false;
    if (!(bs.pdf > 0.f) || isBlack(bs.f)) return false;
    Vec3 wiWorld = frame.toWorld(bs.wi);
    if ((dot(wiWorld, sh.geometricNormal) > 0.f) != (bs.wi.z > 0.f)) return false;
    st.throughput *= bs.f * (fabsf(bs.wi.z) / (bs.pdf * contProb));
    st.lastPdfW = bs.pdf * contProb;
    st.lastSpecular = bs.delta ? 1u : 0u;
    ray = spawnRay(sh.position, sh.geometricNormal, wiWorld);
    ++st.depth;
    return true;
}

// A finished path's radiance as it enters the film: NaN/Inf is dropped (and reported).
RL_HD inline Vec3 finishedRadiance(const Vec3& radiance, bool* dropped) {
    *dropped = !isFiniteVec(radiance);
    return *dropped ? Vec3(0.f) : radiance;
}

// The reference per-path kernel: the steps above in a loop (NaivePTsk of the
// thesis, one path in registers); the mappings of render/mapping/ run the
// same steps over path state in memory.
template <class Tracer>
RL_HD PathResult tracePath(const SceneView& s, const Tracer& tracer, const PathTracerParams& p, uint32_t px,
                           uint32_t py, uint32_t iteration) {
    PathResult out;
    Sampler rng = pixelSampler(s, p, px, py, iteration);
    PathVertexState st = startPath(s, rng, px, py);
    for (;;) {
        Hit hit;
        ++out.rays;
        bool found = tracer.intersect(st.ray, hit);
        ShadowQuery q;
        bool more = shadeVertex(s, p, st, found, hit, rng, q);
        // Step "Shadow test" (thesis NaivePTmk (c)).
        if (q.valid) {
            ++out.shadowRays;
            if (!tracer.occluded(q.ray)) st.radiance = q.radianceIfVisible;
        }
        if (!more) break;
    }
    out.radiance = finishedRadiance(st.radiance, &out.dropped);
    return out;
}

// SmallVCM's eye-light preview: |cos| between the camera ray and the shading normal.
template <class Tracer>
RL_HD PathResult traceEyeLight(const SceneView& s, const Tracer& tracer, const PathTracerParams& p, uint32_t px,
                               uint32_t py, uint32_t iteration) {
    PathResult out;
    Sampler rng = pixelSampler(s, p, px, py, iteration);
    float filterWeight = 1.f;
    Ray ray = cameraRay(s, rng, px, py, &filterWeight);
    Hit hit;
    ++out.rays;
    if (tracer.intersect(ray, hit)) {
        SurfaceHit sh = computeSurfaceHit(s, ray, hit);
        out.radiance = Vec3(fabsf(dot(sh.shadingNormal, ray.dir)) * filterWeight);
    }
    return out;
}

}  // namespace rl
