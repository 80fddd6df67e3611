// gpuParallelFor: the CUDA launcher of the kernel model, the counterpart of
// rl::parallelFor (core/parallel.h). The body, a __device__ (extended) lambda
// or functor, is called once for every index in [0, count). As on the CPU,
// results must not depend on which thread runs which index.
#pragma once

#include <cuda_runtime.h>

#include <cstdint>
#include <string>

#include "gpu/cuda_check.h"
#include "render/mapping/simt.h"

namespace rl {

// 128 threads = 4 warps per block. The path kernel needs ~130 registers per
// thread (sm_90, ptxas -v): an SM's 64K registers then hold 15 warps, of which
// 256-thread blocks would use only 8 (one block), 128-thread blocks 12.
constexpr int kGpuBlockSize = int(kLaunchBlockSize);  // render/mapping/simt.h: the mappings' launches too
static_assert(kGpuBlockSize % 32 == 0, "whole warps per block: gpuActiveLanes relies on it");

// Grid-stride loop: correct for any grid size; launched with one thread per
// index (gpuParallelFor), each thread runs the body once. No __launch_bounds__:
// with it ptxas capped the path kernel at 64 registers and spilled (sm_90, nvcc 13).
template <class Body>
__global__ void gridStrideKernel(int64_t count, Body body) {
    const int64_t stride = int64_t(blockDim.x) * gridDim.x;
    for (int64_t i = int64_t(blockIdx.x) * blockDim.x + threadIdx.x; i < count; i += stride) body(i);
}

// Lanes of the calling warp that run the body for index i (bit k: lane k). Blocks are whole warps
// and the stride is a multiple of 32, so every warp handles 32 consecutive indices starting at a
// multiple of 32, and only lanes past `count` are missing. A body may pass this as the mask of
// warp-synchronous intrinsics (__reduce_add_sync, __shfl_sync) when every lane calls them.
__device__ inline unsigned gpuActiveLanes(int64_t i, int64_t count) {
    const int64_t remaining = count - (i & ~int64_t(31));
    return remaining >= 32 ? 0xffffffffu : (1u << remaining) - 1u;
}

// Asynchronous on `stream`; launch errors are checked (and, in debug and RAYLAB_CUDA_SYNC_CHECK builds,
// faults inside the kernel, by synchronizing: see RL_CUDA_CHECK_KERNEL). `name` names the kernel in errors.
template <class Body>
void gpuParallelFor(const char* name, int64_t count, Body body, cudaStream_t stream = nullptr) {
    if (count <= 0) return;
    // The grid's x dimension is limited to 2^31 - 1 blocks; beyond that the stride loop takes over.
    const int64_t maxBlocks = 0x7fffffff;
    int64_t blocks = (count + kGpuBlockSize - 1) / kGpuBlockSize;
    if (blocks > maxBlocks) blocks = maxBlocks;
    gridStrideKernel<<<unsigned(blocks), kGpuBlockSize, 0, stream>>>(count, body);
    RL_CUDA_CHECK_KERNEL(std::string(name));
}

}  // namespace rl
