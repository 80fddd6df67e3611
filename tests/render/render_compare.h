// Comparisons of whole renders shared by the mapping tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "render/settings.h"

namespace rl {

// Whether every estimator is bitwise independent of how it is inlined (RAYLAB_STRICT_FP, CMakeLists.txt).
constexpr bool kStrictFp = RAYLAB_STRICT_FP;

// The same counters (rays, shadow rays, NaN/Inf drops, and per iteration the connections and merges of the
// bidirectional algorithms) and the same image: a mapping against its reference estimator. `bitwise`: bit for
// bit; else within the rounding that fused multiply-adds placed by the compiler's inlining change (a value's
// float products and sums, each rounded once more or less: far below 1e-4 relative; a path that branched
// differently would change the ray counts and, being a whole different sample, exceed it).
inline void expectSameRender(const RenderResult& ref, const RenderResult& r, const std::string& what,
                             bool bitwise = true) {
    ASSERT_EQ(ref.image.rgb.size(), r.image.rgb.size());
    size_t differing = 0;
    for (size_t i = 0; i < ref.image.rgb.size(); ++i) {
        const float a = ref.image.rgb[i], b = r.image.rgb[i];
        differing += bitwise ? a != b : !(std::fabs(a - b) <= 1e-4f * (std::fabs(a) + std::fabs(b)) + 1e-7f);
    }
    EXPECT_EQ(differing, 0u) << what << ": values differing from the reference renderer"
                             << (bitwise ? "" : " beyond rounding");
    EXPECT_EQ(ref.stats.rays, r.stats.rays) << what;
    EXPECT_EQ(ref.stats.shadowRays, r.stats.shadowRays) << what;
    EXPECT_EQ(ref.stats.droppedSamples, r.stats.droppedSamples) << what;
    ASSERT_EQ(ref.stats.bidir.size(), r.stats.bidir.size()) << what;
    for (size_t i = 0; i < ref.stats.bidir.size(); ++i) {
        EXPECT_EQ(ref.stats.bidir[i].connections, r.stats.bidir[i].connections) << what;
        EXPECT_EQ(ref.stats.bidir[i].merges, r.stats.bidir[i].merges) << what;
    }
}

}  // namespace rl
