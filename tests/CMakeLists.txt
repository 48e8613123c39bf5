# Tests mirror the library folders: one gtest executable per layer.
include(GoogleTest)
function(aqueous_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE aqueous_fullorder GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE AQUEOUS_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(mesh)
add_subdirectory(fem)
add_subdirectory(io)
add_subdirectory(physics)
add_subdirectory(scenario)
