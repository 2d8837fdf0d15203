/*
 * fit.h - calibrating the model to a recording (prefix fit_; issue 12,
 * the paper's Sec. 2.1: "the six tuning parameters ... were selected so
 * that all the manoeuvres were closely reconstructed").
 *
 * The recording is cut into windows of a few seconds.  Each window is
 * flown by the simulator (dyn.h) driven by the recorded joint angles
 * (pose.h replay, model.md 4), restarting from the measured state at the
 * window's start: attitude, body rates and CG velocity through the air
 * (dyn_set_state).  So errors do not pile up over minutes of open-loop
 * replay.  The residuals are the simulated minus measured channels
 * (roll, pitch and yaw rate; roll and pitch attitude; horizontal velocity;
 * vertical velocity through the air), each divided by its expected noise,
 * at every `decimate`-th frame after the window's start.  The parameters
 * (the six coefficients of model.md 5, optionally a constant body-frame
 * moment bias and the tunnel's air speed) are found by bounded nonlinear
 * least squares: GSL's trust-region Levenberg-Marquardt
 * (gsl_multifit_nlinear) on unconstrained variables x mapped into the
 * bounds, u = lo + (hi - lo) / (1 + exp(-x)), where u is log(value) for
 * the six coefficients (fitted on a log scale) and the value itself for
 * the bias and the air speed.  An optional weak prior adds residuals
 * (u - u_start) / sigma.  The Jacobian is by finite differences, its
 * columns (and each evaluation's windows) flown in parallel threads.
 *
 * After the fit: the Jacobian with respect to u (central differences, the
 * data residuals of the fit windows only, every channel the recording
 * has), its singular values and condition number for the objective's
 * channels together and for each channel alone, and the covariance of u,
 * cluster-robust with the windows as clusters (sandwich (J'J)^-1 (sum_w
 * J_w' r_w r_w' J_w) (J'J)^-1 G/(G-1)): the residuals within a window are
 * correlated (the measured start state's error is a transient of the whole
 * window; the sensor noise drifts), while windows are nearly independent.
 * The i.i.d. estimate s^2 (J'J)^-1 is kept for comparison.  A parameter is
 * identifiable when its relative standard error is below a threshold.
 *
 * Units: SI and radians; times in s.  Everything is owned by the caller
 * unless said otherwise.  No global state (GSL's error handler is switched
 * off by fit_solve, a process-wide setting GSL has no other way to make).
 */
#ifndef BF_FIT_H
#define BF_FIT_H

#include <stddef.h>

#include "bf.h"
#include "body.h"
#include "pose.h"

/* --- parameters ---------------------------------------------------------- */

enum fit_param {
    FIT_C_D, FIT_C_L, FIT_C_M, FIT_C_PITCH, FIT_C_YAW, FIT_C_ROLL,
    FIT_BIAS_X, FIT_BIAS_Y, FIT_BIAS_Z, /* N m, B axes (body.h) */
    FIT_AIR_SPEED,                      /* m/s, upward, of the tunnel air */
    FIT_NPARAM
};
enum { FIT_NCOEF = 6 };

/* Names in enum order, NULL-terminated: C_D, C_L, C_M, C_pitch, C_yaw,
 * C_roll (the subject file's), moment_bias_x/y/z, air_speed. */
extern const char *const fit_param_names[];
/* "1", "N m" or "m/s". */
const char *fit_param_units(int p);
/* 1 for the six coefficients (fitted as log(value)), else 0. */
int fit_param_log(int p);

/* The parameter vector theta[FIT_NPARAM] of a body: its coefficients and
 * bias, and the given air speed. */
void fit_theta_of_body(const body_model *b, double air_speed,
                       double theta[FIT_NPARAM]);
/* Fly theta: b's coefficients and moment bias := theta's. */
void fit_theta_apply(const double theta[FIT_NPARAM], body_model *b);

/* --- channels ----------------------------------------------------------- */

enum fit_channel {
    FIT_ROLL_RATE,    /* w_B Z (cranial axis), rad/s */
    FIT_PITCH_RATE,   /* w_B X (lateral axis), rad/s */
    FIT_YAW_RATE,     /* inertial z of the angular velocity (model.md 2) */
    FIT_ROLL,         /* roll attitude -asin(X_B . z): + = right side
                         down (a positive rotation about Z_B from
                         belly-to-earth), rad */
    FIT_PITCH,        /* pitch attitude asin(Z_B . z): + = head up, rad */
    FIT_HORIZONTAL,   /* CG velocity x, y (inertial), m/s (2 components) */
    FIT_VERTICAL,     /* CG velocity z through the air, m/s */
    FIT_NCHAN
};
/* Components of a sample, in this order: roll rate, pitch rate, yaw rate,
 * roll, pitch, v_x, v_y, v_z (ground frame: through the air + air
 * speed). */
enum { FIT_NCOMP = 8 };

/* Names in enum order, NULL-terminated: roll_rate, pitch_rate, yaw_rate,
 * roll, pitch, horizontal_velocity, vertical_velocity. */
extern const char *const fit_channel_names[];
/* Names of the 8 components (roll_rate ... vertical_velocity, with
 * horizontal_velocity_x and _y). */
extern const char *const fit_component_names[];
const char *fit_channel_units(int c);   /* rad/s, rad or m/s */
int fit_channel_width(int c);           /* 2 for horizontal, else 1 */
int fit_component_channel(int k);       /* the channel of component k */
/* The paper's validation errors (Sec. 2.1): 0.15 rad/s for the rates,
 * 0.45 m/s horizontal, 1.5 m/s vertical; NaN for the attitudes. */
double fit_channel_paper_rms(int c);

/* --- the recording -------------------------------------------------------- */

/* One recording as the fit flies it.  Arrays are n (x width) row-major,
 * owned by the recording (fit_recording_free). */
typedef struct fit_recording {
    const char *source;   /* session path, for messages (not owned) */
    size_t n;             /* frames */
    double *t;            /* frame times (s, strictly increasing) */
    double *q;            /* n x 4: attitude q_IB (/euler/attitude) */
    double *w;            /* n x 3: body rates, B axes (rad/s) */
    double *yaw;          /* n: yaw rate (rad/s) */
    double *v;            /* n x 3: CG velocity, inertial, in the frame of
                             the recording's positions (m/s); NULL when
                             the recording has no positions */
    double *w0;           /* n x 3: the rates averaged over the smoothing
                             span (the start states of windows) */
    double mean_vz;       /* mean of v's z (m/s), 0 without positions */
    double state_smoothing; /* s */
    const pose_program *pose; /* the recorded joint angles (bound; program
                                 time 0 = t[0]); not owned */
} fit_recording;

/* Build a recording from the session's arrays (all copied): time t (n),
 * attitude q (n x 4), body rates w (n x 3), yaw rate (n), the pelvis
 * (B origin) positions pelvis (n x 3, NULL = none), and the bound replay
 * program `pose` of the joint angles (program time 0 = t[0]).  The CG
 * velocity is the derivative of the CG position p_pelvis + R(q) cg_B(pose)
 * (model.md 3; body b gives the mass properties), each derivative the
 * local least-squares slope over +-smooth/2 s (at least the two
 * neighbours); w0 are the rates averaged over the same span (smooth = 0:
 * w0 = w).  Checks:
 * n >= 3, times strictly increasing, every value finite (BF_EX_DATAERR
 * naming `names[i]`: the dataset behind each array, in argument order
 * t, q, w, yaw, pelvis, and the frame). */
int fit_recording_init(fit_recording *r, const char *source,
                       const body_model *b, const double *t, size_t n,
                       const double *q, const double *w, const double *yaw,
                       const double *pelvis, const pose_program *pose,
                       double smooth, const char *const names[5],
                       bf_err *e);
void fit_recording_free(fit_recording *r);

/* --- windows and the problem ------------------------------------------------ */

enum fit_split { FIT_SPLIT_FIT, FIT_SPLIT_HELD_OUT, FIT_SPLIT_VALIDATION,
                 FIT_NSPLIT };
extern const char *const fit_split_names[]; /* fit, held_out, validation */

typedef struct fit_window {
    int rec;              /* 0 = the session, 1 = the validation session */
    size_t k0, k1;        /* first and last frame */
    int split;            /* enum fit_split */
} fit_window;

/* Cut rec into consecutive windows of `length` s (the last partial one
 * dropped), starting at its first frame.  Window i is held out when
 * `every` > 0 and i % every == every - 1, or when its start lies in
 * [range_t0, range_t1) (seconds from the first frame; t1 <= t0 = none);
 * the others are fit windows.  split_all >= 0 puts every window in that
 * split instead (a validation session).  Appends to *win (grown with
 * bf_realloc, *n_win entries).  Returns the number added (0: the
 * recording is shorter than one window). */
size_t fit_windows(const fit_recording *rec, int rec_index, double length,
                   long every, double range_t0, double range_t1,
                   int split_all, fit_window **win, size_t *n_win);

typedef struct fit_problem {
    body_model body;                 /* the analysis model: everything but
                                        theta (copied) */
    const fit_recording *rec[2];     /* the session, the validation (or
                                        NULL) */
    const fit_window *win;           /* n_win windows (not owned) */
    size_t n_win;
    unsigned channels;               /* objective: bit c = enum fit_channel */
    unsigned available;              /* channels every recording has */
    double noise[FIT_NCHAN];         /* expected noise (the weights'
                                        inverse), channel units */
    int decimate;                    /* residual every n-th frame (>= 1) */
    double dt;                       /* largest integration step (s) */
    int threads;                     /* 0 = all cores (pool.h) */
    /* Progress after each finished window flight, under the pool's lock
     * (may be NULL); `phase` names what is running. */
    void (*progress)(void *ctx, const char *phase, size_t done,
                     size_t total);
    void *progress_ctx;
} fit_problem;

/* --- flights ------------------------------------------------------------------ */

/* One flight of every window with parameters theta: at every sample the
 * 8 components simulated (sim) and measured (meas), n_samples x FIT_NCOMP
 * row-major, the window of each sample, and how many windows diverged
 * (non-finite state or |w| > 100 rad/s: their remaining samples are NaN). */
typedef struct fit_flight {
    size_t n_samples;
    double *sim, *meas;   /* n_samples x FIT_NCOMP */
    double *time;         /* n_samples: frame time (s, recording time) */
    size_t *window;       /* n_samples */
    size_t n_diverged;
} fit_flight;

/* Fly every window of P with theta (in parallel).  Returns 0 (divergence
 * is not an error: it is counted) or BF_EX_SOFTWARE. */
int fit_fly(const fit_problem *P, const double theta[FIT_NPARAM],
            fit_flight *out, bf_err *e);
void fit_flight_free(fit_flight *f);

/* RMS of simulated minus measured per channel (rows) and split (columns):
 * rms[c * FIT_NSPLIT + s], channel units (horizontal: the RMS of the
 * velocity error vector); NaN where the split has no samples or a window
 * diverged. */
void fit_flight_rms(const fit_problem *P, const fit_flight *f,
                    double rms[FIT_NCHAN * FIT_NSPLIT]);

/* --- the fit ------------------------------------------------------------------- */

typedef struct fit_opts {
    double start[FIT_NPARAM];  /* theta at the start (subject file's) */
    int free[FIT_NPARAM];      /* 1 = fitted */
    double lo[FIT_NPARAM], hi[FIT_NPARAM]; /* bounds on the value */
    double prior[FIT_NPARAM];  /* prior sigma of u (log for coefficients);
                                  0 = none */
    int max_iter;
    double xtol, gtol, ftol;   /* gsl_multifit_nlinear_driver's */
    double fd_step;            /* finite-difference step in x (optimiser)
                                  and in u (covariance) */
    double identifiable;       /* relative standard error threshold */
    double bias_scale;         /* N m: the bias' standard error is
                                  relative to max(|bias|, bias_scale) */
} fit_opts;

/* Defaults: start from body b, the six coefficients free, bounds
 * coefficients [0.005, 10] (the subject file's range, above 0), bias
 * +-20 N m, air speed
 * [0, 150] m/s; no prior; 50 iterations, xtol 1e-6, gtol 1e-6, ftol
 * 1e-8; fd_step 1e-4; identifiable 0.05; bias_scale 1 N m. */
void fit_opts_default(fit_opts *o, const body_model *b, double air_speed);

typedef struct fit_result {
    double theta[FIT_NPARAM];     /* the fitted values (fixed = start) */
    int n_free;
    int free_index[FIT_NPARAM];   /* parameter of free variable j */
    double cost_start, cost_end;  /* 1/2 |r|^2, objective with prior */
    int iterations, n_eval;       /* GSL iterations; flights of all windows */
    int status;                   /* GSL driver status (0 = converged) */
    int converged_by;             /* info: 1 small step, 2 small gradient */
    double at_bound[FIT_NPARAM];  /* 1 where the value ended within 1e-3
                                     of its bound (in x: |x| > 7) */
    /* Data Jacobian with respect to u at theta (fit windows, every
     * available channel's components, weighted): analysis */
    double std_error[FIT_NPARAM];     /* of u (log for coefficients);
                                         NaN for fixed */
    double std_error_iid[FIT_NPARAM]; /* the i.i.d. estimate */
    double rel_std_error[FIT_NPARAM]; /* relative: std_error for log
                                         parameters, std_error / value for
                                         the air speed, / max(|b|,
                                         bias_scale) for the bias */
    int identifiable[FIT_NPARAM];     /* rel_std_error < threshold (0 for
                                         fixed) */
    double covariance[FIT_NPARAM * FIT_NPARAM]; /* of u (robust); NaN rows
                                                   and columns for fixed */
    double correlation[FIT_NPARAM * FIT_NPARAM];
    double singular[FIT_NPARAM];      /* n_free singular values of the
                                         objective's Jacobian, descending;
                                         its columns per unit of u, the
                                         air speed's times its value (a
                                         relative change), the bias'
                                         times bias_scale */
    double condition;                 /* their max / min (INF if min = 0) */
    double condition_channel[FIT_NCHAN]; /* each channel alone; NaN where
                                            unavailable */
    double seconds;                   /* wall time of fit_solve */
} fit_result;

/* Fit P from o.  Errors: BF_EX_USAGE (no free parameter, a start value
 * outside its bounds or lo >= hi, naming the parameter; fewer fit windows
 * than free parameters + 1), BF_EX_DATAERR (no fit window, the start
 * diverges in every window), BF_EX_SOFTWARE (GSL). */
int fit_solve(const fit_problem *P, const fit_opts *o, fit_result *out,
              bf_err *e);

#endif
