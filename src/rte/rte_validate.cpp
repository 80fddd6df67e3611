// Validation of unit results against Embree (see rte_validate.h).
#include "rte/rte_validate.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "accel/bvh.h"  // intersectTriangle
#include "accel/embree_tracer.h"
#include "core/parallel.h"
#include "rte/rte_accel.h"
#include "rte/rte_traverse.h"

namespace rl {
namespace {

// How far two float ray casters may disagree on t for `r`: relative 1e-4 of t, plus kRteValidationUlps float
// steps of the coordinates involved (the origin's and the hit point's), in units of |dir|. Far from the
// origin a float step is large (1e-3 at 10^4) while t may be small (AO rays), so a t-relative tolerance alone
// fails scenes that are merely translated (issue 12 item 7). Casters that see a triangle's plane those steps
// apart (the two-level image intersects instances in object space, issue 12 item 2) move a grazing hit by
// the steps over `cosine`, |cos| of the angle between ray and normal.
float tTolerance(const Ray& r, float t, float cosine = 1.f) {
    const float magnitude = maxComponent(vabs(r.origin)) + fabsf(t) * maxComponent(vabs(r.dir));
    return kRteValidationRelT * fabsf(t) + kRteValidationUlps * 0x1p-23f * magnitude / (length(r.dir) * cosine);
}
bool sameT(const Ray& r, float a, float b, float cosine = 1.f) {
    return fabsf(a - b) <= tTolerance(r, maxf(fabsf(a), fabsf(b)), cosine);
}

// |cos| of the angle between `r` and triangle `prim`'s normal, at least 1e-3 (1 for no triangle).
float hitCosine(const SceneView& s, const Ray& r, uint32_t prim) {
    if (prim >= s.numTriangles) return 1.f;
    const uint32_t* idx = s.indices + 3 * prim;
    const Vec3 p0 = s.positions[idx[0]], n = cross(s.positions[idx[1]] - p0, s.positions[idx[2]] - p0);
    const float c = fabsf(dot(n, r.dir)) / (length(n) * length(r.dir));
    return c >= 1e-3f ? minf(c, 1.f) : 1e-3f;  // NaN (a degenerate triangle): the floor
}
// Two hits' t agree, for the less steep of their triangles.
bool sameHitT(const SceneView& s, const Ray& r, const Hit& a, const Hit& b) {
    return sameT(r, a.t, b.t) ||
           sameT(r, a.t, b.t, minf(hitCosine(s, r, a.prim), a.prim == b.prim ? 1.f : hitCosine(s, r, b.prim)));
}

// The nearer hit within the tolerance of the ray's interval ends: the other caster may place it just outside
// and report the next hit or none (Embree's tnear is exclusive, the unit's tmin inclusive: a ray starting
// exactly on a surface, as at a corner, hits it at t = 0 in the unit only; near tmax either may round across).
bool atIntervalEnd(const SceneView& s, const Ray& r, const Hit& h) {
    const float tol = h.valid() ? tTolerance(r, h.t, hitCosine(s, r, h.prim)) : 0.f;
    return h.valid() && (h.t <= r.tmin + tol || h.t >= r.tmax - tol);
}

// t at which `ray` hits triangle `prim` in [tmin, tmax] by raylab's test, or -1.
float triangleT(const SceneView& s, uint32_t prim, const Ray& ray) {
    if (prim >= s.numTriangles) return -1.f;
    const uint32_t* idx = s.indices + 3 * prim;
    Vec3 v0 = s.positions[idx[0]], e1 = s.positions[idx[1]] - v0, e2 = s.positions[idx[2]] - v0;
    float t, u, v;
    return intersectTriangle(ray.origin, ray.dir, v0, e1, e2, ray.tmin, ray.tmax, t, u, v) ? t : -1.f;
}

float edgeDistance(const Hit& h) { return minf(minf(h.u, h.v), 1.f - h.u - h.v); }

// The hit within rounding of its triangle's edge: 1e-5 barycentric, or within kRteValidationUlps float steps of
// the coordinates' magnitude in distance (barycentric x the height over that edge). The second covers small
// triangles far from the origin and the two-level image, whose hits are computed in an instance's object
// space: there the transform's rounding moves a hit by a few float steps of the world coordinates, which on
// a bunny's 0.02-wide triangles at x = 7 is 7e-5 barycentric (issue 12 item 2).
bool nearEdge(const SceneView& s, const Ray& r, const Hit& h) {
    if (edgeDistance(h) < kRteEdgeRounding) return true;
    if (h.prim >= s.numTriangles) return false;
    const uint32_t* idx = s.indices + 3 * h.prim;
    const Vec3 p0 = s.positions[idx[0]], p1 = s.positions[idx[1]], p2 = s.positions[idx[2]];
    const float area2 = length(cross(p1 - p0, p2 - p0));
    const float b[3] = {1.f - h.u - h.v, h.u, h.v};  // barycentric of vertex 0, 1, 2
    const float opposite[3] = {length(p2 - p1), length(p2 - p0), length(p1 - p0)};
    const float step =
        kRteValidationUlps * 0x1p-23f * (maxComponent(vabs(r.origin)) + fabsf(h.t) * maxComponent(vabs(r.dir)));
    for (int i = 0; i < 3; ++i)
        if (opposite[i] > 0.f && b[i] * area2 / opposite[i] <= step) return true;
    return false;
}
bool sameBits(const Hit& a, const Hit& b) {
    return a.prim == b.prim && std::memcmp(&a.t, &b.t, sizeof a.t) == 0 && std::memcmp(&a.u, &b.u, sizeof a.u) == 0 &&
           std::memcmp(&a.v, &b.v, sizeof a.v) == 0;
}

// Different primitives at the same t, and the ray really hits both there.
bool isTie(const SceneView& scene, const Ray& r, const Hit& a, const Hit& b) {
    if (!a.valid() || !b.valid() || a.prim == b.prim || !sameHitT(scene, r, a, b)) return false;
    float ta = triangleT(scene, a.prim, r), tb = triangleT(scene, b.prim, r);
    return ta >= 0.f && tb >= 0.f && sameT(r, ta, a.t, hitCosine(scene, r, a.prim)) &&
           sameT(r, tb, b.t, hitCosine(scene, r, b.prim));
}

std::string describe(const Ray& r, const Hit& e, const Hit& u, const char* name = "embree") {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "o (%.9g %.9g %.9g) d (%.9g %.9g %.9g) [%g, %g]: %s %s %u t %.9g | unit %s %u t %.9g", r.origin.x,
                  r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z, r.tmin, r.tmax, name, e.valid() ? "hit" : "miss",
                  e.prim, e.t, u.valid() ? "hit" : "miss", u.prim, u.t);
    return buf;
}

}  // namespace

bool rteSameHitT(const SceneView& scene, const Ray& r, uint32_t prim, float a, float b) {
    return sameT(r, a, b, hitCosine(scene, r, prim));
}

RteValidation validateRteRays(const SceneView& scene, const EmbreeTracer& embree, const RteAccel& accel,
                              const std::vector<Ray>& rays, const std::vector<Hit>& hits) {
    RteValidation total;
    std::mutex mutex;
    const int64_t n = int64_t(std::min(rays.size(), hits.size()));
    parallelForChunks(
        n,
        [&](int64_t begin, int64_t end) {
            RteValidation v;
            for (int64_t i = begin; i < end; ++i) {
                const Ray& r = rays[i];
                const Hit& u = hits[i];
                Hit e, ref;
                embree.intersect(r, e);
                rteIntersect(accel.bytes.data(), accel.bytes.size(), r, ref);
                ++v.rays;
                bool exact = sameBits(u, ref);
                if (!exact && isTie(scene, r, u, ref)) {
                    ++v.referenceTies;
                    exact = true;
                }
                if (!exact) {
                    ++v.referenceMismatches;
                    if (v.examples.size() < 4) v.examples.push_back(describe(r, ref, u, "reference"));
                }
                if (!e.valid() && !u.valid()) continue;
                if (e.valid() && u.valid() && sameHitT(scene, r, e, u)) {
                    ++v.hits;
                    if (e.prim == u.prim) continue;
                    if (isTie(scene, r, e, u)) {
                        ++v.ties;
                        continue;
                    }
                }
                const Hit& nearer = e.valid() && (!u.valid() || e.t < u.t) ? e : u;
                if (exact && nearEdge(scene, r, nearer)) {
                    ++v.edgeRounding;
                    continue;
                }
                if (exact && atIntervalEnd(scene, r, nearer)) {
                    ++v.intervalRounding;
                    continue;
                }
                ++v.mismatches;
                if (v.examples.size() < 4) v.examples.push_back(describe(r, e, u));
            }
            std::lock_guard<std::mutex> lock(mutex);
            total.rays += v.rays, total.hits += v.hits, total.ties += v.ties, total.mismatches += v.mismatches;
            total.edgeRounding += v.edgeRounding, total.referenceMismatches += v.referenceMismatches;
            total.intervalRounding += v.intervalRounding;
            total.referenceTies += v.referenceTies;
            for (std::string& s : v.examples)
                if (total.examples.size() < 8) total.examples.push_back(std::move(s));
        },
        4096);
    return total;
}

uint64_t countDifferingPixels(const Image& a, const Image& b, float relTolerance) {
    if (a.width != b.width || a.height != b.height) throw ImageError("countDifferingPixels: image sizes differ");
    uint64_t differ = 0;
    for (size_t p = 0; p < size_t(a.width) * size_t(a.height); ++p) {
        const float *x = &a.rgb[3 * p], *y = &b.rgb[3 * p];
        if (relTolerance == 0.f) {
            differ += std::memcmp(x, y, 3 * sizeof(float)) != 0;
            continue;
        }
        bool d = false;
        for (int c = 0; c < 3; ++c) d |= !(fabsf(x[c] - y[c]) <= relTolerance * maxf(fabsf(x[c]), fabsf(y[c])));
        differ += d;
    }
    return differ;
}

}  // namespace rl
