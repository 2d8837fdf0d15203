/* margin.c - stability margins and step-response metrics (see margin.h). */
#include "margin.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The cubic (Lagrange) through up to four points around interval i of the
 * log-frequency grid x[], evaluated at xv. */
static double interp4(const double *x, const double *f, size_t n, size_t i,
                      double xv)
{
    size_t lo = i > 0 ? i - 1 : 0, hi = i + 2 < n ? i + 2 : n - 1;
    double r = 0;
    for (size_t a = lo; a <= hi; a++) {
        double l = 1;
        for (size_t b = lo; b <= hi; b++)
            if (b != a)
                l *= (xv - x[b]) / (x[a] - x[b]);
        r += l * f[a];
    }
    return r;
}

typedef struct loop {
    const double *x, *gdb, *ph;
    size_t n;
    double kp_db, kp_phase, delay;
} loop;

static double loop_db(const loop *L, size_t i, double xv)
{
    return interp4(L->x, L->gdb, L->n, i, xv) + L->kp_db;
}

static double loop_phase(const loop *L, size_t i, double xv)
{
    return interp4(L->x, L->ph, L->n, i, xv) + L->kp_phase -
           exp(xv) * L->delay;
}

/* Root of g(x) - level on [a, b] where the sign changes, by bisection on
 * the interpolant (which passes through the grid values). */
static double bisect(const loop *L, size_t i, int phase_fn, double level,
                     double a, double b)
{
    double fa = (phase_fn ? loop_phase(L, i, a) : loop_db(L, i, a)) - level;
    for (int it = 0; it < 200 && b - a > 1e-15 * fabs(b); it++) {
        double m = 0.5 * (a + b);
        double fm = (phase_fn ? loop_phase(L, i, m) : loop_db(L, i, m)) -
                    level;
        if ((fm <= 0) == (fa <= 0)) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    return 0.5 * (a + b);
}

static void push(mg_crossing **arr, size_t *n, size_t *cap, double w,
                 double m)
{
    if (*n == *cap) {
        *cap = *cap ? 2 * *cap : 8;
        *arr = bf_realloc(*arr, *cap * sizeof **arr);
    }
    (*arr)[*n].omega = w;
    (*arr)[*n].margin = m;
    (*n)++;
}

int mg_margins_compute(const double *omega, const double *gain_db,
                       const double *phase, size_t n, double kp,
                       double delay, mg_margins *out, bf_err *e)
{
    memset(out, 0, sizeof *out);
    out->gain_margin_db = INFINITY;
    out->w_phase_crossover = NAN;
    out->phase_margin = INFINITY;
    out->w_gain_crossover = NAN;
    if (n == 0)
        return bf_fail(e, BF_EX_USAGE, "margins: empty frequency grid");
    if (!(kp != 0) || !isfinite(kp))
        return bf_fail(e, BF_EX_USAGE, "margins: the proportional gain kp is "
                       "%g; it must be a non-zero number", kp);
    if (!(delay >= 0) || !isfinite(delay))
        return bf_fail(e, BF_EX_USAGE, "margins: the delay is %g s; it must "
                       "be >= 0", delay);
    for (size_t i = 0; i < n; i++)
        if (!(omega[i] > 0) || (i > 0 && !(omega[i] > omega[i - 1])) ||
            !isfinite(gain_db[i]) || !isfinite(phase[i]))
            return bf_fail(e, BF_EX_USAGE, "margins: point %zu (w = %g rad/s)"
                           " is not usable (grid must increase; gain and "
                           "phase finite)", i + 1, omega[i]);
    double *x = bf_malloc(n * sizeof *x);
    for (size_t i = 0; i < n; i++)
        x[i] = log(omega[i]);
    loop L = { x, gain_db, phase, n, 20 * log10(fabs(kp)),
               kp < 0 ? -BF_PI : 0.0, delay };
    size_t cap_g = 0, cap_p = 0;
    int above = 0, below = 0;
    for (size_t i = 0; i < n; i++) {
        double d = gain_db[i] + L.kp_db;
        if (d > 0)
            above = 1;
        else if (d < 0)
            below = 1;
    }
    for (size_t i = 0; i < n; i++) {
        /* a crossing exactly on a grid point, or inside (x_i, x_i+1) */
        double di = gain_db[i] + L.kp_db;
        if (di == 0) {
            double ph = phase[i] + L.kp_phase - omega[i] * delay;
            push(&out->gain, &out->n_gain, &cap_g, omega[i],
                 remainder(ph + BF_PI, 2 * BF_PI));
        }
        if (i + 1 < n) {
            double dj = gain_db[i + 1] + L.kp_db;
            if ((di < 0 && dj > 0) || (di > 0 && dj < 0)) {
                double xc = bisect(&L, i, 0, 0.0, x[i], x[i + 1]);
                double ph = loop_phase(&L, i, xc);
                push(&out->gain, &out->n_gain, &cap_g, exp(xc),
                     remainder(ph + BF_PI, 2 * BF_PI));
            }
        }
        /* phase crossovers: arg L = -pi + 2 pi m for every integer m
         * passed, including one met exactly on a grid point */
        double pi_ = phase[i] + L.kp_phase - omega[i] * delay;
        double ki = (pi_ + BF_PI) / (2 * BF_PI);
        if (ki == floor(ki))
            push(&out->phase, &out->n_phase, &cap_p, omega[i],
                 -(gain_db[i] + L.kp_db));
        if (i + 1 < n) {
            double pj = phase[i + 1] + L.kp_phase - omega[i + 1] * delay;
            double kj = (pj + BF_PI) / (2 * BF_PI);
            double lo = fmin(ki, kj), hi = fmax(ki, kj);
            /* integers m with lo < m < hi (ends handled on the points) */
            for (double m = floor(lo) + 1; m < hi; m += 1) {
                double level = -BF_PI + 2 * BF_PI * m;
                double xc = bisect(&L, i, 1, level, x[i], x[i + 1]);
                push(&out->phase, &out->n_phase, &cap_p, exp(xc),
                     -loop_db(&L, i, xc));
            }
        }
    }
    for (size_t k = 0; k < out->n_gain; k++)
        if (isinf(out->phase_margin) ||
            fabs(out->gain[k].margin) < fabs(out->phase_margin)) {
            out->phase_margin = out->gain[k].margin;
            out->w_gain_crossover = out->gain[k].omega;
        }
    if (out->n_gain == 0 && above && !below)
        out->phase_margin = NAN; /* |L| > 1 everywhere: undefined */
    for (size_t k = 0; k < out->n_phase; k++)
        if (isinf(out->gain_margin_db) ||
            fabs(out->phase[k].margin) < fabs(out->gain_margin_db)) {
            out->gain_margin_db = out->phase[k].margin;
            out->w_phase_crossover = out->phase[k].omega;
        }
    free(x);
    return 0;
}

void mg_free(mg_margins *m)
{
    if (!m)
        return;
    free(m->gain);
    free(m->phase);
    m->gain = m->phase = NULL;
    m->n_gain = m->n_phase = 0;
}

void mg_step_metrics(const double *t, const double *y, size_t n,
                     double band, double tail, mg_step_info *out)
{
    memset(out, 0, sizeof *out);
    out->rise_time = out->overshoot = out->undershoot = NAN;
    out->settling_time = out->peak_time = NAN;
    out->final = out->change = NAN;
    if (n < 2)
        return;
    out->initial = y[0];
    size_t k0 = (size_t)floor((1.0 - tail) * (double)(n - 1));
    if (k0 >= n - 1)
        k0 = n - 2;
    double s = 0;
    for (size_t k = k0; k < n; k++)
        s += y[k];
    out->final = s / (double)(n - k0);
    out->change = out->final - out->initial;
    double c = out->change, ac = fabs(c);
    double scale = 0;
    for (size_t k = 0; k < n; k++)
        scale = fmax(scale, fabs(y[k] - y[0]));
    if (!(ac > 1e-12 * fmax(scale, fabs(y[0]))) || ac == 0) {
        out->change = 0;
        return;
    }
    double sg = c > 0 ? 1 : -1;
    /* normalised response z: 0 at the start, 1 at the final value */
    double t10 = NAN, t90 = NAN, zmax = -INFINITY, zmin = INFINITY;
    double zp = 0;
    size_t kpk = 0;
    int risen = 0;
    for (size_t k = 0; k < n; k++) {
        double z = sg * (y[k] - y[0]) / ac;
        /* first crossings of 0.1 and 0.9, linearly interpolated */
        if (isnan(t10) && z >= 0.1)
            t10 = k ? t[k - 1] + (0.1 - zp) / (z - zp) * (t[k] - t[k - 1])
                    : t[0];
        if (isnan(t90) && z >= 0.9)
            t90 = k ? t[k - 1] + (0.9 - zp) / (z - zp) * (t[k] - t[k - 1])
                    : t[0];
        if (z >= 0.1)
            risen = 1;
        if (!risen && z < zmin)
            zmin = z;
        if (z > zmax) {
            zmax = z;
            kpk = k;
        }
        zp = z;
    }
    if (!isnan(t10) && !isnan(t90))
        out->rise_time = t90 - t10;
    out->overshoot = zmax > 1 ? zmax - 1 : 0;
    out->peak_time = t[kpk] - t[0];
    out->undershoot = zmin < 0 ? -zmin : 0;
    /* settling: last sample outside the band */
    out->settled = 1;
    for (size_t k = k0; k < n; k++)
        if (fabs(y[k] - out->final) > band * ac)
            out->settled = 0;
    size_t last = n;
    for (size_t k = n; k-- > 0;)
        if (fabs(y[k] - out->final) > band * ac) {
            last = k;
            break;
        }
    if (!out->settled)
        out->settling_time = NAN;
    else if (last == n)
        out->settling_time = 0;
    else
        out->settling_time = t[last + 1 < n ? last + 1 : last] - t[0];
}
