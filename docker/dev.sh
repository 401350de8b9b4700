#!/usr/bin/env bash
# rstar on a Debian bookworm machine, from nothing but the base system.
#   docker/dev.sh deps    install the Debian packages rstar needs (the Dockerfile runs this too)
#   docker/dev.sh build   deps + a release build in build/release
#   docker/dev.sh demo    build + the main job: rstar-server and rstar-client planning over DDS
#   docker/dev.sh test    deps + release, ASan+UBSan and TSan builds, every test, the format check,
#                         every fuzz target for RSTAR_FUZZ_SECONDS (20) each, and the image step
#   docker/dev.sh fuzz    deps + the fuzz targets alone (clang, libFuzzer)
#   docker/dev.sh image   deps + docker/Dockerfile built with buildah (base images from debootstrap,
#                         cached), rstar-server run from it, planned against, and its HEALTHCHECK run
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

# The container, built and run (docker/README.md): no image registry is reachable and no container
# engine's runtime works on CI's machines, so the base images docker/Dockerfile starts FROM are made
# with debootstrap (cached in RSTAR_IMAGE_CACHE), buildah builds the Dockerfile with chroot
# isolation into vfs storage kept there too, and `buildah run` runs rstar-server from the image on
# the host's network (domain RSTAR_IMAGE_DOMAIN, 190). The host's rstar-client plans against it, the
# image's own HEALTHCHECK command (read from the image) runs in the container, and the server must
# exit 0 on SIGTERM. The container and the server are removed and stopped on any failure.
image_cache=${RSTAR_IMAGE_CACHE:-/var/cache/rstar-image}
image_name=localhost/rstar:latest
image_ctr='' image_pid='' image_tmp=''

# buildah on rstar's own image store (as root: chroot isolation and vfs need no daemon or runtime).
image_buildah() {
  as_root buildah --storage-driver vfs --root "$image_cache/storage" --runroot /run/rstar-image "$@"
}

image_tools() {
  local p missing=()
  for p in buildah crun debootstrap; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return
  echo "dev.sh: installing ${missing[*]} (for the image)"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# debian:bookworm and debian:bookworm-slim as local images (localhost/debian:...), made as Debian's
# official images are: a minbase debootstrap from deb.debian.org with bookworm, bookworm-updates and
# bookworm-security, apt keeping no downloaded packages; the slim one without docs, man pages or
# translations. The rootfs tarball is cached; the images are made from it when missing.
image_base() {
  local tar=$image_cache/bookworm-minbase.tar t0=$SECONDS tmp name ctr mnt
  as_root mkdir -p "$image_cache"
  if [ ! -s "$tar" ]; then
    echo "== debootstrap --variant=minbase bookworm (the base images, cached in $tar)"
    tmp=$(as_root mktemp -d "$image_cache/debootstrap.XXXXXX")
    if ! as_root debootstrap --variant=minbase bookworm "$tmp/rootfs" http://deb.debian.org/debian \
      >"$tmp/debootstrap.log" 2>&1; then
      tail -n 30 "$tmp/debootstrap.log" >&2
      echo "dev.sh: debootstrap failed; its log is $tmp/debootstrap.log" >&2
      return 1
    fi
    as_root rm -f "$tmp/rootfs/etc/apt/sources.list"
    as_root tee "$tmp/rootfs/etc/apt/sources.list.d/debian.sources" >/dev/null <<'SOURCES'
Types: deb
URIs: http://deb.debian.org/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://deb.debian.org/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
    as_root tee "$tmp/rootfs/etc/apt/apt.conf.d/docker-clean" >/dev/null <<'APT'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
Acquire::Languages "none";
APT
    as_root find "$tmp/rootfs/var/lib/apt/lists" "$tmp/rootfs/var/cache/apt" "$tmp/rootfs/var/log" \
      -type f -delete
    as_root tar -C "$tmp/rootfs" --numeric-owner -cf "$tar.part" .
    as_root mv "$tar.part" "$tar"
    as_root rm -rf "$tmp"
    # Images made from an older tarball are stale.
    image_buildah rmi localhost/debian:bookworm localhost/debian:bookworm-slim >/dev/null 2>&1 || true
    echo "dev.sh: base rootfs made by debootstrap in $((SECONDS - t0)) s ($(du -h "$tar" | cut -f1))"
  fi
  for name in debian:bookworm debian:bookworm-slim; do
    image_buildah inspect --type image "localhost/$name" >/dev/null 2>&1 && continue
    ctr=$(image_buildah from --pull=never scratch)
    mnt=$(image_buildah mount "$ctr")
    as_root tar -C "$mnt" --numeric-owner -xf "$tar"
    if [ "$name" = debian:bookworm-slim ]; then
      as_root tee "$mnt/etc/dpkg/dpkg.cfg.d/docker" >/dev/null <<'SLIM'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/groff/*
path-exclude /usr/share/info/*
path-exclude /usr/share/lintian/*
path-exclude /usr/share/linda/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
SLIM
      as_root find "$mnt/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
      as_root find "$mnt/usr/share/doc" -mindepth 1 -type d -empty -delete
      as_root find "$mnt/usr/share/man" "$mnt/usr/share/groff" "$mnt/usr/share/info" \
        "$mnt/usr/share/lintian" "$mnt/usr/share/linda" -mindepth 1 -delete 2>/dev/null || true
      as_root find "$mnt/usr/share/locale" -mindepth 1 -maxdepth 1 -not -name locale.alias \
        -exec rm -rf {} + 2>/dev/null || true
    fi
    image_buildah umount "$ctr" >/dev/null
    image_buildah config --cmd '["bash"]' \
      --env PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "$ctr"
    image_buildah commit --quiet --format docker --rm "$ctr" "localhost/$name" >/dev/null
    echo "dev.sh: base image localhost/$name made ($(image_buildah images --format '{{.Size}}' "localhost/$name"))"
  done
  image_base_seconds=$((SECONDS - t0))
}

# On the way out, also after a failure: the server gets SIGTERM (buildah run, signalled itself,
# would SIGKILL it), buildah run and its helpers what remains after 10 s; then the container goes.
image_stop() {
  local server i
  if [ -n "$image_pid" ]; then
    if server=$(image_server_pid "$image_pid"); then
      as_root kill -TERM "$server" 2>/dev/null || true
    fi
    for ((i = 0; i < 100; i++)); do
      [ -n "$(ps -o pid= --ppid "$image_pid")" ] || break
      sleep 0.1
    done
    # shellcheck disable=SC2046
    as_root kill -TERM $(image_descendants "$image_pid") "$image_pid" 2>/dev/null || true
    wait "$image_pid" 2>/dev/null || true
    image_pid=''
  fi
  if [ -n "$image_ctr" ]; then
    image_buildah rm "$image_ctr" >/dev/null 2>&1 || true
    image_ctr=''
  fi
  [ -z "$image_tmp" ] || rm -rf "$image_tmp"
  image_tmp=''
}

image_fail() {
  echo "dev.sh: image: $*" >&2
  exit 1
}

# The rstar-server process that `buildah run` (PID $1) started: chroot isolation shares the host's
# PID namespace, so it is one of its descendants.
image_descendants() {
  local c
  for c in $(ps -o pid= --ppid "$1"); do
    echo "$c"
    image_descendants "$c"
  done
}

image_server_pid() {
  local c
  for c in $(ps -o pid= --ppid "$1"); do
    if [ "$(ps -o comm= -p "$c")" = rstar-server ]; then
      echo "$c"
      return 0
    fi
    image_server_pid "$c" && return 0
  done
  return 1
}

image() {
  local client=$root/build/release/client/rstar-client domain=${RSTAR_IMAGE_DOMAIN:-190}
  local t0 build_seconds size
  image_tools
  # The host's client: what a release build (dev.sh build, test) made, brought up to date.
  if [ ! -f "$root/build/release/build.ninja" ]; then
    cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRSTAR_WERROR=ON
  fi
  cmake --build "$root/build/release" -j "$jobs" --target rstar-client
  [ -x "$client" ] || image_fail "$client was not built"
  image_base
  echo "== buildah build -f docker/Dockerfile -t $image_name (chroot isolation, vfs storage, docker format)"
  t0=$SECONDS
  image_buildah build --isolation chroot --format docker --pull=never \
    --ignorefile "$root/docker/Dockerfile.dockerignore" -f "$root/docker/Dockerfile" \
    -t "$image_name" "$root" || image_fail "buildah could not build docker/Dockerfile"
  build_seconds=$((SECONDS - t0))
  # The previous build's image, untagged by this one, and intermediate images.
  image_buildah rmi --prune >/dev/null 2>&1 || true
  size=$(image_buildah images --format '{{.Size}}' "$image_name")
  image_check "$client" "$domain"
  echo "dev.sh: image $image_name: $size, built in $build_seconds s" \
    "(base images: $image_base_seconds s); its server planned for the host's client and passed its HEALTHCHECK"
}

# image_check CLIENT DOMAIN: rstar-server from the built image, a plan from the host's CLIENT, the
# image's HEALTHCHECK in the container, SIGTERM.
image_check() {
  local client=$1 domain=$2 health server rc
  # The HEALTHCHECK as the image carries it (buildah keeps it only in the docker format).
  mapfile -t health < <(image_buildah inspect --type image \
    --format '{{range .Docker.Config.Healthcheck.Test}}{{println .}}{{end}}' "$image_name")
  [ "${health[0]:-}" = CMD ] && [ ${#health[@]} -gt 1 ] ||
    image_fail "the image has no HEALTHCHECK CMD (got '${health[*]}')"
  health=("${health[@]:1}")

  trap image_stop EXIT
  image_tmp=$(mktemp -d)
  chmod 755 "$image_tmp"
  # The server in the container and the host's client meet on loopback: the image's own Cyclone
  # configuration (its container interface, multicast) is for a container network.
  install -m 644 "$root/idl/cyclonedds-loopback.xml" "$image_tmp/cyclonedds.xml"
  image_ctr=$(image_buildah from --pull=never --name "rstar-image-test-$$" "$image_name")
  local run=(image_buildah run --isolation chroot --network host
    -v "$image_tmp/cyclonedds.xml:/etc/rstar/loopback.xml:ro"
    -e CYCLONEDDS_URI=file:///etc/rstar/loopback.xml -e RSTAR_DOMAIN="$domain" "$image_ctr" --)
  echo "== rstar-server from $image_name (buildah run, host network, DDS domain $domain)"
  "${run[@]}" rstar-server --domain "$domain" --log-level info &
  image_pid=$!
  local -x CYCLONEDDS_URI=file://$root/idl/cyclonedds-loopback.xml
  "$client" status --domain "$domain" --wait-ms 30000 ||
    image_fail "the host's rstar-client found no server from the image on domain $domain"
  echo "== the host's rstar-client plans against it (R*, a generated 501x501 rectangle grid)"
  "$client" generate --type rect --seed 7 --out "$image_tmp/rect.map"
  "$client" plan --domain "$domain" --map "$image_tmp/rect.map" --start 0,250 --goal 500,250 \
    --algorithm rstar | tee "$image_tmp/plan.out" || image_fail "the plan from the host failed"
  grep -Eq '^status +ok$' "$image_tmp/plan.out" || image_fail "the plan's status is not ok"
  echo "== the image's HEALTHCHECK in the container: ${health[*]}"
  "${run[@]}" "${health[@]}" || image_fail "the HEALTHCHECK (${health[*]}) failed against the server"
  echo "== SIGTERM: the server answers what it holds and exits"
  server=$(image_server_pid "$image_pid") || image_fail "no rstar-server process under buildah run"
  as_root kill -TERM "$server"
  rc=0
  wait "$image_pid" || rc=$?
  image_pid=''
  [ "$rc" -eq 0 ] || image_fail "rstar-server in the container exited $rc on SIGTERM"
  image_stop
  trap - EXIT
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
  image
}

case "${1:-}" in
  deps) deps ;;
  fuzz) deps && fuzz ;;
  build) deps && build_release ;;
  image) deps && image ;;
  demo) deps && build_release && demo ;;
  test) deps && test_all ;;
  *)
    sed -n '2,11p' "${BASH_SOURCE[0]}"
    exit 2
    ;;
esac
