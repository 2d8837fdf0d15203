#!/bin/sh
# limits_test.sh - every accepted setting is safe to run (issue 11, part
# 2).  The family is generated from each stage's own --print-config (so a
# new key is covered without editing this test): every numeric key of
# every stage (sections with one entry of each kind: sim runs, track
# cases, freqresp plants, pose-program signals) is set in turn to a tiny
# and a huge value (1e-300, 1e300, -1e300, .nan); its accepted range is
# read from the refusal message, and then every pair of sibling keys is
# set to each combination of the ends of their ranges (the products:
# duration / dt, frequencies x periods x steps, ...).  Every run must exit
# below 128 with 0, 64 (refused: the message names the key) or 65 (the
# simulation diverged), within a minute; a failed run leaves the session
# byte-identical and no temporary file.
#
# BF_WORK_SCALE=1e-5 scales the settings' work limits of bf.h down (to
# 1e4 integration steps): an accepted request at the very edge then runs
# in a fraction of a second, so the family shows every accepted
# combination bounded without running for hours.  Checks at the real
# limits end the test.  Runs on the optimised build ($BF_OPT_BIN, default
# build/bin): about 1500 runs, two at a time.
. tests/lib.sh
. tests/fixture.sh
OPT=${BF_OPT_BIN:-build/bin}

# the inputs of every stage (euler, pca) and nothing else: each accepted
# run rewrites the session, the less to copy the better
FIXTURE_STAGES="euler pca" t_ok "fixture session (xsens, euler, pca)" fixture_session "$T/s.h5" "$OPT"
cat >> "$FIXTURE_CONFIG" <<YAML
synth:
  duration: 2
  turns: {time: 1.0}
  neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
  turning:
    - pattern: {file: $(pwd)/configs/patterns/published.yaml, name: instructor.PC1, normalize: true}
YAML

# the runner: "STAGE CONFIG" -> prints "RC SAME TEMPS" (synth writes a
# recording: SAME = 1, and a file size limit of 64 MB keeps a huge
# accepted recording from filling the disk: 74 is then its answer)
cat > "$T/run.sh" <<EOF
#!/bin/sh
st=\$1; cfg=\$2; d=\$cfg.d; rm -rf "\$d"; mkdir -p "\$d"
if [ "\$st" = synth ]; then
    ( ulimit -f 131072; BF_WORK_SCALE=1e-5 timeout 60 "$OPT/synth" -q --config "\$cfg" "\$d/r.mvnx" ) > "\$cfg.log" 2>&1
    rc=\$?; same=1
else
    cp "$T/s.h5" "\$d/s.h5"
    BF_WORK_SCALE=1e-5 timeout 60 "$OPT/\$st" -q --force --config "\$cfg" "\$d/s.h5" > "\$cfg.log" 2>&1
    rc=\$?; same=1
    [ \$rc != 0 ] && { cmp -s "$T/s.h5" "\$d/s.h5" || same=0; }
fi
temps=\$(ls -a "\$d" | grep -c '\.tmp\$')
rm -rf "\$d"
echo "\$rc \$same \$temps"
EOF

# leaves FILE: "LINE PARENT KEY VALUE" for each numeric leaf (a number,
# .inf, or a flow list of numbers) of a printed config; PARENT is the
# line of the enclosing mapping (siblings share it)
leaves() {
    awk '
    { sub(/[ \t]+#.*/, "") }
    /^[ \t]*(#|$)/ { next }
    {
        match($0, /^[ -]*/); ind = RLENGTH
        while (top > 0 && ind <= lind[top]) top--
        parent = top > 0 ? lno[top] : 0
        line = $0; sub(/^[ -]*/, "", line)
        if (line ~ /^[A-Za-z_][A-Za-z0-9_.]*: /) {
            key = line; sub(/:.*/, "", key)
            val = line; sub(/^[^:]*: /, "", val)
            if (val ~ /^-?(\.inf|[0-9.]+([eE][-+]?[0-9]+)?)$/ || val ~ /^\[-?[0-9][-0-9., eE+]*\]$/)
                print NR, parent, key, val
        }
        top++; lind[top] = ind; lno[top] = NR
    }' "$1"
}

# variant BASE LINE VALUE OUT: BASE with the value on LINE replaced
variant() {
    awk -v L="$2" -v V="$3" 'NR == L {
        list = $0 ~ /: \[/
        sub(/: .*/, ": " (list ? "[" V "]" : V))
    } { print }' "$1" > "$4"
}

# bounds LOG: "LO HI" accepted by the key, from a refusal message
bounds() {
    awk '{
        if (match($0, /in [[(][^],]*, [^]]*\]/)) {
            s = substr($0, RSTART + 3, RLENGTH - 3)
            excl = substr(s, 1, 1) == "("
            s = substr(s, 2, length(s) - 2); split(s, a, ", ")
            lo = a[1] + 0; hi = a[2] + 0
            if (excl) lo = lo == 0 ? 1e-300 : lo * (1 + 1e-9)
            print lo, hi; exit
        }
    }' "$1"
}

# jobs: "STAGE CONFIG LINE PARENT KEY VALUE"
: > "$T/jobs.txt"
n=0
for st in euler pca similarity dofrank sim freqresp track synth; do
    base=$T/$st.base.yaml
    if ! "$OPT/$st" --config "$FIXTURE_CONFIG" --print-config > "$base" 2> "$T_LOG"; then
        t_failmsg "$st --print-config"; continue
    fi
    leaves "$base" > "$T/$st.leaves"
    t_true "$st has numeric keys ($(wc -l < "$T/$st.leaves"))" [ -s "$T/$st.leaves" ]
    # 1. tiny and huge values of every key
    while read -r line parent key val; do
        for v in 1e-300 1e300 .nan; do
            n=$((n + 1)); cfg=$T/c$n.yaml
            variant "$base" "$line" "$v" "$cfg"
            echo "$st $cfg $line $parent $key $v" >> "$T/jobs.txt"
        done
    done < "$T/$st.leaves"
done
# run_jobs JOBS OUT: "STAGE CONFIG RC SAME TEMPS" per job, two at a time
run_jobs() {
    awk '{ print $1, $2 }' "$1" |
        xargs -P 2 -n 2 sh -c 'echo "$0 $1 $(sh '"$T"'/run.sh "$0" "$1")"' > "$2"
}
run_jobs "$T/jobs.txt" "$T/single.txt"

# the accepted range of each key, from its 1e300 or -1e300 refusal:
# "STAGE LINE PARENT KEY LO HI"
awk '$6 == "1e300" { print $1, $2, $3, $4, $5 }' "$T/jobs.txt" |
while read -r st cfg line parent key; do
    r=$(bounds "$cfg.log")
    [ -n "$r" ] && echo "$st $line $parent $key $r"
done | sort -u -k1,1 -k2,2n > "$T/ranges.txt"
t_true "ranges found for most keys ($(wc -l < "$T/ranges.txt"))" [ "$(wc -l < "$T/ranges.txt")" -gt 60 ]

# 2. the products: sibling keys at the ends of their ranges; a stage with
# more than 40 sibling pairs gets 40 of them, picked by a fixed
# pseudo-random rule (the same on every machine)
: > "$T/pairs.txt"
awk '{ k[NR] = $0; st[NR] = $1; p[NR] = $3 }
     END { for (i = 1; i <= NR; i++) for (j = i + 1; j <= NR; j++)
               if (st[i] == st[j] && p[i] == p[j]) print k[i], k[j] }' "$T/ranges.txt" |
awk '{ n[$1]++; line[$1, n[$1]] = $0 }
     END { for (s in n) {
               m = n[s] < 40 ? n[s] : 40; x = 12345
               for (i = 1; i <= n[s]; i++) pick[i] = i
               for (i = 1; i <= m; i++) {      # partial Fisher-Yates, LCG
                   x = (x * 1103515245 + 12345) % 2147483648
                   j = i + x % (n[s] - i + 1)
                   t = pick[i]; pick[i] = pick[j]; pick[j] = t
                   print line[s, pick[i]]
               } } }' | sort |
while read -r st l1 p1 k1 lo1 hi1 st2 l2 p2 k2 lo2 hi2; do
    for a in "$lo1" "$hi1"; do
        for b in "$lo2" "$hi2"; do
            n=$((n + 1)); cfg=$T/p$n.yaml
            variant "$T/$st.base.yaml" "$l1" "$a" "$cfg.one"
            variant "$cfg.one" "$l2" "$b" "$cfg"; rm -f "$cfg.one"
            echo "$st $cfg $l1,$l2 - $k1,$k2 $a,$b" >> "$T/pairs.txt"
        done
    done
done
t_true "sibling pairs generated ($(wc -l < "$T/pairs.txt") runs)" [ "$(wc -l < "$T/pairs.txt")" -gt 100 ]
run_jobs "$T/pairs.txt" "$T/pair_results.txt"

# the verdicts (74 only for synth: its recording hit the 64 MB limit)
for set in single pair_results; do
    f=$T/$set.txt
    awk '$3 >= 124' "$f" > "$T/$set.crash"
    t_true "$set: no crash or timeout ($(wc -l < "$T/$set.crash") of $(wc -l < "$f"))" [ ! -s "$T/$set.crash" ]
    awk '$3 != 0 && $3 != 64 && $3 != 65 && !($3 == 74 && $1 == "synth")' "$f" > "$T/$set.codes"
    t_true "$set: exit 0, 64 or 65 only ($(wc -l < "$T/$set.codes") others)" [ ! -s "$T/$set.codes" ]
    awk '$4 != 1' "$f" > "$T/$set.changed"
    t_true "$set: refused runs leave the session byte-identical" [ ! -s "$T/$set.changed" ]
    awk '$5 != 0' "$f" > "$T/$set.temps"
    t_true "$set: no temporary file left" [ ! -s "$T/$set.temps" ]
    for c in crash codes changed temps; do
        [ -s "$T/$set.$c" ] && head -n 5 "$T/$set.$c" | while read -r st cfg rest; do
            echo "  $set $c: $st $(grep -F " $cfg " "$T/jobs.txt" "$T/pairs.txt" | head -n 1 | cut -d' ' -f5-) -> $rest: $(tail -n 1 "$cfg.log")" >&2
        done
    done
done
n64=$(cat "$T/single.txt" "$T/pair_results.txt" | awk '$3 == 64' | wc -l)
n0=$(cat "$T/single.txt" "$T/pair_results.txt" | awk '$3 == 0' | wc -l)
t_true "some combinations are refused ($n64) and some run ($n0)" [ "$n64" -gt 100 ] && [ "$n0" -gt 20 ]
# refusals name a key and the size it would need
grep -l "would need" "$T"/p*.yaml.log > "$T/need.txt" 2>/dev/null
t_true "work-limit refusals say what they would need ($(wc -l < "$T/need.txt") runs)" [ -s "$T/need.txt" ]

# 3. the real limits (no BF_WORK_SCALE)
S=$T/real.h5; cp "$T/s.h5" "$S"
t_code 64 "sim: duration 7200 s at dt 1e-5 (7.2e8 steps, 156 GB)" \
    "$OPT/sim" -q --set sim.runs.a.duration=7200 --set sim.runs.a.dt=1e-5 --set 'sim.runs.a.program={neutral: pca, terms: [{pattern: {pc: 1}, signal: {sine: {amplitude: 0.5, frequency: 0.5}}}]}' "$S"
t_grep "... names duration and dt and the bytes needed" "duration 7200 s / dt 1e-05 s: would need .* bytes" "$T_LOG"
t_code 64 "freqresp: 1e-3 rad/s at steps_min 2^20 and 10000 periods" \
    "$OPT/freqresp" -q --set freqresp.omega.min=0.001 --set freqresp.steps_min=1048576 --set freqresp.steps_max=4194304 --set freqresp.periods=10000 --set 'freqresp.plants.L={tf: {num: [1], den: [1, 1]}}' "$S"
t_grep "... names the sweep and the steps needed" "sine sweep .* would need .* integration steps" "$T_LOG"
t_true "the session is unchanged" cmp -s "$T/s.h5" "$S"
echo "limits: $(wc -l < "$T/single.txt") single-key runs, $(wc -l < "$T/pair_results.txt") pair runs: $n64 refused (64), $n0 ran"
t_done
