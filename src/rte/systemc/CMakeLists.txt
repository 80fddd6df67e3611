# The SystemC wrapper of the RTE (issue 5 item 7, docs/rte.md "SystemC wrapper"),
# added by the top-level CMakeLists.txt only when pkg-config finds systemc.
#
# SystemC 2.3.4's headers reference sc_api_version_2_3_4_cxx201703L, the C++
# standard libsystemc was built with, so every translation unit that includes
# them is C++17 (raylab is C++20): the module library and the testbench's
# sc_main. They include only C++17-clean raylab headers (accel/ray.h,
# rte/rte_config.h, rte/rte_unit.h, rte_tb_case.h); what needs raylab's C++20
# headers (scene loading, RteAccel, rte_workload.h) is the C++20 glue library.

# C++17: RteModule, RteMemoryTarget.
add_library(raylab_rte_systemc STATIC rte_module.cpp)
set_target_properties(raylab_rte_systemc PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(raylab_rte_systemc PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(raylab_rte_systemc PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
target_link_libraries(raylab_rte_systemc PUBLIC PkgConfig::SYSTEMC raylab_rte)

# C++20 (the project's standard): the testbench's scene, accel and workloads behind rte_tb_case.h.
add_library(raylab_rte_tb_case STATIC rte_tb_case.cpp)
target_compile_options(raylab_rte_tb_case PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
target_link_libraries(raylab_rte_tb_case PUBLIC raylab_rte)

# C++17: the example testbench (sc_main).
add_executable(rte-systemc-tb rte_tb_main.cpp)
set_target_properties(rte-systemc-tb PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_options(rte-systemc-tb PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
target_compile_definitions(rte-systemc-tb PRIVATE RAYLAB_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes")
target_link_libraries(rte-systemc-tb PRIVATE raylab_rte_systemc raylab_rte_tb_case CLI11::CLI11)

if(RAYLAB_TESTS)
  # SystemC and the plain loop must give identical statistics, rays and images
  # (the testbench prints "RESULT: SystemC and plain match" and exits 0, else 1).
  # Under a second each; the Sibenik views are from inside the nave.
  set(_scenes ${CMAKE_SOURCE_DIR}/../shared/scenes)
  set(_nave --lookat -18 -12 0 10 -10 0 --fov 80)
  add_test(NAME rte_systemc_tb.sibenik_ao_tail
    COMMAND rte-systemc-tb ${_scenes}/sibenik/sibenik.obj --size 16x16 ${_nave} --shader tail)
  add_test(NAME rte_systemc_tb.sibenik_ao_continuation_treelets_l2
    COMMAND rte-systemc-tb ${_scenes}/sibenik/sibenik.obj --size 8x8 ${_nave} --shader continuation
            --treelets on --l2 on --accel child-bvh)
  add_test(NAME rte_systemc_tb.sibenik_ao_advance_bandwidth
    COMMAND rte-systemc-tb ${_scenes}/sibenik/sibenik.obj --size 8x8 ${_nave} --mode advance --bandwidth 16
            --accel node-bvh)
  add_test(NAME rte_systemc_tb.cornell_pt
    COMMAND rte-systemc-tb ${_scenes}/bitterli-cornell-box/scene.xml --size 16x16 --workload pt --treelets on)
  set_tests_properties(rte_systemc_tb.sibenik_ao_tail rte_systemc_tb.sibenik_ao_continuation_treelets_l2
    rte_systemc_tb.sibenik_ao_advance_bandwidth rte_systemc_tb.cornell_pt
    PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "RESULT: SystemC and plain match")
  # A memory that never answers: the watchdog's RteDeadlock is reported (exit 3), not a hang or an abort.
  add_test(NAME rte_systemc_tb.deadlock_report
    COMMAND rte-systemc-tb ${_scenes}/sibenik/sibenik.obj --size 2x2 --stuck-memory --watchdog 5000 --systemc-only)
  set_tests_properties(rte_systemc_tb.deadlock_report PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "RESULT: deadlock reported")
endif()
