# reference.gp - each session's movement components against the
# reference session's (the instructor, say): for PC_i of a session, the
# |cosine| with the reference's best-matching PC among the first ncomp
# (1 = the same pattern, up to sign; the reference against itself is 1).
#   dat: session index, then |cos| of PC1..PCncomp; NAMES[i] session names
#   params: n sessions, ncomp, ref (the reference's name)
fmt = ARG2; load ARG1
W = 1000; H = 560
load COMMON
set title ttl(sprintf("each session's PCs against the reference %s's best-matching PC", ref)) font ',12'
set ylabel '|cos| with the best-matching PC of the reference'
set yrange [0 : 1.05]
set xrange [0.5 : n + 0.5]
set xtics () rotate by -30
do for [i = 1:n] { set xtics add (NAMES[i] i) }
set key outside right top vertical
plot for [c = 1:ncomp] dat using ($1 + (c - (ncomp + 1) / 2.0) * 0.6 / ncomp):(column(c + 1)) \
         with impulses lt c lw 6 title sprintf('PC%d', c)
