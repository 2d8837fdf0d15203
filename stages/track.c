/*
 * track - closed-loop tracking of yaw-rate profiles (paper Section 4.4,
 * Eq. 12-18; track.h):
 *
 *   track [options] SESSION.h5
 *
 * For each case under `track.cases.<name>`: a reference (sine, square
 * turns, the session's recorded yaw rate, sums), a controller of one or
 * more channels (alpha_c = kp (ref - yaw rate) + kf ref + kd d ref/dt, each
 * driving a pattern, a sign-switched pair or an Eq. 18 synergy), actuation
 * limits (Eq. 15), optional sensing delay and bandwidth, and a plant: the
 * skydiver (default) or a linear test plant `plant: {tf: {num, den}}`.
 * Writes /track/<case> (schema/track.yaml): time, reference, yaw rate,
 * error, each channel's pattern angle and rate, horizontal position, tilt,
 * and metrics (RMS error, tracking delay, max |alpha|, max |d alpha/dt|,
 * saturation fractions, horizontal drift).  A case that diverges fails
 * the stage (exit 65) and nothing is written.
 *
 * Thin: parse, read (pose_env, /euler/yaw_rate), fly (track.h), write.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "body.h"
#include "body_config.h"
#include "cli.h"
#include "config.h"
#include "inputs.h"
#include "pose.h"
#include "posecfg.h"
#include "session.h"
#include "subject.h"
#include "tf.h"
#include "track.h"
#include "trim.h"

/* One channel of a case. */
typedef struct channel {
    const char *name;
    cfg_sec *sec;
    pose_pattern_spec *pat;          /* pattern: or synergy: (Eq. 18) */
    trk_law law;
    pose_pattern bound;
} channel;

typedef struct tcase {
    const char *name;
    cfg_sec *sec;
    const char *description;
    int is_tf;
    tf_model tf;
    pose_neutral_spec *neutral;
    double neutral_q[SK_NDOF];
    pose_signal_spec *ref_spec;
    sig_signal *ref;
    trk_opts o;
    double trim, rho, trim_offset_max;
    int momentum;        /* enum body_momentum; -1 = the subject's */
    int momentum_used;   /* the formulation flown */
    int aero_setting, aero; /* enum subj_aero: setting, resolved */
    body_model flown;    /* the body flown (coefficients recorded) */
    size_t n_ch;
    channel *ch;
    trk_result res;
    double trim_settled, trim_rate;
    trim_point op;                 /* the operating point flown */
} tcase;

static void case_free(tcase *c)
{
    for (size_t i = 0; i < c->n_ch; i++) {
        pose_pattern_spec_free(c->ch[i].pat);
    }
    free(c->ch);
    pose_neutral_spec_free(c->neutral);
    pose_signal_spec_free(c->ref_spec);
    sig_free(c->ref);
    trk_result_free(&c->res);
}

/* --- settings ------------------------------------------------------------ */

static int read_plant(cfg_sec *cs, tcase *c, bf_err *e)
{
    enum cfg_kind k = cfg_kind(cs, "plant");
    if (k == CFG_MAP) {
        cfg_sec *p = cfg_sub(cs, "plant", "linear test plant");
        cfg_sec *t = cfg_sub(p, "tf", "G(s) = num(s) / den(s), coefficients "
                                      "in descending powers of s");
        const double *num, *den;
        size_t nn, nd;
        char what[600];
        if (cfg_kind(p, "tf") != CFG_MAP)
            return bf_fail(e, BF_EX_USAGE, "%s: %s.plant: expected skydiver "
                           "or {tf: {num: [...], den: [...]}}",
                           cfg_where(cs, "plant"), cfg_name(cs));
        if (cfg_doubles(t, "num", NULL, 0, "numerator coefficients", &num,
                        &nn, e) ||
            cfg_doubles(t, "den", NULL, 0, "denominator coefficients", &den,
                        &nd, e))
            return e->code;
        snprintf(what, sizeof what, "%s: %s", cfg_where(p, "tf"),
                 cfg_name(t));
        c->is_tf = 1;
        return tf_init(&c->tf, num, nn, den, nd, what, e);
    }
    static const char *const plants[] = {"skydiver", NULL};
    int which;
    return cfg_enum(cs, "plant", plants, 0,
                    "skydiver, or {tf: {num: [...], den: [...]}} for a "
                    "linear test plant", &which, e);
}

static int read_channel(cfg_sec *s, channel *ch, int is_tf, bf_err *e)
{
    int has_pat = cfg_kind(s, "pattern") != CFG_ABSENT,
        has_syn = cfg_kind(s, "synergy") != CFG_ABSENT;
    cfg_sec *lim;
    ch->sec = s;
    if (cfg_double(s, "kp", 0, -1000, 1000,
                   "proportional gain on ref - yaw rate (rad per rad/s, "
                   "Eq. 13)", &ch->law.kp, e) ||
        cfg_double(s, "kf", 0, -1000, 1000,
                   "feed-forward gain of ref (rad per rad/s, Eq. 13)",
                   &ch->law.kf, e) ||
        cfg_double(s, "kd", 0, -1000, 1000,
                   "feed-forward gain of d ref/dt (rad per rad/s^2, Eq. 16)",
                   &ch->law.kd, e))
        return e->code;
    lim = cfg_sub(s, "limit", "actuation limits (Eq. 15)");
    if (cfg_double(lim, "angle", INFINITY, 0, INFINITY,
                   "max |alpha| (rad); .inf = none", &ch->law.angle_limit,
                   e) ||
        cfg_double(lim, "rate", INFINITY, 0, INFINITY,
                   "max |d alpha/dt| (rad/s); .inf = none",
                   &ch->law.rate_limit, e))
        return e->code;
    if (is_tf) {
        if (has_pat || has_syn)
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s: a tf plant is driven by the sum of the "
                           "channel angles; remove the pattern",
                           cfg_where(s, has_pat ? "pattern" : "synergy"),
                           cfg_name(s));
        return 0;
    }
    if (has_pat == has_syn)
        return bf_fail(e, BF_EX_USAGE,
                       "%s: %s: a channel drives exactly one of `pattern` "
                       "(e.g. {file: F, name: elite.PC1}, or a switch: pair, "
                       "Eq. 17) or `synergy` (Eq. 18)", cfg_where(s, NULL),
                       cfg_name(s));
    if (has_pat)
        return pose_pattern_spec_parse(s, "pattern", &ch->pat, e);
    return pose_synergy_spec_parse(s, "synergy", &ch->pat, e);
}

/* The case's steps, memory and delay search against the work limits of
 * bf.h (in double: a 1e-300 s step cannot wrap). */
static int check_work(const tcase *c, bf_err *e)
{
    const trk_opts *o = &c->o;
    double n = o->duration / o->dt + 1;
    double per = 9 + 2.0 * (double)c->n_ch; /* doubles per sample */
    double lags = 2 * floor(o->max_lag / o->dt) + 1;
    double m = (o->duration - o->metrics_start) / o->dt + 1;
    /* the trim may be flown 1 + TRIM_MAX_TRIMS times (trim.h) */
    double trims = c->trim_offset_max > 0 ? 1 + TRIM_MAX_TRIMS : 1;
    if (bf_work_limit(e, BF_EX_USAGE, (trims * c->trim + o->duration) / o->dt,
                      BF_WORK_MAX_STEPS, "integration steps",
                      "use a larger dt or a shorter duration or trim",
                      "%s: %s: (%g x trim %g s + duration %g s) / dt %g s",
                      cfg_where(c->sec, NULL), cfg_name(c->sec), trims,
                      c->trim, o->duration, o->dt) ||
        bf_work_limit(e, BF_EX_USAGE, n * per * 8, BF_WORK_MAX_BYTES,
                      "bytes of results", "use a larger dt or a shorter "
                      "duration", "%s: %s: duration %g s / dt %g s with %zu "
                      "channels", cfg_where(c->sec, NULL), cfg_name(c->sec),
                      o->duration, o->dt, c->n_ch) ||
        bf_work_limit(e, BF_EX_USAGE, lags * m, BF_WORK_MAX_OPS,
                      "multiply-adds for the delay search", "use a smaller "
                      "max_lag, a larger dt or a shorter duration",
                      "%s: %s: max_lag %g s / dt %g s over %g s",
                      cfg_where(c->sec, "max_lag"), cfg_name(c->sec),
                      o->max_lag, o->dt, o->duration - o->metrics_start))
        return e->code;
    return 0;
}

static int read_case(cfg_sec *cs, int def_aero, tcase *c, bf_err *e)
{
    c->sec = cs;
    c->aero_setting = SUBJ_AERO_SUBJECT;
    if (cfg_string(cs, "description", NULL, "what the case shows",
                   &c->description, e) ||
        read_plant(cs, c, e))
        return e->code;
    if (!c->is_tf &&
        pose_neutral_spec_parse(cs, "neutral", &c->neutral, e))
        return e->code;
    double tilt_deg;
    if (pose_reference_parse(cs, "reference", &c->ref_spec, e) ||
        cfg_double(cs, "dt", 1.0 / 240, 1e-5, 0.1,
                   "integration and controller step (s)", &c->o.dt, e) ||
        cfg_double(cs, "duration", 0, 0, 7200,
                   "simulated time (s); 0 = the reference's span, or 20 s",
                   &c->o.duration, e) ||
        cfg_double(cs, "delay", 0, 0, 10,
                   "sensing/reaction delay of the fed-back yaw rate (s)",
                   &c->o.delay, e) ||
        cfg_double(cs, "sense_lowpass", c->is_tf ? 0 : 5, 0, 1000,
                   "sensing bandwidth (Hz), first-order; 0 = none (track.h "
                   "\"Sensing\")", &c->o.sense_lowpass, e) ||
        cfg_double_gt(cs, "max_yaw_rate", 20, 0, 1000,
                      "divergence bound on |yaw rate| (rad/s)",
                      &c->o.max_output, e) ||
        cfg_double_gt(cs, "max_tilt", 90, 0, 180,
                      "divergence bound on the tilt from belly-to-earth "
                      "(deg)", &tilt_deg, e) ||
        cfg_double(cs, "metrics_start", 0, 0, 7200,
                   "metrics use t >= this (s)", &c->o.metrics_start, e) ||
        cfg_double_gt(cs, "max_lag", 2, 0, 100,
                      "tracking-delay search range (s)", &c->o.max_lag, e))
        return e->code;
    c->o.max_tilt = tilt_deg * BF_DEG;
    if (!c->is_tf &&
        (cfg_double(cs, "trim", 20, 0, 3600,
                    "seconds the neutral pose is held to settle first",
                    &c->trim, e) ||
         cfg_double(cs, "trim_offset_max", 0.3, 0, 1.5,
                    "largest angle (rad) of the first channel's pattern "
                    "added to the neutral pose to trim a slow turn to zero "
                    "yaw rate (the operating point the loop starts from); "
                    "0 = the neutral pose as it is",
                    &c->trim_offset_max, e) ||
         cfg_double(cs, "rho", 0, 0, 2,
                    "air density override (kg/m^3); 0 = the subject's",
                    &c->rho, e) ||
         body_momentum_override(cs, &c->momentum, e) ||
         subj_aero_setting(cs, def_aero, &c->aero_setting, e)))
        return e->code;
    cfg_sec *chs = cfg_sub(cs, "channels",
                           "controller channels by name, in order");
    int n = cfg_map_size(chs, e);
    if (n < 0)
        return e->code;
    if (n == 0)
        return bf_fail(e, BF_EX_USAGE, "%s: %s.channels: a case needs at "
                       "least one channel, e.g. pc1: {pattern: {file: F, "
                       "name: elite.PC1}, kp: 2.5, kf: 0.15}",
                       cfg_where(cs, "channels"), cfg_name(cs));
    c->ch = bf_calloc((size_t)n, sizeof *c->ch);
    c->n_ch = (size_t)n;
    for (int i = 0; i < n; i++) {
        cfg_sec *s;
        if (cfg_map_name(chs, (size_t)i, "channel", NULL, &c->ch[i].name,
                         e) ||
            cfg_map_entry(chs, (size_t)i, &s, e) ||
            read_channel(s, &c->ch[i], c->is_tf, e))
            return e->code;
    }
    if (c->o.duration > 0) /* else after binding: the reference's span */
        return check_work(c, e);
    return 0;
}

static int read_settings(cli_stage *st, tcase **out, size_t *n_out)
{
    bf_err *e = &st->err;
    int aero;
    if (subj_aero_setting(cli_section(st), SUBJ_AERO_AUTO, &aero, e))
        return e->code;
    cfg_sec *cases = cfg_sub(cli_section(st), "cases",
                             "tracking cases by name (written under "
                             "/track/<name>)");
    int n = cfg_map_size(cases, e);
    if (n < 0)
        return e->code;
    if (n == 0) /* nothing configured: main says so and skips */
        return 0;
    tcase *c = bf_calloc((size_t)n, sizeof *c);
    *out = c;
    *n_out = (size_t)n;
    for (int i = 0; i < n; i++) {
        cfg_sec *cs;
        if (cfg_map_name(cases, (size_t)i, "case", NULL, &c[i].name, e) ||
            cfg_map_entry(cases, (size_t)i, &cs, e) ||
            read_case(cs, aero, &c[i], e))
            return e->code;
    }
    return 0;
}

/* --- inputs ---------------------------------------------------------------- */

static void add_spec(cli_stage *st, unsigned *needs,
                     const pose_pattern_spec *ps)
{
    const char *const *files;
    if (!ps)
        return;
    *needs |= pose_pattern_spec_needs(ps);
    size_t nf = pose_pattern_spec_files(ps, &files);
    for (size_t j = 0; j < nf; j++)
        cli_need(st, files[j]);
}

/* Declare the datasets and files the cases read in the open transaction;
 * only existing datasets are declared (a missing one is reported when
 * binding, naming the config key). */
static void declare_inputs(cli_stage *st, const tcase *c, size_t nc)
{
    static const char *const pca[] = {"/pca/pc", "/pca/neutral_pose"};
    const char *names[8];
    unsigned needs = 0;
    for (size_t i = 0; i < nc; i++) {
        if (c[i].neutral)
            needs |= pose_neutral_spec_needs(c[i].neutral);
        needs |= pose_signal_spec_needs(c[i].ref_spec);
        for (size_t j = 0; j < c[i].n_ch; j++)
            add_spec(st, &needs, c[i].ch[j].pat);
    }
    int has_pca = cli_has_all(st, pca, BF_LEN(pca));
    cli_want_each(st, names, pose_needs_datasets(needs, has_pca, names));
}

/* --- binding and flying ------------------------------------------------------ */

static int prepare(cli_stage *st, tcase *c, size_t nc)
{
    bf_err *e = &st->err;
    pose_env env;
    unsigned needs = 0;
    pose_env_init(&env);
    for (size_t i = 0; i < nc; i++)
        needs |= pose_signal_spec_needs(c[i].ref_spec);
    if (pose_env_load(st->session, &env, e) ||
        ((needs & POSE_NEEDS_YAW_RATE) &&
         pose_env_load_yaw_rate(st->session, &env, e)))
        goto done;
    for (size_t i = 0; i < nc; i++) {
        tcase *cs = &c[i];
        if (pose_signal_spec_bind(cs->ref_spec, &env, &cs->ref, e))
            goto done;
        if (cs->o.duration == 0) {
            double span = sig_span(cs->ref);
            cs->o.duration = isfinite(span) ? span : 20;
        }
        if (cs->o.metrics_start >= cs->o.duration) {
            bf_fail(e, BF_EX_USAGE, "%s: %s.metrics_start: %g s is not "
                    "before the end of the case (%g s)",
                    cfg_where(cs->sec, "metrics_start"), cfg_name(cs->sec),
                    cs->o.metrics_start, cs->o.duration);
            goto done;
        }
        if (check_work(cs, e))
            goto done;
        if (cs->is_tf)
            continue;
        if (pose_neutral_spec_bind(cs->neutral, &env, cs->neutral_q, e))
            goto done;
        for (size_t j = 0; j < cs->n_ch; j++)
            if (pose_pattern_spec_bind(cs->ch[j].pat, &env, &cs->ch[j].bound,
                                       e))
                goto done;
    }
done:
    pose_env_free(&env);
    return e->code;
}

static int fly(cli_stage *st, const body_model *body0, const subj_fit *fit,
               tcase *c)
{
    bf_err *e = &st->err;
    trk_law *laws = bf_calloc(c->n_ch, sizeof *laws);
    pose_pattern *pats = bf_calloc(c->n_ch, sizeof *pats);
    trk_skydiver *sd = NULL;
    trk_tfplant tp;
    trk_plant p;
    body_model body = *body0;
    for (size_t j = 0; j < c->n_ch; j++) {
        laws[j] = c->ch[j].law;
        pats[j] = c->ch[j].bound;
    }
    if (c->is_tf) {
        trk_plant_tf(&p, &tp, &c->tf);
    } else {
        if (c->rho > 0)
            body.rho = c->rho;
        if (c->momentum >= 0)
            body.momentum = c->momentum;
        if (c->aero == SUBJ_AERO_FIT)
            subj_fit_apply(fit, &body);
        c->momentum_used = body.momentum;
        c->flown = body;
        sd = bf_calloc(1, sizeof *sd);
        sd->body = &body;
        memcpy(sd->neutral, c->neutral_q, sizeof sd->neutral);
        sd->patterns = pats;
        sd->n_patterns = c->n_ch;
        sd->trim = c->trim;
        sd->trim_offset_max = c->trim_offset_max;
        trk_plant_skydiver(&p, sd);
    }
    cli_verbose(st, "case %s: %zu channel(s), %g s at dt %g s", c->name,
                c->n_ch, c->o.duration, c->o.dt);
    if (trk_run(&p, c->ref, laws, c->n_ch, &c->o, &c->res, e)) {
        bf_context(e, "%s: %s: ", cfg_where(c->sec, NULL), cfg_name(c->sec));
    } else if (sd) {
        c->trim_settled = sd->trim_report.settled;
        c->trim_rate = sd->trim_report.residual_rate;
        c->op = sd->op;
    }
    free(sd);
    free(laws);
    free(pats);
    return e->code;
}

/* --- output ------------------------------------------------------------------ */

static int write_scalar(ss_file *s, const char *g, const char *name,
                        double v, const char *units, bf_err *e)
{
    char d[700];
    snprintf(d, sizeof d, "%s/metrics/%s", g, name);
    return ss_write_vector(s, d, 1, &v, units, e) ||
           ss_write_attr_double(s, g, name, v, e);
}

static int write_case(ss_file *s, const tcase *c, bf_err *e)
{
    char g[600], d[700], t[700], cn[700];
    const trk_result *r = &c->res;
    const size_t n = r->n, nc = r->n_ch;
    snprintf(g, sizeof g, "/track/%s", c->name);
    snprintf(t, sizeof t, "%s/time", g);
    snprintf(cn, sizeof cn, "%s/channel_names", g);
    const char **names = bf_calloc(nc, sizeof *names);
    double *v = bf_calloc(nc, sizeof *v);
    for (size_t j = 0; j < nc; j++)
        names[j] = c->ch[j].name;
    if (ss_write_vector(s, t, n, r->t, "s", e) ||
        ss_write_strings(s, cn, nc, names, e))
        goto done;
    const ss_series ts[] = {
        {"reference", r->ref, 1, "rad/s"},
        {"reference_rate", r->ref_rate, 1, "rad/s^2"},
        {"yaw_rate", r->y, 1, "rad/s"},
        {"error", r->err, 1, "rad/s"},
        {"horizontal_position", c->is_tf ? NULL : r->horiz, 2, "m"},
        {"tilt", r->tilt, 1, "rad"},
    };
    if (ss_write_series(s, g, n, ts, BF_LEN(ts), e))
        goto done;
    const char *am[2] = {"alpha", "alpha_rate"};
    const double *ad[2] = {r->alpha, r->alpha_rate};
    const char *au[2] = {"rad", "rad/s"};
    for (int i = 0; i < 2; i++) {
        snprintf(d, sizeof d, "%s/%s", g, am[i]);
        if (ss_write_matrix(s, d, nc, n, ad[i], au[i], e) ||
            ss_attach_scale(s, d, 0, cn, "channel", e) ||
            ss_attach_scale(s, d, 1, t, "time", e))
            goto done;
    }
    /* per-channel settings and metrics, one value per channel */
    struct {
        const char *name, *units;
        size_t off;
        int law;
    } pc[] = {
        {"kp", "rad/(rad/s)", offsetof(trk_law, kp), 1},
        {"kf", "rad/(rad/s)", offsetof(trk_law, kf), 1},
        {"kd", "rad/(rad/s^2)", offsetof(trk_law, kd), 1},
        {"angle_limit", "rad", offsetof(trk_law, angle_limit), 1},
        {"rate_limit", "rad/s", offsetof(trk_law, rate_limit), 1},
        {"max_abs_alpha", "rad",
         offsetof(trk_channel_metrics, max_abs_alpha), 0},
        {"max_abs_alpha_rate", "rad/s",
         offsetof(trk_channel_metrics, max_abs_alpha_rate), 0},
        {"channel_saturation_fraction", "1",
         offsetof(trk_channel_metrics, saturation), 0},
        {"channel_angle_saturation_fraction", "1",
         offsetof(trk_channel_metrics, angle_saturation), 0},
        {"channel_rate_saturation_fraction", "1",
         offsetof(trk_channel_metrics, rate_saturation), 0},
    };
    /* a dimension scale must live in its dataset's group */
    char cn_m[700], cn_c[700];
    snprintf(cn_m, sizeof cn_m, "%s/metrics/channel_names", g);
    snprintf(cn_c, sizeof cn_c, "%s/channel/channel_names", g);
    if (ss_write_strings(s, cn_m, nc, names, e) ||
        ss_write_strings(s, cn_c, nc, names, e))
        goto done;
    for (size_t i = 0; i < BF_LEN(pc); i++) {
        for (size_t j = 0; j < nc; j++)
            v[j] = pc[i].law
                       ? *(const double *)((const char *)&c->ch[j].law +
                                           pc[i].off)
                       : *(const double *)((const char *)&r->ch[j] +
                                           pc[i].off);
        snprintf(d, sizeof d, "%s/%s/%s", g, pc[i].law ? "channel" : "metrics",
                 pc[i].name);
        if (ss_write_vector(s, d, nc, v, pc[i].units, e) ||
            ss_attach_scale(s, d, 0, pc[i].law ? cn_c : cn_m, "channel", e))
            goto done;
    }
    if (write_scalar(s, g, "rms_error", r->m.rms_error, "rad/s", e) ||
        write_scalar(s, g, "delay", r->m.delay, "s", e) ||
        write_scalar(s, g, "delay_correlation", r->m.delay_peak, "1", e) ||
        write_scalar(s, g, "max_abs_yaw_rate", r->m.max_abs_yaw_rate,
                     "rad/s", e) ||
        write_scalar(s, g, "saturation_fraction", r->m.saturation, "1", e) ||
        (!c->is_tf &&
         (write_scalar(s, g, "horizontal_drift", r->m.horizontal_drift, "m",
                       e) ||
          write_scalar(s, g, "horizontal_drift_final",
                       r->m.horizontal_drift_final, "m", e) ||
          write_scalar(s, g, "max_tilt", r->m.max_tilt, "rad", e))))
        goto done;
    if (ss_write_attr_string(s, g, "plant", c->is_tf ? "tf" : "skydiver",
                             e) ||
        ss_write_attr_double(s, g, "dt", c->o.dt, e) ||
        ss_write_attr_double(s, g, "duration", c->o.duration, e) ||
        ss_write_attr_double(s, g, "delay_setting", c->o.delay, e) ||
        ss_write_attr_double(s, g, "sense_lowpass", c->o.sense_lowpass, e) ||
        ss_write_attr_double(s, g, "metrics_start", c->o.metrics_start, e) ||
        (c->description &&
         ss_write_attr_string(s, g, "description", c->description, e)) ||
        (!r->metrics_ok &&
         ss_write_attr_string(s, g, "metrics_note", r->metrics_note, e)) ||
        (!c->is_tf &&
         (ss_write_attr_double(s, g, "trim_seconds", c->trim, e) ||
          ss_write_attr_double(s, g, "trim_settled", c->trim_settled, e) ||
          ss_write_attr_double(s, g, "trim_residual_rate", c->trim_rate,
                               e) ||
          ss_write_attr_double(s, g, "trim_offset", c->op.offset, e) ||
          ss_write_attr_double(s, g, "trim_yaw_rate_neutral",
                               c->op.yaw_rate_neutral, e) ||
          ss_write_attr_double(s, g, "trim_yaw_rate", c->op.yaw_rate, e) ||
          ss_write_attr_string(s, g, "momentum",
                               body_momentum_names[c->momentum_used], e) ||
          subj_aero_record(s, g, c->aero, &c->flown, e))))
        goto done;
done:
    free(names);
    free(v);
    return e->code;
}

/* --- main -------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    static const cli_spec spec = {
        "track", "track [options] SESSION.h5",
        "closed-loop tracking of yaw-rate profiles (/track/<case>)", 1, 0,
        NULL};
    cli_stage st;
    body_model body;
    tcase *cases = NULL;
    size_t nc = 0;
    subj_fit fit;
    memset(&fit, 0, sizeof fit);

    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    if (subj_load(&st, &body))
        goto done;
    if (read_settings(&st, &cases, &nc) || cli_settings_done(&st) || st.done)
        goto done;
    if (nc == 0) { /* a stage with nothing to do leaves the session alone */
        cli_info(&st, "no cases configured (track.cases): nothing to do, "
                 "the session is left as it was; see "
                 "configs/track/elite_eq14.yaml for a case");
        goto done;
    }
    if (cli_begin(&st))
        goto done;
    declare_inputs(&st, cases, nc);
    int has_fit = subj_fit_present(&st), any_fit = 0;
    for (size_t i = 0; i < nc; i++) {
        if (cases[i].is_tf)
            continue;
        if (subj_aero_resolve(cases[i].sec, cases[i].aero_setting, has_fit,
                              &cases[i].aero, &st.err))
            goto done;
        any_fit |= cases[i].aero == SUBJ_AERO_FIT;
    }
    if (any_fit)
        subj_fit_need(&st);
    if (cli_check(&st) || st.up_to_date)
        goto done;
    if (any_fit && subj_fit_read(st.session, &fit, &st.err))
        goto done;
    if (prepare(&st, cases, nc))
        goto done;
    for (size_t i = 0; i < nc; i++) {
        if (fly(&st, &body, &fit, &cases[i]))
            goto done;
        cli_progress(&st, "cases", i + 1, nc);
    }
    for (size_t i = 0; i < nc; i++) {
        const tcase *c = &cases[i];
        const trk_result *r = &c->res;
        if (!c->is_tf && c->op.searched)
            cli_info(&st, "case %s: operating point: the neutral pose turns "
                     "at %.3g rad/s after the trim; %s", c->name,
                     c->op.yaw_rate_neutral,
                     c->op.converged ? "trimmed with the first channel's "
                                       "pattern"
                                     : "no angle within trim_offset_max "
                                       "trims it: flown from the neutral");
        if (!c->is_tf && c->op.converged)
            cli_info(&st, "case %s: ... at %+.4f rad (%d trims), %.2g rad/s "
                     "left", c->name, c->op.offset, c->op.trims,
                     c->op.yaw_rate);
        if (!c->is_tf && !c->trim_settled)
            cli_info(&st, "case %s: the operating pose did not settle in "
                     "the %g s trim (|w| = %.3g rad/s); written with "
                     "trim_settled = 0", c->name, c->trim, c->trim_rate);
        cli_info(&st, "case %s: RMS error %.4f rad/s, delay %.4f s, "
                 "saturated %.1f%% of the time", c->name, r->m.rms_error,
                 r->m.delay, 100 * r->m.saturation);
        if (!r->metrics_ok)
            cli_info(&st, "case %s: no tracking delay: %s", c->name,
                     r->metrics_note);
        if (write_case(st.session, c, &st.err))
            goto done;
    }
    cli_commit(&st);
done:
    for (size_t i = 0; i < nc; i++)
        case_free(&cases[i]);
    free(cases);
    return cli_end(&st);
}
