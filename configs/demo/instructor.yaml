# Demo session "instructor": a synthetic recording of an experienced
# skydiver turning 360 degrees left and right with one turning pattern,
# the instructor's published PC1 (paper Table 1).
name: instructor
subject: ../subjects/default.yaml

synth:
  seed: 11
  label: synthetic instructor
  duration: 120
  turns: {time: 8.0, pause: 1.0, directions: [left, right]}
  # a hovering neutral pose: the default box pose backslides at about 5 m/s
  # with this model; legs 25 degrees less flexed cancel it
  neutral:
    from: box
    edits:
      - {dof: "*Knee.phi", add: 25}
  turning:
    - pattern: {file: ../patterns/published.yaml, name: instructor.PC1, normalize: true}
      kp: 1.0
      kff: 1.0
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
