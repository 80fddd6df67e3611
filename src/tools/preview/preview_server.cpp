// The live preview's HTTP server (preview_server.h). The render thread only swaps in a resolved image and a
// JSON snapshot of the statistics under a mutex; PNG encoding happens on the server's threads, on demand and
// once per image version, so a watcher costs the render nothing but the film's resolve.
#include "tools/preview/preview_server.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "core/image_png.h"

namespace rl {

struct PreviewServer::Impl {
    PreviewInfo info;
    std::string host;
    int port = 0;
    httplib::Server server;
    std::thread thread;
    std::atomic<bool> listenEnded{false};

    std::mutex mutex;  // guards what follows
    std::shared_ptr<const Image> image;
    uint64_t version = 0;  // of the image: 0 the black one before the first update
    nlohmann::json stats;
    std::shared_ptr<const std::string> png;  // the PNG of pngVersion, encoded when first asked for
    uint64_t pngVersion = UINT64_MAX;

    std::shared_ptr<const std::string> currentPng() {
        std::shared_ptr<const Image> img;
        uint64_t v;
        {
            std::lock_guard<std::mutex> lock(mutex);
            if (png && pngVersion == version) return png;
            img = image, v = version;
        }
        const std::vector<unsigned char> bytes = encodePng(*img, info.exposure);  // outside the lock
        auto encoded = std::make_shared<const std::string>(bytes.begin(), bytes.end());
        std::lock_guard<std::mutex> lock(mutex);
        if (pngVersion == UINT64_MAX || v > pngVersion) png = encoded, pngVersion = v;
        return encoded;
    }

    void routes() {
        server.Get("/", [](const httplib::Request&, httplib::Response& res) {
            res.set_content(previewPageHtml(), "text/html; charset=utf-8");
        });
        server.Get("/stats", [this](const httplib::Request&, httplib::Response& res) {
            std::string body;
            {
                std::lock_guard<std::mutex> lock(mutex);
                // A scene path need not be UTF-8; JSON must be: such bytes become U+FFFD instead of a throw.
                body = stats.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
            }
            res.set_header("Cache-Control", "no-store");
            res.set_content(body, "application/json");
        });
        server.Get("/image.png", [this](const httplib::Request&, httplib::Response& res) {
            std::shared_ptr<const std::string> bytes = currentPng();
            res.set_header("Cache-Control", "no-store");
            if (bytes->empty()) {
                res.status = 500;
                res.set_content("PNG encoding failed", "text/plain");
                return;
            }
            res.set_content(*bytes, "image/png");
        });
    }
};

namespace {

nlohmann::json statsJson(const PreviewInfo& info, const RenderStats& s, uint64_t version, bool done) {
    nlohmann::json curve = nlohmann::json::array();
    for (const ConvergencePoint& c : s.curve)
        curve.push_back({{"seconds", c.seconds}, {"iterations", c.iterations}, {"rmse", c.rmse}});
    return {{"title", info.title},        {"width", info.width},  {"height", info.height},
            {"iterations", s.iterations}, {"seconds", s.seconds}, {"rays_per_second", s.raysPerSecond()},
            {"device", s.device},         {"done", done},         {"interrupted", s.interrupted},
            {"image_version", version},   {"rmse_curve", curve}};
}

}  // namespace

PreviewServer::PreviewServer(const std::string& bindHost, int port, PreviewInfo info) : impl_(new Impl) {
    Impl& m = *impl_;
    m.info = std::move(info);
    m.host = bindHost;
    m.image = std::make_shared<const Image>(m.info.width, m.info.height);
    m.stats = statsJson(m.info, RenderStats(), 0, false);
    m.server.set_keep_alive_timeout(1);  // bounds how long stopping waits for an idle browser connection
    m.routes();
    m.port = port == 0 ? m.server.bind_to_any_port(bindHost) : (m.server.bind_to_port(bindHost, port) ? port : -1);
    if (m.port <= 0)
        throw std::runtime_error("--preview: cannot listen on " + bindHost + ":" + std::to_string(port) +
                                 " (in use, or not an address of this machine)");
    m.thread = std::thread([&m] {
        m.server.listen_after_bind();
        m.listenEnded = true;
    });
    // stop() is a no-op until the listening loop runs, so a server stopped before that would never end.
    while (!m.server.is_running() && !m.listenEnded) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (!m.server.is_running()) {
        m.thread.join();
        throw std::runtime_error("--preview: the server on " + bindHost + ":" + std::to_string(m.port) +
                                 " did not start");
    }
}

PreviewServer::~PreviewServer() {
    impl_->server.stop();
    impl_->thread.join();
}

int PreviewServer::port() const { return impl_->port; }

std::string PreviewServer::url() const {
    const std::string& h = impl_->host;
    return "http://" + (h.find(':') != std::string::npos ? "[" + h + "]" : h) + ":" + std::to_string(port()) + "/";
}

void PreviewServer::update(Image image, const RenderStats& stats, bool last) {
    auto img = std::make_shared<const Image>(std::move(image));
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->image = std::move(img);
    ++impl_->version;
    impl_->stats = statsJson(impl_->info, stats, impl_->version, last);
}

LoopHook PreviewServer::hook(double periodSeconds) {
    LoopHook h;
    h.periodSeconds = periodSeconds;
    h.onFilm = [this](const Film& film, const RenderStats& stats, bool last) { update(film.resolve(), stats, last); };
    return h;
}

}  // namespace rl
