# Demo session "student": a synthetic recording of a less-skilled skydiver
# turning 360 degrees left and right with many weaker turning patterns
# (his published PC1 and PC6, paper Table 1, and two exploratory ones),
# less accurate control and more variability.
name: student
subject: ../subjects/student.yaml

synth:
  subject: ../subjects/student_truth.yaml      # the truth: a baggier suit, more damping
  air_speed: 50      # the tunnel's air speed (m/s), unknown to the analysis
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

# --- the analysis (every stage's section; --print-config shows all keys) ---
pipeline:
  stages: [xsens2h5, euler, fit, pca, sim, similarity, dofrank, freqresp, track]
xsens2h5: {}
euler: {}
fit:                # calibrate the model (issue 12): the air speed is fitted too
  air_speed: auto
  free: [C_D, C_L, C_M, C_pitch, C_yaw, C_roll, air_speed]
  truth: ../subjects/student_truth.yaml      # replayed for comparison only
pca: {}
similarity: {}      # Sim_n for n = 0..15 and 45 (Eq. 5-7)
sim:
  runs:
    recorded: {recorded: true}
    recorded_subject: {recorded: true, aero: subject}   # the same with the subject file's coefficients (before the fit)
    pc6_animation:
      program:
        neutral: pca
        terms:
          - pattern: {pc: 6}
            signal: {sine: {amplitude: 1.0, frequency: 1.0}}
      duration: 3
      record_segments: true
dofrank:
  runs:
    pc1: {component: 1, top: 12}
freqresp:
  # the published PC6 is weak around the student's mean pose (which turns
  # at 0.23 rad/s): its edits trim only with offsets up to 0.5 rad, within
  # Eq. 15's angle limit; PC6 itself does not trim within it, so its
  # operating point is trimmed with his turning component, PC1
  # (trim_pattern)
  trim_offset_max: 1.5
  plants:                               # Fig. 6, 7, 9: the student's plants and the Sec. 4.3 edits
    pc1: {pattern: {pc: 1}}             # the session's own PC1
    # Sec. 4.3 works on the paper's own PC6 (Table 1, published.yaml, used
    # as published: its norm is 0.76, the edits' "normalised" makes the
    # edited ones unit vectors), which the demo student turns with
    # (synth.turning); the session's PCA does not return it as a component
    pc6: {pattern: {file: ../patterns/published.yaml, name: student.PC6}, trim_pattern: {pc: 1}}
    pc6a:                               # modified torso: tilt instead of axial rotation
      pattern:
        file: ../patterns/published.yaml
        name: student.PC6
        edits:
          - {dof: Lumbar.theta, set: 2.5}
          - {dof: Lumbar.psi, set: 0}
          - {dof: Thorax.theta, set: 0.5}
          - {dof: Thorax.psi, set: 0}
        normalize: true
    pc6b:                               # ergonomic torso (1.5 / 2 deg) and neutral pose (shoulders -35 deg)
      neutral:
        from: pca
        edits:
          - {dof: RightShoulder.psi, add: -35}
          - {dof: LeftShoulder.psi, add: 35}
      pattern:
        file: ../patterns/published.yaml
        name: student.PC6
        edits:
          - {dof: Lumbar.theta, set: 1.5}
          - {dof: Lumbar.psi, set: 0}
          - {dof: Thorax.theta, set: 2}
          - {dof: Thorax.psi, set: 0}
        normalize: true
    pc6c:                               # pc6b and both elbows' flexion x 1.7
      neutral:
        from: pca
        edits:
          - {dof: RightShoulder.psi, add: -35}
          - {dof: LeftShoulder.psi, add: 35}
      pattern:
        file: ../patterns/published.yaml
        name: student.PC6
        edits:
          - {dof: Lumbar.theta, set: 1.5}
          - {dof: Lumbar.psi, set: 0}
          - {dof: Thorax.theta, set: 2}
          - {dof: Thorax.psi, set: 0}
          - {dof: "*Elbow.phi", scale: 1.7}
        normalize: true
track:
  cases:
    pc1_sine:
      neutral: pca
      reference: {sine: {amplitude: 0.5, frequency: 0.1}}
      duration: 30
      metrics_start: 5
      channels:
        pc1: {pattern: {pc: 1}, kp: 0.3, kf: 0.5, limit: {angle: 1.5, rate: 3.5}}
