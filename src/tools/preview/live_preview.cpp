// The live preview options and their hooks (live_preview.h).
#include "tools/preview/live_preview.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "tools/cli_checks.h"

namespace rl {

namespace {

// How often the hooks see the film, in rendering seconds: twice a second looks live, and what each call costs
// the render thread is one resolve of the film (the sending and PNG encoding run on the preview's threads).
constexpr double kTevPeriod = 0.5, kPagePeriod = 0.5;

CLI::Validator portNumber() {
    return CLI::Validator([](std::string& s) { return portProblem(s, 0); }, "PORT");
}

CLI::Validator hostAndPort() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            try {
                parseHostPort(s, "");
            } catch (const std::invalid_argument& e) {
                return std::string(e.what()).substr(1);  // CLI11 names the option
            }
            return "";
        },
        "HOST:PORT");
}

}  // namespace

void addPreviewOptions(CLI::App* cmd, PreviewOptions& o) {
    const char* group = "Live preview (docs/preview.md)";
    cmd->add_option("--display", o.display,
                    "Stream the image to the tev viewer at HOST:PORT while rendering (tev listens on "
                    "127.0.0.1:14158 by default)")
        ->check(hostAndPort())
        ->group(group);
    CLI::Option* port =
        cmd->add_option("--preview", o.port, "Serve a live preview page on http://127.0.0.1:PORT/ (0: a free port)")
            ->check(portNumber())
            ->group(group);
    cmd->add_option("--preview-bind", o.bindHost,
                    "Address the preview listens on (default 127.0.0.1, this machine only; 0.0.0.0 shows the "
                    "render to the network)")
        ->needs(port)
        ->group(group);
    cmd->add_option("--preview-hold", o.holdSeconds, "Keep serving the final image this many seconds (Ctrl-C ends)")
        ->check(finiteIn(0, 1e7))
        ->needs(port)
        ->group(group);
}

LivePreview::LivePreview(const PreviewOptions& o, const PreviewInfo& info) : options_(o) {
    if (o.port >= 0) {
        if (const std::string why = portProblem(std::to_string(o.port), 0); !why.empty())
            throw std::invalid_argument("--preview: " + why);
        server_ = std::make_unique<PreviewServer>(o.bindHost, o.port, info);
        std::fprintf(stderr, "preview: %s\n", server_->url().c_str());
    }
    if (!o.display.empty()) {
        const HostPort to = parseHostPort(o.display, "--display");
        const std::string name = "raylab: " + info.title + " (" + std::to_string(getpid()) + ")";
        try {
            tev_ = std::make_unique<TevDisplay>(to, name, info.width, info.height, 2.0, [](const std::string& why) {
                std::fprintf(stderr, "\nwarning: --display: %s; the render goes on without the display\n", why.c_str());
            });
        } catch (const TevError& e) {
            std::fprintf(stderr,
                         "warning: --display: %s; is tev running and listening there? Rendering without the "
                         "display\n",
                         e.what());
        }
    }
}

LivePreview::~LivePreview() = default;

std::vector<LoopHook> LivePreview::hooks() {
    std::vector<LoopHook> h;
    if (server_) h.push_back(server_->hook(kPagePeriod));
    if (tev_) h.push_back(tev_->hook(kTevPeriod));
    return h;
}

void LivePreview::hold(const std::atomic<bool>* stop) {
    if (!server_ || !(options_.holdSeconds > 0)) return;
    std::fflush(stdout);  // the summary line, before the wait, also when stdout is a pipe
    std::fprintf(stderr, "preview: serving the final image on %s for %g s\n", server_->url().c_str(),
                 options_.holdSeconds);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.holdSeconds);
    while (std::chrono::steady_clock::now() < end && !(stop && stop->load()))
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace rl
