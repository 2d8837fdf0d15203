/*
 * freq.h - frequency response of a plant by simulation (prefix fr_): the
 * correlation method of the paper (Eq. 9), periodic-steady-state
 * detection, step-size selection by halving, a parallel sweep over a
 * frequency grid, a multisine quick look, and the step response.
 *
 * A plant is anything that can "simulate input u(t) for a while and
 * return the output samples" (fr_plant); the same estimator serves the
 * skydiver (skyplant.h) and the linear test plants of tf.h
 * (fr_plant_tf), so the estimator is checked against analytic answers.
 *
 * Eq. 9, normalised by the integration length n T (T = 2 pi / w):
 *     y_c = int y(t) cos(w t) dt,  y_s = int y(t) sin(w t) dt  over n T
 *     G = 2 sqrt(y_c^2 + y_s^2) / (A n T),   Phi = atan2(y_c, y_s)
 * for the input u(t) = A sin(w t), integrals by the trapezoidal rule over
 * exactly n periods that start after periodic steady state was detected.
 * The complex response is H = G e^(j Phi) = 2 (y_s + j y_c) / (A n T).
 */
#ifndef BF_FREQ_H
#define BF_FREQ_H

#include <complex.h>
#include <stddef.h>

#include "bf.h"
#include "tf.h"

/* --- the plant interface ------------------------------------------------ */

/* The input of a run: u(t) in the plant's input units (rad for a pattern
 * angle); a pure, smooth function of t (it is evaluated at RK stages). */
typedef double (*fr_input_fn)(const void *ctx, double t);

typedef struct fr_plant_ops {
    /* Start a run from the plant's operating point at t = 0 (the trimmed
     * neutral pose; x = 0 for tf), fixed step dt (s), driven by u.  *y0 =
     * output at t = 0.  A run is independent of every other run of the
     * same plant (one per thread); *run is freed by stop(). */
    int (*start)(const void *plant, double dt, fr_input_fn u,
                 const void *uctx, void **run, double *y0, bf_err *e);
    /* Advance n steps; y[k] = output after step k + 1. */
    int (*advance)(void *run, size_t n, double *y, bf_err *e);
    /* Right-hand-side evaluations spent by the run so far (cost). */
    long (*cost)(const void *run);
    void (*stop)(void *run);
} fr_plant_ops;

typedef struct fr_plant {
    const fr_plant_ops *ops;
    const void *ctx;
    double dt_max;       /* coarsest step worth trying (s): resolves the
                            plant's own fastest dynamics; halving refines */
} fr_plant;

/* A plant simulating the linear model m (which must outlive it). */
void fr_plant_tf(fr_plant *p, const tf_model *m);

/* --- settings ------------------------------------------------------------ */

typedef struct fr_opts {
    int periods;            /* n of Eq. 9 (10) */
    long steps_min;         /* fewest steps per period (64) */
    long steps_max;         /* most steps per period before giving up on
                               the halving criterion (2^22) */
    double steady_tol;      /* periodic steady state: the remaining change
                               of the per-period fundamental, relative to
                               it, extrapolated geometrically (1e-4) */
    int transient_min_periods; /* detection is allowed after this many
                               periods (1) */
    int transient_max_periods; /* give up detection after max(this, */
    double transient_max_s;    /* this many seconds) (20, 300) */
    double halving_db;      /* step accepted when halving it changes the */
    double halving_deg;     /* estimate by less than this (0.05, 0.5) */
} fr_opts;

void fr_opts_default(fr_opts *o);

/* --- one sine measurement ------------------------------------------------ */

typedef struct fr_point {
    double omega;          /* rad/s */
    double amplitude;      /* A */
    double complex H;      /* response, output units per input unit */
    double gain_db;        /* 20 log10 |H| */
    double phase;          /* arg H, rad, principal value (fr_unwrap) */
    double harm2, harm3;   /* |Y(2w)| / |Y(w)|, |Y(3w)| / |Y(w)| */
    double mean;           /* mean output over the window */
    int steady;            /* 1: periodic steady state was detected */
    int diverged;          /* 1: the output became non-finite (the step
                              was too coarse, or the plant is unstable);
                              then nothing else is set */
    long transient_periods;/* periods simulated before the window */
    long steps_per_period; /* N; dt = T / N */
    double dt;             /* s */
    double sim_seconds;    /* simulated time of the run (s) */
    long cost;             /* right-hand-side evaluations of the run */
} fr_point;

/* Drive p with A sin(w t), N steps per period, until periodic steady
 * state is detected on the last o->periods periods (or the transient
 * limit of o is reached: steady = 0), and estimate H by Eq. 9 over them.
 * A non-finite output ends the run with out->diverged = 1 (returns 0). */
int fr_sine(const fr_plant *p, double omega, double A, long N,
            const fr_opts *o, fr_point *out, bf_err *e);

/* One grid frequency at several amplitudes.  The step is chosen on the
 * largest amplitude: N starts at max(steps_min, T / dt_max) (doubled while
 * the run diverges) and doubles until doubling it changes gain and phase
 * by less than halving_db / halving_deg; every amplitude is then measured
 * with that N.  A run that diverges at the chosen step is BF_EX_DATAERR. */
typedef struct fr_freq {
    double omega;
    long steps_per_period;
    double dt;
    double halving_db, halving_deg; /* change when halving the chosen dt */
    int dt_ok;                      /* 1: the halving criterion was met */
    size_t n_amp;
    fr_point *pt;                   /* n_amp, in the order of amps */
    double sim_seconds;             /* all runs of this frequency */
    long cost;
    double wall_seconds;
} fr_freq;

int fr_frequency(const fr_plant *p, double omega, const double *amps,
                 size_t n_amp, const fr_opts *o, fr_freq *out, bf_err *e);
void fr_freq_free(fr_freq *f);

/* --- sweep ----------------------------------------------------------------- */

/* Progress callback: called under the pool's lock after each frequency. */
typedef void (*fr_progress_fn)(void *ctx, size_t done, size_t total);

typedef struct fr_sweep {
    size_t n_w, n_amp;
    double *omega;       /* n_w, copy of the grid */
    double *amps;        /* n_amp */
    fr_freq *f;          /* n_w */
    double *phase_unwrapped; /* n_amp x n_w, rad, unwrapped from the lowest
                                frequency */
    double wall_seconds, sim_seconds;
    long cost;
    int threads;         /* threads that ran */
} fr_sweep;

/* Check a grid: non-empty, positive, finite, strictly increasing.  what
 * names the config key for the message. */
int fr_check_grid(const double *omega, size_t n, const char *what,
                  bf_err *e);
/* Logarithmic grid from w_min to w_max with per_decade points per decade
 * (both ends included when the span is a whole number of steps).  *n and
 * the malloc'd array are returned. */
int fr_log_grid(double w_min, double w_max, double per_decade,
                double **omega, size_t *n, bf_err *e);

/* Measure every frequency (fr_frequency) on `threads` worker threads
 * (lib/pool.h: 0 = all online cores), the lowest (most expensive)
 * first.  Each worker's runs are its own (the plant's start()).  An error
 * stops the sweep; the one returned is that of the lowest failing
 * frequency, whatever the thread count. */
int fr_sweep_run(const fr_plant *p, const double *omega, size_t n_w,
                 const double *amps, size_t n_amp, const fr_opts *o,
                 int threads, fr_progress_fn progress, void *pctx,
                 fr_sweep *out, bf_err *e);
void fr_sweep_free(fr_sweep *s);

/* Unwrap phases (rad) in place, from the first element on (stride
 * between elements): every jump is brought within (-pi, pi]. */
void fr_unwrap(double *phase, size_t n, size_t stride);

/* Linearity across amplitudes at grid frequency i: spread (max - min) of
 * the gain (dB) and of the unwrapped phase (rad), and the largest 2nd and
 * 3rd harmonic ratios. */
typedef struct fr_linearity {
    double gain_spread_db, phase_spread;
    double harm2_max, harm3_max;
} fr_linearity;
void fr_sweep_linearity(const fr_sweep *s, size_t i, fr_linearity *out);

/* --- multisine -------------------------------------------------------------- */

/* u(t) = sum_k a sin(w_k t + phi_k) with w_k = k_i w0 harmonics of
 * w0 = omega[0] / resolution (each grid frequency rounded to the nearest
 * harmonic, duplicates dropped), Schroeder phases, a chosen so that the
 * peak of u is `amplitude`.  One simulation: steady state detected on the
 * spectrum of consecutive periods of 2 pi / w0, then `periods` periods
 * measured by Eq. 9 at every w_k. */
typedef struct fr_ms_opts {
    double amplitude;       /* peak of u (rad) */
    int resolution;         /* w0 = omega_min / resolution (4) */
    int periods;            /* measured periods of 2 pi / w0 (1) */
    long steps_min;         /* steps per period of the highest w_k (16) */
    double steady_tol;      /* relative spectrum change (1e-3) */
    int transient_max_periods; /* (4) */
} fr_ms_opts;

void fr_ms_opts_default(fr_ms_opts *o);

typedef struct fr_multisine {
    size_t n;             /* components */
    long *harmonic;       /* k_i */
    double *omega;        /* actual frequencies k_i w0 (rad/s) */
    double *phi;          /* input phases (rad) */
    double a;             /* component amplitude */
    double crest;         /* peak / rms of u */
    double complex *H;    /* n */
    double *gain_db, *phase; /* phase unwrapped from the lowest (rad) */
    int steady;
    long transient_periods;
    double dt, sim_seconds, wall_seconds;
    long cost;
} fr_multisine;

int fr_multisine_run(const fr_plant *p, const double *omega, size_t n_w,
                     const fr_ms_opts *o, fr_multisine *out, bf_err *e);
void fr_multisine_free(fr_multisine *m);

/* Interpolate a sweep's amplitude-index-a result at frequency w (linear in
 * log w, within the grid only; returns 0 outside).  For comparisons. */
int fr_sweep_interp(const fr_sweep *s, size_t a, double w, double *gain_db,
                    double *phase);

/* --- step response ---------------------------------------------------------- */

/* u(t) = A for t >= 0 (ramp = 0), or a C1 cosine ramp from 0 to A over
 * [0, ramp].  Samples y(k dt), k = 0..n-1 with n = duration/dt + 1, are
 * malloc'd into *y; *n_out their count. */
int fr_step(const fr_plant *p, double A, double ramp, double duration,
            double dt, double **y, size_t *n_out, long *cost, bf_err *e);

#endif
