# rom: snapshot store, POD, reduced operators, sources, online solve, estimator, ROM file
aqueous_add_test(tests_rom
  rom_test_utils.cpp
  test_pod.cpp
  test_rom_solve.cpp
  test_rom_train.cpp
  test_rom_file.cpp
  test_output_adjoint.cpp
  test_bolus_transients.cpp
  test_modal_truncation.cpp
  test_verify_sample.cpp
)
target_link_libraries(tests_rom PRIVATE aqueous_rom)
# accuracy check on the tiny eye (~1 min; not in ctest): docs/rom.md
add_executable(rom_tiny_eye_check tiny_eye_check.cpp rom_test_utils.cpp)
target_link_libraries(rom_tiny_eye_check PRIVATE aqueous_rom)
target_compile_definitions(rom_tiny_eye_check PRIVATE AQUEOUS_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
