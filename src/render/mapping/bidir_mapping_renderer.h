// The progressive loop of the bidirectional mappings on the CPU back end
// (render/mapping_bidir_cpu.cpp, kernels in bidir_sk.h and bidir_mk.h; docs/mappings.md).
#pragma once

#include <string>

#include "render/renderer.h"

namespace rl {

// naive-bpt, lvc-bpt-sk, lvc-bpt-mk, ppm, sppm, pbpm, vcm-sk, vcm-mk.
bool isBidirMapping(const std::string& name);

// renderProgressive with st.mapping one of them: a frame is one iteration of the reference (width x height
// light and camera paths), so the image is the reference's bit for bit; stats.mapping has the SIMT counters.
RenderResult renderBidirMapping(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress);

}  // namespace rl
