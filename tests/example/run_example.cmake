# Installs this build into a fresh prefix, builds examples/embed against it with find_package(raylab) and
# runs it (ctest: Example.BuildsAgainstInstalledPackage). -DBUILD_DIR, -DSOURCE_DIR, -DSCENE, -DGENERATOR.
set(prefix ${BUILD_DIR}/example/install)
set(build ${BUILD_DIR}/example/build)
file(REMOVE_RECURSE ${BUILD_DIR}/example)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/embed -B ${build} -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${build})
run(${build}/raylab-embed-example ${SCENE} ${build})
