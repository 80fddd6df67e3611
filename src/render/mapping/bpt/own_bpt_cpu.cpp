// streaming-bpt and multi-bpt on the CPU back end over either ray caster.
#include "accel/ray_caster.h"
#include "render/integrators/cpu_integrators.h"
#include "render/mapping/bpt/own_bpt_integrator.h"
#include "render/mapping/cpu_backend.h"

namespace rl {

namespace {

template <class Tracer>
struct StreamingBptCpu : StreamingBptIntegrator<CpuMappingBackend, Tracer> {
    StreamingBptCpu(const Tracer& t, const Scene& scene, const RenderSettings& st)
        : StreamingBptIntegrator<CpuMappingBackend, Tracer>(t, scene.view(), st, pathTracerParams(scene, st).maxDepth) {
    }
};
template <class Tracer>
struct MultiBptCpu : MultiBptIntegrator<CpuMappingBackend, Tracer> {
    MultiBptCpu(const Tracer& t, const Scene& scene, const RenderSettings& st)
        : MultiBptIntegrator<CpuMappingBackend, Tracer>(t, scene.view(), st, pathTracerParams(scene, st).maxDepth) {}
};

}  // namespace

std::unique_ptr<Integrator> makeOwnBptMappingIntegratorCpu(const Scene& scene, const RenderSettings& st) {
    if (st.mapping.id == Mapping::StreamingBpt)
        return makeOverRayCaster<Integrator, StreamingBptCpu>(scene.view(), st.accel, scene, st);
    return makeOverRayCaster<Integrator, MultiBptCpu>(scene.view(), st.accel, scene, st);
}

}  // namespace rl
