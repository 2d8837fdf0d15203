# Eq. 8: engage only the 6 DOFs of PC1 with the largest |PC1[k]|; every
# other DOF stays at the neutral pose.  Driven by PC1's recorded control
# signal, as in the paper's Fig. 4 (bottom).
description: "Eq. 8: PC1 restricted to its 6 dominant DOFs, recorded control signal 1"
neutral: pca
terms:
  - pattern: {pc: 1, mask: {top: 6}}
    signal: {recorded: 1}
