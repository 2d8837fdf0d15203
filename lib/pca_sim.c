/* pca_sim.c - parallel simulations of pose tracks and Eq. 6-7 (see
 * pca_sim.h; pca_model_read: pca.h).
 * Kept apart from pca.c so the PCA itself links without the dynamics. */
#include "pca_sim.h"
#include "pool.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct runner {
    const pca_model *md;
    const pca_sim_opts *o;
    pca_job *jobs;
} runner;

/* One job: its own track and simulator.  Pure apart from job's outputs. */
static int run_job(const pca_model *md, const pca_sim_opts *o, pca_job *job,
                   bf_err *e)
{
    pca_track tr;
    int rc = pca_track_init(&tr, md->neutral, md->pc, md->control, md->time,
                            md->n, job->use, job->mask, e);
    if (rc)
        return rc;
    dyn_sim sim;
    dyn_out out;
    double dt = tr.dt_mean / (double)o->substeps;
    dyn_init(&sim, job->body ? job->body : o->body, pca_track_cb, &tr, dt);
    memset(&job->trim, 0, sizeof job->trim);
    if (o->trim_s > 0 && (rc = dyn_trim(&sim, o->trim_s, &job->trim, e)))
        goto done;
    if (o->trim_s <= 0)
        job->trim.settled = 1;
    dyn_output(&sim, &out);
    job->omega[0] = out.yaw_rate;
    for (size_t k = 1; k < md->n; k++) {
        for (int s = 0; s < o->substeps; s++)
            dyn_step(&sim);
        dyn_output(&sim, &out);
        job->omega[k] = out.yaw_rate;
    }
    for (size_t k = 0; k < md->n; k++)
        if (!isfinite(job->omega[k])) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "the simulation diverged (yaw rate not finite at "
                         "frame %zu): check the subject and the time step "
                         "(substeps)", k);
            goto done;
        }
done:
    pca_track_free(&tr);
    return rc;
}

static int job_fn(void *ctx, size_t i, pool *p, bf_err *e)
{
    const runner *r = ctx;
    return run_job(r->md, r->o, &r->jobs[i], e);
}

int pca_simulate(const pca_model *md, const pca_sim_opts *o, pca_job *jobs,
                 size_t n_jobs, bf_err *e)
{
    if (o->substeps < 1 || o->threads < 0 || !o->body)
        return bf_fail(e, BF_EX_SOFTWARE,
                       "pca_simulate: substeps %d, threads %d, body %p",
                       o->substeps, o->threads, (const void *)o->body);
    /* n_jobs flights over the recording, at frame interval / substeps,
     * after the trim: against the work limits of bf.h */
    double span = md->time[md->n - 1] - md->time[0];
    double dt = span / (double)(md->n - 1) / o->substeps;
    if (bf_work_limit(e, BF_EX_USAGE,
                      (double)n_jobs * (span + o->trim_s) / dt,
                      BF_WORK_MAX_STEPS, "integration steps", "lower "
                      "substeps or trim, or fly fewer components",
                      "%zu flights of %zu frames x %d substeps (+ trim %g "
                      "s)", n_jobs, md->n, o->substeps, o->trim_s) ||
        bf_work_limit(e, BF_EX_USAGE, 8.0 * (double)n_jobs * (double)md->n,
                      BF_WORK_MAX_BYTES, "bytes of results", "fly fewer "
                      "components", "%zu flights of %zu frames", n_jobs,
                      md->n))
        return e->code;
    for (size_t i = 0; i < n_jobs; i++)
        jobs[i].omega = bf_calloc(md->n, sizeof(double));
    runner r = {.md = md, .o = o, .jobs = jobs};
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

int pca_fly(cli_stage *st, const pca_model *md, pca_sim_opts *o,
            const body_model *body, pca_job *jobs, size_t n_jobs,
            size_t ref, const char *note_tail, pca_flights *out)
{
    bf_err *e = &st->err;
    size_t N = md->n;
    memset(out, 0, sizeof *out);
    o->body = body;
    o->progress = fly_progress;
    o->progress_ctx = st;
    out->t_start = bf_now();
    if (pca_simulate(md, o, jobs, n_jobs, e))
        return bf_context(e, "%s: ", ss_path(st->session));
    out->t_end = bf_now();
    out->dt = (md->time[N - 1] - md->time[0]) / (double)(N - 1);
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

void pca_fly_report(const cli_stage *st, const pca_model *md,
                    const pca_sim_opts *o, size_t n_jobs,
                    const pca_flights *f, double t_written)
{
    size_t N = md->n;
    double wall = f->t_end - f->t_start;
    size_t threads = (size_t)pool_threads(o->threads);
    if (threads > n_jobs)
        threads = n_jobs;
    double simulated = (double)n_jobs * (md->time[N - 1] - md->time[0] +
                                         o->trim_s);
    cli_verbose(st, "%zu simulations of %zu frames (%d substeps, %zu "
                "threads): %.2f s wall, %.0f simulated s, %.1fx real time; "
                "write %.3f s", n_jobs, N, o->substeps, threads, wall,
                simulated, simulated / wall, t_written - f->t_end);
}

void pca_model_free(pca_model *md)
{
    if (!md)
        return;
    free(md->neutral);
    free(md->pc);
    free(md->control);
    free(md->time);
    memset(md, 0, sizeof *md);
}

int pca_model_read(ss_file *s, pca_model *md, bf_err *e)
{
    size_t r, c, n;
    int rc;
    memset(md, 0, sizeof *md);
    if ((rc = ss_read_matrix_finite(s, "/pca/neutral_pose", SK_NDOF, 1, &r,
                                    &c, &md->neutral, e)) ||
        (rc = ss_read_matrix_finite(s, "/pca/pc", SK_NDOF, SK_NDOF, &r, &c,
                                    &md->pc, e)) ||
        (rc = ss_read_matrix_finite(s, "/pca/time", 0, 1, &n, &c, &md->time,
                                    e)) ||
        (rc = ss_read_matrix_finite(s, "/pca/control_signals", SK_NDOF, n, &r,
                                    &c, &md->control, e)))
        goto done;
    md->n = n;
    if (n < 2) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: /pca/time: %zu frames, need 2",
                     ss_path(s), n);
        goto done;
    }
    for (size_t j = 1; j < n; j++)
        if (!(md->time[j] > md->time[j - 1])) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: /pca/time is not strictly increasing at frame "
                         "%zu", ss_path(s), j);
            goto done;
        }
done:
    if (rc)
        pca_model_free(md);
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
