# Eq. 8 with a named mask: PC1 engaging only the head (Neck joint) and the
# hips ("84 % of the yaw rate profile is reconstructed by engaging only the
# head and the hips").  For the hips alone use dofs: ["*Hip.*"].
description: "Eq. 8: PC1 engaging only the head and the hips"
neutral: pca
terms:
  - pattern: {pc: 1, mask: {dofs: ["Head", "*Hip.*"]}}
    signal: {recorded: 1}
