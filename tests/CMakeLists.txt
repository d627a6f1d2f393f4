find_package(GTest REQUIRED)
include(GoogleTest)

# orient_add_test(<name> [LIBS ...]): tests/<name>_test.cpp -> executable <name>_test,
# each TEST registered with ctest through gtest_discover_tests.
function(orient_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name}_test ${name}_test.cpp)
  target_link_libraries(${name}_test PRIVATE orient::orient ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name}_test PRIVATE
    ORIENT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    ORIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  orient_target_defaults(${name}_test)
  gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60)
endfunction()

orient_add_test(angles)
orient_add_test(box)
orient_add_test(camera)
orient_add_test(depth_frame)
orient_add_test(error)
orient_add_test(kalman)
