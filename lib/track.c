/* track.c - closed-loop tracking: references, metrics, the loop (see
 * track.h; paper Section 4.4, Eq. 12-18). */
#include "track.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quat.h"
#include "signals.h"

/* --- metrics --------------------------------------------------------------- */

double trk_rms_diff(const double *a, const double *b, size_t n)
{
    double s = 0;
    for (size_t k = 0; k < n; k++)
        s += (a[k] - b[k]) * (a[k] - b[k]);
    return n ? sqrt(s / (double)n) : 0;
}

double trk_max_abs(const double *x, size_t n, size_t stride)
{
    double m = 0;
    for (size_t k = 0; k < n; k++)
        if (fabs(x[k * stride]) > m)
            m = fabs(x[k * stride]);
    return m;
}

/* Normalised cross-correlation at integer lag L (y shifted by L). */
static double xcorr_at(const double *r, const double *y, size_t n, long L)
{
    size_t sh = (size_t)labs(L), m = n - sh;
    const double *a = L >= 0 ? r : r + sh, *b = L >= 0 ? y + sh : y;
    double ab = 0, aa = 0, bb = 0;
    for (size_t k = 0; k < m; k++) {
        ab += a[k] * b[k];
        aa += a[k] * a[k];
        bb += b[k] * b[k];
    }
    return aa > 0 && bb > 0 ? ab / sqrt(aa * bb) : 0;
}

int trk_xcorr_delay(const double *r, const double *y, size_t n, double dt,
                    double max_lag, double *delay, double *peak, bf_err *e)
{
    *delay = NAN;
    if (peak)
        *peak = NAN;
    if (!(dt > 0) || !(max_lag > 0))
        return bf_fail(e, BF_EX_DATAERR, "delay: dt and max_lag must be > 0");
    long lmax = (long)floor(max_lag / dt + 1e-9);
    if (lmax < 2 || (size_t)lmax * 2 + 1 >= n)
        return bf_fail(e, BF_EX_DATAERR,
                       "delay: %zu samples and a search range of %ld steps "
                       "are too few to estimate a delay (need a range of "
                       ">= 2 steps and more samples than twice it)", n,
                       lmax);
    if (trk_max_abs(r, n, 1) == 0 || trk_max_abs(y, n, 1) == 0)
        return bf_fail(e, BF_EX_DATAERR,
                       "delay: the %s is identically zero",
                       trk_max_abs(r, n, 1) == 0 ? "reference" : "response");
    long best = 0;
    double bv = -INFINITY;
    double *c = bf_malloc((size_t)(2 * lmax + 1) * sizeof *c);
    for (long L = -lmax; L <= lmax; L++) {
        c[L + lmax] = xcorr_at(r, y, n, L);
        if (c[L + lmax] > bv)
            bv = c[L + lmax], best = L;
    }
    if (best == -lmax || best == lmax) {
        free(c);
        return bf_fail(e, BF_EX_DATAERR,
                       "delay: the cross-correlation is largest at the edge "
                       "of the search range (%+g s); the delay is at least "
                       "max_lag = %g s (raise it)", (double)best * dt,
                       max_lag);
    }
    double cm = c[best - 1 + lmax], c0 = c[best + lmax],
           cp = c[best + 1 + lmax], den = cm - 2 * c0 + cp, off = 0;
    free(c);
    if (den < 0)
        off = 0.5 * (cm - cp) / den; /* vertex of the parabola, |off| <= 1/2 */
    *delay = ((double)best + off) * dt;
    if (peak)
        *peak = c0;
    return 0;
}

/* --- the loop ---------------------------------------------------------------- */

void trk_result_free(trk_result *res)
{
    free(res->t), free(res->ref), free(res->ref_rate), free(res->y);
    free(res->err), free(res->alpha), free(res->alpha_rate);
    free(res->horiz), free(res->tilt), free(res->limits), free(res->ch);
    memset(res, 0, sizeof *res);
}

static int check_opts(const trk_law *laws, size_t n_ch, const trk_opts *o,
                      bf_err *e)
{
    if (!(o->dt > 0) || !isfinite(o->dt) || !(o->duration > 0) ||
        !isfinite(o->duration) || !(o->delay >= 0) || !isfinite(o->delay) ||
        !(o->max_output > 0) || !(o->max_tilt > 0) ||
        !(o->metrics_start >= 0) || !(o->max_lag > 0) ||
        !(o->sense_lowpass >= 0) || !isfinite(o->sense_lowpass))
        return bf_fail(e, BF_EX_USAGE,
                       "track: options out of range (dt %g, duration %g, "
                       "delay %g, sense_lowpass %g, max_output %g, max_tilt "
                       "%g, metrics_start %g, max_lag %g)", o->dt,
                       o->duration, o->delay, o->sense_lowpass, o->max_output,
                       o->max_tilt, o->metrics_start, o->max_lag);
    if (o->metrics_start >= o->duration)
        return bf_fail(e, BF_EX_USAGE,
                       "track: metrics_start %g s is not before the end of "
                       "the run (%g s)", o->metrics_start, o->duration);
    for (size_t c = 0; c < n_ch; c++) {
        const trk_law *l = &laws[c];
        if (!isfinite(l->kp) || !isfinite(l->kf) || !isfinite(l->kd))
            return bf_fail(e, BF_EX_USAGE, "track: channel %zu: gains must "
                           "be finite", c + 1);
        if (!(l->angle_limit >= 0) || !(l->rate_limit >= 0))
            return bf_fail(e, BF_EX_USAGE,
                           "track: channel %zu: limits must be >= 0 (angle "
                           "%g rad, rate %g rad/s)", c + 1, l->angle_limit,
                           l->rate_limit);
    }
    return 0;
}

static void compute_metrics(const trk_opts *o, long n_any, trk_result *res)
{
    size_t n = res->n, k0 = 0;
    while (k0 < n && res->t[k0] < o->metrics_start - 1e-9 * o->dt)
        k0++;
    size_t m = n - k0;
    bf_err e;
    bf_err_clear(&e);
    res->m.rms_error = trk_rms_diff(res->ref + k0, res->y + k0, m);
    res->m.max_abs_yaw_rate = trk_max_abs(res->y + k0, m, 1);
    res->m.max_tilt = trk_max_abs(res->tilt + k0, m, 1);
    double dmax = 0;
    for (size_t k = 0; k < n; k++) {
        double d = hypot(res->horiz[2 * k] - res->horiz[0],
                         res->horiz[2 * k + 1] - res->horiz[1]);
        if (d > dmax)
            dmax = d;
    }
    res->m.horizontal_drift = dmax;
    res->m.horizontal_drift_final =
        hypot(res->horiz[2 * (n - 1)] - res->horiz[0],
              res->horiz[2 * (n - 1) + 1] - res->horiz[1]);
    for (size_t c = 0; c < res->n_ch; c++) {
        const ctl_limit *l = &res->limits[c];
        trk_channel_metrics *cm = &res->ch[c];
        cm->max_abs_alpha = trk_max_abs(res->alpha + c * n + k0, m, 1);
        cm->max_abs_alpha_rate =
            trk_max_abs(res->alpha_rate + c * n + k0, m, 1);
        cm->saturation = ctl_limit_saturation(l);
        cm->angle_saturation =
            l->n_updates ? (double)l->n_angle_sat / (double)l->n_updates : 0;
        cm->rate_saturation =
            l->n_updates ? (double)l->n_rate_sat / (double)l->n_updates : 0;
    }
    res->m.saturation =
        res->n > 1 ? (double)n_any / (double)(res->n - 1) : 0;
    res->metrics_ok = 1;
    if (trk_xcorr_delay(res->ref + k0, res->y + k0, m, o->dt, o->max_lag,
                        &res->m.delay, &res->m.delay_peak, &e)) {
        res->metrics_ok = 0;
        snprintf(res->metrics_note, sizeof res->metrics_note, "%s", e.msg);
    }
}

int trk_run(const trk_plant *p, const sig_signal *ref, const trk_law *laws,
            size_t n_ch, const trk_opts *o, trk_result *res, bf_err *e)
{
    ctl_hold *holds = NULL;
    double *prev = NULL;
    memset(res, 0, sizeof *res);
    if (check_opts(laws, n_ch, o, e))
        return e->code;
    const double dt = o->dt;
    const size_t N = (size_t)llround(o->duration / dt), n = N + 1;
    res->n = n, res->n_ch = n_ch;
    res->t = bf_malloc(n * sizeof *res->t);
    res->ref = bf_malloc(n * sizeof *res->ref);
    res->ref_rate = bf_malloc(n * sizeof *res->ref_rate);
    res->y = bf_malloc(n * sizeof *res->y);
    res->err = bf_malloc(n * sizeof *res->err);
    res->alpha = bf_calloc(n * (n_ch ? n_ch : 1), sizeof *res->alpha);
    res->alpha_rate = bf_calloc(n * (n_ch ? n_ch : 1), sizeof *res->alpha);
    res->horiz = bf_malloc(2 * n * sizeof *res->horiz);
    res->tilt = bf_malloc(n * sizeof *res->tilt);
    res->limits = bf_calloc(n_ch ? n_ch : 1, sizeof *res->limits);
    res->ch = bf_calloc(n_ch ? n_ch : 1, sizeof *res->ch);
    holds = bf_calloc(n_ch ? n_ch : 1, sizeof *holds);
    prev = bf_calloc(n_ch ? n_ch : 1, sizeof *prev);
    for (size_t c = 0; c < n_ch; c++) {
        ctl_limit_init(&res->limits[c], laws[c].angle_limit,
                       laws[c].rate_limit);
        ctl_hold_set(&holds[c], 0, dt, 0, 0);
    }
    if (p->ops->start(p->self, holds, n_ch, dt, e))
        goto done;
    /* sensing delay tau = (i + f) dt: y(t_k - tau) interpolated between
     * samples k - i and k - i - 1 (clamped to sample 0, the trimmed state
     * before the run) */
    const double lag = o->delay / dt;
    const size_t di = (size_t)floor(lag);
    const double df = lag - (double)di;
    long n_any = 0; /* updates with any bound of any channel active */
    /* first-order sensing low-pass, exact for a sample-and-hold input */
    const double beta =
        o->sense_lowpass > 0 ? 1 - exp(-2 * BF_PI * o->sense_lowpass * dt)
                             : 1;
    double sensed = 0;
    for (size_t k = 0; k <= N; k++) {
        trk_sample s;
        double tk = (double)k * dt, rd;
        p->ops->sample(p->self, &s);
        if (!s.finite || !isfinite(s.y)) {
            bf_fail(e, BF_EX_DATAERR,
                    "the closed loop diverged at t = %.3f s: the plant's "
                    "state is not finite", tk);
            goto done;
        }
        if (fabs(s.y) > o->max_output) {
            bf_fail(e, BF_EX_DATAERR,
                    "the closed loop diverged at t = %.3f s: |yaw rate| = "
                    "%.3g rad/s exceeds max_yaw_rate = %g rad/s", tk,
                    fabs(s.y), o->max_output);
            goto done;
        }
        if (s.tilt > o->max_tilt) {
            bf_fail(e, BF_EX_DATAERR,
                    "the closed loop diverged at t = %.3f s: the body "
                    "tilted %.1f deg from belly-to-earth (max_tilt %g deg)",
                    tk, s.tilt / BF_DEG, o->max_tilt / BF_DEG);
            goto done;
        }
        res->t[k] = tk;
        res->y[k] = s.y;
        res->horiz[2 * k] = s.horiz[0];
        res->horiz[2 * k + 1] = s.horiz[1];
        res->tilt[k] = s.tilt;
        double r = sig_eval_deriv(ref, tk, &rd);
        res->ref[k] = r;
        res->ref_rate[k] = rd;
        res->err[k] = r - s.y;
        if (k == N) {
            for (size_t c = 0; c < n_ch; c++) {
                res->alpha[c * n + k] = prev[c];
                res->alpha_rate[c * n + k] =
                    k ? res->alpha_rate[c * n + k - 1] : 0;
            }
            break;
        }
        double ys;
        if (o->delay == 0) {
            ys = s.y;
        } else {
            double y0 = k >= di ? res->y[k - di] : res->y[0];
            double y1 = k >= di + 1 ? res->y[k - di - 1] : res->y[0];
            ys = (1 - df) * y0 + df * y1;
        }
        sensed = k == 0 ? ys : sensed + beta * (ys - sensed);
        ys = sensed;
        int sat = 0;
        for (size_t c = 0; c < n_ch; c++) {
            const trk_law *l = &laws[c];
            long before = res->limits[c].n_any_sat;
            double want = ctl_law(l->kp, l->kf, l->kd, r, ys, rd);
            double a = ctl_limit_apply(&res->limits[c], prev[c], want, dt);
            res->alpha[c * n + k] = prev[c];
            res->alpha_rate[c * n + k] = (a - prev[c]) / dt;
            ctl_hold_set(&holds[c], tk, dt, prev[c], a);
            prev[c] = a;
            sat |= res->limits[c].n_any_sat > before;
        }
        n_any += sat;
        p->ops->step(p->self);
    }
    compute_metrics(o, n_any, res);
done:
    free(holds);
    free(prev);
    return e->code;
}

/* --- plants ------------------------------------------------------------------ */

/* Eq. 14 / 17 / 18: pose = pose_0 + sum_c pattern_c (alpha_c). */
static void skydiver_pose(void *ctx, double t, double q[SK_NDOF])
{
    const trk_skydiver *sd = ctx;
    memcpy(q, sd->pose0, sizeof sd->pose0);
    for (size_t c = 0; c < sd->n_patterns; c++)
        pose_pattern_apply(&sd->patterns[c], ctl_hold_eval(&sd->holds[c], t),
                           q);
}

static int skydiver_start(void *self, const ctl_hold *holds, size_t n,
                          double dt, bf_err *e)
{
    trk_skydiver *sd = self;
    if (n != sd->n_patterns)
        return bf_fail(e, BF_EX_SOFTWARE, "track: %zu channels for %zu "
                       "patterns", n, sd->n_patterns);
    sd->holds = holds;
    if (trim_operating_point(sd->body, sd->neutral, &sd->patterns[0],
                             sd->trim, dt, sd->trim_offset_max, sd->pose0,
                             &sd->sim, &sd->trim_report, &sd->op, e))
        return e->code;
    dyn_set_pose(&sd->sim, skydiver_pose, sd); /* the loop moves the pose
                                                  from pose_0 */
    return 0;
}

static void skydiver_step(void *self)
{
    dyn_step(&((trk_skydiver *)self)->sim);
}

static void skydiver_sample(void *self, trk_sample *out)
{
    trk_skydiver *sd = self;
    dyn_out o;
    dyn_output(&sd->sim, &o);
    out->t = o.t;
    out->y = o.yaw_rate;
    out->horiz[0] = o.p[0];
    out->horiz[1] = o.p[1];
    /* B's Y axis (ventral) against the downward vertical */
    double yb[3] = {0, 1, 0}, yi[3];
    qt_rotate(o.q, yb, yi);
    out->tilt = acos(fmax(-1.0, fmin(1.0, -yi[2])));
    out->finite = 1;
    for (int i = 0; i < 3; i++)
        if (!isfinite(o.p[i]) || !isfinite(o.v[i]) ||
            !isfinite(sd->sim.s.H[i]))
            out->finite = 0;
    for (int i = 0; i < 4; i++)
        if (!isfinite(o.q[i]))
            out->finite = 0;
}

static const trk_plant_ops skydiver_ops = {skydiver_start, skydiver_step,
                                           skydiver_sample};

void trk_plant_skydiver(trk_plant *p, trk_skydiver *sd)
{
    p->ops = &skydiver_ops;
    p->self = sd;
}

static double tf_input(const void *ctx, double t)
{
    const trk_tfplant *tp = ctx;
    double u = 0;
    for (size_t c = 0; c < tp->n; c++)
        u += ctl_hold_eval(&tp->holds[c], t);
    return u;
}

static int tfp_start(void *self, const ctl_hold *holds, size_t n, double dt,
                     bf_err *e)
{
    trk_tfplant *tp = self;
    tp->holds = holds;
    tp->n = n;
    tf_sim_init(&tp->sim, tp->m, dt, tf_input, tp);
    return 0;
}

static void tfp_step(void *self)
{
    tf_sim_step(&((trk_tfplant *)self)->sim);
}

static void tfp_sample(void *self, trk_sample *out)
{
    trk_tfplant *tp = self;
    memset(out, 0, sizeof *out);
    out->t = tp->sim.t;
    out->y = tf_sim_output(&tp->sim);
    out->finite = 1;
    for (int i = 0; i < tp->m->n; i++)
        if (!isfinite(tp->sim.x[i]))
            out->finite = 0;
}

static const trk_plant_ops tf_ops = {tfp_start, tfp_step, tfp_sample};

void trk_plant_tf(trk_plant *p, trk_tfplant *tp, const tf_model *m)
{
    memset(tp, 0, sizeof *tp);
    tp->m = m;
    p->ops = &tf_ops;
    p->self = tp;
}
