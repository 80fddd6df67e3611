// Shared by the libFuzzer targets: the raylab parsers take file paths, so each input is written to a file in a
// temporary folder of this process (libFuzzer's -jobs / -fork workers each get their own).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "core/log.h"

namespace rl::fuzz {

// The folder, created on first use and removed at exit. In /dev/shm where there is one: creating and truncating a
// file per input on a disk file system costs far more than the parse (20x fewer executions per second here).
inline const std::filesystem::path& tempDir() {
    static const std::filesystem::path dir = [] {
        const char* base = std::getenv("RAYLAB_FUZZ_TMPDIR");
        if (!base || !*base) base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : std::getenv("TMPDIR");
        std::string tmpl = std::string(base && *base ? base : "/tmp") + "/raylab-fuzz-XXXXXX";
        if (!mkdtemp(tmpl.data())) {
            std::perror("raylab fuzz: mkdtemp");
            std::abort();
        }
        std::atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(tempDir(), ec);
        });
        return std::filesystem::path(tmpl);
    }();
    return dir;
}

// Writes bytes to tempDir()/name and returns the path; a failure here is the harness's, so it aborts.
inline std::string writeFile(const std::string& name, const void* data, size_t size) {
    std::string path = (tempDir() / name).string();
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
        std::perror(("raylab fuzz: writing " + path).c_str());
        std::abort();
    }
    return path;
}
inline std::string writeFile(const std::string& name, const std::string& text) {
    return writeFile(name, text.data(), text.size());
}

// The parsers' documented errors are a normal outcome; std::bad_alloc is a finding (an unchecked size in the
// file). Mostly ASan or libFuzzer's -malloc_limit_mb report such an allocation before anything is thrown; this
// catches the rest, where the loader has not wrapped it (loadImage turns every std::exception into ImageError).
inline void rejected(const std::exception& e) {
    if (dynamic_cast<const std::bad_alloc*>(&e)) {
        std::fprintf(stderr, "raylab fuzz: allocation failure: %s\n", e.what());
        std::abort();
    }
}

// Warnings are an expected outcome of bad input; printing them would only slow the fuzzer down.
inline void quiet() { warningsQuiet() = true; }

// Files a fuzzed scene may name, next to the input: a textured triangle as OBJ and PLY, and a 2x2 texture as PFM
// and RGBE. No XML: the Mitsuba loader has no <include>, and the context is written from here, so a run needs
// nothing outside the binary.
inline void writeContext() {
    writeFile("mesh.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n");
    writeFile("mesh.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "property float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n");
    static const float texels[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    std::string pfm = "PF\n2 2\n-1\n";
    pfm.append(reinterpret_cast<const char*>(texels), sizeof(texels));  // little-endian, as the -1 says
    writeFile("tex.pfm", pfm);
    writeFile("tex.hdr", std::string("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 2\n") +
                             std::string("\x80\x40\x20\x81\x10\x20\x40\x82\x00\x00\x00\x00\xff\xff\xff\x80", 16));
}

}  // namespace rl::fuzz
