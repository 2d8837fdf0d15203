#!/bin/sh
# h5check: a session made from the schema conforms; sessions made from
# deliberately altered schemas (wrong units, shape, dtype, an extra
# dataset or attribute, a missing or extra scale, ...) fail with a message
# naming the object and what the schema expects; bad schema files are
# usage errors located by file:line:column.
. tests/lib.sh
H=$BF_BIN/h5check
S=schema
D=${BF_TESTDATA:-tests/data}/mvnx

t_ok "template from the schema" "$H" --template "$T/good.h5" $S
t_ok "template conforms" "$H" "$T/good.h5" $S
t_grep "summary names groups and datasets" \
    "good.h5: conforms to the schema \([0-9]+ groups, [0-9]+ datasets\)" "$T_LOG"
t_code 73 "template refuses to overwrite" "$H" --template "$T/good.h5" $S

# bad NAME [STAGE...]: copy session.yaml and the STAGEs' schemas (all
# without STAGE) to $T/s_NAME for editing.
bad() {
    d=$T/s_$1; shift
    rm -rf "$d"
    if [ $# = 0 ]; then cp -r $S "$d"; else
        mkdir -p "$d" && cp $S/session.yaml "$d/"
        for f in "$@"; do cp "$S/$f.yaml" "$d/"; done
    fi
}
# made NAME: a session from the edited schema, checked against the real one.
made() {
    rm -f "$T/$1.h5"
    "$H" --template "$T/$1.h5" "$T/s_$1" >"$T_LOG" 2>&1 || { t_failmsg "template $1"; return; }
    t_code 65 "$1 fails" "$H" "$T/$1.h5" $S
}
# schema_error NAME PATTERN: the edited schema is refused (64), message
# matching PATTERN.
schema_error() {
    t_code 64 "$1: bad schema refused" "$H" "$T/good.h5" "$T/s_$1"
    t_grep "$1: error located and explained" "$2" "$T_LOG"
}

# --- datasets -----------------------------------------------------------
bad units xsens2h5 euler; sed -i 's|units: rad/s|units: deg/s|' "$T/s_units/euler.yaml"
made units
t_grep "wrong units named" "/euler/yaw_rate: units 'deg/s', schema says 'rad/s'" "$T_LOG"
t_grep "problem count" "units.h5: 2 problems" "$T_LOG"

bad extra euler; cat >> "$T/s_extra/euler.yaml" <<'YAML'
  - path: /euler/extra
    shape: [N]
    dtype: float64
    units: s
    meaning: Not written by euler.
YAML
made extra
t_grep "undeclared dataset named" "/euler/extra: dataset is not in the schema \(.*euler.yaml\)" "$T_LOG"

bad shape euler; sed -i 's/shape: \[N, 3\]/shape: [N, 4]/' "$T/s_shape/euler.yaml"
made shape
t_grep "wrong shape named" "/euler/angular_velocity: dimension 1 is 4, schema says 3" "$T_LOG"

bad sym euler; sed -i '/path: \/euler\/heading$/,/meaning/ { s/shape: \[N\]/shape: [M]/; /scales:/d; }' "$T/s_sym/euler.yaml"
made sym
t_grep "inconsistent N named" "/euler/heading: dimension 0 is 6, but N = 5 in /euler/" "$T_LOG"
t_grep "missing scale of a series named" "/euler/heading: dimension 0 has no dimension scale /euler/time attached" "$T_LOG"

# A symbol of a placeholder-free dataset is one value in the whole group,
# also in the per-run datasets (/dofrank/<name>/omega's N = /dofrank/time's).
bad gsym dofrank; sed -i '/path: \/dofrank\/<name>\/omega/,/meaning/ s/shape: \[J, N\]/shape: [J, M]/' "$T/s_gsym/dofrank.yaml"
made gsym
t_grep "group-wide symbol across runs" "/dofrank/time: dimension 0 is 5, but N = 7 in /dofrank/example/omega" "$T_LOG"

bad rank euler; sed -i 's/shape: \[N, 4\]/shape: [N, 2, 2]/' "$T/s_rank/euler.yaml"
made rank
t_grep "wrong rank named" "/euler/attitude: rank 3, schema says 2 \(shape \[N, 4\]\)" "$T_LOG"

bad dtype xsens2h5; sed -i '/path: \/xsens\/frame_index/,/meaning/ s/dtype: int64/dtype: float64/' "$T/s_dtype/xsens2h5.yaml"
made dtype
t_grep "wrong dtype named" "/xsens/frame_index: dtype is float64, schema says int64" "$T_LOG"

# units lists: any of the values is accepted, others are named
bad ulist freqresp; sed -i '/path: \/freqresp\/<plant>\/step\/response/,/meaning/ s/units: \[rad\/s, m\/s\]/units: [m\/s, rad\/s]/' "$T/s_ulist/freqresp.yaml"
rm -f "$T/ulist.h5"
t_ok "units list: template (first value, m/s)" "$H" --template "$T/ulist.h5" "$T/s_ulist"
t_ok "units list: m/s accepted by [rad/s, m/s]" "$H" "$T/ulist.h5" $S
sed -i '/path: \/freqresp\/<plant>\/step\/response/,/meaning/ s/units: \[m\/s, rad\/s\]/units: [rad\/s, deg\/s]/' "$T/s_ulist/freqresp.yaml"
t_code 65 "units list: m/s refused by [rad/s, deg/s]" "$H" "$T/ulist.h5" "$T/s_ulist"
t_grep "units list named" "/freqresp/example/step/response: units 'm/s', schema says 'rad/s' or 'deg/s'" "$T_LOG"

# the most specific entry wins: /similarity/n is not taken for <x>
bad specific similarity; sed -i 's|^datasets:$|datasets:\n  - path: /similarity/<x>\n    shape: [2]\n    dtype: string\n    meaning: Any other dataset.|' "$T/s_specific/similarity.yaml"
rm -f "$T/specific.h5"
t_ok "specific: template" "$H" --template "$T/specific.h5" "$T/s_specific"
t_ok "specific: /similarity/n checked as itself, not as <x>" "$H" "$T/specific.h5" "$T/s_specific"
t_code 65 "specific: /similarity/example is undeclared in the real schema" "$H" "$T/specific.h5" $S
t_grep "specific: named" "/similarity/example: dataset is not in the schema" "$T_LOG"

bad missing euler; sed -i '/path: \/euler\/heading/,$d' "$T/s_missing/euler.yaml"
made missing
t_grep "missing dataset named" "/euler/heading: missing \(required by .*euler.yaml\)" "$T_LOG"

# --- dimension scales: exactly the declared ones are attached -----------
bad scale euler; sed -i '/^    scales:/d' "$T/s_scale/euler.yaml"
made scale
t_grep "missing scale named" "/euler/angles: dimension 0 has no dimension scale /euler/dof_names attached" "$T_LOG"
t_grep "missing time scale named" "/euler/angles: dimension 1 has no dimension scale /euler/time attached" "$T_LOG"

bad xscale pca; sed -i '/path: \/pca\/singular_values/a\    scales: [dof_names]' "$T/s_xscale/pca.yaml"
made xscale
t_grep "undeclared scale named" "/pca/singular_values: dimension 0 has dimension scale /pca/dof_names attached; schema says none" "$T_LOG"

bad slash dofrank; sed -i '/path: \/dofrank\/<name>\/omega/a\    scales: [~, /dofrank/time]' "$T/s_slash/dofrank.yaml"
schema_error slash "dofrank.yaml:[0-9]+:[0-9]+: scale '/dofrank/time': the name of a sibling dataset"

# --- attributes: group, dataset, subgroup -------------------------------
bad attr xsens2h5; sed -i '/name: source_format/,/meaning/d' "$T/s_attr/xsens2h5.yaml"
made attr
t_grep "missing group attribute" "/xsens: attribute 'source_format' is missing \(required by .*xsens2h5.yaml\)" "$T_LOG"

bad dattr euler; sed -i '/path: \/euler\/time$/a\    attributes:\n      - {name: description, dtype: string, meaning: x}' "$T/s_dattr/euler.yaml"
made dattr
t_grep "undeclared dataset attribute" "/euler/time: attribute 'description' is not in the schema \(.*euler.yaml\)" "$T_LOG"

bad dmiss euler; sed -i '/path: \/euler\/angles$/,/meaning/ { /^    attributes:/d; /name: description/d; }' "$T/s_dmiss/euler.yaml"
made dmiss
t_grep "missing dataset attribute" "/euler/angles: attribute 'description' is missing \(required by .*euler.yaml\)" "$T_LOG"

bad dtattr similarity; sed -i '/path: \/similarity\/sim$/,/meaning: >/ s/        dtype: float64/        dtype: string/' "$T/s_dtattr/similarity.yaml"
made dtattr
t_grep "dataset attribute type" "/similarity/sim: attribute 'sim_neutral_simulated' is string, schema says float64" "$T_LOG"

bad sub dofrank; sed -i '/^groups:/,$ { /name: kind/,/meaning/d; }' "$T/s_sub/dofrank.yaml"
made sub
t_grep "missing subgroup attribute" "/dofrank/example: attribute 'kind' is missing" "$T_LOG"

bad xsub sim; sed -i '/^groups:/,$ s/^    attributes:$/    attributes:\n      - {name: extra, dtype: float64, meaning: x}/' "$T/s_xsub/sim.yaml"
made xsub
t_grep "undeclared subgroup attribute" "/sim/example: attribute 'extra' is not in the schema \(.*sim.yaml\)" "$T_LOG"

bad program euler; sed -i 's/^stage: euler$/stage: angles/' "$T/s_program/euler.yaml"
made program
t_grep "program checked" "/euler: attribute 'program' is 'angles', but .*euler.yaml says the group is written by euler" "$T_LOG"

bad group euler; printf 'stage: foo\ngroup: /foo\nmeaning: x\ndatasets:\n  - path: /foo/x\n    shape: [3]\n    dtype: float64\n    units: m\n    meaning: x\n' > "$T/s_group/foo.yaml"
made group
t_grep "unknown group named" "/foo: no schema describes this group" "$T_LOG"

# Provenance: checked against a schema asking for more than the file has.
bad prov; sed -i 's/^    value: 1$/    value: 2/' "$T/s_prov/session.yaml"
printf '  - name: reviewed\n    dtype: string\n    meaning: x\n' >> "$T/s_prov/session.yaml"
t_code 65 "provenance checked" "$H" "$T/good.h5" "$T/s_prov"
t_grep "complete value checked" "/euler: attribute 'complete' is 1, should be 2" "$T_LOG"
t_grep "missing provenance attribute" "/xsens: attribute 'reviewed' is missing" "$T_LOG"

# --- reads: the inputs a real stage recorded must be declared -----------
X=$BF_BIN/xsens2h5 E=$BF_BIN/euler
t_ok "xsens2h5 (4-frame sample)" "$X" -q "$D/fullbody_v3_240hz_4frames.mvnx" "$T/real.h5"
t_ok "euler" "$E" -q "$T/real.h5"
t_ok "real session conforms" "$H" "$T/real.h5" $S
bad reads xsens2h5 euler; sed -i '/^  - \/xsens\/joint_angle/d' "$T/s_reads/euler.yaml"
t_code 65 "undeclared input" "$H" "$T/real.h5" "$T/s_reads"
t_grep "undeclared input named" "/euler: input /xsens/joint_angle \(attribute inputs\) is not in the schema's reads: \(.*euler.yaml\)" "$T_LOG"

# --- -g: only the groups asked for --------------------------------------
t_code 65 "-g: real file, bad /euler schema" "$H" -g /euler "$T/real.h5" "$T/s_units"
t_grep "-g checks the group asked for" "/euler/yaw_rate: units 'rad/s', schema says 'deg/s'" "$T_LOG"
t_ok "-g /xsens skips /euler" "$H" -g /xsens "$T/real.h5" "$T/s_units"
t_grep "-g summary" "conforms to the schema \(1 group checked, [0-9]+ datasets\)" "$T_LOG"
t_code 65 "-g: absent group" "$H" -g /pca "$T/real.h5" $S
t_grep "-g absent group named" "/pca: group missing \(asked for with -g\)" "$T_LOG"
t_code 64 "-g without a group" "$H" -g "$T/real.h5"

# --- bad schema files ---------------------------------------------------
bad typo euler; sed -i 's/^    units: rad$/    unit: rad/' "$T/s_typo/euler.yaml"
schema_error typo "euler.yaml:[0-9]+:[0-9]+: dataset: unknown key 'unit' \(allowed: path shape"
bad symname similarity; sed -i 's/shape: \[F\]/shape: [C or C + 1]/' "$T/s_symname/similarity.yaml"
schema_error symname "similarity.yaml:[0-9]+:[0-9]+: shape entry 'C or C \+ 1' is neither an integer nor a symbol"
bad nomeaning pca; sed -i '/path: \/pca\/explained/,/meaning/ s/    meaning:/    Meaning:/' "$T/s_nomeaning/pca.yaml"
schema_error nomeaning "pca.yaml:[0-9]+:[0-9]+: dataset: unknown key 'Meaning'"
bad cfgdoc similarity; sed -i '/^  trim:$/,/meaning/ s/^    default: 20$/    defualt: 20/' "$T/s_cfgdoc/similarity.yaml"
schema_error cfgdoc "similarity.yaml:[0-9]+:[0-9]+: config key trim: unknown key 'defualt'"
bad ownread similarity; sed -i 's|^  - /pca/time$|  - /similarity/time|' "$T/s_ownread/similarity.yaml"
schema_error ownread "similarity.yaml:[0-9]+:[0-9]+: reads /similarity/time: a stage reads upstream groups, not its own"
bad strunits euler; sed -i '/path: \/euler\/dof_names/a\    units: "1"' "$T/s_strunits/euler.yaml"
schema_error strunits "euler.yaml:[0-9]+:[0-9]+: string dataset /euler/dof_names cannot have units"
bad implied euler; sed -i 's/{name: description, dtype: string/{name: units, dtype: string/' "$T/s_implied/euler.yaml"
schema_error implied "euler.yaml:[0-9]+:[0-9]+: attribute 'units' is implied"
bad dup pca; sed -i 's/^stage: pca$/stage: pca\nstage: pca/' "$T/s_dup/pca.yaml"
schema_error dup "pca.yaml:[0-9]+:[0-9]+: duplicate key 'stage' \(first at line [0-9]+\)"   # config.h refuses it as it loads
bad outside similarity; sed -i 's|^  - path: /similarity/n$|  - path: /pca/n|' "$T/s_outside/similarity.yaml"
schema_error outside "similarity.yaml:[0-9]+:[0-9]+: path /pca/n is outside the stage's group"

# --- bad sessions and usage ---------------------------------------------
t_code 66 "missing session" "$H" "$T/nope.h5" $S
t_grep "missing session named" "nope.h5: no such session file" "$T_LOG"
echo "not hdf5" > "$T/text.h5"
t_code 65 "not HDF5" "$H" "$T/text.h5" $S
t_grep "not HDF5 named" "text.h5: not an HDF5 file" "$T_LOG"
t_code 64 "usage" "$H"
t_ok "help" "$H" --help
t_done
