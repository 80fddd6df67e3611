// Error checking for every CUDA runtime call and kernel launch. A failed call
// throws std::runtime_error naming the call, the source location and the
// CUDA error, so that a bad launch surfaces where it happened rather than at
// the next unrelated synchronization.
#pragma once

#include <cuda_runtime.h>
#include <cxxabi.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <typeinfo>

namespace rl {

[[noreturn]] inline void throwCudaError(cudaError_t err, const char* expr, const char* file, int line) {
    throw std::runtime_error(std::string(file) + ":" + std::to_string(line) + ": " + expr +
                             " failed: " + cudaGetErrorName(err) + ": " + cudaGetErrorString(err));
}

// Errors that a kernel leaves behind (the context is unusable after them): without RAYLAB_CUDA_SYNC_CHECK
// they surface at the next synchronizing call, which did not cause them.
inline bool isKernelFault(cudaError_t err) {
    return err == cudaErrorIllegalAddress || err == cudaErrorLaunchFailure || err == cudaErrorMisalignedAddress ||
           err == cudaErrorIllegalInstruction || err == cudaErrorInvalidPc || err == cudaErrorHardwareStackError ||
           err == cudaErrorAssert || err == cudaErrorLaunchTimeout;
}

inline void cudaCheck(cudaError_t err, const char* expr, const char* file, int line) {
    if (err == cudaSuccess) return;
#if defined(NDEBUG) && !defined(RAYLAB_CUDA_SYNC_CHECK)
    if (isKernelFault(err))
        throw std::runtime_error(std::string(file) + ":" + std::to_string(line) + ": " + expr +
                                 " reported a fault of an earlier kernel: " + cudaGetErrorName(err) + ": " +
                                 cudaGetErrorString(err) +
                                 " (configure with -DRAYLAB_CUDA_SYNC_CHECK=ON to have the faulting kernel named)");
#endif
    throwCudaError(err, expr, file, line);
}

// The launch or the run of kernel `name` failed: the error names it.
[[noreturn]] inline void throwKernelError(cudaError_t err, const std::string& name, const char* file, int line) {
    throw std::runtime_error(std::string(file) + ":" + std::to_string(line) + ": kernel " + name +
                             " failed: " + cudaGetErrorName(err) + ": " + cudaGetErrorString(err));
}

// The readable name of kernel functor type K (for errors).
template <class K>
std::string kernelName() {
    int status = 0;
    char* d = abi::__cxa_demangle(typeid(K).name(), nullptr, nullptr, &status);
    std::string n = status == 0 && d ? d : typeid(K).name();
    std::free(d);
    return n.substr(0, n.find('<'));  // rl::SingleKernel, rl::PersistentPassKernel
}

// For destructors, which must not throw: report and carry on. cudaErrorCudartUnloading
// (buffers freed by static destructors after the runtime shut down) is expected and silent.
inline void cudaCheckNoThrow(cudaError_t err, const char* expr, const char* file, int line) {
    if (err != cudaSuccess && err != cudaErrorCudartUnloading)
        std::fprintf(stderr, "raylab: warning: %s:%d: %s failed: %s\n", file, line, expr, cudaGetErrorString(err));
}

}  // namespace rl

#define RL_CUDA_CHECK(expr) ::rl::cudaCheck((expr), #expr, __FILE__, __LINE__)
#define RL_CUDA_CHECK_NOTHROW(expr) ::rl::cudaCheckNoThrow((expr), #expr, __FILE__, __LINE__)

// After a <<<...>>> launch: configuration errors are reported by cudaGetLastError
// right away; faults inside the kernel only at the next synchronization, so
// debug builds (and RAYLAB_CUDA_SYNC_CHECK) synchronize after every launch.
#if !defined(NDEBUG) || defined(RAYLAB_CUDA_SYNC_CHECK)
#define RL_CUDA_CHECK_LAUNCH()                  \
    do {                                        \
        RL_CUDA_CHECK(cudaGetLastError());      \
        RL_CUDA_CHECK(cudaDeviceSynchronize()); \
    } while (0)
// The same, naming the kernel (an expression giving a std::string, evaluated only on an error).
#define RL_CUDA_CHECK_KERNEL(name)                                                         \
    do {                                                                                   \
        cudaError_t rlErr = cudaGetLastError();                                            \
        if (rlErr == cudaSuccess) rlErr = cudaDeviceSynchronize();                         \
        if (rlErr != cudaSuccess) ::rl::throwKernelError(rlErr, name, __FILE__, __LINE__); \
    } while (0)
#else
#define RL_CUDA_CHECK_LAUNCH() RL_CUDA_CHECK(cudaGetLastError())
#define RL_CUDA_CHECK_KERNEL(name)                                                         \
    do {                                                                                   \
        const cudaError_t rlErr = cudaGetLastError();                                      \
        if (rlErr != cudaSuccess) ::rl::throwKernelError(rlErr, name, __FILE__, __LINE__); \
    } while (0)
#endif
