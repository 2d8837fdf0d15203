/*
 * tf.h - linear test plants given as a transfer function (prefix tf_):
 *
 *     G(s) = (b_0 s^m + ... + b_m) / (a_0 s^n + ... + a_n),   m <= n
 *
 * coefficients in descending powers of s, as written in a config
 * (`tf: {num: [24], den: [1, 6, 11, 6]}`).  The plant is simulated in the
 * time domain in controllable canonical state space, integrated with
 * fixed-step RK4, so that frequency-response estimators can be checked
 * against the analytic G(jw) (which tf_eval gives).  Used by freqresp (open
 * loop) and track (closed loop).
 */
#ifndef BF_TF_H
#define BF_TF_H

#include <complex.h>
#include <stddef.h>

#include "bf.h"

#define TF_MAX_ORDER 16

/* A proper transfer function, normalised to a monic denominator
 * (a[0] = 1), and its controllable canonical realisation
 *     x' = A x + B u,   y = C x + D u,
 * x_1 = U/den, x_i = s^(i-1) x_1, A the companion matrix of den, B = e_n,
 * D = b[0], C_i = b[n-i+1] - a[n-i+1] D. */
typedef struct tf_model {
    int n;                        /* order (degree of the denominator) */
    double a[TF_MAX_ORDER + 1];   /* monic denominator, descending */
    double b[TF_MAX_ORDER + 1];   /* numerator padded to degree n */
    double c[TF_MAX_ORDER];       /* C (state i = s^(i-1) x_1) */
    double d;                     /* D (feedthrough) */
} tf_model;

/* Build a model from coefficient lists (descending powers).  Leading zero
 * coefficients are dropped.  Errors (BF_EX_USAGE, message names `what`,
 * e.g. "freqresp.plants.L.tf"): empty or all-zero denominator, a
 * non-finite coefficient, numerator degree above the denominator's
 * (improper), order above TF_MAX_ORDER. */
int tf_init(tf_model *m, const double *num, size_t n_num, const double *den,
            size_t n_den, const char *what, bf_err *e);

/* G(s) evaluated analytically (Horner). */
double complex tf_eval(const tf_model *m, double complex s);

/* An upper bound on the magnitude of every pole (Cauchy's bound
 * 1 + max |a_i|; 0 for a static gain), rad/s.  Used to choose a first
 * integration step. */
double tf_pole_bound(const tf_model *m);

/* Input of a simulation: u(t), a pure function of time. */
typedef double (*tf_input_fn)(const void *ctx, double t);

/* A running simulation from x = 0 at t = 0. */
typedef struct tf_sim {
    const tf_model *m;
    double t, dt;
    double x[TF_MAX_ORDER];
    tf_input_fn u;
    const void *uctx;
} tf_sim;

void tf_sim_init(tf_sim *s, const tf_model *m, double dt, tf_input_fn u,
                 const void *uctx);
/* Output y = C x + D u(t) at the current time. */
double tf_sim_output(const tf_sim *s);
/* One RK4 step of dt (u evaluated at t, t + dt/2, t + dt). */
void tf_sim_step(tf_sim *s);

#endif
