# CUDA back end: raylab_gpu (device buffers, scene upload, the CUDA integrators; .cu files compiled by
# nvcc). `raylab render --device cuda` reaches it through the catalog's factory.
# Included by the top-level CMakeLists.txt after enable_language(CUDA).

add_library(raylab_gpu STATIC device_scene.cu cuda_integrators.cu pt_cuda.cu bidir_cuda.cu own_bpt_cuda.cu
  vpl_cuda.cu)
target_include_directories(raylab_gpu PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:include/raylab>)
# Whole-program compilation (no -rdc): every kernel sees the inline RL_HD code it calls.
# The static CUDA runtime, linked explicitly so that it is part of the exported link interface (a project
# using the installed package needs no CUDA language of its own): no libcudart.so to ship.
find_package(CUDAToolkit REQUIRED)
set_target_properties(raylab_gpu PROPERTIES
  CUDA_SEPARABLE_COMPILATION OFF
  CUDA_RUNTIME_LIBRARY None
  POSITION_INDEPENDENT_CODE ON)
target_link_libraries(raylab_gpu PUBLIC CUDA::cudart_static)
# C++20 in the .cu files too (nvcc 13 with GCC 12 accepts it), so the kernel headers need no C++17 subset.
# CUDA targets inherit CXX_STANDARD 20 (required) from the top level, but CMake before 3.26 knows no
# C++20 flag for nvcc and fails at generate time; teach it (nvcc has no gnu++20: extensions off).
if(NOT DEFINED CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
  set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
  set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
endif()
set_target_properties(raylab_gpu PROPERTIES CUDA_STANDARD 20 CUDA_STANDARD_REQUIRED ON CUDA_EXTENSIONS OFF)
# --extended-lambda: gpuParallelFor bodies are __device__ lambdas.
# --expt-relaxed-constexpr: constexpr host functions (std::numeric_limits, ...) in device code.
# -Wno-restrict: as for the host code (GCC 12 false positives in std::string, top-level CMakeLists.txt).
# 20011, 20014 (a host-only function called from RL_HD code) are only warnings by default, although
# such a call cannot run on the device; as errors, CI's compile catches them.
target_compile_options(raylab_gpu PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -Xcompiler=-Wall,-Wextra,-Wno-restrict
  --diag-error=20011,20014>)
# raylab_render brings the host parts: Scene (raylab_scene), buildBvh (raylab_accel), pathTracerParams.
# Their TBB/Embree include paths reach nvcc, but no .cu file includes those headers.
target_link_libraries(raylab_gpu PUBLIC raylab_render)
if(RAYLAB_CUDA_SYNC_CHECK)
  target_compile_definitions(raylab_gpu PRIVATE RAYLAB_CUDA_SYNC_CHECK)
endif()
