# Demo session "student": a synthetic recording of a less-skilled skydiver
# turning 360 degrees left and right with many weaker turning patterns
# (his published PC1 and PC6, paper Table 1, and two exploratory ones),
# less accurate control and more variability.
name: student
subject: ../subjects/student.yaml

synth:
  seed: 22
  label: synthetic student
  duration: 120
  # a hovering neutral pose (see instructor.yaml)
  neutral:
    from: box
    edits:
      - {dof: "*Knee.phi", add: 25}
  turns: {time: 10.0, pause: 1.5, directions: [left, right]}
  turning:
    - pattern: {file: ../patterns/published.yaml, name: student.PC1, normalize: true}
      weight: 3
      kp: 0.5
      kff: 0.8
    - pattern: {file: ../patterns/published.yaml, name: student.PC6, normalize: true}
      weight: 1.5
      kp: 0.5
      kff: 0.8
    - pattern: {dofs: {RightShoulder.psi: 30, LeftShoulder.psi: 30, RightElbow.phi: 10, LeftElbow.phi: -10}, normalize: true}
      weight: 1
      kp: 0.3
      kff: 0.7
    - pattern: {dofs: {Neck.psi: 30, Lumbar.psi: 10, Thorax.psi: 10, LeftKnee.phi: 15}, normalize: true}
      weight: 1
      kp: 0.3
      kff: 0.7
  variability: {amplitude: 2.0, gain_spread: 0.3}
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
