/*
 * subject.h - the subject of a stage run (prefix subj_): the root key
 * `subject` of the session config names a subject YAML file
 * (configs/subjects/default.yaml documents every key), read with
 * body_from_config; absent, the default subject (body_default).
 */
#ifndef BF_SUBJECT_H
#define BF_SUBJECT_H

#include "body.h"
#include "cli.h"

/* Read the root key `subject` of st->config (a path relative to the
 * config's directory), load the file, build *out from it (model.md 3 and
 * 5) and reject keys it does not know (cfg_finish); the file's canonical
 * YAML is added to the config hash (cli_hash_text), so a changed subject
 * makes the stage rerun.  Key absent: *out = body_default() and nothing
 * is hashed.  Call after cli_start, before or after cli_settings_done.
 * Returns 0, or st->err's code: 64 for a bad key or subject file, 66 for
 * a missing file; messages from the file are prefixed "subject: ". */
int subj_load(cli_stage *st, body_model *out);

#endif
