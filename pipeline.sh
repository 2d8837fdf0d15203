#!/usr/bin/env bash
# pipeline.sh - run the bodyflight analysis for one or more sessions and
# draw their figures.
#
#   ./pipeline.sh [-j N] [-o OUTDIR] [--force] [CONFIG...]
#
# Each CONFIG is a session config (YAML; see configs/README.md).  For each,
# in order: generate the recording if the config has a `synth` section,
# then run the stages its `pipeline.stages` names (default: all, in data
# flow order), each skipping itself when up to date, then draw the figures
# into OUTDIR/<name>/ (PNG and PDF).  With no CONFIG it runs the embedded
# demo: configs/demo/{instructor,student,elite}.yaml.
#
# Sessions run in parallel (-j N, 1..256, default: number of cores).  A
# broken config, a bad or repeated session name, or an unusable OUTDIR
# stops everything before any stage runs (exit 64, or 73 for OUTDIR).  A
# failing stage stops its session: the figures of the stages that
# succeeded are still drawn, and the pipeline exits 1 naming the session,
# the stage and its log.  SIGTERM / SIGINT stop every running stage (the
# session files stay as they were before that stage) and exit 143 / 130.
#
# Names and paths from configs and sessions reach programs only as
# arguments, never as shell, sed, awk or gnuplot code (session names obey
# the rule of lib/bf.h, checked by `bfq name`).
set -u -o pipefail
export LC_ALL=C.UTF-8
here=$(cd "$(dirname "$0")" && pwd)
# stages: $BF_BIN, else the build tree beside this script, else PATH
# (an installed copy)
if [ -n "${BF_BIN:-}" ]; then BIN=$BF_BIN
elif [ -x "$here/build/bin/euler" ]; then BIN=$here/build/bin
else BIN=$(dirname "$(command -v euler 2>/dev/null || echo ./euler)"); fi
OUT=out
JOBS=$(nproc 2>/dev/null || echo 2)
FORCE=
ALL_STAGES="xsens2h5 euler fit pca sim similarity dofrank freqresp track"

die() { local code=$1; shift; printf 'pipeline: %s\n' "$*" >&2; exit "$code"; }
while [ $# -gt 0 ]; do
    case $1 in
        -j) [ $# -ge 2 ] || die 64 "-j needs a number"; JOBS=$2; shift 2 ;;
        -j*) JOBS=${1#-j}; shift ;;
        -o) [ $# -ge 2 ] || die 64 "-o needs a folder"; OUT=$2; shift 2 ;;
        --force) FORCE=--force; shift ;;
        -h|--help) sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        --) shift; break ;;
        -*) die 64 "unknown option '$1' (see --help)" ;;
        *) break ;;
    esac
done
case $JOBS in
    ''|*[!0-9]*) die 64 "-j: expected a whole number of parallel sessions 1..256, got '$JOBS'" ;;
esac
[ "${#JOBS}" -le 3 ] && [ "$JOBS" -ge 1 ] && [ "$JOBS" -le 256 ] ||
    die 64 "-j: expected a whole number of parallel sessions 1..256, got '$JOBS'"
[ -n "$OUT" ] || die 64 "-o: the output folder is empty"
[ $# -gt 0 ] || set -- "$here"/configs/demo/instructor.yaml "$here"/configs/demo/student.yaml "$here"/configs/demo/elite.yaml
for s in $ALL_STAGES synth bfq; do
    [ -x "$BIN/$s" ] || die 1 "$BIN/$s is missing: run 'make' first"
done
bfq() { "$BIN/bfq" "$@"; }

# Stages a config asks for, validated against the known names.
stages_of() {
    local c=$1 list s
    if [ "$(bfq kind "$c" pipeline.stages)" = absent ]; then list=$ALL_STAGES
    else list=$(bfq list "$c" pipeline.stages) || return 1; fi
    for s in $list; do
        case " $ALL_STAGES " in
            *" $s "*) ;;
            *) printf "pipeline: %s: pipeline.stages: unknown stage '%s' (known: %s)\n" "$c" "$s" "$ALL_STAGES" >&2; return 1 ;;
        esac
    done
    echo $list
}

# 1. Validate every config, its session name and every stage section
#    before running anything.
declare -A seen=()
names=()
for c in "$@"; do
    [ -f "$c" ] && [ -r "$c" ] || die 64 "$c: cannot read the config (not a readable regular file)"
    st=$(stages_of "$c") || exit 64
    n=$(bfq name "$c") || exit 64
    [ -z "${seen[$n]:-}" ] ||
        die 64 "$c: session name '$n' is also the name of ${seen[$n]}; each session needs its own (it names OUT/<name>)"
    seen[$n]=$c
    names+=("$n")
    for s in $st $( [ "$(bfq kind "$c" synth)" != absent ] && echo synth ); do
        if ! err=$("$BIN/$s" --config "$c" --print-config 2>&1 >/dev/null); then
            printf '%s\n' "$err" >&2
            die 64 "$c: the '$s' section is invalid (session '$n'); nothing was run"
        fi
    done
done

# the output folder, checked before anything is written into it
mkdir -p -- "$OUT" 2>/dev/null && [ -d "$OUT" ] && [ -w "$OUT" ] ||
    die 73 "$OUT: cannot create or write the output folder (-o)"
status=$(mktemp -d "$OUT/.status.XXXXXX" 2>/dev/null) ||
    die 73 "$OUT: cannot create a file in the output folder (-o)"

# last_lines LOG NAME: the last 3 non-empty lines of a stage log, each
# prefixed with the session name (as data: no sed program built from it).
last_lines() {
    local l
    grep -v '^[[:space:]]*$' "$1" | tail -n 3 | while IFS= read -r l; do
        printf '  %s: %s\n' "$2" "$l"
    done
}

# draw N DIR SES: the figures of one session; redrawn only when the
# session or the plot scripts changed.
draw() {
    local n=$1 dir=$2 ses=$3 stamp
    [ -f "$ses" ] || return 0
    stamp=$(cat -- "$ses" "$here"/plots/* 2>/dev/null | sha256sum | cut -c1-64)
    if [ -z "$FORCE" ] && [ -f "$dir/.figures" ] && [ "$(cat -- "$dir/.figures")" = "$stamp" ]; then
        printf 'pipeline: %s: figures in %s/ are up to date\n' "$n" "$dir"
        return 0
    fi
    rm -f -- "$dir/.figures"
    if ! "$here/plots/draw.sh" "$ses" "$dir" >"$dir/log/plots.log" 2>&1; then
        printf 'pipeline: %s: drawing figures failed; see %s\n' "$n" "$dir/log/plots.log" >&2
        tail -n 5 -- "$dir/log/plots.log" >&2; return 1
    fi
    printf '%s\n' "$stamp" >"$dir/.figures"
    printf 'pipeline: %s: figures in %s/\n' "$n" "$dir"
}

# 2. Run one session: recording, stages, figures.  Logs in OUT/<name>/log.
run_session() {
    local c=$1 n=$2 dir ses rec st s failed=
    dir=$OUT/$n; ses=$dir/session.h5
    mkdir -p -- "$dir/log" || { printf 'pipeline: %s: cannot create %s\n' "$n" "$dir/log" >&2; return 1; }
    if [ "$(bfq kind "$c" synth)" != absent ]; then
        rec=$dir/recording.mvnx
        if ! "$BIN/synth" --config "$c" "$rec" >"$dir/log/synth.log" 2>&1; then
            printf 'pipeline: %s: synth failed; see %s\n' "$n" "$dir/log/synth.log" >&2
            tail -n 5 -- "$dir/log/synth.log" >&2; return 1
        fi
    else
        rec=$(bfq path "$c" recording) || { printf "pipeline: %s: no 'recording' in %s\n" "$n" "$c" >&2; return 1; }
    fi
    st=$(stages_of "$c")
    for s in $st; do
        local args=(--config "$c" $FORCE)
        [ "$s" = xsens2h5 ] && args+=("$rec")
        if ! "$BIN/$s" "${args[@]}" "$ses" >"$dir/log/$s.log" 2>&1; then
            printf "pipeline: %s: stage '%s' failed; see %s\n" "$n" "$s" "$dir/log/$s.log" >&2
            tail -n 5 -- "$dir/log/$s.log" >&2
            failed=$s; break
        fi
        last_lines "$dir/log/$s.log" "$n"
    done
    # the figures of what the session holds, also after a failed stage
    draw "$n" "$dir" "$ses" || failed=${failed:-plots}
    [ -z "$failed" ]
}

# 3. Sessions in parallel, at most JOBS at a time, each in its own process
#    group (set -m) so that a signal stops it with all its stages.
set -m
pids=()
stop() {
    trap - TERM INT HUP
    local p
    for p in "${pids[@]}"; do kill -TERM -- "-$p" 2>/dev/null; done
    wait 2>/dev/null
    rm -rf -- "$status"
    printf 'pipeline: stopped by a signal; the running stages were stopped (their sessions are as they were before them)\n' >&2
    exit "$1"
}
trap 'stop 143' TERM
trap 'stop 130' INT
trap 'stop 129' HUP
i=0
for c in "$@"; do
    while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n; done
    n=${names[i]}
    i=$((i + 1))
    ( trap - TERM INT HUP; run_session "$c" "$n"; echo $? >"$status/$i" ) &
    pids+=($!)
done
wait
fail=0
for ((k = 1; k <= i; k++)); do
    [ "$(cat -- "$status/$k" 2>/dev/null)" = 0 ] || fail=1
done
rm -rf -- "$status"
[ $fail = 0 ] || die 1 "at least one session failed (see above)"
