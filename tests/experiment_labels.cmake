# Run by ctest after test_tools' discovered tests are defined (TEST_INCLUDE_FILES, tests/CMakeLists.txt): the
# quick forms of `raylab experiment` (gtest names Experiment.*) get the label `experiment`, so that
# `ctest -L experiment` selects them (docs/experiments.md).
foreach(t IN LISTS test_tools_TESTS)
  if(t MATCHES "^Experiment\\.")
    set_tests_properties(${t} PROPERTIES LABELS experiment)
  endif()
endforeach()
