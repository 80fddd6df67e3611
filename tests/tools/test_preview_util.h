// What the live preview's tests share: a socket listener on a port the system picks, a tev packet reader written
// from tev's own IStream rules (include/tev/Ipc.h), independent of raylab's writer, and a raylab process that
// runs in the background while a test talks to it.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "run_raylab.h"

namespace preview_test {

inline std::filesystem::path tempDir(const std::string& what) { return processTempDir("preview_" + what); }

// A listening socket on 127.0.0.1 and a port the system chose.
struct Listener {
    int fd = -1, port = 0;
    explicit Listener(int backlog = 4) {
        fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        if (fd < 0 || bind(fd, (sockaddr*)&a, sizeof a) != 0 || listen(fd, backlog) != 0 ||
            getsockname(fd, (sockaddr*)&a, &len) != 0)
            throw std::runtime_error("test listener: " + std::string(std::strerror(errno)));
        port = ntohs(a.sin_port);
    }
    ~Listener() {
        if (fd >= 0) close(fd);
    }
};

// A port nothing listens on: one the system handed out and that was closed again.
inline int closedPort() {
    Listener l;
    return l.port;
}

// A fake tev: accepts one client and keeps every byte it sends until it closes, or closes itself after
// closeAfter bytes (a viewer that goes away mid-stream).
struct FakeTev {
    Listener listener;
    std::vector<char> bytes;
    std::atomic<bool> accepted{false};
    std::thread thread;
    explicit FakeTev(size_t closeAfter = SIZE_MAX) {
        thread = std::thread([this, closeAfter] {
            const int c = accept(listener.fd, nullptr, nullptr);
            if (c < 0) return;
            accepted = true;
            char buf[65536];
            for (ssize_t n; bytes.size() < closeAfter && (n = recv(c, buf, sizeof buf, 0)) > 0;)
                bytes.insert(bytes.end(), buf, buf + n);
            close(c);
        });
    }
    // Waits until the client has closed (or closeAfter was reached).
    const std::vector<char>& received() {
        if (thread.joinable()) thread.join();
        return bytes;
    }
    ~FakeTev() {
        if (thread.joinable()) {
            shutdown(listener.fd, SHUT_RDWR);  // ends an accept() that never got a client
            thread.join();
        }
    }
};

// One packet read by tev's rules: uint32 length (the 4 bytes included), a type byte, then fields.
struct TevReader {
    const char* p;
    size_t size, at = 0;
    TevReader(const char* data, size_t n) : p(data), size(n) {}
    template <class T>
    T get() {
        if (at + sizeof(T) > size) throw std::runtime_error("tev packet: read past its end");
        T v;
        std::memcpy(&v, p + at, sizeof v);
        at += sizeof v;
        return v;
    }
    bool getBool() {
        const uint8_t b = get<uint8_t>();
        if (b > 1) throw std::runtime_error("tev packet: a bool that is not 0 or 1");
        return b == 1;
    }
    std::string getString() {
        const void* nul = std::memchr(p + at, 0, size - at);
        if (!nul) throw std::runtime_error("tev packet: a string without its NUL");
        std::string s(p + at, static_cast<const char*>(nul));
        at += s.size() + 1;
        return s;
    }
};

// Splits a byte stream into packets by their length fields; a torn or zero-length packet is an error.
inline std::vector<std::vector<char>> splitPackets(const std::vector<char>& bytes) {
    std::vector<std::vector<char>> out;
    for (size_t at = 0; at < bytes.size();) {
        if (at + 5 > bytes.size()) throw std::runtime_error("tev stream: a torn packet header");
        uint32_t n;
        std::memcpy(&n, bytes.data() + at, 4);
        if (n < 5 || at + n > bytes.size()) throw std::runtime_error("tev stream: a packet length past the end");
        out.emplace_back(bytes.begin() + at, bytes.begin() + at + n);
        at += n;
    }
    return out;
}

// `raylab ARGS` in the background, its stdout and stderr on one pipe that the test reads line by line.
struct RaylabProcess {
    pid_t pid = -1;
    FILE* out = nullptr;
    explicit RaylabProcess(const std::string& args) {
        int fds[2];
        if (pipe(fds) != 0) throw std::runtime_error("pipe");
        pid = fork();
        if (pid == 0) {
            dup2(fds[1], 1), dup2(fds[1], 2);
            close(fds[0]), close(fds[1]);
            const std::string cmd = "exec " + std::string(RAYLAB_BINARY) + " " + args;
            execl("/bin/sh", "sh", "-c", cmd.c_str(), (char*)nullptr);
            _exit(127);
        }
        close(fds[1]);
        out = fdopen(fds[0], "r");
    }
    // The next line of output ("" at the end).
    std::string line() {
        char buf[4096];
        return out && std::fgets(buf, sizeof buf, out) ? std::string(buf) : std::string();
    }
    // SIGINT ends the render after its current iteration; returns the exit code and drains the output.
    int interruptAndWait(std::string* rest = nullptr) {
        kill(pid, SIGINT);
        for (std::string l; !(l = line()).empty();)
            if (rest) *rest += l;
        int status = 0;
        waitpid(pid, &status, 0);
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    ~RaylabProcess() {
        if (pid > 0) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
        if (out) fclose(out);
    }
};

}  // namespace preview_test
