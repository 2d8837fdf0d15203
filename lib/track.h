/*
 * track.h - closed-loop tracking of a yaw-rate profile (prefix trk_),
 * paper Section 2.5 (the outer control loop of Fig. 2) and Section 4.4
 * (Eq. 12-18):
 *
 *     reference Omega_ref(t) --> controller --> pattern angles alpha_c(t)
 *         ^                                         |  (limits, Eq. 15)
 *         |                                         v
 *         +---- sensed yaw rate Omega(t - tau) <-- plant
 *
 * Each channel c drives one pattern (or a sign-switched pair) with
 *
 *     alpha_c = kp (Omega_ref - Omega) + kf Omega_ref + kd dOmega_ref/dt
 *
 * which is Eq. 13 (kp = 2.5, kf = 0.15 on PC1) and Eq. 16 (kd = 0.16 on
 * the PC2/PC3 pair, the "Superposition" of Eq. 17) and, with a synergy
 * pattern PC2 - k PC4 / PC3 - k PC6, Eq. 18.  The command is clipped by
 * the actuation limits |alpha| <= angle, |d alpha/dt| <= rate (Eq. 15,
 * ctl.h).
 *
 * Timing.  The controller updates once per integration step dt, at
 * t_k = k dt, from the output sampled at t_k (or at t_k - tau, the
 * sensing/reaction delay, read from a ring buffer with linear
 * interpolation).  Its command a_k is reached at the end of the step:
 * over [t_k, t_k + dt] the pattern angle ramps from a_(k-1) to a_k
 * (first-order hold, ctl_hold), so the pose is continuous, piecewise
 * linear and smooth within each step as dyn.h requires, and the ramp
 * slope is the reported pattern rate.  The sampled loop therefore lags a
 * continuous controller by one step (plus tau); its response converges
 * to the continuous closed loop at first order in dt.
 *
 * Sensing.  The skydiver's yaw rate responds instantly to the limbs'
 * rates (angular momentum, model.md 4): Omega = Omega_slow - c dalpha/dt
 * with c of a few ms for PC1.  Fed back unfiltered through kp, that path
 * has a loop gain of about kp c / dt at the sampling frequency, so for
 * small dt or large kp the sampled loop oscillates at the step rate (the
 * continuous loop has a fast unstable mode of time constant kp c).  A
 * human senses yaw rate with a limited bandwidth (vision, vestibular
 * system, the "sensing" block of Fig. 2); `sense_lowpass` models it as a
 * first-order low-pass, which bounds that gain by kp c 2 pi f_c.
 *
 * A plant is anything that can advance one step given the channels'
 * holds (trk_plant): the skydiver (dyn.h, poses neutral + sum_c
 * pattern_c * alpha_c, pose.h) or a linear test plant G(s) (tf.h) driven
 * by u = sum_c alpha_c.
 */
#ifndef BF_TRACK_H
#define BF_TRACK_H

#include <stddef.h>

#include "bf.h"
#include "body.h"
#include "ctl.h"
#include "dyn.h"
#include "pose.h"
#include "signals.h"
#include "trim.h"
#include "tf.h"

/* --- references --------------------------------------------------------- */

/* The reference Omega_ref(t) is a signal (signals.h: sine Eq. 12, step,
 * turns, recorded yaw rate, sums, ...); the loop reads its value and its
 * derivative (the feed-forward of Eq. 16) with sig_eval_deriv.  Its YAML
 * forms are the one signal grammar of posecfg.h (pose_reference_parse). */

/* --- metrics ------------------------------------------------------------ */

/* RMS of a[k] - b[k] over k < n (0 for n = 0). */
double trk_rms_diff(const double *a, const double *b, size_t n);
/* max |x[k * stride]| over k < n (0 for n = 0). */
double trk_max_abs(const double *x, size_t n, size_t stride);

/* Tracking delay: the lag L (s) at which the normalised cross-correlation
 *     rho(L) = sum_k r[k] y[k+L] / sqrt(sum r[k]^2 sum y[k+L]^2)
 * (sums over the overlap) is largest, searched over |L| <= max_lag on the
 * sample grid dt and refined to sub-sample precision by the vertex of the
 * parabola through the best lag and its two neighbours.  L > 0: y lags r.
 * *peak = rho at the best sample lag (may be NULL).  Errors
 * (BF_EX_DATAERR): fewer than 3 lags to search, a signal identically
 * zero, or the maximum on the edge of the search range (the delay is
 * then at least max_lag: raise it). */
int trk_xcorr_delay(const double *r, const double *y, size_t n, double dt,
                    double max_lag, double *delay, double *peak, bf_err *e);

/* --- plants ------------------------------------------------------------- */

/* What the loop reads from a plant at a sample time. */
typedef struct trk_sample {
    double t;           /* s */
    double y;           /* controlled output: yaw rate (rad/s) */
    double horiz[2];    /* horizontal CG position (m); 0 without one */
    double tilt;        /* angle of B's ventral axis from the downward
                           vertical (rad); 0 without one */
    int finite;         /* 0 if any state variable is not finite */
} trk_sample;

/* A plant: start() at t = 0 reading the n channels' holds (owned by the
 * loop, updated between steps; within a step they are pure functions of
 * t), step() advances one dt, sample() reports the current state. */
typedef struct trk_plant_ops {
    int (*start)(void *self, const ctl_hold *holds, size_t n, double dt,
                 bf_err *e);
    void (*step)(void *self);
    void (*sample)(void *self, trk_sample *out);
} trk_plant_ops;

typedef struct trk_plant {
    const trk_plant_ops *ops;
    void *self;
} trk_plant;

/* The skydiver: pose(t) = pose_0 + sum_c pattern_c applied with
 * alpha_c(t) (Eq. 14, 17, 18; pose_pattern_apply), flown by dyn.h after
 * a trim of `trim` s at the operating pose pose_0 = neutral +
 * pattern_1(alpha_0), alpha_0 the angle of the first channel's pattern
 * that trims a slow turn of the neutral to zero yaw rate, |alpha_0| <=
 * trim_offset_max (trim.h; 0 = pose_0 is the neutral).  Fill the first
 * block, then trk_plant_skydiver(); patterns (one per channel) and body
 * must outlive the plant.  The run state (dyn_sim) is inside. */
typedef struct trk_skydiver {
    const body_model *body;
    double neutral[SK_NDOF];
    const pose_pattern *patterns;
    size_t n_patterns;
    double trim;                 /* s */
    double trim_offset_max;      /* rad */
    /* set by start(): */
    double pose0[SK_NDOF];       /* the operating pose */
    trim_point op;
    dyn_trim_report trim_report;
    const ctl_hold *holds;
    dyn_sim sim;
} trk_skydiver;

void trk_plant_skydiver(trk_plant *p, trk_skydiver *sd);

/* A linear test plant G(s) (tf.h) driven by u(t) = sum_c alpha_c(t),
 * from x = 0; y = G's output.  m must outlive the plant. */
typedef struct trk_tfplant {
    const tf_model *m;
    const ctl_hold *holds;
    size_t n;
    tf_sim sim;
} trk_tfplant;

void trk_plant_tf(trk_plant *p, trk_tfplant *tp, const tf_model *m);

/* --- the loop ----------------------------------------------------------- */

/* One channel's control law and actuation limits. */
typedef struct trk_law {
    double kp;            /* proportional gain on Omega_ref - Omega */
    double kf;            /* feed-forward of Omega_ref (Eq. 13) */
    double kd;            /* feed-forward of d Omega_ref/dt (Eq. 16) */
    double angle_limit;   /* |alpha| bound (rad), INFINITY = none */
    double rate_limit;    /* |d alpha/dt| bound (rad/s), INFINITY = none */
} trk_law;

typedef struct trk_opts {
    double dt;            /* s, > 0 */
    double duration;      /* s, > 0 */
    double delay;         /* sensing/reaction delay tau (s), >= 0 */
    double sense_lowpass; /* sensing bandwidth (Hz): the sensed output is
                             first-order low-passed at this cutoff; 0 =
                             sensed as is (see "Sensing" above) */
    double max_output;    /* divergence: |y| beyond this (rad/s) */
    double max_tilt;      /* divergence: tilt beyond this (rad) */
    double metrics_start; /* metrics use samples with t >= this (s) */
    double max_lag;       /* delay search range (s) */
} trk_opts;

/* Per-channel metrics. */
typedef struct trk_channel_metrics {
    double max_abs_alpha;       /* rad */
    double max_abs_alpha_rate;  /* rad/s */
    double saturation;          /* fraction of updates with a bound active */
    double angle_saturation;    /* ... the angle bound */
    double rate_saturation;     /* ... the rate bound */
} trk_channel_metrics;

typedef struct trk_metrics {
    double rms_error;           /* RMS of Omega_ref - Omega (rad/s) */
    double delay;               /* tracking delay (s), trk_xcorr_delay */
    double delay_peak;          /* its correlation coefficient */
    double max_abs_yaw_rate;    /* rad/s */
    double saturation;          /* fraction of updates in which any bound
                                   of any channel was active */
    double horizontal_drift;    /* max horizontal CG distance from t = 0
                                   (m) */
    double horizontal_drift_final; /* that distance at the end (m) */
    double max_tilt;            /* rad */
} trk_metrics;

/* Time series and metrics of a run.  Sample k is at t_k = k dt, k <= N =
 * round(duration / dt): the state after k steps, the reference, the
 * channel angles alpha_c(t_k) and the rate of the step starting at t_k
 * (the last sample repeats the rate of the last step). */
typedef struct trk_result {
    size_t n, n_ch;
    double *t, *ref, *ref_rate, *y, *err;   /* n each; err = ref - y */
    double *alpha, *alpha_rate;             /* n_ch x n, row = channel */
    double *horiz;                          /* n x 2 */
    double *tilt;                           /* n */
    ctl_limit *limits;                      /* n_ch, with counters */
    trk_channel_metrics *ch;                /* n_ch */
    trk_metrics m;
    int metrics_ok;        /* 0 if the delay could not be estimated */
    char metrics_note[2048];/* why, when metrics_ok = 0 */
} trk_result;

/* Fly the closed loop of laws[0..n_ch-1] on plant p tracking ref, fill
 * res (free with trk_result_free, also after an error).  Errors:
 * BF_EX_USAGE for bad options or limits (negative, NaN); BF_EX_DATAERR
 * when the loop diverges (non-finite state, |y| > max_output or tilt >
 * max_tilt), the message giving the time and value.  A delay that cannot
 * be estimated (e.g. a zero reference) is not an error: metrics_ok = 0,
 * delay = NaN and metrics_note says why. */
int trk_run(const trk_plant *p, const sig_signal *ref, const trk_law *laws,
            size_t n_ch, const trk_opts *o, trk_result *res, bf_err *e);
void trk_result_free(trk_result *res);

#endif
