// Comparisons of whole renders shared by the mapping tests.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "render/settings.h"

namespace rl {

// Whether every estimator is bitwise independent of how it is inlined (RAYLAB_STRICT_FP, CMakeLists.txt).
constexpr bool kStrictFp = RAYLAB_STRICT_FP;

// The same counters (rays, shadow rays, NaN/Inf drops, and per iteration the connections and merges of the
// bidirectional algorithms) and the same image bit for bit: a mapping against its reference estimator.
inline void expectSameRender(const RenderResult& ref, const RenderResult& r, const std::string& what) {
    ASSERT_EQ(ref.image.rgb.size(), r.image.rgb.size());
    size_t differing = 0;
    for (size_t i = 0; i < ref.image.rgb.size(); ++i) differing += ref.image.rgb[i] != r.image.rgb[i];
    EXPECT_EQ(differing, 0u) << what << ": values differing from the reference renderer";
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
