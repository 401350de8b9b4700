#!/usr/bin/env bash
# Counts the tests a ctest run ran and skipped, from its JUnit file (ctest --output-junit), and with
# CI set fails when a test skipped that tests/allowed_skips.txt does not allow in this build: ctest
# itself exits 0 with skips, so a suite that skips for a missing map folder, a missing capability
# or a guard gone wrong would pass unseen.
#   tests/check_skips.sh JUNIT_FILE BUILD [ALLOW_LIST]     BUILD: release, asan or tsan
set -euo pipefail

junit=$1
build=$2
allow=${3:-$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/allowed_skips.txt}

run=0 skipped=0 failed=0
unexpected=()
declare -a patterns=() builds=()
while read -r pattern where _; do
  [[ -z $pattern || $pattern == \#* ]] && continue
  patterns+=("$pattern")
  builds+=("$where")
done <"$allow"

allowed() {
  local name=$1 i
  for i in "${!patterns[@]}"; do
    # shellcheck disable=SC2053 # the pattern is a glob on purpose
    if [[ $name == ${patterns[$i]} ]] && [[ ${builds[$i]} == '*' || ,${builds[$i]}, == *,$build,* ]]; then
      return 0
    fi
  done
  return 1
}

while IFS= read -r line; do
  name=${line#*<testcase name=\"}
  name=${name%%\"*}
  name=${name//&quot;/\"}
  name=${name//&lt;/<}
  name=${name//&gt;/>}
  name=${name//&amp;/&}
  status=${line##*status=\"}
  status=${status%%\"*}
  case $status in
    run) run=$((run + 1)) ;;
    fail) failed=$((failed + 1)) ;;
    *)
      skipped=$((skipped + 1))
      allowed "$name" || unexpected+=("$name")
      ;;
  esac
done < <(grep -E '^[[:space:]]*<testcase name="' "$junit")

echo "check_skips: $build: $((run + failed)) tests run ($failed failed), $skipped skipped" \
  "($((skipped - ${#unexpected[@]})) by design, ${#unexpected[@]} not in $(basename "$allow"))"
if [ ${#unexpected[@]} -gt 0 ]; then
  printf 'check_skips:   skipped: %s\n' "${unexpected[@]}"
  if [ -n "${CI:-}" ]; then
    echo "check_skips: CI is set, and these tests skipped without being allowed to" >&2
    exit 1
  fi
fi
