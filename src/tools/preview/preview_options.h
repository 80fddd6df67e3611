// The render command's live preview options (live_preview.h adds them to the command and starts what they ask
// for; docs/preview.md). Kept free of dependencies: tools/commands.h holds them in RenderOptions.
#pragma once

#include <string>

namespace rl {

struct PreviewOptions {
    std::string display;                 // --display: tev's HOST:PORT; empty: none
    int port = -1;                       // --preview: -1 none, 0 a free port
    std::string bindHost = "127.0.0.1";  // --preview-bind
    double holdSeconds = 0.0;            // --preview-hold: keep serving after the render
};

}  // namespace rl
