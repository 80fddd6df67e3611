// multi-bpt on the CPU back end (thesis MultiBPT, multi_bpt_kernels.h).
#include <stdexcept>

#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"
#include "render/mapping/multi_bpt_driver.h"
#include "render/mapping/pt_driver.h"
#include "render/mapping/streaming_bpt_cpu.h"

namespace rl {

namespace {

template <class Tracer>
struct MultiBptImpl : BptMappingRenderer::Impl {
    SceneView view;
    Tracer tracer;
    VcmParams params;
    CpuBptBackend backend;
    uint32_t pool = 0;
    std::unique_ptr<MultiBptRunner<CpuBptBackend>> runner;
    uint64_t frames = 0;

    MultiBptImpl(const SceneView& v, const Tracer& t, const RenderSettings& st, uint32_t maxDepth)
        : view(v), tracer(t), params(bptParams(v, st, maxDepth)) {
        width = v.camera.width;
        height = v.camera.height;
        const uint32_t samples = uint32_t(width) * uint32_t(height);
        pool = bptPoolSize(st.mapping, samples);
        runner = std::make_unique<MultiBptRunner<CpuBptBackend>>(backend, samples, pool);
        backend.memory.push_back({"film (float)", uint64_t(samples) * 12});
    }
    void iterate(uint32_t it, std::vector<float>& frame) override {
        frame.assign(size_t(width) * height * 3, 0.f);
        runner->frame(view, params, it, frame.data(), tracer);
        ++frames;
    }
    MappingStats stats() const override {
        MappingStats ms;
        ms.mapping = "multi-bpt";
        ms.kernelCount = 2;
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

}  // namespace

std::unique_ptr<BptMappingRenderer::Impl> makeMultiBptImpl(const Scene& scene, const RenderSettings& st) {
    SceneView view = scene.view();
    const uint32_t maxDepth = pathTracerParams(scene, st).maxDepth;
    if (st.accel == "embree") {
        struct E : MultiBptImpl<EmbreeTracer> {
            std::unique_ptr<EmbreeScene> owner;
            E(std::unique_ptr<EmbreeScene> o, const SceneView& v, const RenderSettings& s, uint32_t d)
                : MultiBptImpl<EmbreeTracer>(v, o->tracer(), s, d), owner(std::move(o)) {}
        };
        return std::make_unique<E>(std::make_unique<EmbreeScene>(view), view, st, maxDepth);
    }
    if (st.accel == "bvh") {
        struct Bv : MultiBptImpl<BvhTracer> {
            std::unique_ptr<Bvh> owner;
            Bv(std::unique_ptr<Bvh> o, const SceneView& v, const RenderSettings& s, uint32_t d)
                : MultiBptImpl<BvhTracer>(v, BvhTracer{o->view()}, s, d), owner(std::move(o)) {}
        };
        return std::make_unique<Bv>(std::make_unique<Bvh>(buildBvh(view)), view, st, maxDepth);
    }
    throw std::invalid_argument("unknown accelerator '" + st.accel + "' (embree, bvh)");
}

}  // namespace rl
