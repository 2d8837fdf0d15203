#!/bin/sh
# The paper against bodyflight (issue 13): one row per finding of the
# paper, with the paper's number or statement, what the demo sessions
# measure, the rule that turns the numbers into a verdict, and the verdict
# (reproduced / direction / not reproduced, and why).  Every number is read
# from the three demo session files with bfq (never from a figure); the
# table goes to $T/paper_table.md and must equal the README's block between
# the paper-table markers, so the README cannot drift from the code.
#
#   sh tests/paper_test.sh            check (part of make test)
#   sh tests/paper_test.sh --update   rewrite the README's block (make paper-table)
#
# Sessions: those of tests/demo_test.sh ($BF_TMP/demo_test/out) when it
# ran, else its own ($BF_TMP/paper_sessions, kept between runs).  Either
# way pipeline.sh brings them up to date first: a no-op (about 15 s) when
# the demo configs have not changed.  The demo runs the optimised stages
# (BF_DEMO_BIN, default build/bin), as demo_test does.
. tests/lib.sh
UPDATE=0
[ "${1:-}" = --update ] && UPDATE=1
BIN=${BF_DEMO_BIN:-build/bin}
Q=$BIN/bfq
OUT=${BF_TMP:-build/tmp}/demo_test/out
for n in instructor student elite; do
    [ -s "$OUT/$n/session.h5" ] || OUT=${BF_TMP:-build/tmp}/paper_sessions
done
mkdir -p "$OUT"
t_ok "the demo sessions are up to date (pipeline.sh -o $OUT)" \
    env BF_BIN="$(cd "$BIN" && pwd)" ./pipeline.sh -o "$OUT"
I=$OUT/instructor/session.h5 S=$OUT/student/session.h5 E=$OUT/elite/session.h5

# --- reading the sessions ---------------------------------------------------
# Each helper prints one number, or nothing when the dataset is missing
# (the row then says so and the test fails below).
val() { $Q dump "$1" "$2" 2>/dev/null | awk -v r="${3:-1}" 'NR == r { print $1; exit }'; }   # FILE DSET [ROW]
simn() { $Q dump "$1" /similarity/n /similarity/sim 2>/dev/null | awk -v n="$2" '$1 == n { print $2 }'; }
needed() { $Q dump "$1" /similarity/n /similarity/sim 2>/dev/null | awk '$1 > 0 && $2 >= 0.75 { print $1; exit }'; }
gain() { # FILE PLANT OMEGA: gain (dB) at the grid frequency OMEGA, first amplitude
    $Q dump "$1" "/freqresp/$2/omega" "/freqresp/$2/gain_db:row0" 2>/dev/null |
        awk -v w="$3" '$1 > w * 0.999 && $1 < w * 1.001 { print $2; exit }'
}
gm() { val "$1" "/freqresp/$2/margins/gain_margin_db"; }
pm() { val "$1" "/freqresp/$2/margins/phase_margin_deg"; }
settled() { $Q attr "$1" "/freqresp/$2" trim_settled 2>/dev/null; }
# significant components: explaining at least 1 % of the posture variance
significant() { $Q dump "$1" /pca/explained 2>/dev/null | awk '$1 >= 0.01 { n++ } END { print n + 0 }'; }
fmt() { awk -v x="$1" -v d="${2:-2}" 'BEGIN { if (x == "") print "n/a"; else if (x == "inf" || x == "-inf" || x == "nan") print x; else printf "%.*f\n", d, x }'; }
# a verdict from an awk condition over named numbers: ok NAME=VALUE... -- COND
ok() {
    _ok_v=""
    while [ "$1" != -- ]; do _ok_v="$_ok_v -v $1"; shift; done
    shift
    # shellcheck disable=SC2086
    awk $_ok_v "BEGIN { exit !($1) }" 2>/dev/null
}

TABLE=$T/paper_table.md
ROWS=$T/rows
: > "$ROWS"
MISSING=""
row() { # ID FINDING PAPER BODYFLIGHT RULE VERDICT
    printf '| %s | %s | %s | %s | %s | %s |\n' "$1" "$2" "$3" "$4" "$5" "$6" >> "$ROWS"
}
need() { # ID VALUE...: note a row whose numbers are missing
    _need_id=$1; shift
    for _need_v in "$@"; do [ -n "$_need_v" ] || MISSING="$MISSING $_need_id"; done
}

# --- 1. Instructor ------------------------------------------------------------
s1=$(simn "$I" 1)
fpc=$(val "$I" /pca/dominant_frequency 1); fyaw=$(val "$I" /pca/yaw_rate_frequency)
need 1a "$s1" "$fpc" "$fyaw"
if ok s="$s1" f="$fpc" y="$fyaw" -- 's >= 0.8 && f > 0.8 * y && f < 1.25 * y'; then v=reproduced
elif ok s="$s1" f="$fpc" y="$fyaw" -- 's >= 0.8'; then v="direction: PC1's frequency $(fmt "$fpc" 3) Hz is not the yaw rate's $(fmt "$fyaw" 3) Hz"
elif ok s="$s1" -- 's >= 0.5'; then v="direction: Sim_1 $(fmt "$s1") is below 0.8"
else v="not reproduced"; fi
row 1a "Instructor: one component turns" "Sim_1 = 0.85; PC1 at the yaw rate's fundamental (0.25 Hz)" \
    "Sim_1 = $(fmt "$s1"); PC1 $(fmt "$fpc" 3) Hz, yaw rate $(fmt "$fyaw" 3) Hz" \
    "reproduced: Sim_1 >= 0.8 and PC1's frequency within 0.8-1.25 x the yaw rate's" "$v"

g001=$(gain "$I" pc1 0.01); g01=$(gain "$I" pc1 0.1); g1=$(gain "$I" pc1 1); g10=$(gain "$I" pc1 10)
gmi=$(gm "$I" pc1); pmi=$(pm "$I" pc1)
need 1b "$g001" "$g01" "$g1" "$g10" "$gmi"
slope=$(awk -v a="$g1" -v b="$g10" 'BEGIN { print b - a }')
if ok a="$g001" b="$g01" s="$slope" g="$gmi" -- 'a - b < 1 && b - a < 1 && s <= -14 && s >= -26 && g != "inf" && g - 5 <= 3 && 5 - g <= 3'; then v=reproduced
elif ok s="$slope" g="$gmi" -- 's < -6 && g != "inf" && g > 0'; then v="direction: GM $(fmt "$gmi") dB is more than 3 dB from 5 dB"
else v="not reproduced"; fi
row 1b "Instructor: PC1 plant (Fig. 6)" "flat, then about -20 dB/decade from about 1 rad/s; GM 5 dB" \
    "$(fmt "$g001") / $(fmt "$g01") dB at 0.01 / 0.1 rad/s, $(fmt "$slope") dB from 1 to 10 rad/s; GM $(fmt "$gmi") dB, PM $(fmt "$pmi" 0) deg" \
    "reproduced: flat within 1 dB to 0.1 rad/s, -14 to -26 dB from 1 to 10 rad/s, finite GM within 3 dB of 5 dB" "$v"

nsig=$(significant "$I"); ex1=$($Q dump "$I" /pca/explained 2>/dev/null | head -n 1)
need 1c "$ex1"
if ok n="$nsig" -- 'n >= 4 && n <= 8'; then v=reproduced
elif ok n="$nsig" -- 'n >= 3'; then v="direction"
else v="not reproduced: the demo generator flies one turning pattern; the other loops (fall rate, stop, position hold, variability) move the body too little to make components of their own"; fi
row 1c "Instructor: significant components (Fig. 3)" "4-8" \
    "$nsig (PC1 explains $(fmt "$ex1")) of the posture variance" \
    "reproduced: 4-8 components explain >= 1 % of the variance each; direction: 3 or more" "$v"

# --- 2. Student ---------------------------------------------------------------
s9=$(simn "$S" 9); ns=$(needed "$S"); ni=$(needed "$I")
need 2a "$s9" "$ns" "$ni"
if ok s="$s9" a="$ns" b="$ni" -- 's >= 0.77 && s <= 0.97 && a > b'; then v=reproduced
elif ok a="$ns" b="$ni" -- 'a > b'; then v="direction: Sim_9 $(fmt "$s9") is more than 0.1 from 0.87"
else v="not reproduced"; fi
row 2a "Student: many turning components" "Sim_9 = 0.87 (10-15 turning components against the instructor's one)" \
    "Sim_9 = $(fmt "$s9"); Sim_n >= 0.75 from n = ${ns:-none} (instructor: n = ${ni:-none})" \
    "reproduced: Sim_9 within 0.1 of 0.87 and more components than the instructor for Sim_n >= 0.75" "$v"

gi01=$g01; gi1=$g1; gi10=$g10
lows="" highs="" nlow=0 nhigh=0 nst=0 above=""
for p in pc1 pc6; do
    a=$(gain "$S" $p 0.1); b=$(gain "$S" $p 1); c=$(gain "$S" $p 10)
    need 2b "$a" "$b" "$c"
    nst=$((nst + 1))
    if ok a="$a" g="$gi01" -- 'a < g'; then nlow=$((nlow + 1)); else above="$above $p"; fi
    ok b="$b" c="$c" h="$gi1" k="$gi10" -- 'c - b > k - h' && nhigh=$((nhigh + 1))
    lows="$lows$p $(fmt "$a") dB, "
    highs="$highs$p $(fmt "$(awk -v b="$b" -v c="$c" 'BEGIN { print c - b }')") dB, "
done
if [ "$nlow" = "$nst" ] && [ "$nhigh" = "$nst" ]; then v=reproduced
elif [ "$nhigh" = "$nst" ]; then v="direction: less attenuation for every plant; more low-frequency gain than the instructor's for$above"
elif [ "$nlow" = "$nst" ]; then v="direction: less low-frequency gain for every plant, not less attenuation"
else v="not reproduced"; fi
row 2b "Student: turning plants (Fig. 6)" "less gain at low frequency and less attenuation at high frequency than the instructor's PC1" \
    "at 0.1 rad/s: ${lows}instructor $(fmt "$gi01") dB; from 1 to 10 rad/s: ${highs}instructor $(fmt "$(awk -v b="$gi1" -v c="$gi10" 'BEGIN { print c - b }')") dB" \
    "reproduced: every student plant (pc1, pc6) below the instructor's gain at 0.1 rad/s and falling less from 1 to 10 rad/s" "$v"

# --- 3. Student, Sec. 4.3 (the paper's own PC6, Table 1) ---------------------------
a6=$(gain "$S" pc6 0.1); a6a=$(gain "$S" pc6a 0.1)
need 3a "$a6" "$a6a"
if ok a="$a6" b="$a6a" i="$gi01" -- 'b - a >= 1 && i - b <= 3 && b - i <= 3'; then v=reproduced
elif ok a="$a6" b="$a6a" -- 'b - a >= 1'; then v="direction: raised, but more than 3 dB from the instructor's"
else v="not reproduced"; fi
row 3a "Student: PC6a, torso tilt instead of rotation (Fig. 7)" "raises the low-frequency gain to near the instructor's" \
    "at 0.1 rad/s: PC6 $(fmt "$a6") dB, PC6a $(fmt "$a6a") dB (instructor $(fmt "$gi01") dB)" \
    "reproduced: PC6a at least 1 dB above PC6 and within 3 dB of the instructor's at 0.1 rad/s" "$v"

gc=$(gm "$S" pc6c); pc=$(pm "$S" pc6c); gb=$(gm "$S" pc6b); pb=$(pm "$S" pc6b); a6c=$(gain "$S" pc6c 0.1)
need 3b "$gc" "$pc" "$gmi"
if ok g="$gc" p="$pc" i="$gmi" -- '(p == "inf" || p > 0) && (g == "inf" || (g > 0 && g - i >= 10))'; then v=reproduced
elif ok g="$gc" p="$pc" i="$gmi" -- '(p == "inf" || p > 0) && g > i'; then v="direction: less than 10 dB above"
else v="not reproduced: the loop kp = 1 x PC6c is not stable with margins (PM $(fmt "$pc" 0) deg)"; fi
row 3b "Student: PC6c, P-controllable (Fig. 9)" "GM 23.5 dB against the instructor's 5 dB" \
    "PC6c GM $(fmt "$gc") dB, PM $(fmt "$pc" 0) deg (gain $(fmt "$a6c") dB at 0.1 rad/s); PC6b GM $(fmt "$gb") dB, PM $(fmt "$pb" 0) deg; instructor GM $(fmt "$gmi") dB" \
    "reproduced: PC6c PM > 0 and GM > 0, at least 10 dB above the instructor's" "$v"

# --- 4. Elite -----------------------------------------------------------------
e1=$(simn "$E" 1); ex=$($Q dump "$E" /pca/explained 2>/dev/null | head -n 1)
need 4a "$e1"
if ok s="$e1" -- 's >= 0.7'; then v=reproduced
elif ok s="$e1" -- 's >= 0.35'; then v="direction"
else v="not reproduced: the yaw rate needs PC1 and PC2 together (Sim_2 = $(fmt "$(simn "$E" 2)")): the demo elite's switched PC2/PC3 pair turns harder than his PC1 at the same angle (row 7), and PCA ranks components by posture variance, not by turning"; fi
row 4a "Elite: PC1 dominates turning" "Sim_1 high (PC1 the closed-loop turning pattern)" \
    "Sim_1 = $(fmt "$e1") (PC1 explains $(fmt "$ex") of the variance)" "reproduced: Sim_1 >= 0.7" "$v"

u1=$(val "$E" /freqresp/pc1/step/undershoot); ge=$(gm "$E" pc1); pe=$(pm "$E" pc1)
need 4b "$u1" "$ge" "$pe"
if ok u="$u1" g="$ge" p="$pe" gi="$gmi" pi="$pmi" -- 'u < 0.05 && (g == "inf" || g > gi) && (p == "inf" || p > pi)'; then v=reproduced
elif ok u="$u1" -- 'u < 0.05'; then v="direction: minimum phase, margins not larger than the instructor's"
else v="not reproduced"; fi
row 4b "Elite: PC1 plant (Fig. 10, 11)" "minimum phase, very large margins" \
    "step undershoot $(fmt "$u1" 3); GM $(fmt "$ge") dB, PM $(fmt "$pe" 0) deg (instructor $(fmt "$gmi") dB, $(fmt "$pmi" 0) deg)" \
    "reproduced: undershoot < 0.05 of the change, GM and PM above the instructor's" "$v"

f2=$(val "$E" /freqresp/pc2/step/final_value); f3=$(val "$E" /freqresp/pc3/step/final_value)
u2=$(val "$E" /freqresp/pc2/step/undershoot); u3=$(val "$E" /freqresp/pc3/step/undershoot)
wn=$($Q attr "$E" /freqresp/pc2 trim_yaw_rate_neutral 2>/dev/null)
need 4c "$f2" "$f3" "$u2" "$u3"
if ok a="$f2" b="$f3" c="$u2" d="$u3" -- 'a * b < 0 && c >= 0.05 && d >= 0.05'; then v=reproduced
elif ok a="$f2" b="$f3" -- 'a * b < 0'; then v="direction: a mirror pair, without the non-minimum-phase start"
else v="not reproduced: both turn right (negative yaw rate, model.md 1) around the elite's recorded mean pose, which is far from symmetric (untrimmed it turns at $(fmt "$wn" 3) rad/s); the published PC2 and PC3 are mirror images, which turn opposite ways only around a symmetric pose; no wrong-way start"; fi
row 4c "Elite: PC2 / PC3 (Fig. 11)" "one direction each (PC2 right, PC3 left), non-minimum-phase start" \
    "0.1 rad step: PC2 $(fmt "$f2" 3) rad/s (undershoot $(fmt "$u2" 3)), PC3 $(fmt "$f3" 3) rad/s (undershoot $(fmt "$u3" 3))" \
    "reproduced: opposite final yaw rates, both undershoots >= 0.05" "$v"

# --- 5. Tracking (Eq. 12-17) -----------------------------------------------------
d1=$(val "$E" /track/eq14_pc1_only/metrics/delay); d2=$(val "$E" /track/eq17_superposition/metrics/delay)
s1t=$(val "$E" /track/eq14_pc1_only/metrics/saturation_fraction); s2t=$(val "$E" /track/eq17_superposition/metrics/saturation_fraction)
kp=$(val "$E" /track/eq17_superposition/channel/kp 1); kf=$(val "$E" /track/eq17_superposition/channel/kf 1)
kd=$(val "$E" /track/eq17_superposition/channel/kd 2)
need 5 "$d1" "$d2" "$kp" "$kf" "$kd"
prop=$(awk -v p="$kp" -v f="$kf" -v d="$kd" 'BEGIN { c = p / 2.5; e1 = f / (0.15 * c) - 1; e2 = d / (0.16 * c) - 1;
    print (e1 < 0.01 && e1 > -0.01 && e2 < 0.01 && e2 > -0.01) ? 1 : 0 }')
if ok a="$d1" b="$d2" p="$prop" -- 'p == 1 && b > 0 && a >= 3 * b'; then v=reproduced
elif ok a="$d1" b="$d2" p="$prop" -- 'p == 1 && a > b'; then v="direction: $(awk -v a="$d1" -v b="$d2" 'BEGIN { printf "%.2f", a / b }') x, not 3 x: PC1 alone hardly saturates here (the paper's 0.5 s comes from its limits), and PC2 and PC3 turn the same way around this neutral (row 4c), so the switched pair helps one turn direction only"
else
    f1=$(val "$E" /freqresp/pc1/step/final_value); sa=$(val "$E" /freqresp/pc1/step/amplitude)
    k1=$(awk -v f="$f1" -v a="${sa:-0.1}" 'BEGIN { printf "%.2f", (f < 0 ? -f : f) / a }')
    k23=$(awk -v f="$f2" -v g="$f3" -v a="${sa:-0.1}" 'BEGIN { if (f < 0) f = -f; if (g < 0) g = -g; printf "%.2f", (f + g) / 2 / a }')
    v="not reproduced: the Superposition is not faster ($(fmt "$d2" 3) s against $(fmt "$d1" 3) s): PC2 and PC3 turn $k23 rad/s per rad around the trimmed neutral against PC1's $k1 (0.1 rad steps, row 4c), so with kd in the paper's proportion to kf their feed-forward of the reference's rate is too weak to lead PC1, and it saturates Eq. 15's limits $(fmt "$s2t") of the time"; fi
row 5 "Tracking: the Superposition (Fig. 13, 14)" "delay 0.5 s (PC1 only) against 0.05 s; gains 2.5, 0.15, 0.16" \
    "delay $(fmt "$d1" 3) s against $(fmt "$d2" 3) s; saturated $(fmt "$s1t") / $(fmt "$s2t") of the time; gains $(fmt "$kp" 2), $(fmt "$kf" 2), $(fmt "$kd" 2)" \
    "reproduced: gains in the paper's proportions (1 %) and the delay cut at least 3 x" "$v"

# --- 6. Eq. 10 synergy ------------------------------------------------------------
o1=$(val "$I" /sim/pc1_sine/horizontal_drift); o2=$(val "$I" /sim/eq10_anti_orbit/horizontal_drift)
need 6 "$o1" "$o2"
if ok a="$o1" b="$o2" -- 'a >= 3 * b'; then v=reproduced
elif ok a="$o1" b="$o2" -- 'a > b'; then v="direction: cut $(awk -v a="$o1" -v b="$o2" 'BEGIN { printf "%.2f", a / b }') x, not 3 x: the demo instructor's PC4 is whatever his fourth largest loop is (PC1 carries $(fmt "$ex1") of his variance), not a pattern he learnt against orbiting"
else v="not reproduced: the demo instructor's PC4 is not a planted anti-orbit pattern (PC1 carries $(fmt "$ex1") of his variance)"; fi
row 6 "Instructor: Eq. 10, PC4 against orbiting (Fig. 5)" "PC1 + 0.8 PC4 in anti-phase cancels the orbit of PC1 alone" \
    "largest horizontal drift in 30 s: PC1 alone $(fmt "$o1" 1) m, with PC4 $(fmt "$o2" 1) m" \
    "reproduced: drift cut at least 3 x" "$v"

# --- 7. Turning authority ----------------------------------------------------------
ge001=$(gain "$E" pc1 0.01)
need 7 "$ge001"
kdc=$(awk -v g="$ge001" 'BEGIN { printf "%.2f", exp(g / 20 * log(10)) }')
best=0 desc=""
for r in pc1 pc2 pc3; do
    w=$(val "$E" /sim/authority_$r/final_yaw_rate)
    need 7 "$w"
    desc="$desc${r} $(fmt "$w"), "
    best=$(awk -v b="$best" -v w="$w" 'BEGIN { if (w < 0) w = -w; print (w > b ? w : b) }')
done
if ok b="$best" -- 'b >= 3'; then v=reproduced
else v="not reproduced: at most $(fmt "$best") rad/s: turning authority limited by the reconstructed aerodynamics (PC1's plant turns $kdc rad/s per rad at 0.01 rad/s, where the paper's feed-forward 0.15 implies 6.7)"; fi
row 7 "Elite: turning authority" "tracks 3.5 rad/s; recordings reach about 7 rad/s" \
    "sustained yaw rate, pattern held at 1.5 rad: ${desc%, } rad/s" \
    "reproduced: some elite pattern within Eq. 15's 1.5 rad sustains >= 3 rad/s" "$v"

# --- the table ------------------------------------------------------------------------
{
    echo "| # | finding | paper | bodyflight (demo) | rule | verdict |"
    echo "|---|---|---|---|---|---|"
    cat "$ROWS"
} > "$TABLE"
t_true "every row has its numbers (missing in rows:${MISSING:- none})" [ -z "$MISSING" ]
t_true "the table has a row for each finding 1-7" \
    sh -c "for i in 1 2 3 4 5 6 7; do grep -q \"^| \$i[a-c]* |\" '$TABLE' || exit 1; done"

if [ "$UPDATE" = 1 ]; then
    TABLE=$TABLE awk '
        /<!-- paper-table end -->/ { while ((getline l < ENVIRON["TABLE"]) > 0) print l; skip = 0 }
        !skip { print }
        /<!-- paper-table begin -->/ { skip = 1 }' README.md > "$T/README.md" &&
        cp "$T/README.md" README.md
    echo "README.md: paper table rewritten from $OUT"
fi
awk '/<!-- paper-table end -->/ { p = 0 } p { print } /<!-- paper-table begin -->/ { p = 1 }' README.md > "$T/readme_table.md"
t_true "README's paper table is the generated one (sh tests/paper_test.sh --update rewrites it): $(diff "$T/readme_table.md" "$TABLE" | head -n 3 | tr '\n' ' ')" \
    cmp -s "$T/readme_table.md" "$TABLE"
t_done
