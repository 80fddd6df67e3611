// Pixel reconstruction filters: box, tent, Gaussian and Mitchell-Netravali, separable, f(x, y) = f1(x) f1(y)
// with x, y the film offset from a pixel's centre in pixels. Pixel p estimates
//   I_p = integral f(x - c_p) L(x) dx / integral f
// in two ways that reconstruct the same image: camera paths sample x by filter importance sampling (pbrt-v4's
// approach: x from a density proportional to |f1|, tabulated where it has no closed-form inverse, each sample
// weighted by f / (pdf * integral f), exactly 1 for box and tent), and light-tracing samples (camera
// connections, t = 1) splat at their projection x into every pixel within the radius with f(x - c_p) /
// integral f. The unit box (radius 0.5) is the thesis's and SmallVCM's pixel: one jittered sample per pixel,
// each splat into the one pixel it falls in, bit for bit as before filters existed. Host and device.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/common.h"

namespace rl {

enum class FilterType : uint32_t { Box, Tent, Gaussian, Mitchell };

struct PixelFilter {
    static constexpr int kBins = 64;  // the tabulated |f1| on [0, radius] (Gaussian, Mitchell)
    FilterType type = FilterType::Box;
    float radius = 0.5f;                 // support [-radius, radius] in pixels
    float sigma = 0.5f;                  // Gaussian standard deviation in pixels
    float b = 1.f / 3.f, c = 1.f / 3.f;  // Mitchell-Netravali's B and C
    float integral = 1.f;                // integral of f1 over its support (the 2-D filter's is its square)
    float cdf[kBins + 1] = {};           // normalized running sums of the bins' mean |f1|

    RL_HD bool isUnitBox() const { return type == FilterType::Box && radius == 0.5f; }
    // How far outside the image a film point still reaches a pixel.
    RL_HD float margin() const { return radius > 0.5f ? radius - 0.5f : 0.f; }

    RL_HD float eval1(float x) const {
        x = fabsf(x);
        if (!(x < radius)) return 0.f;
        switch (type) {
            case FilterType::Box:
                return 1.f;
            case FilterType::Tent:
                return 1.f - x / radius;
            case FilterType::Gaussian:  // truncated and shifted to reach 0 at the radius, as pbrt-v4 and Mitsuba 3
                return fmaxf(0.f,
                             expf(-x * x / (2.f * sigma * sigma)) - expf(-radius * radius / (2.f * sigma * sigma)));
            case FilterType::Mitchell: {  // Mitchell and Netravali 1988, on [0, 2) scaled to the radius
                const float t = 2.f * x / radius, t2 = t * t, t3 = t2 * t;
                if (t < 1.f)
                    return ((12.f - 9.f * b - 6.f * c) * t3 + (-18.f + 12.f * b + 6.f * c) * t2 + (6.f - 2.f * b)) /
                           6.f;
                return ((-b - 6.f * c) * t3 + (6.f * b + 30.f * c) * t2 + (-12.f * b - 48.f * c) * t +
                        (8.f * b + 24.f * c)) /
                       6.f;
            }
        }
        return 0.f;
    }

    // A film offset from the pixel centre for u in [0, 1), and its weight f1 / (pdf * integral).
    RL_HD float sample1(float u, float& weight) const {
        weight = 1.f;
        if (type == FilterType::Box) return (2.f * u - 1.f) * radius;
        if (type == FilterType::Tent)  // inverse of the triangle's cdf, each half separately
            return u < 0.5f ? radius * (sqrtf(2.f * u) - 1.f) : radius * (1.f - sqrtf(fmaxf(0.f, 2.f - 2.f * u)));
        const float sign = u < 0.5f ? -1.f : 1.f;
        float v = u < 0.5f ? 2.f * u : 2.f * u - 1.f;  // [0, 1) on one half
        int lo = 0, hi = kBins;                        // the bin k with cdf[k] <= v < cdf[k + 1]
        while (hi - lo > 1) {
            const int mid = (lo + hi) / 2;
            if (cdf[mid] <= v)
                lo = mid;
            else
                hi = mid;
        }
        const float mass = cdf[lo + 1] - cdf[lo];
        const float within = mass > 0.f ? fminf((v - cdf[lo]) / mass, 0.99999994f) : 0.5f;
        const float binWidth = radius / float(kBins);
        const float x = (float(lo) + within) * binWidth;
        const float pdf = 0.5f * mass / binWidth;  // both halves: each holds half the samples
        weight = pdf > 0.f ? eval1(x) / (pdf * integral) : 0.f;
        return sign * x;
    }

    // The splat weight of film point x (pixels) for the pixel whose centre is c.
    RL_HD float splatWeight1(float x, float c) const { return eval1(x - c) / integral; }
};

// The filter of these parameters with its tables; radius 0 gives the type's default (box 0.5, tent 1,
// Gaussian 3 sigma, Mitchell 2). Host only; throws std::invalid_argument for a radius or sigma out of range.
PixelFilter makePixelFilter(FilterType type, float radius = 0.f, float sigma = 0.5f, float b = 1.f / 3.f,
                            float c = 1.f / 3.f);
// The largest radius raylab accepts (a splat covers at most (2 * 8 + 1)^2 pixels).
constexpr float kMaxFilterRadius = 8.f;

}  // namespace rl
