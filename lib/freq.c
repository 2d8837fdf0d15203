/* freq.c - frequency response by simulation: Eq. 9 estimator, periodic
 * steady state, step halving, parallel sweep, multisine, step response
 * (see freq.h). */
#include "freq.h"
#include "pool.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void fr_opts_default(fr_opts *o)
{
    o->periods = 10;
    o->steps_min = 64;
    o->steps_max = 1L << 20;
    o->steady_tol = 1e-4;
    o->transient_min_periods = 1;
    o->transient_max_periods = 20;
    o->transient_max_s = 300.0;
    o->halving_db = 0.05;
    o->halving_deg = 0.5;
}

void fr_ms_opts_default(fr_ms_opts *o)
{
    o->amplitude = 0.3;
    o->resolution = 3;
    o->periods = 1;
    o->steps_min = 16;
    o->steady_tol = 1e-3;
    o->transient_max_periods = 4;
}

/* --- the linear test plant ------------------------------------------------ */

typedef struct tf_run {
    tf_sim sim;
    long steps;
} tf_run;

static int tfp_start(const void *plant, double dt, fr_input_fn u,
                     const void *uctx, void **run, double *y0, bf_err *e)
{
    (void)e;
    tf_run *r = bf_calloc(1, sizeof *r);
    tf_sim_init(&r->sim, (const tf_model *)plant, dt, u, uctx);
    *y0 = tf_sim_output(&r->sim);
    *run = r;
    return 0;
}

static int tfp_advance(void *run, size_t n, double *y, bf_err *e)
{
    (void)e;
    tf_run *r = run;
    for (size_t k = 0; k < n; k++) {
        tf_sim_step(&r->sim);
        y[k] = tf_sim_output(&r->sim);
    }
    r->steps += (long)n;
    return 0;
}

static long tfp_cost(const void *run)
{
    return 4 * ((const tf_run *)run)->steps;
}

static void tfp_stop(void *run) { free(run); }

static const fr_plant_ops tf_ops = { tfp_start, tfp_advance, tfp_cost,
                                     tfp_stop };

void fr_plant_tf(fr_plant *p, const tf_model *m)
{
    p->ops = &tf_ops;
    p->ctx = m;
    double rb = tf_pole_bound(m);
    /* |lambda dt| <= 0.5 for every pole: RK4's relative error per unit
     * time is then ~(lambda dt)^4 / 120 < 1e-3; halving refines. */
    p->dt_max = rb > 0 ? 0.5 / rb : 1.0;
}

/* --- one sine measurement (Eq. 9) ---------------------------------------- */

typedef struct sine_in {
    double A, w;
} sine_in;

static double sine_u(const void *ctx, double t)
{
    const sine_in *s = ctx;
    return s->A * sin(s->w * t);
}

/* Trapezoid integrals of one period: ys[h] = int y sin(h w t), yc[h] =
 * int y cos(h w t), h = 0..3 (yc[0] = int y). */
typedef struct period_rec {
    double ys[4], yc[4];
    double acmax;        /* max |y - period mean| */
} period_rec;

/* cos and sin of 2 pi k / N, k = 0..N-1: one period sampled N times
 * (the Eq. 9 kernels).  *cs and *sn are malloc'd; the caller frees them. */
static void unit_circle(long N, double **cs, double **sn)
{
    *cs = bf_malloc((size_t)N * sizeof **cs);
    *sn = bf_malloc((size_t)N * sizeof **sn);
    for (long k = 0; k < N; k++) {
        double ph = 2 * BF_PI * (double)k / (double)N;
        (*cs)[k] = cos(ph);
        (*sn)[k] = sin(ph);
    }
}

/* A run whose output stopped being finite after sim_s simulated seconds:
 * what fr_sine reports (diverged = 1, no estimate). */
static void sine_diverged(fr_point *out, double omega, double A, long N,
                          double dt, double sim_s, long cost)
{
    out->omega = omega;
    out->amplitude = A;
    out->diverged = 1;
    out->steps_per_period = N;
    out->dt = dt;
    out->sim_seconds = sim_s;
    out->cost = cost;
}

static void integrate_period(const double *y, double y_first, long N,
                             const double *cs, const double *sn, double dt,
                             period_rec *r)
{
    /* samples: y_first at k = 0, y[k-1] at k = 1..N; the phase at k is
     * 2 pi k / N (the period starts at a multiple of T) */
    double ys[4] = { 0 }, yc[4] = { 0 };
    double lo = y_first, hi = y_first, sum = 0;
    long idx[4] = { 0, 0, 0, 0 }; /* h k mod N */
    for (long k = 0; k <= N; k++) {
        double v = k == 0 ? y_first : y[k - 1];
        double v_w = (k == 0 || k == N) ? 0.5 * v : v;
        for (int h = 0; h < 4; h++) {
            yc[h] += v_w * cs[idx[h]];
            ys[h] += v_w * sn[idx[h]];
            idx[h] += h;
            if (idx[h] >= N)
                idx[h] -= N;
        }
        if (v < lo)
            lo = v;
        if (v > hi)
            hi = v;
        sum += v_w;
    }
    double mean = sum / (double)N;
    for (int h = 0; h < 4; h++) {
        r->ys[h] = ys[h] * dt;
        r->yc[h] = yc[h] * dt;
    }
    r->acmax = fmax(hi - mean, mean - lo);
}

/* Periodic steady state of the window of periods s..s+n-1 (s >= 1),
 * judged on what corrupts Eq. 9:
 *  - a decaying component near w changes the per-period fundamental c_p:
 *    with D1, D2 the summed changes |c_p - c_{p-1}| over the first and
 *    second half of the window, decaying by r = D2 / D1 per half window,
 *    what is left in the window is at most D1 + D2 / (1 - r);
 *  - slow (non-periodic) content f(t) leaks into an integral over whole
 *    periods as int f sin(wt) = -(f(b) - f(a)) / w + ..., int f cos(wt) =
 *    (f'(b) - f'(a)) / w^2 + ...; f is tracked by the period means m_p.
 * Both must be below tol relative to the fundamental. */
static int window_steady(const period_rec *rec, long s, long n, double w,
                         double T, double tol)
{
    long e = s + n - 1, h = n / 2;
    double complex cbar = 0;
    double acmax = 0;
    for (long q = s; q <= e; q++) {
        cbar += rec[q].ys[1] + I * rec[q].yc[1];
        acmax = fmax(acmax, rec[q].acmax);
    }
    /* window units: integrals over n periods; floor = rounding level */
    double scale = cabs(cbar) + 1e-9 * acmax * T * (double)n;
    double D1 = 0, D2 = 0;
    for (long q = s; q <= e; q++) {
        double complex c = rec[q].ys[1] + I * rec[q].yc[1];
        double complex cp = rec[q - 1].ys[1] + I * rec[q - 1].yc[1];
        double d = cabs(c - cp);
        if (q < s + h)
            D1 += d;
        else if (q > e - h)
            D2 += d;
    }
    /* per-period changes, in window units (x n) */
    double rem;
    if ((D1 + D2) * (double)n <= 1e-3 * tol * scale)
        rem = 0;
    else if (D2 < D1)
        rem = (D1 + D2 / (1 - D2 / D1)) * (double)n;
    else
        return 0;
    if (rem > tol * scale)
        return 0;
    if (n >= 2) {
        double m_s = rec[s].yc[0] / T, m_s1 = rec[s + 1].yc[0] / T;
        double m_e = rec[e].yc[0] / T, m_e1 = rec[e - 1].yc[0] / T;
        double fa = m_s - 0.5 * (m_s1 - m_s), fb = m_e + 0.5 * (m_e - m_e1);
        double dfa = (m_s1 - m_s) / T, dfb = (m_e - m_e1) / T;
        double leak = fabs(fb - fa) / w + fabs(dfb - dfa) / (w * w);
        if (leak > tol * scale)
            return 0;
    }
    return 1;
}

int fr_sine(const fr_plant *p, double omega, double A, long N,
            const fr_opts *o, fr_point *out, bf_err *e)
{
    int rc = 0;
    double *cs = NULL, *sn = NULL, *buf = NULL;
    period_rec *rec = NULL;
    size_t cap = 0;
    void *run = NULL;
    memset(out, 0, sizeof *out);
    if (!(omega > 0) || !isfinite(omega) || N < 4 || !(A != 0) ||
        !isfinite(A))
        return bf_fail(e, BF_EX_SOFTWARE, "fr_sine: bad arguments (w %g, "
                       "A %g, N %ld)", omega, A, N);
    double T = 2 * BF_PI / omega, dt = T / (double)N;
    sine_in in = { A, omega };
    unit_circle(N, &cs, &sn);
    buf = bf_malloc((size_t)N * sizeof *buf);
    double y_first;
    if ((rc = p->ops->start(p->ctx, dt, sine_u, &in, &run, &y_first, e)))
        goto done;
    long limit = o->transient_max_periods;
    if (ceil(o->transient_max_s / T) > (double)limit)
        limit = (long)ceil(o->transient_max_s / T);
    long s = -1, n = o->periods;
    int steady = 0;
    for (long per = 0;; per++) {
        if ((size_t)per >= cap) {
            cap = cap ? 2 * cap : 32;
            rec = bf_realloc(rec, cap * sizeof *rec);
        }
        if ((rc = p->ops->advance(run, (size_t)N, buf, e)))
            goto done;
        for (long k = 0; k < N; k++)
            if (!isfinite(buf[k])) {
                sine_diverged(out, omega, A, N, dt,
                              (double)(per * N + k + 1) * dt,
                              p->ops->cost(run));
                goto done;
            }
        integrate_period(buf, y_first, N, cs, sn, dt, &rec[per]);
        y_first = buf[N - 1];
        int finite = isfinite(rec[per].acmax);
        for (int h = 0; h < 4; h++)
            finite &= isfinite(rec[per].ys[h]) && isfinite(rec[per].yc[h]);
        if (!finite || (per > 0 && !isfinite(cabs(rec[per].ys[1] +
                                                  I * rec[per].yc[1]) *
                                             (double)o->periods * 4))) {
            sine_diverged(out, omega, A, N, dt, (double)((per + 1) * N) * dt,
                          p->ops->cost(run));
            goto done;
        }
        long s_try = per - n + 1; /* window = the last n periods */
        if (s_try < o->transient_min_periods || s_try < 1)
            continue;
        if (window_steady(rec, s_try, n, omega, T, o->steady_tol)) {
            s = s_try;
            steady = 1;
            break;
        }
        if (s_try >= limit) {
            s = s_try; /* give up: measure the last n periods anyway */
            steady = 0;
            break;
        }
    }
    double ys[4] = { 0 }, yc[4] = { 0 };
    for (long q = s; q < s + o->periods; q++)
        for (int h = 0; h < 4; h++) {
            ys[h] += rec[q].ys[h];
            yc[h] += rec[q].yc[h];
        }
    double L = (double)o->periods * T;
    out->omega = omega;
    out->amplitude = A;
    out->H = 2.0 * (ys[1] + I * yc[1]) / (A * L);       /* Eq. 9 */
    out->gain_db = 20.0 * log10(cabs(out->H));
    out->phase = atan2(yc[1], ys[1]);
    double f1 = hypot(ys[1], yc[1]);
    out->harm2 = f1 > 0 ? hypot(ys[2], yc[2]) / f1 : NAN;
    out->harm3 = f1 > 0 ? hypot(ys[3], yc[3]) / f1 : NAN;
    out->mean = yc[0] / L;
    out->steady = steady;
    out->transient_periods = s;
    out->steps_per_period = N;
    out->dt = dt;
    out->sim_seconds = (double)(s + o->periods) * T;
    out->cost = p->ops->cost(run);
done:
    if (run)
        p->ops->stop(run);
    free(cs);
    free(sn);
    free(buf);
    free(rec);
    return rc;
}

/* --- one frequency, several amplitudes, step selection --------------------- */

static void halving_change(const fr_point *a, const fr_point *b, double *db,
                           double *deg)
{
    *db = fabs(a->gain_db - b->gain_db);
    *deg = fabs(remainder(a->phase - b->phase, 2 * BF_PI)) / BF_DEG;
    /* a response that is zero to rounding has no meaningful dB */
    if (cabs(a->H - b->H) <= 1e-12 * fmax(1.0, cabs(a->H)))
        *db = *deg = 0;
}

static int diverged(const fr_point *pt, bf_err *e)
{
    return bf_fail(e, BF_EX_DATAERR, "the plant's output became non-finite "
                   "after %.4g s at w = %g rad/s, A = %g (step %.3g s): the "
                   "simulation diverged; is the plant stable around its "
                   "operating point?", pt->sim_seconds, pt->omega,
                   pt->amplitude, pt->dt);
}

int fr_frequency(const fr_plant *p, double omega, const double *amps,
                 size_t n_amp, const fr_opts *o, fr_freq *out, bf_err *e)
{
    int rc = 0;
    double t0 = bf_now();
    memset(out, 0, sizeof *out);
    out->omega = omega;
    out->n_amp = n_amp;
    out->pt = bf_calloc(n_amp ? n_amp : 1, sizeof *out->pt);
    size_t imax = 0;
    for (size_t i = 1; i < n_amp; i++)
        if (fabs(amps[i]) > fabs(amps[imax]))
            imax = i;
    double T = 2 * BF_PI / omega;
    long N = o->steps_min;
    if (p->dt_max > 0 && ceil(T / p->dt_max) > (double)o->steps_max) {
        rc = bf_fail(e, BF_EX_USAGE, "at %g rad/s one period (%g s) at the "
                     "plant's coarsest step %g s needs %.3g steps, more than "
                     "steps_max = %ld", omega, T, p->dt_max,
                     ceil(T / p->dt_max), o->steps_max);
        goto done;
    }
    if (p->dt_max > 0 && ceil(T / p->dt_max) > (double)N)
        N = (long)ceil(T / p->dt_max);
    fr_point coarse, fine;
    int n_div = 0;
    for (;;) {
        if ((rc = fr_sine(p, omega, amps[imax], N, o, &coarse, e)))
            goto done;
        out->sim_seconds += coarse.sim_seconds;
        out->cost += coarse.cost;
        if (!coarse.diverged)
            break;
        /* RK4 unstable at this step: halve, at most 8 times (a plant that
         * still diverges is unstable itself) */
        if (2 * N > o->steps_max || ++n_div > 8) {
            rc = diverged(&coarse, e);
            goto done;
        }
        N *= 2;
    }
    for (;;) {
        if ((rc = fr_sine(p, omega, amps[imax], 2 * N, o, &fine, e)))
            goto done;
        out->sim_seconds += fine.sim_seconds;
        out->cost += fine.cost;
        if (fine.diverged) {
            rc = diverged(&fine, e);
            goto done;
        }
        halving_change(&coarse, &fine, &out->halving_db, &out->halving_deg);
        if (out->halving_db < o->halving_db &&
            out->halving_deg < o->halving_deg) {
            out->dt_ok = 1;
            break;
        }
        if (4 * N > o->steps_max) {
            out->dt_ok = 0; /* report the finest */
            coarse = fine;
            N *= 2;
            break;
        }
        coarse = fine;
        N *= 2;
    }
    out->steps_per_period = N;
    out->dt = T / (double)N;
    out->pt[imax] = coarse;
    for (size_t i = 0; i < n_amp; i++) {
        if (i == imax)
            continue;
        if ((rc = fr_sine(p, omega, amps[i], N, o, &out->pt[i], e)))
            goto done;
        if (out->pt[i].diverged) {
            rc = diverged(&out->pt[i], e);
            goto done;
        }
        out->sim_seconds += out->pt[i].sim_seconds;
        out->cost += out->pt[i].cost;
    }
done:
    out->wall_seconds = bf_now() - t0;
    return rc;
}

void fr_freq_free(fr_freq *f)
{
    if (f) {
        free(f->pt);
        f->pt = NULL;
    }
}

/* --- grids ---------------------------------------------------------------- */

int fr_check_grid(const double *omega, size_t n, const char *what,
                  bf_err *e)
{
    if (n == 0)
        return bf_fail(e, BF_EX_USAGE, "%s: the frequency grid is empty; "
                       "give at least one frequency (rad/s)", what);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(omega[i]) || !(omega[i] > 0))
            return bf_fail(e, BF_EX_USAGE, "%s: frequency %zu is %g; every "
                           "frequency must be a positive number (rad/s)",
                           what, i + 1, omega[i]);
        if (i > 0 && !(omega[i] > omega[i - 1]))
            return bf_fail(e, BF_EX_USAGE, "%s: the grid is not sorted: "
                           "frequency %zu (%g) does not exceed frequency %zu "
                           "(%g); list frequencies in increasing order",
                           what, i + 1, omega[i], i, omega[i - 1]);
    }
    return 0;
}

int fr_log_grid(double w_min, double w_max, double per_decade,
                double **omega, size_t *n, bf_err *e)
{
    if (!(w_min > 0) || !(w_max >= w_min) || !isfinite(w_max) ||
        !(per_decade > 0) || !isfinite(per_decade))
        return bf_fail(e, BF_EX_USAGE, "frequency grid from %g to %g rad/s "
                       "at %g per decade: need 0 < min <= max and "
                       "per_decade > 0", w_min, w_max, per_decade);
    double span = log10(w_max / w_min) * per_decade;
    size_t m = (size_t)floor(span + 1e-9) + 1;
    if (m > 100000)
        return bf_fail(e, BF_EX_USAGE, "frequency grid of %zu points is too "
                       "large", m);
    double *w = bf_malloc(m * sizeof *w);
    for (size_t i = 0; i < m; i++)
        w[i] = w_min * pow(10.0, (double)i / per_decade);
    if (fabs(span - (double)(m - 1)) < 1e-9)
        w[m - 1] = w_max; /* exact end point */
    *omega = w;
    *n = m;
    return 0;
}

void fr_unwrap(double *phase, size_t n, size_t stride)
{
    for (size_t i = 1; i < n; i++) {
        double prev = phase[(i - 1) * stride];
        double d = phase[i * stride] - prev;
        phase[i * stride] = prev + remainder(d, 2 * BF_PI);
    }
}

/* --- sweep ------------------------------------------------------------------ */

typedef struct sweep_job {
    const fr_plant *p;
    const fr_opts *o;
    fr_sweep *s;
    fr_progress_fn progress;
    void *pctx;
} sweep_job;

/* Job i of the pool: frequency i of the sweep. */
static int sweep_one(void *ctx, size_t i, pool *pl, bf_err *e)
{
    const sweep_job *j = ctx;
    return fr_frequency(j->p, j->s->omega[i], j->s->amps, j->s->n_amp,
                        j->o, &j->s->f[i], e);
}

static void sweep_progress(void *ctx, size_t done, size_t total)
{
    const sweep_job *j = ctx;
    j->progress(j->pctx, done, total);
}

int fr_sweep_run(const fr_plant *p, const double *omega, size_t n_w,
                 const double *amps, size_t n_amp, const fr_opts *o,
                 int threads, fr_progress_fn progress, void *pctx,
                 fr_sweep *out, bf_err *e)
{
    int rc;
    memset(out, 0, sizeof *out);
    if ((rc = fr_check_grid(omega, n_w, "frequency grid", e)))
        return rc;
    if (n_amp == 0)
        return bf_fail(e, BF_EX_USAGE, "no amplitudes to measure");
    for (size_t i = 0; i < n_amp; i++)
        if (!isfinite(amps[i]) || amps[i] == 0)
            return bf_fail(e, BF_EX_USAGE, "amplitude %zu is %g; amplitudes "
                           "must be non-zero (rad)", i + 1, amps[i]);
    double t0 = bf_now();
    out->n_w = n_w;
    out->n_amp = n_amp;
    out->omega = bf_malloc(n_w * sizeof *out->omega);
    memcpy(out->omega, omega, n_w * sizeof *omega);
    out->amps = bf_malloc(n_amp * sizeof *out->amps);
    memcpy(out->amps, amps, n_amp * sizeof *amps);
    out->f = bf_calloc(n_w, sizeof *out->f);
    sweep_job j = {.p = p, .o = o, .s = out, .progress = progress,
                   .pctx = pctx};
    pool_batch pb = {.n = n_w, .threads = threads, .job = sweep_one,
                     .ctx = &j, .progress = progress ? sweep_progress : NULL,
                     .progress_ctx = &j};
    if ((rc = pool_run(&pb, &out->threads, e)))
        return rc;
    out->phase_unwrapped = bf_malloc(n_amp * n_w * sizeof(double));
    for (size_t a = 0; a < n_amp; a++) {
        double *row = out->phase_unwrapped + a * n_w;
        for (size_t i = 0; i < n_w; i++)
            row[i] = out->f[i].pt[a].phase;
        fr_unwrap(row, n_w, 1);
    }
    for (size_t i = 0; i < n_w; i++) {
        out->sim_seconds += out->f[i].sim_seconds;
        out->cost += out->f[i].cost;
    }
    out->wall_seconds = bf_now() - t0;
    return 0;
}

void fr_sweep_free(fr_sweep *s)
{
    if (!s)
        return;
    if (s->f)
        for (size_t i = 0; i < s->n_w; i++)
            fr_freq_free(&s->f[i]);
    free(s->f);
    free(s->omega);
    free(s->amps);
    free(s->phase_unwrapped);
    memset(s, 0, sizeof *s);
}

void fr_sweep_linearity(const fr_sweep *s, size_t i, fr_linearity *out)
{
    double glo = INFINITY, ghi = -INFINITY, plo = INFINITY, phi = -INFINITY;
    out->harm2_max = out->harm3_max = 0;
    for (size_t a = 0; a < s->n_amp; a++) {
        const fr_point *pt = &s->f[i].pt[a];
        double ph = s->phase_unwrapped[a * s->n_w + i];
        glo = fmin(glo, pt->gain_db);
        ghi = fmax(ghi, pt->gain_db);
        plo = fmin(plo, ph);
        phi = fmax(phi, ph);
        if (pt->harm2 > out->harm2_max)
            out->harm2_max = pt->harm2;
        if (pt->harm3 > out->harm3_max)
            out->harm3_max = pt->harm3;
    }
    out->gain_spread_db = ghi - glo;
    /* amplitude rows are unwrapped independently: compare modulo 2 pi */
    out->phase_spread = phi - plo;
    if (s->n_amp > 1) {
        double ref = s->phase_unwrapped[i], mx = 0, mn = 0;
        for (size_t a = 1; a < s->n_amp; a++) {
            double d = remainder(s->phase_unwrapped[a * s->n_w + i] - ref,
                                 2 * BF_PI);
            mx = fmax(mx, d);
            mn = fmin(mn, d);
        }
        out->phase_spread = mx - mn;
    }
}

int fr_sweep_interp(const fr_sweep *s, size_t a, double w, double *gain_db,
                    double *phase)
{
    size_t n = s->n_w;
    const double *om = s->omega;
    if (n == 0 || w < om[0] || w > om[n - 1])
        return 0;
    size_t i = 0;
    while (i + 1 < n && om[i + 1] < w)
        i++;
    if (i + 1 >= n) {
        *gain_db = s->f[n - 1].pt[a].gain_db;
        *phase = s->phase_unwrapped[a * n + n - 1];
        return 1;
    }
    double x = (log(w) - log(om[i])) / (log(om[i + 1]) - log(om[i]));
    *gain_db = (1 - x) * s->f[i].pt[a].gain_db + x * s->f[i + 1].pt[a].gain_db;
    *phase = (1 - x) * s->phase_unwrapped[a * n + i] +
             x * s->phase_unwrapped[a * n + i + 1];
    return 1;
}

/* --- multisine ---------------------------------------------------------------- */

/* The multisine input: tabulated at every half step (the RK4 stage
 * times) over one base period with its derivative, and evaluated by cubic
 * Hermite interpolation (exact at the nodes, C1; between them, where
 * dyn's central-difference rates look, the error is ~(dt/2)^4 |u^(4)| /
 * 384). */
typedef struct ms_in {
    long n2;             /* table length: 2 M */
    double hh;           /* dt / 2 */
    double a;            /* tone amplitude */
    const double *u, *du;/* unit-amplitude sum and its time derivative */
} ms_in;

static double ms_u(const void *ctx, double t)
{
    const ms_in *m = ctx;
    double x = t / m->hh, fl = floor(x), f = x - fl;
    long i0 = (long)fmod(fl, (double)m->n2);
    if (i0 < 0)
        i0 += m->n2;
    long i1 = i0 + 1 == m->n2 ? 0 : i0 + 1;
    double f2 = f * f, f3 = f2 * f;
    return m->a * ((2 * f3 - 3 * f2 + 1) * m->u[i0] +
                   (f3 - 2 * f2 + f) * m->hh * m->du[i0] +
                   (-2 * f3 + 3 * f2) * m->u[i1] +
                   (f3 - f2) * m->hh * m->du[i1]);
}

/* Peak of sum_i sin(2 pi k_i m / M + phi_i) over m = 0..M-1 (tables
 * cs, sn of size M; scratch cp, sp, idx of size n); u[] receives the
 * samples when not NULL. */
static double ms_peak(const long *k, size_t n, const double *phi, long M,
                      const double *cs, const double *sn, double *cp,
                      double *sp, long *idx, double *u)
{
    double peak = 0;
    for (size_t i = 0; i < n; i++) {
        idx[i] = 0;
        cp[i] = cos(phi[i]);
        sp[i] = sin(phi[i]);
    }
    for (long m = 0; m < M; m++) {
        double v = 0;
        for (size_t i = 0; i < n; i++) {
            /* sin(a + phi) = sin a cos phi + cos a sin phi */
            v += sn[idx[i]] * cp[i] + cs[idx[i]] * sp[i];
            idx[i] += k[i];
            if (idx[i] >= M)
                idx[i] -= M;
        }
        if (u)
            u[m] = v;
        if (fabs(v) > peak)
            peak = fabs(v);
    }
    return peak;
}

/* Low-crest-factor phases for equal-amplitude tones at harmonics k_i.
 * Candidates: Schroeder's rule generalised to any harmonic set (the chirp
 * that dwells T0/n at each tone in turn: phi_i = (2 pi / n) sum_{j<i}
 * (k_j - k_i), Schroeder's -pi i (i - 1) / n for k_i = i) and equal phases
 * (better for sparse, log-spaced tones); the better one is then improved
 * by clipping iterations (clip at 80 % of the peak, keep the phases of
 * the clipped signal's tones), keeping the best set seen.  Sparse tones
 * spread over decades keep a crest factor of 2.5-4 whatever the phases:
 * the value reached is reported. */
static void ms_phases(const long *k, size_t n, double *phi)
{
    long Mc = 4 * k[n - 1];
    if (Mc < 64)
        Mc = 64;
    double *cs, *sn;
    unit_circle(Mc, &cs, &sn);
    double *u = bf_malloc((size_t)Mc * sizeof *u);
    double *best = bf_malloc(n * sizeof *best);
    double *cp = bf_malloc(n * sizeof *cp), *sp = bf_malloc(n * sizeof *sp);
    long *idx = bf_malloc(n * sizeof *idx);
    for (size_t i = 0; i < n; i++) {
        double s = 0;
        for (size_t j = 0; j < i; j++)
            s += (double)(k[j] - k[i]);
        phi[i] = remainder(2 * BF_PI * s / (double)n, 2 * BF_PI);
        best[i] = 0;
    }
    double best_peak = ms_peak(k, n, best, Mc, cs, sn, cp, sp, idx, NULL);
    for (int it = 0; it < 12; it++) {
        double peak = ms_peak(k, n, phi, Mc, cs, sn, cp, sp, idx, u);
        if (peak < best_peak) {
            best_peak = peak;
            memcpy(best, phi, n * sizeof *phi);
        } else if (it == 0) {
            memcpy(phi, best, n * sizeof *phi); /* start from the better */
            peak = ms_peak(k, n, phi, Mc, cs, sn, cp, sp, idx, u);
        }
        double lim = 0.8 * peak;
        for (long m = 0; m < Mc; m++)
            u[m] = fmax(-lim, fmin(lim, u[m]));
        /* sum_m u_m e^{-j a_m} = (Mc / 2j) e^{j phi} for u = sin(a + phi) */
        for (size_t i = 0; i < n; i++) {
            double re = 0, im = 0;
            long q = 0;
            for (long m = 0; m < Mc; m++) {
                re += u[m] * cs[q];
                im -= u[m] * sn[q];
                q += k[i];
                if (q >= Mc)
                    q -= Mc;
            }
            phi[i] = atan2(im, re) + BF_PI / 2;
        }
    }
    memcpy(phi, best, n * sizeof *phi);
    free(cs);
    free(sn);
    free(u);
    free(best);
    free(cp);
    free(sp);
    free(idx);
}

int fr_multisine_run(const fr_plant *p, const double *omega, size_t n_w,
                     const fr_ms_opts *o, fr_multisine *out, bf_err *e)
{
    int rc = 0;
    double *cs = NULL, *sn = NULL, *buf = NULL;
    double complex *rec = NULL, *acc = NULL;
    long *idx = NULL;
    double *ut = NULL, *dut = NULL;
    void *run = NULL;
    double t0 = bf_now();
    memset(out, 0, sizeof *out);
    if ((rc = fr_check_grid(omega, n_w, "multisine grid", e)))
        return rc;
    if (!(o->amplitude != 0) || !isfinite(o->amplitude))
        return bf_fail(e, BF_EX_USAGE, "multisine amplitude is %g; it must "
                       "be non-zero (rad)", o->amplitude);
    int res = o->resolution > 0 ? o->resolution : 1;
    double w0 = omega[0] / res, T0 = 2 * BF_PI / w0;
    /* harmonics nearest the grid, duplicates dropped */
    out->harmonic = bf_malloc(n_w * sizeof *out->harmonic);
    size_t n = 0;
    for (size_t i = 0; i < n_w; i++) {
        long k = lround(omega[i] / w0);
        if (k < 1)
            k = 1;
        if (n == 0 || k > out->harmonic[n - 1])
            out->harmonic[n++] = k;
    }
    out->n = n;
    out->omega = bf_malloc(n * sizeof(double));
    out->phi = bf_malloc(n * sizeof(double));
    out->H = bf_malloc(n * sizeof *out->H);
    out->gain_db = bf_malloc(n * sizeof(double));
    out->phase = bf_malloc(n * sizeof(double));
    for (size_t i = 0; i < n; i++)
        out->omega[i] = (double)out->harmonic[i] * w0;
    ms_phases(out->harmonic, n, out->phi);
    long kmax = out->harmonic[n - 1];
    double Md = fmax((double)o->steps_min * (double)kmax,
                     p->dt_max > 0 ? ceil(T0 / p->dt_max) : 0);
    if (bf_work_limit(e, BF_EX_USAGE, 80 * Md, BF_WORK_MAX_BYTES, "bytes",
                      "a narrower grid, or a lower resolution or steps_min",
                      "multisine: %.3g steps per base period of %g s", Md,
                      T0)) {
        rc = e->code; /* out's arrays are freed by fr_multisine_free */
        goto done;
    }
    long M = (long)Md;
    double dt = T0 / (double)M;
    out->dt = dt;
    unit_circle(M, &cs, &sn);
    /* the unit-amplitude input and its rate at every half step; its peak */
    idx = bf_calloc(n, sizeof *idx);
    long M2 = 2 * M;
    ut = bf_malloc((size_t)M2 * sizeof *ut);
    dut = bf_calloc((size_t)M2, sizeof *dut);
    {
        double *c2, *s2;
        unit_circle(M2, &c2, &s2);
        double *cp = bf_malloc(n * sizeof *cp), *sp = bf_malloc(n * sizeof *sp);
        ms_peak(out->harmonic, n, out->phi, M2, c2, s2, cp, sp, idx, ut);
        /* d/dt sin(a + phi) = w (cos a cos phi - sin a sin phi) */
        for (size_t i = 0; i < n; i++) {
            long q = 0;
            for (long m = 0; m < M2; m++) {
                dut[m] += out->omega[i] * (c2[q] * cp[i] - s2[q] * sp[i]);
                q += out->harmonic[i];
                if (q >= M2)
                    q -= M2;
            }
        }
        free(c2);
        free(s2);
        free(cp);
        free(sp);
    }
    double peak = 0;
    for (long m = 0; m < M2; m++)
        peak = fmax(peak, fabs(ut[m]));
    out->crest = peak / sqrt((double)n / 2.0);
    out->a = o->amplitude / peak;
    ms_in in = { M2, 0.5 * dt, out->a, ut, dut };
    double y_first;
    if ((rc = p->ops->start(p->ctx, dt, ms_u, &in, &run, &y_first, e)))
        goto done;
    buf = bf_malloc((size_t)M * sizeof *buf);
    size_t cap = 8;
    rec = bf_malloc(cap * n * sizeof *rec);
    long s = -1;
    int steady = 0;
    for (long per = 0;; per++) {
        if ((size_t)per >= cap) {
            cap *= 2;
            rec = bf_realloc(rec, cap * n * sizeof *rec);
        }
        if ((rc = p->ops->advance(run, (size_t)M, buf, e)))
            goto done;
        double complex *c = rec + (size_t)per * n;
        for (size_t i = 0; i < n; i++) {
            c[i] = 0;
            idx[i] = 0;
        }
        for (long k = 0; k <= M; k++) {
            double v = k == 0 ? y_first : buf[k - 1];
            if (!isfinite(v)) {
                rc = bf_fail(e, BF_EX_DATAERR, "the plant's output became %g "
                             "during the multisine run: the simulation "
                             "diverged", v);
                goto done;
            }
            double wv = (k == 0 || k == M) ? 0.5 * v : v;
            for (size_t i = 0; i < n; i++) {
                c[i] += wv * (sn[idx[i]] + I * cs[idx[i]]); /* ys + j yc */
                idx[i] += out->harmonic[i];
                if (idx[i] >= M)
                    idx[i] -= M;
            }
        }
        y_first = buf[M - 1];
        if (s < 0 && per >= 1) {
            double cmax = 0, worst = 0;
            double complex *c_prev = c - n;
            for (size_t i = 0; i < n; i++)
                cmax = fmax(cmax, cabs(c[i]));
            for (size_t i = 0; i < n; i++) {
                double d = cabs(c[i] - c_prev[i]) /
                           (cabs(c[i]) + 1e-6 * cmax + 1e-300);
                worst = fmax(worst, d);
            }
            if (worst <= o->steady_tol) {
                s = per;
                steady = 1;
            }
        }
        if (s < 0 && per + 1 >= o->transient_max_periods) {
            s = per + 1;
            steady = 0;
        }
        if (s >= 0 && per >= s + o->periods - 1)
            break;
    }
    acc = bf_calloc(n, sizeof *acc);
    for (long q = s; q < s + o->periods; q++)
        for (size_t i = 0; i < n; i++)
            acc[i] += rec[(size_t)q * n + i];
    double L = (double)o->periods * T0;
    for (size_t i = 0; i < n; i++) {
        /* Eq. 9 at w_i, referred to the component's own phase phi_i */
        double complex Yc = 2.0 * dt * acc[i] / (out->a * L);
        out->H[i] = Yc * cexp(-I * out->phi[i]);
        out->gain_db[i] = 20 * log10(cabs(out->H[i]));
        out->phase[i] = carg(out->H[i]);
    }
    fr_unwrap(out->phase, n, 1);
    out->steady = steady;
    out->transient_periods = s;
    out->sim_seconds = (double)(s + o->periods) * T0;
    out->cost = p->ops->cost(run);
done:
    if (run)
        p->ops->stop(run);
    free(cs);
    free(sn);
    free(buf);
    free(rec);
    free(acc);
    free(idx);
    free(ut);
    free(dut);
    out->wall_seconds = bf_now() - t0;
    return rc;
}

void fr_multisine_free(fr_multisine *m)
{
    if (!m)
        return;
    free(m->harmonic);
    free(m->omega);
    free(m->phi);
    free(m->H);
    free(m->gain_db);
    free(m->phase);
    memset(m, 0, sizeof *m);
}

/* --- step response ------------------------------------------------------------ */

typedef struct step_in {
    double A, ramp;
} step_in;

static double step_u(const void *ctx, double t)
{
    const step_in *s = ctx;
    if (t < 0)
        return 0;
    if (s->ramp > 0 && t < s->ramp)
        return s->A * 0.5 * (1 - cos(BF_PI * t / s->ramp));
    return s->A;
}

int fr_step(const fr_plant *p, double A, double ramp, double duration,
            double dt, double **y, size_t *n_out, long *cost, bf_err *e)
{
    int rc;
    void *run = NULL;
    *y = NULL;
    *n_out = 0;
    if (!(dt > 0) || !(duration >= dt) || !isfinite(duration))
        return bf_fail(e, BF_EX_USAGE, "step response: need 0 < dt <= "
                       "duration (got dt %g, duration %g s)", dt, duration);
    if (bf_work_limit(e, BF_EX_USAGE, 8 * (duration / dt + 1),
                      BF_WORK_MAX_BYTES, "bytes", NULL, "step response: "
                      "duration %g s / dt %g s", duration, dt))
        return e->code;
    size_t n = (size_t)floor(duration / dt + 1e-9) + 1;
    double *v = bf_malloc(n * sizeof *v);
    step_in in = { A, ramp };
    if ((rc = p->ops->start(p->ctx, dt, step_u, &in, &run, &v[0], e)))
        goto done;
    if ((rc = p->ops->advance(run, n - 1, v + 1, e)))
        goto done;
    *cost = p->ops->cost(run);
    *y = v;
    *n_out = n;
    v = NULL;
done:
    if (run)
        p->ops->stop(run);
    free(v);
    return rc;
}
