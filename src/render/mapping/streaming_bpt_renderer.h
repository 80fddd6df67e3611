// The BPT mappings that compute estimators of their own (thesis 4.4.2):
// streaming-bpt (van Antwerpen's StreamingBPT) and multi-bpt (MultiBPT) on
// the CPU back end; docs/mappings.md.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace rl {

bool isStreamingBptMapping(const std::string& name);  // streaming-bpt or multi-bpt

// One frame = one BPT iteration of W x H samples (pairs); the estimate of iteration `it` depends only on
// (seed, it). Statistics accumulate over the iterations rendered.
class BptMappingRenderer {
 public:
    BptMappingRenderer(const Scene& scene, const RenderSettings& settings);
    ~BptMappingRenderer();
    void iterate(uint32_t it, std::vector<float>& frame);  // width * height * 3, overwritten
    MappingStats stats() const;
    uint64_t rays() const;
    uint64_t shadowRays() const;
    int width() const;
    int height() const;

    struct Impl;

 private:
    std::unique_ptr<Impl> impl_;
};

// renderProgressive for --algo bpt --mapping streaming-bpt | multi-bpt.
RenderResult renderStreamingBptMapping(const Scene& scene, const RenderSettings& settings,
                                       const ProgressCallback& progress);

}  // namespace rl
