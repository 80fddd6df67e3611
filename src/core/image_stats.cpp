// Image comparisons of core/image_stats.h.
#include "core/image_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rl {

namespace {

void checkSameSize(const Image& a, const Image& b, const char* what) {
    if (a.width != b.width || a.height != b.height)
        throw ImageError(std::string(what) + ": images of different sizes (" + std::to_string(a.width) + "x" +
                         std::to_string(a.height) + " and " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                         ")");
}

// Continued fraction of the regularized incomplete beta function I_x(a, b) (modified Lentz), valid for
// x < (a + 1) / (a + b + 2); the caller uses the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) otherwise.
double betaContinuedFraction(double a, double b, double x) {
    const double tiny = 1e-300;
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    d = 1.0 / (std::fabs(d) < tiny ? tiny : d);
    double h = d;
    for (int m = 1; m <= 500; ++m) {
        const double m2 = 2.0 * m;
        double num = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
        d = 1.0 + num * d;
        c = 1.0 + num / c;
        d = 1.0 / (std::fabs(d) < tiny ? tiny : d);
        c = std::fabs(c) < tiny ? tiny : c;
        h *= d * c;
        num = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
        d = 1.0 + num * d;
        c = 1.0 + num / c;
        d = 1.0 / (std::fabs(d) < tiny ? tiny : d);
        c = std::fabs(c) < tiny ? tiny : c;
        const double delta = d * c;
        h *= delta;
        if (std::fabs(delta - 1.0) < 1e-15) break;
    }
    return h;
}

double regularizedBeta(double a, double b, double x) {
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    const double logFront = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
    if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(logFront) * betaContinuedFraction(a, b, x) / a;
    return 1.0 - std::exp(logFront) * betaContinuedFraction(b, a, 1.0 - x) / b;
}

struct Moments {
    double mean = 0.0, varianceOfMean = 0.0;
    int n = 0;
};

// Mean of the samples and the variance of that mean (sample variance / n).
Moments moments(const std::vector<double>& v) {
    Moments m;
    m.n = int(v.size());
    for (double x : v) m.mean += x;
    m.mean /= m.n;
    double ss = 0.0;
    for (double x : v) ss += (x - m.mean) * (x - m.mean);
    m.varianceOfMean = m.n > 1 ? ss / (m.n - 1.0) / m.n : 0.0;
    return m;
}

}  // namespace

double studentTwoSidedP(double t, double nu) {
    if (!(nu > 0.0)) throw std::invalid_argument("studentTwoSidedP: degrees of freedom must be positive");
    if (!std::isfinite(t)) return 0.0;
    // P(|T| > t) = I_{nu / (nu + t^2)}(nu / 2, 1 / 2).
    return regularizedBeta(0.5 * nu, 0.5, nu / (nu + t * t));
}

uint64_t countDifferingBeyondRounding(const Image& a, const Image& b) {
    checkSameSize(a, b, "compare");
    const size_t n = size_t(a.width) * size_t(a.height);
    uint64_t differing = 0;
    for (size_t i = 0; i < n; ++i) {
        bool d = false;
        for (int c = 0; c < 3; ++c) {
            const float x = a.rgb[3 * i + c], y = b.rgb[3 * i + c];
            if (!std::isfinite(x) || !std::isfinite(y) ||
                std::fabs(x - y) > 1e-3f * std::max(std::fabs(x), std::fabs(y)) + 1e-6f)
                d = true;
        }
        differing += d ? 1 : 0;
    }
    return differing;
}

SamePathsComparison compareSamePaths(const Image& a, const Image& b, double pathsPerPixel) {
    if (!(pathsPerPixel >= 1.0)) throw std::invalid_argument("compare: paths per pixel must be at least 1");
    SamePathsComparison r;
    r.pixels = uint64_t(a.width) * uint64_t(a.height);
    r.differing = countDifferingBeyondRounding(a, b);
    r.differingFraction = r.pixels ? double(r.differing) / double(r.pixels) : 0.0;
    r.divergenceRate = -std::expm1(std::log1p(-std::min(r.differingFraction, 1.0)) / pathsPerPixel);
    r.rmse = diffImages(a, b).rmse;
    return r;
}

SeedComparison compareSeeds(const std::vector<Image>& a, const std::vector<Image>& b, int blockSize, double alpha,
                            double scaleB) {
    if (a.size() < 2 || b.size() < 2)
        throw std::invalid_argument("compare: the seed test needs at least 2 images of each estimator");
    if (blockSize < 1) throw std::invalid_argument("compare: --block must be at least 1");
    if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("compare: --alpha must lie in (0, 1)");
    for (const Image& img : a) checkSameSize(a[0], img, "compare");
    for (const Image& img : b) checkSameSize(a[0], img, "compare");
    const int w = a[0].width, h = a[0].height;
    SeedComparison r;
    r.minP = 1.0;
    struct Test {
        double t, p;
        std::string what;
    };
    std::vector<Test> tests;
    // The per-seed mean of channel c over pixels [x0, x1) x [y0, y1) of every image of `set`.
    auto regionMeans = [&](const std::vector<Image>& set, int x0, int y0, int x1, int y1, int c, double scale) {
        std::vector<double> means;
        for (const Image& img : set) {
            double s = 0.0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const float v = img.rgb[(size_t(y) * w + x) * 3 + c];
                    if (std::isfinite(v)) s += v;
                }
            means.push_back(scale * s / (double(x1 - x0) * (y1 - y0)));
        }
        return means;
    };
    auto test = [&](int x0, int y0, int x1, int y1, int c, const std::string& what) {
        const Moments ma = moments(regionMeans(a, x0, y0, x1, y1, c, 1.0));
        const Moments mb = moments(regionMeans(b, x0, y0, x1, y1, c, scaleB));
        const double v = ma.varianceOfMean + mb.varianceOfMean;
        if (!(v > 0.0)) {
            if (ma.mean != mb.mean) tests.push_back({std::numeric_limits<double>::infinity(), 0.0, what});
            return;
        }
        const double t = (ma.mean - mb.mean) / std::sqrt(v);
        // Welch-Satterthwaite degrees of freedom.
        const double nu = v * v /
                          (ma.varianceOfMean * ma.varianceOfMean / (ma.n - 1.0) +
                           mb.varianceOfMean * mb.varianceOfMean / (mb.n - 1.0));
        tests.push_back({t, studentTwoSidedP(t, std::max(nu, 1.0)), what});
    };
    for (int c = 0; c < 3; ++c) test(0, 0, w, h, c, "whole image, channel " + std::to_string(c));
    for (int by = 0; by + blockSize <= h; by += blockSize)
        for (int bx = 0; bx + blockSize <= w; bx += blockSize)
            for (int c = 0; c < 3; ++c)
                test(bx, by, bx + blockSize, by + blockSize, c,
                     "block (" + std::to_string(bx) + "," + std::to_string(by) + ") channel " + std::to_string(c));
    r.tests = int(tests.size());
    r.threshold = r.tests ? -std::expm1(std::log1p(-alpha) / r.tests) : alpha;
    for (const Test& t : tests)
        if (t.p < r.minP || r.worst.empty()) {
            r.minP = t.p;
            r.worstT = t.t;
            r.worst = t.what;
        }
    for (int c = 0; c < 3; ++c) {
        for (double m : regionMeans(a, 0, 0, w, h, c, 1.0)) r.meanA += m / (3.0 * a.size());
        for (double m : regionMeans(b, 0, 0, w, h, c, scaleB)) r.meanB += m / (3.0 * b.size());
    }
    r.pass = !(r.minP < r.threshold);
    return r;
}

}  // namespace rl
