/* test_mvnxw - the MVNX writer's pose encoding and provenance (mvnxw.h):
 * encoding a pose and decoding it with joints.h gives the pose back; the
 * merged segments sit mid-way; a written file reads back with its
 * calibrations and its comment (escaped characters included); a missing
 * or non-MVNX file is an error naming it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "joints.h"
#include "mvnx.h"
#include "mvnxw.h"
#include "quat.h"
#include "skel.h"

/* |theta| < 80 deg, phi and psi < 170 deg (sk_inverse's unique range) */
static void random_pose(unsigned long long *s, double a[SK_NDOF])
{
    for (int k = 0; k < SK_NDOF; k++)
        a[k] = th_urand(s) * ((k % 3 == 1) ? 1.4 : 2.95);
}

/* rotation angle between two unit quaternions (rad) */
static double quat_angle(const double a[4], const double b[4])
{
    double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    return 2 * acos(fmin(1, d));
}

/* random poses and attitudes -> mw_encode_pose -> jt_angles and
 * jt_attitude (v4): the same 45 angles and attitude; the pelvis origin is
 * pB; L5, T12 and Neck are the geodesic midpoints of their neighbours. */
static void test_encode_roundtrip(th_state *t)
{
    unsigned long long seed = 0x9E3779B97F4A7C15ULL;
    jt_xsens x4;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, jt_xsens_init(&x4, 4, NULL, NULL, NULL, &e), 0);
    double worst_a = 0, worst_q = 0, worst_p = 0, worst_mid = 0;
    for (int trial = 0; trial < 500; trial++) {
        double a[SK_NDOF], b[SK_NDOF], qIB[4], att[4], pB[3];
        double xq[4 * SK_NXSENS], xp[3 * SK_NXSENS];
        random_pose(&seed, a);
        th_random_quat(&seed, qIB);
        for (int k = 0; k < 3; k++)
            pB[k] = 3 * th_urand(&seed);
        mw_encode_pose(a, 1.1, qIB, pB, xq, xp);
        jt_angles(&x4, xq, 1, b);
        for (int k = 0; k < SK_NDOF; k++)
            worst_a = fmax(worst_a, fabs(a[k] - b[k]));
        jt_attitude(&x4, xq, 1, att);
        worst_q = fmax(worst_q, quat_angle(att, qIB));
        for (int k = 0; k < 3; k++)
            worst_p = fmax(worst_p, fabs(xp[k] - pB[k]));
        /* Xsens 1 (L5) between 0 (Pelvis) and 2 (L3); 3 (T12) between 2
         * and 4 (T8); 5 (Neck) between 4 and 6 (Head) */
        for (int m = 1; m <= 5; m += 2) {
            const double *l = xq + 4 * (m - 1), *c = xq + 4 * m, *r = xq + 4 * (m + 1);
            worst_mid = fmax(worst_mid, fabs(quat_angle(l, c) - quat_angle(c, r)));
            worst_mid = fmax(worst_mid, fabs(quat_angle(l, r) - 2 * quat_angle(l, c)));
        }
    }
    printf("encode round trip: worst |angle error| %.2e rad, attitude %.2e rad, "
           "pelvis position %.2e m, midpoint %.2e rad\n", worst_a, worst_q, worst_p,
           worst_mid);
    TH_CHECK(t, worst_a < 1e-9);
    TH_CHECK(t, worst_q < 1e-6);
    TH_CHECK(t, worst_p < 1e-12);
    TH_CHECK(t, worst_mid < 1e-6);
}

typedef struct frames {
    size_t n;
    double first[4 * SK_NXSENS];
} frames;

static int keep_frame(void *ctx, const mvnx_header *h, const mvnx_frame *f, bf_err *e)
{
    frames *fr = ctx;
    (void)h, (void)e;
    if (fr->n++ == 0)
        memcpy(fr->first, f->orientation, sizeof fr->first);
    return 0;
}

/* A file with the three calibrations and 3 frames reads back with our
 * reader: calibration types, identity orientations, the frame's pose,
 * the comment (with characters XML must escape) through mw_read_comment. */
static void test_write_read(th_state *t)
{
    char path[512];
    th_tmp(path, sizeof path, "mvnxw.mvnx");
    const char *comment = "bodyflight synth <test> & \"quotes\" config-hash=00ff";
    mw_header hd = {60, "test subject", comment, "synthetic", "FullBody"};
    mw_writer *w = NULL;
    bf_err e;
    bf_err_clear(&e);
    double a[SK_NDOF] = {0}, qIB[4] = {1, 0, 0, 0}, pB[3] = {0, 0, 1};
    double xq[4 * SK_NXSENS], xp[3 * SK_NXSENS];
    unsigned long long seed = 5;
    random_pose(&seed, a);
    mw_encode_pose(a, 1.0, qIB, pB, xq, xp);
    int rc = mw_open(path, &hd, &w, &e);
    TH_EQ(t, rc, 0);
    if (rc)
        return;
    rc = mw_calibrations(w, 1.0, &e);
    for (long k = 0; k < 3 && rc == 0; k++)
        rc = mw_frame(w, k, k * 1000.0 / 60, xq, xp, &e);
    TH_EQ(t, rc, 0);
    TH_EQ(t, mw_close(w, &e), 0);

    mvnx_header h;
    frames fr = {0};
    TH_EQ(t, mvnx_read(path, NULL, &h, keep_frame, &fr, &e), 0);
    TH_EQ(t, (long)fr.n, 3L);
    TH_EQ(t, h.n_calib, 3);
    const mvnx_calib *id = mvnx_find_calib(&h, "identity");
    TH_CHECK(t, id != NULL && mvnx_find_calib(&h, "tpose-isb") != NULL);
    if (id) {
        double dev = 0;
        for (int x = 0; x < SK_NXSENS; x++)
            dev = fmax(dev, fabs(id->orientation[4 * x] - 1));
        TH_CHECK(t, dev == 0);
    }
    /* the frame decodes to the pose (6 decimals in the file) */
    jt_xsens x4;
    double b[SK_NDOF], worst = 0;
    jt_xsens_init(&x4, 4, NULL, NULL, NULL, &e);
    jt_angles(&x4, fr.first, 1, b);
    for (int k = 0; k < SK_NDOF; k++)
        worst = fmax(worst, fabs(a[k] - b[k]));
    TH_CHECK(t, worst < 1e-4);
    TH_CHECK(t, h.comment && strcmp(h.comment, comment) == 0);
    mvnx_header_free(&h);

    char *got = NULL;
    TH_EQ(t, mw_read_comment(path, &got, &e), 0);
    TH_CHECK(t, got && strcmp(got, comment) == 0);
    TH_EQ(t, e.code, 0); /* stopping at the first frame is not an error */
    free(got);
}

/* A missing file and a file that is not MVNX: errors naming the file. */
static void test_read_comment_bad(th_state *t)
{
    char path[512];
    bf_err e;
    char *got = NULL;
    bf_err_clear(&e);
    th_tmp(path, sizeof path, "mvnxw_missing.mvnx");
    remove(path);
    TH_EQ(t, mw_read_comment(path, &got, &e), BF_EX_NOINPUT);
    TH_CHECK(t, got == NULL && strstr(e.msg, "mvnxw_missing.mvnx") != NULL);
    th_tmp(path, sizeof path, "mvnxw_garbage.mvnx");
    FILE *f = fopen(path, "w");
    if (f) {
        fputs("this is not XML\n", f);
        fclose(f);
    }
    bf_err_clear(&e);
    TH_EQ(t, mw_read_comment(path, &got, &e), BF_EX_DATAERR);
    TH_CHECK(t, got == NULL && strstr(e.msg, "mvnxw_garbage.mvnx") != NULL);
}

int main(void)
{
    th_state t = TH_INIT("test_mvnxw");
    TH_RUN(&t, test_encode_roundtrip);
    TH_RUN(&t, test_write_read);
    TH_RUN(&t, test_read_comment_bad);
    return th_done(&t);
}
