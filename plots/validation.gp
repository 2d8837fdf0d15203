# validation.gp - measured and simulated yaw rate of a run replaying the
# recorded pose (the simulator's validation), and their difference.
#   dat: time measured simulated (rad/s); rms, rms_meas (rad/s)
fmt = ARG2; load ARG1
W = 1000; H = 760
load COMMON
set autoscale xfix
set multiplot layout 2, 1 margins 0.09, 0.76, 0.08, 0.92 spacing 0, 0.1 title ttl(sprintf('simulator validation: measured vs simulated yaw rate, run %s (recorded pose replayed)', run)) font ',12'
set xlabel 'time after the trim (s)'
set ylabel 'yaw rate Ω (rad/s)'
set key at screen 0.99, graph 1 right top vertical
plot 0 with lines @HELP notitle, \
     dat using 1:2 with lines @REF title 'measured (/euler/yaw\_rate)', \
     '' using 1:3 with lines lt 2 title 'simulated'
set ylabel 'simulated - measured (rad/s)'
plot 0 with lines @HELP notitle, \
     dat using 1:($3 - $2) with lines lt 1 \
     title (rms == rms ? sprintf('difference, RMS %.3f rad/s (measured yaw rate RMS %.3f rad/s)', rms, rms_meas) : 'difference')
unset multiplot
