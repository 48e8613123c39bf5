#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer: a separate build in
# build-asan/ (-DAQUEOUS_SANITIZE=address,undefined, -O1 -g1: line tables are enough for the
# reports and compile faster than full debug information), the gtest suites of fullorder/
# and rom/ only (not the app, Python or install tests: they run the whole pipeline and
# would take far longer under ASan). A finding stops the test that hit it (no recovery).
# CI runs it after the README's test command (.ci/run).
# Usage: scripts/sanitize.sh [BUILD_DIR]      (default build-asan/; reuses it when it exists)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build-asan}"
jobs="$(nproc)"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DAQUEOUS_SANITIZE=address,undefined -DAQUEOUS_BUILD_PYTHON=OFF > "$build.configure.log"
# Only the unit-test programs (and the libraries they link): the executable, the Python
# module and the benchmarks are not run here.
targets=$(cmake --build "$build" --target help | sed -n 's/^\.\.\. \(tests_[a-z_]*\).*/\1/p')
cmake --build "$build" -j"$jobs" --target $targets
# Leaks: the third-party libraries (Gmsh/OpenCASCADE, OpenBLAS, HDF5 free lists) keep
# process-lifetime allocations; scripts/lsan.supp names them, ours are reported.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The tests that start PETSc (Open MPI underneath) without leak checking: Open MPI's plugins
# keep allocations to the end and are unloaded before LeakSanitizer reports, so their stacks
# cannot be told from ours by a suppression. Memory errors are still checked there.
petsc='KrylovSolver|IterativeVelocityBlock|NaturalConvectionInTallSlot'
rc=0
ctest --test-dir "$build" -j"$jobs" --output-on-failure -R '^[A-Z]' -E "^(app\.|python)|$petsc" || rc=1
ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" ctest --test-dir "$build" -j"$jobs" --output-on-failure -R "$petsc" || rc=1
exit $rc
