/* fit.c - calibrating the six aerodynamic coefficients (and a moment bias
 * and the tunnel's air speed) to a recording by windowed replays and GSL's
 * trust-region Levenberg-Marquardt (see fit.h; issue 12, paper Sec. 2.1,
 * model.md 4-5). */
#include "fit.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "dyn.h"
#include "pool.h"
#include "quat.h"

/* Weighted residual given to a sample of a diverged window (the trust
 * region then rejects the step that made it diverge). */
#define FIT_PENALTY 1e3
/* Largest body rate before a window counts as diverged (rad/s). */
#define FIT_MAX_RATE 100.0

const char *const fit_param_names[] = {
    "C_D", "C_L", "C_M", "C_pitch", "C_yaw", "C_roll",
    "moment_bias_x", "moment_bias_y", "moment_bias_z", "air_speed", NULL};
const char *const fit_channel_names[] = {
    "roll_rate", "pitch_rate", "yaw_rate", "roll", "pitch",
    "horizontal_velocity", "vertical_velocity", NULL};
const char *const fit_component_names[] = {
    "roll_rate", "pitch_rate", "yaw_rate", "roll", "pitch",
    "horizontal_velocity_x", "horizontal_velocity_y", "vertical_velocity",
    NULL};
const char *const fit_split_names[] = {"fit", "held_out", "validation",
                                       NULL};

const char *fit_param_units(int p)
{
    return p < FIT_NCOEF ? "1" : p == FIT_AIR_SPEED ? "m/s" : "N m";
}

int fit_param_log(int p) { return p < FIT_NCOEF; }

const char *fit_channel_units(int c)
{
    return c <= FIT_YAW_RATE ? "rad/s" : c <= FIT_PITCH ? "rad" : "m/s";
}

int fit_channel_width(int c) { return c == FIT_HORIZONTAL ? 2 : 1; }

int fit_component_channel(int k)
{
    return k <= FIT_HORIZONTAL ? k : k - 1;
}

double fit_channel_paper_rms(int c)
{
    /* Sec. 2.1: "0.15 rad/s, 0.45 m/s (horizontal), and 1.5 m/s
     * (vertical)" */
    if (c <= FIT_YAW_RATE)
        return 0.15;
    if (c == FIT_HORIZONTAL)
        return 0.45;
    if (c == FIT_VERTICAL)
        return 1.5;
    return NAN;
}

void fit_theta_of_body(const body_model *b, double air_speed,
                       double th[FIT_NPARAM])
{
    th[FIT_C_D] = b->C_D;
    th[FIT_C_L] = b->C_L;
    th[FIT_C_M] = b->C_M;
    th[FIT_C_PITCH] = b->C_pitch;
    th[FIT_C_YAW] = b->C_yaw;
    th[FIT_C_ROLL] = b->C_roll;
    for (int i = 0; i < 3; i++)
        th[FIT_BIAS_X + i] = b->moment_bias[i];
    th[FIT_AIR_SPEED] = air_speed;
}

void fit_theta_apply(const double th[FIT_NPARAM], body_model *b)
{
    b->C_D = th[FIT_C_D];
    b->C_L = th[FIT_C_L];
    b->C_M = th[FIT_C_M];
    b->C_pitch = th[FIT_C_PITCH];
    b->C_yaw = th[FIT_C_YAW];
    b->C_roll = th[FIT_C_ROLL];
    for (int i = 0; i < 3; i++)
        b->moment_bias[i] = th[FIT_BIAS_X + i];
}

/* ---- the recording -------------------------------------------------- */

/* Roll and pitch attitude of q_IB (fit.h, enum fit_channel). */
static void attitude_angles(const double q[4], double *roll, double *pitch)
{
    double R[9];
    qt_to_R(q, R);
    /* X_B . z = R[6], Z_B . z = R[8] */
    *roll = -asin(fmax(-1.0, fmin(1.0, R[6])));
    *pitch = asin(fmax(-1.0, fmin(1.0, R[8])));
}

static int check_finite(const double *x, size_t n, size_t width,
                        const char *source, const char *name, bf_err *e)
{
    for (size_t k = 0; k < n * width; k++)
        if (!isfinite(x[k]))
            return bf_fail(e, BF_EX_DATAERR,
                           "%s: %s: value %zu of frame %zu is not finite "
                           "(%g); the fit needs a clean recording: cut the "
                           "bad frames out before importing it",
                           source, name, k % width + 1, k / width, x[k]);
    return 0;
}

static double *dup(const double *x, size_t n)
{
    double *y = bf_malloc(n * sizeof *y);
    memcpy(y, x, n * sizeof *y);
    return y;
}

int fit_recording_init(fit_recording *r, const char *source,
                       const body_model *b, const double *t, size_t n,
                       const double *q, const double *w, const double *yaw,
                       const double *pelvis, const pose_program *pose,
                       double smooth, const char *const names[5], bf_err *e)
{
    memset(r, 0, sizeof *r);
    r->source = source;
    if (n < 3)
        return bf_fail(e, BF_EX_DATAERR, "%s: %s: %zu frames; the fit needs "
                       "a recording of at least one window", source,
                       names[0], n);
    if (check_finite(t, n, 1, source, names[0], e) ||
        check_finite(q, n, 4, source, names[1], e) ||
        check_finite(w, n, 3, source, names[2], e) ||
        check_finite(yaw, n, 1, source, names[3], e) ||
        (pelvis && check_finite(pelvis, n, 3, source, names[4], e)))
        return e->code;
    for (size_t k = 1; k < n; k++)
        if (!(t[k] > t[k - 1]))
            return bf_fail(e, BF_EX_DATAERR, "%s: %s: times not strictly "
                           "increasing at frame %zu", source, names[0], k);
    r->n = n;
    r->t = dup(t, n);
    r->q = dup(q, 4 * n);
    r->w = dup(w, 3 * n);
    r->yaw = dup(yaw, n);
    r->pose = pose;
    r->state_smoothing = smooth;
    double dt_mean = (t[n - 1] - t[0]) / (double)(n - 1);
    size_t m = (size_t)llround(0.5 * smooth / dt_mean);
    /* rates averaged over +-m frames (m = 0: as measured) */
    r->w0 = bf_malloc(3 * n * sizeof *r->w0);
    for (size_t k = 0; k < n; k++) {
        size_t a = k > m ? k - m : 0, z = k + m < n ? k + m : n - 1;
        for (int i = 0; i < 3; i++) {
            double s = 0;
            for (size_t j = a; j <= z; j++)
                s += w[3 * j + i];
            r->w0[3 * k + i] = s / (double)(z - a + 1);
        }
    }
    if (!pelvis)
        return 0;
    /* CG position p_pelvis + R(q) cg_B(pose) (model.md 3), then its
     * local least-squares slope over +-m frames */
    double *c = bf_malloc(3 * n * sizeof *c);
    body_props *bp = bf_malloc(sizeof *bp);
    for (size_t k = 0; k < n; k++) {
        double ang[SK_NDOF], R[9], g[3];
        pose_eval(pose, t[k] - t[0], ang);
        body_mass_props(b, ang, NULL, bp);
        qt_to_R(&q[4 * k], R);
        qt_mat_vec(R, bp->cg, g);
        for (int i = 0; i < 3; i++)
            c[3 * k + i] = pelvis[3 * k + i] + g[i];
    }
    free(bp);
    r->v = bf_malloc(3 * n * sizeof *r->v);
    double sz = 0;
    if (m < 1)
        m = 1; /* a slope needs the two neighbours */
    for (size_t k = 0; k < n; k++) {
        size_t a = k > m ? k - m : 0, z = k + m < n ? k + m : n - 1;
        double tm = 0;
        for (size_t j = a; j <= z; j++)
            tm += t[j];
        tm /= (double)(z - a + 1);
        for (int i = 0; i < 3; i++) {
            double sxy = 0, sxx = 0, cm = 0;
            for (size_t j = a; j <= z; j++)
                cm += c[3 * j + i];
            cm /= (double)(z - a + 1);
            for (size_t j = a; j <= z; j++) {
                double dtj = t[j] - tm;
                sxy += dtj * (c[3 * j + i] - cm);
                sxx += dtj * dtj;
            }
            r->v[3 * k + i] = sxy / sxx;
        }
        sz += r->v[3 * k + 2];
    }
    r->mean_vz = sz / (double)n;
    free(c);
    return 0;
}

void fit_recording_free(fit_recording *r)
{
    free(r->t);
    free(r->q);
    free(r->w);
    free(r->yaw);
    free(r->v);
    free(r->w0);
    memset(r, 0, sizeof *r);
}

/* ---- windows ---------------------------------------------------------- */

size_t fit_windows(const fit_recording *rec, int rec_index, double length,
                   long every, double range_t0, double range_t1,
                   int split_all, fit_window **win, size_t *n_win)
{
    size_t added = 0, k0 = 0, i = 0;
    const double *t = rec->t;
    double dt_mean = (t[rec->n - 1] - t[0]) / (double)(rec->n - 1);
    while (k0 < rec->n) {
        double end = t[k0] + length;
        size_t k1 = k0;
        while (k1 + 1 < rec->n && t[k1 + 1] <= end + 1e-6 * dt_mean)
            k1++;
        if (t[k1] < end - 0.5 * dt_mean || k1 == k0)
            break; /* the last partial window */
        fit_window w = {rec_index, k0, k1, FIT_SPLIT_FIT};
        double ts = t[k0] - t[0];
        if (split_all >= 0)
            w.split = split_all;
        else if ((every > 0 && (long)(i % (size_t)every) == every - 1) ||
                 (range_t1 > range_t0 && ts >= range_t0 && ts < range_t1))
            w.split = FIT_SPLIT_HELD_OUT;
        *win = bf_realloc(*win, (*n_win + 1) * sizeof **win);
        (*win)[(*n_win)++] = w;
        added++;
        i++;
        k0 = k1;
    }
    return added;
}

/* Samples of a window: frames k0 + decimate, k0 + 2 decimate, ... <= k1. */
static size_t window_samples(const fit_problem *P, const fit_window *w)
{
    return (w->k1 - w->k0) / (size_t)P->decimate;
}

/* ---- one window's flight ---------------------------------------------- */

/* The 8 measured components at frame k (fit.h, FIT_NCOMP). */
static void measured(const fit_recording *R, size_t k, double m[FIT_NCOMP])
{
    m[0] = R->w[3 * k + 2];
    m[1] = R->w[3 * k + 0];
    m[2] = R->yaw[k];
    attitude_angles(&R->q[4 * k], &m[3], &m[4]);
    for (int i = 0; i < 3; i++)
        m[5 + i] = R->v ? R->v[3 * k + i] : NAN;
}

/* Fly window w with theta; sim receives window_samples x FIT_NCOMP
 * values (NaN after a divergence).  Returns 1 if it diverged. */
static int fly_window(const fit_problem *P, const double *theta,
                      const fit_window *w, double *sim)
{
    const fit_recording *R = P->rec[w->rec];
    body_model *b = bf_malloc(sizeof *b);
    dyn_sim *sm = bf_malloc(sizeof *sm);
    *b = P->body;
    fit_theta_apply(theta, b);
    size_t ns = window_samples(P, w), k0 = w->k0;
    double W = theta[FIT_AIR_SPEED], v[3] = {0, 0, 0}, p[3] = {0, 0, 0};
    double tau0 = R->t[k0] - R->t[0];
    dyn_init(sm, b, pose_eval_cb, (void *)R->pose, P->dt);
    if (R->v) {
        for (int i = 0; i < 3; i++)
            v[i] = R->v[3 * k0 + i];
        v[2] -= W; /* through the air (the tunnel air moves up at W) */
    } else {
        /* no positions: falling at the analytic terminal speed of the
         * window's first pose (as dyn_init) */
        double ang[SK_NDOF], below[3] = {0, 1, 0};
        pose_eval(R->pose, tau0, ang);
        double den = b->rho * b->C_D * body_exposed_area(b, ang, below);
        v[2] = den > 0 ? -sqrt(2 * b->total_mass * b->g / den) : 0;
    }
    dyn_set_state(sm, tau0, p, v, &R->q[4 * k0], &R->w0[3 * k0]);
    int diverged = 0;
    size_t j = 0;
    for (size_t k = k0; k < w->k1 && j < ns; k++) {
        double span = R->t[k + 1] - R->t[k];
        long nsub = (long)ceil(span / P->dt - 1e-9);
        if (nsub < 1)
            nsub = 1;
        sm->dt = span / (double)nsub;
        for (long s = 0; s < nsub && !diverged; s++)
            dyn_step(sm);
        if ((k + 1 - k0) % (size_t)P->decimate)
            continue;
        double *o = sim + FIT_NCOMP * j++;
        dyn_out out;
        if (!diverged) {
            dyn_output(sm, &out);
            double wn = sqrt(qt_dot(out.w_body, out.w_body));
            diverged = !isfinite(wn) || wn > FIT_MAX_RATE ||
                       !isfinite(out.v[2]);
        }
        if (diverged) {
            for (int i = 0; i < FIT_NCOMP; i++)
                o[i] = NAN;
            continue;
        }
        o[0] = out.w_body[2];
        o[1] = out.w_body[0];
        o[2] = out.yaw_rate;
        attitude_angles(out.q, &o[3], &o[4]);
        o[5] = out.v[0];
        o[6] = out.v[1];
        o[7] = out.v[2] + W; /* the recording's (ground) frame */
    }
    free(b);
    free(sm);
    return diverged;
}

/* ---- parallel flights ----------------------------------------------------- */

/* A batch: n_theta parameter vectors x the windows listed in wl; the
 * flight of theta c, window wl[i] goes to out[c] + off[i] * FIT_NCOMP. */
typedef struct batch {
    const fit_problem *P;
    size_t n_theta;
    const double *theta;     /* n_theta x FIT_NPARAM */
    const size_t *wl;        /* window indices */
    const size_t *off;       /* sample offset of each listed window */
    size_t n_wl;
    double **out;            /* n_theta buffers */
    size_t *n_div;           /* n_theta counters */
    unsigned char *div;      /* n_theta x n_wl: flight diverged */
    const char *phase;
    size_t prog_base, prog_total;
} batch;

/* Job i of the pool: theta i / n_wl, window i % n_wl. */
static int batch_job(void *ctx, size_t i, pool *p, bf_err *e)
{
    batch *B = ctx;
    size_t c = i / B->n_wl, j = i % B->n_wl;
    assert(c < B->n_theta && B->wl[j] < B->P->n_win);
    B->div[i] = fly_window(B->P, B->theta + c * FIT_NPARAM,
                           &B->P->win[B->wl[j]],
                           B->out[c] + B->off[j] * FIT_NCOMP) != 0;
    return 0;
}

static void batch_progress(void *ctx, size_t done, size_t total)
{
    const batch *B = ctx;
    if (B->prog_total)
        B->P->progress(B->P->progress_ctx, B->phase, B->prog_base + done,
                       B->prog_total);
}

/* Run a batch on P->threads threads (lib/pool.h; the flights cannot
 * fail: a diverged one is counted). */
static void batch_run(batch *B)
{
    size_t total = B->n_theta * B->n_wl;
    B->div = bf_calloc(total ? total : 1, 1);
    pool_batch pb = {.n = total, .threads = B->P->threads, .job = batch_job,
                     .ctx = B,
                     .progress = B->P->progress ? batch_progress : NULL,
                     .progress_ctx = B};
    bf_err e;
    bf_err_clear(&e);
    int rc = pool_run(&pb, NULL, &e);
    assert(rc == 0); /* threads >= 0 and the jobs do not fail */
    (void)rc;
    memset(B->n_div, 0, B->n_theta * sizeof *B->n_div);
    for (size_t i = 0; i < total; i++)
        B->n_div[i / B->n_wl] += B->div[i];
    free(B->div);
    B->div = NULL;
}

/* The windows of the splits in split_mask: indices and sample offsets;
 * returns the count, *n_samples the samples. */
static size_t list_windows(const fit_problem *P, unsigned split_mask,
                           size_t **wl, size_t **off, size_t *n_samples)
{
    size_t n = 0, s = 0;
    *wl = bf_malloc((P->n_win + 1) * sizeof **wl);
    *off = bf_malloc((P->n_win + 1) * sizeof **off);
    for (size_t i = 0; i < P->n_win; i++)
        if (split_mask & (1u << P->win[i].split)) {
            (*wl)[n] = i;
            (*off)[n] = s;
            s += window_samples(P, &P->win[i]);
            n++;
        }
    *n_samples = s;
    return n;
}

int fit_fly(const fit_problem *P, const double theta[FIT_NPARAM],
            fit_flight *out, bf_err *e)
{
    size_t *wl, *off, ns;
    memset(out, 0, sizeof *out);
    size_t nw = list_windows(P, ~0u, &wl, &off, &ns);
    out->n_samples = ns;
    out->sim = bf_malloc((ns + 1) * FIT_NCOMP * sizeof *out->sim);
    out->meas = bf_malloc((ns + 1) * FIT_NCOMP * sizeof *out->meas);
    out->time = bf_malloc((ns + 1) * sizeof *out->time);
    out->window = bf_malloc((ns + 1) * sizeof *out->window);
    for (size_t i = 0; i < nw; i++) {
        const fit_window *w = &P->win[wl[i]];
        const fit_recording *R = P->rec[w->rec];
        size_t m = window_samples(P, w);
        for (size_t j = 0; j < m; j++) {
            size_t k = w->k0 + (j + 1) * (size_t)P->decimate;
            measured(R, k, out->meas + (off[i] + j) * FIT_NCOMP);
            out->time[off[i] + j] = R->t[k];
            out->window[off[i] + j] = wl[i];
        }
    }
    batch B;
    memset(&B, 0, sizeof B);
    B.P = P;
    B.n_theta = 1;
    B.theta = theta;
    B.wl = wl;
    B.off = off;
    B.n_wl = nw;
    B.out = &out->sim;
    B.n_div = &out->n_diverged;
    batch_run(&B);
    free(wl);
    free(off);
    (void)e;
    return 0;
}

void fit_flight_free(fit_flight *f)
{
    free(f->sim);
    free(f->meas);
    free(f->time);
    free(f->window);
    memset(f, 0, sizeof *f);
}

void fit_flight_rms(const fit_problem *P, const fit_flight *f,
                    double rms[FIT_NCHAN * FIT_NSPLIT])
{
    double sum[FIT_NCHAN * FIT_NSPLIT] = {0};
    size_t cnt[FIT_NSPLIT] = {0};
    int bad[FIT_NSPLIT] = {0};
    for (size_t j = 0; j < f->n_samples; j++) {
        int sp = P->win[f->window[j]].split;
        const double *s = f->sim + j * FIT_NCOMP, *m = f->meas + j * FIT_NCOMP;
        cnt[sp]++;
        for (int k = 0; k < FIT_NCOMP; k++) {
            double d = s[k] - m[k];
            int c = fit_component_channel(k);
            if (isnan(s[k]))
                bad[sp] = 1;
            sum[c * FIT_NSPLIT + sp] += d * d;
        }
    }
    for (int c = 0; c < FIT_NCHAN; c++)
        for (int sp = 0; sp < FIT_NSPLIT; sp++)
            rms[c * FIT_NSPLIT + sp] =
                cnt[sp] && !bad[sp] && (P->available >> c & 1)
                    ? sqrt(sum[c * FIT_NSPLIT + sp] / (double)cnt[sp])
                    : NAN;
}

/* ---- residual vectors --------------------------------------------------- */

/* Components of channels `mask`, in order; returns the count. */
static int mask_components(unsigned mask, int comp[FIT_NCOMP])
{
    int n = 0;
    for (int k = 0; k < FIT_NCOMP; k++)
        if (mask >> fit_component_channel(k) & 1)
            comp[n++] = k;
    return n;
}

/* Weighted residuals (sim - meas) / noise of ns samples, components comp
 * (nc), into r (ns * nc). */
static void weighted(const fit_problem *P, const double *sim,
                     const double *meas, size_t ns, const int *comp, int nc,
                     double *r)
{
    for (size_t j = 0; j < ns; j++)
        for (int i = 0; i < nc; i++) {
            int k = comp[i];
            double s = sim[j * FIT_NCOMP + k], m = meas[j * FIT_NCOMP + k];
            double x = (s - m) / P->noise[fit_component_channel(k)];
            r[j * (size_t)nc + (size_t)i] = isfinite(x) ? x : FIT_PENALTY;
        }
}

/* ---- the solver ------------------------------------------------------------- */

typedef struct solver {
    const fit_problem *P;
    const fit_opts *o;
    int nf, idx[FIT_NPARAM];
    double ul[FIT_NPARAM], uh[FIT_NPARAM], u0[FIT_NPARAM];
    size_t *wl, *off, n_wl, ns;  /* the fit windows */
    double *meas;                /* ns x FIT_NCOMP */
    int comp[FIT_NCOMP], ncomp;  /* objective components */
    size_t n_data, n_prior, n_rows;
    double *buf;                 /* (nf + 1) x ns x FIT_NCOMP */
    double *theta;               /* (2 nf + 1) x FIT_NPARAM */
    double *last_x, *last_f;     /* cached f (GSL calls df after f at the
                                    same x) */
    int have_last;
    long n_eval;
    size_t prog_done, prog_total;
} solver;

static double logistic(double x) { return 1 / (1 + exp(-x)); }

/* theta of the unconstrained x (free variables) */
static void theta_of_x(const solver *S, const double *x, double *th)
{
    memcpy(th, S->o->start, FIT_NPARAM * sizeof *th);
    for (int j = 0; j < S->nf; j++) {
        int p = S->idx[j];
        double u = S->ul[p] + (S->uh[p] - S->ul[p]) * logistic(x[j]);
        th[p] = fit_param_log(p) ? exp(u) : u;
    }
}

static double u_of_theta(int p, double v) { return fit_param_log(p) ? log(v) : v; }

/* Fly n thetas (rows of S->theta) over the fit windows into S->buf. */
static void fly_thetas(solver *S, size_t n, const char *phase)
{
    double *outs[2 * FIT_NPARAM + 1];
    size_t ndiv[2 * FIT_NPARAM + 1];
    for (size_t c = 0; c < n; c++)
        outs[c] = S->buf + c * S->ns * FIT_NCOMP;
    batch B;
    memset(&B, 0, sizeof B);
    B.P = S->P;
    B.n_theta = n;
    B.theta = S->theta;
    B.wl = S->wl;
    B.off = S->off;
    B.n_wl = S->n_wl;
    B.out = outs;
    B.n_div = ndiv;
    B.phase = phase;
    B.prog_base = S->prog_done;
    B.prog_total = S->prog_total;
    batch_run(&B);
    S->prog_done += n * S->n_wl;
    if (S->prog_done > S->prog_total)
        S->prog_total = S->prog_done;
    S->n_eval += (long)n;
}

/* Residual vector (data then prior) of flight c of S->buf and theta th. */
static void residual(const solver *S, size_t c, const double *th, double *r)
{
    weighted(S->P, S->buf + c * S->ns * FIT_NCOMP, S->meas, S->ns, S->comp,
             S->ncomp, r);
    size_t i = S->n_data;
    for (int j = 0; j < S->nf; j++) {
        int p = S->idx[j];
        if (S->o->prior[p] > 0)
            r[i++] = (u_of_theta(p, th[p]) - S->u0[p]) / S->o->prior[p];
    }
}

static int gsl_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    solver *S = params;
    theta_of_x(S, x->data, S->theta);
    fly_thetas(S, 1, "fitting: window flights");
    residual(S, 0, S->theta, f->data);
    memcpy(S->last_x, x->data, (size_t)S->nf * sizeof *S->last_x);
    memcpy(S->last_f, f->data, S->n_rows * sizeof *S->last_f);
    S->have_last = 1;
    return GSL_SUCCESS;
}

/* Forward-difference Jacobian in x, its columns flown in parallel. */
static int gsl_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    solver *S = params;
    int nf = S->nf, cached = S->have_last &&
        memcmp(S->last_x, x->data, (size_t)nf * sizeof *S->last_x) == 0;
    double h[FIT_NPARAM], xx[FIT_NPARAM];
    size_t base = cached ? 0 : 1;
    if (!cached)
        theta_of_x(S, x->data, S->theta);
    for (int j = 0; j < nf; j++) {
        memcpy(xx, x->data, (size_t)nf * sizeof *xx);
        h[j] = S->o->fd_step * fmax(1.0, fabs(xx[j]));
        xx[j] += h[j];
        theta_of_x(S, xx, S->theta + (base + (size_t)j) * FIT_NPARAM);
    }
    fly_thetas(S, base + (size_t)nf, "fitting: window flights");
    double *f0 = bf_malloc(S->n_rows * sizeof *f0);
    double *f1 = bf_malloc(S->n_rows * sizeof *f1);
    if (cached)
        memcpy(f0, S->last_f, S->n_rows * sizeof *f0);
    else
        residual(S, 0, S->theta, f0);
    for (int j = 0; j < nf; j++) {
        size_t c = base + (size_t)j;
        residual(S, c, S->theta + c * FIT_NPARAM, f1);
        for (size_t i = 0; i < S->n_rows; i++)
            gsl_matrix_set(J, i, (size_t)j, (f1[i] - f0[i]) / h[j]);
    }
    free(f0);
    free(f1);
    return GSL_SUCCESS;
}

/* Singular values (descending) of the rows x nf matrix A (row-major);
 * returns max/min (INF when min = 0). */
static double svd_condition(const double *A, size_t rows, int nf,
                            double *sv)
{
    if (rows < (size_t)nf)
        return NAN;
    gsl_matrix *M = gsl_matrix_alloc(rows, (size_t)nf);
    gsl_matrix *V = gsl_matrix_alloc((size_t)nf, (size_t)nf);
    gsl_vector *s = gsl_vector_alloc((size_t)nf);
    gsl_vector *wk = gsl_vector_alloc((size_t)nf);
    memcpy(M->data, A, rows * (size_t)nf * sizeof(double));
    gsl_linalg_SV_decomp(M, V, s, wk);
    double mx = gsl_vector_get(s, 0), mn = gsl_vector_get(s, (size_t)nf - 1);
    if (sv)
        for (int j = 0; j < nf; j++)
            sv[j] = gsl_vector_get(s, (size_t)j);
    gsl_matrix_free(M);
    gsl_matrix_free(V);
    gsl_vector_free(s);
    gsl_vector_free(wk);
    return mn > 0 ? mx / mn : INFINITY;
}

/* Inverse of the symmetric nf x nf matrix A by its eigen decomposition,
 * eigenvalues floored at 1e-15 of the largest (a huge, not an infinite,
 * variance along an undetermined direction). */
static void sym_inverse(const double *A, int nf, double *Ai)
{
    gsl_matrix *M = gsl_matrix_alloc((size_t)nf, (size_t)nf);
    gsl_matrix *V = gsl_matrix_alloc((size_t)nf, (size_t)nf);
    gsl_vector *ev = gsl_vector_alloc((size_t)nf);
    gsl_eigen_symmv_workspace *w = gsl_eigen_symmv_alloc((size_t)nf);
    memcpy(M->data, A, (size_t)(nf * nf) * sizeof(double));
    gsl_eigen_symmv(M, ev, V, w);
    double mx = 0;
    for (int k = 0; k < nf; k++)
        mx = fmax(mx, gsl_vector_get(ev, (size_t)k));
    double fl = mx > 0 ? mx * 1e-15 : 1e-300;
    for (int a = 0; a < nf; a++)
        for (int b = 0; b < nf; b++) {
            double x = 0;
            for (int k = 0; k < nf; k++)
                x += gsl_matrix_get(V, (size_t)a, (size_t)k) *
                     gsl_matrix_get(V, (size_t)b, (size_t)k) /
                     fmax(gsl_vector_get(ev, (size_t)k), fl);
            Ai[a * nf + b] = x;
        }
    gsl_eigen_symmv_free(w);
    gsl_vector_free(ev);
    gsl_matrix_free(V);
    gsl_matrix_free(M);
}

/* (J'J)^-1 of the rows x nf matrix J via its SVD (V S^-2 V'); singular
 * values below s_max * 1e-15 are floored there, so an undetermined
 * direction gets a huge (not a zero) variance. */
static void inverse_normal(const double *J, size_t rows, int nf, double *Ai)
{
    gsl_matrix *M = gsl_matrix_alloc(rows, (size_t)nf);
    gsl_matrix *V = gsl_matrix_alloc((size_t)nf, (size_t)nf);
    gsl_vector *s = gsl_vector_alloc((size_t)nf);
    gsl_vector *wk = gsl_vector_alloc((size_t)nf);
    memcpy(M->data, J, rows * (size_t)nf * sizeof(double));
    gsl_linalg_SV_decomp(M, V, s, wk);
    double floor_s = gsl_vector_get(s, 0) * 1e-15;
    if (!(floor_s > 0))
        floor_s = 1e-300;
    for (int a = 0; a < nf; a++)
        for (int b = 0; b < nf; b++) {
            double x = 0;
            for (int k = 0; k < nf; k++) {
                double sk = fmax(gsl_vector_get(s, (size_t)k), floor_s);
                x += gsl_matrix_get(V, (size_t)a, (size_t)k) *
                     gsl_matrix_get(V, (size_t)b, (size_t)k) / (sk * sk);
            }
            Ai[a * nf + b] = x;
        }
    gsl_matrix_free(M);
    gsl_matrix_free(V);
    gsl_vector_free(s);
    gsl_vector_free(wk);
}

void fit_opts_default(fit_opts *o, const body_model *b, double air_speed)
{
    memset(o, 0, sizeof *o);
    fit_theta_of_body(b, air_speed, o->start);
    for (int p = 0; p < FIT_NPARAM; p++) {
        if (p < FIT_NCOEF) {
            o->free[p] = 1;
            o->lo[p] = 0.005;
            o->hi[p] = 10;
        } else if (p == FIT_AIR_SPEED) {
            o->lo[p] = 0;
            o->hi[p] = 150;
        } else {
            o->lo[p] = -20;
            o->hi[p] = 20;
        }
    }
    o->max_iter = 50;
    o->xtol = 1e-6;
    o->gtol = 1e-6;
    o->ftol = 1e-8;
    o->fd_step = 1e-4;
    o->identifiable = 0.05;
    o->bias_scale = 1.0;
}

/* The analysis after the fit: Jacobian in u at theta, covariance,
 * singular values, identifiability (fit.h). */
static void analyse(solver *S, const double *th, fit_result *R)
{
    const fit_problem *P = S->P;
    const fit_opts *o = S->o;
    int nf = S->nf, comp[FIT_NCOMP];
    int na = mask_components(P->available, comp);
    double du[FIT_NPARAM];
    /* central differences in u: rows 1..2nf of S->theta */
    memcpy(S->theta, th, FIT_NPARAM * sizeof *th);
    for (int j = 0; j < nf; j++) {
        int p = S->idx[j];
        double u = u_of_theta(p, th[p]);
        du[j] = o->fd_step * fmax(1.0, fabs(u));
        for (int sgn = 0; sgn < 2; sgn++) {
            double *t2 = S->theta + (size_t)(1 + 2 * j + sgn) * FIT_NPARAM;
            memcpy(t2, th, FIT_NPARAM * sizeof *th);
            double uu = u + (sgn ? -du[j] : du[j]);
            t2[p] = fit_param_log(p) ? exp(uu) : uu;
        }
    }
    fly_thetas(S, 1 + 2 * (size_t)nf, "uncertainty: window flights");
    size_t rows = S->ns * (size_t)na;
    double *Ja = bf_malloc((rows + 1) * (size_t)nf * sizeof *Ja);
    double *rp = bf_malloc((rows + 1) * sizeof *rp);
    double *rm = bf_malloc((rows + 1) * sizeof *rm);
    double *r0 = bf_malloc((rows + 1) * sizeof *r0);
    weighted(P, S->buf, S->meas, S->ns, comp, na, r0);
    for (int j = 0; j < nf; j++) {
        weighted(P, S->buf + (size_t)(1 + 2 * j) * S->ns * FIT_NCOMP,
                 S->meas, S->ns, comp, na, rp);
        weighted(P, S->buf + (size_t)(2 + 2 * j) * S->ns * FIT_NCOMP,
                 S->meas, S->ns, comp, na, rm);
        for (size_t i = 0; i < rows; i++)
            Ja[i * (size_t)nf + (size_t)j] = (rp[i] - rm[i]) / (2 * du[j]);
    }
    /* column scales for the condition numbers (fit.h) */
    double cs[FIT_NPARAM];
    for (int j = 0; j < nf; j++) {
        int p = S->idx[j];
        cs[j] = fit_param_log(p) ? 1
                : p == FIT_AIR_SPEED ? fmax(fabs(th[p]), 1.0)
                                     : o->bias_scale;
    }
    /* rows of a channel mask, scaled */
    double *Js = bf_malloc((rows + 1) * (size_t)nf * sizeof *Js);
    for (int c = -1; c < FIT_NCHAN; c++) {
        unsigned mask = c < 0 ? P->channels : 1u << c;
        if (c >= 0)
            R->condition_channel[c] = NAN;
        if (!(P->available & mask))
            continue;
        size_t m = 0;
        for (size_t j = 0; j < S->ns; j++)
            for (int i = 0; i < na; i++) {
                if (!(mask >> fit_component_channel(comp[i]) & 1))
                    continue;
                for (int q = 0; q < nf; q++)
                    Js[m * (size_t)nf + (size_t)q] =
                        Ja[(j * (size_t)na + (size_t)i) * (size_t)nf +
                           (size_t)q] * cs[q];
                m++;
            }
        if (c < 0)
            R->condition = svd_condition(Js, m, nf, R->singular);
        else
            R->condition_channel[c] = svd_condition(Js, m, nf, NULL);
    }
    /* the objective's rows, unscaled, and their residuals */
    size_t m = 0;
    double rss = 0;
    double *ro = bf_malloc((rows + 1) * sizeof *ro);
    size_t *row_win = bf_malloc((rows + 1) * sizeof *row_win);
    for (size_t wi = 0; wi < S->n_wl; wi++) {
        size_t a = S->off[wi];
        size_t z = wi + 1 < S->n_wl ? S->off[wi + 1] : S->ns;
        for (size_t j = a; j < z; j++)
            for (int i = 0; i < na; i++) {
                if (!(P->channels >> fit_component_channel(comp[i]) & 1))
                    continue;
                size_t src = j * (size_t)na + (size_t)i;
                memcpy(Js + m * (size_t)nf, Ja + src * (size_t)nf,
                       (size_t)nf * sizeof *Js);
                ro[m] = r0[src];
                row_win[m] = wi;
                rss += r0[src] * r0[src];
                m++;
            }
    }
    double Ai[FIT_NPARAM * FIT_NPARAM], C[FIT_NPARAM * FIT_NPARAM] = {0};
    double A[FIT_NPARAM * FIT_NPARAM] = {0};
    inverse_normal(Js, m, nf, Ai);
    for (size_t i = 0; i < m; i++)
        for (int a = 0; a < nf; a++)
            for (int b = 0; b < nf; b++)
                A[a * nf + b] += Js[i * (size_t)nf + (size_t)a] *
                                 Js[i * (size_t)nf + (size_t)b];
    /* delete-one-window jackknife, linearised (fit.h): the Gauss-Newton
     * change of u without window w is d_w = (A - A_w)^-1 g_w, with
     * A_w = J_w' J_w and g_w = J_w' r_w; cov = (G-1)/G sum (d_w - mean)
     * (d_w - mean)' */
    size_t G = 0, i0 = 0;
    double *dw = bf_malloc((S->n_wl + 1) * FIT_NPARAM * sizeof *dw);
    double dm[FIT_NPARAM] = {0};
    while (i0 < m) {
        double g[FIT_NPARAM] = {0}, Aw[FIT_NPARAM * FIT_NPARAM];
        size_t i1 = i0;
        memcpy(Aw, A, sizeof Aw);
        while (i1 < m && row_win[i1] == row_win[i0]) {
            const double *jr = Js + i1 * (size_t)nf;
            for (int a = 0; a < nf; a++) {
                g[a] += jr[a] * ro[i1];
                for (int b = 0; b < nf; b++)
                    Aw[a * nf + b] -= jr[a] * jr[b];
            }
            i1++;
        }
        double Awi[FIT_NPARAM * FIT_NPARAM];
        sym_inverse(Aw, nf, Awi);
        for (int a = 0; a < nf; a++) {
            double x = 0;
            for (int b = 0; b < nf; b++)
                x += Awi[a * nf + b] * g[b];
            dw[G * FIT_NPARAM + (size_t)a] = x;
            dm[a] += x;
        }
        G++;
        i0 = i1;
    }
    for (int a = 0; a < nf; a++)
        dm[a] /= (double)(G ? G : 1);
    for (size_t k = 0; k < G; k++)
        for (int a = 0; a < nf; a++)
            for (int b = 0; b < nf; b++)
                C[a * nf + b] += (dw[k * FIT_NPARAM + (size_t)a] - dm[a]) *
                                 (dw[k * FIT_NPARAM + (size_t)b] - dm[b]);
    for (int i = 0; i < nf * nf; i++)
        C[i] *= G > 1 ? (double)(G - 1) / (double)G : 1;
    free(dw);
    double s2 = m > (size_t)nf ? rss / (double)(m - (size_t)nf) : NAN;
    double se[FIT_NPARAM];
    for (int p = 0; p < FIT_NPARAM; p++) {
        R->std_error[p] = R->std_error_iid[p] = R->rel_std_error[p] = NAN;
        R->identifiable[p] = 0;
    }
    for (int i = 0; i < FIT_NPARAM * FIT_NPARAM; i++)
        R->covariance[i] = R->correlation[i] = NAN;
    for (int j = 0; j < nf; j++) {
        int p = S->idx[j];
        double iid = s2 * Ai[j * nf + j], rob = C[j * nf + j];
        R->std_error_iid[p] = sqrt(iid);
        se[j] = sqrt(fmax(iid, rob)); /* the larger of the two (fit.h) */
        R->std_error[p] = se[j];
        double rel = fit_param_log(p) ? se[j]
                     : p == FIT_AIR_SPEED
                         ? se[j] / fabs(th[p])
                         : se[j] / fmax(fabs(th[p]), o->bias_scale);
        R->rel_std_error[p] = rel;
        R->identifiable[p] = rel < o->identifiable;
    }
    for (int a = 0; a < nf; a++)
        for (int b = 0; b < nf; b++) {
            double ra = sqrt(C[a * nf + a]), rb = sqrt(C[b * nf + b]);
            double cr = ra > 0 && rb > 0 ? C[a * nf + b] / (ra * rb)
                                         : (a == b ? 1 : 0);
            size_t k = (size_t)S->idx[a] * FIT_NPARAM + (size_t)S->idx[b];
            R->correlation[k] = cr;
            R->covariance[k] = cr * se[a] * se[b];
        }
    free(Ja);
    free(Js);
    free(rp);
    free(rm);
    free(r0);
    free(ro);
    free(row_win);
}

int fit_solve(const fit_problem *P, const fit_opts *o, fit_result *R,
              bf_err *e)
{
    solver S;
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_vector *x0 = NULL;
    double t_start = bf_now();
    memset(&S, 0, sizeof S);
    memset(R, 0, sizeof *R);
    S.P = P;
    S.o = o;
    for (int p = 0; p < FIT_NPARAM; p++) {
        if (!o->free[p])
            continue;
        const char *nm = fit_param_names[p];
        if (!(o->lo[p] < o->hi[p]))
            return bf_fail(e, BF_EX_USAGE, "fit: bounds of %s: lower %g must "
                           "be below upper %g", nm, o->lo[p], o->hi[p]);
        if (!(o->start[p] > o->lo[p] && o->start[p] < o->hi[p]))
            return bf_fail(e, BF_EX_USAGE, "fit: bounds of %s [%g, %g] "
                           "exclude its starting value %g (the subject "
                           "file's); widen the bounds", nm, o->lo[p],
                           o->hi[p], o->start[p]);
        if (fit_param_log(p) && !(o->lo[p] > 0))
            return bf_fail(e, BF_EX_USAGE, "fit: bounds of %s: the lower "
                           "bound %g must be > 0 (fitted on a log scale)",
                           nm, o->lo[p]);
        S.idx[S.nf++] = p;
        S.ul[p] = u_of_theta(p, o->lo[p]);
        S.uh[p] = u_of_theta(p, o->hi[p]);
        S.u0[p] = u_of_theta(p, o->start[p]);
    }
    if (S.nf == 0)
        return bf_fail(e, BF_EX_USAGE, "fit: every parameter is fixed; "
                       "free at least one (fit.free)");
    R->n_free = S.nf;
    memcpy(R->free_index, S.idx, sizeof S.idx);
    S.n_wl = list_windows(P, 1u << FIT_SPLIT_FIT, &S.wl, &S.off, &S.ns);
    int rc = 0;
    if (S.n_wl == 0) {
        rc = bf_fail(e, BF_EX_DATAERR, "fit: no fit window (all held out); "
                     "hold fewer windows out (fit.holdout)");
        goto done;
    }
    if (S.n_wl < (size_t)S.nf + 1) {
        rc = bf_fail(e, BF_EX_USAGE, "fit: %zu fit windows for %d free "
                     "parameters; the uncertainty needs more windows than "
                     "parameters: shorten fit.window, hold fewer out, or "
                     "fix parameters", S.n_wl, S.nf);
        goto done;
    }
    S.ncomp = mask_components(P->channels, S.comp);
    S.n_data = S.ns * (size_t)S.ncomp;
    for (int j = 0; j < S.nf; j++)
        S.n_prior += o->prior[S.idx[j]] > 0;
    S.n_rows = S.n_data + S.n_prior;
    S.meas = bf_malloc((S.ns + 1) * FIT_NCOMP * sizeof *S.meas);
    for (size_t i = 0; i < S.n_wl; i++) {
        const fit_window *wn = &P->win[S.wl[i]];
        size_t m = window_samples(P, wn);
        for (size_t j = 0; j < m; j++)
            measured(P->rec[wn->rec], wn->k0 + (j + 1) * (size_t)P->decimate,
                     S.meas + (S.off[i] + j) * FIT_NCOMP);
    }
    S.buf = bf_malloc((2 * (size_t)S.nf + 1) * (S.ns + 1) * FIT_NCOMP *
                      sizeof *S.buf);
    S.theta = bf_malloc((2 * (size_t)S.nf + 1) * FIT_NPARAM * sizeof *S.theta);
    S.last_x = bf_malloc((size_t)S.nf * sizeof *S.last_x);
    S.last_f = bf_malloc(S.n_rows * sizeof *S.last_f);
    S.prog_total = (size_t)(o->max_iter + 2) * ((size_t)S.nf + 1) * S.n_wl;

    gsl_set_error_handler_off();
    x0 = gsl_vector_alloc((size_t)S.nf);
    for (int j = 0; j < S.nf; j++) {
        int p = S.idx[j];
        double a = (S.u0[p] - S.ul[p]) / (S.uh[p] - S.ul[p]);
        gsl_vector_set(x0, (size_t)j, log(a / (1 - a)));
    }
    gsl_multifit_nlinear_parameters fp =
        gsl_multifit_nlinear_default_parameters();
    fp.trs = gsl_multifit_nlinear_trs_lm;
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp,
                                   S.n_rows, (size_t)S.nf);
    if (!w) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "fit: GSL could not allocate the "
                     "solver (%zu residuals, %d parameters)", S.n_rows, S.nf);
        goto done;
    }
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = gsl_f;
    fdf.df = gsl_df;
    fdf.fvv = NULL;
    fdf.n = S.n_rows;
    fdf.p = (size_t)S.nf;
    fdf.params = &S;
    int st = gsl_multifit_nlinear_init(x0, &fdf, w);
    if (st) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "fit: GSL init: %s",
                     gsl_strerror(st));
        goto done;
    }
    {
        gsl_vector *f = gsl_multifit_nlinear_residual(w);
        double c0 = 0;
        for (size_t i = 0; i < S.n_rows; i++)
            c0 += gsl_vector_get(f, i) * gsl_vector_get(f, i);
        R->cost_start = 0.5 * c0;
        int all_div = 1;
        for (size_t i = 0; i < S.n_data && all_div; i++)
            all_div = gsl_vector_get(f, i) == FIT_PENALTY;
        if (all_div) {
            rc = bf_fail(e, BF_EX_DATAERR, "fit: the start values make "
                         "every window diverge; check the subject file and "
                         "fit.dt");
            goto done;
        }
    }
    int info = 0;
    st = gsl_multifit_nlinear_driver((size_t)o->max_iter, o->xtol, o->gtol,
                                     o->ftol, NULL, NULL, &info, w);
    R->status = st;
    R->converged_by = info;
    R->iterations = (int)gsl_multifit_nlinear_niter(w);
    if (st && st != GSL_EMAXITER && st != GSL_ENOPROG) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "fit: GSL: %s", gsl_strerror(st));
        goto done;
    }
    {
        gsl_vector *xs = gsl_multifit_nlinear_position(w);
        gsl_vector *f = gsl_multifit_nlinear_residual(w);
        double c1 = 0;
        for (size_t i = 0; i < S.n_rows; i++)
            c1 += gsl_vector_get(f, i) * gsl_vector_get(f, i);
        R->cost_end = 0.5 * c1;
        theta_of_x(&S, xs->data, R->theta);
        for (int j = 0; j < S.nf; j++)
            R->at_bound[S.idx[j]] = fabs(gsl_vector_get(xs, (size_t)j)) > 7;
    }
    if (P->progress) /* close the line: what was flown of the budget */
        P->progress(P->progress_ctx, "fitting: window flights", S.prog_done,
                    S.prog_done);
    S.prog_done = 0;
    S.prog_total = (2 * (size_t)S.nf + 1) * S.n_wl;
    analyse(&S, R->theta, R);
    R->n_eval = (int)S.n_eval;
done:
    if (w)
        gsl_multifit_nlinear_free(w);
    if (x0)
        gsl_vector_free(x0);
    free(S.wl);
    free(S.off);
    free(S.meas);
    free(S.buf);
    free(S.theta);
    free(S.last_x);
    free(S.last_f);
    R->seconds = bf_now() - t_start;
    return rc;
}
