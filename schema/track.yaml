# schema/track.yaml - what stage `track` writes: one group per tracking
# case named in the config (track.cases.<case>), paper Section 4.4, Eq.
# 12-18.  N = samples of a case = round(duration / dt) + 1 (t = 0 is the
# first controller update, after the trim); C = channels of the case, in
# config order.  Sample k is the state after k steps; alpha and alpha_rate
# at sample k are the pattern angle at t_k and the slope of the
# first-order hold over [t_k, t_k + dt] (the last sample repeats the last
# step's slope).  Metrics use the samples with t >= metrics_start.  See
# configs/track/README.md for the control law.
stage: track
group: /track
meaning: Closed-loop tracking of yaw-rate profiles by controllers driving
  movement patterns through actuation limits (paper Eq. 12-18).

reads:
  - /pca/pc                # channels with pc: patterns
  - /pca/neutral_pose      # ... and the session's neutral pose
  - /pca/control_signals   # patterns or references using recorded signals
  - /pca/time
  - /euler/angles          # replaying the recorded joint angles
  - /euler/time
  - /euler/yaw_rate        # references taken from the recording
  - pattern files, recorded as "file:<path> <hash>"
  - /fit/coefficients      # aero fit (issue 12)
  - /fit/coefficient_names
  - subject file (root key `subject`; its canonical YAML is in the config hash)

config:
  aero:
    type: auto, subject or fit
    default: auto
    meaning: The aerodynamic coefficients flown - subject, the subject
      file's; fit, the calibration in /fit (stage fit); auto, fit when the
      session has /fit, else subject.  A new /fit reruns the stage.
  cases.<case>.aero:
    type: auto, subject or fit
    default: the section's aero
    meaning: The coefficients this one flies (as aero).
  cases:
    type: map (case name -> case)
    default: "{}"
    meaning: Tracking cases by name, each written under /track/<case>
      (examples in configs/track/).
  cases.<case>.description:
    type: string
    default: none
    meaning: What the case shows (the group's description attribute).
  cases.<case>.plant:
    type: "skydiver, or {tf: {num: [...], den: [...]}}"
    default: skydiver
    meaning: The plant - the simulated skydiver, or a linear test plant
      G(s) = num / den (coefficients in descending powers of s) driven by
      the sum of the channel angles.
  cases.<case>.neutral:
    type: neutral pose (configs/README.md "The neutral pose")
    default: auto
    meaning: Skydiver plants - the pose the patterns move around.
  cases.<case>.reference:
    type: signal (configs/README.md "Signals") or the recorded yaw rate
    default: "-"
    meaning: The yaw-rate reference Omega_ref (Eq. 12), rad/s.
  cases.<case>.dt:
    type: number (0, 1]
    default: 0.004166666666666667
    units: s
    meaning: Integration and controller step.
  cases.<case>.duration:
    type: number [0, 86400]
    default: 0
    units: s
    meaning: Simulated time; 0 = the reference's span, or 20 s.
  cases.<case>.delay:
    type: number [0, 10]
    default: 0
    units: s
    meaning: Sensing / reaction delay of the fed-back yaw rate.
  cases.<case>.sense_lowpass:
    type: number [0, 1e6]
    default: 5 (skydiver), 0 (tf)
    units: Hz
    meaning: Sensing bandwidth, first order; 0 = none.
  cases.<case>.max_yaw_rate:
    type: number > 0
    default: 20
    units: rad/s
    meaning: Divergence bound on |yaw rate|.
  cases.<case>.max_tilt:
    type: number (0, 180]
    default: 90
    units: deg
    meaning: Divergence bound on the tilt from belly-to-earth.
  cases.<case>.metrics_start:
    type: number [0, 86400]
    default: 0
    units: s
    meaning: Metrics use the samples with t >= this.
  cases.<case>.max_lag:
    type: number (0, 100]
    default: 2
    units: s
    meaning: Tracking-delay search range.
  cases.<case>.trim:
    type: number [0, 3600]
    default: 20
    units: s
    meaning: Skydiver plants - seconds the neutral pose is held to settle
      first.
  cases.<case>.trim_offset_max:
    type: number [0, 1.5]
    default: 0.3
    units: rad
    meaning: Skydiver plants - largest angle of the first channel's pattern
      added to the neutral pose to trim its slow turn to zero yaw rate (the
      operating point the loop starts from, attribute trim_offset); 0 = the
      neutral pose as it is.
  cases.<case>.rho:
    type: number [0, 10]
    default: 0
    units: kg/m^3
    meaning: Skydiver plants - air density override; 0 = the subject's.
  cases.<case>.momentum:
    type: subject, full or rigid
    default: subject
    meaning: Skydiver plants - how limb motion enters the angular momentum
      balance (model.md 4) - full, the pelvis counter-rotates to limb
      motion; rigid, the paper's simulator (Newton-Euler on one body of
      changing inertia).
  cases.<case>.channels:
    type: map (channel name -> channel), at least one
    default: "-"
    meaning: Controller channels by name, in order.
  cases.<case>.channels.<channel>.kp:
    type: number
    default: 0
    units: rad/(rad/s)
    meaning: Proportional gain on Omega_ref - Omega (Eq. 13).
  cases.<case>.channels.<channel>.kf:
    type: number
    default: 0
    units: rad/(rad/s)
    meaning: Feed-forward gain of Omega_ref (Eq. 13).
  cases.<case>.channels.<channel>.kd:
    type: number
    default: 0
    units: rad/(rad/s^2)
    meaning: Feed-forward gain of d Omega_ref / dt (Eq. 16).
  cases.<case>.channels.<channel>.limit.angle:
    type: number >= 0
    default: .inf
    units: rad
    meaning: Bound on |alpha| (Eq. 15); .inf = none.
  cases.<case>.channels.<channel>.limit.rate:
    type: number >= 0
    default: .inf
    units: rad/s
    meaning: Bound on |d alpha / dt| (Eq. 15); .inf = none.
  cases.<case>.channels.<channel>.pattern:
    type: pattern (configs/README.md "Patterns"), e.g. a switch pair
    default: "-"
    meaning: Skydiver plants - the pattern the channel drives (give pattern
      or synergy).
  cases.<case>.channels.<channel>.synergy:
    type: "{k, negative: {base, extra}, positive: {base, extra}}"
    default: "k: 0.8"
    meaning: Eq. 18 - |alpha| (negative.base - k negative.extra) when alpha
      < 0, alpha (positive.base - k positive.extra) otherwise.

datasets:
  - path: /track/<case>/aero_coefficients
    shape: [6]
    dtype: float64
    units: "1"
    optional: true
    meaning: The coefficients flown, C_D, C_L, C_M, C_pitch, C_yaw, C_roll
      (the subject file's or /fit's, attribute aero).
  - path: /track/<case>/aero_moment_bias
    shape: [3]
    dtype: float64
    units: N m
    optional: true
    meaning: The constant body-frame moment flown (B axes; 0 unless the
      subject file or /fit has one).
  - path: /track/<case>/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Sample times from 0 in steps of dt; dimension scale "time".
  - path: /track/<case>/reference
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    meaning: The yaw-rate reference Omega_ref (Eq. 12).
  - path: /track/<case>/reference_rate
    shape: [N]
    dtype: float64
    units: rad/s^2
    scales: [time]
    meaning: d Omega_ref / dt, fed forward by channels with kd (Eq. 16).
  - path: /track/<case>/yaw_rate
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    meaning: The plant's output Omega (skydiver - inertial z of the pelvis'
      angular velocity, model.md 2; tf plant - y of G(s)).
  - path: /track/<case>/error
    shape: [N]
    dtype: float64
    units: rad/s
    scales: [time]
    meaning: Omega_ref - Omega (undelayed, unfiltered).
  - path: /track/<case>/tilt
    shape: [N]
    dtype: float64
    units: rad
    scales: [time]
    meaning: Angle of the pelvis' ventral axis from the downward vertical
      (0 = belly-to-earth; 0 for a tf plant).
  - path: /track/<case>/horizontal_position
    shape: [N, 2]
    dtype: float64
    units: m
    scales: [time, ~]
    optional: true
    meaning: Horizontal CG position (x north, y west) from the trimmed
      start (skydiver only).
  - path: /track/<case>/channel_names
    shape: [C]
    dtype: string
    meaning: Channel names in config order; dimension scale "channel".
  - path: /track/<case>/alpha
    shape: [C, N]
    dtype: float64
    units: rad
    scales: [channel_names, time]
    meaning: Pattern angle alpha_c(t) of each channel, after the limits.
  - path: /track/<case>/alpha_rate
    shape: [C, N]
    dtype: float64
    units: rad/s
    scales: [channel_names, time]
    meaning: d alpha_c / dt over the step starting at each sample.
  - path: /track/<case>/channel/channel_names
    shape: [C]
    dtype: string
    meaning: Channel names (dimension scale of the channel settings).
  - path: /track/<case>/channel/kp
    shape: [C]
    dtype: float64
    units: rad/(rad/s)
    scales: [channel_names]
    meaning: Proportional gain on Omega_ref - Omega (Eq. 13).
  - path: /track/<case>/channel/kf
    shape: [C]
    dtype: float64
    units: rad/(rad/s)
    scales: [channel_names]
    meaning: Feed-forward gain of Omega_ref (Eq. 13).
  - path: /track/<case>/channel/kd
    shape: [C]
    dtype: float64
    units: rad/(rad/s^2)
    scales: [channel_names]
    meaning: Feed-forward gain of d Omega_ref / dt (Eq. 16).
  - path: /track/<case>/channel/angle_limit
    shape: [C]
    dtype: float64
    units: rad
    scales: [channel_names]
    meaning: Bound on |alpha| (Eq. 15); inf = none.
  - path: /track/<case>/channel/rate_limit
    shape: [C]
    dtype: float64
    units: rad/s
    scales: [channel_names]
    meaning: Bound on |d alpha / dt| (Eq. 15); inf = none.
  - path: /track/<case>/metrics/channel_names
    shape: [C]
    dtype: string
    meaning: Channel names (dimension scale of the per-channel metrics).
  - path: /track/<case>/metrics/max_abs_alpha
    shape: [C]
    dtype: float64
    units: rad
    scales: [channel_names]
    meaning: max |alpha_c|.
  - path: /track/<case>/metrics/max_abs_alpha_rate
    shape: [C]
    dtype: float64
    units: rad/s
    scales: [channel_names]
    meaning: max |d alpha_c / dt|.
  - path: /track/<case>/metrics/channel_saturation_fraction
    shape: [C]
    dtype: float64
    units: "1"
    scales: [channel_names]
    meaning: Fraction of controller updates (whole run) in which the
      channel's angle or rate bound clipped the command.
  - path: /track/<case>/metrics/channel_angle_saturation_fraction
    shape: [C]
    dtype: float64
    units: "1"
    scales: [channel_names]
    meaning: ... in which the demand exceeded the angle bound.
  - path: /track/<case>/metrics/channel_rate_saturation_fraction
    shape: [C]
    dtype: float64
    units: "1"
    scales: [channel_names]
    meaning: ... in which the rate bound clipped the step.
  - path: /track/<case>/metrics/rms_error
    shape: [1]
    dtype: float64
    units: rad/s
    meaning: RMS of Omega_ref - Omega.
  - path: /track/<case>/metrics/delay
    shape: [1]
    dtype: float64
    units: s
    meaning: Tracking delay, the lag (> 0 - response behind the reference)
      of the maximum normalised cross-correlation of reference and
      response within +-max_lag, refined by parabolic interpolation; NaN
      when it cannot be estimated (see the metrics_note attribute).
  - path: /track/<case>/metrics/delay_correlation
    shape: [1]
    dtype: float64
    units: "1"
    meaning: The correlation coefficient at that lag (1 = same shape).
  - path: /track/<case>/metrics/max_abs_yaw_rate
    shape: [1]
    dtype: float64
    units: rad/s
    meaning: max |Omega|.
  - path: /track/<case>/metrics/saturation_fraction
    shape: [1]
    dtype: float64
    units: "1"
    meaning: Fraction of controller updates in which any bound of any
      channel clipped the command.
  - path: /track/<case>/metrics/horizontal_drift
    shape: [1]
    dtype: float64
    units: m
    optional: true
    meaning: Largest horizontal distance of the CG from its start
      (skydiver only; includes the trimmed pose's own glide).
  - path: /track/<case>/metrics/horizontal_drift_final
    shape: [1]
    dtype: float64
    units: m
    optional: true
    meaning: That distance at the end.
  - path: /track/<case>/metrics/max_tilt
    shape: [1]
    dtype: float64
    units: rad
    optional: true
    meaning: Largest tilt from belly-to-earth (skydiver only).

groups:
  - path: /track/<case>
    meaning: One case (config key cases.<case>); the scalar metrics are
      repeated as attributes.
    attributes:
      - name: aero
        dtype: string
        optional: true
        meaning: Where the coefficients flown came from - subject or fit
          (aero_coefficients); absent in sessions written before the
          setting existed.
      - name: plant
        dtype: string
        meaning: '"skydiver" or "tf".'
      - {name: dt, dtype: float64, units: s, meaning: Controller and
          integration step.}
      - {name: duration, dtype: float64, units: s, meaning: Simulated time.}
      - {name: delay_setting, dtype: float64, units: s, meaning: The
          configured sensing delay.}
      - {name: sense_lowpass, dtype: float64, units: Hz, meaning: The
          configured sensing bandwidth (0 = none).}
      - {name: metrics_start, dtype: float64, units: s, meaning: Metrics
          use t >= this.}
      - {name: description, dtype: string, optional: true, meaning: The
          configured description.}
      - {name: metrics_note, dtype: string, optional: true, meaning: "Why
          the delay is NaN, when it is."}
      - {name: rms_error, dtype: float64, units: rad/s, meaning: As
          metrics/rms_error.}
      - {name: delay, dtype: float64, units: s, meaning: As metrics/delay.}
      - {name: delay_correlation, dtype: float64, units: "1", meaning: As
          metrics/delay_correlation.}
      - {name: max_abs_yaw_rate, dtype: float64, units: rad/s, meaning: As
          metrics/max_abs_yaw_rate.}
      - {name: saturation_fraction, dtype: float64, units: "1", meaning: As
          metrics/saturation_fraction.}
      - {name: horizontal_drift, dtype: float64, units: m, optional: true,
          meaning: Skydiver only - as metrics/horizontal_drift.}
      - {name: horizontal_drift_final, dtype: float64, units: m, optional:
          true, meaning: Skydiver only - as metrics/horizontal_drift_final.}
      - {name: max_tilt, dtype: float64, units: rad, optional: true,
          meaning: Skydiver only - as metrics/max_tilt.}
      - {name: trim_seconds, dtype: float64, units: s, optional: true,
          meaning: Skydiver only - the trim time.}
      - {name: trim_settled, dtype: float64, units: "1", optional: true,
          meaning: Skydiver only - 1 when the neutral pose settled in the
          trim.}
      - {name: trim_residual_rate, dtype: float64, units: rad/s, optional:
          true, meaning: Skydiver only - body rate left at the end of the
          trim.}
      - {name: trim_offset, dtype: float64, units: rad, optional: true,
          meaning: "Skydiver only - the operating point: alpha_0 of the first
          channel's pattern added to the neutral pose so that its trim ends
          with zero yaw rate (trim.h; 0 = the neutral as it is)."}
      - {name: trim_yaw_rate_neutral, dtype: float64, units: rad/s,
          optional: true, meaning: Skydiver only - the yaw rate the neutral
          pose keeps after the trim.}
      - {name: trim_yaw_rate, dtype: float64, units: rad/s, optional: true,
          meaning: Skydiver only - the yaw rate of the operating pose after
          the trim.}
      - {name: momentum, dtype: string, optional: true, meaning: "Skydiver
          only - the angular momentum formulation flown, full or rigid
          (cases.<case>.momentum, else the subject file's); absent in sessions
          written before the setting existed, which flew full."}
