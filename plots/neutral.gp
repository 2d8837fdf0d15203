# neutral.gp - Fig. 8: a plant's neutral pose (dark) against the session's
# recorded neutral pose (light, the PCA mean), two views side by side in a
# frame fixed to the pelvis: from above (the coach's view of a
# belly-to-earth skydiver) and from the right side.
#   dat:     stickfig --pose output, frame 0 the recorded neutral pose,
#            frame 1 the plant's (a line x1 y1 z1 x2 y2 z2 per segment; x
#            right, y head, z back; m)
#   plant:   the plant's name (escaped for enhanced text)
#   changes: the DOFs that differ, as text ("RightShoulder.psi -35°, ...")
fmt = ARG2; load ARG1
W = 1000; H = 560
load COMMON
set datafile missing NaN
stats dat using 1 nooutput
xmin = STATS_min; xmax = STATS_max
stats dat using 2 nooutput
ymin = STATS_min; ymax = STATS_max
stats dat using 3 nooutput
zmin = STATS_min; zmax = STATS_max
stats dat using 4 nooutput
xmin = STATS_min < xmin ? STATS_min : xmin; xmax = STATS_max > xmax ? STATS_max : xmax
stats dat using 5 nooutput
ymin = STATS_min < ymin ? STATS_min : ymin; ymax = STATS_max > ymax ? STATS_max : ymax
stats dat using 6 nooutput
zmin = STATS_min < zmin ? STATS_min : zmin; zmax = STATS_max > zmax ? STATS_max : zmax
seg = 'using 1:2:3:($4 - $1):($5 - $2):($6 - $3) with vectors nohead'
pad = 0.08
set border 0; unset tics
set view equal xyz
set xyplane at zmin - pad
set xrange [xmin - pad:xmax + pad]; set yrange [ymin - pad:ymax + pad]; set zrange [zmin - pad:zmax + pad]
set key at screen 0.5, screen 0.16 center top horizontal samplen 2 noopaque nobox
set label 3 changes at screen 0.5, screen 0.06 center font ',9'
set multiplot layout 1, 2 margins 0.03, 0.97, 0.30, 0.90 spacing 0.06, 0 title ttl(sprintf('neutral pose of plant %s (dark) against the recorded neutral pose (light), Fig. 8', plant)) font ',12'
set view 0, 0, 1.5          # from above: the back, head up the page
set label 1 'from above (head up, right hand right)' at screen 0.25, screen 0.25 center
splot dat index 0 @seg lc rgb '#c8c8c8' lw 5 title 'recorded neutral pose (/pca/neutral\_pose)', \
      dat index 1 @seg lc rgb '#0072B2' lw 3 title sprintf('plant %s', plant)
unset label 1; unset label 3; unset key
set view 90, 90, 1.5        # from the right side: head to the right, back up
set label 2 'from the right side (back up, head right)' at screen 0.75, screen 0.25 center
splot dat index 0 @seg lc rgb '#c8c8c8' lw 5 notitle, \
      dat index 1 @seg lc rgb '#0072B2' lw 3 notitle
unset multiplot
