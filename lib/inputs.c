/* inputs.c - the session's /pca and /euler into a pose_env (inputs.h). */
#include "inputs.h"

#include <stdlib.h>
#include <string.h>

/* Read a 45 x n matrix and its n-vector of times. */
static int read_rows_time(ss_file *s, const char *mat, const char *tname,
                          double **rows, double **time, size_t *n,
                          bf_err *e)
{
    size_t r, c, tr, tc;
    if (ss_read_matrix_finite(s, mat, SK_NDOF, 0, &r, &c, rows, e))
        return e->code;
    if (ss_read_matrix_finite(s, tname, c, 1, &tr, &tc, time, e))
        return e->code;
    *n = c;
    if (c < 1)
        return bf_fail(e, BF_EX_DATAERR, "%s: %s has no samples",
                       ss_path(s), mat);
    return 0;
}

int pose_env_load(ss_file *s, pose_env *env, bf_err *e)
{
    double *pc = NULL, *neu = NULL;
    size_t r, c;
    int rc = 0;
    env->source = ss_path(s);
    if (!ss_exists(s, "/pca/pc"))
        return 0;
    if (ss_read_matrix_finite(s, "/pca/pc", SK_NDOF, SK_NDOF, &r, &c, &pc,
                              e) ||
        ss_read_matrix_finite(s, "/pca/neutral_pose", SK_NDOF, 1, &r, &c,
                              &neu, e)) {
        rc = e->code;
        goto done;
    }
    memcpy(env->pc, pc, sizeof env->pc);
    memcpy(env->neutral, neu, sizeof env->neutral);
    env->has_pca = 1;
    if (ss_exists(s, "/pca/control_signals") &&
        read_rows_time(s, "/pca/control_signals", "/pca/time", &env->control,
                       &env->time, &env->n_frames, e)) {
        rc = e->code;
        free(env->control);
        free(env->time);
        env->control = env->time = NULL;
        env->n_frames = 0;
    }
done:
    free(pc);
    free(neu);
    return rc;
}

int pose_env_load_angles(ss_file *s, pose_env *env, bf_err *e)
{
    env->source = ss_path(s);
    if (!ss_exists(s, "/euler/angles"))
        return 0;
    if (read_rows_time(s, "/euler/angles", "/euler/time", &env->angles,
                       &env->angle_time, &env->n_angle_frames, e)) {
        free(env->angles);
        free(env->angle_time);
        env->angles = env->angle_time = NULL;
        env->n_angle_frames = 0;
        return e->code;
    }
    return 0;
}

int pose_env_load_yaw_rate(ss_file *s, pose_env *env, bf_err *e)
{
    size_t r, c, tr, tc;
    env->source = ss_path(s);
    if (!ss_exists(s, "/euler/yaw_rate"))
        return 0;
    if (ss_read_matrix_finite(s, "/euler/yaw_rate", 0, 1, &r, &c,
                              &env->yaw_rate, e) ||
        ss_read_matrix_finite(s, "/euler/time", r, 1, &tr, &tc,
                              &env->yaw_time, e)) {
        free(env->yaw_rate);
        free(env->yaw_time);
        env->yaw_rate = env->yaw_time = NULL;
        return e->code;
    }
    env->n_yaw_frames = r;
    return 0;
}

size_t pose_needs_datasets(unsigned needs, int has_pca, const char *names[8])
{
    size_t n = 0;
    if ((needs & POSE_NEEDS_PCA) || ((needs & POSE_WANTS_PCA) && has_pca)) {
        names[n++] = "/pca/pc";
        names[n++] = "/pca/neutral_pose";
    }
    if (needs & POSE_NEEDS_CONTROL) {
        names[n++] = "/pca/control_signals";
        names[n++] = "/pca/time";
    }
    if (needs & POSE_NEEDS_ANGLES) {
        names[n++] = "/euler/angles";
        names[n++] = "/euler/time";
    }
    if (needs & POSE_NEEDS_YAW_RATE) {
        names[n++] = "/euler/yaw_rate";
        if (!(needs & POSE_NEEDS_ANGLES))
            names[n++] = "/euler/time";
    }
    return n;
}
