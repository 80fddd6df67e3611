// The filters' tables: the normalized cdf of |f1| on [0, radius] and the integral of f1 (for the weights).
#include "core/filter.h"

#include <stdexcept>
#include <string>

namespace rl {

PixelFilter makePixelFilter(FilterType type, float radius, float sigma, float b, float c) {
    PixelFilter f;
    f.type = type;
    if (radius == 0.f) {
        const float defaults[] = {0.5f, 1.f, 3.f * sigma, 2.f};
        radius = defaults[uint32_t(type)];
    }
    if (!(radius > 0.f && radius <= kMaxFilterRadius))
        throw std::invalid_argument("filter radius " + std::to_string(radius) + " must be in (0, " +
                                    std::to_string(kMaxFilterRadius) + "] pixels");
    if (type == FilterType::Gaussian && !(sigma > 0.f && std::isfinite(sigma)))
        throw std::invalid_argument("Gaussian filter: the standard deviation must be > 0");
    if (type == FilterType::Mitchell && !(std::isfinite(b) && std::isfinite(c)))
        throw std::invalid_argument("Mitchell filter: B and C must be finite");
    f.radius = radius, f.sigma = sigma, f.b = b, f.c = c;
    if (type == FilterType::Box || type == FilterType::Tent) {
        f.integral = type == FilterType::Box ? 2.f * radius : radius;
        return f;
    }
    // Midpoint sums in double: the integral is exact to ~1e-9 relative for these smooth (piecewise) functions,
    // far below any image's noise.
    constexpr int kSub = 256;
    const double width = double(radius) / PixelFilter::kBins, step = width / kSub;
    double signedSum = 0.0, absRunning = 0.0;
    double mass[PixelFilter::kBins];
    for (int k = 0; k < PixelFilter::kBins; ++k) {
        double m = 0.0;
        for (int j = 0; j < kSub; ++j) {
            const double v = f.eval1(float(k * width + (j + 0.5) * step));
            signedSum += v * step;
            m += std::fabs(v) * step;
        }
        mass[k] = m;
        absRunning += m;
    }
    if (!(signedSum > 0.0)) throw std::invalid_argument("the filter integrates to <= 0 (check B and C)");
    f.integral = float(2.0 * signedSum);
    double run = 0.0;
    f.cdf[0] = 0.f;
    for (int k = 0; k < PixelFilter::kBins; ++k) {
        run += mass[k];
        f.cdf[k + 1] = float(run / absRunning);
    }
    f.cdf[PixelFilter::kBins] = 1.f;
    return f;
}

}  // namespace rl
