/*
 * body_config.h - the config side of the subject model (prefix body_):
 * a subject YAML section -> body_model (body.h), and the per-run
 * momentum override.  Keys, units and ranges are documented in
 * configs/subjects/default.yaml; defaults are body_subject_default().
 */
#ifndef BF_BODY_CONFIG_H
#define BF_BODY_CONFIG_H

#include "bf.h"
#include "body.h"
#include "config.h"

/* Read a subject section (the root of a subject file) and build the
 * model.  Unknown keys and out-of-range values (negative mass, ...) are
 * config errors with file:line:col. */
int body_from_config(cfg_sec *subject, body_model *out, bf_err *e);
/* A per-run override of the subject's momentum formulation: key
 * `momentum` of s, subject (default) | full | rigid.  *out = enum
 * body_momentum, or -1 for subject (keep the subject file's).  Returns 0
 * or a located config error (BF_EX_USAGE). */
int body_momentum_override(cfg_sec *s, int *out, bf_err *e);

#endif
