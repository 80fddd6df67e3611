// loadImage on one format, chosen by the file extension RAYLAB_FUZZ_EXT (".pfm", ".hdr", ".exr", ".png"): one
// source, one target per format, so that each corpus stays within one format.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/image.h"
#include "fuzz_common.h"

#ifndef RAYLAB_FUZZ_EXT
#error "define RAYLAB_FUZZ_EXT, e.g. \".pfm\""
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = rl::fuzz::writeFile("input" RAYLAB_FUZZ_EXT, data, size);
    try {
        rl::Image image = rl::loadImage(path);
        // The pixel buffer must match the size (callers index it by pixel): checked by size, and by reading the
        // last value under ASan, rather than by touching every pixel of a possibly huge image.
        if (image.width <= 0 || image.height <= 0 || image.rgb.size() != size_t(image.width) * image.height * 3) {
            std::fprintf(stderr, "raylab fuzz: %d x %d image with %zu values\n", image.width, image.height,
                         image.rgb.size());
            std::abort();
        }
        volatile float last = image.pixel(image.width - 1, image.height - 1)[2];
        (void)last;
    } catch (const std::exception& e) {  // ImageError, carrying OpenEXR's Iex errors
        rl::fuzz::rejected(e);
    }
    return 0;
}
