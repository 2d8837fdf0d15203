# bode.gp - Figs 6, 7, 9, 10, 15: Bode plots of pattern angle -> output
# plants (Eq. 9), several on one figure, with the stability margins of the
# loop L = k_p G e^{-j w delay} closed by negative feedback (schema
# freqresp.yaml): gain crossover and phase margin PM, phase crossover and
# gain margin GM, of the first amplitude.
#   FILES[i]: one .dat file per plant: omega (rad/s), then per amplitude
#           gain (dB), phase of G (deg), phase of L (deg); GCF[i]: its
#           gain crossovers (w, PM, arg L there on the curve)
#   params: the parameter file (ARG1): n; per plant i LEG[i] (the
#           legend text with the margins), NA[i] amplitudes, G0[i] =
#           -20 log10 k_p (dB), TAU[i] delay (s), WGC[i] PGC[i] PM[i] (gain
#           crossover, phase of L there, PM), WPC[i] GPC[i] PPC[i] GM[i]
#           (phase crossover, gain and phase of L there, GM), NaN = none;
#           output, unit (the plants' output name and unit)
fmt = ARG2; load ARG1
ndelay = sum [i = 1:n] (TAU[i] > 0 ? 1 : 0)
nkey = n + 3 + (ndelay > 0 ? 1 : 0)
W = 1000; H = 820 + 19 * nkey
load COMMON
# data ranges over every plant (decades on the frequency axis)
wmin = 1e300; wmax = 0; pmin = 1e300; pmax = -1e300
do for [i = 1:n] {
    stats FILES[i] using 1 nooutput
    wmin = STATS_min < wmin ? STATS_min : wmin; wmax = STATS_max > wmax ? STATS_max : wmax
    do for [a = 1:NA[i]] {
        stats FILES[i] using (column(3 * a)) nooutput
        pmin = STATS_min < pmin ? STATS_min : pmin; pmax = STATS_max > pmax ? STATS_max : pmax
        stats FILES[i] using (column(3 * a + 1)) nooutput
        pmin = STATS_min < pmin ? STATS_min : pmin; pmax = STATS_max > pmax ? STATS_max : pmax
    }
}
bot = (30.0 + 19 * nkey) / H
round(x) = floor(x + 0.5)
set multiplot layout 2, 1 margins 0.10, 0.97, bot + 0.07, 0.94 spacing 0, 0.025 \
    title ttl(sprintf('Bode plot, pattern angle → %s (Eq. 9), with the margins of k_p G', output)).(exists("variant") && variant ne '' ? "\n{/*0.8 ".variant."}" : '') font ',12'
set logscale x 10
# whole decades around the grid (at least one, a grid of one frequency too)
xlo = 10**floor(log10(wmin) + 1e-9); xhi = 10**ceil(log10(wmax) - 1e-9)
if (xhi <= xlo) { xlo = xlo / 10**0.5; xhi = xhi * 10**0.5 }
set xrange [xlo : xhi]
set xtics 10 format ''
set mxtics 10
set grid xtics mxtics ytics lc rgb '#d8d8d8', lc rgb "#e6e6e6"
set ylabel sprintf('gain 20 log_{10}|G(jω)| (dB; G in (%s)/rad)', unit)
unset key
# 0 dB of the loop (|k_p G| = 1), the curves, the gain crossovers (circles)
# and the gain margins (arrows from |G| up or down to 1 / k_p at the phase
# crossover)
plot for [i = 1:n] G0[i] with lines @HELP notitle, \
     for [i = 1:n] FILES[i] using 1:2 with linespoints lt i lw 2 pt 7 ps 0.35 notitle, \
     for [i = 1:n] for [a = 2:NA[i]] FILES[i] using 1:(column(3 * a - 1)) with lines lt i lw 1 dt 2 notitle, \
     for [i = 1:n] GCF[i] using 1:(G0[i]) with points lt i pt 6 ps 1.3 notitle, \
     for [i = 1:n] '+' using (WGC[i]):(G0[i]) every ::0::0 with points lt i pt 7 ps 1.3 notitle, \
     for [i = 1:n] '+' using (WPC[i]):(GPC[i]):(0):(G0[i] - GPC[i]) every ::0::0 \
         with vectors head filled size screen 0.008, 25 lt i lw 2 notitle
set xtics format '10^{%T}'
set xlabel 'angular frequency ω (rad/s)'
set ylabel 'phase arg G(jω) (deg)'
r = pmax - pmin
yt = r <= 540 ? 90 : r <= 1080 ? 180 : r <= 2160 ? 360 : 720
set ytics yt
set yrange [yt * floor(pmin / yt) - 10 : yt * ceil(pmax / yt) + 10]
set key at screen 0.10, screen bot left top vertical Left reverse samplen 3 spacing 1.2 noopaque nobox
# -180 deg (mod 360), the curves (the loop's phase with the delay dotted),
# the phase crossovers (squares) and the phase margins (arrows from -180
# deg to arg L at the gain crossover)
k180 = pmin < -180 ? int((-180 - pmin) / 360) + 1 : 1
plot for [k = 0:k180 - 1] -180 - 360 * k with lines @HELP notitle, \
     for [i = 1:n] FILES[i] using 1:3 with linespoints lt i lw 2 pt 7 ps 0.35 title LEG[i], \
     for [i = 1:n] for [a = 2:NA[i]] FILES[i] using 1:(column(3 * a)) with lines lt i lw 1 dt 2 notitle, \
     for [i = 1:n] FILES[i] using 1:(TAU[i] > 0 ? column(4) : NaN) with lines lt i lw 1 dt 3 notitle, \
     for [i = 1:n] GCF[i] using 1:(-180 + $2 + 360 * round(($3 + 180 - $2) / 360)) with points lt i pt 6 ps 1.3 notitle, \
     for [i = 1:n] '+' using (WPC[i]):(PPC[i]) every ::0::0 with points lt i pt 5 ps 1.2 notitle, \
     for [i = 1:n] '+' using (WGC[i]):(PGC[i] - PM[i]):(0):(PM[i]) every ::0::0 \
         with vectors head filled size screen 0.008, 25 lt i lw 2 notitle, \
     NaN with lines lc rgb 'black' lw 2 title ALAB, \
     NaN with points lc rgb 'black' pt 7 ps 1.3 title 'gain crossover |k_p G| = 1 that sets the PM (open: other crossovers); arrow: phase margin PM = 180° + arg L', \
     NaN with points lc rgb 'black' pt 5 ps 1.2 title 'phase crossover arg L = -180°; arrow: gain margin GM = -20 log_{10}|L|', \
     for [d = 1:(ndelay > 0 ? 1 : 0)] NaN with lines lc rgb 'black' dt 3 title 'dotted: phase of L = k_p G e^{-jω·delay}'
unset multiplot
