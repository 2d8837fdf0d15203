# step.gp - Figs 11, 12: open-loop response to a step of the pattern angle
# from the trimmed neutral pose, one curve per plant (a non-minimum-phase
# plant first turns the wrong way), with each plant's final value.
#   SFILES[i]: one .dat file per plant: time (s) response (output unit)
#   params: the parameter file (ARG1): n; SLEG[i] the legend text
#           (step size, rise and settling times, overshoot, final value),
#           SFIN[i] the final value; output, unit
fmt = ARG2; load ARG1
W = 1000; H = 560 + 22 * n
load COMMON
bot = (30.0 + 22 * n) / H
set lmargin at screen 0.10; set rmargin at screen 0.97
set bmargin at screen bot + 0.08; set tmargin at screen 0.92
set autoscale xfix
set title ttl(sprintf('open-loop response to a step of the pattern angle, output %s', output)).(exists("variant") && variant ne '' ? "\n{/*0.8 ".variant."}" : '') font ',12'
set xlabel 'time after the step (s)'
set ylabel sprintf('%s (%s)', output, unit)
set key at screen 0.10, screen bot left top vertical Left reverse samplen 3 spacing 1.2 noopaque nobox
plot 0 with lines @HELP notitle, \
     for [i = 1:n] SFIN[i] with lines lt i lw 1 dt 2 notitle, \
     for [i = 1:n] SFILES[i] using 1:2 with lines lt i lw 2 title SLEG[i]
