# Paper Section 4.4, Eq. 12-15: the Elite Skydiver tracks the yaw-rate
# profile Omega_ref = 3.5 sin(2 pi 0.2 t) with PC1 alone (Eq. 14), under a
# proportional + feed-forward controller (Eq. 13) and the actuation limits
# |alpha_1| <= 1.5 rad, |d alpha_1/dt| <= 3.5 rad/s (Eq. 15).  Patterns are
# the published Table 2 PCs around the default box pose, so the cases need
# no session analysis (any session file will do).
#
#   track --config configs/track/elite_eq14.yaml SESSION.h5
#
# Two cases (see configs/track/README.md for the numbers):
#  eq14_paper       the paper's reference and gains (2.5, 0.15) verbatim.
#                   Our model's PC1 plant is weaker than the paper's (static
#                   gain 0.78 rad/s per rad, 0.61 at 1.5 rad, against about
#                   1/0.15 = 6.7 implied by the paper's feed-forward), so
#                   PC1 within |alpha| <= 1.5 rad turns at most ~1.4 rad/s:
#                   the 3.5 rad/s reference saturates the loop.
#  eq14_normalised  the same loop in our model's units: reference and gains
#                   rescaled by the ratio of static gains, lambda = 6.7 /
#                   0.78 = 8.5 (amplitude 3.5 / 8.5 = 0.41 rad/s, kf = 1/G0 =
#                   1.28), kp lowered from 2.5 lambda = 21 (which, with our
#                   plant's lag, drives a rate-limited oscillation) to 5.
track:
  cases:
    eq14_paper:
      description: "Eq. 13-15: PC1 only, the paper's reference and gains"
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
    eq14_normalised:
      description: "Eq. 13-15: PC1 only, reference and gains normalised to our plant's static gain"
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
