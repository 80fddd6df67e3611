// The kernels of the bidirectional mappings (render/mapping/bidir_sk.h,
// bidir_mk.h) on GpuWarp, compiled for the device so that CI checks that
// they stay device code (no host-only calls, no recursion). Their GPU host
// side (the driver of render/mapping/bidir_cpu_runner.h over device memory)
// does not exist yet: docs/mappings.md.
#include "accel/bvh.h"
#include "gpu/mapping_warp.cuh"
#include "render/mapping/bidir_mk.h"

namespace rl {

template <class K>
__global__ void bidirWarpKernel(K k, uint32_t lanes, BvhTracer tracer) {
    GpuWarp w{blockIdx.x * blockDim.x + threadIdx.x, lanes};
    k.run(w, tracer);
}

template __global__ void bidirWarpKernel(NaiveBptKernel<BvhTracer>, uint32_t, BvhTracer);
template __global__ void bidirWarpKernel(PersistentPassKernel<BvhTracer>, uint32_t, BvhTracer);
template __global__ void bidirWarpKernel(PreparationKernel<BvhTracer>, uint32_t, BvhTracer);
template __global__ void bidirWarpKernel(MkExtendKernel<BvhTracer>, uint32_t, BvhTracer);
template __global__ void bidirWarpKernel(MkConnectKernel<BvhTracer>, uint32_t, BvhTracer);
template __global__ void bidirWarpKernel(MkShadowKernel<BvhTracer>, uint32_t, BvhTracer);
template __global__ void bidirWarpKernel(MkMergeKernel<BvhTracer>, uint32_t, BvhTracer);

}  // namespace rl
