# schema/track.yaml - what stage `track` writes: one group per tracking
# case named in the config (track.cases.<case>), paper Section 4.4, Eq.
# 12-18.  N = samples of a case = round(duration / dt) + 1 (t = 0 is the
# first controller update, after the trim); C = channels of the case, in
# config order.  Sample k is the state after k steps; alpha and alpha_rate
# at sample k are the pattern angle at t_k and the slope of the
# first-order hold over [t_k, t_k + dt] (the last sample repeats the last
# step's slope).  Metrics use the samples with t >= metrics_start.
#
# Attributes of /track/<case> (not checked by h5check, which checks the
# stage group's only): plant ("skydiver" or "tf"), description (when
# configured), dt, duration, delay_setting (the sensing delay, s),
# sense_lowpass (Hz), metrics_start (s); the scalar metrics repeated as
# attributes (rms_error, delay, delay_correlation, max_abs_yaw_rate,
# saturation_fraction, and for the skydiver horizontal_drift,
# horizontal_drift_final, max_tilt); metrics_note (why the delay is NaN,
# when it is); skydiver only: trim_seconds, trim_settled,
# trim_residual_rate.
stage: track
group: /track
meaning: Closed-loop tracking of yaw-rate profiles by controllers driving
  movement patterns through actuation limits (paper Eq. 12-18).

datasets:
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
