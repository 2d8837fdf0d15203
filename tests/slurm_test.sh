#!/bin/sh
# slurm: pipeline.sh --slurm on a real Slurm.  Starts a single-node cluster
# on localhost (munged, slurmctld, slurmd; proctrack/linuxproc and
# task/none: no cgroups) in $T, runs a cohort of 30 short synthetic
# sessions through a job array (6 tasks of 5) and checks that every
# session is complete and that the summary job ran after them; then
# cancels a task of a second array (6 sessions) mid-run (scancel), resubmits the same
# command and checks that everything completes and that no completed stage
# ran again (each stage appears once in every session's history).  The
# daemons it starts are stopped by their pids.  When they cannot start
# (packages missing, no munge socket, the node never idle) the test says
# why and FAILS: it never passes without a cluster.
. tests/lib.sh
set -u
# phase WHAT: the time of each phase, on stderr (the test's wall time)
T0=$(date +%s)
phase() { echo "slurm: +$(($(date +%s) - T0)) s: $*" >&2; }
T=$(cd "$T" && pwd)
# the sessions run the optimised stages (as demo_test.sh does): the
# sanitizer build of every stage is exercised by the stage tests
BF_BIN=$(cd "${BF_SLURM_BIN:-build/bin}" && pwd)
export BF_BIN
REPO=$(pwd)
# fail_setup WHY [LOG...]: the test fails, saying why and showing the end
# of the daemon's own output and log (default: every log)
fail_setup() {
    why=$1; shift
    [ $# -gt 0 ] || set -- "$T"/sl/log/*
    : >"$T_LOG"
    for f in "$@"; do [ -s "$f" ] && { echo "--- $f"; tail -n 5 "$f"; } >>"$T_LOG"; done
    echo "slurm: $why" >>"$T_LOG"
    t_failmsg "a single-node Slurm cluster on localhost: $why"
    t_done
    exit 1
}
for c in munged munge slurmctld slurmd sbatch squeue scancel sinfo; do
    command -v "$c" >/dev/null 2>&1 ||
        PATH=$PATH:/usr/sbin:/sbin command -v "$c" >/dev/null 2>&1 ||
        fail_setup "'$c' is not installed: install Debian's slurm-wlm and munge (tests/deps.sh --test does)"
done
PATH=$PATH:/usr/sbin:/sbin

# --- the cluster ------------------------------------------------------
SL=$T/sl
mkdir -p "$SL/state" "$SL/spool" "$SL/log"
HOST=$(hostname -s)
PORT=$((20000 + ($$ % 4000) * 2))
cat >"$SL/slurm.conf" <<EOF
ClusterName=bftest
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
AuthInfo=socket=$SL/munge.sock
StateSaveLocation=$SL/state
SlurmdSpoolDir=$SL/spool
SlurmctldPidFile=$SL/slurmctld.pid
SlurmdPidFile=$SL/slurmd.pid
SlurmctldLogFile=$SL/log/slurmctld.log
SlurmdLogFile=$SL/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SchedulerType=sched/builtin
# test pending jobs (the summary's dependency) every 2 s, not every 60 s
SchedulerParameters=sched_interval=2
KillWait=5
MinJobAge=600
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$SL/slurm.conf
dd if=/dev/urandom of="$SL/munge.key" bs=1024 count=1 2>/dev/null && chmod 600 "$SL/munge.key"
# the daemons' pids, read from their pid files once each has started
# (the files go away when they stop; the numbers are kept here)
PIDS=
started() {   # started NAME: wait up to 10 s for NAME's pid file, keep its pid
    k=0
    until [ -s "$SL/$1.pid" ]; do
        k=$((k + 1)); [ $k -le 50 ] || return 1
        sleep 0.2
    done
    p=$(cat "$SL/$1.pid") && [ -n "$p" ] && kill -0 "$p" 2>/dev/null || return 1
    PIDS="$PIDS $p"
    eval "PID_$1=\$p"
}
stop_daemons() {
    for p in $PIDS; do kill "$p" 2>/dev/null; done
    for p in $PIDS; do
        k=0
        while kill -0 "$p" 2>/dev/null && [ $k -lt 50 ]; do sleep 0.2; k=$((k + 1)); done
        kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null
    done
}
trap stop_daemons EXIT
trap 'stop_daemons; exit 143' TERM INT
munged --force -S "$SL/munge.sock" --key-file="$SL/munge.key" --log-file="$SL/log/munged.log" \
    --pid-file="$SL/munged.pid" --seed-file="$SL/munged.seed" >"$SL/log/munged.out" 2>&1 ||
    fail_setup "munged did not start: $(tail -n 3 "$SL/log/munged.out" "$SL/log/munged.log" 2>/dev/null | tr '\n' ' ')"
started munged || fail_setup "munged wrote no pid file $SL/munged.pid, or exited at once"
munge -S "$SL/munge.sock" -n 2>/dev/null | unmunge -S "$SL/munge.sock" >/dev/null 2>&1 ||
    fail_setup "munged started but a credential does not round-trip through $SL/munge.sock"
C=$SL/log/slurmctld
slurmctld -f "$SL/slurm.conf" >"$C.out" 2>&1 || fail_setup "slurmctld did not start (exit $?)" "$C.out" "$C.log"
started slurmctld || fail_setup "slurmctld exited at once" "$C.out" "$C.log"
C=$SL/log/slurmd
slurmd -f "$SL/slurm.conf" >"$C.out" 2>&1 || fail_setup "slurmd did not start (exit $?)" "$C.out" "$C.log"
started slurmd || fail_setup "slurmd exited at once" "$C.out" "$C.log"
k=0
until sinfo -h -o '%T' 2>/dev/null | grep -q -E '^idle'; do
    k=$((k + 1)); [ $k -le 60 ] || fail_setup "the node never became idle in 30 s (sinfo: $(sinfo -h 2>&1 | tr '\n' ' '))"
    sleep 0.5
done
t_pass  # the cluster is up
phase "the cluster is up"

# --- sessions --------------------------------------------------------
# cfg DIR I: a short synthetic session (4 s at 60 Hz), stages through
# freqresp on two frequencies; no figures (the HTML page is still written)
cfg() {
    cat >"$1/s$2.yaml" <<EOF
name: s$2
subject: $REPO/configs/subjects/default.yaml
synth:
  seed: $2
  duration: 4
  rate: 60
  turns: {time: 2}
  neutral:
    from: box
    edits:
      - {dof: "*Knee.phi", add: 25}
  turning:
    - pattern: {file: $REPO/configs/patterns/published.yaml, name: instructor.PC1, normalize: true}
plots: {figures: false}
pipeline:
  stages: [xsens2h5, euler, pca, similarity, sim, freqresp]
similarity: {n: [0, 1, 2, 45], trim: 1}
sim:
  runs:
    recorded: {recorded: true, trim: 1}
freqresp:
  omega: [0.5, 2]
  amplitudes: [0.1]
  trim: 1
  periods: 2
  step: {duration: 2}
  plants:
    pc1: {pattern: {pc: 1}}
EOF
    printf 's%s.yaml\n' "$2" >>"$1/list"
}
STAGES="xsens euler pca similarity sim freqresp"   # history names the group
# once DIR NAME: each stage in the session's history exactly once
once() {
    "$BF_BIN/bfq" attr "$1/$2/session.h5" / history 2>/dev/null |
        awk -v want="$STAGES" 'BEGIN { n = split(want, w, " ") } { c[$2]++ }
            END { for (i = 1; i <= n; i++) if (c[w[i]] != 1) exit 1 }'
}

# wait_jobs ID...: until squeue lists none of them (at most 15 min)
wait_jobs() {
    k=0
    while [ -n "$(squeue -h -j "$(echo "$@" | tr ' ' ',')" 2>/dev/null)" ]; do
        k=$((k + 1)); [ $k -le 900 ] || return 1
        sleep 1
    done
}
job_ids() { sed -n -E 's/^pipeline: submitted (job array|summary job) ([0-9]+).*/\2/p' "$1" | tr '\n' ' '; }

# 1. thirty sessions, six tasks of five; the summary (the cohort and its
# page, its figures: the Fig. 6 overlay of two sessions' PC1 plants)
# after the whole array
A=$T/a
mkdir -p "$A/cfg"
for i in $(seq -w 1 30); do cfg "$A/cfg" "$i"; done
printf 'cohort:\n  reference: s01\n  overlay:\n    - {session: s01, pc: 1}\n    - {session: s02, pc: 1}\n' >"$A/cfg/cohort.yaml"
start=$(date +%s)
t_ok "pipeline.sh --slurm submits 30 sessions" ./pipeline.sh -o "$A/out" --cohort "$A/cfg/cohort.yaml" --slurm --time=30 -- --per-task 5 --list "$A/cfg/list"
cp "$T_LOG" "$A/submit.txt"
phase "submitted"
t_grep "... a job array of 6 tasks" 'submitted job array [0-9]+: 30 sessions in 6 tasks of up to 5' "$A/submit.txt"
t_grep "... a summary job after it" 'submitted summary job [0-9]+ .*after the whole array' "$A/submit.txt"
t_grep "... says how to follow them" 'follow: +squeue -j [0-9]+,[0-9]+' "$A/submit.txt"
ids=$(job_ids "$A/submit.txt")
t_true "the jobs finish within 15 minutes" wait_jobs $ids
phase "the jobs ended"
phase "30 sessions through the array and the summary in $(($(date +%s) - start)) s"
n=0; for i in $(seq -w 1 30); do once "$A/out" "s$i" && n=$((n + 1)); done
t_true "all 30 sessions complete, each stage once ($n)" [ "$n" = 30 ]
t_true "a log per task (6)" [ "$(ls "$A/out/slurm" | grep -c '^task_.*\.log$')" = 6 ]
t_true "a log per session and stage" [ -s "$A/out/s17/log/freqresp.log" ]
t_true "the summary job wrote its log" [ -n "$(ls "$A/out/slurm" | grep '^summary_.*\.log$')" ]
t_ok "the cohort file lists 30 sessions" "$BF_BIN/bfq" strings "$A/out/_cohort/cohort.h5" /cohort/sessions
t_true "... 30 lines" [ "$(wc -l <"$T_LOG")" = 30 ]
# after every session: each session's PC1 plant (written by freqresp, the
# last stage) is in the summary
t_ok "... with every session's plant" "$BF_BIN/bfq" strings "$A/out/_cohort/cohort.h5" /cohort/plants/plant
t_true "... 30 plants" [ "$(grep -c '^pc1$' "$T_LOG")" = 30 ]
last_session=$(for i in $(seq -w 1 30); do stat -c %Y "$A/out/s$i/session.h5"; done | sort -n | tail -n 1)
t_true "the summary ran after the last session was written" [ "$(stat -c %Y "$A/out/_cohort/cohort.h5")" -ge "$last_session" ]
t_true "the cohort page exists" [ -s "$A/out/index.html" ]
t_true "... with the overlay figure" [ -s "$A/out/_cohort/bode_overlay.png" ]
t_ok "... of the two sessions' plants" "$BF_BIN/bfq" ls "$A/out/_cohort/cohort.h5" /cohort/overlay
t_true "... two curves" [ "$(wc -l <"$T_LOG")" = 2 ]

# 2. cancel a task mid-run, then resubmit: everything completes and no
# completed stage runs again
B=$T/b
mkdir -p "$B/cfg"
for i in $(seq -w 31 36); do cfg "$B/cfg" "$i"; done
printf 'cohort:\n  overlay:\n    - {session: s31, pc: 1}\n' >"$B/cfg/cohort.yaml"
phase "checked; the second array"
t_ok "submit 6 sessions in 2 tasks" ./pipeline.sh -o "$B/out" --cohort "$B/cfg/cohort.yaml" --slurm -- --per-task 3 --list "$B/cfg/list"
cp "$T_LOG" "$B/submit1.txt"
ids=$(job_ids "$B/submit1.txt"); aid=${ids%% *}
# task 0 runs s31..s33 one at a time: cancel it once s32 has a file
k=0
until [ -f "$B/out/s32/session.h5" ]; do k=$((k + 1)); [ $k -le 600 ] && sleep 0.5 || break; done
t_true "task 0 is still running when cancelled" [ -n "$(squeue -h -j "${aid}_0" 2>/dev/null)" ]
scancel "${aid}_0"
t_true "the first jobs end" wait_jobs $ids
done1=0; for i in $(seq -w 31 36); do once "$B/out" "s$i" && done1=$((done1 + 1)); done
t_true "the cancelled task left sessions unfinished ($done1 of 6 complete)" [ "$done1" -lt 6 ]
for i in $(seq -w 31 36); do
    "$BF_BIN/bfq" attr "$B/out/s$i/session.h5" / history >"$B/h1.s$i" 2>/dev/null || : >"$B/h1.s$i"
done
phase "task 0 cancelled, the first jobs ended; resubmitting"
t_ok "resubmit the same command" ./pipeline.sh -o "$B/out" --cohort "$B/cfg/cohort.yaml" --slurm -- --per-task 3 --list "$B/cfg/list"
cp "$T_LOG" "$B/submit2.txt"
t_true "the resubmitted jobs finish" wait_jobs $(job_ids "$B/submit2.txt")
n=0; for i in $(seq -w 31 36); do once "$B/out" "s$i" && n=$((n + 1)); done
t_true "all 6 complete, no stage ran twice ($n)" [ "$n" = 6 ]
kept=0
for i in $(seq -w 31 36); do
    "$BF_BIN/bfq" attr "$B/out/s$i/session.h5" / history >"$B/h2.s$i"
    # what the first run committed is still there, line for line, first
    [ "$(head -n "$(wc -l <"$B/h1.s$i")" "$B/h2.s$i")" = "$(cat "$B/h1.s$i")" ] && kept=$((kept + 1))
done
t_true "the history of the first run is kept as it was ($kept of 6)" [ "$kept" = 6 ]
t_grep "the resubmitted tasks said up to date" 'up to date' "$B/out/s31/log/euler.log"
t_true "the cohort of the resumed run has 6 sessions" \
    [ "$("$BF_BIN/bfq" strings "$B/out/_cohort/cohort.h5" /cohort/sessions | wc -l)" = 6 ]
phase "the resumed run checked"
stop_daemons
trap - EXIT
phase "the daemons stopped"
for d in slurmd slurmctld munged; do
    eval "p=\$PID_$d"
    t_true "$d (pid $p) stopped" sh -c '! kill -0 "$1" 2>/dev/null' _ "$p"
done
t_done
