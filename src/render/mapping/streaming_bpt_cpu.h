// The CPU back end of the BPT mappings (render/mapping/cpu_backend.h) and the
// renderer's implementation interface, shared by mapping_streaming_bpt.cpp and
// mapping_multi_bpt.cpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "render/bidir/vcm_common.h"
#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "render/mapping/cpu_backend.h"
#include "render/mapping/pt_driver.h"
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

// What both BPT mappings keep on the CPU back end: the scene, the ray caster, BPT's
// parameters and a runner (StreamingBptRunner / MultiBptRunner) over CpuBptBackend.
// A mapping derives, builds `runner` in its constructor and may add to stats().
template <class Tracer, class Runner>
struct CpuBptImpl : BptMappingRenderer::Impl {
    const char* name;
    SceneView view;
    Tracer tracer;
    VcmParams params;
    CpuBptBackend backend;
    uint32_t pool = 0;
    uint32_t kernelCount = 0;  // 0: one per kernel name (multi-bpt's names include per-side views)
    std::unique_ptr<Runner> runner;
    uint64_t frames = 0;

    CpuBptImpl(const char* mappingName, const SceneView& v, const Tracer& t, const RenderSettings& st,
               uint32_t maxDepth)
        : name(mappingName), view(v), tracer(t), params(bptParams(v, st, maxDepth)) {
        width = v.camera.width;
        height = v.camera.height;
        pool = bptPoolSize(st.mapping, uint32_t(width) * uint32_t(height));
    }
    void iterate(uint32_t it, std::vector<float>& frame) override {
        frame.assign(size_t(width) * height * 3, 0.f);
        runner->frame(view, params, it, frame.data(), tracer);
        ++frames;
    }
    MappingStats stats() const override {
        MappingStats ms;
        ms.mapping = name;
        ms.kernelCount = kernelCount ? kernelCount : uint32_t(runner->kNames.size());
        ms.pathsPerFrame = uint64_t(width) * height;
        ms.poolSize = pool;
        ms.frames = frames;
        ms.memory = backend.memory;
        for (const auto& m : ms.memory) ms.memoryBytes += m.second;
        ms.liveAfterStep = runner->liveAfterStep();
        collectMappingStats(runner->kNames, runner->launches(), backend.records(), ms);
        return ms;
    }
};

// Impl<Tracer>(view, tracer, settings, maxDepth) over the ray caster st.accel names, which it owns.
template <template <class> class Impl>
std::unique_ptr<BptMappingRenderer::Impl> makeCpuBptImpl(const Scene& scene, const RenderSettings& st) {
    SceneView view = scene.view();
    const uint32_t maxDepth = pathTracerParams(scene, st).maxDepth;
    if (st.accel == "embree") {
        struct E : Impl<EmbreeTracer> {
            std::unique_ptr<EmbreeScene> owner;
            E(std::unique_ptr<EmbreeScene> o, const SceneView& v, const RenderSettings& s, uint32_t d)
                : Impl<EmbreeTracer>(v, o->tracer(), s, d), owner(std::move(o)) {}
        };
        return std::make_unique<E>(std::make_unique<EmbreeScene>(view), view, st, maxDepth);
    }
    if (st.accel == "bvh") {
        struct Bv : Impl<BvhTracer> {
            std::unique_ptr<Bvh> owner;
            Bv(std::unique_ptr<Bvh> o, const SceneView& v, const RenderSettings& s, uint32_t d)
                : Impl<BvhTracer>(v, BvhTracer{o->view()}, s, d), owner(std::move(o)) {}
        };
        return std::make_unique<Bv>(std::make_unique<Bvh>(buildBvh(view)), view, st, maxDepth);
    }
    throw std::invalid_argument("unknown accelerator '" + st.accel + "' (embree, bvh)");
}

std::unique_ptr<BptMappingRenderer::Impl> makeMultiBptImpl(const Scene& scene, const RenderSettings& st);

}  // namespace rl
