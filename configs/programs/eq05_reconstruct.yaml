# Eq. 5: the first n components driven by their own recorded control
# signals reconstruct the manoeuvre; n = 9 gave Sim_9 = 0.87 for the
# Student.  last: 45 gives back the recorded pose exactly (up to the
# low-pass filter; lowpass: 0 switches it off).
description: "Eq. 5: PC1..PC9 with their recorded control signals"
neutral: pca
terms:
  - reconstruct: {first: 1, last: 9, lowpass: 10}
