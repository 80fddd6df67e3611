// streaming-bpt and multi-bpt on the CUDA back end: the one OwnBptIntegrator
// (render/mapping/bpt/own_bpt_integrator.h) over GpuMappingBackend; the prefix
// sum of StreamingBPT's connection stage is thrust::exclusive_scan on the
// device, the frame takes atomicAdds (bidir/subpath_steps.h).
#include "gpu/cuda_scene.h"
#include "gpu/mapping_backend.cuh"
#include "render/mapping/bpt/own_bpt_integrator.h"

namespace rl {

namespace {

template <template <class, class> class I>
struct OwnBptCuda : I<GpuMappingBackend, BvhTracer> {
    OwnBptCuda(const BvhTracer& t, const SceneView& view, const Scene& scene, const RenderSettings& st)
        : I<GpuMappingBackend, BvhTracer>(t, view, st, pathTracerParams(scene, st).maxDepth) {}
};

}  // namespace

std::unique_ptr<Integrator> makeOwnBptMappingIntegratorCuda(const Scene& scene, const RenderSettings& st) {
    if (st.mapping.id == Mapping::StreamingBpt)
        return makeOnDevice<OwnBptCuda<StreamingBptIntegrator>>(scene, scene, st);
    return makeOnDevice<OwnBptCuda<MultiBptIntegrator>>(scene, scene, st);
}

}  // namespace rl
