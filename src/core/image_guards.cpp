#include "core/image_guards.h"

#include <cstdio>
#include <cstring>

namespace rl {

namespace {

uint32_t be32(const unsigned char* p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}
uint32_t be16(const unsigned char* p) { return uint32_t(p[0]) << 8 | p[1]; }

std::string at(size_t offset) { return " at byte " + std::to_string(offset); }

std::string markerName(unsigned marker) {
    char name[8];
    std::snprintf(name, sizeof name, "0xff%02x", marker & 0xffu);
    return name;
}

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// Samples per pixel of a PNG colour type, 0 for an invalid one.
int pngChannels(int colourType) {
    switch (colourType) {
        case 0:
            return 1;  // grey
        case 2:
            return 3;  // RGB
        case 3:
            return 1;  // palette index
        case 4:
            return 2;  // grey + alpha
        case 6:
            return 4;  // RGBA
        default:
            return 0;
    }
}

bool isJpegFrameHeader(unsigned m) {
    // SOF0-SOF15 except DHT (C4), JPG (C8) and DAC (CC).
    return m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc;
}

// Checks a DHT segment's tables and marks them in `defined` (class DC/AC x id).
std::string huffmanTablesProblem(const unsigned char* p, size_t length, size_t offset, bool (&defined)[2][4]) {
    size_t i = 0;
    while (i < length) {
        if (length - i < 17) return "truncated Huffman table (DHT" + at(offset) + ")";
        if ((p[i] >> 4) > 1 || (p[i] & 15) > 3) return "invalid Huffman table class or id (DHT" + at(offset) + ")";
        size_t codes = 0;
        for (int b = 1; b <= 16; ++b) codes += p[i + b];
        if (codes > 256)
            return "Huffman table with " + std::to_string(codes) + " codes (at most 256; DHT" + at(offset) + ")";
        if (length - i - 17 < codes) return "truncated Huffman table (DHT" + at(offset) + ")";
        defined[p[i] >> 4][p[i] & 15] = true;
        i += 17 + codes;
    }
    return {};
}

// A scan may only use Huffman tables defined before it: stb decodes with whatever its uninitialised table
// holds otherwise, and indexes out of bounds (found by fuzz_image_jpg, 5 inputs). Baseline scans use a DC
// and an AC table per component; progressive DC first scans the DC table, AC scans the AC table, DC
// refinements none.
std::string scanTablesProblem(const unsigned char* p, size_t length, size_t offset, bool progressive,
                              const bool (&defined)[2][4]) {
    if (length < 1) return "truncated JPEG scan header (SOS" + at(offset) + ")";
    const size_t components = p[0];
    if (components < 1 || components > 4 || length < 1 + 2 * components + 3)
        return "corrupt JPEG scan header (SOS" + at(offset) + ")";
    const unsigned ss = p[1 + 2 * components], ah = p[3 + 2 * components] >> 4;
    const bool dc = !progressive || (ss == 0 && ah == 0), ac = !progressive || ss > 0;
    for (size_t c = 0; c < components; ++c) {
        const unsigned td = p[2 + 2 * c] >> 4, ta = p[2 + 2 * c] & 15;
        if ((dc && (td > 3 || !defined[0][td])) || (ac && (ta > 3 || !defined[1][ta])))
            return "JPEG scan" + at(offset) + " uses a Huffman table (" +
                   (dc && (td > 3 || !defined[0][td]) ? "DC " + std::to_string(td) : "AC " + std::to_string(ta)) +
                   ") that no DHT segment before it defines";
    }
    return {};
}

// Every 8 x 8 block of the most finely sampled component takes at least one Huffman code (one bit) in the
// first scan that codes it, so a file of n bytes holds at most 512 n pixels; stb would decode a larger frame
// from zero padding (found by fuzz_image_jpg: 906 bytes declaring 60952 x 255, 10 s of decoding).
std::string jpegSizeProblem(uint32_t w, uint32_t h, size_t n) {
    const uint64_t pixels = uint64_t(w) * h, most = 512 * uint64_t(n) + 65536;
    if (pixels <= most) return {};
    return "JPEG data too short: " + std::to_string(n) + " bytes cannot hold " + std::to_string(w) + " x " +
           std::to_string(h) + " pixels (at least one bit per 8 x 8 block)";
}

}  // namespace

std::string loadedSizeProblem(int64_t w, int64_t h) {
    if (w < 1 || h < 1) return "invalid size " + std::to_string(w) + " x " + std::to_string(h);
    if (uint64_t(w) > kMaxLoadedImagePixels || uint64_t(h) > kMaxLoadedImagePixels ||
        uint64_t(w) * uint64_t(h) > kMaxLoadedImagePixels)
        return std::to_string(w) + " x " + std::to_string(h) + " pixels, more than the " +
               std::to_string(kMaxLoadedImagePixels) + " (16384 x 8192) raylab reads";
    return {};
}

std::string imageKindByContent(const unsigned char* p, size_t n) {
    if (n >= 8 && std::memcmp(p, kPngSignature, 8) == 0) return "PNG";
    if (n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff) return "JPEG";
    if (n >= 4 && p[0] == 0x76 && p[1] == 0x2f && p[2] == 0x31 && p[3] == 0x01) return "EXR";
    if (n >= 3 && p[0] == 'P' && (p[1] == 'F' || p[1] == 'f') && (p[2] == '\n' || p[2] == ' ' || p[2] == '\r'))
        return "PFM";
    if (n >= 2 && p[0] == '#' && p[1] == '?') return "Radiance HDR";
    return {};
}

std::string pngProblem(const unsigned char* p, size_t n) {
    if (n < 8 || std::memcmp(p, kPngSignature, 8) != 0) return "not a PNG file (no PNG signature)";
    size_t pos = 8;
    uint64_t rawBytes = 0, idatBytes = 0;
    bool header = false;
    for (;;) {
        if (n - pos < 12) return "truncated PNG (a chunk" + at(pos) + " is cut off; no IEND)";
        const uint32_t length = be32(p + pos);
        char type[5] = {};
        std::memcpy(type, p + pos + 4, 4);
        if (length > 0x7fffffffu || n - pos - 12 < length)
            return "truncated PNG (chunk '" + std::string(type) + "'" + at(pos) + " declares " +
                   std::to_string(length) + " bytes, " + std::to_string(n - pos - 12) + " follow)";
        const unsigned char* data = p + pos + 8;
        if (!header) {
            if (std::strcmp(type, "IHDR") != 0 || length != 13) return "corrupt PNG (IHDR is not the first chunk)";
            const uint32_t w = be32(data), h = be32(data + 4);
            if (std::string problem = loadedSizeProblem(w, h); !problem.empty()) return "PNG of " + problem;
            const int depth = data[8], channels = pngChannels(data[9]);
            if (channels == 0 || (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16))
                return "unsupported PNG colour type " + std::to_string(data[9]) + " at bit depth " +
                       std::to_string(depth);
            // Filtered scanlines, each a filter byte and its samples (interlacing only adds bytes).
            rawBytes = uint64_t(h) * (1 + (uint64_t(w) * uint64_t(channels) * uint64_t(depth) + 7) / 8);
            header = true;
        } else if (std::strcmp(type, "IDAT") == 0) {
            if (length == 0) return "empty IDAT chunk" + at(pos) + " (not supported)";
            idatBytes += length;
        } else if (std::strcmp(type, "IEND") == 0) {
            break;
        }
        pos += 12 + size_t(length);
    }
    if (idatBytes == 0) return "PNG without image data (no IDAT chunk)";
    // Deflate codes at best 258 bytes in 2 bits, so a stream expands at most 1032 times (plus its own header).
    if (rawBytes > 1032 * idatBytes + 1032 * 64)
        return "PNG image data too short: " + std::to_string(idatBytes) + " compressed bytes cannot hold " +
               std::to_string(rawBytes) + " bytes of scanlines";
    return {};
}

std::string jpegProblem(const unsigned char* p, size_t n) {
    if (n < 3 || p[0] != 0xff || p[1] != 0xd8 || p[2] != 0xff) return "not a JPEG file (no SOI marker)";
    size_t pos = 2;
    bool frame = false, progressive = false;
    bool defined[2][4] = {};  // Huffman tables (DC, AC) x id defined so far
    uint32_t width = 0, height = 0;
    while (pos < n) {
        if (p[pos] != 0xff) return "corrupt JPEG (expected a marker" + at(pos) + ")";
        while (pos < n && p[pos] == 0xff) ++pos;  // fill bytes
        if (pos >= n) break;
        const unsigned marker = p[pos++];
        if (marker == 0xd9) return frame ? jpegSizeProblem(width, height, n) : "JPEG without a frame header (SOF)";
        if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd8)) continue;  // no length
        if (n - pos < 2) break;
        const size_t length = be16(p + pos);
        if (length < 2 || n - pos < length)
            return "truncated JPEG (segment " + markerName(marker) + at(pos - 2) + " declares " +
                   std::to_string(length) + " bytes, " + std::to_string(n - pos) + " follow)";
        const unsigned char* data = p + pos + 2;
        if (isJpegFrameHeader(marker)) {
            if (length < 8) return "truncated JPEG frame header" + at(pos - 2);
            // Height may be 0 (a later DNL gives it); stb does not support that, and says so.
            const uint32_t h = be16(data + 1), w = be16(data + 3);
            if (w == 0) return "JPEG frame of width 0" + at(pos - 2);
            if (h > 0)
                if (std::string problem = loadedSizeProblem(w, h); !problem.empty()) return "JPEG of " + problem;
            frame = true;
            width = w, height = h;
            progressive = (marker & 3) == 2;  // SOF2, SOF6, SOF10, SOF14
        } else if (marker == 0xc4) {
            if (std::string problem = huffmanTablesProblem(data, length - 2, pos - 2, defined); !problem.empty())
                return problem;
        } else if (marker == 0xda) {
            if (std::string problem = scanTablesProblem(data, length - 2, pos - 2, progressive, defined);
                !problem.empty())
                return problem;
        }
        pos += length;
        if (marker == 0xda) {
            if (!frame) return "JPEG scan before its frame header (SOS" + at(pos - length - 2) + ")";
            // Entropy-coded data up to the next marker other than a stuffed 0xff00 or a restart.
            while (pos + 1 < n && !(p[pos] == 0xff && p[pos + 1] != 0 && (p[pos + 1] < 0xd0 || p[pos + 1] > 0xd7)))
                ++pos;
            if (pos + 1 >= n) break;
        }
    }
    // Without EOI, stb decodes what is there (many cameras' files end early); the segments seen were sound.
    return frame ? jpegSizeProblem(width, height, n) : "truncated JPEG (no frame header)";
}

}  // namespace rl
