# stickfig.gp - animated stick figure of one movement component (Eq. 4,
# pose = N_pose + amp sin(2 pi freq t) PC_pc), the paper's online-resource
# animations: two views side by side, from above (the coach's view of a
# belly-to-earth skydiver) and from the side, in a frame fixed to the
# pelvis.  dat: stickfig output, a line x1 y1 z1 x2 y2 z2 per segment
# (x right, y head, z back; m), `frames` frames separated by two blank
# lines.  Writes out.gif.
load ARG1
set terminal gif animate delay 8 loop 0 optimize size 1000, 520 font 'DejaVu Sans,11'
set output out.'.gif'
set encoding utf8
set datafile missing NaN
# neutral-pose figure (frame 0 with the pattern angle 0), grey, under each frame
# fixed ranges over every frame (both ends of the segments)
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
set border 0; unset tics; unset key
set view equal xyz
set xyplane at zmin - pad
do for [k = 0:frames - 1] {
    t = k / (freq * frames)
    a = amp * sin(2 * pi * freq * t)
    set multiplot layout 1, 2 title sprintf("%s: PC%d, pose = N_{pose} + %.2f sin(2π·%.2f Hz·t) PC_{%d} (Eq. 4)\nt = %.2f s, pattern angle α = %+.2f rad", session, pc, amp, freq, pc, t, a) font ',12'
    set xrange [xmin - pad:xmax + pad]; set yrange [ymin - pad:ymax + pad]; set zrange [zmin - pad:zmax + pad]
    set view 0, 0, 1.5          # from above: the back, head up the page
    set label 1 'from above (head up, right hand right)' at screen 0.25, screen 0.08 center
    splot dat index 0 @seg lc rgb '#c8c8c8' lw 5, \
          dat index k @seg lc rgb '#0072B2' lw 3, \
          dat index k using 4:5:6 with points lc rgb '#D55E00' pt 7 ps 0.7
    unset label 1
    set view 90, 90, 1.5        # from the right side: head to the right, back up
    set label 2 'from the right side (back up, head right)' at screen 0.75, screen 0.08 center
    splot dat index 0 @seg lc rgb '#c8c8c8' lw 5, \
          dat index k @seg lc rgb '#0072B2' lw 3, \
          dat index k using 4:5:6 with points lc rgb '#D55E00' pt 7 ps 0.7
    unset label 2
    unset multiplot
}
