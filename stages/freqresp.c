/*
 * freqresp - frequency responses of movement-pattern plants by simulation
 * (paper Section 2.5, Eq. 9; Figs. 6, 7, 9, 10, 15), stability margins of
 * the open loop kp x G under a proportional controller (Fig. 9, Sec. 4.3),
 * and step responses (Figs. 11, 12).
 *
 *     freqresp [options] SESSION.h5
 *
 * Each plant under freqresp.plants.<name> is a pattern (any pose-program
 * pattern) driving the skydiver around the neutral pose, with one output
 * (yaw rate by default), or a linear test plant `tf: {num, den}`.  Results
 * go to /freqresp/<name> (schema/freqresp.yaml).  The session is created
 * when missing (tf plants need no recording).
 */
#include <complex.h>
#include <math.h>

#include <gsl/gsl_eigen.h>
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
#include "freq.h"
#include "margin.h"
#include "inputs.h"
#include "pool.h"
#include "pose.h"
#include "posecfg.h"
#include "session.h"
#include "skel.h"
#include "skyplant.h"
#include "subject.h"
#include "tf.h"
#include "trim.h"

enum { M_SINE, M_MULTISINE, M_BOTH };
static const char *const methods[] = {"sine", "multisine", "both", NULL};

typedef struct plant {
    const char *name;
    int is_tf;
    tf_model tf;
    pose_pattern_spec *pattern;
    pose_pattern_spec *trim_pattern; /* NULL = the plant's own pattern */
    pose_neutral_spec *neutral;
    int output;
    int momentum;          /* enum body_momentum; -1 = the subject's */
    double dt_max, kp, delay;
    int selected;
    cfg_sec *sec;
    int aero_setting, aero; /* enum subj_aero: setting, resolved */
    long unc_dirs;         /* uncertainty directions (0 = none) */
    body_model flown;      /* the body flown (coefficients recorded) */
    /* margins across the fit's uncertainty (unc_dirs > 0, aero fit):
     * 2 per direction (+sigma, -sigma) */
    size_t n_unc;
    double unc_sigma[FIT_NPARAM];          /* sqrt(eigenvalue) per direction */
    double unc_dir[FIT_NPARAM * FIT_NPARAM]; /* direction i, parameter p */
    double *unc_gm, *unc_pm, *unc_wgc, *unc_wpc; /* n_unc */
    double *unc_gain, *unc_phase;          /* n_unc x W (first amplitude) */
    /* results */
    skp_plant *sky;
    fr_plant fr;
    fr_sweep sweep;
    int have_sweep;
    mg_margins *mg;        /* one per amplitude (sine), or one (multisine) */
    size_t n_mg;
    fr_multisine ms;
    int have_ms;
    double *ms_sine_db, *ms_sine_deg; /* sine result at the tones */
    int *ms_disagree;
    size_t n_disagree;
    double *step_y;
    size_t step_n;
    long step_cost;
    double step_wall;
    mg_step_info step;
} plant;

typedef struct settings {
    double *omega;
    size_t n_w;
    const double *amps;
    size_t n_amp;
    fr_opts o;
    int method;
    long threads;
    double trim, trim_dt, trim_offset_max;
    fr_ms_opts ms;
    double ms_tol_db, ms_tol_deg;
    int step_on;
    double step_A, step_T, step_dt, step_ramp, step_band;
    plant *pl;
    size_t n_pl;
    long unc_dirs;
    double unc_k;
} settings;

static void settings_free(settings *S)
{
    for (size_t i = 0; i < S->n_pl; i++) {
        plant *p = &S->pl[i];
        pose_pattern_spec_free(p->pattern);
        pose_pattern_spec_free(p->trim_pattern);
        pose_neutral_spec_free(p->neutral);
        free(p->sky);
        fr_sweep_free(&p->sweep);
        for (size_t k = 0; k < p->n_mg; k++)
            mg_free(&p->mg[k]);
        free(p->mg);
        fr_multisine_free(&p->ms);
        free(p->ms_sine_db);
        free(p->ms_sine_deg);
        free(p->ms_disagree);
        free(p->step_y);
        free(p->unc_gm);
        free(p->unc_pm);
        free(p->unc_wgc);
        free(p->unc_wpc);
        free(p->unc_gain);
        free(p->unc_phase);
    }
    free(S->pl);
    free(S->omega);
}

/* --- settings ------------------------------------------------------------ */

static int bad(bf_err *e, cfg_sec *s, const char *key, const char *fmt,
               const char *what)
{
    return bf_fail(e, BF_EX_USAGE, "%s: %s%s%s: %s", cfg_where(s, key),
                   cfg_name(s), key ? "." : "", key ? key : "",
                   fmt ? fmt : what);
}

/* Frequencies a skydiver plant is measured at (rad/s): from a 100-minute
 * period (far below any manoeuvre) to 1.6 kHz (far above the body's
 * dynamics). */
#define FR_OMEGA_MIN 1e-3
#define FR_OMEGA_MAX 1e4

static int read_grid(cfg_sec *sec, settings *S, bf_err *e)
{
    enum cfg_kind k = cfg_kind(sec, "omega");
    char what[600];
    snprintf(what, sizeof what, "%s: %s.omega", cfg_where(sec, "omega"),
             cfg_name(sec));
    if (k == CFG_SEQ || k == CFG_SCALAR) {
        const double *w;
        size_t n;
        if (cfg_doubles(sec, "omega", NULL, 0,
                        "frequency grid (rad/s), increasing; or {min, max, "
                        "per_decade}", &w, &n, e))
            return e->code;
        if (fr_check_grid(w, n, what, e))
            return e->code;
        for (size_t i = 0; i < n; i++)
            if (w[i] < FR_OMEGA_MIN || w[i] > FR_OMEGA_MAX) {
                char msg[200];
                snprintf(msg, sizeof msg, "frequency %zu is %g rad/s; "
                         "frequencies must lie in [%g, %g] rad/s", i + 1,
                         w[i], FR_OMEGA_MIN, FR_OMEGA_MAX);
                return bad(e, sec, "omega", msg, NULL);
            }
        S->omega = bf_malloc(n * sizeof *w);
        memcpy(S->omega, w, n * sizeof *w);
        S->n_w = n;
        return 0;
    }
    if (k != CFG_ABSENT && k != CFG_MAP && k != CFG_NULL)
        return bad(e, sec, "omega", NULL, "expected a list of frequencies "
                   "(rad/s) or {min, max, per_decade}");
    cfg_sec *g = cfg_sub(sec, "omega", "frequency grid (rad/s): a list, or "
                         "a logarithmic grid");
    double lo, hi, pd;
    if (cfg_double(g, "min", 0.01, FR_OMEGA_MIN, FR_OMEGA_MAX,
                   "lowest frequency (rad/s)", &lo, e) ||
        cfg_double(g, "max", 100, FR_OMEGA_MIN, FR_OMEGA_MAX,
                   "highest frequency (rad/s)", &hi, e) ||
        cfg_double_gt(g, "per_decade", 10, 0, 1000, "points per decade",
                      &pd, e))
        return e->code;
    if (hi < lo)
        return bad(e, g, "max", NULL, "must not be below min");
    if (fr_log_grid(lo, hi, pd, &S->omega, &S->n_w, e))
        return bf_context(e, "%s: ", what);
    return 0;
}

static int valid_name(const char *s)
{
    if (!*s || strcmp(s, ".") == 0 || strcmp(s, "..") == 0)
        return 0;
    for (; *s; s++)
        if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                    "0123456789_.-+",
                    *s))
            return 0;
    return 1;
}

static int read_plant(cfg_sec *ps, const char *name, const settings *S,
                      int def_aero, plant *p, bf_err *e)
{
    p->sec = ps;
    int has_tf = cfg_kind(ps, "tf") != CFG_ABSENT;
    int has_pat = cfg_kind(ps, "pattern") != CFG_ABSENT;
    p->name = name;
    if (!valid_name(name))
        return bad(e, ps, NULL, NULL, "plant names may use letters, digits "
                   "and _ . - + only (they name HDF5 groups)");
    if (has_tf && has_pat)
        return bad(e, ps, NULL, NULL, "give either 'pattern' (a movement "
                   "pattern driving the skydiver) or 'tf' (a linear test "
                   "plant), not both");
    if (!has_tf && !has_pat)
        return bad(e, ps, NULL, NULL, "a plant needs 'pattern' (e.g. "
                   "{pc: 1}) or 'tf' (e.g. {num: [1], den: [1, 1]})");
    if (cfg_double(ps, "kp", 1.0, -1e6, 1e6,
                   "proportional gain of the open loop kp x G (negative "
                   "feedback)", &p->kp, e) ||
        cfg_double(ps, "delay", 0.0, 0, 100,
                   "pure delay in the open loop (s)", &p->delay, e))
        return e->code;
    if (!(p->kp != 0))
        return bad(e, ps, "kp", NULL, "the proportional gain must be "
                   "non-zero");
    if (has_tf) {
        p->is_tf = 1;
        cfg_sec *t = cfg_sub(ps, "tf", "linear test plant G(s) = num/den");
        const double *num, *den;
        size_t nn, nd;
        char what[600];
        if (cfg_kind(t, "num") == CFG_ABSENT)
            return bad(e, t, "num", NULL, "missing: numerator coefficients "
                       "in descending powers of s, e.g. [24]");
        if (cfg_doubles(t, "num", NULL, 0, "numerator, descending powers of "
                        "s", &num, &nn, e) ||
            cfg_doubles(t, "den", NULL, 0, "denominator, descending powers "
                        "of s", &den, &nd, e))
            return e->code;
        snprintf(what, sizeof what, "%s: %s", cfg_where(t, NULL),
                 cfg_name(t));
        if (tf_init(&p->tf, num, nn, den, nd, what, e))
            return e->code;
        if (cfg_double(ps, "dt_max", 0.0, 0, 10,
                       "coarsest integration step (s); 0 = from the poles",
                       &p->dt_max, e))
            return e->code;
        return 0;
    }
    if (pose_pattern_spec_parse(ps, "pattern", &p->pattern, e) ||
        (cfg_kind(ps, "trim_pattern") != CFG_ABSENT &&
         pose_pattern_spec_parse(ps, "trim_pattern", &p->trim_pattern, e)) ||
        pose_neutral_spec_parse(ps, "neutral", &p->neutral, e) ||
        cfg_enum(ps, "output", skp_output_names, SKP_YAW_RATE,
                 "output: yaw_rate, roll_rate, pitch_rate, fall_rate, or "
                 "the horizontal velocity as forward_velocity / "
                 "lateral_velocity (heading frame) or horizontal_speed",
                 &p->output, e) ||
        body_momentum_override(ps, &p->momentum, e) ||
        subj_aero_setting(ps, def_aero, &p->aero_setting, e) ||
        cfg_int(ps, "uncertainty", S->unc_dirs, 0, FIT_NPARAM,
                "margins across the fit's uncertainty along this many "
                "principal directions of /fit/covariance (aero fit only); "
                "0 = none", &p->unc_dirs, e) ||
        cfg_double_gt(ps, "dt_max", 0.2, 0, 10,
                      "coarsest integration step tried (s); halving "
                      "refines it per frequency", &p->dt_max, e))
        return e->code;
    return 0;
}

/* Work a plant's measurement takes, against the limits of bf.h, from the
 * settings alone (in double: a 1e-12 rad/s grid cannot wrap): the sine
 * sweep at its first step (max(steps_min, T / dt_max) per period; the
 * halving only refines it up to steps_max), the multisine run, the step
 * response and the trim. */
static int check_work(cfg_sec *sec, const settings *S, const plant *p,
                      bf_err *e)
{
    double dt_max = p->dt_max;
    if (p->is_tf && !(dt_max > 0)) {
        fr_plant fp; /* the step the tf plant's poles need */
        fr_plant_tf(&fp, &p->tf);
        dt_max = fp.dt_max;
    }
    const char *w = cfg_where(sec, NULL), *nm = cfg_name(sec);
    double threads = (double)pool_threads((int)S->threads);
    if (threads > (double)S->n_w)
        threads = (double)S->n_w;
    if (S->method != M_MULTISINE) {
        double steps = 0, per_max = 0;
        for (size_t i = 0; i < S->n_w; i++) {
            double T = 2 * BF_PI / S->omega[i];
            double N = fmax((double)S->o.steps_min, ceil(T / dt_max));
            if (N > (double)S->o.steps_max)
                return bf_fail(e, BF_EX_USAGE,
                               "%s: %s: plant %s: at %g rad/s one period "
                               "(%g s) at dt_max %g s needs %.3g steps, more "
                               "than steps_max = %ld; raise omega's lowest "
                               "frequency, dt_max or steps_max", w, nm,
                               p->name, S->omega[i], T, dt_max, N,
                               S->o.steps_max);
            double lim = fmax((double)S->o.transient_max_periods,
                              ceil(S->o.transient_max_s / T));
            double periods = lim + S->o.periods;
            per_max = fmax(per_max, periods);
            /* the chosen step at every amplitude, and the halving check */
            steps += ((double)S->n_amp + 2) * periods * N;
        }
        /* per worker: output, cos and sin tables of a period (at most
         * steps_max), and one record per period */
        double bytes = threads * (24.0 * (double)S->o.steps_max +
                                  160.0 * per_max);
        if (bf_work_limit(e, BF_EX_USAGE, steps, BF_WORK_MAX_STEPS,
                          "integration steps", "fewer frequencies or "
                          "amplitudes, fewer periods, a lower transient_max, "
                          "or a higher lowest frequency",
                          "%s: %s: plant %s: the sine sweep (%zu frequencies "
                          "from %g rad/s, %zu amplitudes)", w, nm, p->name,
                          S->n_w, S->omega[0], S->n_amp) ||
            bf_work_limit(e, BF_EX_USAGE, bytes, BF_WORK_MAX_BYTES,
                          "bytes", "lower steps_max, transient_max or "
                          "threads", "%s: %s: plant %s: %g sine workers", w,
                          nm, p->name, threads))
            return e->code;
    }
    if (S->method != M_SINE) {
        /* fr_multisine_run: tones k w0, w0 = omega_min / resolution */
        double w0 = S->omega[0] / S->ms.resolution, T0 = 2 * BF_PI / w0;
        double kmax = round(S->omega[S->n_w - 1] / w0);
        double M = fmax((double)S->ms.steps_min * kmax, ceil(T0 / dt_max));
        double periods = (double)S->ms.transient_max_periods +
                         S->ms.periods;
        double tones = (double)S->n_w;
        if (bf_work_limit(e, BF_EX_USAGE, periods * M, BF_WORK_MAX_STEPS,
                          "integration steps", "a narrower grid, or a lower "
                          "resolution or steps_min", "%s: %s.multisine: "
                          "plant %s: %g steps per base period", w, nm,
                          p->name, M) ||
            bf_work_limit(e, BF_EX_USAGE, 80 * M, BF_WORK_MAX_BYTES, "bytes",
                          "a narrower grid, or a lower resolution or "
                          "steps_min", "%s: %s.multisine: plant %s: %g steps "
                          "per base period", w, nm, p->name, M) ||
            bf_work_limit(e, BF_EX_USAGE, tones * (periods + 24) * M,
                          BF_WORK_MAX_OPS, "multiply-adds", "fewer "
                          "frequencies, or a narrower grid", "%s: %s."
                          "multisine: plant %s: %g tones over %g steps", w,
                          nm, p->name, tones, M))
            return e->code;
    }
    if (S->step_on &&
        (bf_work_limit(e, BF_EX_USAGE, S->step_T / S->step_dt,
                       BF_WORK_MAX_STEPS, "integration steps", NULL,
                       "%s: %s.step: duration %g s / dt %g s", w, nm,
                       S->step_T, S->step_dt) ||
         bf_work_limit(e, BF_EX_USAGE, 8 * (S->step_T / S->step_dt + 1),
                       BF_WORK_MAX_BYTES, "bytes", NULL,
                       "%s: %s.step: duration %g s / dt %g s", w, nm,
                       S->step_T, S->step_dt)))
        return e->code;
    if (!p->is_tf &&
        bf_work_limit(e, BF_EX_USAGE, S->trim / S->trim_dt *
                          (S->trim_offset_max > 0 ? 1 + TRIM_MAX_TRIMS : 1),
                      BF_WORK_MAX_STEPS, "integration steps", NULL,
                      "%s: %s: trim %g s / trim_dt %g s (x %d trims when "
                      "trim_offset_max > 0)", w, nm, S->trim, S->trim_dt,
                      1 + TRIM_MAX_TRIMS))
        return e->code;
    return 0;
}

static int read_settings(cli_stage *st, settings *S)
{
    bf_err *e = &st->err;
    cfg_sec *sec = cli_section(st);
    static const double def_amps[] = {0.1, 0.3};
    long v;
    if (read_grid(sec, S, e))
        return e->code;
    if (cfg_doubles(sec, "amplitudes", def_amps, 2,
                    "input amplitudes A (rad of pattern angle), measured at "
                    "every frequency", &S->amps, &S->n_amp, e))
        return e->code;
    if (S->n_amp == 0)
        return bad(e, sec, "amplitudes", NULL, "give at least one amplitude "
                   "(rad)");
    for (size_t i = 0; i < S->n_amp; i++)
        if (!isfinite(S->amps[i]) || S->amps[i] == 0 ||
            fabs(S->amps[i]) > 10) {
            char msg[200];
            snprintf(msg, sizeof msg, "amplitude %zu is %g; amplitudes must "
                     "be non-zero, within +-10 rad", i + 1, S->amps[i]);
            return bad(e, sec, "amplitudes", msg, NULL);
        }
    fr_opts_default(&S->o);
    if (cfg_int(sec, "periods", 10, 2, 10000,
                "n of Eq. 9: periods integrated after periodic steady state",
                &v, e))
        return e->code;
    S->o.periods = (int)v;
    if (cfg_enum(sec, "method", methods, M_SINE,
                 "sine (Eq. 9 per frequency), multisine (all frequencies in "
                 "one run, a quick look) or both (compared)", &S->method,
                 e) ||
        cfg_int(sec, "threads", 0, 0, POOL_THREADS_MAX,
                "worker threads; " POOL_THREADS_DOC, &S->threads, e) ||
        cfg_double_gt(sec, "steady_tol", 1e-4, 0, 0.1,
                      "periodic steady state: transient left in the window, "
                      "relative to the response", &S->o.steady_tol, e) ||
        cfg_double(sec, "transient_max", 300, 0, 36000,
                   "give up waiting for steady state after this many "
                   "seconds (and transient_max_periods periods)",
                   &S->o.transient_max_s, e))
        return e->code;
    if (cfg_int(sec, "transient_max_periods", 20, 1, 1000000,
                "see transient_max", &v, e))
        return e->code;
    S->o.transient_max_periods = (int)v;
    if (cfg_int(sec, "steps_min", 64, 8, 1L << 20,
                "fewest integration steps per period", &S->o.steps_min, e) ||
        cfg_int(sec, "steps_max", 1L << 20, 16, 1L << 22,
                "most steps per period the halving may reach",
                &S->o.steps_max, e) ||
        cfg_double_gt(sec, "halving_db", 0.05, 0, 10,
                      "step accepted when halving it changes the gain by "
                      "less (dB) ...", &S->o.halving_db, e) ||
        cfg_double_gt(sec, "halving_deg", 0.5, 0, 90,
                      "... and the phase by less (deg)", &S->o.halving_deg,
                      e) ||
        cfg_double(sec, "trim", 60, 0, 3600,
                   "seconds the neutral pose is held to settle (model.md "
                   "4)", &S->trim, e) ||
        cfg_double(sec, "trim_dt", 1.0 / 240, 1e-5, 0.1,
                   "integration step of the trim (s)", &S->trim_dt, e) ||
        cfg_double(sec, "trim_offset_max", 0.3, 0, 1.5,
                   "largest angle (rad) of a plant's own pattern added to "
                   "the neutral pose to trim a slow turn to zero yaw rate "
                   "(the operating point the plant is linearised around); "
                   "0 = around the neutral pose as it is",
                   &S->trim_offset_max, e))
        return e->code;
    if (S->o.steps_max < 2 * S->o.steps_min)
        return bad(e, sec, "steps_max", NULL, "must be at least twice "
                   "steps_min");
    cfg_sec *ms = cfg_sub(sec, "multisine", "multisine quick look");
    fr_ms_opts_default(&S->ms);
    if (cfg_double(ms, "amplitude", 0.3, -10, 10,
                   "peak of the multisine input (rad)", &S->ms.amplitude,
                   e))
        return e->code;
    if (!(S->ms.amplitude != 0) || !isfinite(S->ms.amplitude))
        return bad(e, ms, "amplitude", NULL, "must be non-zero (rad)");
    if (cfg_int(ms, "resolution", 3, 1, 1000,
                "base frequency = lowest grid frequency / resolution", &v,
                e))
        return e->code;
    S->ms.resolution = (int)v;
    if (cfg_int(ms, "periods", 1, 1, 100, "base periods measured", &v, e))
        return e->code;
    S->ms.periods = (int)v;
    if (cfg_int(ms, "steps_min", 16, 4, 4096,
                "steps per period of the highest tone", &S->ms.steps_min,
                e) ||
        cfg_double_gt(ms, "tol_db", 1.0, 0, 100,
                      "report tones where it differs from the sine method "
                      "by more (dB) ...", &S->ms_tol_db, e) ||
        cfg_double_gt(ms, "tol_deg", 10, 0, 360,
                      "... or by more (deg)", &S->ms_tol_deg, e))
        return e->code;
    cfg_sec *sp = cfg_sub(sec, "step", "step response (Figs. 11, 12)");
    if (cfg_bool(sp, "enabled", 1, "compute the step response", &S->step_on,
                 e) ||
        cfg_double(sp, "amplitude", 0.1, -10, 10,
                   "step of the pattern angle (rad)", &S->step_A, e) ||
        cfg_double_gt(sp, "duration", 20, 0, 7200, "seconds simulated",
                      &S->step_T, e) ||
        cfg_double(sp, "dt", 0.01, 1e-5, 0.1, "integration step (s)",
                   &S->step_dt, e) ||
        cfg_double(sp, "ramp", 0.1, 0, 100,
                   "the step rises with a cosine over this many seconds (a "
                   "pose cannot jump); 0 = ideal step", &S->step_ramp, e) ||
        cfg_double_gt(sp, "band", 0.02, 0, 1,
                      "settling band, fraction of the change", &S->step_band,
                      e))
        return e->code;
    if (!(S->step_A != 0))
        return bad(e, sp, "amplitude", NULL, "must be non-zero (rad)");
    if (S->step_dt > S->step_T)
        return bad(e, sp, "dt", NULL, "must not exceed duration");
    int aero;
    cfg_sec *un = cfg_sub(sec, "uncertainty", "margins across the fitted "
                          "coefficients' uncertainty (plants flying /fit)");
    if (subj_aero_setting(sec, SUBJ_AERO_AUTO, &aero, e) ||
        cfg_int(un, "directions", 0, 0, FIT_NPARAM,
                "principal directions of /fit/covariance each plant is "
                "also flown along, at +- sigma (0 = none; plants.<plant>."
                "uncertainty overrides)", &S->unc_dirs, e) ||
        cfg_double_gt(un, "sigma", 1, 0, 10,
                      "how many standard deviations along each direction",
                      &S->unc_k, e))
        return e->code;
    const char *const *sel;
    size_t n_sel;
    if (cfg_strings(sec, "select", NULL, 0,
                    "plants to measure (default: all of plants)", &sel,
                    &n_sel, e))
        return e->code;
    cfg_sec *plants = cfg_sub(sec, "plants", "plants by name: {pattern, "
                              "trim_pattern, neutral, output, kp, delay, "
                              "dt_max} or {tf: "
                              "{num, den}, kp, delay}");
    int n = cfg_map_size(plants, e);
    if (n < 0)
        return e->code;
    S->pl = bf_calloc((size_t)n + 1, sizeof *S->pl);
    S->n_pl = (size_t)n;
    const char **names = bf_calloc((size_t)n + 1, sizeof *names);
    for (int i = 0; i < n; i++) {
        cfg_sec *ps;
        if (cfg_map_name(plants, (size_t)i, "plant", NULL, &names[i], e) ||
            cfg_map_entry(plants, (size_t)i, &ps, e) ||
            read_plant(ps, names[i], S, aero, &S->pl[i], e)) {
            free(names);
            return e->code;
        }
        S->pl[i].selected = n_sel == 0;
    }
    for (size_t k = 0; k < n_sel; k++) {
        int found = 0;
        for (int i = 0; i < n; i++)
            if (strcmp(sel[k], names[i]) == 0)
                S->pl[i].selected = found = 1;
        if (!found) {
            const char *near = cfg_closest(sel[k], names, (size_t)n);
            char msg[700];
            snprintf(msg, sizeof msg, "no plant named '%s' in %s%s%s%s",
                     sel[k], cfg_name(plants), near ? "; did you mean '" : "",
                     near ? near : "", near ? "'?" : "");
            free(names);
            return bad(e, sec, "select", msg, NULL);
        }
    }
    free(names);
    for (size_t i = 0; i < S->n_pl; i++)
        if (S->pl[i].selected && check_work(sec, S, &S->pl[i], e))
            return e->code;
    return 0;
}

/* --- inputs ---------------------------------------------------------------- */

/* Declare, in the open transaction, the datasets the skydiver plants need
 * that exist (a missing one is reported when binding, with the key that
 * needs it), and the files they read. */
static void declare_inputs(cli_stage *st, const settings *S)
{
    static const char *const pca[] = {"/pca/pc", "/pca/neutral_pose"};
    int has_pca = cli_has_all(st, pca, BF_LEN(pca));
    for (size_t i = 0; i < S->n_pl; i++) {
        const plant *p = &S->pl[i];
        if (p->is_tf || !p->selected)
            continue;
        const char *names[8];
        const char *const *files;
        unsigned needs = pose_pattern_spec_needs(p->pattern) |
                         pose_neutral_spec_needs(p->neutral) |
                         (p->trim_pattern ? pose_pattern_spec_needs(p->trim_pattern) : 0);
        cli_want_each(st, names, pose_needs_datasets(needs, has_pca, names));
        for (int t = 0; t < 2; t++) {
            const pose_pattern_spec *sp = t ? p->trim_pattern : p->pattern;
            size_t nf = sp ? pose_pattern_spec_files(sp, &files) : 0;
            for (size_t j = 0; j < nf; j++)
                cli_need(st, files[j]);
        }
    }
}

/* --- computing ------------------------------------------------------------- */

typedef struct progress_ctx {
    const cli_stage *st;
    char label[200];
} progress_ctx;

static void on_progress(void *ctx, size_t done, size_t total)
{
    progress_ctx *pc = ctx;
    cli_progress(pc->st, pc->label, done, total);
}

static int build_plant(cli_stage *st, const settings *S, plant *p,
                       const body_model *body, const subj_fit *fit,
                       const pose_env *env)
{
    bf_err *e = &st->err;
    if (p->is_tf) {
        fr_plant_tf(&p->fr, &p->tf);
        if (p->dt_max > 0)
            p->fr.dt_max = p->dt_max;
        return 0;
    }
    pose_pattern pat, trim_pat;
    double neutral[SK_NDOF];
    if (pose_pattern_spec_bind(p->pattern, env, &pat, e) ||
        (p->trim_pattern &&
         pose_pattern_spec_bind(p->trim_pattern, env, &trim_pat, e)) ||
        pose_neutral_spec_bind(p->neutral, env, neutral, e))
        return e->code;
    body_model b = *body;
    if (p->momentum >= 0)
        b.momentum = p->momentum;
    if (p->aero == SUBJ_AERO_FIT)
        subj_fit_apply(fit, &b);
    p->flown = b;
    p->sky = bf_calloc(1, sizeof *p->sky);
    if (skp_init(p->sky, &b, neutral, &pat, p->trim_pattern ? &trim_pat : NULL,
                 p->output, S->trim, S->trim_dt,
                 S->trim_offset_max, p->dt_max, e))
        return bf_context(e, "plant %s: ", p->name);
    const trim_point *op = &p->sky->op;
    if (op->searched && op->converged)
        cli_info(st, "plant %s: operating point: the neutral pose turns at "
                 "%.3g rad/s after the trim; trimmed to %.2g rad/s with the "
                 "%s at %+.4f rad (%d trims)", p->name,
                 op->yaw_rate_neutral, op->yaw_rate,
                 p->trim_pattern ? "trim pattern" : "pattern", op->offset, op->trims);
    else if (op->searched)
        cli_info(st, "plant %s: operating point: no angle of the %s "
                 "within +-%g rad trims the neutral's %.3g rad/s turn; "
                 "linearised around the neutral pose%s", p->name,
                 p->trim_pattern ? "trim pattern" : "pattern",
                 S->trim_offset_max, op->yaw_rate_neutral,
                 p->trim_pattern ? "" : " (a weak pattern: trim it with the "
                 "turning one, trim_pattern: {pc: 1})");
    if (!p->sky->trim.settled)
        cli_info(st, "plant %s: warning: the neutral pose did not settle in "
                 "the %g s trim (|w| = %.3g rad/s, |dv/dt| = %.3g m/s^2); "
                 "results start from that state", p->name, S->trim,
                 p->sky->trim.residual_rate, p->sky->trim.residual_accel);
    p->fr = p->sky->fr;
    return 0;
}

static void margins_summary(const cli_stage *st, const plant *p,
                            const mg_margins *m, const char *what)
{
    char gm[120], pm[120];
    if (isinf(m->gain_margin_db))
        snprintf(gm, sizeof gm, "GM infinite (no phase crossover on the "
                 "grid)");
    else
        snprintf(gm, sizeof gm, "GM %.2f dB (x%.3g) at %.3g rad/s",
                 m->gain_margin_db, pow(10, m->gain_margin_db / 20),
                 m->w_phase_crossover);
    if (isnan(m->phase_margin))
        snprintf(pm, sizeof pm, "PM undefined (|L| > 1 on the whole grid)");
    else if (isinf(m->phase_margin))
        snprintf(pm, sizeof pm, "PM infinite (|L| < 1 on the whole grid)");
    else
        snprintf(pm, sizeof pm, "PM %.1f deg at %.3g rad/s",
                 m->phase_margin / BF_DEG, m->w_gain_crossover);
    cli_info(st, "plant %s: %s: %s, %s (kp %g%s, negative feedback; %zu "
             "gain and %zu phase crossovers)", p->name, what, gm, pm, p->kp,
             p->delay > 0 ? ", with delay" : "", m->n_gain, m->n_phase);
}

static int run_plant(cli_stage *st, const settings *S, plant *p)
{
    bf_err *e = &st->err;
    if (S->method != M_MULTISINE) {
        progress_ctx pc = {st, ""};
        snprintf(pc.label, sizeof pc.label, "plant %s: frequencies", p->name);
        if (fr_sweep_run(&p->fr, S->omega, S->n_w, S->amps, S->n_amp, &S->o,
                         (int)S->threads, on_progress, &pc, &p->sweep, e))
            return bf_context(e, "plant %s: ", p->name);
        p->have_sweep = 1;
        const fr_sweep *w = &p->sweep;
        p->n_mg = S->n_amp;
        p->mg = bf_calloc(S->n_amp, sizeof *p->mg);
        double *g = bf_malloc(S->n_w * sizeof *g);
        size_t n_unsteady = 0, n_dt = 0;
        double spread = 0, pspread = 0, h2 = 0, h3 = 0;
        for (size_t a = 0; a < S->n_amp; a++) {
            for (size_t i = 0; i < S->n_w; i++)
                g[i] = w->f[i].pt[a].gain_db;
            if (mg_margins_compute(w->omega, g,
                                   w->phase_unwrapped + a * S->n_w, S->n_w,
                                   p->kp, p->delay, &p->mg[a], e)) {
                free(g);
                return bf_context(e, "plant %s: margins: ", p->name);
            }
        }
        free(g);
        for (size_t i = 0; i < S->n_w; i++) {
            fr_linearity L;
            fr_sweep_linearity(w, i, &L);
            spread = fmax(spread, L.gain_spread_db);
            pspread = fmax(pspread, L.phase_spread);
            h2 = fmax(h2, L.harm2_max);
            h3 = fmax(h3, L.harm3_max);
            n_dt += !w->f[i].dt_ok;
            for (size_t a = 0; a < S->n_amp; a++)
                n_unsteady += !w->f[i].pt[a].steady;
        }
        cli_info(st, "plant %s: %zu frequencies x %zu amplitudes in %.1f s "
                 "wall (%.0f s simulated, %d threads)", p->name, S->n_w,
                 S->n_amp, w->wall_seconds, w->sim_seconds, w->threads);
        cli_info(st, "plant %s: linearity: gain spread across amplitudes <= "
                 "%.3f dB, phase spread <= %.2f deg, harmonics 2w <= %.3f, "
                 "3w <= %.3f", p->name, spread, pspread / BF_DEG, h2, h3);
        if (n_unsteady)
            cli_info(st, "plant %s: warning: %zu runs did not reach periodic "
                     "steady state within transient_max (steady = 0 in the "
                     "file)", p->name, n_unsteady);
        if (n_dt)
            cli_info(st, "plant %s: warning: at %zu frequencies halving the "
                     "step still changed the estimate at steps_max "
                     "(dt_ok = 0)", p->name, n_dt);
        margins_summary(st, p, &p->mg[0], "margins (first amplitude)");
    }
    if (S->method != M_SINE) {
        if (fr_multisine_run(&p->fr, S->omega, S->n_w, &S->ms, &p->ms, e))
            return bf_context(e, "plant %s: multisine: ", p->name);
        p->have_ms = 1;
        const fr_multisine *m = &p->ms;
        cli_info(st, "plant %s: multisine: %zu tones, crest factor %.2f, "
                 "%.0f s simulated in %.1f s%s", p->name, m->n, m->crest,
                 m->sim_seconds, m->wall_seconds,
                 m->steady ? "" : " (warning: no periodic steady state)");
        if (p->have_sweep) {
            p->ms_sine_db = bf_malloc(m->n * sizeof(double));
            p->ms_sine_deg = bf_malloc(m->n * sizeof(double));
            p->ms_disagree = bf_calloc(m->n, sizeof(int));
            for (size_t i = 0; i < m->n; i++) {
                double gdb = NAN, ph = NAN;
                if (fr_sweep_interp(&p->sweep, 0, m->omega[i], &gdb, &ph)) {
                    /* compare phases modulo 360 deg */
                    double dph = remainder(m->phase[i] - ph, 2 * BF_PI);
                    ph = m->phase[i] - dph;
                    if (fabs(m->gain_db[i] - gdb) > S->ms_tol_db ||
                        fabs(dph) / BF_DEG > S->ms_tol_deg) {
                        p->ms_disagree[i] = 1;
                        p->n_disagree++;
                        cli_info(st, "plant %s: multisine disagrees with the "
                                 "sine method at %.4g rad/s: %+.2f dB, %+.1f "
                                 "deg", p->name, m->omega[i],
                                 m->gain_db[i] - gdb, dph / BF_DEG);
                    }
                }
                p->ms_sine_db[i] = gdb;
                p->ms_sine_deg[i] = ph / BF_DEG;
            }
            if (!p->n_disagree)
                cli_info(st, "plant %s: multisine agrees with the sine method "
                         "within %g dB and %g deg at every tone", p->name,
                         S->ms_tol_db, S->ms_tol_deg);
        } else {
            p->n_mg = 1;
            p->mg = bf_calloc(1, sizeof *p->mg);
            if (mg_margins_compute(m->omega, m->gain_db, m->phase, m->n,
                                   p->kp, p->delay, &p->mg[0], e))
                return bf_context(e, "plant %s: margins: ", p->name);
            margins_summary(st, p, &p->mg[0], "margins (multisine)");
        }
    }
    if (S->step_on) {
        if (fr_step(&p->fr, S->step_A, S->step_ramp, S->step_T, S->step_dt,
                    &p->step_y, &p->step_n, &p->step_cost, e))
            return bf_context(e, "plant %s: step response: ", p->name);
        double *t = bf_malloc(p->step_n * sizeof *t);
        for (size_t k = 0; k < p->step_n; k++)
            t[k] = (double)k * S->step_dt;
        mg_step_metrics(t, p->step_y, p->step_n, S->step_band, 0.05,
                        &p->step);
        free(t);
        cli_info(st, "plant %s: step %g: final %.4g, rise %.3g s, overshoot "
                 "%.1f %%, undershoot %.1f %%, settling %.3g s%s", p->name,
                 S->step_A, p->step.final, p->step.rise_time,
                 100 * p->step.overshoot, 100 * p->step.undershoot,
                 p->step.settling_time,
                 p->step.settled ? "" : " (not settled within duration)");
    }
    return 0;
}

/* --- margins across the fit's uncertainty ------------------------------- */

/* /fit's values, free flags and covariance (of u: log for the six
 * coefficients, N m for the bias; schema/fit.yaml), in fit_param_names'
 * order. */
static int read_fit_covariance(ss_file *s, double th[FIT_NPARAM],
                               int fr[FIT_NPARAM],
                               double cov[FIT_NPARAM * FIT_NPARAM], bf_err *e)
{
    size_t n = 0, r, c, nf = 0;
    char **names = NULL;
    double *v = NULL, *cv = NULL;
    long long *f = NULL;
    if (ss_read_strings(s, "/fit/coefficient_names", &n, &names, e) ||
        ss_read_matrix(s, "/fit/coefficients", n, 1, &r, &c, &v, e) ||
        ss_read_matrix(s, "/fit/covariance", n, n, &r, &c, &cv, e) ||
        ss_read_ints(s, "/fit/free", &nf, &f, e))
        goto done;
    if (n != FIT_NPARAM || nf != n) {
        bf_fail(e, BF_EX_DATAERR, "%s: /fit has %zu parameters, not %d; "
                "rerun the fit stage", ss_path(s), n, FIT_NPARAM);
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        if (strcmp(names[i], fit_param_names[i]) != 0) {
            bf_fail(e, BF_EX_DATAERR, "%s: /fit/coefficient_names[%zu] is "
                    "'%s', expected '%s'; rerun the fit stage", ss_path(s),
                    i, names[i], fit_param_names[i]);
            goto done;
        }
    for (size_t i = 0; i < n; i++) {
        th[i] = v[i];
        fr[i] = f[i] != 0;
    }
    memcpy(cov, cv, n * n * sizeof *cov);
done:
    ss_free_strings(names, n);
    free(v);
    free(cv);
    free(f);
    return e->code;
}

/* Fly the plant along its first p->unc_dirs principal directions of the
 * covariance (free coefficients and bias; not the air speed) at +- k
 * sigma, one amplitude (the first), and take the margins of each. */
static int run_uncertainty(cli_stage *st, const settings *S, plant *p,
                           const double th[FIT_NPARAM],
                           const int fr[FIT_NPARAM], const double *cov)
{
    bf_err *e = &st->err;
    int idx[FIT_NPARAM], m = 0;
    for (int q = 0; q < FIT_AIR_SPEED; q++)
        if (fr[q] && isfinite(cov[q * FIT_NPARAM + q]))
            idx[m++] = q;
    if (m == 0)
        return 0;
    gsl_matrix *A = gsl_matrix_alloc((size_t)m, (size_t)m);
    gsl_matrix *V = gsl_matrix_alloc((size_t)m, (size_t)m);
    gsl_vector *ev = gsl_vector_alloc((size_t)m);
    gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc((size_t)m);
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++)
            gsl_matrix_set(A, (size_t)a, (size_t)b,
                           cov[idx[a] * FIT_NPARAM + idx[b]]);
    gsl_eigen_symmv(A, ev, V, ws);
    gsl_eigen_symmv_sort(ev, V, GSL_EIGEN_SORT_VAL_DESC);
    size_t nd = (size_t)p->unc_dirs < (size_t)m ? (size_t)p->unc_dirs
                                                : (size_t)m;
    p->n_unc = 2 * nd;
    size_t nw = S->n_w;
    p->unc_gm = bf_malloc(p->n_unc * sizeof *p->unc_gm);
    p->unc_pm = bf_malloc(p->n_unc * sizeof *p->unc_pm);
    p->unc_wgc = bf_malloc(p->n_unc * sizeof *p->unc_wgc);
    p->unc_wpc = bf_malloc(p->n_unc * sizeof *p->unc_wpc);
    p->unc_gain = bf_malloc(p->n_unc * nw * sizeof *p->unc_gain);
    p->unc_phase = bf_malloc(p->n_unc * nw * sizeof *p->unc_phase);
    memset(p->unc_dir, 0, sizeof p->unc_dir);
    int rc = 0;
    for (size_t d = 0; d < nd && !rc; d++) {
        double lam = fmax(gsl_vector_get(ev, d), 0);
        p->unc_sigma[d] = sqrt(lam);
        /* sign: the largest component positive (reproducible) */
        int big = 0;
        for (int a = 1; a < m; a++)
            if (fabs(gsl_matrix_get(V, (size_t)a, d)) >
                fabs(gsl_matrix_get(V, (size_t)big, d)))
                big = a;
        double sg = gsl_matrix_get(V, (size_t)big, d) < 0 ? -1 : 1;
        for (int a = 0; a < m; a++)
            p->unc_dir[d * FIT_NPARAM + (size_t)idx[a]] =
                sg * gsl_matrix_get(V, (size_t)a, d);
        for (int pm = 0; pm < 2 && !rc; pm++) {
            size_t j = 2 * d + (size_t)pm;
            double step = (pm ? -1 : 1) * S->unc_k * p->unc_sigma[d];
            double t2[FIT_NPARAM];
            memcpy(t2, th, sizeof t2);
            for (int a = 0; a < m; a++) {
                int q = idx[a];
                double du = step * p->unc_dir[d * FIT_NPARAM + (size_t)q];
                t2[q] = fit_param_log(q) ? fmin(th[q] * exp(du), 10)
                                         : th[q] + du;
            }
            body_model b = p->flown;
            fit_theta_apply(t2, &b);
            skp_plant *sp = bf_calloc(1, sizeof *sp);
            fr_sweep sw;
            mg_margins mg;
            memset(&sw, 0, sizeof sw);
            memset(&mg, 0, sizeof mg);
            progress_ctx pc = {st, ""};
            snprintf(pc.label, sizeof pc.label, "plant %s: uncertainty %zu/%zu",
                     p->name, j + 1, p->n_unc);
            double *g = bf_malloc(nw * sizeof *g);
            if (!skp_init(sp, &b, p->sky->neutral, &p->sky->pattern,
                          &p->sky->trim_pattern, p->output, S->trim, S->trim_dt, S->trim_offset_max,
                          p->dt_max, e) &&
                !fr_sweep_run(&sp->fr, S->omega, nw, S->amps, 1, &S->o,
                              (int)S->threads, on_progress, &pc, &sw, e)) {
                for (size_t i = 0; i < nw; i++) {
                    g[i] = sw.f[i].pt[0].gain_db;
                    p->unc_gain[j * nw + i] = g[i];
                    p->unc_phase[j * nw + i] = sw.phase_unwrapped[i] / BF_DEG;
                }
                if (!mg_margins_compute(sw.omega, g, sw.phase_unwrapped, nw,
                                        p->kp, p->delay, &mg, e)) {
                    p->unc_gm[j] = mg.gain_margin_db;
                    p->unc_pm[j] = mg.phase_margin / BF_DEG;
                    p->unc_wgc[j] = mg.w_gain_crossover;
                    p->unc_wpc[j] = mg.w_phase_crossover;
                }
            }
            rc = e->code;
            free(g);
            mg_free(&mg);
            fr_sweep_free(&sw);
            free(sp);
        }
    }
    gsl_eigen_symmv_free(ws);
    gsl_vector_free(ev);
    gsl_matrix_free(V);
    gsl_matrix_free(A);
    if (rc)
        return bf_context(e, "plant %s: uncertainty: ", p->name);
    double glo = INFINITY, ghi = -INFINITY, plo = INFINITY, phi = -INFINITY;
    for (size_t j = 0; j < p->n_unc; j++) {
        glo = fmin(glo, p->unc_gm[j]);
        ghi = fmax(ghi, p->unc_gm[j]);
        plo = fmin(plo, p->unc_pm[j]);
        phi = fmax(phi, p->unc_pm[j]);
    }
    const mg_margins *m0 = p->n_mg ? &p->mg[0] : NULL;
    cli_info(st, "plant %s: across the fit's uncertainty (+-%g sigma along "
             "%zu principal directions, amplitude %g): GM %.2f dB in "
             "[%.2f, %.2f], PM %.1f deg in [%.1f, %.1f]", p->name, S->unc_k,
             nd, S->amps[0], m0 ? m0->gain_margin_db : NAN, glo, ghi,
             m0 ? m0->phase_margin / BF_DEG : NAN, plo, phi);
    return 0;
}

/* --- writing ------------------------------------------------------------- */

typedef struct writer {
    ss_file *s;
    bf_err *e;
    char base[400];
    int rc;
} writer;

static void wv(writer *w, const char *name, size_t n, const double *x,
               const char *units)
{
    char path[600];
    if (w->rc)
        return;
    snprintf(path, sizeof path, "%s/%s", w->base, name);
    w->rc = ss_write_vector(w->s, path, n, x, units, w->e);
}

static void wm(writer *w, const char *name, size_t r, size_t c,
               const double *x, const char *units)
{
    char path[600];
    if (w->rc)
        return;
    snprintf(path, sizeof path, "%s/%s", w->base, name);
    w->rc = ss_write_matrix(w->s, path, r, c, x, units, w->e);
}

static void wi(writer *w, const char *name, size_t n, const long long *x)
{
    char path[600];
    if (w->rc)
        return;
    snprintf(path, sizeof path, "%s/%s", w->base, name);
    w->rc = ss_write_ints(w->s, path, n, x, w->e);
}

/* Attach dataset `sc` of the plant's group as dimension scale of `d`. */
static void scale(writer *w, const char *d, unsigned dim, const char *sc,
                  const char *label)
{
    char pd[600], ps[600];
    if (w->rc)
        return;
    snprintf(pd, sizeof pd, "%s/%s", w->base, d);
    snprintf(ps, sizeof ps, "%s/%s", w->base, sc);
    w->rc = ss_attach_scale(w->s, pd, dim, ps, label, w->e);
}

static void w1(writer *w, const char *name, double x, const char *units)
{
    wv(w, name, 1, &x, units);
}

/* A pattern per DOF (rad/rad) as `name`, and its negative half as
 * name_negative when it is a switched pair (Eq. 11), on the dof_names
 * scale. */
static void wpattern(writer *w, const char *name, const pose_pattern *pat)
{
    char neg[64];
    wv(w, name, SK_NDOF, pat->v, "rad/rad");
    scale(w, name, 0, "dof_names", "dof");
    if (pat->switched) {
        snprintf(neg, sizeof neg, "%s_negative", name);
        wv(w, neg, SK_NDOF, pat->neg, "rad/rad");
        scale(w, neg, 0, "dof_names", "dof");
    }
}

static void write_margins(writer *w, const char *dir, const plant *p)
{
    size_t n = p->n_mg, ng = 0, np = 0;
    double *gm = bf_malloc(n * sizeof *gm), *wpc = bf_malloc(n * sizeof *wpc),
           *pm = bf_malloc(n * sizeof *pm), *wgc = bf_malloc(n * sizeof *wgc);
    for (size_t a = 0; a < n; a++) {
        gm[a] = p->mg[a].gain_margin_db;
        wpc[a] = p->mg[a].w_phase_crossover;
        pm[a] = p->mg[a].phase_margin / BF_DEG;
        wgc[a] = p->mg[a].w_gain_crossover;
        ng += p->mg[a].n_gain;
        np += p->mg[a].n_phase;
    }
    double *gc = bf_malloc((ng + 1) * 3 * sizeof *gc);
    double *pc = bf_malloc((np + 1) * 3 * sizeof *pc);
    size_t ig = 0, ip = 0;
    for (size_t a = 0; a < n; a++) {
        for (size_t k = 0; k < p->mg[a].n_gain; k++, ig++) {
            gc[3 * ig] = (double)a;
            gc[3 * ig + 1] = p->mg[a].gain[k].omega;
            gc[3 * ig + 2] = p->mg[a].gain[k].margin / BF_DEG;
        }
        for (size_t k = 0; k < p->mg[a].n_phase; k++, ip++) {
            pc[3 * ip] = (double)a;
            pc[3 * ip + 1] = p->mg[a].phase[k].omega;
            pc[3 * ip + 2] = p->mg[a].phase[k].margin;
        }
    }
    char name[100];
#define MG(nm) (snprintf(name, sizeof name, "%s/" nm, dir), name)
    wv(w, MG("gain_margin_db"), n, gm, "dB");
    wv(w, MG("w_phase_crossover"), n, wpc, "rad/s");
    wv(w, MG("phase_margin_deg"), n, pm, "deg");
    wv(w, MG("w_gain_crossover"), n, wgc, "rad/s");
    wm(w, MG("gain_crossovers"), ng, 3, gc, "1");
    wm(w, MG("phase_crossovers"), np, 3, pc, "1");
    w1(w, MG("kp"), p->kp, "1");
    w1(w, MG("delay"), p->delay, "s");
#undef MG
    free(gm);
    free(wpc);
    free(pm);
    free(wgc);
    free(gc);
    free(pc);
}

static int write_plant(cli_stage *st, const settings *S, const plant *p)
{
    writer w = {st->session, &st->err, "", 0};
    snprintf(w.base, sizeof w.base, "/freqresp/%s", p->name);
    /* a tf plant stands in for a pattern angle -> yaw rate plant */
    const char *in_u = "rad";
    const char *out_u = p->is_tf ? "rad/s" : skp_output_units(p->output);
    char g_u[40];
    snprintf(g_u, sizeof g_u, "%s/%s", out_u, in_u);
    size_t nw = S->n_w, na = S->n_amp;
    if (p->have_sweep) {
        const fr_sweep *sw = &p->sweep;
        double *resp = bf_malloc(na * nw * 2 * sizeof *resp);
        double *gdb = bf_malloc(na * nw * sizeof *gdb);
        double *pdeg = bf_malloc(na * nw * sizeof *pdeg);
        double *h2 = bf_malloc(na * nw * sizeof *h2);
        double *h3 = bf_malloc(na * nw * sizeof *h3);
        double *mean = bf_malloc(na * nw * sizeof *mean);
        double *steady = bf_malloc(na * nw * sizeof *steady);
        double *trans = bf_malloc(na * nw * sizeof *trans);
        double *gsp = bf_malloc(nw * sizeof *gsp);
        double *psp = bf_malloc(nw * sizeof *psp);
        double *dt = bf_malloc(nw * sizeof *dt);
        double *hdb = bf_malloc(nw * sizeof *hdb);
        double *hdeg = bf_malloc(nw * sizeof *hdeg);
        double *sims = bf_malloc(nw * sizeof *sims);
        double *wall = bf_malloc(nw * sizeof *wall);
        long long *spp = bf_malloc(nw * sizeof *spp);
        long long *dtok = bf_malloc(nw * sizeof *dtok);
        long long *cost = bf_malloc(nw * sizeof *cost);
        for (size_t a = 0; a < na; a++)
            for (size_t i = 0; i < nw; i++) {
                const fr_point *pt = &sw->f[i].pt[a];
                size_t k = a * nw + i;
                resp[2 * k] = creal(pt->H);
                resp[2 * k + 1] = cimag(pt->H);
                gdb[k] = pt->gain_db;
                pdeg[k] = sw->phase_unwrapped[k] / BF_DEG;
                h2[k] = pt->harm2;
                h3[k] = pt->harm3;
                mean[k] = pt->mean;
                steady[k] = pt->steady;
                trans[k] = (double)pt->transient_periods;
            }
        for (size_t i = 0; i < nw; i++) {
            fr_linearity L;
            fr_sweep_linearity(sw, i, &L);
            gsp[i] = L.gain_spread_db;
            psp[i] = L.phase_spread / BF_DEG;
            dt[i] = sw->f[i].dt;
            hdb[i] = sw->f[i].halving_db;
            hdeg[i] = sw->f[i].halving_deg;
            sims[i] = sw->f[i].sim_seconds;
            wall[i] = sw->f[i].wall_seconds;
            spp[i] = sw->f[i].steps_per_period;
            dtok[i] = sw->f[i].dt_ok;
            cost[i] = sw->f[i].cost;
        }
        size_t d3[3] = {na, nw, 2};
        wv(&w, "omega", nw, S->omega, "rad/s");
        wv(&w, "amplitude", na, S->amps, in_u);
        if (!w.rc) {
            char path[600];
            snprintf(path, sizeof path, "%s/response", w.base);
            w.rc = ss_write(w.s, path, 3, d3, resp, g_u, w.e);
        }
        wm(&w, "gain_db", na, nw, gdb, "dB");
        wm(&w, "phase_deg", na, nw, pdeg, "deg");
        scale(&w, "gain_db", 0, "amplitude", "amplitude");
        scale(&w, "gain_db", 1, "omega", "omega");
        scale(&w, "phase_deg", 0, "amplitude", "amplitude");
        scale(&w, "phase_deg", 1, "omega", "omega");
        wv(&w, "linearity/gain_spread_db", nw, gsp, "dB");
        wv(&w, "linearity/phase_spread_deg", nw, psp, "deg");
        wm(&w, "linearity/harmonic2", na, nw, h2, "1");
        wm(&w, "linearity/harmonic3", na, nw, h3, "1");
        wm(&w, "linearity/mean_output", na, nw, mean, out_u);
        wm(&w, "steady", na, nw, steady, "1");
        wm(&w, "transient_periods", na, nw, trans, "1");
        wv(&w, "steps/dt", nw, dt, "s");
        wi(&w, "steps/steps_per_period", nw, spp);
        wv(&w, "steps/halving_db", nw, hdb, "dB");
        wv(&w, "steps/halving_deg", nw, hdeg, "deg");
        wi(&w, "steps/dt_ok", nw, dtok);
        wv(&w, "cost/sim_seconds", nw, sims, "s");
        wv(&w, "cost/wall_seconds", nw, wall, "s");
        wi(&w, "cost/rhs_evals", nw, cost);
        w1(&w, "cost/total_wall_seconds", sw->wall_seconds, "s");
        w1(&w, "cost/total_sim_seconds", sw->sim_seconds, "s");
        w1(&w, "cost/threads", sw->threads, "1");
        free(resp);
        free(gdb);
        free(pdeg);
        free(h2);
        free(h3);
        free(mean);
        free(steady);
        free(trans);
        free(gsp);
        free(psp);
        free(dt);
        free(hdb);
        free(hdeg);
        free(sims);
        free(wall);
        free(spp);
        free(dtok);
        free(cost);
        write_margins(&w, "margins", p);
    }
    if (p->have_ms) {
        const fr_multisine *m = &p->ms;
        double *resp = bf_malloc(m->n * 2 * sizeof *resp);
        double *pdeg = bf_malloc(m->n * sizeof *pdeg);
        double *phi = bf_malloc(m->n * sizeof *phi);
        long long *hk = bf_malloc(m->n * sizeof *hk);
        long long *dis = bf_malloc(m->n * sizeof *dis);
        for (size_t i = 0; i < m->n; i++) {
            resp[2 * i] = creal(m->H[i]);
            resp[2 * i + 1] = cimag(m->H[i]);
            pdeg[i] = m->phase[i] / BF_DEG;
            hk[i] = m->harmonic[i];
            dis[i] = p->ms_disagree ? p->ms_disagree[i] : 0;
            phi[i] = m->phi[i];
        }
        wv(&w, "multisine/omega", m->n, m->omega, "rad/s");
        wi(&w, "multisine/harmonic", m->n, hk);
        wv(&w, "multisine/input_phase", m->n, phi, "rad");
        wm(&w, "multisine/response", m->n, 2, resp, g_u);
        wv(&w, "multisine/gain_db", m->n, m->gain_db, "dB");
        wv(&w, "multisine/phase_deg", m->n, pdeg, "deg");
        w1(&w, "multisine/tone_amplitude", m->a, in_u);
        w1(&w, "multisine/crest_factor", m->crest, "1");
        w1(&w, "multisine/steady", m->steady, "1");
        w1(&w, "multisine/dt", m->dt, "s");
        w1(&w, "multisine/sim_seconds", m->sim_seconds, "s");
        w1(&w, "multisine/wall_seconds", m->wall_seconds, "s");
        if (p->have_sweep) {
            wv(&w, "multisine/sine_gain_db", m->n, p->ms_sine_db, "dB");
            wv(&w, "multisine/sine_phase_deg", m->n, p->ms_sine_deg, "deg");
            wi(&w, "multisine/disagree", m->n, dis);
        } else {
            write_margins(&w, "margins", p);
        }
        free(resp);
        free(pdeg);
        free(phi);
        free(hk);
        free(dis);
    }
    if (p->sky) { /* what was flown, for the archive and the figures */
        const skp_plant *k = p->sky;
        char path[600];
        snprintf(path, sizeof path, "%s/dof_names", w.base);
        if (!w.rc)
            w.rc = ss_write_strings(w.s, path, SK_NDOF, sk_dof_names(),
                                   w.e);
        wv(&w, "neutral_pose", SK_NDOF, k->neutral, "rad");
        scale(&w, "neutral_pose", 0, "dof_names", "dof");
        wv(&w, "operating_pose", SK_NDOF, k->pose0, "rad");
        scale(&w, "operating_pose", 0, "dof_names", "dof");
        wpattern(&w, "pattern", &k->pattern);
        if (p->trim_pattern) /* the operating point's direction */
            wpattern(&w, "trim_pattern", &k->trim_pattern);
    }
    if (p->n_unc) {
        size_t nd = p->n_unc / 2;
        double *sg = bf_malloc(p->n_unc * sizeof *sg);
        for (size_t j = 0; j < p->n_unc; j++)
            sg[j] = (j % 2 ? -1 : 1) * S->unc_k;
        wv(&w, "uncertainty/sigma", nd, p->unc_sigma, "mixed");
        wm(&w, "uncertainty/direction", nd, FIT_NPARAM, p->unc_dir, "1");
        wv(&w, "uncertainty/step", p->n_unc, sg, "1");
        wv(&w, "uncertainty/gain_margin_db", p->n_unc, p->unc_gm, "dB");
        wv(&w, "uncertainty/phase_margin_deg", p->n_unc, p->unc_pm, "deg");
        wv(&w, "uncertainty/w_gain_crossover", p->n_unc, p->unc_wgc, "rad/s");
        wv(&w, "uncertainty/w_phase_crossover", p->n_unc, p->unc_wpc,
           "rad/s");
        wm(&w, "uncertainty/gain_db", p->n_unc, nw, p->unc_gain, "dB");
        wm(&w, "uncertainty/phase_deg", p->n_unc, nw, p->unc_phase, "deg");
        free(sg);
    }
    if (p->step_y) {
        double *t = bf_malloc(p->step_n * sizeof *t);
        for (size_t k = 0; k < p->step_n; k++)
            t[k] = (double)k * S->step_dt;
        wv(&w, "step/time", p->step_n, t, "s");
        wv(&w, "step/response", p->step_n, p->step_y, out_u);
        scale(&w, "step/response", 0, "step/time", "time");
        w1(&w, "step/amplitude", S->step_A, in_u);
        w1(&w, "step/ramp", S->step_ramp, "s");
        w1(&w, "step/final_value", p->step.final, out_u);
        w1(&w, "step/rise_time", p->step.rise_time, "s");
        w1(&w, "step/overshoot", p->step.overshoot, "1");
        w1(&w, "step/undershoot", p->step.undershoot, "1");
        w1(&w, "step/settling_time", p->step.settling_time, "s");
        w1(&w, "step/peak_time", p->step.peak_time, "s");
        free(t);
    }
    if (!w.rc) {
        w.rc = ss_write_attr_string(w.s, w.base, "plant",
                                    p->is_tf ? "tf" : "skydiver", w.e);
        if (!w.rc && !p->is_tf)
            w.rc = ss_write_attr_string(w.s, w.base, "output",
                                        skp_output_names[p->output], w.e);
        if (!w.rc && p->sky)
            w.rc = ss_write_attr_string(
                w.s, w.base, "momentum",
                body_momentum_names[p->sky->body.momentum], w.e);
        if (!w.rc)
            w.rc = ss_write_attr_string(w.s, w.base, "feedback", "negative",
                                        w.e);
        if (!w.rc && p->sky)
            w.rc = ss_write_attr_double(w.s, w.base, "trim_settled",
                                        p->sky->trim.settled, w.e);
        if (!w.rc && p->sky)
            w.rc = subj_aero_record(w.s, w.base, p->aero, &p->flown, w.e);
        const trim_point *op = p->sky ? &p->sky->op : NULL;
        if (!w.rc && op)
            w.rc = ss_write_attr_double(w.s, w.base, "trim_offset",
                                        op->offset, w.e);
        if (!w.rc && op)
            w.rc = ss_write_attr_double(w.s, w.base, "trim_yaw_rate_neutral",
                                        op->yaw_rate_neutral, w.e);
        if (!w.rc && op)
            w.rc = ss_write_attr_double(w.s, w.base, "trim_yaw_rate",
                                        op->yaw_rate, w.e);
    }
    return w.rc;
}

int main(int argc, char **argv)
{
    static const cli_spec spec = {
        "freqresp", "freqresp [options] SESSION.h5",
        "frequency responses (Eq. 9), margins and step responses of "
        "pattern plants (/freqresp/<plant>)",
        1, 1, NULL};
    cli_stage st;
    settings S;
    body_model body;
    pose_env env;
    memset(&S, 0, sizeof S);
    pose_env_init(&env);

    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    if (read_settings(&st, &S) || cli_settings_done(&st) || st.done)
        goto done;
    size_t n_sky = 0, n_run = 0;
    for (size_t i = 0; i < S.n_pl; i++) {
        n_run += S.pl[i].selected;
        n_sky += S.pl[i].selected && !S.pl[i].is_tf;
    }
    if (n_run == 0) { /* nothing configured: the session is left alone */
        cli_info(&st, "no plants configured (freqresp.plants): nothing to "
                 "do, the session is left as it was; add one, e.g. plants: "
                 "{pc1: {pattern: {pc: 1}}} or {L: {tf: {num: [24], den: [1, "
                 "6, 11, 6]}}}");
        goto done;
    }
    if (n_sky && subj_load(&st, &body)) /* tf plants need no subject */
        goto done;
    if (cli_begin(&st))
        goto done;
    declare_inputs(&st, &S);
    int has_fit = subj_fit_present(&st), any_fit = 0, any_unc = 0;
    for (size_t i = 0; i < S.n_pl; i++) {
        plant *p = &S.pl[i];
        if (!p->selected || p->is_tf)
            continue;
        if (subj_aero_resolve(p->sec, p->aero_setting, has_fit, &p->aero,
                              &st.err))
            goto done;
        any_fit |= p->aero == SUBJ_AERO_FIT;
        any_unc |= p->aero == SUBJ_AERO_FIT && p->unc_dirs > 0;
    }
    if (any_fit)
        subj_fit_need(&st);
    if (any_fit && any_unc) { /* the uncertainty bands (fit.h) */
        cli_need(&st, "/fit/covariance");
        cli_need(&st, "/fit/free");
    }
    if (cli_check(&st) || st.up_to_date)
        goto done;
    subj_fit fit;
    double th[FIT_NPARAM] = {0}, cov[FIT_NPARAM * FIT_NPARAM] = {0};
    int fr[FIT_NPARAM] = {0};
    memset(&fit, 0, sizeof fit);
    if (any_fit && subj_fit_read(st.session, &fit, &st.err))
        goto done;
    if (any_unc && read_fit_covariance(st.session, th, fr, cov, &st.err))
        goto done;
    if (n_sky && pose_env_load(st.session, &env, &st.err))
        goto done;
    for (size_t i = 0; i < S.n_pl; i++) {
        plant *p = &S.pl[i];
        if (!p->selected)
            continue;
        if (build_plant(&st, &S, p, &body, &fit, &env) ||
            run_plant(&st, &S, p) ||
            (p->sky && p->aero == SUBJ_AERO_FIT && p->unc_dirs > 0 &&
             S.method != M_MULTISINE &&
             run_uncertainty(&st, &S, p, th, fr, cov)) ||
            write_plant(&st, &S, p))
            goto done;
    }
    cli_commit(&st);
done:
    settings_free(&S);
    pose_env_free(&env);
    return cli_end(&st);
}
