/* signals.c - control signals, Hermite curves, zero-phase Butterworth (see
 * signals.h; model.md 4 "recorded joint angles are interpolated C1-smoothly
 * and optionally low-pass filtered"). */
#include "signals.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------- */
/* Hermite curves                                                         */

struct sig_curve {
    size_t n, nch;
    double *t;  /* n */
    double *x;  /* nch x n */
    double *m;  /* nch x n knot slopes */
};

/* Weights of the derivative at node i of the Lagrange polynomial through
 * nodes lo..hi (inclusive, at most 5) of t: the slope there is
 * sum_j w[j - lo] * y[j], the same weights for every channel. */
static void lagrange_slope_weights(const double *t, size_t lo, size_t hi,
                                   size_t i, double w[5])
{
    /* l_i'(t_i) = sum_{m != i} 1 / (t_i - t_m);
     * l_j'(t_i) = prod_{m != i, j} (t_i - t_m) / prod_{m != j} (t_j - t_m). */
    assert(hi - lo < 5);
    for (size_t j = lo; j <= hi; j++) {
        double c;
        if (j == i) {
            c = 0;
            for (size_t m = lo; m <= hi; m++)
                if (m != i)
                    c += 1.0 / (t[i] - t[m]);
        } else {
            double num = 1, den = 1;
            for (size_t m = lo; m <= hi; m++) {
                if (m != j)
                    den *= t[j] - t[m];
                if (m != i && m != j)
                    num *= t[i] - t[m];
            }
            c = num / den;
        }
        w[j - lo] = c;
    }
}

int sig_curve_new(const double *t, size_t n, const double *x, size_t nch,
                  sig_curve **out, bf_err *e)
{
    *out = NULL;
    if (n < 1 || nch < 1)
        return bf_fail(e, BF_EX_DATAERR, "recorded signal: no samples");
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(t[i]))
            return bf_fail(e, BF_EX_DATAERR,
                           "recorded signal: time %zu is not finite", i);
        if (i > 0 && !(t[i] > t[i - 1]))
            return bf_fail(e, BF_EX_DATAERR,
                           "recorded signal: times not strictly increasing "
                           "at sample %zu (%.9g after %.9g s)",
                           i, t[i], t[i - 1]);
    }
    for (size_t k = 0; k < n * nch; k++)
        if (!isfinite(x[k]))
            return bf_fail(e, BF_EX_DATAERR,
                           "recorded signal: channel %zu sample %zu is not "
                           "finite", k / n, k % n);
    sig_curve *c = bf_calloc(1, sizeof *c);
    c->n = n;
    c->nch = nch;
    c->t = bf_malloc(n * sizeof *c->t);
    c->x = bf_malloc(n * nch * sizeof *c->x);
    c->m = bf_calloc(n * nch, sizeof *c->m);
    memcpy(c->t, t, n * sizeof *t);
    memcpy(c->x, x, n * nch * sizeof *x);
    size_t w = n < 5 ? n : 5; /* window of knots for the slope */
    for (size_t i = 0; i < n && n > 1; i++) {
        size_t lo = i >= w / 2 ? i - w / 2 : 0;
        if (lo + w > n)
            lo = n - w;
        double wt[5];
        lagrange_slope_weights(c->t, lo, lo + w - 1, i, wt);
        for (size_t ch = 0; ch < nch; ch++) {
            const double *y = c->x + ch * n;
            double d = 0;
            for (size_t j = lo; j < lo + w; j++)
                d += wt[j - lo] * y[j];
            c->m[ch * n + i] = d;
        }
    }
    *out = c;
    return 0;
}

void sig_curve_free(sig_curve *c)
{
    if (!c)
        return;
    free(c->t);
    free(c->x);
    free(c->m);
    free(c);
}

double sig_curve_t0(const sig_curve *c) { return c->t[0]; }
double sig_curve_t1(const sig_curve *c) { return c->t[c->n - 1]; }

/* Interval i with t[i] <= tt < t[i+1], for n >= 2 and t[0] <= tt <
 * t[n-1]: guessed from the mean interval and walked a few knots (exact at
 * once on an even grid), else a binary search. */
static size_t find_interval(const double *t, size_t n, double tt)
{
    assert(n >= 2 && t[0] <= tt && tt < t[n - 1]);
    double g = (tt - t[0]) / (t[n - 1] - t[0]) * (double)(n - 1);
    size_t i = g < (double)(n - 2) ? (size_t)g : n - 2;
    for (int walk = 0; walk < 3 && t[i] > tt; walk++)
        i--;
    for (int walk = 0; walk < 3 && t[i + 1] <= tt; walk++)
        i++;
    if (t[i] <= tt && tt < t[i + 1])
        return i;
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (t[mid] <= tt)
            lo = mid;
        else
            hi = mid;
    }
    assert(t[lo] <= tt && tt < t[lo + 1]);
    return lo;
}

/* Where tt falls: *i = knot index, *s in [0,1) and *h the interval length
 * inside the data (returns 0); before (-1) or after (+1) the data *i is
 * the end knot and *s the distance past it (s, signed, at most one mean
 * knot interval: the end slope continues that far, then the value is
 * held; signals.h). */
static int locate(const sig_curve *c, double tt, size_t *i, double *s,
                  double *h)
{
    size_t n = c->n;
    double hm = n > 1 ? (c->t[n - 1] - c->t[0]) / (double)(n - 1) : 0;
    if (n == 1 || tt <= c->t[0]) {
        *i = 0;
        *s = fmax(tt - c->t[0], -hm);
        return -1;
    }
    if (tt >= c->t[n - 1]) {
        *i = n - 1;
        *s = fmin(tt - c->t[n - 1], hm);
        return 1;
    }
    *i = find_interval(c->t, n, tt);
    *h = c->t[*i + 1] - c->t[*i];
    assert(*h > 0); /* sig_curve_new: strictly increasing times */
    *s = (tt - c->t[*i]) / *h;
    return 0;
}

/* The cubic Hermite basis h00, h10, h01, h11 at s in [0, 1]. */
static void hermite_basis(double s, double b[4])
{
    double s2 = s * s, s3 = s2 * s;
    double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
    double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    b[0] = h00, b[1] = h10, b[2] = h01, b[3] = h11;
}

/* Channel ch of c in interval i at s (0..1) of its length h. */
static double hermite_at(const sig_curve *c, size_t ch, size_t i,
                         const double b[4], double h)
{
    const double *x = c->x + ch * c->n, *m = c->m + ch * c->n;
    return b[0] * x[i] + b[1] * h * m[i] + b[2] * x[i + 1] +
           b[3] * h * m[i + 1];
}

static double hermite(const sig_curve *c, size_t ch, size_t i, double s,
                      double h)
{
    double b[4];
    hermite_basis(s, b);
    return hermite_at(c, ch, i, b, h);
}

/* Channel ch at the place locate found. */
static double curve_at(const sig_curve *c, size_t ch, int where, size_t i,
                       double s, double h)
{
    if (where)
        return c->x[ch * c->n + i] + s * c->m[ch * c->n + i];
    return hermite(c, ch, i, s, h);
}

void sig_curve_eval(const sig_curve *c, double t, double *out)
{
    size_t i;
    double s = 0, h = 0;
    int where = locate(c, t, &i, &s, &h);
    if (where) {
        for (size_t ch = 0; ch < c->nch; ch++)
            out[ch] = curve_at(c, ch, where, i, s, h);
        return;
    }
    double b[4]; /* hermite() for every channel, the basis once */
    hermite_basis(s, b);
    for (size_t ch = 0; ch < c->nch; ch++)
        out[ch] = hermite_at(c, ch, i, b, h);
}

double sig_curve_eval1(const sig_curve *c, size_t ch, double t)
{
    assert(ch < c->nch);
    size_t i;
    double s = 0, h = 0;
    int where = locate(c, t, &i, &s, &h);
    return curve_at(c, ch, where, i, s, h);
}

double sig_curve_deriv1(const sig_curve *c, size_t ch, double t)
{
    size_t i;
    double s = 0, h = 0;
    if (locate(c, t, &i, &s, &h))
        return 0; /* the end values are held */
    /* d/dt of the cubic Hermite basis (d/ds divided by h) */
    const double *x = c->x + ch * c->n, *m = c->m + ch * c->n;
    double s2 = s * s;
    double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1;
    double d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
    return (d00 * x[i] + d01 * x[i + 1]) / h + d10 * m[i] + d11 * m[i + 1];
}

/* ---------------------------------------------------------------------- */
/* Butterworth                                                            */

/* Biquads of a digital Butterworth with prewarped analog cutoff K =
 * tan(pi fc/fs) (bilinear transform s = (1 - z^-1)/(1 + z^-1) after
 * scaling the analog prototype by K): analog poles at angles
 * pi (2k + n - 1) / (2n), paired into s^2 + 2 zeta s + 1 with
 * zeta = sin(pi (2k - 1) / (2n)), k = 1..n/2. */
static void butter_from_K(int order, double K, sig_butter *f)
{
    f->order = order;
    f->nsec = order / 2;
    for (int k = 0; k < f->nsec; k++) {
        double zeta = sin(BF_PI * (2.0 * (k + 1) - 1.0) / (2.0 * order));
        double K2 = K * K, d = 1 + 2 * zeta * K + K2;
        f->b[k][0] = K2 / d;
        f->b[k][1] = 2 * K2 / d;
        f->b[k][2] = K2 / d;
        f->a[k][0] = 1;
        f->a[k][1] = 2 * (K2 - 1) / d;
        f->a[k][2] = (1 - 2 * zeta * K + K2) / d;
    }
}

static int butter_check(int order, double fc, double fs, bf_err *e)
{
    if (order != 2 && order != 4)
        return bf_fail(e, BF_EX_USAGE,
                       "Butterworth order must be 2 or 4, got %d", order);
    if (!(fs > 0) || !isfinite(fs))
        return bf_fail(e, BF_EX_USAGE,
                       "low-pass filter: sampling rate must be > 0, got %g",
                       fs);
    if (!(fc > 0) || !(fc < fs / 2))
        return bf_fail(e, BF_EX_USAGE,
                       "low-pass cutoff %g Hz must lie in (0, %g) Hz (half "
                       "the sampling rate of %g Hz)", fc, fs / 2, fs);
    return 0;
}

int sig_butter_design(int order, double fc, double fs, sig_butter *out,
                      bf_err *e)
{
    if (butter_check(order, fc, fs, e))
        return e->code;
    butter_from_K(order, tan(BF_PI * fc / fs), out);
    return 0;
}

int sig_butter_design_zero_phase(int order, double fc, double fs,
                                 sig_butter *out, bf_err *e)
{
    if (butter_check(order, fc, fs, e))
        return e->code;
    /* Two passes: |H(fc)|^4 = 1/2  <=>  (tan(pi fc/fs)/K)^(2n) = sqrt2 - 1. */
    double K = tan(BF_PI * fc / fs) / pow(sqrt(2.0) - 1.0, 1.0 / (2 * order));
    butter_from_K(order, K, out);
    return 0;
}

void sig_butter_response(const sig_butter *f, double freq, double fs,
                         double *mag, double *phase)
{
    double w = 2 * BF_PI * freq / fs, m = 1, p = 0;
    for (int k = 0; k < f->nsec; k++) {
        /* H = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2), z = e^jw */
        double nr = f->b[k][0] + f->b[k][1] * cos(w) + f->b[k][2] * cos(2 * w);
        double ni = -f->b[k][1] * sin(w) - f->b[k][2] * sin(2 * w);
        double dr = 1 + f->a[k][1] * cos(w) + f->a[k][2] * cos(2 * w);
        double di = -f->a[k][1] * sin(w) - f->a[k][2] * sin(2 * w);
        m *= hypot(nr, ni) / hypot(dr, di);
        p += atan2(ni, nr) - atan2(di, dr);
    }
    *mag = m;
    *phase = p;
}

/* One pass of the cascade over x[0..n-1] (in place), direct form II
 * transposed.  Each section starts in the steady state of the straight
 * line through its first two input samples (x_i = x0 + s i for i < 0),
 * so lines pass without a start transient: with H(D) = B(D)/A(D) in the
 * delay D = z^-1, the steady response to a line is y_i = H(1) x_i -
 * s H'(1). */
static void butter_pass(const sig_butter *f, double *x, size_t n)
{
    for (int k = 0; k < f->nsec; k++) {
        const double *b = f->b[k], *a = f->a[k];
        double s = n > 1 ? x[1] - x[0] : 0;
        double B = b[0] + b[1] + b[2], A = 1 + a[1] + a[2];
        double dB = b[1] + 2 * b[2], dA = a[1] + 2 * a[2];
        double g = B / A, dH = (dB * A - B * dA) / (A * A);
        double xm1 = x[0] - s, xm2 = x[0] - 2 * s;
        double ym1 = g * xm1 - s * dH, ym2 = g * xm2 - s * dH;
        double z2 = b[2] * xm1 - a[2] * ym1;
        double z1 = b[1] * xm1 - a[1] * ym1 + b[2] * xm2 - a[2] * ym2;
        for (size_t i = 0; i < n; i++) {
            double in = x[i], out = b[0] * in + z1;
            z1 = b[1] * in - a[1] * out + z2;
            z2 = b[2] * in - a[2] * out;
            x[i] = out;
        }
    }
}

int sig_filtfilt(const double *x, size_t n, double fs, double fc, int order,
                 double *y, bf_err *e)
{
    sig_butter f;
    if (sig_butter_design_zero_phase(order, fc, fs, &f, e))
        return e->code;
    if (n < 2) {
        if (n == 1)
            y[0] = x[0];
        return 0;
    }
    size_t pad = (size_t)ceil(3.0 * fs / fc);
    if (pad > n - 1)
        pad = n - 1;
    size_t m = n + 2 * pad;
    double *w = bf_malloc(m * sizeof *w);
    /* odd reflection about the end samples keeps value and slope */
    for (size_t i = 0; i < pad; i++) {
        w[i] = 2 * x[0] - x[pad - i];
        w[pad + n + i] = 2 * x[n - 1] - x[n - 2 - i];
    }
    memcpy(w + pad, x, n * sizeof *x);
    butter_pass(&f, w, m);
    for (size_t i = 0; i < m / 2; i++) {
        double tmp = w[i];
        w[i] = w[m - 1 - i];
        w[m - 1 - i] = tmp;
    }
    butter_pass(&f, w, m);
    for (size_t i = 0; i < n; i++)
        y[i] = w[m - 1 - pad - i];
    free(w);
    return 0;
}

/* ---------------------------------------------------------------------- */
/* Signals                                                                */

enum sig_kind {
    SIG_CONSTANT, SIG_SINE, SIG_STEP, SIG_RAMP, SIG_SQUARE, SIG_CHIRP,
    SIG_RECORDED, SIG_SUM, SIG_TURNS
};

struct sig_signal {
    enum sig_kind kind;
    double A, f, f1, phase, at, dur, duty, rise, t0;
    int log;
    double pause;                 /* turns: A = rate, at = start, dur = one
                                     pulse, rise, pause */
    long count;
    int ccw, alternate;
    sig_curve *curve;
    size_t ch;
    sig_signal **terms;
    size_t n_terms;
};

static sig_signal *sig_new(enum sig_kind k, double A)
{
    sig_signal *s = bf_calloc(1, sizeof *s);
    s->kind = k;
    s->A = A;
    return s;
}

sig_signal *sig_constant(double value) { return sig_new(SIG_CONSTANT, value); }

sig_signal *sig_sine(double amplitude, double freq, double phase)
{
    sig_signal *s = sig_new(SIG_SINE, amplitude);
    s->f = freq;
    s->phase = phase;
    return s;
}

sig_signal *sig_step(double amplitude, double at, double rise)
{
    sig_signal *s = sig_new(SIG_STEP, amplitude);
    s->at = at;
    s->rise = rise;
    return s;
}

sig_signal *sig_ramp(double amplitude, double at, double duration)
{
    sig_signal *s = sig_new(SIG_RAMP, amplitude);
    s->at = at;
    s->dur = duration;
    return s;
}

sig_signal *sig_square(double amplitude, double freq, double phase,
                       double duty, double rise)
{
    sig_signal *s = sig_new(SIG_SQUARE, amplitude);
    s->f = freq;
    s->phase = phase;
    s->duty = duty;
    s->rise = rise;
    return s;
}

sig_signal *sig_chirp(double amplitude, double f0, double f1,
                      double duration, double phase, int log)
{
    sig_signal *s = sig_new(SIG_CHIRP, amplitude);
    s->f = f0;
    s->f1 = f1;
    s->dur = duration;
    s->phase = phase;
    s->log = log && f0 != f1;
    return s;
}

sig_signal *sig_recorded(sig_curve *c, size_t ch, double t0, double gain)
{
    sig_signal *s = sig_new(SIG_RECORDED, gain);
    s->curve = c;
    s->ch = ch;
    s->t0 = t0;
    return s;
}

sig_signal *sig_sum(sig_signal *const *terms, size_t n)
{
    sig_signal *s = sig_new(SIG_SUM, 1);
    s->terms = bf_malloc((n ? n : 1) * sizeof *s->terms);
    memcpy(s->terms, terms, n * sizeof *terms);
    s->n_terms = n;
    return s;
}

sig_signal *sig_turns(double angle, double rate, double rise, double pause,
                      double start, long count, int ccw, int alternate)
{
    double a = fabs(angle);
    if (!(rate > 0) || !(a > 0) || !(rise >= 0) || a / rate < rise)
        return NULL;
    sig_signal *s = sig_new(SIG_TURNS, rate);
    s->rise = rise, s->pause = pause, s->at = start, s->count = count;
    s->ccw = ccw, s->alternate = alternate;
    s->dur = a / rate + rise; /* rise to end of fall: area rate * (dur -
                                 rise) = |angle| (smoothstep edges each
                                 contribute rate * rise / 2) */
    return s;
}

/* C1 smoothstep from 0 (u <= 0) to 1 (u >= 1). */
static double smoothstep(double u)
{
    if (u <= 0)
        return 0;
    if (u >= 1)
        return 1;
    return u * u * (3 - 2 * u);
}

/* Phase of the chirp, theta(t) (rad), continuous in t. */
static double chirp_theta(const sig_signal *s, double t)
{
    double f0 = s->f, f1 = s->f1, T = s->dur;
    if (t <= 0)
        return 2 * BF_PI * f0 * t;
    double tt = t < T ? t : T, th;
    if (s->log) {
        double k = f1 / f0;
        th = 2 * BF_PI * f0 * T * (pow(k, tt / T) - 1) / log(k);
    } else {
        th = 2 * BF_PI * (f0 * tt + (f1 - f0) * tt * tt / (2 * T));
    }
    if (t > T)
        th += 2 * BF_PI * f1 * (t - T);
    return th;
}

/* Derivative of smoothstep(u) with respect to u. */
static double smoothstep_d(double u)
{
    return u <= 0 || u >= 1 ? 0 : 6 * u * (1 - u);
}

/* Instantaneous frequency of the chirp (Hz): d theta / dt / (2 pi). */
static double chirp_freq(const sig_signal *s, double t)
{
    double f0 = s->f, f1 = s->f1, T = s->dur;
    if (t <= 0)
        return f0;
    if (t >= T)
        return f1;
    return s->log ? f0 * pow(f1 / f0, t / T) : f0 + (f1 - f0) * t / T;
}

/* One turn pulse (unit height, duration dur, C1 edges of rise) at local
 * time u, and its derivative *d. */
static double pulse(const sig_signal *s, double u, double *d)
{
    *d = 0;
    if (u < 0 || u > s->dur)
        return 0;
    if (s->rise <= 0)
        return u < s->dur ? 1 : 0;
    if (u < s->rise) {
        *d = smoothstep_d(u / s->rise) / s->rise;
        return smoothstep(u / s->rise);
    }
    if (u > s->dur - s->rise) {
        *d = -smoothstep_d((s->dur - u) / s->rise) / s->rise;
        return smoothstep((s->dur - u) / s->rise);
    }
    return 1;
}

/* Square turns (sig_turns) at t: value, derivative *d. */
static double turns_eval(const sig_signal *s, double t, double *d)
{
    double period = s->dur + s->pause, u = t - s->at;
    *d = 0;
    if (u < 0)
        return 0;
    long j = (long)floor(u / period);
    if (s->count > 0 && j >= s->count)
        return 0;
    double sign = s->ccw ? 1 : -1;
    if (s->alternate && (j & 1))
        sign = -sign;
    double v = sign * s->A * pulse(s, u - (double)j * period, d);
    *d *= sign * s->A;
    return v;
}

static double square_eval(const sig_signal *s, double t)
{
    double T = 1 / s->f, cyc = s->f * t + s->phase / (2 * BF_PI);
    double u = (cyc - floor(cyc)) * T; /* time into the period */
    double hi = s->duty * T, r = s->rise;
    if (r > 0) {
        if (u < r)
            return s->A * (2 * smoothstep(u / r) - 1);
        if (u >= hi && u < hi + r)
            return s->A * (1 - 2 * smoothstep((u - hi) / r));
    }
    return u < hi ? s->A : -s->A;
}

double sig_eval(const sig_signal *s, double t)
{
    switch (s->kind) {
    case SIG_CONSTANT:
        return s->A;
    case SIG_SINE:
        return s->A * sin(2 * BF_PI * s->f * t + s->phase);
    case SIG_STEP:
        if (s->rise > 0)
            return s->A * smoothstep((t - s->at) / s->rise);
        return t > s->at ? s->A : 0;
    case SIG_RAMP:
        if (t <= s->at)
            return 0;
        return t >= s->at + s->dur ? s->A : s->A * (t - s->at) / s->dur;
    case SIG_SQUARE:
        return square_eval(s, t);
    case SIG_CHIRP:
        return s->A * sin(s->phase + chirp_theta(s, t));
    case SIG_RECORDED:
        return s->A * sig_curve_eval1(s->curve, s->ch, s->t0 + t);
    case SIG_SUM: {
        double v = 0;
        for (size_t i = 0; i < s->n_terms; i++)
            v += sig_eval(s->terms[i], t);
        return v;
    }
    case SIG_TURNS: {
        double d;
        return turns_eval(s, t, &d);
    }
    }
    assert(!"sig_eval: unknown signal kind");
    return 0;
}

/* Derivative of the square wave: the smooth edges' slopes (0 on the
 * plateaus and for ideal edges, whose jumps are not differentiated). */
static double square_deriv(const sig_signal *s, double t)
{
    double T = 1 / s->f, cyc = s->f * t + s->phase / (2 * BF_PI);
    double u = (cyc - floor(cyc)) * T;
    double hi = s->duty * T, r = s->rise;
    if (!(r > 0))
        return 0;
    if (u < r)
        return 2 * s->A * smoothstep_d(u / r) / r;
    if (u >= hi && u < hi + r)
        return -2 * s->A * smoothstep_d((u - hi) / r) / r;
    return 0;
}

double sig_eval_deriv(const sig_signal *s, double t, double *deriv)
{
    double d = 0, v;
    switch (s->kind) {
    case SIG_SINE: { /* Eq. 4 and 12 */
        double w = 2 * BF_PI * s->f;
        v = s->A * sin(w * t + s->phase);
        d = s->A * w * cos(w * t + s->phase);
        break;
    }
    case SIG_STEP:
        v = sig_eval(s, t);
        if (s->rise > 0)
            d = s->A * smoothstep_d((t - s->at) / s->rise) / s->rise;
        break;
    case SIG_RAMP:
        v = sig_eval(s, t);
        if (t > s->at && t < s->at + s->dur)
            d = s->A / s->dur;
        break;
    case SIG_SQUARE:
        v = sig_eval(s, t);
        d = square_deriv(s, t);
        break;
    case SIG_CHIRP: {
        double th = s->phase + chirp_theta(s, t);
        v = s->A * sin(th);
        d = s->A * cos(th) * 2 * BF_PI * chirp_freq(s, t);
        break;
    }
    case SIG_RECORDED:
        v = s->A * sig_curve_eval1(s->curve, s->ch, s->t0 + t);
        d = s->A * sig_curve_deriv1(s->curve, s->ch, s->t0 + t);
        break;
    case SIG_SUM:
        v = 0;
        for (size_t i = 0; i < s->n_terms; i++) {
            double di;
            v += sig_eval_deriv(s->terms[i], t, &di);
            d += di;
        }
        break;
    case SIG_TURNS:
        v = turns_eval(s, t, &d);
        break;
    default: /* SIG_CONSTANT */
        v = sig_eval(s, t);
        break;
    }
    if (deriv)
        *deriv = d;
    return v;
}

double sig_span(const sig_signal *s)
{
    double sp = INFINITY;
    switch (s->kind) {
    case SIG_TURNS:
        if (s->count > 0)
            sp = s->at + (double)s->count * (s->dur + s->pause) - s->pause;
        break;
    case SIG_RECORDED:
        sp = sig_curve_t1(s->curve) - s->t0;
        break;
    case SIG_SUM:
        for (size_t i = 0; i < s->n_terms; i++)
            sp = fmin(sp, sig_span(s->terms[i]));
        break;
    default:
        break;
    }
    return sp;
}

void sig_free(sig_signal *s)
{
    if (!s)
        return;
    for (size_t i = 0; i < s->n_terms; i++)
        sig_free(s->terms[i]);
    free(s->terms);
    sig_curve_free(s->curve);
    free(s);
}
