# schema/dofrank.yaml - what stage `dofrank` writes (paper Section 2.4.4,
# Eq. 8; the head-and-hips and without-the-head subsets of Section 4.1).
# N = frames of /pca/time; J = flights of a run (top m: m = 1..top; a
# subset: 1).  The group also carries the provenance attributes.

group: /dofrank
producer: dofrank
reads:
  - /pca/neutral_pose
  - /pca/pc
  - /pca/control_signals
  - /pca/time
  - subject file (root key `subject`; its canonical YAML is in the config hash)

config:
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
        engage: [globs]  only these DOFs (absent = all)
        exclude: [globs] minus these DOFs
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
    type: integer [1, 256]
    default: 2
    meaning: Simulations run in parallel.

datasets:
  - path: /dofrank/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame times (copied from /pca/time); dimension scale "time".
  - path: /dofrank/reference
    shape: [N]
    dtype: float64
    units: rad/s
    dims: [time]
    meaning: Omega_45, the flight of the exact recorded pose, against which every Sim is computed.
  - path: /dofrank/<name>/m
    shape: [J]
    dtype: int64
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
    shape: [top or engaged count]
    dtype: string
    meaning: >
      Top runs: the DOFs in rank order (flight m engages the first m).
      Subsets: the engaged DOFs in canonical order.

attributes:
  - path: /dofrank@err_0
    dtype: float64
    units: rad
    meaning: Err_0 = sum_k |Omega_45(k)| dt.
  - path: /dofrank@dt
    dtype: float64
    units: s
    meaning: The integration step.
  - path: /dofrank@trim
    dtype: float64
    units: s
    meaning: Trim time used.
  - path: /dofrank/<name>@component
    dtype: float64
    meaning: The component flown (1-based).
  - path: /dofrank/<name>@kind
    dtype: string
    meaning: '"top" (ranked sweep) or "subset".'
