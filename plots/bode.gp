# bode.gp - Figs 6, 7, 9, 10, 15: Bode plots of pattern angle -> yaw rate
# plants, several on one figure, with the stability margins of the loop
# closed by a proportional controller kp (margin.h): gain crossover and
# phase margin PM, phase crossover and gain margin GM.
#   files:   space-separated .dat files: omega (rad/s) gain (dB) phase (deg)
#   titles:  the plants' names
#   margins: a line per plant: w_gc PM(deg) w_pc GM(dB) kp, then the
#            plant's phase at w_gc, gain and phase at w_pc (NaN: none)
W = 1000; H = 900
load 'common.gp'
n = words(files)
M(i, c) = real(system(sprintf("awk 'NR == %d {print $%d}' '%s'", i, c, margins)))
kp(i) = (k = M(i, 5), k == k && k > 0 ? k : 1)
g0(i) = -20 * log10(kp(i))                 # |kp G| = 1 where |G| = 1/kp
mtitle(i) = word(titles, i) . \
    (M(i, 4) == M(i, 4) ? sprintf(', GM %.1f dB at %.3g rad/s', M(i, 4), M(i, 3)) : ', GM ∞') . \
    (M(i, 2) == M(i, 2) ? sprintf(', PM %.0f° at %.3g rad/s', M(i, 2), M(i, 1)) : ', PM ∞') . \
    (kp(i) != 1 ? sprintf(' (k_p = %.3g)', kp(i)) : '')
set multiplot layout 2, 1 margins 0.10, 0.97, 0.26, 0.93 spacing 0, 0.03 \
    title ttl('pattern angle → yaw rate transfer functions (Eq. 9)') font ',12'
set logscale x 10
set format x ''
set mxtics 10
set grid mxtics xtics ytics
set ylabel 'gain 20 log_{10}|G(jω)| (dB; G in (rad/s)/rad)'
unset key
plot for [i = 1:n] g0(i) with lines @HELP notitle, \
     for [i = 1:n] word(files, i) using 1:2 with lines lt i notitle, \
     for [i = 1:n] '+' using (M(i, 1)):(g0(i)) every ::0::0 with points lt i pt 7 ps 1.2 notitle, \
     for [i = 1:n] '+' using (M(i, 3)):(M(i, 7)):(0):(g0(i) - M(i, 7)) every ::0::0 \
         with vectors head filled size screen 0.008, 25 lt i lw 2 notitle
set format x '10^{%T}'
set xlabel 'angular frequency ω (rad/s)'
set ylabel 'phase arg G(jω) (deg)'
# phase ticks: multiples of 90 deg, coarser for wide ranges
pmin = real(system("awk 'NF == 3 && $3 == $3 + 0 && (m == \"\" || $3 < m) {m = $3} END {print m}' ".files))
pmax = real(system("awk 'NF == 3 && $3 == $3 + 0 && (m == \"\" || $3 > m) {m = $3} END {print m}' ".files))
r = pmax - pmin
yt = r <= 540 ? 90 : r <= 1080 ? 180 : r <= 2160 ? 360 : 720
set ytics yt
set key at screen 0.10, screen 0.19 left top vertical Left reverse samplen 3
plot for [k = 0:(pmin < -180 ? int((-180 - pmin) / 360) : 0)] -180 - 360 * k with lines @HELP notitle, \
     for [i = 1:n] word(files, i) using 1:3 with lines lt i title mtitle(i), \
     for [i = 1:n] '+' using (M(i, 3)):(M(i, 8)) every ::0::0 with points lt i pt 5 ps 1.1 notitle, \
     for [i = 1:n] '+' using (M(i, 1)):(M(i, 6) - M(i, 2)):(0):(M(i, 2)) every ::0::0 \
         with vectors head filled size screen 0.008, 25 lt i lw 2 notitle, \
     NaN with points lc rgb 'black' pt 7 title 'gain crossover (|k_p G| = 1); arrow: phase margin', \
     NaN with points lc rgb 'black' pt 5 title 'phase crossover (arg G = -180°); arrow: gain margin'
unset multiplot
