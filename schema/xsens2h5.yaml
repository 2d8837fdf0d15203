# schema/xsens2h5.yaml - /xsens: the MVN recording imported as is
# (xsens.md), from an MVNX file (versions 3 and 4), the quaternion sheet
# of MVN's spreadsheet export saved as CSV, or a Motion-BIDS recording
# (as `export --format bids` writes it).  N = number of motion frames
# (calibration frames excluded), J = joints listed in the MVNX <joints>
# (22 for the MVN body model), S = sensors (<sensors>, 17 on a full suit),
# E = ergonomic joints (<ergonomicJointAngles>), C = foot contacts
# (<footContactDefinition>), P = segment points, M = frames with a
# <marker>.  The recording's originalFilename is never copied.
#
# Storage: the per-frame numbers are stored as the file prints them, as
# fixed-point integers (dtype `packed`): int32 with an attribute decimals
# (6 for MVN's "%f" output) and the CF attribute scale_factor = 10^-decimals,
# so value = stored x scale_factor (netCDF-aware readers such as xarray
# apply it themselves; h5py and MATLAB h5read return the integers, so
# multiply), and every value reproduces the recording's printed digits
# exactly (bodyflight's readers divide by 10^decimals, which gives the
# double strtod gives for the text).  A dataset whose numbers are not all
# plain decimals that fit (an exponent, more than 9 decimals, |value| >=
# 2^31 / 10^decimals) is float64 instead, holding strtod's values.  Chunks
# are compressed with HDF5's built-in shuffle + deflate filters.  Chosen by
# measurement on the per-frame elements of the real v4 sample (112
# frames, 712-row chunks, HDF5's own filters), against the sample gzipped
# (gzip -6, 249 kB): int32 + shuffle + deflate 152 kB (0.61 x), float64
# scale-offset (6 decimals) + deflate 193 kB (0.77 x, float values but
# each off its decimal by up to an ulp), float32 + shuffle + deflate
# 192 kB (and not lossless above |x| = 16), float64 + shuffle + deflate
# 411 kB (1.65 x).  make bench prints the whole session file against gzip.
#
# Every per-frame element the file carries is imported (xsens.md 1.5); an
# element absent from the file is absent here.  Per-frame elements that
# are not known (e.g. finger tracking) are named in elements_not_imported.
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
  - name: index_stride
    dtype: float64
    units: "1"
    meaning: Step of the frame index between consecutive motion frames (the
      greatest common divisor of the steps) - 1, or k when the export kept
      every k-th frame of the recording.
  - name: sample_rate
    dtype: float64
    units: Hz
    meaning: Rate of the motion frames stored, frame_rate / index_stride.
  - name: time_rate
    dtype: float64
    units: Hz
    optional: true
    meaning: Index steps per second by the frames' own `time` attribute
      ((last index - first index) x 1000 / (last time - first time)); MVNX
      with time only.  It should equal frame_rate; xsens2h5 warns when it
      does not (/xsens/time follows frame_rate, /xsens/time_ms the
      recorded times).
  - name: elements_not_imported
    dtype: string
    optional: true
    meaning: Space-separated names of per-frame elements the file has and
      xsens2h5 does not know (finger tracking, ...), so nothing is dropped
      silently.
  - name: n_missing_frames
    dtype: float64
    units: "1"
    optional: true
    meaning: Written only when the frame index has gaps (accepted with
      allow_gaps) - the number of frames missing in them.

datasets:
  - path: /xsens/orientation
    shape: [N, 23, 4]
    dtype: packed
    units: "1"
    scales: [time, segment_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    meaning: Segment orientation quaternions q_GB, scalar first, segment ->
      global (MVN's Z-up global frame), frame x segment x (q0 q1 q2 q3); raw as
      in the file (signs not made continuous).
  - path: /xsens/position
    shape: [N, 23, 3]
    dtype: packed
    units: m
    scales: [time, segment_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Segment origin positions in the global frame (MVNX only; a CSV has
      none, so the dataset is absent).
  - path: /xsens/velocity
    shape: [N, 23, 3]
    dtype: packed
    units: m/s
    scales: [time, segment_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Segment origin velocities in the global frame (<velocity>).
  - path: /xsens/acceleration
    shape: [N, 23, 3]
    dtype: packed
    units: m/s^2
    scales: [time, segment_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Segment origin accelerations in the global frame (<acceleration>).
  - path: /xsens/angular_velocity
    shape: [N, 23, 3]
    dtype: packed
    units: rad/s
    scales: [time, segment_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Segment angular velocities in the global frame (<angularVelocity>,
      rad/s as the Moven manual states, xsens.md 1.5).
  - path: /xsens/angular_acceleration
    shape: [N, 23, 3]
    dtype: packed
    units: rad/s^2
    scales: [time, segment_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Segment angular accelerations in the global frame
      (<angularAcceleration>).
  - path: /xsens/foot_contacts
    shape: [N, C]
    dtype: packed
    units: "1"
    scales: [time, foot_contact_names]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Foot contact flags, 1 = in contact (<footContacts>), in the order
      of foot_contact_names (LeftFoot_Heel, LeftFoot_Toe, RightFoot_Heel,
      RightFoot_Toe).
  - path: /xsens/sensor_free_acceleration
    shape: [N, S, 3]
    dtype: packed
    units: m/s^2
    scales: [time, sensor_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Sensor accelerations with gravity removed, global frame
      (<sensorFreeAcceleration>, MVNX 4).
  - path: /xsens/sensor_acceleration
    shape: [N, S, 3]
    dtype: packed
    units: m/s^2
    scales: [time, sensor_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Sensor accelerations in the sensor frame (<sensorAcceleration>,
      MVNX 3; m/s^2 presumed, xsens.md 1.5).
  - path: /xsens/sensor_angular_velocity
    shape: [N, S, 3]
    dtype: packed
    units: rad/s
    scales: [time, sensor_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Sensor angular velocities in the sensor frame
      (<sensorAngularVelocity>, MVNX 3; rad/s presumed).
  - path: /xsens/sensor_magnetic_field
    shape: [N, S, 3]
    dtype: packed
    units: a.u.
    scales: [time, sensor_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Magnetic field in the sensor frame, normalised (arbitrary) units
      (<sensorMagneticField>).
  - path: /xsens/sensor_orientation
    shape: [N, S, 4]
    dtype: packed
    units: "1"
    scales: [time, sensor_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Sensor orientation quaternions q_GS, scalar first, sensor ->
      global (<sensorOrientation>); not checked for unit norm.
  - path: /xsens/joint_angle
    shape: [N, J, 3]
    dtype: packed
    units: deg
    scales: [time, joint_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: MVN's own joint angles (jointAngle, x y z of a ZXY Euler sequence,
      degrees, xsens.md 6.1) when the file has them; kept for comparison
      (euler's importer check), not used for the analysis.  Without <joints> in
      the file, J comes from the values and there is no joint_names scale.
  - path: /xsens/joint_angle_xzy
    shape: [N, J, 3]
    dtype: packed
    units: deg
    scales: [time, joint_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: MVN's joint angles of an XZY Euler sequence (<jointAngleXZY>,
      meant for the shoulders), degrees.
  - path: /xsens/joint_angle_ergo
    shape: [N, E, 3]
    dtype: packed
    units: deg
    scales: [time, ergo_joint_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Ergonomic joint angles, ZXY (<jointAngleErgo>, MVNX 4), degrees,
      in the order of ergo_joint_names.
  - path: /xsens/joint_angle_ergo_xzy
    shape: [N, E, 3]
    dtype: packed
    units: deg
    scales: [time, ergo_joint_names, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Ergonomic joint angles, XZY (<jointAngleErgoXZY>), degrees.
  - path: /xsens/center_of_mass
    shape: [N, 3]
    dtype: packed
    units: m
    scales: [time, ~]
    attributes:
      - {name: description, dtype: string, meaning: The dataset in one line.}
    optional: true
    meaning: Centre of mass position in the global frame (<centerOfMass>; the
      MVNX samples carry the position only, xsens.md 1.5).
  - path: /xsens/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Frame time, (index - first index) / frame_rate - MVN's sample
      grid, gaps included; dimension scale "time".
  - path: /xsens/time_ms
    shape: [N]
    dtype: packed
    units: ms
    scales: [time]
    optional: true
    meaning: The frames' raw `time` attribute (integer ms since the first
      frame; MVNX only).
  - path: /xsens/epoch_ms
    shape: [N]
    dtype: int64
    units: ms
    optional: true
    meaning: The frames' `ms` attribute (UTC Unix epoch ms) when present.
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
  - path: /xsens/joint_names
    shape: [J]
    dtype: string
    optional: true
    meaning: Joint labels of joint_angle (jL5S1, ...), from <joints>;
      dimension scale "joint".
  - path: /xsens/sensor_names
    shape: [S]
    dtype: string
    optional: true
    meaning: Sensor labels from <sensors> (the segments carrying an IMU);
      dimension scale "sensor" of the sensor datasets.
  - path: /xsens/ergo_joint_names
    shape: [E]
    dtype: string
    optional: true
    meaning: Ergonomic joint labels from <ergonomicJointAngles> (T8_Head,
      ...); dimension scale "ergonomic joint".
  - path: /xsens/foot_contact_names
    shape: [C]
    dtype: string
    optional: true
    meaning: Foot contact labels from <footContactDefinition>
      (LeftFoot_Heel, ...); dimension scale "foot contact".
  - path: /xsens/point_names
    shape: [P]
    dtype: string
    optional: true
    meaning: The segment points of <segments> (xsens.md 1.3) as
      "<segment>/<point>" ("Pelvis/jL5S1"; j = joint centre, p = anatomical
      landmark), segments in MVN order; dimension scale "point".
  - path: /xsens/point_position
    shape: [P, 3]
    dtype: float64
    units: m
    optional: true
    scales: [point_names, ~]
    meaning: Each point's position in its segment's frame, relative to the
      segment origin (v4 pos_b, v3 pos_s).
  - path: /xsens/point_segment
    shape: [P]
    dtype: int64
    units: "1"
    optional: true
    meaning: Each point's segment, 0-based index into segment_names.
  - path: /xsens/marker_frame
    shape: [M]
    dtype: int64
    units: "1"
    optional: true
    meaning: Motion frames (0-based row of the frame axis) that carry a
      <marker>, in order.
  - path: /xsens/marker_text
    shape: [M]
    dtype: string
    optional: true
    meaning: The <marker> text of each of those frames (as in the file, at
      most 4096 bytes each; several markers of one frame joined by a line
      break).
