// Ray casters: own BVH against Embree on real scenes, intersection edge cases,
// BVH invariants. Rates (disabled by default) prints the throughput table of docs/accel.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "accel/bvh.h"
#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "accel/raycast_bench.h"
#include "core/log.h"
#include "core/parallel.h"
#include "scene/scene_loader.h"

namespace rl {
namespace {

// A scene for the casters: loaded through loadScene, or triangles and spheres made here.
struct TestScene {
    std::string name;
    std::unique_ptr<Scene> loaded;
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;
    std::vector<Sphere> spheres;

    void addTriangle(const Vec3& a, const Vec3& b, const Vec3& c) {
        for (const Vec3* p : {&a, &b, &c}) {
            indices.push_back(uint32_t(positions.size()));
            positions.push_back(*p);
        }
    }
    SceneView view() const {
        if (loaded) return loaded->view();
        SceneView v;
        v.positions = positions.data();
        v.indices = indices.data();
        v.numTriangles = uint32_t(indices.size() / 3);
        v.spheres = spheres.data();
        v.numSpheres = uint32_t(spheres.size());
        Vec3 lo(kInfinity), hi(-kInfinity);
        for (const Vec3& p : positions) lo = vmin(lo, p), hi = vmax(hi, p);
        for (const Sphere& s : spheres)
            lo = vmin(lo, s.center - Vec3(s.radius)), hi = vmax(hi, s.center + Vec3(s.radius));
        v.boundsMin = lo, v.boundsMax = hi;
        return v;
    }
};

TestScene load(const std::string& name, const std::string& spec, const LoadOptions& options = {}) {
    TestScene s;
    s.name = name;
    bool quiet = warningsQuiet();
    warningsQuiet() = true;  // geometry-only OBJs warn about missing materials
    s.loaded = std::make_unique<Scene>(loadScene(spec, options));
    warningsQuiet() = quiet;
    return s;
}

std::string scenePath(const std::string& relative) { return std::string(RAYLAB_SHARED_SCENES) + "/" + relative; }

// SmallVCM scene 1 (the mirror sphere of radius 0.8 rays bounce on) plus a
// cloud of small spheres, so that spheres and triangles share leaves.
TestScene sphereScene() {
    LoadOptions o;
    o.beforeFinalize = [](Scene& scene) {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> pos(-1.2f, 1.2f), rad(0.01f, 0.15f);
        for (int i = 0; i < 300; ++i)
            scene.spheres.push_back({Vec3(pos(rng), pos(rng), pos(rng)), rad(rng), 0, Vec3(0.f)});
    };
    return load("spheres", "smallvcm:1", o);
}

TestScene loadCase(const std::string& name) {
    if (name == "sibenik") return load(name, scenePath("sibenik/sibenik.obj"));
    if (name == "sponza") return load(name, scenePath("dabrovic-sponza/sponza.obj"));
    if (name == "bunny") return load(name, scenePath("stanford-bunny/bunny.obj"));
    if (name == "mcguire-sphere") return load(name, scenePath("cornell-box-mcguire/CornellBox-Sphere.obj"));
    return sphereScene();
}

Vec3 uniformDirection(std::mt19937& rng) {
    std::uniform_real_distribution<float> u01(0.f, 1.f);
    float z = 1.f - 2.f * u01(rng), phi = kTwoPi * u01(rng);
    float r = safeSqrt(1.f - z * z);
    return {r * cosf(phi), r * sinf(phi), z};
}

// Origins uniform in the scene bounds, directions uniform on the sphere.
std::vector<Ray> randomRays(const SceneView& v, size_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.f, 1.f);
    std::vector<Ray> rays(count);
    for (Ray& r : rays) {
        Vec3 e = v.boundsMax - v.boundsMin;
        r.origin = v.boundsMin + Vec3(u01(rng) * e.x, u01(rng) * e.y, u01(rng) * e.z);
        r.dir = uniformDirection(rng);
    }
    return rays;
}

// Smallest barycentric coordinate of a triangle hit: near 0 the ray passes by an edge.
float edgeDistance(const Hit& h, const SceneView& v) {
    if (h.prim >= v.numTriangles) return 1.f;
    return std::min({h.u, h.v, 1.f - h.u - h.v});
}

bool sameT(float a, float b) { return fabsf(a - b) <= 1e-4f * std::max(fabsf(a), fabsf(b)); }

// Distance along `r` to primitive `prim` of the scene (ignoring tmax), or -1 when missed.
float primitiveT(const SceneView& v, uint32_t prim, const Ray& r) {
    float t, u, w;
    if (prim >= v.numTriangles) {
        const Sphere& s = v.spheres[prim - v.numTriangles];
        return intersectSphere(r.origin, r.dir, s.center, s.radius, r.tmin, kInfinity, t) ? t : -1.f;
    }
    Vec3 p0 = v.positions[v.indices[3 * prim]], p1 = v.positions[v.indices[3 * prim + 1]];
    Vec3 p2 = v.positions[v.indices[3 * prim + 2]];
    return intersectTriangle(r.origin, r.dir, p0, p1 - p0, p2 - p0, r.tmin, kInfinity, t, u, w) ? t : -1.f;
}

Vec3 triangleNormal(const SceneView& v, uint32_t prim) {
    Vec3 p0 = v.positions[v.indices[3 * prim]];
    return normalize(cross(v.positions[v.indices[3 * prim + 1]] - p0, v.positions[v.indices[3 * prim + 2]] - p0));
}

// Outcome of casting the same rays with Embree and with the BVH.
struct Agreement {
    uint64_t rays = 0, hits = 0;
    // Differences that are float rounding, not caster errors; bounded together by kRoundingBudget:
    uint64_t edgeTies = 0;       // different primitives at the same t, by an edge they share
    uint64_t edgeSlips = 0;      // one caster finds a hit within 1e-5 (barycentric) of an edge, the other passes by
    uint64_t closeT = 0;         // hit points closer than 1e-6 of the scene diameter (tiny t: coordinate rounding)
    uint64_t occlusionEdge = 0;  // occlusion differs for a ray whose hit is on an edge or at tmax
    // Different primitives at the same t inside both: coplanar overlapping triangles of the scene data
    // (sibenik has 218 duplicated triangles). Verified per ray, not bounded.
    uint64_t overlapTies = 0;
    uint64_t mismatches = 0, occlusionMismatches = 0;  // anything else: a bug
    uint64_t selfInconsistent = 0;                     // BVH occluded() disagrees with its own intersect()
    std::vector<std::string> examples;

    uint64_t rounding() const { return edgeTies + edgeSlips + closeT + occlusionEdge; }
    void add(const Agreement& o) {
        rays += o.rays, hits += o.hits, edgeTies += o.edgeTies, edgeSlips += o.edgeSlips, closeT += o.closeT;
        occlusionEdge += o.occlusionEdge, overlapTies += o.overlapTies, mismatches += o.mismatches;
        occlusionMismatches += o.occlusionMismatches, selfInconsistent += o.selfInconsistent;
        for (auto& e : o.examples)
            if (examples.size() < 8) examples.push_back(e);
    }
};

std::string describe(const char* what, const Ray& r, const Hit& e, const Hit& b) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%s: o (%.9g %.9g %.9g) d (%.9g %.9g %.9g) tmax %g | embree prim %u t %.9g u %g v %g"
                  " | bvh prim %u t %.9g u %g v %g",
                  what, r.origin.x, r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z, r.tmax, e.prim, e.t, e.u, e.v,
                  b.prim, b.t, b.u, b.v);
    return buf;
}

// Closest hits that differ in the primitive: by a shared edge, either answer is
// right within rounding; elsewhere each caster's primitive must be hit at the
// other's t by a coplanar triangle, i.e. both answers are closest hits.
void classifyTie(const SceneView& v, const Ray& r, const Hit& he, const Hit& hb, Agreement& a) {
    if (edgeDistance(he, v) < 1e-5f || edgeDistance(hb, v) < 1e-5f) {
        ++a.edgeTies;
        return;
    }
    float te = primitiveT(v, he.prim, r), tb = primitiveT(v, hb.prim, r);
    bool bothHit = te >= 0.f && tb >= 0.f && sameT(te, tb);
    if (bothHit && he.prim < v.numTriangles && hb.prim < v.numTriangles &&
        length(cross(triangleNormal(v, he.prim), triangleNormal(v, hb.prim))) < 1e-3f) {
        ++a.overlapTies;
    } else {
        ++a.mismatches;
        a.examples.push_back(describe("different primitive", r, he, hb));
    }
}

// Closest hit and occlusion of every ray with both casters. Occlusion rays end
// at a pseudo-random distance in (0, scene diameter] for half of the rays.
Agreement compareCasters(const SceneView& v, const std::vector<Ray>& rays) {
    EmbreeScene embree(v);
    EmbreeTracer et = embree.tracer();
    Bvh bvh = buildBvh(v);
    BvhTracer bt{bvh.view()};
    float diameter = length(v.boundsMax - v.boundsMin);
    Agreement total;
    std::mutex mutex;
    parallelForChunks(int64_t(rays.size()), [&](int64_t begin, int64_t end) {
        Agreement a;
        for (int64_t i = begin; i < end; ++i) {
            const Ray& r = rays[i];
            ++a.rays;
            Hit he, hb;
            bool ae = et.intersect(r, he), ab = bt.intersect(r, hb);
            if (ae && ab && sameT(he.t, hb.t)) {
                ++a.hits;
                if (he.prim != hb.prim) {
                    classifyTie(v, r, he, hb, a);
                } else if (fabsf(he.u - hb.u) > 1e-3f || fabsf(he.v - hb.v) > 1e-3f) {
                    ++a.mismatches;
                    a.examples.push_back(describe("barycentrics", r, he, hb));
                } else if (dot(normalize(he.ng), normalize(hb.ng)) < 0.9999f) {
                    // Both report the geometric normal of the front side (winding / outward).
                    ++a.mismatches;
                    a.examples.push_back(describe("geometric normal", r, he, hb));
                }
            } else if (ae && ab && fabsf(he.t - hb.t) * length(r.dir) < 1e-6f * diameter) {
                ++a.closeT;
            } else if (ae || ab) {
                const Hit& nearer = ae && (!ab || he.t < hb.t) ? he : hb;
                if (edgeDistance(nearer, v) < 1e-5f) {
                    ++a.edgeSlips;
                } else {
                    ++a.mismatches;
                    a.examples.push_back(describe("closest hit", r, he, hb));
                }
            }

            Ray s = r;
            if (i & 1) s.tmax = diameter * (0.001f + 0.999f * float((uint64_t(i) * 2654435761u) % 10007u) / 10007.f);
            bool oe = et.occluded(s), ob = bt.occluded(s);
            Hit hs;
            if (bt.intersect(s, hs) != ob) ++a.selfInconsistent;
            if (oe != ob) {
                Hit hse;
                bool anyHit = et.intersect(s, hse) || bt.intersect(s, hse);
                if (anyHit && (sameT(hse.t, s.tmax) || edgeDistance(hse, v) < 1e-5f)) {
                    ++a.occlusionEdge;
                } else {
                    ++a.occlusionMismatches;
                    a.examples.push_back(describe("occlusion", s, hse, hs));
                }
            }
        }
        std::lock_guard<std::mutex> lock(mutex);
        total.add(a);
    });
    return total;
}

// One million random rays over five scenes, closest hit and occlusion. Rays
// that pass within float rounding of an edge may be resolved differently by
// Embree's Möller-Trumbore and ours (neither is watertight): those are counted
// apart and must stay below 1e-5 of all rays. Ties between coplanar overlapping
// triangles are verified ray by ray. Any other difference fails.
TEST(CastersAgree, MillionRandomRays) {
    const std::pair<const char*, size_t> cases[] = {
        {"sibenik", 250000}, {"sponza", 250000}, {"bunny", 200000}, {"mcguire-sphere", 150000}, {"spheres", 150000}};
    Agreement all;
    for (const auto& [name, count] : cases) {
        SCOPED_TRACE(name);
        TestScene scene = loadCase(name);
        SceneView v = scene.view();
        ASSERT_GT(v.numPrimitives(), 0u);
        Agreement a = compareCasters(v, randomRays(v, count, 1234));
        auto n = [](uint64_t x) { return (unsigned long long)x; };
        std::printf(
            "[ %s ] %llu rays, %llu agreeing hits; rounding: edge ties %llu, edge slips %llu, close t %llu,"
            " occlusion %llu; overlap ties %llu\n",
            name, n(a.rays), n(a.hits), n(a.edgeTies), n(a.edgeSlips), n(a.closeT), n(a.occlusionEdge),
            n(a.overlapTies));
        for (auto& e : a.examples) std::printf("  %s\n", e.c_str());
        EXPECT_EQ(a.mismatches, 0u);
        EXPECT_EQ(a.occlusionMismatches, 0u);
        EXPECT_EQ(a.selfInconsistent, 0u);
        EXPECT_GT(a.hits, a.rays / 10);
        all.add(a);
    }
    EXPECT_EQ(all.rays, 1000000u);
    EXPECT_LT(double(all.rounding()), 1e-5 * double(all.rays));
}

// Axis-parallel rays (direction components exactly 0) against boxes made of
// axis-aligned walls: the BVH's clamped 1/d and the box widening must agree with Embree.
TEST(CastersAgree, AxisParallelRays) {
    TestScene scene = load("mcguire-original", scenePath("cornell-box-mcguire/CornellBox-Original.obj"));
    SceneView v = scene.view();
    std::vector<Ray> rays = randomRays(v, 60000, 77);
    const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (size_t i = 0; i < rays.size(); ++i) rays[i].dir = axes[i % 6];
    Agreement a = compareCasters(v, rays);
    for (auto& e : a.examples) std::printf("  %s\n", e.c_str());
    EXPECT_EQ(a.mismatches, 0u);
    EXPECT_EQ(a.occlusionMismatches, 0u);
    EXPECT_EQ(a.selfInconsistent, 0u);
    EXPECT_LE(a.rounding(), 2u);
    EXPECT_GT(a.hits, a.rays / 2);
}

// ---- Intersection edge cases, checked on both casters ----

// Both casters over a small scene; `check` runs once per caster.
template <class Check>
void onBothCasters(const TestScene& scene, Check&& check) {
    SceneView v = scene.view();
    EmbreeScene embree(v);
    Bvh bvh = buildBvh(v);
    {
        SCOPED_TRACE("embree");
        check(embree.tracer());
    }
    {
        SCOPED_TRACE("bvh");
        check(BvhTracer{bvh.view()});
    }
}

Ray makeRay(Vec3 o, Vec3 d, float tmin = 0.f, float tmax = kInfinity) {
    Ray r;
    r.origin = o, r.dir = d, r.tmin = tmin, r.tmax = tmax;
    return r;
}

TestScene unitTriangle() {
    TestScene s;
    s.addTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    return s;
}

TEST(TriangleIntersection, DistanceAndBarycentrics) {
    onBothCasters(unitTriangle(), [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0.25f, 0.5f, 1.f}, {0, 0, -1}), h));
        EXPECT_EQ(h.prim, 0u);
        EXPECT_FLOAT_EQ(h.t, 1.f);
        EXPECT_FLOAT_EQ(h.u, 0.25f);  // weight of vertex 1 = x
        EXPECT_FLOAT_EQ(h.v, 0.5f);   // weight of vertex 2 = y
        // t is in units of |dir|.
        ASSERT_TRUE(tracer.intersect(makeRay({0.25f, 0.5f, 1.f}, {0, 0, -4}), h));
        EXPECT_FLOAT_EQ(h.t, 0.25f);
        // No back-face culling.
        ASSERT_TRUE(tracer.intersect(makeRay({0.25f, 0.25f, -2.f}, {0, 0, 1}), h));
        EXPECT_FLOAT_EQ(h.t, 2.f);
        EXPECT_FALSE(tracer.intersect(makeRay({0.75f, 0.75f, 1.f}, {0, 0, -1}), h));  // beyond the hypotenuse
        EXPECT_FALSE(h.valid());
    });
}

TEST(TriangleIntersection, ParallelRaysMiss) {
    onBothCasters(unitTriangle(), [](const auto& tracer) {
        Hit h;
        EXPECT_FALSE(tracer.intersect(makeRay({-1.f, 0.2f, 0.f}, {1, 0, 0}), h));   // in the triangle's plane
        EXPECT_FALSE(tracer.intersect(makeRay({-1.f, 0.2f, 0.1f}, {1, 0, 0}), h));  // above it
        EXPECT_FALSE(tracer.occluded(makeRay({-1.f, 0.2f, 0.f}, {1, 0, 0})));
    });
}

TEST(TriangleIntersection, TminTmaxBounds) {
    onBothCasters(unitTriangle(), [](const auto& tracer) {
        Vec3 o(0.25f, 0.25f, 1.f), d(0, 0, -1);  // hits at t = 1 exactly
        Hit h;
        EXPECT_FALSE(tracer.intersect(makeRay(o, d, 0.f, 0.999f), h));
        EXPECT_FALSE(tracer.occluded(makeRay(o, d, 0.f, 0.999f)));
        EXPECT_FALSE(tracer.intersect(makeRay(o, d, 1.001f), h));
        EXPECT_FALSE(tracer.occluded(makeRay(o, d, 1.001f)));
        EXPECT_TRUE(tracer.intersect(makeRay(o, d, 0.f, 1.f), h));  // tmax is inclusive
        EXPECT_TRUE(tracer.occluded(makeRay(o, d, 0.f, 1.f)));
        EXPECT_TRUE(tracer.intersect(makeRay(o, d, 0.999f, 1.001f), h));
    });
    // tmin is inclusive for the BVH (ray.h: [tmin, tmax]); Embree's tnear is exclusive.
    Bvh bvh = buildBvh(unitTriangle().view());
    Hit h;
    EXPECT_TRUE(BvhTracer{bvh.view()}.intersect(makeRay({0.25f, 0.25f, 1.f}, {0, 0, -1}, 1.f), h));
}

TEST(TriangleIntersection, ClosestOfStackedTriangles) {
    TestScene s;
    for (int i = 0; i < 40; ++i) {
        float z = float((i * 17) % 40);  // shuffled depths, so leaf order is not depth order
        s.addTriangle({-1, -1, z}, {1, -1, z}, {0, 1, z});
    }
    onBothCasters(s, [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, -1}, {0, 0, 1}), h));
        EXPECT_FLOAT_EQ(h.t, 1.f);
        EXPECT_EQ(h.prim, 0u);
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 50}, {0, 0, -1}), h));
        EXPECT_FLOAT_EQ(h.t, 11.f);
        EXPECT_EQ(h.prim, 7u);  // 7 * 17 % 40 = 39
    });
}

Sphere sphereAt(Vec3 c, float r) { return Sphere{c, r, 0, -1}; }

TestScene oneSphere(Vec3 c, float r) {
    TestScene s;
    s.spheres.push_back(sphereAt(c, r));
    return s;
}

TEST(SphereIntersection, OutsideInsideBehind) {
    onBothCasters(oneSphere({0, 0, 5}, 1.f), [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 1}), h));
        EXPECT_EQ(h.prim, 0u);  // the only primitive: global id numTriangles + 0
        EXPECT_FLOAT_EQ(h.t, 4.f);
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 2}), h));
        EXPECT_FLOAT_EQ(h.t, 2.f);
        // From the centre and from off-centre inside: the far root.
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 5}, {1, 0, 0}), h));
        EXPECT_FLOAT_EQ(h.t, 1.f);
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 5.5f}, {0, 0, -1}), h));
        EXPECT_FLOAT_EQ(h.t, 1.5f);
        // tmin past the near root selects the far one; tmax before the near root misses.
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 1}, 4.5f), h));
        EXPECT_FLOAT_EQ(h.t, 6.f);
        EXPECT_FALSE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 1}, 0.f, 3.9f), h));
        EXPECT_FALSE(tracer.occluded(makeRay({0, 0, 0}, {0, 0, 1}, 0.f, 3.9f)));
        EXPECT_TRUE(tracer.occluded(makeRay({0, 0, 0}, {0, 0, 1}, 0.f, 4.1f)));
        EXPECT_FALSE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, -1}), h));  // sphere behind
    });
}

TEST(SphereIntersection, Grazing) {
    onBothCasters(oneSphere({0, 0, 5}, 1.f), [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0.999f, 0, 0}, {0, 0, 1}), h));
        EXPECT_NEAR(h.t, 5.f - std::sqrt(1.f - 0.999f * 0.999f), 1e-4f);
        EXPECT_FALSE(tracer.intersect(makeRay({1.001f, 0, 0}, {0, 0, 1}), h));
        EXPECT_FALSE(tracer.occluded(makeRay({1.001f, 0, 0}, {0, 0, 1})));
    });
}

// A tiny sphere far away: the naive discriminant b^2 - 4ac cancels to noise in float.
TEST(SphereIntersection, SmallAndFar) {
    onBothCasters(oneSphere({0, 0, 1e4f}, 1e-2f), [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0.005f, 0, 0}, {0, 0, 1}), h));
        EXPECT_NEAR(h.t, 1e4f - 1e-2f * std::sqrt(1.f - 0.25f), 2e-3f);
        EXPECT_FALSE(tracer.intersect(makeRay({0.0101f, 0, 0}, {0, 0, 1}), h));
    });
}

// SmallVCM's mirror sphere: rays reflected at the surface must leave it, rays
// refracted into it must find the far side at the chord length.
TEST(SphereIntersection, BouncesOnMirrorSphere) {
    const Vec3 c(0.00973f, 0.02453f, -0.48002f);
    const float r = 0.8f;
    const Vec3 eye(-0.0439815f, -4.12529f, 0.222539f);
    onBothCasters(oneSphere(c, r), [&](const auto& tracer) {
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(-0.78f, 0.78f);
        int bounced = 0;
        for (int i = 0; i < 2000; ++i) {
            Vec3 target = c + Vec3(u(rng), 0.f, u(rng));
            Hit h;
            if (!tracer.intersect(makeRay(eye, normalize(target - eye)), h)) continue;
            Vec3 d = normalize(target - eye);
            Vec3 p = eye + d * h.t;
            Vec3 n = normalize(p - c);
            EXPECT_NEAR(length(p - c), r, 2e-6f);
            Vec3 out = reflect(-d, n);
            EXPECT_FALSE(tracer.intersect(makeRay(p, out, 1e-4f), h)) << "reflected ray " << i;
            Vec3 in = normalize(d - n * 0.5f * dot(d, n));  // bent towards -n: enters the sphere
            ASSERT_TRUE(tracer.intersect(makeRay(p, in, 1e-4f), h));
            EXPECT_NEAR(h.t, -2.f * dot(p - c, in), 1e-5f);
            ++bounced;
        }
        EXPECT_GT(bounced, 1000);
    });
}

TEST(Casters, EmptyAndSinglePrimitiveScenes) {
    onBothCasters(TestScene{}, [](const auto& tracer) {
        Hit h;
        EXPECT_FALSE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 1}), h));
        EXPECT_FALSE(tracer.occluded(makeRay({0, 0, 0}, {0, 0, 1})));
    });
    TestScene mixed = unitTriangle();
    mixed.spheres.push_back(sphereAt({0, 0, 5}, 1.f));
    onBothCasters(mixed, [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 1}, 0.5f), h));
        EXPECT_EQ(h.prim, 1u);  // spheres follow the triangles
        EXPECT_FLOAT_EQ(h.t, 4.f);
    });
}

// ---- BVH invariants ----

void checkInvariants(const SceneView& v, const Bvh& bvh, int maxLeafSize) {
    const uint32_t n = v.numPrimitives();
    ASSERT_EQ(bvh.numPrimitives(), n);
    ASSERT_LE(bvh.maxStack, kBvhStackSize);
    std::vector<int> primSeen(n, 0), slotSeen(n, 0), nodeSeen(bvh.numNodes(), 0);
    for (uint32_t i = 0; i < n; ++i) {
        const BvhPrim& p = bvh.prims[i];
        ASSERT_LT(p.id, n);
        ++primSeen[p.id];
        if (p.id < v.numTriangles) {
            ASSERT_EQ(p.isSphere, 0u);
            Vec3 v0 = v.positions[v.indices[3 * p.id]];
            EXPECT_EQ(std::memcmp(&p.p, &v0, sizeof v0), 0);
            Vec3 e1 = v.positions[v.indices[3 * p.id + 1]] - v0, e2 = v.positions[v.indices[3 * p.id + 2]] - v0;
            EXPECT_EQ(std::memcmp(&p.e1, &e1, sizeof e1), 0);
            EXPECT_EQ(std::memcmp(&p.e2, &e2, sizeof e2), 0);
        } else {
            ASSERT_EQ(p.isSphere, 1u);
            EXPECT_EQ(p.e1.x, v.spheres[p.id - v.numTriangles].radius);
        }
    }
    for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(primSeen[i], 1) << "primitive " << i;

    auto inside = [](const BvhNode& a, int ca, const BvhNode& b, int cb) {  // box (b, cb) within (a, ca)?
        return b.box[0][cb] >= a.box[0][ca] && b.box[1][cb] <= a.box[1][ca] && b.box[2][cb] >= a.box[2][ca] &&
               b.box[3][cb] <= a.box[3][ca] && b.box[4][cb] >= a.box[4][ca] && b.box[5][cb] <= a.box[5][ca];
    };
    nodeSeen[0] = 1;
    for (uint32_t i = 0; i < bvh.numNodes(); ++i) {
        const BvhNode& node = bvh.nodes[i];
        for (int c = 0; c < kBvhWidth; ++c) {
            bool empty = node.box[0][c] > node.box[1][c];
            if (empty) {
                EXPECT_EQ(node.count[c], 0u);
                continue;
            }
            if (node.count[c] > 0) {
                EXPECT_LE(node.count[c], uint32_t(maxLeafSize));
                ASSERT_LE(node.child[c] + node.count[c], n);
                for (uint32_t k = node.child[c]; k < node.child[c] + node.count[c]; ++k) {
                    ++slotSeen[k];
                    uint32_t id = bvh.prims[k].id;
                    Vec3 lo(kInfinity), hi(-kInfinity);
                    if (id >= v.numTriangles) {
                        const Sphere& sp = v.spheres[id - v.numTriangles];
                        lo = sp.center - Vec3(sp.radius), hi = sp.center + Vec3(sp.radius);
                    } else {
                        for (int j = 0; j < 3; ++j) {
                            lo = vmin(lo, v.positions[v.indices[3 * id + j]]);
                            hi = vmax(hi, v.positions[v.indices[3 * id + j]]);
                        }
                    }
                    EXPECT_TRUE(lo.x >= node.box[0][c] && hi.x <= node.box[1][c] && lo.y >= node.box[2][c] &&
                                hi.y <= node.box[3][c] && lo.z >= node.box[4][c] && hi.z <= node.box[5][c])
                        << "primitive slot " << k << " outside its leaf box";
                }
            } else {
                ASSERT_GT(node.child[c], i) << "children follow their parent";
                ASSERT_LT(node.child[c], bvh.numNodes());
                ++nodeSeen[node.child[c]];
                const BvhNode& kid = bvh.nodes[node.child[c]];
                for (int k = 0; k < kBvhWidth; ++k) {
                    if (kid.box[0][k] > kid.box[1][k]) continue;  // empty slot
                    EXPECT_TRUE(inside(node, c, kid, k)) << "node " << i;
                }
            }
        }
    }
    for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(slotSeen[i], 1) << "leaf slot " << i;
    for (uint32_t i = 0; i < bvh.numNodes(); ++i) ASSERT_EQ(nodeSeen[i], 1) << "node " << i;
}

TEST(BvhInvariants, SharedScenes) {
    for (const char* name : {"sibenik", "sponza", "bunny", "mcguire-sphere", "spheres"}) {
        SCOPED_TRACE(name);
        TestScene scene = loadCase(name);
        Bvh bvh = buildBvh(scene.view());
        checkInvariants(scene.view(), bvh, BvhBuildOptions{}.maxLeafSize);
        // The parallel build is deterministic.
        Bvh again = buildBvh(scene.view());
        ASSERT_EQ(again.numNodes(), bvh.numNodes());
        EXPECT_EQ(std::memcmp(again.nodes.data(), bvh.nodes.data(), bvh.nodes.size() * sizeof(BvhNode)), 0);
        EXPECT_EQ(std::memcmp(again.prims.data(), bvh.prims.data(), bvh.prims.size() * sizeof(BvhPrim)), 0);
    }
}

// Degenerate inputs: coincident primitives (no centroid split), a long chain
// of nested boxes (deep binary tree), single-primitive leaves.
TEST(BvhInvariants, DegenerateInputs) {
    TestScene same;
    for (int i = 0; i < 1000; ++i) same.addTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    Bvh b1 = buildBvh(same.view());
    checkInvariants(same.view(), b1, 4);

    TestScene chain;  // sizes 2^-k: a split per level, far deeper than the stack without the bound
    for (int i = 0; i < 120; ++i) {
        float s = std::ldexp(1.f, -i);
        chain.addTriangle({0, 0, s}, {s, 0, s}, {0, s, s});
    }
    for (int i = 0; i < 100; ++i) chain.spheres.push_back(sphereAt({std::ldexp(1.f, -i), 2, 0}, std::ldexp(0.25f, -i)));
    BvhBuildOptions leaf1;
    leaf1.maxLeafSize = 1;
    Bvh b2 = buildBvh(chain.view(), leaf1);
    checkInvariants(chain.view(), b2, 1 << 20);
    EXPECT_GT(b2.maxStack, kBvhStackSize / 2);  // the stack bound is what shapes this tree
    onBothCasters(chain, [](const auto& tracer) {
        Hit h;
        ASSERT_TRUE(tracer.intersect(makeRay({0.1f, 0.1f, -1.f}, {0, 0, 1}), h));
        EXPECT_EQ(h.prim, 2u);  // the smallest triangle the ray meets: size 0.25 at z = 0.25
        EXPECT_FLOAT_EQ(h.t, 1.25f);
    });

    TestScene grid;
    for (int i = 0; i < 500; ++i)
        grid.spheres.push_back(sphereAt({float(i % 10), float(i / 10 % 10), float(i / 100)}, 0.3f));
    Bvh b3 = buildBvh(grid.view(), leaf1);
    checkInvariants(grid.view(), b3, 1);
}

// ---- Degenerate geometry and extreme scales, on both casters ----

// Zero-area triangles (collinear, coincident vertices) are never hit, even by rays through their points, and
// do not hide what lies behind them.
TEST(DegenerateGeometry, ZeroAreaTrianglesAreNeverHit) {
    TestScene s = unitTriangle();                       // prim 0 at z = 0
    s.addTriangle({0, 0, 1}, {0.5f, 0, 1}, {1, 0, 1});  // prim 1: collinear along y = 0 at z = 1
    s.addTriangle({0.2f, 0.2f, 0.5f}, {0.2f, 0.2f, 0.5f}, {0.2f, 0.2f, 0.5f});     // prim 2: one point
    s.addTriangle({0.1f, 0.3f, 0.25f}, {0.6f, 0.3f, 0.25f}, {0.1f, 0.3f, 0.25f});  // prim 3: two coincident
    checkInvariants(s.view(), buildBvh(s.view()), BvhBuildOptions{}.maxLeafSize);
    onBothCasters(s, [](const auto& tracer) {
        Hit h;
        // Straight through the point triangle and the needle's segment: the unit triangle behind them is hit.
        for (Vec3 o : {Vec3(0.2f, 0.2f, 2.f), Vec3(0.3f, 0.3f, 2.f), Vec3(0.1f, 0.3f, 2.f)}) {
            ASSERT_TRUE(tracer.intersect(makeRay(o, {0, 0, -1}), h)) << o.x << " " << o.y;
            EXPECT_EQ(h.prim, 0u);
            EXPECT_FLOAT_EQ(h.t, 2.f);
        }
        // Along the collinear triangle's line, and in its plane along it: nothing there to hit but prim 0's edge.
        EXPECT_FALSE(tracer.intersect(makeRay({-1.f, 0.f, 1.f}, {1, 0, 0}), h));
        EXPECT_FALSE(tracer.occluded(makeRay({-1.f, 0.f, 1.f}, {1, 0, 0})));
        if (tracer.intersect(makeRay({0.5f, 0.f, 2.f}, {0, 0, -1}), h)) {
            EXPECT_EQ(h.prim, 0u);  // the unit triangle's edge y = 0, or nothing
        }
        std::mt19937 rng(5);
        for (int i = 0; i < 20000; ++i) {
            Vec3 o(std::uniform_real_distribution<float>(-0.5f, 1.5f)(rng),
                   std::uniform_real_distribution<float>(-0.5f, 1.5f)(rng), 3.f);
            Vec3 d = normalize(Vec3(std::uniform_real_distribution<float>(-0.3f, 0.3f)(rng),
                                    std::uniform_real_distribution<float>(-0.3f, 0.3f)(rng), -1.f));
            if (tracer.intersect(makeRay(o, d), h)) {
                ASSERT_EQ(h.prim, 0u) << i;
                ASSERT_TRUE(std::isfinite(h.t) && h.t > 0.f) << i;
            }
        }
    });
}

// A triangle at scales from 1e-6 to 1e6, at the origin and offset by 1000 times its size: every ray that
// clearly lands inside hits at the plane's distance, every one that clearly lands outside misses. "Clearly"
// and the t tolerance scale with the magnitudes involved (a few float ulps of the coordinates), not with 1.
TEST(DegenerateGeometry, HugeAndTinyScales) {
    constexpr double kUlp = 1.0 / (1 << 23);
    for (float scale : {1e-6f, 1e-3f, 1.f, 1e3f, 1e6f}) {
        for (float offsetInSizes : {0.f, 1000.f}) {
            SCOPED_TRACE("scale " + std::to_string(scale) + " offset " + std::to_string(offsetInSizes));
            const Vec3 base(offsetInSizes * scale);
            TestScene s;
            s.addTriangle(base, base + Vec3(scale, 0, 0), base + Vec3(0, scale, 0));
            s.addTriangle(base + Vec3(10 * scale, 0, 0), base + Vec3(11 * scale, 0, 0),
                          base + Vec3(10 * scale, scale, 0));  // a second one, so the BVH has a split
            const double magnitude = double(maxComponent(vabs(base))) + 3.0 * scale;
            const double slack = 64.0 * kUlp * magnitude;  // distance from an edge that rounding may blur
            onBothCasters(s, [&](const auto& tracer) {
                std::mt19937 rng(11);
                std::uniform_real_distribution<float> u(-0.2f, 1.2f), tilt(-0.5f, 0.5f);
                int inside = 0;
                for (int i = 0; i < 4000; ++i) {
                    const Vec3 o = base + Vec3(u(rng) * scale, u(rng) * scale, 2.f * scale);
                    const Vec3 d = normalize(Vec3(tilt(rng), tilt(rng), -1.f));
                    // The plane z = base.z in double, from the float ray.
                    const double t = (double(o.z) - double(base.z)) / -double(d.z);
                    const double px = double(o.x) + t * d.x - base.x, py = double(o.y) + t * d.y - base.y;
                    const double edge = std::min({px, py, (scale - px - py) / std::sqrt(2.0)});
                    Hit h;
                    const bool hit = tracer.intersect(makeRay(o, d), h) && h.prim == 0u;
                    if (edge > slack) {
                        ASSERT_TRUE(hit) << i;
                        ASSERT_NEAR(h.t, t, 16.0 * kUlp * (magnitude + t)) << i;
                        ++inside;
                    } else if (edge < -slack) {
                        ASSERT_FALSE(hit) << i;
                    }
                }
                EXPECT_GT(inside, 300);  // about 11 % of the rays land clearly inside
            });
        }
    }
}

// Rays that start exactly on a mesh's edges and vertices (as a path vertex does, with a small tmin), and rays
// through the shared edge of two triangles. Neither caster is watertight (Moeller-Trumbore on v0, e1, e2 here;
// Embree without RTC_SCENE_FLAG_ROBUST): a ray landing within a few ulps of the shared edge may pass between
// the two triangles. The test requires a hit wherever the landing point is 16 ulps or more from the edge and
// counts the leaks closer than that (docs/accel.md has the figures).
TEST(DegenerateGeometry, RaysOnEdgesAndVertices) {
    TestScene s;  // a unit square split along x + y = 1, and a floor at z = -1
    s.addTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    s.addTriangle({1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    s.addTriangle({-10, -10, -1}, {10, -10, -1}, {-10, 10, -1});
    s.addTriangle({10, -10, -1}, {10, 10, -1}, {-10, 10, -1});
    onBothCasters(s, [](const auto& tracer) {
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(0.f, 1.f), tilt(-0.7f, 0.7f);
        int throughEdge = 0, leaks = 0;
        for (int i = 0; i < 20000; ++i) {
            const float a = u(rng);
            // On the diagonal (rounded: within an ulp of it), on the outer edges, or a vertex.
            const Vec3 starts[] = {{a, 1.f - a, 0.f}, {a, 0.f, 0.f}, {1.f, a, 0.f}, {0.f, 0.f, 0.f}, {1.f, 1.f, 0.f}};
            const Vec3 o = starts[i % 5];
            const Vec3 down = normalize(Vec3(tilt(rng), tilt(rng), -1.f));
            Hit h;
            // Leaving the square downwards with a small tmin: the floor, at the plane's distance.
            ASSERT_TRUE(tracer.intersect(makeRay(o, down, 1e-4f), h)) << i;
            ASSERT_GE(h.prim, 2u) << i;
            ASSERT_NEAR(h.t, 1.0 / -double(down.z), 1e-5) << i;
            // Leaving upwards: nothing.
            ASSERT_FALSE(tracer.intersect(makeRay(o, -down, 1e-4f), h)) << i;
            // From above through the diagonal: the square, not the floor behind it.
            if (i % 5 == 0 && a > 0.01f && a < 0.99f) {
                const Vec3 from = o - 2.f * down;
                ASSERT_TRUE(tracer.intersect(makeRay(from, down), h)) << i;
                const double t = -double(from.z) / double(down.z);
                const double x = double(from.x) + t * down.x, y = double(from.y) + t * down.y;
                const double offEdge = std::fabs(x + y - 1.0) / std::sqrt(2.0);
                if (h.prim > 1u) {
                    ++leaks;
                    ASSERT_LT(offEdge, 16.0 / (1 << 23)) << "passed through the square at " << x << ", " << y;
                }
                ++throughEdge;
            }
        }
        std::printf("[ %s ] %d of %d rays through the shared edge passed between its triangles\n",
                    std::is_same_v<std::decay_t<decltype(tracer)>, BvhTracer> ? "bvh" : "embree", leaks, throughEdge);
        EXPECT_GT(throughEdge, 3500);
    });
}

TEST(RaycastBench, ReplayCountsAgree) {
    TestScene scene = sphereScene();
    SceneView v = scene.view();
    EmbreeScene embree(v);
    Bvh bvh = buildBvh(v);
    auto rays = randomRays(v, 20000, 5);
    for (bool shadow : {false, true}) {
        RaySetRate e = replayRays(embree, rays, shadow, 2, 3), b = replayRays(bvh, rays, shadow, 2, 3);
        EXPECT_EQ(e.rays, rays.size());
        EXPECT_EQ(b.rays, rays.size());
        EXPECT_NEAR(double(e.hits), double(b.hits), 2.0);
        EXPECT_GT(e.raysPerSecond, 0.0);
        EXPECT_GT(b.raysPerSecond, 0.0);
    }
}

// Pinhole rays from the centre of the scene bounds along +x/-x/+z/-z... (geometry-only
// scenes carry no camera): one ray per pixel of a 1024 x 768 image.
std::vector<Ray> cameraRays(const SceneView& v, const Vec3& forward) {
    Camera cam;
    cam.width = 1024, cam.height = 768;
    Vec3 up = fabsf(forward.y) > 0.9f ? Vec3(0.f, 0.f, 1.f) : Vec3(0.f, 1.f, 0.f);
    cam.setLookDirection((v.boundsMin + v.boundsMax) * 0.5f, forward, up, 60.f);
    return pixelCentreRays(cam);
}

// Throughput table of docs/accel.md:
//   test_accel --gtest_also_run_disabled_tests --gtest_filter='*Rates*'
// RAYLAB_RATE_THREADS / RAYLAB_RATE_REPEATS override 2 threads / 7 repeats.
TEST(AccelRates, DISABLED_Rates) {
    int threads = std::getenv("RAYLAB_RATE_THREADS") ? std::atoi(std::getenv("RAYLAB_RATE_THREADS")) : 2;
    int repeats = std::getenv("RAYLAB_RATE_REPEATS") ? std::atoi(std::getenv("RAYLAB_RATE_REPEATS")) : 7;
    std::printf("%d threads, median of %d, BVH width %d\n", threads, repeats, kBvhWidth);
    std::printf("%-8s %-16s %12s %12s %7s\n", "scene", "rays", "Embree Mr/s", "BVH Mr/s", "ratio");
    for (const char* name : {"sibenik", "sponza"}) {
        TestScene scene = loadCase(name);
        SceneView v = scene.view();
        auto t0 = std::chrono::steady_clock::now();
        EmbreeScene embree(v);
        auto t1 = std::chrono::steady_clock::now();
        Bvh bvh = buildBvh(v);
        auto t2 = std::chrono::steady_clock::now();
        std::printf("%-8s build: Embree %.1f ms, BVH %.1f ms (%u nodes, %u leaves, depth %d, SAH %.1f, %.1f MB)\n",
                    name, std::chrono::duration<double, std::milli>(t1 - t0).count(),
                    std::chrono::duration<double, std::milli>(t2 - t1).count(), bvh.numNodes(), bvh.numLeaves,
                    bvh.depth, bvh.sahCost, double(bvh.memoryBytes()) / 1e6);
        struct Set {
            const char* label;
            std::vector<Ray> rays;
            bool shadow;
        };
        std::vector<Set> sets;
        sets.push_back({"random closest", randomRays(v, 1000000, 99), false});
        sets.push_back({"random occluded", randomRays(v, 1000000, 99), true});
        sets.push_back({"camera closest", cameraRays(v, Vec3(1.f, 0.f, 0.f)), false});
        for (const Set& set : sets) {
            // Alternating single repeats, so that both casters see the same machine load.
            std::vector<double> e, b, ratio;
            for (int k = 0; k < repeats; ++k) {
                RaySetRate re = replayRays(embree, set.rays, set.shadow, threads, 1);
                RaySetRate rb = replayRays(bvh, set.rays, set.shadow, threads, 1);
                EXPECT_NEAR(double(re.hits), double(rb.hits), 1e-5 * double(set.rays.size()) + 2.0);
                e.push_back(re.raysPerSecond / 1e6), b.push_back(rb.raysPerSecond / 1e6);
                ratio.push_back(re.raysPerSecond / rb.raysPerSecond);
            }
            auto median = [](std::vector<double> x) {
                std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
                return x[x.size() / 2];
            };
            std::printf("%-8s %-16s %12.2f %12.2f %7.2f\n", name, set.label, median(e), median(b), median(ratio));
        }
    }
}

}  // namespace
}  // namespace rl
