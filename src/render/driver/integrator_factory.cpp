// The catalog's factory: which integrator runs an algorithm, a mapping and a device (render/integrator.h).
#include "gpu/cuda_integrators.h"
#include "render/integrator.h"
#include "render/integrators/cpu_integrators.h"

namespace rl {

std::unique_ptr<Integrator> makeIntegrator(const Scene& scene, const RenderSettings& st) {
    if (!scene.finalized()) throw std::invalid_argument("the scene is not finalized");
    if (scene.camera.width <= 0 || scene.camera.height <= 0) throw std::invalid_argument("empty image");
    if (st.device == Device::Cuda) return makeCudaIntegrator(scene, st);
    const MappingFamily family = st.mapping.id == Mapping::None ? MappingFamily::None : info(st.mapping.id).family;
    switch (family) {
        case MappingFamily::None:
            return info(algorithmOf(st)).bidirectional ? makeBidirIntegrator(scene, st) : makePtIntegrator(scene, st);
        case MappingFamily::Pt:
            return makePtMappingIntegratorCpu(scene, st);
        case MappingFamily::Bidir:
            return makeBidirMappingIntegratorCpu(scene, st);
        case MappingFamily::OwnBpt:
            return makeOwnBptMappingIntegratorCpu(scene, st);
    }
    throw std::invalid_argument("no integrator for these settings");
}

}  // namespace rl
