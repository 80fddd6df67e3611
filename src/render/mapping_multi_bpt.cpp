// multi-bpt on the CPU back end (thesis MultiBPT, multi_bpt_kernels.h).
#include <stdexcept>

#include "render/mapping/multi_bpt_driver.h"
#include "render/mapping/pt_driver.h"
#include "render/mapping/streaming_bpt_cpu.h"

namespace rl {

namespace {

template <class Tracer>
struct MultiBptImpl : CpuBptImpl<Tracer, MultiBptRunner<CpuBptBackend>> {
    MultiBptImpl(const SceneView& v, const Tracer& t, const RenderSettings& st, uint32_t maxDepth)
        : CpuBptImpl<Tracer, MultiBptRunner<CpuBptBackend>>("multi-bpt", v, t, st, maxDepth) {
        const uint32_t samples = uint32_t(this->width) * uint32_t(this->height);
        this->kernelCount = 2;  // regenerate, extend (extend:light / extend:camera split extend's lanes)
        this->runner = std::make_unique<MultiBptRunner<CpuBptBackend>>(this->backend, samples, this->pool);
        this->backend.memory.push_back({"film (float)", uint64_t(samples) * 12});
    }
};

}  // namespace

std::unique_ptr<BptMappingRenderer::Impl> makeMultiBptImpl(const Scene& scene, const RenderSettings& st) {
    return makeCpuBptImpl<MultiBptImpl>(scene, st);
}

}  // namespace rl
