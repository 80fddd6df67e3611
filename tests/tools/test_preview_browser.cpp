// The live preview page in headless Chromium against a real `raylab render --preview 0`: the page loads, its
// script runs without errors, the image element holds a PNG of the render's size and the statistics show
// iterations, all while the render is still running (no --preview-hold).
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "chromium.h"
#include "test_preview_util.h"

namespace {

using namespace preview_test;
using namespace chromium_test;

TEST(PreviewBrowser, PageShowsTheRunningRender) {
    if (!chromiumAvailable()) GTEST_SKIP() << kChromium << " not installed";
    const auto dir = tempDir("browser");
    // Long enough to outlast Chromium's start on a busy machine; SIGINT ends it once the page was read.
    RaylabProcess raylab("render smallvcm:1 --size 64x48 --time 60 --threads 1 --quiet --preview 0 -o " +
                         (dir / "a.exr").string());
    std::string url, line;
    const std::regex printed("preview: (http://127\\.0\\.0\\.1:[0-9]+/)");
    std::smatch m;
    while (url.empty() && !(line = raylab.line()).empty())
        if (std::regex_search(line, m, printed)) url = m[1].str();
    ASSERT_FALSE(url.empty()) << "no preview address printed: " << line;

    const std::string dom = dumpDom(url, dir / "profile", 3000);
    std::filesystem::remove_all(dir / "profile");  // megabytes of browser state
    ASSERT_NE(dom.find("<body"), std::string::npos) << "Chromium gave no DOM";
    EXPECT_EQ(attribute(dom, "img", "data-natural"), "64x48") << dom;
    EXPECT_NE(attribute(dom, "img", "data-version"), "") << dom;
    EXPECT_GE(std::atoi(attribute(dom, "body", "data-polls").c_str()), 1) << dom;
    EXPECT_GE(std::atoi(attribute(dom, "body", "data-iterations").c_str()), 1) << dom;
    EXPECT_NE(dom.find("<pre id=\"errors\"></pre>"), std::string::npos) << "script errors: " << dom;
    EXPECT_NE(dom.find(">rendering<"), std::string::npos) << dom;

    std::string rest;
    const int code = raylab.interruptAndWait(&rest);
    EXPECT_EQ(code, 130) << rest;  // interrupted: the partial render was written
    EXPECT_TRUE(std::filesystem::exists(dir / "a.exr"));
}

}  // namespace
