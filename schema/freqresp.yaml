# schema/freqresp.yaml - /freqresp: frequency responses of movement-pattern
# plants (paper Sec. 2.5, Eq. 9), stability margins of the open loop
# kp x G (negative feedback) and step responses.  One group per plant
# configured under freqresp.plants.<plant>.  W = grid frequencies, A =
# amplitudes, M = margin rows (A; 1 for method multisine), G / P = gain /
# phase crossovers (all amplitudes), S = step samples, K = multisine
# tones, D = uncertainty directions, U = 2 D.  Units are those of a
# pattern angle (rad) -> yaw rate (rad/s) plant (tf test plants are
# written as such); plants with a velocity
# output (fall_rate, forward_velocity, lateral_velocity,
# horizontal_speed) write m/s where rad/s stands (response, mean_output,
# step response and final value), hence the unit lists below.
stage: freqresp
group: /freqresp
meaning: Frequency responses by the correlation method, margins and step
  responses of each configured plant.

reads:
  - /pca/pc                # skydiver plants with pc: patterns
  - /pca/neutral_pose      # ... and the session's neutral pose
  - pattern files, recorded as "file:<path> <hash>"
  - /fit/coefficients      # aero fit (issue 12)
  - /fit/coefficient_names
  - /fit/covariance        # plants with uncertainty
  - /fit/free
  - subject file (root key `subject`; its canonical YAML is in the config hash)

config:
  aero:
    type: auto, subject or fit
    default: auto
    meaning: The aerodynamic coefficients flown - subject, the subject
      file's; fit, the calibration in /fit (stage fit); auto, fit when the
      session has /fit, else subject.  A new /fit reruns the stage.
  plants.<plant>.aero:
    type: auto, subject or fit
    default: the section's aero
    meaning: The coefficients this one flies (as aero).
  uncertainty:
    type: mapping
    default: "{directions: 0, sigma: 1}"
    meaning: Margins across the fitted coefficients' uncertainty, for
      plants flying /fit (method sine or both).
  uncertainty.directions:
    type: integer [0, 10]
    default: 0
    meaning: Each plant is also flown along this many principal directions
      of /fit/covariance (free coefficients and bias, the largest first),
      at +- sigma, one amplitude (the first); 0 = none.
  uncertainty.sigma:
    type: number (0, 10]
    default: 1
    meaning: Standard deviations along each direction.
  plants.<plant>.uncertainty:
    type: integer [0, 10]
    default: uncertainty.directions
    meaning: The plant's own number of directions.
  omega:
    type: list of rad/s, or {min, max, per_decade}
    default: "{min: 0.01, max: 100, per_decade: 10}"
    units: rad/s
    meaning: The frequency grid - a list, or a logarithmic grid.
  omega.min:
    type: number > 0
    default: 0.01
    units: rad/s
    meaning: Lowest frequency of the logarithmic grid.
  omega.max:
    type: number > 0
    default: 100
    units: rad/s
    meaning: Highest frequency of the logarithmic grid.
  omega.per_decade:
    type: number (0, 1000]
    default: 10
    meaning: Points per decade of the logarithmic grid.
  amplitudes:
    type: list of numbers (at least one)
    default: [0.1, 0.3]
    units: rad
    meaning: Input amplitudes A of the pattern angle, measured at every
      frequency.
  periods:
    type: integer [2, 10000]
    default: 10
    meaning: n of Eq. 9, periods integrated after periodic steady state.
  method:
    type: sine, multisine or both
    default: sine
    meaning: sine = Eq. 9 per frequency; multisine = all frequencies in one
      run (a quick look); both = compared.
  threads:
    type: integer [0, 1024]
    default: 0
    meaning: Worker threads; 0 = all cores.
  steady_tol:
    type: number (0, 0.1]
    default: 0.0001
    meaning: Periodic steady state - transient left in the window, relative
      to the response.
  transient_max:
    type: number >= 0
    default: 300
    units: s
    meaning: Give up waiting for steady state after this long (and
      transient_max_periods periods).
  transient_max_periods:
    type: integer [1, 1000000]
    default: 20
    meaning: See transient_max.
  steps_min:
    type: integer [8, 2^20]
    default: 64
    meaning: Fewest integration steps per period.
  steps_max:
    type: integer [16, 2^26]
    default: 1048576
    meaning: Most steps per period the step halving may reach.
  halving_db:
    type: number (0, 10]
    default: 0.05
    units: dB
    meaning: A step is accepted when halving it changes the gain by less ...
  halving_deg:
    type: number (0, 90]
    default: 0.5
    units: deg
    meaning: ... and the phase by less.
  trim:
    type: number [0, 3600]
    default: 60
    units: s
    meaning: Seconds the neutral pose is held to settle (model.md 4).
  trim_offset_max:
    type: number [0, 1.5]
    default: 0.3
    units: rad
    meaning: Largest angle of a plant's own pattern added to the neutral
      pose to trim its slow turn to zero yaw rate (the operating point,
      attribute trim_offset); 0 = linearise around the neutral pose as it
      is.
  trim_dt:
    type: number (0, 1]
    default: 0.004166666666666667
    units: s
    meaning: Integration step of the trim.
  multisine.amplitude:
    type: number
    default: 0.3
    units: rad
    meaning: Peak of the multisine input.
  multisine.resolution:
    type: integer [1, 1000]
    default: 3
    meaning: Base frequency = lowest grid frequency / resolution.
  multisine.periods:
    type: integer [1, 100]
    default: 1
    meaning: Base periods measured.
  multisine.steps_min:
    type: integer [4, 4096]
    default: 16
    meaning: Steps per period of the highest tone.
  multisine.tol_db:
    type: number > 0
    default: 1
    units: dB
    meaning: Report tones where the multisine differs from the sine method
      by more ...
  multisine.tol_deg:
    type: number > 0
    default: 10
    units: deg
    meaning: ... or by more.
  step.enabled:
    type: boolean
    default: true
    meaning: Compute the step response (Figs. 11, 12).
  step.amplitude:
    type: number
    default: 0.1
    units: rad
    meaning: Step of the pattern angle.
  step.duration:
    type: number (0, 1e5]
    default: 20
    units: s
    meaning: Seconds simulated.
  step.dt:
    type: number (0, 1]
    default: 0.01
    units: s
    meaning: Integration step.
  step.ramp:
    type: number [0, 100]
    default: 0.1
    units: s
    meaning: The step rises with a cosine over this time (a pose cannot
      jump); 0 = ideal step.
  step.band:
    type: number (0, 1]
    default: 0.02
    meaning: Settling band, fraction of the change.
  select:
    type: list of plant names
    default: []
    meaning: Plants to measure; empty = all of plants.
  plants:
    type: map (plant name -> plant)
    default: "{}"
    meaning: Plants by name (letters, digits and _ . - +), each written
      under /freqresp/<plant>.
  plants.<plant>.pattern:
    type: pattern (configs/README.md "Patterns")
    default: "-"
    meaning: A skydiver plant - the movement pattern driven by the input
      (give pattern or tf).
  plants.<plant>.neutral:
    type: neutral pose (configs/README.md "The neutral pose")
    default: auto
    meaning: The pose the pattern moves around.
  plants.<plant>.output:
    type: yaw_rate, roll_rate, pitch_rate, fall_rate, forward_velocity,
      lateral_velocity, horizontal_speed or body_yaw_rate
    default: yaw_rate
    meaning: The skydiver plant's output (body_yaw_rate - inertial z of the
      whole body's angular velocity I^-1 H, the locked-body rate, rad/s).
  plants.<plant>.momentum:
    type: subject, full or rigid
    default: subject
    meaning: How limb motion enters the angular momentum balance (model.md
      4) - full, the pelvis counter-rotates to limb motion (H = I w +
      h_rel); rigid, the paper's simulator (Newton-Euler on one body of
      changing inertia, H = I w), whose Bode plots (Figs. 6, 7, 9, 10, 15)
      have no counter-rotation term.
  plants.<plant>.tf:
    type: "{num: [...], den: [...]}"
    default: "-"
    meaning: A linear test plant G(s) = num / den, coefficients in
      descending powers of s.
  plants.<plant>.kp:
    type: number, non-zero
    default: 1
    meaning: Proportional gain of the open loop kp x G (negative feedback).
  plants.<plant>.delay:
    type: number >= 0
    default: 0
    units: s
    meaning: Pure delay in the open loop.
  plants.<plant>.dt_max:
    type: number
    default: 0.2 (skydiver), 0 (tf - from the poles)
    units: s
    meaning: Coarsest integration step tried; halving refines it per
      frequency.

datasets:
  - path: /freqresp/<plant>/aero_coefficients
    shape: [6]
    dtype: float64
    units: "1"
    optional: true
    meaning: The coefficients flown, C_D, C_L, C_M, C_pitch, C_yaw, C_roll
      (the subject file's or /fit's, attribute aero).
  - path: /freqresp/<plant>/aero_moment_bias
    shape: [3]
    dtype: float64
    units: N m
    optional: true
    meaning: The constant body-frame moment flown (B axes; 0 unless the
      subject file or /fit has one).
  - path: /freqresp/<plant>/uncertainty/sigma
    shape: [D]
    dtype: float64
    units: mixed
    optional: true
    meaning: Standard deviation of u along each direction (sqrt of the covariance's eigenvalue; u = log for the coefficients, N m for the bias).
  - path: /freqresp/<plant>/uncertainty/direction
    shape: [D, 10]
    dtype: float64
    units: "1"
    optional: true
    meaning: Unit vector of each direction over /fit/coefficient_names (its largest entry positive).
  - path: /freqresp/<plant>/uncertainty/step
    shape: [U]
    dtype: float64
    units: "1"
    optional: true
    meaning: Row j flies +sigma (even j) or -sigma (odd j) along direction j / 2, in standard deviations.
  - path: /freqresp/<plant>/uncertainty/gain_margin_db
    shape: [U]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain margin of each flight (as margins/gain_margin_db).
  - path: /freqresp/<plant>/uncertainty/phase_margin_deg
    shape: [U]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase margin of each flight.
  - path: /freqresp/<plant>/uncertainty/w_gain_crossover
    shape: [U]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Gain crossover of each flight.
  - path: /freqresp/<plant>/uncertainty/w_phase_crossover
    shape: [U]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Phase crossover of each flight.
  - path: /freqresp/<plant>/uncertainty/gain_db
    shape: [U, W]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain of each flight at the grid (first amplitude).
  - path: /freqresp/<plant>/uncertainty/phase_deg
    shape: [U, W]
    dtype: float64
    units: deg
    optional: true
    meaning: Unwrapped phase of each flight.
  - path: /freqresp/<plant>/omega
    shape: [W]
    dtype: float64
    units: rad/s
    optional: true
    meaning: The frequency grid, increasing.
  - path: /freqresp/<plant>/amplitude
    shape: [A]
    dtype: float64
    units: rad
    optional: true
    meaning: Input amplitudes A of u(t) = A sin(w t) on the pattern.
  - path: /freqresp/<plant>/response
    shape: [A, W, 2]
    dtype: float64
    units: [rad/s/rad, m/s/rad]
    optional: true
    meaning: Complex response H = 2 (y_s + j y_c) / (A n T) (Eq. 9
      normalised by the integration length), last axis (real, imaginary).
  - path: /freqresp/<plant>/gain_db
    shape: [A, W]
    dtype: float64
    units: dB
    optional: true
    scales: [amplitude, omega]
    meaning: 20 log10 |H|.
  - path: /freqresp/<plant>/phase_deg
    shape: [A, W]
    dtype: float64
    units: deg
    optional: true
    scales: [amplitude, omega]
    meaning: arg H = atan2(y_c, y_s), unwrapped from the lowest frequency.
  - path: /freqresp/<plant>/dof_names
    shape: [45]
    dtype: string
    optional: true
    meaning: Skydiver plants - DOF labels "<Joint>.<angle>" in canonical
      order; dimension scale "dof" of neutral_pose and pattern.
  - path: /freqresp/<plant>/neutral_pose
    shape: [45]
    dtype: float64
    units: rad
    optional: true
    scales: [dof_names]
    meaning: Skydiver plants - the neutral pose asked for, edits applied
      (Eq. 4 N_pose).
  - path: /freqresp/<plant>/operating_pose
    shape: [45]
    dtype: float64
    units: rad
    optional: true
    scales: [dof_names]
    meaning: Skydiver plants - the trimmed operating pose the responses are
      measured around, neutral_pose + pattern(trim_offset); the input
      angle moves the pose from here.
  - path: /freqresp/<plant>/pattern
    shape: [45]
    dtype: float64
    units: rad/rad
    optional: true
    scales: [dof_names]
    meaning: Skydiver plants - the pattern driven by u(t), modifiers
      applied (edits, mask, normalize, weight); for a switched pair the
      half driven by u >= 0.
  - path: /freqresp/<plant>/pattern_negative
    shape: [45]
    dtype: float64
    units: rad/rad
    optional: true
    scales: [dof_names]
    meaning: Switched pairs (Eq. 11) - the half driven by |u| while u < 0.
  - path: /freqresp/<plant>/steady
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: 1 when periodic steady state was detected before the n
      measured periods, 0 when transient_max was reached first.
  - path: /freqresp/<plant>/transient_periods
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: Periods simulated before the measured window.
  - path: /freqresp/<plant>/linearity/gain_spread_db
    shape: [W]
    dtype: float64
    units: dB
    optional: true
    meaning: Max - min of the gain across amplitudes (0 for a linear plant).
  - path: /freqresp/<plant>/linearity/phase_spread_deg
    shape: [W]
    dtype: float64
    units: deg
    optional: true
    meaning: Max - min of the phase across amplitudes (modulo 360 deg).
  - path: /freqresp/<plant>/linearity/harmonic2
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: Output amplitude at 2w over the amplitude at w.
  - path: /freqresp/<plant>/linearity/harmonic3
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: Output amplitude at 3w over the amplitude at w.
  - path: /freqresp/<plant>/linearity/mean_output
    shape: [A, W]
    dtype: float64
    units: [rad/s, m/s]
    optional: true
    meaning: Mean output over the measured window.
  - path: /freqresp/<plant>/steps/dt
    shape: [W]
    dtype: float64
    units: s
    optional: true
    meaning: Integration step used at each frequency (T / steps_per_period).
  - path: /freqresp/<plant>/steps/steps_per_period
    shape: [W]
    dtype: int64
    units: "1"
    optional: true
    meaning: Steps per period N.
  - path: /freqresp/<plant>/steps/halving_db
    shape: [W]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain change when the step is halved (largest amplitude).
  - path: /freqresp/<plant>/steps/halving_deg
    shape: [W]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase change when the step is halved.
  - path: /freqresp/<plant>/steps/dt_ok
    shape: [W]
    dtype: int64
    units: "1"
    optional: true
    meaning: 1 when the halving criterion (halving_db, halving_deg) was met.
  - path: /freqresp/<plant>/cost/sim_seconds
    shape: [W]
    dtype: float64
    units: s
    optional: true
    meaning: Simulated time of all runs at each frequency.
  - path: /freqresp/<plant>/cost/wall_seconds
    shape: [W]
    dtype: float64
    units: s
    optional: true
    meaning: Wall time spent at each frequency (one worker).
  - path: /freqresp/<plant>/cost/rhs_evals
    shape: [W]
    dtype: int64
    units: "1"
    optional: true
    meaning: Right-hand-side evaluations of the simulator.
  - path: /freqresp/<plant>/cost/total_wall_seconds
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Wall time of the whole sweep.
  - path: /freqresp/<plant>/cost/total_sim_seconds
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Simulated time of the whole sweep.
  - path: /freqresp/<plant>/cost/threads
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Worker threads of the sweep.
  - path: /freqresp/<plant>/margins/gain_margin_db
    shape: [M]
    dtype: float64
    units: dB
    optional: true
    meaning: Per amplitude (M = A; 1 for method multisine) the gain margin
      of kp x G at the phase crossover closest to instability; inf when the
      phase never reaches -180 deg on the grid.
  - path: /freqresp/<plant>/margins/w_phase_crossover
    shape: [M]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Its frequency (NaN when none).
  - path: /freqresp/<plant>/margins/phase_margin_deg
    shape: [M]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase margin 180 + arg L at the gain crossover closest to
      instability; inf when |L| < 1 on the whole grid, NaN (undefined) when
      |L| > 1 on the whole grid.
  - path: /freqresp/<plant>/margins/w_gain_crossover
    shape: [M]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Its frequency (NaN when none).
  - path: /freqresp/<plant>/margins/gain_crossovers
    shape: [G, 3]
    dtype: float64
    units: "1"
    optional: true
    meaning: Every gain crossover, rows (amplitude index, w rad/s, phase
      margin deg); interpolated between grid points, never extrapolated.
  - path: /freqresp/<plant>/margins/phase_crossovers
    shape: [P, 3]
    dtype: float64
    units: "1"
    optional: true
    meaning: Every phase crossover, rows (amplitude index, w rad/s, gain
      margin dB).
  - path: /freqresp/<plant>/margins/kp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Proportional gain of the open loop.
  - path: /freqresp/<plant>/margins/delay
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Pure delay of the open loop.
  - path: /freqresp/<plant>/multisine/omega
    shape: [K]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Tone frequencies, harmonics of w0 = min(omega) / resolution
      nearest the grid.
  - path: /freqresp/<plant>/multisine/harmonic
    shape: [K]
    dtype: int64
    units: "1"
    optional: true
    meaning: Harmonic numbers of the tones.
  - path: /freqresp/<plant>/multisine/input_phase
    shape: [K]
    dtype: float64
    units: rad
    optional: true
    meaning: Tone phases (Schroeder or equal phases, improved by clipping).
  - path: /freqresp/<plant>/multisine/response
    shape: [K, 2]
    dtype: float64
    units: [rad/s/rad, m/s/rad]
    optional: true
    meaning: Complex response at the tones (real, imaginary).
  - path: /freqresp/<plant>/multisine/gain_db
    shape: [K]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain at the tones.
  - path: /freqresp/<plant>/multisine/phase_deg
    shape: [K]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase at the tones, unwrapped from the lowest.
  - path: /freqresp/<plant>/multisine/sine_gain_db
    shape: [K]
    dtype: float64
    units: dB
    optional: true
    meaning: The sine method's gain (first amplitude) interpolated at the
      tones (method both).
  - path: /freqresp/<plant>/multisine/sine_phase_deg
    shape: [K]
    dtype: float64
    units: deg
    optional: true
    meaning: The sine method's phase at the tones (method both).
  - path: /freqresp/<plant>/multisine/disagree
    shape: [K]
    dtype: int64
    units: "1"
    optional: true
    meaning: 1 where the two methods differ by more than tol_db or tol_deg.
  - path: /freqresp/<plant>/multisine/tone_amplitude
    shape: [1]
    dtype: float64
    units: rad
    optional: true
    meaning: Amplitude of each tone.
  - path: /freqresp/<plant>/multisine/crest_factor
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Peak over RMS of the input.
  - path: /freqresp/<plant>/multisine/steady
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: 1 when periodic steady state was detected.
  - path: /freqresp/<plant>/multisine/dt
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Integration step.
  - path: /freqresp/<plant>/multisine/sim_seconds
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Simulated time.
  - path: /freqresp/<plant>/multisine/wall_seconds
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Wall time.
  - path: /freqresp/<plant>/step/time
    shape: [S]
    dtype: float64
    units: s
    optional: true
    meaning: Time from the start of the step (Figs. 11, 12).
  - path: /freqresp/<plant>/step/response
    shape: [S]
    dtype: float64
    units: [rad/s, m/s]
    optional: true
    scales: [time]
    meaning: Output after a step of the pattern angle from the trimmed
      neutral pose.
  - path: /freqresp/<plant>/step/amplitude
    shape: [1]
    dtype: float64
    units: rad
    optional: true
    meaning: Step size.
  - path: /freqresp/<plant>/step/ramp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Rise of the step (cosine ramp; 0 = ideal step).
  - path: /freqresp/<plant>/step/final_value
    shape: [1]
    dtype: float64
    units: [rad/s, m/s]
    optional: true
    meaning: Mean of the last 5 % of the record.
  - path: /freqresp/<plant>/step/rise_time
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: 10 % to 90 % of the change (NaN if never reached).
  - path: /freqresp/<plant>/step/overshoot
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Extreme beyond the final value over the change.
  - path: /freqresp/<plant>/step/undershoot
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Extreme on the wrong side of the start before rising, over
      the change (non-minimum phase).
  - path: /freqresp/<plant>/step/settling_time
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Last time outside the band (2 %) around the final value; NaN
      when not settled within the record.
  - path: /freqresp/<plant>/step/peak_time
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Time of the extreme in the direction of the change.

groups:
  - path: /freqresp/<plant>
    meaning: One plant (config key plants.<plant>).
    attributes:
      - name: aero
        dtype: string
        optional: true
        meaning: Where the coefficients flown came from - subject or fit
          (aero_coefficients); absent in sessions written before the
          setting existed.
      - name: plant
        dtype: string
        meaning: '"skydiver" (a pattern driving the simulator) or "tf" (a
          linear test plant).'
      - name: output
        dtype: string
        optional: true
        meaning: "Skydiver plants: the output measured (yaw_rate, roll_rate,
          pitch_rate, fall_rate, forward_velocity, lateral_velocity,
          horizontal_speed, body_yaw_rate)."
      - name: momentum
        dtype: string
        optional: true
        meaning: "Skydiver plants: the formulation simulated, full or rigid
          (plants.<plant>.momentum); absent in sessions written before the
          setting existed, which flew full."
      - name: feedback
        dtype: string
        meaning: '"negative": the sense the margins are stated for.'
      - name: trim_settled
        dtype: float64
        units: "1"
        optional: true
        meaning: "Skydiver plants: 1 when the operating pose settled in the
          trim (residual rates and accelerations below dyn.h's
          tolerances)."
      - name: trim_offset
        dtype: float64
        units: rad
        optional: true
        meaning: "Skydiver plants: the operating point, alpha_0 of
          operating_pose = neutral_pose + pattern(alpha_0), the angle of the
          plant's own pattern that trims the neutral pose's slow turn to
          zero yaw rate (0 = the neutral pose as it is: it did not turn, the
          search was off, or no angle within trim_offset_max trims it)."
      - name: trim_yaw_rate_neutral
        dtype: float64
        units: rad/s
        optional: true
        meaning: "Skydiver plants: the yaw rate the neutral pose keeps after
          the trim."
      - name: trim_yaw_rate
        dtype: float64
        units: rad/s
        optional: true
        meaning: "Skydiver plants: the yaw rate of the operating pose after
          the trim."
