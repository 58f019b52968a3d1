#!/bin/sh
# CI check after ctest (issue 12 item 5): when the shared data folder exists, every test
# labelled "data" must have run; a data test that skipped (or did not run at all) fails CI.
#
#   test/check_no_skips.sh [BUILD_DIR]      (default: build; run after ctest)
#
# Reads the data folder from BUILD_DIR/CMakeCache.txt (PCL_CONSENSUS_TEST_DATA_DIR), the
# data tests from `ctest -N -L data` and what happened from ctest's
# Testing/Temporary/LastTest.log, where a skipped test says "Skip regular expression
# found in output" (every entry's skip regex is "SKIPPED:", test/run_reporting_skips.sh).
# Other skips (app_render without xvfb-run) are listed, not failed: they depend on the
# machine, not on the data.
build=${1:-build}
cache="$build/CMakeCache.txt"
log="$build/Testing/Temporary/LastTest.log"
if [ ! -f "$cache" ]; then
  echo "check_no_skips: $cache not found (configure first)"
  exit 1
fi
data=$(sed -n 's/^PCL_CONSENSUS_TEST_DATA_DIR:[A-Z]*=//p' "$cache")
if [ ! -f "$log" ]; then
  echo "check_no_skips: $log not found (run ctest first)"
  exit 1
fi
ran=$(sed -n 's/^[0-9]*\/[0-9]* Test: //p' "$log")
skipped=$(awk '/^[0-9]+\/[0-9]+ Test: / { name = $3 }
               /^Skip regular expression found in output/ { print name }' "$log")
# `ctest -N` rewrites LastTest.log (with no test in it): keep the real one.
saved=$(mktemp) || exit 1
cp "$log" "$saved"
data_tests=$(ctest --test-dir "$build" -N -L '^data$' | sed -n 's/^ *Test *#[0-9]*: //p')
cp "$saved" "$log"
rm -f "$saved"
for t in $skipped; do
  echo "check_no_skips: skipped: $t"
done
if [ ! -d "$data" ]; then
  echo "check_no_skips: no shared data at '$data': data tests may skip"
  exit 0
fi
if [ -z "$data_tests" ]; then
  echo "check_no_skips: ctest lists no test labelled data in $build"
  exit 1
fi
status=0
for t in $data_tests; do
  if ! printf '%s\n' $ran | grep -Fqx "$t"; then
    echo "check_no_skips: data test $t did not run (shared data at $data)"
    status=1
  elif printf '%s\n' $skipped | grep -Fqx "$t"; then
    echo "check_no_skips: data test $t SKIPPED although the shared data is at $data"
    status=1
  fi
done
[ $status -eq 0 ] && echo "check_no_skips: all $(printf '%s\n' $data_tests | grep -c .)" \
  "data tests ran (shared data at $data)"
exit $status
