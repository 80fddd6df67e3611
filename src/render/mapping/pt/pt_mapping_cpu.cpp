// The PT mappings on the CPU back end (render/mapping/cpu_backend.h) over either ray caster.
#include "accel/ray_caster.h"
#include "render/integrators/cpu_integrators.h"
#include "render/mapping/cpu_backend.h"
#include "render/mapping/pt/pt_mapping_integrator.h"

namespace rl {

namespace {

template <class Tracer>
struct PtMappingCpu : PtMappingIntegrator<CpuMappingBackend, Tracer> {
    PtMappingCpu(const Tracer& t, const Scene& scene, const RenderSettings& st)
        : PtMappingIntegrator<CpuMappingBackend, Tracer>(t, scene.view(), pathTracerParams(scene, st), st.mapping,
                                                         st.iterations) {}
};

}  // namespace

std::unique_ptr<Integrator> makePtMappingIntegratorCpu(const Scene& scene, const RenderSettings& st) {
    return makeOverRayCaster<Integrator, PtMappingCpu>(scene.view(), st.accel, scene, st);
}

}  // namespace rl
