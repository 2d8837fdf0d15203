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
#   track_<case>        /track       Figs 13, 14 tracking
#   stickfig_pc<i>.gif  /pca         animated stick figure of PC1..3 (Eq. 4)
# A figure whose data are absent is skipped with one line on stderr.
# Needs gnuplot (gnuplot-nox: pngcairo, pdfcairo, gif) and bfq, stickfig
# from $BF_BIN (default: the build/bin next to this directory, else PATH).
set -u -o pipefail
here=$(cd "$(dirname "$0")" && pwd)
die() { echo "draw: $*" >&2; exit 1; }
[ $# = 2 ] || { echo "usage: plots/draw.sh SESSION.h5 OUTDIR" >&2; exit 64; }
S=$1 OUT=$2
BIN=${BF_BIN:-$here/../build/bin}
tool() { if [ -x "$BIN/$1" ]; then echo "$BIN/$1"; else command -v "$1" || die "$1 not found (run 'make', or set BF_BIN)"; fi; }
BFQ=$(tool bfq); STICK=$(tool stickfig)
command -v gnuplot >/dev/null || die "gnuplot is missing: install gnuplot-nox (Debian) or gnuplot"
terms=$(gnuplot -e 'set term' 2>&1)
for t in pngcairo pdfcairo gif; do
    grep -qw "$t" <<<"$terms" || die "gnuplot lacks the '$t' terminal (install gnuplot-nox with cairo)"
done
[ -r "$S" ] || die "$S: cannot read the session"
"$BFQ" ls "$S" / >/dev/null || die "$S: not a readable session"
D=$OUT/data
mkdir -p "$D" || die "cannot create $D"
export GNUPLOT_LIB=$here
fail=0 drawn=0

q() { "$BFQ" "$@"; }
has() { "$BFQ" has "$S" "$1" 2>/dev/null; }
skip() { echo "draw: skipping $1: $2" >&2; }
# Escape text for gnuplot's enhanced mode (names with _ ^ { } @ &).
esc() { printf '%s' "$1" | sed 's/[_^{}@&~]/\\&/g'; }
SES=$(esc "$(basename "$S" .h5)")
[ "$SES" = session ] && SES=$(esc "$(basename "$(cd "$(dirname "$S")" && pwd)")")
# A scalar attribute or one-element dataset, or $3 (default) when absent.
num() { q attr "$S" "$1" "$2" 2>/dev/null || q dump "$S" "$1/$2" 2>/dev/null || echo "$3"; }
# header TITLE... : the quoted title line of a .dat file.
header() { local s=; for t in "$@"; do s="$s\"${t//\\/\\\\}\" "; done; echo "${s% }"; }

# plot SCRIPT NAME ASSIGNMENTS: PNG and PDF of one figure.
plot() {
    local gp=$1 name=$2 vars=$3 f
    for f in png pdf; do
        if ! gnuplot -e "out='$OUT/$name'; fmt='$f'; session='$SES'; $vars" "$here/$gp" \
            >"$D/$name.$f.log" 2>&1 || [ ! -s "$OUT/$name.$f" ]; then
            echo "draw: $name.$f failed ($gp):" >&2; sed 's/^/  /' "$D/$name.$f.log" >&2
            fail=1; return 0
        fi
        grep -i -E 'warning|error' "$D/$name.$f.log" | grep -v 'no valid points' | sed "s/^/draw: $name.$f: /" >&2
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
    plot pca.gp pca "eig='$D/pca_eig.dat'; ctl='$D/pca_ctl.dat'; yawf=$(num /pca yaw_rate_frequency NaN)"
    # animated stick figures of the first three components (Eq. 4), one
    # period at the component's dominant frequency, amplitude 2 sigma
    local i f a
    for i in 1 2 3; do
        f=$(q dump "$S" /pca/dominant_frequency:row$((i - 1)) 2>/dev/null | awk '$1 == $1 + 0 && $1 > 0 && $1 < 5 {print; exit}')
        [ -n "$f" ] || f=0.25
        a=$(q dump "$S" /pca/eigenvalues:row$((i - 1)) | awk '{printf "%.4g", 2 * sqrt($1 > 0 ? $1 : 0)}')
        awk -v a="$a" 'BEGIN {exit !(a > 0)}' || continue
        "$STICK" "$S" "$i" "$a" "$f" 24 >"$D/stickfig_pc$i.dat" || return 1
        gnuplot -e "out='$OUT/stickfig_pc$i'; session='$SES'; dat='$D/stickfig_pc$i.dat'; pc=$i; amp=$a; freq=$f; frames=24" \
            "$here/stickfig.gp" >"$D/stickfig_pc$i.log" 2>&1 && [ -s "$OUT/stickfig_pc$i.gif" ] ||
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
    plot similarity.gp similarity "omega='$D/similarity_omega.dat'; sim='$D/similarity_sim.dat'"
}

# --- Fig. 4 bottom: DOF ranking -------------------------------------------
draw_dofrank() {
    local runs r kind m rows titles j k sub=()
    runs=$(q ls "$S" /dofrank) || return 1
    # subsets (head and hips, without the head, ...): one Sim each
    for r in $runs; do
        [ "$(q attr "$S" /dofrank/$r kind 2>/dev/null)" = subset ] && sub+=("$r")
    done
    { header run sim
      for r in "${sub[@]}"; do echo "$(esc "$r") $(q dump "$S" /dofrank/$r/sim)"; done
    } >"$D/dofrank_subsets.dat"
    for r in $runs; do
        [ "$(q attr "$S" /dofrank/$r kind 2>/dev/null)" = top ] || continue
        m=($(q dump "$S" /dofrank/$r/m)) || return 1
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
        { header m sim; q dump "$S" /dofrank/$r/m /dofrank/$r/sim; } >"$D/dofrank_${r}_sim.dat" || return 1
        plot dofrank.gp "dofrank_$r" "omega='$D/dofrank_${r}_omega.dat'; sim='$D/dofrank_${r}_sim.dat'; subsets='$D/dofrank_subsets.dat'; run='$(esc "$r")'; pc=$(num /dofrank/$r component NaN); nsub=${#sub[@]}"
    done
}

# --- /sim: validation against the measured yaw rate; Fig. 5 trajectories -
draw_sim() {
    local runs r list=() titles=() ok=0
    runs=$(q ls "$S" /sim) || return 1
    for r in $runs; do
        has /sim/$r/yaw_rate || continue
        if has /sim/$r/yaw_rate_measured; then
            { header time measured simulated
              q dump "$S" /sim/$r/time /sim/$r/yaw_rate_measured /sim/$r/yaw_rate
            } >"$D/validation_$r.dat" || return 1
            plot validation.gp "validation_$r" "dat='$D/validation_$r.dat'; run='$(esc "$r")'; rms=$(num /sim/$r yaw_rate_rms NaN); rms_meas=$(num /sim/$r yaw_rate_rms_measured NaN)"
            ok=1
        fi
        if has /sim/$r/horizontal_position; then
            q dump "$S" /sim/$r/horizontal_position >"$D/trajectory_$r.dat" || return 1
        elif has /sim/$r/position; then
            q dump "$S" /sim/$r/position:col0 /sim/$r/position:col1 >"$D/trajectory_$r.dat" || return 1
        else continue; fi
        list+=("$D/trajectory_$r.dat"); titles+=("$(esc "$r")")
    done
    [ $ok = 1 ] || skip "validation" "no /sim run compares with the measured yaw rate (sim runs with validate: true)"
    if [ ${#list[@]} -gt 0 ]; then
        plot trajectory.gp trajectory "files='${list[*]}'; titles='${titles[*]}'"
    else skip trajectory "no /sim run has a position"; fi
}

# --- /freqresp: Bode plots with margins, step responses --------------------
# Margins of a plant: a dataset /freqresp/<p>/margins/NAME or an attribute
# NAME of /freqresp/<p> (NaN when absent).
margin() { local v; v=$(q dump "$S" /freqresp/$1/margins/$2 2>/dev/null || q attr "$S" /freqresp/$1 "$2" 2>/dev/null) && echo "$v" | head -n 1 || echo NaN; }
draw_freqresp() {
    local plants p list=() titles=() steps=() stitles=() ph
    plants=$(q ls "$S" /freqresp) || return 1
    : >"$D/bode_margins.dat"
    for p in $plants; do
        if has /freqresp/$p/omega && has /freqresp/$p/gain_db; then
            if has /freqresp/$p/phase_deg; then ph=/freqresp/$p/phase_deg
            elif has /freqresp/$p/phase; then ph=/freqresp/$p/phase  # rad
            else continue; fi
            { header omega gain_db phase_deg
              q dump "$S" /freqresp/$p/omega /freqresp/$p/gain_db "$ph" |
                  awk -v rad=$([ "${ph##*/}" = phase ] && echo 1 || echo 0) '{print $1, $2, rad ? $3 * 45 / atan2(1, 1) : $3}'
            } >"$D/bode_$p.dat" || return 1
            list+=("$D/bode_$p.dat"); titles+=("$(esc "$p")")
            # the plant's phase at w_gc, gain and phase at w_pc (log-linear
            # interpolation of the sampled curve) place the margin arrows
            echo "$(margin $p w_gain_crossover) $(margin $p phase_margin_deg) $(margin $p w_phase_crossover) $(margin $p gain_margin_db) $(margin $p kp)" |
                awk -v f="$D/bode_$p.dat" '
                    function at(w, c,   i) { if (!(w > 0)) return "NaN"
                        for (i = 2; i <= n; i++) if ((x[i-1] - w) * (x[i] - w) <= 0) {
                            u = (log(w) - log(x[i-1])) / (log(x[i]) - log(x[i-1]))
                            return (c == 2 ? g[i-1] + u * (g[i] - g[i-1]) : p[i-1] + u * (p[i] - p[i-1])) }
                        return "NaN" }
                    BEGIN { getline < f; while ((getline l < f) > 0) { split(l, a); n++; x[n] = a[1]; g[n] = a[2]; p[n] = a[3] } }
                    { print $0, at($1, 3), at($3, 2), at($3, 3) }' >>"$D/bode_margins.dat"
        fi
        if has /freqresp/$p/step/time && has /freqresp/$p/step/yaw_rate; then
            { header time yaw_rate; q dump "$S" /freqresp/$p/step/time /freqresp/$p/step/yaw_rate; } >"$D/step_$p.dat" || return 1
            steps+=("$D/step_$p.dat"); stitles+=("$(esc "$p")")
        fi
    done
    if [ ${#list[@]} -gt 0 ]; then
        plot bode.gp bode "files='${list[*]}'; titles='${titles[*]}'; margins='$D/bode_margins.dat'"
    else skip bode "no /freqresp plant has omega, gain_db and phase_deg"; fi
    if [ ${#steps[@]} -gt 0 ]; then
        plot step.gp step "files='${steps[*]}'; titles='${stitles[*]}'"
    else skip step "no /freqresp plant has a step response (step/time, step/yaw_rate)"; fi
}

# --- /track: Figs 13-14 --------------------------------------------------
draw_track() {
    local cases c ch chs cols=() titles=()
    cases=$(q ls "$S" /track) || return 1
    for c in $cases; do
        has /track/$c/time && has /track/$c/reference && has /track/$c/yaw_rate || continue
        cols=() titles=()
        if has /track/$c/channels; then
            chs=$(q ls "$S" /track/$c/channels)
            for ch in $chs; do
                has /track/$c/channels/$ch/alpha || continue
                cols+=(/track/$c/channels/$ch/alpha); titles+=("$(esc "$ch")")
            done
        fi
        { header time reference yaw_rate "${titles[@]}"
          q dump "$S" /track/$c/time /track/$c/reference /track/$c/yaw_rate "${cols[@]}"
        } >"$D/track_$c.dat" || return 1
        plot track.gp "track_$c" "dat='$D/track_$c.dat'; case_='$(esc "$c")'; rms=$(num /track/$c rms_error NaN); delay=$(num /track/$c delay NaN)"
    done
}

groups=" $(q ls "$S" / | tr '\n' ' ') "
for g in pca similarity dofrank sim freqresp track; do
    case $groups in
        *" $g "*) "draw_$g" || { echo "draw: the $g figures failed (data export)" >&2; fail=1; } ;;
        *) skip "the /$g figures" "the session has no /$g group" ;;
    esac
done
echo "draw: $drawn figures in $OUT/"
[ $fail = 0 ]
