# schema/xsens2h5.yaml - /xsens: the MVN recording imported as is
# (xsens.md), from an MVNX file (versions 3 and 4), the quaternion sheet
# of MVN's spreadsheet export saved as CSV, or a Motion-BIDS recording
# (as `export --format bids` writes it).  N = number of motion frames
# (calibration frames excluded), J = joints listed in the MVNX <joints>
# (22 for the MVN body model).  The recording's originalFilename is never
# copied.
stage: xsens2h5
group: /xsens
meaning: One Xsens MVN recording, segment kinematics as MVN exported them.

reads:
  - the recording (MVNX or CSV), recorded as "file:<path> <hash>"; for
    Motion-BIDS also its _channels.tsv and _motion.json

config:
  format:
    type: auto, mvnx, csv or bids
    default: auto
    meaning: Recording format; auto = by name (..._motion.tsv = bids) or
      extension (.mvnx/.xml, .csv/.txt), else by content (XML starts with
      '<').
  frame_rate:
    type: number [0, 1e6]
    default: 0
    units: Hz
    meaning: Frame rate; required for CSV (which has none).  0 = the MVNX
      frameRate; a different value for an MVNX file is an error.
  max_quat_norm_error:
    type: number (0, 1]
    default: 0.001
    meaning: Largest accepted | |q| - 1 | of a segment quaternion.
  allow_gaps:
    type: boolean
    default: false
    meaning: Accept missing motion frames (gaps in the frame index);
      /xsens/time keeps the true spacing and the group gets
      n_missing_frames.
  csv_decimal_comma:
    type: boolean
    default: false
    meaning: CSV numbers use ',' as decimal mark (separator ';' or tab).
  csv_version:
    type: integer 3 or 4
    default: 4
    meaning: MVNX version whose segment axes a CSV's quaternions use, stored
      as mvnx_version - 4 = MVN 2018+ native axes, 3 = MVN Studio 4.x (ISB
      arm axes).

attributes:
  - name: mvnx_version
    dtype: float64
    units: "1"
    meaning: MVNX format version of the source file (mvnx@version), 3 or 4;
      for a CSV the configured csv_version.  Decides the segment axes of
      the arm chain (xsens.md).
  - name: frame_rate
    dtype: float64
    units: Hz
    meaning: Frame rate of the recording (subject@frameRate, or the
      configured frame_rate for a CSV).
  - name: source_format
    dtype: string
    meaning: '"mvnx", "csv" or "bids" (a Motion-BIDS _motion.tsv): the kind
      of file imported.'
  - name: configuration
    dtype: string
    optional: true
    meaning: Suit configuration (subject@configuration), e.g. FullBody,
      UpperBody.
  - name: mvn_version
    dtype: string
    optional: true
    meaning: MVN software version that exported the file (mvn@version).
  - name: mvn_build
    dtype: string
    optional: true
    meaning: MVN software build (mvn@build).
  - name: subject_label
    dtype: string
    optional: true
    meaning: subject@label.
  - name: rec_date
    dtype: string
    optional: true
    meaning: Recording date as written in the file (subject@recDate).
  - name: comment
    dtype: string
    optional: true
    meaning: The file's free-text <comment>, kept opaque (at most 64 KiB).
  - name: subject_comment
    dtype: string
    optional: true
    meaning: The subject's free-text <comment>, kept opaque.
  - name: n_missing_frames
    dtype: float64
    units: "1"
    optional: true
    meaning: Written only when the frame index has gaps (accepted with
      allow_gaps) - the number of frames missing in them.

datasets:
  - path: /xsens/orientation
    shape: [N, 23, 4]
    dtype: float64
    units: "1"
    scales: [time, segment_names, ~]
    meaning: Segment orientation quaternions q_GB, scalar first, segment ->
      global (MVN's Z-up global frame), frame x segment x (q0 q1 q2 q3); raw
      as in the file (signs not made continuous).
  - path: /xsens/position
    shape: [N, 23, 3]
    dtype: float64
    units: m
    scales: [time, segment_names, ~]
    optional: true
    meaning: Segment origin positions in the global frame (MVNX only; a CSV
      has none, so the dataset is absent).
  - path: /xsens/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame time, (index - first index) / frame_rate - MVN's sample
      grid, gaps included; dimension scale "time".
  - path: /xsens/time_ms
    shape: [N]
    dtype: float64
    units: ms
    optional: true
    meaning: The frames' raw `time` attribute (integer ms since the first
      frame; MVNX only).
  - path: /xsens/epoch_ms
    shape: [N]
    dtype: float64
    units: ms
    optional: true
    meaning: The frames' `ms` attribute (UTC Unix epoch ms) when present;
      exact (below 2^53).
  - path: /xsens/frame_index
    shape: [N]
    dtype: int64
    units: "1"
    meaning: The frames' `index` attribute (CSV - the Frame column).
  - path: /xsens/segment_names
    shape: [23]
    dtype: string
    meaning: Segment labels in MVN order (Pelvis, L5, ..., LeftToe);
      dimension scale "segment".  Segments past the 23 (props) are not
      imported.
  - path: /xsens/calibration/<type>/orientation
    shape: [23, 4]
    dtype: float64
    units: "1"
    optional: true
    meaning: Segment orientations of calibration frame <type> (identity,
      tpose, tpose-isb, npose, ...), scalar first, segment -> global.
  - path: /xsens/calibration/<type>/position
    shape: [23, 3]
    dtype: float64
    units: m
    optional: true
    meaning: Segment positions of calibration frame <type>.
  - path: /xsens/joint_angle
    shape: [N, J, 3]
    dtype: float64
    units: deg
    scales: [time, joint_names, ~]
    optional: true
    meaning: MVN's own joint angles (jointAngle, x y z of a ZXY Euler
      sequence, degrees, xsens.md 6.1) when the file has them; kept for
      comparison (euler's importer check), not used for the analysis.
  - path: /xsens/joint_names
    shape: [J]
    dtype: string
    optional: true
    meaning: Joint labels of joint_angle (jL5S1, ...), from <joints>;
      dimension scale "joint".
