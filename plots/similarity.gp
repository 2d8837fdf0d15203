# similarity.gp - Fig. 4 (top): the yaw rate Omega_n(t) flown with the
# first n movement components (Eq. 5) against Omega_45 (the recorded
# pose), and Sim_n (Eq. 7).
#   omega: time Omega_45 Omega_n1 Omega_n2 ... (rad/s; header = titles)
#   sim:   i (0, 1, ...) n Sim_n Err_n (rad)
#   ncol:  columns of omega; nb: rows of sim
fmt = ARG2; load ARG1
W = 1000; H = 800
load COMMON
set multiplot layout 2, 1 title ttl('yaw rate reconstructed with the first n PCs (Eq. 5-7)') font ',12'
set lmargin 10; set rmargin at screen 0.76
set xlabel 'time (s)'
set autoscale xfix
set ylabel 'yaw rate Ω (rad/s)'
set key at screen 0.99, graph 1 right top vertical
plot 0 with lines @HELP notitle, \
     omega using 1:2 with lines @REF title columnheader(2), \
     for [c = 3:ncol] '' using 1:c with lines lt c - 2 title columnheader(c)

set xlabel 'number of principal components n'
set xrange [-0.6:nb - 0.4]
set ylabel 'similarity Sim_n (1)'
set yrange [* < -0.05 : 1.12]
set boxwidth 0.7
set style fill solid 0.85 border -1
unset key
plot sim using 1:3:xtic(2) with boxes lt 1 notitle, \
     '' using 1:($3 >= 0 ? $3 + 0.04 : $3 - 0.04):(sprintf('%.2f', $3)) with labels font ',8' notitle
unset multiplot
