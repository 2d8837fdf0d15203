#!/bin/sh
# cohort and report: two small sessions compared (key numbers equal to the
# sessions' own values, the reference against itself: cosine 1 and zero
# differences), up to date on a rerun (byte-identical), rerun when a
# session changes, bad input refused; the HTML pages opened in headless
# Chromium (tests/browser.sh: no console message, every image loaded,
# every link resolves, the numbers equal the files'); hostile text from a
# config (a skydiver named with markup and quotes) reaches the page only
# escaped and gnuplot only as data.
. tests/lib.sh
BF_TESTS=${BF_TESTS:-build/tests}
export BF_BIN
Q=$BF_BIN/bfq
O=$T/out
mkdir -p "$O/a" "$O/b"
cat >"$T/s.yaml" <<'YAML'
similarity: {n: [0, 1, 2, 45], trim: 1}
sim:
  runs:
    recorded: {recorded: true, trim: 1}
freqresp:
  omega: [0.5, 2]
  amplitudes: [0.1]
  trim: 1
  step: {duration: 2}
  plants:
    pc1: {pattern: {pc: 1}}
    pc2: {pattern: {pc: 2}}
YAML
for n in a b; do
    t_ok "$n: a session" "$BF_TESTS/test_pca_stages" --make-session "$O/$n/session.h5" $([ $n = a ] && echo 12 || echo 10) 60
    for s in pca similarity sim freqresp; do t_ok "$n: $s" "$BF_BIN/$s" --config "$T/s.yaml" "$O/$n/session.h5"; done
done
cat >"$T/c.yaml" <<'YAML'
cohort:
  reference: a
  overlay:
    - {pc: 1}
  sessions:
    a: {skydiver: "<script>alert('x')</script> \"Bo\" & $(touch PWNED)", date: 2026-01-01}
    b: {skydiver: "<script>alert('x')</script> \"Bo\" & $(touch PWNED)", date: 2026-02-01}
YAML
C=$O/_cohort
t_ok "cohort" "$BF_BIN/cohort" --config "$T/c.yaml" "$O/a/session.h5" "$O/b/session.h5" -o "$C"
t_ok "... sessions" "$Q" strings "$C/cohort.h5" /cohort/sessions
t_true "... a and b, in order" [ "$(tr '\n' ' ' <"$T_LOG")" = "a b " ]
# key numbers: Sim_1 of each session as stored
for n in a b; do
    r=$([ $n = a ] && echo 0 || echo 1)
    want=$("$Q" dump "$O/$n/session.h5" /similarity/sim | sed -n 2p)
    got=$("$Q" dump "$C/cohort.h5" /cohort/key_numbers:row$r | sed -n 1p)
    t_true "$n: Sim_1 in the cohort ($got) is the session's ($want)" [ "$got" = "$want" ]
    want=$("$Q" dump "$O/$n/session.h5" /freqresp/pc1/margins/phase_margin_deg | sed -n 1p)
    got=$("$Q" dump "$C/cohort.h5" /cohort/key_numbers:row$r | sed -n 8p)
    t_true "$n: the key plant's PM ($got) is pc1's ($want)" [ "$got" = "$want" ]
done
t_true "the reference against itself: |cos| 1 for each PC" \
    sh -c "'$Q' dump '$C/cohort.h5' /cohort/pc_cosine:row0 | awk '{ if (\$1 < 0.999999 || \$1 > 1.000001) exit 1 }'"
t_true "... differences 0" sh -c "'$Q' dump '$C/cohort.h5' /cohort/difference:row0 | awk '\$1 != 0 && \$1 !~ /nan/ { exit 1 }'"
t_true "... b's PCs match a's only partly (|cos| < 1 for some PC)" \
    sh -c "'$Q' dump '$C/cohort.h5' /cohort/pc_cosine:row1 | awk '\$1 < 0.999 { f = 1 } END { exit !f }'"
t_true "the overlay holds each session's PC1 plant" [ "$("$Q" ls "$C/cohort.h5" /cohort/overlay | wc -l)" = 2 ]
t_ok "... labelled session and plant" "$Q" attr "$C/cohort.h5" /cohort/overlay/p002 label
t_grep "... 'b pc1'" '^b pc1$' "$T_LOG"
t_ok "h5check: cohort.h5 conforms to schema/cohort.yaml" "$BF_BIN/h5check" "$C/cohort.h5" schema
t_grep "... every dataset checked" 'conforms to the schema \(1 group, [1-9][0-9]* datasets\)' "$T_LOG"
t_grep "provenance: the program" 'cohort' "$C/cohort.h5"
t_ok "... inputs recorded" "$Q" attr "$C/cohort.h5" /cohort inputs
t_grep "... one per session" "^file:$O/b/session.h5 [0-9a-f]{16}$" "$T_LOG"
t_grep "CSV: the skydiver quoted, quotes doubled" '"<script>alert\(.x.\)</script> ""Bo"" &' "$C/cohort.csv"
cp "$C/cohort.h5" "$T/c1.h5"
t_ok "a rerun" "$BF_BIN/cohort" --config "$T/c.yaml" "$O/a/session.h5" "$O/b/session.h5" -o "$C"
t_grep "... is up to date" 'up to date' "$T_LOG"
t_true "... and leaves cohort.h5 byte-identical" cmp -s "$C/cohort.h5" "$T/c1.h5"
t_ok "a changed session" "$BF_BIN/sim" --config "$T/s.yaml" --set sim.runs.recorded.trim=2 "$O/b/session.h5"
t_ok "... reruns the cohort" "$BF_BIN/cohort" --config "$T/c.yaml" "$O/a/session.h5" "$O/b/session.h5" -o "$C"
t_grep "... it says it wrote" 'wrote /cohort' "$T_LOG"
# bad input
t_code 66 "a missing session" "$BF_BIN/cohort" "$O/a/session.h5" "$O/none.h5" -o "$T/x"
t_grep "... named" 'none.h5' "$T_LOG"
t_code 64 "the same session twice" "$BF_BIN/cohort" "$O/a/session.h5" "$O/a/session.h5" -o "$T/x"
t_code 64 "no -o" "$BF_BIN/cohort" "$O/a/session.h5"
printf 'cohort:\n  reference: zz\n' >"$T/bad1.yaml"
t_code 64 "an unknown reference" "$BF_BIN/cohort" --config "$T/bad1.yaml" "$O/a/session.h5" -o "$T/x"
t_grep "... named with its location" "bad1.yaml:2:[0-9]+: cohort.reference: no session 'zz'" "$T_LOG"
printf 'cohort:\n  overlay:\n    - {pc: 1, plant: pc1}\n' >"$T/bad2.yaml"
t_code 64 "an overlay entry with plant and pc" "$BF_BIN/cohort" --config "$T/bad2.yaml" "$O/a/session.h5" -o "$T/x"
printf 'cohort:\n  sessions:\n    a: {date: 1st of May}\n' >"$T/bad3.yaml"
t_code 64 "a date that is not YYYY-MM-DD" "$BF_BIN/cohort" --config "$T/bad3.yaml" "$O/a/session.h5" -o "$T/x"
t_code 65 "report cohort on a session file" "$BF_BIN/report" cohort "$O/a/session.h5" "$T"
# figures and pages
t_ok "draw.sh on the cohort file" plots/draw.sh "$C/cohort.h5" "$C"
for f in bode_overlay reference progress; do t_true "$f.png drawn" [ -s "$C/$f.png" ]; done
t_grep "the hostile skydiver reaches gnuplot as a quoted string" "^TITLES\[1\] = '<script>alert\(''x''\)" "$C/data/progress.par"
for n in a b; do
    t_ok "$n: draw.sh" plots/draw.sh "$O/$n/session.h5" "$O/$n"
    t_ok "$n: report session" "$BF_BIN/report" session "$O/$n/session.h5" "$O/$n" "$n"
done
t_ok "report cohort" "$BF_BIN/report" cohort "$C/cohort.h5" "$O"
t_true "no raw markup from the config on the page" sh -c "! grep -q \"<script>alert\" '$O/index.html'"
t_grep "... it is escaped" '&lt;script&gt;alert\(&#39;x&#39;\)&lt;/script&gt; &quot;Bo&quot; &amp;' "$O/index.html"
t_grep "the cohort page links each session's page" 'href="a/index.html"' "$O/index.html"
t_grep "a session page has the captions" 'Bode plot \(Figs. 6, 7, 9, 10, 15\)' "$O/a/index.html"
t_grep "... the provenance of each stage" '<td>/freqresp</td><td>freqresp</td>' "$O/a/index.html"
t_grep "... and the trim warning when the trim did not settle" 'trim not settled|<li>none</li>' "$O/a/index.html"
t_true "no injected command ran" [ -z "$(find . "$T" -maxdepth 5 -name 'PWNED*' | head -n 1)" ]
t_ok "headless Chromium: no console message, images load, links resolve, numbers equal the files" sh tests/browser.sh "$O" "$T"
cp "$T_LOG" "$T/browser.txt"
t_grep "... 3 pages" '^browser: 3 pages, [1-9][0-9]* images, [1-9][0-9]* links, [1-9][0-9]* numbers checked' "$T/browser.txt"
t_true "... screenshots" [ -s "$T/screenshot_cohort.png" ] && [ -s "$T/screenshot_a.png" ]
t_done
