/* joints.c - joint angles, attitude, body rates and heading from Xsens
 * segment quaternions (see joints.h; model.md 1-2, xsens.md 1.6-1.8, 6). */
#include "joints.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quat.h"

static const double q_one[4] = {1, 0, 0, 0};

int jt_is_arm_chain(int i)
{
    return (i >= 8 && i <= 10) || (i >= 12 && i <= 14);
}

/* Copy and normalise one calibration quaternion; 0 or DATAERR. */
static int calib_quat(const double *src, const char *type, int seg,
                      double out[4], bf_err *e)
{
    for (int c = 0; c < 4; c++) {
        if (!isfinite(src[c]))
            return bf_fail(e, BF_EX_DATAERR,
                           "calibration '%s': segment %s has a non-finite "
                           "quaternion",
                           type, sk_xsens_label(seg));
        out[c] = src[c];
    }
    double n = qt_normalize(out);
    if (fabs(n - 1) > 1e-3)
        return bf_fail(e, BF_EX_DATAERR,
                       "calibration '%s': segment %s quaternion has norm %g, "
                       "not 1",
                       type, sk_xsens_label(seg), n);
    return 0;
}

int jt_xsens_init(jt_xsens *x, int version, const double *npose,
                  const double *tpose, const double *tpose_isb, bf_err *e)
{
    memset(x, 0, sizeof *x);
    x->version = version;
    for (int i = 0; i < SK_NXSENS; i++) {
        memcpy(x->to_native[i], q_one, sizeof q_one);
        memcpy(x->to_isb[i], q_one, sizeof q_one);
    }
    if (version == 3) {
        /* model.md 2: v3 `npose` is the v3 identity pose, with the arm
         * chain already in ISB axes: q_native = q (x) conj(q_npose). */
        if (!npose)
            return bf_fail(e, BF_EX_DATAERR,
                           "MVNX version 3 recording has no 'npose' "
                           "calibration frame (needed to convert the arm "
                           "segments to native axes)");
        for (int i = 0; i < SK_NXSENS; i++) {
            double qn[4];
            if (calib_quat(npose + 4 * i, "npose", i, qn, e))
                return e->code;
            if (jt_is_arm_chain(i))
                qt_conj(qn, x->to_native[i]);
        }
        x->has_isb = 1;
        return 0;
    }
    if (version != 4)
        return bf_fail(e, BF_EX_DATAERR,
                       "unsupported MVNX version %d (expected 3 or 4)",
                       version);
    if (tpose && tpose_isb) {
        /* xsens.md 1.6: q_isb = q (x) conj(q_tpose) (x) q_tpose_isb. */
        for (int i = 0; i < SK_NXSENS; i++) {
            double a[4], b[4], ca[4];
            if (calib_quat(tpose + 4 * i, "tpose", i, a, e) ||
                calib_quat(tpose_isb + 4 * i, "tpose-isb", i, b, e))
                return e->code;
            qt_conj(a, ca);
            qt_mul(ca, b, x->to_isb[i]);
        }
        x->has_isb = 1;
    }
    return 0;
}

int jt_check_quaternions(const double *q, size_t n, double tol,
                         const char *what, bf_err *e)
{
    for (size_t f = 0; f < n; f++)
        for (int i = 0; i < SK_NXSENS; i++) {
            const double *p = q + 4 * (f * SK_NXSENS + i);
            int finite = isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]) &&
                         isfinite(p[3]);
            if (!finite)
                return bf_fail(e, BF_EX_DATAERR,
                               "%s: frame %zu, segment %s: non-finite "
                               "quaternion",
                               what, f, sk_xsens_label(i));
            double nrm = qt_norm(p);
            if (fabs(nrm - 1) > tol)
                return bf_fail(e, BF_EX_DATAERR,
                               "%s: frame %zu, segment %s: quaternion norm "
                               "%.6g is not 1 (tolerance %g)",
                               what, f, sk_xsens_label(i), nrm, tol);
        }
    return 0;
}

/* Native-axes orientation of MVN segment i of one frame, normalised. */
static void native_quat(const jt_xsens *x, const double *q, int i,
                        double out[4])
{
    double a[4];
    memcpy(a, q + 4 * i, sizeof a);
    qt_normalize(a);
    qt_mul(a, x->to_native[i], out);
}

void jt_segment_frames(const jt_xsens *x, const double *q,
                       double R[SK_NSEG][9])
{
    for (int s = 0; s < SK_NSEG; s++) {
        double qn[4], N[9], C[9];
        native_quat(x, q, sk_xsens_index(s), qn);
        qt_to_R(qn, N);
        sk_zero_frame(s, C);
        qt_mat_mul(N, C, R[s]); /* model.md 2: R_k = R(q_k) C_k */
    }
}

void jt_angles(const jt_xsens *x, const double *q, size_t n, double *angles)
{
    for (size_t f = 0; f < n; f++) {
        double R[SK_NSEG][9], a[SK_NDOF];
        jt_segment_frames(x, q + 4 * SK_NXSENS * f, R);
        sk_inverse(R, a);
        for (int k = 0; k < SK_NDOF; k++)
            angles[(size_t)k * n + f] = a[k];
    }
    for (int k = 0; k < SK_NDOF; k++)
        sk_unwrap(angles + (size_t)k * n, n, 1);
}

void jt_attitude(const jt_xsens *x, const double *q, size_t n, double *att)
{
    double C[9], qc[4];
    sk_zero_frame(SK_PELVIS, C);
    qt_from_R(C, qc);
    for (size_t f = 0; f < n; f++) {
        double qn[4], *o = att + 4 * f;
        native_quat(x, q + 4 * SK_NXSENS * f, sk_xsens_index(SK_PELVIS), qn);
        qt_mul(qn, qc, o); /* R(q_IB) = R(q_pelvis) C_pelvis */
        qt_normalize(o);
        const double *prev = f ? att + 4 * (f - 1) : q_one;
        double dot = o[0] * prev[0] + o[1] * prev[1] + o[2] * prev[2] +
                     o[3] * prev[3];
        if (dot < 0)
            for (int c = 0; c < 4; c++)
                o[c] = -o[c];
    }
}

/* Rotation vector of unit quaternion d (log map, shortest rotation). */
static void rotvec(const double d_in[4], double v[3])
{
    double d[4];
    memcpy(d, d_in, sizeof d);
    if (d[0] < 0)
        for (int c = 0; c < 4; c++)
            d[c] = -d[c];
    double s = sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3]);
    /* angle = 2 atan2(s, w); for tiny s, 2 atan2(s, w) / s = 2 / w to
     * relative order s^2. */
    double f = s > 1e-8 ? 2 * atan2(s, d[0]) / s : 2 / d[0];
    for (int c = 0; c < 3; c++)
        v[c] = f * d[c + 1];
}

int jt_body_rates(const double *att, const double *t, size_t n,
                  double *w_body, bf_err *e)
{
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(t[i]))
            return bf_fail(e, BF_EX_DATAERR, "time[%zu] is not finite", i);
        if (i && !(t[i] > t[i - 1]))
            return bf_fail(e, BF_EX_DATAERR,
                           "time is not strictly increasing at frame %zu "
                           "(%.9g s after %.9g s)",
                           i, t[i], t[i - 1]);
    }
    memset(w_body, 0, 3 * n * sizeof *w_body);
    if (n < 2)
        return 0;
    /* Midpoint rates: conj(q_k) (x) q_k+1 = exp(w dt / 2) for w_B constant
     * over the interval; w_mid = log(...) * 2 / dt, here via rotvec. */
    size_t m = n - 1;
    double *wm = bf_malloc(3 * m * sizeof *wm);
    double *tm = bf_malloc(m * sizeof *tm);
    for (size_t k = 0; k < m; k++) {
        double c[4], d[4], v[3];
        qt_conj(att + 4 * k, c);
        qt_mul(c, att + 4 * (k + 1), d);
        qt_normalize(d);
        rotvec(d, v);
        double dt = t[k + 1] - t[k];
        for (int j = 0; j < 3; j++)
            wm[3 * k + j] = v[j] / dt;
        tm[k] = t[k] + 0.5 * dt;
    }
    for (size_t i = 0; i < n; i++) {
        double *w = w_body + 3 * i;
        if (m == 1) {
            memcpy(w, wm, 3 * sizeof *w);
            continue;
        }
        /* frame i lies between midpoints i-1 and i; ends extrapolate */
        size_t a = i == 0 ? 0 : (i >= m ? m - 2 : i - 1);
        double u = (t[i] - tm[a]) / (tm[a + 1] - tm[a]);
        for (int j = 0; j < 3; j++)
            w[j] = wm[3 * a + j] + u * (wm[3 * (a + 1) + j] - wm[3 * a + j]);
    }
    free(wm);
    free(tm);
    return 0;
}

void jt_yaw_rate(const double *att, const double *w_body, size_t n,
                 double *yaw)
{
    for (size_t i = 0; i < n; i++) {
        double R[9];
        const double *w = w_body + 3 * i;
        qt_to_R(att + 4 * i, R);
        yaw[i] = R[6] * w[0] + R[7] * w[1] + R[8] * w[2]; /* (R w_B)_z */
    }
}

void jt_heading(const double *att, size_t n, double vertical,
                double *heading, unsigned char *valid)
{
    for (size_t i = 0; i < n; i++) {
        double R[9];
        qt_to_R(att + 4 * i, R);
        double zx = R[2], zy = R[5], zz = R[8]; /* body Z in I */
        double h = hypot(zx, zy);
        int ok = atan2(h, fabs(zz)) >= vertical;
        if (ok)
            heading[i] = atan2(zy, zx);
        else /* e_z x X = (-X_y, X_x, 0): sagittal-plane horizontal */
            heading[i] = atan2(R[0], -R[3]);
        if (valid)
            valid[i] = (unsigned char)ok;
    }
    sk_unwrap(heading, n, 1);
}

/* --- configurations ---------------------------------------------------- */

/* Lower-case copy of s without spaces, '_' and '-'. */
static void squash(const char *s, char *out, size_t cap)
{
    size_t k = 0;
    for (; s && *s && k + 1 < cap; s++)
        if (*s != ' ' && *s != '_' && *s != '-')
            out[k++] = (char)tolower((unsigned char)*s);
    out[k] = 0;
}

int jt_config_segments(const char *configuration,
                       unsigned char avail[SK_NSEG])
{
    char c[128];
    squash(configuration, c, sizeof c);
    memset(avail, 0, SK_NSEG);
    int upper, lower;
    const char *rest;
    if (!strncmp(c, "fullbody", 8))
        upper = 1, lower = 1, rest = c + 8;
    else if (!strncmp(c, "upperbody", 9))
        upper = 1, lower = 0, rest = c + 9;
    else if (!strncmp(c, "lowerbody", 9))
        upper = 0, lower = 1, rest = c + 9;
    else if (!c[0])
        upper = 1, lower = 1, rest = c;
    else
        return -1;
    int hands = 1;
    if (!strcmp(rest, "nohands"))
        hands = 0;
    else if (rest[0])
        return -1;
    avail[SK_PELVIS] = 1;
    for (int s = SK_ABDOMEN; s <= SK_L_HAND; s++)
        avail[s] = (unsigned char)upper;
    if (!hands)
        avail[SK_R_HAND] = avail[SK_L_HAND] = 0;
    for (int s = SK_R_THIGH; s <= SK_L_FOOT; s++)
        avail[s] = (unsigned char)lower;
    return 0;
}

int jt_dof_valid(const unsigned char avail[SK_NSEG],
                 unsigned char valid[SK_NDOF])
{
    int nvalid = 0;
    for (int j = 0; j < SK_NJOINT; j++) {
        int c = sk_joint_child(j);
        unsigned char ok = avail[c] && avail[sk_parent(c)];
        for (int a = 0; a < 3; a++)
            valid[3 * j + a] = ok;
        nvalid += 3 * ok;
    }
    return nvalid;
}

/* --- MVN jointAngle ---------------------------------------------------- */

int jt_xsens_segment(const char *label)
{
    size_t len = strcspn(label, "/");
    for (int i = 0; i < SK_NXSENS; i++) {
        const char *l = sk_xsens_label(i);
        if (strlen(l) == len && !strncmp(l, label, len))
            return i;
    }
    return -1;
}

void jt_mvn_signs(const char *label, double sign[3])
{
    int knee = strstr(label, "Knee") || strstr(label, "BallFoot");
    sign[0] = sign[1] = sign[2] = 1;
    if (!strncmp(label, "jRight", 6)) {
        sign[0] = -1;
        if (knee)
            sign[2] = -1;
    } else if (!strncmp(label, "jLeft", 5)) {
        sign[1] = -1;
        if (knee)
            sign[2] = -1;
    } else {
        sign[2] = -1;
    }
}

int jt_mvn_tree_init(jt_mvn_tree *tr, size_t n, const char *const *labels,
                     const char *const *connector1,
                     const char *const *connector2, bf_err *e)
{
    memset(tr, 0, sizeof *tr);
    if (n > JT_NMVN_MAX)
        return bf_fail(e, BF_EX_DATAERR, "%zu joints (at most %d handled)",
                       n, JT_NMVN_MAX);
    for (size_t j = 0; j < n; j++) {
        int p = jt_xsens_segment(connector1[j]);
        int c = jt_xsens_segment(connector2[j]);
        if (p < 0 || c < 0)
            return bf_fail(e, BF_EX_DATAERR,
                           "joint %s: unknown segment in connector '%s'",
                           labels[j], p < 0 ? connector1[j] : connector2[j]);
        tr->parent[j] = p;
        tr->child[j] = c;
        jt_mvn_signs(labels[j], tr->sign[j]);
    }
    tr->n = n;
    return 0;
}

static const char *const mvn_labels[22] = {
        "jL5S1", "jL4L3", "jL1T12", "jT9T8", "jT1C7", "jC1Head",
        "jRightT4Shoulder", "jRightShoulder", "jRightElbow", "jRightWrist",
        "jLeftT4Shoulder", "jLeftShoulder", "jLeftElbow", "jLeftWrist",
        "jRightHip", "jRightKnee", "jRightAnkle", "jRightBallFoot",
        "jLeftHip", "jLeftKnee", "jLeftAnkle", "jLeftBallFoot"};
/* xsens.md 1.7: joint j moves MVN segment j + 1, whose parent is: */
static const int mvn_parent[22] = {0, 1, 2, 3, 4, 5, 4, 7, 8, 9, 4,
                                   11, 12, 13, 0, 15, 16, 17, 0, 19, 20, 21};

void jt_mvn_tree_default(jt_mvn_tree *tr)
{
    memset(tr, 0, sizeof *tr);
    tr->n = 22;
    for (int j = 0; j < 22; j++) {
        tr->parent[j] = mvn_parent[j];
        tr->child[j] = j + 1;
        jt_mvn_signs(mvn_labels[j], tr->sign[j]);
    }
}

/* Standard joint index of an MVN joint label; -1 when unknown. */
static int mvn_joint_of(const char *label)
{
    char buf[64];
    const char *c7 = strstr(label, "C7Shoulder");
    if (c7 && strlen(label) < sizeof buf) { /* MVN 4.x name of T4Shoulder */
        snprintf(buf, sizeof buf, "%.*sT4Shoulder%s", (int)(c7 - label), label,
                 c7 + strlen("C7Shoulder"));
        label = buf;
    }
    for (int j = 0; j < 22; j++)
        if (!strcmp(label, mvn_labels[j]))
            return j;
    return -1;
}

int jt_mvn_tree_from_labels(jt_mvn_tree *tr, size_t n,
                            const char *const *labels, bf_err *e)
{
    memset(tr, 0, sizeof *tr);
    if (n > JT_NMVN_MAX)
        return bf_fail(e, BF_EX_DATAERR, "%zu joints (at most %d handled)",
                       n, JT_NMVN_MAX);
    for (size_t j = 0; j < n; j++) {
        int k = mvn_joint_of(labels[j]);
        if (k < 0)
            return bf_fail(e, BF_EX_DATAERR,
                           "unknown MVN joint '%s' (not in the standard "
                           "22-joint model)",
                           labels[j]);
        tr->parent[j] = mvn_parent[k];
        tr->child[j] = k + 1;
        jt_mvn_signs(labels[j], tr->sign[j]);
    }
    tr->n = n;
    return 0;
}

void jt_mvn_joint_angles(const jt_xsens *x, const jt_mvn_tree *tr,
                         const double *q, enum jt_euler_seq seq, double *deg)
{
    /* xsens.md 6.3 step 3: native (x fwd, y left, z up) -> ISB (x fwd,
     * y up, z right). */
    static const double K[9] = {1, 0, 0, 0, 0, 1, 0, -1, 0};
    for (size_t j = 0; j < tr->n; j++) {
        double qp[4], qc[4], a[4], Rp[9], Rc[9], R[9], T[9], Ri[9], v[3];
        memcpy(a, q + 4 * tr->parent[j], sizeof a);
        qt_normalize(a);
        qt_mul(a, x->to_isb[tr->parent[j]], qp); /* step 1 */
        memcpy(a, q + 4 * tr->child[j], sizeof a);
        qt_normalize(a);
        qt_mul(a, x->to_isb[tr->child[j]], qc);
        qt_to_R(qp, Rp);
        qt_to_R(qc, Rc);
        qt_mat_tmul(Rp, Rc, R); /* step 2 */
        qt_mat_mul(K, R, T);
        qt_mat_mult(T, K, Ri); /* step 3 */
        if (seq == JT_ZXY) {   /* R = Rz(g) Rx(a) Ry(b), xsens.md 6.2 */
            v[0] = asin(fmax(-1, fmin(1, Ri[7])));
            v[1] = atan2(-Ri[6], Ri[8]);
            v[2] = atan2(-Ri[1], Ri[4]);
        } else { /* R = Rx(a) Rz(g) Ry(b) */
            v[2] = asin(fmax(-1, fmin(1, -Ri[1])));
            v[0] = atan2(Ri[7], Ri[4]);
            v[1] = atan2(Ri[2], Ri[0]);
        }
        for (int c = 0; c < 3; c++) /* step 5, then degrees */
            deg[3 * j + c] = tr->sign[j][c] * v[c] / BF_DEG;
    }
}
