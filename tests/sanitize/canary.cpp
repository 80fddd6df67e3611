// The sanitizer builds' negative control (scripts/sanitize): each mode commits the bug its sanitizer must
// report, through the code paths raylab's tests use (a TBB parallelFor for the race), so a configuration that
// silently checks nothing (an uninstrumented TBB hiding a race, a suppression too broad, a missing flag)
// fails the run instead of passing it.
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/parallel.h"

int main(int argc, char** argv) {
    const char* mode = argc > 1 ? argv[1] : "";
    if (std::strcmp(mode, "race") == 0) {
        long sum = 0;  // every chunk adds to it unsynchronised
        rl::parallelFor(
            1 << 16, [&](int64_t i) { sum += i; }, 16);
        std::printf("%ld\n", sum);
    } else if (std::strcmp(mode, "overflow") == 0) {
        std::vector<int> v(10, 1);
        volatile int index = 10;  // one past the end
        std::printf("%d\n", v.data()[index]);
    } else if (std::strcmp(mode, "undefined") == 0) {
        volatile int big = 2147483647;
        std::printf("%d\n", big + 1);  // signed overflow
    } else {
        std::fprintf(stderr, "usage: canary race|overflow|undefined\n");
        return 2;
    }
    return 0;
}
