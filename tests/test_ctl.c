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
    /* disabled limits */
    ctl_limit_init(&l, INFINITY, INFINITY);
    TH_NEAR(t, ctl_limit_apply(&l, 0, -100, dt), -100, 0);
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
}

int main(void)
{
    th_state t = TH_INIT("test_ctl");
    TH_RUN(&t, test_limits);
    TH_RUN(&t, test_hold);
    return th_done(&t);
}
