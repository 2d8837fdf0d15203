/* pca_sim.c - parallel simulations of Eq. 5 / 8 pose programs and Eq. 6-7
 * (see pca_sim.h).
 * Kept apart from pca.c so the PCA itself links without the dynamics. */
#include "pca_sim.h"
#include "inputs.h"
#include "pool.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct runner {
    const pose_env *env;
    const pca_sim_opts *o;
    pca_job *jobs;
} runner;

int pca_job_program(const pose_env *env, const pca_job *job,
                    pose_program **out, bf_err *e)
{
    enum { M = SK_NDOF };
    size_t n = env->n_frames;
    double pat[M * M]; /* pat[u*M + k] = DOF k of engaged component u */
    int used[M], nu = 0;
    *out = NULL;
    for (int i = 0; i < M; i++)
        if (job->use[i]) {
            for (int k = 0; k < M; k++) /* Eq. 8: mask .* PC_i */
                pat[nu * M + k] = job->mask[k] ? env->pc[k * M + i] : 0.0;
            used[nu++] = i;
        }
    /* Eq. 5 at the frames, then one 45-channel curve through them: the
     * curve's interpolation is linear in its samples, so this is the sum
     * of the interpolated control signals times their patterns, for one
     * interval search per pose instead of one per component. */
    double *q = bf_malloc((size_t)M * n * sizeof *q); /* M rows x n */
    for (int k = 0; k < M; k++) {
        double *row = q + (size_t)k * n;
        for (size_t j = 0; j < n; j++)
            row[j] = env->neutral[k];
        for (int u = 0; u < nu; u++) {
            double w = pat[u * M + k];
            const double *a = env->control + (size_t)used[u] * n;
            if (w != 0.0)
                for (size_t j = 0; j < n; j++)
                    row[j] += a[j] * w;
        }
    }
    sig_curve *c = NULL;
    int rc = sig_curve_new(env->time, n, q, M, &c, e);
    if (rc == 0) {
        *out = pose_program_new(env->neutral);
        pose_program_set_base(*out, c, env->time[0]);
        pose_program_note_recording(*out, env->time[0],
                                    env->time[n - 1] - env->time[0]);
    }
    free(q);
    return rc;
}

/* Mean frame interval of env's control signals (s). */
static double frame_dt(const pose_env *env)
{
    size_t n = env->n_frames;
    return (env->time[n - 1] - env->time[0]) / (double)(n - 1);
}

/* One job: its own pose program and simulator.  Pure apart from job's
 * outputs. */
static int run_job(const pose_env *env, const pca_sim_opts *o, pca_job *job,
                   bf_err *e)
{
    pose_program *pp;
    int rc = pca_job_program(env, job, &pp, e);
    if (rc)
        return rc;
    dyn_sim sim;
    dyn_out out;
    size_t n = env->n_frames;
    double dt = frame_dt(env) / (double)o->substeps;
    dyn_init(&sim, job->body ? job->body : o->body, pose_eval_cb, pp, dt);
    memset(&job->trim, 0, sizeof job->trim);
    if (o->trim_s > 0 && (rc = dyn_trim(&sim, o->trim_s, &job->trim, e)))
        goto done;
    if (o->trim_s <= 0)
        job->trim.settled = 1;
    dyn_output(&sim, &out);
    job->omega[0] = out.yaw_rate;
    for (size_t k = 1; k < n; k++) {
        for (int s = 0; s < o->substeps; s++)
            dyn_step(&sim);
        dyn_output(&sim, &out);
        job->omega[k] = out.yaw_rate;
    }
    for (size_t k = 0; k < n; k++)
        if (!isfinite(job->omega[k])) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "the simulation diverged (yaw rate not finite at "
                         "frame %zu): check the subject and the time step "
                         "(substeps)", k);
            goto done;
        }
done:
    pose_program_free(pp);
    return rc;
}

static int job_fn(void *ctx, size_t i, pool *p, bf_err *e)
{
    const runner *r = ctx;
    return run_job(r->env, r->o, &r->jobs[i], e);
}

int pca_simulate(const pose_env *env, const pca_sim_opts *o, pca_job *jobs,
                 size_t n_jobs, bf_err *e)
{
    if (o->substeps < 1 || o->threads < 0 || !o->body)
        return bf_fail(e, BF_EX_SOFTWARE,
                       "pca_simulate: substeps %d, threads %d, body %p",
                       o->substeps, o->threads, (const void *)o->body);
    /* n_jobs flights over the recording, at frame interval / substeps,
     * after the trim: against the work limits of bf.h */
    size_t n = env->n_frames;
    if (!env->has_pca || !env->control || !env->time || n < 2)
        return bf_fail(e, BF_EX_SOFTWARE, "pca_simulate: %s has no /pca to "
                       "fly (load it with pca_sim_load)",
                       env->source ? env->source : "the session");
    double span = env->time[n - 1] - env->time[0];
    double dt = span / (double)(n - 1) / o->substeps;
    if (bf_work_limit(e, BF_EX_USAGE,
                      (double)n_jobs * (span + o->trim_s) / dt,
                      BF_WORK_MAX_STEPS, "integration steps", "lower "
                      "substeps or trim, or fly fewer components",
                      "%zu flights of %zu frames x %d substeps (+ trim %g "
                      "s)", n_jobs, n, o->substeps, o->trim_s) ||
        bf_work_limit(e, BF_EX_USAGE, 8.0 * (double)n_jobs * (double)n,
                      BF_WORK_MAX_BYTES, "bytes of results", "fly fewer "
                      "components", "%zu flights of %zu frames", n_jobs, n))
        return e->code;
    for (size_t i = 0; i < n_jobs; i++)
        jobs[i].omega = bf_calloc(n, sizeof(double));
    runner r = {.env = env, .o = o, .jobs = jobs};
    pool_batch b = {.n = n_jobs, .threads = o->threads, .job = job_fn,
                    .ctx = &r, .progress = o->progress,
                    .progress_ctx = o->progress_ctx};
    return pool_run(&b, NULL, e);
}

void pca_jobs_free(pca_job *jobs, size_t n_jobs)
{
    if (!jobs)
        return;
    for (size_t i = 0; i < n_jobs; i++) {
        free(jobs[i].omega);
        jobs[i].omega = NULL;
    }
}

int pca_sim_settings(cfg_sec *sec, pca_sim_opts *o, bf_err *e)
{
    long substeps, threads;
    memset(o, 0, sizeof *o);
    if (cfg_int(sec, "substeps", 1, 1, 1000,
                "RK4 steps per frame interval (dt = frame interval / "
                "substeps)", &substeps, e) ||
        cfg_double(sec, "trim", 20.0, 0, 3600,
                   "seconds held in the t = 0 pose before each run, to "
                   "settle fall rate and attitude", &o->trim_s, e) ||
        cfg_int(sec, "threads", 0, 0, POOL_THREADS_MAX,
                "simulations run in parallel; " POOL_THREADS_DOC, &threads,
                e))
        return e->code;
    o->substeps = (int)substeps;
    o->threads = (int)threads;
    return 0;
}

static void fly_progress(void *ctx, size_t done, size_t total)
{
    cli_progress((const cli_stage *)ctx, "simulations", done, total);
}

int pca_fly(cli_stage *st, const pose_env *env, pca_sim_opts *o,
            const body_model *body, pca_job *jobs, size_t n_jobs,
            size_t ref, const char *note_tail, pca_flights *out)
{
    bf_err *e = &st->err;
    size_t N = env->n_frames;
    memset(out, 0, sizeof *out);
    o->body = body;
    o->progress = fly_progress;
    o->progress_ctx = st;
    out->t_start = bf_now();
    if (pca_simulate(env, o, jobs, n_jobs, e))
        return bf_context(e, "%s: ", ss_path(st->session));
    out->t_end = bf_now();
    out->dt = frame_dt(env);
    out->reference = jobs[ref].omega;
    out->err0 = pca_err(out->reference, NULL, N, out->dt); /* Eq. 7 */
    if (!(out->err0 > 0))
        cli_info(st, "warning: the recorded pose gives no yaw rate at all "
                 "(Err_0 = 0): Sim is undefined (NaN)");
    int unsettled = 0;
    double wmax = 0;
    for (size_t j = 0; j < n_jobs; j++)
        if (!jobs[j].trim.settled) {
            unsettled++;
            wmax = fmax(wmax, jobs[j].trim.residual_rate);
        }
    if (unsettled)
        cli_info(st, "note: %d of %zu flights still rotate after the %.3g s "
                 "trim (largest |w| %.3g rad/s): their t = 0 poses are not "
                 "at rest (normal for an asymmetric, turning pose; else "
                 "lengthen the trim)%s", unsettled, n_jobs, o->trim_s, wmax,
                 note_tail);
    return 0;
}

void pca_fly_report(const cli_stage *st, const pose_env *env,
                    const pca_sim_opts *o, size_t n_jobs,
                    const pca_flights *f, double t_written)
{
    size_t N = env->n_frames;
    double wall = f->t_end - f->t_start;
    size_t threads = (size_t)pool_threads(o->threads);
    if (threads > n_jobs)
        threads = n_jobs;
    double simulated = (double)n_jobs * (env->time[N - 1] - env->time[0] +
                                         o->trim_s);
    cli_verbose(st, "%zu simulations of %zu frames (%d substeps, %zu "
                "threads): %.2f s wall, %.0f simulated s, %.1fx real time; "
                "write %.3f s", n_jobs, N, o->substeps, threads, wall,
                simulated, simulated / wall, t_written - f->t_end);
}

static const char *const sim_inputs[] = {PCA_SIM_INPUTS};

void pca_sim_need(cli_stage *st)
{
    for (size_t i = 0; i < BF_LEN(sim_inputs); i++)
        cli_need(st, sim_inputs[i]);
}

int pca_sim_load(ss_file *s, pose_env *env, bf_err *e)
{
    int rc;
    pose_env_init(env);
    for (size_t i = 0; i < BF_LEN(sim_inputs); i++)
        if (!ss_exists(s, sim_inputs[i])) {
            rc = bf_fail(e, BF_EX_NOINPUT, "%s: %s is missing: run the pca "
                         "stage first", ss_path(s), sim_inputs[i]);
            goto done;
        }
    if ((rc = pose_env_load(s, env, e)))
        goto done;
    size_t n = env->n_frames;
    if (n < 2) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: /pca/time: %zu frames, need 2",
                     ss_path(s), n);
        goto done;
    }
    for (size_t j = 1; j < n; j++)
        if (!(env->time[j] > env->time[j - 1])) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: /pca/time is not strictly increasing at frame "
                         "%zu", ss_path(s), j);
            goto done;
        }
done:
    if (rc)
        pose_env_free(env);
    return rc;
}

/* Eq. 6 */
double pca_err(const double *ref, const double *x, size_t n, double dt)
{
    double s = 0;
    for (size_t k = 0; k < n; k++)
        s += fabs(ref[k] - (x ? x[k] : 0.0));
    return s * dt;
}

/* Eq. 7 */
double pca_similarity(const double *ref, const double *x, size_t n,
                      double dt, double *err)
{
    double err0 = pca_err(ref, NULL, n, dt), en = pca_err(ref, x, n, dt);
    if (err)
        *err = en;
    return err0 > 0 ? 1.0 - en / err0 : NAN;
}
