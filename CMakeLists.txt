# aqueous — aqueous-humour flow and ocular drug transport, full order + reduced order.
cmake_minimum_required(VERSION 3.25)
project(aqueous VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(AQUEOUS_BUILD_TESTS "Build the test suite" ON)
# The static libraries also go into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# ---- Dependencies: Debian packages only, nothing downloaded --------------
include(cmake/aqueousDependencies.cmake)
find_package(CLI11 REQUIRED)  # the executable only
option(AQUEOUS_WITH_PETSC "Iterative solvers through PETSc + hypre (fullorder/la/krylov_solver.hpp)" ${PETSC_FOUND})
if(AQUEOUS_WITH_PETSC AND NOT TARGET PkgConfig::PETSC)
  message(FATAL_ERROR "AQUEOUS_WITH_PETSC is ON but pkg-config finds no PETSc (apt-get install petsc-dev)")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

# Sanitizers for every target, e.g. -DAQUEOUS_SANITIZE=address,undefined in a build folder
# of its own (scripts/sanitize.sh); a finding stops the program (no recovery).
set(AQUEOUS_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list for every target (empty: none)")
if(AQUEOUS_SANITIZE)
  # Hidden symbols: under ASan, Eigen allocates through its own aligned malloc (it does not trust
  # ASan's alignment), and an exported Eigen instantiation of ours would replace the one Gmsh
  # calls inside libgmsh, which then frees our allocation with plain free().
  add_compile_options(-fsanitize=${AQUEOUS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all
                      -fvisibility=hidden -fvisibility-inlines-hidden)
  add_link_options(-fsanitize=${AQUEOUS_SANITIZE})
endif()

# Every header is included as "aqueous/<layer>/<file>.hpp" (the installed layout, so no
# generic top-level names such as io/ reach a user's include path). The build tree gets
# that layout as links to the source folders.
include(GNUInstallDirs)
set(AQUEOUS_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${AQUEOUS_BUILD_INCLUDE_DIR}/aqueous)
foreach(layer common mesh fem la time io physics particles scenario eye)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/fullorder/${layer} ${AQUEOUS_BUILD_INCLUDE_DIR}/aqueous/${layer} SYMBOLIC)
endforeach()
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/rom ${AQUEOUS_BUILD_INCLUDE_DIR}/aqueous/rom SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/reproduce ${AQUEOUS_BUILD_INCLUDE_DIR}/aqueous/reproduce SYMBOLIC)

add_subdirectory(fullorder)
add_subdirectory(rom)
add_subdirectory(reproduce)
add_subdirectory(apps)
option(AQUEOUS_BUILD_PYTHON "Build the Python module" ON)
if(AQUEOUS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(AQUEOUS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
