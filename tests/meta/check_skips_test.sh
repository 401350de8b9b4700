#!/usr/bin/env bash
# tests/check_skips.sh on made-up JUnit files: an allowed skip passes in its build and fails in
# another, an unlisted skip fails with CI set and only warns without it, and the counts are right.
set -euo pipefail
check=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/allow.txt" <<'LIST'
# comment
Alloc.Skips* asan,tsan by design
LIST
junit() {
  {
    echo '<testsuite name="x" tests="3">'
    echo '	<testcase name="Plain.Runs" classname="Plain.Runs" time="0.1" status="run">'
    echo '	</testcase>'
    for t in "$@"; do
      echo "	<testcase name=\"$t\" classname=\"$t\" time=\"0\" status=\"notrun\">"
      echo '		<skipped message="SKIP_REGULAR_EXPRESSION_MATCHED"/>'
      echo '	</testcase>'
    done
    echo '</testsuite>'
  } >"$tmp/j.xml"
}
fail() { echo "check_skips_test: $*" >&2; exit 1; }

junit Alloc.SkipsUnderASan
out=$(CI=1 bash "$check" "$tmp/j.xml" asan "$tmp/allow.txt") || fail "an allowed skip failed: $out"
[[ $out == *"1 tests run (0 failed), 1 skipped (1 by design, 0 not in allow.txt)"* ]] || fail "counts: $out"
if CI=1 bash "$check" "$tmp/j.xml" release "$tmp/allow.txt" >/dev/null 2>&1; then
  fail "a skip allowed in asan passed in release"
fi
junit Maps.NeedTheFolder
if CI=1 bash "$check" "$tmp/j.xml" release "$tmp/allow.txt" >/dev/null 2>&1; then
  fail "an unlisted skip passed with CI set"
fi
out=$(env -u CI bash "$check" "$tmp/j.xml" release "$tmp/allow.txt") || fail "without CI a skip fails"
[[ $out == *"skipped: Maps.NeedTheFolder"* ]] || fail "the skip is not named: $out"
# The real allow list parses, and every line has a build list and a reason.
while read -r pattern where reason; do
  [[ -z $pattern || $pattern == \#* ]] && continue
  [[ -n $where && -n $reason ]] || fail "allowed_skips.txt: '$pattern' needs builds and a reason"
done <"$(dirname "$check")/allowed_skips.txt"
echo "check_skips_test: passed"
