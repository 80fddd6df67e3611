// streaming-bpt and multi-bpt (render/mapping/streaming_bpt_*.h, multi_bpt_*.h) on the CUDA back end:
// the same kernels and host drivers as on the CPU, over raylab's BVH in device memory. Plain C++ interface.
#pragma once

#include "gpu/mapping_pt.h"
#include "render/renderer.h"

namespace rl {

// `iterations` BPT iterations (frames of W x H pairs) of st.mapping.name (streaming-bpt | multi-bpt).
// Throws GpuUnavailable without a device, std::invalid_argument for bad settings.
GpuMappingResult renderStreamingBptMappingGpu(const Scene& scene, const RenderSettings& st, uint32_t iterations);

}  // namespace rl
