#!/bin/sh
# End to end on the embedded demo (issue "Demo sessions"): pipeline.sh
# generates the three synthetic sessions, runs every stage and draws every
# figure; then the analysis must recover what the generator planted, a
# rerun must do no work and change no byte, and a changed setting must
# rerun that stage and the ones downstream of it only.
#
# Runs the optimised stages (build/bin): the sanitizer build of every stage
# is exercised by the stage tests; the whole demo under ASan would take
# most of CI's time.
. tests/lib.sh
BIN=${BF_DEMO_BIN:-build/bin}
Q=$BIN/bfq
OUT=$T/out
PIPE="env BF_BIN=$(cd "$BIN" && pwd) ./pipeline.sh -o $OUT"

t_ok "the demo pipeline runs" $PIPE
cp "$T_LOG" "$T/first.log"
for n in instructor student elite; do
    d=$OUT/$n
    for f in pca similarity validation_recorded trajectory bode step; do
        t_true "$n: $f figure (PNG and PDF)" [ -s "$d/$f.png" -a -s "$d/$f.pdf" ]
    done
    t_true "$n: a tracking figure" ls "$d"/track_*.png
    t_true "$n: an animated stick figure" ls "$d"/stickfig_pc1.gif
    t_true "$n: fit figure (PNG and PDF)" [ -s "$d/fit.png" -a -s "$d/fit.pdf" ]
    # the model replays the recording from the trim (the paper's validation
    # measure): with /fit's coefficients (aero: auto) against the subject
    # file's, which did not fly the recording (each session has its truth)
    rms=$($Q dump "$d/session.h5" /sim/recorded/yaw_rate_rms)
    rms0=$($Q dump "$d/session.h5" /sim/recorded_subject/yaw_rate_rms)
    t_true "$n: sim flew /fit's coefficients" [ "$($Q attr "$d/session.h5" /sim/recorded aero)" = fit ]
    t_true "$n: replayed yaw rate RMS $rms0 -> $rms rad/s (subject file's -> fitted): at least 2x less, below the paper's 0.15" \
        awk -v a="$rms" -v b="$rms0" 'BEGIN { exit !(2 * a <= b && a < 0.15) }'
    # the fit cuts the held-out error at least 2x (weighted, over the
    # objective's channels; rows fit, held_out, validation; columns
    # before, after, truth)
    w=$($Q dump "$d/session.h5" /fit/rms/weighted | sed -n 2p)
    t_true "$n: held-out weighted RMS before, after, truth: $w; after <= before / 2" \
        awk -v w="$w" 'BEGIN { split(w, x, " "); exit !(2 * x[2] <= x[1]) }'
done

# --- the fit (issue 12) ---------------------------------------------------
col() { $Q dump "$1" "$2" | awk -v r="$3" -v c="$4" 'NR == r { print $c }'; }   # FILE DSET ROW COL
# planted recovery (instructor: C_D, C_L, C_yaw, C_roll 29-40 % away, noise
# on): every parameter reported identifiable within 10 % and 2 standard
# errors of the truth, the planted four among them; held-out RMS per
# channel within 1.2 x that of the truth's coefficients
K=$OUT/instructor/session.h5
$Q strings "$K" /fit/coefficient_names > "$T/names"
for row in 1 2 3 4 5 6; do
    nm=$(sed -n "${row}p" "$T/names")
    est=$(col "$K" /fit/coefficients $row 1); tru=$(col "$K" /fit/truth_coefficients $row 1)
    se=$(col "$K" /fit/std_error $row 1); id=$(col "$K" /fit/identifiable $row 1)
    t_true "instructor: $nm = $est (truth $tru, s.e. $se, identifiable $id): within 10 % and 2 s.e. if identifiable" \
        awk -v e="$est" -v t="$tru" -v s="$se" -v id="$id" \
        'BEGIN { r = log(e / t); exit !(id == 0 || (r < log(1.1) && r > log(0.9) && r < 2 * s && r > -2 * s)) }'
    case $nm in C_D|C_L|C_yaw|C_roll)
        t_true "instructor: the planted $nm is reported identifiable" [ "$id" = 1 ] ;;
    esac
done
for c in roll_rate pitch_rate yaw_rate roll pitch horizontal_velocity vertical_velocity; do
    a=$(col "$K" /fit/rms/$c 2 2); tr=$(col "$K" /fit/rms/$c 2 3)
    t_true "instructor: held-out $c RMS $a after the fit, $tr with the truth's: within 1.2x" \
        awk -v a="$a" -v t="$tr" 'BEGIN { exit !(a <= 1.2 * t) }'
done
cy=$(col "$K" /fit/condition_number_channel 3 1); ca=$(col "$K" /fit/condition_number 1 1)
t_true "instructor: the yaw rate alone ($cy) is worse conditioned than all channels ($ca)" \
    awk -v y="$cy" -v a="$ca" 'BEGIN { exit !(y > a) }'
t_grep "instructor: the log prints the table beside the paper's" "yaw_rate \(rad/s\) .*\| +0\.15$" "$OUT/instructor/log/fit.log"
# model mismatch (elite: the truth flies full with a 0.08 s lag, the fit
# rigid without): the held-out yaw rate error still cut 2x, the residual
# reported
E=$OUT/elite/session.h5
yb=$(col "$E" /fit/rms/yaw_rate 2 1); ya=$(col "$E" /fit/rms/yaw_rate 2 2)
t_true "elite (mismatch): held-out yaw rate RMS $yb -> $ya rad/s, at least 2x less" \
    awk -v a="$ya" -v b="$yb" 'BEGIN { exit !(2 * a <= b) }'
t_true "elite: the fit flew the rigid formulation" [ "$($Q attr "$E" /fit momentum)" = rigid ]
t_grep "elite: the residual is reported" "weighted RMS .*held-out [0-9.]+ -> [0-9.]+" "$OUT/elite/log/fit.log"
# margins across the fit's uncertainty (instructor pc1, the paper's formulation)
gm=$(col "$K" /freqresp/pc1/margins/gain_margin_db 1 1)
$Q dump "$K" /freqresp/pc1/uncertainty/gain_margin_db > "$T/unc_gm"
t_true "instructor: pc1 flown along 2 directions at +-1 sigma" [ "$(wc -l < "$T/unc_gm")" = 4 ]
t_true "instructor: GM $gm dB within the uncertainty's range (+-0.5 dB): $(tr '\n' ' ' < "$T/unc_gm")" \
    awk -v g="$gm" '{ if ($1 < lo || NR == 1) lo = $1; if ($1 > hi || NR == 1) hi = $1 }
        END { exit !(g >= lo - 0.5 && g <= hi + 0.5 && hi - lo < 2) }' "$T/unc_gm"

# Fig. 8: the student's PC6c flies a modified neutral pose (shoulders'
# internal rotation -35 deg), the instructor's plants the recorded one
t_true "student: neutral_pc6c figure (PNG and PDF)" [ -s "$OUT/student/neutral_pc6c.png" -a -s "$OUT/student/neutral_pc6c.pdf" ]
t_grep "student: the figure names the shoulders' change" "RightShoulder\.psi -35\.0°, LeftShoulder\.psi [+]35\.0°" "$OUT/student/data/neutral_pc6c.txt"
t_true "instructor: no neutral-pose figure" sh -c "! ls '$OUT/instructor'/neutral_*.png 2>/dev/null"

# cosine of the session's PC1 with a published pattern (degrees per rad)
cosine() { # SESSION WHO PATTERN
    $Q strings "$1" /pca/dof_names > "$T/names"
    $Q dump "$1" /pca/pc:col0 > "$T/pc1"
    awk -v who="$2:" -v pat="  $3:" '
        $0 == who { w = 1; next } /^[a-z]/ { w = 0 }
        w && $0 == pat { p = 1; next } w && /^  [A-Z]/ { p = 0 }
        w && p && /^    / { sub(":", "", $1); v[$1] = $2 }
        END { for (k in v) print k, v[k] }' configs/patterns/published.yaml > "$T/pub"
    paste -d' ' "$T/names" "$T/pc1" | awk 'NR == FNR { v[$1] = $2; next }
        { a = ($1 in v) ? v[$1] : 0; s += a * $2; na += a * a; nb += $2 * $2 }
        END { c = s / sqrt(na * nb); print (c < 0 ? -c : c) }' "$T/pub" -
}
c=$(cosine "$OUT/instructor/session.h5" instructor PC1)
t_true "instructor: PC1 recovers the planted published PC1 (|cos| $c > 0.95)" \
    awk -v x="$c" 'BEGIN { exit !(x > 0.95) }'
s1=$($Q dump "$OUT/instructor/session.h5" /similarity/n /similarity/sim | awk '$1 == 1 { print $2 }')
t_true "instructor: Sim_1 = $s1 > 0.8" awk -v x="$s1" 'BEGIN { exit !(x > 0.8) }'
# components needed to reach Sim_n >= 0.75
needed() { $Q dump "$1" /similarity/n /similarity/sim | awk '$2 >= 0.75 { print $1; exit }'; }
ni=$(needed "$OUT/instructor/session.h5"); ns=$(needed "$OUT/student/session.h5")
t_true "the student needs more components ($ns) than the instructor ($ni)" [ "${ns:-99}" -gt "${ni:-99}" ]

# Fig. 6 on the instructor's own PC1, in the paper's (rigid) formulation:
# flat, then rolling off by about -20 dB/decade from 1 rad/s
K=$OUT/instructor/session.h5
$Q dump "$K" /freqresp/pc1/omega /freqresp/pc1/gain_db:row0 \
    /freqresp/pc1/linearity/gain_spread_db > "$T/fig6.txt"
gw() { awk -v w="$1" '$1 > w * 0.999 && $1 < w * 1.001 { print $2 }' "$T/fig6.txt"; }
t_true "instructor: rigid PC1 flat to 0.1 rad/s ($(gw 0.01) vs $(gw 0.1) dB)" \
    awk -v a="$(gw 0.01)" -v b="$(gw 0.1)" 'BEGIN { d = a - b; exit !(d < 1 && d > -1) }'
t_true "instructor: rigid PC1 falls $(gw 1) -> $(gw 10) dB from 1 to 10 rad/s (-12 .. -30)" \
    awk -v a="$(gw 1)" -v b="$(gw 10)" 'BEGIN { exit !(b - a < -12 && b - a > -30) }'
t_true "instructor: rigid PC1 gain independent of amplitude (0.5 dB) up to 30 rad/s" \
    awk '$1 <= 31 && $3 > m { m = $3 } END { exit !(m < 0.5) }' "$T/fig6.txt"

# rerun: nothing to do, nothing changed
sha() { for n in instructor student elite; do sha256sum "$OUT/$n/session.h5" "$OUT/$n/recording.mvnx"; done; }
sha > "$T/sha1"
t_ok "the pipeline reruns" $PIPE
cp "$T_LOG" "$T/second.log"
t_true "a rerun does no stage work" sh -c "! cat $OUT/*/log/*.log | grep -E ': wrote '"
for s in synth xsens2h5 euler fit pca sim similarity dofrank freqresp track; do
    t_true "a rerun: $s up to date in every session" \
        sh -c "[ \$(grep -l 'up to date' $OUT/*/log/$s.log | wc -l) = 3 ]"
done
t_grep "a rerun does not redraw unchanged figures" "figures in .* are up to date" "$T/second.log"
sha > "$T/sha2"
t_true "a rerun leaves sessions and recordings byte-identical" cmp -s "$T/sha1" "$T/sha2"

# a changed pca setting reruns pca and what reads /pca, not the importer
# (the instructor's demo folder is put back afterwards: tests/paper_test.sh
# reads the demo sessions)
mkdir -p "$T/cfg/demo"
for d in subjects patterns programs track; do ln -sfn "$(pwd)/configs/$d" "$T/cfg/$d"; done
sed 's/^pca: {}/pca: {window: {duration: 100}}/' configs/demo/instructor.yaml > "$T/cfg/demo/instructor.yaml"
cp -p -r "$OUT/instructor" "$T/instructor.demo"
t_ok "the pipeline runs with a changed pca window" env BF_BIN="$(cd "$BIN" && pwd)" ./pipeline.sh -o "$OUT" "$T/cfg/demo/instructor.yaml"
cp "$T_LOG" "$T/third.log"
L=$T/changed.log
rm -rf "$L" && cp -r "$OUT/instructor/log" "$L"
rm -rf "$OUT/instructor" && mv "$T/instructor.demo" "$OUT/instructor"
for s in pca sim similarity dofrank freqresp track; do
    t_grep "changed pca window: $s reran" "^$s: wrote /$s" "$L/$s.log"
done
for s in xsens2h5 euler fit; do
    t_grep "changed pca window: $s is up to date" "^$s: .*up to date" "$L/$s.log"
done
t_done
