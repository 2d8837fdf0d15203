# schema/xsens2h5.yaml - /xsens: the MVNX recording imported as is
# (xsens.md).  N = number of normal frames (calibration frames excluded).
stage: xsens2h5
group: /xsens
meaning: One Xsens MVN recording, segment kinematics as MVN exported them.

attributes:
  - name: mvnx_version
    dtype: string
    meaning: MVNX format version of the source file (mvnx@version).
  - name: frame_rate
    dtype: float64
    units: Hz
    meaning: Frame rate of the recording (subject@frameRate).
  - name: configuration
    dtype: string
    optional: true
    meaning: Suit configuration, e.g. FullBody, UpperBody.
  - name: mvn_version
    dtype: string
    optional: true
    meaning: MVN software version that exported the file.
  - name: subject_label
    dtype: string
    optional: true
    meaning: subject@label.
  - name: rec_date
    dtype: string
    optional: true
    meaning: Recording date as written in the file.
  - name: comment
    dtype: string
    optional: true
    meaning: The file's free-text comment, kept opaque.

datasets:
  - path: /xsens/orientation
    producer: xsens2h5
    shape: [N, 23, 4]
    dtype: float64
    units: "1"
    meaning: Segment orientation quaternions, scalar first, segment -> global
      (MVN's Z-up global frame), frame x segment x (q0 q1 q2 q3).
  - path: /xsens/position
    producer: xsens2h5
    shape: [N, 23, 3]
    dtype: float64
    units: m
    meaning: Segment origin positions in the global frame.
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
    meaning: The frames' raw `time` attribute (ms since the start).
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
    optional: true
    meaning: MVN's own joint angles (jointAngle, ZXY Euler, degrees) when
      the file has them; kept for comparison, not used downstream.
  - path: /xsens/joint_names
    producer: xsens2h5
    shape: [22]
    dtype: string
    optional: true
    meaning: Joint labels of joint_angle (jL5S1, ...).
