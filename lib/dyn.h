/*
 * dyn.h - equations of motion, aerodynamics and the integrator
 * (prefix dyn_), model.md sections 4 and 5.
 *
 * The simulator is driven by a pose callback that gives the 45 joint
 * angles at any time t (the pose program, or a controller's output).  It
 * is called at the RK4 stages (and at t +- h for central-difference
 * rates), so it must be a smooth, pure function of t during one step; a
 * controller changes its output only between dyn_step() calls.
 *
 *     dyn_sim sim;
 *     dyn_init(&sim, &body, pose_cb, ctx, dt);
 *     dyn_trim(&sim, 20.0, &trim, &e);     // settle in the t=0 pose
 *     for (k = 0; k < n; k++) { dyn_step(&sim); dyn_output(&sim, &out); }
 */
#ifndef BF_DYN_H
#define BF_DYN_H

#include "bf.h"
#include "body.h"

typedef void (*dyn_pose_fn)(void *ctx, double t, double q[SK_NDOF]);

/* State (model.md 4): CG position and velocity (inertial, m, m/s),
 * attitude q_IB (B -> inertial), angular momentum about the CG
 * (inertial, kg m^2/s), and time. */
typedef struct dyn_state {
    double t;
    double p[3], v[3];
    double q[4];
    double H[3];
} dyn_state;

typedef struct dyn_sim {
    const body_model *body;
    dyn_pose_fn pose;
    void *ctx;
    double dt;            /* s */
    double wind[3];       /* inertial wind (m/s); tunnel = (0,0,0) with
                             the body falling, see dyn_init */
    double gravity[3];    /* (0, 0, -g); zeroed for vacuum tests */
    int aero;             /* 0 = vacuum (rho ignored) */
    dyn_state s;
    long rhs_evals;       /* right-hand-side evaluations so far */
} dyn_sim;

/* Outputs at the current state. */
typedef struct dyn_out {
    double t;
    double p[3], v[3], q[4];
    double w_body[3];     /* body angular velocity, B axes (rad/s) */
    double w_inertial[3]; /* the same in inertial axes */
    double yaw_rate;      /* inertial z of the angular velocity (rad/s),
                             model.md 2 */
    double heading;       /* azimuth of B's Z axis, unwrapped (rad) */
    double fall_rate;     /* -v_z (m/s) */
    double alpha, beta;   /* body (pelvis) angle of attack / sideslip (rad) */
    double cg_B[3];       /* CG in B */
} dyn_out;

/* Set up a simulation at rest, belly-to-earth (B's Y axis pointing down),
 * heading 0, falling at the analytic terminal speed of the t = 0 pose.
 * dt > 0. */
void dyn_init(dyn_sim *sim, const body_model *body, dyn_pose_fn pose,
              void *ctx, double dt);

/* One RK4 step of dt; renormalises q. */
void dyn_step(dyn_sim *sim);

/* Outputs of the current state (heading unwrapped against the previous
 * call: call once per step). */
void dyn_output(dyn_sim *sim, dyn_out *out);

/* Trim report. */
typedef struct dyn_trim_report {
    int settled;          /* 1 if rates and accelerations fell below the
                             tolerances */
    double residual_rate; /* |w| at the end (rad/s) */
    double residual_accel;/* |dv/dt| at the end (m/s^2) */
    double fall_rate;     /* m/s */
} dyn_trim_report;

/* Hold the pose of t = 0 for `seconds`, then reset time, horizontal
 * position and heading to 0 (model.md 4).  Returns 0 even when not
 * settled; report->settled says so and the caller reports it. */
int dyn_trim(dyn_sim *sim, double seconds, dyn_trim_report *report,
             bf_err *e);

/* Aerodynamic force and moment about the CG (B axes) for a state and
 * mass properties; exposed for tests and diagnostics (model.md 5). */
void dyn_aero(const dyn_sim *sim, const dyn_state *st,
              const body_props *bp, const double w_B[3], double F_B[3],
              double M_B[3]);

#endif
