// Headless Chromium (Debian's /usr/bin/chromium) for the tests of raylab's pages: the live preview
// (test_preview_browser.cpp) and the experiment report (test_report_browser.cpp).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>

namespace chromium_test {

inline const char* kChromium = "/usr/bin/chromium";

inline bool chromiumAvailable() { return access(kChromium, X_OK) == 0; }

// Chromium's command line with a throw-away profile; its own log goes to /dev/null. --no-sandbox: the tests
// run as root, where Chromium's sandbox refuses to start.
inline std::string chromiumCommand(const std::filesystem::path& profile, const std::string& flags,
                                   const std::string& url) {
    return std::string("timeout 40 ") + kChromium +
           " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run --user-data-dir=" +
           profile.string() + " " + flags + " " + url + " 2>/dev/null";
}

// The DOM after the page ran `virtualMs` of (virtual) time.
inline std::string dumpDom(const std::string& url, const std::filesystem::path& profile, int virtualMs) {
    std::string dom;
    FILE* p = popen(
        chromiumCommand(profile, "--virtual-time-budget=" + std::to_string(virtualMs) + " --dump-dom", url).c_str(),
        "r");
    if (!p) return dom;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, p)) dom.append(buf, n);
    pclose(p);
    return dom;
}

// A PNG screenshot of the page at width x height; true when Chromium exited normally.
inline bool screenshot(const std::string& url, const std::filesystem::path& profile, const std::filesystem::path& png,
                       int width, int height) {
    const std::string flags = "--virtual-time-budget=3000 --hide-scrollbars --window-size=" + std::to_string(width) +
                              "," + std::to_string(height) + " --screenshot=" + png.string();
    return std::system(chromiumCommand(profile, flags, url).c_str()) == 0;
}

// The value of attribute `name` of the first <element ...> of the DOM ("" when absent).
inline std::string attribute(const std::string& dom, const std::string& element, const std::string& name) {
    std::smatch m;
    const std::regex tag("<" + element + "[^>]*\\s" + name + "=\"([^\"]*)\"");
    return std::regex_search(dom, m, tag) ? m[1].str() : "";
}

}  // namespace chromium_test
