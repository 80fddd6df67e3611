// Statistics shared by the estimator tests: per-pixel means with the variance
// of the mean (from the spread of the samples), block z-tests between two
// estimates, and Šidák-corrected normal thresholds. Tolerances come from
// these variances, never from hand-picked constants.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/log.h"
#include "core/parallel.h"
#include "render/integrator.h"
#include "render/integrators/path_tracer.h"
#include "scene/scene_loader.h"

namespace rl {

// A scene loaded quietly with a size x size image: the small renders of the estimator tests.
inline Scene smallScene(const std::string& spec, int size = 32) {
    warningsQuiet() = true;
    Scene s = loadScene(spec);
    s.camera.width = s.camera.height = size;
    return s;
}

struct MeanAndError {
    double mean = 0.0, standardError = 0.0;
};

// Mean of one channel over the pixels of an image whose pixels are i.i.d.
// estimates of one value; the standard error from their spread.
inline MeanAndError pixelMeanAndError(const Image& img, int channel) {
    size_t n = size_t(img.width) * img.height;
    double s = 0.0, s2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double v = img.rgb[i * 3 + channel];
        s += v;
        s2 += v * v;
    }
    double mean = s / n, var = (s2 / n - mean * mean) * n / (n - 1.0);
    return {mean, std::sqrt(std::max(var, 0.0) / n)};
}

// Per pixel and channel: the mean of `iterations` independent samples and the
// variance of that mean (sample variance / iterations).
struct PixelEstimate {
    int width = 0, height = 0;
    uint32_t iterations = 0;
    std::vector<double> mean, varianceOfMean;
};

template <class Kernel>
PixelEstimate estimatePixels(int width, int height, uint32_t firstIteration, uint32_t iterations,
                             const Kernel& kernel) {
    PixelEstimate e;
    e.width = width;
    e.height = height;
    e.iterations = iterations;
    std::vector<double> s(size_t(width) * height * 3, 0.0), s2(s.size(), 0.0);
    for (uint32_t it = firstIteration; it < firstIteration + iterations; ++it) {
        parallelFor(int64_t(width) * height, [&](int64_t i) {
            Vec3 v = kernel(uint32_t(i % width), uint32_t(i / width), it);
            for (int c = 0; c < 3; ++c) {
                s[size_t(i) * 3 + c] += v[c];
                s2[size_t(i) * 3 + c] += double(v[c]) * v[c];
            }
        });
    }
    e.mean.resize(s.size());
    e.varianceOfMean.resize(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
        double m = s[i] / iterations;
        double var = iterations > 1 ? (s2[i] / iterations - m * m) * iterations / (iterations - 1.0) : 0.0;
        e.mean[i] = m;
        e.varianceOfMean[i] = std::max(var, 0.0) / iterations;
    }
    return e;
}

// Accumulates whole frames (one sample per pixel and channel each, as the
// bidirectional renderers produce them) into a PixelEstimate.
class PixelMoments {
 public:
    PixelMoments(int width, int height)
        : width_(width), height_(height), sum_(size_t(width) * height * 3, 0.0), sum2_(sum_.size(), 0.0) {}
    template <class T>
    void add(const std::vector<T>& frame) {
        for (size_t i = 0; i < sum_.size(); ++i) {
            sum_[i] += frame[i];
            sum2_[i] += double(frame[i]) * frame[i];
        }
        ++count_;
    }
    PixelEstimate estimate() const {
        PixelEstimate e;
        e.width = width_;
        e.height = height_;
        e.iterations = count_;
        e.mean.resize(sum_.size());
        e.varianceOfMean.resize(sum_.size());
        for (size_t i = 0; i < sum_.size(); ++i) {
            double m = sum_[i] / count_;
            e.mean[i] = m;
            e.varianceOfMean[i] = count_ > 1 ? std::max(0.0, (sum2_[i] / count_ - m * m) / (count_ - 1.0)) : 0.0;
        }
        return e;
    }

 private:
    int width_, height_;
    uint32_t count_ = 0;
    std::vector<double> sum_, sum2_;
};

// Per-pixel noise variance of a converged image, estimated from the residual
// to the mean of the 4 neighbours (for i.i.d. noise E[r^2] = 1.25 sigma^2).
// Image structure inflates it, which only widens the tolerance.
inline std::vector<double> residualNoiseVariance(const Image& img) {
    std::vector<double> var(img.rgb.size(), 0.0);
    for (int y = 1; y + 1 < img.height; ++y)
        for (int x = 1; x + 1 < img.width; ++x)
            for (int c = 0; c < 3; ++c) {
                double nb = 0.25 * (img.pixel(x - 1, y)[c] + img.pixel(x + 1, y)[c] + img.pixel(x, y - 1)[c] +
                                    img.pixel(x, y + 1)[c]);
                double r = img.pixel(x, y)[c] - nb;
                var[(size_t(y) * img.width + x) * 3 + c] = r * r / 1.25;
            }
    return var;
}

// Two-sided normal quantile z with P(|Z| > z) = p (bisection on erfc).
inline double normalTwoSidedQuantile(double p) {
    double lo = 0.0, hi = 40.0;
    for (int i = 0; i < 200; ++i) {
        double mid = 0.5 * (lo + hi);
        if (std::erfc(mid / std::sqrt(2.0)) > p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

// Threshold on max |z| over n independent z-scores at family-wise significance alpha (Šidák).
inline double sidakThreshold(double alpha, int n) {
    return normalTwoSidedQuantile(1.0 - std::pow(1.0 - alpha, 1.0 / n));
}

struct BlockTestResult {
    int blocks = 0;
    double maxAbsZ = 0.0;
    std::string worst;  // description of the block with the largest |z|
};

// Block means of estimate a against estimate b (each with per-pixel variance
// of the mean; b's may be null for an exact reference), z-scores per block and
// channel. Blocks with zero variance in both are skipped.
inline BlockTestResult blockZTest(const std::vector<double>& meanA, const std::vector<double>& varA,
                                  const std::vector<double>& meanB, const std::vector<double>* varB, int width,
                                  int height, int blockSize) {
    BlockTestResult r;
    for (int by = 0; by + blockSize <= height; by += blockSize)
        for (int bx = 0; bx + blockSize <= width; bx += blockSize)
            for (int c = 0; c < 3; ++c) {
                double ma = 0, va = 0, mb = 0, vb = 0;
                for (int y = by; y < by + blockSize; ++y)
                    for (int x = bx; x < bx + blockSize; ++x) {
                        size_t i = (size_t(y) * width + x) * 3 + c;
                        ma += meanA[i];
                        va += varA[i];
                        mb += meanB[i];
                        if (varB) vb += (*varB)[i];
                    }
                double n = double(blockSize) * blockSize;
                double se = std::sqrt(va + vb) / n;
                if (!(se > 0)) continue;
                ++r.blocks;
                double z = (ma - mb) / n / se;
                if (std::fabs(z) > r.maxAbsZ) {
                    r.maxAbsZ = std::fabs(z);
                    r.worst = "block (" + std::to_string(bx) + "," + std::to_string(by) + ") channel " +
                              std::to_string(c) + ": " + std::to_string(ma / n) + " vs " + std::to_string(mb / n) +
                              " (standard error " + std::to_string(se) + ")";
                }
            }
    return r;
}

// Single iterations of an integrator of the catalog, each into a film of its own, as the estimator tests
// sample them (iteration-based integrators only: a PT mapping's frames continue the film's path count).
class IterationRenderer {
 public:
    IterationRenderer(const Scene& scene, const RenderSettings& st)
        : width_(scene.camera.width), height_(scene.camera.height), integrator_(prepared(scene, st)) {}
    int width() const { return width_; }
    int height() const { return height_; }
    // Iteration `it` alone (width * height * 3); its per-iteration figures when the integrator reports them.
    BidirIterationStats iterate(uint32_t it, std::vector<float>& frame) {
        Film film(width_, height_);
        const size_t before = stats_.bidir.size();
        integrator_->iterate(it, film, stats_);
        integrator_->syncFilm(film);
        ++stats_.iterations;
        frame.assign(film.sum.begin(), film.sum.end());  // a float added to 0.0 is exact
        return stats_.bidir.size() > before ? stats_.bidir.back() : BidirIterationStats{};
    }
    MappingStats mappingStats() const {
        RenderStats s = stats_;
        integrator_->finish(s);
        return s.mapping;
    }

 private:
    static std::unique_ptr<Integrator> prepared(const Scene& scene, RenderSettings st) {
        if (!st.iterations && !(st.timeLimit > 0)) st.iterations = 1;  // the caller decides how many
        validateSettings(st);
        return makeIntegrator(scene, st);
    }
    int width_, height_;
    std::unique_ptr<Integrator> integrator_;
    RenderStats stats_;
};

// Per-pixel mean and variance of the mean over iterations 0 .. iterations-1 of an integrator, each alone.
inline PixelEstimate iterationEstimate(const Scene& scene, const RenderSettings& st, uint32_t iterations) {
    IterationRenderer r(scene, st);
    PixelMoments moments(r.width(), r.height());
    std::vector<float> frame;
    for (uint32_t it = 0; it < iterations; ++it) {
        r.iterate(it, frame);
        moments.add(frame);
    }
    return moments.estimate();
}

}  // namespace rl
