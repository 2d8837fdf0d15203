# Eq. 10: PC4 added in anti-phase to PC1 prevents orbiting,
#   pose(t) = N_pose + 1.2 sin(w t) PC1 + 0.8 sin(w t + pi) PC4,
#   w = 2 pi 0.2 rad/s.
description: "Eq. 10: PC1 turning with PC4 in anti-phase against orbiting"
neutral: pca
terms:
  - pattern: {pc: 1}
    signal: {sine: {amplitude: 1.2, frequency: 0.2}}
  - pattern: {pc: 4}
    signal: {sine: {amplitude: 0.8, frequency: 0.2, phase: 3.141592653589793}}
