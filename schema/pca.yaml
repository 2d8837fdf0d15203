# schema/pca.yaml - what stage `pca` writes into the session file.
# N = frames in the analysed window of /euler (all frames by default),
# B = L/2 + 1 coherence bins (L = Welch segment in frames), m =
# synergy.components.
# Paper Sections 2.4.1 (Eq. 1-3) and 2.4.5; lib/pca.h is the contract.
# The group also carries the provenance attributes of every stage group
# (program, version, config, config_hash, inputs, complete).
stage: pca
group: /pca
meaning: The movement components (patterns) of the recorded posture, their
  control signals, spectra, coherence with the yaw rate and lag
  correlations.

reads:
  - /euler/angles      # 45 x N, rad
  - /euler/time        # N, s
  - /euler/yaw_rate    # N, rad/s (coherence, yaw-rate frequency)

config:
  window.start:
    type: number
    default: 0
    units: s
    meaning: Start of the analysed window, seconds after the first frame.
  window.duration:
    type: number
    default: 0
    units: s
    meaning: Length of the window; 0 = to the end.  The window must hold >= 45 frames.
  weights:
    type: map (DOF selector = label, joint, glob, Head or Abdomen -> number >= 0)
    default: {}
    meaning: >
      DOF weighting, applied in file order.  The SVD is of
      diag(w) * centred data; the components are then expressed as
      unit-norm poses diag(1/w) v / |diag(1/w) v| and the control signals
      are their exact coordinates (PC^-1 * centred data), so
      neutral + PC * control still reproduces the data.  Without weights
      PC is orthogonal and control = PC^T * centred data (Eq. 2).
  exclude:
    type: list of DOF selectors (labels, joints, globs, Head, Abdomen)
    default: []
    meaning: >
      DOFs left out of the analysis (weight 0).  Each excluded DOF keeps
      one trailing zero-eigenvalue component equal to its unit vector,
      whose control signal is its own deviation from the neutral pose.
  spectrum.min_frequency:
    type: number
    default: 0.05
    units: Hz
    meaning: Lowest frequency a dominant frequency may have (ignores slow drift).
  spectrum.segment:
    type: number > 0
    default: 8
    units: s
    meaning: >
      Welch segment for the coherence with the yaw rate, rounded to a
      power of 2 of frames, halved until at least 3 segments fit.
  synergy.components:
    type: integer [2, 45]
    default: 6
    meaning: Number m of top control signals whose pairwise lags and correlations are computed.
  synergy.max_lag:
    type: number
    default: 2
    units: s
    meaning: Largest lag searched.

attributes:
  - name: sign_rule
    dtype: string
    meaning: The sign rule of /pca/pc, in words.
  - name: eigenvalue_convention
    dtype: string
    meaning: Which of singular_values / eigenvalues / explained the paper's numbers are.
  - name: rank
    dtype: float64
    meaning: Number of components with a nonzero singular value.
  - name: constant_dofs
    dtype: float64
    meaning: Analysed DOFs that are exactly constant over the window (e.g. unmeasured wrists).
  - name: weighted
    dtype: float64
    meaning: 1 when weights other than 0 / 1 were used (PC then not orthogonal).
  - name: sampling_rate
    dtype: float64
    units: Hz
    meaning: (N - 1) / (t_last - t_first), used by the spectra.
  - name: window_start
    dtype: float64
    units: s
    meaning: Time of the first analysed frame (as in /euler/time).
  - name: window_end
    dtype: float64
    units: s
    meaning: Time of the last analysed frame.

datasets:
  - path: /pca/dof_names
    shape: [45]
    dtype: string
    meaning: DOF labels "<Joint>.<angle>" in canonical order; dimension scale "dof".
  - path: /pca/time
    shape: [N]
    dtype: float64
    units: s
    meaning: >
      Frame times of the window, copied from /euler/time so that /pca is
      self-contained for pose programs; dimension scale "time".
  - path: /pca/neutral_pose
    shape: [45]
    dtype: float64
    units: rad
    scales: [dof_names]
    meaning: N_pose, the row means of the data (Eq. 3).  Exactly the value of a constant DOF.
  - path: /pca/pc
    shape: [45, 45]
    dtype: float64
    units: "1"
    scales: [dof_names, ~]
    meaning: >
      The movement components: column i = PC_(i+1), unit norm, ordered by
      decreasing singular value (Eq. 1, data^T = U S PC^T).  Sign rule
      (attribute sign_rule): the entry of largest |value| of each column is
      positive; entries within 1e-9 of it are ties, the lowest DOF index
      decides — so reruns and other machines give the same signs.
      Components of zero singular value (constant or excluded DOFs,
      N <= 45) form a canonical basis: unit DOF vectors where possible
      (pivoted Gram-Schmidt).  Degenerate (equal) singular values leave
      the components within their common subspace undetermined.
  - path: /pca/singular_values
    shape: [45]
    dtype: float64
    units: rad
    meaning: s_i, the diagonal of S in Eq. 1 (what the paper literally calls the eigenvalues).
  - path: /pca/eigenvalues
    shape: [45]
    dtype: float64
    units: rad^2
    meaning: lambda_i = s_i^2 / (N - 1), the eigenvalues of the covariance matrix (variance along PC_i).
  - path: /pca/explained
    shape: [45]
    dtype: float64
    units: "1"
    meaning: >
      lambda_i / sum lambda: the fraction of total posture variance.  These
      are the paper's "normalised eigenvalues in [0, 1]" (Section 2.4.2,
      "percentage of total posture variability", dominant components
      > 0.2, the Student's "PC6 eigenvalue 0.11", the bars of Fig. 3).
  - path: /pca/cumulative
    shape: [45]
    dtype: float64
    units: "1"
    meaning: Running sum of explained (1 at the last nonzero component).
  - path: /pca/singular_fractions
    shape: [45]
    dtype: float64
    units: "1"
    meaning: s_i / sum s, the literal reading of "normalised S", kept for comparison.
  - path: /pca/control_signals
    shape: [45, N]
    dtype: float32
    units: rad
    scales: [~, time]
    meaning: >
      alpha_i(t), row i = control signal (pattern angle) of PC_(i+1):
      PC^T * centred data (Eq. 2; exact coordinates when weighted), zero
      mean.  Stored as float32 (each value the nearest single, relative
      error <= 2^-24; derived from /euler/angles, itself float32), so
      neutral_pose + PC * control_signals gives the recorded angles (Eq. 3)
      within 2^-24 sum_i |PC_ki alpha_i| (~1e-7 rad) - the same precision
      as /euler/angles, half the size of float64.  It is stored at all
      (it is PC^T (angles - neutral)) because sim replays it and the
      figures plot it.
  - path: /pca/dominant_frequency
    shape: [45]
    dtype: float64
    units: Hz
    meaning: >
      Dominant frequency of each control signal: peak of the periodogram
      (Hann window, mean removed, zero-padded to a power of 2 >= 2N) above
      spectrum.min_frequency, refined by a parabola through the log-power
      of the peak bin and its neighbours.  NaN for a constant signal.
  - path: /pca/yaw_rate_frequency
    shape: [1]
    dtype: float64
    units: Hz
    meaning: Dominant frequency of /euler/yaw_rate over the window, same method (the paper's 0.25 Hz).
  - path: /pca/coherence_frequency
    shape: [B]
    dtype: float64
    units: Hz
    meaning: Frequencies b * fs / L of the coherence bins (L = segment_frames); dimension scale "frequency".
  - path: /pca/coherence
    shape: [45, B]
    dtype: float64
    units: "1"
    scales: [~, coherence_frequency]
    attributes:
      - name: segment_frames
        dtype: float64
        meaning: L, the Welch segment length in frames (0 when no coherence was computed).
      - name: segments
        dtype: float64
        meaning: Number of segments averaged.
    meaning: >
      Welch-averaged magnitude-squared coherence |Sxy|^2 / (Sxx Syy) of
      each control signal with the measured yaw rate: Hann segments of L
      frames, 50 % overlap, mean removed per segment (attributes
      segment_frames, segments).  NaN when N < 32.
  - path: /pca/yaw_coherence
    shape: [45]
    dtype: float64
    units: "1"
    meaning: >
      Coherence of each control signal with the yaw rate at the bin
      nearest yaw_rate_frequency: the paper identifies the turning
      component by this match (Section 4.1).
  - path: /pca/synergy/lag
    shape: [m, m]
    dtype: float64
    units: s
    attributes:
      - name: max_lag
        dtype: float64
        units: s
        meaning: The lag range searched.
    meaning: >
      Candidate synergies (Section 2.4.5) among the top m control signals:
      lag[i][j] = the lag tau in [-max_lag, max_lag] maximising
      |r_ij(tau)|, r_ij(tau) = sum_t a_i(t) a_j(t + tau) / sqrt(E_i E_j)
      over the overlap (energies of the overlapping parts).  tau > 0:
      a_j follows a_i by tau.  lag[j][i] = -lag[i][j]; ties go to the
      smaller |tau|.
  - path: /pca/synergy/correlation
    shape: [m, m]
    dtype: float64
    units: "1"
    meaning: r_ij at that lag (signed; -1 = opposite phase, as Eq. 10's PC1/PC4), symmetric, diagonal 1.
