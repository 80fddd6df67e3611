#include "tools/report/report_images.h"

#include <algorithm>
#include <cmath>

namespace rl {

namespace {

// Viridis (matplotlib's perceptually uniform palette) sampled at nine points, in sRGB 0..255.
const float kViridis[9][3] = {{68, 1, 84},    {71, 44, 122}, {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                              {39, 173, 129}, {92, 200, 99}, {170, 220, 50}, {253, 231, 37}};

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

void viridis(double t, float* rgb) {
    t = std::clamp(t, 0.0, 1.0) * 8.0;
    const int i = std::min(int(t), 7);
    const float f = float(t - i);
    for (int c = 0; c < 3; ++c) rgb[c] = srgbToLinear((kViridis[i][c] * (1 - f) + kViridis[i + 1][c] * f) / 255.f);
}

}  // namespace

std::vector<float> relativeDifference(const Image& a, const Image& ref, const std::string& what) {
    if (a.width != ref.width || a.height != ref.height)
        throw ImageError(what + ": " + std::to_string(a.width) + "x" + std::to_string(a.height) + ", its reference " +
                         std::to_string(ref.width) + "x" + std::to_string(ref.height));
    std::vector<float> d(size_t(a.width) * a.height, 0.f);
    for (size_t p = 0; p < d.size(); ++p) {
        double sum = 0;
        for (int c = 0; c < 3; ++c) {
            const double x = a.rgb[p * 3 + c], r = ref.rgb[p * 3 + c];
            const double e = std::fabs(x - r) / (std::fabs(r) + 0.01);
            if (std::isfinite(e)) sum += e;
        }
        d[p] = float(sum / 3);
    }
    return d;
}

double falseColourScale(const std::vector<std::vector<float>>& diffs) {
    std::vector<float> all;
    for (const auto& d : diffs) all.insert(all.end(), d.begin(), d.end());
    if (all.empty()) return 1.0;
    const size_t k = std::min(all.size() - 1, size_t(0.99 * double(all.size())));
    std::nth_element(all.begin(), all.begin() + k, all.end());
    const double p = std::max(double(all[k]), 1e-4);
    const double mag = std::pow(10.0, std::floor(std::log10(p)));
    for (double m : {1.0, 2.0, 5.0})
        if (p <= m * mag * (1 + 1e-9)) return m * mag;
    return 10 * mag;
}

Image falseColour(const std::vector<float>& diff, int width, int height, double scale) {
    Image img(width, height);
    for (size_t p = 0; p < diff.size() && p < size_t(width) * height; ++p) viridis(diff[p] / scale, &img.rgb[p * 3]);
    return img;
}

Image colourBar(int width, int height) {
    Image img(width, height);
    for (int x = 0; x < width; ++x) {
        float rgb[3];
        viridis(width > 1 ? double(x) / (width - 1) : 0.0, rgb);
        for (int y = 0; y < height; ++y) std::copy(rgb, rgb + 3, img.pixel(x, y));
    }
    return img;
}

std::vector<Crop> chooseCrops(const std::vector<float>& diffSum, int width, int height, int count) {
    const int size = std::min(std::max(8, std::min(width, height) / 6), std::min(width, height));
    std::vector<Crop> crops;
    if (size <= 0) return crops;
    // Candidate tiles on a grid of half a tile, scored by their mean difference.
    struct Tile {
        int x, y;
        double score;
    };
    std::vector<Tile> tiles;
    const int step = std::max(1, size / 2);
    for (int y = 0; y + size <= height; y += step)
        for (int x = 0; x + size <= width; x += step) {
            double s = 0;
            for (int j = y; j < y + size; ++j)
                for (int i = x; i < x + size; ++i) s += diffSum[size_t(j) * width + i];
            tiles.push_back({x, y, s});
        }
    std::sort(tiles.begin(), tiles.end(), [](const Tile& a, const Tile& b) { return a.score > b.score; });
    auto overlaps = [&](int x, int y) {
        for (const Crop& c : crops)
            if (std::abs(c.x - x) < size && std::abs(c.y - y) < size) return true;
        return false;
    };
    for (const Tile& t : tiles) {
        if (int(crops.size()) >= count - 1) break;
        if (!overlaps(t.x, t.y)) crops.push_back({t.x, t.y, size, "largest difference"});
    }
    crops.push_back({(width - size) / 2, (height - size) / 2, size, "centre"});
    return crops;
}

Image cropImage(const Image& image, const Crop& crop, int zoom) {
    Image out(crop.size * zoom, crop.size * zoom);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            const int sx = std::min(crop.x + x / zoom, image.width - 1),
                      sy = std::min(crop.y + y / zoom, image.height - 1);
            std::copy(image.pixel(sx, sy), image.pixel(sx, sy) + 3, out.pixel(x, y));
        }
    return out;
}

}  // namespace rl
