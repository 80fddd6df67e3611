// `raylab render --preview PORT`: a small local web server (cpp-httplib) that shows the progressive image and
// its statistics while the render runs. GET / is the page (preview_page.cpp), which polls GET /stats (JSON)
// and reloads GET /image.png (the estimate tone-mapped as --png writes it) when the image changed.
#pragma once

#include <memory>
#include <string>

#include "render/driver/driver.h"

namespace rl {

struct PreviewInfo {
    std::string title;  // scene and algorithm, shown on the page
    int width = 0, height = 0;
    float exposure = 0.f;  // stops, as --exposure for the PNG
};

class PreviewServer {
 public:
    // Listens on bindHost:port (port 0: a free port the system picks) on a thread of its own, serving a black
    // image of the render's size until the first update. std::runtime_error naming the address if it cannot bind.
    PreviewServer(const std::string& bindHost, int port, PreviewInfo info);
    ~PreviewServer();  // stops serving
    PreviewServer(const PreviewServer&) = delete;
    PreviewServer& operator=(const PreviewServer&) = delete;

    int port() const;
    std::string url() const;  // http://HOST:PORT/
    // A new estimate and its statistics; last: the render is over (the page says so).
    void update(Image image, const RenderStats& stats, bool last);
    // The hook: the film's estimate every periodSeconds of rendering and at the end.
    LoopHook hook(double periodSeconds);

 private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The page's HTML, script included (preview_page.cpp).
const char* previewPageHtml();

}  // namespace rl
