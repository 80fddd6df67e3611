// Checks on image files before a decoder allocates from what their headers
// declare. stb_image trusts a PNG chunk's length (a 2 GiB IDAT length over no
// data is a 2 GiB allocation), its JPEG Huffman tables (more than 256 codes
// overflow a table) and guesses other formats (a 20-byte TGA header of
// 16384 x 16384 is a 3 GiB allocation); OpenEXR lets a data window be as
// large as its integers. Found by fuzz_image_png and fuzz_image_exr.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace rl {

// The largest image raylab reads: 2^27 pixels, a 16384 x 8192 environment map (1.5 GiB as float RGB).
constexpr uint64_t kMaxLoadedImagePixels = uint64_t(1) << 27;

// Each returns an empty string when the file may be decoded, else why not.
std::string loadedSizeProblem(int64_t width, int64_t height);

// The chunk structure of a PNG: signature, IHDR first, every chunk's length
// within the file, no empty IDAT, and enough IDAT bytes for the image at
// deflate's largest compression ratio (1032:1).
std::string pngProblem(const unsigned char* bytes, size_t size);

// The segment structure of a JPEG: SOI, every segment's length within the
// file, a frame header of a size allowed before the first scan, and Huffman
// tables of at most 256 codes.
std::string jpegProblem(const unsigned char* bytes, size_t size);

// What a file's first bytes say it is ("PNG", "JPEG", "EXR", "PFM", "Radiance HDR"), or "" if none of these.
std::string imageKindByContent(const unsigned char* bytes, size_t size);

}  // namespace rl
