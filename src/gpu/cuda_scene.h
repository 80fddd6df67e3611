// A scene on the device for the CUDA integrators: raylab's BVH built on the
// host over the same view the CPU back end uses, then the scene arrays and
// the BVH copied to device memory (DeviceScene). WithCudaScene<I> owns it and
// constructs integrator I over its tracer and device view, so the device
// memory lives exactly as long as the integrator.
#pragma once

#include <memory>
#include <utility>

#include "accel/bvh_builder.h"
#include "gpu/cuda_integrators.h"
#include "gpu/device_scene.h"
#include "render/integrator.h"

namespace rl {

// Throws DeviceUnavailable without a usable GPU, then creates the CUDA context (cuda_integrators.cu).
void prepareCudaDevice();

struct CudaScene {
    Bvh bvh;
    DeviceScene device;
    explicit CudaScene(const Scene& scene) : bvh(buildBvh(scene.view())), device(scene, bvh) {}
    BvhTracer tracer() const { return BvhTracer{device.bvh()}; }
};

struct CudaSceneOwner {
    std::unique_ptr<CudaScene> cuda;
};

// I(tracer, deviceView, args...), constructed after (and destroyed before) the device scene it reads.
template <class I>
struct WithCudaScene : CudaSceneOwner, I {
    template <class... Args>
    WithCudaScene(std::unique_ptr<CudaScene> c, Args&&... args)
        : CudaSceneOwner{std::move(c)}, I(cuda->tracer(), cuda->device.view(), std::forward<Args>(args)...) {}
};

// Every CUDA integrator is made here: the device checked, the scene uploaded, then I constructed over it.
template <class I, class... Args>
std::unique_ptr<Integrator> makeOnDevice(const Scene& scene, Args&&... args) {
    prepareCudaDevice();
    return std::make_unique<WithCudaScene<I>>(std::make_unique<CudaScene>(scene), std::forward<Args>(args)...);
}

}  // namespace rl
