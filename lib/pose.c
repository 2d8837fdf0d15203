/* pose.c - the pose core (see pose.h; paper Eq. 3, 5, 8, 11). */
#include "pose.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------- */
/* Environment                                                            */

void pose_env_init(pose_env *env) { memset(env, 0, sizeof *env); }

void pose_env_free(pose_env *env)
{
    free(env->control);
    free(env->time);
    free(env->angles);
    free(env->angle_time);
    free(env->yaw_rate);
    free(env->yaw_time);
    pose_env_init(env);
}

const char *pose_env_name(const pose_env *env)
{
    return env && env->source ? env->source : "the session";
}

/* ---------------------------------------------------------------------- */
/* DOF selection                                                          */

int pose_dof_index(const char *label)
{
    unsigned char sel[SK_NDOF] = {0};
    if (strpbrk(label, "*?[") || !strchr(label, '.') ||
        sk_dof_select(label, sel) != 1)
        return -1;
    return (int)((unsigned char *)memchr(sel, 1, sizeof sel) - sel);
}

/* ---------------------------------------------------------------------- */
/* Patterns and signals                                                   */

void pose_pattern_apply(const pose_pattern *p, double a,
                        double angles[SK_NDOF])
{
    /* Eq. 3 term a * PC; Eq. 11: |a| * negative when a < 0 */
    const double *v = p->v;
    if (p->switched && a < 0) {
        v = p->neg;
        a = -a;
    }
    for (int k = 0; k < SK_NDOF; k++)
        angles[k] += a * v[k];
}

double pose_signal_eval(const pose_signal *sg, double t)
{
    return sig_eval(sg, t);
}

void pose_signal_free(pose_signal *sg) { sig_free(sg); }

/* ---------------------------------------------------------------------- */
/* Recorded data                                                          */

/* Samples per second of a time vector (mean interval). */
static double rate_of(const double *t, size_t n)
{
    return n > 1 && t[n - 1] > t[0] ? (double)(n - 1) / (t[n - 1] - t[0])
                                    : 0;
}

/* A curve over rows[0..nch-1] (each n samples, row stride n) at times t,
 * zero-phase low-passed at fc (0 = none). */
static int recorded_curve(const double *t, size_t n, const double *rows,
                          size_t nch, double fc, int order, sig_curve **out,
                          bf_err *e)
{
    double *buf = NULL;
    const double *x = rows;
    if (fc > 0 && n > 1) {
        double fs = rate_of(t, n);
        buf = bf_malloc(n * nch * sizeof *buf);
        for (size_t c = 0; c < nch; c++)
            if (sig_filtfilt(rows + c * n, n, fs, fc, order, buf + c * n, e))
                goto done;
        x = buf;
    }
    sig_curve_new(t, n, x, nch, out, e);
done:
    free(buf);
    return e->code;
}


/* gain * the samples x[0..n-1] at times t, from `start` s into them. */
static int recorded_signal(const double *t, const double *x, size_t n,
                           double gain, double start, double lowpass,
                           int order, pose_signal **out, double *t0,
                           double *span, bf_err *e)
{
    sig_curve *c = NULL;
    double a = n ? t[0] + start : 0;
    double s = n ? t[n - 1] - a : 0;
    if (n < 2 || !(s > 0))
        return bf_fail(e, BF_EX_USAGE,
                       "start %g s is beyond the recording (%g s long)",
                       start, n ? t[n - 1] - t[0] : 0.0);
    if (recorded_curve(t, n, x, 1, lowpass, order, &c, e))
        return e->code;
    *t0 = a;
    *span = s;
    *out = sig_recorded(c, 0, a, gain);
    return 0;
}

int pose_recorded_control(const pose_env *env, int component, double gain,
                          double start, double lowpass, int order,
                          pose_signal **out, double *t0, double *span,
                          bf_err *e)
{
    *out = NULL;
    if (!env || !env->has_pca || !env->control || !env->time)
        return bf_fail(e, BF_EX_NOINPUT,
                       "recorded control signal %d needs "
                       "/pca/control_signals and /pca/time, but %s has "
                       "none; run the pca stage first", component,
                       pose_env_name(env));
    size_t n = env->n_frames;
    return recorded_signal(env->time,
                           env->control + (size_t)(component - 1) * n, n,
                           gain, start, lowpass, order, out, t0, span, e);
}

int pose_recorded_yaw_rate(const pose_env *env, double gain, double start,
                           double lowpass, int order, pose_signal **out,
                           double *t0, double *span, bf_err *e)
{
    *out = NULL;
    if (!env || !env->yaw_rate || !env->yaw_time)
        return bf_fail(e, BF_EX_NOINPUT,
                       "the recorded yaw rate needs /euler/yaw_rate and "
                       "/euler/time, but %s has none; run the euler stage "
                       "first", pose_env_name(env));
    return recorded_signal(env->yaw_time, env->yaw_rate, env->n_yaw_frames,
                           gain, start, lowpass, order, out, t0, span, e);
}

int pose_signal_recorded(const pose_env *env, int component, double start,
                         double lowpass, int order, pose_signal **out,
                         bf_err *e)
{
    double t0, span;
    *out = NULL;
    if (component < 1 || component > SK_NDOF)
        return bf_fail(e, BF_EX_USAGE, "recorded control signal %d: must be "
                       "1..45", component);
    if (pose_recorded_control(env, component, 1.0, start, lowpass, order, out,
                              &t0, &span, e))
        return bf_context(e, "(program): recorded: ");
    return 0;
}

int pose_recorded_angles(const pose_env *env, double start, double lowpass,
                         int order, sig_curve **out, double *t0,
                         double *span, bf_err *e)
{
    *out = NULL;
    if (!env || !env->angles || !env->angle_time || env->n_angle_frames < 2)
        return bf_fail(e, BF_EX_NOINPUT,
                       "replaying the recorded joint angles needs "
                       "/euler/angles and /euler/time, but %s has none; run "
                       "the euler stage first", pose_env_name(env));
    size_t n = env->n_angle_frames;
    double a = env->angle_time[0] + start;
    double s = env->angle_time[n - 1] - a;
    if (!(s > 0))
        return bf_fail(e, BF_EX_USAGE,
                       "start %g s is beyond the recording (%g s long)",
                       start, env->angle_time[n - 1] - env->angle_time[0]);
    if (recorded_curve(env->angle_time, n, env->angles, SK_NDOF, lowpass,
                       order, out, e))
        return e->code;
    *t0 = a;
    *span = s;
    return 0;
}

/* ---------------------------------------------------------------------- */
/* Programs                                                               */

struct pose_program {
    /* unbound: the spec that binds it (posecfg.h), or none */
    const pose_program_ops *ops;
    void *spec;
    /* bound */
    int bound;
    const char *description;      /* not owned */
    double neutral[SK_NDOF];
    sig_curve *angles;            /* base = recorded joint angles */
    double angles_t0;
    pose_pattern *pats;
    sig_signal **sigs;
    size_t n_terms;
    int rec_any;                  /* recorded sources: first t0, */
    double rec_t0, rec_span;      /* shortest span */
};

pose_program *pose_program_new(const double neutral[SK_NDOF])
{
    pose_program *pp = bf_calloc(1, sizeof *pp);
    memcpy(pp->neutral, neutral, sizeof pp->neutral);
    pp->bound = 1;
    return pp;
}

pose_program *pose_program_deferred(const pose_program_ops *ops, void *spec)
{
    pose_program *pp = bf_calloc(1, sizeof *pp);
    pp->ops = ops;
    pp->spec = spec;
    return pp;
}

void pose_program_add(pose_program *pp, const pose_pattern *p,
                      pose_signal *sg)
{
    pp->pats = bf_realloc(pp->pats, (pp->n_terms + 1) * sizeof *pp->pats);
    pp->sigs = bf_realloc(pp->sigs, (pp->n_terms + 1) * sizeof *pp->sigs);
    assert(p && sg); /* every term has its pattern and its signal */
    pp->pats[pp->n_terms] = *p;
    pp->sigs[pp->n_terms] = sg;
    pp->n_terms++;
}

void pose_program_set_neutral(pose_program *pp,
                              const double neutral[SK_NDOF])
{
    memcpy(pp->neutral, neutral, sizeof pp->neutral);
}

void pose_program_set_base(pose_program *pp, sig_curve *angles, double t0)
{
    sig_curve_free(pp->angles);
    pp->angles = angles;
    pp->angles_t0 = t0;
}

void pose_program_note_recording(pose_program *pp, double t0, double span)
{
    if (!pp->rec_any || span < pp->rec_span)
        pp->rec_span = span;
    if (!pp->rec_any)
        pp->rec_t0 = t0;
    pp->rec_any = 1;
}

void pose_program_set_description(pose_program *pp, const char *text)
{
    pp->description = text;
}

int pose_program_bind(pose_program *pp, const pose_env *env, bf_err *e)
{
    if (pp->bound)
        return 0;
    if (pp->ops && pp->ops->bind(pp->spec, env, pp, e))
        return e->code;
    pp->bound = 1;
    return 0;
}

unsigned pose_program_needs(const pose_program *pp)
{
    return pp->ops && pp->ops->needs ? pp->ops->needs(pp->spec) : 0;
}

size_t pose_program_files(const pose_program *pp, const char *const **files)
{
    *files = NULL;
    return pp->ops && pp->ops->files ? pp->ops->files(pp->spec, files) : 0;
}

int pose_program_recorded(const pose_program *pp, double *t0, double *span)
{
    if (!pp->rec_any)
        return 0;
    *t0 = pp->rec_t0;
    *span = pp->rec_span;
    return 1;
}

const char *pose_program_description(const pose_program *pp)
{
    return pp->description;
}

size_t pose_program_terms(const pose_program *pp) { return pp->n_terms; }

void pose_eval(const pose_program *pp, double t, double angles[SK_NDOF])
{
    assert(pp->bound); /* pose_program_bind before flying a parsed one */
    /* Eq. 3: pose(t) = N_pose + sum_i alpha_i(t) PC_i */
    if (pp->angles)
        sig_curve_eval(pp->angles, pp->angles_t0 + t, angles);
    else
        memcpy(angles, pp->neutral, sizeof pp->neutral);
    for (size_t i = 0; i < pp->n_terms; i++)
        pose_pattern_apply(&pp->pats[i], sig_eval(pp->sigs[i], t), angles);
}

void pose_eval_cb(void *ctx, double t, double angles[SK_NDOF])
{
    pose_eval((const pose_program *)ctx, t, angles);
}

void pose_program_free(pose_program *pp)
{
    if (!pp)
        return;
    if (pp->ops && pp->ops->free)
        pp->ops->free(pp->spec);
    for (size_t i = 0; i < pp->n_terms; i++)
        sig_free(pp->sigs[i]);
    free(pp->pats);
    free(pp->sigs);
    sig_curve_free(pp->angles);
    free(pp);
}
