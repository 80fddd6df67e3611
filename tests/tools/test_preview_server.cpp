// The live preview's HTTP endpoints (src/tools/preview/preview_server.h) through httplib's client: status codes,
// content types, the PNG decodes to the render's size and carries the image tone-mapped as --png writes it,
// /stats carries the statistics; a browser that hangs up mid-download ends nothing.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/image.h"
#include "run_raylab.h"
#include "test_preview_util.h"
#include "tools/preview/preview_server.h"

namespace {

using namespace preview_test;

rl::Image pngOf(const std::string& bytes, const std::string& name) {
    const auto path = tempDir("server") / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return rl::loadImage(path.string());
}

rl::PreviewInfo info(int w, int h, float exposure = 0.f) { return {"test scene, pt", w, h, exposure}; }

TEST(PreviewServer, ServesPageStatsAndImage) {
    rl::PreviewServer server("127.0.0.1", 0, info(24, 16, 1.f));
    ASSERT_GT(server.port(), 0);
    EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
    httplib::Client cli("127.0.0.1", server.port());

    auto page = cli.Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_NE(page->body.find("<img id=\"film\""), std::string::npos);
    EXPECT_NE(page->body.find("fetch(\"/stats\""), std::string::npos);

    // Before the first iteration: a black image of the render's size, version 0.
    auto stats = cli.Get("/stats");
    ASSERT_TRUE(stats);
    EXPECT_EQ(stats->status, 200);
    EXPECT_EQ(stats->get_header_value("Content-Type"), "application/json");
    nlohmann::json j = nlohmann::json::parse(stats->body);
    EXPECT_EQ(j["iterations"], 0);
    EXPECT_EQ(j["image_version"], 0);
    EXPECT_EQ(j["done"], false);
    EXPECT_EQ(j["width"], 24);
    EXPECT_EQ(j["height"], 16);
    EXPECT_EQ(j["title"], "test scene, pt");
    auto png = cli.Get("/image.png");
    ASSERT_TRUE(png);
    EXPECT_EQ(png->status, 200);
    EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
    rl::Image black = pngOf(png->body, "black.png");
    EXPECT_EQ(black.width, 24);
    EXPECT_EQ(black.height, 16);
    for (float v : black.rgb) ASSERT_EQ(v, 0.f);

    // An estimate: 0.25 everywhere, one stop of exposure -> 0.5 after the sRGB round trip (8 bits).
    rl::Image img(24, 16);
    for (float& v : img.rgb) v = 0.25f;
    img.pixel(3, 2)[0] = 10.f;  // clamped to white
    rl::RenderStats s;
    s.iterations = 7;
    s.seconds = 1.5;
    s.rays = 3000000;
    s.device = "cpu: 2 threads";
    s.curve = {{0.1, 1, 0.5}, {1.5, 7, 0.2}};
    server.update(img, s, false);
    j = nlohmann::json::parse(cli.Get("/stats")->body);
    EXPECT_EQ(j["iterations"], 7);
    EXPECT_DOUBLE_EQ(j["seconds"].get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(j["rays_per_second"].get<double>(), 2e6);
    EXPECT_EQ(j["device"], "cpu: 2 threads");
    EXPECT_EQ(j["image_version"], 1);
    EXPECT_EQ(j["done"], false);
    ASSERT_EQ(j["rmse_curve"].size(), 2u);
    EXPECT_EQ(j["rmse_curve"][1]["iterations"], 7);
    EXPECT_DOUBLE_EQ(j["rmse_curve"][1]["rmse"].get<double>(), 0.2);
    rl::Image shown = pngOf(cli.Get("/image.png")->body, "shown.png");
    ASSERT_EQ(shown.width, 24);
    ASSERT_EQ(shown.height, 16);
    EXPECT_NEAR(shown.pixel(0, 0)[1], 0.5f, 0.005f);
    EXPECT_FLOAT_EQ(shown.pixel(3, 2)[0], 1.f);

    server.update(img, s, true);
    j = nlohmann::json::parse(cli.Get("/stats")->body);
    EXPECT_EQ(j["done"], true);
    EXPECT_EQ(j["image_version"], 2);

    auto missing = cli.Get("/nope");
    ASSERT_TRUE(missing);
    EXPECT_EQ(missing->status, 404);
}

TEST(PreviewServer, TitleThatIsNotUtf8StillGivesJson) {
    rl::PreviewServer server("127.0.0.1", 0, {"sc\xe8ne.obj, pt", 2, 2, 0.f});  // a Latin-1 file name
    httplib::Client cli("127.0.0.1", server.port());
    const auto stats = cli.Get("/stats");
    ASSERT_TRUE(stats);
    EXPECT_EQ(stats->status, 200);
    EXPECT_EQ(nlohmann::json::parse(stats->body)["title"], "sc\xef\xbf\xbdne.obj, pt");
}

TEST(PreviewServer, HookPublishesTheFilm) {
    rl::PreviewServer server("127.0.0.1", 0, info(4, 2));
    rl::Film film(4, 2);
    for (double& v : film.sum) v = 0.5;
    film.paths = film.pixels();
    rl::RenderStats s;
    s.iterations = 1;
    rl::LoopHook h = server.hook(0.5);
    EXPECT_EQ(h.periodSeconds, 0.5);
    h.onFilm(film, s, false);
    httplib::Client cli("127.0.0.1", server.port());
    EXPECT_EQ(nlohmann::json::parse(cli.Get("/stats")->body)["iterations"], 1);
    rl::Image shown = pngOf(cli.Get("/image.png")->body, "hook.png");
    EXPECT_NEAR(shown.pixel(3, 1)[2], 0.5f, 0.005f);
}

TEST(PreviewServer, BusyPortIsAnErrorNamingIt) {
    Listener taken;
    try {
        rl::PreviewServer server("127.0.0.1", taken.port, info(4, 4));
        FAIL() << "listened on a port in use";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(taken.port)), std::string::npos) << e.what();
    }
}

TEST(PreviewServer, ClientsHangingUpMidDownloadEndNothing) {
    rl::PreviewServer server("127.0.0.1", 0, info(1024, 1024));
    rl::Image noise(1024, 1024);  // a PNG of megabytes: larger than the socket buffers
    uint32_t x = 1;
    for (float& v : noise.rgb) v = float((x = x * 1664525u + 1013904223u) >> 8) / float(1 << 24);
    server.update(noise, rl::RenderStats(), false);
    for (int i = 0; i < 5; ++i) {
        const int fd = socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(uint16_t(server.port()));
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        ASSERT_EQ(connect(fd, (sockaddr*)&a, sizeof a), 0);
        const std::string req = "GET /image.png HTTP/1.1\r\nHost: x\r\n\r\n";
        ASSERT_EQ(send(fd, req.data(), req.size(), MSG_NOSIGNAL), ssize_t(req.size()));
        char buf[512];
        EXPECT_GT(recv(fd, buf, sizeof buf, 0), 0);
        close(fd);  // with most of the PNG unread: the server's next sends fail (EPIPE), without SIGPIPE
    }
    httplib::Client cli("127.0.0.1", server.port());
    auto png = cli.Get("/image.png");
    ASSERT_TRUE(png);
    EXPECT_EQ(png->status, 200);
    EXPECT_EQ(pngOf(png->body, "noise.png").width, 1024);
}

TEST(PreviewCli, PortAndOptionChecks) {
    for (const char* bad :
         {"--preview 65536", "--preview -1", "--preview http", "--preview-hold 5", "--preview-bind 0.0.0.0"}) {
        const RunResult r = runRaylab(std::string("render smallvcm:1 --spp 1 --quiet ") + bad);
        EXPECT_NE(r.exitCode, 0) << bad;
        EXPECT_NE(r.output.find("--preview"), std::string::npos) << bad << ": " << r.output;
    }
    Listener taken;
    const RunResult r = runRaylab("render smallvcm:1 --spp 1 --quiet --preview " + std::to_string(taken.port));
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("--preview: cannot listen on 127.0.0.1:" + std::to_string(taken.port)), std::string::npos)
        << r.output;
}

TEST(PreviewCli, HoldKeepsServingTheFinalImageUntilSigint) {
    const auto dir = tempDir("hold");
    RaylabProcess raylab("render smallvcm:1 --size 20x10 --spp 2 --quiet --preview 0 --preview-hold 60 -o " +
                         (dir / "a.exr").string());
    int port = 0;
    std::string line, all;
    while ((line = raylab.line()).find("serving the final image") == std::string::npos) {
        ASSERT_FALSE(line.empty()) << "raylab ended without holding: " << all;
        all += line;
        sscanf(line.c_str(), "preview: http://127.0.0.1:%d/", &port);
    }
    EXPECT_NE(all.find("2 iterations"), std::string::npos) << "the summary comes before the hold: " << all;
    ASSERT_GT(port, 0) << all;
    httplib::Client cli("127.0.0.1", port);
    const auto stats = cli.Get("/stats");
    ASSERT_TRUE(stats);
    const nlohmann::json j = nlohmann::json::parse(stats->body);
    EXPECT_EQ(j["done"], true);
    EXPECT_EQ(j["iterations"], 2);
    const auto png = cli.Get("/image.png");
    ASSERT_TRUE(png);
    EXPECT_EQ(pngOf(png->body, "held.png").width, 20);
    EXPECT_EQ(raylab.interruptAndWait(), 0) << "SIGINT ends the hold, not the finished render";
}

}  // namespace
