// The bidirectional mappings (naive-bpt, lvc-bpt-sk/mk, ppm, sppm, pbpm, vcm-sk/mk) on the CPU back end.
#include "accel/ray_caster.h"
#include "render/integrators/cpu_integrators.h"
#include "render/mapping/bidir/bidir_runner.h"
#include "render/mapping/cpu_backend.h"

namespace rl {

namespace {

template <class Tracer>
struct BidirMappingCpu : bidirmap::BidirMappingIntegrator<CpuMappingBackend, Tracer> {
    BidirMappingCpu(const Tracer& t, const Scene& scene, const RenderSettings& st)
        : bidirmap::BidirMappingIntegrator<CpuMappingBackend, Tracer>(t, scene.view(), st,
                                                                      pathTracerParams(scene, st).maxDepth) {}
};

}  // namespace

std::unique_ptr<Integrator> makeBidirMappingIntegratorCpu(const Scene& scene, const RenderSettings& st) {
    bidirmap::checkBidirFrame(scene.view(), st.mapping);
    return makeOverRayCaster<Integrator, BidirMappingCpu>(scene.view(), st.accel, scene, st);
}

}  // namespace rl
