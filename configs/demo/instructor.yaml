# Demo session "instructor": a synthetic recording of an experienced
# skydiver turning 360 degrees left and right with one turning pattern,
# the instructor's published PC1 (paper Table 1), in turbulent air, with
# his fall-rate, stopping and position-holding loops at work (his PCA
# has four components above 1 % of the variance, the paper 4-8).
name: instructor
subject: ../subjects/default.yaml

synth:
  subject: ../subjects/instructor_truth.yaml   # the truth that flies (issue 12)
  air_speed: 48      # the tunnel's air speed (m/s), a known setting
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
    gain: 0.8
  # the tunnel air is not still: gusts push him off the centre and change
  # his fall rate, so the position and fall-rate loops work all the time
  # (the paper's other objectives: "keeping distance from all tunnel
  # walls, keeping constant altitude")
  turbulence: {horizontal: 0.2, vertical: 0.5, correlation: 1.0}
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
fit:                # calibrate the model (issue 12); the analysis does not know the truth
  air_speed: 48      # the tunnel's, known (m/s)
  truth: ../subjects/instructor_truth.yaml   # replayed for comparison only
pca: {}
similarity: {}      # Sim_n for n = 0..15 and 45 (Eq. 5-7)
sim:
  runs:
    recorded: {recorded: true}          # model validation: replay, compare yaw rate
    recorded_subject: {recorded: true, aero: subject}   # the same with the subject file's coefficients (before the fit)
    pc1_sine:                           # PC1 alone, 1.2 sin(2 pi 0.2 t): orbits (Fig. 5)
      program:
        neutral: pca
        terms:
          - pattern: {pc: 1}
            signal: {sine: {amplitude: 1.2, frequency: 0.2}}
      duration: 30
    eq10_anti_orbit:                    # Eq. 10: PC4 in anti-phase against orbiting
      program: ../programs/eq10_anti_orbit.yaml
      duration: 30
    pc1_animation:                      # Eq. 4 (A = 1 rad, f = 1 Hz), segments for the stick figure
      program: ../programs/eq04_animation.yaml
      duration: 3
      record_segments: true
dofrank:
  runs:
    pc1: {component: 1, top: 12}                              # Eq. 8, m = 1..12
    head_and_hips: {component: 1, engage: ["Neck.*", "*Hip.*"]}
    pc1_without_head: {component: 1, exclude: ["Neck.*"]}
freqresp:
  plants:                               # Fig. 6, in both formulations of the angular momentum
    pc1: {pattern: {pc: 1}, uncertainty: 2}                   # the paper's (rigid, the default): flat, then about -20 dB/decade; margins across the fit's uncertainty
    pc1_full: {pattern: {pc: 1}, momentum: full}              # companion figure: the pelvis counter-rotates
track:
  cases:
    pc1_sine:                           # Eq. 13-14 on the instructor's PC1
      neutral: pca
      reference: {sine: {amplitude: 0.5, frequency: 0.1}}
      duration: 30
      metrics_start: 5
      channels:
        pc1: {pattern: {pc: 1}, kp: 0.3, kf: 0.5, limit: {angle: 1.5, rate: 3.5}}
