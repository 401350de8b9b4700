#!/usr/bin/env bash
# The flake rate of the timing-exposed suites: runs each suite RUNS times in a row in BUILD_DIR
# (a release, ASan or TSan build), with LOAD busy processes (default: one per core) loading the
# machine all the while, and prints per suite the runs that had a failure and the tests that
# failed. Each failure's output stays in OUT_DIR for tracing it to its cause.
#   tests/flake_rate.sh BUILD_DIR [RUNS=20]
#   RSTAR_FLAKE_SUITES="server_test scale_test"  the suites (ctest labels = test executables)
#   RSTAR_FLAKE_LOAD=2                             busy processes beside the runs (0: none)
#   RSTAR_FLAKE_OUT=DIR                            where the JUnit files and logs go
# The sanitizer options are docker/dev.sh test's unless set by the caller.
set -euo pipefail

build=$(cd "${1:?usage: tests/flake_rate.sh BUILD_DIR [RUNS]}" && pwd)
runs=${2:-20}
jobs=$(nproc 2>/dev/null || echo 2)
load=${RSTAR_FLAKE_LOAD:-$jobs}
out=${RSTAR_FLAKE_OUT:-$build/flake-rate}
read -r -a suites <<<"${RSTAR_FLAKE_SUITES:-wire_dds_test wire_truncated_test wire_endpoints_test \
client_dds_test client_cli_dds_test load_dds_test rstar_experiment_remote_test server_test server_binary_test \
server_flood_test server_garbage_test scale_test netns_multihost_test netns_link_emulator_test \
netns_net_faults_test}"

export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
if grep -q 'RSTAR_SANITIZE:STRING=.\+' "$build/CMakeCache.txt" 2>/dev/null; then
  export RSTAR_SCEN_STRIDE=${RSTAR_SCEN_STRIDE:-7} RSTAR_FLOOD_REQUESTS=${RSTAR_FLOOD_REQUESTS:-20000}
fi

mkdir -p "$out"
loaders=()
stop_load() {
  local p
  for p in "${loaders[@]}"; do kill "$p" 2>/dev/null || true; done
}
trap stop_load EXIT
for ((i = 0; i < load; i++)); do
  bash -c 'while :; do :; done' &
  loaders+=($!)
done

declare -A failed_runs=() failed_tests=() cases=()
for ((run = 1; run <= runs; run++)); do
  for suite in "${suites[@]}"; do
    junit=$out/$suite-$run.xml
    log=$out/$suite-$run.log
    rc=0
    ctest --test-dir "$build" -L "^${suite}\$" -j "$jobs" --timeout 900 --output-on-failure --no-tests=error \
      --output-junit "$junit" >"$log" 2>&1 || rc=$?
    n=$(grep -c '<testcase name=' "$junit" 2>/dev/null || true)
    cases[$suite]=${n:-0}
    if [ "$rc" -ne 0 ]; then
      failed_runs[$suite]=$((${failed_runs[$suite]:-0} + 1))
      while IFS= read -r name; do
        failed_tests[$suite]+=" $name(run $run)"
      done < <(grep -E '<testcase name="[^"]*".*status="fail"' "$junit" 2>/dev/null |
        sed -E 's/.*<testcase name="([^"]*)".*/\1/')
      echo "flake_rate: run $run: $suite failed (log: $log)"
    else
      rm -f "$log"
    fi
  done
  echo "flake_rate: run $run of $runs done"
done

printf '\n%-28s %6s %5s %16s  %s\n' suite cases runs "runs with a fail" "failed tests"
total=0
for suite in "${suites[@]}"; do
  f=${failed_runs[$suite]:-0}
  total=$((total + f))
  printf '%-28s %6s %5s %16s %s\n' "$suite" "${cases[$suite]:-0}" "$runs" "$f" "${failed_tests[$suite]:-}"
done
echo "flake_rate: $(basename "$build"), $runs runs, load $load: $total suite runs failed"
[ "$total" -eq 0 ]
