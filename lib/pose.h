/*
 * pose.h - the pose core (prefix pose_): patterns, DOF masks, programs
 * built in C and their evaluation, design.md "Pose programs", paper
 * Eq. 3:
 *
 *     pose(t) = neutral + sum_i signal_i(t) * pattern_i
 *
 * This is the model layer of pose programs.  It depends only on skel,
 * signals and bf: no YAML, no HDF5.  Layered over it (the way Lua's
 * auxiliary library sits over its core):
 *   posecfg.h  YAML -> specs -> bound programs (the one grammar of
 *              patterns, signals, references and synergies; the forms are
 *              documented in configs/README.md);
 *   inputs.h   the one validated reader of the session's /pca and /euler
 *              groups into a pose_env, and the datasets a program needs.
 *
 * Units: radians inside (pattern values rad per rad of signal, neutral
 * pose rad), times s, frequencies Hz.
 *
 * Two phases.  A program is built unbound (posecfg's parse, or
 * pose_program_deferred) and bound once against a pose_env
 * (pose_program_bind), or built bound in C (pose_program_new +
 * pose_program_add).  A bound program is immutable: pose_eval is pure and
 * thread-safe.
 */
#ifndef BF_POSE_H
#define BF_POSE_H

#include <stddef.h>

#include "bf.h"
#include "signals.h"
#include "skel.h"

/* --- what a program may refer to in a session ------------------------- */

/* Arrays are owned by the env.  A zeroed env (pose_env_init) has nothing:
 * programs needing /pca or /euler then fail to bind with a clear message.
 * Filled from a session by inputs.h (pose_env_load), or by hand (tests,
 * stages building programs in C). */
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
    size_t n_yaw_frames;            /* samples of the yaw rate */
    double *yaw_rate;               /* /euler/yaw_rate (rad/s), NULL unless
                                       pose_env_load_yaw_rate ran */
    double *yaw_time;               /* /euler/time (s) */
} pose_env;

/* Zero env (nothing available). */
void pose_env_init(pose_env *env);
/* Free the arrays and zero env. */
void pose_env_free(pose_env *env);
/* "the session" or env->source, for messages. */
const char *pose_env_name(const pose_env *env);

/* What a program / pattern / signal needs from the session. */
enum pose_needs {
    POSE_NEEDS_PCA = 1,        /* /pca/pc, /pca/neutral_pose */
    POSE_NEEDS_CONTROL = 2,    /* /pca/control_signals, /pca/time */
    POSE_NEEDS_ANGLES = 4,     /* /euler/angles, /euler/time */
    POSE_WANTS_PCA = 8,        /* neutral `auto`: /pca if present */
    POSE_NEEDS_YAW_RATE = 16   /* /euler/yaw_rate, /euler/time */
};

/* --- DOF selection (the one grammar is skel's: sk_dof_select, sk_top_m) */

/* Index of one exact DOF label (sk_dof_select's aliases allowed, no
 * globs, no bare joint names), or -1. */
int pose_dof_index(const char *label);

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

/* --- signals ---------------------------------------------------------- */

/* A bound signal is a sig_signal (signals.h). */
typedef struct sig_signal pose_signal;
double pose_signal_eval(const pose_signal *sg, double t);
void pose_signal_free(pose_signal *sg);

/* Recorded control signal `component` (1-based) of env's /pca, starting
 * `start` s into the recording, zero-phase low-passed at `lowpass` Hz
 * (0 = unfiltered) with a Butterworth of `order` (2 or 4) per pass; for
 * stages that build programs in C (similarity, dofrank).  Errors name
 * "(program): recorded". */
int pose_signal_recorded(const pose_env *env, int component, double start,
                         double lowpass, int order, pose_signal **out,
                         bf_err *e);
/* The same with a gain, also returning the recording time at signal
 * t = 0 (*t0) and the seconds of recording left from there (*span).
 * Errors carry no location (callers add it with bf_context):
 * BF_EX_NOINPUT without /pca/control_signals, BF_EX_USAGE for a start
 * beyond the recording, BF_EX_DATAERR / BF_EX_USAGE from the filter. */
int pose_recorded_control(const pose_env *env, int component, double gain,
                          double start, double lowpass, int order,
                          pose_signal **out, double *t0, double *span,
                          bf_err *e);
/* env's yaw rate /euler/yaw_rate (a yaw-rate reference, track.h) times
 * gain, as pose_recorded_control; BF_EX_NOINPUT without it. */
int pose_recorded_yaw_rate(const pose_env *env, double gain, double start,
                           double lowpass, int order, pose_signal **out,
                           double *t0, double *span, bf_err *e);
/* env's joint angles /euler/angles as a 45-channel curve (*out, owned by
 * the caller), low-passed like pose_recorded_control; *t0, *span as
 * there.  BF_EX_NOINPUT without /euler/angles (fewer than 2 frames). */
int pose_recorded_angles(const pose_env *env, double start, double lowpass,
                         int order, sig_curve **out, double *t0,
                         double *span, bf_err *e);

/* --- programs --------------------------------------------------------- */

typedef struct pose_program pose_program;

/* Build a bound program in C: neutral + terms added one by one.
 * pose_program_add takes ownership of sg. */
pose_program *pose_program_new(const double neutral[SK_NDOF]);
void pose_program_add(pose_program *pp, const pose_pattern *p,
                      pose_signal *sg);

/* An unbound program whose binding is deferred to a spec (posecfg.h):
 * ops->bind(spec, env, pp, e) fills pp through pose_program_set_neutral,
 * pose_program_set_base, pose_program_note_recording and
 * pose_program_add; ops->needs and ops->files answer pose_program_needs
 * and pose_program_files; ops->free(spec) runs in pose_program_free.
 * The program owns spec. */
typedef struct pose_program_ops {
    int (*bind)(void *spec, const pose_env *env, pose_program *pp,
                bf_err *e);
    unsigned (*needs)(const void *spec);
    size_t (*files)(const void *spec, const char *const **files);
    void (*free)(void *spec);
} pose_program_ops;
pose_program *pose_program_deferred(const pose_program_ops *ops, void *spec);

/* For binders: the neutral pose (rad); the base pose replaced by a curve
 * of 45 joint angles evaluated at t0 + t (takes ownership of angles);
 * a recorded source used from recording time t0 for span s (the program
 * keeps the first t0 and the shortest span); the description (not
 * copied: it must live as long as the program, e.g. in its spec). */
void pose_program_set_neutral(pose_program *pp,
                              const double neutral[SK_NDOF]);
void pose_program_set_base(pose_program *pp, sig_curve *angles, double t0);
void pose_program_note_recording(pose_program *pp, double t0, double span);
void pose_program_set_description(pose_program *pp, const char *text);

/* Bind (once; a bound program returns 0 at once) against env; the
 * program keeps its own copies of everything it needs, so env may be
 * freed afterwards.  Errors are the binder's (BF_EX_NOINPUT when the
 * session lacks an input, naming it and the config key). */
int pose_program_bind(pose_program *pp, const pose_env *env, bf_err *e);
/* enum pose_needs mask of an unbound program (0 for one built in C). */
unsigned pose_program_needs(const pose_program *pp);
/* Files the program read ("file:PATH" provenance names); valid while pp
 * lives. */
size_t pose_program_files(const pose_program *pp, const char *const **files);

/* Recorded data a bound program replays: returns 1 and the recording time
 * at program t = 0 (*t0, s) and the seconds of recording left from there
 * (*span, the shortest over its recorded sources); 0 when it replays
 * nothing. */
int pose_program_recorded(const pose_program *pp, double *t0, double *span);
/* The program's `description` (NULL if none). */
const char *pose_program_description(const pose_program *pp);
/* Number of terms (pattern x signal pairs) after binding. */
size_t pose_program_terms(const pose_program *pp);

/* pose(t) (rad), Eq. 3.  Evaluation is pure and thread-safe; pp must be
 * bound. */
void pose_eval(const pose_program *pp, double t, double angles[SK_NDOF]);
/* dyn_pose_fn adapter: ctx = const pose_program *. */
void pose_eval_cb(void *ctx, double t, double angles[SK_NDOF]);
void pose_program_free(pose_program *pp);

#endif
