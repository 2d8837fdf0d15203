# Eq. 11: one signal, two patterns: |alpha| PC2 when alpha < 0 (right
# turns), alpha PC3 otherwise (left turns), driven by a sine.
description: "Eq. 11: sign-switched pair PC2 / PC3 driven by a sine"
neutral: pca
terms:
  - pattern:
      switch:
        negative: {pc: 2}
        positive: {pc: 3}
    signal: {sine: {amplitude: 0.5, frequency: 0.2}}
