/* test_signal.c - Hermite curves, Butterworth design and zero-phase
 * filtering, synthetic signals (lib/signals.h). */
#include "harness.h"
#include "bf.h"
#include "signals.h"

static double cubic(double t) { return 0.3 - 1.2 * t + 0.7 * t * t - 0.25 * t * t * t; }
static double cubic_slope(double t) { return -1.2 + 1.4 * t - 0.75 * t * t; }

/* Hermite interpolation reproduces a cubic exactly, on a jittered grid. */
static void test_hermite_cubic(th_state *t)
{
    enum { N = 40 };
    double tt[N], x[2 * N];
    for (int i = 0; i < N; i++) {
        tt[i] = 0.1 * i + 0.03 * sin(1.7 * i); /* non-uniform */
        x[i] = cubic(tt[i]);
        x[N + i] = 2.0; /* a constant second channel */
    }
    sig_curve *c;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, sig_curve_new(tt, N, x, 2, &c, &e), 0);
    double worst = 0, out[2];
    for (double q = tt[0]; q <= tt[N - 1]; q += 0.0037) {
        sig_curve_eval(c, q, out);
        worst = fmax(worst, fabs(out[0] - cubic(q)));
        worst = fmax(worst, fabs(out[1] - 2.0));
        worst = fmax(worst, fabs(sig_curve_eval1(c, 0, q) - out[0]));
    }
    TH_CHECK(t, worst < 1e-12);
    /* outside the data the end slope (exact for a cubic) continues for
     * one mean knot interval hm, then the value is held */
    double hm = (tt[N - 1] - tt[0]) / (N - 1), a = tt[0], b = tt[N - 1];
    TH_NEAR(t, sig_curve_eval1(c, 0, a - 0.5 * hm),
            cubic(a) - 0.5 * hm * cubic_slope(a), 1e-12);
    TH_NEAR(t, sig_curve_eval1(c, 0, b + 0.25 * hm),
            cubic(b) + 0.25 * hm * cubic_slope(b), 1e-12);
    TH_NEAR(t, sig_curve_eval1(c, 0, -5), cubic(a) - hm * cubic_slope(a),
            1e-12);
    TH_NEAR(t, sig_curve_eval1(c, 0, 99), cubic(b) + hm * cubic_slope(b),
            1e-12);
    /* so a central difference across an end is the end slope (a hold
     * would halve it) */
    double dh = 1e-6;
    TH_NEAR(t, (sig_curve_eval1(c, 0, b + dh) - sig_curve_eval1(c, 0, b - dh)) /
                   (2 * dh), cubic_slope(b), 1e-5);
    sig_curve_eval(c, 99, out);
    TH_NEAR(t, out[1], 2.0, 1e-15);
    sig_curve_free(c);
}

/* On arbitrary data the interpolant passes through the knots and is C1:
 * left and right derivatives agree at every knot. */
static void test_hermite_c1(th_state *t)
{
    enum { N = 30 };
    double tt[N], x[N];
    for (int i = 0; i < N; i++) {
        tt[i] = i * (1.0 / 240) + (i % 3) * 1e-4;
        x[i] = sin(37.0 * i) + (i % 2); /* rough data */
    }
    sig_curve *c;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, sig_curve_new(tt, N, x, 1, &c, &e), 0);
    double knot_err = 0, jump = 0, scale = 0;
    const double h = 1e-7;
    for (int i = 1; i < N - 1; i++) {
        knot_err = fmax(knot_err, fabs(sig_curve_eval1(c, 0, tt[i]) - x[i]));
        double dl = (sig_curve_eval1(c, 0, tt[i]) - sig_curve_eval1(c, 0, tt[i] - h)) / h;
        double dr = (sig_curve_eval1(c, 0, tt[i] + h) - sig_curve_eval1(c, 0, tt[i])) / h;
        jump = fmax(jump, fabs(dl - dr));
        scale = fmax(scale, fabs(dl));
    }
    TH_CHECK(t, knot_err < 1e-14);
    /* second derivatives are ~1e6 here, so one-sided differences over
     * h = 1e-7 differ by ~0.1 from curvature alone; a C0-only join would
     * jump by O(scale) ~ 1e3 */
    TH_CHECK(t, jump < 1e-3 * scale);
    sig_curve_free(c);
}

static void test_curve_bad_input(th_state *t)
{
    double tt[3] = {0, 1, 1}, x[3] = {0, 1, 2};
    sig_curve *c = NULL;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, sig_curve_new(tt, 3, x, 1, &c, &e), BF_EX_DATAERR);
    TH_CHECK(t, c == NULL && strstr(e.msg, "strictly increasing"));
    tt[2] = 2;
    x[1] = NAN;
    bf_err_clear(&e);
    TH_EQ(t, sig_curve_new(tt, 3, x, 1, &c, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "not finite") != NULL);
}

/* Single pass: -3 dB at the cutoff, unit DC gain, Butterworth shape;
 * two passes of the zero-phase design: -3 dB at the cutoff. */
static void test_butter_design(th_state *t)
{
    const double fs = 240, fc = 10;
    for (int order = 2; order <= 4; order += 2) {
        sig_butter f;
        double mag, ph;
        bf_err e;
        bf_err_clear(&e);
        TH_EQ(t, sig_butter_design(order, fc, fs, &f, &e), 0);
        sig_butter_response(&f, fc, fs, &mag, &ph);
        TH_NEAR(t, 20 * log10(mag), -3.0103, 1e-3);
        sig_butter_response(&f, 0, fs, &mag, &ph);
        TH_NEAR(t, mag, 1.0, 1e-12);
        /* analytic digital Butterworth magnitude at 25 Hz */
        double r = tan(BF_PI * 25 / fs) / tan(BF_PI * fc / fs);
        sig_butter_response(&f, 25, fs, &mag, &ph);
        TH_NEAR(t, mag, 1 / sqrt(1 + pow(r, 2 * order)), 1e-12);
        TH_EQ(t, sig_butter_design_zero_phase(order, fc, fs, &f, &e), 0);
        sig_butter_response(&f, fc, fs, &mag, &ph);
        TH_NEAR(t, 20 * log10(mag * mag), -3.0103, 1e-3);
    }
    sig_butter f;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, sig_butter_design(3, 10, 240, &f, &e), BF_EX_USAGE);
    bf_err_clear(&e);
    TH_EQ(t, sig_butter_design(2, 130, 240, &f, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "half the sampling rate") != NULL);
}

/* Fit a sin(w t) + b cos(w t) over the middle of y (least squares on a
 * whole number of periods). */
static void fit_sine(const double *y, int n, double fs, double f, double *amp,
                     double *phase)
{
    double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
    int i0 = n / 4, i1 = 3 * n / 4;
    for (int i = i0; i < i1; i++) {
        double w = 2 * BF_PI * f * i / fs, s = sin(w), c = cos(w);
        ss += s * s, sc += s * c, cc += c * c, ys += y[i] * s, yc += y[i] * c;
    }
    double det = ss * cc - sc * sc;
    double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
    *amp = hypot(a, b);
    *phase = atan2(b, a);
}

/* The zero-phase filter on real samples: a sine at the cutoff comes out
 * at 1/sqrt(2) amplitude with zero phase shift, a slow sine unchanged, a
 * fast one removed; a straight line passes untouched (end handling). */
static void test_filtfilt(th_state *t)
{
    enum { N = 4800 };
    const double fs = 240;
    static double x[N], y[N];
    for (int order = 2; order <= 4; order += 2) {
        double amp, ph;
        bf_err e;
        bf_err_clear(&e);
        for (int i = 0; i < N; i++)
            x[i] = sin(2 * BF_PI * 10 * i / fs);
        TH_EQ(t, sig_filtfilt(x, N, fs, 10, order, y, &e), 0);
        fit_sine(y, N, fs, 10, &amp, &ph);
        TH_NEAR(t, amp, 1 / sqrt(2.0), 2e-4);
        TH_NEAR(t, ph, 0.0, 1e-6);
        for (int i = 0; i < N; i++)
            x[i] = sin(2 * BF_PI * 1 * i / fs + 0.4);
        TH_EQ(t, sig_filtfilt(x, N, fs, 10, order, y, &e), 0);
        double worst = 0;
        for (int i = 0; i < N; i++)
            worst = fmax(worst, fabs(y[i] - x[i]));
        TH_CHECK(t, worst < 2e-3);
        for (int i = 0; i < N; i++)
            x[i] = sin(2 * BF_PI * 60 * i / fs);
        TH_EQ(t, sig_filtfilt(x, N, fs, 10, order, y, &e), 0);
        fit_sine(y, N, fs, 60, &amp, &ph);
        TH_CHECK(t, amp < (order == 2 ? 2e-2 : 3e-4));
        for (int i = 0; i < N; i++)
            x[i] = 0.5 - 0.01 * i;
        TH_EQ(t, sig_filtfilt(x, N, fs, 10, order, x, &e), 0); /* in place */
        worst = 0;
        for (int i = 0; i < N; i++)
            worst = fmax(worst, fabs(x[i] - (0.5 - 0.01 * i)));
        TH_NEAR(t, worst, 0, 1e-9);
    }
}

static void test_signals(th_state *t)
{
    sig_signal *s = sig_sine(1.2, 0.2, BF_PI);
    TH_NEAR(t, sig_eval(s, 1.25), 1.2 * sin(2 * BF_PI * 0.2 * 1.25 + BF_PI), 1e-15);
    TH_NEAR(t, sig_eval(s, 0), 0.0, 1e-15);
    sig_free(s);

    s = sig_step(0.5, 2.0, 0);
    TH_NEAR(t, sig_eval(s, 1.999), 0.0, 0);
    TH_NEAR(t, sig_eval(s, 2.0), 0.0, 0);
    TH_NEAR(t, sig_eval(s, 2.0 + 1e-12), 0.5, 0);
    sig_free(s);
    s = sig_step(0.5, 2.0, 0.2); /* smooth: half way at the middle */
    TH_NEAR(t, sig_eval(s, 2.1), 0.25, 1e-15);
    TH_NEAR(t, sig_eval(s, 2.2), 0.5, 0);
    sig_free(s);

    s = sig_ramp(2.0, 1.0, 4.0);
    TH_NEAR(t, sig_eval(s, 0.5), 0.0, 0);
    TH_NEAR(t, sig_eval(s, 2.0), 0.5, 1e-15);
    TH_NEAR(t, sig_eval(s, 9.0), 2.0, 0);
    sig_free(s);

    s = sig_square(0.3, 0.5, 0, 0.25, 0); /* period 2 s, high 0.5 s */
    TH_NEAR(t, sig_eval(s, 0.1), 0.3, 0);
    TH_NEAR(t, sig_eval(s, 0.6), -0.3, 0);
    TH_NEAR(t, sig_eval(s, 2.2), 0.3, 0);
    TH_NEAR(t, sig_eval(s, 3.9), -0.3, 0);
    sig_free(s);

    /* linear chirp: theta = 2 pi (f0 t + (f1 - f0) t^2 / 2T) up to T, then
     * frequency f1 with continuous phase */
    s = sig_chirp(1, 0.1, 2.1, 10, 0, 0);
    double th5 = 2 * BF_PI * (0.1 * 5 + 2.0 * 25 / 20);
    TH_NEAR(t, sig_eval(s, 5), sin(th5), 1e-12);
    double th12 = 2 * BF_PI * (0.1 * 10 + 2.0 * 100 / 20) + 2 * BF_PI * 2.1 * 2;
    TH_NEAR(t, sig_eval(s, 12), sin(th12), 1e-9);
    /* and between the whole and half cycles: t = 3 s (1.2 cycles), 7.3 s,
     * and 11.7 s (after T) */
    for (int i = 0; i < 3; i++) {
        double tt = (double[3]){3, 7.3, 11.7}[i], tc = tt < 10 ? tt : 10;
        double th = 2 * BF_PI * (0.1 * tc + 2.0 * tc * tc / 20) +
                    2 * BF_PI * 2.1 * (tt - tc);
        TH_NEAR(t, sig_eval(s, tt), sin(th), 1e-9);
    }
    sig_free(s);
    s = sig_chirp(1, 0.1, 10, 10, 0.3, 1);
    /* log chirp: theta = 2 pi f0 T (k^(t/T) - 1) / ln k, k = f1/f0, whose
     * rate is 2 pi f0 k^(t/T): 1 Hz at t = 5 s */
    {
        sig_signal *u = s;
        double h = 1e-6, tt = 5;
        double k = 100, T = 10, f0 = 0.1;
        double th = 2 * BF_PI * f0 * T * (pow(k, tt / T) - 1) / log(k);
        TH_NEAR(t, sig_eval(u, tt), sin(0.3 + th), 1e-12);
        double thp = 2 * BF_PI * f0 * T * (pow(k, (tt + h) / T) - 1) / log(k);
        TH_NEAR(t, (thp - th) / h / (2 * BF_PI), 1.0, 1e-5);
    }
    sig_free(s);

    sig_signal *terms[3] = {sig_constant(0.3), sig_sine(1, 1, 0), sig_step(1, 0, 0)};
    s = sig_sum(terms, 3);
    TH_NEAR(t, sig_eval(s, 0.25), 0.3 + 1 + 1, 1e-15);
    sig_free(s);

    /* recorded: t = 0 maps to the given start time, gain applies */
    double tt[4] = {10, 11, 12, 13}, x[4] = {0, 1, 2, 3};
    sig_curve *c;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, sig_curve_new(tt, 4, x, 1, &c, &e), 0);
    s = sig_recorded(c, 0, 10.5, 2.0);
    TH_NEAR(t, sig_eval(s, 1.0), 2.0 * 1.5, 1e-14);
    sig_free(s);
}

/* sig_eval_deriv: the value is sig_eval's, the derivative the central
 * difference of it (away from kinks), for every form; the derivative of a
 * recorded cubic is exact on a jittered grid; turns and spans. */
static void test_derivatives(th_state *t)
{
    enum { N = 40 };
    double tt[N], x[N];
    for (int i = 0; i < N; i++) {
        tt[i] = 0.1 * i + 0.03 * sin(1.7 * i);
        x[i] = cubic(tt[i]);
    }
    sig_curve *c;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, sig_curve_new(tt, N, x, 1, &c, &e), 0);
    sig_signal *parts[2] = {sig_recorded(c, 0, tt[0] + 0.5, 2.0),
                            sig_constant(0.25)};
    sig_signal *sg[] = {
        sig_sine(1.3, 0.7, 0.2),
        sig_step(2, 1, 0.5),
        sig_ramp(-1, 0.5, 2),
        sig_square(1, 0.5, 0.3, 0.4, 0.2),
        sig_chirp(0.8, 0.2, 3, 4, 0.1, 0),
        sig_chirp(0.8, 0.2, 3, 4, 0.1, 1),
        sig_turns(BF_PI, 2, 0.3, 0.5, 0.2, 3, 1, 1),
        sig_sum(parts, 2),
    };
    double worst_v = 0, worst_d = 0;
    for (size_t i = 0; i < BF_LEN(sg); i++)
        for (double s = 0.013; s < 3.2; s += 0.0517) {
            double d, h = 1e-6;
            double v = sig_eval_deriv(sg[i], s, &d);
            double fd = (sig_eval(sg[i], s + h) - sig_eval(sg[i], s - h)) /
                        (2 * h);
            worst_v = fmax(worst_v, fabs(v - sig_eval(sg[i], s)));
            worst_d = fmax(worst_d, fabs(d - fd));
        }
    TH_NEAR(t, worst_v, 0, 0);
    TH_CHECK(t, worst_d < 1e-5);
    /* the recorded cubic's slope, exactly: 2 * cubic'(t0 + 0.5 + s) */
    double d;
    sig_eval_deriv(sg[7], 1.1, &d);
    double u = tt[0] + 0.5 + 1.1;
    TH_NEAR(t, d, 2 * (-1.2 + 1.4 * u - 0.75 * u * u), 1e-12);
    /* ideal jumps are not differentiated; the held ends have slope 0 */
    sig_signal *jump = sig_step(1, 1, 0);
    sig_eval_deriv(jump, 1, &d);
    TH_NEAR(t, d, 0, 0);
    TH_NEAR(t, sig_curve_deriv1(c, 0, tt[0] - 1), 0, 0);
    TH_NEAR(t, sig_curve_deriv1(c, 0, tt[N - 1] + 1), 0, 0);
    /* turns: area |angle| per pulse, alternating; span of 3 turns */
    double area = 0, h = 1e-4;
    for (double s = 0.2; s < 0.2 + BF_PI / 2 + 0.3; s += h)
        area += sig_eval(sg[6], s) * h;
    TH_NEAR(t, area, BF_PI, 1e-3);
    double dur = BF_PI / 2 + 0.3;
    TH_NEAR(t, sig_eval(sg[6], 0.2 + dur + 0.5 + dur / 2), -2, 0);
    TH_NEAR(t, sig_span(sg[6]), 0.2 + 3 * (dur + 0.5) - 0.5, 1e-12);
    TH_CHECK(t, isinf(sig_span(sg[0])));
    TH_NEAR(t, sig_span(sg[7]), tt[N - 1] - (tt[0] + 0.5), 1e-12);
    TH_CHECK(t, sig_turns(0.1, 3.5, 0.2, 0, 0, 0, 1, 1) == NULL);
    for (size_t i = 0; i < BF_LEN(sg); i++)
        sig_free(sg[i]);
    sig_free(jump);
}

int main(void)
{
    th_state t = TH_INIT("test_signals");
    TH_RUN(&t, test_hermite_cubic);
    TH_RUN(&t, test_hermite_c1);
    TH_RUN(&t, test_curve_bad_input);
    TH_RUN(&t, test_butter_design);
    TH_RUN(&t, test_filtfilt);
    TH_RUN(&t, test_signals);
    TH_RUN(&t, test_derivatives);
    return th_done(&t);
}
