/*
 * dyn.h - equations of motion, aerodynamics and the integrator
 * (prefix dyn_), model.md sections 4 and 5.
 *
 * The simulator is driven by a pose callback that gives the 45 joint
 * angles at any time t (the pose program, or a controller's output).  It
 * is called at the RK4 stages (and at t +- rate_h for central-difference
 * rates), so it must be a smooth, pure function of t during one step; a
 * controller changes its output only between dyn_step() calls.
 *
 *     dyn_sim sim;
 *     dyn_init(&sim, &body, pose_cb, ctx, dt);
 *     dyn_trim(&sim, 20.0, &trim, &e);     // settle in the t=0 pose
 *     for (k = 0; k < n; k++) { dyn_step(&sim); dyn_output(&sim, &out); }
 *
 * Cost: per step the pose (with its rate) is composed at t + dt/2 and
 * t + dt only (stages 2 and 3 share a time; stage 1 reuses the previous
 * step's end whenever the callback returns the same angles and rates),
 * and the aerodynamics are evaluated at the 4 stages.  dyn_sim is a plain
 * struct (about 14 kB, no heap); a step allocates nothing.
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

/* Mass properties cached per pose (internal to dyn.c; see dyn_step). */
typedef struct dyn_props_slot {
    int valid;
    long used;                 /* step counter of the last use (LRU) */
    double q[SK_NDOF], qd[SK_NDOF];
    body_props bp;
} dyn_props_slot;

enum { DYN_NSLOT = 3 };

typedef struct dyn_sim {
    const body_model *body;
    dyn_pose_fn pose;
    void *ctx;
    double dt;            /* s */
    double wind[3];       /* inertial wind (m/s); tunnel = (0,0,0) with
                             the body falling, see dyn_init */
    double gravity[3];    /* (0, 0, -g); zeroed for vacuum tests */
    int aero;             /* 0 = vacuum (rho ignored) */
    int momentum;         /* enum body_momentum: the body's after
                             dyn_init (model.md 4; see body.h) */
    dyn_state s;
    long rhs_evals;       /* right-hand-side evaluations so far */
    /* Added: */
    double rate_h;        /* half-step of the central differences of the
                             pose callback for joint rates (s); default
                             1e-5 */
    long props_evals;     /* pose compositions (body_mass_props) so far */
    /* internal: */
    int hold;             /* trim: pose frozen at hold_q, rates 0 */
    double hold_q[SK_NDOF];
    double heading_prev;  /* unwrapping state of dyn_output */
    double end_t;         /* time of the last step's end ... */
    int end_slot;         /* ... and the slot of its pose (-1: none) */
    long nuse;
    dyn_props_slot slot[DYN_NSLOT];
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
    double alpha, beta;   /* body (pelvis) angle of attack / sideslip (rad):
                             with e the pelvis' direction of motion through
                             the air in B, alpha = atan2(e_Z, e_Y) (> 0:
                             moving head-first), beta = asin(e_X) (> 0:
                             moving toward the right side) */
    double cg_B[3];       /* CG in B */
    /* Added: */
    double pitch_rate, roll_rate; /* w_body X (lateral) and Z (cranial) */
    double horiz_speed;   /* |(v_x, v_y)| (m/s) */
    double yaw_rate_body; /* inertial z of the whole body's angular
                             velocity I^-1 H (rad/s): the locked-body rate,
                             without the pelvis' counter-rotation to limb
                             motion (the h_rel term of model.md 4); equal
                             to yaw_rate under BODY_MOMENTUM_RIGID */
} dyn_out;

/* Set up a simulation at rest, belly-to-earth (B's Y axis pointing down,
 * B's Z axis north), heading 0, H = 0, falling at the analytic terminal
 * speed of the t = 0 pose: V = sqrt(2 M g / (rho C_D A)), A its exposed
 * area from below (body_exposed_area; 0 if rho C_D A = 0).  dt > 0. */
void dyn_init(dyn_sim *sim, const body_model *body, dyn_pose_fn pose,
              void *ctx, double dt);

/* Put the simulation at time t in a measured state (a replay window that
 * restarts from the recording, issue 12): CG position p and velocity v
 * (inertial, through the air), attitude q (normalised here) and body
 * angular velocity w_B (B axes, rad/s).  The angular momentum follows from
 * the pose at t (model.md 4): H = R (I w_B + h_rel) under the full
 * formulation, R I w_B under rigid, so dyn_output then gives back w_B.
 * The heading unwrapping restarts at q's heading. */
void dyn_set_state(dyn_sim *sim, double t, const double p[3],
                   const double v[3], const double q[4], const double w_B[3]);

/* Drive the simulation from now on by pose(ctx, t), keeping its state (a
 * controller taking over from a trim).  For a smooth continuation the new
 * callback gives the current pose at sim->s.t. */
void dyn_set_pose(dyn_sim *sim, dyn_pose_fn pose, void *ctx);

/* Start sim as a copy of `from` (state, time, body, settings and pose
 * caches: a trimmed state flown again without trimming again), driven by
 * pose(ctx, t) at step dt > 0, its cost counters (rhs_evals, props_evals)
 * at 0.  The copy shares nothing with `from` but the body. */
void dyn_continue(dyn_sim *sim, const dyn_sim *from, dyn_pose_fn pose,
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
    /* Added: */
    double residual_yaw_rate; /* inertial z of w at the end (rad/s) */
    double tilt;          /* angle of B's Y axis from the downward
                             vertical at the end (rad) */
} dyn_trim_report;

/* Trim tolerances (dyn_trim): settled when |w| < DYN_TRIM_RATE_TOL and
 * |dv/dt| < DYN_TRIM_ACCEL_TOL.  The slowest mode of the default box pose
 * is the build-up of its horizontal drift (time constant about 6 s): after
 * the default 20 s |dv/dt| is about 0.03 m/s^2 and |w| 5e-4 rad/s, while a
 * pose that keeps turning or tumbling has |w| of 0.1 rad/s and more. */
#define DYN_TRIM_RATE_TOL 2e-3   /* rad/s */
#define DYN_TRIM_ACCEL_TOL 5e-2  /* m/s^2 */

/* Hold the pose of t = 0 for `seconds`, then reset time, horizontal
 * position and heading to 0 (model.md 4).  Returns 0 even when not
 * settled; report->settled says so and the caller reports it.  seconds
 * must be >= 0 and finite (else BF_EX_USAGE). */
int dyn_trim(dyn_sim *sim, double seconds, dyn_trim_report *report,
             bf_err *e);

/* Aerodynamic force and moment about the CG (B axes) for a state and
 * mass properties; exposed for tests and diagnostics (model.md 5).
 * Zero when sim->aero is 0. */
void dyn_aero(const dyn_sim *sim, const dyn_state *st,
              const body_props *bp, const double w_B[3], double F_B[3],
              double M_B[3]);

/* Per-segment view of the current state (animation, diagnostics). */
typedef struct dyn_segments {
    double pos[SK_NSEG][3];   /* proximal joint centre, inertial (m) */
    double cg[SK_NSEG][3];    /* segment CG, inertial (m) */
    double R[SK_NSEG][9];     /* segment frame -> inertial */
    double speed[SK_NSEG];    /* V_k through the air (m/s) */
    double e[SK_NSEG][3];     /* direction of motion through the air,
                                 segment axes (direction cosines) */
    double alpha[SK_NSEG];    /* atan2(e_Z, e_Y) (rad) */
    double beta[SK_NSEG];     /* asin(e_X) (rad) */
} dyn_segments;

void dyn_segment_view(dyn_sim *sim, dyn_segments *out);

/* Benchmark (for a bench program): run `seconds` of simulated time at
 * step dt from dyn_init (no trim), with dyn_output every step, and time
 * it on the CPU clock of the calling thread. */
typedef struct dyn_bench_result {
    long steps, rhs_evals, props_evals;
    double cpu_s;             /* CPU seconds of the run */
    double rhs_per_s;         /* RHS evaluations per CPU second */
    double realtime_factor;   /* simulated seconds per CPU second */
} dyn_bench_result;

void dyn_bench(const body_model *body, dyn_pose_fn pose, void *ctx,
               double seconds, double dt, dyn_bench_result *out);

#endif
