// The tev client (tev_client.h) over POSIX sockets.
#include "tools/preview/tev_client.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "tools/preview/tev_protocol.h"

namespace rl {

namespace {

// connect() bounded by a timeout: non-blocking, then poll for writability and read the outcome.
int connectWithTimeout(const addrinfo* a, int timeoutMs, std::string& error) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) return error = std::strerror(errno), -1;
    const int flags = fcntl(fd, F_GETFL, 0);
    fcntl(fd, F_SETFL, flags | O_NONBLOCK);
    int rc = connect(fd, a->ai_addr, a->ai_addrlen), err = rc == 0 ? 0 : errno;
    if (rc != 0 && err == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        do rc = poll(&p, 1, timeoutMs);
        while (rc < 0 && errno == EINTR);
        socklen_t len = sizeof err;
        if (rc == 0)
            err = ETIMEDOUT;
        else if (rc < 0 || getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0)
            err = errno;
    }
    if (err != 0) {
        error = err == ETIMEDOUT ? "no answer within " + std::to_string(timeoutMs) + " ms" : std::strerror(err);
        close(fd);
        return -1;
    }
    fcntl(fd, F_SETFL, flags);  // blocking again: sends wait, bounded by SO_SNDTIMEO
    return fd;
}

}  // namespace

TcpStream::TcpStream(const HostPort& to, double timeoutSeconds, double sendTimeoutSeconds) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* list = nullptr;
    const std::string port = std::to_string(to.port);
    if (int rc = getaddrinfo(to.host.c_str(), port.c_str(), &hints, &list); rc != 0)
        throw TevError("cannot resolve " + to.text() + " (" + gai_strerror(rc) + ")");
    std::string error = "no address";
    for (const addrinfo* a = list; a && fd_ < 0; a = a->ai_next)
        fd_ = connectWithTimeout(a, int(std::lround(timeoutSeconds * 1000)), error);
    freeaddrinfo(list);
    if (fd_ < 0) throw TevError("cannot connect to " + to.text() + " (" + error + ")");
    timeval tv{};
    tv.tv_sec = time_t(sendTimeoutSeconds);
    tv.tv_usec = suseconds_t((sendTimeoutSeconds - double(tv.tv_sec)) * 1e6);
    setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    const int one = 1;  // tiles go out as soon as they are written
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

TcpStream::~TcpStream() {
    if (fd_ >= 0) close(fd_);
}

bool TcpStream::sendAll(const void* data, size_t size, std::string& error) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = send(fd_, p, size, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            error = errno == EAGAIN || errno == EWOULDBLOCK ? "the viewer stopped reading" : std::strerror(errno);
            return false;
        }
        p += n, size -= size_t(n);
    }
    return true;
}

TevDisplay::TevDisplay(const HostPort& to, std::string name, int width, int height, double connectTimeoutSeconds,
                       std::function<void(const std::string&)> onLost)
    : to_(to), name_(std::move(name)), stream_(to, connectTimeoutSeconds), onLost_(std::move(onLost)) {
    const tev::Packet create = tev::createImagePacket(name_, width, height, {"R", "G", "B"}, true);
    std::string why;
    if (!stream_.sendAll(create.data(), create.size(), why)) throw TevError("tev at " + to.text() + ": " + why);
    sender_ = std::thread([this] { run(); });
}

TevDisplay::~TevDisplay() {
    flush();
    {
        std::lock_guard<std::mutex> lock(mutex_);
        quit_ = true;
    }
    wake_.notify_all();
    sender_.join();
}

void TevDisplay::post(Image image) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_.empty()) return;
        pending_ = std::make_unique<Image>(std::move(image));
    }
    wake_.notify_all();
}

void TevDisplay::flush() {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [&] { return (!pending_ && !sending_) || !error_.empty(); });
}

std::string TevDisplay::error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}

void TevDisplay::run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [&] { return pending_ || quit_; });
        if (!pending_) return;  // quit, nothing left
        std::unique_ptr<Image> image = std::move(pending_);
        sending_ = true;
        lock.unlock();
        std::string why;
        bool ok = true;
        for (const tev::Packet& tile : tev::imageTilePackets(name_, *image))
            if (!(ok = stream_.sendAll(tile.data(), tile.size(), why))) break;
        if (!ok) {  // the warning first (unlocked), then the failure shows: who sees error() has had onLost
            const std::string message = "lost tev at " + to_.text() + " (" + why + ")";
            if (onLost_) onLost_(message);
            lock.lock();
            error_ = message;
            pending_.reset();
            sending_ = false;
            idle_.notify_all();
            return;
        }
        lock.lock();
        sending_ = false;
        idle_.notify_all();
    }
}

LoopHook TevDisplay::hook(double periodSeconds) {
    LoopHook h;
    h.periodSeconds = periodSeconds;
    h.onFilm = [this](const Film& film, const RenderStats&, bool last) {
        post(film.resolve());
        if (last) flush();
    };
    return h;
}

}  // namespace rl
