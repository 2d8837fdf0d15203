#!/bin/sh
# plots: draw.sh on a small generated session (pca, similarity, dofrank)
# and on the real freqresp and track stages' output (tf plants: exported
# data against analytic answers and the stage's margins and metrics), the
# /sim scripts on analytic data files, missing data skipped with a
# message, a missing gnuplot or session is an error.  gnuplot-nox is a project dependency:
# without it this test fails.
. tests/lib.sh
BF_TESTS=${BF_TESTS:-build/tests}
export BF_BIN
P=plots
# is_fmt FILE png|pdf|gif: right magic and more than 2 kB
is_fmt() {
    [ -f "$1" ] && [ "$(wc -c <"$1")" -gt 2000 ] || return 1
    case $2 in
        png) [ "$(head -c 8 "$1" | od -An -c | tr -d ' \n')" = '211PNG\r\n032\n' ] ;;
        pdf) [ "$(head -c 5 "$1")" = '%PDF-' ] ;;
        gif) [ "$(head -c 6 "$1")" = 'GIF89a' ] ;;
    esac
}
if ! command -v gnuplot >/dev/null; then
    echo "gnuplot is not installed" >"$T_LOG"
    t_failmsg "gnuplot (gnuplot-nox) is required"; t_done; exit 1
fi

S=$T/s.h5
t_ok "make a session" "$BF_TESTS/test_pca_stages" --make-session "$S" 12 60
t_ok "pca" "$BF_BIN/pca" "$S"
cp "$S" "$T/pca_only.h5"
cat >"$T/c.yaml" <<'YAML'
similarity: {n: [0, 1, 2, 4, 45], trim: 2}
dofrank:
  trim: 2
  runs:
    pc1: {component: 1, top: 4}
    head_and_hips: {component: 1, engage: ["Neck.*", "*Hip.*"]}
YAML
t_ok "similarity" "$BF_BIN/similarity" --config "$T/c.yaml" "$S"
t_ok "dofrank" "$BF_BIN/dofrank" --config "$T/c.yaml" "$S"

# 1. the full session: every figure its groups allow, PNG + PDF
t_ok "draw.sh on the session" "$P/draw.sh" "$S" "$T/out"
cp "$T_LOG" "$T/draw.log"
for f in pca similarity dofrank_pc1; do
    t_true "$f.png is a PNG" is_fmt "$T/out/$f.png" png
    t_true "$f.pdf is a PDF" is_fmt "$T/out/$f.pdf" pdf
done
for i in 1 2 3; do
    t_true "stickfig_pc$i.gif is a GIF" is_fmt "$T/out/stickfig_pc$i.gif" gif
done
t_true "the GIF is animated (24 frames)" [ "$(grep -c -a 'NETSCAPE2.0' "$T/out/stickfig_pc1.gif")" = 1 ]
t_grep "absent groups are skipped with a message" "skipping the /freqresp figures: the session has no /freqresp group" "$T/draw.log"
t_grep "... once per group" "skipping the /track figures" "$T/draw.log"
t_true "no gnuplot warnings" sh -c "! grep -q -i warning '$T/draw.log'"
t_grep "the PCA data carry their column titles" '^"PC" "explained"' "$T/out/data/pca_eig.dat"
t_true "pca_eig.dat has the 45 components" [ "$(grep -c -v '^"' "$T/out/data/pca_eig.dat")" = 45 ]
t_true "similarity rows are those of n = 1, 2, 4" [ "$(head -n 1 "$T/out/data/similarity_omega.dat")" = '"time" "Ω_{45} (recorded pose)" "n = 1" "n = 2" "n = 4"' ]
t_grep "the subset is drawn on the DOF-ranking figure" 'head\\_and\\_hips' "$T/out/data/dofrank_subsets.dat"

# 2. stick figure data: 20 segments per frame, one period, bones of fixed length
t_ok "stickfig" "$BF_BIN/stickfig" "$S" 1 0.5 0.25 8
cp "$T_LOG" "$T/stick.dat"
t_true "8 frames of 20 segments" [ "$(grep -c -E '^-?[0-9]' "$T/stick.dat")" = 160 ]
t_true "thigh length constant (0.437 m) in every frame" awk '
    /^# frame/ { f++; s = 0; next } NF == 6 { s++
        if (s == 11) { d = sqrt(($4-$1)^2 + ($5-$2)^2 + ($6-$3)^2); if (d < 0.4369 || d > 0.4371) bad = 1 } }
    END { exit bad || f != 8 }' "$T/stick.dat"
t_code 64 "stickfig: PC out of range" "$BF_BIN/stickfig" "$S" 46 0.5 0.25 8
t_code 64 "stickfig: F must be > 0" "$BF_BIN/stickfig" "$S" 1 0.5 0 8
t_code 66 "stickfig: missing /pca" "$BF_BIN/stickfig" "$T/none.h5" 1 0.5 0.25 8
# --pose: a stored pose, one frame each; the neutral pose is frame 0 of Eq. 4
t_ok "stickfig --pose" "$BF_BIN/stickfig" --pose "$S" /pca/neutral_pose /pca/neutral_pose
cp "$T_LOG" "$T/pose.dat"
t_true "two frames of 20 segments" [ "$(grep -c -E '^-?[0-9]' "$T/pose.dat")" = 40 ]
awk '/^# frame 1/ { exit } !/^#/ && NF' "$T/stick.dat" >"$T/pose0.txt"
awk '/^# frame 1/ { exit } !/^#/ && NF' "$T/pose.dat" >"$T/pose1.txt"
t_true "the neutral pose drawn as Eq. 4 draws it at alpha = 0" cmp -s "$T/pose0.txt" "$T/pose1.txt"
t_code 66 "stickfig --pose: a missing dataset" "$BF_BIN/stickfig" --pose "$S" /pca/nope
t_grep "... named" "/pca/nope: no such dataset" "$T_LOG"
t_code 65 "stickfig --pose: not 45 angles" "$BF_BIN/stickfig" --pose "$S" /pca/pc
t_code 64 "stickfig --pose: no dataset" "$BF_BIN/stickfig" --pose "$S"

# 3. a session with /pca only: the rest skipped, no failure
t_ok "draw.sh with /pca only" "$P/draw.sh" "$T/pca_only.h5" "$T/out2"
t_grep "similarity skipped" "skipping the /similarity figures" "$T_LOG"
t_grep "dofrank skipped" "skipping the /dofrank figures" "$T_LOG"
t_grep "sim skipped" "skipping the /sim figures" "$T_LOG"
t_true "pca drawn" is_fmt "$T/out2/pca.png" png
t_true "no similarity figure" [ ! -e "$T/out2/similarity.png" ]

# 4. the real freqresp and track stages (tf plants, coarse grids) on a new
# session: Bode and step figures with the margins, tracking figures
cat >"$T/ft.yaml" <<'YAML'
freqresp:
  amplitudes: [0.3]
  omega: {min: 0.1, max: 10, per_decade: 5}
  step: {ramp: 0, dt: 0.01, duration: 10}
  plants:
    L: {tf: {num: [24], den: [1, 6, 11, 6]}}
    Lkd: {tf: {num: [24], den: [1, 6, 11, 6]}, kp: 0.5, delay: 0.2}
track:
  cases:
    pf:
      plant: {tf: {num: [1], den: [1, 1]}}
      reference: {sine: {amplitude: 3.5, frequency: 0.2}}
      dt: 0.01
      duration: 10
      channels:
        u: {kp: 2, kf: 1, limit: {angle: 5}}
YAML
F=$T/ft.h5
t_ok "freqresp on tf plants" "$BF_BIN/freqresp" --config "$T/ft.yaml" "$F"
t_ok "track on a tf plant" "$BF_BIN/track" --config "$T/ft.yaml" "$F"
t_ok "draw.sh on the freqresp and track output" "$P/draw.sh" "$F" "$T/ft"
cp "$T_LOG" "$T/ft.log"
for f in bode step track_pf; do
    t_true "$f.png is a PNG" is_fmt "$T/ft/$f.png" png
    t_true "$f.pdf is a PDF" is_fmt "$T/ft/$f.pdf" pdf
done
t_true "no gnuplot warnings" sh -c "! grep -q -i -E 'warning|error' '$T/ft.log'"
FD=$T/ft/data
Q=$BF_BIN/bfq
t_true "bode data: the amplitude row named in the header" [ "$(head -n 1 "$FD/bode_L.dat")" = '"omega" "A = 0.3 rad" "phase" "loop_phase"' ]
t_true "... 11 frequencies (0.1 to 10 rad/s, 5 a decade)" [ "$(grep -c -v '^"' "$FD/bode_L.dat")" = 11 ]
t_ok "exported gain and phase of L = 24/((s+1)(s+2)(s+3)) within 0.05 dB, 0.5 deg" awk 'NR > 1 { w = $1
    g = 20 * log(24 / sqrt((6 - 6*w*w)^2 + (11*w - w^3)^2)) / log(10)
    p = -(atan2(w, 1) + atan2(w, 2) + atan2(w, 3)) * 45 / atan2(1, 1)
    if ((d = $2 - g) < 0) d = -d; if (d > 0.05) bad = 1
    if ((d = $3 - p) < 0) d = -d; if (d > 0.5) bad = 1 } END { exit bad || NR != 12 }' "$FD/bode_L.dat"
t_ok "loop phase of Lkd = arg G - w 0.2 s" awk 'NR > 1 { d = $4 - ($3 - $1 * 0.2 * 45 / atan2(1, 1)); if (d < 0) d = -d; if (d > 1e-6) bad = 1 } END { exit bad }' "$FD/bode_Lkd.dat"
t_ok "... and without a delay the loop phase is the plant's" awk 'NR > 1 && $3 != $4 { bad = 1 } END { exit bad }' "$FD/bode_L.dat"
gm=$($Q dump "$F" /freqresp/L/margins/gain_margin_db | head -n 1); wpc=$($Q dump "$F" /freqresp/L/margins/w_phase_crossover | head -n 1)
pm=$($Q dump "$F" /freqresp/L/margins/phase_margin_deg | head -n 1); wgc=$($Q dump "$F" /freqresp/L/margins/w_gain_crossover | head -n 1)
t_true "the stage's margins of L near 7.96 dB at 3.32 rad/s, 35.4 deg at 2.06 rad/s" awk -v a="$gm" -v b="$wpc" -v c="$pm" -v d="$wgc" \
    'BEGIN { exit !((a - 7.96)^2 < 0.3^2 && (b - 3.32)^2 < 0.05^2 && (c - 35.4)^2 < 2^2 && (d - 2.06)^2 < 0.05^2) }'
t_true "the legend states them" grep -q -F -- "LEG[1] = 'L (A = 0.3 rad): $(printf 'GM %.1f dB at %.3g rad/s, PM %.0f° at %.3g rad/s' "$gm" "$wpc" "$pm" "$wgc")'" "$FD/bode.par"
t_true "... and the loop gain and delay of Lkd" grep -q -F -- "LEG[2] = 'Lkd (A = 0.3 rad, k_p = 0.5, delay 0.2 s): GM" "$FD/bode.par"
# the markers: GM arrow from |G| at w_pc to 1/kp, on arg L = -180 (mod 360)
gpv() { gnuplot -e "load '$FD/bode.par'; print $1" 2>&1; }
t_true "gain-margin arrow of Lkd ends on |k_p G| = 1 (G0 = 6.02 dB)" awk -v g0="$(gpv 'G0[2]')" -v gpc="$(gpv 'GPC[2]')" -v gm="$(gpv 'GM[2]')" \
    'BEGIN { exit !((g0 - 6.0206)^2 < 1e-6 && (gpc + gm - g0)^2 < 1e-12) }'
t_true "phase crossover marker on -180 deg (mod 360)" awk -v p="$(gpv 'PPC[2]')" 'BEGIN { k = (p + 180) / 360; exit !(k == int(k)) }'
t_true "phase-margin arrow of L from -180 deg to arg L" awk -v p="$(gpv 'PGC[1]')" -v pm="$(gpv 'PM[1]')" 'BEGIN { d = p - pm + 180; exit !(d * d < 1e-12) }'
t_true "step data: every sample of the stage" [ "$(grep -c -v '^"' "$FD/step_L.dat")" = "$($Q dump "$F" /freqresp/L/step/time | wc -l)" ]
t_true "step final value G(0) x 0.1 rad = 0.4 rad/s" awk -v f="$(gnuplot -e "load '$FD/step.par'; print SFIN[1]" 2>&1)" 'BEGIN { exit !((f - 0.4)^2 < 0.005^2) }'
t_grep "the step legend names the step and its metrics" "SLEG\\[1\\] = 'L \\(step 0\\.1 rad\\): rise [0-9.]+ s, settled \\(2 %\\) [0-9.]+ s, overshoot 0 %, final 0\\.4 rad/s'" "$FD/step.par"
t_true "track data: time, reference, yaw rate, error, then the channels by name" [ "$(head -n 1 "$FD/track_pf.dat")" = '"time" "reference" "yaw_rate" "error" "u"' ]
t_true "... N = 10 s / 0.01 s + 1 samples" [ "$(grep -c -v '^"' "$FD/track_pf.dat")" = 1001 ]
track_cols_ok() {
    grep -v '^"' "$FD/track_pf.dat" >"$T/tpf.txt"
    awk '{ d = $4 - ($2 - $3); if (d < 0) d = -d; if (d > 1e-8) exit 1 }' "$T/tpf.txt" &&
        awk '{ print $5 }' "$T/tpf.txt" | cmp -s - "$T/alpha.txt"
}
$Q dump "$F" /track/pf/alpha:row0 >"$T/alpha.txt"
t_true "... error = reference - yaw rate; alpha as the stage wrote it" track_cols_ok
t_true "the channel legend: gains and limit" grep -q -F -- "CH[1] = 'u: k_p 2, k_f 1 rad/(rad/s), |α| ≤ 5 rad, limited $(awk -v f="$($Q dump "$F" /track/pf/metrics/channel_saturation_fraction)" 'BEGIN { printf "%.1f", 100 * f }') % of updates'" "$FD/track_pf.par"
t_true "the metrics of the stage in the title" grep -q -F -- "metrics = 'RMS error $(printf '%.3f' "$($Q dump "$F" /track/pf/metrics/rms_error)") rad/s, delay" "$FD/track_pf.par"
t_true "the trajectory figure is skipped (no /sim group)" grep -q "skipping the /sim figures" "$T/ft.log"

# 4b. Fig. 8: a plant with a modified neutral pose gets its stick figure
N8=$T/n8.h5; cp "$T/pca_only.h5" "$N8"
cat >"$T/n8.yaml" <<'YAML'
freqresp:
  omega: [1]
  amplitudes: [0.1]
  trim: 2
  step: {enabled: false}
  plants:
    plain: {pattern: {pc: 1}}
    arms:
      pattern: {pc: 1}
      neutral: {from: pca, edits: [{dof: RightShoulder.psi, add: -35}, {dof: LeftShoulder.psi, add: 35}]}
YAML
t_ok "freqresp with a modified neutral pose" "$BF_BIN/freqresp" --config "$T/n8.yaml" "$N8"
t_ok "draw.sh" "$P/draw.sh" "$N8" "$T/n8"
cp "$T_LOG" "$T/n8.log"
t_true "neutral_arms.png is a PNG" is_fmt "$T/n8/neutral_arms.png" png
t_true "neutral_arms.pdf is a PDF" is_fmt "$T/n8/neutral_arms.pdf" pdf
t_true "no figure for the plant flying the recorded neutral" [ ! -e "$T/n8/neutral_plain.png" ]
t_grep "the changed DOFs are listed" "^RightShoulder\.psi -35\.0°, LeftShoulder\.psi [+]35\.0°$" "$T/n8/data/neutral_arms.txt"
t_true "the figure's data: the two poses, 20 segments each" [ "$(grep -c -E '^-?[0-9]' "$T/n8/data/neutral_arms.dat")" = 40 ]
t_true "no gnuplot warnings" sh -c "! grep -q -i -E 'warning|error' '$T/n8.log'"

# 5. scripts of /sim on analytic data
D=$T/dat; mkdir -p "$D"
# gp PARAMS SCRIPT: run a script as draw.sh does (gnuplot -c SCRIPT PAR FMT
# in the figure folder), PARAMS being gnuplot assignments
PA=$(cd "$P" && pwd)
gp() { printf "COMMON = '%s'; %s\n" "$PA/common.gp" "$1" >"$D/$2.par"
       (cd "$D" && gnuplot -c "$PA/$2" "$2.par" png) >"$T_LOG" 2>&1 &&
       ! grep -v 'no valid points' "$T_LOG" | grep -q -i -E 'warning|error'; }
awk 'BEGIN { print "\"time\" \"measured\" \"simulated\""; for (k = 0; k <= 200; k++) { t = k * 0.05; print t, sin(t), 0.9 * sin(t - 0.1) } }' >"$D/v.dat"
t_true "validation.png" gp "out='v'; session='t'; dat='v.dat'; run='rec'; rms=0.1; rms_meas=0.7" validation.gp
t_true "validation.png is valid" is_fmt "$D/v.png" png
awk 'BEGIN { for (k = 0; k <= 200; k++) { t = k * 0.05; print cos(t), sin(t) } }' >"$D/xy.dat"
tail -n 1 "$D/xy.dat" >"$D/xy_end.dat"
t_true "trajectory.png" gp "out='xy'; session='t'; n = 1; array FILES[1]; array ENDS[1]; array TITLES[1]; FILES[1] = 'xy.dat'; ENDS[1] = 'xy_end.dat'; TITLES[1] = 'circle'" trajectory.gp
t_true "trajectory.png is valid" is_fmt "$D/xy.png" png
# fit.gp: three windows, the middle one held out, a recording without
# positions (the velocity columns NaN)
awk 'BEGIN { print "\"time\" \"held_out\""
             for (w = 0; w < 3; w++) { for (k = 1; k <= 40; k++) { t = w * 2 + k * 0.05; m = sin(t)
                 printf "%g %d", t, w == 1
                 for (c = 0; c < 3; c++) printf " %g %g %g", m, m + 0.3 * k / 40, m + 0.01
                 for (c = 0; c < 3; c++) printf " NaN NaN NaN"
                 printf "\n" }
               print "" } }' >"$D/f.dat"
t_true "fit.png" gp "out='f'; session='t'; dat='f.dat'; velocities = 0; array NOTE[5]; NOTE[1] = 'held-out 0.5 → 0.04 rad/s'; NOTE[2] = 'b'; NOTE[3] = 'c'; NOTE[4] = 'not in this recording'; NOTE[5] = 'not in this recording'" fit.gp
t_true "fit.png is valid" is_fmt "$D/f.png" png

# 6. errors
t_code 1 "a missing session fails" "$P/draw.sh" "$T/none.h5" "$T/out3"
t_grep "... naming it" "none.h5: cannot read the session" "$T_LOG"
t_code 64 "usage" "$P/draw.sh" "$S"
mkdir -p "$T/nognu"
for b in env bash sh dirname basename sed grep awk tr mkdir cat head tail wc; do
    ln -s "$(command -v $b)" "$T/nognu/$b"
done
t_code 1 "no gnuplot on PATH fails" env PATH="$T/nognu" "$P/draw.sh" "$S" "$T/out4"
t_grep "... with a clear message" "gnuplot is missing" "$T_LOG"
t_done
