// Settings of the BPT mappings shared by the CPU and CUDA back ends (no TBB, no CUDA headers).
#pragma once

#include <algorithm>

#include "render/bidir/vcm_common.h"
#include "render/settings.h"

namespace rl {

// --algo bpt's parameters (bidir/bidir_integrator.cpp, BidirMode::Bpt: connections, no merging).
inline VcmParams bptParams(const SceneView& v, const RenderSettings& st, uint32_t maxDepth) {
    VcmParams p;
    p.mode = BidirMode::Bpt;
    p.heuristic = st.heuristic;
    p.maxDepth = maxDepth;
    p.seed = st.seed;
    p.useVC = true;
    p.useVM = false;
    p.numLightPaths = float(v.camera.width) * float(v.camera.height);
    p.pixelsPerUnitArea = p.numLightPaths / v.camera.imagePlaneArea();
    return p;
}

}  // namespace rl
