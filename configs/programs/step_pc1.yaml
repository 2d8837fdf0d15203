# Section 2.3.2, item 2: a step input, pose_i(t) = N_pose + A PC_i for t > 0
# (the trim settles in the neutral pose first, then the pattern is engaged).
description: "Step of 1 rad on PC1 (the movement pattern with dimensions)"
neutral: pca
terms:
  - pattern: {pc: 1}
    signal: {step: {amplitude: 1.0, at: 0.0}}
