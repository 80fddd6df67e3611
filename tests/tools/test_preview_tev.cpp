// `raylab render --display HOST:PORT` (src/tools/preview/tev_client.h): the packets a fake tev receives parse
// exactly by tev's protocol (types, names, sizes, the image's floats), a missing viewer is one warning and the
// render goes on, a viewer that goes away mid-stream ends nothing but the display.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "core/image.h"
#include "run_raylab.h"
#include "test_preview_util.h"
#include "tools/preview/host_port.h"
#include "tools/preview/tev_client.h"
#include "tools/preview/tev_protocol.h"

namespace {

using namespace preview_test;

struct Created {
    bool grabFocus;
    std::string name;
    int32_t width, height;
    std::vector<std::string> channels;
};

Created parseCreate(const std::vector<char>& p) {
    TevReader r(p.data(), p.size());
    EXPECT_EQ(r.get<uint32_t>(), p.size());
    EXPECT_EQ(r.get<uint8_t>(), 4);  // CreateImage
    Created c;
    c.grabFocus = r.getBool();
    c.name = r.getString();
    c.width = r.get<int32_t>(), c.height = r.get<int32_t>();
    const int32_t n = r.get<int32_t>();
    for (int32_t i = 0; i < n; ++i) c.channels.push_back(r.getString());
    EXPECT_EQ(r.at, p.size()) << "bytes after the CreateImage fields";
    return c;
}

// An UpdateImageV3 tile written into `image` (which must have the right size); returns the image name.
std::string applyUpdate(const std::vector<char>& p, rl::Image& image, std::vector<int>& coverage) {
    TevReader r(p.data(), p.size());
    EXPECT_EQ(r.get<uint32_t>(), p.size());
    EXPECT_EQ(r.get<uint8_t>(), 6);  // UpdateImageV3
    EXPECT_FALSE(r.getBool());       // grabFocus: only the CreateImage takes the focus
    const std::string name = r.getString();
    const int32_t n = r.get<int32_t>();
    EXPECT_EQ(n, 3);
    std::vector<std::string> names;
    for (int32_t i = 0; i < n; ++i) names.push_back(r.getString());
    EXPECT_EQ(names, (std::vector<std::string>{"R", "G", "B"}));
    const int32_t x = r.get<int32_t>(), y = r.get<int32_t>(), w = r.get<int32_t>(), h = r.get<int32_t>();
    std::vector<int64_t> offsets(n), strides(n);
    for (auto& o : offsets) o = r.get<int64_t>();
    for (auto& s : strides) s = r.get<int64_t>();
    EXPECT_GT(w, 0);
    EXPECT_GT(h, 0);
    EXPECT_LE(x + w, image.width);
    EXPECT_LE(y + h, image.height);
    EXPECT_LE(w, rl::tev::kTileSize);
    EXPECT_LE(h, rl::tev::kTileSize);
    // tev's size rule: max over channels of offset + (pixels - 1) * stride + 1 floats, and nothing after them.
    const int64_t pixels = int64_t(w) * h;
    int64_t floats = 0;
    for (int c = 0; c < n; ++c) floats = std::max(floats, offsets[c] + (pixels - 1) * strides[c] + 1);
    EXPECT_EQ(r.at + size_t(floats) * 4, p.size()) << "tile data size";
    const size_t data = r.at;
    for (int64_t i = 0; i < pixels; ++i) {
        const int px = x + int(i % w), py = y + int(i / w);
        ++coverage[size_t(py) * image.width + px];
        for (int c = 0; c < n; ++c) {
            float v;
            std::memcpy(&v, p.data() + data + size_t(offsets[c] + i * strides[c]) * 4, 4);
            image.pixel(px, py)[c] = v;
        }
    }
    return name;
}

rl::Image testImage(int w, int h) {
    rl::Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] = float(x) + 1000.f * float(y) + 0.25f * float(c);
    return img;
}

TEST(TevPacket, CreateImageBytesAreTevs) {
    const rl::tev::Packet p = rl::tev::createImagePacket("ab", 3, 2, {"R"}, true);
    const std::vector<char> expected = {23, 0, 0, 0, 4, 1, 'a', 'b', 0, 3, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 'R', 0};
    EXPECT_EQ(p, expected);
}

TEST(TevPacket, CloseAndOpenImage) {
    EXPECT_EQ(rl::tev::closeImagePacket("x"), (std::vector<char>{7, 0, 0, 0, 2, 'x', 0}));
    EXPECT_EQ(rl::tev::openImagePacket("/a.exr", false),
              (std::vector<char>{14, 0, 0, 0, 7, 0, '/', 'a', '.', 'e', 'x', 'r', 0, 0}));
    EXPECT_THROW(rl::tev::closeImagePacket(std::string("a\0b", 3)), std::invalid_argument);
}

TEST(TevPacket, UpdateImageOfATile) {
    const rl::Image img = testImage(5, 4);
    rl::Image back(5, 4);
    std::vector<int> coverage(20, 0);
    EXPECT_EQ(applyUpdate(rl::tev::updateImagePacket("t", img, 1, 2, 3, 2, false), back, coverage), "t");
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) {
            const bool inside = x >= 1 && x < 4 && y >= 2;
            EXPECT_EQ(coverage[size_t(y) * 5 + x], inside ? 1 : 0);
            if (inside) {
                EXPECT_EQ(back.pixel(x, y)[2], img.pixel(x, y)[2]);
            }
        }
    EXPECT_THROW(rl::tev::updateImagePacket("t", img, 3, 0, 3, 1, false), std::invalid_argument);
}

TEST(TevDisplay, StreamsCreateThenEveryTileToAFakeTev) {
    FakeTev tev;
    const rl::Image img = testImage(300, 140);  // 3 x 2 tiles, the last column and row partial
    {
        rl::TevDisplay d({"127.0.0.1", tev.listener.port}, "raylab: test", img.width, img.height);
        d.post(img);
        d.flush();
        EXPECT_EQ(d.error(), "");
    }
    const auto packets = splitPackets(tev.received());
    ASSERT_EQ(packets.size(), 1u + 6u);
    const Created c = parseCreate(packets[0]);
    EXPECT_TRUE(c.grabFocus);
    EXPECT_EQ(c.name, "raylab: test");
    EXPECT_EQ(c.width, 300);
    EXPECT_EQ(c.height, 140);
    EXPECT_EQ(c.channels, (std::vector<std::string>{"R", "G", "B"}));
    rl::Image back(300, 140);
    std::vector<int> coverage(size_t(300) * 140, 0);
    for (size_t i = 1; i < packets.size(); ++i) EXPECT_EQ(applyUpdate(packets[i], back, coverage), "raylab: test");
    for (int n : coverage) ASSERT_EQ(n, 1) << "every pixel in exactly one tile";
    EXPECT_EQ(back.rgb, img.rgb);
}

TEST(TevDisplay, HookSendsTheFilmsEstimate) {
    FakeTev tev;
    rl::Film film(7, 3);
    for (size_t i = 0; i < film.sum.size(); ++i) film.sum[i] = double(i) * 0.5;
    film.paths = 2 * film.pixels();
    {
        rl::TevDisplay d({"127.0.0.1", tev.listener.port}, "hook", 7, 3);
        rl::LoopHook h = d.hook(0.5);
        EXPECT_EQ(h.periodSeconds, 0.5);
        h.onFilm(film, rl::RenderStats(), true);  // last: flushed before it returns
    }
    const auto packets = splitPackets(tev.received());
    ASSERT_EQ(packets.size(), 2u);
    rl::Image back(7, 3);
    std::vector<int> coverage(21, 0);
    applyUpdate(packets[1], back, coverage);
    EXPECT_EQ(back.rgb, film.resolve().rgb);
}

TEST(TevDisplay, NoViewerIsAnErrorNamingHostAndPort) {
    const int port = closedPort();
    try {
        rl::TevDisplay d({"127.0.0.1", port}, "x", 4, 4, 1.0);
        FAIL() << "connected to a closed port";
    } catch (const rl::TevError& e) {
        EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos) << e.what();
    }
    EXPECT_THROW(rl::TevDisplay({"no-such-host.invalid", 14158}, "x", 4, 4, 1.0), rl::TevError);
}

TEST(TevDisplay, ConnectGivesUpAfterItsTimeout) {
    // A listener that never accepts, its queue (backlog 0: one connection) filled: Linux drops the next SYNs,
    // so a connect hangs as it would towards a host that does not answer.
    Listener silent(0);
    const int filler = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(silent.port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(filler, (sockaddr*)&a, sizeof a), 0);
    const auto t0 = std::chrono::steady_clock::now();
    try {
        rl::TevDisplay d({"127.0.0.1", silent.port}, "x", 4, 4, 0.3);
        FAIL() << "connected to a full queue";
    } catch (const rl::TevError& e) {
        EXPECT_NE(std::string(e.what()).find("no answer within 300 ms"), std::string::npos) << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
    close(filler);
}

TEST(TevDisplay, ViewerGoingAwayMidStreamEndsOnlyTheDisplay) {
    FakeTev tev(1000);  // reads the CreateImage and a little more, then hangs up
    const rl::Image img = testImage(512, 512);
    std::atomic<int> lost{0};
    rl::TevDisplay d({"127.0.0.1", tev.listener.port}, "x", img.width, img.height, 2.0,
                     [&](const std::string&) { ++lost; });
    d.post(img);
    tev.received();  // the viewer has read 1000 bytes and is gone
    for (int i = 0; i < 20 && d.error().empty(); ++i) {
        d.post(img);
        d.flush();  // no SIGPIPE: the send fails with EPIPE / ECONNRESET
    }
    EXPECT_NE(d.error().find("lost tev at 127.0.0.1:"), std::string::npos) << d.error();
    d.post(img);  // dropped, not queued
    d.flush();
    EXPECT_EQ(lost.load(), 1);
}

TEST(TevDisplay, HostPortSyntax) {
    EXPECT_EQ(rl::parseHostPort("127.0.0.1:14158", "--display").port, 14158);
    EXPECT_EQ(rl::parseHostPort("[::1]:80", "--display").host, "::1");
    EXPECT_EQ(rl::parseHostPort("[::1]:80", "--display").text(), "[::1]:80");
    EXPECT_EQ(rl::parseHostPort("viewer.local:1", "--display").host, "viewer.local");
    for (const char* bad : {"", "host", ":80", "host:", "host:0", "host:65536", "host:8o", "::1:80", "[::1]80", "h:-1"})
        try {
            rl::parseHostPort(bad, "--display");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const std::invalid_argument& e) {
            EXPECT_EQ(std::string(e.what()).rfind("--display expects HOST:PORT", 0), 0u) << e.what();
        }
}

TEST(TevCli, WithoutTevTheRenderGoesOnWithOneWarning) {
    const int port = closedPort();
    const auto out = tempDir("tev_cli") / "a.exr";
    const RunResult r =
        runRaylab("render smallvcm:1 --size 16x16 --spp 2 --quiet --display 127.0.0.1:" + std::to_string(port) +
                  " -o " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("warning: --display: cannot connect to 127.0.0.1:" + std::to_string(port)),
              std::string::npos)
        << r.output;
    size_t warnings = 0;
    for (size_t at = 0; (at = r.output.find("warning", at)) != std::string::npos; ++at) ++warnings;
    EXPECT_EQ(warnings, 1u) << r.output;
    EXPECT_EQ(rl::loadImage(out.string()).width, 16);
}

TEST(TevCli, StreamsTheFinalImageThatIsWritten) {
    FakeTev tev;
    const auto out = tempDir("tev_stream") / "a.exr";
    const RunResult r = runRaylab("render smallvcm:1 --size 40x24 --spp 3 --quiet --display 127.0.0.1:" +
                                  std::to_string(tev.listener.port) + " -o " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    const auto packets = splitPackets(tev.received());
    ASSERT_GE(packets.size(), 2u);
    const Created c = parseCreate(packets[0]);
    EXPECT_EQ(c.width, 40);
    EXPECT_EQ(c.height, 24);
    EXPECT_NE(c.name.find("smallvcm:1"), std::string::npos) << c.name;
    rl::Image back(40, 24);
    std::vector<int> coverage(size_t(40) * 24, 0);
    for (size_t i = 1; i < packets.size(); ++i) applyUpdate(packets[i], back, coverage);  // the last one wins
    EXPECT_EQ(back.rgb, rl::loadImage(out.string()).rgb) << "tev's last image is the one written";
}

TEST(TevCli, BadAddressesAreRefusedNamingTheOption) {
    for (const char* bad : {"localhost", "localhost:0", "localhost:99999", ":14158"}) {
        const RunResult r = runRaylab(std::string("render smallvcm:1 --spp 1 --quiet --display ") + bad);
        EXPECT_NE(r.exitCode, 0) << bad;
        EXPECT_NE(r.output.find("--display"), std::string::npos) << r.output;
    }
}

}  // namespace
