#!/bin/sh
# fulldisk_test.sh - a full disk or the file size limit during every
# writing stage is exit 74 with a message, never a crash (issue 11, part
# 3); the session stays byte-identical, no temporary file is left, and a
# creating stage leaves no file at all.
#
# No tmpfs (mounting needs privileges CI containers lack): the disk fills
# up through tests/fulldisk.c, an LD_PRELOAD interposer that fails writes
# to regular files with ENOSPC after FULLDISK_AFTER bytes, checked first
# to work here (else the family fails, never passes silently); EFBIG
# comes from `ulimit -f`.  Free space at several levels: 0, 4 KB and
# 25/50/75/99 % of the bytes the stage writes when the disk is not full.
. tests/lib.sh
. tests/fixture.sh
CC=${CC:-cc}
FD=$T/fulldisk.so
# the interposer and ASan: the ASan runtime need not come first
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}:verify_asan_link_order=0"

t_ok "fixture session" fixture_session "$T/s.h5"
t_ok "build the interposer" "$CC" -shared -fPIC -O2 -o "$FD" tests/fulldisk.c -ldl
# the interposer must really fill the disk here
echo 0123456789abcdefghij > "$T/probe.src"
FULLDISK_AFTER=8 LD_PRELOAD=$FD dd if="$T/probe.src" of="$T/probe.dst" bs=64 2> "$T/probe.err"
t_grep "the interposer fails writes with ENOSPC" "No space left on device" "$T/probe.err"
t_true "... after exactly the budget" [ "$(wc -c < "$T/probe.dst")" = 8 ]

cat > "$T/synth.yaml" <<YAML
synth:
  duration: 2
  turns: {time: 1.0}
  neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
  turning:
    - pattern: {file: $(pwd)/configs/patterns/published.yaml, name: instructor.PC1, normalize: true}
YAML

# run_stage STAGE WORKDIR: the stage's command line on WORKDIR/s.h5 (a
# creating stage's output removed first)
run_stage() {
    rm -f "$2/new.h5" "$2/rec.mvnx" "$2/out.csv"
    case $1 in
        xsens2h5) "$BF_BIN/xsens2h5" -q "$FIXTURE_MVNX" "$2/new.h5" ;;
        synth) "$BF_BIN/synth" -q --config "$T/synth.yaml" "$2/rec.mvnx" ;;
        export) "$BF_BIN/export" -q --format csv --out "$2/out.csv" "$2/s.h5" ;;
        *) "$BF_BIN/$1" -q --force --config "$FIXTURE_CONFIG" "$2/s.h5" ;;
    esac
}

# check STAGE DIR RC LOG WHAT: the state after a failed write
check() {
    st=$1; d=$2; rc=$3; log=$4; what=$5
    if [ "$rc" -ge 128 ]; then t_failmsg "$st, $what: crashed (exit $rc)"; return; fi
    if [ "$rc" != 74 ]; then cp "$log" "$T_LOG"; t_failmsg "$st, $what: exit $rc, want 74"; return; fi
    t_pass
    if grep -q -E "$6" "$log"; then t_pass; else cp "$log" "$T_LOG"; t_failmsg "$st, $what: no message /$6/"; fi
    case $st in
        xsens2h5) t_true "$st, $what: no session created" [ ! -e "$d/new.h5" ] ;;
        synth) t_true "$st, $what: no recording created" [ ! -e "$d/rec.mvnx" ] ;;
        export) t_true "$st, $what: no CSV created" [ ! -e "$d/out.csv" ] &&
                t_true "$st, $what: session byte-identical" cmp -s "$T/s.h5" "$d/s.h5" ;;
        *) t_true "$st, $what: session byte-identical" cmp -s "$T/s.h5" "$d/s.h5" ;;
    esac
    left=$(ls -a "$d" | grep -c -E '\.tmp$|\.tmp\.')
    t_true "$st, $what: no temporary file left ($left)" [ "$left" = 0 ]
}

for st in xsens2h5 euler pca similarity dofrank sim freqresp track synth export; do
    d=$T/$st; rm -rf "$d"; mkdir -p "$d"; cp "$T/s.h5" "$d/s.h5"
    # the bytes the stage writes on a disk with room (the interposer's
    # own count, no budget)
    rm -f "$d/written"
    FULLDISK_LOG=$d/written LD_PRELOAD=$FD run_stage "$st" "$d" > "$d/ok.log" 2>&1 ||
        { cp "$d/ok.log" "$T_LOG"; t_failmsg "$st with room"; continue; }
    size=$(sort -n "$d/written" | tail -n 1)
    case $st in # the size of the file it makes
        xsens2h5) fsize=$(wc -c < "$d/new.h5") ;;
        synth) fsize=$(wc -c < "$d/rec.mvnx") ;;
        export) fsize=$(wc -c < "$d/out.csv") ;;
        *) fsize=$(wc -c < "$d/s.h5") ;;
    esac
    cp "$T/s.h5" "$d/s.h5"
    if [ "$st" = synth ] || [ "$st" = export ]; then
        # stdio (the MVNX and CSV writers) writes through glibc's internal
        # write, which no LD_PRELOAD sees: the levels come from the file
        # size limit instead (EFBIG, the same class)
        for level in 1 25 50 75 99; do
            blocks=$((fsize * level / 100 / 512))
            { (ulimit -f "$blocks"; run_stage "$st" "$d"); echo $? > "$d/rc"; } 2>&1 | cat > "$d/log"
            check "$st" "$d" "$(cat "$d/rc")" "$d/log" "ulimit -f $blocks ($level % of $fsize bytes)" "File too large"
        done
        continue
    fi
    t_true "$st writes something ($size bytes)" [ "${size:-0}" -gt 4096 ]
    for level in 0 4096 25 50 75 99; do
        case $level in 0|4096) budget=$level ;; *) budget=$((size * level / 100)) ;; esac
        FULLDISK_AFTER=$budget LD_PRELOAD=$FD run_stage "$st" "$d" > "$d/log" 2>&1
        check "$st" "$d" $? "$d/log" "$budget of $size bytes free" "No space left on device"
    done
    # the file size limit (512-byte blocks): EFBIG, not SIGXFSZ
    # (the limit on the stage only: its messages go through a pipe, and
    # the exit status to a file written without the limit): none, and
    # half the file it makes
    for blocks in 0 $((fsize / 1024)); do
        { (ulimit -f "$blocks"; run_stage "$st" "$d"); echo $? > "$d/rc"; } 2>&1 | cat > "$d/log"
        check "$st" "$d" "$(cat "$d/rc")" "$d/log" "ulimit -f $blocks" "File too large"
    done
done
t_done
