#!/usr/bin/env bash
# Tests docker/Dockerfile's recipe without a container engine (none runs on CI's machines):
#  1. the build stage runs the README's setup script (docker/dev.sh deps) and CI's CMake build;
#  2. docker/runtime-packages.txt provides every shared library the installed binaries load
#     (ldd → dpkg -S), directly or through a listed package's dependencies;
#  3. the runtime stage runs as a non-root user with rstar-server as its entrypoint;
#  4. the HEALTHCHECK command, as the Dockerfile spells it, succeeds against the installed
#     rstar-server and fails (exit 3) once the server is gone.
# Usage: check_image_recipe.sh SOURCE_DIR BUILD_DIR WORK_DIR DOMAIN [SANITIZERS]
# A sanitized build's binaries also load the sanitizer runtimes, which the image (built without
# sanitizers) does not carry: with SANITIZERS set, those libraries are not looked for.
set -euo pipefail
src=$1 build=$2 work=$3 domain=$4 sanitizers=${5:-}
dockerfile=$src/docker/Dockerfile
packages_file=$src/docker/runtime-packages.txt
fail() { echo "FAIL: $*" >&2; exit 1; }

# ---- 1 and 3: the recipe -------------------------------------------------------------------
grep -Eq '^RUN bash /src/docker/dev.sh deps' "$dockerfile" ||
  fail "the build stage does not run docker/dev.sh deps (the README's setup)"
grep -Eq 'cmake -S /src -B /build .*-DRSTAR_WERROR=ON' "$dockerfile" ||
  fail "the build stage does not build as CI does (-DRSTAR_WERROR=ON)"
grep -Eq '^FROM debian:bookworm' "$dockerfile" || fail "the image is not Debian bookworm"
user=$(awk '$1 == "USER" {print $2}' "$dockerfile" | tail -1)
[ -n "$user" ] && [ "$user" != root ] && [ "$user" != 0 ] || fail "the runtime stage runs as root"
grep -Eq '^ENTRYPOINT \["rstar-server"\]' "$dockerfile" || fail "ENTRYPOINT is not rstar-server"
echo "ok: the recipe runs dev.sh deps, builds with -Werror, runs rstar-server as '$user'"

# ---- 2: runtime libraries ------------------------------------------------------------------
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
bins=("$work/prefix/bin/rstar-server" "$work/prefix/bin/rstar-client")
for b in "${bins[@]}"; do [ -x "$b" ] || fail "$b was not installed"; done

mapfile -t listed < <(grep -Ev '^\s*(#|$)' "$packages_file")
# Installed packages that come with the listed ones (their Depends and Pre-Depends, recursively).
declare -A provided=()
queue=("${listed[@]}")
while [ ${#queue[@]} -gt 0 ]; do
  p=${queue[0]}
  queue=("${queue[@]:1}")
  [ -n "${provided[$p]:-}" ] && continue
  provided[$p]=1
  deps=$(dpkg-query -W -f='${Depends}, ${Pre-Depends}' "$p" 2>/dev/null) ||
    fail "runtime package '$p' is not a Debian package installed here"
  for d in $(echo "$deps" | tr ',' '\n' | sed -E 's/\|.*//; s/\(.*\)//; s/:any//' | tr -d ' '); do
    [ -n "$d" ] && queue+=("$d")
  done
done
# Packages every debian:bookworm-slim image has (the C and C++ runtimes).
for base in libc6 libgcc-s1 libstdc++6; do provided[$base]=1; done

missing=()
for b in "${bins[@]}"; do
  while read -r lib; do
    real=$(readlink -f "$lib")
    pkg=$(dpkg -S "$real" 2>/dev/null || dpkg -S "$lib" 2>/dev/null || true)
    pkg=${pkg%%:*}
    [ -n "$pkg" ] || fail "$(basename "$b") loads $lib, which no Debian package provides"
    if [ -n "$sanitizers" ] && [[ $pkg =~ ^lib(asan|ubsan|tsan|lsan)[0-9]+$ ]]; then continue; fi
    [ -n "${provided[$pkg]:-}" ] || missing+=("$pkg ($(basename "$lib") for $(basename "$b"))")
  done < <(ldd "$b" | awk '/=> \// {print $3}')
done
if [ ${#missing[@]} -gt 0 ]; then
  printf 'FAIL: docker/runtime-packages.txt lacks %s\n' "${missing[@]}" >&2
  exit 1
fi
echo "ok: docker/runtime-packages.txt (${listed[*]}) provides every library of ${#bins[@]} binaries"

# ---- 4: the health check ---------------------------------------------------------------------
mapfile -t health < <(sed -n 's/.*CMD \[\(.*\)\].*/\1/p' "$dockerfile" | tr ',' '\n' |
  sed -E 's/^ *"//; s/" *$//')
[ "${health[0]:-}" = rstar-client ] || fail "HEALTHCHECK does not run rstar-client: ${health[*]}"
export PATH=$work/prefix/bin:$PATH
export RSTAR_DOMAIN=$domain RSTAR_PARTITIONS=rstar-image-test-$$
"$work/prefix/bin/rstar-server" --workers 1 --log-level warn &
server=$!
trap 'kill -TERM $server 2>/dev/null || true' EXIT
"${health[@]}" > "$work/health.out" || fail "the health check failed against a live server: $(cat "$work/health.out")"
grep -q "rstar-server\|WORKERS" "$work/health.out" || fail "the health check listed no server"
kill -TERM "$server"
wait "$server" || fail "rstar-server did not exit 0 on SIGTERM"
trap - EXIT
rc=0
"${health[@]}" > /dev/null 2>&1 || rc=$?
[ "$rc" -eq 3 ] || fail "the health check should fail (3) with no server, got $rc"
echo "ok: HEALTHCHECK '${health[*]}' passes with a server and fails (3) without one"
