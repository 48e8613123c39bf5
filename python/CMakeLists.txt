# The Python module `aqueous` (pybind11, Debian's /usr/bin/python3), written to
# ${PROJECT_BINARY_DIR}/python, and its pytest suite (CTest: python.rom).
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(aqueous_python aqueous_module.cpp)
target_link_libraries(aqueous_python PRIVATE aqueous_rom)
set_target_properties(aqueous_python PROPERTIES
  OUTPUT_NAME aqueous
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

# The tests train a tiny ROM with the aqueous executable: build both targets first
# (cmake --build <dir> --target aqueous aqueous_python), then ctest --test-dir <dir>/python.
enable_testing()
add_test(NAME python.rom
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
set_tests_properties(python.rom PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;AQUEOUS_EXE=$<TARGET_FILE:aqueous>"
  TIMEOUT 1800)
