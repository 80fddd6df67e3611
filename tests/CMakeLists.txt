find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per subsystem folder, linked against that subsystem.
function(raylab_test_suite folder lib)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(srcs)
    add_executable(test_${folder} ${srcs})
    target_compile_options(test_${folder} PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
    target_link_libraries(test_${folder} PRIVATE ${lib} GTest::gtest_main)
    target_compile_definitions(test_${folder} PRIVATE
      RAYLAB_STRICT_FP=$<BOOL:${RAYLAB_STRICT_FP}>
      RAYLAB_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes"
      RAYLAB_PROJECT_DIR="${CMAKE_SOURCE_DIR}"
      RAYLAB_BINARY="$<TARGET_FILE_DIR:test_${folder}>/../raylab")
    gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

raylab_test_suite(core raylab_core)
raylab_test_suite(scene raylab_scene)
raylab_test_suite(accel raylab_accel)
raylab_test_suite(render raylab_engine)
raylab_test_suite(rte "raylab_rte;raylab_engine")
raylab_test_suite(tools raylab_engine)
# The quick forms of `raylab experiment` (Experiment.*) carry the ctest label `experiment` (docs/experiments.md).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/experiment_labels.cmake)
raylab_test_suite(vpl raylab_engine)
# Sanitizer builds (scripts/sanitize) also test the photon structures' parallel builds (TBB, atomics) without
# compiling the rest of raylab_render: their sources and their test alone. Normal builds run that test in
# test_render.
if(RAYLAB_SANITIZE)
  file(GLOB photon_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/render/photon/*.cpp)
  add_executable(test_photon_search render/test_photon_search.cpp ${photon_sources})
  target_include_directories(test_photon_search PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/render)
  target_compile_options(test_photon_search PRIVATE ${RAYLAB_WARNINGS})
  target_link_libraries(test_photon_search PRIVATE raylab_core GTest::gtest_main)
  add_executable(sanitizer_canary sanitize/canary.cpp)  # the negative control: a bug each sanitizer must report
  target_link_libraries(sanitizer_canary PRIVATE raylab_core)
endif()
if(TARGET test_tools AND TARGET raylab)
  add_dependencies(test_tools raylab)
endif()
# tests/tools/test_mpi.cpp runs `mpirun` (docs/distributed.md); without MPI its tests are skipped.
if(TARGET test_tools AND RAYLAB_HAVE_MPI)
  target_compile_definitions(test_tools PRIVATE RAYLAB_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
if(TARGET test_tools AND TARGET raylab_preview)
  target_link_libraries(test_tools PRIVATE raylab_preview)  # tests/tools/test_preview*.cpp
endif()

# The example program under examples/ built against the installed package (find_package(raylab)).
add_test(NAME Example.BuildsAgainstInstalledPackage
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DSCENE=${CMAKE_SOURCE_DIR}/../shared/scenes/cornell-box-mcguire/CornellBox-Original.obj
    -P ${CMAKE_CURRENT_SOURCE_DIR}/example/run_example.cmake)
set_tests_properties(Example.BuildsAgainstInstalledPackage PROPERTIES TIMEOUT 600)

# scripts/gpu-bundle and scripts/gpu-check with the CPU back end standing in for the GPU (their dry run).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET raylab)
  add_test(NAME GpuCheck.DryRun
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/gpu_check_dry_run.py ${CMAKE_SOURCE_DIR}
      ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/gpu-check-dry-run)
  set_tests_properties(GpuCheck.DryRun PROPERTIES TIMEOUT 600)
endif()
