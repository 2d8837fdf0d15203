#!/bin/sh
# h5check: a session made from the schema conforms; sessions made from
# deliberately altered schemas (wrong units, shape, dtype, an extra dataset,
# a missing scale, ...) fail with a message naming the dataset.
. tests/lib.sh
H=$BF_BIN/h5check
S=schema

t_ok "template from the schema" "$H" --template "$T/good.h5" $S
t_ok "template conforms" "$H" "$T/good.h5" $S
t_grep "summary names groups and datasets" \
    "good.h5: conforms to the schema \(2 groups, [0-9]+ datasets\)" "$T_LOG"
t_code 73 "template refuses to overwrite" "$H" --template "$T/good.h5" $S

# bad NAME: copy the schema to $T/s_NAME for editing.
bad() { rm -rf "$T/s_$1"; cp -r $S "$T/s_$1"; }
# made NAME: a session from the edited schema, checked against the real one.
made() {
    rm -f "$T/$1.h5"
    "$H" --template "$T/$1.h5" "$T/s_$1" >/dev/null 2>&1 || { t_failmsg "template $1"; return; }
    t_code 65 "$1 fails" "$H" "$T/$1.h5" $S
}

bad units; sed -i 's|units: rad/s|units: deg/s|' "$T/s_units/euler.yaml"
made units
t_grep "wrong units named" "/euler/yaw_rate: units 'deg/s', schema says 'rad/s'" "$T_LOG"
t_grep "problem count" "units.h5: 2 problems" "$T_LOG"

bad extra; cat >> "$T/s_extra/euler.yaml" <<'YAML'
  - path: /euler/extra
    producer: euler
    shape: [N]
    dtype: float64
    units: s
YAML
made extra
t_grep "undeclared dataset named" "/euler/extra: dataset is not in the schema" "$T_LOG"

bad shape; sed -i 's/shape: \[N, 3\]/shape: [N, 4]/' "$T/s_shape/euler.yaml"
made shape
t_grep "wrong shape named" "/euler/angular_velocity: dimension 1 is 4, schema says 3" "$T_LOG"

bad sym; sed -i '/path: \/euler\/heading$/,/meaning/ { s/shape: \[N\]/shape: [M]/; /scales:/d; }' "$T/s_sym/euler.yaml"
made sym
t_grep "inconsistent N named" "/euler/heading: dimension 0 is 6, but N = 5 in /euler/" "$T_LOG"

bad rank; sed -i 's/shape: \[N, 23, 3\]/shape: [N, 69]/' "$T/s_rank/xsens2h5.yaml"
made rank
t_grep "wrong rank named" "/xsens/position: rank 2, schema says 3" "$T_LOG"

bad dtype; sed -i '/path: \/xsens\/frame_index/,/meaning/ s/dtype: int64/dtype: float64/' "$T/s_dtype/xsens2h5.yaml"
made dtype
t_grep "wrong dtype named" "/xsens/frame_index: dtype is float64, schema says int64" "$T_LOG"

bad scale; sed -i '/scales:/d' "$T/s_scale/euler.yaml"
made scale
t_grep "missing scale named" "/euler/angles: dimension 0 has no dimension scale /euler/dof_names attached" "$T_LOG"
t_grep "missing time scale named" "/euler/angles: dimension 1 has no dimension scale /euler/time attached" "$T_LOG"

bad missing; sed -i '/path: \/euler\/heading/,$d' "$T/s_missing/euler.yaml"
made missing
t_grep "missing dataset named" "/euler/heading: missing \(required by .*euler.yaml\)" "$T_LOG"

bad attr; sed -i '/name: mvnx_version/,/meaning/d' "$T/s_attr/xsens2h5.yaml"
made attr
t_grep "missing group attribute" "/xsens: attribute 'mvnx_version' is missing" "$T_LOG"

bad group; printf 'stage: foo\ngroup: /foo\ndatasets:\n  - path: /foo/x\n    shape: [3]\n    dtype: float64\n    units: m\n' > "$T/s_group/foo.yaml"
made group
t_grep "unknown group named" "/foo: no schema describes this group" "$T_LOG"

# Provenance: checked against a schema asking for more than the file has.
bad prov; sed -i 's/^    value: 1$/    value: 2/' "$T/s_prov/session.yaml"
printf '  - name: reviewed\n    dtype: string\n' >> "$T/s_prov/session.yaml"
t_code 65 "provenance checked" "$H" "$T/good.h5" "$T/s_prov"
t_grep "complete value checked" "/euler: attribute 'complete' is 1, should be 2" "$T_LOG"
t_grep "missing provenance attribute" "/xsens: attribute 'reviewed' is missing" "$T_LOG"

# Bad schema files and bad sessions.
bad typo; sed -i 's/^    units: rad$/    unit: rad/' "$T/s_typo/euler.yaml"
t_code 64 "schema typo is a usage error" "$H" "$T/good.h5" "$T/s_typo"
t_grep "typo located" "euler.yaml:[0-9]+:[0-9]+: unknown key 'unit'" "$T_LOG"
t_code 66 "missing session" "$H" "$T/nope.h5" $S
t_grep "missing session named" "nope.h5: no such session file" "$T_LOG"
echo "not hdf5" > "$T/text.h5"
t_code 65 "not HDF5" "$H" "$T/text.h5" $S
t_grep "not HDF5 named" "text.h5: not an HDF5 file" "$T_LOG"
t_code 64 "usage" "$H"
t_ok "help" "$H" --help
t_done
