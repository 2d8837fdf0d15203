# schema/dofrank.yaml - what stage `dofrank` writes (paper Section 2.4.4,
# Eq. 8; the head-and-hips and without-the-head subsets of Section 4.1).
# N = frames of /pca/time; J = flights of a run (top m: m = 1..top; a
# subset: 1); K = DOFs listed in a run's dofs (a top run: top, = J; a
# subset: the engaged DOFs).  The group also carries the provenance
# attributes.
stage: dofrank
group: /dofrank
meaning: Similarity of one movement component flown with a subset of its
  DOFs, ranked by |PC_i[k]| or named (Eq. 8).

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
  runs.<name>.aero:
    type: auto, subject or fit
    default: the section's aero
    meaning: The coefficients this one flies (as aero).
  runs:
    type: map (run name -> run)
    default: {pc1: {component: 1, top: 10}}
    meaning: >
      Named runs; a name is letters, digits, '_', '-', '.' (not
      'reference' or 'time').  Each run flies component `component`
      (1-based) with its recorded control signal, engaging a subset of its
      DOFs (Eq. 8: pose[k] = N_pose[k] + alpha_i PC_i[k] for engaged k,
      N_pose[k] otherwise):
        top: M           ranked sweep: the m DOFs of largest |PC_i[k]|,
                         m = 1..M (ties: lower DOF index first)
        engage: [DOF selectors]  only these DOFs (absent = all)
        exclude: [DOF selectors] minus these DOFs (labels, joints,
                                  globs, Head = Neck, Abdomen = Lumbar)
      Example: {pc1: {component: 1, top: 10},
                head_and_hips: {component: 1, engage: ["Neck.*", "*Hip.*"]},
                pc1_no_head: {component: 1, exclude: ["Neck.*"]}}
  substeps:
    type: integer [1, 1000]
    default: 1
    meaning: RK4 steps per frame interval.
  trim:
    type: number [0, 3600]
    default: 20
    units: s
    meaning: Seconds each flight holds its t = 0 pose before the run.
  threads:
    type: integer [0, 1024]
    default: 0
    meaning: Simulations run in parallel; 0 = all cores.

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
    meaning: Err_0 = sum_k |Omega_45(k)| dt.
  - name: dt
    dtype: float64
    units: s
    meaning: The integration step.
  - name: trim
    dtype: float64
    units: s
    meaning: Trim time used.

datasets:
  - path: /dofrank/aero_coefficients
    shape: [6]
    dtype: float64
    units: "1"
    optional: true
    meaning: The coefficients flown, C_D, C_L, C_M, C_pitch, C_yaw, C_roll
      (the subject file's or /fit's, attribute aero).
  - path: /dofrank/aero_moment_bias
    shape: [3]
    dtype: float64
    units: N m
    optional: true
    meaning: The constant body-frame moment flown (B axes; 0 unless the
      subject file or /fit has one).
  - path: /dofrank/<name>/aero_coefficients
    shape: [6]
    dtype: float64
    units: "1"
    optional: true
    meaning: The coefficients flown, C_D, C_L, C_M, C_pitch, C_yaw, C_roll
      (the subject file's or /fit's, attribute aero).
  - path: /dofrank/<name>/aero_moment_bias
    shape: [3]
    dtype: float64
    units: N m
    optional: true
    meaning: The constant body-frame moment flown (B axes; 0 unless the
      subject file or /fit has one).
  - path: /dofrank/<name>/reference
    shape: [N]
    dtype: float64
    units: rad/s
    optional: true
    attributes:
      - {name: err_0, dtype: float64, units: rad, meaning: "Err_0 of this
          reference (Eq. 7)."}
    meaning: Written when the run flies other coefficients than the
      section (runs.<name>.aero) - Omega_45 flown with the run's
      coefficients, against which its Sim is computed.
  - path: /dofrank/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame times (copied from /pca/time); dimension scale "time".
  - path: /dofrank/reference
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    meaning: Omega_45, the flight of the exact recorded pose, against which every Sim is computed.
  - path: /dofrank/<name>/m
    shape: [J]
    dtype: int64
    units: "1"
    meaning: Number of DOFs engaged in each flight of the run.
  - path: /dofrank/<name>/sim
    shape: [J]
    dtype: float64
    units: "1"
    meaning: Sim = 1 - Err / Err_0 against /dofrank/reference (Eq. 6-7).
  - path: /dofrank/<name>/err
    shape: [J]
    dtype: float64
    units: rad
    meaning: Err = sum_k |Omega_45(k) - Omega(k)| dt (Eq. 6).
  - path: /dofrank/<name>/omega
    shape: [J, N]
    dtype: float64
    units: rad/s
    meaning: Simulated yaw rate of each flight at the frames.
  - path: /dofrank/<name>/dofs
    shape: [K]
    dtype: string
    meaning: >
      Top runs: the DOFs in rank order (flight m engages the first m).
      Subsets: the engaged DOFs in canonical order.

groups:
  - path: /dofrank/<name>
    meaning: One run (config key runs.<name>), its J flights.
    attributes:
      - name: aero
        dtype: string
        optional: true
        meaning: Where the coefficients flown came from - subject or fit
          (aero_coefficients); absent in sessions written before the
          setting existed.
      - name: component
        dtype: float64
        meaning: The component flown (1-based).
      - name: kind
        dtype: string
        meaning: '"top" (ranked sweep) or "subset".'
