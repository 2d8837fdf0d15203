# progress.gp - before/after: key numbers of the same skydiver against the
# session date (do the margins improve with coaching?), one line per
# skydiver with two or more dated sessions.
#   FILES[i]: date (days since 1970-01-01 UTC), Sim_1, GM (dB), PM (deg),
#           tracking RMS error (rad/s), validation RMS (rad/s) of the key
#           plant / first track case / validation run; TITLES[i]: skydiver
#   params: n; OK[k] = 1 when column k has a value in some file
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
# panel k: column k of the files, or a note when no session has a value
panel(k) = 0
array YL[5]
YL[2] = 'Sim_1 (Eq. 7)'; YL[3] = 'gain margin GM (dB)'; YL[4] = 'phase margin PM (deg)'
YL[5] = 'tracking RMS error (rad/s)'
do for [k = 2:5] {
    set ylabel YL[k]
    if (OK[k]) {
        unset label 1
        plot for [i = 1:n] FILES[i] using ($1 * 86400):k with linespoints lt i title TITLES[i]
    } else {
        set label 1 'no session has this value' at graph 0.5, 0.5 center
        plot for [i = 1:n] FILES[i] using ($1 * 86400):(0) with points pt -1 notitle
    }
}
unset multiplot
