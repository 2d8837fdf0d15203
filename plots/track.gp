# track.gp - Figs 13, 14: closed-loop tracking of a yaw-rate reference
# (Eq. 12-18): reference and yaw rate, the tracking error, and each
# channel's pattern angle with its angle limit (Eq. 15).
#   dat:    time reference yaw_rate error alpha_1 ... alpha_C (rad/s, rad;
#           header = channel names)
#   case_:  the case name
#   params: the parameter file (ARG1): nc, CH[k] (channel legend:
#           gains, limits, saturation), LIM[k] (angle limit, rad, NaN =
#           none), mstart (s, metrics from there), metrics, metrics2 (text)
fmt = ARG2; load ARG1
W = 1000; H = nc > 0 ? 1000 : 760
load COMMON
set autoscale xfix
np = nc > 0 ? 3 : 2
set multiplot layout np, 1 margins 0.09, 0.97, 0.07, 0.89 spacing 0, 0.035 \
    title ttl(sprintf("closed-loop tracking, case %s (Eq. 12-18)\n{/*0.8 %s}\n{/*0.8 %s}", case_, metrics, metrics2)) font ',12'
# the samples before metrics_start (not in the metrics) shaded
if (mstart > 0) { set object 1 rect from graph 0, graph 0 to first mstart, graph 1 behind fc rgb '#f0f0f0' fs solid noborder }
set format x ''
set ylabel 'yaw rate Ω (rad/s)'
set key top right horizontal opaque
set offsets 0, 0, graph 0.12, graph 0.02
plot 0 with lines @HELP notitle, \
     dat using 1:2 with lines @REF dt 2 title 'reference Ω_{ref}', \
     '' using 1:3 with lines lt 1 lw 2 title 'yaw rate Ω'
set offsets 0, 0, 0, 0
if (nc == 0) { set format x '%g'; set xlabel 'time (s)' }
set ylabel 'error Ω_{ref} - Ω (rad/s)'
plot 0 with lines @HELP notitle, dat using 1:4 with lines lt 2 title 'tracking error'
if (nc > 0) {
    set format x '%g'; set xlabel 'time from the first controller update (s)'
    set ylabel 'pattern angle α (rad)'
    # limits drawn only when finite; the legend below the x axis would
    # crowd it: inside, top left, with an opaque box
    set key top left vertical opaque Left reverse
    nlim = sum [j = 1:nc] (LIM[j] == LIM[j] ? 1 : 0)
    set offsets 0, 0, graph 0.1 * (nc + (nlim > 0 ? 1 : 0)) + 0.04, graph 0.02
    plot 0 with lines @HELP notitle, \
         for [k = 1:nc] dat using 1:(column(4 + k)) with lines lt k + 2 lw 1.5 title CH[k], \
         for [k = 1:nc] (LIM[k] == LIM[k] ? LIM[k] : NaN) with lines lt k + 2 lw 1 dt 3 notitle, \
         for [k = 1:nc] (LIM[k] == LIM[k] ? -LIM[k] : NaN) with lines lt k + 2 lw 1 dt 3 notitle, \
         for [k = 1:(nlim > 0 ? 1 : 0)] NaN with lines lc rgb '#606060' dt 3 title 'dotted: angle limits ±|α|_{max} (Eq. 15)'
}
unset multiplot
