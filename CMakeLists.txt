cmake_minimum_required(VERSION 3.22)
project(raylab VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RAYLAB_NATIVE "Optimize for the build machine's CPU" ON)
option(RAYLAB_CUDA "Build the CUDA back end when nvcc is found" ON)
option(RAYLAB_TESTS "Build the GoogleTest suite" ON)
option(RAYLAB_WERROR "Treat compiler warnings as errors (make demo / make test, CI)" OFF)
# RAYLAB_EMBREE=OFF: no Embree (43 MB of shared library): --accel bvh only, Embree's comparisons refuse with
# a clear error. For the self-contained GPU bundle (scripts/gpu-bundle), whose GPU path uses raylab's BVH.
option(RAYLAB_EMBREE "Link Embree 3 as the default CPU ray caster" ON)
# Synchronize after every CUDA kernel, so that a fault is reported naming its kernel (the GPU bundle's build).
option(RAYLAB_CUDA_SYNC_CHECK "Check every CUDA kernel for faults right after it runs (slower)" OFF)
# RAYLAB_SANITIZE: "address,undefined" or "thread" (a separate build folder; docs/hardening.md). Compiles and links
# every target with -fsanitize=<value> -fno-omit-frame-pointer, so the test suite runs under ASan+UBSan or TSan.
set(RAYLAB_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread (empty: none)")
if(RAYLAB_SANITIZE)
  # C++ only: nvcc takes no -fsanitize (the CUDA back end stays uninstrumented).
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-fsanitize=${RAYLAB_SANITIZE};-fno-omit-frame-pointer>")
  add_link_options("$<$<LINK_LANGUAGE:CXX>:-fsanitize=${RAYLAB_SANITIZE}>")
endif()
# RAYLAB_FUZZ: the libFuzzer targets of fuzz/ (clang only, its own build folder; scripts/fuzz configures one).
option(RAYLAB_FUZZ "Build the libFuzzer targets in fuzz/ (CC=clang CXX=clang++)" OFF)
if(NOT RAYLAB_EMBREE AND RAYLAB_TESTS)
  message(STATUS "raylab: RAYLAB_EMBREE=OFF: the test suite (which checks against Embree) is not built")
  set(RAYLAB_TESTS OFF)
endif()

# -Wno-restrict: GCC 12 reports false positives inside std::string at -O3 (GCC PR 105329). -Wno-psabi: GCC notes
# that vector-extension values (src/vpl) would pass differently without AVX; they never cross a library ABI.
set(RAYLAB_WARNINGS -Wall -Wextra -Wno-restrict -Wno-psabi)
if(RAYLAB_WERROR)
  list(APPEND RAYLAB_WARNINGS -Werror)
endif()
if(RAYLAB_NATIVE)
  set(RAYLAB_ARCH_FLAGS -march=native)
endif()
# RAYLAB_STRICT_FP: no fused multiply-adds that the source does not write. GCC's GNU-mode default
# (-ffp-contract=fast) fuses across inlined calls, so the last bits of an image depend on inlining: the same
# estimator run as one loop (a reference integrator), as per-vertex steps (a mapping) or after a refactoring
# rounds differently. With contraction off they are equal bit for bit (the mapping tests then check every
# mapping bitwise, and scripts/render-hashes compares refactorings); it costs about 10 % of CPU speed
# (docs/architecture.md), so the default build fuses.
option(RAYLAB_STRICT_FP "Build with -ffp-contract=off: images independent of inlining, bit for bit" OFF)
if(RAYLAB_STRICT_FP)
  list(APPEND RAYLAB_ARCH_FLAGS -ffp-contract=off)
endif()

find_package(TBB REQUIRED)
if(RAYLAB_EMBREE)
  find_package(embree 3 REQUIRED)
endif()
find_package(OpenEXR REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_library(TINYOBJLOADER_LIB tinyobjloader REQUIRED)
find_library(STB_LIB stb REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
# glTF (src/scene/gltf_*): Debian's libtinygltf-dev, used header-only (its implementation compiled once, in
# gltf_tinygltf.cpp, over nlohmann-json and raylab's own image decoding) rather than its libtinygltf.so.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

# One static library per subsystem; each folder's sources (with its subfolders) are its own.
function(raylab_subsystem name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:include/raylab>)
  target_compile_options(${name} PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
function(raylab_sources out folder)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${folder}/*.cpp)
  set(${out} ${srcs} PARENT_SCOPE)
endfunction()

raylab_sources(CORE_SOURCES core)
raylab_sources(SCENE_SOURCES scene)
raylab_sources(ACCEL_SOURCES accel)
if(NOT RAYLAB_EMBREE)
  list(FILTER ACCEL_SOURCES EXCLUDE REGEX "/src/accel/embree_tracer.cpp$")
endif()
raylab_sources(RENDER_SOURCES render)
raylab_sources(VPL_SOURCES vpl)
list(FILTER RENDER_SOURCES EXCLUDE REGEX "/src/render/driver/")
file(GLOB RTE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/rte/*.cpp)  # systemc/ is its own target
raylab_sources(DRIVER_SOURCES render/driver)
raylab_subsystem(raylab_core ${CORE_SOURCES})
raylab_subsystem(raylab_scene ${SCENE_SOURCES})
raylab_subsystem(raylab_accel ${ACCEL_SOURCES})
raylab_subsystem(raylab_render ${RENDER_SOURCES})
raylab_subsystem(raylab_rte ${RTE_SOURCES})
raylab_subsystem(raylab_vpl ${VPL_SOURCES})

target_link_libraries(raylab_core PUBLIC TBB::tbb OpenEXR::OpenEXR PNG::PNG ${STB_LIB})
target_include_directories(raylab_core SYSTEM PUBLIC $<BUILD_INTERFACE:${STB_INCLUDE_DIR}>)
target_link_libraries(raylab_scene PUBLIC raylab_core pugixml::pugixml ${TINYOBJLOADER_LIB})
target_link_libraries(raylab_scene PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(raylab_scene SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(raylab_accel PUBLIC raylab_scene)
if(RAYLAB_EMBREE)
  target_link_libraries(raylab_accel PUBLIC embree)
  target_compile_definitions(raylab_accel PUBLIC RAYLAB_HAVE_EMBREE=1)
else()
  target_compile_definitions(raylab_accel PUBLIC RAYLAB_HAVE_EMBREE=0)
endif()
target_link_libraries(raylab_render PUBLIC raylab_accel TBB::tbb)
target_link_libraries(raylab_rte PUBLIC raylab_render nlohmann_json::nlohmann_json)

# CUDA back end (src/gpu): compiled whenever nvcc is present (CI proves it compiles; it runs only where a GPU
# is lent). Without nvcc, raylab_gpu is src/gpu/no_cuda.cpp, so --device cuda fails with a clear message.
set(RAYLAB_HAVE_CUDA OFF)
if(RAYLAB_CUDA)
  include(CheckLanguage)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 90)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    enable_language(CUDA)
    add_subdirectory(src/gpu)
    set(RAYLAB_HAVE_CUDA ON)
  else()
    message(STATUS "raylab: nvcc not found, CUDA back end not built")
  endif()
endif()
if(NOT RAYLAB_HAVE_CUDA)
  raylab_subsystem(raylab_gpu ${CMAKE_SOURCE_DIR}/src/gpu/no_cuda.cpp)
  target_link_libraries(raylab_gpu PUBLIC raylab_render)
endif()

# The many-light methods (src/vpl) reach their CUDA stages through gpu/vpl_cuda.h.
target_link_libraries(raylab_vpl PUBLIC raylab_render raylab_gpu)

# The engine: the one progressive driver and the catalog's factory over every back end, and the public API
# (include/raylab) that embeds it.
raylab_subsystem(raylab_engine ${DRIVER_SOURCES})
target_link_libraries(raylab_engine PUBLIC raylab_render raylab_gpu raylab_rte raylab_vpl)
target_include_directories(raylab_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_definitions(raylab_engine PRIVATE RAYLAB_VERSION="${PROJECT_VERSION}")
set_target_properties(raylab_engine PROPERTIES EXPORT_NAME raylab)
# Distributed rendering under mpirun (docs/distributed.md): Open MPI when found. Without it, or with
# RAYLAB_MPI=OFF, a render is always one process.
option(RAYLAB_MPI "Distributed rendering on MPI (mpirun) when an MPI library is found" ON)
set(RAYLAB_HAVE_MPI OFF)
if(RAYLAB_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(RAYLAB_HAVE_MPI ON)
    target_link_libraries(raylab_engine PRIVATE MPI::MPI_CXX)
  else()
    message(STATUS "raylab: no MPI found, distributed rendering not built")
  endif()
endif()
target_compile_definitions(raylab_engine PRIVATE RAYLAB_HAVE_MPI=$<BOOL:${RAYLAB_HAVE_MPI}>)

# The render command's live preview (src/tools/preview: tev client, web page), a library of its own so that
# test_tools links it too. Debian's cpp-httplib is a compiled library (libcpp-httplib.so): its pkg-config flags
# name the features it was built with, on which the layout of its header's classes depends.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
raylab_sources(RAYLAB_PREVIEW_SOURCES tools/preview)
raylab_subsystem(raylab_preview ${RAYLAB_PREVIEW_SOURCES})
target_link_libraries(raylab_preview PUBLIC raylab_engine CLI11::CLI11 PkgConfig::HTTPLIB
  PRIVATE nlohmann_json::nlohmann_json)

file(GLOB RAYLAB_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/tools/*.cpp
  ${CMAKE_SOURCE_DIR}/src/tools/experiment/*.cpp  # raylab experiment (docs/experiments.md)
  ${CMAKE_SOURCE_DIR}/src/tools/report/*.cpp)  # raylab report
if(RAYLAB_TOOL_SOURCES)
  add_executable(raylab ${RAYLAB_TOOL_SOURCES})
  target_compile_options(raylab PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
  target_link_libraries(raylab PRIVATE raylab_engine raylab_rte raylab_preview CLI11::CLI11
    nlohmann_json::nlohmann_json)
endif()

# Installation: the static libraries, every subsystem header (include/raylab/<subsystem>/...), the public
# API (include/raylab/raylab.h) and a CMake package, so another project can find_package(raylab).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS raylab_core raylab_scene raylab_accel raylab_render raylab_gpu raylab_rte raylab_vpl raylab_engine
  EXPORT raylabTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS raylab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/raylab FILES_MATCHING PATTERN "*.h" PATTERN "*.cuh"
  PATTERN "systemc" EXCLUDE PATTERN "tools" EXCLUDE)
install(FILES include/raylab/raylab.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/raylab)
install(EXPORT raylabTargets NAMESPACE raylab:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/raylab)
configure_package_config_file(cmake/raylabConfig.cmake.in ${CMAKE_BINARY_DIR}/raylabConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/raylab)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/raylabConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/raylabConfig.cmake ${CMAKE_BINARY_DIR}/raylabConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/raylab)

if(RAYLAB_FUZZ)
  add_subdirectory(fuzz)
endif()

# The Python module (python/, docs/python.md; RAYLAB_PYTHON). Before tests/: it picks the Python3 interpreter.
add_subdirectory(python)

if(RAYLAB_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The RTE's SystemC wrapper (src/rte/systemc; its SystemC TUs are C++17): only when pkg-config finds SystemC.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(SYSTEMC IMPORTED_TARGET systemc)
endif()
if(SYSTEMC_FOUND)
  add_subdirectory(src/rte/systemc)
else()
  message(STATUS "raylab: SystemC not found (pkg-config systemc), the RTE SystemC wrapper is not built")
endif()

# Speed of the RTE cycle model (simulated rays per host second); not part of the test suite.
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/bench_rte_sim.cpp)
  add_executable(bench_rte_sim bench/bench_rte_sim.cpp)
  target_compile_options(bench_rte_sim PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
  target_link_libraries(bench_rte_sim PRIVATE raylab_rte CLI11::CLI11)
  target_compile_definitions(bench_rte_sim PRIVATE RAYLAB_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes")
endif()

# Google Benchmark micro-benchmarks (not part of the test suite).
find_package(benchmark QUIET)
if(benchmark_FOUND AND RAYLAB_EMBREE AND EXISTS ${CMAKE_SOURCE_DIR}/bench/bench_raycast.cpp)
  add_executable(bench_raycast bench/bench_raycast.cpp)
  target_compile_options(bench_raycast PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
  target_link_libraries(bench_raycast PRIVATE raylab_accel benchmark::benchmark)
  target_compile_definitions(bench_raycast PRIVATE RAYLAB_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes")
endif()
