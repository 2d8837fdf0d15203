/*
 * trim.h - the trimmed operating point of a pose and a pattern (prefix
 * trim_), model.md 4.
 *
 * A plant's response, and a tracking loop's start, are a linearisation
 * around a trimmed flight.  The mean pose of a turning session is rarely
 * symmetric, so the recorded neutral pose usually keeps turning slowly
 * after the trim ("trim not settled").  The operating pose
 *     pose_0 = neutral + pattern(alpha_0)
 * moves it along the plant's own pattern to the angle alpha_0 at which
 * the trim ends with zero yaw rate; skyplant (freqresp) and track fly
 * from there.
 */
#ifndef BF_TRIM_H
#define BF_TRIM_H

#include "bf.h"
#include "body.h"
#include "dyn.h"
#include "pose.h"
#include "skel.h"

/* Residual yaw rate below which an operating point counts as trimmed
 * (rad/s): half the trim's rate tolerance (dyn.h). */
#define TRIM_YAW_TOL (0.5 * DYN_TRIM_RATE_TOL)

/* Trims the search of trim_operating_point flies at most (after the
 * first, of the neutral): for the work limits of the stages (bf.h). */
#define TRIM_MAX_TRIMS 12

/* How the operating point was found. */
typedef struct trim_point {
    double offset;           /* alpha_0 (rad); 0 = the neutral as it is */
    int searched;            /* 1 if the neutral kept turning and alpha_0
                                was searched for */
    int converged;           /* |residual yaw rate| < TRIM_YAW_TOL at
                                alpha_0 */
    int trims;               /* trims flown in the search */
    double yaw_rate_neutral; /* residual yaw rate of the neutral (rad/s) */
    double yaw_rate;         /* ... of the operating pose (rad/s) */
} trim_point;

/* Trim the operating point: fly the trim of `neutral` (trim_s seconds at
 * step trim_dt, model.md 4); when its residual yaw rate is at least
 * TRIM_YAW_TOL, search alpha_0 in [-max_offset, max_offset] by the
 * secant method, safeguarded by regula falsi once a sign change is
 * bracketed (at most 12 trims), for the pose neutral + pattern(alpha_0)
 * whose trim ends with zero yaw rate.  Writes the operating pose to
 * `pose0`, its trimmed state to *trimmed (dyn_init'ed on body, which must
 * outlive it, with a callback holding pose0: give it its own with
 * dyn_set_pose or dyn_continue before stepping), the trim report to *report and the search to *op.  A search
 * that does not converge keeps alpha_0 = 0 (the neutral, op->converged =
 * 0).  max_offset = 0 skips the search.  Returns 0 or the trim's error. */
int trim_operating_point(const body_model *body,
                         const double neutral[SK_NDOF],
                         const pose_pattern *pattern, double trim_s,
                         double trim_dt, double max_offset,
                         double pose0[SK_NDOF], dyn_sim *trimmed,
                         dyn_trim_report *report, trim_point *op, bf_err *e);

#endif
