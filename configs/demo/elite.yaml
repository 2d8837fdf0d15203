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
  # the turning part of the published PC1 (part: antisymmetric; cosine
  # 0.972 with the table).  The table's small symmetric part makes left
  # and right turns unequal (0.90 against -1.02 rad/s per rad at 0.2 rad
  # in the truth); with the superposition it shifted the recording's mean
  # pose by 0.24 rad of PC1, and the mean pose, the neutral of every
  # plant, turned at 0.20 rad/s (no trim within 0.3 rad; PC2 and PC3 then
  # turned the same way).  With the turning part it turns at 0.016 rad/s.
  turning:
    - pattern: {file: ../patterns/published.yaml, name: elite.PC1, part: antisymmetric, normalize: true}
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
    # a side slide that does not turn: the legs swing to one side (hip
    # abduction on one side, adduction on the other) with the hip flexion
    # that cancels its yaw.  Identified on the truth (synth -v): yaw -0.25
    # rad/s, side 0.88 m/s^2 per rad.  The arms' side hold used before
    # (shoulders theta) turned the body at -3.7 rad/s per rad, so the
    # turning pattern spent most of its travel cancelling it and PC1 alone
    # no longer reproduced the turns (Sim_1 0.02).
    side:
      pattern: {dofs: {RightHip.theta: 10, LeftHip.theta: 10, RightHip.phi: 13.7, LeftHip.phi: -13.7}, normalize: true}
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
    # turning authority (issue 13): the elite's published patterns held at
    # Eq. 15's angle limit (1.5 rad) around his own neutral pose;
    # final_yaw_rate is the sustained turn rate
    authority_pc1:
      program:
        neutral: pca
        terms:
          - pattern: {file: ../patterns/published.yaml, name: elite.PC1}
            signal: {step: {amplitude: 1.5, rise: 0.5}}
      duration: 20
    authority_pc2:
      program:
        neutral: pca
        terms:
          - pattern: {file: ../patterns/published.yaml, name: elite.PC2}
            signal: {step: {amplitude: 1.5, rise: 0.5}}
      duration: 20
    authority_pc3:
      program:
        neutral: pca
        terms:
          - pattern: {file: ../patterns/published.yaml, name: elite.PC3}
            signal: {step: {amplitude: 1.5, rise: 0.5}}
      duration: 20
dofrank:
  runs:
    pc1: {component: 1, top: 12}
freqresp:
  plants:                               # Fig. 10, 15 (published Table 2 patterns)
    pc1: {pattern: {file: ../patterns/published.yaml, name: elite.PC1}}
    pc2: {pattern: {file: ../patterns/published.yaml, name: elite.PC2}}   # Fig. 11: one direction each,
    pc3: {pattern: {file: ../patterns/published.yaml, name: elite.PC3}}   # non-minimum phase in the paper
    pc2_pc3:                            # Eq. 11
      pattern:
        switch:
          negative: {file: ../patterns/published.yaml, name: elite.PC2}
          positive: {file: ../patterns/published.yaml, name: elite.PC3}
track:                                  # Fig. 13, 14 around the elite's own (trimmed) neutral pose
  # The paper's gains (Eq. 13, 16: kp 2.5, kf 0.15, kd 0.16 for a 3.5 rad/s
  # reference) in their proportions, scaled for our plant: our elite PC1
  # turns about 9 times less per rad than the paper's feed-forward 0.15
  # implies (-2.4 dB = 0.76 rad/s per rad at 0.1 rad/s; 1 / (0.15 x 0.76)
  # = 8.8), so the reference is 3.5 / 10 rad/s, which keeps about the
  # paper's feed-forward angles, and the gains are 4 x the paper's: the
  # largest of 2, 4, 6, 8 x with which neither case saturates Eq. 15's
  # limits more than 20 % of the time (4 x: 1.4 % and 15.3 %; 6 x: the
  # Superposition 75.8 %; measured on this demo with `track`, issue 13).
  cases:
    eq14_pc1_only:
      reference: {sine: {amplitude: 0.35, frequency: 0.2}}
      duration: 20
      metrics_start: 5
      channels:
        pc1: {pattern: {file: ../patterns/published.yaml, name: elite.PC1}, kp: 10, kf: 0.6, limit: {angle: 1.5, rate: 3.5}}
    eq17_superposition:
      reference: {sine: {amplitude: 0.35, frequency: 0.2}}
      duration: 20
      metrics_start: 5
      channels:
        pc1: {pattern: {file: ../patterns/published.yaml, name: elite.PC1}, kp: 10, kf: 0.6, limit: {angle: 1.5, rate: 3.5}}
        pc23:
          pattern:
            switch:
              negative: {file: ../patterns/published.yaml, name: elite.PC2}
              positive: {file: ../patterns/published.yaml, name: elite.PC3}
          kd: 0.64
          limit: {angle: 1.5, rate: 3.5}
