/*
 * euler - joint angles and body attitude from the Xsens segment
 * orientations of a session (/xsens -> /euler; model.md 1-2).
 *
 *   euler [options] SESSION.h5
 *
 * Reads /xsens/orientation (N x 23 x 4), /xsens/time (or frame_index and
 * frame_rate), the calibration frames and the attributes mvnx_version and
 * configuration; writes the 45 joint angles (45 x N, rad, unwrapped), the
 * body attitude q_IB, body angular velocity, yaw rate and heading.  The
 * datasets are described in schema/euler.yaml.  When the recording holds
 * MVN's own jointAngle, it is recomputed from the quaternions (xsens.md
 * 6.3) as an importer check and the largest deviation is reported.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "cli.h"
#include "config.h"
#include "joints.h"
#include "session.h"
#include "skel.h"

/* Largest accepted | |q| - 1 | of a stored quaternion (the importer
 * already checks 1e-3 by default; this only guards against garbage). */
#define EULER_NORM_TOL 1e-2
/* MVN jointAngle reproduction worse than this (deg) draws a warning. */
#define EULER_MVN_WARN_DEG 0.05

static const cli_spec spec = {
    .stage = "euler",
    .usage = "euler [options] SESSION.h5",
    .summary = "45 joint angles, body attitude, angular velocity, yaw rate "
               "and heading from /xsens",
    .n_positional = 1,
    .creates_session = 0};

enum time_mode { TIME_INDEX, TIME_RECORDED };

typedef struct settings {
    int allow_partial;
    double heading_vertical; /* rad */
    int time_mode;
} settings;

/* What the probe learns about /xsens before the transaction starts. */
typedef struct recording {
    int version;
    char *configuration;            /* NULL when the attribute is absent */
    unsigned char avail[SK_NSEG];   /* measured project segments */
    unsigned char dof_valid[SK_NDOF];
    int n_valid;
    int has_joint_angle;            /* /xsens/joint_angle + joint_names */
} recording;

static int read_settings(cli_stage *st, settings *set)
{
    static const char *const modes[] = {"index", "recorded", NULL};
    cfg_sec *sec = cli_section(st);
    double vdeg;
    if (cfg_bool(sec, "allow_partial", 0,
                 "accept a recording without all 16 segments (e.g. "
                 "configuration UpperBody): its missing joints are written "
                 "as 0 and flagged 0 in /euler/dof_valid",
                 &set->allow_partial, &st->err) ||
        cfg_double(sec, "heading_vertical_deg", 10, 0, 45,
                   "heading: within this angle (deg) of the vertical the "
                   "body Z axis has no azimuth; the sagittal-plane "
                   "direction is used instead and /euler/heading_valid is 0",
                   &vdeg, &st->err) ||
        cfg_enum(sec, "time", modes, TIME_INDEX,
                 "time axis: index = /xsens/time (frame index / frame "
                 "rate, MVN's sample grid); recorded = /xsens/time_ms / "
                 "1000 (MVN's integer-ms timestamps)",
                 &set->time_mode, &st->err))
        return st->err.code;
    set->heading_vertical = vdeg * BF_DEG;
    return 0;
}

/* Comma-separated names of the joints with invalid DOFs, into buf. */
static void missing_joints(const unsigned char valid[SK_NDOF], char *buf,
                           size_t cap)
{
    size_t k = 0;
    buf[0] = 0;
    for (int j = 0; j < SK_NJOINT; j++)
        if (!valid[3 * j] && k + 2 < cap)
            k += (size_t)snprintf(buf + k, cap - k, "%s%s", k ? ", " : "",
                                  sk_joint_name(j));
}

/* MVNX version from the /xsens attribute mvnx_version (a string such as
 * "4"; a number is accepted too). */
static int read_version(ss_file *s, int *version, bf_err *e)
{
    char *str = NULL, *end;
    bf_err tmp;
    bf_err_clear(&tmp);
    if (!ss_read_attr_string(s, "/xsens", "mvnx_version", &str, &tmp)) {
        long v = strtol(str, &end, 10);
        int ok = end != str && *end == 0;
        free(str);
        if (!ok)
            return bf_fail(e, BF_EX_DATAERR,
                           "/xsens attribute mvnx_version is not a number");
        *version = (int)v;
        return 0;
    }
    double d;
    if (ss_read_attr_double(s, "/xsens", "mvnx_version", &d, e))
        return e->code;
    *version = (int)d;
    return 0;
}

/* In the open transaction (cli_begin): learn version and configuration,
 * refuse a partial recording unless allowed, and declare the inputs. */
static int probe(cli_stage *st, const settings *set, recording *rec)
{
    bf_err *e = &st->err;
    ss_file *s = st->session;
    int rc = 0;
    if (!ss_exists(s, "/xsens/orientation")) {
        rc = bf_fail(e, BF_EX_NOINPUT,
                     "%s: no dataset /xsens/orientation: run xsens2h5 on "
                     "the recording first",
                     st->session_path);
        goto done;
    }
    if ((rc = read_version(s, &rec->version, e))) {
        bf_context(e, "%s: ", st->session_path);
        goto done;
    }
    bf_err tmp;
    bf_err_clear(&tmp);
    if (ss_read_attr_string(s, "/xsens", "configuration", &rec->configuration,
                            &tmp) &&
        tmp.code != BF_EX_NOINPUT) {
        rc = bf_fail(e, tmp.code, "%s", tmp.msg);
        goto done;
    }
    if (jt_config_segments(rec->configuration, rec->avail)) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: /xsens attribute configuration '%s' is not a known "
                     "MVN body configuration (FullBody, UpperBody, "
                     "LowerBody, optionally ...NoHands)",
                     st->session_path, rec->configuration);
        goto done;
    }
    rec->n_valid = jt_dof_valid(rec->avail, rec->dof_valid);
    if (rec->n_valid < SK_NDOF && !set->allow_partial) {
        char miss[512];
        missing_joints(rec->dof_valid, miss, sizeof miss);
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: the recording's configuration is '%s': it has no "
                     "data for %s (%d of %d DOFs measured), so it cannot give "
                     "a 45-DOF analysis. Use a full-body recording, or set "
                     "euler.allow_partial: true (--set "
                     "euler.allow_partial=true) to analyse the measured "
                     "joints only (missing DOFs are written as 0 with "
                     "/euler/dof_valid = 0)",
                     st->session_path, rec->configuration, miss, rec->n_valid,
                     SK_NDOF);
        goto done;
    }
    cli_need(st, "/xsens/orientation");
    cli_need(st, set->time_mode == TIME_INDEX ? "/xsens/time"
                                              : "/xsens/time_ms");
    if (rec->version == 3) {
        if (!ss_exists(s, "/xsens/calibration/npose/orientation")) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: MVNX version 3 recording without "
                         "/xsens/calibration/npose/orientation: the arm "
                         "segments cannot be converted to native axes "
                         "(model.md 2); re-import the MVNX file with its "
                         "calibration frames",
                         st->session_path);
            goto done;
        }
        cli_need(st, "/xsens/calibration/npose/orientation");
    } else {
        static const char *const tpose[] = {
            "/xsens/calibration/tpose/orientation",
            "/xsens/calibration/tpose-isb/orientation"};
        cli_want(st, tpose, BF_LEN(tpose));
    }
    static const char *const joint_angle[] = {"/xsens/joint_angle",
                                              "/xsens/joint_names"};
    rec->has_joint_angle = cli_want(st, joint_angle, BF_LEN(joint_angle));
    /* the attributes steer the computation: make them part of the hash */
    char text[256];
    snprintf(text, sizeof text, "xsens mvnx_version=%d configuration=%s",
             rec->version, rec->configuration ? rec->configuration : "");
    cli_hash_text(st, text);
done:
    return rc;
}

/* Read a 23 x 4 calibration orientation (malloc'd) from the session. */
static int read_calib(ss_file *s, const char *type, double **out, bf_err *e)
{
    char path[128];
    size_t r, c;
    snprintf(path, sizeof path, "/xsens/calibration/%s/orientation", type);
    return ss_read_matrix_finite(s, path, SK_NXSENS, 4, &r, &c, out, e);
}

/* The frame times (n, s): /xsens/time, or /xsens/time_ms / 1000. */
static int read_time(cli_stage *st, const settings *set, size_t n,
                     double **t)
{
    size_t r, c;
    if (set->time_mode == TIME_INDEX)
        return ss_read_matrix_finite(st->session, "/xsens/time", n, 1, &r,
                                     &c, t, &st->err);
    if (ss_read_matrix_finite(st->session, "/xsens/time_ms", n, 1, &r, &c, t,
                              &st->err))
        return st->err.code;
    for (size_t i = 0; i < n; i++)
        (*t)[i] /= 1000;
    return 0;
}

/* Importer check (xsens.md 6.3): largest |MVN jointAngle recomputed -
 * stored| in degrees over all frames and joints; -1 when not possible. */
static int mvn_check(cli_stage *st, const jt_xsens *x, const double *q,
                     size_t n, double *worst)
{
    ss_file *s = st->session;
    bf_err *e = &st->err;
    double *ja = NULL, *deg = NULL;
    char **names = NULL;
    size_t nn = 0;
    int rank, rc = 0;
    size_t dims[3];
    *worst = -1;
    if ((rc = ss_read_strings(s, "/xsens/joint_names", &nn, &names, e)) ||
        (rc = ss_read_finite(s, "/xsens/joint_angle", &rank, dims, &ja, e)))
        goto done;
    if (rank != 3 || dims[0] != n || dims[1] != nn || dims[2] != 3) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: /xsens/joint_angle is %zu x %zu x %zu, expected "
                     "%zu x %zu x 3 (frames x joint_names x 3)",
                     st->session_path, dims[0], dims[1], dims[2], n, nn);
        goto done;
    }
    jt_mvn_tree tr;
    if ((rc = jt_mvn_tree_from_labels(&tr, nn, (const char *const *)names, e))) {
        bf_context(e, "%s: /xsens/joint_names: ", st->session_path);
        goto done;
    }
    deg = bf_malloc(3 * nn * sizeof *deg);
    double w = 0;
    for (size_t f = 0; f < n; f++) {
        jt_mvn_joint_angles(x, &tr, q + 4 * SK_NXSENS * f, JT_ZXY, deg);
        for (size_t k = 0; k < 3 * nn; k++) {
            double d = fabs(remainder(deg[k] - ja[3 * nn * f + k], 360.0));
            if (d > w)
                w = d;
        }
    }
    *worst = w;
done:
    ss_free_strings(names, nn);
    free(ja);
    free(deg);
    return rc;
}

static const char *const dataset_doc[][2] = {
    {"/euler/angles", "45 joint angles (row = DOF, see dof_names; column = "
                      "frame), Rz(psi) Ry(theta) Rx(phi) of the child "
                      "segment relative to its parent from the zero pose, "
                      "unwrapped in time"},
    {"/euler/attitude", "q_IB, scalar first: pelvis frame B (X right, Y "
                        "anterior, Z cranial) -> inertial frame I (x "
                        "north, y west, z up)"},
    {"/euler/angular_velocity", "body angular velocity, components in B"},
    {"/euler/yaw_rate", "z component of the body angular velocity in I; "
                        "positive = counter-clockwise seen from above"},
    {"/euler/heading", "azimuth of the body Z axis on the horizontal "
                       "plane, atan2(Z_y, Z_x), unwrapped"},
    {"/euler/dof_valid", "1 = DOF measured, 0 = missing in this recording "
                         "(angle written as 0)"},
    {"/euler/heading_valid", "1 = heading from the body Z axis; 0 = Z "
                             "within heading_vertical_deg of vertical, "
                             "sagittal-plane direction used"},
};

static int write_outputs(cli_stage *st, const recording *rec, size_t n,
                         const double *t, const double *ang,
                         const double *att, const double *w,
                         const double *yaw, const double *head,
                         const unsigned char *hvalid, double mvn_worst)
{
    ss_file *s = st->session;
    bf_err *e = &st->err;
    long long dv[SK_NDOF];
    long long *hv = bf_malloc((n ? n : 1) * sizeof *hv);
    for (int k = 0; k < SK_NDOF; k++)
        dv[k] = rec->dof_valid[k];
    for (size_t i = 0; i < n; i++)
        hv[i] = hvalid[i];
    static const char *const series[] = {
        "/euler/attitude", "/euler/angular_velocity", "/euler/yaw_rate",
        "/euler/heading", "/euler/heading_valid"};
    int rc = 0;
    if ((rc = ss_write_strings(s, "/euler/dof_names", SK_NDOF,
                               sk_dof_names(), e)) ||
        (rc = ss_write_vector(s, "/euler/time", n, t, "s", e)) ||
        (rc = ss_write_matrix_f32(s, "/euler/angles", SK_NDOF, n, ang, "rad",
                                  e)) ||
        (rc = ss_write_ints(s, "/euler/dof_valid", SK_NDOF, dv, e)) ||
        (rc = ss_write_matrix(s, "/euler/attitude", n, 4, att, "1", e)) ||
        (rc = ss_write_matrix(s, "/euler/angular_velocity", n, 3, w, "rad/s",
                              e)) ||
        (rc = ss_write_vector(s, "/euler/yaw_rate", n, yaw, "rad/s", e)) ||
        (rc = ss_write_vector(s, "/euler/heading", n, head, "rad", e)) ||
        (rc = ss_write_ints(s, "/euler/heading_valid", n, hv, e)) ||
        (rc = ss_attach_scale(s, "/euler/angles", 0, "/euler/dof_names",
                              "dof", e)) ||
        (rc = ss_attach_scale(s, "/euler/angles", 1, "/euler/time", "time",
                              e)) ||
        (rc = ss_attach_scale(s, "/euler/dof_valid", 0, "/euler/dof_names",
                              "dof", e)))
        goto done;
    for (size_t i = 0; i < BF_LEN(series); i++)
        if ((rc = ss_attach_scale(s, series[i], 0, "/euler/time", "time", e)))
            goto done;
    for (size_t i = 0; i < BF_LEN(dataset_doc); i++)
        if ((rc = ss_write_attr_string(s, dataset_doc[i][0], "description",
                                       dataset_doc[i][1], e)))
            goto done;
    if ((rc = ss_write_attr_string(s, "/euler", "configuration",
                                   rec->configuration ? rec->configuration
                                                      : "FullBody",
                                   e)) ||
        (rc = ss_write_attr_double(s, "/euler", "n_valid_dofs", rec->n_valid,
                                   e)))
        goto done;
    if (mvn_worst >= 0)
        rc = ss_write_attr_double(s, "/euler", "mvn_joint_angle_max_error_deg",
                                  mvn_worst, e);
done:
    free(hv);
    return rc;
}

int main(int argc, char **argv)
{
    cli_stage st;
    settings set;
    recording rec;
    memset(&rec, 0, sizeof rec);
    double *q = NULL, *t = NULL, *np = NULL, *tp = NULL, *ti = NULL;
    double *ang = NULL, *att = NULL, *w = NULL, *yaw = NULL, *head = NULL;
    unsigned char *hvalid = NULL;
    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    if (read_settings(&st, &set) || cli_settings_done(&st) || st.done)
        goto done;
    if (cli_begin(&st) || probe(&st, &set, &rec) || cli_check(&st) ||
        st.up_to_date)
        goto done;

    ss_file *s = st.session;
    bf_err *e = &st.err;
    int rank;
    size_t dims[3], n;
    if (ss_read_finite(s, "/xsens/orientation", &rank, dims, &q, e))
        goto done;
    if (rank != 3 || dims[1] != SK_NXSENS || dims[2] != 4 || dims[0] < 1) {
        bf_fail(e, BF_EX_DATAERR,
                "%s: /xsens/orientation is %zu x %zu x %zu (rank %d), "
                "expected N x 23 x 4 with N >= 1",
                st.session_path, dims[0], dims[1], dims[2], rank);
        goto done;
    }
    n = dims[0];
    if (jt_check_quaternions(q, n, EULER_NORM_TOL, "/xsens/orientation", e)) {
        bf_context(e, "%s: ", st.session_path);
        goto done;
    }
    if (read_time(&st, &set, n, &t))
        goto done;
    if (rec.version == 3 && read_calib(s, "npose", &np, e))
        goto done;
    if (rec.version == 4 && ss_exists(s, "/xsens/calibration/tpose/orientation") &&
        ss_exists(s, "/xsens/calibration/tpose-isb/orientation") &&
        (read_calib(s, "tpose", &tp, e) || read_calib(s, "tpose-isb", &ti, e)))
        goto done;
    jt_xsens x;
    if (jt_xsens_init(&x, rec.version, np, tp, ti, e)) {
        bf_context(e, "%s: /xsens: ", st.session_path);
        goto done;
    }

    /* model.md 2: angles, attitude, rates, heading */
    ang = bf_malloc(SK_NDOF * n * sizeof *ang);
    att = bf_malloc(4 * n * sizeof *att);
    w = bf_malloc(3 * n * sizeof *w);
    yaw = bf_malloc(n * sizeof *yaw);
    head = bf_malloc(n * sizeof *head);
    hvalid = bf_malloc(n);
    jt_angles(&x, q, n, ang);
    for (int k = 0; k < SK_NDOF; k++)
        if (!rec.dof_valid[k])
            memset(ang + (size_t)k * n, 0, n * sizeof *ang);
    jt_attitude(&x, q, n, att);
    if (jt_body_rates(att, t, n, w, e)) {
        bf_context(e, "%s: %s: ", st.session_path,
                   set.time_mode == TIME_INDEX
                       ? "/xsens/time"
                       : "/xsens/time_ms (try --set euler.time=index)");
        goto done;
    }
    jt_yaw_rate(att, w, n, yaw);
    jt_heading(att, n, set.heading_vertical, head, hvalid);
    size_t n_fallback = 0;
    for (size_t i = 0; i < n; i++)
        n_fallback += !hvalid[i];
    if (n_fallback)
        cli_info(&st, "heading: body Z axis within %.3g deg of the vertical "
                      "in %zu of %zu frames (flagged in /euler/heading_valid)",
                 set.heading_vertical / BF_DEG, n_fallback, n);

    double mvn_worst = -1;
    if (rec.has_joint_angle && x.has_isb) {
        if (mvn_check(&st, &x, q, n, &mvn_worst))
            goto done;
        cli_verbose(&st, "MVN jointAngle recomputed from the orientations: "
                         "largest deviation %.4f deg",
                    mvn_worst);
        if (mvn_worst > EULER_MVN_WARN_DEG)
            cli_info(&st, "warning: MVN jointAngle recomputed from "
                          "/xsens/orientation deviates from the stored "
                          "values by up to %.3f deg: the orientations or "
                          "calibration frames may be inconsistent",
                     mvn_worst);
    }
    if (write_outputs(&st, &rec, n, t, ang, att, w, yaw, head, hvalid,
                      mvn_worst))
        goto done;
    cli_verbose(&st, "%zu frames, %d of %d DOFs measured", n, rec.n_valid,
                SK_NDOF);
    cli_commit(&st);
done:
    free(rec.configuration);
    free(q), free(t), free(np), free(tp), free(ti);
    free(ang), free(att), free(w), free(yaw), free(head), free(hvalid);
    return cli_end(&st);
}
