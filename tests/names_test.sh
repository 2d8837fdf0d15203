#!/bin/sh
# names: every name a config gives (session, sim run, dofrank run,
# freqresp plant, track case and channel) and every path reaches the
# shell, sed, awk and gnuplot only as data.  A generated family of hostile
# names (each of ' " $ \ ` ; | & < > and newline, spaces, "..", "/", empty,
# too long, and injection payloads that would create a marker file) is
# refused with exit 64 and the key's file:line:column, before anything
# runs; draw.sh leaves out hostile group names of a session made
# elsewhere, and draws into output folders and from session paths full of
# such characters; the cohort, its figures and HTML pages leave hostile
# run and plant names out and take hostile paths as data (escaped on the
# pages, checked in headless Chromium); pipeline.sh --slurm writes fixed
# job scripts and hands hostile paths to sbatch as single arguments; the
# figure layer is locale-proof (a German locale gives byte-identical data
# and parameter files).
. tests/lib.sh
BF_TESTS=${BF_TESTS:-build/tests}
export BF_BIN
# the marker an injected command would create (a relative name: in the
# current folder, the output folder or gnuplot's; looked for everywhere)
M=PWNED
ok_no_marker() { [ -z "$(find . "$T" -maxdepth 6 -name 'PWNED*' 2>/dev/null | head -n 1)" ]; }

# yq NAME: NAME as a double-quoted YAML scalar (\ " and newline escaped)
yq() { [ -n "$1" ] || { printf '""'; return; }; printf '%s' "$1" | awk 'BEGIN { RS = "\001"; ORS = "" } { gsub(/\\/, "\\\\"); gsub(/"/, "\\\""); gsub(/\n/, "\\n"); gsub(/\t/, "\\t"); print "\"" $0 "\"" }'; }

# the family: one name per hostile character (inside, and first), the
# injection payloads, and the shapes that would leave the output folder
nl='
'
i=0
for c in "'" '"' '$' '\' '`' ';' '|' '&' '<' '>' "$nl" ' ' '/' '*' '(' '{' '#' ':' '%'; do
    i=$((i + 1)); printf 'a%sb' "$c" >"$T/name.$i"
    i=$((i + 1)); printf '%sab' "$c" >"$T/name.$i"
done
for n in "x'; system('touch $M'); y='" "\$(touch $M)" "\`touch $M\`" "a;touch $M" "a|touch $M" "a&&touch $M" \
         "a\"; touch $M; \"" "x'.system('touch $M').'" ".." "." "../../escaped" "a/../b" "-j0" ".hidden" "_x" "+x" \
         "$(printf 'x%.0s' $(seq 1 65))" "é" "a${nl}b"; do
    i=$((i + 1)); printf '%s' "$n" >"$T/name.$i"
done
i=$((i + 1)); : >"$T/name.$i"     # empty
NN=$i

# a config placing the name at each key that names something
cfgs() {   # $1 = file with the name, $2 = output prefix
    q=$(yq "$(cat "$1")")
    printf 'name: %s\n' "$q" >"$2.session.yaml"
    printf 'sim:\n  runs:\n    %s: {recorded: true}\n' "$q" >"$2.sim.yaml"
    printf 'dofrank:\n  runs:\n    %s: {component: 1, top: 2}\n' "$q" >"$2.dofrank.yaml"
    printf 'freqresp:\n  plants:\n    %s: {pattern: {pc: 1}}\n' "$q" >"$2.freqresp.yaml"
    printf 'track:\n  cases:\n    %s:\n      plant: {tf: {num: [1], den: [1, 1]}}\n      channels:\n        u: {kp: 1}\n' "$q" >"$2.track.yaml"
    printf 'track:\n  cases:\n    c:\n      plant: {tf: {num: [1], den: [1, 1]}}\n      channels:\n        %s: {kp: 1}\n' "$q" >"$2.channel.yaml"
}
bad=0 total=0
for k in $(seq 1 $NN); do
    cfgs "$T/name.$k" "$T/c$k"
    for w in session:sim sim:sim dofrank:dofrank freqresp:freqresp track:track channel:track; do
        f=$T/c$k.${w%%:*}.yaml stage=${w#*:}
        total=$((total + 1))
        "$BF_BIN/$stage" --config "$f" --print-config >"$T/o.txt" 2>"$T/e.txt"; rc=$?
        if [ "$rc" != 64 ] || ! grep -q -F "$f:" "$T/e.txt" || ! grep -q -E ':[0-9]+:[0-9]+: ' "$T/e.txt"; then
            bad=$((bad + 1)); echo "name $k at $w: exit $rc" >>"$T/bad.txt"; cat "$T/e.txt" >>"$T/bad.txt"
        fi
    done
done
cp "$T/bad.txt" "$T_LOG" 2>/dev/null
t_true "$total hostile names at 6 keys: each refused with 64 and file:line:col ($bad not)" [ "$bad" = 0 ]
t_true "... no injected command ran" ok_no_marker

# bfq name: the pipeline's reading of the session name, the same rule
bad=0
for k in $(seq 1 $NN); do
    "$BF_BIN/bfq" name "$T/c$k.session.yaml" >/dev/null 2>"$T/e.txt"; rc=$?
    [ "$rc" = 64 ] && grep -q ':1:7: name: ' "$T/e.txt" || bad=$((bad + 1))
done
t_true "bfq name refuses all $NN with 64 at the key" [ "$bad" = 0 ]
t_ok "bfq name: an ordinary name" "$BF_BIN/bfq" name configs/demo/elite.yaml
t_grep "... is the config's" '^elite$' "$T_LOG"
printf 'sim: {}\n' >"$T/my-session_1.yaml"
t_ok "bfq name: no name key, the file's base name" "$BF_BIN/bfq" name "$T/my-session_1.yaml"
t_grep "... without .yaml" '^my-session_1$' "$T_LOG"
printf 'sim: {}\n' >"$T/my session.yaml"
t_code 64 "bfq name: a file name that makes no session name" "$BF_BIN/bfq" name "$T/my session.yaml"
t_grep "... says to add a name" "add a top-level .name:" "$T_LOG"
for ok in a A1 run_2 pc1.rigid x-y c+d "$(printf 'y%.0s' $(seq 1 64))"; do
    printf 'sim:\n  runs:\n    "%s": {recorded: true}\n' "$ok" >"$T/ok.yaml"
    t_ok "an allowed run name '$ok'" "$BF_BIN/sim" --config "$T/ok.yaml" --print-config
done

# pipeline.sh: a hostile session name stops everything before any stage,
# with 64 and the key's location; nothing is written into OUT
bad=0
for k in $(seq 1 $NN); do
    rm -rf "$T/po"
    ./pipeline.sh -o "$T/po" "$T/c$k.session.yaml" >/dev/null 2>"$T/e.txt"; rc=$?
    if [ "$rc" != 64 ] || [ -e "$T/po" ] || ! grep -q "c$k.session.yaml:1:7: name:" "$T/e.txt"; then
        bad=$((bad + 1)); { echo "name $k: exit $rc"; cat "$T/e.txt"; } >>"$T/pbad.txt"
    fi
done
cp "$T/pbad.txt" "$T_LOG" 2>/dev/null
t_true "pipeline.sh refuses all $NN session names with 64 before anything runs ($bad not)" [ "$bad" = 0 ]
t_true "... nothing escaped the output folder" [ ! -e "$T/escaped" ] && [ ! -e escaped ]
t_true "... no injected command ran" ok_no_marker

# draw.sh on a session made elsewhere, with hostile group names: left
# out with a note; drawn from and into paths full of hostile characters
S=$T/s.h5
t_ok "make a session" "$BF_TESTS/test_pca_stages" --make-session "$S" 12 60
t_ok "pca" "$BF_BIN/pca" "$S"
cat >"$T/sim.yaml" <<'YAML'
sim:
  runs:
    ok_run: {recorded: true, trim: 1}
freqresp:
  omega: [0.5, 2]
  amplitudes: [0.1]
  trim: 1
  step: {duration: 2}
  plants:
    ok_plant: {pattern: {pc: 1}}
YAML
t_ok "sim" "$BF_BIN/sim" --config "$T/sim.yaml" "$S"
t_ok "freqresp" "$BF_BIN/freqresp" --config "$T/sim.yaml" "$S"
H=$T/hostile.h5; cp "$S" "$H"
hn=0
for n in "x'; system('touch $M'); y='" "\$(touch $M)" "a b" "a\"b" "a\\b" "\`touch $M\`" "a;b|c&d<e>f" ".." "-x" "é"; do
    hn=$((hn + 1))
    "$BF_TESTS/test_pca_stages" --link "$H" /sim/ok_run "/sim/$n" &&
    "$BF_TESTS/test_pca_stages" --link "$H" /freqresp/ok_plant "/freqresp/$n" || t_failmsg "link '$n'"
done
t_true "the hostile session has $hn extra runs" [ "$(h5ls "$H/sim" | grep -c 'Group')" = $((hn + 1)) ]
odd="$T/out put/x y'\$(touch PWNED2)\`touch PWNED2\`; \"q\" \\ & |"
t_ok "draw.sh on it, into a hostile output folder" plots/draw.sh "$H" "$odd"
cp "$T_LOG" "$T/draw.log"
t_grep "the hostile names are left out, with a note" "an entry whose name is not" "$T/draw.log"
t_true "... no injected command ran" ok_no_marker
for f in bode step trajectory validation_ok_run pca; do
    t_true "$f.png drawn into the hostile folder" [ -s "$odd/$f.png" ]
done
t_true "... no empty figure left" [ -z "$(find "$odd" -name '*.png' -size 0)" ]
t_true "... only the good runs are drawn" [ "$(ls "$odd" | grep -c '^validation_')" = 2 ]
# a session path with the same characters (the title is made from it)
sp="$T/ses's \$(touch PWNED2) \`x\`"
mkdir -p "$sp" && cp "$S" "$sp/session.h5"
t_ok "draw.sh from a hostile session path" plots/draw.sh "$sp/session.h5" "$T/o2"
t_true "... no injected command ran" ok_no_marker
t_true "... the figures exist" [ -s "$T/o2/bode.png" ] && [ -s "$T/o2/pca.png" ]
t_grep "... the title is data in a quoted string" "^session = 'ses''s \\\$\\(touch " "$T/o2/data/bode.par"

# the cohort, its figures and pages in pipeline.sh's layout, in a folder
# with a hostile path: the hostile session above (its hostile runs and
# plants left out) and a good one
cp_="$T/co/x y'\$(touch PWNED3)\`touch PWNED3\`; \"q\" <b>&amp; \\ #?%"
mkdir -p "$cp_/ok" "$cp_/good" && cp "$H" "$cp_/ok/session.h5" && cp "$S" "$cp_/good/session.h5"
co="$cp_/_cohort"
t_ok "cohort on the hostile session, from and into a hostile path" \
    "$BF_BIN/cohort" "$cp_/ok/session.h5" "$cp_/good/session.h5" -o "$co"
t_grep "... says the hostile names are left out" "ok/session.h5: $((2 * hn)) runs, plants or cases left out" "$T_LOG"
t_ok "... its plants" "$BF_BIN/bfq" strings "$co/cohort.h5" /cohort/plants/plant
t_true "... only the safe one of each session" [ "$(tr '\n' ' ' <"$T_LOG")" = "ok_plant ok_plant " ]
t_ok "... overlay labels" "$BF_BIN/bfq" attr "$co/cohort.h5" /cohort/overlay/p001 label
t_grep "... 'ok ok_plant'" '^ok ok_plant$' "$T_LOG"
t_ok "h5check: the cohort file conforms" "$BF_BIN/h5check" "$co/cohort.h5" schema
t_ok "draw.sh on the cohort file" plots/draw.sh "$co/cohort.h5" "$co"
t_true "... bode_overlay.png drawn" [ -s "$co/bode_overlay.png" ]
t_ok "draw.sh: the hostile session's figures" plots/draw.sh "$cp_/ok/session.h5" "$cp_/ok"
t_ok "report session: the hostile session's page" "$BF_BIN/report" session "$cp_/ok/session.h5" "$cp_/ok" ok
t_ok "report cohort: the cohort page" "$BF_BIN/report" cohort "$co/cohort.h5" "$cp_"
t_true "... no injected command ran" ok_no_marker
# the hostile names hold "touch PWNED'" "touch PWNED)" "touch PWNED\`"
# (the path only PWNED3): none on the page, escaped or not
t_true "no hostile run or plant name reaches the session page" \
    sh -c "! grep -q -e 'touch PWNED[^3]' -e 'a;b|c' \"\$1/ok/index.html\"" _ "$cp_"
t_grep "... it says what it left out" "$((2 * hn)) runs, plants or cases left out" "$cp_/ok/index.html"
t_true "the hostile path reaches the cohort page (its inputs) only escaped" \
    sh -c "! grep -q -F '<b>&amp;' \"\$1/index.html\" && grep -q -F '&lt;b&gt;&amp;amp; \\ #?%/ok/session.h5' \"\$1/index.html\"" _ "$cp_"
t_ok "headless Chromium on the pages in the hostile folder" sh tests/browser.sh "$cp_"
t_grep "... 2 pages, numbers checked" '^browser: 2 pages, [1-9][0-9]* images, [1-9][0-9]* links, [1-9][0-9]* numbers checked' "$T_LOG"
t_code 64 "report: a session file outside the page's folder is refused" "$BF_BIN/report" session "$cp_/ok/session.h5" "$cp_/good"
t_grep "... saying why" 'must lie inside' "$T_LOG"
t_code 64 "report: a cohort file outside the page's folder is refused" "$BF_BIN/report" cohort "$co/cohort.h5" "$cp_/ok"
rm -rf "$T/co2" && mkdir -p "$T/co2/a;b" "$T/co2/x$nl" && cp "$S" "$T/co2/a;b/session.h5" && cp "$S" "$T/co2/x$nl/session.h5"
t_code 64 "cohort: a session folder that makes no session name" "$BF_BIN/cohort" "$T/co2/a;b/session.h5" -o "$T/co2/o"
t_grep "... says the rule" 'does not make a session name' "$T_LOG"
t_code 64 "cohort: a session path with a line break" "$BF_BIN/cohort" "$T/co2/x$nl/session.h5" -o "$T/co2/o"
t_true "... nothing written" [ ! -e "$T/co2/o" ]

# pipeline.sh --slurm with hostile config and output paths: the job
# scripts are fixed text and every path reaches sbatch as one argument
# (a stand-in sbatch records its arguments; the real one is tested in
# slurm_test.sh)
FB=$T/fakebin; mkdir -p "$FB"
cat >"$FB/sbatch" <<'SB'
#!/bin/sh
k=$(ls "$FAKE_SBATCH" | wc -l)
printf '%s\0' "$@" >"$FAKE_SBATCH/argv.$k"
echo "$((4000 + k))"
SB
chmod +x "$FB/sbatch"
for w in plain hostile; do
    if [ $w = plain ]; then d=$T/sl_plain; else d="$odd/sl"; fi
    mkdir -p "$d/cfg dir" "$T/fake_$w"
    printf 'name: h1\npipeline:\n  stages: [euler]\n' >"$d/cfg dir/h1.yaml"
    printf 'name: h2\npipeline:\n  stages: [euler]\n' >"$d/cfg dir/h2.yaml"
    t_ok "$w: pipeline.sh --slurm" env PATH="$FB:$PATH" FAKE_SBATCH="$T/fake_$w" \
        ./pipeline.sh -o "$d/out" --slurm --time=5 -- --per-task 1 "$d/cfg dir/h1.yaml" "$d/cfg dir/h2.yaml"
done
t_true "the task and summary scripts are the same text for hostile paths" \
    sh -c 'cmp -s "$1/out/slurm/task.sh" "$2/out/slurm/task.sh" && cmp -s "$1/out/slurm/summary.sh" "$2/out/slurm/summary.sh"' _ "$T/sl_plain" "$odd/sl"
ab=$(cd "$odd/sl" && pwd)
t_true "... the configs' list holds the hostile paths, one a line" \
    [ "$(cat "$odd/sl/out/slurm/configs.list")" = "$ab/cfg dir/h1.yaml$nl$ab/cfg dir/h2.yaml" ]
# argv.0: the array; each path one argument
t_true "... sbatch got the output folder as one argument" \
    sh -c 'tr "\0" "\n" <"$1/argv.0" | grep -q -x -F -e "$2"' _ "$T/fake_hostile" "$ab/out"
t_true "... and --chdir=<the hostile slurm folder> as one" \
    sh -c 'tr "\0" "\n" <"$1/argv.0" | grep -q -x -F -e "--chdir=$2"' _ "$T/fake_hostile" "$ab/out/slurm"
t_true "... the summary job depends on the array" \
    sh -c 'tr "\0" "\n" <"$1/argv.1" | grep -q -x -e "--dependency=afterany:4000"' _ "$T/fake_hostile"
t_true "... no injected command ran" ok_no_marker
mkdir -p "$T/nl$nl" && printf 'name: h3\npipeline:\n  stages: [euler]\n' >"$T/nl$nl/h3.yaml"
t_code 64 "--slurm: a config path with a line break is refused" env PATH="$FB:$PATH" FAKE_SBATCH="$T/fake_nl" \
    ./pipeline.sh -o "$T/nlout" --slurm -- "$T/nl$nl/h3.yaml"
t_true "... before sbatch" [ ! -e "$T/fake_nl" ] || [ -z "$(ls "$T/fake_nl")" ]

# no script runs a shell command: no system() and no '<' pipe in plots/
t_true "no system() call in plots/*.gp" sh -c "! grep -n 'system *(' plots/*.gp | grep -v '^[^:]*:[0-9]*: *#'"
t_true "no '< command' data source in plots/*.gp" sh -c "! grep -n \"'<\" plots/*.gp | grep -v '^[^:]*:[0-9]*: *#'"
t_true "no gnuplot -e in draw.sh" sh -c "! grep -n 'gnuplot -e' plots/draw.sh | grep -v 'set term'"

# locale: under a German locale (decimal comma) draw.sh writes the same
# data and parameter files byte for byte
if localedef -i de_DE -f UTF-8 "$T/loc/de_DE.UTF-8" >/dev/null 2>&1 ||
   { mkdir -p "$T/loc" && localedef -i de_DE -f UTF-8 "$T/loc/de_DE.UTF-8" >/dev/null 2>&1; }; then
    t_true "the German locale reads 0.5 as 0 in awk (the trap is real)" \
        [ "$(LOCPATH=$T/loc LC_ALL=de_DE.UTF-8 awk 'BEGIN { print "0.5" + 0 }')" = 0 ]
    t_ok "draw.sh in the C locale" env LC_ALL=C plots/draw.sh "$S" "$T/lc"
    t_ok "draw.sh in a German locale" env LOCPATH="$T/loc" LC_ALL=de_DE.UTF-8 LANG=de_DE.UTF-8 plots/draw.sh "$S" "$T/lde"
    t_true "... the same data and parameter files" diff -r -x '*.log' "$T/lc/data" "$T/lde/data"
else
    echo "localedef -i de_DE failed: install Debian's 'locales' (tests/deps.sh does)" >"$T_LOG"
    t_failmsg "a German locale for the locale test"
fi
t_done
