// The CPU integrators the catalog's factory (render/driver/integrator_factory.cpp) chooses from; each is
// prepared for the scene and settings (validated) by its constructor.
#pragma once

#include <memory>

#include "render/integrator.h"

namespace rl {

// pt, eye: one path per pixel per iteration (integrators/pt_integrator.cpp).
std::unique_ptr<Integrator> makePtIntegrator(const Scene& scene, const RenderSettings& settings);
// lt, bpt, lvc-bpt, ppm, sppm, pbpm, vcm (bidir/bidir_integrator.cpp).
std::unique_ptr<Integrator> makeBidirIntegrator(const Scene& scene, const RenderSettings& settings);
// The mappings on the CPU back end: PT (mapping/pt), the reference bidirectional estimators
// (mapping/bidir) and the thesis's own BPT estimators streaming-bpt, multi-bpt (mapping/bpt).
std::unique_ptr<Integrator> makePtMappingIntegratorCpu(const Scene& scene, const RenderSettings& settings);
std::unique_ptr<Integrator> makeBidirMappingIntegratorCpu(const Scene& scene, const RenderSettings& settings);
std::unique_ptr<Integrator> makeOwnBptMappingIntegratorCpu(const Scene& scene, const RenderSettings& settings);

}  // namespace rl
