// `raylab report` on a real experiment folder (`raylab experiment gallery --quick`, small real renders):
// the page opened in headless Chromium loads without script errors, every image and plot is decoded, and its
// screenshot is not blank; bad folders are refused naming the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "chromium.h"
#include "core/image.h"
#include "run_raylab.h"

namespace {

namespace fs = std::filesystem;

class Report : public ::testing::Test {
 protected:
    static fs::path dir, experiment;
    static std::string experimentOutput;
    static void SetUpTestSuite() {
        dir = processTempDir("report");
        experiment = dir / "gallery";
        const RunResult r = runRaylab("experiment gallery --quick --threads 2 --out " + experiment.string() +
                                      " --ref-dir " + (dir / "refs").string());
        experimentOutput = r.output;
    }
    static void TearDownTestSuite() { fs::remove_all(dir); }
    void SetUp() override { ASSERT_TRUE(fs::exists(experiment / "experiment.json")) << experimentOutput; }
};
fs::path Report::dir, Report::experiment;
std::string Report::experimentOutput;

TEST_F(Report, PageOpensInChromiumWithEveryImageAndPlot) {
    const fs::path page = dir / "out" / "report.html";
    const RunResult r = runRaylab("report " + experiment.string() + " -o " + page.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string html = fileBytes(page);
    // Offline: nothing is fetched from elsewhere; the plots, differences and crops are there.
    EXPECT_EQ(html.find("http://"), std::string::npos);
    EXPECT_EQ(html.find("https://"), std::string::npos);
    EXPECT_NE(html.find(".svg\""), std::string::npos) << "no plot";
    EXPECT_NE(html.find(".diff.png\""), std::string::npos) << "no false-colour difference";
    EXPECT_NE(html.find(".crop0.png\""), std::string::npos) << "no crop";
    EXPECT_NE(html.find("noise floor"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "out" / "report_files" / "gallery" / "gallery-rmse.svg"));

    if (!chromium_test::chromiumAvailable()) GTEST_SKIP() << chromium_test::kChromium << " not installed";
    const std::string url = "file://" + page.string();
    const std::string dom = chromium_test::dumpDom(url, dir / "profile", 3000);
    ASSERT_NE(dom.find("<body"), std::string::npos) << "Chromium gave no DOM";
    const int images = std::atoi(chromium_test::attribute(dom, "body", "data-images").c_str());
    EXPECT_GE(images, 2 * (4 + 3 + 1 + 3 * 4) + 1) << "2 scenes: 4 renders, 3 differences, a colour bar, crops; a plot";
    EXPECT_EQ(chromium_test::attribute(dom, "body", "data-images-decoded"), std::to_string(images)) << dom;
    EXPECT_NE(dom.find("<pre id=\"errors\"></pre>"), std::string::npos) << "script errors: " << dom;

    const fs::path shot = dir / "screenshot.png";
    ASSERT_TRUE(chromium_test::screenshot(url, dir / "profile", shot, 1280, 2400));
    fs::remove_all(dir / "profile");
    const rl::Image img = rl::loadImage(shot.string());
    ASSERT_EQ(img.width, 1280);
    // Not blank: many distinct colours (renders, plot lines, false colours), not one background.
    std::set<uint32_t> colours;
    for (size_t p = 0; p < img.rgb.size(); p += 3) {
        uint32_t c = 0;
        for (int k = 0; k < 3; ++k) c = c * 256 + uint32_t(std::clamp(img.rgb[p + k], 0.f, 1.f) * 255.f);
        colours.insert(c);
    }
    EXPECT_GT(colours.size(), 1000u);
    if (const char* keep = std::getenv("RAYLAB_KEEP_SCREENSHOT"))
        fs::copy_file(shot, keep, fs::copy_options::overwrite_existing);
}

TEST_F(Report, BadFoldersAreRefusedNamingTheFile) {
    const fs::path empty = dir / "empty";
    fs::create_directories(empty);
    RunResult r = runRaylab("report " + empty.string() + " -o " + (dir / "x.html").string());
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find((empty / "experiment.json").string() + ": missing"), std::string::npos) << r.output;

    const fs::path broken = dir / "broken";
    fs::create_directories(broken);
    std::ofstream(broken / "experiment.json") << "{\"name\": \"table-4.1\", ";
    r = runRaylab("report " + broken.string() + " -o " + (dir / "x.html").string());
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find((broken / "experiment.json").string() + ": not valid JSON"), std::string::npos) << r.output;

    const fs::path missing = dir / "missing";
    fs::copy(experiment, missing, fs::copy_options::recursive);
    fs::remove(missing / "images" / "smallvcm_1-pt.png");
    r = runRaylab("report " + missing.string() + " -o " + (dir / "x.html").string());
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find((missing / "images" / "smallvcm_1-pt.png").string() + " is missing"), std::string::npos)
        << r.output;

    r = runRaylab("report " + experiment.string() + " -o " + (dir / "x.txt").string());
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("--output"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.html"));
}

}  // namespace
