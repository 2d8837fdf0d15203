#!/usr/bin/env bash
# pipeline.sh - run the bodyflight analysis for one or more sessions and
# draw their figures.
#
#   ./pipeline.sh [-j N] [-o OUTDIR] [--force] [--cohort FILE] [--list FILE] [CONFIG...]
#   ./pipeline.sh --slurm [SBATCH-OPTION...] [--] [--per-task K] CONFIG...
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
# After the sessions, the cohort: `cohort` compares every session file
# (config --cohort FILE, a `cohort:` section; the demo's is
# configs/demo/cohort.yaml) into OUTDIR/_cohort/ (cohort.h5, CSV,
# figures), and `report` writes the HTML pages OUTDIR/<name>/index.html
# and OUTDIR/index.html; both skip themselves when up to date.
# --no-cohort leaves the cohort out, --cohort-only does only the cohort
# (the sessions as they are).  --list FILE reads configs from FILE, one
# path a line (relative to FILE's folder; blank lines and # comments
# skipped).
#
# --slurm submits the sessions as a Slurm job array instead of running
# them: K sessions per task (--per-task K, default 8), each task runs
# `pipeline.sh -j $SLURM_CPUS_PER_TASK --no-cohort` on its K, and a job
# depending on the array (afterany) builds the cohort.  SBATCH-OPTIONs
# (up to `--`, or the arguments starting with '-': write `--opt=value`)
# go to both sbatch calls.  Scripts and logs in OUTDIR/slurm/.
# Resubmitting the same command resumes: every stage skips itself when up
# to date.  OUTDIR and the configs must be on a filesystem the nodes share,
# at the same path, and this script installed at the same path on them.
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
COHORT=yes COHORT_CFG= SLURM= PER_TASK=8
LISTS=() SBATCH=()

die() { local code=$1; shift; printf 'pipeline: %s\n' "$*" >&2; exit "$code"; }
while [ $# -gt 0 ]; do
    case $1 in
        -j) [ $# -ge 2 ] || die 64 "-j needs a number"; JOBS=$2; shift 2 ;;
        -j*) JOBS=${1#-j}; shift ;;
        -o) [ $# -ge 2 ] || die 64 "-o needs a folder"; OUT=$2; shift 2 ;;
        --force) FORCE=--force; shift ;;
        --cohort) [ $# -ge 2 ] || die 64 "--cohort needs a config file"; COHORT_CFG=$2; shift 2 ;;
        --no-cohort) COHORT=no; shift ;;
        --cohort-only) COHORT=only; shift ;;
        --list) [ $# -ge 2 ] || die 64 "--list needs a file"; LISTS+=("$2"); shift 2 ;;
        --per-task) [ $# -ge 2 ] || die 64 "--per-task needs a number"; PER_TASK=$2; shift 2 ;;
        --slurm) SLURM=yes; shift
            # sbatch options: up to `--`, else the arguments starting with '-'
            if printf '%s\n' "$@" | grep -qx -- '--'; then
                while [ $# -gt 0 ] && [ "$1" != -- ]; do SBATCH+=("$1"); shift; done
                shift
            else
                while [ $# -gt 0 ] && [ "${1#-}" != "$1" ] && [ "$1" != --per-task ]; do SBATCH+=("$1"); shift; done
            fi ;;
        -h|--help) sed -n '2,45p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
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
case $PER_TASK in
    ''|*[!0-9]*) die 64 "--per-task: expected a whole number of sessions per task 1..10000, got '$PER_TASK'" ;;
esac
[ "${#PER_TASK}" -le 5 ] && [ "$PER_TASK" -ge 1 ] && [ "$PER_TASK" -le 10000 ] ||
    die 64 "--per-task: expected a whole number of sessions per task 1..10000, got '$PER_TASK'"
# configs from list files: one path a line, relative to the list's folder
for l in ${LISTS[@]+"${LISTS[@]}"}; do
    [ -f "$l" ] && [ -r "$l" ] || die 64 "$l: cannot read the list of configs (--list)"
    ldir=$(cd -- "$(dirname -- "$l")" && pwd)
    while IFS= read -r c || [ -n "$c" ]; do
        case $c in ''|'#'*) continue ;; /*) ;; *) c=$ldir/$c ;; esac
        set -- "$@" "$c"
    done <"$l"
done
if [ $# = 0 ]; then
    set -- "$here"/configs/demo/instructor.yaml "$here"/configs/demo/student.yaml "$here"/configs/demo/elite.yaml
    [ -n "$COHORT_CFG" ] || COHORT_CFG=$here/configs/demo/cohort.yaml
fi
[ -x "$BIN/bfq" ] || die 1 "$BIN/bfq is missing: run 'make' first"
bfq() { "$BIN/bfq" "$@"; }
# The stage registry (lib/stages.h, printed by `bfq stages`): the
# per-session stages in pipeline order (ALL_STAGES), the ones that read
# the recording (TAKES_REC), and the stage that writes a recording from a
# config section (SYNTH).  Names are data: checked to be plain words.
ALL_STAGES= SYNTH=
declare -A TAKES_REC=()
reg=$(bfq stages | sort -t "$(printf '\t')" -k4,4n -s) || die 70 "bfq stages failed: the stage registry is unreadable"
while IFS=$'\t' read -r s sec kind order reads _; do
    case $s$sec in ''|*[!a-z0-9_]*) die 70 "bfq stages: a stage name that is not a plain word: '$s'" ;; esac
    case $kind in
        session) [ "$order" -gt 0 ] || continue
                 ALL_STAGES=${ALL_STAGES:+$ALL_STAGES }$s
                 case " $reads " in *" recording "*) TAKES_REC[$s]=1 ;; esac ;;
        recording) SYNTH=$s ;;
    esac
done <<<"$reg"
[ -n "$ALL_STAGES" ] && [ -n "$SYNTH" ] || die 70 "bfq stages: the registry has no pipeline stages or no recording writer"
for s in $ALL_STAGES $SYNTH cohort report; do
    [ -x "$BIN/$s" ] || die 1 "$BIN/$s is missing: run 'make' first"
done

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

# check_config C DIR: validate one config (readable, its stages, its
# session name, plots.figures, every stage section it uses); writes DIR/name
# as soon as the name is known and, when everything is valid, DIR/facts
# (name, stages, synth yes/no, figures true/false, a line each); messages
# go to stderr.  With --cohort-only only the name is needed.
check_config() {
    local c=$1 d=$2 st n fig sy=no s err
    [ -f "$c" ] && [ -r "$c" ] ||
        { printf 'pipeline: %s: cannot read the config (not a readable regular file)\n' "$c" >&2; return 64; }
    if [ "$COHORT" = only ]; then
        n=$(bfq name "$c") || return 64
        printf '%s\n' "$n" >"$d/name"; printf '%s\n\n%s\n%s\n' "$n" no false >"$d/facts"; return 0
    fi
    st=$(stages_of "$c") || return 64
    n=$(bfq name "$c") || return 64
    printf '%s\n' "$n" >"$d/name"
    case $(bfq get "$c" plots.figures true 2>&1) in
        true) fig=true ;; false) fig=false ;;
        *) printf 'pipeline: %s: plots.figures: expected true or false\n' "$c" >&2; return 64 ;;
    esac
    [ "$(bfq kind "$c" "$SYNTH")" != absent ] && sy=yes
    for s in $st $( [ $sy = yes ] && echo "$SYNTH" ); do
        if ! err=$("$BIN/$s" --config "$c" --print-config 2>&1 >/dev/null); then
            printf '%s\n' "$err" >&2
            printf "pipeline: %s: the '%s' section is invalid (session '%s'); nothing was run\n" "$c" "$s" "$n" >&2
            return 64
        fi
    done
    printf '%s\n%s\n%s\n%s\n' "$n" "$st" "$sy" "$fig" >"$d/facts"
}

# 1. Validate every config, its session name and every stage section
#    before running anything: JOBS configs at a time, then the results in
#    the order of the configs (the first problem is the one reported).
V=$(mktemp -d "${TMPDIR:-/tmp}/bodyflight.XXXXXX") || die 73 "cannot create a temporary folder (TMPDIR=${TMPDIR:-/tmp})"
trap 'rm -rf -- "$V"' EXIT
running=0 k=0
for c in "$@"; do
    if [ $running -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
    mkdir "$V/$k" || die 73 "$V: cannot write"
    ( check_config "$c" "$V/$k" 2>"$V/$k/err" ) &
    running=$((running + 1)) k=$((k + 1))
done
wait
declare -A seen=()
names=() STG=() SYN=() FIG=()
k=0
for c in "$@"; do
    n=
    [ -f "$V/$k/name" ] && read -r n <"$V/$k/name"
    [ -z "$n" ] || [ -z "${seen[$n]:-}" ] ||
        die 64 "$c: session name '$n' is also the name of ${seen[$n]}; each session needs its own (it names OUT/<name>)"
    [ -f "$V/$k/facts" ] || { cat -- "$V/$k/err" >&2; exit 64; }
    { read -r n; read -r st; read -r sy; read -r fig; } <"$V/$k/facts"
    seen[$n]=$c
    names+=("$n") STG+=("$st") SYN+=("$sy") FIG+=("$fig")
    k=$((k + 1))
done

if [ -n "$COHORT_CFG" ]; then
    [ -f "$COHORT_CFG" ] && [ -r "$COHORT_CFG" ] || die 64 "$COHORT_CFG: cannot read the cohort config (--cohort)"
    if ! err=$("$BIN/cohort" --config "$COHORT_CFG" --print-config 2>&1 >/dev/null); then
        printf '%s\n' "$err" >&2; die 64 "$COHORT_CFG: the 'cohort' section is invalid; nothing was run"
    fi
fi

# the output folder, checked before anything is written into it
mkdir -p -- "$OUT" 2>/dev/null && [ -d "$OUT" ] && [ -w "$OUT" ] ||
    die 73 "$OUT: cannot create or write the output folder (-o)"
status=$(mktemp -d "$OUT/.status.XXXXXX" 2>/dev/null) ||
    die 73 "$OUT: cannot create a file in the output folder (-o)"

# last_lines LOG NAME: the last 3 non-empty lines of a stage log, each
# prefixed with the session name (as data: no sed program built from it).
last_lines() {
    local l k ls=() keep=()
    mapfile -t ls <"$1" || return 0
    for ((k = ${#ls[@]} - 1; k >= 0 && ${#keep[@]} < 3; k--)); do
        l=${ls[k]}
        [[ $l =~ ^[[:space:]]*$ ]] || keep=("$l" ${keep[@]+"${keep[@]}"})
    done
    for l in ${keep[@]+"${keep[@]}"}; do printf '  %s: %s\n' "$2" "$l"; done
}

# ident FILE...: device, inode, size and modification time of each file
# (a commit renames a new file into place: a new inode and time), the
# cheap stand-in for hashing a session file of many MB.
ident() { stat -L -c '%d:%i:%s:%.9Y' -- "$@" 2>/dev/null; }
# what the figures are drawn with: the plot scripts, stickfig and bfq
read -r PLOTS_SUM _ < <( { cat -- "$here"/plots/*; ident "$BIN/stickfig" "$BIN/bfq"; } | sha256sum)

# draw N DIR SES: the figures of one session; redrawn only when the
# session (ident) or the plot scripts (their hash) changed.
draw() {
    local n=$1 dir=$2 ses=$3 stamp old=
    [ -f "$ses" ] || return 0
    stamp="$(ident "$ses") $PLOTS_SUM"
    [ -f "$dir/.figures" ] && read -r old <"$dir/.figures"
    if [ -z "$FORCE" ] && [ "$old" = "$stamp" ]; then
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
    local c=$1 n=$2 st=$3 sy=$4 fig=$5 dir ses rec s failed=
    dir=$OUT/$n; ses=$dir/session.h5
    [ -d "$dir/log" ] || mkdir -p -- "$dir/log" || { printf 'pipeline: %s: cannot create %s\n' "$n" "$dir/log" >&2; return 1; }
    if [ "$sy" = yes ]; then
        rec=$dir/recording.mvnx
        if ! "$BIN/$SYNTH" --config "$c" "$rec" >"$dir/log/$SYNTH.log" 2>&1; then
            printf 'pipeline: %s: %s failed; see %s\n' "$n" "$SYNTH" "$dir/log/$SYNTH.log" >&2
            tail -n 5 -- "$dir/log/$SYNTH.log" >&2; return 1
        fi
    else
        rec=$(bfq path "$c" recording) || { printf "pipeline: %s: no 'recording' in %s\n" "$n" "$c" >&2; return 1; }
    fi
    for s in $st; do
        local args=(--config "$c" $FORCE)
        [ -n "${TAKES_REC[$s]:-}" ] && args+=("$rec")
        if ! "$BIN/$s" "${args[@]}" "$ses" >"$dir/log/$s.log" 2>&1; then
            printf "pipeline: %s: stage '%s' failed; see %s\n" "$n" "$s" "$dir/log/$s.log" >&2
            tail -n 5 -- "$dir/log/$s.log" >&2
            failed=$s; break
        fi
        last_lines "$dir/log/$s.log" "$n"
    done
    # the figures of what the session holds, also after a failed stage
    # (unless the config says plots: {figures: false}), then its page
    if [ "$fig" = true ]; then
        draw "$n" "$dir" "$ses" || failed=${failed:-plots}
    fi
    [ -f "$ses" ] && { page session "$n" "$dir" "$ses" || failed=${failed:-report}; }
    [ -z "$failed" ]
}

# page KIND NAME DIR FILE: the HTML page DIR/index.html of a session
# (KIND session) or of the cohort (cohort: DIR = OUT, FILE = cohort.h5);
# rewritten only when the file, the figures, the logs or report changed.
page() {
    local kind=$1 n=$2 dir=$3 f=$4 stamp sf log old= fig
    if [ "$kind" = session ]; then sf=$dir/.page log=$dir/log/report.log fig=$dir/.figures
    else sf=$OUT/_cohort/.page log=$OUT/_cohort/log/report.log fig=$OUT/_cohort/.figures; fi
    [ -f "$log" ] || : >"$log"   # it is linked from the page it writes
    # the file and report (ident), the figures' stamp, the logs linked
    # and, for the cohort, the session pages it links to
    read -r stamp _ < <( { ident "$f" "$BIN/report"; [ -f "$fig" ] && cat -- "$fig"
               printf '%s\n' "$dir"/log/*.log
               [ "$kind" = cohort ] && printf '%s\n' "$dir"/*/index.html
             } | sha256sum)
    [ -f "$sf" ] && read -r old <"$sf"
    if [ -z "$FORCE" ] && [ -f "$dir/index.html" ] && [ "$old" = "$stamp" ]; then
        printf 'pipeline: %s: page %s/index.html is up to date\n' "$n" "$dir"
        return 0
    fi
    rm -f -- "$sf"
    if [ "$kind" = session ]; then "$BIN/report" session "$f" "$dir" "$n"
    else "$BIN/report" cohort "$f" "$dir"; fi >"$log" 2>&1 || {
        printf 'pipeline: %s: the HTML page failed; see %s\n' "$n" "$log" >&2; tail -n 5 -- "$log" >&2; return 1; }
    printf '%s\n' "$stamp" >"$sf"
    printf 'pipeline: %s: page %s/index.html\n' "$n" "$dir"
}

# The cohort of every session file in OUT: OUT/_cohort/ (cohort.h5, CSV,
# figures) and OUT/index.html.  A session without a file yet is left out.
cohort_step() {
    local cdir=$OUT/_cohort ses=() n args=()
    for n in "${names[@]}"; do [ -f "$OUT/$n/session.h5" ] && ses+=("$OUT/$n/session.h5"); done
    [ ${#ses[@]} -gt 0 ] || { printf 'pipeline: cohort: no session file yet\n' >&2; return 1; }
    [ ${#ses[@]} = ${#names[@]} ] || printf 'pipeline: cohort: %d of %d sessions have a file\n' ${#ses[@]} ${#names[@]} >&2
    mkdir -p -- "$cdir/log" || { printf 'pipeline: cannot create %s\n' "$cdir/log" >&2; return 1; }
    [ -n "$COHORT_CFG" ] && args=(--config "$COHORT_CFG")
    if ! "$BIN/cohort" ${args[@]+"${args[@]}"} $FORCE "${ses[@]}" -o "$cdir" >"$cdir/log/cohort.log" 2>&1; then
        printf 'pipeline: cohort failed; see %s\n' "$cdir/log/cohort.log" >&2
        tail -n 5 -- "$cdir/log/cohort.log" >&2; return 1
    fi
    last_lines "$cdir/log/cohort.log" cohort
    draw cohort "$cdir" "$cdir/cohort.h5" || return 1
    page cohort cohort "$OUT" "$cdir/cohort.h5"
}

# --slurm: write the job scripts into OUT/slurm and submit the array and
# the summary job.  The scripts are fixed text: paths reach them only as
# arguments.
submit_slurm() {
    local sdir n=$# tasks aid sid c abs out_abs
    command -v sbatch >/dev/null || die 1 "--slurm: sbatch not found (install Slurm's client commands, or run without --slurm)"
    out_abs=$(cd -- "$OUT" && pwd) || die 73 "$OUT: cannot enter the output folder"
    sdir=$out_abs/slurm
    mkdir -p -- "$sdir" || die 73 "$sdir: cannot create the Slurm folder"
    : >"$sdir/configs.list.tmp" || die 73 "$sdir: cannot write"
    for c in "$@"; do
        case $c in *"$nl"*) die 64 "$c: a config path with a line break cannot go into a job list" ;; esac
        abs=$(cd -- "$(dirname -- "$c")" && pwd)/$(basename -- "$c")
        printf '%s\n' "$abs" >>"$sdir/configs.list.tmp"
    done
    mv -- "$sdir/configs.list.tmp" "$sdir/configs.list"
    cat >"$sdir/task.sh" <<'TASK'
#!/usr/bin/env bash
# bodyflight array task (written by pipeline.sh --slurm): the sessions
# K*i .. K*i+K-1 of configs.list (i = SLURM_ARRAY_TASK_ID), K at a time
# up to SLURM_CPUS_PER_TASK in parallel.  Arguments: PIPELINE K OUTDIR.
set -u
pipeline=$1 k=$2 out=$3
id=${SLURM_ARRAY_TASK_ID:?this script runs as a task of a Slurm job array}
mapfile -t all <configs.list
chunk=("${all[@]:id*k:k}")
[ ${#chunk[@]} -gt 0 ] || { echo "task $id: no sessions"; exit 0; }
echo "task $id on $(hostname): ${#chunk[@]} sessions from line $((id * k + 1)) of configs.list"
exec "$pipeline" -j "${SLURM_CPUS_PER_TASK:-1}" -o "$out" --no-cohort -- "${chunk[@]}"
TASK
    cat >"$sdir/summary.sh" <<'SUMMARY'
#!/usr/bin/env bash
# bodyflight summary job (written by pipeline.sh --slurm), after the array:
# the cohort of every session that has a file.  Arguments: PIPELINE OUTDIR
# [--cohort FILE].
set -u
pipeline=$1 out=$2; shift 2
mapfile -t all <configs.list
exec "$pipeline" -o "$out" --cohort-only "$@" -- "${all[@]}"
SUMMARY
    tasks=$(( (n + PER_TASK - 1) / PER_TASK ))
    aid=$(sbatch --parsable --job-name=bodyflight --array=0-$((tasks - 1)) --chdir="$sdir" \
              --output=task_%A_%a.log ${SBATCH[@]+"${SBATCH[@]}"} "$sdir/task.sh" "$here/pipeline.sh" "$PER_TASK" "$out_abs") ||
        die 1 "--slurm: sbatch refused the job array (see above)"
    aid=${aid%%;*}
    local cargs=()
    [ -n "$COHORT_CFG" ] && cargs=(--cohort "$(cd -- "$(dirname -- "$COHORT_CFG")" && pwd)/$(basename -- "$COHORT_CFG")")
    sid=$(sbatch --parsable --job-name=bodyflight-cohort --dependency=afterany:"$aid" --chdir="$sdir" \
              --output=summary_%j.log ${SBATCH[@]+"${SBATCH[@]}"} "$sdir/summary.sh" "$here/pipeline.sh" "$out_abs" ${cargs[@]+"${cargs[@]}"}) ||
        die 1 "--slurm: sbatch refused the summary job (the array $aid is submitted: scancel $aid, or submit again)"
    sid=${sid%%;*}
    printf 'pipeline: submitted job array %s: %d sessions in %d tasks of up to %d\n' "$aid" "$n" "$tasks" "$PER_TASK"
    printf 'pipeline: submitted summary job %s (cohort and %s/index.html), after the whole array\n' "$sid" "$out_abs"
    printf 'pipeline: follow:  squeue -j %s,%s    logs: %s/task_%s_<i>.log, %s/summary_%s.log, %s/<name>/log/\n' \
        "$aid" "$sid" "$sdir" "$aid" "$sdir" "$sid" "$out_abs"
    printf 'pipeline: resume:  the same command again (finished stages skip themselves)\n'
}
nl='
'


if [ -n "$SLURM" ]; then rm -rf -- "$status"; submit_slurm "$@"; exit 0; fi
if [ "$COHORT" = only ]; then rm -rf -- "$status"; cohort_step || die 1 "the cohort failed"; exit 0; fi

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
running=0
for c in "$@"; do
    if [ $running -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
    n=${names[i]} st=${STG[i]} sy=${SYN[i]} fig=${FIG[i]}
    i=$((i + 1))
    ( trap - TERM INT HUP; run_session "$c" "$n" "$st" "$sy" "$fig"; echo $? >"$status/$i" ) &
    pids+=($!) running=$((running + 1))
done
wait
fail=0
for ((k = 1; k <= i; k++)); do
    r=; [ -f "$status/$k" ] && read -r r <"$status/$k"
    [ "$r" = 0 ] || fail=1
done
rm -rf -- "$status"
if [ "$COHORT" = yes ]; then cohort_step || fail=1; fi
[ $fail = 0 ] || die 1 "at least one session or the cohort failed (see above)"
