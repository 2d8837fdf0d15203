#!/bin/sh
# install: `make install` into a staging root puts every stage, the plot
# scripts, the schema and the configs in place, and the installed copies
# work without the build tree: stages from PATH, draw.sh finding bfq and
# stickfig on PATH, pipeline.sh answering --help.
. tests/lib.sh
BF_TESTS=${BF_TESTS:-build/tests}
R=$(cd "$T" && pwd)/root
P=$R/usr
t_ok "make install (DESTDIR, PREFIX=/usr)" make -s install DESTDIR="$R" PREFIX=/usr
for b in xsens2h5 euler fit pca sim similarity dofrank freqresp track synth bfq h5check stickfig; do
    t_true "bin/$b installed, executable" [ -x "$P/bin/$b" ]
done
t_true "plot scripts installed" [ -x "$P/share/bodyflight/plots/draw.sh" -a -f "$P/share/bodyflight/plots/bode.gp" -a -f "$P/share/bodyflight/plots/neutral.gp" ]
t_true "pipeline.sh installed" [ -x "$P/share/bodyflight/pipeline.sh" ]
t_true "schema installed" [ -f "$P/share/bodyflight/schema/session.yaml" -a -f "$P/share/bodyflight/schema/freqresp.yaml" ]
t_true "demo configs installed" [ -f "$P/share/bodyflight/configs/demo/instructor.yaml" -a -f "$P/share/bodyflight/configs/subjects/default.yaml" ]
t_ok "an installed stage runs" "$P/bin/freqresp" --version
t_grep "... and says its version" "^freqresp \(bodyflight [0-9]+\.[0-9]+\.[0-9]+\)$" "$T_LOG"

# the installed tools, away from the build tree
S=$T/s.h5
t_ok "make a session" "$BF_TESTS/test_pca_stages" --make-session "$S" 12 60
t_ok "installed pca from PATH" env PATH="$P/bin:$PATH" pca "$S"
t_ok "installed draw.sh, tools from PATH" env -u BF_BIN PATH="$P/bin:$PATH" "$P/share/bodyflight/plots/draw.sh" "$S" "$T/fig"
t_true "... drew the PCA figure" [ -s "$T/fig/pca.png" -a -s "$T/fig/pca.pdf" ]
t_true "... and the stick figure (installed stickfig)" [ -s "$T/fig/stickfig_pc1.gif" ]
printf 'freqresp:\n  amplitudes: [0.3]\n  omega: [0.5, 1, 2]\n  plants:\n    L: {tf: {num: [24], den: [1, 6, 11, 6]}}\n' >"$T/tf.yaml"
t_ok "installed freqresp on a new session" "$P/bin/freqresp" --config "$T/tf.yaml" "$T/tf.h5"
t_ok "installed h5check with the installed schema" "$P/bin/h5check" "$T/tf.h5" "$P/share/bodyflight/schema"
t_ok "installed pipeline.sh --help" "$P/share/bodyflight/pipeline.sh" --help
t_grep "... shows the usage" "pipeline.sh \[-j N\]" "$T_LOG"
t_done
