# schema/euler.yaml - /euler: the 45 joint angles of the skeleton model
# (model.md), the data matrix of the paper.  N = number of frames.
stage: euler
group: /euler
meaning: Joint angles of the 16-segment, 45-DOF model and the pelvis motion
  in the inertial frame.

datasets:
  - path: /euler/angles
    producer: euler
    shape: [45, N]
    dtype: float64
    units: rad
    scales: [dof_names, time]
    meaning: The data matrix, one row per DOF, one column per frame; each row
      unwrapped in time (no 2 pi jumps).
  - path: /euler/dof_names
    producer: euler
    shape: [45]
    dtype: string
    meaning: DOF labels in row order ("Lumbar.phi", ..., as sk_dof_name),
      the dimension scale of angles' rows.
  - path: /euler/time
    producer: euler
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame time, the dimension scale of angles' columns.
  - path: /euler/attitude
    producer: euler
    shape: [N, 4]
    dtype: float64
    units: "1"
    meaning: Attitude q_IB of the pelvis (body frame B, project segment
      axes) in the inertial frame (Xsens global, x north, y west, z up),
      scalar first (model.md).
  - path: /euler/angular_velocity
    producer: euler
    shape: [N, 3]
    dtype: float64
    units: rad/s
    meaning: Angular velocity of the pelvis (body frame B), expressed in B.
  - path: /euler/yaw_rate
    producer: euler
    shape: [N]
    dtype: float64
    units: rad/s
    meaning: Yaw rate Omega, z-component of the body's angular velocity in
      the inertial frame; positive = counter-clockwise seen from above
      (model.md).
  - path: /euler/heading
    producer: euler
    shape: [N]
    dtype: float64
    units: rad
    meaning: Heading, azimuth of the body's Z axis (head direction) projected
      on the horizontal plane, unwrapped.
