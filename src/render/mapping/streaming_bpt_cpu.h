// The CPU back end of the BPT mappings (render/mapping/cpu_backend.h) and the
// renderer's implementation interface, shared by mapping_streaming_bpt.cpp and
// mapping_multi_bpt.cpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "render/bidir/vcm_common.h"
#include "render/mapping/cpu_backend.h"
#include "render/mapping/streaming_bpt_params.h"
#include "render/mapping/streaming_bpt_renderer.h"

namespace rl {

using CpuBptBackend = CpuMappingBackend;

struct BptMappingRenderer::Impl {
    virtual ~Impl() = default;
    virtual void iterate(uint32_t it, std::vector<float>& frame) = 0;
    virtual MappingStats stats() const = 0;
    int width = 0, height = 0;
};

std::unique_ptr<BptMappingRenderer::Impl> makeMultiBptImpl(const Scene& scene, const RenderSettings& st);

}  // namespace rl
