# tests/lib.sh - helpers for shell tests of the stages (sourced).
#
#   . tests/lib.sh
#   t_ok   "what"  cmd args...      passes when cmd exits 0
#   t_code 65 "what" cmd args...    passes when cmd exits with 65
#   t_grep "what" PATTERN FILE      passes when FILE matches PATTERN
#   t_done                          prints "NAME: N passed, N failed"
#
# Stages are run from $BF_BIN (set by tests/run.sh); scratch files go to a
# fresh directory $T.
T_PASS=0
T_FAIL=0
T_NAME=$(basename "$0" .sh)
BF_BIN=${BF_BIN:-build/bin}
T=${BF_TMP:-build/tmp}/$T_NAME
rm -rf "$T" && mkdir -p "$T"
T_LOG=$T/last.log

t_pass() { T_PASS=$((T_PASS + 1)); }
t_failmsg() {
    T_FAIL=$((T_FAIL + 1))
    echo "FAIL $T_NAME: $1" >&2
    [ -s "$T_LOG" ] && sed 's/^/     | /' "$T_LOG" | tail -n 15 >&2
    return 0
}
t_ok() {
    what=$1; shift
    if "$@" >"$T_LOG" 2>&1; then t_pass; else t_failmsg "$what (exit $?)"; fi
}
t_code() {
    want=$1; what=$2; shift 2
    "$@" >"$T_LOG" 2>&1; got=$?
    if [ "$got" = "$want" ]; then t_pass; else t_failmsg "$what (exit $got, want $want)"; fi
}
t_grep() {
    what=$1; pat=$2; file=$3
    if grep -q -E -- "$pat" "$file" 2>/dev/null; then t_pass; else
        cp "$file" "$T_LOG" 2>/dev/null; t_failmsg "$what (no /$pat/ in $file)"; fi
}
t_true() {
    what=$1; shift
    if "$@"; then t_pass; else t_failmsg "$what"; fi
}
t_done() {
    echo "$T_NAME: $T_PASS passed, $T_FAIL failed"
    [ "$T_FAIL" = 0 ]
}
