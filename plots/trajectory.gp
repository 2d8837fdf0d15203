# trajectory.gp - Fig. 5: horizontal position of the centre of gravity
# in each simulated run, seen from above (x north, y west: a counter-
# clockwise turn is a positive yaw rate).
#   FILES[i]: .dat files (x y in m), i = 1..n; ENDS[i]: their last
#   points; TITLES[i]: the runs' names
# the canvas follows the paths' aspect ratio (equal scales on x and y)
fmt = ARG2; load ARG1
x0 = 1e300; x1 = -1e300; y0 = 1e300; y1 = -1e300
do for [i = 1:n] {
    stats FILES[i] using 1:2 nooutput
    x0 = STATS_min_x < x0 ? STATS_min_x : x0; x1 = STATS_max_x > x1 ? STATS_max_x : x1
    y0 = STATS_min_y < y0 ? STATS_min_y : y0; y1 = STATS_max_y > y1 ? STATS_max_y : y1
}
dx = x1 - x0 > 1 ? x1 - x0 : 1; dy = y1 - y0 > 1 ? y1 - y0 : 1
W = 1000; H = int(200 + 700.0 * dy / dx)
H = H < 420 ? 420 : H > 1100 ? 1100 : H
load COMMON
set title ttl('horizontal position of the CG (seen from above)') font ',12'
set xlabel 'x, north (m)'
set ylabel 'y, west (m)'
set size ratio -1
set key outside right top vertical
plot for [i = 1:n] FILES[i] using 1:2 with lines lt i title TITLES[i], \
     for [i = 1:n] FILES[i] every ::0::0 using 1:2 with points lt i pt 7 ps 1.2 notitle, \
     for [i = 1:n] ENDS[i] using 1:2 with points lt i pt 9 ps 1.4 notitle, \
     NaN with points lc rgb 'black' pt 7 title 'start', NaN with points lc rgb 'black' pt 9 title 'end'
