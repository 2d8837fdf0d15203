# step.gp - Figs 11, 12: open-loop yaw rate after a step of the pattern
# angle, for each plant that has one (a non-minimum-phase plant first
# turns the wrong way).
#   files: space-separated .dat files: time (s) yaw_rate (rad/s); titles
W = 1000; H = 600
load 'common.gp'
set autoscale xfix
set title ttl('open-loop response to a step of the pattern angle') font ',12'
set xlabel 'time after the step (s)'
set ylabel 'yaw rate Ω (rad/s)'
set key outside right top vertical
n = words(files)
plot 0 with lines @HELP notitle, \
     for [i = 1:n] word(files, i) using 1:2 with lines lt i title word(titles, i)
