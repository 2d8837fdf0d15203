# schema/similarity.yaml - what stage `similarity` writes (paper Section
# 2.4.3, Eq. 5-7).  N = frames of /pca/time, C = entries of the n list,
# F = flights (C, or C + 1 when 45 is not listed: the reference flight).
# The group also carries the provenance attributes of every stage group.
stage: similarity
group: /similarity
meaning: Similarity of the flights of the first n movement components to the
  flight of the recorded pose (Sim_n, Err_n).

reads:
  - /pca/neutral_pose
  - /pca/pc
  - /pca/control_signals
  - /pca/time
  - /fit/coefficients      # aero fit (issue 12)
  - /fit/coefficient_names
  - subject file (root key `subject`; its canonical YAML is in the config hash)

config:
  aero:
    type: auto, subject or fit
    default: auto
    meaning: The aerodynamic coefficients flown - subject, the subject
      file's; fit, the calibration in /fit (stage fit); auto, fit when the
      session has /fit, else subject.  A new /fit reruns the stage.
  n:
    type: list of integers [0, 45], each once
    default: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 45]
    meaning: Numbers of leading components flown, pose_n = N_pose + sum_{i<=n} alpha_i PC_i (Eq. 5).
  substeps:
    type: integer [1, 1000]
    default: 1
    meaning: RK4 steps per frame interval (dt = mean frame interval / substeps; 1/240 s for Xsens).
  trim:
    type: number [0, 3600]
    default: 20
    units: s
    meaning: Seconds each flight holds its t = 0 pose before the run (model.md 4).
  threads:
    type: integer [0, 1024]
    default: 0
    meaning: Simulations run in parallel (each its own simulator); 0 = all cores.

attributes:
  - name: aero
    dtype: string
    optional: true
    meaning: Where the coefficients flown came from - subject or fit
      (aero_coefficients); absent in sessions written before the setting
      existed.
  - name: err_0
    dtype: float64
    units: rad
    meaning: Err_0 = sum_k |Omega_45(k)| dt (Eq. 7).
  - name: dt
    dtype: float64
    units: s
    meaning: The integration step.
  - name: trim
    dtype: float64
    units: s
    meaning: Trim time used.
  - name: definition
    dtype: string
    meaning: Eq. 6-7 as computed, in words.

datasets:
  - path: /similarity/aero_coefficients
    shape: [6]
    dtype: float64
    units: "1"
    optional: true
    meaning: The coefficients flown, C_D, C_L, C_M, C_pitch, C_yaw, C_roll
      (the subject file's or /fit's, attribute aero).
  - path: /similarity/aero_moment_bias
    shape: [3]
    dtype: float64
    units: N m
    optional: true
    meaning: The constant body-frame moment flown (B axes; 0 unless the
      subject file or /fit has one).
  - path: /similarity/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame times (copied from /pca/time); dimension scale "time".
  - path: /similarity/n
    shape: [C]
    dtype: int64
    units: "1"
    meaning: The component counts n, in config order.
  - path: /similarity/sim
    shape: [C]
    dtype: float64
    units: "1"
    attributes:
      - name: sim_neutral_simulated
        dtype: float64
        units: "1"
        meaning: 1 - sum|Omega_45 - Omega_neutral| dt / Err_0 with the simulated neutral-pose flight (NaN if n = 0 not listed).
    meaning: >
      Sim_n = 1 - Err_n / Err_0 (Eq. 7).  Sim_45 = 1 exactly; Sim_0 = 0
      exactly (Eq. 7 defines Err_0 as the error of not manoeuvring).  NaN
      when Err_0 = 0.
  - path: /similarity/err
    shape: [C]
    dtype: float64
    units: rad
    meaning: Err_n = sum_k |Omega_45(k) - Omega_n(k)| dt (Eq. 6); for n = 0, Err_0 = sum_k |Omega_45(k)| dt.
  - path: /similarity/omega
    shape: [C, N]
    dtype: float32
    units: rad/s
    scales: [~, time]
    meaning: >
      Omega_n(t), the simulated yaw rate of pose_n at each frame (row 0 of
      n = 0 is the flight of the constant neutral pose, which need not be
      zero: the mean pose may turn).  omega[k] is sampled after k frame
      intervals, k = 0 right after the trim.  float32 (relative error <=
      2^-24, <= 4.8e-7 rad/s below 8 rad/s, far below the simulator's own
      integration error); Sim_n is computed from the unrounded flights.
  - path: /similarity/reference
    shape: [N]
    dtype: float32
    units: rad/s
    scales: [time]
    meaning: Omega_45, the flight of the exact recorded pose (all 45
      components), always stored; float32 like omega.
  - path: /similarity/trim_settled
    shape: [F]
    dtype: int64
    units: "1"
    meaning: 1 if each flight's trim settled (dyn_trim), in the order of n; the last entry is the reference flight when 45 is not listed.
