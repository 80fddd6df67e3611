// `raylab render --display HOST:PORT`: the progressive image streamed to tev (https://github.com/Tom94/tev), as
// pbrt-v4's --display-server does, over tev's TCP IPC protocol (tev_protocol.h). The render thread only hands
// over a copy of the image; a sender thread writes the packets, so a slow viewer does not slow the render.
#pragma once

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "render/driver/driver.h"
#include "tools/preview/host_port.h"

namespace rl {

struct TevError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A connected TCP stream. Sends never raise SIGPIPE (MSG_NOSIGNAL): a viewer that goes away is an error
// return, not the end of the render.
class TcpStream {
 public:
    // Throws TevError naming HOST:PORT when no address answers within timeoutSeconds. A send that blocks longer
    // than sendTimeoutSeconds fails.
    TcpStream(const HostPort& to, double timeoutSeconds, double sendTimeoutSeconds = 5.0);
    ~TcpStream();
    TcpStream(const TcpStream&) = delete;
    TcpStream& operator=(const TcpStream&) = delete;
    // The whole buffer, or the reason it could not be sent.
    bool sendAll(const void* data, size_t size, std::string& error);

 private:
    int fd_ = -1;
};

class TevDisplay {
 public:
    // Connects to tev at `to` (TevError naming HOST:PORT if it is not there) and creates the image `name`
    // (width x height, channels R, G, B; one of that name is replaced). onLost is called once, on the sender
    // thread, if the connection fails later, before error() tells of it.
    TevDisplay(const HostPort& to, std::string name, int width, int height, double connectTimeoutSeconds = 2.0,
               std::function<void(const std::string&)> onLost = {});
    ~TevDisplay();  // sends what was posted last, then closes
    // Hands over the image to send; a newer one replaces one not yet sent.
    void post(Image image);
    // Waits until everything posted is sent or the connection has failed.
    void flush();
    // Why the connection failed ("" while it works); from then on posts are dropped.
    std::string error() const;
    // The hook: the film's estimate every periodSeconds of rendering and at the end (then flushed).
    LoopHook hook(double periodSeconds);

 private:
    void run();

    HostPort to_;
    std::string name_;
    TcpStream stream_;
    mutable std::mutex mutex_;
    std::condition_variable wake_, idle_;
    std::unique_ptr<Image> pending_;
    bool sending_ = false, quit_ = false;
    std::string error_;
    std::function<void(const std::string&)> onLost_;
    std::thread sender_;
};

}  // namespace rl
