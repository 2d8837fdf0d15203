# Paper Section 4.4, Eq. 16-17, the "Superposition": the loop of Eq. 13-14
# on PC1 plus a feed-forward of d Omega_ref/dt (Eq. 16) through the
# sign-switched pair PC2 / PC3 (|alpha_23| PC2 when alpha_23 < 0, alpha_23
# PC3 otherwise), both channels under the limits of Eq. 15.  Compare with
# configs/track/elite_eq14.yaml (same reference, same PC1 channel).
#
#   track --config configs/track/elite_eq17.yaml SESSION.h5
#
#  eq17_paper       the paper's gains (2.5, 0.15, 0.16) and reference.
#  eq17_normalised  reference and gains rescaled by lambda = 8.5, the ratio
#                   of the paper's PC1 static gain to ours (README.md):
#                   kd = 0.16 lambda = 1.37.
track:
  cases:
    eq17_paper:
      description: "Eq. 16-17: PC1 closed loop + PC2/PC3 feed-forward, the paper's reference and gains"
      neutral: box
      reference: {sine: {amplitude: 3.5, frequency: 0.2}}
      duration: 20
      metrics_start: 5
      channels:
        pc1:
          pattern: {file: ../patterns/published.yaml, name: elite.PC1}
          kp: 2.5
          kf: 0.15
          limit: {angle: 1.5, rate: 3.5}
        pc23:
          pattern:
            switch:
              negative: {file: ../patterns/published.yaml, name: elite.PC2}
              positive: {file: ../patterns/published.yaml, name: elite.PC3}
          kd: 0.16
          limit: {angle: 1.5, rate: 3.5}
    eq17_normalised:
      description: "Eq. 16-17: superposition, reference and gains normalised to our plant's static gain"
      neutral: box
      reference: {sine: {amplitude: 0.41, frequency: 0.2}}
      duration: 20
      metrics_start: 5
      channels:
        pc1:
          pattern: {file: ../patterns/published.yaml, name: elite.PC1}
          kp: 5
          kf: 1.28
          limit: {angle: 1.5, rate: 3.5}
        pc23:
          pattern:
            switch:
              negative: {file: ../patterns/published.yaml, name: elite.PC2}
              positive: {file: ../patterns/published.yaml, name: elite.PC3}
          kd: 1.37
          limit: {angle: 1.5, rate: 3.5}
