#!/bin/sh
# tests/run.sh - run every unit-test program and shell test, sum the
# results and end with the line "N passed, N failed".
#   BF_TESTS      directory of built test programs (default build/tests)
#   BF_BIN        directory of built stages used by shell tests (default build/bin)
#   BF_TEST_JOBS  tests run at once (default: the number of cores).  Each
#                 test keeps to its own folder ($BF_TMP/NAME, C programs
#                 get it as their BF_TMP); the slowest
#                 start first; paper_test.sh runs after demo_test.sh, in the
#                 same lane (it reads the demo's sessions).
# Results are printed in name order, whatever order the tests finished in.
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
JOBS=${BF_TEST_JOBS:-$(nproc 2>/dev/null || echo 1)}
case $JOBS in ''|*[!0-9]*|0) echo "run.sh: BF_TEST_JOBS must be a positive number" >&2; exit 64 ;; esac
mkdir -p "$BF_TMP"
R=$BF_TMP/run
rm -rf "$R" && mkdir -p "$R" || exit 73

all=""
for t in "$BF_TESTS"/test_* tests/*_test.sh; do
    [ -e "$t" ] && all="$all $t"
done
# dispatch order: the slow ones first (measured on 2 cores), then the rest
slow="demo_test.sh test_session hostile_test.sh fulldisk_test.sh names_test.sh
pipeline_test.sh slurm_test.sh export_test.sh cohort_test.sh limits_test.sh
damage_test.sh xsens2h5_test.sh fit_test.sh test_fit"
{
    for s in $slow; do
        for t in $all; do [ "$(basename "$t")" = "$s" ] && echo "$t"; done
    done
    for t in $all; do
        n=$(basename "$t")
        case " $(echo $slow) paper_test.sh " in *" $n "*) ;; *) echo "$t" ;; esac
    done
} > "$R/order"
# paper_test.sh rides with demo_test.sh ("A+B": one lane, in order)
if [ -e tests/paper_test.sh ]; then
    if grep -qx 'tests/demo_test.sh' "$R/order"; then
        sed -i 's|^tests/demo_test.sh$|tests/demo_test.sh+tests/paper_test.sh|' "$R/order"
    else
        echo tests/paper_test.sh >> "$R/order"
    fi
fi

# one lane's item: each test of a "+" group in turn; its output, exit
# status and seconds go to $R/NAME.{out,rc,sec}
cat > "$R/one.sh" <<'EOF'
R=$1; shift
for t in $(echo "$1" | tr '+' ' '); do
    name=$(basename "$t")
    t0=$(date +%s)
    case "$t" in
        *.sh) sh "$t" > "$R/$name.out" 2>&1 ;;
        *)    BF_TMP=$BF_TMP/$name "$t" > "$R/$name.out" 2>&1 ;; # own folder
    esac
    echo $? > "$R/$name.rc"
    echo $(($(date +%s) - t0)) > "$R/$name.sec"
done
EOF
xargs -P "$JOBS" -n 1 sh "$R/one.sh" "$R" < "$R/order"

pass=0 fail=0 broken=""
for t in $all; do
    name=$(basename "$t")
    out=$R/$name.out
    rc=$(cat "$R/$name.rc" 2>/dev/null || echo "?")
    sec=$(cat "$R/$name.sec" 2>/dev/null || echo "?")
    line=$(grep -E '^[A-Za-z0-9_.-]+: [0-9]+ passed, [0-9]+ failed$' "$out" 2>/dev/null | tail -n 1)
    if [ -z "$line" ]; then
        tail -n 30 "$out" 2>/dev/null
        echo "$name: crashed or printed no result (exit $rc)"
        fail=$((fail + 1)); broken="$broken $name"; continue
    fi
    p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/')
    f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed$/\1/')
    if [ "$rc" != 0 ] && [ "$f" = 0 ]; then f=1; fi
    [ "$f" != 0 ] && { grep -v -E ': [0-9]+ passed, [0-9]+ failed$' "$out" | tail -n 40; broken="$broken $name"; }
    echo "$line ($sec s)"
    pass=$((pass + p)); fail=$((fail + f))
done
[ -n "$broken" ] && echo "failing:$broken"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
