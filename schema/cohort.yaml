# schema/cohort.yaml - /cohort: the comparison of several sessions (paper
# Sec. 4: the Student against the Instructor; Fig. 6), written by the
# cohort stage into DIR/cohort.h5, a file with the session file's root
# attributes and provenance conventions (schema/session.yaml).  It reads
# the session files and never writes them.  S = sessions (in the order
# given), K = key numbers (the 12 fixed ones, then one per /fit
# coefficient found in any session, named fit.<name>), C = components set
# against the reference (config `components`), P = plants of all sessions,
# W / A / M / G as in schema/freqresp.yaml for each overlay curve.
stage: cohort
group: /cohort
meaning: Key numbers per session, the reference comparison, every plant's
  margins and the Fig. 6 overlay of selected plants of several sessions.

reads:
  - session files, recorded as "file:<path> <hash>" (the hash of every
    dataset and attribute read from it, lib/summary.h)

config:
  reference:
    type: session name, or null
    default: "null"
    meaning: The session every other is set against (the instructor, say);
      null = the first session given.
  components:
    type: integer [1, 45]
    default: 6
    meaning: PCs of each session set against the reference's (|cosine|
      with its best-matching PC).
  sim_threshold:
    type: number [0, 1]
    default: 0.75
    meaning: Components needed - the fewest n < 45 with Sim_n >= this
      (Eq. 7).
  overlay:
    type: list of plant selectors
    default: "[]"
    meaning: Plants drawn on the Fig. 6 overlay and the key plant of each
      session (the first it has); empty = each session's PC1 plant.
  overlay.<i>.session:
    type: session name, or null
    default: "null"
    meaning: Only this session (null = every session).
  overlay.<i>.plant:
    type: freqresp plant name, or null
    default: "null"
    meaning: The plant of this name (give plant or pc).
  overlay.<i>.pc:
    type: integer [0, 45]
    default: 0
    meaning: Or - the first plant whose pattern is the session's PC of this
      number (1 = PC1).
  overlay.<i>.momentum:
    type: any, full or rigid
    default: any
    meaning: With pc - the formulation the plant was flown in.
  sessions:
    type: map (session name -> skydiver, date)
    default: "{}"
    meaning: Who flew each session and when, for the before/after figure;
      default - the recording's subject label and UTC start.
  sessions.<session>.skydiver:
    type: text, or null
    default: "null"
    meaning: Who flew the session (any text; it reaches pages and figures
      only escaped / quoted).
  sessions.<session>.date:
    type: YYYY-MM-DD, or null
    default: "null"
    meaning: When (UTC).

attributes:
  - name: reference
    dtype: string
    meaning: The reference session's name.
  - name: reference_index
    dtype: float64
    meaning: Its row in the per-session datasets (0-based).
  - name: components
    dtype: float64
    meaning: C, the PCs compared with the reference's.

datasets:
  - path: /cohort/sessions
    shape: [S]
    dtype: string
    meaning: Session names - the folder of OUT/<name>/session.h5, else the
      file name without .h5 (each obeys the name rule).
  - path: /cohort/files
    shape: [S]
    dtype: string
    meaning: The session files as given.
  - path: /cohort/skydiver
    shape: [S]
    dtype: string
    meaning: Who flew each session (config sessions.<name>.skydiver, else
      the recording's subject label, else the session name); free text.
  - path: /cohort/date
    shape: [S]
    dtype: string
    meaning: The session date YYYY-MM-DD (config, else the recording's UTC
      start), "" when unknown.
  - path: /cohort/date_days
    shape: [S]
    dtype: float64
    units: d
    meaning: The date in days since 1970-01-01 UTC (NaN when unknown).
  - path: /cohort/key_names
    shape: [K]
    dtype: string
    meaning: Names of the key-number columns - sim_1, components_needed,
      pc1_explained, pc1_frequency, yaw_rate_frequency, gain_margin,
      w_phase_crossover, phase_margin, w_gain_crossover (of the key
      plant, first amplitude), track_rms_error, track_delay (the first
      track case), validation_rms (the recorded sim run, else the first
      validated), then fit.<coefficient>.
  - path: /cohort/key_units
    shape: [K]
    dtype: string
    meaning: Units of each column ("1", Hz, dB, rad/s, deg, s, ...).
  - path: /cohort/key_numbers
    shape: [S, K]
    dtype: float64
    units: mixed
    meaning: The key numbers of each session (row) in the units of
      key_units; NaN where the session lacks the group.
  - path: /cohort/key_plant
    shape: [S]
    dtype: string
    meaning: The plant whose margins are the key numbers ("" when none
      matched the overlay selectors).
  - path: /cohort/difference
    shape: [S, K]
    dtype: float64
    units: mixed
    meaning: key_numbers minus the reference's row.
  - path: /cohort/pc_cosine
    shape: [S, C]
    dtype: float64
    units: "1"
    meaning: For each PC of each session, |cos| with the reference's
      best-matching PC among its first C (1 = the same pattern up to sign;
      NaN when the DOFs differ or a PCA is missing).
  - path: /cohort/pc_match
    shape: [S, C]
    dtype: float64
    units: "1"
    meaning: That PC of the reference (1-based; 0 when none).
  - path: /cohort/plants/session
    shape: [P]
    dtype: int64
    units: "1"
    optional: true
    meaning: Every plant of every session - its session's row.
  - path: /cohort/plants/plant
    shape: [P]
    dtype: string
    optional: true
    meaning: The plant's name (/freqresp/<plant> of that session).
  - path: /cohort/plants/pc
    shape: [P]
    dtype: int64
    units: "1"
    optional: true
    meaning: The session's PC its pattern is (|cos| >= 0.9999), 0 when none.
  - path: /cohort/plants/momentum
    shape: [P]
    dtype: string
    optional: true
    meaning: full or rigid, "" when not recorded.
  - path: /cohort/plants/trim_settled
    shape: [P]
    dtype: int64
    units: "1"
    optional: true
    meaning: 1 settled, 0 not, -1 not recorded.
  - path: /cohort/plants/gain_margin_db
    shape: [P]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain margin of the first amplitude.
  - path: /cohort/plants/w_phase_crossover
    shape: [P]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Its frequency.
  - path: /cohort/plants/phase_margin_deg
    shape: [P]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase margin of the first amplitude.
  - path: /cohort/plants/w_gain_crossover
    shape: [P]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Its frequency.
  - path: /cohort/overlay/<curve>/omega
    shape: [W]
    dtype: float64
    units: rad/s
    meaning: A copy of the plant's /freqresp/<plant>/omega (curves p001,
      p002, ... in the order the selectors picked them).
  - path: /cohort/overlay/<curve>/amplitude
    shape: [A]
    dtype: float64
    units: rad
    meaning: Its amplitudes.
  - path: /cohort/overlay/<curve>/gain_db
    shape: [A, W]
    dtype: float64
    units: dB
    meaning: Its gain.
  - path: /cohort/overlay/<curve>/phase_deg
    shape: [A, W]
    dtype: float64
    units: deg
    meaning: Its phase.
  - path: /cohort/overlay/<curve>/margins/gain_margin_db
    shape: [M]
    dtype: float64
    units: dB
    optional: true
    meaning: Its margins as in schema/freqresp.yaml.
  - path: /cohort/overlay/<curve>/margins/w_phase_crossover
    shape: [M]
    dtype: float64
    units: rad/s
    optional: true
    meaning: See gain_margin_db.
  - path: /cohort/overlay/<curve>/margins/phase_margin_deg
    shape: [M]
    dtype: float64
    units: deg
    optional: true
    meaning: See gain_margin_db.
  - path: /cohort/overlay/<curve>/margins/w_gain_crossover
    shape: [M]
    dtype: float64
    units: rad/s
    optional: true
    meaning: See gain_margin_db.
  - path: /cohort/overlay/<curve>/margins/gain_crossovers
    shape: [G, 3]
    dtype: float64
    units: "1"
    optional: true
    meaning: Every gain crossover (amplitude index, w rad/s, phase margin
      deg).
  - path: /cohort/overlay/<curve>/margins/kp
    shape: [1]
    dtype: float64
    units: "1"
    meaning: Proportional gain of the open loop.
  - path: /cohort/overlay/<curve>/margins/delay
    shape: [1]
    dtype: float64
    units: s
    meaning: Pure delay of the open loop.

groups:
  - path: /cohort/plants
    optional: true
    meaning: Every plant of every session, one entry each.
  - path: /cohort/overlay
    optional: true
    meaning: The Fig. 6 overlay curves.
  - path: /cohort/overlay/<curve>
    meaning: One curve - a session's plant in the /freqresp/<plant> layout.
    attributes:
      - name: session
        dtype: string
        meaning: The session it comes from.
      - name: plant
        dtype: string
        meaning: Its plant name in that session.
      - name: label
        dtype: string
        meaning: '"<session> <plant>", the legend of the overlay.'
      - name: output
        dtype: string
        meaning: The plant's output (yaw_rate, ...; "" for tf plants).
      - name: momentum
        dtype: string
        optional: true
        meaning: full or rigid, when the session recorded it.
      - name: trim_settled
        dtype: float64
        units: "1"
        optional: true
        meaning: 1 when the plant's operating pose settled in the trim.
