# Eq. 18, the "Synergy": |alpha| (PC2 - k PC4) when alpha < 0, alpha (PC3 -
# k PC6) otherwise, k = 0.8.
description: "Eq. 18: switched synergy PC2 - 0.8 PC4 / PC3 - 0.8 PC6"
neutral: pca
terms:
  - pattern:
      switch:
        negative: {combo: [{pc: 2}, {pc: 4, weight: -0.8}]}
        positive: {combo: [{pc: 3}, {pc: 6, weight: -0.8}]}
    signal: {sine: {amplitude: 0.5, frequency: 0.2}}
