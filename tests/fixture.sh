# tests/fixture.sh - a small session holding every stage's group, for the
# hardening tests (sourced after tests/lib.sh).
#
#   fixture_session OUT [BIN]    writes OUT (about 0.3 MB): a synthetic
#                                120-frame recording through xsens2h5,
#                                euler, pca, similarity, dofrank, sim,
#                                freqresp and track (or the stages in
#                                $FIXTURE_STAGES after xsens2h5), run from BIN
#                                (default $BF_BIN); also writes
#                                $T/fixture.yaml (the stages' config) and
#                                $T/fixture.mvnx (the recording)
#
# Needs $BF_TESTS/test_joints (the recording generator).
FIXTURE_CONFIG=$T/fixture.yaml
FIXTURE_MVNX=$T/fixture.mvnx

fixture_config() {
    cat > "$FIXTURE_CONFIG" <<'YAML'
similarity: {n: [0, 1, 45], trim: 0.2}
dofrank:
  trim: 0.2
  runs:
    pc1: {component: 1, top: 2}
sim:
  runs:
    a:
      program: {neutral: pca, terms: [{pattern: {pc: 1}, signal: {sine: {amplitude: 0.5, frequency: 0.5}}}]}
      duration: 0.5
      trim: 0.2
      dt: 0.02
    recorded: {recorded: true, trim: 0.2, dt: 0.05}
freqresp:
  omega: [1, 3]
  amplitudes: [0.05]
  periods: 2
  steps_max: 256
  transient_max: 5
  transient_max_periods: 2
  trim: 0.2
  step: {duration: 1}
  plants:
    L: {tf: {num: [24], den: [1, 6, 11, 6]}}
    P: {pattern: {pc: 1}, dt_max: 0.05}
track:
  cases:
    t: {plant: {tf: {num: [1], den: [1, 1]}}, reference: {constant: 1}, dt: 0.01, duration: 1, channels: {u: {kp: 2}}}
    s: {neutral: pca, reference: {sine: {amplitude: 0.5, frequency: 0.5}}, duration: 0.5, trim: 0.2, dt: 0.02, max_lag: 0.1, channels: {pc1: {pattern: {pc: 1}, kp: 1}}}
YAML
}

fixture_session() {
    fs_out=$1
    fs_bin=${2:-$BF_BIN}
    fixture_config
    rm -f "$fs_out"
    [ -s "$FIXTURE_MVNX" ] ||
        "$BF_TESTS/test_joints" --write-recording "$FIXTURE_MVNX" - 120 \
            >/dev/null || return 1
    "$fs_bin/xsens2h5" -q "$FIXTURE_MVNX" "$fs_out" || return 1
    for fs_stage in ${FIXTURE_STAGES:-euler pca similarity dofrank sim freqresp track}; do
        "$fs_bin/$fs_stage" -q --config "$FIXTURE_CONFIG" "$fs_out" || {
            echo "fixture: $fs_stage failed" >&2
            return 1
        }
    done
}

# Temporary files a stage may leave beside SESSION (there must be none).
fixture_temps() {
    ls -a "$(dirname "$1")" | grep -c -E "^\.$(basename "$1" | sed 's/[.]/[.]/g')\..*\.tmp$"
}
