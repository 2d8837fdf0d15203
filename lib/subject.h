/*
 * subject.h - the subject of a stage run (prefix subj_): the root key
 * `subject` of the session config names a subject YAML file
 * (configs/subjects/default.yaml documents every key), read with
 * body_from_config; absent, the default subject (body_default).
 *
 * Also where a run's aerodynamic coefficients come from (issue 12): the
 * subject file's, or the calibration the `fit` stage stored in the
 * session's /fit.  Stages that fly the model (sim, similarity, dofrank,
 * freqresp, track) read a key `aero: auto | subject | fit` at section
 * level and per run, plant or case; auto = fit when the session has /fit,
 * else subject.  A run flying /fit lists SUBJ_FIT_INPUTS among its inputs,
 * so a new fit reruns it (up to date logic of cli_open), and records what
 * it flew with subj_aero_record.
 */
#ifndef BF_SUBJECT_H
#define BF_SUBJECT_H

#include "body.h"
#include "cli.h"
#include "config.h"
#include "session.h"

/* Read the root key `subject` of st->config (a path relative to the
 * config's directory), load the file, build *out from it (model.md 3 and
 * 5) and reject keys it does not know (cfg_finish); the file's canonical
 * YAML is added to the config hash (cli_hash_text), so a changed subject
 * makes the stage rerun.  Key absent: *out = body_default() and nothing
 * is hashed.  Call after cli_start, before or after cli_settings_done.
 * Returns 0, or st->err's code: 64 for a bad key or subject file, 66 for
 * a missing file; messages from the file are prefixed "subject: ". */
int subj_load(cli_stage *st, body_model *out);

/* The same for a subject file named elsewhere (synth.subject,
 * fit.truth): load `path` (already resolved), build *out, hash its
 * canonical YAML into st's config hash.  Messages are prefixed by `what`
 * (e.g. "synth.subject: "). */
int subj_load_file(cli_stage *st, const char *path, const char *what,
                   body_model *out);

/* --- aerodynamic coefficients: subject file or /fit ------------------- */

enum subj_aero { SUBJ_AERO_AUTO, SUBJ_AERO_SUBJECT, SUBJ_AERO_FIT };
/* Config names in enum order, NULL-terminated: "auto", "subject", "fit". */
extern const char *const subj_aero_names[];

/* The six coefficients, in /fit's order (model.md 5): C_D, C_L, C_M,
 * C_pitch, C_yaw, C_roll. */
enum { SUBJ_N_COEF = 6 };

/* The datasets a run flying /fit reads (for cli_open's input list). */
#define SUBJ_FIT_INPUTS "/fit/coefficients", "/fit/coefficient_names"

/* Inside a stage's open transaction (cli_begin): 1 if the session holds a
 * calibration (every SUBJ_FIT_INPUTS dataset), else 0. */
int subj_fit_present(const cli_stage *st);
/* Declare SUBJ_FIT_INPUTS as inputs of st (a stage that flies /fit). */
void subj_fit_need(cli_stage *st);

/* Read key `aero` of s (auto | subject | fit, default def, an enum
 * subj_aero) into *out.  Returns 0 or a located BF_EX_USAGE. */
int subj_aero_setting(cfg_sec *s, int def, int *out, bf_err *e);

/* The source a setting resolves to (SUBJ_AERO_SUBJECT or SUBJ_AERO_FIT):
 * auto = fit when has_fit.  `fit` without /fit is BF_EX_NOINPUT located at
 * key `aero` of s ("run the fit stage first").  Returns 0 or the code. */
int subj_aero_resolve(cfg_sec *s, int setting, int has_fit, int *out,
                      bf_err *e);

/* What /fit holds, as the downstream stages fly it. */
typedef struct subj_fit {
    double coef[SUBJ_N_COEF];  /* C_D, C_L, C_M, C_pitch, C_yaw, C_roll */
    double moment_bias[3];     /* N m, B axes; 0 unless the fit had it */
} subj_fit;

/* Read /fit/coefficients and /fit/coefficient_names of s (the six
 * coefficients must be there; moment_bias_x/y/z are taken when present,
 * air_speed is ignored).  Errors name the file and dataset: missing 66,
 * bad shape, unknown name or a value out of the subject file's range
 * 65. */
int subj_fit_read(ss_file *s, subj_fit *f, bf_err *e);

/* Fly the calibration: b's six coefficients and moment bias := f's. */
void subj_fit_apply(const subj_fit *f, body_model *b);

/* Record on the group `group` (written by the caller's transaction) what
 * a run flew: attribute `aero` (source: "subject" or "fit") and datasets
 * GROUP/aero_coefficients (the six, in /fit's order, units 1)
 * and GROUP/aero_moment_bias (3, N m).  Returns 0 or the write error. */
int subj_aero_record(ss_file *s, const char *group, int source,
                     const body_model *b, bf_err *e);

#endif
