// Files written whole or not at all: through a sibling temporary renamed over the target on success, so that
// an interrupted or failed write (a full disk, SIGKILL, an exception) leaves neither a truncated file nor a
// stray temporary. Images (core/image.cpp), statistics, logs and bench results go through it.
#pragma once

#include <filesystem>
#include <string>

namespace rl {

class TempFile {
 public:
    explicit TempFile(const std::filesystem::path& target);  // .<name>.tmp<pid>_<n> beside the target
    ~TempFile();                                             // removes the temporary unless committed
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    const std::filesystem::path& path() const { return path_; }
    void commit(const std::filesystem::path& target);  // renames over target; throws std::runtime_error

 private:
    std::filesystem::path path_;
    bool committed_ = false;
};

// Writes `size` bytes to `file` as it stands (no temporary); throws std::runtime_error saying why.
void writeBytes(const std::filesystem::path& file, const void* data, size_t size);

// `text` to `path` whole or not at all; throws std::runtime_error("cannot write <path>: why").
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace rl
