/*
 * synth - generate a realistic synthetic MVNX v4 recording of a
 * belly-to-earth wind-tunnel session (issue "Demo sessions"):
 *
 *   synth [options] OUT.mvnx
 *
 * The skydiver model (body.h, dyn.h) flies a sequence of 360-degree turns
 * left and right, held in the tunnel centre, by a closed-loop controller
 * acting through movement patterns: a turning pattern per turn (the
 * instructor uses one, the student several weaker ones), an optional
 * feedforward through a sign-switched pair (the elite's PC2/PC3, Eq. 17),
 * a fall-rate pattern, a stopping pattern and two position-holding
 * (anti-orbit) patterns, with physiological variability on every DOF and
 * sensor noise on the segment orientations.  The attitude written to the
 * file is the simulated one, so the yaw rate measured from the file is
 * physical.  Deterministic for a given seed.
 *
 * Each pattern's effect (yaw rate, fall rate, horizontal acceleration per
 * radian) is identified on the model first by short step simulations, so
 * the controllers need no hand-set signs.  Settings: section `synth` of the
 * config (--print-config lists them).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bf.h"
#include "body.h"
#include "cli.h"
#include "config.h"
#include "ctl.h"
#include "dyn.h"
#include "mvnxw.h"
#include "pose.h"
#include "posecfg.h"
#include "quat.h"
#include "session.h"
#include "skel.h"
#include "subject.h"

#define MAX_TURNING 12
#define N_SINES 5 /* sinusoids per DOF of physiological variability */

/* xorshift64* with Box-Muller: the generator's only randomness. */
typedef struct rng {
    unsigned long long s;
} rng;

static double rng_uniform(rng *r)
{
    r->s ^= r->s >> 12, r->s ^= r->s << 25, r->s ^= r->s >> 27;
    return ((r->s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static double rng_normal(rng *r)
{
    double u = rng_uniform(r), v = rng_uniform(r);
    return sqrt(-2 * log(u + 1e-300)) * cos(2 * BF_PI * v);
}

/* One step of an Ornstein-Uhlenbeck process of RMS sd (exact
 * discretisation): a = exp(-step / correlation time), b = sqrt(1 - a^2).
 * The sensor noise and the turbulence both drift this way. */
static double ou_next(double x, double a, double b, double sd, rng *r)
{
    return a * x + b * sd * rng_normal(r);
}

/* A pattern driven by a controller command with limits (Eq. 15). */
typedef struct channel {
    int used;
    double sum_a, sum_a2; /* sums of alpha and alpha^2 over the recording (for -v) */
    pose_pattern pat;
    ctl_limit lim;
    ctl_hold hold;
    double alpha;      /* pattern angle at the start of the current step
                          (actuator output) */
    double rate;       /* its rate (rad/s) */
    double gain_yaw;   /* identified: rad/s of yaw rate per rad */
    double gain_fall;  /* m/s of fall rate per rad */
    double gain_h[2];  /* horizontal acceleration per rad (fwd, left) */
} channel;

typedef struct turning {
    channel ch;
    double weight, kp, kff;
} turning;

typedef struct synth {
    /* settings */
    long seed;
    double duration, rate, trim_s;
    double turn_time, pause, heading_gain;
    int n_dirs;
    int dirs[16];            /* +1 left, -1 right, cycled */
    double ff_gain;          /* superposition feedforward of d(ref)/dt */
    double fall_gain, stop_gain, hold_kp, hold_kd;
    double var_amp, var_lo, var_hi, gain_spread;
    double noise_q, noise_p, noise_tau;
    double gust_h, gust_v, gust_tau; /* tunnel turbulence: RMS horizontal
                                        and vertical air velocity (m/s),
                                        correlation time (s) */
    double act_bw;           /* actuation bandwidth (Hz) */
    double lag;              /* s: the flown pose lags the recorded joint
                                angles (a model mismatch, issue 12) */
    double air_speed;        /* m/s, the tunnel's; 0 = the trim fall rate */
    double noise_state[SK_NXSENS][6]; /* rotation vector + position noise */
    const char *label;
    /* model */
    body_model body;
    dyn_sim sim;
    double neutral[SK_NDOF];
    int n_turning;
    turning turn[MAX_TURNING];
    channel ff, fall, stop, hold[2];
    double var_a[SK_NDOF][N_SINES], var_w[SK_NDOF][N_SINES], var_p[SK_NDOF][N_SINES];
    int variability_on;
    rng r;
    rng r_gust;              /* the turbulence's own stream, so that turning
                                it on leaves the rest of the file as it was */
    double gust[3];          /* current air velocity fluctuation (m/s) */
    double fall_ref;
    int hold_ok;             /* position holding is on */
    double H_inv[4];         /* inverse of the 2x2 map (hold.forward,
                                hold.side) -> horizontal acceleration */
    int n_chan;              /* every channel: the turning ones, then ff,
                                fall, stop, hold[0], hold[1] */
    channel *chan[MAX_TURNING + 5];
} synth;

/* Fill sy->chan once the turning patterns are known. */
static void index_channels(synth *sy)
{
    channel *rest[] = {&sy->ff, &sy->fall, &sy->stop, &sy->hold[0], &sy->hold[1]};
    sy->n_chan = 0;
    for (int i = 0; i < sy->n_turning; i++)
        sy->chan[sy->n_chan++] = &sy->turn[i].ch;
    for (size_t i = 0; i < BF_LEN(rest); i++)
        sy->chan[sy->n_chan++] = rest[i];
}

/* Channel i (0 .. n_chan - 1), or NULL past the last. */
static channel *all_channels(synth *sy, int i)
{
    return i < sy->n_chan ? sy->chan[i] : NULL;
}

/* dyn_pose_fn: neutral + sum of held commands x patterns + variability. */
static void synth_pose(void *ctx, double t, double q[SK_NDOF])
{
    synth *sy = ctx;
    memcpy(q, sy->neutral, sizeof sy->neutral);
    channel *c;
    for (int i = 0; (c = all_channels(sy, i)) != NULL; i++)
        if (c->used)
            pose_pattern_apply(&c->pat, ctl_hold_eval(&c->hold, t), q);
    if (sy->variability_on && t > 0) {
        /* faded in over the first 2 s so that the trim (t = 0) holds the
         * neutral pose and the recording starts smoothly */
        double u = t < 2 ? t / 2 : 1, fade = u * u * (3 - 2 * u);
        for (int k = 0; k < SK_NDOF; k++)
            for (int j = 0; j < N_SINES; j++)
                q[k] += fade * sy->var_a[k][j] * sin(sy->var_w[k][j] * t + sy->var_p[k][j]);
    }
}

/* --- settings -------------------------------------------------------- */

static int read_channel(cfg_sec *s, const char *key, const pose_env *env,
                        channel *c, double *gain, const char *gain_doc,
                        double def_gain, bf_err *e)
{
    if (cfg_kind(s, key) == CFG_ABSENT)
        return 0;
    cfg_sec *sub = cfg_sub(s, key, "");
    int rc = pose_parse_pattern(sub, "pattern", env, &c->pat, e);
    if (rc == 0 && gain)
        rc = cfg_double(sub, "gain", def_gain, -100, 100, gain_doc, gain, e);
    c->used = rc == 0;
    return rc;
}

static int read_settings(cli_stage *st, synth *sy, const pose_env *env)
{
    bf_err *e = &st->err;
    cfg_sec *s = cli_section(st);
    long rate;
    int rc = 0;
    const char *const dir_default[] = {"left", "right"};
    const char *const *dirs;
    size_t n_dirs;
    double lim_angle, lim_rate;

    if ((rc = cfg_int(s, "seed", 1, 0, 2147483647L, "random seed (same seed, same file)", &sy->seed, e)) ||
        (rc = cfg_double_gt(s, "duration", 120, 0, 7200, "recorded motion (s)", &sy->duration, e)) ||
        (rc = cfg_int(s, "rate", 240, 10, 1000, "frame rate (Hz)", &rate, e)) ||
        (rc = cfg_double(s, "trim", 20, 0, 600, "settling time before recording (s)", &sy->trim_s, e)) ||
        (rc = cfg_string(s, "label", "synthetic skydiver", "subject label in the file", &sy->label, e)))
        return rc;
    sy->rate = (double)rate;
    if ((rc = pose_parse_neutral(s, "neutral", env, sy->neutral, e)))
        return rc;

    cfg_sec *ref = cfg_sub(s, "turns", "the manoeuvre: alternating 360-degree turns");
    if ((rc = cfg_double_gt(ref, "time", 2.0, 0.2, 60, "duration of one 360-degree turn (s)", &sy->turn_time, e)) ||
        (rc = cfg_double(ref, "pause", 0.0, 0, 60, "pause between turns (s)", &sy->pause, e)) ||
        (rc = cfg_double(ref, "heading_gain", 1.0, 0, 20, "heading error feedback into the yaw-rate reference (1/s)", &sy->heading_gain, e)) ||
        (rc = cfg_strings(ref, "directions", dir_default, 2, "turn directions, cycled (left, right)", &dirs, &n_dirs, e)))
        return rc;
    if (n_dirs == 0 || n_dirs > BF_LEN(sy->dirs))
        return bf_fail(e, BF_EX_USAGE, "%s: synth.turns.directions: give 1 to %zu directions",
                       cfg_where(ref, "directions"), BF_LEN(sy->dirs));
    for (size_t i = 0; i < n_dirs; i++) {
        if (strcmp(dirs[i], "left") && strcmp(dirs[i], "right"))
            return bf_fail(e, BF_EX_USAGE, "%s: synth.turns.directions: '%s' is not left or right",
                           cfg_where(ref, "directions"), dirs[i]);
        sy->dirs[i] = strcmp(dirs[i], "left") == 0 ? 1 : -1;
    }
    sy->n_dirs = (int)n_dirs;

    cfg_sec *lim = cfg_sub(s, "limits", "actuation limits of every pattern (Eq. 15)");
    if ((rc = cfg_double_gt(lim, "angle", 1.5, 0, 10, "max |pattern angle| (rad)", &lim_angle, e)) ||
        (rc = cfg_double_gt(lim, "rate", 3.5, 0, 100, "max |pattern angle rate| (rad/s)", &lim_rate, e)))
        return rc;

    int n = cfg_seq_size(s, "turning", e);
    if (n < 0)
        return e->code;
    if (n < 1 || n > MAX_TURNING)
        return bf_fail(e, BF_EX_USAGE, "%s: synth.turning: give 1 to %d turning patterns",
                       cfg_where(s, "turning"), MAX_TURNING);
    for (int i = 0; i < n; i++) {
        cfg_sec *ts;
        turning *tu = &sy->turn[i];
        if ((rc = cfg_seq_entry(s, "turning", (size_t)i, &ts, e)) ||
            (rc = pose_parse_pattern(ts, "pattern", env, &tu->ch.pat, e)) ||
            (rc = cfg_double_gt(ts, "weight", 1, 0, 1e6, "share of the turns flown with this pattern", &tu->weight, e)) ||
            (rc = cfg_double(ts, "kp", 1.0, 0, 100, "proportional gain on the yaw-rate error (per identified plant gain)", &tu->kp, e)) ||
            (rc = cfg_double(ts, "kff", 1.0, 0, 100, "feedforward of the yaw-rate reference (per identified plant gain)", &tu->kff, e)))
            return rc;
        tu->ch.used = 1;
    }
    sy->n_turning = n;
    if ((rc = read_channel(s, "superposition", env, &sy->ff, &sy->ff_gain,
                           "feedforward of d(ref)/dt through the pattern (s, Eq. 16)", 0.16, e)) ||
        (rc = read_channel(s, "fall_rate", env, &sy->fall, &sy->fall_gain,
                           "fraction of the fall-rate error corrected per second", 0.5, e)) ||
        (rc = read_channel(s, "stop", env, &sy->stop, &sy->stop_gain,
                           "stopping pattern angle per rad/s^2 of reference deceleration", 0.05, e)))
        return rc;
    if (cfg_kind(s, "hold") != CFG_ABSENT) {
        cfg_sec *h = cfg_sub(s, "hold", "position holding in the tunnel centre");
        if ((rc = read_channel(h, "forward", env, &sy->hold[0], NULL, NULL, 0, e)) ||
            (rc = read_channel(h, "side", env, &sy->hold[1], NULL, NULL, 0, e)) ||
            (rc = cfg_double(h, "kp", 0.3, 0, 100, "position gain (1/s^2)", &sy->hold_kp, e)) ||
            (rc = cfg_double(h, "kd", 0.8, 0, 100, "velocity gain (1/s)", &sy->hold_kd, e)))
            return rc;
    }
    cfg_sec *v = cfg_sub(s, "variability", "physiological variability of every DOF");
    if ((rc = cfg_double(v, "amplitude", 1.0, 0, 20, "RMS per DOF (deg)", &sy->var_amp, e)) ||
        (rc = cfg_double_gt(v, "low", 0.05, 0, 50, "lowest frequency (Hz)", &sy->var_lo, e)) ||
        (rc = cfg_double_gt(v, "high", 1.0, 0, 50, "highest frequency (Hz)", &sy->var_hi, e)) ||
        (rc = cfg_double(v, "gain_spread", 0.15, 0, 1, "turn-to-turn spread of the command gain (fraction)", &sy->gain_spread, e)))
        return rc;
    cfg_sec *tb = cfg_sub(s, "turbulence", "the tunnel air's turbulence: the air velocity "
                          "fluctuates about the mean flow, pushing the skydiver sideways and "
                          "changing his fall rate (the position and fall-rate loops react)");
    if ((rc = cfg_double(tb, "horizontal", 0, 0, 5, "RMS horizontal air velocity per axis (m/s); 0 = none", &sy->gust_h, e)) ||
        (rc = cfg_double(tb, "vertical", 0, 0, 5, "RMS vertical air velocity (m/s); 0 = none", &sy->gust_v, e)) ||
        (rc = cfg_double_gt(tb, "correlation", 1.0, 0, 60, "correlation time of the fluctuation (s)", &sy->gust_tau, e)))
        return rc;
    cfg_sec *ns = cfg_sub(s, "noise", "sensor noise");
    if ((rc = cfg_double(ns, "orientation", 0.2, 0, 10, "RMS orientation noise per segment (deg)", &sy->noise_q, e)) ||
        (rc = cfg_double(ns, "position", 0.002, 0, 1, "RMS position noise (m)", &sy->noise_p, e)) ||
        (rc = cfg_double_gt(ns, "correlation", 0.5, 0, 60, "correlation time of the noise (s): "
                            "MVN's fused orientations drift slowly rather than jitter", &sy->noise_tau, e)))
        return rc;
    if ((rc = cfg_double_gt(s, "bandwidth", 3.0, 0, 100, "actuation bandwidth: each pattern "
                            "angle follows its command through a critically damped "
                            "second-order lag (Hz), the inner proprioception loop of Fig. 2",
                            &sy->act_bw, e)) ||
        (rc = cfg_double(s, "lag", 0, 0, 2, "seconds the pose the truth flies lags the "
                         "recorded joint angles (a model mismatch the analysis does not "
                         "know: the body's shape responds late to the measured pose); 0 = none",
                         &sy->lag, e)) ||
        (rc = cfg_double(s, "air_speed", 0, 0, 150, "the tunnel's air speed (m/s): "
                         "heights are recorded relative to the ground with the air "
                         "moving up at this speed, and the fall-rate pattern holds the "
                         "fall rate at it; 0 = the trim fall rate of the neutral pose",
                         &sy->air_speed, e)))
        return rc;
    /* trim, identification (3 s per channel) and the recording at the
     * frame rate; about 2.6 KB of MVNX a frame */
    double frames = sy->duration * sy->rate;
    if (bf_work_limit(e, BF_EX_USAGE,
                      (sy->trim_s + sy->duration + 3.0 * (n + 5)) * sy->rate,
                      BF_WORK_MAX_STEPS, "integration steps", "a shorter "
                      "duration or trim, or a lower rate", "%s: synth: "
                      "(trim %g s + duration %g s) x rate %g Hz",
                      cfg_where(s, NULL), sy->trim_s, sy->duration,
                      sy->rate) ||
        bf_work_limit(e, BF_EX_USAGE, 2600 * frames, BF_WORK_MAX_BYTES,
                      "bytes of MVNX", "a shorter duration or a lower rate",
                      "%s: synth: duration %g s x rate %g Hz",
                      cfg_where(s, NULL), sy->duration, sy->rate))
        return e->code;
    /* channel_command's semi-implicit Euler (8 substeps per frame) is
     * stable for 2 pi bandwidth dt / 8 < 1 */
    if (2 * BF_PI * sy->act_bw / (8 * sy->rate) >= 1)
        return bf_fail(e, BF_EX_USAGE, "%s: synth.bandwidth: %g Hz is too "
                       "high for the frame rate %g Hz (the actuation lag "
                       "needs bandwidth < %.3g Hz = 8 rate / 2 pi)",
                       cfg_where(s, "bandwidth"), sy->act_bw, sy->rate,
                       8 * sy->rate / (2 * BF_PI));
    index_channels(sy);
    channel *c;
    for (int i = 0; (c = all_channels(sy, i)) != NULL; i++)
        ctl_limit_init(&c->lim, lim_angle, lim_rate);
    return 0;
}

/* Advance channel c over one step [t, t + dt] towards command `want`:
 * the command is clipped by the limits (Eq. 15), the pattern angle
 * follows it through a critically damped second-order lag of bandwidth
 * w (rad/s), and the pose sees the angle as a first-order hold over the
 * step. */
static void channel_command(channel *c, double want, double t, double dt, double w)
{
    double u = ctl_limit_apply(&c->lim, c->alpha, want, dt);
    double x = c->alpha, v = c->rate;
    const int sub = 8;
    double h = dt / sub;
    for (int i = 0; i < sub; i++) { /* semi-implicit Euler, stable for w h < 1 */
        v += h * (w * w * (u - x) - 2 * w * v);
        x += h * v;
    }
    ctl_hold_set(&c->hold, t, dt, c->alpha, x);
    c->alpha = x;
    c->rate = v;
}

/* --- identification of each pattern's effect ------------------------- */

/* Step `c` to amplitude a for T seconds from the trimmed state; the
 * effect per radian on yaw rate, fall rate and horizontal velocity. */
static void identify(synth *sy, channel *c, double a, double T)
{
    dyn_sim saved = sy->sim;
    dyn_out o0, o;
    dyn_output(&sy->sim, &o0);
    ctl_hold_set(&c->hold, sy->sim.s.t, 1e-9, a, a);
    long n = (long)(T / sy->sim.dt);
    double yaw = 0;
    long m = 0;
    for (long k = 0; k < n; k++) {
        dyn_step(&sy->sim);
        dyn_output(&sy->sim, &o);
        if (k >= n / 2)
            yaw += o.yaw_rate, m++;
    }
    c->gain_yaw = yaw / (double)(m ? m : 1) / a;
    c->gain_fall = (o.fall_rate - o0.fall_rate) / a;
    /* heading frame of the start: heading 0 after trim */
    double dvx = o.v[0] - o0.v[0], dvy = o.v[1] - o0.v[1];
    double h = o0.heading;
    c->gain_h[0] = (cos(h) * dvx + sin(h) * dvy) / (T * a);
    c->gain_h[1] = (-sin(h) * dvx + cos(h) * dvy) / (T * a);
    ctl_hold_set(&c->hold, 0, 1e-9, 0, 0);
    sy->sim = saved;
}

/* --- the manoeuvre plan ---------------------------------------------- */

typedef struct turn_plan {
    double start;    /* s */
    int dir;         /* +1 left, -1 right */
    int pattern;     /* index into sy->turn */
    double gain;     /* 1 +- spread */
} turn_plan;

/* Yaw-rate reference of one turn of 2 pi rad in time T:
 * Omega = dir (2 pi / T)(1 - cos(2 pi tau / T)); its integral and
 * derivative. */
static void turn_ref(double tau, double T, int dir, double *w, double *psi, double *dw)
{
    if (tau < 0 || tau > T) {
        *w = *dw = 0;
        *psi = tau < 0 ? 0 : dir * 2 * BF_PI;
        return;
    }
    double c = 2 * BF_PI / T;
    *w = dir * c * (1 - cos(c * tau));
    *psi = dir * c * (tau - sin(c * tau) / c);
    *dw = dir * c * c * sin(c * tau);
}

/* --- Xsens encoding of the simulated body ---------------------------- */

/* Fill the 23 Xsens orientations (scalar first) and positions of a pose
 * with attitude q_IB and B origin at pB (global), with sensor noise from r
 * (NULL = none). */
static void xsens_frame(synth *sy, const double angles[SK_NDOF],
                        const double q_IB[4], const double pB[3], rng *r,
                        double *xq, double *xp)
{
    mw_encode_pose(angles, sy->body.scale, q_IB, pB, xq, xp);
    /* sensor noise: per segment a small rotation (rotation vector) and a
     * position offset, each an Ornstein-Uhlenbeck process of correlation
     * time noise_tau and the configured RMS (xsens.md: fused MVN output
     * drifts slowly; white jitter would swamp a differentiated yaw rate) */
    if (r) {
        double a = exp(-1.0 / (sy->rate * sy->noise_tau)), b = sqrt(1 - a * a);
        for (int x = 0; x < SK_NXSENS; x++) {
            double *ns = sy->noise_state[x], rv[3], dq[4], t[4];
            for (int k = 0; k < 6; k++) {
                double sd = k < 3 ? sy->noise_q * BF_DEG / sqrt(3.0) : sy->noise_p / sqrt(3.0);
                ns[k] = ou_next(ns[k], a, b, sd, r);
            }
            memcpy(rv, ns, sizeof rv);
            double ang = sqrt(qt_dot(rv, rv));
            if (ang > 0) {
                for (int k = 0; k < 3; k++)
                    rv[k] /= ang;
                qt_from_axis_angle(rv, ang, dq);
                qt_mul(xq + 4 * x, dq, t);
                qt_normalize(t);
                memcpy(xq + 4 * x, t, sizeof t);
            }
            for (int k = 0; k < 3; k++)
                xp[3 * x + k] += ns[3 + k];
        }
    }
}

/* --- the flight ------------------------------------------------------ */

/* Advance the tunnel turbulence over dt: each axis of the air velocity
 * fluctuation an Ornstein-Uhlenbeck process (exact discretisation) of RMS
 * gust_h (horizontal) or gust_v (vertical) and correlation time gust_tau;
 * it is the wind the next step flies in (dyn_sim.wind, inertial, m/s). */
static void turbulence_step(synth *sy, double dt)
{
    if (sy->gust_h <= 0 && sy->gust_v <= 0)
        return;
    double a = exp(-dt / sy->gust_tau), b = sqrt(1 - a * a);
    for (int i = 0; i < 3; i++) {
        double sd = i < 2 ? sy->gust_h : sy->gust_v;
        sy->gust[i] = ou_next(sy->gust[i], a, b, sd, &sy->r_gust);
        sy->sim.wind[i] = sy->gust[i];
    }
}

static int fly(cli_stage *st, synth *sy, mw_writer *w, const char *out_path)
{
    bf_err *e = &st->err;
    dyn_trim_report tr;
    int rc;
    double dt = 1.0 / sy->rate;

    dyn_init(&sy->sim, &sy->body, synth_pose, sy, dt);
    if ((rc = dyn_trim(&sy->sim, sy->trim_s, &tr, e)))
        return rc;
    if (!tr.settled)
        return bf_fail(e, BF_EX_DATAERR,
                       "synth: the neutral pose does not settle (residual rate %.3g rad/s, "
                       "accel %.3g m/s^2): change synth.neutral", tr.residual_rate, tr.residual_accel);
    sy->fall_ref = sy->air_speed > 0 ? sy->air_speed : tr.fall_rate;
    cli_info(st, "trimmed: fall rate %.2f m/s; tunnel air speed %.2f m/s", tr.fall_rate,
             sy->fall_ref);

    /* identification: 0.2 rad steps for 3 s, without variability */
    channel *c;
    int var_on = sy->variability_on;
    sy->variability_on = 0;
    for (int i = 0; (c = all_channels(sy, i)) != NULL; i++)
        if (c->used)
            identify(sy, c, 0.2, 3.0);
    sy->variability_on = var_on;
    for (int i = 0; i < sy->n_turning; i++) {
        cli_verbose(st, "turning pattern %d: %.3f rad/s of yaw rate per rad", i + 1, sy->turn[i].ch.gain_yaw);
        if (fabs(sy->turn[i].ch.gain_yaw) < 1e-3)
            return bf_fail(e, BF_EX_USAGE, "synth.turning[%d]: the pattern produces no yaw rate "
                           "(%.2g rad/s per rad): it cannot turn the skydiver", i, sy->turn[i].ch.gain_yaw);
    }
    {
        const char *nm[] = {"superposition", "fall_rate", "stop", "hold.forward", "hold.side"};
        for (int i = 0; i < 5; i++) {
            channel *ch = all_channels(sy, sy->n_turning + i);
            if (ch->used)
                cli_verbose(st, "%s: per rad: yaw %.3f rad/s, fall %.3f m/s, "
                            "horizontal (%.3f, %.3f) m/s^2", nm[i], ch->gain_yaw,
                            ch->gain_fall, ch->gain_h[0], ch->gain_h[1]);
        }
    }
    if (sy->hold[0].used && sy->hold[1].used) {
        double a = sy->hold[0].gain_h[0], b = sy->hold[1].gain_h[0];
        double cc = sy->hold[0].gain_h[1], d = sy->hold[1].gain_h[1];
        double det = a * d - b * cc;
        sy->hold_ok = fabs(det) > 0.05 * (fabs(a * d) + fabs(b * cc));
        if (sy->hold_ok) {
            sy->H_inv[0] = d / det, sy->H_inv[1] = -b / det;
            sy->H_inv[2] = -cc / det, sy->H_inv[3] = a / det;
        } else {
            cli_info(st, "warning: the hold patterns do not move the body independently "
                         "forward and sideways; position holding is off");
        }
    }

    /* the plan: turns until the duration is filled */
    size_t n_plan = (size_t)((sy->duration + sy->lag) / (sy->turn_time + sy->pause)) + 2;
    turn_plan *plan = bf_calloc(n_plan, sizeof *plan);
    double wsum = 0;
    for (int i = 0; i < sy->n_turning; i++)
        wsum += sy->turn[i].weight;
    for (size_t i = 0; i < n_plan; i++) {
        plan[i].start = 0.5 + (double)i * (sy->turn_time + sy->pause);
        plan[i].dir = sy->dirs[i % (size_t)sy->n_dirs];
        double u = rng_uniform(&sy->r) * wsum;
        int k = 0;
        while (k < sy->n_turning - 1 && (u -= sy->turn[k].weight) > 0)
            k++;
        plan[i].pattern = k;
        plan[i].gain = 1 + sy->gain_spread * (2 * rng_uniform(&sy->r) - 1);
    }

    size_t n = (size_t)llround(sy->duration * sy->rate);
    /* lag: frame j is written at step j + m, with the attitude and
     * position of step j and the angles flown at step j + m */
    size_t m_lag = (size_t)llround(sy->lag * sy->rate);
    double (*lagbuf)[7] = bf_calloc(m_lag + 1, sizeof *lagbuf);
    double xq[4 * SK_NXSENS], xp[3 * SK_NXSENS], angles[SK_NDOF], prevq[4 * SK_NXSENS];
    double psi_done = 0; /* reference heading of the completed turns */
    double z0 = 0;
    size_t cur = 0;
    dyn_out o;
    for (size_t k = 0; k < n + m_lag && rc == 0; k++) {
        double t = (double)k * dt;
        dyn_output(&sy->sim, &o);
        /* record */
        double R_IB[9], cgI[3], pB[3];
        qt_to_R(o.q, R_IB);
        qt_mat_vec(R_IB, o.cg_B, cgI);
        for (int i = 0; i < 3; i++)
            pB[i] = o.p[i] - cgI[i];
        /* the tunnel: heights relative to air falling at the trim fall
         * rate, the pelvis starting 1.5 m above the net */
        if (k == 0)
            z0 = pB[2];
        pB[2] += sy->fall_ref * t - z0 + 1.5;
        synth_pose(sy, t, angles);
        double *slot = lagbuf[k % (m_lag + 1)];
        memcpy(slot, o.q, 4 * sizeof *slot);
        memcpy(slot + 4, pB, 3 * sizeof *slot);
        if (k >= m_lag) {
            size_t j = k - m_lag; /* the frame written now */
            const double *old = lagbuf[j % (m_lag + 1)];
            xsens_frame(sy, angles, old, old + 4, &sy->r, xq, xp);
            for (int x = 0; x < SK_NXSENS && j > 0; x++) /* sign continuity */
                if (xq[4 * x] * prevq[4 * x] + xq[4 * x + 1] * prevq[4 * x + 1] +
                    xq[4 * x + 2] * prevq[4 * x + 2] + xq[4 * x + 3] * prevq[4 * x + 3] < 0)
                    for (int i = 0; i < 4; i++)
                        xq[4 * x + i] = -xq[4 * x + i];
            memcpy(prevq, xq, sizeof xq);
            if ((rc = mw_frame(w, (long)j, (double)j * dt * 1000.0, xq, xp, e)))
                break;
        }

        /* reference: current turn */
        while (cur + 1 < n_plan && t >= plan[cur + 1].start) {
            psi_done += plan[cur].dir * 2 * BF_PI;
            cur++;
        }
        double wr, psr, dwr;
        turn_ref(t - plan[cur].start, sy->turn_time, plan[cur].dir, &wr, &psr, &dwr);
        double w_cmd = wr + sy->heading_gain * (psi_done + psr - o.heading);

        /* commands for the next step: the yaw rate wanted from the
         * turning pattern and, when holding position, the horizontal
         * accelerations wanted (heading frame), decoupled through the
         * identified static map */
        double want_ff = 0, want_fall = 0, want_stop = 0, want_h[2] = {0, 0};
        turning *act = &sy->turn[plan[cur].pattern];
        double w_des = plan[cur].gain * ctl_law(act->kp, act->kff, 0, w_cmd, o.yaw_rate, 0);
        double want_turn = w_des / act->ch.gain_yaw;
        if (sy->hold_ok) {
            /* position hold: PD on the horizontal position in the heading
             * frame through the two hold patterns; their yaw side effect
             * is compensated by the turning pattern */
            double h = o.heading, ch = cos(h), sh = sin(h);
            double px = ch * o.p[0] + sh * o.p[1], py = -sh * o.p[0] + ch * o.p[1];
            double vx = ch * o.v[0] + sh * o.v[1], vy = -sh * o.v[0] + ch * o.v[1];
            double ax = -sy->hold_kp * px - sy->hold_kd * vx;
            double ay = -sy->hold_kp * py - sy->hold_kd * vy;
            want_h[0] = sy->H_inv[0] * ax + sy->H_inv[1] * ay;
            want_h[1] = sy->H_inv[2] * ax + sy->H_inv[3] * ay;
            want_turn -= (sy->hold[0].gain_yaw * sy->hold[0].alpha +
                          sy->hold[1].gain_yaw * sy->hold[1].alpha) / act->ch.gain_yaw;
        }
        for (int i = 0; i < sy->n_turning; i++) {
            turning *tu = &sy->turn[i];
            channel_command(&tu->ch, tu == act ? want_turn : 0, t, dt, 2 * BF_PI * sy->act_bw);
        }
        if (sy->ff.used) /* Eq. 16, sign from the identified plant */
            want_ff = sy->ff_gain * dwr * (sy->ff.gain_yaw < 0 ? -1 : 1);
        if (sy->fall.used && fabs(sy->fall.gain_fall) > 1e-6)
            want_fall = -sy->fall_gain * (o.fall_rate - sy->fall_ref) / sy->fall.gain_fall;
        if (sy->stop.used && wr * dwr < 0)
            want_stop = sy->stop_gain * fabs(dwr);
        struct { channel *c; double want; } cmd[] = {
            {&sy->ff, want_ff}, {&sy->fall, want_fall}, {&sy->stop, want_stop},
            {&sy->hold[0], want_h[0]}, {&sy->hold[1], want_h[1]}};
        for (size_t i = 0; i < BF_LEN(cmd); i++) {
            channel *ch = cmd[i].c;
            if (!ch->used)
                continue;
            channel_command(ch, cmd[i].want, t, dt, 2 * BF_PI * sy->act_bw);
        }
        for (int i = 0; (c = all_channels(sy, i)) != NULL; i++)
            c->sum_a += c->alpha, c->sum_a2 += c->alpha * c->alpha;
        turbulence_step(sy, dt);
        dyn_step(&sy->sim);
        if (!isfinite(sy->sim.s.H[0]) || !isfinite(sy->sim.s.v[2]))
            rc = bf_fail(e, BF_EX_SOFTWARE, "synth: the simulation diverged at t = %.2f s", t);
        cli_progress(st, out_path, k + 1, n + m_lag);
    }
    free(plan);
    free(lagbuf);
    for (int i = 0; (c = all_channels(sy, i)) != NULL; i++)
        if (c->used)
            cli_verbose(st, "channel %d: pattern angle mean %+.3f rad, RMS %.3f rad", i,
                        c->sum_a / (double)(n + m_lag), sqrt(c->sum_a2 / (double)(n + m_lag)));
    if (rc == 0)
        cli_info(st, "flew %zu turns in %.0f s; final horizontal offset %.2f m",
                 cur + 1, sy->duration, hypot(o.p[0], o.p[1]));
    return rc;
}

/* 1 if the recording at path carries exactly this provenance comment
 * (mw_header.comment, read back by the MVNX reader): same generator
 * version, seed and hash of the settings and the truth's subject file.  A
 * missing or unreadable file is not up to date (it is regenerated). */
static int same_provenance(const char *path, const char *comment)
{
    bf_err e = {0};
    char *have = NULL;
    int same = mw_read_comment(path, &have, &e) == 0 && have &&
               strcmp(have, comment) == 0;
    free(have);
    return same;
}

int main(int argc, char **argv)
{
    static const cli_spec spec = {
        "synth", "synth [options] OUT.mvnx",
        "generate a synthetic MVNX v4 recording of a wind-tunnel turning session", 1, 0, NULL};
    cli_stage st;
    synth *sy = bf_calloc(1, sizeof *sy);
    pose_env env;
    mw_writer *w = NULL;
    char comment[256];
    memset(&env, 0, sizeof env);

    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    const char *truth = NULL;
    if (cfg_path(cli_section(&st), "subject", NULL,
                 "subject file of the body and coefficients that fly the recording "
                 "(the truth); absent = the session's subject", &truth, &st.err) ||
        (truth ? subj_load_file(&st, truth, "synth.subject: ", &sy->body)
               : subj_load(&st, &sy->body)) ||
        read_settings(&st, sy, &env) || cli_settings_done(&st) || st.done)
        goto done;

    /* provenance: the config (with the subject files, cli_hash_text) */
    unsigned long long h = ss_hash_bytes(st.config_yaml, strlen(st.config_yaml));
    snprintf(comment, sizeof comment, "bodyflight synth %s seed=%ld config-hash=%016llx",
             BF_VERSION, sy->seed, h);
    if (!st.force && same_provenance(st.session_path, comment)) {
        cli_info(&st, "%s: up to date", st.session_path);
        goto done;
    }
    sy->r.s = 0x9E3779B97F4A7C15ULL ^ (unsigned long long)(sy->seed + 1) * 0xD1B54A32D192ED03ULL;
    sy->r_gust.s = 0xC2B2AE3D27D4EB4FULL ^ (unsigned long long)(sy->seed + 1) * 0x9E3779B97F4A7C15ULL;
    /* physiological variability: N_SINES random sinusoids per DOF */
    sy->variability_on = sy->var_amp > 0;
    for (int k = 0; k < SK_NDOF; k++)
        for (int j = 0; j < N_SINES; j++) {
            double f = sy->var_lo * pow(sy->var_hi / sy->var_lo, rng_uniform(&sy->r));
            sy->var_w[k][j] = 2 * BF_PI * f;
            sy->var_p[k][j] = 2 * BF_PI * rng_uniform(&sy->r);
            sy->var_a[k][j] = sy->var_amp * BF_DEG * sqrt(2.0 / N_SINES) * (0.5 + rng_uniform(&sy->r));
        }
    mw_header hd = {sy->rate, sy->label, comment, "synthetic", "FullBody"};
    if (mw_open(st.session_path, &hd, &w, &st.err) ||
        mw_calibrations(w, sy->body.scale, &st.err) ||
        fly(&st, sy, w, st.session_path))
        goto done;
    mw_writer *wc = w;
    w = NULL;
    if (mw_close(wc, &st.err) == 0)
        cli_info(&st, "wrote %s", st.session_path);
done:
    mw_abort(w);
    free(sy);
    return cli_end(&st);
}
