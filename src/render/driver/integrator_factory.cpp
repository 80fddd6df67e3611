// The catalog's factory: which integrator runs an algorithm, a mapping and a device (render/integrator.h).
#include "gpu/cuda_integrators.h"
#include "render/integrator.h"
#include "render/integrators/cpu_integrators.h"
#include "vpl/vpl_integrator.h"

namespace rl {

std::unique_ptr<Integrator> makeIntegrator(const Scene& scene, const RenderSettings& st) {
    if (!scene.finalized()) throw std::invalid_argument("the scene is not finalized");
    if (scene.camera.width <= 0 || scene.camera.height <= 0) throw std::invalid_argument("empty image");
    // validateSettings has checked that the catalog runs this algorithm or mapping on this device.
    const bool cuda = st.device == Device::Cuda;
    const MappingFamily family = st.mapping.id == Mapping::None ? MappingFamily::None : info(st.mapping.id).family;
    switch (family) {
        case MappingFamily::None:
            if (info(algorithmOf(st)).manyLight) return makeManyLightIntegrator(scene, st);
            if (cuda) return makePtIntegratorCuda(scene, st);  // the catalog's only CUDA reference renderer
            return info(algorithmOf(st)).bidirectional ? makeBidirIntegrator(scene, st) : makePtIntegrator(scene, st);
        case MappingFamily::Pt:
            return cuda ? makePtMappingIntegratorCuda(scene, st) : makePtMappingIntegratorCpu(scene, st);
        case MappingFamily::Bidir:
            // Their light lanes keep one camera splat per vertex (bidir_sk.h); a wider filter's splats would
            // overflow it and be lost, so the mappings that connect to the camera refuse it rather than bias.
            if (!scene.camera.filter.isUnitBox() && info(st.mapping.id).algorithm != Algorithm::Ppm &&
                info(st.mapping.id).algorithm != Algorithm::Sppm && info(st.mapping.id).algorithm != Algorithm::Pbpm)
                throw std::invalid_argument(std::string("--mapping ") + nameOf(st.mapping.id) +
                                            " renders with the box filter only: add --filter box (the filter is " +
                                            nameOf(scene.camera.filter.type) + ")");
            return cuda ? makeBidirMappingIntegratorCuda(scene, st) : makeBidirMappingIntegratorCpu(scene, st);
        case MappingFamily::OwnBpt:
            return cuda ? makeOwnBptMappingIntegratorCuda(scene, st) : makeOwnBptMappingIntegratorCpu(scene, st);
    }
    throw std::invalid_argument("no integrator for these settings");
}

}  // namespace rl
