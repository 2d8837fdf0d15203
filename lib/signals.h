/*
 * signals.h - control signals (prefix sig_): the synthetic test inputs of
 * the paper (sine Eq. 4 and 10, step, ramp, square, constant, chirp, sums,
 * and the square turns of a yaw-rate reference)
 * and recorded signals (model.md 4: interpolated C1-smoothly by cubic
 * Hermite, optionally low-pass filtered by a zero-phase Butterworth).
 *
 * A sig_signal is an immutable function of time once built: evaluation is
 * pure and thread-safe.  Values are in the unit of what they drive (rad for
 * pattern angles); times in s, frequencies in Hz, phases in rad.
 */
#ifndef BF_SIGNAL_H
#define BF_SIGNAL_H

#include <stddef.h>

#include "bf.h"

/* --- recorded curves: cubic Hermite interpolation ---------------------- */

/* nch channels sampled at common, strictly increasing times t[0..n-1].
 * Slopes at the knots are the derivative of the Lagrange polynomial
 * through the 5 nearest knots (4 or fewer when n < 5), so the interpolant
 * is C1 everywhere and reproduces polynomials of degree <= 3 exactly
 * (degree <= 4 at the knot slopes) on any grid.  Outside [t0, t_{n-1}] the
 * end slope continues for one mean knot interval, then that value is held:
 * the curve stays C1 across its ends, so the central-difference rates the
 * simulator takes of a pose (dyn.h, model.md 3-5: joint rates enter h_rel
 * and the segments' air velocity) are the recording's own at t0 and
 * t_{n-1}, where a hold would halve them. */
typedef struct sig_curve sig_curve;

/* x is nch rows x n columns, row-major (row = channel, the session file's
 * 45 x N layout); it is copied.  n >= 1.  Errors (BF_EX_DATAERR): times
 * not strictly increasing or not finite, non-finite samples. */
int sig_curve_new(const double *t, size_t n, const double *x, size_t nch,
                  sig_curve **out, bf_err *e);
void sig_curve_free(sig_curve *c);
/* Time span of the samples (s). */
double sig_curve_t0(const sig_curve *c);
double sig_curve_t1(const sig_curve *c);
/* Every channel at time t into out[0..nch-1]. */
void sig_curve_eval(const sig_curve *c, double t, double *out);
/* One channel at time t. */
double sig_curve_eval1(const sig_curve *c, size_t ch, double t);
/* Its time derivative at t: the exact slope of the cubic Hermite piece
 * (0 outside [t0, t_{n-1}], where the end values are held; at a knot, the
 * slope of the piece starting there, which is the knot slope: C1). */
double sig_curve_deriv1(const sig_curve *c, size_t ch, double t);

/* --- zero-phase Butterworth low-pass ----------------------------------- */

/* A digital Butterworth low-pass of order 2 or 4 as cascaded biquads,
 * designed by the bilinear transform with the cutoff prewarped:
 * |H(f)|^2 = 1 / (1 + (tan(pi f/fs) / K)^(2 order)).  Coefficients are
 * normalised so a[0] = 1. */
typedef struct sig_butter {
    int order, nsec;
    double b[2][3], a[2][3];
} sig_butter;

/* Single-pass design with |H(fc)| = 1/sqrt(2) (-3 dB at fc), K =
 * tan(pi fc / fs).  0 < fc < fs / 2, order 2 or 4, else BF_EX_USAGE. */
int sig_butter_design(int order, double fc, double fs, sig_butter *out,
                      bf_err *e);
/* Design for forward-backward use: the cutoff of each pass is moved up so
 * that the two passes together are -3 dB at fc (|H(fc)|^2 = 1/sqrt(2)). */
int sig_butter_design_zero_phase(int order, double fc, double fs,
                                 sig_butter *out, bf_err *e);
/* Magnitude and phase (rad) of one pass at frequency f (Hz). */
void sig_butter_response(const sig_butter *f, double freq, double fs,
                         double *mag, double *phase);

/* Zero-phase low-pass of x[0..n-1] sampled at fs (Hz): forward-backward
 * filtering with sig_butter_design_zero_phase (so the effective filter has
 * order 2*order, zero phase, -3 dB at fc).  Ends are padded by odd
 * reflection (up to 3 cutoff periods) and each pass starts from the
 * steady state of the line through its first samples, so a straight line
 * passes unchanged.  y may alias x. */
int sig_filtfilt(const double *x, size_t n, double fs, double fc, int order,
                 double *y, bf_err *e);

/* --- signals ----------------------------------------------------------- */

typedef struct sig_signal sig_signal;

/* Constructors never fail on finite input (callers validate ranges);
 * the returned signal is owned by the caller (sig_free). */

/* value */
sig_signal *sig_constant(double value);
/* A sin(2 pi f t + phase)  (Eq. 4). */
sig_signal *sig_sine(double amplitude, double freq, double phase);
/* 0 up to and including `at`, A after (so a step at 0 leaves the trimmed
 * t = 0 pose unchanged); rise > 0 makes the transition a C1 smoothstep
 * (3 s^2 - 2 s^3) over [at, at + rise]. */
sig_signal *sig_step(double amplitude, double at, double rise);
/* 0 before `at`, rising linearly to A at at + duration (> 0), then A. */
sig_signal *sig_ramp(double amplitude, double at, double duration);
/* +A for the first `duty` fraction of each period, -A for the rest,
 * starting at phase (rad of the period); rise > 0 smooths each edge over
 * `rise` seconds (rise <= min(duty, 1 - duty) / freq). */
sig_signal *sig_square(double amplitude, double freq, double phase,
                       double duty, double rise);
/* A sin(phase + theta(t)), instantaneous frequency sweeping f0 -> f1 over
 * [0, duration]: linearly (log = 0) or exponentially (log = 1, f0, f1 > 0);
 * f0 before 0 and f1 after `duration`, phase continuous. */
sig_signal *sig_chirp(double amplitude, double f0, double f1,
                      double duration, double phase, int log);
/* gain * channel ch of curve at time t0 + t, i.e. t = 0 is the curve's
 * sample time t0 (use sig_curve_t0(c) + start).  Takes ownership of c. */
sig_signal *sig_recorded(sig_curve *c, size_t ch, double t0, double gain);
/* Sum of n signals; takes ownership of terms[0..n-1] (the array itself
 * is copied). */
sig_signal *sig_sum(sig_signal *const *terms, size_t n);
/* Square turns (paper Sec. 4.4, a yaw-rate reference): `count` turns
 * (0 = no end), the first starting at `start`, each a pulse of height
 * `rate` (> 0) whose integral is |angle| (rad, > 0), with C1 smoothstep
 * edges of `rise` s (the plateau lasts |angle| / rate - rise >= 0),
 * `pause` s between turns; the first turn is positive when `ccw`, and
 * successive turns alternate sign when `alternate`.  Returns NULL when
 * |angle| / rate < rise (or rate, angle not > 0). */
sig_signal *sig_turns(double angle, double rate, double rise, double pause,
                      double start, long count, int ccw, int alternate);

double sig_eval(const sig_signal *s, double t);
/* Value at t (as sig_eval) and time derivative *deriv (may be NULL),
 * analytic for every form (the feed-forward of d ref/dt, Eq. 16): ideal
 * jumps (step and square without rise, turns without rise) count 0, a
 * recorded signal has its Hermite curve's exact slope. */
double sig_eval_deriv(const sig_signal *s, double t, double *deriv);
/* Duration the signal is defined for (s): the recording left after the
 * start for recorded terms (the shortest), the end of a finite number of
 * turns, else INFINITY. */
double sig_span(const sig_signal *s);
void sig_free(sig_signal *s);

#endif
