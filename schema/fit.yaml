# schema/fit.yaml - /fit: the model calibrated to the skydiver (issue 12;
# the paper's Sec. 2.1: six aerodynamic parameters "selected so that all
# the manoeuvres were closely reconstructed").  The recording is flown in
# windows that restart from the measured state; the parameters minimise
# the weighted residuals of the fit windows (lib/fit.h).  P = 10
# parameters (C_D, C_L, C_M, C_pitch, C_yaw, C_roll, moment_bias_x/y/z,
# air_speed, every one listed whether fitted or not), F = the free ones,
# C = 7 channels, S = 3 splits (fit, held_out, validation), W = windows,
# N = samples of the time series (the session's windows, every
# `decimate`-th frame after each window's start).  u is the variable fitted:
# log(value) for the six coefficients, the value for the bias and the air
# speed; standard errors, covariance and correlation are of u (so a
# coefficient's standard error is relative).
stage: fit
group: /fit
meaning: Aerodynamic coefficients fitted to the recording, their
  uncertainty and identifiability, and the replay errors before and after.

reads:
  - /euler/time
  - /euler/attitude
  - /euler/angular_velocity
  - /euler/yaw_rate
  - /euler/angles
  - /euler/dof_valid
  - /xsens/position         # the pelvis positions (CG velocity), when present
  - /xsens/segment_names
  - the validation session (fit.validation), recorded as "file:<path> <hash>"
  - subject file (root key `subject`) and fit.truth; their canonical YAML is in the config hash

config:
  window:
    type: number (0, 600]
    default: 3
    units: s
    meaning: Length of a replay window; each restarts from the measured
      attitude, body rates and CG velocity.
  holdout:
    type: mapping
    default: "{every: 4, range: []}"
    meaning: Windows held out of the fit (validation on the same session).
  holdout.every:
    type: integer [0, 100000]
    default: 4
    meaning: Every n-th window is held out (the n-th, 2n-th, ...); 0 =
      none.
  holdout.range:
    type: "[start, end] or []"
    default: "[]"
    units: s
    meaning: Windows starting in this range (seconds from the first frame)
      are held out too.
  validation:
    type: path or null
    default: null
    meaning: A second session file (through euler, with the same 45 DOFs)
      whose windows are all validation windows.
  truth:
    type: path or null
    default: null
    meaning: A subject file whose coefficients are replayed too (for a
      synthetic recording, the truth that flew it), the RMS column truth;
      with air_speed free its air speed is fitted to it alone.
  channels:
    type: list of channel names
    default: "[roll_rate, pitch_rate, yaw_rate, roll, pitch,
      horizontal_velocity, vertical_velocity]"
    meaning: Channels in the objective.  The velocity channels need the
      pelvis positions (/xsens/position).
  noise:
    type: mapping
    default: "the paper's validation errors"
    meaning: Expected noise of each channel; its residuals are divided by
      it.
  noise.roll_rate:
    type: number > 0
    default: 0.15
    units: rad/s
    meaning: Roll rate (body Z axis).
  noise.pitch_rate:
    type: number > 0
    default: 0.15
    units: rad/s
    meaning: Pitch rate (body X axis).
  noise.yaw_rate:
    type: number > 0
    default: 0.15
    units: rad/s
    meaning: Yaw rate (inertial z).
  noise.roll:
    type: number > 0
    default: 0.05
    units: rad
    meaning: Roll attitude -asin(X_B . z).
  noise.pitch:
    type: number > 0
    default: 0.05
    units: rad
    meaning: Pitch attitude asin(Z_B . z).
  noise.horizontal_velocity:
    type: number > 0
    default: 0.45
    units: m/s
    meaning: Each horizontal component of the CG velocity.
  noise.vertical_velocity:
    type: number > 0
    default: 1.5
    units: m/s
    meaning: Vertical CG velocity.
  air_speed:
    type: number [0, 200] or auto; required
    default: null (required)
    units: m/s
    meaning: Upward speed of the tunnel air, when the recording's vertical
      positions are relative to the ground; 0 = relative to the air (free
      fall).  auto = the mean measured vertical velocity plus the terminal
      speed of the mean pose, a start value only (air_speed must then be
      free).  Required when the config has a fit section; without one the
      stage has nothing to do and leaves the session alone.
  free:
    type: list of parameter names
    default: "[C_D, C_L, C_M, C_pitch, C_yaw, C_roll]"
    meaning: Parameters fitted; the others stay at the subject file's
      values (the bias) or at air_speed.
  bounds:
    type: mapping
    default: "-"
    meaning: "[lower, upper] of each parameter's value; the start must lie
      strictly inside."
  bounds.C_D:
    type: "[lower, upper]"
    default: "[0.005, 10]"
    meaning: Drag coefficient.
  bounds.C_L:
    type: "[lower, upper]"
    default: "[0.005, 10]"
    meaning: Lift coefficient.
  bounds.C_M:
    type: "[lower, upper]"
    default: "[0.005, 10]"
    meaning: Segment moment coefficient.
  bounds.C_pitch:
    type: "[lower, upper]"
    default: "[0.005, 10]"
    meaning: Pitch damping.
  bounds.C_yaw:
    type: "[lower, upper]"
    default: "[0.005, 10]"
    meaning: Yaw damping.
  bounds.C_roll:
    type: "[lower, upper]"
    default: "[0.005, 10]"
    meaning: Roll damping.
  bounds.moment_bias_x:
    type: "[lower, upper]"
    default: "[-20, 20]"
    units: N m
    meaning: Constant moment about B's X axis.
  bounds.moment_bias_y:
    type: "[lower, upper]"
    default: "[-20, 20]"
    units: N m
    meaning: Constant moment about B's Y axis.
  bounds.moment_bias_z:
    type: "[lower, upper]"
    default: "[-20, 20]"
    units: N m
    meaning: Constant moment about B's Z axis.
  bounds.air_speed:
    type: "[lower, upper]"
    default: "[0, 150]"
    units: m/s
    meaning: Tunnel air speed.
  prior:
    type: mapping
    default: "-"
    meaning: Weak prior towards the start values, as extra residuals (u -
      u_start) / sigma; 0 = none.
  prior.coefficients:
    type: number [0, 100]
    default: 0
    meaning: Sigma of log(coefficient / start) (1 = a factor e).
  prior.moment_bias:
    type: number [0, 1000]
    default: 0
    units: N m
    meaning: Sigma of each bias component.
  prior.air_speed:
    type: number [0, 1000]
    default: 0
    units: m/s
    meaning: Sigma of the air speed.
  dt:
    type: number (0, 0.1]
    default: 0.004166666666666667
    units: s
    meaning: Largest integration step; each frame interval is stepped in
      equal parts.
  decimate:
    type: integer [1, 1000]
    default: 4
    meaning: A residual every n-th frame.
  state_smoothing:
    type: number [0, 10]
    default: 0.1
    units: s
    meaning: Span of the measured rates' average and of the CG velocity's
      local least-squares slope (the windows' start states).
  lowpass:
    type: number [0, 1000]
    default: 10
    units: Hz
    meaning: Zero-phase low-pass of the replayed joint angles (model.md 4);
      0 = none.
  max_iterations:
    type: integer [1, 10000]
    default: 50
    meaning: Trust-region iterations at most.
  xtol:
    type: number (0, 1]
    default: 1e-06
    meaning: Stop on a relative step below this (GSL driver).
  gtol:
    type: number (0, 1]
    default: 1e-06
    meaning: Stop on a scaled gradient below this.
  ftol:
    type: number (0, 1]
    default: 1e-08
    meaning: Stop on a relative cost change below this.
  fd_step:
    type: number (0, 0.1]
    default: 0.0001
    meaning: Finite-difference step of the Jacobian columns (in the
      optimiser's variable, and in u for the uncertainty).
  identifiable:
    type: number (0, 10]
    default: 0.05
    meaning: A parameter is identifiable when its relative standard error
      is below this.
  bias_scale:
    type: number (0, 1000]
    default: 1
    units: N m
    meaning: The bias' standard error is taken relative to max(|bias|,
      this).
  threads:
    type: integer [0, 1024]
    default: 0
    meaning: Worker threads for the window flights; 0 = all cores.
  momentum:
    type: subject, full or rigid
    default: subject
    meaning: The angular momentum formulation the fit flies (model.md 4).

attributes:
  - {name: iterations, dtype: float64, units: "1", meaning: "Trust-region
      iterations."}
  - {name: flights, dtype: float64, units: "1", meaning: "Flights of every
      fit window during the fit and its uncertainty (each Jacobian column
      is one)."}
  - {name: status, dtype: float64, units: "1", meaning: "GSL driver status:
      0 converged, 11 (GSL_EMAXITER) iteration limit, 27 (GSL_ENOPROG) no
      progress."}
  - {name: cost_start, dtype: float64, units: "1", meaning: "1/2 |r|^2 of
      the objective at the start values."}
  - {name: cost_end, dtype: float64, units: "1", meaning: "The same at the
      fitted values."}
  - {name: condition_number, dtype: float64, units: "1", meaning: The
      dataset condition_number.}
  - {name: seconds, dtype: float64, units: s, meaning: Wall time of the fit
      and its uncertainty.}
  - {name: window, dtype: float64, units: s, meaning: Window length.}
  - {name: diverged_before, dtype: float64, units: "1", meaning: Windows
      whose flight diverged with the start values.}
  - {name: diverged_after, dtype: float64, units: "1", meaning: Windows
      whose flight diverged with the fitted values.}
  - {name: momentum, dtype: string, meaning: "The formulation flown, full or
      rigid."}
  - {name: covariance, dtype: string, meaning: How the covariance was
      estimated.}

datasets:
  - path: /fit/coefficient_names
    shape: [P]
    dtype: string
    meaning: C_D, C_L, C_M, C_pitch, C_yaw, C_roll (the subject file's
      names), moment_bias_x, moment_bias_y, moment_bias_z, air_speed; the
      dimension scale of the per-parameter datasets.
  - path: /fit/coefficient_units
    shape: [P]
    dtype: string
    meaning: Units of each parameter's value - 1 (coefficients), N m
      (bias), m/s (air speed).
  - path: /fit/coefficients
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    meaning: The values flown after the fit (fixed parameters at their
      start); units per coefficient_units.  What sim, similarity, dofrank,
      freqresp and track fly with aero fit (the air speed excepted).
  - path: /fit/start
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    meaning: Start values - the subject file's coefficients and bias, and
      the air speed setting (or its auto estimate).
  - path: /fit/lower
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    meaning: Lower bounds (fit.bounds).
  - path: /fit/upper
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    meaning: Upper bounds.
  - path: /fit/free
    shape: [P]
    dtype: int64
    units: "1"
    scales: [coefficient_names]
    meaning: 1 = fitted (fit.free), 0 = fixed.
  - path: /fit/at_bound
    shape: [P]
    dtype: int64
    units: "1"
    scales: [coefficient_names]
    meaning: 1 = a fitted value ended at (within 1e-3 of the range from)
      its bound.
  - path: /fit/std_error
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    meaning: Standard error of u (relative for the coefficients, N m, m/s);
      the larger of the delete-one-window jackknife (linearised; residuals
      within a window are correlated, windows nearly independent) and the
      i.i.d. estimate.  NaN for fixed parameters.
  - path: /fit/std_error_iid
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    meaning: The i.i.d. estimate sqrt(s^2 (J'J)^-1), for comparison.
  - path: /fit/relative_std_error
    shape: [P]
    dtype: float64
    units: "1"
    scales: [coefficient_names]
    meaning: std_error relative to the value - itself for the coefficients,
      / air speed, / max(|bias|, bias_scale).
  - path: /fit/identifiable
    shape: [P]
    dtype: int64
    units: "1"
    scales: [coefficient_names]
    meaning: 1 where a fitted parameter's relative standard error is below
      fit.identifiable; 0 otherwise (and for fixed parameters).
  - path: /fit/covariance
    shape: [P, P]
    dtype: float64
    units: mixed
    scales: [coefficient_names, coefficient_names]
    meaning: Covariance of u (std_error on the diagonal, the jackknife's
      correlation off it); NaN rows and columns for fixed parameters.
      freqresp's uncertainty uses it.
  - path: /fit/correlation
    shape: [P, P]
    dtype: float64
    units: "1"
    scales: [coefficient_names, coefficient_names]
    meaning: Correlation of the fitted u (NaN for fixed).
  - path: /fit/singular_values
    shape: [F]
    dtype: float64
    units: "1"
    meaning: Singular values of the weighted Jacobian of the objective's
      residuals (fit windows) with respect to u, descending; the air
      speed's column is per relative change, the bias' per bias_scale.
  - path: /fit/condition_number
    shape: [1]
    dtype: float64
    units: "1"
    meaning: Largest / smallest singular value (inf when the smallest is 0).
  - path: /fit/truth_coefficients
    shape: [P]
    dtype: float64
    units: mixed
    scales: [coefficient_names]
    optional: true
    meaning: fit.truth - the truth's coefficients and bias, and the air
      speed it was replayed with.
  - path: /fit/channel_names
    shape: [C]
    dtype: string
    meaning: roll_rate, pitch_rate, yaw_rate, roll, pitch,
      horizontal_velocity, vertical_velocity.
  - path: /fit/channel_used
    shape: [C]
    dtype: int64
    units: "1"
    scales: [channel_names]
    meaning: 1 = in the objective (fit.channels).
  - path: /fit/channel_available
    shape: [C]
    dtype: int64
    units: "1"
    scales: [channel_names]
    meaning: 1 = the recording carries it (the velocities need the pelvis
      positions).
  - path: /fit/condition_number_channel
    shape: [C]
    dtype: float64
    units: "1"
    scales: [channel_names]
    meaning: Condition number of the Jacobian of that channel alone (same
      recording, windows and parameters); NaN where not available.
  - path: /fit/rms/split_names
    shape: [3]
    dtype: string
    meaning: fit, held_out, validation.
  - path: /fit/rms/model_names
    shape: [3]
    dtype: string
    meaning: before (start values), after (fitted), truth (fit.truth).
  - path: /fit/rms/windows
    shape: [3]
    dtype: int64
    units: "1"
    scales: [split_names]
    meaning: Windows in each split.
  - path: /fit/rms/weighted
    shape: [3, 3]
    dtype: float64
    units: "1"
    scales: [split_names, model_names]
    meaning: RMS of the residuals divided by the expected noise, over the
      objective's channels (one value per component), per split and model;
      NaN where a split has no windows, there is no truth, or a window
      diverged.
  - path: /fit/rms/<channel>
    shape: [3, 3]
    dtype: float64
    units: [rad/s, rad, m/s]
    scales: [split_names, model_names]
    attributes:
      - {name: noise, dtype: float64, meaning: "The channel's expected noise
          (fit.noise), same units."}
      - {name: paper, dtype: float64, meaning: "The paper's validation error
          (Sec. 2.1) - 0.15 rad/s, 0.45 m/s, 1.5 m/s; NaN for the
          attitudes."}
    meaning: RMS of simulated minus measured, per split (rows) and model
      (columns), for each channel the recording carries (the horizontal
      velocity's is that of the error vector); the paper's units.  NaN
      where a split has no windows, there is no truth, or a window
      diverged.
  - path: /fit/windows
    shape: [W, 2]
    dtype: float64
    units: s
    meaning: Start and end time of each window (its recording's time).
  - path: /fit/window_split
    shape: [W]
    dtype: int64
    units: "1"
    meaning: 0 fit, 1 held out, 2 validation (a window of fit.validation).
  - path: /fit/series/time
    shape: [N]
    dtype: float64
    units: s
    meaning: Sample times of the session's windows; the dimension scale of
      the series.
  - path: /fit/series/window
    shape: [N]
    dtype: int64
    units: "1"
    scales: [time]
    meaning: Window of each sample (row of windows).
  - path: /fit/series/held_out
    shape: [N]
    dtype: int64
    units: "1"
    scales: [time]
    meaning: 1 = the sample's window is held out.
  - path: /fit/series/<series>
    shape: [N]
    dtype: float64
    units: [rad/s, rad, m/s]
    scales: [time]
    meaning: <component>_<kind> for the components roll_rate, pitch_rate,
      yaw_rate, roll, pitch, horizontal_velocity_x, horizontal_velocity_y,
      vertical_velocity (those the recording carries) and the kinds
      measured, before, after and truth (fit.truth) - for the figure.
      Velocities in the recording's frame (the vertical one relative to
      the ground, the simulated one's air speed added back).
