# Demo session "elite": a synthetic recording of an elite skydiver turning
# 360 degrees left and right fast: PC1 in closed loop plus the sign-switched
# pair PC2/PC3 driven by the reference's rate of change (the paper's
# Superposition, Eq. 16-17; Table 2 patterns).
name: elite
subject: ../subjects/default.yaml

synth:
  seed: 33
  label: synthetic elite skydiver
  duration: 120
  # a hovering neutral pose (see instructor.yaml)
  neutral:
    from: box
    edits:
      - {dof: "*Knee.phi", add: 25}
  turns: {time: 5.0, pause: 0.5, directions: [left, right]}
  turning:
    - pattern: {file: ../patterns/published.yaml, name: elite.PC1, normalize: true}
      kp: 1.5
      kff: 1.0
  superposition:
    pattern:
      switch:
        negative: {file: ../patterns/published.yaml, name: elite.PC2, normalize: true}
        positive: {file: ../patterns/published.yaml, name: elite.PC3, normalize: true}
    gain: 0.16
  variability: {amplitude: 0.7}
  fall_rate:
    pattern:
      dofs: {RightKnee.phi: 20, LeftKnee.phi: 20, RightHip.phi: 10, LeftHip.phi: 10}
      normalize: true
    gain: 0.1
  stop:
    pattern:
      dofs: {RightShoulder.theta: 20, LeftShoulder.theta: -20, RightElbow.phi: 25, LeftElbow.phi: 25}
      normalize: true
    gain: 0.05
  hold:
    forward:
      pattern: {dofs: {RightHip.phi: 15, LeftHip.phi: 15, Lumbar.phi: -10}, normalize: true}
    side:
      pattern: {dofs: {RightShoulder.theta: 15, LeftShoulder.theta: 15}, normalize: true}
    kp: 0.05
    kd: 0.4
