# fit.gp - the calibration (issue 12, stage fit): measured channels against
# the windowed replays with the subject file's coefficients (before) and
# the fitted ones (after); held-out windows shaded.
#
#   gnuplot -c fit.gp OUT FMT SESSION DAT T1 T2 T3 T4 T5
#
# OUT: output path without extension; FMT: png or pdf; SESSION: its name;
# DAT: columns time held_out, then measured before after of yaw rate,
# roll rate, pitch rate, horizontal velocity x, y and vertical velocity
# (rad/s, m/s), a blank line between windows (each restarts from the
# measured state); T1..T5: the panels' RMS notes (yaw, roll, pitch,
# horizontal, vertical).  Every argument is data, read as a string.
out = ARG1
fmt = ARG2
session = ARG3
dat = ARG4
W = 1100; H = 1150
load 'common.gp'
set autoscale xfix
stats dat using 1 nooutput
dts = STATS_records > 1 ? (STATS_max - STATS_min) / (STATS_records - 1) : 1
set boxwidth dts absolute
SHADE = 'fc rgb "#e6e6e6" fs solid 1.0 noborder'
set multiplot layout 5, 1 margins 0.08, 0.78, 0.05, 0.94 spacing 0, 0.045 \
    title ttl('model calibration: measured vs replayed, subject coefficients (before) and fitted (after); grey = held-out windows') font ',12'
set key at screen 0.995, graph 1 right top vertical font ',9'
# panel(col, label, note): col = first column of the channel's triple
do for [p = 1:5] {
    c = p <= 3 ? 3 * p : (p == 4 ? 12 : 18)
    lab = p == 1 ? 'yaw rate Ω (rad/s)' : p == 2 ? 'roll rate (rad/s)' : p == 3 ? 'pitch rate (rad/s)' : p == 4 ? 'horizontal speed (m/s)' : 'vertical velocity (m/s)'
    note = ARGV[4 + p]
    set autoscale y
    if (p == 4) {
        stats dat using (sqrt(column(c)**2 + column(c + 3)**2)) nooutput
    } else {
        stats dat using c nooutput
    }
    lo = STATS_min; hi = STATS_max; pad = 0.08 * (hi - lo + 1e-9)
    lo = lo - pad; hi = hi + pad
    set yrange [lo:hi]
    set ylabel lab
    if (p == 5) { set xlabel 'recording time (s)' } else { unset xlabel; set format x '' }
    if (p == 5) { set format x '%g' }
    if (p == 4) {
        plot dat using 1:($2 > 0 ? hi : NaN) with boxes @SHADE notitle, \
             '' using 1:($2 > 0 ? lo : NaN) with boxes @SHADE notitle, \
             '' using 1:(sqrt(column(c)**2 + column(c + 3)**2)) with lines @REF title 'measured', \
             '' using 1:(sqrt(column(c + 1)**2 + column(c + 4)**2)) with lines lt 2 dt 2 title 'before', \
             '' using 1:(sqrt(column(c + 2)**2 + column(c + 5)**2)) with lines lt 1 title 'after', \
             NaN with lines lc rgb '#ffffff' title note
    } else {
        plot dat using 1:($2 > 0 ? hi : NaN) with boxes @SHADE notitle, \
             '' using 1:($2 > 0 ? lo : NaN) with boxes @SHADE notitle, \
             '' using 1:c with lines @REF title 'measured', \
             '' using 1:(column(c + 1)) with lines lt 2 dt 2 title 'before', \
             '' using 1:(column(c + 2)) with lines lt 1 title 'after', \
             NaN with lines lc rgb '#ffffff' title note
    }
}
unset multiplot
