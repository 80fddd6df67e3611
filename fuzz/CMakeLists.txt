# libFuzzer targets, one per parser (docs/hardening.md; scripts/fuzz configures, builds and runs them).
# A fuzz build is its own folder: it adds the fuzzer's coverage and ASan/UBSan to raylab_core and raylab_scene.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RAYLAB_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

# -fno-sanitize-recover: a UBSan report must stop the run (and leave a crash file), not scroll past.
# -O1 -g: the usual fuzzing trade-off of speed and exact file:line in stack traces.
# -Wno-unknown-warning-option: RAYLAB_WARNINGS carries GCC-only -Wno-restrict.
set(RAYLAB_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1
  -Wno-unknown-warning-option)
foreach(lib raylab_core raylab_scene)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${RAYLAB_FUZZ_FLAGS})
endforeach()

# The RTE's config parser alone: raylab_rte would drag in raylab_render, raylab_accel and Embree.
add_library(raylab_fuzz_rte_config STATIC ${CMAKE_SOURCE_DIR}/src/rte/rte_config.cpp)
target_include_directories(raylab_fuzz_rte_config PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(raylab_fuzz_rte_config PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(raylab_fuzz_rte_config PRIVATE -fsanitize=fuzzer-no-link ${RAYLAB_FUZZ_FLAGS})

add_library(raylab_fuzz_thirdparty OBJECT thirdparty_impl.cpp)
target_include_directories(raylab_fuzz_thirdparty SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_compile_options(raylab_fuzz_thirdparty PRIVATE -fsanitize=fuzzer-no-link ${RAYLAB_FUZZ_FLAGS} -w)

function(raylab_fuzzer name source lib)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${lib})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${RAYLAB_FUZZ_FLAGS} ${RAYLAB_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  list(APPEND RAYLAB_FUZZERS ${name})
  set(RAYLAB_FUZZERS ${RAYLAB_FUZZERS} PARENT_SCOPE)
endfunction()

raylab_fuzzer(fuzz_obj fuzz_obj.cpp "raylab_scene;raylab_fuzz_thirdparty")
raylab_fuzzer(fuzz_ply fuzz_ply.cpp raylab_scene)
raylab_fuzzer(fuzz_mitsuba fuzz_mitsuba.cpp "raylab_scene;raylab_fuzz_thirdparty")
foreach(fmt pfm hdr exr png jpg)
  raylab_fuzzer(fuzz_image_${fmt} fuzz_image.cpp "raylab_core;raylab_fuzz_thirdparty")
  target_compile_definitions(fuzz_image_${fmt} PRIVATE RAYLAB_FUZZ_EXT=".${fmt}")
endforeach()
raylab_fuzzer(fuzz_rte_config fuzz_rte_config.cpp raylab_fuzz_rte_config)

# `ninja fuzzers` builds the targets and what they link, not the rest of raylab.
add_custom_target(fuzzers DEPENDS ${RAYLAB_FUZZERS})
