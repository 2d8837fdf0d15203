#!/bin/sh
# tests/run.sh - run every unit-test program and shell test, sum the
# results and end with the line "N passed, N failed".
#   BF_TESTS  directory of built test programs (default build/tests)
#   BF_BIN    directory of built stages used by shell tests (default build/bin)
set -u
BF_TESTS=${BF_TESTS:-build/tests}
BF_BIN=${BF_BIN:-build/bin}
export BF_BIN BF_TESTS
export BF_TESTDATA=${BF_TESTDATA:-tests/data}
export BF_TMP=${BF_TMP:-build/tmp}
# LeakSanitizer is on; HDF5 keeps some global state until exit.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0}
mkdir -p "$BF_TMP"
pass=0 fail=0 broken=""
summ=$BF_TMP/summary.txt
: > "$summ"
for t in "$BF_TESTS"/test_* tests/*_test.sh; do
    [ -e "$t" ] || continue
    name=$(basename "$t")
    case "$t" in
        *.sh) out=$(sh "$t" 2>&1); rc=$? ;;
        *)    out=$("$t" 2>&1); rc=$? ;;
    esac
    line=$(printf '%s\n' "$out" | grep -E '^[A-Za-z0-9_.-]+: [0-9]+ passed, [0-9]+ failed$' | tail -n 1)
    if [ -z "$line" ]; then
        printf '%s\n' "$out" | tail -n 30
        echo "$name: crashed or printed no result (exit $rc)"
        fail=$((fail + 1)); broken="$broken $name"; continue
    fi
    p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/')
    f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed$/\1/')
    if [ "$rc" != 0 ] && [ "$f" = 0 ]; then f=1; fi
    [ "$f" != 0 ] && { printf '%s\n' "$out" | grep -v -E ': [0-9]+ passed, [0-9]+ failed$' | tail -n 40; broken="$broken $name"; }
    echo "$line"
    pass=$((pass + p)); fail=$((fail + f))
done
[ -n "$broken" ] && echo "failing:$broken"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
