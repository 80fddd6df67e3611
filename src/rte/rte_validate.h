// Ray-by-ray validation of the simulated unit (issue 5 item 4): every recorded
// ray is cast again by Embree, in parallel after the run, so the simulator loop
// stays fast. A result matches when both miss, or both hit the same primitive
// at t within a relative 1e-4 plus 16 float steps of the coordinates' magnitude (origin and hit point, so
// that scenes far from the origin validate), the steps over |cos| of the angle between ray and normal where
// that is more (at least 1e-3: grazing hits, whose t moves most when the casters see the plane a few steps
// apart, as the two-level image's object-space intersection does). A different primitive at the same t counts as a
// tie when the ray really hits both triangles at that t (raylab's triangle test
// on the scene's vertices): a shared edge or a coplanar overlap, where either
// answer is a closest hit. Where the nearer of the two hits lies within 1e-5
// (barycentric), or in distance within the t tolerance's float steps of the
// coordinates (small triangles far out, two-level instances), of its triangle's edge, Embree's triangle test and
// raylab's intersectTriangle (the unit's arithmetic) may round to different sides: such a ray is counted as edge
// rounding, provided the unit's result is exactly the reference traversal's (rteIntersect, the same triangle test).
// Everything else is a mismatch, except where the nearer hit lies within the same tolerance of tmin or tmax and the
// other caster reports a farther hit or none (Embree's tnear is exclusive, the unit's tmin inclusive): interval
// rounding, with the same proviso. Independently, every unit result must equal rteIntersect's bit for bit, or be a tie
// with it (verified as above): reference mismatches check the simulator exactly, up to the order in which it met two
// equally close triangles.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "accel/ray.h"
#include "core/image.h"
#include "scene/scene_view.h"

namespace rl {

struct EmbreeTracer;
struct RteAccel;

struct RteValidation {
    uint64_t rays = 0, hits = 0, ties = 0, edgeRounding = 0, mismatches = 0;
    uint64_t intervalRounding = 0;  // the nearer hit at tmin or tmax (within the tolerance), the other past it
    uint64_t referenceMismatches = 0, referenceTies = 0;
    std::vector<std::string> examples;  // the first mismatches, described
};

constexpr float kRteValidationRelT = 1e-4f, kRteEdgeRounding = 1e-5f;
// Float steps of the origin's and hit point's coordinates two casters may differ by in t (Moeller-Trumbore's
// error is a few steps of the magnitudes it subtracts; 16 leaves room, as tests/accel's scale test does).
constexpr float kRteValidationUlps = 16.f;

// Whether two casters' t for `r` hitting triangle `prim` of `scene` agree within the validation's tolerance:
// relative kRteValidationRelT of t plus kRteValidationUlps float steps of the origin's and hit point's
// coordinates over |cos| of the ray-normal angle (at least 1e-3).
bool rteSameHitT(const SceneView& scene, const Ray& r, uint32_t prim, float a, float b);

// `accel`: the image the unit ran on (for the reference traversal).
RteValidation validateRteRays(const SceneView& scene, const EmbreeTracer& embree, const RteAccel& accel,
                              const std::vector<Ray>& rays, const std::vector<Hit>& hits);
// Pixels whose RGB differs: in any bit (relTolerance 0), or in a channel by more than
// relTolerance x the larger magnitude. Sizes must match (throws ImageError otherwise).
uint64_t countDifferingPixels(const Image& a, const Image& b, float relTolerance = 0.f);

}  // namespace rl
