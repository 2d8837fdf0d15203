# schema/xsens2h5.yaml - /xsens: the MVNX recording imported as is
# (xsens.md).  N = number of normal frames (calibration frames excluded).
producer: xsens2h5
group: /xsens
meaning: One Xsens MVN recording, segment kinematics as MVN exported them.

attributes:
  - path: /xsens@mvnx_version
    dtype: float64
    meaning: Format version of the source, a number (MVNX 3 or 4; for a CSV
      the config's xsens2h5.csv_version).
  - path: /xsens@source_format
    dtype: string
    meaning: '"mvnx" or "csv" (the quaternion sheet exported by MVN).'
  - path: /xsens@frame_rate
    dtype: float64
    units: Hz
    meaning: Frame rate of the recording (subject@frameRate).
  - path: /xsens@configuration
    dtype: string
    optional: true
    meaning: Suit configuration, e.g. FullBody, UpperBody.
  - path: /xsens@mvn_version
    dtype: string
    optional: true
    meaning: MVN software version that exported the file.
  - path: /xsens@mvn_build
    dtype: string
    optional: true
    meaning: MVN build string (mvn@build).
  - path: /xsens@subject_label
    dtype: string
    optional: true
    meaning: subject@label.
  - path: /xsens@rec_date
    dtype: string
    optional: true
    meaning: Recording date as written in the file.
  - path: /xsens@comment
    dtype: string
    optional: true
    meaning: The file's free-text comment, kept opaque.
  - path: /xsens@subject_comment
    dtype: string
    optional: true
    meaning: The subject's free-text comment, kept opaque.
  - path: /xsens@n_missing_frames
    dtype: float64
    optional: true
    meaning: Frames missing from the index sequence (only when the config
      allows gaps).

datasets:
  - path: /xsens/orientation
    producer: xsens2h5
    shape: [N, 23, 4]
    dtype: float64
    units: "1"
    scales: [time, segment_names, ~]
    meaning: Segment orientation quaternions, scalar first, segment -> global
      (MVN's Z-up global frame), frame x segment x (q0 q1 q2 q3).
  - path: /xsens/position
    producer: xsens2h5
    shape: [N, 23, 3]
    dtype: float64
    units: m
    scales: [time, segment_names, ~]
    optional: true
    meaning: Segment origin positions in the global frame (absent for a CSV
      source, which has none).
  - path: /xsens/time
    producer: xsens2h5
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame time, index / frame_rate counted from the first normal
      frame.
  - path: /xsens/time_ms
    producer: xsens2h5
    shape: [N]
    dtype: float64
    units: ms
    optional: true
    meaning: The frames' raw `time` attribute (ms since the start; MVNX
      only).
  - path: /xsens/epoch_ms
    producer: xsens2h5
    shape: [N]
    dtype: float64
    units: ms
    optional: true
    meaning: The frames' `ms` attribute (Unix epoch ms) when present.
  - path: /xsens/frame_index
    producer: xsens2h5
    shape: [N]
    dtype: int64
    units: "1"
    meaning: The frames' `index` attribute.
  - path: /xsens/segment_names
    producer: xsens2h5
    shape: [23]
    dtype: string
    meaning: Segment labels in MVN order (Pelvis, L5, ..., LeftToe).
  - path: /xsens/calibration/<type>/orientation
    producer: xsens2h5
    shape: [23, 4]
    dtype: float64
    units: "1"
    optional: true
    meaning: Segment orientations of calibration frame <type> (identity,
      tpose, tpose-isb, npose, ...), scalar first, segment -> global.
  - path: /xsens/calibration/<type>/position
    producer: xsens2h5
    shape: [23, 3]
    dtype: float64
    units: m
    optional: true
    meaning: Segment positions of calibration frame <type>.
  - path: /xsens/joint_angle
    producer: xsens2h5
    shape: [N, 22, 3]
    dtype: float64
    units: deg
    scales: [time, joint_names, ~]
    optional: true
    meaning: MVN's own joint angles (jointAngle, ZXY Euler, degrees) when
      the file has them; kept for comparison, not used downstream.
  - path: /xsens/joint_names
    producer: xsens2h5
    shape: [22]
    dtype: string
    optional: true
    meaning: Joint labels of joint_angle (jL5S1, ...).
