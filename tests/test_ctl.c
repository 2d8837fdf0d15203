/* test_ctl.c - actuation limits (Eq. 15) and first-order holds. */
#include "ctl.h"
#include "harness.h"

static void test_limits(th_state *t)
{
    ctl_limit l;
    ctl_limit_init(&l, 1.5, 3.5);
    double a = 0, dt = 1.0 / 240;
    /* a step request far beyond both limits: ramps at 3.5 rad/s, stops at
     * 1.5 rad */
    for (int k = 0; k < 240; k++) {
        double next = ctl_limit_apply(&l, a, 10.0, dt);
        TH_CHECK(t, fabs(next - a) <= 3.5 * dt + 1e-15);
        TH_CHECK(t, fabs(next) <= 1.5);
        a = next;
    }
    TH_NEAR(t, a, 1.5, 1e-12);
    TH_NEAR(t, ctl_limit_saturation(&l), 1.0, 1e-12);
    /* within limits: passes through, no saturation counted */
    ctl_limit_init(&l, 1.5, 3.5);
    TH_NEAR(t, ctl_limit_apply(&l, 0.2, 0.21, dt), 0.21, 0);
    TH_NEAR(t, ctl_limit_saturation(&l), 0.0, 0);
    /* the same downwards: ramps at -3.5 rad/s, stops at -1.5 rad */
    ctl_limit_init(&l, 1.5, 3.5);
    a = 0;
    for (int k = 0; k < 240; k++) {
        double next = ctl_limit_apply(&l, a, -10.0, dt);
        TH_NEAR(t, next, fmax(-1.5, -3.5 * dt * (k + 1)), 1e-12);
        a = next;
    }
    /* Eq. 15 as a formula: clamp the request to +-angle, then to
     * prev +- rate dt; odd in (prev, want); the counters count each kind
     * of saturation */
    unsigned long long x = 0x5DEECE66DULL;
    int n_a = 0, n_r = 0, n_any = 0;
    ctl_limit_init(&l, 0.8, 2.0);
    ctl_limit m;
    ctl_limit_init(&m, 0.8, 2.0);
    double worst = 0;
    for (int k = 0; k < 1000; k++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double prev = (double)(x % 1601) / 1000 - 0.8;
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double want = (double)(x % 4001) / 1000 - 2.0, step = 2.0 * 0.05;
        double c = fmin(0.8, fmax(-0.8, want));
        int sa = c != want;
        double r = fmin(prev + step, fmax(prev - step, c));
        int sr = r != c;
        n_a += sa, n_r += sr, n_any += sa || sr;
        worst = fmax(worst, fabs(ctl_limit_apply(&l, prev, want, 0.05) - r));
        worst = fmax(worst, fabs(ctl_limit_apply(&m, -prev, -want, 0.05) + r));
    }
    TH_NEAR(t, worst, 0, 1e-15);
    TH_EQ(t, l.n_updates, 1000);
    TH_EQ(t, l.n_angle_sat, n_a);
    TH_EQ(t, l.n_rate_sat, n_r);
    TH_EQ(t, l.n_any_sat, n_any);
    TH_NEAR(t, ctl_limit_saturation(&l), n_any / 1000.0, 1e-15);
    TH_CHECK(t, n_a > 100 && n_r > 100 && n_any < n_a + n_r); /* all kinds */
    /* disabled limits */
    ctl_limit_init(&l, INFINITY, INFINITY);
    TH_NEAR(t, ctl_limit_apply(&l, 0, -100, dt), -100, 0);
}

/* Eq. 13 with the paper's PC1 gains (kp 2.5, kf 0.15) and Eq. 16's
 * feed-forward (kd 0.16): each term alone, then all three. */
static void test_law(th_state *t)
{
    TH_NEAR(t, ctl_law(2.5, 0, 0, 3.5, 3.0, 0), 1.25, 1e-15);   /* kp (ref - y) */
    TH_NEAR(t, ctl_law(0, 0.15, 0, 3.5, 3.0, 0), 0.525, 1e-15); /* kf ref */
    TH_NEAR(t, ctl_law(0, 0, 0.16, 3.5, 3.0, -2), -0.32, 1e-15); /* kd dref */
    TH_NEAR(t, ctl_law(2.5, 0.15, 0.16, 3.5, 3.0, -2), 1.25 + 0.525 - 0.32, 1e-14);
    TH_NEAR(t, ctl_law(2.5, 0.15, 0.16, 0, 0, 0), 0, 0);         /* at rest: no command */
}

static void test_hold(th_state *t)
{
    ctl_hold h;
    ctl_hold_set(&h, 1.0, 0.5, 2.0, 4.0);
    TH_NEAR(t, ctl_hold_eval(&h, 1.0), 2.0, 0);
    TH_NEAR(t, ctl_hold_eval(&h, 1.25), 3.0, 1e-15);
    TH_NEAR(t, ctl_hold_eval(&h, 1.5), 4.0, 0);
    /* linear just outside the step: central differences at its ends see
     * the slope */
    TH_NEAR(t, (ctl_hold_eval(&h, 1.5 + 1e-5) - ctl_hold_eval(&h, 1.5 - 1e-5)) / 2e-5, 4.0, 1e-6);
    TH_NEAR(t, (ctl_hold_eval(&h, 1.0 + 1e-5) - ctl_hold_eval(&h, 1.0 - 1e-5)) / 2e-5, 4.0, 1e-6);
    /* not clamped (ctl.h): the line a step beyond the end */
    TH_NEAR(t, ctl_hold_eval(&h, 2.0), 6.0, 1e-15);
    TH_NEAR(t, ctl_hold_eval(&h, 0.5), 0.0, 1e-15);
    /* an empty step holds the new value */
    ctl_hold_set(&h, 1.0, 0.0, 2.0, 4.0);
    TH_NEAR(t, ctl_hold_eval(&h, 7.0), 4.0, 0);
}

int main(void)
{
    th_state t = TH_INIT("test_ctl");
    TH_RUN(&t, test_limits);
    TH_RUN(&t, test_law);
    TH_RUN(&t, test_hold);
    return th_done(&t);
}
