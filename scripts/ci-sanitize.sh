#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan, in stages.
# Called by .ci/run after the normal `make test`. Each stage builds only its own test executables
# (and what they link) and runs them from the project root, as CTest does; a stage that cannot
# start before the deadline is skipped and named, so a run that ends at the deadline says exactly
# what it covered. The Python module is left out: it would load into an uninstrumented
# interpreter, where the ASan runtime cannot come first.
#   scripts/ci-sanitize.sh                    configure, then every stage
#   DEADLINE=<epoch s> scripts/ci-sanitize.sh no stage starts after DEADLINE
#   BUILD=dir JOBS=n scripts/ci-sanitize.sh
# Exit status: 0 every stage ran and passed; 1 a test failed (named above); 4 every stage that ran
# passed but some were skipped at the deadline.
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
BUILD=${BUILD:-build-asan}
JOBS=${JOBS:-2}
DEADLINE=${DEADLINE:-0}

# Any finding fails the test that triggered it; leaks too. Suppressions are not used: a report is
# either fixed or the test is wrong.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# Stages, cheapest and most input-facing first: the readers and the model, then the command line
# and the bad-input corpus, then the rest. "folder:executable" pairs under tests/.
stages=(
  "readers datasets:datasets_test datasets:import_test datasets:robot_description_test datasets:concic3_test calibration:test_calibration report:test_png report:test_plot"
  "models models:test_dynamics models:test_robot_concic3 models:test_robot_closed_forms models:test_robot_checks control:test_trajectory control:test_controllers control:test_scores"
  "bad-inputs reliability:test_bad_inputs reliability:test_fuzz_regressions reliability:test_outputs reliability:test_inputs_kept reliability:test_option_checks"
  "identification identification:test_identification identification:test_identify_verdicts identification:test_base_parameters identification:test_robot_config identification:test_robot_equation_error identification:test_gravity"
  "command-line calibration:test_calibrate_cli control:test_cli_control control:test_robot_simulate identification:test_cli_identify identification:test_identify_golden apps:test_cli_simulate apps:test_golden_cli apps:test_cli_import"
  "end-to-end apps:test_compare_demo reliability:test_semantic_faults reliability:test_real_logs"
)

now() { date +%s; }
# Runs "$@", stopped at the deadline when one is set (exit 124 then).
bounded() {
  if (( DEADLINE > 0 )); then
    local left=$(( DEADLINE - $(now) ))
    (( left > 0 )) || return 124
    timeout --kill-after=30s "$left" "$@"
  else
    "$@"
  fi
}
start=$(now)
# Eigen 3.4 stops trusting malloc's 16-byte alignment when __SANITIZE_ADDRESS__ is defined and
# switches to its own offset-storing aligned_malloc; matrices that the (uninstrumented) system
# libceres allocates and our instrumented code frees then look like heap-buffer-overflows inside
# Eigen::internal::handmade_aligned_free (ceres::GradientChecker results). glibc's and ASan's
# malloc are 16-byte aligned on x86-64, so tell Eigen so and both sides agree again.
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWMRID_SANITIZE=ON -DWMRID_BUILD_BENCH=OFF -DWMRID_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS=-DEIGEN_MALLOC_ALREADY_ALIGNED=1 >/dev/null || { echo "ci-sanitize: configure failed"; exit 1; }
echo "ci-sanitize: configure took $(( $(now) - start )) s"

failed=()
skipped=()
ran=()
for stage in "${stages[@]}"; do
  read -r name pairs <<<"$stage"
  if (( DEADLINE > 0 && $(now) >= DEADLINE )); then
    skipped+=("$name")
    continue
  fi
  t0=$(now)
  targets=()
  for pair in $pairs; do targets+=("${pair#*:}"); done
  # The test executables run the built command line (WMRID_BIN); build it with the first stage
  # that needs it.
  if ! bounded cmake --build "$BUILD" -j"$JOBS" --target wmrid "${targets[@]}" >"$BUILD/stage-$name.log" 2>&1; then
    if (( DEADLINE > 0 && $(now) >= DEADLINE )); then
      echo "ci-sanitize: stage $name: build stopped at the deadline"
      skipped+=("$name")
      continue
    fi
    tail -40 "$BUILD/stage-$name.log"
    echo "ci-sanitize: stage $name: build FAILED (log $BUILD/stage-$name.log)"
    failed+=("$name:build")
    continue
  fi
  t1=$(now)
  for pair in $pairs; do
    dir=${pair%%:*}
    exe=${pair#*:}
    WMRID_BIN="$root/$BUILD/apps/wmrid" WMRID_BUILD="$root/$BUILD" \
      bounded "$BUILD/tests/$dir/$exe" --gtest_brief=1 >"$BUILD/test-$exe.log" 2>&1
    rc=$?
    if (( rc == 124 )) && (( DEADLINE > 0 && $(now) >= DEADLINE )); then
      echo "ci-sanitize: $exe stopped at the deadline"
      skipped+=("$exe")
    elif (( rc != 0 )); then
      tail -60 "$BUILD/test-$exe.log"
      failed+=("$exe")
    fi
  done
  echo "ci-sanitize: stage $name: build $(( t1 - t0 )) s, tests $(( $(now) - t1 )) s"
  ran+=("$name")
done

echo "ci-sanitize: stages run: ${ran[*]:-none}"
(( ${#skipped[@]} )) && echo "ci-sanitize: stages skipped at the deadline: ${skipped[*]}"
if (( ${#failed[@]} )); then
  echo "ci-sanitize: FAILED: ${failed[*]}"
  exit 1
fi
(( ${#skipped[@]} )) && exit 4
echo "ci-sanitize: every stage passed"
exit 0
