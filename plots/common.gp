# common.gp - settings shared by every figure script.
#
# draw.sh runs each script, in the figure folder, as
#   gnuplot -c SCRIPT.gp data/NAME.par FMT
# and the script begins `fmt = ARG2; load ARG1`: the parameter file (written
# by draw.sh's gp_set: numbers, single-quoted strings, arrays; never code
# built from data) sets out (the figure's base name), session (the title
# prefix), COMMON (this file) and the figure's own values.  The script sets
# W and H (figure size in pixels at 100 px/inch; the PDF has the same size
# in inches / 100), then `load COMMON`.  fmt is png (pngcairo) or pdf
# (pdfcairo).  No script runs a shell command (system(), '<' pipes).
if (!exists("W")) W = 900
if (!exists("H")) H = 600
if (!exists("fmt")) fmt = 'png'
if (!exists("session")) session = 'session'
if (fmt eq 'pdf') {
    set terminal pdfcairo enhanced color font 'DejaVu Sans,8' size W/100.0, H/100.0 linewidth 1.5
} else {
    set terminal pngcairo enhanced color font 'DejaVu Sans,10' size W, H linewidth 1.5
}
set output out.'.'.fmt
set encoding utf8

# Colour-blind-safe palette (Okabe-Ito), then dashed variants.
set linetype 1 lc rgb '#0072B2' lw 1.5 pt 7 ps 0.8
set linetype 2 lc rgb '#D55E00' lw 1.5 pt 5 ps 0.8
set linetype 3 lc rgb '#009E73' lw 1.5 pt 9 ps 0.9
set linetype 4 lc rgb '#CC79A7' lw 1.5 pt 11 ps 0.9
set linetype 5 lc rgb '#E69F00' lw 1.5 pt 13 ps 0.9
set linetype 6 lc rgb '#56B4E9' lw 1.5 pt 15 ps 0.9
set linetype 7 lc rgb '#F0E442' lw 1.5 pt 4 ps 0.8
set linetype 8 lc rgb '#000000' lw 1.5 pt 6 ps 0.8
set linetype cycle 8
# Reference curves (measured, Omega_45, the yaw-rate reference): black.
REF = 'lc rgb "black" lw 2'
# Grey helper lines (0 dB, -180 deg, zero).
HELP = 'lc rgb "#909090" lw 1 dt 2'

set grid xtics ytics lc rgb '#d8d8d8' lw 0.8 dt 1
set border 3 lw 1
set tics nomirror out scale 0.6
set key opaque box lc rgb '#c0c0c0' samplen 2.5 spacing 1.1
set style fill solid 0.85 border -1
set datafile missing NaN
# Titles: the session name, then what is shown.
ttl(what) = sprintf('%s: %s', session, what)
