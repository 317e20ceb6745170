#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan.
# Called by .ci/run after the normal `make test`; prints the wall time of each step. The Python
# module is left out: it would load into an uninstrumented interpreter, where the ASan runtime
# cannot come first.
#   scripts/ci-sanitize.sh            configure, build, test
#   BUILD=dir JOBS=n scripts/ci-sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build-asan}
JOBS=${JOBS:-2}

# Any finding fails the test that triggered it; leaks too. Suppressions are not used: a report is
# either fixed or the test is wrong.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

step() {
  local name=$1
  shift
  local start
  start=$(date +%s)
  "$@"
  echo "ci-sanitize: ${name} took $(( $(date +%s) - start )) s"
}

# Eigen 3.4 stops trusting malloc's 16-byte alignment when __SANITIZE_ADDRESS__ is defined and
# switches to its own offset-storing aligned_malloc; matrices that the (uninstrumented) system
# libceres allocates and our instrumented code frees then look like heap-buffer-overflows inside
# Eigen::internal::handmade_aligned_free (ceres::GradientChecker results). glibc's and ASan's
# malloc are 16-byte aligned on x86-64, so tell Eigen so and both sides agree again.
step configure cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWMRID_SANITIZE=ON -DWMRID_BUILD_BENCH=OFF -DWMRID_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS=-DEIGEN_MALLOC_ALREADY_ALIGNED=1
step build cmake --build "$BUILD" -j"$JOBS"
step test bash -c "cd '$BUILD' && ctest --output-on-failure -j'$JOBS' --timeout 1800"
