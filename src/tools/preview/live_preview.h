// The render command's live preview options (--display, --preview, --preview-bind, --preview-hold) and what
// they start: both are LoopHooks of the one progressive driver, so they work for every algorithm, mapping and
// device (docs/preview.md).
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "tools/preview/preview_options.h"
#include "tools/preview/preview_server.h"
#include "tools/preview/tev_client.h"

namespace rl {

void addPreviewOptions(CLI::App* cmd, PreviewOptions& o);

class LivePreview {
 public:
    // Starts what the options ask for: the preview server (an error if it cannot listen) and the tev
    // connection (when tev is not there: one warning, and the render goes on without it). Prints the
    // preview's address to stderr.
    LivePreview(const PreviewOptions& o, const PreviewInfo& info);
    ~LivePreview();
    std::vector<LoopHook> hooks();
    // --preview-hold: keeps serving the final image that long, or until *stop.
    void hold(const std::atomic<bool>* stop);

 private:
    PreviewOptions options_;
    std::unique_ptr<PreviewServer> server_;
    std::unique_ptr<TevDisplay> tev_;
};

}  // namespace rl
