// The domains of raylab's numeric options, as CLI11 validators: a value outside its stated domain is refused
// where it enters, naming the option (CLI11 prefixes the option's name), and the domain appears in --help.
// CLI11 itself refuses what its conversion cannot represent (a negative or too large value for an unsigned
// option, text for a number).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace rl {

// A finite number in [lo, hi], or (lo, hi] with openLow. Rejects nan, inf and trailing text.
inline CLI::Validator finiteIn(double lo, double hi, bool openLow = false) {
    char desc[96];
    std::snprintf(desc, sizeof desc, "%s%g, %g]", openLow ? "(" : "[", lo, hi);
    const std::string domain = desc;
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(s.c_str(), &end);
            const bool parsed = !s.empty() && end && *end == '\0';
            if (!parsed || !std::isfinite(v) || (openLow ? !(v > lo) : !(v >= lo)) || !(v <= hi))
                return "must be a number in " + domain + ", got '" + s + "'";
            return std::string();
        },
        domain);
}

// An integer in [lo, hi] (for options whose type would silently accept other values).
inline CLI::Validator integerIn(long long lo, long long hi) {
    const std::string domain = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long long v = std::strtoll(s.c_str(), &end, 10);
            if (s.empty() || !end || *end != '\0' || errno == ERANGE || v < lo || v > hi)
                return "must be an integer in " + domain + ", got '" + s + "'";
            return std::string();
        },
        domain);
}

// An output that cannot be written is an error before the work, not after it: opened for appending (and
// removed again if it did not exist), so nothing is left behind.
inline void checkWritable(const std::string& path, const char* option) {
    if (path.empty()) return;
    const bool existed = std::ifstream(path).good();
    std::ofstream probe(path, std::ios::app);
    if (!probe) throw std::invalid_argument(std::string(option) + " '" + path + "': cannot write there");
    probe.close();
    if (!existed) std::remove(path.c_str());
}

// Worker threads: 0 (all cores) to 4096.
inline CLI::Validator threadCount() { return integerIn(0, 4096); }

}  // namespace rl
