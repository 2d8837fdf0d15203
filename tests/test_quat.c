/* test_quat.c - quaternions and rotation matrices (lib/quat.c) against
 * their definitions: Hamilton's rules, the sandwich product, orthogonal
 * matrices of determinant 1, right-handed elementary rotations, Shepperd's
 * inverse on every branch, the matrix helpers against index formulas, and
 * the aliasing quat.h allows. */
#include "harness.h"
#include "bf.h"
#include "quat.h"

static double qdist(const double a[4], const double b[4])
{
    double d = 0;
    for (int i = 0; i < 4; i++)
        d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

static double mdist(const double A[9], const double B[9])
{
    double d = 0;
    for (int i = 0; i < 9; i++)
        d = fmax(d, fabs(A[i] - B[i]));
    return d;
}

/* Reference product: C_ij = sum_k A_ik B_kj. */
static void ref_mul(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            C[3 * i + j] = 0;
            for (int k = 0; k < 3; k++)
                C[3 * i + j] += A[3 * i + k] * B[3 * k + j];
        }
}

static void transpose(const double A[9], double T[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            T[3 * j + i] = A[3 * i + j];
}

static double det3(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) -
           A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

/* i j = k, j k = i, k i = j, i^2 = j^2 = k^2 = ijk = -1 (Hamilton). */
static void test_hamilton_rules(th_state *t)
{
    const double one[4] = {1, 0, 0, 0}, i[4] = {0, 1, 0, 0},
                 j[4] = {0, 0, 1, 0}, k[4] = {0, 0, 0, 1};
    const double m1[4] = {-1, 0, 0, 0};
    const double mi[4] = {0, -1, 0, 0}, mj[4] = {0, 0, -1, 0},
                 mk[4] = {0, 0, 0, -1};
    double r[4], r2[4];
    qt_mul(i, j, r);
    TH_NEAR(t, qdist(r, k), 0, 0);
    qt_mul(j, k, r);
    TH_NEAR(t, qdist(r, i), 0, 0);
    qt_mul(k, i, r);
    TH_NEAR(t, qdist(r, j), 0, 0);
    qt_mul(j, i, r); /* anticommuting */
    TH_NEAR(t, qdist(r, mk), 0, 0);
    qt_mul(k, j, r);
    TH_NEAR(t, qdist(r, mi), 0, 0);
    qt_mul(i, k, r);
    TH_NEAR(t, qdist(r, mj), 0, 0);
    const double *units[3] = {i, j, k};
    for (int u = 0; u < 3; u++) {
        qt_mul(units[u], units[u], r);
        TH_NEAR(t, qdist(r, m1), 0, 0);
        qt_mul(one, units[u], r);
        TH_NEAR(t, qdist(r, units[u]), 0, 0);
        qt_mul(units[u], one, r);
        TH_NEAR(t, qdist(r, units[u]), 0, 0);
    }
    qt_mul(i, j, r);
    qt_mul(r, k, r2);
    TH_NEAR(t, qdist(r2, m1), 0, 0);
}

/* Norm, conjugate, inverse, associativity, and aliasing of qt_mul. */
static void test_algebra(th_state *t)
{
    unsigned long long s = 7;
    double worst_assoc = 0, worst_norm = 0, worst_inv = 0, worst_alias = 0;
    for (int n = 0; n < 500; n++) {
        double a[4], b[4], c[4], ab[4], bc[4], l[4], r[4], ca[4], p[4];
        for (int i = 0; i < 4; i++)
            a[i] = 2 * th_urand(&s), b[i] = 2 * th_urand(&s), c[i] = th_urand(&s);
        qt_mul(a, b, ab);
        qt_mul(ab, c, l);
        qt_mul(b, c, bc);
        qt_mul(a, bc, r);
        worst_assoc = fmax(worst_assoc, qdist(l, r));
        /* |ab| = |a| |b| */
        worst_norm = fmax(worst_norm,
                          fabs(qt_norm(ab) - qt_norm(a) * qt_norm(b)));
        /* a conj(a) = |a|^2 */
        qt_conj(a, ca);
        qt_mul(a, ca, p);
        double n2 = qt_norm(a) * qt_norm(a);
        const double want[4] = {n2, 0, 0, 0};
        worst_inv = fmax(worst_inv, qdist(p, want));
        /* conj(ab) = conj(b) conj(a) */
        double cb[4], cab[4], q1[4];
        qt_conj(b, cb);
        qt_conj(ab, cab);
        qt_mul(cb, ca, q1);
        worst_inv = fmax(worst_inv, qdist(q1, cab));
        /* r may alias a or b */
        double x[4], y[4];
        memcpy(x, a, sizeof x);
        qt_mul(x, b, x);
        worst_alias = fmax(worst_alias, qdist(x, ab));
        memcpy(y, b, sizeof y);
        qt_mul(a, y, y);
        worst_alias = fmax(worst_alias, qdist(y, ab));
        memcpy(x, a, sizeof x);
        qt_conj(x, x);
        worst_alias = fmax(worst_alias, qdist(x, ca));
    }
    TH_CHECK(t, worst_assoc < 1e-14);
    TH_CHECK(t, worst_norm < 1e-14);
    TH_CHECK(t, worst_inv < 1e-14);
    TH_NEAR(t, worst_alias, 0, 0);
    const double q[4] = {1, -2, 3, -4}, cq[4] = {1, 2, -3, 4};
    double r[4];
    qt_conj(q, r);
    TH_NEAR(t, qdist(r, cq), 0, 0);
    TH_NEAR(t, qt_norm(q), sqrt(30.0), 1e-15);
    double z[4] = {0, 0, 0, 0}, v[4] = {3, 0, 4, 0};
    TH_NEAR(t, qt_normalize(z), 0, 0); /* zero is left alone */
    TH_NEAR(t, qdist(z, (double[4]){0, 0, 0, 0}), 0, 0);
    TH_NEAR(t, qt_normalize(v), 5, 1e-15);
    TH_NEAR(t, qdist(v, (double[4]){0.6, 0, 0.8, 0}), 0, 1e-16);
}

/* qt_to_R is the sandwich q (0, v) conj(q); it is orthogonal with det +1;
 * R(a b) = R(a) R(b); qt_rotate agrees and may alias. */
static void test_matrix_of_quaternion(th_state *t)
{
    unsigned long long s = 11;
    double worst_sand = 0, worst_orth = 0, worst_det = 0, worst_comp = 0,
           worst_rot = 0;
    for (int n = 0; n < 500; n++) {
        double q[4], b[4], R[9], Rt[9], RRt[9], I[9];
        th_random_quat(&s, q);
        th_random_quat(&s, b);
        qt_to_R(q, R);
        double v[3] = {th_urand(&s), th_urand(&s), th_urand(&s)};
        double pv[4] = {0, v[0], v[1], v[2]}, cq[4], tmp[4], sw[4], Rv[3];
        qt_conj(q, cq);
        qt_mul(q, pv, tmp);
        qt_mul(tmp, cq, sw);
        for (int i = 0; i < 3; i++) {
            Rv[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
            worst_sand = fmax(worst_sand, fabs(Rv[i] - sw[i + 1]));
        }
        worst_sand = fmax(worst_sand, fabs(sw[0]));
        transpose(R, Rt);
        ref_mul(R, Rt, RRt);
        qt_identity(I);
        worst_orth = fmax(worst_orth, mdist(RRt, I));
        worst_det = fmax(worst_det, fabs(det3(R) - 1));
        double ab[4], Rab[9], Rb[9], RRb[9];
        qt_mul(q, b, ab);
        qt_to_R(ab, Rab);
        qt_to_R(b, Rb);
        ref_mul(R, Rb, RRb);
        worst_comp = fmax(worst_comp, mdist(Rab, RRb));
        double r[3], w[3];
        qt_rotate(q, v, r);
        memcpy(w, v, sizeof w);
        qt_rotate(q, w, w); /* r may alias v */
        for (int i = 0; i < 3; i++)
            worst_rot = fmax(worst_rot, fmax(fabs(r[i] - Rv[i]),
                                              fabs(w[i] - Rv[i])));
    }
    printf("  quaternion -> matrix: sandwich %.1e, R R^T - I %.1e, det - 1 "
           "%.1e, R(ab) - R(a)R(b) %.1e\n", worst_sand, worst_orth,
           worst_det, worst_comp);
    TH_CHECK(t, worst_sand < 1e-14);
    TH_CHECK(t, worst_orth < 1e-14);
    TH_CHECK(t, worst_det < 1e-14);
    TH_CHECK(t, worst_comp < 1e-14);
    TH_CHECK(t, worst_rot < 1e-15);
}

/* Elementary rotations are right-handed (x -> y about z, y -> z about x,
 * z -> x about y), equal the quaternion of the same axis and angle, and
 * rotating an axis leaves it fixed. */
static void test_elementary_rotations(th_state *t)
{
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    const double *axes[3] = {ex, ey, ez};
    void (*rot[3])(double, double[9]) = {qt_rx, qt_ry, qt_rz};
    double R[9], v[3];
    qt_rz(BF_PI / 2, R);
    qt_mat_vec(R, ex, v);
    TH_NEAR(t, v[0], 0, 1e-15);
    TH_NEAR(t, v[1], 1, 1e-15);
    qt_rx(BF_PI / 2, R);
    qt_mat_vec(R, ey, v);
    TH_NEAR(t, v[1], 0, 1e-15);
    TH_NEAR(t, v[2], 1, 1e-15);
    qt_ry(BF_PI / 2, R);
    qt_mat_vec(R, ez, v);
    TH_NEAR(t, v[2], 0, 1e-15);
    TH_NEAR(t, v[0], 1, 1e-15);
    unsigned long long s = 3;
    double worst = 0;
    for (int n = 0; n < 200; n++) {
        double a = 3 * th_urand(&s), q[4], Rq[9];
        for (int k = 0; k < 3; k++) {
            rot[k](a, R);
            qt_from_axis_angle(axes[k], a, q);
            TH_NEAR(t, qt_norm(q), 1, 1e-15);
            qt_to_R(q, Rq);
            worst = fmax(worst, mdist(R, Rq));
            qt_mat_vec(R, axes[k], v);
            for (int i = 0; i < 3; i++)
                worst = fmax(worst, fabs(v[i] - axes[k][i]));
        }
    }
    TH_CHECK(t, worst < 1e-15);
    /* a general axis: a vector perpendicular to it turns by the angle,
     * with axis x v along the turn */
    double ax[3] = {1, 2, 2}, q[4], p[3] = {2, -1, 0}, r[3], c[3];
    for (int i = 0; i < 3; i++)
        ax[i] /= 3;
    qt_from_axis_angle(ax, 0.7, q);
    qt_rotate(q, p, r);
    qt_cross(p, r, c);
    TH_NEAR(t, qt_dot(p, r) / qt_dot(p, p), cos(0.7), 1e-15);
    TH_NEAR(t, qt_dot(c, ax) / qt_dot(p, p), sin(0.7), 1e-15);
    double id[9];
    qt_identity(id);
    TH_NEAR(t, mdist(id, (double[9]){1, 0, 0, 0, 1, 0, 0, 0, 1}), 0, 0);
}

/* qt_from_R inverts qt_to_R with w >= 0, on each of Shepperd's four
 * branches (the largest of w^2, x^2, y^2, z^2), and near 180 deg. */
static void test_from_matrix(th_state *t)
{
    unsigned long long s = 5;
    double worst = 0;
    int branch[4] = {0, 0, 0, 0};
    for (int n = 0; n < 2000; n++) {
        double q[4], R[9], p[4];
        th_random_quat(&s, q);
        if (n < 8) { /* 180 deg turns about the axes and near them */
            memset(q, 0, sizeof q);
            q[1 + n % 3] = 1;
            q[0] = n < 3 ? 0 : 1e-9;
            qt_normalize(q);
        }
        if (q[0] < 0)
            for (int i = 0; i < 4; i++)
                q[i] = -q[i];
        int big = 0;
        for (int i = 1; i < 4; i++)
            if (fabs(q[i]) > fabs(q[big]))
                big = i;
        branch[big]++;
        qt_to_R(q, R);
        qt_from_R(R, p);
        TH_CHECK(t, p[0] >= 0);
        /* q and -q are the same rotation (w = 0 exactly) */
        double d = qdist(p, q);
        if (q[0] == 0) {
            double mq[4] = {-q[0], -q[1], -q[2], -q[3]};
            d = fmin(d, qdist(p, mq));
        }
        worst = fmax(worst, d);
        TH_NEAR(t, qt_norm(p), 1, 1e-15);
    }
    printf("  matrix -> quaternion: worst %.1e over branches w %d x %d y %d "
           "z %d\n", worst, branch[0], branch[1], branch[2], branch[3]);
    TH_CHECK(t, worst < 1e-14);
    for (int b = 0; b < 4; b++)
        TH_CHECK(t, branch[b] > 100);
}

/* The matrix helpers against the index formulas. */
static void test_matrix_helpers(th_state *t)
{
    unsigned long long s = 13;
    double worst = 0;
    for (int n = 0; n < 200; n++) {
        double A[9], B[9], C[9], D[9], At[9], Bt[9], v[3], r[3], w[3];
        for (int i = 0; i < 9; i++)
            A[i] = th_urand(&s), B[i] = th_urand(&s);
        for (int i = 0; i < 3; i++)
            v[i] = th_urand(&s);
        transpose(A, At);
        transpose(B, Bt);
        qt_mat_mul(A, B, C);
        ref_mul(A, B, D);
        worst = fmax(worst, mdist(C, D));
        qt_mat_tmul(A, B, C);
        ref_mul(At, B, D);
        worst = fmax(worst, mdist(C, D));
        qt_mat_mult(A, B, C);
        ref_mul(A, Bt, D);
        worst = fmax(worst, mdist(C, D));
        qt_mat_vec(A, v, r);
        qt_mat_tvec(At, v, w);
        for (int i = 0; i < 3; i++) {
            double e = A[3 * i] * v[0] + A[3 * i + 1] * v[1] +
                       A[3 * i + 2] * v[2];
            worst = fmax(worst, fmax(fabs(r[i] - e), fabs(w[i] - e)));
        }
        /* cross product: orthogonal to both, |a x b|^2 = |a|^2|b|^2 -
         * (a.b)^2, a x b = -b x a, and r may alias a */
        double a[3] = {A[0], A[1], A[2]}, b[3] = {B[0], B[1], B[2]};
        double c[3], c2[3];
        qt_cross(a, b, c);
        qt_cross(b, a, c2);
        worst = fmax(worst, fabs(qt_dot(c, a)));
        worst = fmax(worst, fabs(qt_dot(c, b)));
        worst = fmax(worst, fabs(qt_dot(c, c) - qt_dot(a, a) * qt_dot(b, b) +
                                 qt_dot(a, b) * qt_dot(a, b)));
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(c[i] + c2[i]));
        qt_cross(a, b, a);
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(a[i] - c[i]));
    }
    TH_CHECK(t, worst < 1e-14);
    const double x[3] = {1, 0, 0}, y[3] = {0, 1, 0};
    double z[3];
    qt_cross(x, y, z);
    TH_NEAR(t, z[2], 1, 0); /* right-handed */
    TH_NEAR(t, qt_dot((double[3]){1, 2, 3}, (double[3]){4, -5, 6}), 12, 0);
}

int main(void)
{
    th_state t = TH_INIT("test_quat");
    TH_RUN(&t, test_hamilton_rules);
    TH_RUN(&t, test_algebra);
    TH_RUN(&t, test_matrix_of_quaternion);
    TH_RUN(&t, test_elementary_rotations);
    TH_RUN(&t, test_from_matrix);
    TH_RUN(&t, test_matrix_helpers);
    return th_done(&t);
}
