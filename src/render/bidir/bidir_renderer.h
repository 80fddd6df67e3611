// Host side of the bidirectional algorithms (lt, bpt, lvc-bpt, ppm, sppm,
// pbpm, vcm): one iteration = light pass (kernels in vcm_light.h), cache
// compaction and photon search build, camera pass (vcm_camera.h).
// docs/bidirectional.md describes the algorithms and the statistics.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace rl {

bool isBidirAlgorithm(const std::string& name);

// Pieces of the reference shared with its mappings (render/mapping/bidir_*.h), so they compute the same estimator:
// the parameters before and in iteration `it` (radius r_i = baseRadius / (it + 1)^((1 - alpha) / 2)),
// the photon grid named by --photon-grid, and the LVC-BPT preparation pass (10,000 light paths, thesis line 4101).
struct VcmParams;
enum class PhotonGridType : uint32_t;
VcmParams bidirBaseParams(const SceneView& view, const RenderSettings& st, uint32_t maxDepth);
VcmParams bidirIterationParams(const VcmParams& base, float baseRadius, float alpha, uint32_t it);
PhotonGridType photonGridType(const std::string& name);
constexpr uint32_t kLvcPreparationPaths = 10000;
constexpr uint32_t kLvcPreparationIteration = 0xfffffff0u;  // a key no rendering iteration uses

struct BidirTotals {
    uint64_t rays = 0, shadowRays = 0, dropped = 0;
};

// Renders single iterations; the estimate of iteration `it` depends only on (seed, it) and, for lvc-bpt / vcm,
// on the cache capacity (grown after an overflow), never on the thread count.
class BidirRenderer {
 public:
    BidirRenderer(const Scene& scene, const RenderSettings& settings);
    ~BidirRenderer();
    // This iteration's image alone (width * height * 3, overwritten).
    BidirIterationStats iterate(uint32_t it, std::vector<float>& frame);
    const BidirTotals& totals() const;
    double averageLightPathLength() const;  // lvc-bpt / vcm: from the preparation pass (else 0)
    int width() const;
    int height() const;

    struct Impl;

 private:
    std::unique_ptr<Impl> impl_;
};

// renderProgressive for the bidirectional algorithms.
RenderResult renderBidirProgressive(const Scene& scene, const RenderSettings& settings,
                                    const ProgressCallback& progress);

}  // namespace rl
