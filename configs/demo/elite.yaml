# Demo session "elite": a synthetic recording of an elite skydiver turning
# 360 degrees left and right fast: PC1 in closed loop plus the sign-switched
# pair PC2/PC3 driven by the reference's rate of change (the paper's
# Superposition, Eq. 16-17; Table 2 patterns).
name: elite
subject: ../subjects/default.yaml

synth:
  subject: ../subjects/elite_truth.yaml        # the truth: full formulation, less damping
  lag: 0.08          # the flown pose lags the recorded joint angles (s)
  air_speed: 60      # the tunnel's air speed (m/s), a known setting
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

# --- the analysis (every stage's section; --print-config shows all keys) ---
pipeline:
  stages: [xsens2h5, euler, fit, pca, sim, similarity, dofrank, freqresp, track]
xsens2h5: {}
euler: {}
fit:                # calibrate the model (issue 12) across a model mismatch
  air_speed: 60
  momentum: rigid    # the paper's formulation (the default), no lag: not the truth's
  truth: ../subjects/elite_truth.yaml        # replayed for comparison only
pca: {}
similarity: {}      # Sim_n for n = 0..15 and 45 (Eq. 5-7)
sim:
  runs:
    recorded: {recorded: true}
    recorded_subject: {recorded: true, aero: subject}   # the same with the subject file's coefficients (before the fit)
    pc1_animation:
      program: ../programs/eq04_animation.yaml
      duration: 3
      record_segments: true
dofrank:
  runs:
    pc1: {component: 1, top: 12}
freqresp:
  plants:                               # Fig. 10, 15 (published Table 2 patterns)
    pc1: {pattern: {file: ../patterns/published.yaml, name: elite.PC1}}
    pc2_pc3:                            # Eq. 11
      pattern:
        switch:
          negative: {file: ../patterns/published.yaml, name: elite.PC2}
          positive: {file: ../patterns/published.yaml, name: elite.PC3}
track:                                  # Fig. 13, 14 (configs/track/README.md: gains for our model)
  cases:
    eq14_pc1_only:
      neutral: box
      reference: {sine: {amplitude: 0.41, frequency: 0.2}}
      duration: 20
      metrics_start: 5
      channels:
        pc1: {pattern: {file: ../patterns/published.yaml, name: elite.PC1}, kp: 5, kf: 1.28, limit: {angle: 1.5, rate: 3.5}}
    eq17_superposition:
      neutral: box
      reference: {sine: {amplitude: 0.41, frequency: 0.2}}
      duration: 20
      metrics_start: 5
      channels:
        pc1: {pattern: {file: ../patterns/published.yaml, name: elite.PC1}, kp: 5, kf: 1.28, limit: {angle: 1.5, rate: 3.5}}
        pc23:
          pattern:
            switch:
              negative: {file: ../patterns/published.yaml, name: elite.PC2}
              positive: {file: ../patterns/published.yaml, name: elite.PC3}
          kd: 1.37
          limit: {angle: 1.5, rate: 3.5}
