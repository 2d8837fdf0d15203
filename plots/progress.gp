# progress.gp - before/after: key numbers of the same skydiver against the
# session date (do the margins improve with coaching?), one line per
# skydiver with two or more dated sessions.
#   FILES[i]: date (days since 1970-01-01 UTC), Sim_1, GM (dB), PM (deg),
#           tracking RMS error (rad/s), validation RMS (rad/s) of the key
#           plant / first track case / validation run; TITLES[i]: skydiver
#   params: n
fmt = ARG2; load ARG1
W = 1000; H = 900
load COMMON
set multiplot layout 2, 2 margins 0.08, 0.97, 0.14, 0.92 spacing 0.09, 0.1 \
    title ttl('key numbers by session date, per skydiver') font ',12'
set xdata time
set timefmt '%s'
set format x '%Y-%m-%d'
set xtics rotate by -30
set key bottom right
set ylabel 'Sim_1 (Eq. 7)'
plot for [i = 1:n] FILES[i] using ($1 * 86400):2 with linespoints lt i title TITLES[i]
set ylabel 'gain margin GM (dB)'
plot for [i = 1:n] FILES[i] using ($1 * 86400):3 with linespoints lt i title TITLES[i]
set ylabel 'phase margin PM (deg)'
plot for [i = 1:n] FILES[i] using ($1 * 86400):4 with linespoints lt i title TITLES[i]
set ylabel 'tracking RMS error (rad/s)'
plot for [i = 1:n] FILES[i] using ($1 * 86400):5 with linespoints lt i title TITLES[i]
unset multiplot
