target_sources(aqueous_fullorder PRIVATE
  sparse_solver.cpp
)
# saddle-point solvers (direct bordered LU, Schur-complement PCG)
target_sources(aqueous_fullorder PRIVATE
  saddle_point.cpp
)
# restarted right-preconditioned GMRES (non-symmetric fidelity checks)
target_sources(aqueous_fullorder PRIVATE
  gmres.cpp
)
# PETSc KSP/PC (Krylov + algebraic multigrid); without PETSc it throws InputError when used
target_sources(aqueous_fullorder PRIVATE
  krylov_solver.cpp
)
# PETSc's headers (and MPI's, which they include) reach this one source only.
if(AQUEOUS_WITH_PETSC)
  set_source_files_properties(krylov_solver.cpp TARGET_DIRECTORY aqueous_fullorder PROPERTIES
    COMPILE_DEFINITIONS AQUEOUS_HAVE_PETSC=1
    INCLUDE_DIRECTORIES "${PETSC_INCLUDE_DIRS};${MPI_C_INCLUDE_DIRS}")
  target_link_libraries(aqueous_fullorder PRIVATE $<LINK_ONLY:PkgConfig::PETSC> $<LINK_ONLY:MPI::MPI_C>)
else()
  set_source_files_properties(krylov_solver.cpp TARGET_DIRECTORY aqueous_fullorder PROPERTIES COMPILE_DEFINITIONS AQUEOUS_HAVE_PETSC=0)
endif()
# dense products of the reduced models' online phase; the x86-64-v3 build of them is a shared
# library of its own, chosen at run time (dense_kernels.hpp says why it is kept apart)
target_sources(aqueous_fullorder PRIVATE
  dense_kernels.cpp
)
# the flag and the CPU test the run-time choice uses (GCC 12+, Clang 18+)
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -march=x86-64-v3)
check_cxx_source_compiles("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }"
                          AQUEOUS_COMPILER_HAS_X86_64_V3)
unset(CMAKE_REQUIRED_FLAGS)
if(AQUEOUS_COMPILER_HAS_X86_64_V3)
  add_library(aqueous_kernels_v3 SHARED dense_kernels_v3.cpp)
  target_include_directories(aqueous_kernels_v3 PRIVATE ${AQUEOUS_BUILD_INCLUDE_DIR})
  target_compile_options(aqueous_kernels_v3 PRIVATE -march=x86-64-v3 -ffp-contract=off)
  set_target_properties(aqueous_kernels_v3 PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                                      EXPORT_NAME kernels_v3)
  target_link_options(aqueous_kernels_v3 PRIVATE -Wl,-Bsymbolic -Wl,--no-undefined)
  target_link_libraries(aqueous_kernels_v3 PRIVATE Eigen3::Eigen)
  target_link_libraries(aqueous_fullorder PRIVATE aqueous_kernels_v3)
  set(AQUEOUS_HAVE_V3_KERNELS 1)
else()
  set(AQUEOUS_HAVE_V3_KERNELS 0)
endif()
# EIGEN_DONT_PARALLELIZE: the library is built with OpenMP, and the callers (explore, query_many)
# run one query per thread already; an OpenMP team per product would oversubscribe the cores
set_source_files_properties(dense_kernels.cpp TARGET_DIRECTORY aqueous_fullorder PROPERTIES
  COMPILE_DEFINITIONS "AQUEOUS_HAVE_V3_KERNELS=${AQUEOUS_HAVE_V3_KERNELS};EIGEN_DONT_PARALLELIZE")
