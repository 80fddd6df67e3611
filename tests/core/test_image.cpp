#include <gtest/gtest.h>
#include <unistd.h>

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
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <png.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include "../common/temp_dir_test.h"
#include "core/image.h"
#include "core/image_ops.h"

namespace fs = std::filesystem;
using namespace rl;

namespace {

// Exact sRGB curves, written independently of image.cpp.
double srgbDecode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double srgbEncode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

Image randomImage(int w, int h, unsigned seed, float lo, float hi) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<float> dist(lo, hi);
    Image img(w, h);
    for (float& v : img.rgb) v = dist(gen);
    return img;
}

void writeFile(const fs::path& p, const std::vector<unsigned char>& bytes) {
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<unsigned char> readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void expectBitEqual(const Image& a, const Image& b) {
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    for (size_t i = 0; i < a.rgb.size(); ++i)
        ASSERT_EQ(std::bit_cast<uint32_t>(a.rgb[i]), std::bit_cast<uint32_t>(b.rgb[i])) << "value " << i;
}

// Runs f, expecting an ImageError whose message names `path` (and `detail`).
void expectImageError(const std::function<void()>& f, const std::string& path, const std::string& detail = "") {
    try {
        f();
        ADD_FAILURE() << "no ImageError for " << path;
    } catch (const ImageError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        if (!detail.empty()) {
            EXPECT_NE(msg.find(detail), std::string::npos) << msg;
        }
    }
}

// Greg Ward's float-to-RGBE conversion (mantissas truncated).
void toRgbe(const float* c, unsigned char* out) {
    const float v = std::max({c[0], c[1], c[2]});
    if (v < 1e-32f) {
        out[0] = out[1] = out[2] = out[3] = 0;
        return;
    }
    int e = 0;
    const float m = std::frexp(v, &e) * 256.f / v;
    for (int k = 0; k < 3; ++k) out[k] = (unsigned char)(c[k] * m);
    out[3] = (unsigned char)(e + 128);
}

// Radiance's decoding: the centre of the mantissa's quantization interval.
void fromRgbe(const unsigned char* in, float* c) {
    const float f = in[3] ? std::ldexp(1.f, int(in[3]) - 136) : 0.f;
    for (int k = 0; k < 3; ++k) c[k] = in[3] ? (float(in[k]) + 0.5f) * f : 0.f;
}

// A Radiance file: flat scanlines when rle is false, else new-style RLE
// (runs of >= 4 equal bytes, literal dumps otherwise). Returns the expected
// decoded image (top row first).
Image writeRgbe(const fs::path& p, const Image& img, bool rle, bool bottomUp = false) {
    std::string header = "#?RADIANCE\n# raylab test\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n";
    header +=
        std::string(bottomUp ? "+Y " : "-Y ") + std::to_string(img.height) + " +X " + std::to_string(img.width) + "\n";
    std::vector<unsigned char> out(header.begin(), header.end());
    Image expected(img.width, img.height);
    for (int s = 0; s < img.height; ++s) {
        const int y = bottomUp ? img.height - 1 - s : s;
        std::vector<unsigned char> scan(size_t(img.width) * 4);
        for (int x = 0; x < img.width; ++x) {
            toRgbe(img.pixel(x, y), &scan[size_t(x) * 4]);
            fromRgbe(&scan[size_t(x) * 4], expected.pixel(x, y));
        }
        if (!rle) {
            out.insert(out.end(), scan.begin(), scan.end());
            continue;
        }
        out.insert(out.end(), {2, 2, (unsigned char)(img.width >> 8), (unsigned char)(img.width & 255)});
        for (int c = 0; c < 4; ++c) {
            std::vector<unsigned char> ch(size_t(img.width));
            for (int x = 0; x < img.width; ++x) ch[x] = scan[size_t(x) * 4 + c];
            auto runAt = [&](int i) {
                int r = 1;
                while (i + r < img.width && r < 127 && ch[i + r] == ch[i]) ++r;
                return r;
            };
            for (int i = 0; i < img.width;) {
                if (int r = runAt(i); r >= 4) {
                    out.insert(out.end(), {(unsigned char)(128 + r), ch[i]});
                    i += r;
                    continue;
                }
                int n = 0;
                while (i + n < img.width && n < 128 && (n == 0 || runAt(i + n) < 4)) ++n;
                out.push_back((unsigned char)n);
                out.insert(out.end(), ch.begin() + i, ch.begin() + i + n);
                i += n;
            }
        }
    }
    writeFile(p, out);
    return expected;
}

std::vector<unsigned char> bigEndianFloats(const std::vector<float>& v) {
    std::vector<unsigned char> out;
    for (float f : v) {
        const uint32_t u = std::bit_cast<uint32_t>(f);
        for (int b = 3; b >= 0; --b) out.push_back((unsigned char)(u >> (8 * b)));
    }
    return out;
}

using ImageFiles = TempDirTest;

}  // namespace

// ---------------------------------------------------------------- EXR

TEST_F(ImageFiles, ExrRoundTripIsBitExact) {
    Image img = randomImage(37, 23, 1, -10.f, 1e4f);
    img.rgb[0] = std::numeric_limits<float>::quiet_NaN();
    img.rgb[1] = std::numeric_limits<float>::infinity();
    img.rgb[2] = -0.f;
    img.rgb[3] = std::numeric_limits<float>::denorm_min();
    img.rgb[4] = std::numeric_limits<float>::max();
    saveImage(img, file("a.exr"));
    expectBitEqual(loadImage(file("a.exr")), img);
    EXPECT_EQ(entries(), 1u);  // no temporary left behind
}

TEST_F(ImageFiles, ExtensionsAreCaseInsensitive) {
    const Image img = randomImage(5, 3, 2, 0.f, 4.f);
    for (const char* name : {"b.EXR", "c.Pfm", "d.PNG"}) {
        saveImage(img, file(name));
        const Image back = loadImage(file(name));
        EXPECT_EQ(back.width, 5);
        EXPECT_EQ(back.height, 3);
    }
}

TEST_F(ImageFiles, ExrHonoursDataWindowOffset) {
    // Display window 10x10, data window x 3..6, y 2..7: a 4x6 image.
    const Imath::Box2i display({0, 0}, {9, 9}), data({3, 2}, {6, 7});
    Imf::Header header(display, data);
    const Image img = randomImage(4, 6, 3, 0.f, 1.f);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
        fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, img.rgb.data() + c, data, 12, 12 * 4));
    }
    {
        Imf::OutputFile out(file("dw.exr").c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(6);
    }
    expectBitEqual(loadImage(file("dw.exr")), img);
}

TEST_F(ImageFiles, ExrReadsHalfRgba) {
    const int w = 5, h = 4;
    std::vector<Imf::Rgba> px(w * h);
    for (int i = 0; i < w * h; ++i) px[i] = Imf::Rgba(0.5f * i, 0.125f, 2.f + i, 0.25f);
    {
        Imf::RgbaOutputFile out(file("half.exr").c_str(), w, h, Imf::WRITE_RGBA);
        out.setFrameBuffer(px.data(), 1, w);
        out.writePixels(h);
    }
    const Image img = loadImage(file("half.exr"));
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, h);
    for (int i = 0; i < w * h; ++i) {
        EXPECT_EQ(img.rgb[i * 3 + 0], 0.5f * i);
        EXPECT_EQ(img.rgb[i * 3 + 1], 0.125f);
        EXPECT_EQ(img.rgb[i * 3 + 2], 2.f + i);
    }
}

TEST_F(ImageFiles, ExrReadsLuminanceOnly) {
    const int w = 3, h = 2;
    std::vector<half> y(w * h);
    for (int i = 0; i < w * h; ++i) y[i] = half(0.25f * (i + 1));
    Imf::Header header(w, h);
    header.channels().insert("Y", Imf::Channel(Imf::HALF));
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::HALF, (char*)y.data(), sizeof(half), sizeof(half) * w));
    {
        Imf::OutputFile out(file("y.exr").c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(h);
    }
    const Image img = loadImage(file("y.exr"));
    ASSERT_EQ(img.width, w);
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(img.rgb[i * 3 + c], 0.25f * (i + 1));
}

TEST_F(ImageFiles, ExrReadsLuminanceChroma) {
    const int w = 4, h = 4;
    std::vector<Imf::Rgba> px(w * h, Imf::Rgba(0.5f, 0.5f, 0.5f, 1.f));
    {
        Imf::RgbaOutputFile out(file("yc.exr").c_str(), w, h, Imf::WRITE_YC);
        out.setFrameBuffer(px.data(), 1, w);
        out.writePixels(h);
    }
    const Image img = loadImage(file("yc.exr"));
    ASSERT_EQ(img.width, w);
    for (float v : img.rgb) EXPECT_NEAR(v, 0.5f, 5e-3f);
}

// ---------------------------------------------------------------- PFM

TEST_F(ImageFiles, PfmRoundTripIsBitExactAndBottomUp) {
    Image img = randomImage(7, 3, 4, -5.f, 5.f);
    img.rgb[5] = std::numeric_limits<float>::quiet_NaN();
    img.rgb[6] = -std::numeric_limits<float>::infinity();
    saveImage(img, file("a.pfm"));
    expectBitEqual(loadImage(file("a.pfm")), img);

    // Little-endian (negative scale) and the bottom row stored first.
    const std::vector<unsigned char> bytes = readFile(file("a.pfm"));
    const std::string header = "PF\n7 3\n-1\n";
    ASSERT_EQ(bytes.size(), header.size() + 7 * 3 * 3 * 4);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + header.size()), header);
    float first = 0;
    std::memcpy(&first, bytes.data() + header.size(), 4);
    EXPECT_EQ(first, img.pixel(0, 2)[0]);
}

TEST_F(ImageFiles, PfmReadsBigEndianAndGreyscale) {
    // Rows bottom first: (1, 2) is the bottom row, (3, 4) the top one.
    std::string header = "Pf\n2 2\n1.0\n";
    std::vector<unsigned char> bytes(header.begin(), header.end());
    std::vector<unsigned char> data = bigEndianFloats({1.f, 2.f, 3.f, 4.f});
    bytes.insert(bytes.end(), data.begin(), data.end());
    writeFile(dir / "grey.pfm", bytes);
    Image img = loadImage(file("grey.pfm"));
    ASSERT_EQ(img.width, 2);
    ASSERT_EQ(img.height, 2);
    const float expected[4] = {3.f, 4.f, 1.f, 2.f};  // top row first
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(img.rgb[i * 3 + c], expected[i]);

    header = "PF\n1 2\n1\n";
    bytes.assign(header.begin(), header.end());
    data = bigEndianFloats({0.5f, 0.25f, 0.125f, 8.f, 16.f, 32.f});
    bytes.insert(bytes.end(), data.begin(), data.end());
    writeFile(dir / "rgb.pfm", bytes);
    img = loadImage(file("rgb.pfm"));
    ASSERT_EQ(img.rgb.size(), 6u);
    EXPECT_EQ(img.rgb, (std::vector<float>{8.f, 16.f, 32.f, 0.5f, 0.25f, 0.125f}));
}

// ---------------------------------------------------------------- PNG / JPEG

TEST_F(ImageFiles, PngRoundTripWithinOneCode) {
    const Image img = randomImage(31, 17, 5, 0.f, 1.f);
    saveImage(img, file("a.png"));
    const Image back = loadImage(file("a.png"));
    ASSERT_EQ(back.width, img.width);
    ASSERT_EQ(back.height, img.height);
    for (size_t i = 0; i < img.rgb.size(); ++i)
        ASSERT_LE(std::fabs(srgbEncode(back.rgb[i]) - srgbEncode(img.rgb[i])), 1.0 / 255) << i;
}

TEST_F(ImageFiles, PngCodesRoundTripExactly) {
    // Values that are exact sRGB codes come back as the same floats.
    Image img(256, 1);
    for (int k = 0; k < 256; ++k)
        for (int c = 0; c < 3; ++c) img.pixel(k, 0)[c] = float(srgbDecode(k / 255.0));
    saveImage(img, file("codes.png"));
    const Image back = loadImage(file("codes.png"));
    for (int k = 0; k < 256; ++k) EXPECT_EQ(back.pixel(k, 0)[1], img.pixel(k, 0)[1]) << k;
}

TEST_F(ImageFiles, PngExposureClampAndNonFinite) {
    Image img(7, 1);
    const float in[7] = {0.25f, 2.f, -1.f, std::nanf(""), std::numeric_limits<float>::infinity(), 0.1f, 1e30f};
    for (int x = 0; x < 7; ++x)
        for (int c = 0; c < 3; ++c) img.pixel(x, 0)[c] = in[x];
    saveImage(img, file("e.png"), 2.f);  // x4
    const Image back = loadImage(file("e.png"));
    const float code = float(srgbDecode(std::round(srgbEncode(0.4) * 255) / 255));
    const float expected[7] = {1.f, 1.f, 0.f, 0.f, 0.f, code, 1.f};
    for (int x = 0; x < 7; ++x) EXPECT_EQ(back.pixel(x, 0)[0], expected[x]) << x;

    saveImage(img, file("f.png"), -1.f);  // x0.5: 0.25 -> 0.125
    const float e0 = float(srgbDecode(std::round(srgbEncode(0.125) * 255) / 255));
    EXPECT_EQ(loadImage(file("f.png")).pixel(0, 0)[0], e0);
}

TEST_F(ImageFiles, Png16BitKeepsPrecision) {
    // libpng's simplified API writes the 16-bit codes; stb reads them back as
    // the expected values, independently of loadImage.
    const int w = 4, h = 2;
    std::vector<uint16_t> codes(w * h * 3);
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = uint16_t(1000 + i + (i % 3) * 20000);
    png_image desc{};
    desc.version = PNG_IMAGE_VERSION;
    desc.width = w;
    desc.height = h;
    desc.format = PNG_FORMAT_RGB | PNG_FORMAT_FLAG_LINEAR;
    ASSERT_TRUE(png_image_write_to_file(&desc, file("wide.png").c_str(), 0, codes.data(), 0, nullptr));
    int sw = 0, sh = 0, sn = 0;
    stbi_us* ref = stbi_load_16(file("wide.png").c_str(), &sw, &sh, &sn, 3);
    ASSERT_NE(ref, nullptr);
    const Image img = loadImage(file("wide.png"));
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, h);
    for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(img.rgb[i], float(srgbDecode(ref[i] / 65535.0))) << i;
    EXPECT_NE(img.rgb[0], img.rgb[3]);  // codes 1000 and 1003 differ: not cut to 8 bits
    stbi_image_free(ref);
}

TEST_F(ImageFiles, JpegReadsAsLinear) {
    std::vector<unsigned char> px(16 * 16 * 3);
    for (size_t i = 0; i < px.size(); i += 3) px[i] = 200, px[i + 1] = 100, px[i + 2] = 50;
    ASSERT_TRUE(stbi_write_jpg(file("a.JPEG").c_str(), 16, 16, 3, px.data(), 100));
    const Image img = loadImage(file("a.JPEG"));
    ASSERT_EQ(img.width, 16);
    const float* p = img.pixel(8, 8);
    EXPECT_NEAR(srgbEncode(p[0]) * 255, 200, 3);
    EXPECT_NEAR(srgbEncode(p[1]) * 255, 100, 3);
    EXPECT_NEAR(srgbEncode(p[2]) * 255, 50, 3);
}

// ---------------------------------------------------------------- Radiance HDR

TEST_F(ImageFiles, HdrReadsOwnRgbeFlatAndRle) {
    // Width 5 forces flat scanlines, width 40 run-length ones (with a constant
    // row for runs). Dyadic values are exact in RGBE (decoded at the centre of
    // their quantization step): no gamma may touch them.
    Image small(5, 2);
    const float exact[5] = {0.5f, 1.f, 2.f, 0.75f, 0.f};
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 5; ++x)
            for (int c = 0; c < 3; ++c) small.pixel(x, y)[c] = exact[(x + c + y) % 5];
    const Image smallExpected = writeRgbe(dir / "flat.hdr", small, false);
    Image back = loadImage(file("flat.hdr"));
    expectBitEqual(back, smallExpected);
    // Within half a step of the pixel's largest channel (at most 2 here).
    for (size_t i = 0; i < small.rgb.size(); ++i) EXPECT_NEAR(back.rgb[i], small.rgb[i], 2.f / 256.f) << i;

    Image big = randomImage(40, 6, 6, 0.f, 50.f);
    for (int x = 0; x < 40; ++x)
        for (int c = 0; c < 3; ++c) big.pixel(x, 2)[c] = 0.25f;
    const Image expected = writeRgbe(dir / "rle.hdr", big, true);
    back = loadImage(file("rle.hdr"));
    expectBitEqual(back, expected);
    for (size_t i = 0; i < big.rgb.size(); ++i) EXPECT_NEAR(back.rgb[i], big.rgb[i], 50.f / 64) << i;

    // +Y: scanlines stored bottom to top.
    const Image flipped = writeRgbe(dir / "up.HDR", big, true, true);
    expectBitEqual(loadImage(file("up.HDR")), flipped);
}

TEST_F(ImageFiles, HdrTruncatedOrCorruptThrows) {
    const Image big = randomImage(40, 6, 7, 0.f, 5.f);
    writeRgbe(dir / "rle.hdr", big, true);
    std::vector<unsigned char> bytes = readFile(dir / "rle.hdr");
    writeFile(dir / "cut.hdr", std::vector<unsigned char>(bytes.begin(), bytes.end() - 30));
    expectImageError([&] { loadImage(file("cut.hdr")); }, file("cut.hdr"), "truncated");

    writeRgbe(dir / "flat.hdr", randomImage(5, 5, 8, 0.f, 1.f), false);
    bytes = readFile(dir / "flat.hdr");
    writeFile(dir / "cut2.hdr", std::vector<unsigned char>(bytes.begin(), bytes.end() - 3));
    expectImageError([&] { loadImage(file("cut2.hdr")); }, file("cut2.hdr"), "truncated");

    const std::string xyz = "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n\1\1\1\1";
    writeFile(dir / "xyz.hdr", std::vector<unsigned char>(xyz.begin(), xyz.end()));
    expectImageError([&] { loadImage(file("xyz.hdr")); }, file("xyz.hdr"), "xyze");
}

// ---------------------------------------------------------------- shared scenes

TEST(ImageShared, SmallVcmReferenceHdr) {
    const std::string path = RAYLAB_SHARED_SCENES "/smallvcm-cornell/ref-smallvcm1-vcm.hdr";
    if (!fs::exists(path)) GTEST_SKIP() << path << " not present";
    const Image img = loadImage(path);
    ASSERT_EQ(img.width, 512);
    ASSERT_EQ(img.height, 512);
    for (float v : img.rgb) ASSERT_TRUE(std::isfinite(v) && v >= 0.f);
    EXPECT_GT(meanValue(img), 0.0);

    // stb's reader (which must not apply any gamma to HDR data) decodes m * 2^(e-136);
    // ours adds Radiance's half step: the difference is exactly 0.5 * 2^(e-136) per
    // non-black pixel, i.e. at most half a mantissa step of the pixel's largest channel.
    int w = 0, h = 0, n = 0;
    float* ref = stbi_loadf(path.c_str(), &w, &h, &n, 3);
    ASSERT_NE(ref, nullptr);
    ASSERT_EQ(w * h * 3, int(img.rgb.size()));
    for (size_t p = 0; p < img.rgb.size(); p += 3) {
        float mx = std::max(ref[p], std::max(ref[p + 1], ref[p + 2]));
        for (int c = 0; c < 3; ++c) {
            float d = img.rgb[p + c] - ref[p + c];
            if (mx == 0.f)
                ASSERT_EQ(d, 0.f);
            else
                ASSERT_TRUE(d > 0.f && d <= mx / 256.f) << "pixel " << p / 3;
        }
    }
    stbi_image_free(ref);
}

TEST(ImageShared, TungstenCornellExr) {
    const std::string path = RAYLAB_SHARED_SCENES "/bitterli-cornell-box/TungstenRender.exr";
    if (!fs::exists(path)) GTEST_SKIP() << path << " not present";
    const Image img = loadImage(path);
    ASSERT_EQ(img.width, 1024);
    ASSERT_EQ(img.height, 1024);
    for (float v : img.rgb) ASSERT_TRUE(std::isfinite(v));
    EXPECT_GT(meanValue(img), 0.0);
}

// ---------------------------------------------------------------- errors

TEST_F(ImageFiles, MissingFileThrowsNamingPath) {
    for (const char* name : {"none.exr", "none.pfm", "none.hdr", "none.png", "none.jpg"})
        expectImageError([&] { loadImage(file(name)); }, file(name), "not found");
}

TEST_F(ImageFiles, GarbageFileThrowsNamingPath) {
    std::mt19937 gen(9);
    std::vector<unsigned char> garbage(4096);
    for (auto& b : garbage) b = (unsigned char)gen();
    for (const char* name : {"g.exr", "g.pfm", "g.hdr", "g.png", "g.jpg", "g.jpeg"}) {
        writeFile(dir / name, garbage);
        expectImageError([&] { loadImage(file(name)); }, file(name));
        writeFile(dir / name, {});
        expectImageError([&] { loadImage(file(name)); }, file(name));
    }
}

TEST_F(ImageFiles, UnknownExtensionThrowsNamingPath) {
    const Image img = randomImage(2, 2, 10, 0.f, 1.f);
    saveImage(img, file("ok.png"));
    fs::copy_file(dir / "ok.png", dir / "ok.bmp");
    fs::copy_file(dir / "ok.png", dir / "noext");
    for (const char* name : {"ok.bmp", "noext", "missing.txt"})
        expectImageError([&] { loadImage(file(name)); }, file(name), "extension");
}

TEST_F(ImageFiles, TruncatedFilesThrow) {
    const Image img = randomImage(64, 64, 11, 0.f, 1.f);
    for (const char* name : {"t.exr", "t.pfm", "t.png"}) {
        saveImage(img, file(name));
        const std::vector<unsigned char> bytes = readFile(dir / name);
        writeFile(dir / name, std::vector<unsigned char>(bytes.begin(), bytes.begin() + bytes.size() / 2));
        expectImageError([&] { loadImage(file(name)); }, file(name));
    }
}

TEST_F(ImageFiles, SaveErrorsLeaveNoFile) {
    const Image img = randomImage(4, 4, 12, 0.f, 1.f);
    for (const char* name : {"a.exr", "a.pfm", "a.png"}) {
        const std::string path = file(std::string("missing-dir/") + name);
        expectImageError([&] { saveImage(img, path); }, path, "does not exist");
    }
    expectImageError([&] { saveImage(img, file("a.jpg")); }, file("a.jpg"), "extension");
    expectImageError([&] { saveImage(Image(), file("e.exr")); }, file("e.exr"));
    Image bad(4, 4);
    bad.rgb.resize(5);
    expectImageError([&] { saveImage(bad, file("b.pfm")); }, file("b.pfm"));
    fs::create_directory(dir / "sub.exr");
    expectImageError([&] { saveImage(img, file("sub.exr")); }, file("sub.exr"));
    EXPECT_EQ(entries(), 1u);  // only sub.exr: no partial or temporary files
}

TEST_F(ImageFiles, SaveOverwrites) {
    saveImage(randomImage(3, 3, 13, 0.f, 1.f), file("o.pfm"));
    const Image second = randomImage(2, 5, 14, 0.f, 1.f);
    saveImage(second, file("o.pfm"));
    expectBitEqual(loadImage(file("o.pfm")), second);
    EXPECT_EQ(entries(), 1u);
}

// ---------------------------------------------------------------- metrics

TEST(ImageDiffTest, KnownValues) {
    Image a(4, 2), b(4, 2);
    for (float& v : a.rgb) v = 1.f;
    for (float& v : b.rgb) v = 0.5f;
    ImageDiff d = diffImages(a, b);
    EXPECT_DOUBLE_EQ(d.rmse, 0.5);
    EXPECT_NEAR(d.relativeMse, 0.25 / (0.25 + 1e-2), 1e-12);
    EXPECT_DOUBLE_EQ(d.meanA, 1.0);
    EXPECT_DOUBLE_EQ(d.meanB, 0.5);
    EXPECT_EQ(d.nonFinite, 0);

    // Half the values differ by 2 against a zero reference.
    Image c(2, 1), z(2, 1);
    for (int k = 0; k < 3; ++k) c.pixel(0, 0)[k] = 2.f;
    d = diffImages(c, z);
    EXPECT_DOUBLE_EQ(d.rmse, std::sqrt(2.0));
    EXPECT_NEAR(d.relativeMse, 0.5 * 4.0 / 1e-2, 1e-9);
    EXPECT_DOUBLE_EQ(d.meanA, 1.0);
    EXPECT_DOUBLE_EQ(d.meanB, 0.0);

    d = diffImages(a, a);
    EXPECT_EQ(d.rmse, 0.0);
    EXPECT_EQ(d.relativeMse, 0.0);
}

TEST(ImageDiffTest, NonFiniteValuesAreCountedAndExcluded) {
    Image a(2, 2), b(2, 2);
    for (float& v : a.rgb) v = 1.f;
    for (float& v : b.rgb) v = 1.f;
    a.rgb[0] = std::nanf("");
    b.rgb[1] = std::numeric_limits<float>::infinity();
    a.rgb[2] = b.rgb[2] = -std::numeric_limits<float>::infinity();
    const ImageDiff d = diffImages(a, b);
    EXPECT_EQ(d.nonFinite, 4);
    EXPECT_EQ(d.rmse, 0.0);
    EXPECT_EQ(d.meanA, 1.0);
    EXPECT_EQ(d.meanB, 1.0);
}

TEST(ImageDiffTest, SizeMismatchThrows) { EXPECT_THROW(diffImages(Image(2, 3), Image(3, 2)), ImageError); }

// ---------------------------------------------------------------- operations

TEST(ImageOps, DownsampleBlockMeansMeanScaled) {
    Image img(5, 3);  // the last column and row form partial blocks
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
            for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] = float(y * 5 + x) + 100.f * c;
    const Image half = downsample(img, 2);
    ASSERT_EQ(half.width, 2);
    ASSERT_EQ(half.height, 1);
    EXPECT_FLOAT_EQ(half.pixel(0, 0)[0], (0 + 1 + 5 + 6) / 4.f);
    EXPECT_FLOAT_EQ(half.pixel(1, 0)[0], (2 + 3 + 7 + 8) / 4.f);
    EXPECT_FLOAT_EQ(half.pixel(1, 0)[2], (2 + 3 + 7 + 8) / 4.f + 200.f);

    const std::vector<double> means = blockMeans(img, 2);
    ASSERT_EQ(means.size(), 6u);
    EXPECT_DOUBLE_EQ(means[0], 3.0);
    EXPECT_DOUBLE_EQ(means[1], 103.0);
    EXPECT_DOUBLE_EQ(means[3], 5.0);
    EXPECT_DOUBLE_EQ(means[5], 205.0);
    EXPECT_EQ(blockMeans(img, 4).size(), 0u);

    EXPECT_DOUBLE_EQ(meanValue(img), 7.0 + 100.0);
    EXPECT_EQ(meanValue(Image()), 0.0);
    const Image s = scaled(img, 0.5f);
    EXPECT_DOUBLE_EQ(meanValue(s), (7.0 + 100.0) / 2);
    EXPECT_EQ(downsample(img, 1).rgb, img.rgb);

    EXPECT_THROW(downsample(img, 0), std::invalid_argument);
    EXPECT_THROW(blockMeans(img, -1), std::invalid_argument);
}
