# schema/euler.yaml - what stage `euler` writes into the session file.
# N = number of motion frames of /xsens.  Conventions: model.md sections
# 1-2 (segments, DOF order, frames, Euler angles, yaw rate, heading).
# The group also carries the provenance attributes of every stage group
# (program, version, config, config_hash, inputs, complete).

group: /euler
producer: euler
reads:
  - /xsens/orientation                       # N x 23 x 4, q_GB scalar first
  - /xsens/time                              # or /xsens/frame_index with euler.time = uniform
  - /xsens/calibration/npose/orientation     # MVNX v3: arm chain -> native axes
  - /xsens/calibration/tpose/orientation     # MVNX v4, optional: MVN jointAngle check
  - /xsens/calibration/tpose-isb/orientation # MVNX v4, optional: MVN jointAngle check
  - /xsens/joint_angle                       # optional: MVN jointAngle check
  - /xsens/joint_names                       # optional: MVN jointAngle check
  - /xsens@mvnx_version
  - /xsens@configuration

config:
  allow_partial:
    type: bool
    default: false
    meaning: >
      A recording whose configuration lacks segments of the 45-DOF model
      (UpperBody, LowerBody, ...NoHands) is refused unless true.  With
      true, the DOFs of joints whose parent or child segment is not
      measured are written as 0 and flagged 0 in /euler/dof_valid, so
      downstream stages never meet NaN.  An unknown configuration name is
      always refused.
  heading_vertical_deg:
    type: number
    default: 10
    range: [0, 45]
    meaning: >
      Within this angle of the vertical the body Z axis has no usable
      azimuth; the heading then uses the horizontal direction of the
      body's sagittal plane (e_z x X) and /euler/heading_valid is 0.
  time:
    type: enum [recorded, uniform]
    default: recorded
    meaning: >
      recorded = /xsens/time (MVN timestamps, jittered by up to 1.5 ms);
      uniform = /xsens/frame_index / frame_rate.

datasets:
  - path: /euler/angles
    shape: [45, N]
    dtype: float64
    units: rad
    dims: [dof_names, time]        # attached HDF5 dimension scales
    meaning: >
      The 45 joint angles, row k = DOF k in the canonical order of
      /euler/dof_names (joint-major Lumbar..LeftAnkle, then phi, theta,
      psi).  R_joint = R0^T R_parent^T R_child = Rz(psi) Ry(theta) Rx(phi)
      between the 16 mapped segments (model.md 1-2); project segment
      frames R_k = R(q_native,k) C_k, MVNX v3 arm chain converted with
      q_native = q (x) conj(q_npose).  Each row is unwrapped in time (no
      jump larger than pi).  Rows with dof_valid = 0 are 0.
  - path: /euler/dof_names
    shape: [45]
    dtype: string
    meaning: DOF labels "<Joint>.<angle>", e.g. "RightElbow.phi"; dimension scale "dof".
  - path: /euler/dof_valid
    shape: [45]
    dtype: int64
    units: "1"
    dims: [dof_names]
    meaning: >
      1 = DOF measured in this recording, 0 = its joint's parent or child
      segment is not measured (configuration attribute); the angle row is
      then 0.  All 1 for a full-body recording.
  - path: /euler/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame times (from /xsens/time, or frame_index / frame_rate); dimension scale "time".
  - path: /euler/attitude
    shape: [N, 4]
    dtype: float64
    units: "1"
    dims: [time]
    meaning: >
      Body attitude q_IB (w, x, y, z), Hamilton, scalar first: rotates
      pelvis-frame vectors (B: X right, Y anterior, Z cranial) into the
      inertial frame (I: Xsens global, x north, y west, z up);
      R(q_IB) = R(q_pelvis) C_pelvis.  Sign-continuous in time, first
      sample with w >= 0.
  - path: /euler/angular_velocity
    shape: [N, 3]
    dtype: float64
    units: rad/s
    dims: [time]
    meaning: >
      Body angular velocity omega_B, components in B.  Midpoint values
      2 log(conj(q_k) q_k+1) / dt_k, interpolated linearly in time to the
      frames (extrapolated at the ends): second order in dt, exact for a
      constant body rate on any time grid.
  - path: /euler/yaw_rate
    shape: [N]
    dtype: float64
    units: rad/s
    dims: [time]
    meaning: >
      Yaw rate Omega = z component in I of the body angular velocity,
      (R(q_IB) omega_B)_z; positive = counter-clockwise seen from above =
      a turn to the skydiver's left when belly-to-earth (model.md 2).
  - path: /euler/heading
    shape: [N]
    dtype: float64
    units: rad
    dims: [time]
    meaning: >
      Azimuth atan2(Z_y, Z_x) of the body Z axis (head direction)
      projected on the horizontal plane, unwrapped in time.  Where
      heading_valid = 0 the azimuth of e_z x X is used (equal to Z's when
      the body is not rolled).  Absolute heading is arbitrary in MVN data
      (heading resets); differences are meaningful.
  - path: /euler/heading_valid
    shape: [N]
    dtype: int64
    units: "1"
    dims: [time]
    meaning: 1 = heading from the body Z axis; 0 = Z within heading_vertical_deg of the vertical (fallback used).

attributes:
  - path: /euler@configuration
    dtype: string
    meaning: The recording's MVN body configuration ("FullBody" when the recording did not say).
  - path: /euler@n_valid_dofs
    dtype: float64
    meaning: Number of DOFs with dof_valid = 1 (45 for a full-body recording).
  - path: /euler@mvn_joint_angle_max_error_deg
    dtype: float64
    units: deg
    meaning: >
      Importer check, present when the recording holds MVN's jointAngle
      (and, for v4, tpose and tpose-isb): largest |recomputed - stored|
      over all frames and joints, recomputed from the orientations by
      xsens.md 6.3.  About 0.002 deg on the sample files.
  - path: /euler/*@description
    dtype: string
    meaning: One-line description of each dataset, for users of h5py, MATLAB or HDFView.
