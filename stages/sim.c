/*
 * sim - fly pose programs in the skydiver simulator (design.md "Pose
 * programs", model.md 4):
 *
 *   sim [options] SESSION.h5
 *
 * Runs every simulation named under `sim.runs.<name>` of the config and
 * writes each under /sim/<name> (datasets listed in schema/sim.yaml): time,
 * CG position and velocity, attitude, body angular velocity, yaw rate,
 * heading, fall rate, horizontal position, body angle of attack and
 * sideslip, optionally segment positions for animation.  A run with
 * `recorded: true` replays the session's own joint angles (/euler/angles)
 * and, like any run with `validate: true`, reports the RMS difference
 * between simulated and measured yaw rate (/euler/yaw_rate), the paper's
 * validation measure.  Without `sim.runs` the stage does that one run,
 * named `recorded`.
 *
 * Thin: parse (pose.h), read (pose_env), simulate (dyn.h), write.  Runs are
 * independent and fly in parallel threads; output is written afterwards.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bf.h"
#include "body.h"
#include "body_config.h"
#include "cli.h"
#include "config.h"
#include "dyn.h"
#include "inputs.h"
#include "pool.h"
#include "pose.h"
#include "posecfg.h"
#include "quat.h"
#include "session.h"
#include "signals.h"
#include "skel.h"
#include "subject.h"

/* One run: settings, program, and the time series it produced. */
typedef struct run {
    const char *name;
    cfg_sec *sec;
    pose_program *prog;
    int recorded, validate, record_segments;
    double duration, dt, trim, rho;
    int momentum;        /* enum body_momentum; -1 = the subject's */
    int momentum_used;   /* the formulation flown */
    int aero_setting;    /* enum subj_aero: the run's `aero` */
    int aero;            /* resolved: SUBJ_AERO_SUBJECT or SUBJ_AERO_FIT */
    body_model flown;    /* the body flown (coefficients recorded) */
    /* results */
    size_t n;                       /* samples (steps + 1) */
    double *time, *pos, *vel, *quat, *w_body, *yaw, *heading, *fall;
    double *horiz, *alpha, *beta;
    double *seg_pos, *seg_quat, *angles; /* record_segments */
    double *yaw_meas;               /* validate */
    double rms, rms_meas, rec_t0;
    double drift, final_yaw;        /* summary(): horizontal_drift, final_yaw_rate */
    dyn_trim_report trim_rep;
} run;

typedef struct sim_job {
    cli_stage *st;
    const body_model *body;
    run *runs;
    size_t n_runs;
    const sig_curve *yaw_curve;     /* measured yaw rate, or NULL */
    const subj_fit *fit;            /* /fit, when a run flies it */
    int threads;                    /* `threads` (pool.h) */
    size_t steps_done, steps_total; /* under the pool's lock */
} sim_job;

static void run_free(run *r)
{
    pose_program_free(r->prog);
    free(r->time), free(r->pos), free(r->vel), free(r->quat);
    free(r->w_body), free(r->yaw), free(r->heading), free(r->fall);
    free(r->horiz), free(r->alpha), free(r->beta);
    free(r->seg_pos), free(r->seg_quat), free(r->angles), free(r->yaw_meas);
}

/* --- settings --------------------------------------------------------- */

/* Doubles stored per sample of a run (the series of write_run). */
static double run_doubles_per_sample(const run *r)
{
    return 22.0 + (r->validate ? 1 : 0) +
           (r->record_segments ? SK_NSEG * 7.0 + SK_NDOF : 0);
}

/* The run's steps (trim and flight) and memory, against the work limits
 * of bf.h (computed in double: 1e-300 s steps cannot wrap). */
static int check_work(const run *r, bf_err *e)
{
    double steps = (r->trim + r->duration) / r->dt;
    double bytes = (r->duration / r->dt + 1) * 8 * run_doubles_per_sample(r);
    if (bf_work_limit(e, BF_EX_USAGE, steps, BF_WORK_MAX_STEPS,
                      "integration steps", "use a larger dt or a shorter "
                      "duration or trim", "%s: %s: (trim %g s + duration %g "
                      "s) / dt %g s", cfg_where(r->sec, NULL),
                      cfg_name(r->sec), r->trim, r->duration, r->dt) ||
        bf_work_limit(e, BF_EX_USAGE, bytes, BF_WORK_MAX_BYTES,
                      "bytes of results", r->record_segments
                          ? "use a larger dt, a shorter duration, or no "
                            "record_segments"
                          : "use a larger dt or a shorter duration",
                      "%s: %s: duration %g s / dt %g s", cfg_where(r->sec,
                      NULL), cfg_name(r->sec), r->duration, r->dt))
        return e->code;
    return 0;
}

/* Settings of one run; def_recorded is the default of its `recorded`
 * flag (1 only for the implicit run). */
static int read_run(cfg_sec *rs, int def_recorded, int def_aero, run *r,
                    bf_err *e)
{
    r->sec = rs;
    if (subj_aero_setting(rs, def_aero, &r->aero_setting, e))
        return e->code;
    if (cfg_bool(rs, "recorded", def_recorded,
                 "replay the session's own joint angles (/euler/angles) "
                 "and compare the yaw rate with /euler/yaw_rate", &r->recorded,
                 e) ||
        cfg_bool(rs, "validate", r->recorded,
                 "report the RMS difference of simulated and measured yaw "
                 "rate (/euler/yaw_rate)", &r->validate, e) ||
        cfg_double(rs, "duration", 0, 0, 7200,
                   "simulated time after the trim (s); 0 = to the end of the "
                   "recording for programs replaying recorded data, else 30",
                   &r->duration, e) ||
        cfg_double(rs, "dt", 1.0 / 240, 1e-5, 0.1,
                   "integration step (s), the Xsens rate by default",
                   &r->dt, e) ||
        cfg_double(rs, "trim", 20, 0, 3600,
                   "seconds the t = 0 pose is held to settle before the run",
                   &r->trim, e) ||
        cfg_double(rs, "rho", 0, 0, 2,
                   "air density override (kg/m^3); 0 = the subject file's",
                   &r->rho, e) ||
        body_momentum_override(rs, &r->momentum, e) ||
        cfg_bool(rs, "record_segments", 0,
                 "also write segment positions, orientations and joint "
                 "angles (animation)", &r->record_segments, e))
        return e->code;
    if (r->duration > 0 && check_work(r, e)) /* else after binding */
        return e->code;
    if (r->recorded) {
        if (cfg_kind(rs, "program") != CFG_ABSENT)
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s.program: a run with recorded: true "
                           "replays the session's joint angles; remove "
                           "either the program or the flag",
                           cfg_where(rs, "program"), cfg_name(rs));
        r->prog = pose_program_replay(rs, "recorded", POSE_LOWPASS_MOTION,
                                      2, 0);
        return 0;
    }
    return pose_program_parse(rs, "program", &r->prog, e);
}

static int read_settings(cli_stage *st, run **out, size_t *n_out,
                         int *threads)
{
    bf_err *e = &st->err;
    cfg_sec *s = cli_section(st);
    int aero;
    long nt;
    if (subj_aero_setting(s, SUBJ_AERO_AUTO, &aero, e) ||
        cfg_int(s, "threads", 0, 0, POOL_THREADS_MAX,
                "runs flown in parallel; " POOL_THREADS_DOC, &nt, e))
        return e->code;
    *threads = (int)nt;
    cfg_sec *runs = cfg_sub(s, "runs",
                            "simulations to fly, by name (written under "
                            "/sim/<name>)");
    int n = cfg_map_size(runs, e);
    run *r = NULL;
    if (n < 0)
        return e->code;
    if (n == 0) { /* default: the validation run */
        r = bf_calloc(1, sizeof *r);
        r->name = "recorded";
        *out = r;
        *n_out = 1;
        return read_run(cfg_sub(runs, "recorded", NULL), 1, aero, r, e);
    }
    r = bf_calloc((size_t)n, sizeof *r);
    *out = r;
    *n_out = (size_t)n;
    for (int i = 0; i < n; i++) {
        cfg_sec *rs;
        if (cfg_map_name(runs, (size_t)i, "run", NULL, &r[i].name, e) ||
            cfg_map_entry(runs, (size_t)i, &rs, e) ||
            read_run(rs, 0, aero, &r[i], e))
            return e->code;
    }
    return 0;
}

/* --- inputs ------------------------------------------------------------ */

/* Declare the inputs of all runs in the open transaction: the datasets
 * they need that exist (a missing one is reported when binding, with the
 * config key that needs it) and the files they read. */
static void declare_inputs(cli_stage *st, const run *r, size_t n_runs)
{
    static const char *const pca[] = {"/pca/pc", "/pca/neutral_pose"};
    static const char *const yaw[] = {"/euler/yaw_rate", "/euler/time"};
    int has_pca = cli_has_all(st, pca, BF_LEN(pca));
    for (size_t i = 0; i < n_runs; i++) {
        const char *names[8];
        const char *const *files;
        unsigned needs = pose_program_needs(r[i].prog);
        cli_want_each(st, names, pose_needs_datasets(needs, has_pca, names));
        if (r[i].validate)
            cli_want(st, yaw, BF_LEN(yaw));
        size_t nf = pose_program_files(r[i].prog, &files);
        for (size_t j = 0; j < nf; j++)
            cli_need(st, files[j]);
    }
}

/* --- simulation ---------------------------------------------------------- */

typedef struct steps_note {
    sim_job *job;
    size_t steps;
} steps_note;

static void progress_locked(void *arg)
{
    const steps_note *n = arg;
    n->job->steps_done += n->steps;
    cli_progress(n->job->st, "simulated steps", n->job->steps_done,
                 n->job->steps_total);
}

/* Count `steps` simulated steps of run i; returns 1 if run i's result is
 * no longer needed (a run listed earlier failed, pool.h). */
static int progress(sim_job *job, pool *p, size_t i, size_t steps)
{
    steps_note n = {job, steps};
    pool_locked(p, progress_locked, &n);
    return pool_stopped(p, i);
}

/* Segment joint centres and orientations in the inertial frame, from the
 * pose and the state (model.md 2: p is the CG, cg_B the CG in B). */
static void record_segments(const run *r, size_t k, const body_model *b,
                            const dyn_out *o)
{
    double q[SK_NDOF], R_IB[9];
    sk_pose sp;
    pose_eval(r->prog, o->t, q);
    sk_forward(q, b->scale, &sp);
    qt_to_R(o->q, R_IB);
    for (int s = 0; s < SK_NSEG; s++) {
        double d[3], dI[3], RI[9];
        for (int i = 0; i < 3; i++)
            d[i] = sp.joint[s][i] - o->cg_B[i];
        qt_mat_vec(R_IB, d, dI);
        for (int i = 0; i < 3; i++)
            r->seg_pos[(k * SK_NSEG + s) * 3 + i] = o->p[i] + dI[i];
        qt_mat_mul(R_IB, sp.R[s], RI);
        qt_from_R(RI, &r->seg_quat[(k * SK_NSEG + s) * 4]);
    }
    for (int d = 0; d < SK_NDOF; d++)
        r->angles[(size_t)d * r->n + k] = q[d];
}

static void store(run *r, size_t k, const dyn_out *o)
{
    r->time[k] = o->t;
    memcpy(&r->pos[3 * k], o->p, sizeof o->p);
    memcpy(&r->vel[3 * k], o->v, sizeof o->v);
    memcpy(&r->quat[4 * k], o->q, sizeof o->q);
    memcpy(&r->w_body[3 * k], o->w_body, sizeof o->w_body);
    r->yaw[k] = o->yaw_rate;
    r->heading[k] = o->heading;
    r->fall[k] = o->fall_rate;
    r->horiz[2 * k] = o->p[0];
    r->horiz[2 * k + 1] = o->p[1];
    r->alpha[k] = o->alpha;
    r->beta[k] = o->beta;
}

static int fly(sim_job *job, size_t i, pool *p, bf_err *e)
{
    run *r = &job->runs[i];
    body_model body = *job->body;
    dyn_sim sim;
    dyn_out o;
    size_t chunk = 0;
    if (r->rho > 0)
        body.rho = r->rho;
    if (r->momentum >= 0)
        body.momentum = r->momentum;
    if (r->aero == SUBJ_AERO_FIT)
        subj_fit_apply(job->fit, &body);
    r->momentum_used = body.momentum;
    r->flown = body;
    size_t steps = (size_t)llround(r->duration / r->dt);
    r->n = steps + 1;
    r->time = bf_malloc(r->n * sizeof *r->time);
    r->pos = bf_malloc(3 * r->n * sizeof *r->pos);
    r->vel = bf_malloc(3 * r->n * sizeof *r->vel);
    r->quat = bf_malloc(4 * r->n * sizeof *r->quat);
    r->w_body = bf_malloc(3 * r->n * sizeof *r->w_body);
    r->yaw = bf_malloc(r->n * sizeof *r->yaw);
    r->heading = bf_malloc(r->n * sizeof *r->heading);
    r->fall = bf_malloc(r->n * sizeof *r->fall);
    r->horiz = bf_malloc(2 * r->n * sizeof *r->horiz);
    r->alpha = bf_malloc(r->n * sizeof *r->alpha);
    r->beta = bf_malloc(r->n * sizeof *r->beta);
    if (r->record_segments) {
        r->seg_pos = bf_malloc(r->n * SK_NSEG * 3 * sizeof *r->seg_pos);
        r->seg_quat = bf_malloc(r->n * SK_NSEG * 4 * sizeof *r->seg_quat);
        r->angles = bf_malloc(r->n * SK_NDOF * sizeof *r->angles);
    }
    dyn_init(&sim, &body, pose_eval_cb, r->prog, r->dt);
    if (dyn_trim(&sim, r->trim, &r->trim_rep, e))
        return bf_context(e, "run %s: trim: ", r->name);
    for (size_t k = 0; k <= steps; k++) {
        if (k > 0)
            dyn_step(&sim);
        dyn_output(&sim, &o);
        if (!isfinite(o.p[2]) || !isfinite(o.q[0]) || !isfinite(o.yaw_rate))
            return bf_fail(e, BF_EX_DATAERR,
                           "%s: run %s: the simulation diverged at t = %.3f "
                           "s (non-finite state); check the program's "
                           "amplitudes and dt", cfg_where(r->sec, NULL),
                           r->name, o.t);
        store(r, k, &o);
        if (r->record_segments)
            record_segments(r, k, &body, &o);
        if (++chunk == 2400 || k == steps) {
            if (progress(job, p, i, chunk))
                return BF_EX_SOFTWARE; /* not reported: an earlier run's
                                          error is */
            chunk = 0;
        }
    }
    return 0;
}

/* RMS of simulated minus measured yaw rate over the samples inside the
 * recording (the paper's validation measure). */
static void validate(run *r, const sig_curve *yc)
{
    double se = 0, sm = 0;
    size_t m = 0;
    r->yaw_meas = bf_malloc(r->n * sizeof *r->yaw_meas);
    for (size_t k = 0; k < r->n; k++) {
        double tt = r->rec_t0 + r->time[k];
        r->yaw_meas[k] = sig_curve_eval1(yc, 0, tt);
        if (tt > sig_curve_t1(yc) + 1e-9)
            r->yaw_meas[k] = NAN; /* beyond the recording */
        if (isnan(r->yaw_meas[k]))
            continue;
        double d = r->yaw[k] - r->yaw_meas[k];
        se += d * d;
        sm += r->yaw_meas[k] * r->yaw_meas[k];
        m++;
    }
    r->rms = m ? sqrt(se / (double)m) : NAN;
    r->rms_meas = m ? sqrt(sm / (double)m) : NAN;
}

/* Seconds at the end of a run over which final_yaw_rate is averaged. */
#define SIM_FINAL_SPAN 2.0

/* The run's summary: the largest horizontal distance of the CG from its
 * position at t = 0 (m; orbiting, Fig. 5 and Eq. 10) and the mean yaw rate
 * over the last SIM_FINAL_SPAN seconds (rad/s; the sustained turn rate of
 * a held pose, or the whole run when it is shorter). */
static void summary(run *r)
{
    double dmax = 0, sum = 0;
    size_t m = 0;
    const double t_end = r->time[r->n - 1];
    for (size_t k = 0; k < r->n; k++) {
        double d = hypot(r->horiz[2 * k] - r->horiz[0],
                         r->horiz[2 * k + 1] - r->horiz[1]);
        if (d > dmax)
            dmax = d;
        if (r->time[k] >= t_end - SIM_FINAL_SPAN - 1e-9) {
            sum += r->yaw[k];
            m++;
        }
    }
    r->drift = dmax;
    r->final_yaw = sum / (double)m; /* m >= 1: the last sample counts */
}

/* Job i of the pool: fly run i, then its summary and validation. */
static int fly_job(void *ctx, size_t i, pool *p, bf_err *e)
{
    sim_job *job = ctx;
    int rc = fly(job, i, p, e);
    if (rc)
        return rc;
    summary(&job->runs[i]);
    if (job->runs[i].validate)
        validate(&job->runs[i], job->yaw_curve);
    return 0;
}

/* Fly every run on `threads` threads (pool.h); the error returned is that
 * of the first failing run in the config's order. */
static int fly_all(sim_job *job)
{
    pool_batch b = {.n = job->n_runs, .threads = job->threads,
                    .job = fly_job, .ctx = job};
    return pool_run(&b, NULL, &job->st->err);
}

/* --- output ------------------------------------------------------------- */

static int write_run(ss_file *s, const run *r, bf_err *e)
{
    char g[512], d[600];
    const size_t n = r->n;
    const ss_series ts[] = {
        {"position", r->pos, 3, "m"},
        {"velocity", r->vel, 3, "m/s"},
        {"quaternion", r->quat, 4, "1"},
        {"angular_velocity", r->w_body, 3, "rad/s"},
        {"yaw_rate", r->yaw, 1, "rad/s"},
        {"heading", r->heading, 1, "rad"},
        {"fall_rate", r->fall, 1, "m/s"},
        {"horizontal_position", r->horiz, 2, "m"},
        {"angle_of_attack", r->alpha, 1, "rad"},
        {"sideslip", r->beta, 1, "rad"},
        {"yaw_rate_measured", r->yaw_meas, 1, "rad/s"},
    };
    snprintf(g, sizeof g, "/sim/%s", r->name);
    snprintf(d, sizeof d, "%s/time", g);
    if (ss_write_vector(s, d, n, r->time, "s", e) ||
        ss_write_series(s, g, n, ts, BF_LEN(ts), e))
        return e->code;
    snprintf(d, sizeof d, "%s/horizontal_drift", g);
    if (ss_write_vector(s, d, 1, &r->drift, "m", e))
        return e->code;
    snprintf(d, sizeof d, "%s/final_yaw_rate", g);
    if (ss_write_vector(s, d, 1, &r->final_yaw, "rad/s", e))
        return e->code;
    if (r->record_segments) {
        const char *seg[SK_NSEG];
        char t[600], sn[600], dn[600];
        size_t dims_p[3] = {n, SK_NSEG, 3}, dims_q[3] = {n, SK_NSEG, 4};
        for (int k = 0; k < SK_NSEG; k++)
            seg[k] = sk_segment_name(k);
        snprintf(t, sizeof t, "%s/time", g);
        snprintf(sn, sizeof sn, "%s/segment_names", g);
        snprintf(dn, sizeof dn, "%s/dof_names", g);
        if (ss_write_strings(s, sn, SK_NSEG, seg, e) ||
            ss_write_strings(s, dn, SK_NDOF, sk_dof_names(), e))
            return e->code;
        snprintf(d, sizeof d, "%s/segment_position", g);
        if (ss_write(s, d, 3, dims_p, r->seg_pos, "m", e) ||
            ss_attach_scale(s, d, 0, t, "time", e) ||
            ss_attach_scale(s, d, 1, sn, "segment", e))
            return e->code;
        snprintf(d, sizeof d, "%s/segment_quaternion", g);
        if (ss_write(s, d, 3, dims_q, r->seg_quat, "1", e) ||
            ss_attach_scale(s, d, 0, t, "time", e) ||
            ss_attach_scale(s, d, 1, sn, "segment", e))
            return e->code;
        snprintf(d, sizeof d, "%s/angles", g);
        if (ss_write_matrix(s, d, SK_NDOF, n, r->angles, "rad", e) ||
            ss_attach_scale(s, d, 0, dn, "dof", e) ||
            ss_attach_scale(s, d, 1, t, "time", e))
            return e->code;
    }
    const char *desc = pose_program_description(r->prog);
    if (ss_write_attr_double(s, g, "dt", r->dt, e) ||
        ss_write_attr_double(s, g, "duration", r->duration, e) ||
        ss_write_attr_double(s, g, "trim_seconds", r->trim, e) ||
        ss_write_attr_double(s, g, "trim_settled", r->trim_rep.settled, e) ||
        ss_write_attr_double(s, g, "trim_residual_rate",
                             r->trim_rep.residual_rate, e) ||
        ss_write_attr_double(s, g, "trim_residual_accel",
                             r->trim_rep.residual_accel, e) ||
        ss_write_attr_double(s, g, "trim_fall_rate", r->trim_rep.fall_rate,
                             e) ||
        ss_write_attr_string(s, g, "momentum",
                             body_momentum_names[r->momentum_used], e) ||
        subj_aero_record(s, g, r->aero, &r->flown, e) ||
        (desc && ss_write_attr_string(s, g, "description", desc, e)))
        return e->code;
    double t0, span;
    if (pose_program_recorded(r->prog, &t0, &span) &&
        ss_write_attr_double(s, g, "recording_start", t0, e))
        return e->code;
    if (r->validate) {
        snprintf(d, sizeof d, "%s/yaw_rate_rms", g);
        if (ss_write_vector(s, d, 1, &r->rms, "rad/s", e) ||
            ss_write_attr_double(s, g, "yaw_rate_rms", r->rms, e) ||
            ss_write_attr_double(s, g, "yaw_rate_rms_measured", r->rms_meas,
                                 e))
            return e->code;
    }
    return 0;
}

/* --- main ---------------------------------------------------------------- */

/* Bind every run's program, settle durations and validation sources. */
static int prepare(cli_stage *st, run *r, size_t n_runs, sig_curve **yaw)
{
    bf_err *e = &st->err;
    pose_env env;
    double *yr = NULL, *yt = NULL;
    int need_yaw = 0;
    pose_env_init(&env);
    for (size_t i = 0; i < n_runs; i++)
        need_yaw |= r[i].validate;
    if (pose_env_load(st->session, &env, e) ||
        pose_env_load_angles(st->session, &env, e))
        goto done;
    for (size_t i = 0; i < n_runs; i++) {
        double t0 = 0, span = 0;
        if (pose_program_bind(r[i].prog, &env, e))
            goto done;
        int rec = pose_program_recorded(r[i].prog, &t0, &span);
        r[i].rec_t0 = t0;
        if (r[i].duration == 0)
            r[i].duration = rec ? span : 30;
        if (r[i].validate && !rec) {
            /* a synthetic program compared with the recording from its
             * start */
            r[i].rec_t0 = env.angle_time ? env.angle_time[0] : 0;
        }
    }
    if (need_yaw) {
        size_t rows, cols, tr, tc;
        if (!ss_exists(st->session, "/euler/yaw_rate")) {
            for (size_t i = 0; i < n_runs; i++)
                if (r[i].validate) {
                    bf_fail(e, BF_EX_NOINPUT,
                            "%s: %s: validating the yaw rate needs "
                            "/euler/yaw_rate, but %s has none; run the euler "
                            "stage first", cfg_where(r[i].sec, NULL),
                            cfg_name(r[i].sec), ss_path(st->session));
                    goto done;
                }
        }
        if (ss_read_matrix_finite(st->session, "/euler/yaw_rate", 0, 1,
                                  &rows, &cols, &yr, e) ||
            ss_read_matrix_finite(st->session, "/euler/time", rows, 1, &tr,
                                  &tc, &yt, e) ||
            sig_curve_new(yt, rows, yr, 1, yaw, e))
            goto done;
    }
done:
    free(yr);
    free(yt);
    pose_env_free(&env);
    return e->code;
}

int main(int argc, char **argv)
{
    static const cli_spec spec = {
        .stage = "sim",
        .usage = "sim [options] SESSION.h5",
        .summary = "fly pose programs in the skydiver simulator (/sim/<run>)",
        .n_positional = 1,
        .creates_session = 0,
        .group = NULL};
    cli_stage st;
    body_model body;
    run *runs = NULL;
    size_t n_runs = 0;
    sig_curve *yaw = NULL;
    subj_fit fit;
    memset(&fit, 0, sizeof fit);

    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    if (subj_load(&st, &body))
        goto done;
    int threads = 0;
    if (read_settings(&st, &runs, &n_runs, &threads) ||
        cli_settings_done(&st) ||
        st.done)
        goto done;
    if (cli_begin(&st))
        goto done;
    declare_inputs(&st, runs, n_runs);
    int has_fit = subj_fit_present(&st);
    int any_fit = 0;
    for (size_t i = 0; i < n_runs; i++) {
        if (subj_aero_resolve(runs[i].sec, runs[i].aero_setting, has_fit,
                              &runs[i].aero, &st.err))
            goto done;
        any_fit |= runs[i].aero == SUBJ_AERO_FIT;
    }
    if (any_fit)
        subj_fit_need(&st);
    if (cli_check(&st) || st.up_to_date)
        goto done;
    if (any_fit && subj_fit_read(st.session, &fit, &st.err))
        goto done;
    if (prepare(&st, runs, n_runs, &yaw))
        goto done;
    /* every run's work, now that recorded spans are known; all runs are
     * held in memory together */
    double steps = 0, bytes = 0;
    for (size_t i = 0; i < n_runs; i++) {
        if (check_work(&runs[i], &st.err))
            goto done;
        steps += (runs[i].trim + runs[i].duration) / runs[i].dt;
        bytes += (runs[i].duration / runs[i].dt + 1) * 8 *
                 run_doubles_per_sample(&runs[i]);
    }
    if (bf_work_limit(&st.err, BF_EX_USAGE, steps, BF_WORK_MAX_STEPS,
                      "integration steps", "fly fewer or shorter runs",
                      "%s: sim.runs: %zu runs together",
                      cfg_where(cli_section(&st), "runs"), n_runs) ||
        bf_work_limit(&st.err, BF_EX_USAGE, bytes, BF_WORK_MAX_BYTES,
                      "bytes of results", "fly fewer or shorter runs",
                      "%s: sim.runs: %zu runs together",
                      cfg_where(cli_section(&st), "runs"), n_runs))
        goto done;
    sim_job job = {.st = &st, .body = &body, .runs = runs, .n_runs = n_runs,
                   .yaw_curve = yaw, .fit = &fit, .threads = threads};
    for (size_t i = 0; i < n_runs; i++)
        job.steps_total += (size_t)llround(runs[i].duration / runs[i].dt) + 1;
    if (fly_all(&job))
        goto done;
    for (size_t i = 0; i < n_runs; i++) {
        const run *r = &runs[i];
        if (!r->trim_rep.settled)
            cli_info(&st, "run %s: the t = 0 pose did not settle in the %g s "
                     "trim (|w| = %.3g rad/s, |dv/dt| = %.3g m/s^2); written "
                     "with trim_settled = 0", r->name, r->trim,
                     r->trim_rep.residual_rate, r->trim_rep.residual_accel);
        if (r->validate)
            cli_info(&st, "run %s: yaw rate RMS difference %.4f rad/s "
                     "(measured RMS %.4f rad/s)", r->name, r->rms,
                     r->rms_meas);
        if (write_run(st.session, r, &st.err))
            goto done;
    }
    cli_commit(&st);
done:
    for (size_t i = 0; i < n_runs; i++)
        run_free(&runs[i]);
    free(runs);
    sig_curve_free(yaw);
    return cli_end(&st);
}
