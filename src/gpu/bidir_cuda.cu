// The bidirectional mappings (naive-bpt, lvc-bpt-sk/mk, ppm, sppm, pbpm, vcm-sk/mk) on the CUDA back end:
// the one BidirMappingIntegrator (render/mapping/bidir/bidir_runner.h) over GpuMappingBackend, which
// instantiates every kernel of bidir_sk.h and bidir_mk.h for the device.
#include "gpu/cuda_scene.h"
#include "gpu/mapping_backend.cuh"
#include "render/mapping/bidir/bidir_runner.h"

namespace rl {

namespace {

struct BidirMappingCuda : bidirmap::BidirMappingIntegrator<GpuMappingBackend, BvhTracer> {
    BidirMappingCuda(const BvhTracer& t, const SceneView& view, const Scene& scene, const RenderSettings& st)
        : bidirmap::BidirMappingIntegrator<GpuMappingBackend, BvhTracer>(t, view, st,
                                                                         pathTracerParams(scene, st).maxDepth) {}
};

}  // namespace

std::unique_ptr<Integrator> makeBidirMappingIntegratorCuda(const Scene& scene, const RenderSettings& st) {
    bidirmap::checkBidirFrame(scene.view(), st.mapping);
    return makeOnDevice<BidirMappingCuda>(scene, scene, st);
}

}  // namespace rl
