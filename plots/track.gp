# track.gp - Figs 13, 14: closed-loop tracking of a yaw-rate reference
# (Eq. 12-17): reference and yaw rate, and each channel's pattern angle.
#   dat: time reference yaw_rate alpha_1 ... (header = channel names)
#   case_: the case name; rms (rad/s), delay (s): its metrics (NaN: none)
W = 1000; H = 800
load 'common.gp'
set autoscale xfix
ncol = int(system(sprintf("awk 'NR == 2 {print NF; exit}' '%s'", dat)))
set multiplot layout (ncol > 3 ? 2 : 1), 1 margins 0.09, 0.76, 0.08, 0.92 spacing 0, 0.1 \
    title ttl(sprintf('closed-loop tracking, case %s', case_)) font ',12'
set xlabel 'time (s)'
set ylabel 'yaw rate Ω (rad/s)'
set key at screen 0.99, graph 1 right top vertical
m = (rms == rms ? sprintf('RMS error %.3f rad/s', rms) : '') . \
    (delay == delay ? sprintf('%sdelay %.3f s', rms == rms ? ', ' : '', delay) : '')
if (strlen(m) > 0) { set label 1 m at graph 0.02, graph 0.05 left front boxed }
set style textbox opaque noborder
plot 0 with lines @HELP notitle, \
     dat using 1:2 with lines @REF dt 2 title 'reference Ω_{ref}', \
     '' using 1:3 with lines lt 1 title 'yaw rate Ω'
unset label 1
if (ncol > 3) {
    set ylabel 'pattern angle α (rad)'
    plot 0 with lines @HELP notitle, \
         for [c = 4:ncol] dat using 1:c with lines lt c - 2 title columnheader(c)
}
unset multiplot
