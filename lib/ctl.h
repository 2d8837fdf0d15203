/*
 * ctl.h - small building blocks of the skydiver's controllers (prefix
 * ctl_): the control law of one channel (paper Eq. 13 and 16), actuation
 * limits on a pattern angle and its rate (paper Eq. 15), and first-order-hold command shaping so that a controller updated once
 * per integration step drives the pose smoothly within the step (the pose
 * callback of dyn.h must be smooth in t during a step).
 */
#ifndef BF_CTL_H
#define BF_CTL_H

/* The command of one channel (Eq. 13 and 16): kp (ref - y) + kf ref +
 * kd dref, where ref is the yaw-rate reference (rad/s), y the sensed yaw
 * rate (rad/s) and dref the reference's time derivative (rad/s^2); the
 * gains are rad of pattern angle per rad/s (kp, kf) and per rad/s^2
 * (kd).  The same law drives track.h's loop and synth's skydiver. */
double ctl_law(double kp, double kf, double kd, double ref, double y, double dref);

/* Limits on one channel: |alpha| <= angle (rad), |d alpha/dt| <= rate
 * (rad/s).  INFINITY disables a limit.  Counters say how often each bound
 * was active. */
typedef struct ctl_limit {
    double angle, rate;
    long n_updates, n_angle_sat, n_rate_sat, n_any_sat;
} ctl_limit;

void ctl_limit_init(ctl_limit *l, double angle, double rate);

/* The next command: `want` clipped so that it moves from `prev` by at most
 * rate * dt and stays within +-angle.  Updates the counters. */
double ctl_limit_apply(ctl_limit *l, double prev, double want, double dt);

/* Fraction of updates (0..1) in which either bound was active. */
double ctl_limit_saturation(const ctl_limit *l);

/* First-order hold of a channel over one step [t0, t0 + dt]: the value
 * ramps from a0 to a1.  ctl_hold_eval(h, t) = a0 + (a1 - a0) (t - t0) / dt,
 * the ramp's line, NOT clamped to the step: dyn.h takes joint rates by
 * central differences at t +- rate_h, which straddle the ends of the step,
 * and the line gives them the step's own slope there (a clamped hold
 * would halve it).  dt <= 0: a1. */
typedef struct ctl_hold {
    double t0, dt, a0, a1;
} ctl_hold;

void ctl_hold_set(ctl_hold *h, double t0, double dt, double a0, double a1);
double ctl_hold_eval(const ctl_hold *h, double t);

#endif
