# Eq. 4: animate one movement component with a sine,
#   pose_i(t) = N_pose + A sin(2 pi f t) PC_i,  A = 1 rad, f = 1 Hz.
description: "Eq. 4: PC1 animated by a 1 rad, 1 Hz sine around the session's neutral pose"
neutral: pca
terms:
  - pattern: {pc: 1}
    signal: {sine: {amplitude: 1.0, frequency: 1.0}}
