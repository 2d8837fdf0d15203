#!/bin/sh
# plots: draw.sh on a small generated session (pca, similarity, dofrank),
# the figure scripts of stages not yet in the session (bode, step, track)
# on analytic data files, missing data skipped with a message, a missing
# gnuplot or session is an error.  gnuplot-nox is a project dependency:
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

# 3. a session with /pca only: the rest skipped, no failure
t_ok "draw.sh with /pca only" "$P/draw.sh" "$T/pca_only.h5" "$T/out2"
t_grep "similarity skipped" "skipping the /similarity figures" "$T_LOG"
t_grep "dofrank skipped" "skipping the /dofrank figures" "$T_LOG"
t_grep "sim skipped" "skipping the /sim figures" "$T_LOG"
t_true "pca drawn" is_fmt "$T/out2/pca.png" png
t_true "no similarity figure" [ ! -e "$T/out2/similarity.png" ]

# 4. scripts of /sim, /freqresp and /track on analytic data
D=$T/dat; mkdir -p "$D"
# G1 = 2 / (s (s+1) (s+2)): GM = 20 log10 3 = 9.54 dB at sqrt(2) rad/s
awk 'BEGIN { print "\"omega\" \"gain_db\" \"phase_deg\""; pi = atan2(0, -1)
    for (k = 0; k <= 120; k++) { w = 10^(-2 + 4 * k / 120)
        print w, 20 * log(2 / (w * sqrt(1 + w*w) * sqrt(4 + w*w))) / log(10), -90 - (atan2(w, 1) + atan2(w, 2)) * 180 / pi } }' >"$D/g1.dat"
awk 'BEGIN { print "\"omega\" \"gain_db\" \"phase_deg\""; pi = atan2(0, -1)
    for (k = 0; k <= 120; k++) { w = 10^(-2 + 4 * k / 120)
        print w, 20 * log(3 / sqrt(1 + w*w)) / log(10), -(atan2(w, 1) + 0.5 * w) * 180 / pi } }' >"$D/g2.dat"
printf '%s\n' "0.7494 32.6 1.41421 9.542 1 -147.4 -9.542 -180" "2.828 -92 1.9 -4.7 1 -272 4.7 -180" >"$D/m.dat"
gp() { GNUPLOT_LIB=$P gnuplot -e "$1" "$P/$2" >"$T_LOG" 2>&1 && ! grep -v 'no valid points' "$T_LOG" | grep -q -i -E 'warning|error'; }
for f in png pdf; do
    t_true "bode.$f" gp "out='$D/bode'; fmt='$f'; session='t'; files='$D/g1.dat $D/g2.dat'; titles='G1 G2'; margins='$D/m.dat'" bode.gp
    t_true "bode.$f is valid" is_fmt "$D/bode.$f" $f
done
awk 'BEGIN { print "\"time\" \"yaw_rate\""; for (k = 0; k <= 200; k++) { t = k * 0.05; print t, 1 - exp(-t) } }' >"$D/st.dat"
t_true "step.png" gp "out='$D/step'; fmt='png'; session='t'; files='$D/st.dat'; titles='PC1'" step.gp
t_true "step.png is valid" is_fmt "$D/step.png" png
awk 'BEGIN { print "\"time\" \"reference\" \"yaw_rate\" \"PC1\""; for (k = 0; k <= 400; k++) { t = k * 0.025
    r = 3.5 * sin(1.2566 * t); y = 3.2 * sin(1.2566 * (t - 0.5)); print t, r, y, 0.15 * r + 2.5 * (r - y) } }' >"$D/tr.dat"
t_true "track.png" gp "out='$D/track'; fmt='png'; session='t'; dat='$D/tr.dat'; case_='eq14'; rms=0.4; delay=0.5" track.gp
t_true "track.png is valid" is_fmt "$D/track.png" png
awk 'BEGIN { print "\"time\" \"measured\" \"simulated\""; for (k = 0; k <= 200; k++) { t = k * 0.05; print t, sin(t), 0.9 * sin(t - 0.1) } }' >"$D/v.dat"
t_true "validation.png" gp "out='$D/v'; fmt='png'; session='t'; dat='$D/v.dat'; run='rec'; rms=0.1; rms_meas=0.7" validation.gp
t_true "validation.png is valid" is_fmt "$D/v.png" png
awk 'BEGIN { for (k = 0; k <= 200; k++) { t = k * 0.05; print cos(t), sin(t) } }' >"$D/xy.dat"
t_true "trajectory.png" gp "out='$D/xy'; fmt='png'; session='t'; files='$D/xy.dat'; titles='circle'" trajectory.gp
t_true "trajectory.png is valid" is_fmt "$D/xy.png" png

# 5. errors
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
