# Eq. 17, the "Superposition": PC1 plus the switched pair PC2 / PC3.  This
# is the open-loop (feed-forward) part for the reference of Eq. 12,
# Omega_ref = 3.5 sin(2 pi 0.2 t):
#   alpha_1  = 0.15 Omega_ref            (feed-forward of Eq. 13)
#            = 0.525 sin(2 pi 0.2 t)
#   alpha_23 = 0.16 dOmega_ref/dt        (Eq. 16)
#            = 0.16 * 3.5 * 2 pi 0.2 cos(2 pi 0.2 t) = 0.70372 sin(2 pi 0.2 t + pi/2)
# The closed loop (the proportional part of Eq. 13) is the track stage's.
description: "Eq. 17: PC1 with the switched pair PC2/PC3, feed-forward signals of Eq. 13 and 16"
neutral: pca
terms:
  - pattern: {pc: 1}
    signal: {sine: {amplitude: 0.525, frequency: 0.2}}
  - pattern:
      switch:
        negative: {pc: 2}
        positive: {pc: 3}
    signal: {sine: {amplitude: 0.7037167544041137, frequency: 0.2, phase: 1.5707963267948966}}
