#!/usr/bin/env bash
# Installs the dependencies, builds mrcs and runs the whole test suite, then the suite again under
# each lower Embree ISA the CPU runs.
# --sanitize: the same suite built in build-asan/ with AddressSanitizer and
# UndefinedBehaviorSanitizer (GCC, -O1; Embree and TBB are not instrumented), and without MPI
# (-DMRCS_MPI=OFF): the one-process build passes every test but the MPI ones, which it replaces
# with a check that it refuses to run as ranks.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--sanitize" ]; then
  bash scripts/setup.sh --no-build
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DMRCS_SANITIZE=ON -DMRCS_MPI=OFF >/dev/null
  cmake --build build-asan
  export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
  ctest --test-dir build-asan --output-on-failure -j 2
else
  bash scripts/setup.sh
  ctest --test-dir build --output-on-failure -j 2
  # Again with Embree forced down to each lower ISA this CPU runs (docs/DESIGN.md section 11), so that
  # a fault of one kernel family or packet width cannot hide behind the machine's best.
  for config in $(bash scripts/lower_isas.sh); do
    echo "test.sh: the suite again with MRCS_EMBREE_CONFIG=$config"
    MRCS_EMBREE_CONFIG="$config" ctest --test-dir build --output-on-failure -j 2
  done
  # The Python module and analysis (python/tests, examples/), in the venv setup.sh made.
  .venv/bin/python -m pytest -q python/tests
fi
