# schema/euler.yaml - /euler: the 45 joint angles of the skeleton model
# (model.md 1-2), the data matrix of the paper, and the pelvis motion in
# the inertial frame.  N = number of frames (those of /xsens).  Besides
# the datasets below, euler reads the /xsens attributes mvnx_version and
# configuration.
stage: euler
group: /euler
meaning: Joint angles of the 16-segment, 45-DOF model and the pelvis motion
  in the inertial frame.

reads:
  - /xsens/orientation
  - /xsens/time                            # time = index
  - /xsens/time_ms                         # time = recorded
  - /xsens/calibration/npose/orientation   # MVNX v3 (arm chain axes)
  - /xsens/calibration/tpose/orientation   # MVNX v4, when present with
  - /xsens/calibration/tpose-isb/orientation  # tpose-isb (importer check)
  - /xsens/joint_angle                     # importer check, when present
  - /xsens/joint_names

config:
  allow_partial:
    type: boolean
    default: false
    meaning: A recording whose configuration lacks segments (UpperBody,
      LowerBody, *NoHands) is refused unless true; then the DOFs of joints
      whose parent or child segment is not measured are written as 0 and
      flagged 0 in dof_valid (never NaN, so downstream stages stay safe).
      An unknown configuration is always refused.
  heading_vertical_deg:
    type: number [0, 45]
    default: 10
    units: deg
    meaning: Within this angle of the vertical the body Z axis has no
      usable azimuth (see heading).
  time:
    type: index or recorded
    default: index
    meaning: index = /xsens/time (frame index / frame rate, MVN's sample
      grid); recorded = /xsens/time_ms / 1000 (MVN's integer-ms
      timestamps).

attributes:
  - name: configuration
    dtype: string
    meaning: The recording's MVN body configuration ("FullBody" when the
      recording did not say).
  - name: n_valid_dofs
    dtype: float64
    units: "1"
    meaning: Number of DOFs with dof_valid = 1 (45 for a full-body
      recording).
  - name: mvn_joint_angle_max_error_deg
    dtype: float64
    units: deg
    optional: true
    meaning: Importer check, written when /xsens has MVN's jointAngle (and,
      for MVNX v4, the tpose and tpose-isb frames) - the largest
      |recomputed - stored| over all frames and joints, recomputed from
      the segment quaternions as in xsens.md 6.3 (about 0.002 deg on the
      sample files).

datasets:
  - path: /euler/angles
    shape: [45, N]
    dtype: float32
    units: rad
    scales: [dof_names, time]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: The data matrix, one row per DOF (order of dof_names), one
      column per frame.  R_joint = R0^T R_parent^T R_child = Rz(psi)
      Ry(theta) Rx(phi) between the 16 mapped segments (model.md 1-2), with
      project segment frames R_k = R(q_native,k) C_k; the MVNX v3 arm chain
      is converted with q_native = q conj(q_npose).  Each row unwrapped in
      time (no 2 pi jumps).  Rows with dof_valid = 0 are 0.  Precision -
      float32, each angle the nearest single to the computed double
      (error <= 2^-24 |angle|, <= 2.4e-7 rad below 4 rad), finer than the
      recording allows (its 6-decimal quaternions carry angles only to about
      1e-6 rad).  Half the size of float64; the analysis reads these values.
  - path: /euler/dof_names
    shape: [45]
    dtype: string
    meaning: DOF labels in row order ("Lumbar.phi", ..., as sk_dof_name),
      the dimension scale of angles' rows.
  - path: /euler/dof_valid
    shape: [45]
    dtype: int64
    units: "1"
    scales: [dof_names]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: 1 = DOF measured in this recording; 0 = its joint's parent or
      child segment is not measured (configuration), the row of angles is
      then 0.  All 1 for a full-body recording.
  - path: /euler/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame time (see config key time), the dimension scale of
      angles' columns and of the time series below.
  - path: /euler/attitude
    shape: [N, 4]
    dtype: float64
    units: "1"
    scales: [time, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: Attitude q_IB (w, x, y, z), Hamilton, scalar first - rotates
      pelvis-frame vectors (body frame B - X right, Y anterior, Z cranial)
      into the inertial frame (Xsens global - x north, y west, z up);
      R(q_IB) = R(q_pelvis) C_pelvis (model.md 2).  Sign-continuous in
      time, first sample with w >= 0.
  - path: /euler/angular_velocity
    shape: [N, 3]
    dtype: float64
    units: rad/s
    scales: [time, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: Angular velocity of the pelvis (body frame B), expressed in B.
      Interval values 2 log(conj(q_k) q_k+1) / dt_k at the interval
      midpoints, interpolated linearly in time to the frames (extrapolated
      at the ends) - second order in dt, exact for a constant body rate on
      any time grid.
  - path: /euler/yaw_rate
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: Yaw rate Omega, z-component of the body's angular velocity in
      the inertial frame, (R(q_IB) omega_B)_z; positive = counter-clockwise
      seen from above = a turn to the skydiver's left when belly-to-earth
      (model.md 2).
  - path: /euler/heading
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: Heading, azimuth atan2(Z_y, Z_x) of the body's Z axis (head
      direction) projected on the horizontal plane, unwrapped.  Where
      heading_valid = 0 the azimuth of e_z x X (the horizontal direction of
      the sagittal plane, equal to Z's when the body is not rolled) is used.
      Absolute heading is arbitrary in MVN data; changes are meaningful.
  - path: /euler/heading_valid
    shape: [N]
    dtype: int64
    units: "1"
    scales: [time]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: 1 = heading from the body Z axis; 0 = Z within
      heading_vertical_deg of the vertical, fallback used.
