// The images of `raylab report` (docs/experiments.md "Report"): false-colour relative differences against
// a reference with their colour bar, and zoomed crops of the tiles where the renders differ most.
#pragma once

#include <string>
#include <vector>

#include "core/image.h"

namespace rl {

// Per pixel |a - ref| / (ref + 0.01), averaged over the channels (the relative error of the thesis's
// relative RMSE, section 4.7, without the square); non-finite values count as 0. Throws ImageError naming
// `what` when the sizes differ.
std::vector<float> relativeDifference(const Image& a, const Image& ref, const std::string& what);

// A scale for the false colours of several difference maps: their 99th percentile rounded up to 1, 2 or 5
// times a power of ten, so that a few fireflies do not wash the map out.
double falseColourScale(const std::vector<std::vector<float>>& diffs);

// The difference map in viridis colours, 0 to `scale` (clamped), as linear RGB so that saveImage's sRGB PNG
// shows the palette's colours exactly.
Image falseColour(const std::vector<float>& diff, int width, int height, double scale);
// The colour bar of falseColour, left (0) to right (scale).
Image colourBar(int width, int height);

struct Crop {
    int x = 0, y = 0, size = 0;  // a square of the image
    std::string why;             // "largest difference", "centre"
};

// Up to `count` - 1 non-overlapping tiles with the largest mean of `diffSum` (the group's differences added),
// then the centre tile; tiles are a sixth of the smaller side, at least 8 pixels.
std::vector<Crop> chooseCrops(const std::vector<float>& diffSum, int width, int height, int count = 3);

// The crop enlarged `zoom` times with nearest-neighbour pixels (so the noise stays visible).
Image cropImage(const Image& image, const Crop& crop, int zoom);

}  // namespace rl
