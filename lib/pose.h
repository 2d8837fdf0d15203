/*
 * pose.h - pose programs, the simulator's input language (prefix pose_),
 * design.md "Pose programs", paper Eq. 3:
 *
 *     pose(t) = neutral + sum_i signal_i(t) * pattern_i
 *
 * Patterns: a principal component, a named vector from a file or inline,
 * linear combinations, sign-switched pairs (Eq. 11, 17, 18), DOF masks
 * (names, globs, top m by |value|, Eq. 8), edits (set / add / scale a
 * DOF), mirror images, renormalisation.  Signals: recorded control signal
 * i of /pca, sine, step, ramp, square, constant, chirp, sums (signals.h).
 * Neutral: /pca neutral pose or the default box pose, with edits.  A
 * program may instead replay the session's own joint angles (/euler), with
 * patterns added on top.  The YAML forms are documented in
 * configs/README.md.
 *
 * Units: radians inside.  In the YAML, pattern values and pattern edits
 * are degrees per radian of signal (the paper's tables: "1 rad * PC" in
 * degrees), neutral-pose edits are degrees, signal amplitudes rad,
 * frequencies Hz, phases rad, times s.
 *
 * Two phases.  Parsing (pose_*_parse) reads the config only: every
 * accessor is called, DOF names, ranges and files are checked, but the
 * session is not needed, so --print-config and unknown-key checks work
 * before the session is opened.  Binding (pose_*_bind) resolves what the
 * session provides (principal components, control signals, joint angles)
 * from a pose_env; errors then still name the config key and
 * file:line:col.  pose_parse_pattern / pose_parse_signal /
 * pose_parse_neutral do both at once.
 */
#ifndef BF_POSE_H
#define BF_POSE_H

#include <stddef.h>

#include "bf.h"
#include "config.h"
#include "session.h"
#include "signals.h"
#include "skel.h"

/* --- what a program may refer to in a session ------------------------- */

/* Arrays are owned by the env.  A zeroed env (pose_env_init) has nothing:
 * programs needing /pca or /euler then fail to bind with a clear message. */
typedef struct pose_env {
    const char *source;             /* session path for messages (not
                                       owned; may be NULL) */
    int has_pca;                    /* /pca/pc and /pca/neutral_pose read */
    double neutral[SK_NDOF];        /* /pca/neutral_pose (rad) */
    double pc[SK_NDOF * SK_NDOF];   /* /pca/pc, row-major: pc[k*45 + i] =
                                       DOF k of component i (0-based) */
    size_t n_frames;                /* columns of the control signals */
    double *control;                /* /pca/control_signals, 45 x n (rad),
                                       NULL when absent */
    double *time;                   /* /pca/time (s), n */
    size_t n_angle_frames;          /* columns of the joint angles */
    double *angles;                 /* /euler/angles, 45 x n (rad), NULL
                                       unless pose_env_load_angles ran */
    double *angle_time;             /* /euler/time (s) */
} pose_env;

void pose_env_init(pose_env *env);
/* Fill env from the session's /pca group (has_pca = 0 when /pca/pc is
 * absent; a /pca group with pc but a bad shape or no neutral pose is an
 * error naming the dataset).  Sets env->source to ss_path(s). */
int pose_env_load(ss_file *s, pose_env *env, bf_err *e);
/* Also read /euler/angles and /euler/time when present (programs that
 * replay the recorded joint angles). */
int pose_env_load_angles(ss_file *s, pose_env *env, bf_err *e);
void pose_env_free(pose_env *env);

/* What a parsed program / pattern / signal needs from the session. */
enum pose_needs {
    POSE_NEEDS_PCA = 1,        /* /pca/pc, /pca/neutral_pose */
    POSE_NEEDS_CONTROL = 2,    /* /pca/control_signals, /pca/time */
    POSE_NEEDS_ANGLES = 4,     /* /euler/angles, /euler/time */
    POSE_WANTS_PCA = 8         /* neutral `auto`: /pca if present */
};
/* Session datasets behind a needs mask (POSE_WANTS_PCA counts as PCA
 * only when has_pca is 1), for provenance hashing.  Returns the count
 * (<= 6) and fills names[0..] with static strings. */
size_t pose_needs_datasets(unsigned needs, int has_pca, const char *names[6]);

/* --- DOF selection (the grammar is skel's sk_dof_select) -------------- */

/* Mark in sel the DOFs that `selector`, the value of key of s (or one
 * item of its list), names (sk_dof_select: labels, globs, joint names,
 * the aliases Abdomen and Head).  Returns 0, or BF_EX_USAGE when it
 * matches nothing: the message names the file:line:col, the key and the
 * selector, with the closest DOF label or the grammar. */
int pose_select_dofs(cfg_sec *s, const char *key, const char *selector,
                     unsigned char sel[SK_NDOF], bf_err *e);

/* --- patterns --------------------------------------------------------- */

/* A bound pattern: one 45-vector (rad per rad of signal), or a
 * sign-switched pair (neg used with |signal| when signal < 0, v when
 * signal >= 0). */
typedef struct pose_pattern {
    int switched;
    double v[SK_NDOF];     /* the pattern (or `positive` when switched) */
    double neg[SK_NDOF];   /* `negative`, used when switched and a < 0 */
} pose_pattern;

/* angles += contribution of pattern p driven by signal value a:
 * a * v, or |a| * neg for a switched pattern with a < 0 (Eq. 11). */
void pose_pattern_apply(const pose_pattern *p, double a,
                        double angles[SK_NDOF]);

typedef struct pose_pattern_spec pose_pattern_spec;
/* Parse the pattern mapping under key of s (forms in configs/README.md).
 * Files named by `file:` are read now.  *out owned by the caller. */
int pose_pattern_spec_parse(cfg_sec *s, const char *key,
                            pose_pattern_spec **out, bf_err *e);
unsigned pose_pattern_spec_needs(const pose_pattern_spec *ps);
/* Resolve against env: BF_EX_NOINPUT when the pattern needs /pca and env
 * has none, BF_EX_DATAERR when a pattern to be normalised is zero. */
int pose_pattern_spec_bind(const pose_pattern_spec *ps, const pose_env *env,
                           pose_pattern *out, bf_err *e);
/* Files the pattern read ("file:PATH" provenance names); valid while ps
 * lives. */
size_t pose_pattern_spec_files(const pose_pattern_spec *ps,
                               const char *const **files);
void pose_pattern_spec_free(pose_pattern_spec *ps);
/* Parse and bind in one go. */
int pose_parse_pattern(cfg_sec *s, const char *key, const pose_env *env,
                       pose_pattern *out, bf_err *e);

/* --- neutral pose ----------------------------------------------------- */

typedef struct pose_neutral_spec pose_neutral_spec;
/* `key` absent = {from: auto}: /pca neutral if the session has it, else
 * the box pose.  A scalar (pca | box | auto) or a mapping {from, edits}. */
int pose_neutral_spec_parse(cfg_sec *s, const char *key,
                            pose_neutral_spec **out, bf_err *e);
unsigned pose_neutral_spec_needs(const pose_neutral_spec *ns);
int pose_neutral_spec_bind(const pose_neutral_spec *ns, const pose_env *env,
                           double neutral[SK_NDOF], bf_err *e);
void pose_neutral_spec_free(pose_neutral_spec *ns);
int pose_parse_neutral(cfg_sec *s, const char *key, const pose_env *env,
                       double neutral[SK_NDOF], bf_err *e);

/* --- signals ---------------------------------------------------------- */

/* A bound signal is a sig_signal (signals.h). */
typedef struct sig_signal pose_signal;
typedef struct pose_signal_spec pose_signal_spec;
int pose_signal_spec_parse(cfg_sec *s, const char *key,
                           pose_signal_spec **out, bf_err *e);
unsigned pose_signal_spec_needs(const pose_signal_spec *ss);
int pose_signal_spec_bind(const pose_signal_spec *ss, const pose_env *env,
                          pose_signal **out, bf_err *e);
void pose_signal_spec_free(pose_signal_spec *ss);
int pose_parse_signal(cfg_sec *s, const char *key, const pose_env *env,
                      pose_signal **out, bf_err *e);
double pose_signal_eval(const pose_signal *sg, double t);
void pose_signal_free(pose_signal *sg);

/* Recorded control signal `component` (1-based) of env's /pca, starting
 * `start` s into the recording, zero-phase low-passed at `lowpass` Hz
 * (0 = unfiltered) with a Butterworth of `order` (2 or 4) per pass; for
 * stages that build programs in C (similarity, dofrank). */
int pose_signal_recorded(const pose_env *env, int component, double start,
                         double lowpass, int order, pose_signal **out,
                         bf_err *e);

/* --- programs --------------------------------------------------------- */

typedef struct pose_program pose_program;

/* Parse the program under key of s: an inline mapping, or a string naming
 * a program file (resolved against the config's directory; its unknown
 * keys are rejected here, and it is listed by pose_program_files). */
int pose_program_parse(cfg_sec *s, const char *key, pose_program **out,
                       bf_err *e);
/* Parse a program mapping s itself (e.g. the root of a program file). */
int pose_program_parse_section(cfg_sec *s, pose_program **out, bf_err *e);
unsigned pose_program_needs(const pose_program *pp);
size_t pose_program_files(const pose_program *pp, const char *const **files);
/* Bind (once) against env; the program keeps its own copies of
 * everything it needs, so env may be freed afterwards. */
int pose_program_bind(pose_program *pp, const pose_env *env, bf_err *e);

/* An unbound program replaying the session's joint angles (the YAML form
 * `recorded: {lowpass, order, start}`); bind errors are located at key
 * of s (e.g. a run's `recorded: true` flag). */
pose_program *pose_program_replay(cfg_sec *s, const char *key,
                                  double lowpass, int order, double start);

/* Build a program in C: neutral + terms added one by one.
 * pose_program_add takes ownership of sg. */
pose_program *pose_program_new(const double neutral[SK_NDOF]);
void pose_program_add(pose_program *pp, const pose_pattern *p,
                      pose_signal *sg);

/* Recorded data a bound program replays: returns 1 and the recording time
 * at program t = 0 (*t0, s) and the seconds of recording left from there
 * (*span, the shortest over its recorded sources); 0 when it replays
 * nothing. */
int pose_program_recorded(const pose_program *pp, double *t0, double *span);
/* The program's `description` (NULL if none). */
const char *pose_program_description(const pose_program *pp);
/* Number of terms (pattern x signal pairs) after binding. */
size_t pose_program_terms(const pose_program *pp);

/* pose(t) (rad).  Evaluation is pure and thread-safe; pp must be bound. */
void pose_eval(const pose_program *pp, double t, double angles[SK_NDOF]);
/* dyn_pose_fn adapter: ctx = const pose_program *. */
void pose_eval_cb(void *ctx, double t, double angles[SK_NDOF]);
void pose_program_free(pose_program *pp);

#endif
