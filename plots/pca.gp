# pca.gp - Fig. 3: normalised eigenvalues of the first 15 movement
# components (bars) with their cumulative sum, and the control signals
# alpha_i(t) of the first six components (Eq. 2).
#   eig:  PC explained cumulative dominant_frequency(Hz) yaw_coherence
#   ctl:  time alpha_1 .. alpha_6 (rad)
#   yawf: dominant frequency of the measured yaw rate (Hz)
#   EXPL[i], DOMF[i]: explained fraction and dominant frequency (Hz) of
#         component i = 1..6
fmt = ARG2; load ARG1
W = 1250; H = 720
load COMMON
set multiplot title ttl('principal components of the posture (Eq. 1-3)') font ',12'

# --- left: eigenvalues --------------------------------------------------
set lmargin at screen 0.07; set rmargin at screen 0.38
set bmargin at screen 0.10; set tmargin at screen 0.88
set title 'normalised eigenvalues λ_i / Σλ, first 15 PCs'
set xlabel 'principal component i'
set ylabel 'fraction of posture variance (1)'
set xrange [0.4:15.6]; set yrange [0:1.05]
set xtics 1, 1, 15; set ytics 0, 0.1, 1
set boxwidth 0.7
set key right center
first15(x) = $1 <= 15 ? x : NaN
plot eig using 1:(first15($2)) with boxes lt 1 title 'eigenvalue', \
     '' using 1:(first15($3)) with linespoints lt 2 title 'cumulative', \
     '' using 1:(first15($2 >= 0.15 ? $2 : NaN)):(sprintf('%.2f', $2)) \
        with labels offset 0, -1.3 font ',8' tc rgb 'white' notitle, \
     '' using 1:(first15($2 >= 0.005 && $2 < 0.15 ? $2 : NaN)):(sprintf('%.2f', $2)) \
        with labels offset 0, 0.6 font ',8' notitle

# --- right: six control signals, stacked, shared time axis ---------------
unset title; unset ylabel; unset key
set xtics autofreq
set autoscale xy; set autoscale xfix
stats ctl using 1 nooutput
set xrange [STATS_min:STATS_max]
set style textbox opaque noborder
# nice(x): x rounded down to 1, 2 or 5 times a power of ten
nice(x) = (p = 10**floor(log10(x)), x / p >= 5 ? 5 * p : x / p >= 2 ? 2 * p : p)
top = 0.88; bot = 0.10; gap = 0.012; h = (top - bot) / 6.0
set label 100 'control signal α_i (rad)' at screen 0.445, screen 0.49 rotate by 90 center
do for [i = 1:6] {
    set tmargin at screen top - (i - 1) * h
    set bmargin at screen top - i * h + gap
    set lmargin at screen 0.51; set rmargin at screen 0.98
    if (i < 6) { set format x ''; unset xlabel } else { set format x '%g'; set xlabel 'time (s)' }
    f = DOMF[i]; x = EXPL[i]
    lbl = sprintf('PC%d: %.1f %% of variance', i, 100 * x).((f == f) ? sprintf(', dominant %.2f Hz', f) : '')
    # the label above the signal (head room in the y range), never on it
    set label 1 lbl at graph 0.01, graph 0.86 left front
    stats ctl using (column(i + 1)) nooutput
    m = (abs(STATS_min) > abs(STATS_max) ? abs(STATS_min) : abs(STATS_max))
    if (!(m > 0)) { m = 1 }
    set yrange [-1.1 * m:1.75 * m]; set ytics -nice(m), nice(m), nice(m) format '%g'
    plot ctl using 1:(column(i + 1)) with lines lt i notitle
    unset label 100
}
unset label 1
if (exists("yawf") && yawf == yawf) {
    set label 101 sprintf('dominant frequency of the measured yaw rate: %.2f Hz', yawf) \
        at screen 0.98, screen 0.025 right
    set tmargin at screen 0.02; set bmargin at screen 0.01
    unset border; unset tics; unset grid; unset xlabel
    plot NaN notitle
}
unset multiplot
