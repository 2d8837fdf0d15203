/*
 * pose.h - pose programs, the simulator's input language (prefix pose_),
 * design.md "Pose programs":
 *
 *     pose(t) = neutral + sum_i signal_i(t) * pattern_i
 *
 * Patterns: a principal component, a named vector from a file, linear
 * combinations, sign-switched pairs (Eq. 11, 17, 18), DOF masks (names,
 * globs, top m by |value|, Eq. 8), edits (set / add / scale a DOF),
 * renormalisation.  Signals: recorded control signal i of /pca, sine,
 * step, ramp, square, constant, chirp, sums.  Neutral: /pca neutral pose or
 * the default box pose, with edits.
 *
 * Everything the language can refer to in a session (the /pca results) is
 * gathered first in a pose_env, so parsing is pure and evaluation never
 * touches the file.
 */
#ifndef BF_POSE_H
#define BF_POSE_H

#include <stddef.h>

#include "bf.h"
#include "config.h"
#include "session.h"
#include "skel.h"

/* What a pose program may refer to.  Arrays are owned by the env. */
typedef struct pose_env {
    int has_pca;
    double neutral[SK_NDOF];        /* /pca/neutral_pose (rad) */
    double pc[SK_NDOF * SK_NDOF];   /* /pca/pc, row-major: pc[k*45 + i] =
                                       DOF k of component i (0-based) */
    size_t n_frames;                /* columns of the control signals */
    double *control;                /* /pca/control_signals, 45 x n */
    double *time;                   /* /pca/time (s), n */
    const char *patterns_file;      /* base dir for `file:` patterns */
} pose_env;

/* Fill env from a session's /pca group (has_pca = 0 if absent: programs
 * that need it then fail with a clear message).  Input dataset names it
 * read are appended to names (up to *n_names < max). */
int pose_env_load(ss_file *s, pose_env *env, bf_err *e);
void pose_env_free(pose_env *env);

/* A pattern: one 45-vector, or a sign-switched pair (neg used with
 * |signal| when signal < 0, pos when signal >= 0). */
typedef struct pose_pattern {
    int switched;
    double v[SK_NDOF];     /* the pattern (or `pos` when switched) */
    double neg[SK_NDOF];   /* used when switched and signal < 0 */
} pose_pattern;

/* Parse the pattern under key of s (forms in design.md; see
 * configs/README or --print-config). */
int pose_parse_pattern(cfg_sec *s, const char *key, const pose_env *env,
                       pose_pattern *out, bf_err *e);

/* angles += contribution of pattern p driven by signal value a:
 * a * v, or |a| * neg for a switched pattern with a < 0. */
void pose_pattern_apply(const pose_pattern *p, double a,
                        double angles[SK_NDOF]);

/* Parse a neutral pose (key absent = /pca neutral if present, else box). */
int pose_parse_neutral(cfg_sec *s, const char *key, const pose_env *env,
                       double neutral[SK_NDOF], bf_err *e);

/* A signal: a function of time (rad). */
typedef struct pose_signal pose_signal;
int pose_parse_signal(cfg_sec *s, const char *key, const pose_env *env,
                      pose_signal **out, bf_err *e);
double pose_signal_eval(const pose_signal *sg, double t);
void pose_signal_free(pose_signal *sg);

/* A whole program: neutral + terms.  Evaluation is pure and thread-safe. */
typedef struct pose_program pose_program;
int pose_parse_program(cfg_sec *s, const pose_env *env, pose_program **out,
                       bf_err *e);
void pose_eval(const pose_program *pp, double t, double angles[SK_NDOF]);
/* dyn_pose_fn adapter: ctx = const pose_program *. */
void pose_eval_cb(void *ctx, double t, double angles[SK_NDOF]);
void pose_program_free(pose_program *pp);

#endif
