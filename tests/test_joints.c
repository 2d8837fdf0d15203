/* test_joints.c - the Xsens -> joint-angle path (lib/joints.h): round trips
 * through the MVNX v3 and v4 encodings with random and mirrored poses,
 * unwrapping, body rates and yaw rate of exact spins, heading, partial
 * configurations, bad input, and MVN's stored jointAngle reproduced from
 * the real sample files. */
#include "harness.h"
#include "bf.h"
#include "joints.h"
#include "mvnx.h"
#include "mvnxw.h"
#include "quat.h"
#include "skel.h"

/* Random pose: |theta| < 80 deg, phi and psi < 170 deg. */
static void random_pose(unsigned long long *s, double a[SK_NDOF])
{
    for (int k = 0; k < SK_NDOF; k++)
        a[k] = th_urand(s) * ((k % 3 == 1) ? 1.4 : 2.95);
}

/* The v3 `npose` arm-chain quaternions (xsens.md 1.6): exact values of the
 * +-90 deg arm rotations; identity elsewhere. */
static void synthetic_npose(double np[SK_NXSENS][4])
{
    const double h = sqrt(0.5);
    for (int i = 0; i < SK_NXSENS; i++)
        np[i][0] = 1, np[i][1] = np[i][2] = np[i][3] = 0;
    const double ru[4] = {h, -h, 0, 0}, rf[4] = {0.5, -0.5, 0.5, 0.5};
    const double lu[4] = {h, h, 0, 0}, lf[4] = {0.5, 0.5, 0.5, -0.5};
    memcpy(np[8], ru, sizeof ru);
    memcpy(np[9], rf, sizeof rf);
    memcpy(np[10], rf, sizeof rf);
    memcpy(np[12], lu, sizeof lu);
    memcpy(np[13], lf, sizeof lf);
    memcpy(np[14], lf, sizeof lf);
}

/* Native MVN quaternions of a posed body: project frames R_s (in B) under
 * attitude R_IB give R(q_native) = R_IB R_s C_s^T (model.md 2).  Segments
 * not mapped to the project keep whatever q holds. */
static void pose_to_native(const double a[SK_NDOF], const double RIB[9],
                           double q[SK_NXSENS][4])
{
    sk_pose p;
    sk_forward(a, 1.0, &p);
    for (int s = 0; s < SK_NSEG; s++) {
        double C[9], T[9], N[9];
        sk_zero_frame(s, C);
        qt_mat_mul(RIB, p.R[s], T);
        qt_mat_mult(T, C, N);
        qt_from_R(N, q[sk_xsens_index(s)]);
    }
}

/* Encode native quaternions as a file of MVNX version `v` would store
 * them: v3 arm chain q = q_native (x) q_npose.  Each quaternion also gets
 * a random sign and a norm off by up to 1e-4 (the reader normalises). */
static void encode(int v, double np[SK_NXSENS][4], double q[SK_NXSENS][4],
                   unsigned long long *s)
{
    for (int i = 0; i < SK_NXSENS; i++) {
        if (v == 3 && jt_is_arm_chain(i)) {
            double r[4];
            qt_mul(q[i], np[i], r);
            memcpy(q[i], r, sizeof r);
        }
        double f = (th_urand(s) < 0 ? -1 : 1) * (1 + 1e-4 * th_urand(s));
        for (int c = 0; c < 4; c++)
            q[i][c] *= f;
    }
}

/* Mirror partner of each MVN segment (xsens.md 1.7). */
static const int xs_partner[SK_NXSENS] = {0,  1,  2,  3,  4,  5,  6,  11,
                                          12, 13, 14, 7,  8,  9,  10, 19,
                                          20, 21, 22, 15, 16, 17, 18};

static double max_diff(const double *a, const double *b, int n)
{
    double w = 0;
    for (int k = 0; k < n; k++)
        if (fabs(a[k] - b[k]) > w)
            w = fabs(a[k] - b[k]);
    return w;
}

/* random poses -> FK -> Xsens quaternions (v3, v4) -> jt_angles: the same
 * 45 angles; mirrored poses (sk_mirror) too; and the geometric mirror of
 * the native quaternions (reflection y -> -y of the world, left and right
 * swapped) gives the mirror-rule angles (model.md 6). */
static void test_roundtrip(th_state *t)
{
    unsigned long long seed = 0x243F6A8885A308D3ULL;
    double np[SK_NXSENS][4];
    synthetic_npose(np);
    jt_xsens x3, x4;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, jt_xsens_init(&x3, 3, &np[0][0], NULL, NULL, &e), 0);
    TH_EQ(t, jt_xsens_init(&x4, 4, NULL, NULL, NULL, &e), 0);
    double worst[3] = {0, 0, 0}; /* plain, sk_mirror, geometric mirror */
    for (int trial = 0; trial < 1000; trial++) {
        double a[SK_NDOF], m[SK_NDOF], b[SK_NDOF], qa[4], RIB[9];
        random_pose(&seed, a);
        sk_mirror(a, m);
        th_random_quat(&seed, qa);
        qt_to_R(qa, RIB);
        for (int v = 3; v <= 4; v++) {
            const jt_xsens *x = v == 3 ? &x3 : &x4;
            double q[SK_NXSENS][4], qm[SK_NXSENS][4], qg[SK_NXSENS][4];
            for (int i = 0; i < SK_NXSENS; i++) { /* unmapped: random */
                th_random_quat(&seed, q[i]);
                th_random_quat(&seed, qm[i]);
            }
            pose_to_native(a, RIB, q);
            pose_to_native(m, RIB, qm);
            /* P R(q) P with P = diag(1, -1, 1) is (w, -x, y, -z) */
            for (int i = 0; i < SK_NXSENS; i++) {
                const double *src = q[xs_partner[i]];
                qg[i][0] = src[0], qg[i][1] = -src[1];
                qg[i][2] = src[2], qg[i][3] = -src[3];
            }
            encode(v, np, q, &seed);
            encode(v, np, qm, &seed);
            encode(v, np, qg, &seed);
            jt_angles(x, &q[0][0], 1, b);
            double d = max_diff(a, b, SK_NDOF);
            worst[0] = fmax(worst[0], d);
            jt_angles(x, &qm[0][0], 1, b);
            worst[1] = fmax(worst[1], max_diff(m, b, SK_NDOF));
            jt_angles(x, &qg[0][0], 1, b);
            worst[2] = fmax(worst[2], max_diff(m, b, SK_NDOF));
        }
    }
    printf("roundtrip: worst |error| %.2e (pose) %.2e (mirror rule) %.2e "
           "(geometric mirror) rad\n", worst[0], worst[1], worst[2]);
    TH_CHECK(t, worst[0] < 1e-9);
    TH_CHECK(t, worst[1] < 1e-9);
    TH_CHECK(t, worst[2] < 1e-9);
}

/* The v3 encoding really matters: decoding a v3 file as v4 is wrong on
 * the arm DOFs (and only there). */
static void test_v3_arms_differ(th_state *t)
{
    unsigned long long seed = 7;
    double np[SK_NXSENS][4], q[SK_NXSENS][4], a[SK_NDOF], b[SK_NDOF];
    double I[9];
    synthetic_npose(np);
    qt_identity(I);
    random_pose(&seed, a);
    for (int i = 0; i < SK_NXSENS; i++)
        th_random_quat(&seed, q[i]);
    pose_to_native(a, I, q);
    encode(3, np, q, &seed);
    jt_xsens x4;
    bf_err e;
    bf_err_clear(&e);
    jt_xsens_init(&x4, 4, NULL, NULL, NULL, &e);
    jt_angles(&x4, &q[0][0], 1, b);
    double arm = 0, rest = 0;
    for (int k = 0; k < SK_NDOF; k++) {
        int j = k / 3;
        int is_arm = j >= SK_R_SHOULDER && j <= SK_L_WRIST;
        double d = fabs(remainder(a[k] - b[k], 2 * BF_PI));
        if (is_arm)
            arm = fmax(arm, d);
        else
            rest = fmax(rest, d);
    }
    TH_CHECK(t, arm > 0.1);
    TH_CHECK(t, rest < 1e-9);
}

/* A DOF turning through +-pi comes out unwrapped, equal to the input. */
static void test_unwrap_sequence(th_state *t)
{
    enum { N = 400 };
    double *q = bf_malloc(sizeof(double) * N * SK_NXSENS * 4);
    double *ang = bf_malloc(sizeof(double) * SK_NDOF * N);
    double base[SK_NDOF], I[9], np[SK_NXSENS][4];
    unsigned long long seed = 99;
    sk_box_pose(base);
    synthetic_npose(np);
    qt_identity(I);
    jt_xsens x3;
    bf_err e;
    bf_err_clear(&e);
    jt_xsens_init(&x3, 3, &np[0][0], NULL, NULL, &e);
    for (int f = 0; f < N; f++) {
        double a[SK_NDOF];
        memcpy(a, base, sizeof a);
        a[3 * SK_R_SHOULDER + 2] = -1.5 + 0.03 * f; /* psi: -1.5 .. 10.5 */
        a[3 * SK_L_ELBOW] = 2.0 - 0.025 * f;         /* phi: 2 .. -8 */
        double (*qf)[4] = (double (*)[4])(q + (size_t)f * SK_NXSENS * 4);
        for (int i = 0; i < SK_NXSENS; i++)
            th_random_quat(&seed, qf[i]);
        pose_to_native(a, I, qf);
        encode(3, np, qf, &seed);
    }
    jt_angles(&x3, q, N, ang);
    double w = 0;
    for (int f = 0; f < N; f++) {
        w = fmax(w, fabs(ang[(3 * SK_R_SHOULDER + 2) * N + f] - (-1.5 + 0.03 * f)));
        w = fmax(w, fabs(ang[(3 * SK_L_ELBOW) * N + f] - (2.0 - 0.025 * f)));
        w = fmax(w, fabs(ang[(3 * SK_LUMBAR) * N + f] - base[3 * SK_LUMBAR]));
    }
    TH_CHECK(t, w < 1e-9);
    free(q);
    free(ang);
}

static double dot4(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

/* Recording of a pure attitude motion: the pelvis native quaternion of
 * q_IB(t) for every frame (other segments identity). */
static void attitude_recording(const double *qib, size_t n, double *q)
{
    double C[9], qc[4], cc[4];
    sk_zero_frame(SK_PELVIS, C);
    qt_from_R(C, qc);
    qt_conj(qc, cc);
    for (size_t f = 0; f < n; f++) {
        double *qf = q + f * SK_NXSENS * 4;
        for (int i = 0; i < SK_NXSENS; i++)
            qf[4 * i] = 1, qf[4 * i + 1] = qf[4 * i + 2] = qf[4 * i + 3] = 0;
        qt_mul(qib + 4 * f, cc, qf); /* q_native = q_IB conj(q(C)) */
        if (f % 3 == 1)              /* the file's sign is arbitrary */
            for (int c = 0; c < 4; c++)
                qf[c] = -qf[c];
    }
}

/* Constant spin at rate W about a fixed inertial axis, from a tilted
 * start attitude, on a jittered time grid (like MVN's integer-ms
 * timestamps): yaw rate = W a_z and body rate = W R0^T a at every frame
 * to 1e-6 rad/s; for a vertical axis the heading, wrapping past +-pi many
 * times, comes out unwrapped and equal to heading0 + W t. */
static void spin_case(th_state *t, const double axis_in[3], double W,
                      double *worst_yaw, double *worst_w, double *worst_head)
{
    enum { N = 2400 };
    double *tt = bf_malloc(N * sizeof *tt), *qib = bf_malloc(4 * N * sizeof *qib);
    double *q = bf_malloc(sizeof(double) * N * SK_NXSENS * 4);
    double *att = bf_malloc(4 * N * sizeof *att), *w = bf_malloc(3 * N * sizeof *w);
    double *yaw = bf_malloc(N * sizeof *yaw), *head = bf_malloc(N * sizeof *head);
    unsigned char *ok = bf_malloc(N);
    unsigned long long seed = 1234;
    double a[3], q0[4], R0[9], wb[3];
    double n = sqrt(qt_dot(axis_in, axis_in));
    for (int c = 0; c < 3; c++)
        a[c] = axis_in[c] / n;
    /* belly-to-earth-ish start: Z (head) horizontal, then tilted 20 deg */
    double ax1[3] = {0, 1, 0}, ax2[3] = {0.3, -0.5, 0.8}, p[4], r[4];
    qt_from_axis_angle(ax1, BF_PI / 2, p);
    n = sqrt(qt_dot(ax2, ax2));
    for (int c = 0; c < 3; c++)
        ax2[c] /= n;
    qt_from_axis_angle(ax2, 20 * BF_DEG, r);
    qt_mul(r, p, q0);
    qt_to_R(q0, R0);
    qt_mat_tvec(R0, a, wb);
    for (int f = 0; f < N; f++) {
        tt[f] = f / 240.0 + 0.0015 * th_urand(&seed);
        double s[4];
        qt_from_axis_angle(a, W * tt[f], s);
        qt_mul(s, q0, qib + 4 * f);
    }
    attitude_recording(qib, N, q);
    jt_xsens x4;
    bf_err e;
    bf_err_clear(&e);
    jt_xsens_init(&x4, 4, NULL, NULL, NULL, &e);
    jt_attitude(&x4, q, N, att);
    TH_EQ(t, jt_body_rates(att, tt, N, w, &e), 0);
    jt_yaw_rate(att, w, N, yaw);
    jt_heading(att, N, 10 * BF_DEG, head, ok);
    double Rq[9];
    qt_to_R(att, Rq);
    double h0 = atan2(Rq[5], Rq[2]);
    int all_ok = 1, sign_cont = 1;
    for (int f = 0; f < N; f++) {
        *worst_yaw = fmax(*worst_yaw, fabs(yaw[f] - W * a[2]));
        for (int c = 0; c < 3; c++)
            *worst_w = fmax(*worst_w, fabs(w[3 * f + c] - W * wb[c]));
        if (a[2] == 1)
            *worst_head = fmax(*worst_head, fabs(head[f] - (h0 + W * (tt[f] - tt[0]))));
        all_ok &= ok[f];
        if (f)
            sign_cont &= dot4(att + 4 * f, att + 4 * (f - 1)) > 0;
    }
    TH_CHECK(t, all_ok);
    TH_CHECK(t, sign_cont);
    free(tt), free(qib), free(q), free(att), free(w), free(yaw), free(head),
        free(ok);
}

static void test_constant_spin(th_state *t)
{
    double wy = 0, ww = 0, wh = 0;
    const double vertical[3] = {0, 0, 1}, tilted[3] = {0.4, -0.3, 0.85};
    const double down[3] = {0, 0, -1};
    spin_case(t, vertical, 1.3, &wy, &ww, &wh);  /* 10 s: 13 rad, 2 turns */
    spin_case(t, vertical, -2.1, &wy, &ww, &wh); /* clockwise */
    spin_case(t, tilted, 0.9, &wy, &ww, &wh);
    spin_case(t, down, 0.5, &wy, &ww, &wh);
    printf("constant spin: worst yaw-rate error %.2e rad/s, body-rate %.2e "
           "rad/s, heading %.2e rad\n", wy, ww, wh);
    TH_CHECK(t, wy < 1e-6);
    TH_CHECK(t, ww < 1e-6);
    TH_CHECK(t, wh < 1e-9);
}

/* Smooth, non-constant yaw motion psi(t) = A sin(f t): the rate error
 * falls as dt^2 (second-order method). */
static double sine_yaw_error(double rate_hz)
{
    size_t n = (size_t)(4 * rate_hz) + 1;
    double *tt = bf_malloc(n * sizeof *tt), *att = bf_malloc(4 * n * sizeof *att);
    double *w = bf_malloc(3 * n * sizeof *w), *yaw = bf_malloc(n * sizeof *yaw);
    const double A = 1.5, f = 2.0, z[3] = {0, 0, 1};
    for (size_t i = 0; i < n; i++) {
        tt[i] = i / rate_hz;
        qt_from_axis_angle(z, A * sin(f * tt[i]), att + 4 * i);
    }
    bf_err e;
    bf_err_clear(&e);
    jt_body_rates(att, tt, n, w, &e);
    jt_yaw_rate(att, w, n, yaw);
    double worst = 0;
    for (size_t i = 0; i < n; i++)
        worst = fmax(worst, fabs(yaw[i] - A * f * cos(f * tt[i])));
    free(tt), free(att), free(w), free(yaw);
    return worst;
}

static void test_rate_order(th_state *t)
{
    double e60 = sine_yaw_error(60), e240 = sine_yaw_error(240);
    printf("sine yaw: max rate error %.2e rad/s at 60 Hz, %.2e at 240 Hz "
           "(ratio %.1f, 16 = second order)\n", e60, e240, e60 / e240);
    TH_CHECK(t, e60 / e240 > 12);
    TH_CHECK(t, e240 < 1e-3);
}

/* Z near vertical: the sagittal-plane direction takes over and is
 * flagged; pitching up through the vertical keeps the heading. */
static void test_heading_vertical(th_state *t)
{
    enum { N = 181 };
    double att[4 * N], head[N];
    unsigned char ok[N];
    /* belly-to-earth, head north (X east, Y down, Z north), turned to
     * heading 40 deg, then pitched head-up about the body X axis by
     * 0..180 deg (through the vertical at 90) */
    static const double B2E[9] = {0, 0, 1, -1, 0, 0, 0, -1, 0};
    double yaw4[4], b2e[4], z[3] = {0, 0, 1};
    qt_from_axis_angle(z, 40 * BF_DEG, yaw4);
    qt_from_R(B2E, b2e);
    for (int i = 0; i < N; i++) {
        double lx[3] = {1, 0, 0}, p[4], r[4];
        qt_from_axis_angle(lx, i * BF_DEG, p);
        qt_mul(b2e, p, r);
        qt_mul(yaw4, r, att + 4 * i);
    }
    jt_heading(att, N, 9.5 * BF_DEG, head, ok);
    int n_flag = 0;
    double w_before = 0;
    for (int i = 0; i < N; i++) {
        n_flag += !ok[i];
        if (i <= 80)
            w_before = fmax(w_before, fabs(head[i] - 40 * BF_DEG));
    }
    TH_NEAR(t, w_before, 0, 1e-12);
    TH_EQ(t, ok[80], 1);
    TH_EQ(t, ok[85], 0);
    TH_EQ(t, ok[90], 0);
    TH_EQ(t, ok[100], 1);
    TH_EQ(t, n_flag, 19); /* 81..99 deg: within 9.5 deg of vertical */
    TH_NEAR(t, head[90], 40 * BF_DEG, 1e-12);
    /* past the vertical the head points backward: heading 40 + 180 */
    TH_NEAR(t, remainder(head[100] - 220 * BF_DEG, 2 * BF_PI), 0, 1e-12);
}

static void test_configurations(th_state *t)
{
    unsigned char av[SK_NSEG], dv[SK_NDOF];
    TH_EQ(t, jt_config_segments("FullBody", av), 0);
    TH_EQ(t, jt_dof_valid(av, dv), 45);
    TH_EQ(t, jt_config_segments(NULL, av), 0);
    TH_EQ(t, jt_dof_valid(av, dv), 45);
    TH_EQ(t, jt_config_segments("UpperBody", av), 0);
    TH_EQ(t, jt_dof_valid(av, dv), 27);
    TH_EQ(t, dv[3 * SK_R_HIP], 0);
    TH_EQ(t, dv[3 * SK_L_ANKLE + 2], 0);
    TH_EQ(t, dv[3 * SK_R_WRIST], 1);
    TH_EQ(t, dv[3 * SK_LUMBAR], 1);
    TH_EQ(t, jt_config_segments("Upper Body No-Hands", av), 0);
    TH_EQ(t, jt_dof_valid(av, dv), 21);
    TH_EQ(t, jt_config_segments("LowerBody", av), 0);
    TH_EQ(t, jt_dof_valid(av, dv), 18);
    TH_EQ(t, dv[3 * SK_R_KNEE], 1);
    TH_EQ(t, dv[3 * SK_NECK], 0);
    TH_EQ(t, jt_config_segments("FullBodyWithProps", av), -1);
    TH_EQ(t, jt_config_segments("Arms", av), -1);
}

static void test_bad_input(th_state *t)
{
    double q[2 * SK_NXSENS * 4], np[SK_NXSENS][4];
    bf_err e;
    jt_xsens x;
    for (int i = 0; i < 2 * SK_NXSENS; i++)
        q[4 * i] = 1, q[4 * i + 1] = q[4 * i + 2] = q[4 * i + 3] = 0;
    bf_err_clear(&e);
    TH_EQ(t, jt_check_quaternions(q, 2, 1e-3, "/xsens/orientation", &e), 0);
    q[4 * (SK_NXSENS + 9) + 2] = NAN;
    TH_EQ(t, jt_check_quaternions(q, 2, 1e-3, "/xsens/orientation", &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "frame 1") && strstr(e.msg, "RightForeArm") &&
                    strstr(e.msg, "/xsens/orientation"));
    q[4 * (SK_NXSENS + 9) + 2] = 0.5;
    bf_err_clear(&e);
    TH_EQ(t, jt_check_quaternions(q, 2, 1e-3, "/xsens/orientation", &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "norm") != NULL);

    bf_err_clear(&e);
    TH_EQ(t, jt_xsens_init(&x, 3, NULL, NULL, NULL, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "npose") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, jt_xsens_init(&x, 2, NULL, NULL, NULL, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "version 2") != NULL);
    synthetic_npose(np);
    np[13][1] = 3;
    bf_err_clear(&e);
    TH_EQ(t, jt_xsens_init(&x, 3, &np[0][0], NULL, NULL, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "LeftForeArm") && strstr(e.msg, "npose"));

    double att[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, w[9];
    double tt[3] = {0, 0.01, 0.01};
    bf_err_clear(&e);
    TH_EQ(t, jt_body_rates(att, tt, 3, w, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "frame 2") != NULL);
    tt[2] = NAN;
    bf_err_clear(&e);
    TH_EQ(t, jt_body_rates(att, tt, 3, w, &e), BF_EX_DATAERR);
    bf_err_clear(&e);
    TH_EQ(t, jt_body_rates(att, tt, 1, w, &e), 0); /* one frame: w = 0 */
    TH_NEAR(t, w[0] + w[1] + w[2], 0, 0);

    jt_mvn_tree tr;
    const char *lab[1] = {"jRightKnee"}, *c1[1] = {"RightUpperLeg/jRightKnee"},
               *c2[1] = {"RightShin/jRightKnee"};
    bf_err_clear(&e);
    TH_EQ(t, jt_mvn_tree_init(&tr, 1, lab, c1, c2, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "RightShin") != NULL);
    const char *bad[1] = {"jRightTail"};
    bf_err_clear(&e);
    TH_EQ(t, jt_mvn_tree_from_labels(&tr, 1, bad, &e), BF_EX_DATAERR);
}

/* The joint tree from labels equals the default, also with MVN 4.x names;
 * sign patterns of xsens.md 6.3. */
static void test_mvn_tree(th_state *t)
{
    jt_mvn_tree d, l;
    bf_err e;
    bf_err_clear(&e);
    jt_mvn_tree_default(&d);
    const char *labels[22] = {
        "jL5S1", "jL4L3", "jL1T12", "jT9T8", "jT1C7", "jC1Head",
        "jRightC7Shoulder", "jRightShoulder", "jRightElbow", "jRightWrist",
        "jLeftC7Shoulder", "jLeftShoulder", "jLeftElbow", "jLeftWrist",
        "jRightHip", "jRightKnee", "jRightAnkle", "jRightBallFoot",
        "jLeftHip", "jLeftKnee", "jLeftAnkle", "jLeftBallFoot"};
    TH_EQ(t, jt_mvn_tree_from_labels(&l, 22, labels, &e), 0);
    int same = 1;
    for (int j = 0; j < 22; j++)
        same &= d.parent[j] == l.parent[j] && d.child[j] == l.child[j] &&
                !memcmp(d.sign[j], l.sign[j], sizeof d.sign[j]);
    TH_CHECK(t, same);
    TH_EQ(t, d.parent[7], 7);  /* jRightShoulder: RightShoulder -> */
    TH_EQ(t, d.child[7], 8);   /* RightUpperArm */
    TH_EQ(t, d.parent[18], 0); /* jLeftHip: Pelvis -> LeftUpperLeg */
    TH_EQ(t, d.child[18], 19);
    double s[3];
    jt_mvn_signs("jT9T8", s);
    TH_CHECK(t, s[0] == 1 && s[1] == 1 && s[2] == -1);
    jt_mvn_signs("jRightKnee", s);
    TH_CHECK(t, s[0] == -1 && s[1] == 1 && s[2] == -1);
    jt_mvn_signs("jLeftElbow", s);
    TH_CHECK(t, s[0] == 1 && s[1] == -1 && s[2] == 1);
    TH_EQ(t, jt_xsens_segment("RightUpperArm/jRightElbow"), 8);
    TH_EQ(t, jt_xsens_segment("LeftToe"), 22);
    TH_EQ(t, jt_xsens_segment("Right"), -1);
}

/* A knee flexed by 30 deg (shank rotated backward about the lateral axis,
 * native +y) reads as +30 flexion (z) in MVN's convention, both sides. */
static void test_mvn_knee_sign(th_state *t)
{
    double q[SK_NXSENS][4], y[3] = {0, 1, 0}, deg[66];
    for (int i = 0; i < SK_NXSENS; i++)
        q[i][0] = 1, q[i][1] = q[i][2] = q[i][3] = 0;
    qt_from_axis_angle(y, 30 * BF_DEG, q[16]); /* RightLowerLeg */
    qt_from_axis_angle(y, 30 * BF_DEG, q[20]); /* LeftLowerLeg */
    memcpy(q[17], q[16], sizeof q[16]);        /* feet follow */
    memcpy(q[21], q[20], sizeof q[20]);
    jt_xsens x;
    bf_err e;
    bf_err_clear(&e);
    jt_xsens_init(&x, 4, &q[0][0], &q[0][0], &q[0][0], &e); /* to_isb = 1 */
    jt_mvn_tree tr;
    jt_mvn_tree_default(&tr);
    jt_mvn_joint_angles(&x, &tr, &q[0][0], JT_ZXY, deg);
    TH_NEAR(t, deg[3 * 15 + 2], 30, 1e-12); /* jRightKnee z */
    TH_NEAR(t, deg[3 * 19 + 2], 30, 1e-12); /* jLeftKnee z */
    TH_NEAR(t, deg[3 * 15] + deg[3 * 15 + 1], 0, 1e-12);
    TH_NEAR(t, deg[3 * 16 + 2], 0, 1e-12); /* ankle unchanged */
}

/* --- real sample files (tests/data/mvnx) ------------------------------- */

typedef struct rec {
    size_t n, cap, nj;
    double *q;  /* n x 23 x 4 */
    double *ja; /* n x nj x 3, deg */
} rec;

static int collect(void *ctx, const mvnx_header *h, const mvnx_frame *f,
                   bf_err *e)
{
    rec *r = ctx;
    if (h->n_segments != SK_NXSENS)
        return bf_fail(e, BF_EX_DATAERR, "%d segments", h->n_segments);
    if (r->n == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 64;
        r->q = bf_realloc(r->q, r->cap * SK_NXSENS * 4 * sizeof *r->q);
        r->ja = bf_realloc(r->ja, r->cap * JT_NMVN_MAX * 3 * sizeof *r->ja);
    }
    memcpy(r->q + r->n * SK_NXSENS * 4, f->orientation,
           SK_NXSENS * 4 * sizeof *r->q);
    r->nj = f->joint_angle ? (size_t)h->n_joints : 0;
    if (r->nj)
        memcpy(r->ja + r->n * r->nj * 3, f->joint_angle,
               r->nj * 3 * sizeof *r->ja);
    r->n++;
    return 0;
}

/* Read a sample file and build its encoding; 0 on success. */
static int load(th_state *t, const char *name, mvnx_header *h, rec *r,
                jt_xsens *x)
{
    char path[512];
    bf_err e;
    bf_err_clear(&e);
    memset(r, 0, sizeof *r);
    int rc = mvnx_read(th_data(path, sizeof path, name), NULL, h, collect, r,
                       &e);
    if (rc) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        TH_CHECK(t, rc == 0);
        return rc;
    }
    const mvnx_calib *np = mvnx_find_calib(h, "npose");
    const mvnx_calib *tp = mvnx_find_calib(h, "tpose");
    const mvnx_calib *ti = mvnx_find_calib(h, "tpose-isb");
    rc = jt_xsens_init(x, h->version, np ? np->orientation : NULL,
                       h->version == 4 && tp ? tp->orientation : NULL,
                       ti ? ti->orientation : NULL, &e);
    TH_EQ(t, rc, 0);
    TH_CHECK(t, x->has_isb);
    return rc;
}

static void unload(mvnx_header *h, rec *r)
{
    mvnx_header_free(h);
    free(r->q);
    free(r->ja);
}

/* Rotation angle (rad) of a rotation matrix. */
static double rot_angle(const double R[9])
{
    double c = 0.5 * (R[0] + R[4] + R[8] - 1);
    return acos(fmax(-1, fmin(1, c)));
}

/* xsens.md 6.3 on a real file: MVN's stored jointAngle recomputed from the
 * segment quaternions to 0.02 deg, every frame and joint.  Then a
 * convention-free cross-check of the 45-DOF path against MVN's stored
 * values: for joints between the same two segments whose ISB offsets are
 * equal (hips, knees, ankles, wrists), R_joint and MVN's relative rotation
 * are similar matrices, so their rotation angles agree. */
static double real_file(th_state *t, const char *name, size_t want_frames,
                        double *cross)
{
    mvnx_header h;
    rec r;
    jt_xsens x;
    double worst = -1;
    *cross = -1;
    if (load(t, name, &h, &r, &x))
        goto done;
    TH_EQ(t, r.n, want_frames);
    TH_EQ(t, r.nj, 22);
    jt_mvn_tree tr;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, jt_mvn_tree_from_labels(&tr, (size_t)h.n_joints,
                                     (const char *const *)h.joint_labels, &e),
          0);
    double *ang = bf_malloc(SK_NDOF * r.n * sizeof *ang);
    jt_angles(&x, r.q, r.n, ang);
    /* MVN joint index -> project joint with the same two segments */
    static const struct { int mvn, sk; } same[] = {
        {9, SK_R_WRIST}, {13, SK_L_WRIST}, {14, SK_R_HIP}, {15, SK_R_KNEE},
        {16, SK_R_ANKLE}, {18, SK_L_HIP}, {19, SK_L_KNEE}, {20, SK_L_ANKLE}};
    worst = 0;
    *cross = 0;
    for (size_t f = 0; f < r.n; f++) {
        double deg[3 * JT_NMVN_MAX];
        jt_mvn_joint_angles(&x, &tr, r.q + f * SK_NXSENS * 4, JT_ZXY, deg);
        const double *ref = r.ja + f * r.nj * 3;
        for (size_t k = 0; k < 3 * r.nj; k++)
            worst = fmax(worst, fabs(remainder(deg[k] - ref[k], 360)));
        for (size_t i = 0; i < BF_LEN(same); i++) {
            const double *m = ref + 3 * same[i].mvn;
            const double *sg = tr.sign[same[i].mvn];
            double Rz[9], Rx[9], Ry[9], T[9], Rm[9], Rj[9], a[3];
            qt_rz(sg[2] * m[2] * BF_DEG, Rz);
            qt_rx(sg[0] * m[0] * BF_DEG, Rx);
            qt_ry(sg[1] * m[1] * BF_DEG, Ry);
            qt_mat_mul(Rz, Rx, T);
            qt_mat_mul(T, Ry, Rm);
            for (int c = 0; c < 3; c++)
                a[c] = ang[(size_t)(3 * same[i].sk + c) * r.n + f];
            sk_euler_to_R(a, Rj);
            *cross = fmax(*cross, fabs(rot_angle(Rj) - rot_angle(Rm)) / BF_DEG);
        }
    }
    free(ang);
    printf("%s: %zu frames, MVN jointAngle reproduced to %.4f deg; 45-DOF "
           "joint rotation angles agree with MVN's to %.4f deg\n",
           name, r.n, worst, *cross);
done:
    unload(&h, &r);
    return worst;
}

static void test_real_files(th_state *t)
{
    double c3, c4;
    double w3 = real_file(t, "mvnx/fullbody_v3_240hz_4frames.mvnx", 4, &c3);
    double w4 = real_file(t, "mvnx/upperbody_v4_60hz.mvnx", 112, &c4);
    TH_CHECK(t, w3 >= 0 && w3 < 0.02);
    TH_CHECK(t, w4 >= 0 && w4 < 0.02);
    TH_CHECK(t, c3 >= 0 && c3 < 0.02);
    TH_CHECK(t, c4 >= 0 && c4 < 0.02);
}

/* Known stored value (tests/data/mvnx/README.md): v3 frame 2 jRightKnee
 * = (2.528243, -10.207265, 3.179121) deg; the v3 `npose` arm offsets equal
 * the v4 conj(tpose) (x) tpose-isb offsets (model.md 2, xsens.md 1.6):
 * both files describe the same native -> ISB arm axes; npose is identity
 * off the arm chain; the UpperBody file is a partial recording. */
static void test_real_constants(th_state *t)
{
    mvnx_header h3, h4;
    rec r3, r4;
    jt_xsens x3, x4;
    if (load(t, "mvnx/fullbody_v3_240hz_4frames.mvnx", &h3, &r3, &x3)) {
        unload(&h3, &r3);
        return;
    }
    if (load(t, "mvnx/upperbody_v4_60hz.mvnx", &h4, &r4, &x4)) {
        unload(&h3, &r3);
        unload(&h4, &r4);
        return;
    }
    jt_mvn_tree tr;
    jt_mvn_tree_default(&tr);
    double deg[3 * JT_NMVN_MAX];
    jt_mvn_joint_angles(&x3, &tr, r3.q + 2 * SK_NXSENS * 4, JT_ZXY, deg);
    TH_NEAR(t, deg[3 * 15], 2.528243, 0.02);
    TH_NEAR(t, deg[3 * 15 + 1], -10.207265, 0.02);
    TH_NEAR(t, deg[3 * 15 + 2], 3.179121, 0.02);
    double worst_arm = 0, worst_rest = 0;
    for (int i = 0; i < SK_NXSENS; i++) {
        /* v3: q_native = q conj(npose) -> offset native->ISB = npose */
        double off3[4], d;
        qt_conj(x3.to_native[i], off3);
        d = fabs(fabs(off3[0] * x4.to_isb[i][0] + off3[1] * x4.to_isb[i][1] +
                      off3[2] * x4.to_isb[i][2] + off3[3] * x4.to_isb[i][3]) - 1);
        worst_arm = fmax(worst_arm, d);
        const mvnx_calib *np = mvnx_find_calib(&h3, "npose");
        if (!jt_is_arm_chain(i) && np)
            worst_rest = fmax(worst_rest, 1 - fabs(np->orientation[4 * i]));
    }
    TH_CHECK(t, worst_arm < 1e-10); /* |dot| = 1: same rotation */
    TH_CHECK(t, worst_rest < 1e-10);
    unsigned char av[SK_NSEG], dv[SK_NDOF];
    TH_EQ(t, jt_config_segments(h4.configuration, av), 0);
    TH_EQ(t, jt_dof_valid(av, dv), 27);
    TH_EQ(t, jt_config_segments(h3.configuration, av), 0); /* absent */
    TH_EQ(t, jt_dof_valid(av, dv), 45);
    unload(&h3, &r3);
    unload(&h4, &r4);
}

/* --- recording generator for tests/euler_test.sh ----------------------- */

enum { GEN_N = 480, GEN_RATE = 240 };
#define GEN_SPIN 3.5 /* rad/s, counter-clockwise about the vertical */

/* The generated motion at time t (s): 45 angles (box pose + smooth
 * swings, every DOF moving) and the attitude q_IB (belly-to-earth, head
 * pitched up 10 deg, spinning at GEN_SPIN about the vertical). */
static void gen_motion(double t, double a[SK_NDOF], double qib[4])
{
    sk_box_pose(a);
    for (int k = 0; k < SK_NDOF; k++)
        a[k] += ((k % 3 == 1) ? 0.3 : 0.6) * sin((0.7 + 0.13 * k) * t + 0.4 * k);
    static const double B2E[9] = {0, 0, 1, -1, 0, 0, 0, -1, 0};
    double b2e[4], p[4], s[4], r[4], x[3] = {1, 0, 0}, z[3] = {0, 0, 1};
    qt_from_R(B2E, b2e);
    qt_from_axis_angle(x, 10 * BF_DEG, p);
    qt_from_axis_angle(z, GEN_SPIN * t, s);
    qt_mul(b2e, p, r);
    qt_mul(s, r, qib);
}

/* Write a full-body MVNX v4 recording of gen_motion (n frames sampled at
 * GEN_RATE Hz, with MVN-style integer-ms `time` stamps) and, unless
 * expected is NULL, the expected angles, one line per DOF (45 lines of n
 * values, rad). */
static int write_recording(const char *mvnx, const char *expected, long n)
{
    bf_err e;
    bf_err_clear(&e);
    mw_header h = {GEN_RATE, "synthetic", "test_joints --write-recording",
                   "", "FullBody"};
    mw_writer *w = NULL;
    double qid[SK_NXSENS][4], p[SK_NXSENS][3], np[SK_NXSENS][4];
    double *ang = bf_malloc(SK_NDOF * (size_t)n * sizeof *ang);
    for (int i = 0; i < SK_NXSENS; i++) {
        qid[i][0] = 1, qid[i][1] = qid[i][2] = qid[i][3] = 0;
        p[i][0] = p[i][1] = 0, p[i][2] = 1;
    }
    synthetic_npose(np); /* tpose-isb arm offsets (xsens.md 1.6) */
    if (mw_open(mvnx, &h, &w, &e) ||
        mw_calibration(w, "identity", &qid[0][0], &p[0][0], &e) ||
        mw_calibration(w, "tpose", &qid[0][0], &p[0][0], &e) ||
        mw_calibration(w, "tpose-isb", &np[0][0], &p[0][0], &e))
        goto fail;
    for (long f = 0; f < n; f++) {
        double tms = round(1000.0 * f / GEN_RATE), a[SK_NDOF], qib[4], R[9];
        double q[SK_NXSENS][4];
        gen_motion((double)f / GEN_RATE, a, qib);
        qt_to_R(qib, R);
        for (int i = 0; i < SK_NXSENS; i++) /* unmapped: identity */
            memcpy(q[i], qid[i], sizeof q[i]);
        pose_to_native(a, R, q);
        for (int k = 0; k < SK_NDOF; k++)
            ang[(size_t)k * (size_t)n + (size_t)f] = a[k];
        if (mw_frame(w, f, tms, &q[0][0], &p[0][0], &e))
            goto fail;
    }
    if (mw_close(w, &e)) {
        w = NULL;
        goto fail;
    }
    w = NULL;
    FILE *out = expected ? fopen(expected, "w") : NULL;
    if (!expected) {
        free(ang);
        return 0;
    }
    if (!out) {
        perror(expected);
        free(ang);
        return 1;
    }
    for (int k = 0; k < SK_NDOF; k++)
        for (long f = 0; f < n; f++)
            fprintf(out, "%.17g%c", ang[(size_t)k * (size_t)n + (size_t)f],
                    f + 1 < n ? ' ' : '\n');
    fclose(out);
    free(ang);
    return 0;
fail:
    fprintf(stderr, "test_joints: %s\n", e.msg);
    mw_abort(w);
    free(ang);
    return 1;
}

/* The generated recording through the text file (6-decimal quaternions,
 * integer-ms times) and the reader: angles within 1e-4 rad of the exact
 * ones, yaw rate within 2e-3 rad/s of GEN_SPIN (quantisation of the
 * quaternions, ~1e-6, divided by dt = 4 ms), mean yaw rate from the
 * heading to 1e-5.  Times are those of the sample grid, index / rate. */
static void test_generated_recording(th_state *t)
{
    char mv[512], ex[512];
    th_tmp(mv, sizeof mv, "test_joints_gen.mvnx");
    th_tmp(ex, sizeof ex, "test_joints_gen.txt");
    TH_EQ(t, write_recording(mv, ex, GEN_N), 0);
    mvnx_header h;
    rec r;
    memset(&r, 0, sizeof r);
    bf_err e;
    bf_err_clear(&e);
    int rc = mvnx_read(mv, NULL, &h, collect, &r, &e);
    TH_EQ(t, rc, 0);
    TH_EQ(t, r.n, GEN_N);
    if (rc || r.n != GEN_N) {
        unload(&h, &r);
        return;
    }
    jt_xsens x;
    TH_EQ(t, jt_xsens_init(&x, 4, NULL, NULL, NULL, &e), 0);
    double *ang = bf_malloc(SK_NDOF * GEN_N * sizeof *ang);
    double *att = bf_malloc(4 * GEN_N * sizeof *att), tt[GEN_N];
    double *w = bf_malloc(3 * GEN_N * sizeof *w), yaw[GEN_N], head[GEN_N];
    jt_angles(&x, r.q, GEN_N, ang);
    jt_attitude(&x, r.q, GEN_N, att);
    for (int f = 0; f < GEN_N; f++)
        tt[f] = (double)f / GEN_RATE;
    TH_EQ(t, jt_body_rates(att, tt, GEN_N, w, &e), 0);
    jt_yaw_rate(att, w, GEN_N, yaw);
    jt_heading(att, GEN_N, 10 * BF_DEG, head, NULL);
    FILE *in = fopen(ex, "r");
    TH_CHECK(t, in != NULL);
    double wa = 0, wy = 0, v;
    for (size_t k = 0; in && k < (size_t)SK_NDOF * GEN_N; k++) {
        if (fscanf(in, "%lf", &v) != 1) {
            TH_CHECK(t, 0);
            break;
        }
        wa = fmax(wa, fabs(v - ang[k]));
    }
    if (in)
        fclose(in);
    for (int f = 0; f < GEN_N; f++)
        wy = fmax(wy, fabs(yaw[f] - GEN_SPIN));
    double mean = (head[GEN_N - 1] - head[0]) / (tt[GEN_N - 1] - tt[0]);
    printf("generated MVNX (6 decimals): angles within %.2e rad, yaw rate "
           "within %.2e rad/s, mean yaw rate from heading %.7f rad/s (%.1f "
           "turns)\n", wa, wy, mean, (head[GEN_N - 1] - head[0]) / (2 * BF_PI));
    TH_CHECK(t, wa < 1e-4);
    TH_CHECK(t, wy < 2e-3);
    TH_NEAR(t, mean, GEN_SPIN, 1e-5);
    free(ang), free(att), free(w);
    unload(&h, &r);
}

int main(int argc, char **argv)
{
    /* tests/euler_test.sh and benchmarks: write a synthetic recording,
     * test_joints --write-recording MVNX EXPECTED|- [FRAMES] */
    if ((argc == 4 || argc == 5) && !strcmp(argv[1], "--write-recording")) {
        long n = argc == 5 ? strtol(argv[4], NULL, 10) : GEN_N;
        if (n < 1 || n > 10000000) {
            fprintf(stderr, "test_joints: FRAMES must be 1..1e7\n");
            return 64;
        }
        return write_recording(argv[2], strcmp(argv[3], "-") ? argv[3] : NULL,
                               n);
    }
    th_state t = TH_INIT("test_joints");
    TH_RUN(&t, test_roundtrip);
    TH_RUN(&t, test_v3_arms_differ);
    TH_RUN(&t, test_unwrap_sequence);
    TH_RUN(&t, test_constant_spin);
    TH_RUN(&t, test_rate_order);
    TH_RUN(&t, test_heading_vertical);
    TH_RUN(&t, test_configurations);
    TH_RUN(&t, test_bad_input);
    TH_RUN(&t, test_mvn_tree);
    TH_RUN(&t, test_mvn_knee_sign);
    TH_RUN(&t, test_real_files);
    TH_RUN(&t, test_real_constants);
    TH_RUN(&t, test_generated_recording);
    return th_done(&t);
}
