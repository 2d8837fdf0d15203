# trajectory.gp - Fig. 5: horizontal position of the centre of gravity
# in each simulated run, seen from above (x north, y west: a counter-
# clockwise turn is a positive yaw rate).
#   files: space-separated .dat files (x y in m), titles: their names
W = 1000; H = 800
load 'common.gp'
set title ttl('horizontal position of the CG (seen from above)') font ',12'
set xlabel 'x, north (m)'
set ylabel 'y, west (m)'
set size ratio -1
set key outside right top vertical
n = words(files)
plot for [i = 1:n] word(files, i) using 1:2 with lines lt i title word(titles, i), \
     for [i = 1:n] word(files, i) every ::0::0 using 1:2 with points lt i pt 7 ps 1.2 notitle, \
     for [i = 1:n] '< tail -n 1 '.word(files, i) using 1:2 with points lt i pt 9 ps 1.4 notitle, \
     NaN with points lc rgb 'black' pt 7 title 'start', NaN with points lc rgb 'black' pt 9 title 'end'
