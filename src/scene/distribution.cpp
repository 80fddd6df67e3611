// Sampling tables of lat-long environment maps: a 2D piecewise-constant
// distribution (pbrt-v3 section 13.6.7) over the texels, marginal over rows and
// conditional per row, appended to a flat float pool that the GPU can read.
//
// Layout of one map's tables, starting at the returned offset `o` (W x H texels):
//   pool[o + 0]                    W (as a float, exact below 2^24)
//   pool[o + 1]                    H
//   pool[o + 2 ... + H)            marginal pmf of the rows          m[y],   sum_y m[y] = 1
//   pool[o + 2 + H ... + H + 1)    marginal CDF                      M[0] = 0, M[y+1] = M[y] + m[y], M[H] = 1
//   pool[o + 3 + 2H + y (2W + 1)]  row y: conditional pmf c_y[x] (W floats), then its CDF (W + 1 floats)
// total 3 + 2H + H (2W + 1) floats. The weight of texel (x, y) is
//   w(x, y) = luminance(L(x, y)) * sin(theta_y),  theta_y = pi (y + 1/2) / H,
// floored at a tiny fraction of the mean weight when the texel has any radiance, so
// that every visible texel can be sampled. The density over the unit square is
//   p(u, v) = W H m[y] c_y[x]   and in solid angle   p(w) = p(u, v) / (2 pi^2 sin(theta)),
// evaluated (and sampled) by render/shading/lights.h. Probabilities are accumulated in
// double and the CDFs end exactly at 1. A map without any radiance gets uniform
// (sin(theta)-weighted) tables.
#include "scene/distribution.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rl {

namespace {

// Appends the pmf and CDF of `weights` (n entries, non-negative, not all zero).
void appendPmfAndCdf(const double* weights, size_t n, std::vector<float>& pool) {
    double total = 0.0;
    for (size_t i = 0; i < n; ++i) total += weights[i];
    for (size_t i = 0; i < n; ++i) pool.push_back(float(weights[i] / total));
    double running = 0.0;
    pool.push_back(0.f);
    for (size_t i = 0; i + 1 < n; ++i) {
        running += weights[i];
        pool.push_back(float(minf(float(running / total), 1.f)));
    }
    pool.push_back(1.f);
}

}  // namespace

uint32_t appendEnvMapDistribution(const Texture& texture, std::vector<float>& pool) {
    const size_t w = texture.width, h = texture.height;
    if (w == 0 || h == 0 || texture.rgb.size() != w * h * 3)
        throw SceneError("environment map '" + texture.name + "': empty texture or wrong texel count");
    if (w >= (1u << 24) || h >= (1u << 24))
        throw SceneError("environment map '" + texture.name + "': too large for its sampling tables");
    const size_t total = pool.size() + 3 + 2 * h + h * (2 * w + 1);
    if (total > size_t(0xffffffffu)) throw SceneError("environment map '" + texture.name + "': distribution pool full");

    // Texel weights luminance * sin(theta of the row centre); non-finite or negative luminance counts as zero.
    std::vector<double> weight(w * h);
    std::vector<unsigned char> lit(w * h, 0);
    double sum = 0.0;
    for (size_t y = 0; y < h; ++y) {
        double sinTheta = std::sin(M_PI * (double(y) + 0.5) / double(h));
        for (size_t x = 0; x < w; ++x) {
            const float* t = &texture.rgb[(y * w + x) * 3];
            Vec3 c(t[0], t[1], t[2]);
            double lum = isFiniteVec(c) ? double(luminance(c)) : 0.0;
            lit[y * w + x] = isFiniteVec(c) && maxComponent(c) > 0.f;
            weight[y * w + x] = lum > 0.0 ? lum * sinTheta : 0.0;
            sum += weight[y * w + x];
        }
    }
    if (sum > 0.0) {
        // Floor: 1e-6 of the mean weight, well above float underflow of the pmf entries.
        const double floorWeight = 1e-6 * sum / double(w * h);
        for (size_t i = 0; i < w * h; ++i)
            if (lit[i] && weight[i] < floorWeight) weight[i] = floorWeight;
    } else {
        for (size_t y = 0; y < h; ++y)
            for (size_t x = 0; x < w; ++x) weight[y * w + x] = std::sin(M_PI * (double(y) + 0.5) / double(h));
    }

    const uint32_t offset = uint32_t(pool.size());
    pool.reserve(total);
    pool.push_back(float(w));
    pool.push_back(float(h));
    std::vector<double> rowWeight(h, 0.0);
    for (size_t y = 0; y < h; ++y)
        for (size_t x = 0; x < w; ++x) rowWeight[y] += weight[y * w + x];
    appendPmfAndCdf(rowWeight.data(), h, pool);
    for (size_t y = 0; y < h; ++y) {
        if (rowWeight[y] > 0.0) {
            appendPmfAndCdf(&weight[y * w], w, pool);
        } else {
            // A row that is never chosen: keep a valid (uniform) conditional so lookups stay finite.
            std::vector<double> uniform(w, 1.0);
            appendPmfAndCdf(uniform.data(), w, pool);
        }
    }
    return offset;
}

namespace {

// Mean luminance of a lat-long map over the sphere (rows weighted by sin(theta), the solid angle).
double meanEnvLuminance(const Texture& t) {
    double sum = 0.0, weight = 0.0;
    for (size_t y = 0; y < t.height; ++y) {
        const double sinTheta = std::sin(M_PI * (double(y) + 0.5) / double(t.height));
        for (size_t x = 0; x < t.width; ++x) {
            const float* c = &t.rgb[(y * t.width + x) * 3];
            sum += sinTheta * luminance(Vec3(c[0], c[1], c[2]));
        }
        weight += sinTheta * double(t.width);
    }
    return weight > 0.0 ? sum / weight : 0.0;
}

}  // namespace

double lightPower(const Light& l, const std::vector<Texture>& textures, float sceneRadius) {
    const double y = std::max(0.0, double(luminance(l.radiance)));
    const double diskArea = M_PI * double(sceneRadius) * sceneRadius;
    switch (l.type) {
        case LightType::Triangle:  // Lambertian emitter: pi L A
            return M_PI * y * l.area;
        case LightType::Sphere:
            return M_PI * y * 4.0 * M_PI * double(l.radius) * l.radius;
        case LightType::Point:  // intensity over the sphere
            return 4.0 * M_PI * y;
        case LightType::Spot: {  // full intensity inside the falloff start, half (on average) in the ramp
            const double full = 1.0 - l.cosFalloffStart, ramp = double(l.cosFalloffStart) - l.cosCutoff;
            return 2.0 * M_PI * y * (full + 0.5 * std::max(0.0, ramp));
        }
        case LightType::Directional:  // irradiance through the scene's disk
            return y * diskArea;
        case LightType::Constant:  // radiance from every direction through the disk
            return 4.0 * M_PI * diskArea * y;
        case LightType::EnvMap: {
            const bool ok = l.envTexture >= 0 && size_t(l.envTexture) < textures.size();
            return ok ? 4.0 * M_PI * diskArea * y * meanEnvLuminance(textures[size_t(l.envTexture)]) : 0.0;
        }
    }
    return 0.0;
}

void assignPowerSelection(std::vector<Light>& lights, const std::vector<Texture>& textures, float sceneRadius) {
    std::vector<double> power(lights.size());
    double total = 0.0;
    for (size_t i = 0; i < lights.size(); ++i) total += power[i] = lightPower(lights[i], textures, sceneRadius);
    if (!(total > 0.0) || !std::isfinite(total)) {
        std::fill(power.begin(), power.end(), 1.0);
        total = double(lights.size());
    }
    double cdf = 0.0;
    size_t last = 0;  // the last light of non-zero power
    for (size_t i = 0; i < lights.size(); ++i)
        if (power[i] > 0.0) last = i;
    for (size_t i = 0; i < lights.size(); ++i) {
        lights[i].powerPmf = float(power[i] / total);
        lights[i].powerCdf = i > last ? 2.f : float(cdf);
        cdf += power[i] / total;
    }
}

}  // namespace rl
