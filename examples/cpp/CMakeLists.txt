# An outside project using the installed aqueous package:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-example && build-example/query_rom rom.h5 implant 5e6 30
cmake_minimum_required(VERSION 3.25)
project(aqueous_example_cpp LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(aqueous REQUIRED)
add_executable(query_rom query_rom.cpp)
target_link_libraries(query_rom PRIVATE aqueous::rom)
