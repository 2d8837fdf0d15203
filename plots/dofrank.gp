# dofrank.gp - Fig. 4 (bottom): one movement component flown with only m
# of its DOFs engaged (Eq. 8), the m of largest |PC_i[k]|, and with named
# DOF subsets; Sim against Omega_45 (Eq. 6-7).
#   omega:   time Omega_45 Omega_m... Omega_subset... (rad/s; header = titles)
#   sim:     m Sim DOF (the ranked sweep of run `run`, component pc; DOF
#            the DOF flight m adds, "-" when unknown)
#   SN[k], SV[k]: name and Sim of subset k = 1..nsub
#   ncol:    columns of omega; mmax: the largest m
fmt = ARG2; load ARG1
W = 1100; H = 860
load COMMON
set multiplot layout 2, 1 title ttl(sprintf('PC%d flown with a subset of its DOFs (Eq. 8), run %s', pc, run)) font ',12'
set lmargin 10; set rmargin at screen 0.74
set xlabel 'time (s)'
set autoscale xfix
set ylabel 'yaw rate Ω (rad/s)'
set key at screen 0.99, graph 1 right top vertical
nm = ncol - 2 - nsub
# (the subsets' terms only when there are subsets: gnuplot evaluates the
# title of an empty iteration)
SUBS = nsub > 0 ? ", for [c = 3 + nm:ncol] omega using 1:c with lines lt c - 2 dt 2 title columnheader(c)" : ""
plot 0 with lines @HELP notitle, \
     omega using 1:2 with lines @REF title columnheader(2), \
     for [c = 3:2 + nm] '' using 1:c with lines lt c - 2 title columnheader(c) @SUBS

set xlabel sprintf('number of engaged DOFs m, and the DOF flight m adds (largest |PC%d[k]| first)', pc)
set ylabel 'similarity Sim (1)'
set yrange [* < -0.05 : 1.12]
set xrange [0.4:mmax + 0.6]
set xtics rotate by 35 right font ',8' offset 0.8, 0
set boxwidth 0.7
set key at screen 0.99, graph 1 right top vertical
# the named subsets as horizontal lines (their colours as in the top panel)
SUBS = nsub > 0 ? ", for [k = 1:nsub] SV[k] with lines lt nm + k dt 2 lw 2 title sprintf('%s: Sim = %.2f', SN[k], SV[k])" : ""
plot sim using 1:2:xtic(sprintf('%d  %s', $1, strcol(3))) with boxes lt 1 title sprintf('top m DOFs of PC%d', pc), \
     '' using 1:($2 >= 0 ? $2 + 0.04 : $2 - 0.04):(sprintf('%.2f', $2)) with labels font ',8' notitle @SUBS
unset multiplot
