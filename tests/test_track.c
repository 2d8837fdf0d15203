/* test_track.c - closed-loop tracking (track.h): references, metrics, the
 * sampled loop against exact and analytic closed-loop responses of linear
 * plants, actuation limits, divergence, bad input, the skydiver plant. */
#include "posecfg.h"
#include "track.h"
#include "signals.h"

#include "harness.h"

/* --- references ------------------------------------------------------------ */

/* A sin(2 pi f t + phase) + offset, as the reference grammar builds it. */
static sig_signal *sine_off(double a, double f, double ph, double off)
{
    sig_signal *t[2] = {sig_sine(a, f, ph), sig_constant(off)};
    return off != 0 ? sig_sum(t, 2) : (sig_free(t[1]), t[0]);
}

/* Central difference of the reference's value, for its derivative. */
static double fd(const sig_signal *r, double t)
{
    double h = 1e-6;
    return (sig_eval(r, t + h) - sig_eval(r, t - h)) /
           (2 * h);
}

static void test_ref_sine(th_state *t)
{
    sig_signal *r = sine_off(3.5, 0.2, 0.3, 0.1);
    double d, w = 2 * BF_PI * 0.2;
    for (double tt = 0; tt < 10; tt += 0.37) {
        TH_NEAR(t, sig_eval_deriv(r, tt, &d), 3.5 * sin(w * tt + 0.3) + 0.1,
                1e-14);
        TH_NEAR(t, d, 3.5 * w * cos(w * tt + 0.3), 1e-13);
    }
    TH_CHECK(t, isinf(sig_span(r)));
    sig_free(r);
}

static void test_ref_step(th_state *t)
{
    sig_signal *r = sig_step(2, 1, 0.5), *j = sig_step(2, 1, 0);
    double d;
    TH_NEAR(t, sig_eval_deriv(r, 1, &d), 0, 0);
    TH_NEAR(t, sig_eval_deriv(r, 1.25, &d), 1, 1e-15); /* midpoint */
    TH_NEAR(t, d, 2 * 1.5 / 0.5, 1e-12);              /* 6u(1-u)/rise */
    TH_NEAR(t, sig_eval_deriv(r, 1.5, &d), 2, 0);
    TH_NEAR(t, d, 0, 0);
    for (double tt = 1.01; tt < 1.5; tt += 0.047) {
        sig_eval_deriv(r, tt, &d);
        TH_NEAR(t, d, fd(r, tt), 1e-6);
    }
    TH_NEAR(t, sig_eval_deriv(j, 1, NULL), 0, 0);
    TH_NEAR(t, sig_eval_deriv(j, 1 + 1e-9, &d), 2, 0);
    TH_NEAR(t, d, 0, 0);
    sig_free(r);
    sig_free(j);
}

/* Square turns: each pulse integrates to the turn angle, plateaus at the
 * rate, alternates, stops after count; derivative matches. */
static void test_ref_turns(th_state *t)
{
    double ang = 2 * BF_PI, rate = 3, rise = 0.3, pause = 0.7, start = 0.5;
    sig_signal *r = sig_turns(ang, rate, rise, pause, start, 3, 1, 1);
    TH_CHECK(t, r != NULL);
    double dur = ang / rate + rise, period = dur + pause;
    TH_NEAR(t, sig_span(r), start + 3 * period - pause, 1e-12);
    /* integral of each turn by the midpoint rule */
    for (int j = 0; j < 4; j++) {
        double a = start + j * period, s = 0, h = 1e-4;
        for (double tt = a + h / 2; tt < a + period; tt += h)
            s += sig_eval_deriv(r, tt, NULL) * h;
        double want = j < 3 ? (j % 2 ? -ang : ang) : 0;
        TH_NEAR(t, s, want, 1e-6);
    }
    double d;
    TH_NEAR(t, sig_eval_deriv(r, start + dur / 2, &d), rate, 0);
    TH_NEAR(t, d, 0, 0);
    TH_NEAR(t, sig_eval_deriv(r, start + period + dur / 2, NULL), -rate, 0);
    TH_NEAR(t, sig_eval_deriv(r, 0.2, NULL), 0, 0);
    for (double tt = start + 0.01; tt < start + 2 * period; tt += 0.0731) {
        sig_eval_deriv(r, tt, &d);
        TH_NEAR(t, d, fd(r, tt), 1e-5);
    }
    sig_free(r);
    /* clockwise first, not alternating, no end */
    r = sig_turns(BF_PI / 2, 2, 0, 0.5, 0, 0, 0, 0);
    TH_NEAR(t, sig_eval_deriv(r, 0.1, NULL), -2, 0);
    TH_NEAR(t, sig_eval_deriv(r, 0.1 + 50 * (BF_PI / 4 + 0.5), NULL), -2,
            0);
    TH_CHECK(t, isinf(sig_span(r)));
    sig_free(r);
    /* a turn shorter than its rise time is refused */
    TH_CHECK(t, sig_turns(0.1, 3.5, 0.2, 0, 0, 0, 1, 1) == NULL);
}

/* A pose_env holding only a recorded yaw rate (arrays not owned). */
static pose_env yaw_env(double *tt, double *y, size_t n)
{
    pose_env env;
    pose_env_init(&env);
    env.source = "test.h5";
    env.yaw_time = tt;
    env.yaw_rate = y;
    env.n_yaw_frames = n;
    return env;
}

static void test_ref_recorded_sum(th_state *t)
{
    /* a cubic sampled at 100 Hz: the Hermite curve reproduces it (and its
     * slope) exactly */
    size_t n = 501;
    double *tt = bf_malloc(n * sizeof *tt), *y = bf_malloc(n * sizeof *y);
    double t0, span;
    bf_err e;
    bf_err_clear(&e);
    for (size_t k = 0; k < n; k++) {
        tt[k] = 10 + 0.01 * (double)k;
        double s = tt[k] - 10;
        y[k] = 0.5 + s - 0.3 * s * s + 0.02 * s * s * s;
    }
    pose_env env = yaw_env(tt, y, n);
    sig_signal *parts[2] = {NULL, sig_sine(1, 0.5, 0)};
    TH_EQ(t, pose_recorded_yaw_rate(&env, 2.0, 1.0, 0, 2, &parts[0], &t0,
                                    &span, &e), 0);
    TH_NEAR(t, t0, 11, 1e-12);
    TH_NEAR(t, span, 4, 1e-9);
    sig_signal *r = sig_sum(parts, 2);
    for (double s = 0; s < 3.9; s += 0.123) {
        double d, u = s + 1;
        double want = 2 * (0.5 + u - 0.3 * u * u + 0.02 * u * u * u) +
                      sin(BF_PI * s);
        double dwant = 2 * (1 - 0.6 * u + 0.06 * u * u) +
                       BF_PI * cos(BF_PI * s);
        TH_NEAR(t, sig_eval_deriv(r, s, &d), want, 1e-9);
        TH_NEAR(t, d, dwant, 1e-9); /* the Hermite slope, exact on a cubic */
        TH_NEAR(t, d, fd(r, s), 1e-6);
    }
    TH_NEAR(t, sig_span(r), 4.0, 1e-9);
    /* low-pass: a 1 Hz sine survives a 10 Hz cutoff, 40 Hz noise does not */
    for (size_t k = 0; k < n; k++)
        y[k] = sin(2 * BF_PI * tt[k]) + 0.3 * sin(2 * BF_PI * 40 * tt[k]);
    sig_signal *lp;
    TH_EQ(t, pose_recorded_yaw_rate(&env, 1, 1.0, 10, 2, &lp, &t0, &span, &e),
          0);
    double emax = 0;
    for (double s = 0; s < 3; s += 0.01)
        emax = fmax(emax, fabs(sig_eval(lp, s) -
                               sin(2 * BF_PI * (10 + 1 + s))));
    TH_CHECK(t, emax < 0.03);
    /* bad data: a start beyond the recording, a cutoff above Nyquist, a
     * non-finite sample, no yaw rate at all */
    sig_signal *bad = NULL;
    TH_EQ(t, pose_recorded_yaw_rate(&env, 1, 10, 0, 2, &bad, &t0, &span, &e),
          BF_EX_USAGE);
    TH_CHECK(t, bad == NULL && strstr(e.msg, "beyond the recording"));
    bf_err_clear(&e);
    TH_EQ(t, pose_recorded_yaw_rate(&env, 1, 0, 60, 2, &bad, &t0, &span, &e),
          BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "half the sampling rate") != NULL);
    bf_err_clear(&e);
    y[7] = NAN;
    TH_EQ(t, pose_recorded_yaw_rate(&env, 1, 0, 0, 2, &bad, &t0, &span, &e),
          BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "sample 7") != NULL);
    bf_err_clear(&e);
    pose_env none;
    pose_env_init(&none);
    TH_EQ(t, pose_recorded_yaw_rate(&none, 1, 0, 0, 2, &bad, &t0, &span, &e),
          BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, "/euler/yaw_rate") && strstr(e.msg, "euler "
                                                          "stage"));
    sig_free(r);
    sig_free(lp);
    free(tt);
    free(y);
}

/* Parse `text` (the value of key `ref` in a mapping) into a reference and
 * bind it against env. */
static int parse_text(const char *text, const pose_env *env, sig_signal **r,
                      bf_err *e)
{
    cfg_doc *d = NULL;
    pose_signal_spec *ss = NULL;
    *r = NULL;
    int rc = cfg_load_string("test.yaml", text, &d, e);
    if (rc == 0) {
        rc = pose_reference_parse(cfg_root(d), "ref", &ss, e);
        if (rc == 0)
            rc = cfg_finish(cfg_root(d), e);
        if (rc == 0)
            rc = pose_signal_spec_bind(ss, env, r, e);
    }
    pose_signal_spec_free(ss);
    cfg_free(d);
    return rc;
}

static void test_ref_parse(th_state *t)
{
    sig_signal *r = NULL;
    double tt[3] = {0, 0.5, 1}, y[3] = {1, 1, 1};
    pose_env env = yaw_env(tt, y, 3), none;
    pose_env_init(&none);
    bf_err e;
    bf_err_clear(&e);
    /* absent = Eq. 12 */
    TH_EQ(t, parse_text("other: 1\n", &none, &r, &e), BF_EX_USAGE);
    sig_free(r);
    bf_err_clear(&e);
    TH_EQ(t, parse_text("{}\n", &none, &r, &e), 0);
    TH_NEAR(t, sig_eval(r, 1.25), 3.5, 1e-12);
    sig_free(r);
    TH_EQ(t, parse_text("ref: {turns: {angle: -180, rate: 2, rise: 0.1, "
                        "start: 0}}\n", &none, &r, &e), 0);
    TH_NEAR(t, sig_eval(r, 0.5), -2, 0);
    sig_free(r);
    TH_EQ(t, parse_text("ref:\n  sum:\n    - {constant: 1}\n"
                        "    - {step: {amplitude: 2, at: 1}}\n", &none, &r,
                        &e), 0);
    TH_NEAR(t, sig_eval(r, 0.5), 1, 0);
    TH_NEAR(t, sig_eval(r, 1.5), 3, 0);
    sig_free(r);
    /* the one grammar: a sine offset, and the pose-signal forms */
    TH_EQ(t, parse_text("ref: {sine: {amplitude: 2, frequency: 0.25, offset: "
                        "0.5}}\n", &none, &r, &e), 0);
    TH_NEAR(t, sig_eval(r, 1), 2.5, 1e-15);
    sig_free(r);
    TH_EQ(t, parse_text("ref: {ramp: {amplitude: 2, at: 1, duration: 4}}\n",
                        &none, &r, &e), 0);
    double d;
    TH_NEAR(t, sig_eval_deriv(r, 2, &d), 0.5, 1e-15);
    TH_NEAR(t, d, 0.5, 1e-15);
    sig_free(r);
    /* recorded = the yaw rate in a reference (lowpass 0 here: 3 samples) */
    TH_EQ(t, parse_text("ref: {recorded: {lowpass: 0, gain: 2}}\n", &env, &r,
                        &e), 0);
    TH_NEAR(t, sig_eval(r, 0.3), 2, 1e-15);
    sig_free(r);
    TH_EQ(t, parse_text("ref: {recorded: {gain: 2}}\n", &none, &r, &e),
          BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, "test.yaml:1:") && strstr(e.msg, "ref.recorded")
                && strstr(e.msg, "euler stage"));
    bf_err_clear(&e);
    /* the yaw rate's default low-pass is 2 Hz (the motion's is 10 Hz): a
     * 5 Hz yaw oscillation sampled at 240 Hz is removed by default, kept
     * with lowpass: 10 */
    {
        enum { N5 = 1201 };
        static double t5[N5], y5[N5];
        for (int k = 0; k < N5; k++) {
            t5[k] = k / 240.0;
            y5[k] = sin(2 * BF_PI * 5 * t5[k]);
        }
        pose_env env5 = yaw_env(t5, y5, N5);
        const char *txt[2] = {"ref: {recorded: {}}\n",
                              "ref: {recorded: {lowpass: 10}}\n"};
        double amp[2] = {0, 0};
        for (int i = 0; i < 2; i++) {
            TH_EQ(t, parse_text(txt[i], &env5, &r, &e), 0);
            for (double s5 = 2; s5 < 3; s5 += 0.01)
                amp[i] = fmax(amp[i], fabs(sig_eval(r, s5)));
            sig_free(r);
        }
        /* the zero-phase pair: |H| = 1 / (1 + (sqrt 2 - 1) (f/fc)^4) */
        TH_NEAR(t, amp[0], 1 / (1 + (sqrt(2) - 1) * pow(5 / 2.0, 4)), 0.005);
        TH_NEAR(t, amp[1], 1 / (1 + (sqrt(2) - 1) * pow(5 / 10.0, 4)), 0.005);
    }
    /* errors name the key */
    const char *bad[] = {
        "ref: {sine: {amplitude: 1, frequency: 1}, constant: 2}\n",
        "ref: {turns: {angle: 10, rate: 3.5, rise: 0.2}}\n",
        "ref: {turns: {angle: 0, rate: 1}}\n",
        "ref: {sinus: {amplitude: 1}}\n",
        "ref: 3\n",
        "ref: {sum: []}\n",
        "ref: {sine: {amplitude: 1, frequency: -1}}\n",
        "ref: {recorded: {component: 2}}\n",
        "ref: {recorded: {of: control}}\n",
    };
    const char *want[] = {"give only one", "rise time", "nonzero",
                          "did you mean", "expected a reference",
                          "at least one", "ref.sine.frequency",
                          "no component", "missing key 'component'"};
    for (size_t i = 0; i < BF_LEN(bad); i++) {
        bf_err_clear(&e);
        int rc = parse_text(bad[i], &none, &r, &e);
        TH_EQ(t, rc, BF_EX_USAGE);
        if (!th_report(t, strstr(e.msg, want[i]) != NULL, __FILE__, __LINE__,
                       want[i]))
            fprintf(stderr, "     message: %s\n", e.msg);
        sig_free(r);
    }
}

/* --- metrics --------------------------------------------------------------- */

static void test_metrics(th_state *t)
{
    double a[4] = {1, 2, 3, 4}, b[4] = {1, 0, 3, 6};
    TH_NEAR(t, trk_rms_diff(a, b, 4), sqrt(8.0 / 4), 1e-15);
    TH_NEAR(t, trk_max_abs(b, 2, 2), 3, 0);
    /* delayed sines, sub-sample delays of either sign */
    size_t n = 2000;
    double dt = 0.01, *r = bf_malloc(n * sizeof *r),
           *y = bf_malloc(n * sizeof *y);
    bf_err e;
    bf_err_clear(&e);
    const double delays[] = {0.0537, -0.2113, 0.5, 0.0, 0.0049};
    for (size_t i = 0; i < BF_LEN(delays); i++) {
        for (size_t k = 0; k < n; k++) {
            double tt = (double)k * dt;
            r[k] = 3.5 * sin(2 * BF_PI * 0.2 * tt);
            y[k] = 0.7 * sin(2 * BF_PI * 0.2 * (tt - delays[i]));
        }
        double d, pk;
        TH_EQ(t, trk_xcorr_delay(r, y, n, dt, 1.5, &d, &pk, &e), 0);
        TH_NEAR(t, d, delays[i], 2e-5 + 1e-3 * dt); /* well below dt */
        TH_CHECK(t, pk > 0.999);
    }
    /* a pulse train (not zero-mean) delayed by 0.123 s */
    sig_signal *tr = sig_turns(BF_PI, 2, 0.3, 0.5, 0.2, 0, 1, 0);
    for (size_t k = 0; k < n; k++) {
        r[k] = sig_eval_deriv(tr, (double)k * dt, NULL);
        y[k] = sig_eval_deriv(tr, (double)k * dt - 0.123, NULL);
    }
    double d;
    TH_EQ(t, trk_xcorr_delay(r, y, n, dt, 0.5, &d, NULL, &e), 0);
    TH_NEAR(t, d, 0.123, 2e-3);
    sig_free(tr);
    /* errors: zero response; maximum on the edge; too few samples */
    memset(y, 0, n * sizeof *y);
    TH_EQ(t, trk_xcorr_delay(r, y, n, dt, 1, &d, NULL, &e), BF_EX_DATAERR);
    TH_CHECK(t, isnan(d) && strstr(e.msg, "zero"));
    bf_err_clear(&e);
    for (size_t k = 0; k < n; k++)
        y[k] = sin(2 * BF_PI * 0.2 * ((double)k * dt - 0.8));
    TH_EQ(t, trk_xcorr_delay(r, y, n, dt, 0.5, &d, NULL, &e),
          BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "max_lag") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, trk_xcorr_delay(r, y, 5, dt, 0.5, &d, NULL, &e), BF_EX_DATAERR);
    free(r);
    free(y);
}

/* --- the loop on linear plants ----------------------------------------------- */

/* G = 1/(s+1) */
static void first_order(tf_model *m)
{
    bf_err e;
    bf_err_clear(&e);
    const double num[] = {1}, den[] = {1, 1};
    tf_init(m, num, 1, den, 2, "test", &e);
}

static trk_opts opts(double dt, double duration)
{
    trk_opts o = {.dt = dt, .duration = duration, .max_output = 100,
                  .max_tilt = BF_PI / 2, .max_lag = 1.0};
    return o;
}

/* The sampled loop in closed form: x' = -x + u with u ramping from a0 to
 * a1 over each step integrates exactly to
 *     x+ = E x + a0 (1 - E) + (a1 - a0) (1 - (1 - E)/h),  E = e^-h,
 * so the loop (one channel, law kp, kf, kd, delay of di whole steps) is a
 * recurrence; RK4 must follow it to its local error O(h^5). */
static void exact_loop(const sig_signal *r, double kp, double kf, double kd,
                       size_t di, double h, size_t N, double *y)
{
    double E = exp(-h), x = 0, prev = 0;
    for (size_t k = 0; k <= N; k++) {
        y[k] = x;
        double rd, rv = sig_eval_deriv(r, (double)k * h, &rd);
        double ys = y[k >= di ? k - di : 0];
        double a = kp * (rv - ys) + kf * rv + kd * rd;
        x = E * x + prev * (1 - E) + (a - prev) * (1 - (1 - E) / h);
        prev = a;
    }
}

static void test_loop_exact(th_state *t)
{
    tf_model m;
    trk_tfplant tp;
    trk_plant p;
    trk_result res;
    bf_err e;
    bf_err_clear(&e);
    first_order(&m);
    trk_plant_tf(&p, &tp, &m);
    sig_signal *r = sine_off(1.5, 0.4, 0.2, 0.3);
    const double h = 0.01;
    const size_t delays[] = {0, 7};
    for (size_t i = 0; i < BF_LEN(delays); i++) {
        trk_law law = {2.0, 0.4, 0.1, INFINITY, INFINITY};
        trk_opts o = opts(h, 10);
        o.delay = (double)delays[i] * h;
        TH_EQ(t, trk_run(&p, r, &law, 1, &o, &res, &e), 0);
        TH_EQ(t, res.n, 1001);
        double *y = bf_malloc(res.n * sizeof *y), dmax = 0;
        exact_loop(r, 2.0, 0.4, 0.1, delays[i], h, res.n - 1, y);
        for (size_t k = 0; k < res.n; k++)
            dmax = fmax(dmax, fabs(res.y[k] - y[k]));
        TH_CHECK(t, dmax < 1e-9);
        /* recorded channel angle and rate are the hold's */
        TH_NEAR(t, res.alpha[0], 0, 0);
        TH_NEAR(t, res.alpha[1], res.alpha_rate[0] * h, 1e-15);
        TH_NEAR(t, res.err[500], res.ref[500] - res.y[500], 0);
        free(y);
        trk_result_free(&res);
    }
    /* a fractional delay interpolates linearly between whole-step ones */
    trk_law law = {2.0, 0, 0, INFINITY, INFINITY};
    trk_result r3, r4, rf;
    trk_opts o = opts(h, 5);
    o.delay = 3 * h;
    trk_run(&p, r, &law, 1, &o, &r3, &e);
    o.delay = 4 * h;
    trk_run(&p, r, &law, 1, &o, &r4, &e);
    o.delay = 3.5 * h;
    trk_run(&p, r, &law, 1, &o, &rf, &e);
    TH_CHECK(t, rf.y[400] > fmin(r3.y[400], r4.y[400]) - 1e-12 &&
                    rf.y[400] < fmax(r3.y[400], r4.y[400]) + 1e-12);
    trk_result_free(&r3);
    trk_result_free(&r4);
    trk_result_free(&rf);
    sig_free(r);
}

/* P control of G = 1/(s+1): closed loop K/(s+1+K).  The sampled loop
 * converges to it at first order in dt (the hold's one-step lag). */
static void test_loop_analytic(th_state *t)
{
    tf_model m;
    trk_tfplant tp;
    trk_plant p;
    trk_result res;
    bf_err e;
    bf_err_clear(&e);
    first_order(&m);
    trk_plant_tf(&p, &tp, &m);
    const double K = 2;
    sig_signal *one = sig_constant(1);
    double err_prev = 0;
    for (int i = 0; i < 3; i++) {
        double h = 0.004 / (1 << i), emax = 0;
        trk_law law = {K, 0, 0, INFINITY, INFINITY};
        trk_opts o = opts(h, 4);
        TH_EQ(t, trk_run(&p, one, &law, 1, &o, &res, &e), 0);
        for (size_t k = 0; k < res.n; k++) {
            double want = K / (1 + K) * (1 - exp(-(1 + K) * res.t[k]));
            emax = fmax(emax, fabs(res.y[k] - want));
        }
        TH_CHECK(t, emax < 1.2 * K * h); /* |y'| <= K, lag one step */
        if (i > 0) {
            double ratio = err_prev / emax;
            if (!th_report(t, ratio > 1.9 && ratio < 2.1, __FILE__, __LINE__,
                           "first-order convergence"))
                fprintf(stderr, "     ratio %g\n", ratio);
        }
        err_prev = emax;
        /* steady state: K/(1+K), error 1/(1+K) */
        TH_NEAR(t, res.y[res.n - 1], K / (1 + K), 1e-5);
        trk_result_free(&res);
    }
    sig_free(one);
    /* sine with feed-forward: (kp + kf)/(s + 1 + kp), from rest */
    const double kp = 2.5, kf = 0.15, A = 3.5, w = 2 * BF_PI * 0.2, h = 1e-3;
    sig_signal *sn = sine_off(A, 0.2, 0, 0);
    trk_law law = {kp, kf, 0, INFINITY, INFINITY};
    trk_opts o = opts(h, 12);
    o.metrics_start = 2; /* after the transient (time constant 0.29 s) */
    TH_EQ(t, trk_run(&p, sn, &law, 1, &o, &res, &e), 0);
    double a = 1 + kp, b = kp + kf, emax = 0;
    for (size_t k = 0; k < res.n; k++) {
        double tt = res.t[k];
        double want = b * A / (a * a + w * w) *
                      (a * sin(w * tt) - w * cos(w * tt) + w * exp(-a * tt));
        emax = fmax(emax, fabs(res.y[k] - want));
    }
    TH_CHECK(t, emax < 2 * b * A * w * h);
    /* delay of the analytic steady state: phase of b/(jw + a) over w, plus
     * the loop's one step */
    double want_delay = atan2(w, a) / w;
    TH_NEAR(t, res.m.delay, want_delay, 2 * h);
    TH_CHECK(t, res.metrics_ok && res.m.delay > 0.1);
    /* RMS error of the analytic steady state, over whole periods */
    double g = b / sqrt(a * a + w * w), ph = atan2(w, a);
    double e_amp = A * sqrt(1 + g * g - 2 * g * cos(ph)); /* |1 - H| A */
    TH_NEAR(t, res.m.rms_error, e_amp / sqrt(2), 0.02 * e_amp);
    trk_result_free(&res);
    sig_free(sn);
}

/* Superposition on the linear plant: channel 1 = kp (ref - y) + ref,
 * channel 2 = d ref/dt; the plant input is then (s + 1 + kp) R - kp Y, so
 * Y = R: exact tracking up to the one-step lag. */
static void test_loop_superposition(th_state *t)
{
    tf_model m;
    trk_tfplant tp;
    trk_plant p;
    trk_result r1, r2;
    bf_err e;
    bf_err_clear(&e);
    first_order(&m);
    trk_plant_tf(&p, &tp, &m);
    sig_signal *sn = sine_off(3.5, 0.2, 0, 0);
    const double h = 1e-3;
    trk_law laws[2] = {{2.5, 1, 0, INFINITY, INFINITY},
                       {0, 0, 1, INFINITY, INFINITY}};
    trk_opts o = opts(h, 10);
    TH_EQ(t, trk_run(&p, sn, laws, 1, &o, &r1, &e), 0);
    TH_EQ(t, trk_run(&p, sn, laws, 2, &o, &r2, &e), 0);
    TH_EQ(t, r2.n_ch, 2);
    TH_CHECK(t, r2.m.rms_error < 3.5 * 2 * BF_PI * 0.2 * 2 * h);
    TH_CHECK(t, r2.m.rms_error < 0.05 * r1.m.rms_error);
    TH_CHECK(t, fabs(r2.m.delay) < 2 * h && r1.m.delay > 0.1);
    /* channel 2's angle is the reference's derivative, one step late */
    TH_NEAR(t, r2.alpha[1 * r2.n + 5001],
            3.5 * 2 * BF_PI * 0.2 * cos(2 * BF_PI * 0.2 * 5.0), 1e-12);
    trk_result_free(&r1);
    trk_result_free(&r2);
    sig_free(sn);
}

/* A reference too fast for the limits: both bounds active and respected,
 * counters and reported metrics agree. */
static void test_loop_limits(th_state *t)
{
    tf_model m;
    trk_tfplant tp;
    trk_plant p;
    trk_result res;
    bf_err e;
    bf_err_clear(&e);
    first_order(&m);
    trk_plant_tf(&p, &tp, &m);
    sig_signal *fast = sine_off(3.5, 1.0, 0, 0);
    const double h = 1.0 / 240;
    trk_law law = {2.5, 0.15, 0, 1.5, 3.5};
    trk_opts o = opts(h, 10);
    TH_EQ(t, trk_run(&p, fast, &law, 1, &o, &res, &e), 0);
    TH_CHECK(t, res.ch[0].max_abs_alpha <= 1.5 + 1e-12);
    TH_CHECK(t, res.ch[0].max_abs_alpha_rate <= 3.5 + 1e-9);
    TH_NEAR(t, res.ch[0].max_abs_alpha_rate, 3.5, 1e-9); /* reached */
    TH_CHECK(t, res.ch[0].rate_saturation > 0.5);
    TH_CHECK(t, res.ch[0].saturation >= res.ch[0].rate_saturation);
    TH_CHECK(t, res.ch[0].saturation >= res.ch[0].angle_saturation);
    TH_NEAR(t, res.m.saturation, res.ch[0].saturation, 1e-15);
    TH_EQ(t, res.limits[0].n_updates, (long)res.n - 1);
    /* without limits the same loop demands far more */
    trk_result free_run;
    trk_law nolim = {2.5, 0.15, 0, INFINITY, INFINITY};
    TH_EQ(t, trk_run(&p, fast, &nolim, 1, &o, &free_run, &e), 0);
    TH_CHECK(t, free_run.ch[0].max_abs_alpha_rate > 20);
    TH_NEAR(t, free_run.m.saturation, 0, 0);
    TH_CHECK(t, res.m.rms_error > free_run.m.rms_error);
    trk_result_free(&free_run);
    trk_result_free(&res);
    /* an angle bound alone, on a slow large reference */
    sig_signal *big = sig_constant(5);
    trk_law al = {2.5, 0, 0, 1.0, INFINITY};
    TH_EQ(t, trk_run(&p, big, &al, 1, &o, &res, &e), 0);
    TH_NEAR(t, res.ch[0].max_abs_alpha, 1.0, 0);
    TH_NEAR(t, res.y[res.n - 1], 1.0, 1e-4); /* G(0) * 1.0 */
    TH_NEAR(t, res.ch[0].angle_saturation, 1.0, 0);
    TH_NEAR(t, res.ch[0].rate_saturation, 0, 0);
    trk_result_free(&res);
    sig_free(big);
    sig_free(fast);
}

static void test_loop_bad(th_state *t)
{
    tf_model m;
    trk_tfplant tp;
    trk_plant p;
    trk_result res;
    bf_err e;
    bf_err_clear(&e);
    first_order(&m);
    trk_plant_tf(&p, &tp, &m);
    sig_signal *one = sig_constant(1);
    /* positive feedback: closed-loop pole at +2, detected */
    trk_law law = {-3, 0, 0, INFINITY, INFINITY};
    trk_opts o = opts(0.01, 30);
    TH_EQ(t, trk_run(&p, one, &law, 1, &o, &res, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "diverged") && strstr(e.msg, "max_yaw_rate"));
    /* at about ln(100 * 2 / 3) / 2 = 2.1 s */
    double at = atof(strstr(e.msg, "t = ") + 4);
    TH_CHECK(t, at > 1.9 && at < 2.4);
    trk_result_free(&res);
    bf_err_clear(&e);
    /* negative limit, NaN gain, bad options */
    trk_law neg = {1, 0, 0, -1, INFINITY};
    TH_EQ(t, trk_run(&p, one, &neg, 1, &o, &res, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "limits") != NULL);
    trk_result_free(&res);
    bf_err_clear(&e);
    trk_law nan = {NAN, 0, 0, 1, 1};
    TH_EQ(t, trk_run(&p, one, &nan, 1, &o, &res, &e), BF_EX_USAGE);
    trk_result_free(&res);
    bf_err_clear(&e);
    o.dt = 0;
    TH_EQ(t, trk_run(&p, one, &law, 1, &o, &res, &e), BF_EX_USAGE);
    trk_result_free(&res);
    bf_err_clear(&e);
    /* a zero reference: run fine, delay not estimated and said why */
    sig_signal *zero = sig_constant(0);
    trk_law ok = {1, 0, 0, INFINITY, INFINITY};
    o = opts(0.01, 5);
    TH_EQ(t, trk_run(&p, zero, &ok, 1, &o, &res, &e), 0);
    TH_CHECK(t, !res.metrics_ok && isnan(res.m.delay) &&
                    strstr(res.metrics_note, "zero"));
    trk_result_free(&res);
    sig_free(zero);
    sig_free(one);
}

/* --- the skydiver -------------------------------------------------------------- */

/* A short closed loop on the skydiver with a lateral-symmetric pattern
 * (both elbows flexed alike): by model.md 7.3 it cannot turn the body, so
 * the loop saturates its rate bound chasing a reference it cannot reach,
 * the yaw rate stays ~0; with a turning (antisymmetric) pattern the yaw
 * rate follows the reference's sign. */
static void test_skydiver(th_state *t)
{
    body_model body;
    body_default(&body);
    pose_pattern pat[2];
    memset(pat, 0, sizeof pat);
    int re = -1, le = -1, rs = -1, ls = -1;
    for (int k = 0; k < SK_NDOF; k++) {
        const char *nm = sk_dof_name(k);
        if (!strcmp(nm, "RightElbow.phi"))
            re = k;
        if (!strcmp(nm, "LeftElbow.phi"))
            le = k;
        if (!strcmp(nm, "RightShoulder.phi"))
            rs = k;
        if (!strcmp(nm, "LeftShoulder.phi"))
            ls = k;
    }
    TH_CHECK(t, re >= 0 && le >= 0 && rs >= 0 && ls >= 0);
    pat[0].v[re] = pat[0].v[le] = 0.3;      /* symmetric */
    pat[1].v[rs] = 0.3, pat[1].v[ls] = -0.3; /* one shoulder up, one down */
    trk_skydiver sd;
    memset(&sd, 0, sizeof sd);
    sd.body = &body;
    sk_box_pose(sd.neutral);
    sd.patterns = pat;
    sd.n_patterns = 1;
    sd.trim = 5;
    trk_plant p;
    trk_plant_skydiver(&p, &sd);
    sig_signal *r = sig_constant(1.0);
    trk_law law = {2.5, 0.15, 0, 1.5, 3.5};
    trk_opts o = opts(1.0 / 120, 3);
    trk_result res;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, trk_run(&p, r, &law, 1, &o, &res, &e), 0);
    if (e.code)
        fprintf(stderr, "     %s\n", e.msg);
    TH_CHECK(t, res.m.max_abs_yaw_rate < 1e-6);
    TH_NEAR(t, res.ch[0].max_abs_alpha, 1.5, 1e-12);
    TH_CHECK(t, res.ch[0].angle_saturation > 0.5);
    TH_CHECK(t, res.m.max_tilt < 0.5);
    trk_result_free(&res);
    /* the antisymmetric pattern turns the body one way or the other */
    sd.patterns = pat + 1;
    TH_EQ(t, trk_run(&p, r, &law, 1, &o, &res, &e), 0);
    TH_CHECK(t, res.m.max_abs_yaw_rate > 0.05);
    TH_CHECK(t, res.ch[0].max_abs_alpha <= 1.5 + 1e-12);
    TH_CHECK(t, res.ch[0].max_abs_alpha_rate <= 3.5 + 1e-9);
    trk_result_free(&res);
    sig_free(r);
}

int main(void)
{
    th_state t = TH_INIT("test_track");
    TH_RUN(&t, test_ref_sine);
    TH_RUN(&t, test_ref_step);
    TH_RUN(&t, test_ref_turns);
    TH_RUN(&t, test_ref_recorded_sum);
    TH_RUN(&t, test_ref_parse);
    TH_RUN(&t, test_metrics);
    TH_RUN(&t, test_loop_exact);
    TH_RUN(&t, test_loop_analytic);
    TH_RUN(&t, test_loop_superposition);
    TH_RUN(&t, test_loop_limits);
    TH_RUN(&t, test_loop_bad);
    TH_RUN(&t, test_skydiver);
    return th_done(&t);
}
