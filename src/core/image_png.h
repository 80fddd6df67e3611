// Images as bytes in memory, for whoever has no file: the live preview (src/tools/preview) sends PNGs, and
// scene files embed PNGs and JPEGs (glTF).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/image.h"

namespace rl {

// PNG or JPEG bytes (told by their content) as linear RGB, with loadImage's checks (core/image_guards.h: no
// allocation from a header the bytes do not back); ImageError naming `name` otherwise.
Image decodeImageBytes(const unsigned char* bytes, size_t size, const std::string& name);

// The image tone-mapped exactly as saveImage writes a .png (exposure in stops, then clamp and sRGB encode).
// Empty when the encoder fails.
std::vector<unsigned char> encodePng(const Image& image, float exposureStops = 0.f);

}  // namespace rl
