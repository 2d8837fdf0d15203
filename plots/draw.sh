#!/usr/bin/env bash
# draw.sh - draw the figures of one session.
#
#   plots/draw.sh SESSION.h5 OUTDIR
#
# For every stage group the session holds, exports the data a figure needs
# with bfq into OUTDIR/data/*.dat (whitespace columns, first line the
# quoted column titles) and runs one gnuplot script per figure kind,
# writing OUTDIR/<figure>.png and .pdf:
#   pca                 /pca         Fig. 3   eigenvalues, control signals
#   similarity          /similarity  Fig. 4   Omega_n for n PCs, Sim_n
#   dofrank_<run>       /dofrank     Fig. 4   Omega with m DOFs, Sim vs m
#   validation_<run>    /sim         measured vs simulated yaw rate
#   trajectory          /sim         Fig. 5   horizontal position of each run
#   bode                /freqresp    Figs 6, 7, 9, 10, 15 with margins
#   step                /freqresp    Figs 11, 12 step responses
#   bode_full, step_full /freqresp   the same for plants flown with the
#                                    limbs' own momentum (momentum: full)
#   neutral_<plant>     /freqresp    Fig. 8   a plant's modified neutral pose
#   track_<case>        /track       Figs 13, 14 tracking
#   fit                 /fit         the calibration: measured vs replayed
#   stickfig_pc<i>.gif  /pca         animated stick figure of PC1..3 (Eq. 4)
# A figure whose data are absent is skipped with one line on stderr.
# Needs gnuplot (gnuplot-nox: pngcairo, pdfcairo, gif) and bfq, stickfig
# from $BF_BIN (default: the build/bin next to this directory, else PATH).
#
# Everything read from the session is data, never code.  Each figure gets
# a parameter file OUTDIR/data/<figure>.par of gnuplot assignments written
# only by gp_set (numbers checked, strings single-quoted), and gnuplot runs
# as `gnuplot -c SCRIPT data/<figure>.par FMT` in OUTDIR, so the scripts
# see only relative file names made of names that obey the rule of
# lib/bf.h (bfq ls leaves out any other).  The scripts run no shell
# command (plots_test.sh checks that none calls system() or a '<' pipe).
# awk and sort run in the C locale.
set -u -o pipefail
shopt -s lastpipe   # `... | plot` runs plot in this shell (its counters)
export LC_ALL=C.UTF-8
here=$(cd "$(dirname "$0")" && pwd)
die() { printf 'draw: %s\n' "$*" >&2; exit 1; }
[ $# = 2 ] || { echo "usage: plots/draw.sh SESSION.h5 OUTDIR" >&2; exit 64; }
S=$1 OUT=$2
BIN=${BF_BIN:-$here/../build/bin}
tool() { if [ -x "$BIN/$1" ]; then printf '%s\n' "$BIN/$1"; else command -v "$1" || die "$1 not found (run 'make', or set BF_BIN)"; fi; }
BFQ=$(tool bfq); STICK=$(tool stickfig)
command -v gnuplot >/dev/null || die "gnuplot is missing: install gnuplot-nox (Debian) or gnuplot"
terms=$(gnuplot -e 'set term' 2>&1)
for t in pngcairo pdfcairo gif; do
    grep -qw "$t" <<<"$terms" || die "gnuplot lacks the '$t' terminal (install gnuplot-nox with cairo)"
done
[ -f "$S" ] && [ -r "$S" ] || die "$S: cannot read the session"
"$BFQ" ls "$S" / >/dev/null || die "$S: not a readable session"
mkdir -p -- "$OUT/data" || die "cannot create $OUT/data"
OUT=$(cd -- "$OUT" && pwd) || die "cannot enter $OUT"
D=$OUT/data
fail=0 drawn=0

q() { "$BFQ" "$@"; }
has() { "$BFQ" has "$S" "$1" 2>/dev/null; }
skip() { printf 'draw: skipping %s: %s\n' "$1" "$2" >&2; }
# Escape text for gnuplot's enhanced mode (names with _ ^ { } @ & ~): the
# text arrives on stdin, the sed program is fixed.
esc() { printf '%s' "$1" | sed 's/[_^{}@&~\\]/\\&/g'; }
SES=$(basename -- "$S" .h5)
[ "$SES" = session ] && SES=$(basename -- "$(cd -- "$(dirname -- "$S")" && pwd)")
SES=$(esc "$SES")
# A scalar attribute or one-element dataset, or $3 (default) when absent.
num() { q attr "$S" "$1" "$2" 2>/dev/null || q dump "$S" "$1/$2" 2>/dev/null || printf '%s\n' "$3"; }
# header TITLE... : the quoted title line of a .dat file (a title is data:
# control characters and double quotes cannot end it early).
header() {
    local s= t
    for t in "$@"; do t=${t//[[:cntrl:]]/ }; t=${t//\"/\'}; s="$s\"${t//\\/\\\\}\" "; done
    printf '%s\n' "${s% }"
}

# gp_set: lines "s|n|a<TAB>VAR<TAB>VALUE" on stdin to gnuplot assignments
# on stdout.  VAR must be an identifier or ARRAY[index] (index >= 1); s = a
# single-quoted string (control characters become spaces, ' is doubled: a
# single-quoted gnuplot string has no other escape and expands nothing),
# n = a number (anything that is not a plain decimal number becomes NaN),
# a = declare array VAR with at least VALUE elements.  Every array used is
# declared first, as large as its largest index.  The one way a value
# reaches a gnuplot script.
gp_set() {
    awk -F '\t' '
        $2 !~ /^[A-Za-z_][A-Za-z0-9_]*(\[[1-9][0-9]*\])?$/ { next }
        { v = substr($0, length($1) + length($2) + 3); name = $2; k = 0
          if (name ~ /\[/) { k = substr(name, index(name, "[") + 1) + 0; name = substr(name, 1, index(name, "[") - 1) } }
        $1 == "a" { k = v + 0; if (k < 1) k = 1; if (!(name in size) || size[name] < k) size[name] = k; next }
        k > 0 && (!(name in size) || size[name] < k) { size[name] = k }
        $1 == "s" { gsub(/[[:cntrl:]]/, " ", v); gsub(/\047/, "\047\047", v)
                    out[++n] = sprintf("%s = \047%s\047", $2, v) }
        $1 == "n" { if (v !~ /^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$/) v = "NaN"
                    out[++n] = sprintf("%s = %s", $2, v) }
        END { for (a in size) printf "array %s[%d]\n", a, size[a]
              for (i = 1; i <= n; i++) print out[i] }'
}
# ps VAR VALUE / pn VAR VALUE / pa ARRAY SIZE: one string / number /
# array line for gp_set.
ps() { printf 's\t%s\t%s\n' "$1" "$2"; }
pn() { printf 'n\t%s\t%s\n' "$1" "$2"; }
pa() { printf 'a\t%s\t%s\n' "$1" "$2"; }

# plot SCRIPT NAME: PNG and PDF of one figure.  The figure's parameters
# (gp_set lines) come on stdin; out, session and COMMON are added here.
plot() {
    local gp=$1 name=$2 f
    { ps out "$name"; ps session "$SES"; ps COMMON "$here/common.gp"; cat; } | gp_set >"$D/$name.par"
    for f in png pdf; do
        if ! (cd -- "$OUT" && gnuplot -c "$here/$gp" "data/$name.par" "$f") >"$D/$name.$f.log" 2>&1 ||
            [ ! -s "$OUT/$name.$f" ]; then
            echo "draw: $name.$f failed ($gp):" >&2; sed 's/^/  /' "$D/$name.$f.log" >&2
            rm -f -- "$OUT/$name.$f"; fail=1; return 0
        fi
        grep -i -E 'warning|error' "$D/$name.$f.log" | grep -v 'no valid points' | sed 's/^/draw: /' >&2
    done
    drawn=$((drawn + 1))
}

# --- Fig. 3: PCA -----------------------------------------------------------
draw_pca() {
    { header PC explained cumulative dominant_frequency yaw_coherence
      q dump "$S" /pca/explained /pca/cumulative /pca/dominant_frequency /pca/yaw_coherence | awk '{print NR, $0}'
    } >"$D/pca_eig.dat" || return 1
    { header time PC1 PC2 PC3 PC4 PC5 PC6
      q dump "$S" /pca/time /pca/control_signals:row{0,1,2,3,4,5}
    } >"$D/pca_ctl.dat" || return 1
    { ps eig data/pca_eig.dat; ps ctl data/pca_ctl.dat
      pn yawf "$(num /pca yaw_rate_frequency NaN)"
      # per component (1..6): explained fraction and dominant frequency
      awk 'NR > 1 && NR <= 7 { printf "n\tEXPL[%d]\t%s\nn\tDOMF[%d]\t%s\n", $1, $2, $1, $4 }' "$D/pca_eig.dat"
    } | plot pca.gp pca
    # animated stick figures of the first three components (Eq. 4), one
    # period at the component's dominant frequency, amplitude 2 sigma
    local i f a
    for i in 1 2 3; do
        f=$(q dump "$S" /pca/dominant_frequency:row$((i - 1)) 2>/dev/null | awk '$1 == $1 + 0 && $1 > 0 && $1 < 5 {print; exit}')
        [ -n "$f" ] || f=0.25
        a=$(q dump "$S" /pca/eigenvalues:row$((i - 1)) | awk '{printf "%.4g", 2 * sqrt($1 > 0 ? $1 : 0)}')
        awk -v a="$a" 'BEGIN {exit !(a > 0)}' || continue
        "$STICK" "$S" "$i" "$a" "$f" 24 >"$D/stickfig_pc$i.dat" || return 1
        { ps out "stickfig_pc$i"; ps session "$SES"; ps dat "data/stickfig_pc$i.dat"
          pn pc "$i"; pn amp "$a"; pn freq "$f"; pn frames 24
        } | gp_set >"$D/stickfig_pc$i.par"
        (cd -- "$OUT" && gnuplot -c "$here/stickfig.gp" "data/stickfig_pc$i.par" gif) >"$D/stickfig_pc$i.log" 2>&1 &&
            [ -s "$OUT/stickfig_pc$i.gif" ] ||
            { echo "draw: stickfig_pc$i.gif failed:" >&2; sed 's/^/  /' "$D/stickfig_pc$i.log" >&2; fail=1; }
        drawn=$((drawn + 1))
    done
}

# --- Fig. 4 top: Omega_n and Sim_n ---------------------------------------
draw_similarity() {
    local n rows=() titles=() i=0 k
    n=($(q dump "$S" /similarity/n)) || return 1
    for k in "${n[@]}"; do
        case " 1 2 4 " in *" $k "*) rows+=("/similarity/omega:row$i"); titles+=("n = $k") ;; esac
        i=$((i + 1))
    done
    { header time 'Ω_{45} (recorded pose)' "${titles[@]}"
      q dump "$S" /similarity/time /similarity/reference "${rows[@]}"
    } >"$D/similarity_omega.dat" || return 1
    { header i n sim err; q dump "$S" /similarity/n /similarity/sim /similarity/err | awk '{print NR - 1, $0}'; } >"$D/similarity_sim.dat" || return 1
    { ps omega data/similarity_omega.dat; ps sim data/similarity_sim.dat
      pn ncol $((2 + ${#rows[@]})); pn nb "${#n[@]}"
    } | plot similarity.gp similarity
}

# --- Fig. 4 bottom: DOF ranking -------------------------------------------
draw_dofrank() {
    local runs r m rows titles j k sub=() sv=()
    runs=$(q ls "$S" /dofrank) || return 1
    # subsets (head and hips, without the head, ...): one Sim each
    for r in $runs; do
        [ "$(q attr "$S" "/dofrank/$r" kind 2>/dev/null)" = subset ] || continue
        sub+=("$r"); sv+=("$(q dump "$S" "/dofrank/$r/sim" | head -n 1)")
    done
    { header run sim
      for ((k = 0; k < ${#sub[@]}; k++)); do printf '"%s" %s\n' "$(esc "${sub[k]}")" "${sv[k]}"; done
    } >"$D/dofrank_subsets.dat"
    for r in $runs; do
        [ "$(q attr "$S" "/dofrank/$r" kind 2>/dev/null)" = top ] || continue
        m=($(q dump "$S" "/dofrank/$r/m")) || return 1
        rows=() titles=() j=0
        for k in "${m[@]}"; do   # m = 1, 2, 4 and the largest
            if [ "$k" = 1 ] || [ "$k" = 2 ] || [ "$k" = 4 ] || [ "$k" = "${m[-1]}" ]; then
                rows+=("/dofrank/$r/omega:row$j"); titles+=("m = $k")
            fi
            j=$((j + 1))
        done
        for k in "${sub[@]}"; do rows+=("/dofrank/$k/omega:row0"); titles+=("$(esc "$k")"); done
        { header time 'Ω_{45} (recorded pose)' "${titles[@]}"
          q dump "$S" /dofrank/time /dofrank/reference "${rows[@]}"
        } >"$D/dofrank_${r}_omega.dat" || return 1
        # m, Sim and the DOF flight m adds ("-" when unknown)
        q strings "$S" "/dofrank/$r/dofs" 2>/dev/null | tr -c '[:alnum:]._\n' '_' >"$D/dofrank_${r}_dofs.txt"
        { header m sim DOF
          q dump "$S" "/dofrank/$r/m" "/dofrank/$r/sim" |
              awk 'FILENAME == ARGV[1] { d[FNR] = $1; next } { print $1, $2, ($1 in d ? d[$1] : "-") }' "$D/dofrank_${r}_dofs.txt" -
        } >"$D/dofrank_${r}_sim.dat" || return 1
        { ps omega "data/dofrank_${r}_omega.dat"; ps sim "data/dofrank_${r}_sim.dat"
          ps run "$(esc "$r")"; pn pc "$(num "/dofrank/$r" component NaN)"
          pn nsub "${#sub[@]}"; pn ncol $((2 + ${#rows[@]})); pn mmax "${m[-1]}"; pa SN 1; pa SV 1
          for ((k = 0; k < ${#sub[@]}; k++)); do ps "SN[$((k + 1))]" "$(esc "${sub[k]}")"; pn "SV[$((k + 1))]" "${sv[k]}"; done
        } | plot dofrank.gp "dofrank_$r"
    done
}

# --- /sim: validation against the measured yaw rate; Fig. 5 trajectories -
draw_sim() {
    local runs r list=() titles=() ok=0 k
    runs=$(q ls "$S" /sim) || return 1
    for r in $runs; do
        has "/sim/$r/yaw_rate" || continue
        if has "/sim/$r/yaw_rate_measured"; then
            { header time measured simulated
              q dump "$S" "/sim/$r/time" "/sim/$r/yaw_rate_measured" "/sim/$r/yaw_rate"
            } >"$D/validation_$r.dat" || return 1
            { ps dat "data/validation_$r.dat"; ps run "$(esc "$r")"
              pn rms "$(num "/sim/$r" yaw_rate_rms NaN)"; pn rms_meas "$(num "/sim/$r" yaw_rate_rms_measured NaN)"
            } | plot validation.gp "validation_$r"
            ok=1
        fi
        if has "/sim/$r/horizontal_position"; then
            q dump "$S" "/sim/$r/horizontal_position" >"$D/trajectory_$r.dat" || return 1
        elif has "/sim/$r/position"; then
            q dump "$S" "/sim/$r/position:col0" "/sim/$r/position:col1" >"$D/trajectory_$r.dat" || return 1
        else continue; fi
        tail -n 1 -- "$D/trajectory_$r.dat" >"$D/trajectory_${r}_end.dat"
        list+=("$r"); titles+=("$(esc "$r")")
    done
    [ $ok = 1 ] || skip "validation" "no /sim run compares with the measured yaw rate (sim runs with validate: true)"
    if [ ${#list[@]} -gt 0 ]; then
        { pn n "${#list[@]}"
          for ((k = 0; k < ${#list[@]}; k++)); do
              ps "FILES[$((k + 1))]" "data/trajectory_${list[k]}.dat"
              ps "ENDS[$((k + 1))]" "data/trajectory_${list[k]}_end.dat"
              ps "TITLES[$((k + 1))]" "${titles[k]}"
          done
        } | plot trajectory.gp trajectory
    else skip trajectory "no /sim run has a position"; fi
}

# --- /freqresp: Bode plots with margins, step responses --------------------
# The first value of a dataset (the first amplitude's margin), or NaN.
first() { local v=; read -r v < <(q dump "$S" "$1" 2>/dev/null); [ -n "$v" ] && printf '%s\n' "$v" || echo NaN; }
# firsts DSET...: the first value of each dataset on one line (NaN for one
# that is absent); one bfq call when all exist with the same length.
firsts() {
    local l= v=() d out=()
    if read -r l < <(q dump "$S" "$@" 2>/dev/null) && read -r -a v <<<"$l" && [ ${#v[@]} = $# ]; then
        printf '%s\n' "${v[*]}"; return
    fi
    for d in "$@"; do out+=("$(first "$d")"); done
    printf '%s\n' "${out[*]}"
}
# kids GROUP: the names under GROUP, space-separated with a space at each
# end (" omega gain_db "), for `case` tests; empty when absent.
kids() { local l=(); mapfile -t l < <(q ls "$S" "$1" 2>/dev/null); printf ' %s ' "${l[*]}"; }
# with LISTING NAME...: every NAME is in the kids LISTING.
with() { local l=$1 n; shift; for n in "$@"; do case $l in *" $n "*) ;; *) return 1 ;; esac; done; }
# Output name and unit of a plant (schema/freqresp.yaml: tf plants and
# angular outputs are rad/s, velocity outputs m/s).
# $3: the plant has a step response (its units are asked for only then).
plant_output() {
    local o u= g=${2:-/freqresp}
    o=$(q attr "$S" "$g/$1" output 2>/dev/null) || o=
    o=${o//[^[:alnum:]_]/_}
    if [ -n "${3:-}" ] && u=$(q attr "$S" "$g/$1/step/response" units 2>/dev/null); then
        u=${u//[^[:alnum:]\/^_]/_}
    else
        case $o in fall_rate|*velocity|horizontal_speed) u=m/s ;; *) u=rad/s ;; esac
    fi
    printf '%s %s\n' "${o:-y}" "${u:-rad/s}"
}
# Legend and marker parameters of plant i (gp_set lines): awk formats the
# margins of the first amplitude; the text reaches gnuplot through gp_set.
# The markers sit on the values of the stage: arg L = -180 deg at w_pc,
# -180 + PM at w_gc, |k_p G| = 1 / GM at w_pc, the crossovers and margins
# as lib/margin.c found them (cubic through four grid points in log w).
# The phase curve is read off here only to choose the branch (a multiple
# of 360 deg) a phase marker sits on: linearly in log w, as gnuplot draws
# the curve between grid points on the log axis, so the marker lands on
# the branch the figure shows.  Cubic or linear give the same branch
# unless the phase turns by 180 deg between two grid points; no figure
# value comes from this interpolation.
bode_params() {
    NAME=$1 NOTE=$2 AMPS=$3 awk -v i="$4" -v na="$5" '
        function isnum(x) { return x ~ /^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$/ }
        function g(x) { return isnum(x) ? x : "NaN" }
        function f9(x) { return x == "NaN" ? x : sprintf("%.9g", x) }
        function rnd(x) { return x < 0 ? -int(-x + 0.5) : int(x + 0.5) }
        function at(w, c,   k, u) { if (!isnum(w) || !(w > 0)) return "NaN"
            for (k = 2; k <= n; k++) if ((x[k-1] - w) * (x[k] - w) <= 0) {
                u = (log(w) - log(x[k-1])) / (log(x[k]) - log(x[k-1]))
                return y[c, k-1] + u * (y[c, k] - y[c, k-1]) }
            return "NaN" }
        NR == FNR { if (FNR > 1) { n++; x[n] = $1; y[2, n] = $2; y[4, n] = $4 }; next }
        { wgc = $1; pm = $2; wpc = $3; gm = $4; kp = $5; tau = $6; g0 = -20 * log(kp) / log(10)
          gmt = isnum(gm) ? sprintf("GM %.1f dB at %.3g rad/s", gm, wpc) : \
                gm ~ /inf/ ? "GM ∞ (phase above -180° on the grid)" : "GM undefined"
          pmt = isnum(pm) ? sprintf("PM %.0f° at %.3g rad/s", pm, wgc) : \
                pm ~ /inf/ ? "PM ∞ (|L| < 1 on the grid)" : "PM undefined (|L| > 1 on the grid)"
          lt = (kp != 1 ? sprintf(", k_p = %.3g", kp) : "") (tau > 0 ? sprintf(", delay %.3g s", tau) : "")
          at_ = na == 0 ? "multisine" : sprintf("A = %s rad", $7)
          uns = (isnum(gm) && gm < 0) || (isnum(pm) && pm < 0) ? " — closed loop unstable" : ""
          printf "s\tLEG[%d]\t%s (%s%s%s): %s, %s%s\n", i, ENVIRON["NAME"], at_, lt, ENVIRON["NOTE"], gmt, pmt, uns
          printf "n\tNA[%d]\t%d\nn\tG0[%d]\t%.9g\nn\tTAU[%d]\t%.9g\n", i, na == 0 ? 1 : na, i, g0, i, tau
          ppc = at(wpc, 4); pgc = at(wgc, 4)
          if (ppc != "NaN") ppc = -180 + 360 * rnd((ppc + 180) / 360)
          if (pgc != "NaN" && isnum(pm)) pgc = -180 + pm + 360 * rnd((pgc + 180 - pm) / 360)
          printf "n\tWGC[%d]\t%s\nn\tPGC[%d]\t%s\nn\tPM[%d]\t%s\n", i, g(wgc), i, isnum(pm) ? f9(pgc) : "NaN", i, g(pm)
          printf "n\tWPC[%d]\t%s\nn\tGPC[%d]\t%s\nn\tPPC[%d]\t%s\nn\tGM[%d]\t%s\n", i, g(wpc), i, isnum(gm) ? f9(g0 - gm) : "NaN", i, f9(ppc), i, g(gm)
          printf "s\tAMPS[%d]\t%s\n", i, na == 0 ? "multisine" : ENVIRON["AMPS"] }' "$6" -
}
# Every gain crossover of the first amplitude (w, PM) and the loop phase
# read off the curve at w (linear in log w, as drawn), which only picks
# the 360-deg branch of the open marker at -180 + PM (bode.gp).
bode_crossovers() {
    awk 'FNR == NR { if (FNR > 1) { n++; x[n] = $1; p[n] = $4 }; next }
         $1 == 0 { w = $2; v = "NaN"
             for (k = 2; k <= n; k++) if ((x[k-1] - w) * (x[k] - w) <= 0) {
                 u = (log(w) - log(x[k-1])) / (log(x[k]) - log(x[k-1])); v = p[k-1] + u * (p[k] - p[k-1]); break }
             print $2, $3, v }' "$1" -
}
# The plants in the paper's formulation (rigid, the default) and the
# linear test plants go on bode and step; skydiver plants flown with the
# limbs' own momentum (momentum: full; also those of sessions written
# before the attribute, which flew full) on the companion figures
# bode_full and step_full (model.md 4).
draw_freqresp() {
    local plants p m paper=() full=() sky=0 v=
    plants=$(q ls "$S" /freqresp) || return 1
    for p in $plants; do
        m=$(q attr "$S" "/freqresp/$p" momentum 2>/dev/null) ||
            { [ "$(q attr "$S" "/freqresp/$p" plant 2>/dev/null)" = skydiver ] && m=full; }
        if [ "$m" = full ]; then full+=("$p"); else paper+=("$p"); [ "$m" = rigid ] && sky=1; fi
    done
    [ $sky = 1 ] && v="the paper's formulation: one body whose inertia changes with the pose (rigid, model.md 4)"
    draw_bode_set "" "$v" "${paper[@]}" || return 1
    if [ ${#full[@]} -gt 0 ]; then
        draw_bode_set _full "full formulation: the limbs' own momentum, the pelvis counter-rotates (model.md 4)" "${full[@]}" || return 1
    fi
    draw_neutral $plants
}
# draw_bode_set SUFFIX VARIANT PLANT...: bodeSUFFIX and stepSUFFIX of the
# plants, VARIANT (text) added to the titles.
draw_bode_set() {
    local sfx=$1 variant=$2; shift 2
    # FR (caller's): the group of the plants, /freqresp or a cohort file's
    # /cohort/overlay; a plant's legend name is its `label` attribute when
    # it has one (the cohort's "session plant")
    local FR=${FR:-/freqresp} lab BODE=bode$sfx
    local p list=() steps=() np=0 ns=0 na a om gd ph cols hdr tau kp note o u amps=() outs=() units=() alist=()
    local k hs wgc pm wpc gm
    local P=$D/bode$sfx.lines SP=$D/step$sfx.lines
    : >"$P"; : >"$SP"
    for p in "$@"; do
        # what the plant holds: one listing of it (and of step/, multisine/)
        k=$(kids "$FR/$p") hs=
        with "$k" step && with "$(kids "$FR/$p/step")" time response && hs=1
        read -r o u <<<"$(plant_output "$p" "$FR" "$hs")"
        lab=$p; [ "$FR" = /freqresp ] || lab=$(q attr "$S" "$FR/$p" label 2>/dev/null) || lab=$p
        # the sine sweep (A x W), else the multisine tones (one curve)
        if with "$k" omega gain_db phase_deg; then
            om=$FR/$p/omega gd=$FR/$p/gain_db ph=$FR/$p/phase_deg
            mapfile -t amps < <(q dump "$S" "$FR/$p/amplitude")
            na=${#amps[@]}; [ "$na" -gt 0 ] || return 1
        elif with "$k" multisine && with "$(kids "$FR/$p/multisine")" omega gain_db; then
            om=$FR/$p/multisine/omega gd=$FR/$p/multisine/gain_db ph=$FR/$p/multisine/phase_deg na=0
        else continue; fi
        read -r kp tau < <(firsts "$FR/$p/margins/kp" "$FR/$p/margins/delay")
        note=; [ "$(q attr "$S" "$FR/$p" trim_settled 2>/dev/null)" = 0 ] && note="; trim not settled"
        case $tau in NaN|nan|-nan) tau=0 ;; esac
        case $kp in NaN|nan|-nan|0) kp=1 ;; esac
        # columns: omega, then per amplitude gain (dB), phase of G (deg),
        # phase of the loop kp G e^{-j w delay} (deg)
        cols=() hdr=(omega)
        if [ "$na" = 0 ]; then
            cols=("$gd" "$ph"); hdr+=("multisine tones" phase loop_phase); amps=("tones")
        else
            for ((a = 0; a < na; a++)); do
                cols+=("$gd:row$a" "$ph:row$a"); hdr+=("A = ${amps[a]} rad" phase loop_phase)
            done
        fi
        { header "${hdr[@]}"
          q dump "$S" "$om" "${cols[@]}" |
              awk -v tau="$tau" '{ printf "%s", $1; for (c = 2; c < NF; c += 2) printf " %s %s %.9g", $c, $(c+1), $(c+1) - $1 * tau * 45 / atan2(1, 1); print "" }'
        } >"$D/${BODE}_$p.dat" || return 1
        q dump "$S" "$FR/$p/margins/gain_crossovers" 2>/dev/null | bode_crossovers "$D/${BODE}_$p.dat" >"$D/${BODE}_${p}_gc.dat"
        np=$((np + 1)); list+=("$p"); outs+=("$o"); units+=("$u"); alist+=("${amps[*]}")
        read -r wgc pm wpc gm < <(firsts "$FR/$p/margins/w_gain_crossover" "$FR/$p/margins/phase_margin_deg" \
                                         "$FR/$p/margins/w_phase_crossover" "$FR/$p/margins/gain_margin_db")
        printf '%s %s %s %s %s %s %s\n' "$wgc" "$pm" "$wpc" "$gm" "$kp" "$tau" \
               "$([ "$na" = 0 ] && echo tones || echo "${amps[0]}")" |
            bode_params "$(esc "$lab")" "$note" "${amps[*]}" "$np" "$na" "$D/${BODE}_$p.dat" >>"$P" || return 1
        ps "FILES[$np]" "data/${BODE}_$p.dat" >>"$P"; ps "GCF[$np]" "data/${BODE}_${p}_gc.dat" >>"$P"
        if [ -n "$hs" ]; then
            { header time response; q dump "$S" "$FR/$p/step/time" "$FR/$p/step/response"; } >"$D/step_$p.dat" || return 1
            ns=$((ns + 1)); steps+=("$p")
            firsts "$FR/$p/step/amplitude" "$FR/$p/step/rise_time" "$FR/$p/step/settling_time" \
                 "$FR/$p/step/overshoot" "$FR/$p/step/undershoot" "$FR/$p/step/final_value" "$FR/$p/step/ramp" |
            NAME=$(esc "$p") NOTE=$note UNIT=$u awk -v i=$ns '
                function isnum(x) { return x ~ /^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$/ }
                { s = sprintf("%s (step %.3g rad", ENVIRON["NAME"], $1) ($7 > 0 ? sprintf(", %.2g s ramp", $7) : "") ENVIRON["NOTE"] "): "
                  s = s (isnum($2) ? sprintf("rise %.2f s", $2) : "no 10-90 % rise")
                  s = s ", " (isnum($3) ? sprintf("settled (2 %%) %.2f s", $3) : "not settled")
                  s = s sprintf(", overshoot %.0f %%", 100 * $4)
                  if ($5 > 0.005) s = s sprintf(", undershoot %.0f %%", 100 * $5)
                  s = s sprintf(", final %.3g %s", $6, ENVIRON["UNIT"])
                  printf "s\tSLEG[%d]\t%s\nn\tSFIN[%d]\t%s\n", i, s, i, isnum($6) ? $6 : "NaN" }' >>"$SP" || return 1
            ps "SFILES[$ns]" "data/step_$p.dat" >>"$SP"
        fi
    done
    # one axis label for the figure: the outputs and units the plants share
    local ulab olab alab
    ulab=$(printf '%s\n' "${units[@]}" | sort -u | paste -s -d/ -)
    olab=$(printf '%s\n' "${outs[@]}" | sort -u | paste -s -d, - | sed 's/^yaw_rate$/yaw rate Ω/; s/^y$/output y/; s/_/ /g')
    # the amplitudes, named when every plant has the same
    if [ $np -gt 0 ] && [ "$(printf '%s\n' "${alist[@]}" | sort -u | wc -l)" = 1 ] && [ "${alist[0]}" != tones ]; then
        alab=$(awk -v a="${alist[0]}" 'BEGIN { n = split(a, v, " "); s = "solid: A = " v[1] " rad (margins)"
              if (n > 1) { s = s "; dashed: A = " v[2]; for (k = 3; k <= n; k++) s = s ", " v[k]; s = s " rad" }; print s }')
    else alab='solid: the first amplitude (margins); dashed: the other amplitudes'; fi
    if [ $np -gt 0 ]; then
        { pn n "$np"; ps unit "$ulab"; ps output "$olab"; ps ALAB "$alab"; ps variant "$variant"; cat -- "$P"; } | plot bode.gp "bode$sfx"
    else skip "bode$sfx" "no $FR plant has omega, gain_db and phase_deg (or multisine tones)"; fi
    if [ "$FR" != /freqresp ]; then :   # a cohort overlay: no step responses
    elif [ $ns -gt 0 ]; then
        { pn n "$ns"; ps unit "$ulab"; ps output "$olab"; ps variant "$variant"; cat -- "$SP"; } | plot step.gp "step$sfx"
    else skip "step$sfx" "no /freqresp plant has a step response (step/time, step/response)"; fi
    rm -f -- "$P" "$SP"
}

# --- Fig. 8: a plant's neutral pose against the recorded one ---------------
# For each plant whose stored neutral pose differs from /pca/neutral_pose
# (by more than 0.01 deg on some DOF): both as stick figures, and the DOFs
# that differ.
draw_neutral() {
    local p changes
    has /pca/neutral_pose || return 0
    for p in "$@"; do
        has "/freqresp/$p/neutral_pose" && has "/freqresp/$p/dof_names" || continue
        changes=$(paste -d' ' <(q strings "$S" "/freqresp/$p/dof_names" | tr -c '[:alnum:]._\n' '_') \
                      <(q dump "$S" "/freqresp/$p/neutral_pose") <(q dump "$S" /pca/neutral_pose) |
                  awk '{ d = ($2 - $3) * 45 / atan2(1, 1); if (d > 0.01 || d < -0.01) s = s sprintf("%s%s %+.1f°", n++ ? ", " : "", $1, d) }
                       END { print s }') || return 1
        [ -n "$changes" ] || continue
        printf '%s\n' "$changes" >"$D/neutral_$p.txt"
        "$STICK" --pose "$S" /pca/neutral_pose "/freqresp/$p/neutral_pose" >"$D/neutral_$p.dat" || return 1
        { ps dat "data/neutral_$p.dat"; ps plant "$(esc "$p")"; ps changes "$(esc "changed: $changes")"; } |
            plot neutral.gp "neutral_$p"
    done
}

# --- /track: Figs 13-14 --------------------------------------------------
# A metric of a case: /track/<case>/metrics/NAME, else the attribute, else NaN.
tmetric() { local v; v=$(q dump "$S" "/track/$1/metrics/$2" 2>/dev/null | head -n 1) && [ -n "$v" ] && printf '%s\n' "$v" || num "/track/$1" "$2" NaN; }
# The k-th value (1-based) of a channel setting of case $1, or NaN.
chval() { q dump "$S" "/track/$1/$2" 2>/dev/null | sed -n "$3p" | grep . || echo NaN; }
draw_track() {
    local cases c k f nc names=() cols=()
    cases=$(q ls "$S" /track) || return 1
    for c in $cases; do
        has "/track/$c/time" && has "/track/$c/reference" && has "/track/$c/yaw_rate" || continue
        names=() cols=()
        if has "/track/$c/alpha" && has "/track/$c/channel_names"; then
            mapfile -t names < <(q strings "$S" "/track/$c/channel_names") || return 1
            for ((k = 0; k < ${#names[@]}; k++)); do cols+=("/track/$c/alpha:row$k"); done
        fi
        nc=${#names[@]}
        { header time reference yaw_rate error "${names[@]}"
          q dump "$S" "/track/$c/time" "/track/$c/reference" "/track/$c/yaw_rate" "${cols[@]}" |
              awk '{ printf "%s %s %s %.9g", $1, $2, $3, $2 - $3; for (k = 4; k <= NF; k++) printf " %s", $k; print "" }'
        } >"$D/track_$c.dat" || return 1
        # the channels' settings (Eq. 13, 15, 16) and saturation, the metrics
        { ps dat "data/track_$c.dat"; ps case_ "$(esc "$c")"; pn nc "$nc"; pa CH 1; pa LIM 1
          for ((k = 0; k < nc; k++)); do
              printf '%s\n' "$(for f in kp kf kd angle_limit rate_limit; do chval "$c" "channel/$f" $((k + 1)); done)" \
                            "$(chval "$c" metrics/channel_saturation_fraction $((k + 1)))" | tr '\n' ' ' |
              NAME=$(esc "${names[k]}") awk -v k=$((k + 1)) '
                  function isnum(x) { return x ~ /^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$/ }
                  { g = ""
                    if (isnum($1) && $1 != 0) g = g sprintf(", k_p %.3g", $1)
                    if (isnum($2) && $2 != 0) g = g sprintf(", k_f %.3g", $2)
                    if (g != "") g = g " rad/(rad/s)"
                    if (isnum($3) && $3 != 0) g = g sprintf(", k_d %.3g rad/(rad/s^2)", $3)
                    s = ENVIRON["NAME"] ": " (g == "" ? "no gains" : substr(g, 3))
                    s = s (isnum($4) ? sprintf(", |α| ≤ %.3g rad", $4) : "") (isnum($5) ? sprintf(", |dα/dt| ≤ %.3g rad/s", $5) : "")
                    if (isnum($6)) s = s sprintf(", limited %.1f %% of updates", 100 * $6)
                    printf "s\tCH[%d]\t%s\nn\tLIM[%d]\t%s\n", k, s, k, isnum($4) ? $4 : "NaN" }'
          done
          printf '%s %s %s %s %s %s %s %s\n' "$(tmetric "$c" rms_error)" "$(tmetric "$c" delay)" "$(tmetric "$c" delay_correlation)" \
               "$(tmetric "$c" saturation_fraction)" "$(tmetric "$c" max_tilt)" "$(tmetric "$c" horizontal_drift)" \
               "$(num "/track/$c" metrics_start NaN)" "$(num "/track/$c" delay_setting NaN)" |
          NOTE=$(q attr "$S" "/track/$c" metrics_note 2>/dev/null) PLANT=$(q attr "$S" "/track/$c" plant 2>/dev/null || echo '?') awk '
              function isnum(x) { return x ~ /^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$/ }
              { note = ENVIRON["NOTE"]
                m = isnum($1) ? sprintf("RMS error %.3f rad/s", $1) : ""
                m = m (isnum($2) ? sprintf(", delay %.3f s (correlation %.3f)", $2, $3) : note != "" ? ", delay: " note : ", no delay estimate")
                if (isnum($4)) m = m sprintf(", a limit active in %.1f %% of updates", 100 * $4)
                m2 = "plant " ENVIRON["PLANT"]
                if (isnum($8) && $8 > 0) m2 = m2 sprintf(", sensing delay %.3g s", $8)
                if (isnum($5)) m2 = m2 sprintf(", max tilt %.1f°", $5 * 45 / atan2(1, 1))
                if (isnum($6)) m2 = m2 sprintf(", horizontal drift %.1f m", $6)
                if (isnum($7) && $7 > 0) m2 = m2 sprintf("; metrics from t = %g s (shaded: before)", $7)
                printf "n\tmstart\t%s\ns\tmetrics\t%s\ns\tmetrics2\t%s\n", isnum($7) ? $7 : 0, m, m2 }'
        } | plot track.gp "track_$c"
    done
}

# --- /fit: measured vs replayed, before and after the calibration ---------
draw_fit() {
    local k m cols=() miss= c n b a pp
    for k in yaw_rate roll_rate pitch_rate horizontal_velocity_x horizontal_velocity_y vertical_velocity; do
        for m in measured before after; do
            # a channel the recording lacks: a NaN column (kept in place)
            if has "/fit/series/${k}_$m"; then cols+=("/fit/series/${k}_$m"); miss="${miss}0"
            else cols+=(/fit/series/time); miss="${miss}1"; fi
        done
    done
    { header time held_out yaw_meas yaw_before yaw_after roll_meas roll_before roll_after \
          pitch_meas pitch_before pitch_after vx_meas vx_before vx_after vy_meas vy_before vy_after \
          vz_meas vz_before vz_after
      q dump "$S" /fit/series/time /fit/series/held_out /fit/series/window "${cols[@]}" |
          awk -v miss="$miss" '{ if (NR > 1 && $3 != w) print ""; w = $3
                                 s = $1 " " $2
                                 for (i = 1; i <= length(miss); i++) s = s " " (substr(miss, i, 1) == "1" ? "NaN" : $(i + 3))
                                 print s }'
    } >"$D/fit.dat" || return 1
    { ps dat data/fit.dat; pa NOTE 5
      if has /fit/series/vertical_velocity_measured; then pn velocities 1; else pn velocities 0; fi
      n=1
      for c in yaw_rate roll_rate pitch_rate horizontal_velocity vertical_velocity; do
          if has "/fit/rms/$c"; then
              # held-out row (2): before, after; the paper's figure
              b=$(q dump "$S" "/fit/rms/$c" | awk 'NR == 2 { print $1 }')
              a=$(q dump "$S" "/fit/rms/$c" | awk 'NR == 2 { print $2 }')
              pp=$(q attr "$S" "/fit/rms/$c" paper 2>/dev/null || echo nan)
              ps "NOTE[$n]" "$(awk -v b="$b" -v a="$a" -v p="$pp" -v u="$(q attr "$S" "/fit/rms/$c" units)" \
                  'BEGIN { printf "held-out %.3f → %.3f %s (paper %s)", b, a, u, (p == p + 0 ? sprintf("%.2f", p) : "-") }')"
          else ps "NOTE[$n]" "not in this recording"; fi
          n=$((n + 1))
      done
    } | plot fit.gp fit
}

# --- a cohort file (cohort.h5 of the cohort stage) -------------------------
# bode_overlay: the Fig. 6 overlay of plants of several sessions; reference:
# the |cosine| of each session's PCs with the reference's best match;
# progress: key numbers against session date, one line per skydiver with
# two or more dated sessions.
draw_cohort() {
    local names=() sky=() k i n c ncomp ref
    FR=/cohort/overlay draw_bode_set _overlay "" $(q ls "$S" /cohort/overlay) || return 1
    mapfile -t names < <(q strings "$S" /cohort/sessions) || return 1
    mapfile -t sky < <(q strings "$S" /cohort/skydiver) || return 1
    n=${#names[@]}
    ncomp=$(num /cohort components 0)
    ref=$(q attr "$S" /cohort reference 2>/dev/null) || ref=?
    if [ "$n" -gt 0 ] && [ "${ncomp%.*}" -gt 0 ]; then
        { header session $(seq -f 'PC%g' 1 "${ncomp%.*}"); q dump "$S" /cohort/pc_cosine | awk '{print NR, $0}'; } >"$D/reference.dat" || return 1
        { pn n "$n"; pn ncomp "${ncomp%.*}"; ps dat data/reference.dat; ps ref "$(esc "$ref")"; pa NAMES "$n"
          for ((k = 0; k < n; k++)); do ps "NAMES[$((k + 1))]" "$(esc "${names[k]}")"; done
        } | plot reference.gp reference
    else skip reference "no sessions with components"; fi
    # key numbers by date: columns of /cohort/key_numbers by name
    local cols=() kn
    mapfile -t kn < <(q strings "$S" /cohort/key_names) || return 1
    for c in sim_1 gain_margin phase_margin track_rms_error validation_rms; do
        for ((k = 0; k < ${#kn[@]}; k++)); do [ "${kn[k]}" = "$c" ] && cols+=("/cohort/key_numbers:col$k"); done
    done
    [ ${#cols[@]} = 5 ] || { skip progress "/cohort/key_names lacks a key number"; return 0; }
    q dump "$S" /cohort/date_days "${cols[@]}" >"$D/progress_all.dat" || return 1
    # skydivers (by first appearance) with at least two dated sessions
    local ns=0 u seen=() lines
    : >"$D/progress.lines"
    for ((i = 0; i < n; i++)); do
        u=${sky[i]}
        for k in "${seen[@]}"; do [ "$k" = "$u" ] && continue 2; done
        seen+=("$u")
        lines=$(for ((k = 0; k < n; k++)); do [ "${sky[k]}" = "$u" ] && echo $((k + 1)); done)
        { header date sim_1 gain_margin phase_margin track_rms_error validation_rms
          awk 'NR == FNR { want[$1] = 1; next } (FNR in want) && $1 ~ /^[-+]?[0-9]/ { print }' - "$D/progress_all.dat" <<<"$lines" | sort -g
        } >"$D/progress_$((ns + 1)).dat"
        [ "$(wc -l <"$D/progress_$((ns + 1)).dat")" -ge 3 ] || continue
        ns=$((ns + 1)); printf 's\tFILES[%d]\tdata/progress_%d.dat\ns\tTITLES[%d]\t%s\n' $ns $ns $ns "$(esc "$u")" >>"$D/progress.lines"
    done
    if [ $ns -gt 0 ]; then
        # OK[k]: column k has a value in some file (a panel without any
        # says so instead of failing)
        { pn n "$ns"; cat -- "$D/progress.lines"; pa OK 6
          for k in 2 3 4 5; do
              awk -v k=$k 'FNR > 1 && $k ~ /^[-+]?[0-9]/ { f = 1 } END { printf "n\tOK[%d]\t%d\n", k, f ? 1 : 0 }' "$D"/progress_[0-9]*.dat
          done
        } | plot progress.gp progress
    else skip progress "no skydiver has two sessions with a date (cohort.sessions.<name>.date, or a recording with a UTC start)"; fi
    rm -f -- "$D/progress.lines"
}

groups=" $(q ls "$S" / | tr '\n' ' ') "
case $groups in
    *" cohort "*)
        draw_cohort || { echo "draw: the cohort figures failed (data export)" >&2; fail=1; }
        echo "draw: $drawn figures in $OUT/"
        [ $fail = 0 ]; exit ;;
esac
# The groups with figures, in pipeline order, from the stage registry
# (lib/stages.h, printed by `bfq stages`): a session stage's FIGURES field
# names the group and its draw_<group> function above.
reg=$("$BFQ" stages) || die "bfq stages failed: the stage registry is unreadable"
figs=()
while IFS=$'\t' read -r _ _ kind _ _ _ g; do
    [ "$kind" = session ] && [ "$g" != - ] || continue
    case $g in ''|*[!a-z0-9_]*) die "bfq stages: a figure group that is not a plain word: '$g'" ;; esac
    declare -F "draw_$g" >/dev/null || die "the stage registry names figures of /$g, but draw.sh has no draw_$g"
    figs+=("$g")
done <<<"$reg"
for g in "${figs[@]}"; do
    case $groups in
        *" $g "*) "draw_$g" || { echo "draw: the $g figures failed (data export)" >&2; fail=1; } ;;
        *) skip "the /$g figures" "the session has no /$g group" ;;
    esac
done
echo "draw: $drawn figures in $OUT/"
[ $fail = 0 ]
