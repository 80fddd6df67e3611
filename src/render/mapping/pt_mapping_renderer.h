// The progressive loop of the PT mappings on the CPU back end (mapping_cpu.cpp).
#pragma once

#include "render/renderer.h"

namespace rl {

// renderProgressive with st.mapping set and st.algorithm == "pt": frames of
// st.mapping.pathsPerFrame paths until st.iterations paths per pixel (or the
// time) are done; stats.iterations counts frames, stats.mapping the SIMT counters.
RenderResult renderPtMapping(const Scene& scene, const RenderSettings& st, const ProgressCallback& progress);

}  // namespace rl
