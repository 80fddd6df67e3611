// Shared pieces of the bidirectional kernels (lt, bpt, lvc-bpt, ppm, sppm,
// pbpm, vcm): light vertices, sub-path state with the running MIS quantities
// dVCM / dVC / dVM of Georgiev's "Implementing Vertex Connection and Merging"
// (tech. report 2012, section 5 and eqs. 31-39), the BSDF at a vertex and the
// camera's importance. Host and device: plain structs, RL_HD functions.
#pragma once

#include "core/rng.h"
#include "core/sampling.h"
#include "render/bidir/vcm_mis.h"
#include "render/integrators/path_tracer.h"
#include "render/shading/bsdf.h"
#include "render/shading/interaction.h"
#include "render/shading/lights.h"

namespace rl {

enum class BidirMode : uint32_t { LightTrace, Bpt, LvcBpt, Ppm, Sppm, Pbpm, Vcm };

struct VcmParams {
    BidirMode mode = BidirMode::Vcm;
    MisHeuristic heuristic = MisHeuristic::Power;
    uint32_t maxDepth = 10;  // segments
    uint32_t seed = 0;
    // Both sub-paths' Sampler (docs/render.md "Samplers") and the light selection, whose pdf enters every
    // MIS weight (docs/lights.md "Light selection").
    SamplerKind sampler = SamplerKind::Tea;
    LightSelection lightSelect = LightSelection::Uniform;
    bool useVC = true, useVM = true;  // vertex connection (incl. NEE, splats), vertex merging
    bool lvc = false;                 // connections to uniformly chosen cache vertices instead of the own path
    float numLightPaths = 1.f;
    float radius = 0.f, radiusSqr = 0.f;
    float vmNormalization = 0.f;    // 1 / (pi r^2 N)
    float misVmWeightFactor = 0.f;  // Mis(eta_VCM) when merging is used (report eq. 20)
    float misVcWeightFactor = 0.f;  // Mis(1 / eta_VCM) when connections are used
    uint32_t lvcConnections = 1;    // connections per camera vertex (thesis Algorithm LVC-BPT)
    float lvcScale = 1.f;           // cacheSize / (connections * numLightPaths): unbiased for the BPT sum
    float pixelsPerUnitArea = 1.f;  // W H / image-plane area at distance 1: the camera's raster pdf scale

    RL_HD float mis(float x) const { return heuristic == MisHeuristic::Power ? x * x : x; }
};

// Everything needed to evaluate a light vertex's BSDF later (connections, merging).
struct LightVertex {
    Vec3 position;
    Vec3 throughput;
    Vec3 shadingNormal, geometricNormal;
    Vec3 wo;  // world, toward the previous light vertex
    Vec3 kd;
    uint32_t material;
    uint32_t pathLength;  // segments from the light
    float dVCM, dVC, dVM;
};

struct SubpathState {
    Vec3 throughput{1.f};
    uint32_t pathLength = 1;
    float dVCM = 0.f, dVC = 0.f, dVM = 0.f;
    bool specularPath = true;  // camera: every vertex so far delta (or, in sppm, glossy-continued)
};

// Sampler keys of the bidirectional family, defined once: the camera sub-path of pixel i is
// Sampler(cameraKey(p), iteration, i), light sub-path i is Sampler(lightKey(p), iteration, i).
constexpr uint32_t kLightSubpathSalt = 0x6c8e9cf5u;
// The iteration key of LVC-BPT's preparation pass (thesis line 4101): one no rendering iteration uses.
constexpr uint32_t kLvcPreparationIteration = 0xfffffff0u;
RL_HD inline uint32_t cameraKey(const VcmParams& p) { return p.seed; }
RL_HD inline uint32_t lightKey(const VcmParams& p) { return p.seed ^ kLightSubpathSalt; }

// The BSDF of one vertex in world terms.
struct VertexBsdf {
    const Material* mat;
    Vec3 kd, ns, ng, woWorld;
    Frame frame;
    Vec3 wo;         // local
    float contProb;  // Russian roulette probability for continuing from wo
    TransportMode mode;
};

RL_HD inline VertexBsdf makeVertexBsdf(const Material& m, const Vec3& kd, const Vec3& ns, const Vec3& ng,
                                       const Vec3& woWorld, TransportMode mode) {
    VertexBsdf b;
    b.mat = &m;
    b.kd = kd;
    b.ns = ns;
    b.ng = ng;
    b.woWorld = woWorld;
    b.frame = Frame(ns);
    b.wo = b.frame.toLocal(woWorld);
    b.contProb = continuationProbability(m, kd, b.wo);
    b.mode = mode;
    return b;
}

// The vertex a sub-path stores for connections and merging (light vertices, BPT's camera vertices).
RL_HD inline LightVertex storedVertex(const SurfaceHit& sh, const SubpathState& st, const VertexBsdf& b) {
    LightVertex v;
    v.position = sh.position;
    v.throughput = st.throughput;
    v.shadingNormal = sh.shadingNormal;
    v.geometricNormal = sh.geometricNormal;
    v.wo = b.woWorld;
    v.kd = b.kd;
    v.material = sh.material;
    v.pathLength = st.pathLength;
    v.dVCM = st.dVCM;
    v.dVC = st.dVC;
    v.dVM = st.dVM;
    return v;
}

// Veach's adjoint BSDF correction for shading normals (thesis/Veach ch. 5, eq. 5.19), applied to light
// paths: |wo.ns| |wi.ng| / (|wo.ng| |wi.ns|); 1 where shading and geometric normals agree.
RL_HD inline float shadingCorrection(const VertexBsdf& b, const Vec3& wiWorld) {
    if (b.mode == TransportMode::Radiance) return 1.f;
    float num = fabsf(dot(b.woWorld, b.ns)) * fabsf(dot(wiWorld, b.ng));
    float den = fabsf(dot(b.woWorld, b.ng)) * fabsf(dot(wiWorld, b.ns));
    return den > 0.f ? num / den : 0.f;
}

struct VertexEval {
    Vec3 f;        // BSDF times the shading cosine of wi (and the adjoint correction)
    float pdfDir;  // sampling wi from wo, times roulette at wo (solid angle)
    float pdfRev;  // sampling wo from wi, times roulette at wi
    float cosGeo;  // |wi . ng|: the area conversions of MIS use geometric cosines throughout
};

// False when wi is black or its side disagrees between the shading and the geometric normal.
RL_HD inline bool evalVertex(const VertexBsdf& b, const Vec3& wiWorld, VertexEval& e) {
    Vec3 wi = b.frame.toLocal(wiWorld);
    if ((dot(wiWorld, b.ng) > 0.f) != (wi.z > 0.f)) return false;
    BsdfEval be = evaluateBsdf(*b.mat, b.kd, b.wo, wi, b.mode);
    if (isBlack(be.f) || !(be.pdf > 0.f)) return false;
    e.f = be.f * (fabsf(wi.z) * shadingCorrection(b, wiWorld));
    e.pdfDir = be.pdf * b.contProb;
    e.pdfRev = be.pdfRev * continuationProbability(*b.mat, b.kd, wi);
    e.cosGeo = fabsf(dot(wiWorld, b.ng));
    return true;
}

RL_HD inline VertexBsdf vertexBsdfOf(const SceneView& s, const LightVertex& v) {
    return makeVertexBsdf(s.materials[v.material], v.kd, v.shadingNormal, v.geometricNormal, v.wo,
                          TransportMode::Importance);
}

// Russian roulette, BSDF sampling and the update of the running quantities for the next vertex (report
// eqs. 34-37, vcm_mis.h); the rest of the update follows at the next vertex (misAtArrival).
RL_HD inline bool scatter(const VcmParams& p, const VertexBsdf& b, Sampler& rng, SubpathState& st, Vec3& wiWorld) {
    float uRr = rng.next(), u0, u1;
    rng.next2D(u0, u1);
    float u2 = rng.next();
    if (uRr >= b.contProb) return false;
    BsdfSample bs;
    if (!sampleBsdf(*b.mat, b.kd, b.wo, u0, u1, u2, b.mode, bs)) return false;
    if (!(bs.pdf > 0.f) || isBlack(bs.f)) return false;
    wiWorld = b.frame.toWorld(bs.wi);
    if ((dot(wiWorld, b.ng) > 0.f) != (bs.wi.z > 0.f)) return false;
    float contRev = continuationProbability(*b.mat, b.kd, bs.wi);
    float pdfDir = bs.pdf * b.contProb, pdfRev = bs.pdfRev * contRev;
    misAfterScatter(p, st, pdfDir, pdfRev, fabsf(dot(wiWorld, b.ng)), bs.delta);
    if (!bs.delta) st.specularPath = false;
    st.throughput *= bs.f * (fabsf(bs.wi.z) * shadingCorrection(b, wiWorld) / pdfDir);
    return true;
}

// Camera importance in pixel units (SmallVCM's convention, imagePlaneDist^2 = W H / area): the solid-angle
// density of a camera ray through one pixel sample at angle cosAtCamera from the axis.
RL_HD inline float cameraPdfW(const VcmParams& p, float cosAtCamera) {
    return p.pixelsPerUnitArea / (cosAtCamera * cosAtCamera * cosAtCamera);
}

struct BidirCounters {
    uint64_t rays = 0, shadowRays = 0, connections = 0, merges = 0, dropped = 0;
};

}  // namespace rl
