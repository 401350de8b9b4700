#!/usr/bin/env bash
# rstar on a Debian bookworm machine, from nothing but the base system.
#   docker/dev.sh deps    install the Debian packages rstar needs (the Dockerfile runs this too)
#   docker/dev.sh build   deps + a release build in build/release
#   docker/dev.sh demo    build + the main job: rstar-server and rstar-client planning over DDS
#   docker/dev.sh test    deps + release, ASan+UBSan and TSan builds, every test, the format check,
#                         and every fuzz target for RSTAR_FUZZ_SECONDS (20) each
#   docker/dev.sh fuzz    deps + the fuzz targets alone (clang, libFuzzer)
# Run as root (or with sudo available). Nothing but Debian packages is downloaded.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  cyclonedds-dev cyclonedds-tools libprotobuf-dev protobuf-compiler
  libspdlog-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang clang-format libclang-rt-14-dev gnuplot-nox iproute2 procps openssl
)

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

deps() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "dev.sh: all ${#packages[@]} packages present"
    return
  fi
  echo "dev.sh: installing ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# configure_build DIR [cmake args...]
configure_build() {
  local dir=$1
  shift
  cmake -S "$root" -B "$root/$dir" -G Ninja "$@"
  cmake --build "$root/$dir" -j "$jobs"
}

build_release() {
  configure_build build/release -DCMAKE_BUILD_TYPE=Release -DRSTAR_WERROR=ON
}

demo() {
  local bin=$root/build/release
  local client=$bin/client/rstar-client server=$bin/server/rstar-server
  local map=$root/../shared/maps/movingai/street/Berlin_0_512.map
  local domain=${RSTAR_DEMO_DOMAIN:-42}
  local tmp pid rc
  tmp=$(mktemp -d)
  # The server and the client find each other on loopback (CYCLONEDDS_URI may point elsewhere).
  export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/idl/cyclonedds-loopback.xml}
  echo "== rstar-server on DDS domain $domain (CYCLONEDDS_URI=$CYCLONEDDS_URI)"
  "$server" --domain "$domain" --log-level info &
  pid=$!
  trap 'kill -TERM $pid 2>/dev/null || true' EXIT
  "$client" status --domain "$domain" --wait-ms 10000
  echo "== R* (the paper's bindings) over DDS on the seed's testbed: a generated 501x501 rectangle grid"
  "$client" generate --type rect --seed 7 --out "$tmp/rect.map"
  "$client" plan --domain "$domain" --map "$tmp/rect.map" --start 0,250 --goal 500,250 --algorithm rstar
  echo "== A* on the same grid, for reference"
  "$client" plan --domain "$domain" --map "$tmp/rect.map" --start 0,250 --goal 500,250 --algorithm astar
  if [ -f "$map" ]; then
    # The scenario's last 5 problems: its longest bucket (the first ones are a few cells long).
    { head -n 1 "$map.scen" && tail -n 5 "$map.scen"; } >"$tmp/berlin_long.scen"
    echo "== A* and R* over DDS on Moving AI Berlin_0_512 (octile costs), the 5 longest problems of its scenario file"
    "$client" scen --domain "$domain" --map "$map" --scen "$tmp/berlin_long.scen" --costs octile --algorithm astar
    "$client" scen --domain "$domain" --map "$map" --scen "$tmp/berlin_long.scen" --costs octile --algorithm rstar
  fi
  echo "== the server's status after the job"
  "$client" status --domain "$domain" --wait-ms 3000
  echo "== SIGTERM: the server answers what it holds and exits"
  kill -TERM "$pid"
  rc=0
  wait "$pid" || rc=$?
  trap - EXIT
  rm -rf "$tmp"
  if [ "$rc" -ne 0 ]; then
    echo "dev.sh: rstar-server exited $rc" >&2
    return 1
  fi
  echo "dev.sh: demo done (rstar-server exited 0)"
}

format_check() {
  local files
  mapfile -t files < <(cd "$root" && git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
  if [ ${#files[@]} -gt 0 ]; then
    (cd "$root" && clang-format --dry-run --Werror "${files[@]}")
  fi
  echo "dev.sh: format check passed on ${#files[@]} files"
}

# run_tests DIR BUILD: ctest, then the count of tests run and skipped; with CI set, a skip that
# tests/allowed_skips.txt does not allow in BUILD (release, asan, tsan) fails the run.
run_tests() {
  local dir=$1 build=$2 rc=0
  (cd "$root/$dir" && ctest --output-on-failure -j "$jobs" --timeout 900 \
    --output-junit "$root/$dir/ctest-junit.xml") || rc=$?
  bash "$root/tests/check_skips.sh" "$root/$dir/ctest-junit.xml" "$build" || rc=1
  return "$rc"
}

# The fuzz step: every libFuzzer target of tests/fuzz, built with clang (ASan + UBSan,
# coverage-guided), runs RSTAR_FUZZ_SECONDS (default 20) from its seed corpus. A crash, leak, hang
# (one input over 10 s) or broken invariant fails the step; the input and the log stay in
# build/fuzz/artifacts. New inputs go to a scratch folder, not to the repository's corpus.
fuzz() {
  local dir=build/fuzz seconds=${RSTAR_FUZZ_SECONDS:-20}
  CC=clang CXX=clang++ cmake -S "$root" -B "$root/$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DRSTAR_WERROR=ON -DRSTAR_FUZZ=ON -DRSTAR_BUILD_TESTS=OFF -DRSTAR_BUILD_BENCHMARKS=OFF \
    -DRSTAR_NATIVE=OFF
  local targets
  mapfile -t targets <"$root/$dir/tests/fuzz/fuzz_targets.txt"
  cmake --build "$root/$dir" -j "$jobs" --target "${targets[@]}"
  local artifacts=$root/$dir/artifacts scratch t
  mkdir -p "$artifacts"
  scratch=$(mktemp -d)
  for t in "${targets[@]}"; do
    echo "== fuzz $t: ${seconds}s from tests/fuzz/corpus/$t"
    mkdir -p "$scratch/$t"
    if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "$root/$dir/tests/fuzz/$t" "$scratch/$t" "$root/tests/fuzz/corpus/$t" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$artifacts/$t-" >"$artifacts/$t.log" 2>&1; then
      tail -n 80 "$artifacts/$t.log" >&2
      echo "dev.sh: fuzz target $t failed; its input and log are in $artifacts" >&2
      rm -rf "$scratch"
      exit 1
    fi
    grep -E '^#[0-9]+[[:space:]]+DONE|^stat::number_of_executed_units' "$artifacts/$t.log" || true
  done
  rm -rf "$scratch"
  echo "dev.sh: ${#targets[@]} fuzz targets ran ${seconds}s each without a failure"
}

test_all() {
  if [ -n "${CI:-}" ] && [ ! -d "$root/../shared/maps/movingai" ]; then
    echo "dev.sh: CI must have ../shared/maps; it is missing" >&2
    exit 1
  fi
  format_check
  build_release
  # tests/netns makes hosts from network namespaces (iproute2, a bridge, veth and TAP devices):
  # it needs root, which CI has; with CI set, a machine that cannot make them fails those tests.
  run_tests build/release release
  configure_build build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSTAR_WERROR=ON \
    -DRSTAR_SANITIZE=address,undefined -DRSTAR_BUILD_BENCHMARKS=OFF -DRSTAR_NATIVE=OFF
  # The sanitizer builds check every 7th Moving AI scenario line and flood the server with 20,000
  # hostile requests instead of 100,000, to stay within CI's time.
  RSTAR_SCEN_STRIDE=7 RSTAR_FLOOD_REQUESTS=20000 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    run_tests build/asan asan
  # ThreadSanitizer over every suite, the server's and the client library's above all. Cyclone is
  # not built with TSan; tests/wire/tsan_suppressions.cpp (linked into every test and binary of a
  # TSan build) silences only races whose top frame is in Cyclone (race_top:), so a race in rstar's
  # code, its listener callbacks on Cyclone's threads included, is reported.
  configure_build build/tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSTAR_WERROR=ON \
    -DRSTAR_SANITIZE=thread -DRSTAR_BUILD_BENCHMARKS=OFF -DRSTAR_NATIVE=OFF
  RSTAR_SCEN_STRIDE=7 RSTAR_FLOOD_REQUESTS=20000 TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 run_tests build/tsan tsan
  fuzz
}

case "${1:-}" in
  deps) deps ;;
  fuzz) deps && fuzz ;;
  build) deps && build_release ;;
  demo) deps && build_release && demo ;;
  test) deps && test_all ;;
  *)
    sed -n '2,9p' "${BASH_SOURCE[0]}"
    exit 2
    ;;
esac
