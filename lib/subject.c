/* subject.c - the subject of a stage run and the source of its
 * aerodynamic coefficients (see subject.h). */
#include "subject.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "body_config.h"
#include "config.h"

const char *const subj_aero_names[] = {"auto", "subject", "fit", NULL};
static const char *const subj_coef_names[] = {"C_D",   "C_L",   "C_M",
                                       "C_pitch", "C_yaw", "C_roll", NULL};

int subj_load_file(cli_stage *st, const char *path, const char *what,
                   body_model *out)
{
    bf_err *e = &st->err;
    cfg_doc *d = NULL;
    int rc = cfg_load(path, &d, e);
    if (!rc)
        rc = body_from_config(cfg_root(d), out, e);
    if (!rc)
        rc = cfg_finish(cfg_root(d), e);
    if (!rc) {
        char *y = cfg_emit(cfg_root(d), 0);
        cli_hash_text(st, y);
        free(y);
    }
    cfg_free(d);
    if (rc)
        bf_context(e, "%s", what);
    return rc;
}

int subj_load(cli_stage *st, body_model *out)
{
    bf_err *e = &st->err;
    const char *path = NULL;
    if (cfg_path(cfg_root(st->config), "subject", NULL,
                 "subject file (configs/subjects/); absent = the default "
                 "subject", &path, e))
        return e->code;
    if (!path) {
        body_default(out);
        return 0;
    }
    return subj_load_file(st, path, "subject: ", out);
}

/* --- aerodynamic coefficients ------------------------------------------ */

int subj_aero_setting(cfg_sec *s, int def, int *out, bf_err *e)
{
    return cfg_enum(s, "aero", subj_aero_names, def,
                    "aerodynamic coefficients flown: subject = the subject "
                    "file's; fit = the calibration in /fit (fit stage); "
                    "auto = fit when the session has /fit, else subject",
                    out, e);
}

static const char *const fit_inputs[] = {SUBJ_FIT_INPUTS};

int subj_fit_present(const cli_stage *st)
{
    return cli_has_all(st, fit_inputs, BF_LEN(fit_inputs));
}

void subj_fit_need(cli_stage *st)
{
    for (size_t i = 0; i < BF_LEN(fit_inputs); i++)
        cli_need(st, fit_inputs[i]);
}

int subj_aero_resolve(cfg_sec *s, int setting, int has_fit, int *out,
                      bf_err *e)
{
    if (setting == SUBJ_AERO_FIT && !has_fit)
        return bf_fail(e, BF_EX_NOINPUT,
                       "%s: %s.aero: fit%s asks for the calibrated "
                       "coefficients, but the session has no /fit; run the "
                       "fit stage first (or set aero: subject)",
                       cfg_where(s, "aero"), cfg_name(s),
                       cfg_kind(s, "aero") == CFG_ABSENT
                           ? " (the section's aero)" : "");
    *out = setting == SUBJ_AERO_AUTO
               ? (has_fit ? SUBJ_AERO_FIT : SUBJ_AERO_SUBJECT)
               : setting;
    return 0;
}

int subj_fit_read(ss_file *s, subj_fit *f, bf_err *e)
{
    size_t n = 0, rows, cols;
    char **names = NULL;
    double *v = NULL;
    int seen[SUBJ_N_COEF] = {0};
    memset(f, 0, sizeof *f);
    if (ss_read_strings(s, "/fit/coefficient_names", &n, &names, e) ||
        ss_read_matrix(s, "/fit/coefficients", n, 1, &rows, &cols, &v, e))
        goto done;
    for (size_t i = 0; i < n; i++) {
        int k;
        double x = v[i];
        for (k = 0; k < SUBJ_N_COEF; k++)
            if (strcmp(names[i], subj_coef_names[k]) == 0)
                break;
        if (k < SUBJ_N_COEF) {
            if (!(x >= 0 && x <= 10)) {
                bf_fail(e, BF_EX_DATAERR,
                        "%s: /fit/coefficients: %s = %g is outside the "
                        "subject file's range [0, 10]; rerun the fit stage",
                        ss_path(s), names[i], x);
                goto done;
            }
            f->coef[k] = x;
            seen[k] = 1;
        } else if (strncmp(names[i], "moment_bias_", 12) == 0 &&
                   names[i][12] >= 'x' && names[i][12] <= 'z' &&
                   names[i][13] == '\0') {
            if (!isfinite(x) || fabs(x) > 100) {
                bf_fail(e, BF_EX_DATAERR,
                        "%s: /fit/coefficients: %s = %g N m is outside "
                        "[-100, 100]; rerun the fit stage", ss_path(s),
                        names[i], x);
                goto done;
            }
            f->moment_bias[names[i][12] - 'x'] = x;
        } else if (strcmp(names[i], "air_speed") != 0) {
            bf_fail(e, BF_EX_DATAERR,
                    "%s: /fit/coefficient_names: unknown name '%s'",
                    ss_path(s), names[i]);
            goto done;
        }
    }
    for (int k = 0; k < SUBJ_N_COEF; k++)
        if (!seen[k]) {
            bf_fail(e, BF_EX_DATAERR,
                    "%s: /fit/coefficient_names lacks %s; rerun the fit "
                    "stage", ss_path(s), subj_coef_names[k]);
            goto done;
        }
done:
    ss_free_strings(names, n);
    free(v);
    return e->code;
}

void subj_fit_apply(const subj_fit *f, body_model *b)
{
    b->C_D = f->coef[0];
    b->C_L = f->coef[1];
    b->C_M = f->coef[2];
    b->C_pitch = f->coef[3];
    b->C_yaw = f->coef[4];
    b->C_roll = f->coef[5];
    memcpy(b->moment_bias, f->moment_bias, sizeof b->moment_bias);
}

int subj_aero_record(ss_file *s, const char *group, int source,
                     const body_model *b, bf_err *e)
{
    char p[600];
    double c[SUBJ_N_COEF] = {b->C_D,     b->C_L,   b->C_M,
                             b->C_pitch, b->C_yaw, b->C_roll};
    snprintf(p, sizeof p, "%s/aero_coefficients", group);
    if (ss_write_vector(s, p, SUBJ_N_COEF, c, "1", e))
        return e->code;
    snprintf(p, sizeof p, "%s/aero_moment_bias", group);
    if (ss_write_vector(s, p, 3, b->moment_bias, "N m", e))
        return e->code;
    return ss_write_attr_string(s, group, "aero", subj_aero_names[source], e);
}
