#!/bin/sh
# ctest wrapper: runs a test command and says "SKIPPED:" (every entry's
# SKIP_REGULAR_EXPRESSION) when it did not really run, so ctest reports it as Skipped
# instead of Passed (issue 12 item 5).
#
#   run_reporting_skips.sh [--needs PATH]... COMMAND [ARGS...]
#
# --needs PATH  a file or folder the command needs (the shared data): when absent, print
#               "SKIPPED: ..." and do not run the command.
# The command's output is printed and its exit code returned. Only when it exits 0 and
# GoogleTest skipped a case ("[  SKIPPED ] Suite.Name" lines) is "SKIPPED:" added: a
# failing run is never turned into a skip (ctest's skip regex wins over the exit code,
# hence the check here and not a bare "[  SKIPPED ]" regex on the test's own output).
# The same for pytest (run with -rs): its "SKIPPED [n] ..." summary lines. A GoogleTest
# run whose filter selected no test fails (pytest exits 5 by itself): a renamed data test
# must not turn its entry into one that cannot fail.
while [ "$1" = "--needs" ]; do
  if [ ! -e "$2" ]; then
    echo "SKIPPED: $2 not found (shared data, see shared/data/README.md)"
    exit 0
  fi
  shift 2
done
log=$(mktemp "${TMPDIR:-/tmp}/pcl_consensus_test.XXXXXX") || exit 1
"$@" >"$log" 2>&1 &
child=$!
# ctest's timeout kills this shell; take the test with it (a hang must not linger).
trap 'kill -KILL $child 2>/dev/null; cat "$log"; rm -f "$log"; exit 1' INT TERM
wait $child
rc=$?
trap - INT TERM
cat "$log"
if [ $rc -eq 0 ]; then
  if grep -q '^\[==========\] 0 tests from 0 test suites ran' "$log"; then
    echo "the test filter selected no GoogleTest case (renamed?): $*"
    rc=1
  elif grep -q '^\[  SKIPPED \] [A-Za-z_]' "$log"; then
    echo "SKIPPED: $(grep -c '^\[  SKIPPED \] .* ([0-9]* ms)$' "$log") GoogleTest" \
      "case(s) did not run (their reasons above)"
  elif grep -q '^SKIPPED \[[0-9]*\] ' "$log"; then
    # pytest -rs: "SKIPPED [1] file:line: reason" in its short summary.
    echo "SKIPPED: pytest skipped $(grep -c '^SKIPPED \[[0-9]*\] ' "$log") case(s)" \
      "(their reasons above)"
  fi
fi
rm -f "$log"
exit $rc
