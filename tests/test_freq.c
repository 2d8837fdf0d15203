/* test_freq.c - the frequency-response estimator (Eq. 9) on linear test
 * plants simulated in the time domain, against analytic answers; steady
 * state detection, step halving, linearity figures, multisine, margins,
 * step metrics, bad input. */
#include "harness.h"
#include "bf.h"
#include "freq.h"
#include "margin.h"
#include "tf.h"

#include <complex.h>

/* Accuracy of a default sweep against the analytic response.  The step
 * halving criterion (0.05 dB, 0.5 deg) bounds the change from halving the
 * step; RK4 errors fall 16-fold per halving, so what the estimator
 * achieves is far better: up to 6.1e-4 dB and 4.2e-3 deg on these plants
 * (7.3e-3 deg for the multisine).  The bounds keep a margin of about 4. */
#define SWEEP_DB 2e-3
#define SWEEP_DEG 0.02

static double *grid(size_t *n)
{
    double *w;
    bf_err e;
    bf_err_clear(&e);
    fr_log_grid(0.01, 100, 10, &w, n, &e);
    return w;
}

/* Sweep a tf plant over the default grid and compare with tf_eval:
 * worst |dB| and |deg| errors (phase unwrapped on both sides). */
static void sweep_vs_analytic(th_state *t, const char *name,
                              const double *num, size_t nn,
                              const double *den, size_t nd, double A,
                              double *worst_db, double *worst_deg,
                              fr_sweep *keep)
{
    tf_model m;
    fr_plant p;
    fr_opts o;
    fr_sweep s;
    bf_err e;
    size_t n;
    bf_err_clear(&e);
    TH_CHECK(t, tf_init(&m, num, nn, den, nd, name, &e) == 0);
    fr_plant_tf(&p, &m);
    fr_opts_default(&o);
    double *w = grid(&n);
    TH_EQ(t, n, 41);
    int rc = fr_sweep_run(&p, w, n, &A, 1, &o, 0, NULL, NULL, &s, &e);
    TH_CHECK(t, rc == 0);
    if (rc) {
        fprintf(stderr, "%s\n", e.msg);
        free(w);
        return;
    }
    double *ph = bf_malloc(n * sizeof *ph);
    for (size_t i = 0; i < n; i++)
        ph[i] = carg(tf_eval(&m, I * w[i]));
    fr_unwrap(ph, n, 1);
    *worst_db = *worst_deg = 0;
    int all_steady = 1, all_ok = 1;
    for (size_t i = 0; i < n; i++) {
        double g = 20 * log10(cabs(tf_eval(&m, I * w[i])));
        double dg = fabs(s.f[i].pt[0].gain_db - g);
        double dp = fabs(s.phase_unwrapped[i] - ph[i]) / BF_DEG;
        if (dg > *worst_db)
            *worst_db = dg;
        if (dp > *worst_deg)
            *worst_deg = dp;
        all_steady &= s.f[i].pt[0].steady;
        all_ok &= s.f[i].dt_ok;
        TH_CHECK(t, s.f[i].halving_db < 0.05 && s.f[i].halving_deg < 0.5);
        TH_CHECK(t, s.f[i].pt[0].transient_periods >= 1);
    }
    TH_CHECK(t, all_steady);
    TH_CHECK(t, all_ok);
    printf("  %-22s worst |dGain| %.2e dB, |dPhase| %.2e deg, sim %.0f s, "
           "wall %.2f s\n", name, *worst_db, *worst_deg, s.sim_seconds,
           s.wall_seconds);
    free(ph);
    free(w);
    if (keep)
        *keep = s;
    else
        fr_sweep_free(&s);
}

static void test_first_order(th_state *t)
{
    double num[] = { 1 }, den[] = { 1, 1 }, db, deg;
    sweep_vs_analytic(t, "1/(s+1)", num, 1, den, 2, 1.0, &db, &deg, NULL);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
    /* a lag with a gain and a fast pole: 5/(0.1 s + 1) */
    double num2[] = { 5 }, den2[] = { 0.1, 1 };
    sweep_vs_analytic(t, "5/(0.1s+1)", num2, 1, den2, 2, 0.3, &db, &deg,
                      NULL);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
    /* biproper (a direct feed-through): a lag from +6 dB to 0 dB,
     * (s + 2) / (s + 1) */
    double num3[] = { 1, 2 }, den3[] = { 1, 1 };
    sweep_vs_analytic(t, "(s+2)/(s+1)", num3, 2, den3, 2, 0.3, &db, &deg,
                      NULL);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
}

static void test_second_order(th_state *t)
{
    /* w_n = 2, zeta = 0.2: resonant peak of 8.1 dB near 1.9 rad/s */
    double num[] = { 4 }, den[] = { 1, 0.8, 4 }, db, deg;
    fr_sweep s;
    sweep_vs_analytic(t, "4/(s^2+0.8s+4)", num, 1, den, 3, 0.5, &db, &deg,
                      &s);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
    /* phase goes from 0 to -180 deg: unwrapped, no jump */
    TH_NEAR(t, s.phase_unwrapped[0] / BF_DEG, 0, 0.5);
    TH_NEAR(t, s.phase_unwrapped[s.n_w - 1] / BF_DEG, -179.5, 0.5);
    fr_sweep_free(&s);
}

static void test_third_order_and_margins(th_state *t)
{
    double num[] = { 24 }, den[] = { 1, 6, 11, 6 }, db, deg;
    fr_sweep s;
    sweep_vs_analytic(t, "24/(s^3+6s^2+11s+6)", num, 1, den, 4, 0.1, &db,
                      &deg, &s);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
    double *g = bf_malloc(s.n_w * sizeof *g);
    for (size_t i = 0; i < s.n_w; i++)
        g[i] = s.f[i].pt[0].gain_db;
    mg_margins m;
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, mg_margins_compute(s.omega, g, s.phase_unwrapped, s.n_w, 1.0,
                                   0.0, &m, &e) == 0);
    /* exact: w_pc = sqrt(11), |L| = 24/60 -> GM = 20 log10 2.5 */
    printf("  margins of L: GM %.4f dB at %.4f rad/s, PM %.3f deg at %.4f "
           "rad/s\n", m.gain_margin_db, m.w_phase_crossover,
           m.phase_margin / BF_DEG, m.w_gain_crossover);
    TH_NEAR(t, m.gain_margin_db, 7.96, 0.005);
    TH_NEAR(t, m.gain_margin_db, 20 * log10(2.5), 0.005);
    TH_NEAR(t, pow(10, m.gain_margin_db / 20), 2.50, 0.005);
    TH_NEAR(t, m.w_phase_crossover, 3.32, 0.005);
    TH_NEAR(t, m.w_phase_crossover, sqrt(11.0), 0.005);
    TH_NEAR(t, m.phase_margin / BF_DEG, 35.4, 0.05);
    TH_NEAR(t, m.w_gain_crossover, 2.06, 0.005);
    TH_EQ(t, m.n_gain, 1);
    TH_EQ(t, m.n_phase, 1);
    /* analytic gain crossover of L for a tighter check */
    double lo = 1, hi = 3;
    for (int k = 0; k < 100; k++) {
        double mid = 0.5 * (lo + hi);
        tf_model tm;
        tf_init(&tm, num, 1, den, 4, "L", &e);
        if (cabs(tf_eval(&tm, I * mid)) > 1)
            lo = mid;
        else
            hi = mid;
    }
    TH_NEAR(t, m.w_gain_crossover, lo, 2e-3);
    mg_free(&m);
    /* with kp = 2.5 the loop is at the stability limit: GM -> 0 dB */
    TH_CHECK(t, mg_margins_compute(s.omega, g, s.phase_unwrapped, s.n_w, 2.5,
                                   0.0, &m, &e) == 0);
    TH_NEAR(t, m.gain_margin_db, 0, 0.01);
    mg_free(&m);
    free(g);
    fr_sweep_free(&s);
}

static void test_integrator_and_nmp(th_state *t)
{
    double num[] = { 1 }, den[] = { 1, 0 }, db, deg;
    fr_sweep s;
    sweep_vs_analytic(t, "1/s", num, 1, den, 2, 0.3, &db, &deg, &s);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
    double wd = 0;
    for (size_t i = 0; i < s.n_w; i++)
        wd = fmax(wd, fabs(s.phase_unwrapped[i] / BF_DEG + 90));
    TH_CHECK(t, wd < SWEEP_DEG);
    fr_sweep_free(&s);
    /* (1 - s)/(s + 1)^2: phase -3 atan(w), down to -267 deg at 100 rad/s */
    double num2[] = { -1, 1 }, den2[] = { 1, 2, 1 };
    sweep_vs_analytic(t, "(1-s)/(s+1)^2", num2, 2, den2, 3, 0.3, &db, &deg,
                      &s);
    TH_CHECK(t, db < SWEEP_DB);
    TH_CHECK(t, deg < SWEEP_DEG);
    wd = 0;
    for (size_t i = 0; i < s.n_w; i++)
        wd = fmax(wd, fabs(s.phase_unwrapped[i] + 3 * atan(s.omega[i])) /
                          BF_DEG);
    TH_CHECK(t, wd < SWEEP_DEG);
    TH_NEAR(t, s.phase_unwrapped[s.n_w - 1] / BF_DEG, -268.28, 0.5);
    fr_sweep_free(&s);
}

/* The transient is detected, not assumed: a slow pole (tau = 50 s) at
 * w = 2 rad/s needs many periods; cutting detection short is worse. */
static void test_steady_state_detection(th_state *t)
{
    double num[] = { 1 }, den[] = { 1, 0.02 };
    tf_model m;
    fr_plant p;
    fr_opts o;
    fr_point a, b;
    bf_err e;
    bf_err_clear(&e);
    tf_init(&m, num, 1, den, 2, "slow", &e);
    fr_plant_tf(&p, &m);
    fr_opts_default(&o);
    double w = 2.0;
    double complex G = tf_eval(&m, I * w);
    TH_CHECK(t, fr_sine(&p, w, 1.0, 256, &o, &a, &e) == 0);
    TH_CHECK(t, a.steady == 1);
    double err_a = cabs(a.H - G) / cabs(G);
    printf("  slow pole: detected after %ld periods (%.0f s), rel. error "
           "%.1e\n", a.transient_periods,
           a.transient_periods * 2 * BF_PI / w, err_a);
    TH_CHECK(t, err_a < 2e-4);
    TH_CHECK(t, a.transient_periods >= 3);
    o.transient_max_periods = 1;
    o.transient_max_s = 0;
    o.steady_tol = 1e-30; /* never satisfied: measure from period 1 */
    TH_CHECK(t, fr_sine(&p, w, 1.0, 256, &o, &b, &e) == 0);
    TH_CHECK(t, b.steady == 0);
    TH_EQ(t, b.transient_periods, 1);
    double err_b = cabs(b.H - G) / cabs(G);
    TH_CHECK(t, err_b > 10 * err_a);
    /* an unstable plant never reaches a periodic steady state */
    double den_u[] = { 1, -0.05 };
    tf_init(&m, num, 1, den_u, 2, "unstable", &e);
    fr_opts_default(&o);
    o.transient_max_s = 60;
    TH_CHECK(t, fr_sine(&p, 1.0, 1.0, 64, &o, &a, &e) == 0);
    TH_CHECK(t, a.steady == 0);
}

/* A static nonlinearity y = u + c2 u^2 + c3 u^3, as a custom plant:
 * harmonic ratios and amplitude dependence are known in closed form. */
typedef struct poly_plant {
    double c2, c3;
} poly_plant;
typedef struct poly_run {
    const poly_plant *pp;
    fr_input_fn u;
    const void *uctx;
    double t, dt;
    long n;
} poly_run;

static double poly_y(const poly_run *r)
{
    double u = r->u(r->uctx, r->t);
    return u + r->pp->c2 * u * u + r->pp->c3 * u * u * u;
}
static int poly_start(const void *plant, double dt, fr_input_fn u,
                      const void *uctx, void **run, double *y0, bf_err *e)
{
    (void)e;
    poly_run *r = bf_calloc(1, sizeof *r);
    r->pp = plant;
    r->u = u;
    r->uctx = uctx;
    r->dt = dt;
    *y0 = poly_y(r);
    *run = r;
    return 0;
}
static int poly_advance(void *run, size_t n, double *y, bf_err *e)
{
    (void)e;
    poly_run *r = run;
    for (size_t k = 0; k < n; k++) {
        r->n++;
        r->t = (double)r->n * r->dt;
        y[k] = poly_y(r);
    }
    return 0;
}
static long poly_cost(const void *run) { return ((const poly_run *)run)->n; }
static void poly_stop(void *run) { free(run); }
static const fr_plant_ops poly_ops = { poly_start, poly_advance, poly_cost,
                                       poly_stop };

static void test_linearity_figures(th_state *t)
{
    poly_plant pp = { 0.1, 0.5 };
    fr_plant p = { &poly_ops, &pp, 0 };
    fr_opts o;
    fr_sweep s;
    bf_err e;
    bf_err_clear(&e);
    fr_opts_default(&o);
    double w[] = { 1.0, 10.0 }, A[] = { 0.1, 0.3 };
    TH_CHECK(t, fr_sweep_run(&p, w, 2, A, 2, &o, 2, NULL, NULL, &s, &e) == 0);
    /* u = A sin: fundamental A (1 + 3/4 c3 A^2); 2w: c2 A^2 / 2; 3w:
     * c3 A^3 / 4 */
    for (size_t a = 0; a < 2; a++) {
        double Aa = A[a], f1 = Aa * (1 + 0.75 * pp.c3 * Aa * Aa);
        TH_NEAR(t, s.f[0].pt[a].gain_db, 20 * log10(f1 / Aa), 1e-9);
        TH_NEAR(t, s.f[0].pt[a].harm2, pp.c2 * Aa * Aa / 2 / f1, 1e-9);
        TH_NEAR(t, s.f[0].pt[a].harm3, pp.c3 * Aa * Aa * Aa / 4 / f1, 1e-9);
        TH_NEAR(t, s.f[0].pt[a].mean, pp.c2 * Aa * Aa / 2, 1e-9);
    }
    fr_linearity lin;
    fr_sweep_linearity(&s, 1, &lin);
    double g1 = 20 * log10(1 + 0.75 * 0.5 * 0.01),
           g3 = 20 * log10(1 + 0.75 * 0.5 * 0.09);
    TH_NEAR(t, lin.gain_spread_db, g3 - g1, 1e-9);
    TH_NEAR(t, lin.phase_spread, 0, 1e-9);
    TH_CHECK(t, lin.harm3_max > 0.01);
    fr_sweep_free(&s);
    /* a linear plant shows no harmonics and no spread */
    double num[] = { 1 }, den[] = { 1, 1 };
    tf_model m;
    tf_init(&m, num, 1, den, 2, "lin", &e);
    fr_plant_tf(&p, &m);
    TH_CHECK(t, fr_sweep_run(&p, w, 2, A, 2, &o, 1, NULL, NULL, &s, &e) == 0);
    fr_sweep_linearity(&s, 0, &lin);
    TH_CHECK(t, lin.gain_spread_db < 1e-6);
    TH_CHECK(t, lin.harm2_max < 1e-6 && lin.harm3_max < 1e-6);
    fr_sweep_free(&s);
}

/* Step halving: a coarse dt_max forces refinement, and the accepted step
 * is the one whose halving changes the estimate by < 0.05 dB, 0.5 deg. */
static void test_step_halving(th_state *t)
{
    double num[] = { 24 }, den[] = { 1, 6, 11, 6 };
    tf_model m;
    fr_plant p;
    fr_opts o;
    fr_freq f;
    bf_err e;
    bf_err_clear(&e);
    tf_init(&m, num, 1, den, 4, "L", &e);
    fr_plant_tf(&p, &m);
    p.dt_max = 0.8; /* |lambda dt| = 2.4 for the pole at -3: inaccurate */
    fr_opts_default(&o);
    o.steps_min = 8;
    double A = 1;
    TH_CHECK(t, fr_frequency(&p, 0.05, &A, 1, &o, &f, &e) == 0);
    TH_CHECK(t, f.dt_ok);
    TH_CHECK(t, f.dt < 0.8);
    TH_CHECK(t, f.halving_db < 0.05 && f.halving_deg < 0.5);
    double complex G = tf_eval(&m, I * 0.05);
    TH_NEAR(t, f.pt[0].gain_db, 20 * log10(cabs(G)), 0.05);
    printf("  halving at 0.05 rad/s from dt 0.8: chose dt %.3f s "
           "(%ld steps/period), change %.4f dB %.4f deg\n", f.dt,
           f.steps_per_period, f.halving_db, f.halving_deg);
    fr_freq_free(&f);
    /* The rule itself, with the gain criterion binding (1e-3 dB; phase
     * criterion out of the way): the reported change is the one measured
     * when halving the chosen step, it is below the criterion, and
     * halving the step before it was not. */
    {
        fr_opts ob = o;
        ob.halving_db = 1e-3;
        ob.halving_deg = 180;
        p.dt_max = 0.8;
        TH_CHECK(t, fr_frequency(&p, 0.5, &A, 1, &ob, &f, &e) == 0);
        long N = f.steps_per_period;
        fr_point a, b, c;
        TH_CHECK(t, fr_sine(&p, 0.5, 1.0, N / 2, &ob, &a, &e) == 0);
        TH_CHECK(t, fr_sine(&p, 0.5, 1.0, N, &ob, &b, &e) == 0);
        TH_CHECK(t, fr_sine(&p, 0.5, 1.0, 2 * N, &ob, &c, &e) == 0);
        TH_CHECK(t, f.dt_ok);
        TH_NEAR(t, f.halving_db, fabs(c.gain_db - b.gain_db), 1e-12);
        TH_NEAR(t, f.halving_deg, fabs(c.phase - b.phase) / BF_DEG, 1e-9);
        TH_NEAR(t, f.pt[0].gain_db, b.gain_db, 0);
        TH_CHECK(t, f.halving_db < 1e-3);
        TH_CHECK(t, fabs(b.gain_db - a.gain_db) >= 1e-3);
        printf("  halving, gain criterion 1e-3 dB at 0.5 rad/s: %ld steps "
               "per period (change %.1e dB; %.1e dB at half of them)\n", N,
               f.halving_db, fabs(b.gain_db - a.gain_db));
        fr_freq_free(&f);
    }
    /* dt = 5 s: RK4 is unstable for the pole at -3 (|lambda dt| = 15):
     * the diverging run is retried with halved steps */
    p.dt_max = 5;
    fr_point pt;
    TH_CHECK(t, fr_sine(&p, 0.01, 1.0, 126, &o, &pt, &e) == 0);
    TH_CHECK(t, pt.diverged);
    TH_CHECK(t, fr_frequency(&p, 0.01, &A, 1, &o, &f, &e) == 0);
    TH_CHECK(t, f.dt_ok && f.dt < 1);
    G = tf_eval(&m, I * 0.01);
    TH_NEAR(t, f.pt[0].gain_db, 20 * log10(cabs(G)), 0.05);
    fr_freq_free(&f);
    /* an unstable plant that overflows is a clear error */
    double den_u[] = { 1, -20 };
    tf_init(&m, num, 1, den_u, 2, "unstable", &e);
    fr_plant_tf(&p, &m);
    o.transient_max_s = 1000;
    TH_EQ(t, fr_frequency(&p, 1.0, &A, 1, &o, &f, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "diverged") != NULL);
    fr_freq_free(&f);
}

static void test_multisine(th_state *t)
{
    double num[] = { 24 }, den[] = { 1, 6, 11, 6 };
    tf_model m;
    fr_plant p;
    fr_ms_opts o;
    fr_multisine ms;
    bf_err e;
    bf_err_clear(&e);
    tf_init(&m, num, 1, den, 4, "L", &e);
    fr_plant_tf(&p, &m);
    fr_ms_opts_default(&o);
    double *w;
    size_t n;
    fr_log_grid(0.1, 10, 10, &w, &n, &e);
    TH_CHECK(t, fr_multisine_run(&p, w, n, &o, &ms, &e) == 0);
    TH_EQ(t, ms.n, n); /* resolution 3 keeps every grid point distinct */
    TH_CHECK(t, ms.steady);
    TH_CHECK(t, ms.crest > 1 && ms.crest < 3);
    TH_NEAR(t, ms.a * ms.crest * sqrt(ms.n / 2.0), o.amplitude, 1e-12);
    double wdb = 0, wdeg = 0, wfreq = 0;
    double *ph = bf_malloc(ms.n * sizeof *ph);
    for (size_t i = 0; i < ms.n; i++)
        ph[i] = carg(tf_eval(&m, I * ms.omega[i]));
    fr_unwrap(ph, ms.n, 1);
    for (size_t i = 0; i < ms.n; i++) {
        double complex G = tf_eval(&m, I * ms.omega[i]);
        wdb = fmax(wdb, fabs(ms.gain_db[i] - 20 * log10(cabs(G))));
        wdeg = fmax(wdeg, fabs(ms.phase[i] - ph[i]) / BF_DEG);
        wfreq = fmax(wfreq, fabs(ms.omega[i] / w[i] - 1));
    }
    printf("  multisine (%zu tones, crest %.2f): worst %.2e dB, %.2e deg, "
           "frequency shift %.1f %%\n", ms.n, ms.crest, wdb, wdeg,
           100 * wfreq);
    TH_CHECK(t, wdb < SWEEP_DB);
    TH_CHECK(t, wdeg < 2 * SWEEP_DEG);
    TH_CHECK(t, wfreq < 0.1);
    free(ph);
    free(w);
    fr_multisine_free(&ms);
    /* consecutive harmonics 1..21: Schroeder's phases give crest ~1.6
     * (equal phases would give 6.5) */
    double wl[21];
    for (int i = 0; i < 21; i++)
        wl[i] = 0.5 * (i + 1);
    o.resolution = 1;
    TH_CHECK(t, fr_multisine_run(&p, wl, 21, &o, &ms, &e) == 0);
    TH_EQ(t, ms.n, 21);
    TH_CHECK(t, ms.crest < 1.8);
    printf("  multisine on harmonics 1..21: crest %.2f\n", ms.crest);
    fr_multisine_free(&ms);
}

static void test_margins_analytic(th_state *t)
{
    /* L = kp e^(-s tau) / s sampled exactly: w_gc = kp, PM = 90 deg -
     * kp tau; phase crossover at pi / (2 tau), GM = 20 log10(w_pc / kp) */
    size_t n = 81;
    double w[81], g[81], ph[81];
    for (size_t i = 0; i < n; i++) {
        w[i] = 0.01 * pow(10, (double)i / 20);
        g[i] = -20 * log10(w[i]);
        ph[i] = -BF_PI / 2;
    }
    mg_margins m;
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, mg_margins_compute(w, g, ph, n, 2.0, 0.1, &m, &e) == 0);
    TH_NEAR(t, m.w_gain_crossover, 2.0, 1e-6);
    TH_NEAR(t, m.phase_margin / BF_DEG, 90 - 0.2 / BF_DEG, 1e-6);
    TH_NEAR(t, m.w_phase_crossover, BF_PI / 0.2, 1e-9);
    TH_NEAR(t, m.gain_margin_db, 20 * log10(BF_PI / 0.2 / 2.0), 1e-6);
    /* the delay's phase falls without bound: -90 - 0.1 w crosses -180
     * and -540 deg on the grid (w = 5 pi and 25 pi), each listed */
    TH_EQ(t, m.n_phase, 2);
    TH_NEAR(t, m.phase[1].omega, 25 * BF_PI, 1e-6);
    TH_NEAR(t, m.phase[1].margin, 20 * log10(25 * BF_PI / 2.0), 1e-6);
    mg_free(&m);
    /* no delay: no phase crossover on the grid -> infinite GM */
    TH_CHECK(t, mg_margins_compute(w, g, ph, n, 1.0, 0.0, &m, &e) == 0);
    TH_CHECK(t, isinf(m.gain_margin_db) && m.gain_margin_db > 0);
    TH_CHECK(t, isnan(m.w_phase_crossover));
    TH_NEAR(t, m.phase_margin / BF_DEG, 90, 1e-9);
    mg_free(&m);
    /* |L| < 1 everywhere: PM infinite; |L| > 1 everywhere: undefined */
    TH_CHECK(t, mg_margins_compute(w, g, ph, n, 1e-4, 0.0, &m, &e) == 0);
    TH_CHECK(t, isinf(m.phase_margin) && isnan(m.w_gain_crossover));
    mg_free(&m);
    TH_CHECK(t, mg_margins_compute(w, g, ph, n, 1e4, 0.0, &m, &e) == 0);
    TH_CHECK(t, isnan(m.phase_margin) && m.n_gain == 0);
    mg_free(&m);
    /* negative kp = positive feedback of the positive gain: -180 deg */
    TH_CHECK(t, mg_margins_compute(w, g, ph, n, -2.0, 0.0, &m, &e) == 0);
    TH_NEAR(t, m.phase_margin / BF_DEG, -90, 1e-9);
    mg_free(&m);
    /* bad input */
    TH_EQ(t, mg_margins_compute(w, g, ph, n, 0.0, 0.0, &m, &e), BF_EX_USAGE);
    bf_err_clear(&e);
    TH_EQ(t, mg_margins_compute(w, g, ph, n, 1.0, -1.0, &m, &e), BF_EX_USAGE);
    bf_err_clear(&e);
    TH_EQ(t, mg_margins_compute(w, g, ph, 0, 1.0, 0.0, &m, &e), BF_EX_USAGE);
}

/* Slow poles: a lightly damped pair -s +- j w at the drive frequency w
 * leaves a transient at w itself, decaying as e^(-s t) (from rest it
 * starts as large as the steady response).  Eq. 9 over a window that
 * starts before it has died is biased by what is left of it, so periodic
 * steady state must be declared when e^(-s t) has fallen to steady_tol:
 * at t = ln(1/tol) / s, with the estimate then within tol of G(jw).  The
 * slower the pole, the closer the per-half-window decay r is to 1 and the
 * more of the remaining transient lies in the geometric tail D2 / (1 - r)
 * of window_steady's estimate (r = 0.98 for s = 0.005: 50 x D2). */
static void test_slow_poles(th_state *t)
{
    const double w = 10, sig[] = {0.005, 0.01, 0.02, 0.05};
    const double tols[] = {1e-4, 1e-5};
    double worst_err = 0, worst_t = 0;
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 2; k++) {
            double s = sig[i], wn2 = s * s + w * w;
            double num[] = { wn2 }, den[] = { 1, 2 * s, wn2 };
            tf_model m;
            fr_plant p;
            fr_opts o;
            fr_point a;
            bf_err e;
            bf_err_clear(&e);
            TH_EQ(t, tf_init(&m, num, 1, den, 3, "slow pair", &e), 0);
            fr_plant_tf(&p, &m);
            fr_opts_default(&o);
            o.steady_tol = tols[k];
            o.transient_max_s = 5000; /* room for the slowest pole */
            TH_EQ(t, fr_sine(&p, w, 1.0, 256, &o, &a, &e), 0);
            TH_CHECK(t, a.steady == 1);
            double complex G = tf_eval(&m, I * w);
            double err = cabs(a.H - G) / cabs(G) / tols[k];
            double t_det = (double)a.transient_periods * 2 * BF_PI / w;
            double t_exp = log(1 / tols[k]) / s;
            /* within the stated tolerance (achieved: 0.84-1.15 tol) */
            TH_CHECK(t, err < 1.5);
            /* declared when the transient has decayed to tol (achieved:
             * within 0.3 %); one period of slack */
            TH_NEAR(t, t_det, t_exp, 0.01 * t_exp + 2 * BF_PI / w);
            worst_err = fmax(worst_err, err);
            worst_t = fmax(worst_t, fabs(t_det / t_exp - 1));
        }
    printf("  slow pole pairs (s = 0.005..0.05 at w = 10): error up to %.2f "
           "x steady_tol, detected within %.2f %% of ln(1/tol)/s\n",
           worst_err, 100 * worst_t);
}

/* Margins of loops known in closed form, sampled exactly on coarse grids
 * (5 and 10 points per decade, shifted by 16ths of a step so that the
 * crossings fall everywhere between grid points): the cubic through four
 * points in log w leaves errors of order h^4, so halving the step divides
 * the worst error by about 16 (a three-point interpolant: 8). */
typedef struct mg_case {
    const char *name;
    double num[2], den[4];
    size_t nn, nd;
    double kp;
} mg_case;

/* Exact crossover of |kp L| = 1 (phase = 0) or arg L = -180 deg (phase =
 * 1) in [lo, hi], by bisection on the analytic response. */
static double exact_crossing(const tf_model *m, double kp, int phase,
                             double lo, double hi)
{
    for (int it = 0; it < 200; it++) {
        double mid = sqrt(lo * hi);
        double complex L = kp * tf_eval(m, I * mid);
        int before = phase ? carg(L) > -BF_PI && carg(L) < 0 : cabs(L) > 1;
        if (before)
            lo = mid;
        else
            hi = mid;
    }
    return sqrt(lo * hi);
}

/* Worst errors over 16 grid shifts at ppd points per decade. */
static void coarse_margins(th_state *t, const mg_case *c, const tf_model *m,
                           int ppd, double wgc, double pm, double wpc,
                           double gm, double err[4])
{
    memset(err, 0, 4 * sizeof *err);
    for (int sh = 0; sh < 16; sh++) {
        double w[128], g[128], ph[128];
        size_t n = 0;
        for (int i = 0; n < 128; i++) {
            double x = -2 + (i + sh / 16.0) / ppd;
            if (x > 2)
                break;
            w[n] = pow(10, x);
            double complex G = tf_eval(m, I * w[n]);
            g[n] = 20 * log10(cabs(G));
            ph[n] = carg(G);
            n++;
        }
        fr_unwrap(ph, n, 1);
        mg_margins r;
        bf_err e;
        bf_err_clear(&e);
        TH_EQ(t, mg_margins_compute(w, g, ph, n, c->kp, 0.0, &r, &e), 0);
        TH_EQ(t, r.n_gain, 1);
        TH_EQ(t, r.n_phase, 1);
        err[0] = fmax(err[0], fabs(r.w_gain_crossover / wgc - 1));
        err[1] = fmax(err[1], fabs(r.phase_margin / BF_DEG - pm));
        err[2] = fmax(err[2], fabs(r.w_phase_crossover / wpc - 1));
        err[3] = fmax(err[3], fabs(r.gain_margin_db - gm));
        mg_free(&r);
    }
}

static void test_margins_coarse_grid(th_state *t)
{
    /* bounds at 5 points per decade: 1.5 x the worst error achieved */
    static const mg_case cases[2] = {
        {"24/((s+1)(s+2)(s+3))", {24}, {1, 6, 11, 6}, 1, 4, 1.0},
        {"1.2 (1-s)/(s+1)^2", {-1, 1}, {1, 2, 1}, 2, 3, 1.2}};
    static const double bound5[2][4] = {{1.3e-3, 0.11, 1.5e-3, 0.04},
                                        {2.6e-3, 0.07, 2.4e-3, 0.02}};
    for (int k = 0; k < 2; k++) {
        const mg_case *c = &cases[k];
        tf_model m;
        bf_err e;
        bf_err_clear(&e);
        TH_EQ(t, tf_init(&m, c->num, c->nn, c->den, c->nd, c->name, &e), 0);
        double wgc = exact_crossing(&m, c->kp, 0, 0.1, 10);
        double wpc = exact_crossing(&m, c->kp, 1, 0.1, 10);
        double pm = 180 + carg(c->kp * tf_eval(&m, I * wgc)) / BF_DEG;
        double gm = -20 * log10(c->kp * cabs(tf_eval(&m, I * wpc)));
        double e5[4], e10[4];
        coarse_margins(t, c, &m, 5, wgc, pm, wpc, gm, e5);
        coarse_margins(t, c, &m, 10, wgc, pm, wpc, gm, e10);
        printf("  %s (w_gc %.4f, PM %.3f deg, w_pc %.4f, GM %.3f dB), worst "
               "errors at 5 / 10 points per decade: w_gc %.1e / %.1e, PM "
               "%.1e / %.1e deg, w_pc %.1e / %.1e, GM %.1e / %.1e dB\n",
               c->name, wgc, pm, wpc, gm, e5[0], e10[0], e5[1], e10[1],
               e5[2], e10[2], e5[3], e10[3]);
        for (int q = 0; q < 4; q++) {
            if (bound5[k][q] > 0)
                TH_CHECK(t, e5[q] < bound5[k][q]);
            TH_CHECK(t, e5[q] / e10[q] > 12); /* fourth order */
        }
    }
}

static void step_of(th_state *t, const double *num, size_t nn,
                    const double *den, size_t nd, mg_step_info *si)
{
    tf_model m;
    fr_plant p;
    bf_err e;
    bf_err_clear(&e);
    tf_init(&m, num, nn, den, nd, "step", &e);
    fr_plant_tf(&p, &m);
    double *y;
    size_t n;
    long cost;
    double dt = 0.001;
    TH_CHECK(t, fr_step(&p, 2.0, 0.0, 30.0, dt, &y, &n, &cost, &e) == 0);
    double *tt = bf_malloc(n * sizeof *tt);
    for (size_t k = 0; k < n; k++)
        tt[k] = (double)k * dt;
    mg_step_metrics(tt, y, n, 0.02, 0.05, si);
    free(tt);
    free(y);
}

static void test_step_metrics(th_state *t)
{
    mg_step_info si;
    double n1[] = { 1 }, d1[] = { 1, 1 };
    step_of(t, n1, 1, d1, 2, &si);
    TH_NEAR(t, si.final, 2.0, 1e-6);
    TH_NEAR(t, si.rise_time, log(9.0), 2e-3);
    TH_NEAR(t, si.settling_time, log(50.0), 2e-3);
    TH_NEAR(t, si.overshoot, 0, 1e-9);
    TH_NEAR(t, si.undershoot, 0, 1e-9);
    TH_CHECK(t, si.settled);
    double n2[] = { 4 }, d2[] = { 1, 0.8, 4 };
    step_of(t, n2, 1, d2, 3, &si);
    TH_NEAR(t, si.overshoot, exp(-BF_PI * 0.2 / sqrt(1 - 0.04)), 1e-4);
    TH_NEAR(t, si.peak_time, BF_PI / (2 * sqrt(1 - 0.04)), 2e-3);
    double n3[] = { -1, 1 }, d3[] = { 1, 2, 1 };
    step_of(t, n3, 2, d3, 3, &si);
    TH_NEAR(t, si.undershoot, 2 * exp(-0.5) - 1, 1e-5);
    TH_NEAR(t, si.final, 2.0, 1e-6);
    printf("  step of (1-s)/(s+1)^2: undershoot %.4f (exact %.4f), rise "
           "%.3f s, settling %.3f s\n", si.undershoot, 2 * exp(-0.5) - 1,
           si.rise_time, si.settling_time);
    /* on a coarse record the metrics are exact to the sample: y = 1 -
     * e^-t every 0.1 s leaves the 2 % band for good between t = 3.9 and
     * 4.0 (ln 50 = 3.912): settled at the first sample inside, 4.0 s; the
     * 10 % and 90 % crossings are interpolated between samples */
    {
        enum { NS = 301 };
        double tt[NS], yy[NS];
        for (int k = 0; k < NS; k++)
            tt[k] = 0.1 * k, yy[k] = 1 - exp(-tt[k]);
        mg_step_metrics(tt, yy, NS, 0.02, 0.25, &si);
        TH_CHECK(t, si.settled);
        TH_NEAR(t, si.settling_time, 4.0, 1e-9);
        double t10 = 0.1 + (0.1 - yy[1]) / (yy[2] - yy[1]) * 0.1;
        double t90 = 2.3 + (0.9 - yy[23]) / (yy[24] - yy[23]) * 0.1;
        TH_NEAR(t, si.rise_time, t90 - t10, 1e-9);
        double fin = 0; /* the mean of the last quarter: samples 225..300 */
        for (int k = 225; k < NS; k++)
            fin += yy[k] / 76;
        TH_NEAR(t, si.final, fin, 1e-15);
    }
    /* an integrator never settles: no final value to settle to */
    double n4[] = { 1 }, d4[] = { 1, 0 };
    step_of(t, n4, 1, d4, 2, &si);
    TH_CHECK(t, !si.settled && isnan(si.settling_time));
}

static void test_bad_input(th_state *t)
{
    tf_model m;
    bf_err e;
    bf_err_clear(&e);
    double num[] = { 1, 0, 0 }, den[] = { 1, 1 }, zero[] = { 0, 0 };
    TH_EQ(t, tf_init(&m, num, 3, den, 2, "freqresp.plants.x.tf", &e),
          BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "improper") != NULL);
    TH_CHECK(t, strstr(e.msg, "freqresp.plants.x.tf") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, tf_init(&m, num, 1, zero, 2, "p.tf", &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "den") != NULL);
    bf_err_clear(&e);
    double nan_[] = { NAN };
    TH_EQ(t, tf_init(&m, nan_, 1, den, 2, "p.tf", &e), BF_EX_USAGE);
    bf_err_clear(&e);
    /* leading zeros are dropped */
    double den0[] = { 0, 2, 2 };
    TH_EQ(t, tf_init(&m, num + 2, 1, den0, 3, "p.tf", &e), 0);
    TH_EQ(t, m.n, 1);
    double g_empty[1] = { 1 }, g_neg[] = { 0.1, -1 }, g_uns[] = { 1, 0.5 },
           g_dup[] = { 1, 1 };
    TH_EQ(t, fr_check_grid(g_empty, 0, "freqresp.omega", &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "empty") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, fr_check_grid(g_neg, 2, "freqresp.omega", &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "positive") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, fr_check_grid(g_uns, 2, "freqresp.omega", &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "not sorted") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, fr_check_grid(g_dup, 2, "freqresp.omega", &e), BF_EX_USAGE);
    bf_err_clear(&e);
    /* zero amplitude */
    double d1[] = { 1, 1 };
    tf_init(&m, num + 2, 1, d1, 2, "p", &e);
    fr_plant p;
    fr_plant_tf(&p, &m);
    fr_opts o;
    fr_opts_default(&o);
    fr_sweep s;
    double w[] = { 1 }, A0[] = { 0.1, 0 };
    TH_EQ(t, fr_sweep_run(&p, w, 1, A0, 2, &o, 1, NULL, NULL, &s, &e),
          BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "amplitude 2") != NULL);
    fr_sweep_free(&s);
    bf_err_clear(&e);
    double *gw;
    size_t gn;
    TH_EQ(t, fr_log_grid(-1, 10, 10, &gw, &gn, &e), BF_EX_USAGE);
    bf_err_clear(&e);
    TH_EQ(t, fr_log_grid(0.01, 100, 10, &gw, &gn, &e), 0);
    TH_EQ(t, gn, 41);
    TH_NEAR(t, gw[0], 0.01, 1e-15);
    TH_NEAR(t, gw[40], 100, 1e-12);
    TH_NEAR(t, gw[10], 0.1, 1e-15);
    free(gw);
}

/* A tf plant whose runs fail to start below a step size: every frequency
 * whose step is finer fails (dt = period / steps_min falls with omega). */
typedef struct failing_plant {
    fr_plant inner;
    double dt_fail;
} failing_plant;

static int failing_start(const void *plant, double dt, fr_input_fn u,
                         const void *uctx, void **run, double *y0, bf_err *e)
{
    const failing_plant *fp = plant;
    if (dt < fp->dt_fail)
        return bf_fail(e, BF_EX_DATAERR, "refused dt %.9g", dt);
    return fp->inner.ops->start(fp->inner.ctx, dt, u, uctx, run, y0, e);
}

static int failing_advance(void *run, size_t n, double *y, bf_err *e);
static long failing_cost(const void *run);
static void failing_stop(void *run);
static const fr_plant_ops *tf_ops_of;
static int failing_advance(void *run, size_t n, double *y, bf_err *e)
{
    return tf_ops_of->advance(run, n, y, e);
}
static long failing_cost(const void *run) { return tf_ops_of->cost(run); }
static void failing_stop(void *run) { tf_ops_of->stop(run); }

/* The pool (lib/pool.h) under the sweep: bit-identical results for 1, 2
 * and 7 threads, and the error of the lowest failing frequency whatever
 * the thread count. */
static void test_sweep_threads(th_state *t)
{
    double num[] = { 2 }, den[] = { 1, 3, 1 }, A[] = { 0.2, 0.4 };
    tf_model m;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, tf_init(&m, num, 1, den, 3, "p", &e), 0);
    fr_plant p;
    fr_plant_tf(&p, &m);
    fr_opts o;
    fr_opts_default(&o);
    size_t n;
    double *w = grid(&n);
    fr_sweep ref, s;
    TH_EQ(t, fr_sweep_run(&p, w, n, A, 2, &o, 1, NULL, NULL, &ref, &e), 0);
    TH_EQ(t, ref.threads, 1);
    const int threads[] = { 2, 7 };
    for (size_t k = 0; k < BF_LEN(threads); k++) {
        TH_EQ(t, fr_sweep_run(&p, w, n, A, 2, &o, threads[k], NULL, NULL, &s,
                              &e), 0);
        TH_CHECK(t, s.threads >= 1 && s.threads <= threads[k]);
        int same = 1;
        for (size_t i = 0; i < n; i++)
            for (size_t a = 0; a < 2; a++)
                same &= s.f[i].pt[a].gain_db == ref.f[i].pt[a].gain_db &&
                        s.f[i].pt[a].phase == ref.f[i].pt[a].phase;
        same &= memcmp(s.phase_unwrapped, ref.phase_unwrapped,
                       2 * n * sizeof(double)) == 0;
        TH_CHECK(t, same);
        TH_EQ(t, s.cost, ref.cost);
        fr_sweep_free(&s);
    }
    fr_sweep_free(&ref);
    /* failures: the frequencies above ~3 rad/s (their step is < 0.03 s) */
    static fr_plant_ops ops;
    tf_ops_of = p.ops;
    ops.start = failing_start;
    ops.advance = failing_advance;
    ops.cost = failing_cost;
    ops.stop = failing_stop;
    failing_plant fp = { p, 2 * BF_PI / 3.0 / (double)o.steps_min };
    fr_plant bad = { &ops, &fp, p.dt_max };
    char first[sizeof e.msg] = "";
    const int all[] = { 1, 2, 7 };
    for (size_t k = 0; k < BF_LEN(all); k++) {
        bf_err_clear(&e);
        TH_EQ(t, fr_sweep_run(&bad, w, n, A, 2, &o, all[k], NULL, NULL, &s,
                              &e), BF_EX_DATAERR);
        TH_CHECK(t, strstr(e.msg, "refused dt") != NULL);
        if (k == 0)
            snprintf(first, sizeof first, "%s", e.msg);
        else
            TH_CHECK(t, strcmp(e.msg, first) == 0);
        fr_sweep_free(&s);
    }
    /* ... and it is the lowest failing frequency's: each frequency alone */
    size_t k0 = 0;
    for (; k0 < n; k0++) {
        bf_err_clear(&e);
        int rc = fr_sweep_run(&bad, w + k0, 1, A, 2, &o, 1, NULL, NULL, &s,
                              &e);
        fr_sweep_free(&s);
        if (rc)
            break;
    }
    TH_CHECK(t, k0 > 0 && k0 < n - 1); /* some pass, several fail */
    TH_CHECK(t, strcmp(e.msg, first) == 0);
    free(w);
}

int main(void)
{
    th_state t = TH_INIT("test_freq");
    TH_RUN(&t, test_bad_input);
    TH_RUN(&t, test_sweep_threads);
    TH_RUN(&t, test_margins_analytic);
    TH_RUN(&t, test_step_metrics);
    TH_RUN(&t, test_linearity_figures);
    TH_RUN(&t, test_steady_state_detection);
    TH_RUN(&t, test_slow_poles);
    TH_RUN(&t, test_margins_coarse_grid);
    TH_RUN(&t, test_step_halving);
    TH_RUN(&t, test_first_order);
    TH_RUN(&t, test_second_order);
    TH_RUN(&t, test_integrator_and_nmp);
    TH_RUN(&t, test_third_order_and_margins);
    TH_RUN(&t, test_multisine);
    return th_done(&t);
}
