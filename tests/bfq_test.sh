#!/bin/sh
# bfq: the query helper behind pipeline.sh and the plot scripts.
. tests/lib.sh
Q=$BF_BIN/bfq
mkdir -p "$T/sub"
cat > "$T/sub/c.yaml" <<'YAML'
name: demo
recording: rec/x.mvnx
pipeline:
  stages: [euler, pca]
sim:
  runs:
    a: {duration: 3}
    b: {duration: 4}
YAML
C=$T/sub/c.yaml
t_true "get a scalar" [ "$($Q get "$C" name)" = demo ]
t_true "path resolves against the config's directory" [ "$($Q path "$C" recording)" = "$T/sub/rec/x.mvnx" ]
t_true "list a sequence" [ "$($Q list "$C" pipeline.stages | tr '\n' ' ')" = "euler pca " ]
t_true "keys of a mapping keep file order" [ "$($Q keys "$C" sim.runs | tr '\n' ' ')" = "a b " ]
t_true "kind of an absent key" [ "$($Q kind "$C" synth)" = absent ]
t_true "kind of a mapping" [ "$($Q kind "$C" sim)" = map ]
t_true "default for a missing key" [ "$($Q get "$C" nope fallback)" = fallback ]
t_code 64 "missing key without default is an error" $Q get "$C" nope
t_grep "the error names the file and key" "c.yaml: key 'nope'" "$T_LOG"
t_code 64 "unknown command" $Q frobnicate "$C" x
t_code 66 "dump of a missing session" $Q dump "$T/none.h5" /x
# stages: the stage registry pipeline.sh and draw.sh read (lib/stages.h)
t_ok "bfq stages" sh -c '"$1" stages >"$2"' sh "$Q" "$T/stages.txt"
t_true "seven tab-separated fields on every line" \
    awk -F '\t' 'NF != 7 { exit 1 }' "$T/stages.txt"
t_true "the pipeline stages, in data flow order" [ "$(awk -F '\t' '$3 == "session" && $4 > 0 { print $4, $1 }' "$T/stages.txt" |
    sort -n | cut -d' ' -f2 | tr '\n' ' ')" = "xsens2h5 euler fit pca sim similarity dofrank freqresp track " ]
t_true "xsens2h5 reads the recording and writes /xsens" \
    [ "$(awk -F '\t' '$1 == "xsens2h5" { print $5 "|" $6 "|" $7 }' "$T/stages.txt")" = "recording|xsens|-" ]
# every stage is built, has a schema for what it writes to a session, and
# every figure group has its draw function
bad=
while IFS="$(printf '\t')" read -r n sec kind order reads writes fig; do
    [ -x "$BF_BIN/$n" ] || bad="$bad $n:binary"
    case $kind in session|cohort) [ -f "schema/$n.yaml" ] || bad="$bad $n:schema" ;; esac
    [ "$fig" = - ] || grep -q "^draw_$fig() {" plots/draw.sh || bad="$bad $n:draw_$fig"
    # (synth needs its turning patterns to print its section)
    [ "$kind" = recording ] ||
        t_ok "the $n stage's section is its --print-config key" sh -c '"$1" --print-config | grep -q "^$2:"' sh "$BF_BIN/$n" "$sec"
done <"$T/stages.txt"
t_true "every stage built, with schema and draw function${bad:+ (missing:$bad)}" [ -z "$bad" ]
# a config key that is no stage's section is refused, one that is passes
printf 'name: r\nnot_a_stage: {}\n' >"$T/r1.yaml"
t_code 64 "a top-level key outside the registry" "$BF_BIN/pca" --config "$T/r1.yaml" --print-config
t_grep "... named" "unknown key 'not_a_stage'" "$T_LOG"
printf 'name: r\nexport: {}\nsynth: {}\nplots: {}\n' >"$T/r2.yaml"
t_ok "the sections of other stages and the shared keys pass" "$BF_BIN/pca" --config "$T/r2.yaml" --print-config
# ls: the children of a group, sorted
S=$T/s.h5
t_ok "make a session" "${BF_TESTS:-build/tests}/test_pca_stages" --make-session "$S" 2 60
t_ok "pca on it" "$BF_BIN/pca" "$S"
t_true "ls / lists the stage groups" [ "$($Q ls "$S" / | tr '\n' ' ')" = "euler pca " ]
t_true "ls of a subgroup, sorted" [ "$($Q ls "$S" /pca/synergy | tr '\n' ' ')" = "correlation lag " ]
t_true "ls lists datasets and groups" [ "$($Q ls "$S" /pca | grep -c -x -E 'pc|synergy|time')" = 3 ]
t_code 66 "ls of a missing group" $Q ls "$S" /sim
t_grep "the error names the group" "/sim: no such" "$T_LOG"
t_code 65 "ls of a dataset" $Q ls "$S" /pca/pc
t_grep "the error says it is not a group" "/pca/pc: not a group" "$T_LOG"
t_code 64 "ls without a group" $Q ls "$S"
# strings: a 1-D string dataset, one a line, in stored order
t_true "strings prints the 45 DOF names" [ "$($Q strings "$S" /pca/dof_names | wc -l)" = 45 ]
t_true "... distinct, Segment.angle each" sh -c "$Q strings '$S' /pca/dof_names | grep -E '^[A-Za-z]+[.](phi|theta|psi)\$' | sort -u | wc -l | grep -q -x 45"
t_true "... the order of /euler/dof_names" sh -c "[ \"\$($Q strings '$S' /pca/dof_names)\" = \"\$($Q strings '$S' /euler/dof_names)\" ]"
t_code 65 "strings of a numeric dataset" $Q strings "$S" /pca/explained
t_grep "the error names the dataset" "/pca/explained: is not a string dataset" "$T_LOG"
t_code 66 "strings of a missing dataset" $Q strings "$S" /pca/nope
t_code 64 "strings without a dataset" $Q strings "$S"
t_done
