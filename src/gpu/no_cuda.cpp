// The CUDA entry points of a build without nvcc: --device cuda is a clear error, not a missing symbol.
#include "gpu/cuda_integrators.h"

namespace rl {

namespace {
constexpr const char* kNoCuda =
    "--device cuda: this raylab was built without the CUDA back end (nvcc was not found when it was configured)";
}

std::unique_ptr<Integrator> makeCudaIntegrator(const Scene&, const RenderSettings&) {
    throw DeviceUnavailable(kNoCuda);
}
std::string cudaDeviceDescription() { throw DeviceUnavailable(kNoCuda); }

}  // namespace rl
