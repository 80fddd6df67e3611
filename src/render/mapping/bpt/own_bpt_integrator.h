// The BPT mappings that compute estimators of their own (thesis 4.4.2):
// streaming-bpt (van Antwerpen's StreamingBPT, streaming_bpt/pt_runner.h) and
// multi-bpt (MultiBPT, multi_bpt/pt_runner.h), as one integrator written once
// over the back end B. A frame is one BPT iteration of W x H samples (pairs);
// its estimate depends only on (seed, iteration). docs/mappings.md.
#pragma once

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

#include "render/integrator.h"
#include "render/mapping/bpt/multi_bpt_driver.h"
#include "render/mapping/bpt/streaming_bpt_driver.h"
#include "render/mapping/bpt/streaming_bpt_params.h"
#include "render/mapping/pt/pt_runner.h"

namespace rl {

template <class B, class Tracer, class Runner>
class OwnBptIntegrator : public Integrator {
 public:
    static constexpr bool kStreaming = std::is_same_v<Runner, StreamingBptRunner<B>>;

    // view: the scene as the kernels see it (device pointers on a GPU).
    OwnBptIntegrator(const Tracer& tracer, const SceneView& view, const RenderSettings& st, uint32_t maxDepth)
        : tracer_(tracer), view_(view), params_(bptParams(view, st, maxDepth)), mapping_(st.mapping.id) {
        const uint32_t pairs = uint32_t(view.camera.width) * uint32_t(view.camera.height);
        if (st.mapping.pathsPerFrame && st.mapping.pathsPerFrame != pairs)
            throw std::invalid_argument(std::string("--paths-per-frame: a frame of ") + nameOf(mapping_) +
                                        " is one BPT iteration, width x height = " + std::to_string(pairs) + " paths");
        if constexpr (kStreaming) {
            // A sub-path stores at most maxDepth - 1 vertices (the sub-path steps end there): L. Each thread
            // keeps both sub-paths' vertices, the vertex store 2 S L B of thesis Table 4.2.
            const uint32_t maxVertices = std::max(1u, maxDepth - 1);
            pool_ = lanePool(st.mapping, pairs, 2.0 * maxVertices * VertexSlots::kBytes,
                             "vertex store at --max-depth " + std::to_string(maxDepth));
            if (uint64_t(pool_) * maxVertices >= (uint64_t(1) << 31))
                throw std::invalid_argument("streaming-bpt: " + std::to_string(pool_) + " threads x " +
                                            std::to_string(maxVertices) +
                                            " vertices exceed 32-bit slot indices: lower --pool-size or --max-depth");
            runner_ = std::make_unique<Runner>(backend_, pairs, pool_, maxVertices);
        } else {
            pool_ = lanePool(st.mapping, pairs, 4.0 * (6 + 2 * SubpathSlots::kWords + VertexSlots::kWords + 2),
                             "sub-path state");
            runner_ = std::make_unique<Runner>(backend_, pairs, pool_);
        }
        frame_ = backend_.allocFloats(size_t(pairs) * 3, "film (float)");
    }

    void iterate(uint32_t it, Film& film, RenderStats& stats) override {
        backend_.zeroFloats(frame_, film.sum.size());
        runner_->frame(view_, params_, it, frame_, tracer_);
        backend_.addFrame(frame_, film);
        film.paths += film.pixels();
        stats.rays = stats.shadowRays = 0;
        for (const LaunchRecord& r : backend_.records()) stats.rays += r.rays, stats.shadowRays += r.shadowRays;
    }

    void finish(RenderStats& stats) override {
        MappingStats& ms = stats.mapping;
        ms.mapping = nameOf(mapping_);
        // multi-bpt: regenerate, extend (extend:light / extend:camera split extend's lanes).
        ms.kernelCount = kStreaming ? uint32_t(Runner::kNames.size()) : 2;
        ms.pathsPerFrame = uint64_t(view_.camera.width) * uint64_t(view_.camera.height);
        ms.poolSize = pool_;
        ms.frames = stats.iterations;
        ms.memory = backend_.memory;
        for (const auto& m : ms.memory) ms.memoryBytes += m.second;
        ms.liveAfterStep = runner_->liveAfterStep();
        if constexpr (kStreaming) ms.connectionStages = runner_->stages();
        collectMappingStats(Runner::kNames, runner_->launches(), backend_.records(), ms);
    }

 private:
    Tracer tracer_;
    SceneView view_;
    VcmParams params_;
    Mapping mapping_;
    uint32_t pool_ = 0;
    B backend_;
    std::unique_ptr<Runner> runner_;
    float* frame_ = nullptr;  // this iteration's image, in back-end memory
};

template <class B, class Tracer>
using StreamingBptIntegrator = OwnBptIntegrator<B, Tracer, StreamingBptRunner<B>>;
template <class B, class Tracer>
using MultiBptIntegrator = OwnBptIntegrator<B, Tracer, MultiBptRunner<B>>;

}  // namespace rl
