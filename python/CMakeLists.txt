# The Python module `raylab` (pybind11; docs/python.md): built into this folder of the build tree, imported
# with PYTHONPATH=<build>/python. No wheel, not installed.
#
# Debian's interpreter by default: the python3 first on PATH may be another one (pyenv) without NumPy and
# pytest, which the module's arrays and its tests need. -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the raylab module and its tests")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  # After FindPython3, so that pybind11 takes the same interpreter (its "new" mode over Python3::Module).
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(raylab_python_found OFF)
if(Python3_Development.Module_FOUND AND pybind11_FOUND)
  set(raylab_python_found ON)
endif()
option(RAYLAB_PYTHON "Build the Python module (pybind11, Python3 Development)" ${raylab_python_found})
if(NOT RAYLAB_PYTHON)
  message(STATUS "raylab: the Python module is not built (RAYLAB_PYTHON=OFF or pybind11 / Python3 headers missing)")
  return()
endif()
if(NOT raylab_python_found)
  message(FATAL_ERROR "RAYLAB_PYTHON=ON needs pybind11 (pybind11-dev) and the Python 3 headers (python3-dev)")
endif()

# The CLI's option definitions are compiled in too (render_command.cpp registers the options of `raylab
# render`, rte_command.cpp those of `raylab rte`, scene_args.cpp and vpl_options.cpp the scene and many-light
# ones), so that the keywords of raylab.render and raylab.rte are those options, with the CLI's validators
# and messages.
set(cli_sources render_command.cpp rte_command.cpp scene_args.cpp vpl_options.cpp)
list(TRANSFORM cli_sources PREPEND ${CMAKE_SOURCE_DIR}/src/tools/)
# NO_EXTRAS: no LTO or stripping of the module (the engine's static libraries are not LTO objects).
pybind11_add_module(raylab_python MODULE NO_EXTRAS raylab_module.cpp cli_args.cpp bind_render.cpp
  bind_scene.cpp bind_rte.cpp bind_image.cpp ${cli_sources})
set_target_properties(raylab_python PROPERTIES OUTPUT_NAME raylab
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(raylab_python PRIVATE ${RAYLAB_WARNINGS} ${RAYLAB_ARCH_FLAGS})
target_include_directories(raylab_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# raylab.build_info(): what this build is (a strict-FP build renders bit for bit what the CLI renders).
target_compile_definitions(raylab_python PRIVATE RAYLAB_STRICT_FP=$<BOOL:${RAYLAB_STRICT_FP}>
  RAYLAB_HAVE_CUDA=$<BOOL:${RAYLAB_HAVE_CUDA}>)
target_link_libraries(raylab_python PRIVATE raylab_engine raylab_rte CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET raylab_preview)  # render_command.cpp's live preview (src/tools/preview)
  target_link_libraries(raylab_python PRIVATE raylab_preview)
endif()

# pytest, one ctest entry per test file (ctest -R Python), with the module on PYTHONPATH and the `raylab`
# command the tests compare against. Registered only when the interpreter has NumPy and pytest.
if(RAYLAB_TESTS AND TARGET raylab)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE no_pytest
    OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest)
    message(STATUS "raylab: ${Python3_EXECUTABLE} lacks numpy or pytest; the Python tests are not registered")
    return()
  endif()
  enable_testing()
  file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(file ${test_files})
    get_filename_component(stem ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${stem})
    # -p no:cacheprovider: nothing written into the source tree.
    add_test(NAME Python.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=$<TARGET_FILE_DIR:raylab_python>;RAYLAB_BINARY=$<TARGET_FILE:raylab>;RAYLAB_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
