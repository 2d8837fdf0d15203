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
# Sessions run in parallel (-j N, default: number of cores).  A broken
# config stops everything before any stage runs; a failing stage stops its
# session and the pipeline exits non-zero, naming the session, the stage
# and its log.
set -u -o pipefail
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

die() { echo "pipeline: $*" >&2; exit 1; }
while [ $# -gt 0 ]; do
    case $1 in
        -j) JOBS=$2; shift 2 ;;
        -j*) JOBS=${1#-j}; shift ;;
        -o) OUT=$2; shift 2 ;;
        --force) FORCE=--force; shift ;;
        -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) die "unknown option $1 (see --help)" ;;
        *) break ;;
    esac
done
[ $# -gt 0 ] || set -- "$here"/configs/demo/instructor.yaml "$here"/configs/demo/student.yaml "$here"/configs/demo/elite.yaml
for s in $ALL_STAGES synth bfq; do
    [ -x "$BIN/$s" ] || die "$BIN/$s is missing: run 'make' first"
done
bfq() { "$BIN/bfq" "$@"; }

# Stages a config asks for, validated against the known names.
stages_of() {
    local c=$1 list
    if [ "$(bfq kind "$c" pipeline.stages)" = absent ]; then list=$ALL_STAGES
    else list=$(bfq list "$c" pipeline.stages) || return 1; fi
    for s in $list; do
        case " $ALL_STAGES " in *" $s "*) ;; *) echo "pipeline: $c: pipeline.stages: unknown stage '$s'" >&2; return 1 ;; esac
    done
    echo $list
}

name_of() { bfq get "$1" name "$(basename "$1" .yaml)"; }

# 1. Validate every config and every stage section before running anything.
for c in "$@"; do
    [ -r "$c" ] || die "$c: cannot read the config"
    st=$(stages_of "$c") || exit 1
    n=$(name_of "$c") || exit 1
    for s in $st $( [ "$(bfq kind "$c" synth)" != absent ] && echo synth ); do
        if ! err=$("$BIN/$s" --config "$c" --print-config 2>&1 >/dev/null); then
            echo "$err" >&2
            die "$c: the '$s' section is invalid (session '$n'); nothing was run"
        fi
    done
done

# 2. Run one session: recording, stages, figures.  Logs in OUT/<name>/log.
run_session() {
    local c=$1 n dir ses rec st
    n=$(name_of "$c"); dir=$OUT/$n; ses=$dir/session.h5
    mkdir -p "$dir/log"
    if [ "$(bfq kind "$c" synth)" != absent ]; then
        rec=$dir/recording.mvnx
        if ! "$BIN/synth" --config "$c" "$rec" >"$dir/log/synth.log" 2>&1; then
            echo "pipeline: $n: synth failed; see $dir/log/synth.log" >&2
            tail -n 5 "$dir/log/synth.log" >&2; return 1
        fi
    else
        rec=$(bfq path "$c" recording) || { echo "pipeline: $n: no 'recording' in $c" >&2; return 1; }
    fi
    st=$(stages_of "$c")
    for s in $st; do
        local args=(--config "$c" $FORCE)
        [ "$s" = xsens2h5 ] && args+=("$rec")
        if ! "$BIN/$s" "${args[@]}" "$ses" >"$dir/log/$s.log" 2>&1; then
            echo "pipeline: $n: stage '$s' failed; see $dir/log/$s.log" >&2
            tail -n 5 "$dir/log/$s.log" >&2; return 1
        fi
        sed "s/^/  $n: /" "$dir/log/$s.log" | grep -v '^\s*$' | tail -n 3
    done
    # figures: redrawn only when the session or the plot scripts changed
    local stamp
    stamp=$(cat "$ses" "$here"/plots/* 2>/dev/null | sha256sum | cut -c1-64)
    if [ -z "$FORCE" ] && [ -f "$dir/.figures" ] && [ "$(cat "$dir/.figures")" = "$stamp" ]; then
        echo "pipeline: $n: figures in $dir/ are up to date"
        return 0
    fi
    rm -f "$dir/.figures"
    if ! "$here/plots/draw.sh" "$ses" "$dir" >"$dir/log/plots.log" 2>&1; then
        echo "pipeline: $n: drawing figures failed; see $dir/log/plots.log" >&2
        tail -n 5 "$dir/log/plots.log" >&2; return 1
    fi
    echo "$stamp" > "$dir/.figures"
    echo "pipeline: $n: figures in $dir/"
}

# 3. Sessions in parallel, at most JOBS at a time.
mkdir -p "$OUT"
status=$(mktemp -d "$OUT/.status.XXXXXX")
i=0
for c in "$@"; do
    while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n; done
    i=$((i + 1))
    ( run_session "$c"; echo $? > "$status/$i" ) &
done
wait
fail=0
for f in "$status"/*; do [ "$(cat "$f")" = 0 ] || fail=1; done
rm -rf "$status"
[ $fail = 0 ] || die "at least one session failed (see above)"
