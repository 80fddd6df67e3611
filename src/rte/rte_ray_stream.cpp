#include "rte/rte_ray_stream.h"

#include <cmath>
#include <random>

#include "accel/embree_tracer.h"

namespace rl {

std::vector<Ray> rteAoRayStream(const SceneView& v, const Camera& cam, uint32_t seed) {
    EmbreeScene es(v);
    EmbreeTracer et = es.tracer();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.f, 1.f);
    const float diag = length(v.boundsMax - v.boundsMin);
    std::vector<Ray> rays;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            Ray r;
            r.origin = cam.position, r.dir = cam.directionThrough(float(x) + 0.5f, float(y) + 0.5f);
            rays.push_back(r);
            Hit h;
            if (!et.intersect(r, h)) continue;
            Vec3 n = normalize(h.ng);
            if (dot(n, r.dir) > 0.f) n = -n;
            const Vec3 p = r.origin + r.dir * h.t + n * (1e-4f * diag);
            const Vec3 t = normalize(fabsf(n.x) > 0.5f ? cross(n, Vec3(0, 1, 0)) : cross(n, Vec3(1, 0, 0)));
            const Vec3 b = cross(n, t);
            for (int k = 0; k < 16; ++k) {
                float phi = kTwoPi * u01(rng), s = sqrtf(u01(rng));
                Ray q;
                q.origin = p, q.dir = t * (s * cosf(phi)) + b * (s * sinf(phi)) + n * safeSqrt(1.f - s * s);
                q.tmax = 0.1f * diag;
                rays.push_back(q);
            }
        }
    return rays;
}

}  // namespace rl
