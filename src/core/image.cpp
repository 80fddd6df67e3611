// Image files. EXR goes through OpenEXR's general FrameBuffer API (float
// slices, so float files round-trip exactly); PFM and Radiance HDR are parsed
// here; PNG/JPEG go through the stb library (libstb already holds the
// implementations, so no STB_*_IMPLEMENTATION here).
#include "core/image.h"

#include "core/atomic_file.h"
#include "core/image_guards.h"
#include "core/image_png.h"

// STB_INCLUDE_DIR reaches only raylab_core's dependents (SYSTEM INTERFACE);
// Debian also has the headers under <stb/>.
#if __has_include(<stb_image.h>)
#include <stb_image.h>
#include <stb_image_write.h>
#else
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#endif

#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

namespace rl {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void loadFail(const std::string& path, const std::string& what) {
    throw ImageError("cannot read image '" + path + "': " + what);
}

[[noreturn]] void saveFail(const std::string& path, const std::string& what) {
    throw ImageError("cannot write image '" + path + "': " + what);
}

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void checkReadable(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) loadFail(path, "file not found");
    if (!fs::is_regular_file(path, ec)) loadFail(path, "not a regular file");
}

std::vector<unsigned char> readWholeFile(const std::string& path) {
    checkReadable(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) loadFail(path, std::string("cannot open file: ") + std::strerror(errno));
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) loadFail(path, "read error");
    return bytes;
}

// Exact sRGB curves (IEC 61966-2-1), in double so that 8-bit codes decode
// to the nearest float.
float srgbToLinear(double c) { return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4)); }
double linearToSrgb(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

void checkImage(const Image& image, const std::string& path) {
    if (image.width <= 0 || image.height <= 0) saveFail(path, "empty image");
    if (image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
        saveFail(path, "pixel buffer holds " + std::to_string(image.rgb.size()) + " values, expected " +
                           std::to_string(size_t(image.width) * size_t(image.height) * 3));
}

// ---------------------------------------------------------------- EXR

bool hasChannel(const Imf::ChannelList& channels, const char* name) { return channels.findChannel(name) != nullptr; }

// The most a compression shrinks pixel data, for bounding a data window by the file's size; 0 where there is
// no useful bound (the Huffman coders of PIZ and DWA code long runs in a few bits). RLE codes at best 128
// bytes in 2; deflate 258 bytes in 2 bits; PXR24 first drops a float's low byte; B44A stores a flat 4x4 block
// of halves (32 bytes) in 3.
double exrMaxCompressionRatio(Imf::Compression c) {
    switch (c) {
        case Imf::NO_COMPRESSION:
            return 1.0;
        case Imf::RLE_COMPRESSION:
            return 64.0;
        case Imf::ZIPS_COMPRESSION:
        case Imf::ZIP_COMPRESSION:
            return 1032.0;
        case Imf::PXR24_COMPRESSION:
            return 1032.0 * 4.0 / 3.0;
        case Imf::B44_COMPRESSION:
        case Imf::B44A_COMPRESSION:
            return 32.0 / 3.0;
        default:
            return 0.0;
    }
}

// The data window's size, refusing sizes that corrupt headers produce and sizes the file cannot hold (found
// by fuzz_image_exr: a 100-byte header declared a 2^28-pixel window, a 3 GiB allocation).
void exrSize(const std::string& path, const Imf::Header& header, int& w, int& h) {
    const Imath::Box2i& dw = header.dataWindow();
    const int64_t ww = int64_t(dw.max.x) - dw.min.x + 1, hh = int64_t(dw.max.y) - dw.min.y + 1;
    if (ww <= 0 || hh <= 0) loadFail(path, "empty or invalid data window");
    if (std::string problem = loadedSizeProblem(ww, hh); !problem.empty()) loadFail(path, "data window of " + problem);
    double bytesPerPixel = 0.0;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
        const Imf::Channel& ch = it.channel();
        const double size = ch.type == Imf::HALF ? 2.0 : 4.0;
        bytesPerPixel += size / (double(std::max(ch.xSampling, 1)) * double(std::max(ch.ySampling, 1)));
    }
    const double ratio = exrMaxCompressionRatio(header.compression());
    std::error_code ec;
    const uintmax_t fileBytes = fs::file_size(path, ec);
    const double pixelBytes = double(ww) * double(hh) * bytesPerPixel;
    if (!ec && ratio > 0.0 && pixelBytes > ratio * double(fileBytes) + 65536.0)
        loadFail(path, "truncated or corrupt: a data window of " + std::to_string(ww) + " x " + std::to_string(hh) +
                           " pixels (" + std::to_string(uint64_t(pixelBytes)) + " bytes) cannot be stored in " +
                           std::to_string(fileBytes) + " bytes with its compression");
    w = int(ww);
    h = int(hh);
}

// Luminance/chroma files (Y, RY, BY) need OpenEXR's conversion; they are half
// by construction, so RgbaInputFile loses nothing.
Image loadExrLuminanceChroma(const std::string& path) {
    Imf::RgbaInputFile file(path.c_str());
    const Imath::Box2i dw = file.dataWindow();
    int w = 0, h = 0;
    exrSize(path, file.header(), w, h);
    std::vector<Imf::Rgba> pixels(size_t(w) * size_t(h));
    // Base pointer of pixel (0, 0) in absolute coordinates, as OpenEXR expects.
    Imf::Rgba* base = pixels.data() - (ptrdiff_t(dw.min.y) * w + dw.min.x);
    file.setFrameBuffer(base, 1, size_t(w));
    file.readPixels(dw.min.y, dw.max.y);
    Image image(w, h);
    for (size_t i = 0; i < pixels.size(); ++i) {
        image.rgb[i * 3 + 0] = pixels[i].r;
        image.rgb[i * 3 + 1] = pixels[i].g;
        image.rgb[i * 3 + 2] = pixels[i].b;
    }
    return image;
}

Image loadExr(const std::string& path) {
    checkReadable(path);
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imf::ChannelList& channels = header.channels();
    const bool rgb = hasChannel(channels, "R") || hasChannel(channels, "G") || hasChannel(channels, "B");
    const bool luma = hasChannel(channels, "Y");
    if (!rgb && luma && (hasChannel(channels, "RY") || hasChannel(channels, "BY"))) return loadExrLuminanceChroma(path);
    if (!rgb && !luma) {
        std::string names;
        for (auto it = channels.begin(); it != channels.end(); ++it)
            names += std::string(names.empty() ? "" : ", ") + it.name();
        loadFail(path, "no R, G, B or Y channel (channels: " + (names.empty() ? std::string("none") : names) + ")");
    }

    const Imath::Box2i dw = header.dataWindow();
    int w = 0, h = 0;
    exrSize(path, header, w, h);
    Image image(w, h);
    const size_t xStride = 3 * sizeof(float), yStride = xStride * size_t(w);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        const char* name = rgb ? names[c] : "Y";
        if (const Imf::Channel* ch = channels.findChannel(name); ch && (ch->xSampling != 1 || ch->ySampling != 1))
            loadFail(path, std::string("subsampled channel ") + name + " is not supported");
        // A missing one of R, G, B reads as 0 (the slice's fill value).
        fb.insert(name, Imf::Slice::Make(Imf::FLOAT, image.rgb.data() + c, dw, xStride, yStride));
        if (!rgb) break;  // Y goes into red, copied to green and blue below
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    if (!rgb)
        for (size_t i = 0; i < image.rgb.size(); i += 3) image.rgb[i + 1] = image.rgb[i + 2] = image.rgb[i];
    return image;
}

void saveExr(const Image& image, const std::string& file) {
    // Created here first so that failure reads as for the other formats.
    if (!std::ofstream(file, std::ios::binary))
        throw std::runtime_error(std::string("cannot create file: ") + std::strerror(errno));
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    const char* names[3] = {"R", "G", "B"};
    Imf::FrameBuffer fb;
    const size_t xStride = 3 * sizeof(float), yStride = xStride * size_t(image.width);
    for (int c = 0; c < 3; ++c) {
        header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
        // OpenEXR's Slice takes a non-const pointer even for output.
        fb.insert(names[c],
                  Imf::Slice(Imf::FLOAT, (char*)(const_cast<float*>(image.rgb.data()) + c), xStride, yStride));
    }
    Imf::OutputFile out(file.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(image.height);
}

// ---------------------------------------------------------------- PFM

float decodeFloat(const unsigned char* p, bool littleEndian) {
    uint32_t u = littleEndian ? (uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24)
                              : (uint32_t(p[3]) | uint32_t(p[2]) << 8 | uint32_t(p[1]) << 16 | uint32_t(p[0]) << 24);
    return std::bit_cast<float>(u);
}

Image loadPfm(const std::string& path) {
    const std::vector<unsigned char> bytes = readWholeFile(path);
    size_t pos = 0;
    auto isSpace = [](unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    auto token = [&]() {
        while (pos < bytes.size() && isSpace(bytes[pos])) ++pos;
        std::string t;
        while (pos < bytes.size() && !isSpace(bytes[pos]) && t.size() < 64) t += char(bytes[pos++]);
        return t;
    };
    const std::string magic = token();
    if (magic != "PF" && magic != "Pf") loadFail(path, "not a PFM file (expected 'PF' or 'Pf' header)");
    const int channels = magic == "PF" ? 3 : 1;
    long long w = 0, h = 0;
    double scale = 0;
    try {
        size_t used = 0;
        std::string t = token();
        w = std::stoll(t, &used);
        if (used != t.size()) throw std::invalid_argument(t);
        t = token();
        h = std::stoll(t, &used);
        if (used != t.size()) throw std::invalid_argument(t);
        t = token();
        scale = std::stod(t, &used);
        if (used != t.size()) throw std::invalid_argument(t);
    } catch (const std::exception&) {
        loadFail(path, "corrupt PFM header");
    }
    if (std::string problem = loadedSizeProblem(w, h); !problem.empty()) loadFail(path, "PFM of " + problem);
    if (scale == 0 || !std::isfinite(scale)) loadFail(path, "invalid PFM scale");
    // Exactly one whitespace byte ends the header (tolerating a CRLF).
    if (pos >= bytes.size() || !isSpace(bytes[pos])) loadFail(path, "corrupt PFM header");
    if (bytes[pos] == '\r' && pos + 1 < bytes.size() && bytes[pos + 1] == '\n') ++pos;
    ++pos;
    const size_t need = size_t(w) * size_t(h) * size_t(channels) * 4;
    if (bytes.size() - pos < need)
        loadFail(path, "truncated PFM data (" + std::to_string(bytes.size() - pos) + " of " + std::to_string(need) +
                           " bytes)");
    // Negative scale means little-endian; its magnitude scales the values (as pbrt reads it).
    const bool little = scale < 0;
    const float factor = float(std::fabs(scale));
    Image image{int(w), int(h)};
    const unsigned char* data = bytes.data() + pos;
    for (int y = 0; y < h; ++y) {
        const unsigned char* row = data + size_t(h - 1 - y) * size_t(w) * channels * 4;  // file is bottom row first
        for (int x = 0; x < w; ++x) {
            float* px = image.pixel(x, y);
            for (int c = 0; c < 3; ++c) {
                float v = decodeFloat(row + (size_t(x) * channels + (channels == 3 ? c : 0)) * 4, little);
                px[c] = factor == 1.f ? v : v * factor;
            }
        }
    }
    return image;
}

std::vector<unsigned char> encodePfm(const Image& image) {
    const std::string header = "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1\n";
    std::vector<unsigned char> out(header.begin(), header.end());
    out.reserve(header.size() + image.rgb.size() * 4);
    for (int y = image.height - 1; y >= 0; --y) {
        const float* row = image.pixel(0, y);
        for (int i = 0; i < image.width * 3; ++i) {
            uint32_t u = std::bit_cast<uint32_t>(row[i]);
            for (int b = 0; b < 4; ++b) out.push_back((unsigned char)(u >> (8 * b)));  // little-endian
        }
    }
    return out;
}

// ---------------------------------------------------------------- Radiance HDR
// Parsed here rather than with stbi_loadf: stb 2.27 loops forever on a
// truncated run-length file and zero-fills a truncated flat one. Decoding
// follows Radiance's own colr_color: (m + 0.5) * 2^(e-136), e = 0 is black.
// The +0.5 centres each value in its quantization interval, since writers
// truncate the mantissa (stb omits it, which biases images dark by about
// 0.3 %). No gamma is involved.

void decodeRgbe(const unsigned char* rgbe, float* out) {
    if (rgbe[3] == 0) {
        out[0] = out[1] = out[2] = 0.f;
        return;
    }
    const float f = std::ldexp(1.f, int(rgbe[3]) - 136);
    for (int c = 0; c < 3; ++c) out[c] = (float(rgbe[c]) + 0.5f) * f;
}

Image loadHdr(const std::string& path) {
    const std::vector<unsigned char> bytes = readWholeFile(path);
    size_t pos = 0;
    auto line = [&](std::string& s) {
        s.clear();
        if (pos >= bytes.size()) return false;
        while (pos < bytes.size() && bytes[pos] != '\n') s += char(bytes[pos++]);
        if (pos < bytes.size()) ++pos;
        if (!s.empty() && s.back() == '\r') s.pop_back();
        return true;
    };
    std::string s;
    if (!line(s) || s.rfind("#?", 0) != 0) loadFail(path, "not a Radiance HDR file (no '#?' signature)");
    for (;;) {
        if (!line(s)) loadFail(path, "truncated HDR header");
        if (s.empty()) break;
        if (s.rfind("FORMAT=", 0) == 0 && s != "FORMAT=32-bit_rle_rgbe")
            loadFail(path, "unsupported HDR format '" + s.substr(7) + "' (only 32-bit_rle_rgbe)");
    }
    if (!line(s)) loadFail(path, "truncated HDR header");
    char ya[3] = {}, xa[3] = {};
    int h = 0, w = 0, n = 0;
    if (std::sscanf(s.c_str(), "%2s %d %2s %d%n", ya, &h, xa, &w, &n) != 4 || size_t(n) != s.size())
        loadFail(path, "corrupt HDR resolution line '" + s + "'");
    if ((std::strcmp(ya, "-Y") && std::strcmp(ya, "+Y")) || std::strcmp(xa, "+X"))
        loadFail(path, "unsupported HDR orientation '" + s + "' (only -Y/+Y H +X W)");
    if (std::string problem = loadedSizeProblem(w, h); !problem.empty()) loadFail(path, "HDR of " + problem);
    const bool bottomUp = ya[0] == '+';
    // Allocate from the file, not from the header (found by fuzz_image_hdr: 32768 x 32768 over no data asked
    // for 12 GiB): a scanline takes at least 4 bytes a pixel flat, or 4 + 2 per run of <= 127 per channel RLE.
    const uint64_t minScanline = std::min<uint64_t>(4ull * uint64_t(w), 4 + 8 * ((uint64_t(w) + 126) / 127));
    if (uint64_t(bytes.size() - pos) < minScanline * uint64_t(h))
        loadFail(path, "truncated HDR data (" + std::to_string(bytes.size() - pos) + " bytes for " + std::to_string(w) +
                           " x " + std::to_string(h) + " pixels)");

    Image image(w, h);
    std::vector<unsigned char> scan(size_t(w) * 4);
    auto truncated = [&](int y) { loadFail(path, "truncated HDR data (scanline " + std::to_string(y) + ")"); };
    for (int y = 0; y < h; ++y) {
        // New-style RLE is chosen per scanline by a 2, 2, width marker.
        const bool rle = w >= 8 && w < 32768 && bytes.size() - pos >= 4 && bytes[pos] == 2 && bytes[pos + 1] == 2 &&
                         !(bytes[pos + 2] & 0x80);
        if (rle) {
            if ((int(bytes[pos + 2]) << 8 | bytes[pos + 3]) != w) loadFail(path, "corrupt HDR scanline length");
            pos += 4;
            for (int c = 0; c < 4; ++c) {
                for (int x = 0; x < w;) {
                    if (pos >= bytes.size()) truncated(y);
                    int count = bytes[pos++];
                    if (count > 128) {
                        count -= 128;
                        if (count > w - x) loadFail(path, "corrupt HDR run length");
                        if (pos >= bytes.size()) truncated(y);
                        const unsigned char v = bytes[pos++];
                        for (int k = 0; k < count; ++k) scan[size_t(x++) * 4 + c] = v;
                    } else {
                        if (count == 0 || count > w - x) loadFail(path, "corrupt HDR run length");
                        if (bytes.size() - pos < size_t(count)) truncated(y);
                        for (int k = 0; k < count; ++k) scan[size_t(x++) * 4 + c] = bytes[pos++];
                    }
                }
            }
        } else {
            if (bytes.size() - pos < scan.size()) truncated(y);
            std::memcpy(scan.data(), bytes.data() + pos, scan.size());
            pos += scan.size();
        }
        const int row = bottomUp ? h - 1 - y : y;
        for (int x = 0; x < w; ++x) decodeRgbe(&scan[size_t(x) * 4], image.pixel(x, row));
    }
    return image;
}

// ---------------------------------------------------------------- PNG / JPEG

// PNG or JPEG bytes (by content) as linear RGB; `name` is the file (or the embedded image) errors name.
Image decodeStb(const unsigned char* bytes, size_t size, const std::string& name) {
    if (size == 0) loadFail(name, "empty file");
    if (size > size_t(std::numeric_limits<int>::max())) loadFail(name, "file too large");
    const std::string kind = imageKindByContent(bytes, size);
    if (kind != "PNG" && kind != "JPEG")
        loadFail(name, "not a PNG or JPEG image" + (kind.empty() ? std::string() : " (its content is " + kind + ")"));
    if (const std::string problem = kind == "PNG" ? pngProblem(bytes, size) : jpegProblem(bytes, size);
        !problem.empty())
        loadFail(name, problem);
    const int len = int(size);
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes, len, &w, &h, &comp)) loadFail(name, "corrupt or unsupported file");
    if (const std::string problem = loadedSizeProblem(w, h); !problem.empty()) loadFail(name, problem);
    // 16-bit PNGs keep their precision; everything else is 8-bit.
    const bool wide = stbi_is_16_bit_from_memory(bytes, len);
    void* data = wide ? (void*)stbi_load_16_from_memory(bytes, len, &w, &h, &comp, 3)
                      : (void*)stbi_load_from_memory(bytes, len, &w, &h, &comp, 3);
    if (!data) {
        const char* why = stbi_failure_reason();
        loadFail(name, std::string("corrupt or unsupported file (") + (why ? why : "unknown error") + ")");
    }
    Image image(w, h);
    const size_t n = image.rgb.size();
    if (wide) {
        const auto* p = static_cast<const uint16_t*>(data);
        for (size_t i = 0; i < n; ++i) image.rgb[i] = srgbToLinear(p[i] / 65535.0);
    } else {
        float lut[256];
        for (int i = 0; i < 256; ++i) lut[i] = srgbToLinear(i / 255.0);
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) image.rgb[i] = lut[p[i]];
    }
    stbi_image_free(data);
    return image;
}

Image loadStb(const std::string& path) {
    const std::vector<unsigned char> bytes = readWholeFile(path);
    // stb guesses the format from the content (TGA has no signature); only the extension's format is decoded.
    const bool png = lowerExtension(path) == ".png";
    if (const std::string kind = imageKindByContent(bytes.data(), bytes.size());
        !bytes.empty() && kind != (png ? "PNG" : "JPEG"))
        loadFail(path, std::string("not a ") + (png ? "PNG" : "JPEG") + " file" +
                           (kind.empty() ? std::string(" (unknown content)") : " (its content is " + kind + ")"));
    return decodeStb(bytes.data(), bytes.size(), path);
}

}  // namespace

// Declared in core/image_png.h (images embedded in scene files).
Image decodeImageBytes(const unsigned char* bytes, size_t size, const std::string& name) {
    return decodeStb(bytes, size, name);
}

// Declared in core/image_png.h (the live preview serves it without a file).
std::vector<unsigned char> encodePng(const Image& image, float exposureStops) {
    const double gain = std::exp2(double(exposureStops));
    std::vector<unsigned char> pixels(image.rgb.size());
    for (size_t i = 0; i < pixels.size(); ++i) {
        const double v = double(image.rgb[i]) * gain;
        // Non-finite values (and overflow to infinity by the gain) become black.
        const double c = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
        pixels[i] = (unsigned char)std::lround(linearToSrgb(c) * 255.0);
    }
    std::vector<unsigned char> out;
    auto sink = [](void* ctx, void* data, int size) {
        auto* o = static_cast<std::vector<unsigned char>*>(ctx);
        o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
    };
    if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, pixels.data(), image.width * 3)) out.clear();
    return out;
}

// ---------------------------------------------------------------- writing

Image loadImage(const std::string& path) {
    const std::string ext = lowerExtension(path);
    try {
        if (ext == ".exr") return loadExr(path);
        if (ext == ".pfm") return loadPfm(path);
        if (ext == ".hdr" || ext == ".rgbe" || ext == ".pic") return loadHdr(path);
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") return loadStb(path);
    } catch (const ImageError&) {
        throw;
    } catch (const std::exception& e) {  // OpenEXR (Iex) and std errors
        loadFail(path, e.what());
    }
    loadFail(path, "unknown extension '" + ext + "' (expected .exr, .pfm, .hdr, .png, .jpg or .jpeg)");
}

void saveImage(const Image& image, const std::string& path, float exposureStops) {
    const std::string ext = lowerExtension(path);
    if (ext != ".exr" && ext != ".pfm" && ext != ".png")
        saveFail(path, "unknown extension '" + ext + "' (expected .exr, .pfm or .png)");
    checkImage(image, path);
    const fs::path target(path);
    std::error_code ec;
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    if (!fs::is_directory(dir, ec)) saveFail(path, "directory '" + dir.string() + "' does not exist");
    if (fs::is_directory(target, ec)) saveFail(path, "is a directory");
    try {
        TempFile tmp(target);
        if (ext == ".exr") {
            saveExr(image, tmp.path().string());
        } else if (ext == ".pfm") {
            const std::vector<unsigned char> pfm = encodePfm(image);
            writeBytes(tmp.path(), pfm.data(), pfm.size());
        } else {
            std::vector<unsigned char> png = encodePng(image, exposureStops);
            if (png.empty()) throw std::runtime_error("PNG encoding failed");
            writeBytes(tmp.path(), png.data(), png.size());
        }
        tmp.commit(target);
    } catch (const std::exception& e) {
        saveFail(path, e.what());
    }
}

ImageDiff diffImages(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw ImageError("diffImages: sizes differ (" + std::to_string(a.width) + "x" + std::to_string(a.height) +
                         " vs " + std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
    if (a.rgb.size() != b.rgb.size()) throw ImageError("diffImages: pixel buffers differ in length");
    ImageDiff d;
    double se = 0, rel = 0, sa = 0, sb = 0;
    size_t n = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        const float x = a.rgb[i], y = b.rgb[i];
        const bool fx = std::isfinite(x), fy = std::isfinite(y);
        // A value pair is excluded from every metric when either side is non-finite.
        if (!fx || !fy) {
            d.nonFinite += long(!fx) + long(!fy);
            continue;
        }
        const double diff = double(x) - double(y);
        se += diff * diff;
        rel += diff * diff / (double(y) * double(y) + 1e-2);
        sa += x;
        sb += y;
        ++n;
    }
    if (n > 0) {
        d.rmse = std::sqrt(se / double(n));
        d.relativeMse = rel / double(n);
        d.meanA = sa / double(n);
        d.meanB = sb / double(n);
    }
    return d;
}

}  // namespace rl
