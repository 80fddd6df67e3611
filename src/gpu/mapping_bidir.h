// The bidirectional mappings naive-bpt, lvc-bpt-sk, lvc-bpt-mk, ppm, sppm, pbpm, vcm-sk, vcm-mk
// (render/mapping/bidir_sk.h, bidir_mk.h) on the CUDA back end: the CPU's kernels and the CPU runner's
// host schedule (render/mapping/bidir_cpu_runner.h), over raylab's BVH in device memory. Plain C++ interface.
#pragma once

#include "gpu/mapping_pt.h"
#include "render/renderer.h"

namespace rl {

// `iterations` iterations (frames of W x H light and camera paths) of st.mapping.name with st.algorithm
// its catalog algorithm. Throws GpuUnavailable without a device, std::invalid_argument for bad settings.
GpuMappingResult renderBidirMappingGpu(const Scene& scene, const RenderSettings& st, uint32_t iterations);

}  // namespace rl
