/*
 * margin.h - loop figures from sampled responses (prefix mg_): stability
 * margins of an open loop L(jw) = kp G(jw) e^(-j w delay) known on a
 * frequency grid, and step-response metrics.  Used by freqresp (open-loop
 * margins of a pattern's plant under a proportional controller) and by
 * track (closed loop).
 *
 * Margins are stated for negative feedback (the closed loop L / (1 + L)):
 *   gain crossover  w_gc: |L| = 1;    phase margin PM = 180 deg + arg L
 *                                     (wrapped to (-180, 180])
 *   phase crossover w_pc: arg L = -180 deg (mod 360);
 *                                     gain margin GM = -20 log10 |L| (dB)
 * Between grid points, gain (dB) and unwrapped phase are interpolated by
 * the cubic through the four nearest points in log w (fewer at the ends);
 * the delay's phase -w delay is added exactly.  Crossings are found only
 * where the sampled curve crosses, never beyond the grid.
 */
#ifndef BF_MARGIN_H
#define BF_MARGIN_H

#include <stddef.h>

#include "bf.h"

typedef struct mg_crossing {
    double omega;        /* rad/s */
    double margin;       /* PM (rad) at a gain crossover, GM (dB) at a
                            phase crossover */
} mg_crossing;

typedef struct mg_margins {
    /* the crossing closest to instability (smallest |margin|) */
    double gain_margin_db;    /* +INF: no phase crossover on the grid */
    double w_phase_crossover; /* NaN when none */
    double phase_margin;      /* rad; +INF: |L| < 1 on the whole grid;
                                 NaN (undefined): |L| > 1 on the whole
                                 grid */
    double w_gain_crossover;  /* NaN when none */
    size_t n_gain, n_phase;
    mg_crossing *gain;        /* every gain crossover (PM), malloc'd */
    mg_crossing *phase;       /* every phase crossover (GM), malloc'd */
} mg_margins;

/* Margins of L = kp G e^(-j w delay) from G sampled at omega[0..n-1]
 * (strictly increasing, > 0): gain_db = 20 log10 |G|, phase = arg G
 * unwrapped (rad).  kp != 0 (a negative kp adds -180 deg), delay >= 0 (s).
 * Errors: BF_EX_USAGE for bad arguments.  Free with mg_free. */
int mg_margins_compute(const double *omega, const double *gain_db,
                       const double *phase, size_t n, double kp,
                       double delay, mg_margins *out, bf_err *e);
void mg_free(mg_margins *m);

/* Step-response metrics of samples y(t_k), t_k = t[k] (increasing), for a
 * step applied at t = t[0] from the initial value y[0]:
 *   final      mean of the last `tail` fraction of the record
 *   rise_time  from 10 % to 90 % of the change (first crossings)
 *   overshoot  (extreme beyond final) / |change|, >= 0
 *   undershoot (extreme on the wrong side of y[0], before the response
 *              rises) / |change|, >= 0 (non-minimum phase)
 *   settling_time  last time |y - final| > band |change|, relative to t[0]
 * Metrics that are undefined (no change, never reaches 90 %, not settled
 * within the record) are NaN; settled says whether the last tail fraction
 * stays in the band. */
typedef struct mg_step_info {
    double initial, final, change;
    double rise_time, overshoot, undershoot, settling_time, peak_time;
    int settled;
} mg_step_info;

void mg_step_metrics(const double *t, const double *y, size_t n,
                     double band, double tail, mg_step_info *out);

#endif
