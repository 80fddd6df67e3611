// The checks that run before a decoder allocates (core/image_guards.h): the fuzzers' findings are refused
// with a message naming the file, and valid files at the formats' extremes of compression still load.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

// Debian has the stb headers under <stb/>; the include directory reaches raylab_core's dependents.
#if __has_include(<stb_image_write.h>)
#include <stb_image_write.h>
#else
#include <stb/stb_image_write.h>
#endif

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "../common/temp_dir_test.h"
#include "core/image.h"
#include "core/image_guards.h"

namespace fs = std::filesystem;
using namespace rl;

namespace {

std::vector<unsigned char> readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeFile(const fs::path& p, const std::vector<unsigned char>& bytes) {
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

class ImageGuards : public TempDirTest {
 protected:
    // loadImage must throw an ImageError naming the file and saying `detail`.
    void expectRefused(const std::string& path, const std::string& detail) {
        try {
            const Image image = loadImage(path);
            ADD_FAILURE() << path << " loaded as " << image.width << " x " << image.height;
        } catch (const ImageError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(detail), std::string::npos) << msg;
        }
    }
};

// A PNG written by libpng at zlib's strongest level, so a constant image compresses as far as deflate goes.
void writeConstantPng(const std::string& path, int w, int h) {
    FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_compression_level(png, 9);
    png_set_IHDR(png, info, uint32_t(w), uint32_t(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    std::vector<png_byte> row(size_t(w) * 3, 77);
    for (int y = 0; y < h; ++y) png_write_row(png, row.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
}

void writeConstantExr(const std::string& path, int w, int h, Imf::Compression compression, Imf::PixelType type) {
    Imf::Header header(w, h);
    header.compression() = compression;
    const size_t size = type == Imf::HALF ? 2 : 4;
    std::vector<char> pixels(size_t(w) * size_t(h) * size, 0);  // zero in both half and float
    Imf::FrameBuffer fb;
    for (const char* name : {"R", "G", "B"}) {
        header.channels().insert(name, Imf::Channel(type));
        fb.insert(name, Imf::Slice(type, pixels.data(), size, size * size_t(w)));
    }
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
}

}  // namespace

TEST_F(ImageGuards, FuzzFindingsAreRefusedNamingTheFile) {
    const fs::path inputs = fs::path(RAYLAB_PROJECT_DIR) / "tests/data/fuzz";
    const struct {
        const char* input;
        const char* as;
        const char* detail;
    } cases[] = {
        // Minimised, so both end inside a chunk; PngChunksAreCheckedBeforeStbReadsThem has the two bugs whole.
        {"fuzz_image_png/stb-png-idat-2gib", "a.png", "truncated PNG (a chunk at byte 46 is cut off"},
        {"fuzz_image_png/stb-png-empty-idat", "b.png", "truncated PNG (a chunk at byte 33 is cut off"},
        {"fuzz_image_png/tga-header-huge", "c.png", "not a PNG file (unknown content)"},
        {"fuzz_image_jpg/stb-jpeg-dht-overflow", "d.jpg", "truncated JPEG (segment 0xffc4 at byte 2"},
        {"fuzz_image_jpg/tiny-file-huge-frame", "g.jpg", "906 bytes cannot hold 60952 x 255 pixels"},
        {"fuzz_image_jpg/scan-uses-undefined-huffman-table", "h.jpg",
         "JPEG scan at byte 274 uses a Huffman table (AC 0) that no DHT segment before it defines"},
        {"fuzz_image_exr/huge-data-window", "e.exr", "data window"},
        {"fuzz_image_hdr/huge-size-no-data", "f.hdr", "HDR of 32768 x 32768 pixels, more than the"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.input);
        fs::copy_file(inputs / c.input, dir / c.as);
        expectRefused(file(c.as), c.detail);
    }
}

TEST_F(ImageGuards, ContentMustMatchTheExtension) {
    Image image(3, 2);
    saveImage(image, file("real.png"));
    fs::copy_file(dir / "real.png", dir / "named.jpg");
    expectRefused(file("named.jpg"), "not a JPEG file (its content is PNG)");
    saveImage(image, file("real.exr"));
    fs::copy_file(dir / "real.exr", dir / "named.png");
    expectRefused(file("named.png"), "not a PNG file (its content is EXR)");
}

TEST_F(ImageGuards, PngDeclaringMoreThanItsDataHolds) {
    writeConstantPng(file("small.png"), 64, 64);
    std::vector<unsigned char> bytes = readFile(dir / "small.png");
    // IHDR's width and height (bytes 16..23) grow to 8192 x 8192; 192 MiB of scanlines cannot come from a
    // few hundred bytes of deflate data. The CRC no longer matches, but the size is refused before it is read.
    const unsigned char side[4] = {0, 0, 0x20, 0};
    std::copy(side, side + 4, bytes.begin() + 16);
    std::copy(side, side + 4, bytes.begin() + 20);
    writeFile(dir / "claims.png", bytes);
    expectRefused(file("claims.png"), "PNG image data too short");
    const unsigned char huge[4] = {0, 1, 0, 0};  // 65536 x 65536
    std::copy(huge, huge + 4, bytes.begin() + 16);
    std::copy(huge, huge + 4, bytes.begin() + 20);
    writeFile(dir / "huge.png", bytes);
    expectRefused(file("huge.png"), "more than the 134217728 (16384 x 8192) raylab reads");
}

TEST_F(ImageGuards, PngChunksAreCheckedBeforeStbReadsThem) {
    writeConstantPng(file("small.png"), 64, 64);
    const std::vector<unsigned char> bytes = readFile(dir / "small.png");
    // libpng writes IHDR (8 + 25 bytes), then the first IDAT at byte 33.
    ASSERT_EQ(std::string(bytes.begin() + 37, bytes.begin() + 41), "IDAT");
    // stb grows its buffer to a chunk's declared length before reading the chunk.
    std::vector<unsigned char> longer = bytes;
    const unsigned char length[4] = {0x7f, 0xff, 0xff, 0xff};
    std::copy(length, length + 4, longer.begin() + 33);
    writeFile(dir / "long.png", longer);
    expectRefused(file("long.png"), "chunk 'IDAT' at byte 33 declares 2147483647 bytes");
    // An empty IDAT first: stb copies zero bytes to a null buffer (undefined behaviour).
    std::vector<unsigned char> empty(bytes.begin(), bytes.begin() + 33);
    empty.insert(empty.end(), {0, 0, 0, 0, 'I', 'D', 'A', 'T', 0x35, 0xaf, 0x06, 0x1e});
    empty.insert(empty.end(), bytes.begin() + 33, bytes.end());
    writeFile(dir / "empty.png", empty);
    expectRefused(file("empty.png"), "empty IDAT chunk at byte 33");
}

TEST_F(ImageGuards, JpegHuffmanTableOfTooManyCodes) {
    // SOI, then a DHT segment whose 16 counts sum to 16 * 17 = 272 codes, with the bytes of all of them present.
    std::vector<unsigned char> bytes = {0xff, 0xd8, 0xff, 0xc4};
    const size_t length = 2 + 1 + 16 + 272;
    bytes.push_back((unsigned char)(length >> 8));
    bytes.push_back((unsigned char)(length & 255));
    bytes.push_back(0x00);  // class 0, id 0
    for (int i = 0; i < 16; ++i) bytes.push_back(17);
    bytes.resize(bytes.size() + 272, 0);
    bytes.insert(bytes.end(), {0xff, 0xd9});
    writeFile(dir / "dht.jpg", bytes);
    expectRefused(file("dht.jpg"), "Huffman table with 272 codes (at most 256; DHT at byte 2)");
}

TEST_F(ImageGuards, ValidFilesAtTheLimitsOfCompressionStillLoad) {
    // Deflate at its best: a constant 2048 x 2048 RGB PNG is 746 times smaller than its scanlines (bound 1032).
    writeConstantPng(file("flat.png"), 2048, 2048);
    Image png = loadImage(file("flat.png"));
    EXPECT_EQ(png.width, 2048);
    EXPECT_EQ(png.height, 2048);
    // A flat JPEG: a DC code and an end-of-block per block, 63 pixels a byte with stb's standard Huffman tables
    // (the bound is 512: one bit per block).
    std::vector<unsigned char> grey(size_t(2048) * 2048, 90);
    ASSERT_TRUE(stbi_write_jpg(file("flat.jpg").c_str(), 2048, 2048, 1, grey.data(), 50));
    EXPECT_EQ(loadImage(file("flat.jpg")).width, 2048);
    // Each EXR compression on a constant image. Measured ratios of pixel bytes to file bytes at 1024 x 1024,
    // against the bounds in image.cpp: RLE 53.8 (64), ZIPS 240 and ZIP 841 (1032), PXR24 1052 (1376),
    // B44A 10.65 (10.67), B44 2.3 (10.67); PIZ 367 and DWAB 4836 have no bound.
    const struct {
        Imf::Compression compression;
        Imf::PixelType type;
    } exrs[] = {{Imf::RLE_COMPRESSION, Imf::HALF},  {Imf::ZIPS_COMPRESSION, Imf::FLOAT},
                {Imf::ZIP_COMPRESSION, Imf::FLOAT}, {Imf::PXR24_COMPRESSION, Imf::FLOAT},
                {Imf::B44A_COMPRESSION, Imf::HALF}, {Imf::B44_COMPRESSION, Imf::HALF},
                {Imf::PIZ_COMPRESSION, Imf::HALF},  {Imf::DWAB_COMPRESSION, Imf::HALF}};
    for (const auto& e : exrs) {
        SCOPED_TRACE(int(e.compression));
        fs::remove(dir / "flat.exr");
        writeConstantExr(file("flat.exr"), 1024, 1024, e.compression, e.type);
        const Image exr = loadImage(file("flat.exr"));
        EXPECT_EQ(exr.width, 1024);
        EXPECT_EQ(exr.rgb[exr.rgb.size() - 1], 0.f);
    }
}

TEST_F(ImageGuards, ExrTruncatedBelowWhatItsCompressionAllows) {
    writeConstantExr(file("whole.exr"), 512, 512, Imf::NO_COMPRESSION, Imf::FLOAT);
    const std::vector<unsigned char> bytes = readFile(dir / "whole.exr");
    writeFile(dir / "cut.exr", std::vector<unsigned char>(bytes.begin(), bytes.begin() + bytes.size() / 4));
    expectRefused(file("cut.exr"), "cannot be stored in");
}

TEST_F(ImageGuards, ValidJpegsOfEveryKindLoad) {
    // The fuzzer's seeds, written by Pillow: baseline, progressive, 4:2:0, greyscale, optimised Huffman tables.
    const fs::path seeds = fs::path(RAYLAB_PROJECT_DIR) / "fuzz/seeds/fuzz_image_jpg";
    int count = 0;
    for (const auto& entry : fs::directory_iterator(seeds)) {
        SCOPED_TRACE(entry.path().string());
        const Image image = loadImage(entry.path().string());
        EXPECT_EQ(image.width, 24);
        EXPECT_EQ(image.height, 16);
        ++count;
    }
    EXPECT_EQ(count, 5);
}
