#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace rl {

namespace fs = std::filesystem;

TempFile::TempFile(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    path_ = target.parent_path() /
            ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
}

TempFile::~TempFile() {
    std::error_code ec;
    if (!committed_) fs::remove(path_, ec);
}

void TempFile::commit(const fs::path& target) {
    std::error_code ec;
    fs::rename(path_, target, ec);
    if (ec) throw std::runtime_error("cannot rename temporary file: " + ec.message());
    committed_ = true;
}

void writeBytes(const fs::path& file, const void* data, size_t size) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(std::string("cannot create file: ") + std::strerror(errno));
    out.write(static_cast<const char*>(data), std::streamsize(size));
    out.close();
    if (!out) throw std::runtime_error("write failed (disk full?)");
}

void writeFileAtomically(const std::string& path, const std::string& text) {
    try {
        TempFile tmp(path);
        writeBytes(tmp.path(), text.data(), text.size());
        tmp.commit(path);
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot write " + path + ": " + e.what());
    }
}

}  // namespace rl
