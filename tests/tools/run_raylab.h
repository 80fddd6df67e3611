// Runs the `raylab` binary under test (RAYLAB_BINARY) as a user would, capturing its output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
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
