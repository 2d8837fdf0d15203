/*
 * inputs.h - the one validated reader of what pose programs take from a
 * session (prefix pose_env_, and pose_needs_datasets): /pca (principal
 * components, neutral pose, control signals) and /euler (joint angles,
 * yaw rate)
 * into a pose_env (pose.h), and the datasets behind a needs mask, for
 * provenance.  This is the session side of the pose core; pose.h itself
 * knows no HDF5.
 */
#ifndef BF_INPUTS_H
#define BF_INPUTS_H

#include <stddef.h>

#include "bf.h"
#include "pose.h"
#include "session.h"

/* Fill env from the session's /pca group (has_pca = 0 when /pca/pc is
 * absent; a /pca group with pc but a bad shape, non-finite values or no
 * neutral pose is an error naming the dataset; control signals are read
 * when present, with their /pca/time).  Sets env->source to ss_path(s).
 * On error env keeps nothing it half-read. */
int pose_env_load(ss_file *s, pose_env *env, bf_err *e);
/* Also read /euler/angles and /euler/time when present (programs that
 * replay the recorded joint angles). */
int pose_env_load_angles(ss_file *s, pose_env *env, bf_err *e);

/* Also read /euler/yaw_rate and /euler/time when present (a recorded
 * yaw-rate reference): a yaw rate that is not one row of finite values,
 * or a time of another length, is an error naming the dataset. */
int pose_env_load_yaw_rate(ss_file *s, pose_env *env, bf_err *e);

/* Session datasets behind a needs mask (enum pose_needs; POSE_WANTS_PCA
 * counts as PCA only when has_pca is 1), for provenance hashing.  Returns
 * the count (<= 7) and fills names[0..] with static strings. */
size_t pose_needs_datasets(unsigned needs, int has_pca, const char *names[8]);

#endif
