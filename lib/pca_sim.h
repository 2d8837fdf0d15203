/*
 * pca_sim.h - flights of PCA pose tracks and what the paper measures on
 * them (prefix pca_, lib/pca_sim.c), paper Sections 2.4.3-2.4.4 (Eq. 5-8):
 * the /pca arrays a flight needs (pca_sim_load), the Eq. 5 / 8 pose
 * function as a pose program (pose.h), the simulating stages' settings (substeps, trim, threads), many flights
 * in parallel on the worker pool (pool.h), the Err / Sim measures of
 * Eq. 6-7, and the stages' progress and -v report lines.
 */
#ifndef BF_PCA_SIM_H
#define BF_PCA_SIM_H

#include <stddef.h>

#include "bf.h"
#include "body.h"
#include "cli.h"
#include "config.h"
#include "dyn.h"
#include "pca.h"
#include "pose.h"
#include "session.h"
#include "skel.h"

/* The datasets pca_sim_load reads. */
#define PCA_SIM_INPUTS                                                      \
    "/pca/neutral_pose", "/pca/pc", "/pca/control_signals", "/pca/time"

/* Declare PCA_SIM_INPUTS as inputs of st, inside its open transaction
 * (cli_begin). */
void pca_sim_need(cli_stage *st);

/* Load the session's /pca into env (pose_env_load, the one /pca loader)
 * and check what flying it needs: pc, neutral pose, control signals and
 * at least 2 strictly increasing times.  Errors name the file and
 * dataset: missing = 66, wrong shape, non-finite value, too few frames or
 * time not increasing = 65.  env is freed on failure. */
int pca_sim_load(ss_file *s, pose_env *env, bf_err *e);

/* One simulation: the components and DOFs engaged, and its outputs. */
typedef struct pca_job {
    unsigned char use[SK_NDOF];   /* components engaged */
    unsigned char mask[SK_NDOF];  /* DOFs engaged (Eq. 8; all 1 = Eq. 5) */
    double *omega;                /* n: yaw rate at the frames (rad/s),
                                     allocated by pca_simulate */
    dyn_trim_report trim;
    const body_model *body;       /* the body flown; NULL = the options'
                                     (a run flying other coefficients) */
} pca_job;

/* Settings shared by the simulating stages. */
typedef struct pca_sim_opts {
    const body_model *body;
    int substeps;       /* RK4 steps per frame interval (>= 1) */
    double trim_s;      /* seconds of trim in the t = 0 pose */
    int threads;        /* worker threads, 0 = all cores (pool.h) */
    /* Called after each finished job, under the runner's lock (may be
     * NULL). */
    void (*progress)(void *ctx, size_t done, size_t total);
    void *progress_ctx;
} pca_sim_opts;

/* Read substeps, trim and threads from a stage section (documented
 * defaults: 1 substep, 20 s trim (model.md 4), threads 0 = all cores).
 * body is set separately. */
int pca_sim_settings(cfg_sec *sec, pca_sim_opts *o, bf_err *e);

/* The pose function of a job as a pose program (Eq. 5 / 8):
 * pose(t) = neutral + sum_{i : use[i]} alpha_i(t) * (mask .* PC_i), alpha_i
 * the recorded control signal i of env, unfiltered, t = 0 at the first
 * frame: the poses at the frames, interpolated by one 45-channel C1 cubic
 * Hermite curve (sig_curve, signals.h; the same as interpolating each
 * alpha_i, the interpolation being linear).  Returns 0 (*out bound, caller
 * frees) or BF_EX_DATAERR naming a bad time or sample. */
int pca_job_program(const pose_env *env, const pca_job *job,
                    pose_program **out, bf_err *e);

/* Run the jobs (each its own pose program and dyn_sim, in parallel on
 * o->threads threads, lib/pool.h): simulate from a trim in the t = 0 pose
 * for n frames at dt = mean frame interval / substeps and record the yaw
 * rate at each frame (omega[0] after the trim, omega[k] after k frame
 * intervals).  Returns 0 or the error of the failing job of lowest index
 * (pool.h: the same whatever the thread count). */
int pca_simulate(const pose_env *env, const pca_sim_opts *o, pca_job *jobs,
                 size_t n_jobs, bf_err *e);
void pca_jobs_free(pca_job *jobs, size_t n_jobs);

/* What pca_fly measured for a Sim stage. */
typedef struct pca_flights {
    double dt;                /* mean frame interval of the model (s) */
    const double *reference;  /* yaw rate of the reference flight (rad/s),
                                 env->n_frames values, owned by its job */
    double err0;              /* Err_0 of the reference (rad, Eq. 6-7) */
    double t_start, t_end;    /* bf_now() around the flights (s) */
} pca_flights;

/* The flights of a Sim stage (similarity, dofrank): set o->body = body and
 * progress lines on st ("simulations"), run pca_simulate, and measure
 * Err_0 of jobs[ref] (the recorded pose).  Says a warning when Err_0 = 0
 * (Sim undefined) and a note naming how many flights did not settle in
 * the trim (followed by `note_tail`, e.g. "; see /similarity/trim_settled",
 * or ""). Returns 0 or st->err's code (prefixed with the session path). */
int pca_fly(cli_stage *st, const pose_env *env, pca_sim_opts *o,
            const body_model *body, pca_job *jobs, size_t n_jobs,
            size_t ref, const char *note_tail, pca_flights *out);

/* The -v line after the commit: flights, frames, substeps, threads, wall
 * and simulated seconds, and the write time t_written - f->t_end (s;
 * t_written = bf_now() when the outputs were written). */
void pca_fly_report(const cli_stage *st, const pose_env *env,
                    const pca_sim_opts *o, size_t n_jobs,
                    const pca_flights *f, double t_written);

/* Eq. 6: Err = sum_k |ref_k - x_k| * dt (rad) over n samples of yaw rate
 * (rad/s) at interval dt (s); x = NULL means zero (Err_0 of Eq. 7). */
double pca_err(const double *ref, const double *x, size_t n, double dt);

/* Eq. 7: Sim = 1 - Err / Err_0, Err = pca_err(ref, x) (Eq. 6) and
 * Err_0 = pca_err(ref, NULL): how much of the reference flight's yaw rate
 * ref the flight x reproduces (1 = all; x = NULL gives 0).  NaN when
 * Err_0 is not > 0 (a reference that does not turn: Sim undefined).
 * *err (may be NULL) receives Err (rad). */
double pca_similarity(const double *ref, const double *x, size_t n,
                      double dt, double *err);

#endif
