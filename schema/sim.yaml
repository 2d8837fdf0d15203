# schema/sim.yaml - what stage `sim` writes: one group /sim/<run> per
# simulation run named in the config (sim.runs.<run>; see configs/README.md
# "Pose programs" and `sim --print-config`).  N = samples of a run =
# round(duration / dt) + 1, t = 0 (the end of the trim) included.
# Inertial frame: x north, y west, z up (model.md 2); body frame B = pelvis
# segment frame (X lateral, Y ventral, Z cranial).
stage: sim
group: /sim
meaning: Simulations of pose programs in the skydiver simulator (model.md
  4, 5), one group per run.

reads:
  - /pca/pc                # programs with pc: patterns
  - /pca/neutral_pose      # ... or the session's neutral pose
  - /pca/control_signals   # recorded control signals, reconstruct terms
  - /pca/time
  - /euler/angles          # runs replaying the recorded joint angles
  - /euler/time
  - /euler/yaw_rate        # runs with validate: true
  - program and pattern files, recorded as "file:<path> <hash>"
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
  runs.<run>.aero:
    type: auto, subject or fit
    default: the section's aero
    meaning: The coefficients this one flies (as aero).
  threads:
    type: integer [0, 1024]
    default: 0
    meaning: Runs flown in parallel (each its own simulator); 0 = all cores.
  runs:
    type: map (run name -> run)
    default: "{recorded: {recorded: true}}"
    meaning: Simulations to fly, by name, each written under /sim/<name> (a
      name may not contain '/' or start with '.').
  runs.<run>:
    type: pose program (configs/README.md "Pose programs")
    default: "-"
    meaning: A run is a pose program (key `program`, or the program's keys
      neutral, terms, ...) plus the settings below.
  runs.<run>.recorded:
    type: boolean
    default: false (true for the default run)
    meaning: Replay the session's own joint angles (/euler/angles) instead
      of a program, and compare the yaw rate with /euler/yaw_rate.
  runs.<run>.validate:
    type: boolean
    default: the value of recorded
    meaning: Report the RMS difference of simulated and measured yaw rate
      (/euler/yaw_rate) - the paper's validation measure.
  runs.<run>.duration:
    type: number [0, 86400]
    default: 0
    units: s
    meaning: Simulated time after the trim; 0 = to the end of the recording
      for programs replaying recorded data, else 30.
  runs.<run>.dt:
    type: number (0, 1]
    default: 0.004166666666666667
    units: s
    meaning: Integration step, the Xsens rate (1/240 s) by default.
  runs.<run>.trim:
    type: number [0, 3600]
    default: 20
    units: s
    meaning: Seconds the t = 0 pose is held to settle before the run
      (model.md 4).
  runs.<run>.rho:
    type: number [0, 10]
    default: 0
    units: kg/m^3
    meaning: Air density override; 0 = the subject file's.
  runs.<run>.momentum:
    type: subject, full or rigid
    default: subject
    meaning: How limb motion enters the angular momentum balance (model.md
      4) - full, the pelvis counter-rotates to limb motion; rigid, the
      paper's simulator (Newton-Euler on one body of changing inertia).
  runs.<run>.record_segments:
    type: boolean
    default: false
    meaning: Also write segment positions, orientations and joint angles
      (animation).

datasets:
  - path: /sim/<run>/aero_coefficients
    shape: [6]
    dtype: float64
    units: "1"
    optional: true
    meaning: The coefficients flown, C_D, C_L, C_M, C_pitch, C_yaw, C_roll
      (the subject file's or /fit's, attribute aero).
  - path: /sim/<run>/aero_moment_bias
    shape: [3]
    dtype: float64
    units: N m
    optional: true
    meaning: The constant body-frame moment flown (B axes; 0 unless the
      subject file or /fit has one).
  - path: /sim/<run>/time
    shape: [N]
    dtype: float64
    units: s
    meaning: >
      Simulation time after the trim, k dt; the dimension scale of the run's
      time series.
  - path: /sim/<run>/position
    shape: [N, 3]
    dtype: float64
    units: m
    scales: [time, ~]
    meaning: >
      CG position in the inertial frame (horizontal position 0 at t = 0).
  - path: /sim/<run>/velocity
    shape: [N, 3]
    dtype: float64
    units: m/s
    scales: [time, ~]
    meaning: >
      CG velocity in the inertial frame (tunnel air at rest, the body falls).
  - path: /sim/<run>/quaternion
    shape: [N, 4]
    dtype: float64
    units: "1"
    scales: [time, ~]
    meaning: >
      Attitude q_IB (B -> inertial), Hamilton, scalar first.
  - path: /sim/<run>/angular_velocity
    shape: [N, 3]
    dtype: float64
    units: rad/s
    scales: [time, ~]
    meaning: >
      Body angular velocity in B axes (X pitch, Y yaw in belly-to-earth
      flight, Z roll).
  - path: /sim/<run>/yaw_rate
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    meaning: >
      Yaw rate Omega, inertial z of the angular velocity; positive = counter-
      clockwise seen from above = a turn to the skydiver's left.
  - path: /sim/<run>/heading
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: >
      Azimuth of B's Z axis (head direction) on the horizontal plane,
      unwrapped, 0 at t = 0.
  - path: /sim/<run>/fall_rate
    shape: [N]
    dtype: float64
    units: m/s
    scales: [time]
    meaning: >
      -v_z, positive when falling.
  - path: /sim/<run>/horizontal_position
    shape: [N, 2]
    dtype: float64
    units: m
    scales: [time, ~]
    meaning: >
      CG x (north) and y (west): the orbiting of Eq. 10 and Fig. 5.
  - path: /sim/<run>/angle_of_attack
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: >
      Body (pelvis) angle of attack, atan2(e_Z, e_Y) of the pelvis' direction
      of motion through the air in B (> 0 moving head-first).
  - path: /sim/<run>/sideslip
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: >
      Body sideslip, asin(e_X) (> 0 moving toward the right side).
  - path: /sim/<run>/yaw_rate_measured
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    optional: true
    meaning: >
      validate: /euler/yaw_rate at recording time recording_start + time
      (cubic Hermite); NaN beyond the end of the recording.
  - path: /sim/<run>/horizontal_drift
    shape: [1]
    dtype: float64
    units: m
    meaning: >
      Largest horizontal distance of the CG from its position at t = 0
      (orbiting, Fig. 5; its cancellation by a synergy, Eq. 10; includes
      the trimmed pose's own glide).
  - path: /sim/<run>/final_yaw_rate
    shape: [1]
    dtype: float64
    units: rad/s
    meaning: >
      Mean yaw rate over the last 2 s of the run (the whole run when
      shorter): the sustained turn rate of a held pose.
  - path: /sim/<run>/yaw_rate_rms
    shape: [1]
    dtype: float64
    units: rad/s
    optional: true
    meaning: >
      validate: RMS of yaw_rate - yaw_rate_measured over the samples inside
      the recording (also the attribute yaw_rate_rms).
  - path: /sim/<run>/segment_names
    shape: [16]
    dtype: string
    optional: true
    meaning: >
      record_segments: segment labels (pelvis, abdomen, thorax, head,
      r_upperarm, ...).
  - path: /sim/<run>/dof_names
    shape: [45]
    dtype: string
    optional: true
    meaning: >
      record_segments: DOF labels in row order (Lumbar.phi, ...).
  - path: /sim/<run>/segment_position
    shape: [N, 16, 3]
    dtype: float64
    units: m
    scales: [time, segment_names, ~]
    optional: true
    meaning: >
      record_segments: proximal joint centre of each segment in the inertial
      frame (pelvis: the hip-joint midpoint).
  - path: /sim/<run>/segment_quaternion
    shape: [N, 16, 4]
    dtype: float64
    units: "1"
    scales: [time, segment_names, ~]
    optional: true
    meaning: >
      record_segments: orientation of each segment frame in the inertial
      frame, scalar first (segment 0, the pelvis, is quaternion).
  - path: /sim/<run>/angles
    shape: [45, N]
    dtype: float64
    units: rad
    scales: [dof_names, time]
    optional: true
    meaning: >
      record_segments: the program's joint angles, one row per DOF.

groups:
  - path: /sim/<run>
    meaning: One run (config key runs.<run>).
    attributes:
      - name: aero
        dtype: string
        optional: true
        meaning: Where the coefficients flown came from - subject or fit
          (aero_coefficients); absent in sessions written before the
          setting existed.
      - {name: dt, dtype: float64, units: s, meaning: Integration step.}
      - {name: duration, dtype: float64, units: s, meaning: Simulated time
          after the trim.}
      - {name: trim_seconds, dtype: float64, units: s, meaning: Seconds the
          t = 0 pose was held before the run.}
      - name: trim_settled
        dtype: float64
        units: "1"
        meaning: 1 if |w| < 2e-3 rad/s and |dv/dt| < 5e-2 m/s^2 at the end
          of the trim (DYN_TRIM_RATE_TOL, DYN_TRIM_ACCEL_TOL), else 0 (also
          said on stderr).
      - {name: trim_residual_rate, dtype: float64, units: rad/s, meaning:
          Body angular rate left at the end of the trim.}
      - {name: trim_residual_accel, dtype: float64, units: m/s^2, meaning:
          CG acceleration left at the end of the trim.}
      - {name: trim_fall_rate, dtype: float64, units: m/s, meaning: Fall
          rate at the end of the trim.}
      - {name: momentum, dtype: string, optional: true, meaning: "The
          angular momentum formulation flown, full or rigid
          (runs.<run>.momentum, else the subject file's); absent in
          sessions written before the setting existed, which flew full."}
      - name: description
        dtype: string
        optional: true
        meaning: The program's description, when it has one.
      - name: recording_start
        dtype: float64
        units: s
        optional: true
        meaning: Recording time at t = 0, for programs replaying recorded
          data.
      - name: yaw_rate_rms
        dtype: float64
        units: rad/s
        optional: true
        meaning: "validate: RMS of simulated - measured yaw rate over the
          samples inside the recording, the paper's validation measure
          (also the dataset yaw_rate_rms)."
      - name: yaw_rate_rms_measured
        dtype: float64
        units: rad/s
        optional: true
        meaning: "validate: RMS of the measured yaw rate over the same
          samples, for scale."
