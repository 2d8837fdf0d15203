# fit.gp - the calibration (issue 12, stage fit): measured channels against
# the windowed replays with the subject file's coefficients (before) and
# the fitted ones (after); held-out windows shaded.
#   dat: time held_out, then measured before after of yaw rate, roll rate,
#        pitch rate, horizontal velocity x, y and vertical velocity (rad/s,
#        m/s; NaN for a channel the recording lacks), a blank line between
#        windows (each restarts from the measured state)
#   NOTE[1..5]: the panels' RMS notes (yaw, roll, pitch, horizontal,
#        vertical); velocities: 1 = the recording has the velocity
#        channels (5 panels), 0 = rates only (3)
fmt = ARG2; load ARG1
if (!exists('velocities')) velocities = 1
NP = velocities ? 5 : 3
W = 1100; H = 250 + 180 * NP
load COMMON
set autoscale xfix
stats dat using 1 nooutput
dts = STATS_records > 1 ? (STATS_max - STATS_min) / (STATS_records - 1) : 1
set boxwidth dts absolute
SHADE = 'fc rgb "#e6e6e6" fs solid 1.0 noborder'
set multiplot layout NP, 1 margins 0.08, 0.66, 0.05, 0.94 spacing 0, 0.045 \
    title ttl('model calibration: measured vs replayed, subject coefficients (before) and fitted (after); grey = held-out windows') font ',12'
set key at screen 0.995, graph 1 right top vertical font ',9'
# panel(col, label, note): col = first column of the channel's triple
do for [p = 1:NP] {
    c = p <= 3 ? 3 * p : (p == 4 ? 12 : 18)
    lab = p == 1 ? 'yaw rate Ω (rad/s)' : p == 2 ? 'roll rate (rad/s)' : p == 3 ? 'pitch rate (rad/s)' : p == 4 ? 'horizontal speed (m/s)' : 'vertical velocity (m/s)'
    note = NOTE[p]
    set autoscale y
    lo = -1; hi = 1
    if (p == 4) {
        stats dat using (sqrt(column(c)**2 + column(c + 3)**2)) nooutput
    } else {
        stats dat using c nooutput
    }
    if (STATS_records > 0) { lo = STATS_min; hi = STATS_max }
    pad = 0.08 * (hi - lo + 1e-9)
    lo = lo - pad; hi = hi + pad
    set yrange [lo:hi]
    set ylabel lab
    if (p == NP) { set xlabel 'recording time (s)'; set format x '%g' } else { unset xlabel; set format x '' }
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
