/*
 * skyplant.h - the skydiver as a plant for frequency responses and step
 * responses (prefix skp_): input = the angle of a movement pattern added to
 * the neutral pose (paper Eq. 4, pose(t) = N_pose + alpha(t) PC), output =
 * one state variable of the simulator (yaw rate by default).  Implements
 * the fr_plant interface of freq.h: every run starts from the same state,
 * the operating point trimmed once (model.md 4), and owns its own dyn_sim,
 * so runs go in parallel.
 *
 * The operating point (trim.h): the plant is linearised around the
 * trimmed operating pose pose_0 = neutral + pattern(alpha_0), and the
 * input moves the pose from there: pose(t) = pose_0 + pattern(alpha(t)).
 */
#ifndef BF_SKYPLANT_H
#define BF_SKYPLANT_H

#include "bf.h"
#include "body.h"
#include "dyn.h"
#include "freq.h"
#include "pose.h"
#include "skel.h"
#include "trim.h"

/* The output of the plant. */
enum skp_output {
    SKP_YAW_RATE,       /* inertial z of the angular velocity (rad/s) */
    SKP_ROLL_RATE,      /* body Z (cranial) angular velocity (rad/s) */
    SKP_PITCH_RATE,     /* body X (lateral) angular velocity (rad/s) */
    SKP_FALL_RATE,      /* -v_z (m/s) */
    SKP_FORWARD_VEL,    /* horizontal velocity along the heading (m/s) */
    SKP_LATERAL_VEL,    /* horizontal velocity to the left of it (m/s) */
    SKP_HORIZ_SPEED,    /* |horizontal velocity| (m/s; not linear) */
    SKP_BODY_YAW_RATE,  /* whole-body (locked) yaw rate, z of I^-1 H (rad/s) */
    SKP_N_OUTPUTS
};

/* Config names of the outputs (NULL-terminated, enum order) and their
 * units ("rad/s", "m/s"). */
extern const char *const skp_output_names[];
const char *skp_output_units(int output);

typedef struct skp_plant {
    body_model body;             /* a copy: its momentum formulation
                                    (model.md 4) is every run's */
    double neutral[SK_NDOF];     /* the neutral pose asked for (rad) */
    double pose0[SK_NDOF];       /* the operating pose runs start from:
                                    neutral + pattern(op.offset) */
    trim_point op;
    pose_pattern pattern;
    pose_pattern trim_pattern;   /* the pattern the operating point moves
                                    along: pose0 = neutral +
                                    trim_pattern(op.offset) */
    int output;                  /* enum skp_output */
    dyn_sim trimmed;             /* the neutral pose after the trim */
    dyn_trim_report trim;
    double trim_seconds;
    fr_plant fr;                 /* the interface; fr.ctx = this plant */
} skp_plant;

/* Build the plant and trim its operating point (trim_operating_point with
 * max_offset along trim_pattern, NULL = the plant's own pattern; 0 =
 * linearise around the neutral as it is) for trim_s seconds at step
 * trim_dt; runs fly pose0 + alpha(t) pattern; body is copied (a caller overriding its
 * momentum formulation passes an edited copy, as sim and track do).
 * dt_max: the coarsest integration step sweeps try (s).  A trim that does
 * not settle is not an error: p->trim.settled says so.  Do not copy the
 * plant after init (fr.ctx points into it). */
int skp_init(skp_plant *p, const body_model *body,
             const double neutral[SK_NDOF], const pose_pattern *pattern,
             const pose_pattern *trim_pattern, int output, double trim_s,
             double trim_dt, double max_offset, double dt_max, bf_err *e);

#endif
