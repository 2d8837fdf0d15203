# schema/sim.yaml - what stage `sim` writes into the session file: one
# group per simulation run named in the config (sim.runs.<run>).
# N = samples of a run = round(duration / dt) + 1 (t = 0 included, after
# the trim).  Inertial frame: x north, y west, z up (model.md 2); body
# frame B = pelvis segment frame (X lateral, Y ventral, Z cranial).
# The group /sim carries the provenance attributes of every stage group
# (program, version, config, config_hash, inputs, complete).

group: /sim
producer: sim
reads:
  - /pca/pc                # programs using pc: patterns (and neutral: pca/auto)
  - /pca/neutral_pose      # neutral: pca (auto when present)
  - /pca/control_signals   # recorded control signals, reconstruct terms
  - /pca/time
  - /euler/angles          # runs replaying the recorded joint angles
  - /euler/time
  - /euler/yaw_rate        # runs with validate: true (recorded: true)
  - "file:<program or pattern file>"   # files a program reads

config:
  # top level of the session config, shared with other stages:
  subject:
    type: path
    default: null
    meaning: Subject file (configs/subjects/); absent = the built-in
      default subject (the values of configs/subjects/default.yaml).
  # section sim:
  runs:
    type: map (run name -> run settings)
    default: {recorded: {recorded: true}}
    meaning: Simulations to fly, each written under /sim/<run>.  Run names
      may not contain '/' or start with '.'.
  runs.<run>.program:
    type: pose program (mapping) or path of a program file
    meaning: The pose program (configs/README.md "Pose programs");
      required unless recorded is true.
  runs.<run>.recorded:
    type: bool
    default: false (true for the implicit run)
    meaning: Replay the session's own joint angles (/euler/angles, cubic
      Hermite, zero-phase low-pass 10 Hz) instead of a program, and
      validate against the measured yaw rate.
  runs.<run>.validate:
    type: bool
    default: the value of recorded
    meaning: Compare the simulated yaw rate with /euler/yaw_rate at the
      same recording times and report the RMS difference.
  runs.<run>.duration:
    type: number >= 0
    default: 0
    units: s
    meaning: Simulated time after the trim; 0 = to the end of the recording
      for programs replaying recorded data, else 30 s.
  runs.<run>.dt:
    type: number > 0
    default: 0.004166666666666667
    units: s
    meaning: Fixed RK4 step (1/240 s, the Xsens rate).
  runs.<run>.trim:
    type: number >= 0
    default: 20
    units: s
    meaning: The t = 0 pose is held this long to settle (model.md 4); then
      time, horizontal position and heading are reset to 0.
  runs.<run>.rho:
    type: number >= 0
    default: 0
    units: kg/m^3
    meaning: Air density override; 0 = the subject file's.
  runs.<run>.record_segments:
    type: bool
    default: false
    meaning: Also write segment_position, segment_quaternion and angles.

datasets:
  - path: /sim/<run>/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Simulation time after the trim, k dt; the dimension scale
      `time` of every time series of the run.
  - path: /sim/<run>/position
    shape: [N, 3]
    dtype: float64
    units: m
    meaning: CG position in the inertial frame (z up; horizontal position
      0 at t = 0).
  - path: /sim/<run>/velocity
    shape: [N, 3]
    dtype: float64
    units: m/s
    meaning: CG velocity in the inertial frame (the tunnel air is at rest,
      the body falls).
  - path: /sim/<run>/quaternion
    shape: [N, 4]
    dtype: float64
    units: "1"
    meaning: Attitude q_IB (B -> inertial), Hamilton, scalar first.
  - path: /sim/<run>/angular_velocity
    shape: [N, 3]
    dtype: float64
    units: rad/s
    meaning: Body angular velocity in B axes (X pitch, Y yaw in
      belly-to-earth flight, Z roll).
  - path: /sim/<run>/yaw_rate
    shape: [N]
    dtype: float64
    units: rad/s
    meaning: Yaw rate Omega, inertial z of the angular velocity; positive =
      counter-clockwise seen from above = a turn to the skydiver's left.
  - path: /sim/<run>/heading
    shape: [N]
    dtype: float64
    units: rad
    meaning: Azimuth of B's Z axis (head direction) on the horizontal
      plane, unwrapped, 0 at t = 0.
  - path: /sim/<run>/fall_rate
    shape: [N]
    dtype: float64
    units: m/s
    meaning: -v_z, positive when falling.
  - path: /sim/<run>/horizontal_position
    shape: [N, 2]
    dtype: float64
    units: m
    meaning: CG x (north), y (west); the orbiting of Eq. 10 / Fig. 5.
  - path: /sim/<run>/angle_of_attack
    shape: [N]
    dtype: float64
    units: rad
    meaning: Body (pelvis) angle of attack, atan2(e_Z, e_Y) of the pelvis'
      direction of motion through the air in B (> 0 moving head-first).
  - path: /sim/<run>/sideslip
    shape: [N]
    dtype: float64
    units: rad
    meaning: Body sideslip, asin(e_X) (> 0 moving toward the right side).
  - path: /sim/<run>/yaw_rate_measured
    shape: [N]
    dtype: float64
    units: rad/s
    when: validate
    meaning: /euler/yaw_rate at recording time recording_start + time
      (cubic Hermite); NaN beyond the end of the recording.
  - path: /sim/<run>/yaw_rate_rms
    shape: [1]
    dtype: float64
    units: rad/s
    when: validate
    meaning: RMS of yaw_rate - yaw_rate_measured over the samples inside the
      recording (the paper's validation measure); also an attribute.
  - path: /sim/<run>/segment_position
    shape: [N, 16, 3]
    dtype: float64
    units: m
    scales: [time, segment_names]
    when: record_segments
    meaning: Proximal joint centre of each segment in the inertial frame
      (pelvis: the hip-joint midpoint), segment order of segment_names.
  - path: /sim/<run>/segment_quaternion
    shape: [N, 16, 4]
    dtype: float64
    units: "1"
    scales: [time, segment_names]
    when: record_segments
    meaning: Orientation of each segment frame in the inertial frame,
      scalar first (segment 0 = pelvis = quaternion).
  - path: /sim/<run>/angles
    shape: [45, N]
    dtype: float64
    units: rad
    scales: [dof_names, time]
    when: record_segments
    meaning: The pose program's joint angles, one row per DOF.
  - path: /sim/<run>/segment_names
    shape: [16]
    dtype: string
    when: record_segments
    meaning: Segment labels (pelvis, abdomen, thorax, head, r_upperarm, ...).
  - path: /sim/<run>/dof_names
    shape: [45]
    dtype: string
    when: record_segments
    meaning: DOF labels in row order (Lumbar.phi, ...).

attributes:
  - object: /sim/<run>
    name: dt
    dtype: float64
    meaning: Integration step (s).
  - object: /sim/<run>
    name: duration
    dtype: float64
    meaning: Simulated time after the trim (s).
  - object: /sim/<run>
    name: trim_seconds
    dtype: float64
    meaning: Seconds the t = 0 pose was held before the run.
  - object: /sim/<run>
    name: trim_settled
    dtype: float64
    meaning: 1 if rates and accelerations fell below the trim tolerances
      (|w| < 1e-3 rad/s, |dv/dt| < 1e-2 m/s^2), else 0 (also said on
      stderr).
  - object: /sim/<run>
    name: trim_residual_rate
    dtype: float64
    meaning: |w| at the end of the trim (rad/s).
  - object: /sim/<run>
    name: trim_residual_accel
    dtype: float64
    meaning: |dv/dt| at the end of the trim (m/s^2).
  - object: /sim/<run>
    name: trim_fall_rate
    dtype: float64
    meaning: Fall rate at the end of the trim (m/s).
  - object: /sim/<run>
    name: description
    dtype: string
    when: the program has one
    meaning: The program's description.
  - object: /sim/<run>
    name: recording_start
    dtype: float64
    when: the program replays recorded data
    meaning: Recording time (s, /euler/time or /pca/time) at t = 0.
  - object: /sim/<run>
    name: yaw_rate_rms
    dtype: float64
    when: validate
    meaning: As the dataset yaw_rate_rms (rad/s).
  - object: /sim/<run>
    name: yaw_rate_rms_measured
    dtype: float64
    when: validate
    meaning: RMS of the measured yaw rate over the same samples, for scale
      (rad/s).
