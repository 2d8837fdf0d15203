/*
 * posecfg.h - the config side of pose programs: YAML -> specs -> bound
 * patterns, neutral poses, signals and programs of the pose core (pose.h).
 * It keeps the pose_ prefix, its functions being the `_spec_` / `_parse`
 * half of the same concept, as Lua's auxiliary library completes its core.
 * This is the one grammar of the forms documented in configs/README.md.
 *
 * Units in the YAML: pattern values and pattern edits are degrees per
 * radian of signal (the paper's tables: "1 rad * PC" in degrees),
 * neutral-pose edits are degrees, signal amplitudes rad, frequencies Hz,
 * phases rad, times s.
 *
 * Two phases.  Parsing (pose_*_parse) reads the config only: every
 * accessor is called, DOF names, ranges and files are checked, but the
 * session is not needed, so --print-config and unknown-key checks work
 * before the session is opened.  Binding (pose_*_bind) resolves what the
 * session provides (principal components, control signals, joint angles)
 * from a pose_env (inputs.h); errors then still name the config key and
 * file:line:col.  pose_parse_pattern / pose_parse_signal /
 * pose_parse_neutral do both at once.
 */
#ifndef BF_POSECFG_H
#define BF_POSECFG_H

#include <stddef.h>

#include "bf.h"
#include "config.h"
#include "pose.h"

/* The low-pass defaults (Hz) of recorded data, one per recorded source
 * (configs/README.md "Recorded signals"): the motion (control signals,
 * joint-angle replays, reconstructions, the sim and fit replays) 10 Hz;
 * a recorded yaw rate, a reference whose derivative is fed forward
 * (Eq. 16), 2 Hz. */
#define POSE_LOWPASS_MOTION 10.0
#define POSE_LOWPASS_YAW_RATE 2.0

/* --- DOF selection (the grammar is skel's sk_dof_select) -------------- */

/* Mark in sel the DOFs that `selector`, the value of key of s (or one
 * item of its list), names (sk_dof_select: labels, globs, joint names,
 * the aliases Abdomen and Head).  Returns 0, or BF_EX_USAGE when it
 * matches nothing: the message names the file:line:col, the key and the
 * selector, with the closest DOF label or the grammar. */
int pose_select_dofs(cfg_sec *s, const char *key, const char *selector,
                     unsigned char sel[SK_NDOF], bf_err *e);

/* --- patterns --------------------------------------------------------- */

typedef struct pose_pattern_spec pose_pattern_spec;
/* Parse the pattern mapping under key of s (forms in configs/README.md).
 * Files named by `file:` are read now.  *out owned by the caller. */
int pose_pattern_spec_parse(cfg_sec *s, const char *key,
                            pose_pattern_spec **out, bf_err *e);
/* enum pose_needs mask (pose.h). */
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
/* An Eq. 18 synergy under key of s, {k, negative: {base, extra},
 * positive: {base, extra}}, as a sign-switched pattern spec: negative =
 * base - k extra (used with |alpha| when alpha < 0), positive likewise;
 * binding fails (BF_EX_USAGE, naming key) when a base or extra is itself
 * a switched pair. */
int pose_synergy_spec_parse(cfg_sec *s, const char *key,
                            pose_pattern_spec **out, bf_err *e);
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
/* neutral (rad) = the chosen pose with the edits; BF_EX_NOINPUT for
 * from: pca without /pca in env. */
int pose_neutral_spec_bind(const pose_neutral_spec *ns, const pose_env *env,
                           double neutral[SK_NDOF], bf_err *e);
void pose_neutral_spec_free(pose_neutral_spec *ns);
int pose_parse_neutral(cfg_sec *s, const char *key, const pose_env *env,
                       double neutral[SK_NDOF], bf_err *e);

/* --- signals ---------------------------------------------------------- */

typedef struct pose_signal_spec pose_signal_spec;
/* Parse the signal mapping under key of s: one of sine, step, ramp,
 * square, constant, chirp, turns, recorded, sum (configs/README.md
 * "Signals"; the one grammar of signals and references).  *out owned by
 * the caller. */
int pose_signal_spec_parse(cfg_sec *s, const char *key,
                           pose_signal_spec **out, bf_err *e);
unsigned pose_signal_spec_needs(const pose_signal_spec *ss);
/* Build the signal (*out owned by the caller, pose_signal_free);
 * BF_EX_NOINPUT for a recorded signal whose source (/pca control signals,
 * /euler/yaw_rate) env lacks, the message naming the key. */
int pose_signal_spec_bind(const pose_signal_spec *ss, const pose_env *env,
                          pose_signal **out, bf_err *e);
void pose_signal_spec_free(pose_signal_spec *ss);
int pose_parse_signal(cfg_sec *s, const char *key, const pose_env *env,
                      pose_signal **out, bf_err *e);

/* --- programs --------------------------------------------------------- */

/* Parse the program under key of s: an inline mapping, or a string naming
 * a program file (resolved against the config's directory; its unknown
 * keys are rejected here, and it is listed by pose_program_files).  The
 * program is unbound (pose_program_bind, pose.h). */
int pose_program_parse(cfg_sec *s, const char *key, pose_program **out,
                       bf_err *e);
/* Parse a program mapping s itself (e.g. the root of a program file). */
int pose_program_parse_section(cfg_sec *s, pose_program **out, bf_err *e);

/* An unbound program replaying the session's joint angles (the YAML form
 * `recorded: {lowpass, order, start}`); bind errors are located at key
 * of s (e.g. a run's `recorded: true` flag). */
pose_program *pose_program_replay(cfg_sec *s, const char *key,
                                  double lowpass, int order, double start);

/* --- references ------------------------------------------------------ */

/* A yaw-rate reference Omega_ref (rad/s, track.h) under key of s: the
 * same grammar as a signal, read in rad/s, where `recorded` defaults to
 * of: yaw_rate (/euler/yaw_rate, bound by pose_signal_spec_bind from a
 * pose_env with the yaw rate, inputs.h; low-passed at POSE_LOWPASS_YAW_RATE
 * by default).  Absent or null = Eq. 12,
 * {sine: {amplitude: 3.5, frequency: 0.2}}.  *out owned by the caller. */
int pose_reference_parse(cfg_sec *s, const char *key, pose_signal_spec **out,
                         bf_err *e);

#endif
