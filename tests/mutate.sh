#!/bin/sh
# tests/mutate.sh - the project's mutation check: does the test suite catch
# small, plausible bugs in lib/?
#
#   tests/mutate.sh            run every mutant of tests/mutants.txt
#   tests/mutate.sh ID...      run only these mutants
#   tests/mutate.sh --quick [ID...]  module tests only (a quick look
#                              while writing tests: no full suite)
#   tests/mutate.sh --check    only check that every mutant still applies
#                              (its original text occurs exactly once)
#   tests/mutate.sh --list     list the mutants
#   tests/mutate.sh --show ID.. the source diff of these mutants (all: no ID)
#
# Each mutant is a small source edit (a sign flip, swapped arguments, an
# off-by-one, a dropped factor, < for <=, a skipped term) given as file +
# exact original text + replacement (tests/mutants.txt says how).  For each
# one: apply it, rebuild (optimised, -j$MUTATE_JOBS), run its module tests;
# only if they all pass, build everything and run the rest of the fast
# suite (unit tests, then stage tests, the demo last), stopping at the
# first failure; restore.  A mutant is killed when a test fails, crashes
# or times out.  At the end: the kill rate and every survivor, with the
# reason when the list documents it as equivalent.
#
# Nothing is done in your tree: the check works on two copies in a
# temporary directory (a pristine one, which tells whether a test passes
# without the mutant, and the one mutated), removed on exit, also when
# interrupted.  Not part of `make test` (it takes a while: `make mutate`).
#
# Environment: MUTATE_JOBS (parallel build jobs, default: cores),
# MUTATE_KEEP=1 (keep the temporary directory), MUTATE_VERBOSE=1 (show
# the first failures of each killing test), MUTATE_EQUIVALENT_FULL=1 (run
# the whole suite on mutants documented as equivalent too; by default they
# run their module tests only).
#
# Exit status: 0 when every mutant applied and built, and every survivor
# is documented as equivalent; 1 otherwise; 2 when the list does not match
# the code (fix tests/mutants.txt: the code it targets moved).
set -u
# The whole script is one function, read in full before it runs: editing
# this file (or pulling) while a check runs cannot change what it does.
main() {

root=$(cd "$(dirname "$0")/.." && pwd)
list=$root/tests/mutants.txt
jobs=${MUTATE_JOBS:-$(nproc 2>/dev/null || echo 2)}
mode=run
quick=0
case "${1:-}" in
    --check) mode=check; shift ;;
    --list) mode=list; shift ;;
    --show) mode=show; shift ;;
    --quick) quick=1; shift ;;
    -h|--help) sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "mutate.sh: unknown option '$1' (see --help)" >&2; exit 64 ;;
esac

tmp=$(mktemp -d "${TMPDIR:-/tmp}/bodyflight-mutate.XXXXXX") || exit 73
child=""
cleanup() {
    # the running build or test: timeout(1) passes the signal on to it
    # and everything it started, and waits for them
    if [ -n "$child" ]; then
        kill -TERM "$child" 2>/dev/null
        wait "$child" 2>/dev/null
    fi
    if [ "${MUTATE_KEEP:-0}" = 1 ]; then
        echo "mutate.sh: kept $tmp" >&3
    else
        rm -rf "$tmp"
    fi
}
# fd 3: the terminal's stderr, also while a wait has stderr redirected
exec 3>&2
trap cleanup EXIT
trap 'echo "mutate.sh: interrupted" >&3; exit 130' INT
trap 'echo "mutate.sh: terminated" >&3; exit 143' TERM HUP
trap 'exit 141' PIPE

# ---- the list ----------------------------------------------------------------
# Parsed into $tmp/m/NNN/: id, file, tests, why, equiv, and edit pairs
# from.K / to.K (exact text, no trailing newline).
mkdir -p "$tmp/m"
awk -v out="$tmp/m" '
    function fail(msg) { printf "%s:%d: %s\n", FILENAME, NR, msg > "/dev/stderr"; bad = 1 }
    function put(name, text) { printf "%s", text > (dir "/" name); close(dir "/" name) }
    /^[ \t]*(#|$)/ { next }
    /^mutant[ \t]/ {
        if (k > 0 && !haveto) fail("edit " k " of the mutant above has no + line")
        last = ""; haveto = 0
        n++; k = 0; dir = sprintf("%s/%03d", out, n)
        system("mkdir -p \"" dir "\"")
        if (NF < 4) { fail("mutant needs: mutant ID FILE TEST..."); next }
        if ($2 in seen) fail("duplicate mutant id " $2)
        seen[$2] = 1
        put("id", $2); put("file", $3)
        t = $4; for (i = 5; i <= NF; i++) t = t " " $i
        put("tests", t)
        next
    }
    n == 0 { fail("text before the first mutant line"); next }
    # "| TEXT" continues the - or + text above it on a new line
    /^\|( |$)/ {
        if (last == "") { fail("a | line must follow a - or + line"); next }
        text[last] = text[last] "\n" (length($0) > 1 ? substr($0, 3) : "")
        put(last, text[last]); next
    }
    { last = "" }
    /^- / { if (k > 0 && !haveto) fail("edit " k " has no + line"); k++; last = "from." k; text[last] = substr($0, 3); put(last, text[last]); haveto = 0; next }
    /^-$/ { fail("empty original text"); next }
    /^\+( |$)/ {
        if (k == 0 || haveto) { fail("a + line must follow a - line"); next }
        last = "to." k; text[last] = length($0) > 1 ? substr($0, 3) : ""
        put(last, text[last]); haveto = 1; next
    }
    /^why: / { put("why", substr($0, 6)); next }
    /^equivalent: / { put("equiv", substr($0, 13)); next }
    { fail("cannot read this line") }
    END { if (k > 0 && !haveto) fail("the last edit has no + line"); exit bad }
' "$list" || { echo "mutate.sh: $list is malformed" >&2; exit 2; }

mutants=$(ls "$tmp/m")
# a selection by id
if [ $# -gt 0 ]; then
    sel=""
    for want in "$@"; do
        found=""
        for m in $mutants; do
            [ "$(cat "$tmp/m/$m/id")" = "$want" ] && found=$m
        done
        [ -n "$found" ] || { echo "mutate.sh: no mutant '$want' in $list" >&2; exit 64; }
        sel="$sel $found"
    done
    mutants=$sel
fi

if [ "$mode" = list ]; then
    for m in $mutants; do
        printf '%-28s %-18s %s\n' "$(cat "$tmp/m/$m/id")" \
            "$(cat "$tmp/m/$m/file")" "$(cat "$tmp/m/$m/why" 2>/dev/null)" \
            2>/dev/null || exit 0
    done
    exit 0
fi

# Apply edit K of mutant dir $1 to file $2 in place.  Fails (status 3)
# unless the original text occurs exactly once.  The texts reach awk
# through the environment, never as program text.
apply_edit() {
    MUT_FROM=$(cat "$1/from.$3") MUT_TO=$(cat "$1/to.$3" 2>/dev/null) \
    MUT_OUT="$2.mut" awk '
        BEGIN { RS = "\001"; ORS = "" }
        {
            s = s $0
        }
        END {
            from = ENVIRON["MUT_FROM"]; to = ENVIRON["MUT_TO"]
            n = 0; rest = s; pos = 0
            while ((i = index(rest, from)) > 0) {
                n++; if (n == 1) at = pos + i
                pos += i + length(from) - 1; rest = substr(rest, i + length(from))
            }
            if (n != 1) { print n > "/dev/stderr"; exit 3 }
            printf "%s%s%s", substr(s, 1, at - 1), to, substr(s, at + length(from)) > ENVIRON["MUT_OUT"]
        }
    ' "$2" 2>"$2.count" || return 3
    mv "$2.mut" "$2"
}

# Apply every edit of mutant $1 to the tree $2 (its file must be there).
apply_mutant() {
    am_d=$tmp/m/$1
    am_f=$2/$(cat "$am_d/file")
    am_k=1
    while [ -e "$am_d/from.$am_k" ]; do
        if ! apply_edit "$am_d" "$am_f" "$am_k"; then
            echo "$(cat "$am_d/id"): edit $am_k: the original text occurs $(cat "$am_f.count" 2>/dev/null || echo 0) times in $(cat "$am_d/file"), not once:" >&2
            sed "s/^/    | /" "$am_d/from.$am_k" >&2; echo >&2
            rm -f "$am_f.mut" "$am_f.count"
            return 3
        fi
        rm -f "$am_f.count"
        am_k=$((am_k + 1))
    done
    [ "$am_k" -gt 1 ] || { echo "$(cat "$am_d/id"): no edits" >&2; return 3; }
}

# ---- does every mutant still apply? ------------------------------------------
mkdir -p "$tmp/check"
stale=0
for m in $mutants; do
    d=$tmp/m/$m
    f=$(cat "$d/file")
    if [ ! -f "$root/$f" ]; then
        echo "$(cat "$d/id"): no file $f" >&2; stale=$((stale + 1)); continue
    fi
    for t in $(cat "$d/tests"); do
        case $t in
            *.sh) [ -f "$root/tests/$t" ] ;;
            *) [ -f "$root/tests/$t.c" ] ;;
        esac || { echo "$(cat "$d/id"): no test $t in tests/" >&2; stale=$((stale + 1)); }
    done
    mkdir -p "$tmp/check/$(dirname "$f")"
    cp "$root/$f" "$tmp/check/$f"
    apply_mutant "$m" "$tmp/check" || stale=$((stale + 1))
    cp "$root/$f" "$tmp/check/$f"
done
if [ "$stale" -gt 0 ]; then
    echo "mutate.sh: $stale mutant(s) no longer match the code: update $list" >&2
    exit 2
fi
# every lib module has mutants
uncovered=""
for c in "$root"/lib/*.c; do
    c=lib/$(basename "$c")
    grep -q "^mutant[ 	][^ 	]*[ 	]$c[ 	]" "$list" || uncovered="$uncovered $c"
done
[ -n "$uncovered" ] && echo "mutate.sh: lib modules without mutants:$uncovered" >&2
if [ "$mode" = show ]; then
    for m in $mutants; do
        f=$(cat "$tmp/m/$m/file")
        mkdir -p "$tmp/show/a/$(dirname "$f")" "$tmp/show/b/$(dirname "$f")"
        cp "$root/$f" "$tmp/show/a/$f"
        cp "$root/$f" "$tmp/show/b/$f"
        apply_mutant "$m" "$tmp/show/b"
        echo "# $(cat "$tmp/m/$m/id"): $(cat "$tmp/m/$m/why" 2>/dev/null)"
        (cd "$tmp/show" && diff -u "a/$f" "b/$f")
    done
    exit 0
fi
if [ "$mode" = check ]; then
    echo "mutate.sh: all $(echo $mutants | wc -w) mutants apply"
    [ -z "$uncovered" ]
    exit $?
fi

# ---- two copies of the tree --------------------------------------------------
copy_tree() {
    mkdir -p "$1"
    for x in "$root"/* "$root"/.[!.]*; do
        [ -e "$x" ] || continue
        case $(basename "$x") in build|bin|out|.git) continue ;; esac
        cp -R "$x" "$1/" || return 1
    done
    # test dependencies tests/deps.sh installed under build/ (read only)
    if [ -d "$root/build/deps" ]; then
        mkdir -p "$1/build" && ln -s "$root/build/deps" "$1/build/deps"
    fi
}
pristine=$tmp/pristine
mutated=$tmp/mutated
copy_tree "$pristine" && copy_tree "$mutated" || { echo "mutate.sh: cannot copy the tree" >&2; exit 73; }

# Run "$@" under timeout(1) with limit $1 s, in the background (so that a
# signal reaches our traps at once; timeout passes it on to the whole
# command), output to $out; its status is returned.
out=$tmp/out.txt
run_bg() {
    rb_limit=$1; shift
    timeout -k 10 "$rb_limit" "$@" >"$out" 2>&1 </dev/null 3>&- &
    child=$!
    { wait "$child"; } 2>/dev/null  # (no "Segmentation fault" notes)
    rb_rc=$?
    child=""
    return $rb_rc
}

# Build targets in tree $1 (optimised; warnings never stop a mutant).
build() {
    b_dir=$1; shift
    run_bg 3600 make -C "$b_dir" -j"$jobs" CFLAGS=-O2 WARN=-w "$@"
}

unit_tests=$(cd "$root" && ls tests/test_*.c | sed 's|^tests/||; s|\.c$||')
# stage tests, slowest last; slurm_test.sh is left out: it tests the
# driver on a cluster (pipeline.sh --slurm), not lib/, and takes minutes
shell_tests=$(cd "$root/tests" && ls *_test.sh | grep -v -e '^demo_test.sh$' -e '^plots_test.sh$' -e '^slurm_test.sh$')
for s in plots_test.sh demo_test.sh; do
    [ -f "$root/tests/$s" ] && shell_tests="$shell_tests $s"
done
all_unit_bins=$(for u in $unit_tests; do printf 'build/tests/%s ' "$u"; done)

# Run test $2 (test_x or x_test.sh) in tree $1 with timeout $3 s;
# passes (0) when it exits 0 and reports no failure, as tests/run.sh.
run_test() {
    mkdir -p "$1/build/tmp/mutate"
    case $2 in
        *.sh) rt_cmd="sh tests/$2" ;;
        *) rt_cmd="build/tests/$2" ;;
    esac
    run_bg "$3" env -C "$1" BF_BIN=build/bin BF_TESTS=build/tests \
        BF_TESTDATA=tests/data BF_TMP=build/tmp/mutate $rt_cmd || return 1
    line=$(grep -E '^[A-Za-z0-9_.-]+: [0-9]+ passed, [0-9]+ failed$' "$out" | tail -n 1)
    [ -n "$line" ] && [ "${line##* passed, }" = "0 failed" ]
}

# ---- baseline: each test on the pristine tree, once, when first needed -------
mkdir -p "$tmp/base"
echo "mutate.sh: building the pristine copy ($jobs jobs)"
if ! build "$pristine" all $all_unit_bins; then
    tail -n 30 "$out" >&2
    echo "mutate.sh: the unmodified tree does not build" >&2
    exit 1
fi
# baseline TEST: 0 usable (its time in $tmp/base/TEST), 1 fails unmutated
baseline() {
    b=$tmp/base/$1
    if [ ! -e "$b" ]; then
        bt0=$(date +%s)
        if run_test "$pristine" "$1" 3600; then
            echo $(( $(date +%s) - bt0 )) >"$b"
        else
            echo fail >"$b"
            echo "mutate.sh: WARNING: $1 fails on the unmodified tree; it cannot judge mutants:" >&2
            grep -E 'FAIL|rror' "$out" | head -n 5 | sed 's/^/    | /' >&2
        fi
    fi
    [ "$(cat "$b")" != fail ]
}
limit_of() { echo $(( $(cat "$tmp/base/$1") * 5 + 60 )); }

# ---- the mutants ---------------------------------------------------------------
total=0 killed=0 survived=0 invalid=0 equiv_survived=0 equiv_killed=""
survivors="" broken_base=""
start=$(date +%s)
for m in $mutants; do
    d=$tmp/m/$m
    id=$(cat "$d/id")
    f=$(cat "$d/file")
    first=$(cat "$d/tests")
    total=$((total + 1))
    t0=$(date +%s)
    cp "$pristine/$f" "$tmp/orig"
    apply_mutant "$m" "$mutated" || { invalid=$((invalid + 1)); continue; }
    verdict="" by=""
    # tier 1: the module's own tests
    need_all=0 bins=""
    for t in $first; do
        case $t in
            *.sh) need_all=1 ;;
            *) bins="$bins build/tests/$t" ;;
        esac
    done
    if [ "$need_all" = 1 ]; then targets="all $bins"; else targets=$bins; fi
    if ! build "$mutated" $targets; then
        verdict=BUILD
    else
        for t in $first; do
            baseline "$t" || { broken_base="$broken_base $t"; continue; }
            if ! run_test "$mutated" "$t" "$(limit_of "$t")"; then
                verdict=KILLED by=$t; break
            fi
        done
    fi
    # tier 2: the rest of the fast suite
    # (skipped in --quick mode, and for a mutant documented as equivalent
    # unless MUTATE_EQUIVALENT_FULL=1: it changes nothing observable)
    if [ -z "$verdict" ] && { [ "$quick" = 1 ] ||
        { [ -e "$d/equiv" ] && [ "${MUTATE_EQUIVALENT_FULL:-0}" != 1 ]; }; }; then
        verdict=SURVIVED
    elif [ -z "$verdict" ]; then
        if ! build "$mutated" all $all_unit_bins; then
            verdict=BUILD
        else
            for t in $unit_tests $shell_tests; do
                case " $first " in *" $t "*) continue ;; esac
                baseline "$t" || { broken_base="$broken_base $t"; continue; }
                if ! run_test "$mutated" "$t" "$(limit_of "$t")"; then
                    verdict=KILLED by=$t; break
                fi
            done
        fi
    fi
    [ -n "$verdict" ] || verdict=SURVIVED
    if [ "$verdict" = KILLED ] && [ "${MUTATE_VERBOSE:-0}" = 1 ]; then
        grep -E 'FAIL|rror' "$out" | head -n 3 | sed 's/^/      | /'
    fi
    if [ "$verdict" = BUILD ]; then
        grep -E 'error' "$out" | head -n 5 | sed 's/^/      | /' >&2
    fi
    cp "$tmp/orig" "$mutated/$f"   # restore (a new mtime: make rebuilds it)
    dt=$(( $(date +%s) - t0 ))
    case $verdict in
        KILLED)
            killed=$((killed + 1))
            [ -e "$d/equiv" ] && equiv_killed="$equiv_killed $id"
            printf 'killed    %-28s by %s (%d s)\n' "$id" "$by" "$dt" ;;
        SURVIVED)
            survived=$((survived + 1))
            if [ -e "$d/equiv" ]; then
                equiv_survived=$((equiv_survived + 1))
                printf 'survived  %-28s equivalent: %s\n' "$id" "$(cat "$d/equiv")"
            else
                survivors="$survivors $id"
                printf 'SURVIVED  %-28s %s: %s (%d s)\n' "$id" "$f" "$(cat "$d/why" 2>/dev/null)" "$dt"
            fi ;;
        BUILD)
            invalid=$((invalid + 1))
            printf 'NO BUILD  %-28s the mutant does not compile: fix it in the list\n' "$id" ;;
    esac
done

# ---- summary -----------------------------------------------------------------
valid=$((total - invalid))
echo
if [ "$valid" -gt 0 ]; then
    rate=$(awk -v k="$killed" -v n="$valid" 'BEGIN { printf "%.1f", 100 * k / n }')
    echo "mutants: $total, killed $killed, survived $survived ($equiv_survived documented equivalent), invalid $invalid"
    echo "kill rate: $killed / $valid = $rate % ($(( $(date +%s) - start )) s)"
fi
[ -n "$survivors" ] && echo "survivors without an explanation (a missing test, or document them as equivalent):$survivors"
[ -n "$equiv_killed" ] && echo "documented as equivalent but killed (drop the 'equivalent:' line):$equiv_killed"
if [ -n "$broken_base" ]; then
    echo "tests failing on the unmodified tree (not used):$(echo "$broken_base" | tr ' ' '\n' | sort -u | tr '\n' ' ')"
fi
[ -n "$uncovered" ] && echo "lib modules without mutants (add some to $list):$uncovered"
[ "$quick" = 1 ] && echo "(--quick: a survivor survived its module tests only; the rest of the suite was not run)"
[ -z "$survivors" ] && [ "$invalid" = 0 ] && [ -z "$equiv_killed" ] && [ -z "$uncovered" ] && [ -z "$broken_base" ]
}

main "$@"
exit $?
