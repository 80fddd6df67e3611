// Runs the `raylab` binary under test (RAYLAB_BINARY) as a user would, capturing its output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

struct RunResult {
    int exitCode = -1;
    std::string output;  // stdout and stderr
};

inline RunResult runRaylab(const std::string& args) {
    std::string cmd = std::string(RAYLAB_BINARY) + " " + args + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
    int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

// A folder of this test process under the system's temporary folder, created: <tmp>/raylab_<what>_<pid>.
inline std::filesystem::path processTempDir(const std::string& what) {
    std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("raylab_" + what + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
}

// A file's bytes ("" when it cannot be read), for bit-for-bit comparisons of outputs.
inline std::string fileBytes(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}
