/* trim.c - the trimmed operating point (see trim.h). */
#include "trim.h"

#include <math.h>
#include <string.h>

/* The trim holds a fixed pose (ctx: SK_NDOF angles). */
static void hold_cb(void *ctx, double t, double q[SK_NDOF])
{
    (void)t;
    memcpy(q, ctx, SK_NDOF * sizeof *q);
}

/* Trim neutral + pattern(alpha); returns the residual yaw rate. */
static int trim_at(const body_model *body, const double neutral[SK_NDOF],
                   const pose_pattern *pattern, double alpha, double trim_s,
                   double trim_dt, double pose[SK_NDOF], dyn_sim *sim,
                   dyn_trim_report *rep, bf_err *e)
{
    memcpy(pose, neutral, SK_NDOF * sizeof *pose);
    if (alpha != 0)
        pose_pattern_apply(pattern, alpha, pose);
    dyn_init(sim, body, hold_cb, pose, trim_dt);
    return dyn_trim(sim, trim_s, rep, e);
}

int trim_operating_point(const body_model *body,
                         const double neutral[SK_NDOF],
                         const pose_pattern *pattern, double trim_s,
                         double trim_dt, double max_offset,
                         double pose0[SK_NDOF], dyn_sim *trimmed,
                         dyn_trim_report *report, trim_point *op, bf_err *e)
{
    enum { MAX_TRIMS = TRIM_MAX_TRIMS };
    double pose[SK_NDOF];
    dyn_sim sim;
    dyn_trim_report rep;
    memset(op, 0, sizeof *op);
    if (trim_at(body, neutral, pattern, 0, trim_s, trim_dt, pose0, trimmed,
                report, e))
        return e->code;
    op->yaw_rate_neutral = op->yaw_rate = report->residual_yaw_rate;
    if (!(max_offset > 0) || fabs(op->yaw_rate) < TRIM_YAW_TOL)
        return 0;
    /* secant on r(alpha), the residual yaw rate after the trim; regula
     * falsi (Illinois) once a sign change is bracketed */
    op->searched = 1;
    double a0 = 0, r0 = op->yaw_rate, a1 = 0.02 * max_offset, r1;
    double best_r = r0, lo = NAN, hi = NAN, rlo = 0, rhi = 0;
    for (int k = 0; k < MAX_TRIMS; k++) {
        a1 = fmax(-max_offset, fmin(max_offset, a1));
        if (trim_at(body, neutral, pattern, a1, trim_s, trim_dt, pose, &sim,
                    &rep, e))
            return e->code;
        op->trims++;
        r1 = rep.residual_yaw_rate;
        if (!isfinite(r1))
            break;
        if (fabs(r1) < fabs(best_r)) {
            best_r = r1;
            if (fabs(r1) < TRIM_YAW_TOL) {
                op->converged = 1;
                op->offset = a1;
                op->yaw_rate = r1;
                memcpy(pose0, pose, sizeof pose);
                *trimmed = sim;
                dyn_set_pose(trimmed, hold_cb, pose0); /* the copy holds
                                                          its own pose */
                *report = rep;
                return 0;
            }
        }
        /* keep a bracket [lo, hi] with r(lo) < 0 < r(hi) once seen; the
         * end kept is weighted down (Illinois) so the bracket shrinks */
        if ((r0 < 0) != (r1 < 0) || isfinite(lo)) {
            double ar = r1 < 0 ? a1 : a0, rr = r1 < 0 ? r1 : r0;
            double ah = r1 < 0 ? a0 : a1, rh = r1 < 0 ? r0 : r1;
            if (!isfinite(lo)) {
                lo = ar, rlo = rr, hi = ah, rhi = rh;
            } else if (r1 < 0) {
                lo = a1, rlo = r1, rhi *= 0.5;
            } else {
                hi = a1, rhi = r1, rlo *= 0.5;
            }
            a0 = a1, r0 = r1;
            a1 = lo - rlo * (hi - lo) / (rhi - rlo);
        } else {
            double slope = (r1 - r0) / (a1 - a0);
            a0 = a1, r0 = r1;
            if (!(fabs(slope) > 1e-9))
                break;
            a1 = a1 - r1 / slope;
        }
        if (fabs(a1) > max_offset && fabs(a0) >= max_offset)
            break; /* the root lies beyond the bound */
    }
    return 0; /* not converged: the neutral as it is (op->converged = 0) */
}

