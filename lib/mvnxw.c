/* mvnxw.c - MVNX v4 writer (see mvnxw.h, xsens.md section 1). */
#include "mvnxw.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mvnx.h"
#include "quat.h"
#include "skel.h"

struct mw_writer {
    FILE *f;
    char *path, *tmp;
    int frames_open; /* <frames> written */
    long n_normal;
};

/* xsens.md 1.7: joint label, parent segment, child segment (0-based). */
static const struct { const char *label; int parent, child; } joints[22] = {
    {"jL5S1", 0, 1},          {"jL4L3", 1, 2},         {"jL1T12", 2, 3},
    {"jT9T8", 3, 4},          {"jT1C7", 4, 5},         {"jC1Head", 5, 6},
    {"jRightT4Shoulder", 4, 7}, {"jRightShoulder", 7, 8}, {"jRightElbow", 8, 9},
    {"jRightWrist", 9, 10},   {"jLeftT4Shoulder", 4, 11}, {"jLeftShoulder", 11, 12},
    {"jLeftElbow", 12, 13},   {"jLeftWrist", 13, 14},  {"jRightHip", 0, 15},
    {"jRightKnee", 15, 16},   {"jRightAnkle", 16, 17}, {"jRightBallFoot", 17, 18},
    {"jLeftHip", 0, 19},      {"jLeftKnee", 19, 20},   {"jLeftAnkle", 20, 21},
    {"jLeftBallFoot", 21, 22}};

const char *mw_joint_label(int j) { return j >= 0 && j < 22 ? joints[j].label : "?"; }

/* XML-escape s into f. */
static void put_text(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
    }
}

static void put_values(FILE *f, const char *tag, const double *v, int n)
{
    fprintf(f, "<%s>", tag);
    for (int i = 0; i < n; i++)
        fprintf(f, i ? " %.6f" : "%.6f", v[i] == 0 ? 0.0 : v[i]);
    fprintf(f, "</%s>\n", tag);
}

int mw_open(const char *path, const mw_header *h, mw_writer **out, bf_err *e)
{
    mw_writer *w = bf_calloc(1, sizeof *w);
    size_t n = strlen(path) + 8;
    w->path = bf_strdup(path);
    w->tmp = bf_malloc(n);
    snprintf(w->tmp, n, "%s.tmp", path);
    w->f = fopen(w->tmp, "w");
    if (!w->f) {
        int rc = bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create: %s", w->tmp,
                         strerror(errno));
        mw_abort(w);
        return rc;
    }
    FILE *f = w->f;
    fputs("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n"
          "<mvnx xmlns=\"http://www.xsens.com/mvn/mvnx\" version=\"4\">\n"
          "<mvn version=\"" BF_NAME " " BF_VERSION "\" build=\"synthetic\"/>\n"
          "<comment>", f);
    put_text(f, h->comment);
    fprintf(f, "</comment>\n<subject label=\"");
    put_text(f, h->subject_label ? h->subject_label : "synthetic");
    fprintf(f, "\" frameRate=\"%g\" segmentCount=\"23\" recDate=\"", h->frame_rate);
    put_text(f, h->rec_date ? h->rec_date : "");
    fprintf(f, "\" originalFilename=\"\" configuration=\"");
    put_text(f, h->configuration ? h->configuration : "FullBody");
    fputs("\" userScenario=\"noLevel\">\n<comment/>\n<segments>\n", f);
    for (int i = 0; i < SK_NXSENS; i++) {
        fprintf(f, "<segment label=\"%s\" id=\"%d\">\n<points>\n"
                   "<point label=\"pOrigin\"><pos_b>0 0 0</pos_b></point>\n"
                   "</points>\n</segment>\n", sk_xsens_label(i), i + 1);
    }
    fputs("</segments>\n<joints>\n", f);
    for (int j = 0; j < 22; j++)
        fprintf(f, "<joint label=\"%s\"><connector1>%s/%s</connector1>"
                   "<connector2>%s/%s</connector2></joint>\n",
                joints[j].label, sk_xsens_label(joints[j].parent), joints[j].label,
                sk_xsens_label(joints[j].child), joints[j].label);
    fputs("</joints>\n<frames segmentCount=\"23\" jointCount=\"22\">\n", f);
    w->frames_open = 1;
    *out = w;
    return 0;
}

static int check_io(mw_writer *w, bf_err *e)
{
    if (ferror(w->f))
        return bf_fail(e, BF_EX_IOERR, "%s: write error: %s", w->tmp, strerror(errno));
    return 0;
}

int mw_calibration(mw_writer *w, const char *type, const double *q,
                   const double *p, bf_err *e)
{
    if (w->n_normal > 0)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: calibration frame '%s' after motion frames",
                       w->path, type);
    fprintf(w->f, "<frame time=\"0\" ms=\"0\" type=\"%s\">\n", type);
    put_values(w->f, "orientation", q, 4 * SK_NXSENS);
    put_values(w->f, "position", p, 3 * SK_NXSENS);
    fputs("</frame>\n", w->f);
    return check_io(w, e);
}

int mw_frame(mw_writer *w, long index, double time_ms, const double *q,
             const double *p, bf_err *e)
{
    long t = (long)(time_ms + 0.5);
    long cs = (t / 10) % 100, s = (t / 1000) % 60, m = (t / 60000) % 60,
         hh = t / 3600000;
    fprintf(w->f, "<frame time=\"%ld\" index=\"%ld\" tc=\"%02ld:%02ld:%02ld:%02ld\" "
                  "ms=\"%ld\" type=\"normal\">\n", t, index, hh, m, s, cs, t);
    put_values(w->f, "orientation", q, 4 * SK_NXSENS);
    put_values(w->f, "position", p, 3 * SK_NXSENS);
    fputs("</frame>\n", w->f);
    w->n_normal++;
    return check_io(w, e);
}

int mw_close(mw_writer *w, bf_err *e)
{
    int rc = 0;
    fputs("</frames>\n</subject>\n<securityCode code=\"00000000\"/>\n</mvnx>\n", w->f);
    if (fflush(w->f) != 0 || fsync(fileno(w->f)) != 0 || ferror(w->f))
        rc = bf_fail(e, BF_EX_IOERR, "%s: write error: %s", w->tmp, strerror(errno));
    if (fclose(w->f) != 0 && rc == 0)
        rc = bf_fail(e, BF_EX_IOERR, "%s: write error: %s", w->tmp, strerror(errno));
    w->f = NULL;
    if (rc == 0 && rename(w->tmp, w->path) != 0)
        rc = bf_fail(e, BF_EX_IOERR, "%s: cannot rename to %s: %s", w->tmp, w->path,
                     strerror(errno));
    if (rc != 0)
        unlink(w->tmp);
    free(w->tmp);
    free(w->path);
    free(w);
    return rc;
}

void mw_abort(mw_writer *w)
{
    if (!w)
        return;
    if (w->f)
        fclose(w->f);
    unlink(w->tmp);
    free(w->tmp);
    free(w->path);
    free(w);
}

/* --- encoding a pose ---------------------------------------------------- */

/* Native MVN quaternion of a project segment frame R (segment -> global):
 * R = R(q) C  =>  R(q) = R C^T (model.md 2). */
static void native_quat(int seg, const double R[9], double q[4])
{
    double C[9], N[9];
    sk_zero_frame(seg, C);
    qt_mat_mult(R, C, N);
    qt_from_R(N, q);
}

/* The normalised mean of two orientations on the same hemisphere. */
static void quat_mid(const double a[4], const double b[4], double r[4])
{
    double s = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]) < 0 ? -1 : 1;
    for (int i = 0; i < 4; i++)
        r[i] = a[i] + s * b[i];
    qt_normalize(r);
}

void mw_encode_pose(const double *angles, double scale, const double q_IB[4],
                    const double pB[3], double *xq, double *xp)
{
    sk_pose p;
    double R_IB[9];
    qt_to_R(q_IB, R_IB);
    sk_forward(angles, scale, &p);
    double segq[SK_NSEG][4], segp[SK_NSEG][3];
    for (int s = 0; s < SK_NSEG; s++) {
        double R[9];
        qt_mat_mul(R_IB, p.R[s], R);
        native_quat(s, R, segq[s]);
        qt_mat_vec(R_IB, p.joint[s], segp[s]);
        for (int i = 0; i < 3; i++)
            segp[s][i] += pB[i];
    }
    /* mapped segments, then the merged ones (model.md 1) */
    for (int s = 0; s < SK_NSEG; s++) {
        int x = sk_xsens_index(s);
        memcpy(xq + 4 * x, segq[s], sizeof segq[s]);
        memcpy(xp + 3 * x, segp[s], sizeof segp[s]);
    }
    static const struct { int x, a, b; } merged[] = {
        {1, SK_PELVIS, SK_ABDOMEN}, {3, SK_ABDOMEN, SK_THORAX}, {5, SK_THORAX, SK_HEAD}};
    for (size_t i = 0; i < BF_LEN(merged); i++) {
        quat_mid(segq[merged[i].a], segq[merged[i].b], xq + 4 * merged[i].x);
        for (int k = 0; k < 3; k++)
            xp[3 * merged[i].x + k] = 0.5 * (segp[merged[i].a][k] + segp[merged[i].b][k]);
    }
    /* shoulders ride on T8 at mid-way to the shoulder joints; toes on feet */
    static const struct { int x, seg, toward; } rigid[] = {
        {7, SK_THORAX, SK_R_UPPERARM}, {11, SK_THORAX, SK_L_UPPERARM},
        {18, SK_R_FOOT, -1}, {22, SK_L_FOOT, -1}};
    for (size_t i = 0; i < BF_LEN(rigid); i++) {
        int x = rigid[i].x, s = rigid[i].seg;
        memcpy(xq + 4 * x, segq[s], sizeof segq[s]);
        if (rigid[i].toward >= 0) {
            for (int k = 0; k < 3; k++)
                xp[3 * x + k] = 0.5 * (segp[SK_HEAD][k] + segp[rigid[i].toward][k]);
        } else {
            double off[3] = {0, 0.15 * scale, -0.06 * scale}, g[3], R[9];
            qt_mat_mul(R_IB, p.R[s], R);
            qt_mat_vec(R, off, g);
            for (int k = 0; k < 3; k++)
                xp[3 * x + k] = segp[s][k] + g[k];
        }
    }
}

int mw_calibrations(mw_writer *w, double scale, bf_err *e)
{
    double zero[SK_NDOF] = {0}, xq[4 * SK_NXSENS], xp[3 * SK_NXSENS];
    double q_id[4] = {1, 0, 0, 0}, C[9], qB[4];
    double pB[3] = {0, 0, 0.95 * scale};
    sk_zero_frame(SK_PELVIS, C); /* B in the global frame in the zero pose */
    qt_from_R(C, qB);
    mw_encode_pose(zero, scale, qB, pB, xq, xp);
    for (int x = 0; x < SK_NXSENS; x++) /* exactly identity */
        memcpy(xq + 4 * x, q_id, sizeof q_id);
    int rc = mw_calibration(w, "identity", xq, xp, e);
    if (rc == 0)
        rc = mw_calibration(w, "tpose", xq, xp, e);
    /* tpose-isb: the arm chain in ISB axes (xsens.md 1.6 values) */
    static const struct { int x; double q[4]; } isb[] = {
        {8, {0.707107, -0.707107, 0, 0}}, {9, {0.5, -0.5, 0.5, 0.5}}, {10, {0.5, -0.5, 0.5, 0.5}},
        {12, {0.707107, 0.707107, 0, 0}}, {13, {0.5, 0.5, 0.5, -0.5}}, {14, {0.5, 0.5, 0.5, -0.5}}};
    for (size_t i = 0; i < BF_LEN(isb); i++)
        memcpy(xq + 4 * isb[i].x, isb[i].q, sizeof isb[i].q);
    if (rc == 0)
        rc = mw_calibration(w, "tpose-isb", xq, xp, e);
    return rc;
}

/* --- reading the provenance back ---------------------------------------- */

/* Our callback's code: the header is complete (not an error). */
#define HEADER_READ 1

/* mvnx_frame_cb: stop at the first motion frame. */
static int stop_at_first_frame(void *ctx, const mvnx_header *h,
                               const mvnx_frame *f, bf_err *e)
{
    (void)ctx, (void)h, (void)f, (void)e;
    return HEADER_READ;
}

int mw_read_comment(const char *path, char **comment, bf_err *e)
{
    mvnx_header h;
    *comment = NULL;
    int rc = mvnx_read(path, NULL, &h, stop_at_first_frame, NULL, e);
    if (rc == HEADER_READ) { /* stopped by the callback: not an error */
        bf_err_clear(e);
        rc = 0;
    }
    if (rc == 0 && h.comment)
        *comment = bf_strdup(h.comment);
    mvnx_header_free(&h);
    return rc;
}
