/* test_skel.c - skeleton conventions: round trips, mirror, zero frames. */
#include "harness.h"
#include "bf.h"
#include "quat.h"
#include "skel.h"

#include <string.h>

/* Deterministic uniform numbers in [-1, 1) (xorshift64*). */
static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

static void test_frames_right_handed(th_state *t)
{
    for (int s = 0; s < SK_NSEG; s++) {
        double C[9], X[3], Y[3], Z[3], XY[3];
        sk_zero_frame(s, C);
        for (int i = 0; i < 3; i++)
            X[i] = C[3 * i], Y[i] = C[3 * i + 1], Z[i] = C[3 * i + 2];
        qt_cross(X, Y, XY);
        TH_NEAR(t, qt_dot(XY, Z), 1.0, 1e-15);
    }
}

static void test_roundtrip(th_state *t)
{
    unsigned long long seed = 0x9E3779B97F4A7C15ULL;
    double worst = 0;
    for (int trial = 0; trial < 2000; trial++) {
        double a[SK_NDOF], b[SK_NDOF], m[SK_NDOF];
        sk_pose p;
        for (int k = 0; k < SK_NDOF; k++) /* |theta| < 80 deg, others < 170 */
            a[k] = urand(&seed) * ((k % 3 == 1) ? 1.4 : 2.95);
        for (int pass = 0; pass < 2; pass++) {
            sk_forward(a, 1.0, &p);
            sk_inverse(p.R, b);
            for (int k = 0; k < SK_NDOF; k++)
                if (fabs(a[k] - b[k]) > worst)
                    worst = fabs(a[k] - b[k]);
            sk_mirror(a, m);
            memcpy(a, m, sizeof a);
        }
    }
    TH_CHECK(t, worst < 1e-9);
}

static void test_mirror_geometry(th_state *t)
{
    /* The mirror of a pose is its reflection through the sagittal plane:
     * joint centres map (x, y, z) -> (-x, y, z) with left and right
     * swapped. */
    unsigned long long seed = 42;
    double a[SK_NDOF], m[SK_NDOF];
    sk_pose p, q;
    for (int k = 0; k < SK_NDOF; k++)
        a[k] = urand(&seed);
    sk_mirror(a, m);
    sk_forward(a, 1.0, &p);
    sk_forward(m, 1.0, &q);
    static const int partner[SK_NSEG] = {0, 1, 2, 3, 7, 8, 9, 4, 5, 6,
                                         13, 14, 15, 10, 11, 12};
    double worst = 0;
    for (int s = 0; s < SK_NSEG; s++) {
        const double *x = p.joint[s], *y = q.joint[partner[s]];
        double d = fabs(x[0] + y[0]) + fabs(x[1] - y[1]) + fabs(x[2] - y[2]);
        if (d > worst)
            worst = d;
    }
    TH_CHECK(t, worst < 1e-12);
    sk_mirror(m, m);
    for (int k = 0; k < SK_NDOF; k++)
        TH_NEAR(t, m[k], a[k], 0);
}

static void test_signs(th_state *t)
{
    /* model.md 6: positive phi flexes the elbow (forearm swings forward
     * in the zero pose), negative knee phi flexes the knee (shank
     * backward), positive lumbar phi extends the trunk (leans back). */
    double a[SK_NDOF] = {0};
    sk_pose p;
    a[3 * SK_R_ELBOW] = 0.5;
    a[3 * SK_R_KNEE] = -0.5;
    sk_forward(a, 1.0, &p);
    /* wrist forward of the elbow, ankle behind the knee, neck behind
     * the lumbar joint */
    TH_NEAR(t, p.joint[SK_R_HAND][1] - p.joint[SK_R_FOREARM][1], 0.278 * sin(0.5), 1e-12);
    TH_NEAR(t, p.joint[SK_R_FOOT][1] - p.joint[SK_R_SHANK][1], -0.449 * sin(0.5), 1e-12);
    memset(a, 0, sizeof a);
    a[3 * SK_LUMBAR] = 0.3;
    sk_forward(a, 1.0, &p);
    TH_NEAR(t, p.joint[SK_HEAD][1] - p.joint[SK_ABDOMEN][1], -0.473 * sin(0.3), 1e-12);
}

static void test_names(th_state *t)
{
    TH_EQ(t, sk_dof_index("RightElbow.phi"), 12);
    TH_EQ(t, sk_dof_index("LeftAnkle.psi"), 44);
    TH_EQ(t, sk_dof_index("nope"), -1);
    TH_CHECK(t, strcmp(sk_xsens_label(sk_xsens_index(SK_R_FOREARM)), "RightForeArm") == 0);
    TH_CHECK(t, strcmp(sk_xsens_label(sk_xsens_index(SK_THORAX)), "T8") == 0);
    TH_CHECK(t, strcmp(sk_xsens_label(sk_xsens_index(SK_ABDOMEN)), "L3") == 0);
}

static void test_box_symmetric(th_state *t)
{
    double a[SK_NDOF], m[SK_NDOF];
    sk_box_pose(a);
    sk_mirror(a, m);
    for (int k = 0; k < SK_NDOF; k++)
        TH_NEAR(t, m[k], a[k], 1e-15);
}

static void test_unwrap(th_state *t)
{
    double x[400];
    for (int i = 0; i < 400; i++)
        x[i] = remainder(0.05 * i, 2 * BF_PI);
    sk_unwrap(x, 400, 1);
    TH_NEAR(t, x[399], 0.05 * 399, 1e-12);
}

/* Stature scaling (sk_forward's scale = stature / 1.80 m): in the zero
 * pose the joint centres are model.md 3's table times the scale; in any
 * pose every joint centre scales with it and no frame changes; the
 * distance between a segment's two joints (its length: upper arm 0.291,
 * forearm 0.278, thigh 0.437, shank 0.449, abdomen 0.223, thorax 0.250 m
 * at 1.80 m) is the same in every pose. */
static void test_stature_scaling(th_state *t)
{
    /* model.md 3, "Zero-pose joint centres in B", at 1.80 m */
    static const double table[SK_NSEG][3] = {
        {0, 0, 0},          {0, 0, 0.151},      {0, 0, 0.374},
        {0, 0, 0.624},      {0.18, 0, 0.594},   {0.471, 0, 0.594},
        {0.749, 0, 0.594},  {-0.18, 0, 0.594},  {-0.471, 0, 0.594},
        {-0.749, 0, 0.594}, {0.09, 0, 0},       {0.09, 0, -0.437},
        {0.09, 0, -0.886},  {-0.09, 0, 0},      {-0.09, 0, -0.437},
        {-0.09, 0, -0.886}};
    /* segment (whose proximal joint is the first) -> its distal joint */
    static const int len_pair[][2] = {
        {SK_R_UPPERARM, SK_R_FOREARM}, {SK_R_FOREARM, SK_R_HAND},
        {SK_L_UPPERARM, SK_L_FOREARM}, {SK_L_FOREARM, SK_L_HAND},
        {SK_R_THIGH, SK_R_SHANK},      {SK_R_SHANK, SK_R_FOOT},
        {SK_L_THIGH, SK_L_SHANK},      {SK_L_SHANK, SK_L_FOOT},
        {SK_ABDOMEN, SK_THORAX},       {SK_THORAX, SK_HEAD}};
    static const double len[] = {0.291, 0.278, 0.291, 0.278, 0.437,
                                 0.449, 0.437, 0.449, 0.223, 0.250};
    const double scales[] = {1.62 / 1.80, 1.0, 2.05 / 1.80};
    double zero[SK_NDOF] = {0}, worst_table = 0, worst_lin = 0,
           worst_len = 0, worst_R = 0;
    unsigned long long seed = 99;
    for (int si = 0; si < 3; si++) {
        double k = scales[si];
        sk_pose p;
        sk_forward(zero, k, &p);
        for (int s = 0; s < SK_NSEG; s++)
            for (int i = 0; i < 3; i++)
                worst_table = fmax(worst_table,
                                   fabs(p.joint[s][i] - k * table[s][i]));
        for (int trial = 0; trial < 50; trial++) {
            double a[SK_NDOF];
            sk_pose one, sc;
            for (int d = 0; d < SK_NDOF; d++)
                a[d] = 2 * urand(&seed);
            sk_forward(a, 1.0, &one);
            sk_forward(a, k, &sc);
            for (int s = 0; s < SK_NSEG; s++) {
                for (int i = 0; i < 3; i++)
                    worst_lin = fmax(worst_lin, fabs(sc.joint[s][i] -
                                                     k * one.joint[s][i]));
                for (int i = 0; i < 9; i++)
                    worst_R = fmax(worst_R, fabs(sc.R[s][i] - one.R[s][i]));
            }
            for (size_t j = 0; j < sizeof len / sizeof len[0]; j++) {
                const double *x = sc.joint[len_pair[j][0]],
                             *y = sc.joint[len_pair[j][1]];
                double d = sqrt((x[0] - y[0]) * (x[0] - y[0]) +
                                (x[1] - y[1]) * (x[1] - y[1]) +
                                (x[2] - y[2]) * (x[2] - y[2]));
                worst_len = fmax(worst_len, fabs(d - k * len[j]));
            }
        }
    }
    TH_CHECK(t, worst_table < 1e-15);
    TH_CHECK(t, worst_lin < 1e-14);
    TH_NEAR(t, worst_R, 0, 0);
    TH_CHECK(t, worst_len < 1e-14);
}

/* The one DOF-selector grammar: labels, globs, joint names, the paper's
 * aliases; top-m (Eq. 8) with candidates, ties and the rank order. */
static void test_dof_selectors(th_state *t)
{
    unsigned char sel[SK_NDOF] = {0};
    TH_EQ(t, sk_dof_select("*Hip.*", sel), 6);
    for (int k = 0; k < SK_NDOF; k++)
        TH_EQ(t, sel[k], strstr(sk_dof_name(k), "Hip.") != NULL);
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("*Elbow.phi", sel), 2);
    TH_CHECK(t, sel[sk_dof_index("RightElbow.phi")] && sel[sk_dof_index("LeftElbow.phi")]);
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("Abdomen.theta", sel), 1); /* paper's name */
    TH_CHECK(t, sel[sk_dof_index("Lumbar.theta")]);
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("Head", sel), 3);
    TH_CHECK(t, sel[sk_dof_index("Neck.phi")] && sel[sk_dof_index("Neck.theta")] &&
                    sel[sk_dof_index("Neck.psi")]);
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("Head.psi", sel), 1);
    TH_CHECK(t, sel[sk_dof_index("Neck.psi")]);
    TH_EQ(t, sk_dof_select("Headx", sel), 0); /* an alias is a whole name */
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("RightKnee", sel), 3);
    TH_EQ(t, sk_dof_select("RightKnee.phi", sel), 1);
    TH_EQ(t, sk_dof_select("RigthHip.phi", sel), 0);
    TH_EQ(t, sk_dof_select("*", sel), SK_NDOF);
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("[RL]*Wrist.phi", sel), 2); /* fnmatch sets */
    TH_CHECK(t, sk_glob_match("*.?hi", "RightHip.phi") && !sk_glob_match("*.?hi", "Neck.psi"));
    TH_CHECK(t, sk_glob_match("*", "") && !sk_glob_match("a*b", "ac"));

    /* top-m with candidates, ties to the lower index, rank order */
    double v[SK_NDOF] = {0};
    v[3] = -5, v[10] = 4, v[11] = -4, v[20] = 3, v[30] = 6;
    unsigned char cand[SK_NDOF];
    int order[SK_NDOF];
    memset(cand, 1, sizeof cand);
    cand[30] = 0;
    TH_EQ(t, sk_top_m(v, cand, 3, sel, order), 3);
    int n = 0;
    for (int k = 0; k < SK_NDOF; k++)
        n += sel[k];
    TH_EQ(t, n, 3);
    TH_CHECK(t, sel[3] && sel[10] && sel[11] && !sel[30] && !sel[20]);
    TH_CHECK(t, order[0] == 3 && order[1] == 10 && order[2] == 11);
    TH_EQ(t, sk_top_m(v, NULL, 1, sel, NULL), 1);
    TH_CHECK(t, sel[30]);
    /* more than there are candidates: all of them, the rest by index */
    memset(cand, 0, sizeof cand);
    cand[7] = cand[9] = 1;
    TH_EQ(t, sk_top_m(v, cand, 5, sel, order), 2);
    TH_CHECK(t, order[0] == 7 && order[1] == 9 && sel[7] && sel[9]);
}

int main(void)
{
    th_state t = TH_INIT("test_skel");
    TH_RUN(&t, test_frames_right_handed);
    TH_RUN(&t, test_roundtrip);
    TH_RUN(&t, test_mirror_geometry);
    TH_RUN(&t, test_signs);
    TH_RUN(&t, test_names);
    TH_RUN(&t, test_box_symmetric);
    TH_RUN(&t, test_unwrap);
    TH_RUN(&t, test_stature_scaling);
    TH_RUN(&t, test_dof_selectors);
    return th_done(&t);
}
