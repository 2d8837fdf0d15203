# schema/freqresp.yaml - /freqresp: frequency responses of movement-pattern
# plants (paper Sec. 2.5, Eq. 9), stability margins of the open loop
# kp x G (negative feedback) and step responses.  One group per plant
# configured under freqresp.plants.<plant>.  W = grid frequencies, A =
# amplitudes, G / P = gain / phase crossovers (all amplitudes), S = step
# samples, K = multisine tones.  Units below are those of a pattern
# angle (rad) -> yaw rate (rad/s) plant; tf test plants are written as
# such.  Plants with a velocity output (fall_rate, forward_velocity,
# lateral_velocity, horizontal_speed) write m/s where rad/s stands
# (response, mean_output, step response and final value).
#
# Attributes of each /freqresp/<plant> group: plant ("skydiver" or "tf"),
# output (skydiver plants: yaw_rate, roll_rate, pitch_rate, fall_rate,
# forward_velocity, lateral_velocity, horizontal_speed), feedback
# ("negative": the sense the margins are stated for), trim_settled
# (skydiver plants: 1 when the neutral pose settled in the trim).
stage: freqresp
group: /freqresp
meaning: Frequency responses by the correlation method, margins and step
  responses of each configured plant.

datasets:
  - path: /freqresp/<plant>/omega
    producer: freqresp
    shape: [W]
    dtype: float64
    units: rad/s
    optional: true
    meaning: The frequency grid, increasing.
  - path: /freqresp/<plant>/amplitude
    producer: freqresp
    shape: [A]
    dtype: float64
    units: rad
    optional: true
    meaning: Input amplitudes A of u(t) = A sin(w t) on the pattern.
  - path: /freqresp/<plant>/response
    producer: freqresp
    shape: [A, W, 2]
    dtype: float64
    units: rad/s/rad
    optional: true
    meaning: Complex response H = 2 (y_s + j y_c) / (A n T) (Eq. 9
      normalised by the integration length), last axis (real, imaginary).
  - path: /freqresp/<plant>/gain_db
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: dB
    optional: true
    scales: [amplitude, omega]
    meaning: 20 log10 |H|.
  - path: /freqresp/<plant>/phase_deg
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: deg
    optional: true
    scales: [amplitude, omega]
    meaning: arg H = atan2(y_c, y_s), unwrapped from the lowest frequency.
  - path: /freqresp/<plant>/steady
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: 1 when periodic steady state was detected before the n
      measured periods, 0 when transient_max was reached first.
  - path: /freqresp/<plant>/transient_periods
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: Periods simulated before the measured window.
  - path: /freqresp/<plant>/linearity/gain_spread_db
    producer: freqresp
    shape: [W]
    dtype: float64
    units: dB
    optional: true
    meaning: Max - min of the gain across amplitudes (0 for a linear plant).
  - path: /freqresp/<plant>/linearity/phase_spread_deg
    producer: freqresp
    shape: [W]
    dtype: float64
    units: deg
    optional: true
    meaning: Max - min of the phase across amplitudes (modulo 360 deg).
  - path: /freqresp/<plant>/linearity/harmonic2
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: Output amplitude at 2w over the amplitude at w.
  - path: /freqresp/<plant>/linearity/harmonic3
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: "1"
    optional: true
    meaning: Output amplitude at 3w over the amplitude at w.
  - path: /freqresp/<plant>/linearity/mean_output
    producer: freqresp
    shape: [A, W]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Mean output over the measured window.
  - path: /freqresp/<plant>/steps/dt
    producer: freqresp
    shape: [W]
    dtype: float64
    units: s
    optional: true
    meaning: Integration step used at each frequency (T / steps_per_period).
  - path: /freqresp/<plant>/steps/steps_per_period
    producer: freqresp
    shape: [W]
    dtype: int64
    units: "1"
    optional: true
    meaning: Steps per period N.
  - path: /freqresp/<plant>/steps/halving_db
    producer: freqresp
    shape: [W]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain change when the step is halved (largest amplitude).
  - path: /freqresp/<plant>/steps/halving_deg
    producer: freqresp
    shape: [W]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase change when the step is halved.
  - path: /freqresp/<plant>/steps/dt_ok
    producer: freqresp
    shape: [W]
    dtype: int64
    units: "1"
    optional: true
    meaning: 1 when the halving criterion (halving_db, halving_deg) was met.
  - path: /freqresp/<plant>/cost/sim_seconds
    producer: freqresp
    shape: [W]
    dtype: float64
    units: s
    optional: true
    meaning: Simulated time of all runs at each frequency.
  - path: /freqresp/<plant>/cost/wall_seconds
    producer: freqresp
    shape: [W]
    dtype: float64
    units: s
    optional: true
    meaning: Wall time spent at each frequency (one worker).
  - path: /freqresp/<plant>/cost/rhs_evals
    producer: freqresp
    shape: [W]
    dtype: int64
    units: "1"
    optional: true
    meaning: Right-hand-side evaluations of the simulator.
  - path: /freqresp/<plant>/cost/total_wall_seconds
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Wall time of the whole sweep.
  - path: /freqresp/<plant>/cost/total_sim_seconds
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Simulated time of the whole sweep.
  - path: /freqresp/<plant>/cost/threads
    producer: freqresp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Worker threads of the sweep.
  - path: /freqresp/<plant>/margins/gain_margin_db
    producer: freqresp
    shape: [M]
    dtype: float64
    units: dB
    optional: true
    meaning: Per amplitude (M = A; 1 for method multisine) the gain margin
      of kp x G at the phase crossover closest to instability; inf when the
      phase never reaches -180 deg on the grid.
  - path: /freqresp/<plant>/margins/w_phase_crossover
    producer: freqresp
    shape: [M]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Its frequency (NaN when none).
  - path: /freqresp/<plant>/margins/phase_margin_deg
    producer: freqresp
    shape: [M]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase margin 180 + arg L at the gain crossover closest to
      instability; inf when |L| < 1 on the whole grid, NaN (undefined) when
      |L| > 1 on the whole grid.
  - path: /freqresp/<plant>/margins/w_gain_crossover
    producer: freqresp
    shape: [M]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Its frequency (NaN when none).
  - path: /freqresp/<plant>/margins/gain_crossovers
    producer: freqresp
    shape: [G, 3]
    dtype: float64
    units: "1"
    optional: true
    meaning: Every gain crossover, rows (amplitude index, w rad/s, phase
      margin deg); interpolated between grid points, never extrapolated.
  - path: /freqresp/<plant>/margins/phase_crossovers
    producer: freqresp
    shape: [P, 3]
    dtype: float64
    units: "1"
    optional: true
    meaning: Every phase crossover, rows (amplitude index, w rad/s, gain
      margin dB).
  - path: /freqresp/<plant>/margins/kp
    producer: freqresp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Proportional gain of the open loop.
  - path: /freqresp/<plant>/margins/delay
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Pure delay of the open loop.
  - path: /freqresp/<plant>/multisine/omega
    producer: freqresp
    shape: [K]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Tone frequencies, harmonics of w0 = min(omega) / resolution
      nearest the grid.
  - path: /freqresp/<plant>/multisine/harmonic
    producer: freqresp
    shape: [K]
    dtype: int64
    units: "1"
    optional: true
    meaning: Harmonic numbers of the tones.
  - path: /freqresp/<plant>/multisine/input_phase
    producer: freqresp
    shape: [K]
    dtype: float64
    units: rad
    optional: true
    meaning: Tone phases (Schroeder or equal phases, improved by clipping).
  - path: /freqresp/<plant>/multisine/response
    producer: freqresp
    shape: [K, 2]
    dtype: float64
    units: rad/s/rad
    optional: true
    meaning: Complex response at the tones (real, imaginary).
  - path: /freqresp/<plant>/multisine/gain_db
    producer: freqresp
    shape: [K]
    dtype: float64
    units: dB
    optional: true
    meaning: Gain at the tones.
  - path: /freqresp/<plant>/multisine/phase_deg
    producer: freqresp
    shape: [K]
    dtype: float64
    units: deg
    optional: true
    meaning: Phase at the tones, unwrapped from the lowest.
  - path: /freqresp/<plant>/multisine/sine_gain_db
    producer: freqresp
    shape: [K]
    dtype: float64
    units: dB
    optional: true
    meaning: The sine method's gain (first amplitude) interpolated at the
      tones (method both).
  - path: /freqresp/<plant>/multisine/sine_phase_deg
    producer: freqresp
    shape: [K]
    dtype: float64
    units: deg
    optional: true
    meaning: The sine method's phase at the tones (method both).
  - path: /freqresp/<plant>/multisine/disagree
    producer: freqresp
    shape: [K]
    dtype: int64
    units: "1"
    optional: true
    meaning: 1 where the two methods differ by more than tol_db or tol_deg.
  - path: /freqresp/<plant>/multisine/tone_amplitude
    producer: freqresp
    shape: [1]
    dtype: float64
    units: rad
    optional: true
    meaning: Amplitude of each tone.
  - path: /freqresp/<plant>/multisine/crest_factor
    producer: freqresp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Peak over RMS of the input.
  - path: /freqresp/<plant>/multisine/steady
    producer: freqresp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: 1 when periodic steady state was detected.
  - path: /freqresp/<plant>/multisine/dt
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Integration step.
  - path: /freqresp/<plant>/multisine/sim_seconds
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Simulated time.
  - path: /freqresp/<plant>/multisine/wall_seconds
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Wall time.
  - path: /freqresp/<plant>/step/time
    producer: freqresp
    shape: [S]
    dtype: float64
    units: s
    optional: true
    meaning: Time from the start of the step (Figs. 11, 12).
  - path: /freqresp/<plant>/step/response
    producer: freqresp
    shape: [S]
    dtype: float64
    units: rad/s
    optional: true
    scales: [time]
    meaning: Output after a step of the pattern angle from the trimmed
      neutral pose.
  - path: /freqresp/<plant>/step/amplitude
    producer: freqresp
    shape: [1]
    dtype: float64
    units: rad
    optional: true
    meaning: Step size.
  - path: /freqresp/<plant>/step/ramp
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Rise of the step (cosine ramp; 0 = ideal step).
  - path: /freqresp/<plant>/step/final_value
    producer: freqresp
    shape: [1]
    dtype: float64
    units: rad/s
    optional: true
    meaning: Mean of the last 5 % of the record.
  - path: /freqresp/<plant>/step/rise_time
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: 10 % to 90 % of the change (NaN if never reached).
  - path: /freqresp/<plant>/step/overshoot
    producer: freqresp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Extreme beyond the final value over the change.
  - path: /freqresp/<plant>/step/undershoot
    producer: freqresp
    shape: [1]
    dtype: float64
    units: "1"
    optional: true
    meaning: Extreme on the wrong side of the start before rising, over
      the change (non-minimum phase).
  - path: /freqresp/<plant>/step/settling_time
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Last time outside the band (2 %) around the final value; NaN
      when not settled within the record.
  - path: /freqresp/<plant>/step/peak_time
    producer: freqresp
    shape: [1]
    dtype: float64
    units: s
    optional: true
    meaning: Time of the extreme in the direction of the change.
