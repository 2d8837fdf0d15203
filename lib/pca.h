/*
 * pca.h - movement components by PCA and what the paper does with them
 * (prefix pca_), paper Sections 2.4.1-2.4.5 (Eq. 1-8):
 *
 *   - pca_compute: neutral pose (row means, Eq. 3), SVD of the centred
 *     45 x N data (Eq. 1), the unit-norm movement components (columns of
 *     PC), singular values, eigenvalues and their fractions, control
 *     signals (Eq. 2), with a fixed sign rule;
 *   - spectra: dominant frequency of a control signal (periodogram peak),
 *     Welch magnitude-squared coherence with the yaw rate, lag and
 *     correlation of pairs of control signals (candidate synergies,
 *     Section 2.4.5); a small radix-2 FFT inside;
 *   - pca_simulate (lib/pca_sim.c): fly many Eq. 5 / Eq. 8 pose
 *     programs (neutral + chosen components, optionally with a DOF mask,
 *     driven by the recorded control signals: pose.h) in parallel, and
 *     the Err / Sim measures of Eq. 6-7.
 *
 * Layout conventions (as in the session file): a data matrix is rows =
 * DOFs, columns = frames, row-major; pc[k * m + i] = DOF k of component i
 * (column i = component i, 0-based here, PC_{i+1} in the paper).
 *
 * "Eigenvalues".  The paper calls the diagonal of S (the singular values)
 * the eigenvalues and quotes them normalised to [0, 1] as "the percentage
 * of total posture variability a movement component is responsible for"
 * ("dominant components > 0.2", "PC6 eigenvalue 0.11", Fig. 3).  That
 * interpretation is the explained-variance fraction, so the paper's
 * numbers are `explained` here: lambda_i / sum lambda, with
 * lambda_i = s_i^2 / (N - 1) the eigenvalues of the covariance matrix
 * (`eigenvalues`).  s_i / sum s (`singular_fractions`) is kept too, for
 * comparison with a literal reading of "normalised S".
 */
#ifndef BF_PCA_H
#define BF_PCA_H

#include <stddef.h>

#include "bf.h"
#include "body.h"
#include "cli.h"
#include "config.h"
#include "dyn.h"
#include "pose.h"
#include "session.h"
#include "skel.h"

/* The sign rule, recorded as an attribute by the pca stage. */
#define PCA_SIGN_RULE                                                       \
    "each component's entry of largest |value| is positive; entries within " \
    "1e-9 of the largest |value| are ties, the lowest DOF index decides"
#define PCA_SIGN_TIE 1e-9

/* Results of pca_compute; every array is malloc'd and owned here. */
typedef struct pca_result {
    size_t m;                  /* DOFs (rows), 45 in the pipeline */
    size_t n;                  /* frames (columns) */
    double *neutral;           /* m: row means (rad), Eq. 3 */
    double *pc;                /* m x m, pc[k*m + i]: DOF k of component i;
                                  unit-norm columns (dimensionless) */
    double *singular;          /* m: singular values s_i of the (weighted)
                                  centred data, descending (rad) */
    double *eigenvalues;       /* m: s_i^2 / (N - 1) (rad^2) */
    double *explained;         /* m: eigenvalues / their sum (1): the
                                  paper's "normalised eigenvalues" */
    double *cumulative;        /* m: running sum of explained (1) */
    double *singular_fractions;/* m: s_i / sum s (1) */
    double *control;           /* m x n: control signals (rad), Eq. 2 */
    size_t rank;               /* components with s_i > 0 (numerically) */
    size_t n_constant;         /* DOFs exactly constant over the frames
                                  (excluded DOFs not counted) */
    int weighted;              /* 1 if weights other than 1 were used */
} pca_result;

/* Options of pca_compute. */
typedef struct pca_opts {
    /* m weights >= 0 or NULL (all 1).  The SVD is of diag(w) * centred
     * data; w = 0 excludes a DOF from the analysis.  Components are then
     * the unit-norm poses diag(1/w) v_i / |diag(1/w) v_i| (1 in place of
     * 1/w for w = 0), and the control signals their exact coordinates
     * (PC^-1 times the centred data), so neutral + PC * control still
     * reproduces the data exactly; without weights PC is orthogonal and
     * control = PC^T * centred data (Eq. 2).  An excluded DOF moves only
     * in one trailing zero-eigenvalue component equal to its unit vector;
     * likewise every exactly constant DOF (zero control signal). */
    const double *weight;
    /* DOF names for messages (m strings) or NULL ("row k"). */
    const char *const *names;
} pca_opts;

/* PCA of the m x n data (row-major, rad).  Requires n >= m >= 1, finite
 * data and at least one included DOF that is not constant.  Zero
 * singular values get a canonical basis of their null space (unit DOF
 * vectors where possible, chosen by a pivoted Gram-Schmidt), so results
 * are reproducible.  Every component then follows PCA_SIGN_RULE (control
 * signals flipped with it).  Returns 0 or BF_EX_DATAERR (too few frames,
 * non-finite value naming DOF and frame, everything constant, bad
 * weights), BF_EX_SOFTWARE (LAPACK failure).  out is zeroed on failure. */
int pca_compute(const double *data, size_t m, size_t n, const pca_opts *o,
                pca_result *out, bf_err *e);
void pca_free(pca_result *r);

/* Apply PCA_SIGN_RULE to v[0], v[stride], ... v[(m-1)*stride].  Returns
 * -1 if v was negated, else 1. */
int pca_sign_rule(double *v, size_t m, size_t stride);

/* --- spectra (Section 4.1: "the same fundamental frequency as the
 * recorded yaw rate") ------------------------------------------------ */

/* In-place complex FFT of length n (a power of 2): X_k = sum_j x_j
 * exp(-2 pi i jk/n) (inverse: + sign, no 1/n).  re, im: n values. */
void pca_fft(double *re, double *im, size_t n, int inverse);

/* Dominant frequency (Hz) of x (n samples at fs Hz): the peak of the
 * periodogram of the Hann-windowed, mean-removed signal zero-padded to a
 * power of 2 >= 2n, over frequencies >= f_min (and > 0), refined by a
 * parabola through the log-power of the peak bin and its neighbours.
 * Returns NaN if x is constant or n < 4. */
double pca_dominant_frequency(const double *x, size_t n, double fs,
                              double f_min);

/* Welch-averaged magnitude-squared coherence of each of the `rows`
 * signals X[r*n .. r*n+n-1] with y (n samples): Hann-windowed segments of
 * seg_len samples (a power of 2, <= n), 50 % overlap, mean removed per
 * segment; trailing samples that fill no segment are not used.
 * coh[r*(seg_len/2+1) + b] is the coherence at b * fs / seg_len Hz, in
 * [0, 1] (0 where either spectrum vanishes).  Returns the number of
 * segments averaged (with 1 segment the coherence is 1 everywhere). */
size_t pca_coherence(const double *X, size_t rows, size_t n, const double *y,
                     size_t seg_len, double *coh);

/* Lag and correlation of pairs of signals (Section 2.4.5): for rows i, j
 * of X (rows x n, zero-mean signals such as control signals), the lag
 * tau in [-max_lag, max_lag] frames maximising |r_ij(tau)|,
 * r_ij(tau) = sum_t x_i(t) x_j(t + tau) / sqrt(E_i E_j) (sum over the
 * overlap), and r_ij at that lag.  tau > 0: x_j follows x_i by tau frames.
 * lag[i*rows + j] (frames; lag[j][i] = -lag[i][j]) and corr[i*rows + j]
 * (signed, symmetric, diagonal 1); a signal of zero energy gives 0 and 0.
 * Ties in |r| go to the smaller |tau|.  max_lag < n. */
void pca_lag_correlation(const double *X, size_t rows, size_t n,
                         size_t max_lag, long *lag, double *corr);

/* --- simulations (lib/pca_sim.c) ----------------------------------- */

/* The /pca datasets a simulation reads (pca_sim_load), for cli_open's
 * input list. */
#define PCA_SIM_INPUTS                                                      \
    "/pca/neutral_pose", "/pca/pc", "/pca/control_signals", "/pca/time"
enum { PCA_SIM_N_INPUTS = 4 };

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
    int threads;        /* worker threads (>= 1) */
    /* Called after each finished job, under the runner's lock (may be
     * NULL). */
    void (*progress)(void *ctx, size_t done, size_t total);
    void *progress_ctx;
} pca_sim_opts;

/* Read substeps, trim and threads from a stage section (documented
 * defaults: 1 substep, 20 s trim (model.md 4), 2 threads).  body is set
 * separately. */
int pca_sim_settings(cfg_sec *sec, pca_sim_opts *o, bf_err *e);

/* The pose function of a job as a pose program (Eq. 5 / 8):
 * pose(t) = neutral + sum_{i : use[i]} alpha_i(t) * (mask .* PC_i), alpha_i
 * the recorded control signal i of env (pose_signal_recorded, unfiltered:
 * C1 cubic Hermite between the frames, signals.h), t = 0 at the first
 * frame.  Returns 0 (*out bound, caller frees) or the signal's error. */
int pca_job_program(const pose_env *env, const pca_job *job,
                    pose_program **out, bf_err *e);

/* Run the jobs (each its own pose program and dyn_sim, in parallel on
 * o->threads threads): simulate from a trim in the t = 0 pose for n
 * frames at dt = mean frame interval / substeps and record the yaw rate
 * at each frame (omega[0] after the trim, omega[k] after k frame
 * intervals).  Returns 0 or the first job's error. */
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

/* Eq. 6 (in pca.c): Err = sum_k |ref_k - x_k| * dt (rad); x = NULL means zero
 * (Err_0 of Eq. 7). */
double pca_err(const double *ref, const double *x, size_t n, double dt);

#endif
