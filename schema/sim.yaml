# schema/sim.yaml - what stage `sim` writes: one group /sim/<run> per
# simulation run named in the config (sim.runs.<run>; see configs/README.md
# "Pose programs" and `sim --print-config`).  N = samples of a run =
# round(duration / dt) + 1, t = 0 (the end of the trim) included.
# Inertial frame: x north, y west, z up (model.md 2); body frame B = pelvis
# segment frame (X lateral, Y ventral, Z cranial).
#
# Reads: /pca/pc, /pca/neutral_pose (programs with pc: patterns or the
# session's neutral pose), /pca/control_signals, /pca/time (recorded
# control signals, reconstruct terms), /euler/angles, /euler/time (runs
# replaying the recorded joint angles), /euler/yaw_rate (runs with
# validate: true), and "file:<path>" for program and pattern files.
#
# Attributes of each run group /sim/<run> (numbers are float64):
#   dt, duration, trim_seconds (s); trim_settled (1 if |w| < 1e-3 rad/s and
#   |dv/dt| < 1e-2 m/s^2 at the end of the trim, else 0, also said on
#   stderr); trim_residual_rate (rad/s), trim_residual_accel (m/s^2),
#   trim_fall_rate (m/s); description (string, when the program has one);
#   recording_start (s, recording time at t = 0, programs replaying recorded
#   data); yaw_rate_rms and yaw_rate_rms_measured (rad/s, validate: the RMS
#   of simulated - measured yaw rate, the paper's validation measure, and
#   the RMS of the measured yaw rate over the same samples, for scale).
stage: sim
group: /sim
meaning: Simulations of pose programs in the skydiver simulator (model.md
  4, 5), one group per run.
datasets:
  - path: /sim/<run>/time
    producer: sim
    shape: [N]
    dtype: float64
    units: s
    meaning: >
      Simulation time after the trim, k dt; the dimension scale of the run's
      time series.
  - path: /sim/<run>/position
    producer: sim
    shape: [N, 3]
    dtype: float64
    units: m
    scales: [time, ~]
    meaning: >
      CG position in the inertial frame (horizontal position 0 at t = 0).
  - path: /sim/<run>/velocity
    producer: sim
    shape: [N, 3]
    dtype: float64
    units: m/s
    scales: [time, ~]
    meaning: >
      CG velocity in the inertial frame (tunnel air at rest, the body falls).
  - path: /sim/<run>/quaternion
    producer: sim
    shape: [N, 4]
    dtype: float64
    units: "1"
    scales: [time, ~]
    meaning: >
      Attitude q_IB (B -> inertial), Hamilton, scalar first.
  - path: /sim/<run>/angular_velocity
    producer: sim
    shape: [N, 3]
    dtype: float64
    units: rad/s
    scales: [time, ~]
    meaning: >
      Body angular velocity in B axes (X pitch, Y yaw in belly-to-earth
      flight, Z roll).
  - path: /sim/<run>/yaw_rate
    producer: sim
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    meaning: >
      Yaw rate Omega, inertial z of the angular velocity; positive = counter-
      clockwise seen from above = a turn to the skydiver's left.
  - path: /sim/<run>/heading
    producer: sim
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: >
      Azimuth of B's Z axis (head direction) on the horizontal plane,
      unwrapped, 0 at t = 0.
  - path: /sim/<run>/fall_rate
    producer: sim
    shape: [N]
    dtype: float64
    units: m/s
    scales: [time]
    meaning: >
      -v_z, positive when falling.
  - path: /sim/<run>/horizontal_position
    producer: sim
    shape: [N, 2]
    dtype: float64
    units: m
    scales: [time, ~]
    meaning: >
      CG x (north) and y (west): the orbiting of Eq. 10 and Fig. 5.
  - path: /sim/<run>/angle_of_attack
    producer: sim
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: >
      Body (pelvis) angle of attack, atan2(e_Z, e_Y) of the pelvis' direction
      of motion through the air in B (> 0 moving head-first).
  - path: /sim/<run>/sideslip
    producer: sim
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: >
      Body sideslip, asin(e_X) (> 0 moving toward the right side).
  - path: /sim/<run>/yaw_rate_measured
    producer: sim
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    optional: true
    meaning: >
      validate: /euler/yaw_rate at recording time recording_start + time
      (cubic Hermite); NaN beyond the end of the recording.
  - path: /sim/<run>/yaw_rate_rms
    producer: sim
    shape: [1]
    dtype: float64
    units: rad/s
    optional: true
    meaning: >
      validate: RMS of yaw_rate - yaw_rate_measured over the samples inside
      the recording (also the attribute yaw_rate_rms).
  - path: /sim/<run>/segment_names
    producer: sim
    shape: [16]
    dtype: string
    optional: true
    meaning: >
      record_segments: segment labels (pelvis, abdomen, thorax, head,
      r_upperarm, ...).
  - path: /sim/<run>/dof_names
    producer: sim
    shape: [45]
    dtype: string
    optional: true
    meaning: >
      record_segments: DOF labels in row order (Lumbar.phi, ...).
  - path: /sim/<run>/segment_position
    producer: sim
    shape: [N, 16, 3]
    dtype: float64
    units: m
    scales: [time, segment_names, ~]
    optional: true
    meaning: >
      record_segments: proximal joint centre of each segment in the inertial
      frame (pelvis: the hip-joint midpoint).
  - path: /sim/<run>/segment_quaternion
    producer: sim
    shape: [N, 16, 4]
    dtype: float64
    units: "1"
    scales: [time, segment_names, ~]
    optional: true
    meaning: >
      record_segments: orientation of each segment frame in the inertial
      frame, scalar first (segment 0, the pelvis, is quaternion).
  - path: /sim/<run>/angles
    producer: sim
    shape: [45, N]
    dtype: float64
    units: rad
    scales: [dof_names, time]
    optional: true
    meaning: >
      record_segments: the program's joint angles, one row per DOF.
