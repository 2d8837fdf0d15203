/* test_trim.c - the trimmed operating point (lib/trim.c, model.md 4).
 * The box pose is symmetric, so its trim ends with no yaw rate (test_dyn
 * checks that to 1e-15).  A neutral pose moved off it along a pattern P,
 * box + c P, keeps turning; the operating point along P must then be
 * alpha_0 = -c, which brings the pose back to the box: an answer known
 * without the simulator. */
#include "harness.h"
#include "bf.h"
#include "trim.h"

/* An asymmetric pattern: the right arm swept forward, the left leg
 * spread (it banks the body and turns it). */
static void pattern(pose_pattern *p)
{
    memset(p, 0, sizeof *p);
    p->v[3 * SK_R_SHOULDER + 2] = 0.6;
    p->v[3 * SK_L_HIP + 1] = 0.8;
}

static void test_finds_the_symmetric_pose(th_state *t)
{
    static body_model b;
    static dyn_sim trimmed;
    double neutral[SK_NDOF], pose0[SK_NDOF], box[SK_NDOF];
    pose_pattern p;
    dyn_trim_report rep;
    trim_point op;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    pattern(&p);
    sk_box_pose(box);
    for (int i = 0; i < 2; i++) {
        const double c = i ? -0.04 : 0.06;
        for (int k = 0; k < SK_NDOF; k++)
            neutral[k] = box[k] + c * p.v[k];
        TH_EQ(t, trim_operating_point(&b, neutral, &p, 20.0, 1.0 / 240, 0.3,
                                      pose0, &trimmed, &rep, &op, &e), 0);
        printf("  neutral = box %+.2f P: residual yaw rate %.4f rad/s; "
               "alpha_0 %.5f after %d trims, residual %.1e rad/s\n", c,
               op.yaw_rate_neutral, op.offset, op.trims, op.yaw_rate);
        TH_CHECK(t, fabs(op.yaw_rate_neutral) > 10 * TRIM_YAW_TOL);
        TH_CHECK(t, op.searched);
        TH_CHECK(t, op.converged);
        TH_CHECK(t, op.trims >= 1 && op.trims <= 12);
        TH_CHECK(t, fabs(op.yaw_rate) < TRIM_YAW_TOL);
        TH_NEAR(t, rep.residual_yaw_rate, op.yaw_rate, 0);
        /* the root: |alpha_0 + c| <= TRIM_YAW_TOL / |dr/dalpha| */
        double slope = op.yaw_rate_neutral / c;
        TH_NEAR(t, op.offset, -c, 1.5 * TRIM_YAW_TOL / fabs(slope));
        double worst = 0;
        for (int k = 0; k < SK_NDOF; k++)
            worst = fmax(worst, fabs(pose0[k] - (neutral[k] +
                                                 op.offset * p.v[k])));
        TH_CHECK(t, worst < 1e-15);
        /* the state returned is that of the trimmed operating pose: its
         * pose callback holds pose0, and it does not turn */
        double q[SK_NDOF];
        trimmed.pose(trimmed.ctx, 0, q);
        TH_CHECK(t, memcmp(q, pose0, sizeof q) == 0);
        dyn_out o;
        dyn_output(&trimmed, &o);
        TH_CHECK(t, fabs(o.yaw_rate) < TRIM_YAW_TOL);
    }
}

/* max_offset = 0: no search; a bound short of the root: no convergence,
 * the neutral kept; a pose that does not turn: nothing to search. */
static void test_no_search(th_state *t)
{
    static body_model b;
    static dyn_sim trimmed;
    double neutral[SK_NDOF], pose0[SK_NDOF];
    pose_pattern p;
    dyn_trim_report rep;
    trim_point op;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    pattern(&p);
    sk_box_pose(neutral);
    for (int k = 0; k < SK_NDOF; k++)
        neutral[k] += 0.06 * p.v[k];
    for (int i = 0; i < 2; i++) {
        double bound = i ? 0.02 : 0; /* the root is at -0.06 */
        TH_EQ(t, trim_operating_point(&b, neutral, &p, 20.0, 1.0 / 240,
                                      bound, pose0, &trimmed, &rep, &op, &e),
              0);
        TH_EQ(t, op.searched, i);
        TH_EQ(t, op.converged, 0);
        TH_NEAR(t, op.offset, 0, 0);
        TH_NEAR(t, op.yaw_rate, op.yaw_rate_neutral, 0);
        TH_CHECK(t, memcmp(pose0, neutral, sizeof pose0) == 0);
        TH_NEAR(t, rep.residual_yaw_rate, op.yaw_rate_neutral, 0);
    }
    sk_box_pose(neutral);
    TH_EQ(t, trim_operating_point(&b, neutral, &p, 20.0, 1.0 / 240, 0.3,
                                  pose0, &trimmed, &rep, &op, &e), 0);
    TH_EQ(t, op.searched, 0);
    TH_EQ(t, op.trims, 0);
    TH_CHECK(t, fabs(op.yaw_rate) < 1e-12);
}

int main(void)
{
    th_state t = TH_INIT("test_trim");
    TH_RUN(&t, test_finds_the_symmetric_pose);
    TH_RUN(&t, test_no_search);
    return th_done(&t);
}
