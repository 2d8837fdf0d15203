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
t_done
