/*
 * fit - calibrate the model to the skydiver (issue 12; the paper's Sec.
 * 2.1: six aerodynamic parameters "selected so that all the manoeuvres
 * were closely reconstructed"):
 *
 *   fit [options] SESSION.h5
 *
 * Reads the joint angles, attitude and body rates of /euler and the pelvis
 * positions of /xsens, flies the recording in windows that restart from
 * the measured state (lib/fit.h), and fits the six coefficients of the
 * subject file (C_D, C_L, C_M, C_pitch, C_yaw, C_roll; model.md 5), and
 * optionally a constant body-frame moment bias and the tunnel's air
 * speed, by GSL's trust-region Levenberg-Marquardt.  Windows are split
 * deterministically into fit and held-out windows; a second session may
 * serve as validation set.  Writes /fit (schema/fit.yaml): the values,
 * their standard errors, correlation and identifiability, the Jacobian's
 * singular values and condition numbers, the RMS per channel before and
 * after on each split, and the time series for the figure.  The stages
 * that fly the model take /fit's coefficients by default (aero: auto).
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
#include "fit.h"
#include "inputs.h"
#include "pool.h"
#include "pose.h"
#include "posecfg.h"
#include "session.h"
#include "skel.h"
#include "subject.h"

typedef struct settings {
    int configured;           /* the config has a fit section */
    double window;
    long every;
    double range[2];
    const char *validation;   /* session path or NULL */
    const char *truth;        /* subject file or NULL */
    unsigned channels;
    double noise[FIT_NCHAN];
    int air_auto;
    double air_speed;
    double dt, smoothing, lowpass;
    long decimate, threads;
    int momentum;             /* -1 = the subject's */
    fit_opts o;
    double bias_prior, coef_prior, air_prior;
} settings;

/* --- settings ------------------------------------------------------------ */

static int name_index(const char *const *names, const char *s)
{
    for (int i = 0; names[i]; i++)
        if (strcmp(names[i], s) == 0)
            return i;
    return -1;
}

static int unknown_name(bf_err *e, cfg_sec *s, const char *key,
                        const char *what, const char *word,
                        const char *const *names, size_t n)
{
    const char *near = cfg_closest(word, names, n);
    char list[400] = "";
    for (size_t i = 0; i < n; i++) {
        strncat(list, names[i], sizeof list - strlen(list) - 1);
        if (i + 1 < n)
            strncat(list, ", ", sizeof list - strlen(list) - 1);
    }
    return bf_fail(e, BF_EX_USAGE, "%s: %s.%s: unknown %s '%s'%s%s%s (one "
                   "of %s)", cfg_where(s, key), cfg_name(s), key, what, word,
                   near ? "; did you mean '" : "", near ? near : "",
                   near ? "'?" : "", list);
}

static int read_settings(cli_stage *st, const body_model *body, settings *S)
{
    bf_err *e = &st->err;
    cfg_sec *s = cli_section(st);
    const char *const *list;
    size_t n;
    memset(S, 0, sizeof *S);
    S->momentum = -1;
    S->configured = cfg_kind(cfg_root(st->config), "fit") != CFG_ABSENT;
    if (cfg_double_gt(s, "window", 3, 0, 600,
                      "length of a replay window (s); each restarts from the "
                      "measured state", &S->window, e))
        return e->code;
    cfg_sec *h = cfg_sub(s, "holdout", "windows held out of the fit "
                                       "(validation on the same session)");
    const double *rg;
    size_t nr;
    if (cfg_int(h, "every", 4, 0, 100000,
                "every n-th window is held out (the n-th, 2n-th, ...); 0 = "
                "none", &S->every, e) ||
        cfg_doubles(h, "range", NULL, 0,
                    "[start, end] (s from the first frame): windows starting "
                    "in it are held out too; [] = none", &rg, &nr, e))
        return e->code;
    if (nr != 0 && nr != 2)
        return bf_fail(e, BF_EX_USAGE, "%s: fit.holdout.range: give [start, "
                       "end] in seconds, or [] for none",
                       cfg_where(h, "range"));
    if (nr == 2) {
        if (!(rg[1] > rg[0]) || rg[0] < 0)
            return bf_fail(e, BF_EX_USAGE, "%s: fit.holdout.range: [%g, %g] "
                           "must have 0 <= start < end",
                           cfg_where(h, "range"), rg[0], rg[1]);
        S->range[0] = rg[0];
        S->range[1] = rg[1];
    }
    if (cfg_path(s, "validation", NULL,
                 "a second session file (through euler) whose windows are "
                 "all validation windows; absent = none", &S->validation,
                 e) ||
        cfg_path(s, "truth", NULL,
                 "a subject file whose coefficients are replayed too (for a "
                 "synthetic recording: its truth), the RMS column truth",
                 &S->truth, e))
        return e->code;

    /* channels and their expected noise */
    static const char *const def_ch[] = {
        "roll_rate", "pitch_rate", "yaw_rate", "roll", "pitch",
        "horizontal_velocity", "vertical_velocity"};
    if (cfg_strings(s, "channels", def_ch, BF_LEN(def_ch),
                    "channels in the objective (roll_rate, pitch_rate, "
                    "yaw_rate, roll, pitch, horizontal_velocity, "
                    "vertical_velocity)", &list, &n, e))
        return e->code;
    if (n == 0)
        return bf_fail(e, BF_EX_USAGE, "%s: fit.channels: the objective "
                       "needs at least one channel", cfg_where(s, "channels"));
    for (size_t i = 0; i < n; i++) {
        int c = name_index(fit_channel_names, list[i]);
        if (c < 0)
            return unknown_name(e, s, "channels", "channel", list[i],
                                fit_channel_names, FIT_NCHAN);
        S->channels |= 1u << c;
    }
    cfg_sec *ns = cfg_sub(s, "noise", "expected noise of each channel (its "
                                      "weight is 1 / noise); the defaults "
                                      "are the paper's validation errors");
    static const double def_noise[FIT_NCHAN] = {0.15, 0.15, 0.15, 0.05,
                                                0.05, 0.45, 1.5};
    for (int c = 0; c < FIT_NCHAN; c++) {
        char doc[120];
        snprintf(doc, sizeof doc, "%s (%s)", fit_channel_names[c],
                 fit_channel_units(c));
        if (cfg_double_gt(ns, fit_channel_names[c], def_noise[c], 0, 1e6,
                          doc, &S->noise[c], e))
            return e->code;
    }

    /* the air speed: a number or auto */
    static const char air_doc[] =
        "upward speed of the tunnel air (m/s) when the recording's vertical "
        "positions are relative to the ground; 0 = relative to the air (free "
        "fall); auto = the mean measured vertical velocity plus the terminal "
        "speed of the mean pose (a start value: air_speed must then be in "
        "free)";
    const char *air;
    if (cfg_string(s, "air_speed", NULL, air_doc, &air, e))
        return e->code;
    if (!air) {
        /* no default: a tunnel's air speed and free fall (0) differ by
         * the whole terminal speed; a wrong guess ruins C_D */
        if (!st->print_config && S->configured)
            return bf_fail(e, BF_EX_USAGE, "%s: fit.air_speed is required: "
                           "the tunnel's air speed in m/s, 0 when the "
                           "recording's vertical positions are relative to "
                           "the air (free fall), or auto with air_speed in "
                           "fit.free", cfg_where(s, NULL));
    } else {
        S->air_auto = strcmp(air, "auto") == 0;
        if (!S->air_auto && cfg_double(s, "air_speed", 0, 0, 200, air_doc,
                                       &S->air_speed, e))
            return e->code;
    }

    /* parameters */
    fit_opts_default(&S->o, body, 0);
    static const char *const def_free[] = {"C_D", "C_L", "C_M",
                                           "C_pitch", "C_yaw", "C_roll"};
    if (cfg_strings(s, "free", def_free, BF_LEN(def_free),
                    "parameters fitted (C_D, C_L, C_M, C_pitch, C_yaw, "
                    "C_roll, moment_bias_x/y/z, air_speed); the rest stay "
                    "at the subject file's values", &list, &n, e))
        return e->code;
    memset(S->o.free, 0, sizeof S->o.free);
    for (size_t i = 0; i < n; i++) {
        int p = name_index(fit_param_names, list[i]);
        if (p < 0)
            return unknown_name(e, s, "free", "parameter", list[i],
                                fit_param_names, FIT_NPARAM);
        S->o.free[p] = 1;
    }
    if (n == 0)
        return bf_fail(e, BF_EX_USAGE, "%s: fit.free: every parameter is "
                       "fixed; list at least one to fit, e.g. [C_D, C_L, "
                       "C_yaw, C_roll]", cfg_where(s, "free"));
    if (S->air_auto && !S->o.free[FIT_AIR_SPEED])
        return bf_fail(e, BF_EX_USAGE, "%s: fit.air_speed: auto estimates "
                       "the air speed from the subject's C_D, so it must be "
                       "fitted: add air_speed to fit.free, or give the "
                       "tunnel's air speed in m/s", cfg_where(s, "air_speed"));
    cfg_sec *b = cfg_sub(s, "bounds", "[lower, upper] of each parameter's "
                                      "value; the start must lie inside");
    for (int p = 0; p < FIT_NPARAM; p++) {
        double def[2] = {S->o.lo[p], S->o.hi[p]};
        const double *v;
        size_t nv;
        char doc[160];
        snprintf(doc, sizeof doc, "%s (%s)%s", fit_param_names[p],
                 fit_param_units(p),
                 "");
        if (cfg_doubles(b, fit_param_names[p], def, 2, doc, &v, &nv, e))
            return e->code;
        if (nv != 2 || !(v[0] < v[1]))
            return bf_fail(e, BF_EX_USAGE, "%s: fit.bounds.%s: give [lower, "
                           "upper] with lower < upper",
                           cfg_where(b, fit_param_names[p]),
                           fit_param_names[p]);
        S->o.lo[p] = v[0];
        S->o.hi[p] = v[1];
    }
    cfg_sec *pr = cfg_sub(s, "prior", "weak prior towards the start values "
                                      "(extra residuals); 0 = none");
    long maxit;
    if (cfg_double(pr, "coefficients", 0, 0, 100,
                   "sigma of log(coefficient / start) (1 = a factor e)",
                   &S->coef_prior, e) ||
        cfg_double(pr, "moment_bias", 0, 0, 1000, "sigma of the bias (N m)",
                   &S->bias_prior, e) ||
        cfg_double(pr, "air_speed", 0, 0, 1000,
                   "sigma of the air speed (m/s)", &S->air_prior, e) ||
        cfg_double_gt(s, "dt", 1.0 / 240, 0, 0.1,
                      "largest integration step (s); frames are stepped in "
                      "equal parts", &S->dt, e) ||
        cfg_int(s, "decimate", 4, 1, 1000,
                "a residual every n-th frame (the flight is stepped at every "
                "frame)", &S->decimate, e) ||
        cfg_double(s, "state_smoothing", 0.1, 0, 10,
                   "span (s) of the measured rates' average and of the CG "
                   "velocity's local slope (the start states)",
                   &S->smoothing, e) ||
        cfg_double(s, "lowpass", POSE_LOWPASS_MOTION, 0, 1000,
                   "zero-phase low-pass of the replayed joint angles (Hz, "
                   "model.md 4); 0 = none", &S->lowpass, e) ||
        cfg_int(s, "max_iterations", 50, 1, 10000,
                "trust-region iterations at most", &maxit, e) ||
        cfg_double_gt(s, "xtol", 1e-6, 0, 1, "stop on a relative step "
                      "below this", &S->o.xtol, e) ||
        cfg_double_gt(s, "gtol", 1e-6, 0, 1, "stop on a scaled gradient "
                      "below this", &S->o.gtol, e) ||
        cfg_double_gt(s, "ftol", 1e-8, 0, 1, "stop on a relative cost "
                      "change below this", &S->o.ftol, e) ||
        cfg_double_gt(s, "fd_step", 1e-4, 0, 0.1,
                      "finite-difference step of the Jacobian columns",
                      &S->o.fd_step, e) ||
        cfg_double_gt(s, "identifiable", 0.05, 0, 10,
                      "a parameter is identifiable when its relative "
                      "standard error is below this", &S->o.identifiable,
                      e) ||
        cfg_double_gt(s, "bias_scale", 1, 0, 1000,
                      "N m: the bias' standard error is relative to "
                      "max(|bias|, this)", &S->o.bias_scale, e) ||
        cfg_int(s, "threads", 0, 0, POOL_THREADS_MAX,
                "worker threads for the window flights; " POOL_THREADS_DOC,
                &S->threads, e) ||
        body_momentum_override(s, &S->momentum, e))
        return e->code;
    S->o.max_iter = (int)maxit;
    for (int p = 0; p < FIT_NPARAM; p++)
        S->o.prior[p] = p < FIT_NCOEF ? S->coef_prior
                        : p == FIT_AIR_SPEED ? S->air_prior
                                             : S->bias_prior;
    return 0;
}

/* --- inputs ---------------------------------------------------------------- */

static const char *const euler_inputs[] = {
    "/euler/time", "/euler/attitude", "/euler/angular_velocity",
    "/euler/yaw_rate", "/euler/angles", "/euler/dof_valid"};

/* Declare, in the open transaction, the inputs that exist (a missing
 * /euler dataset is reported when loading, naming the stage to run). */
static void declare_inputs(cli_stage *st)
{
    static const char *const position[] = {"/xsens/position",
                                           "/xsens/segment_names"};
    cli_want_each(st, euler_inputs, BF_LEN(euler_inputs));
    cli_want(st, position, BF_LEN(position));
}

/* --- reading a session ------------------------------------------------------ */

typedef struct loaded {
    pose_env env;
    pose_program *prog;
    fit_recording rec;
    int has_position;        /* pelvis positions measured */
    const char *why_no_position;
    unsigned char dof_valid[SK_NDOF];
} loaded;

static void loaded_free(loaded *L)
{
    fit_recording_free(&L->rec);
    pose_program_free(L->prog);
    pose_env_free(&L->env);
}

/* Read one session (the analysed one or the validation one) into L. */
static int load_session(ss_file *s, cfg_sec *sec, const settings *S,
                        const body_model *body, loaded *L, bf_err *e)
{
    const char *path = ss_path(s);
    size_t n = 0, r, c, nv = 0, nseg = 0;
    double *t = NULL, *q = NULL, *w = NULL, *yaw = NULL, *pos = NULL,
           *pelvis = NULL;
    long long *valid = NULL;
    char **seg = NULL;
    int rank;
    size_t dims[3];
    memset(L, 0, sizeof *L);
    pose_env_init(&L->env);
    for (size_t i = 0; i < BF_LEN(euler_inputs); i++)
        if (!ss_exists(s, euler_inputs[i])) {
            bf_fail(e, BF_EX_NOINPUT, "%s: %s is missing; run the euler "
                    "stage first", path, euler_inputs[i]);
            goto done;
        }
    if (ss_read_matrix(s, "/euler/time", 0, 1, &n, &c, &t, e) ||
        ss_read_matrix(s, "/euler/attitude", n, 4, &r, &c, &q, e) ||
        ss_read_matrix(s, "/euler/angular_velocity", n, 3, &r, &c, &w, e) ||
        ss_read_matrix(s, "/euler/yaw_rate", n, 1, &r, &c, &yaw, e) ||
        ss_read_ints(s, "/euler/dof_valid", &nv, &valid, e))
        goto done;
    if (nv != SK_NDOF) {
        bf_fail(e, BF_EX_DATAERR, "%s: /euler/dof_valid has %zu entries, "
                "not %d", path, nv, SK_NDOF);
        goto done;
    }
    {
        char miss[300] = "";
        int nmiss = 0;
        for (int k = 0; k < SK_NDOF; k++) {
            L->dof_valid[k] = valid[k] != 0;
            if (!valid[k] && nmiss++ < 4) {
                strncat(miss, nmiss > 1 ? ", " : "",
                        sizeof miss - strlen(miss) - 1);
                strncat(miss, sk_dof_name(k), sizeof miss - strlen(miss) - 1);
            }
        }
        if (nmiss) {
            bf_fail(e, BF_EX_DATAERR, "%s: /euler/dof_valid: the recording "
                    "lacks %d of the 45 DOFs (%s%s; an UpperBody or partial "
                    "recording?); the fit flies the whole body and needs "
                    "every joint angle", path, nmiss, miss,
                    nmiss > 4 ? ", ..." : "");
            goto done;
        }
    }
    /* the pelvis positions, when the recording has them */
    L->why_no_position = "it has no /xsens/position (a CSV import carries "
                         "orientations only)";
    if (ss_exists(s, "/xsens/position") &&
        ss_exists(s, "/xsens/segment_names")) {
        if (ss_read_strings(s, "/xsens/segment_names", &nseg, &seg, e) ||
            ss_read(s, "/xsens/position", &rank, dims, &pos, e))
            goto done;
        size_t ip = nseg;
        for (size_t i = 0; i < nseg; i++)
            if (strcmp(seg[i], "Pelvis") == 0)
                ip = i;
        if (rank != 3 || dims[0] != n || dims[1] != nseg || dims[2] != 3) {
            bf_fail(e, BF_EX_DATAERR, "%s: /xsens/position is not frames "
                    "(%zu) x segments (%zu) x 3", path, n, nseg);
            goto done;
        }
        if (ip == nseg) {
            L->why_no_position = "its /xsens/segment_names has no Pelvis";
        } else {
            pelvis = bf_malloc(3 * n * sizeof *pelvis);
            double lo = INFINITY, hi = -INFINITY;
            for (size_t k = 0; k < n; k++)
                for (int i = 0; i < 3; i++) {
                    double x = pos[(k * nseg + ip) * 3 + (size_t)i];
                    pelvis[3 * k + (size_t)i] = x;
                    lo = fmin(lo, x);
                    hi = fmax(hi, x);
                }
            if (hi - lo < 1e-6) { /* MVN keeps the pelvis fixed when it
                                     cannot estimate translation */
                free(pelvis);
                pelvis = NULL;
                L->why_no_position = "its pelvis does not move in "
                                     "/xsens/position (no translation "
                                     "measured, e.g. an UpperBody "
                                     "recording)";
            } else {
                L->has_position = 1;
            }
        }
    }
    if (pose_env_load_angles(s, &L->env, e))
        goto done;
    /* (pose_env_load_angles refuses non-finite angles, naming them) */
    L->prog = pose_program_replay(sec, "lowpass", S->lowpass, 2, 0);
    if (pose_program_bind(L->prog, &L->env, e))
        goto done;
    {
        static const char *const names[5] = {
            "/euler/time", "/euler/attitude", "/euler/angular_velocity",
            "/euler/yaw_rate", "/xsens/position (Pelvis)"};
        fit_recording_init(&L->rec, path, body, t, n, q, w, yaw, pelvis,
                           L->prog, S->smoothing, names, e);
    }
done:
    free(t);
    free(q);
    free(w);
    free(yaw);
    free(pos);
    free(pelvis);
    free(valid);
    ss_free_strings(seg, nseg);
    return e->code;
}

/* --- output -------------------------------------------------------------- */

typedef struct outputs {
    fit_problem *P;
    const settings *S;
    fit_result res;
    fit_flight before, after, truth;
    int has_truth;
    double th_start[FIT_NPARAM], th_truth[FIT_NPARAM];
    double rms[3][FIT_NCHAN * FIT_NSPLIT]; /* before, after, truth */
    double wrms[3][FIT_NSPLIT];            /* weighted, over the objective */
    size_t n_win[FIT_NSPLIT];
} outputs;

static int write_outputs(ss_file *s, const outputs *O, bf_err *e)
{
    const fit_problem *P = O->P;
    const fit_result *R = &O->res;
    const char *pn[FIT_NPARAM], *pu[FIT_NPARAM];
    double lo[FIT_NPARAM], hi[FIT_NPARAM];
    long long fr[FIT_NPARAM], id[FIT_NPARAM], ab[FIT_NPARAM];
    int all_coef = 1;
    for (int p = 0; p < FIT_NPARAM; p++) {
        pn[p] = fit_param_names[p];
        pu[p] = fit_param_units(p);
        lo[p] = O->S->o.lo[p];
        hi[p] = O->S->o.hi[p];
        fr[p] = O->S->o.free[p];
        id[p] = R->identifiable[p];
        ab[p] = O->S->o.free[p] && R->at_bound[p];
    }
    (void)all_coef;
    const char *cu = "mixed";
    size_t dP[2] = {FIT_NPARAM, FIT_NPARAM};
    if (ss_write_strings(s, "/fit/coefficient_names", FIT_NPARAM, pn, e) ||
        ss_write_strings(s, "/fit/coefficient_units", FIT_NPARAM, pu, e) ||
        ss_write_vector(s, "/fit/coefficients", FIT_NPARAM, R->theta, cu, e) ||
        ss_write_vector(s, "/fit/start", FIT_NPARAM, O->th_start, cu, e) ||
        ss_write_vector(s, "/fit/lower", FIT_NPARAM, lo, cu, e) ||
        ss_write_vector(s, "/fit/upper", FIT_NPARAM, hi, cu, e) ||
        ss_write_ints(s, "/fit/free", FIT_NPARAM, fr, e) ||
        ss_write_ints(s, "/fit/at_bound", FIT_NPARAM, ab, e) ||
        ss_write_vector(s, "/fit/std_error", FIT_NPARAM, R->std_error, "mixed",
                        e) ||
        ss_write_vector(s, "/fit/std_error_iid", FIT_NPARAM,
                        R->std_error_iid, "mixed", e) ||
        ss_write_vector(s, "/fit/relative_std_error", FIT_NPARAM,
                        R->rel_std_error, "1", e) ||
        ss_write_ints(s, "/fit/identifiable", FIT_NPARAM, id, e) ||
        ss_write(s, "/fit/covariance", 2, dP, R->covariance, "mixed", e) ||
        ss_write(s, "/fit/correlation", 2, dP, R->correlation, "1", e) ||
        ss_write_vector(s, "/fit/singular_values", (size_t)R->n_free,
                        R->singular, "1", e) ||
        ss_write_vector(s, "/fit/condition_number", 1, &R->condition, "1",
                        e))
        return e->code;
    static const char *const pscale[] = {
        "/fit/coefficients", "/fit/start", "/fit/lower", "/fit/upper",
        "/fit/free", "/fit/at_bound", "/fit/std_error", "/fit/std_error_iid",
        "/fit/relative_std_error", "/fit/identifiable"};
    for (size_t i = 0; i < BF_LEN(pscale); i++)
        if (ss_attach_scale(s, pscale[i], 0, "/fit/coefficient_names",
                            "parameter", e))
            return e->code;
    if (ss_attach_scale(s, "/fit/covariance", 0, "/fit/coefficient_names",
                        "parameter", e) ||
        ss_attach_scale(s, "/fit/covariance", 1, "/fit/coefficient_names",
                        "parameter", e) ||
        ss_attach_scale(s, "/fit/correlation", 0, "/fit/coefficient_names",
                        "parameter", e) ||
        ss_attach_scale(s, "/fit/correlation", 1, "/fit/coefficient_names",
                        "parameter", e))
        return e->code;
    if (O->has_truth &&
        (ss_write_vector(s, "/fit/truth_coefficients", FIT_NPARAM,
                         O->th_truth, cu, e) ||
         ss_attach_scale(s, "/fit/truth_coefficients", 0,
                         "/fit/coefficient_names", "parameter", e)))
        return e->code;

    /* channels: condition numbers, RMS per split */
    const char *cn[FIT_NCHAN];
    long long used[FIT_NCHAN], avail[FIT_NCHAN];
    for (int c = 0; c < FIT_NCHAN; c++) {
        cn[c] = fit_channel_names[c];
        used[c] = P->channels >> c & 1;
        avail[c] = P->available >> c & 1;
    }
    if (ss_write_strings(s, "/fit/channel_names", FIT_NCHAN, cn, e) ||
        ss_write_ints(s, "/fit/channel_used", FIT_NCHAN, used, e) ||
        ss_write_ints(s, "/fit/channel_available", FIT_NCHAN, avail, e) ||
        ss_write_vector(s, "/fit/condition_number_channel", FIT_NCHAN,
                        R->condition_channel, "1", e) ||
        ss_attach_scale(s, "/fit/channel_used", 0, "/fit/channel_names",
                        "channel", e) ||
        ss_attach_scale(s, "/fit/channel_available", 0, "/fit/channel_names",
                        "channel", e) ||
        ss_attach_scale(s, "/fit/condition_number_channel", 0,
                        "/fit/channel_names", "channel", e))
        return e->code;
    const char *sn[FIT_NSPLIT], *mn[3] = {"before", "after", "truth"};
    long long nwin[FIT_NSPLIT];
    for (int k = 0; k < FIT_NSPLIT; k++) {
        sn[k] = fit_split_names[k];
        nwin[k] = (long long)O->n_win[k];
    }
    if (ss_write_strings(s, "/fit/rms/split_names", FIT_NSPLIT, sn, e) ||
        ss_write_strings(s, "/fit/rms/model_names", 3, mn, e) ||
        ss_write_ints(s, "/fit/rms/windows", FIT_NSPLIT, nwin, e) ||
        ss_attach_scale(s, "/fit/rms/windows", 0, "/fit/rms/split_names",
                        "split", e))
        return e->code;
    for (int c = 0; c < FIT_NCHAN; c++) {
        if (!(P->available >> c & 1))
            continue;
        double m[FIT_NSPLIT * 3];
        char d[200];
        for (int k = 0; k < FIT_NSPLIT; k++)
            for (int j = 0; j < 3; j++)
                m[k * 3 + j] = j < 2 || O->has_truth
                                   ? O->rms[j][c * FIT_NSPLIT + k]
                                   : NAN;
        snprintf(d, sizeof d, "/fit/rms/%s", fit_channel_names[c]);
        if (ss_write_matrix(s, d, FIT_NSPLIT, 3, m, fit_channel_units(c),
                            e) ||
            ss_attach_scale(s, d, 0, "/fit/rms/split_names", "split", e) ||
            ss_attach_scale(s, d, 1, "/fit/rms/model_names", "model", e) ||
            ss_write_attr_double(s, d, "noise", P->noise[c], e) ||
            ss_write_attr_double(s, d, "paper", fit_channel_paper_rms(c), e))
            return e->code;
    }

    {
        double m[FIT_NSPLIT * 3];
        for (int k = 0; k < FIT_NSPLIT; k++)
            for (int j = 0; j < 3; j++)
                m[k * 3 + j] = j < 2 || O->has_truth ? O->wrms[j][k] : NAN;
        if (ss_write_matrix(s, "/fit/rms/weighted", FIT_NSPLIT, 3, m, "1",
                            e) ||
            ss_attach_scale(s, "/fit/rms/weighted", 0, "/fit/rms/split_names",
                            "split", e) ||
            ss_attach_scale(s, "/fit/rms/weighted", 1, "/fit/rms/model_names",
                            "model", e))
            return e->code;
    }

    /* windows */
    {
        size_t nw = P->n_win;
        double *tw = bf_malloc(2 * nw * sizeof *tw);
        long long *sp = bf_malloc(nw * sizeof *sp);
        for (size_t i = 0; i < nw; i++) {
            const fit_recording *rc = P->rec[P->win[i].rec];
            tw[2 * i] = rc->t[P->win[i].k0];
            tw[2 * i + 1] = rc->t[P->win[i].k1];
            sp[i] = P->win[i].split;
        }
        int rc = ss_write_matrix(s, "/fit/windows", nw, 2, tw, "s", e) ||
                 ss_write_ints(s, "/fit/window_split", nw, sp, e);
        free(tw);
        free(sp);
        if (rc)
            return e->code;
    }

    /* time series of the session's windows (not the validation's) */
    {
        const fit_flight *fb = &O->before, *fa = &O->after;
        size_t n = 0;
        for (size_t j = 0; j < fb->n_samples; j++)
            n += P->win[fb->window[j]].rec == 0;
        double *t = bf_malloc((n + 1) * sizeof *t);
        long long *wi = bf_malloc((n + 1) * sizeof *wi);
        long long *ho = bf_malloc((n + 1) * sizeof *ho);
        double *col = bf_malloc((n + 1) * sizeof *col);
        size_t m = 0;
        for (size_t j = 0; j < fb->n_samples; j++) {
            const fit_window *w = &P->win[fb->window[j]];
            if (w->rec)
                continue;
            t[m] = fb->time[j];
            wi[m] = (long long)fb->window[j];
            ho[m] = w->split != FIT_SPLIT_FIT;
            m++;
        }
        int rc = ss_write_vector(s, "/fit/series/time", n, t, "s", e) ||
                 ss_write_ints(s, "/fit/series/window", n, wi, e) ||
                 ss_write_ints(s, "/fit/series/held_out", n, ho, e) ||
                 ss_attach_scale(s, "/fit/series/window", 0,
                                 "/fit/series/time", "time", e) ||
                 ss_attach_scale(s, "/fit/series/held_out", 0,
                                 "/fit/series/time", "time", e);
        const struct {
            const char *suffix;
            const fit_flight *f;
            int meas;
        } kinds[] = {{"measured", fb, 1}, {"before", fb, 0},
                     {"after", fa, 0}, {"truth", &O->truth, 0}};
        for (size_t kk = 0; kk < BF_LEN(kinds) && !rc; kk++) {
            if (kinds[kk].f == &O->truth && !O->has_truth)
                continue;
            for (int k = 0; k < FIT_NCOMP && !rc; k++) {
                int ch = fit_component_channel(k);
                if (!(P->available >> ch & 1))
                    continue;
                m = 0;
                const fit_flight *f = kinds[kk].f;
                for (size_t j = 0; j < f->n_samples; j++)
                    if (P->win[f->window[j]].rec == 0)
                        col[m++] = (kinds[kk].meas ? f->meas : f->sim)
                                       [j * FIT_NCOMP + (size_t)k];
                char d[200];
                snprintf(d, sizeof d, "/fit/series/%s_%s",
                         fit_component_names[k], kinds[kk].suffix);
                rc = ss_write_vector(s, d, n, col, fit_channel_units(ch),
                                     e) ||
                     ss_attach_scale(s, d, 0, "/fit/series/time", "time", e);
            }
        }
        free(t);
        free(wi);
        free(ho);
        free(col);
        if (rc)
            return e->code;
    }

    /* attributes */
    if (ss_write_attr_double(s, "/fit", "iterations", R->iterations, e) ||
        ss_write_attr_double(s, "/fit", "flights", R->n_eval, e) ||
        ss_write_attr_double(s, "/fit", "status", R->status, e) ||
        ss_write_attr_double(s, "/fit", "cost_start", R->cost_start, e) ||
        ss_write_attr_double(s, "/fit", "cost_end", R->cost_end, e) ||
        ss_write_attr_double(s, "/fit", "condition_number", R->condition,
                             e) ||
        ss_write_attr_double(s, "/fit", "seconds", R->seconds, e) ||
        ss_write_attr_double(s, "/fit", "window", O->S->window, e) ||
        ss_write_attr_double(s, "/fit", "diverged_before",
                             (double)O->before.n_diverged, e) ||
        ss_write_attr_double(s, "/fit", "diverged_after",
                             (double)O->after.n_diverged, e) ||
        ss_write_attr_string(s, "/fit", "momentum",
                             body_momentum_names[P->body.momentum], e) ||
        ss_write_attr_string(s, "/fit", "covariance",
                             "of u = log(value) for the six coefficients, "
                             "the value for the bias and the air speed; "
                             "window-clustered (sandwich), its diagonal the "
                             "larger of that and the i.i.d. estimate", e))
        return e->code;
    return 0;
}

/* --- the log ---------------------------------------------------------------- */

static void report(const cli_stage *st, const outputs *O)
{
    const fit_problem *P = O->P;
    const fit_result *R = &O->res;
    cli_info(st, "%s after %d iterations (%d flights of every window) in "
             "%.1f s: cost %.5g -> %.5g", R->status == 0 ? "converged"
             : "stopped", R->iterations, R->n_eval, R->seconds,
             R->cost_start, R->cost_end);
    cli_info(st, "%-14s %10s %10s %9s %9s%s", "parameter", "start",
             "fitted", "rel. s.e.", "ident.", O->has_truth ? "     truth" : "");
    for (int p = 0; p < FIT_NPARAM; p++) {
        if (!O->S->o.free[p])
            continue;
        char tr[40] = "";
        if (O->has_truth)
            snprintf(tr, sizeof tr, " %9.4g", O->th_truth[p]);
        cli_info(st, "%-14s %10.4g %10.4g %8.1f%% %9s%s%s", fit_param_names[p],
                 O->th_start[p], R->theta[p], 100 * R->rel_std_error[p],
                 R->identifiable[p] ? "yes" : "NO", tr,
                 R->at_bound[p] ? "  (at its bound)" : "");
    }
    cli_info(st, "condition number %.3g (all channels of the objective); "
             "yaw rate alone %.3g", R->condition,
             R->condition_channel[FIT_YAW_RATE]);
    cli_info(st, "RMS, sim - measured: %zu fit, %zu held-out, %zu validation "
             "windows", O->n_win[0], O->n_win[1], O->n_win[2]);
    cli_info(st, "%-26s %8s %8s | %8s %8s%s | %6s", "channel", "fit", "",
             "held-out", "", O->has_truth ? "         " : "", "paper");
    cli_info(st, "%-26s %8s %8s | %8s %8s%s | %6s", "", "before", "after",
             "before", "after", O->has_truth ? "    truth" : "", "");
    for (int c = 0; c < FIT_NCHAN; c++) {
        if (!(P->available >> c & 1))
            continue;
        char nm[60], tr[40] = "", pp[20] = "-";
        snprintf(nm, sizeof nm, "%s (%s)%s", fit_channel_names[c],
                 fit_channel_units(c), P->channels >> c & 1 ? "" : "*");
        if (O->has_truth)
            snprintf(tr, sizeof tr, " %8.4f",
                     O->rms[2][c * FIT_NSPLIT + FIT_SPLIT_HELD_OUT]);
        if (!isnan(fit_channel_paper_rms(c)))
            snprintf(pp, sizeof pp, "%.2f", fit_channel_paper_rms(c));
        cli_info(st, "%-26s %8.4f %8.4f | %8.4f %8.4f%s | %6s", nm,
                 O->rms[0][c * FIT_NSPLIT + FIT_SPLIT_FIT],
                 O->rms[1][c * FIT_NSPLIT + FIT_SPLIT_FIT],
                 O->rms[0][c * FIT_NSPLIT + FIT_SPLIT_HELD_OUT],
                 O->rms[1][c * FIT_NSPLIT + FIT_SPLIT_HELD_OUT], tr, pp);
        if (O->n_win[FIT_SPLIT_VALIDATION])
            cli_info(st, "%-26s validation: before %.4f, after %.4f", "",
                     O->rms[0][c * FIT_NSPLIT + FIT_SPLIT_VALIDATION],
                     O->rms[1][c * FIT_NSPLIT + FIT_SPLIT_VALIDATION]);
    }
    if (P->channels != P->available)
        cli_info(st, "(* not in the objective)");
    cli_info(st, "weighted RMS (per expected noise, the objective's "
             "channels): fit %.3f -> %.3f, held-out %.3f -> %.3f%s",
             O->wrms[0][0], O->wrms[1][0], O->wrms[0][1], O->wrms[1][1],
             O->n_win[FIT_SPLIT_HELD_OUT] ? "" : " (no held-out windows)");
    if (O->has_truth)
        cli_info(st, "with the truth's coefficients (fit.truth): held-out "
                 "weighted RMS %.3f; fitted / truth %.3f", O->wrms[2][1],
                 O->wrms[1][1] / O->wrms[2][1]);
    if (O->after.n_diverged)
        cli_info(st, "warning: %zu windows diverged with the fitted values",
                 O->after.n_diverged);
}

/* --- main -------------------------------------------------------------------- */

typedef struct prog_ctx {
    const cli_stage *st;
} prog_ctx;

static void on_progress(void *ctx, const char *phase, size_t done,
                        size_t total)
{
    const prog_ctx *pc = ctx;
    cli_progress(pc->st, phase, done, total);
}

int main(int argc, char **argv)
{
    static const cli_spec spec = {
        .stage = "fit",
        .usage = "fit [options] SESSION.h5",
        .summary = "calibrate the six aerodynamic coefficients to the "
                   "recording (/fit)",
        .n_positional = 1,
        .creates_session = 0,
        .group = NULL};
    cli_stage st;
    settings S;
    body_model body, truth;
    loaded L[2];
    fit_window *win = NULL;
    size_t n_win = 0;
    fit_problem *P = bf_calloc(1, sizeof *P);
    outputs *O = bf_calloc(1, sizeof *O);
    ss_file *vs = NULL;
    int have_L[2] = {0, 0};
    memset(L, 0, sizeof L);

    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    bf_err *e = &st.err;
    if (subj_load(&st, &body) || read_settings(&st, &body, &S))
        goto done;
    if (S.truth && subj_load_file(&st, S.truth, "fit.truth: ", &truth))
        goto done;
    if (cli_settings_done(&st) || st.done)
        goto done;
    if (!S.configured) { /* a stage with nothing to do leaves the session
                            alone */
        cli_info(&st, "no fit configured (the config has no fit section): "
                 "nothing to do, the session is left as it was; give at "
                 "least fit.air_speed (the tunnel's, m/s; 0 in free fall)");
        goto done;
    }
    if (cli_begin(&st))
        goto done;
    declare_inputs(&st);
    char vfile[1100];
    if (S.validation) {
        snprintf(vfile, sizeof vfile, "file:%s", S.validation);
        cli_need(&st, vfile);
    }
    if (cli_check(&st) || st.up_to_date)
        goto done;
    if (S.momentum >= 0)
        body.momentum = S.momentum;
    cfg_sec *sec = cli_section(&st);
    if (load_session(st.session, sec, &S, &body, &L[0], e))
        goto done;
    have_L[0] = 1;
    if (S.validation) {
        char *a = realpath(S.validation, NULL), *b = realpath(st.session_path,
                                                              NULL);
        int same = a && b && strcmp(a, b) == 0;
        free(a);
        free(b);
        if (same) {
            bf_fail(e, BF_EX_USAGE, "%s: fit.validation: %s is the session "
                    "itself; name another session, or hold windows out with "
                    "fit.holdout", cfg_where(cli_section(&st), "validation"),
                    S.validation);
            goto done;
        }
        if (ss_open_read(S.validation, &vs, e) ||
            load_session(vs, sec, &S, &body, &L[1], e)) {
            bf_context(e, "fit.validation: ");
            goto done;
        }
        have_L[1] = 1;
    }
    /* channels the recordings carry */
    unsigned avail = (1u << FIT_ROLL_RATE) | (1u << FIT_PITCH_RATE) |
                     (1u << FIT_YAW_RATE) | (1u << FIT_ROLL) |
                     (1u << FIT_PITCH);
    int pos_all = L[0].has_position && (!have_L[1] || L[1].has_position);
    if (pos_all)
        avail |= (1u << FIT_HORIZONTAL) | (1u << FIT_VERTICAL);
    for (int c = FIT_HORIZONTAL; c <= FIT_VERTICAL; c++)
        if ((S.channels >> c & 1) && !(avail >> c & 1)) {
            const loaded *bad = L[0].has_position ? &L[1] : &L[0];
            bf_fail(e, BF_EX_NOINPUT, "%s: fit.channels: %s needs the pelvis "
                    "positions, but %s: %s; remove it (and the other "
                    "velocity channel) from fit.channels",
                    cfg_where(sec, "channels"), fit_channel_names[c],
                    bad->rec.source, bad->why_no_position);
            goto done;
        }
    /* windows */
    size_t n0 = fit_windows(&L[0].rec, 0, S.window, S.every, S.range[0],
                            S.range[1], -1, &win, &n_win);
    if (n0 == 0) {
        bf_fail(e, BF_EX_DATAERR, "%s: the recording is %.3g s long, shorter "
                "than one window (fit.window = %g s); shorten fit.window",
                st.session_path, L[0].rec.t[L[0].rec.n - 1] - L[0].rec.t[0],
                S.window);
        goto done;
    }
    if (have_L[1] &&
        fit_windows(&L[1].rec, 1, S.window, 0, 0, 0, FIT_SPLIT_VALIDATION,
                    &win, &n_win) == 0) {
        bf_fail(e, BF_EX_DATAERR, "fit.validation: %s is %.3g s long, shorter "
                "than one window (fit.window = %g s)", S.validation,
                L[1].rec.t[L[1].rec.n - 1] - L[1].rec.t[0], S.window);
        goto done;
    }
    for (size_t i = 0; i < n_win; i++)
        O->n_win[win[i].split]++;

    /* the air speed: auto = mean measured vertical velocity + terminal
     * speed of the mean pose (the skydiver holds altitude on average) */
    if (S.air_auto) {
        double mean[SK_NDOF] = {0}, below[3] = {0, 1, 0};
        const pose_env *en = &L[0].env;
        for (int k = 0; k < SK_NDOF; k++) {
            for (size_t j = 0; j < en->n_angle_frames; j++)
                mean[k] += en->angles[(size_t)k * en->n_angle_frames + j];
            mean[k] /= (double)en->n_angle_frames;
        }
        double den = body.rho * body.C_D * body_exposed_area(&body, mean,
                                                             below);
        double vt = den > 0 ? sqrt(2 * body.total_mass * body.g / den) : 0;
        S.air_speed = L[0].rec.mean_vz + vt;
        cli_info(&st, "air speed start (auto): mean vertical velocity %.2f "
                 "m/s + terminal speed %.2f m/s = %.2f m/s",
                 L[0].rec.mean_vz, vt, S.air_speed);
    } else if (L[0].has_position && S.air_speed == 0 &&
               fabs(L[0].rec.mean_vz) < 5) {
        cli_info(&st, "warning: the recording hovers (mean vertical velocity "
                 "%.2f m/s) but fit.air_speed is 0 (vertical positions "
                 "relative to still air): in a wind tunnel set "
                 "fit.air_speed, or auto with air_speed in fit.free",
                 L[0].rec.mean_vz);
    }
    fit_theta_of_body(&body, S.air_speed, S.o.start);
    memcpy(O->th_start, S.o.start, sizeof O->th_start);

    /* the problem */
    P->body = body;
    P->rec[0] = &L[0].rec;
    P->rec[1] = have_L[1] ? &L[1].rec : NULL;
    P->win = win;
    P->n_win = n_win;
    P->channels = S.channels;
    P->available = avail;
    memcpy(P->noise, S.noise, sizeof P->noise);
    P->decimate = (int)S.decimate;
    P->dt = S.dt;
    P->threads = pool_threads((int)S.threads);
    prog_ctx pc = {&st};
    P->progress = on_progress;
    P->progress_ctx = &pc;
    O->P = P;
    O->S = &S;

    cli_verbose(&st, "%zu windows of %g s (%zu fit, %zu held out, %zu "
                "validation), %d threads", n_win, S.window, O->n_win[0],
                O->n_win[1], O->n_win[2], P->threads);
    if (fit_fly(P, O->th_start, &O->before, e))
        goto done;
    if (fit_solve(P, &S.o, &O->res, e))
        goto done;
    if (fit_fly(P, O->res.theta, &O->after, e))
        goto done;
    fit_flight_rms(P, &O->before, O->rms[0]);
    fit_flight_rms(P, &O->after, O->rms[1]);
    if (S.truth) {
        /* the truth's coefficients and bias; its air speed is the given
         * one, or, when fitted, fitted anew to the truth's coefficients
         * (the best the truth does with a free air speed) */
        fit_theta_of_body(&truth, S.air_speed, O->th_truth);
        O->has_truth = 1;
        if (S.o.free[FIT_AIR_SPEED]) {
            fit_opts to = S.o;
            fit_result *tr = bf_calloc(1, sizeof *tr);
            memcpy(to.start, O->th_truth, sizeof to.start);
            to.start[FIT_AIR_SPEED] = O->res.theta[FIT_AIR_SPEED];
            memset(to.free, 0, sizeof to.free);
            to.free[FIT_AIR_SPEED] = 1;
            int rc = fit_solve(P, &to, tr, e);
            O->th_truth[FIT_AIR_SPEED] = tr->theta[FIT_AIR_SPEED];
            free(tr);
            if (rc) {
                bf_context(e, "fit.truth: fitting its air speed: ");
                goto done;
            }
        }
        if (fit_fly(P, O->th_truth, &O->truth, e))
            goto done;
        fit_flight_rms(P, &O->truth, O->rms[2]);
    }
    for (int j = 0; j < 3; j++)
        for (int k = 0; k < FIT_NSPLIT; k++) {
            double sum = 0;
            int nc = 0;
            for (int c = 0; c < FIT_NCHAN; c++)
                if (P->channels >> c & 1) {
                    double x = O->rms[j][c * FIT_NSPLIT + k] / P->noise[c];
                    sum += x * x * fit_channel_width(c);
                    nc += fit_channel_width(c);
                }
            O->wrms[j][k] = sqrt(sum / nc);
        }
    if (write_outputs(st.session, O, e))
        goto done;
    if (cli_commit(&st))
        goto done;
    report(&st, O);
done:
    for (int i = 0; i < 2; i++)
        loaded_free(&L[i]);
    ss_close(vs);
    if (O) {
        fit_flight_free(&O->before);
        fit_flight_free(&O->after);
        fit_flight_free(&O->truth);
    }
    free(O);
    free(P);
    free(win);
    return cli_end(&st);
}
