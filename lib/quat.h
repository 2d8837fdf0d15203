/*
 * quat.h - quaternions and 3x3 rotation matrices (prefix qt_).
 *
 * Quaternions are Hamilton, scalar first: q = (w, x, y, z), active
 * rotations, q_AB rotates a vector from frame B into frame A:
 * x_A = q_AB (x) x_B (x) conj(q_AB) (xsens.md 1.8).  Matrices are row-major
 * double[9], R[3*i + j] = R_(i+1)(j+1), and act on column vectors.
 * All functions are pure; outputs may not alias inputs unless stated.
 */
#ifndef BF_QUAT_H
#define BF_QUAT_H

/* r = a (x) b (Hamilton product).  r may alias a or b. */
void qt_mul(const double a[4], const double b[4], double r[4]);
/* r = conj(q). r may alias q. */
void qt_conj(const double q[4], double r[4]);
/* Euclidean norm of q. */
double qt_norm(const double q[4]);
/* Normalise q in place; returns the norm it had (0 leaves q unchanged). */
double qt_normalize(double q[4]);
/* Rotation matrix of unit quaternion q (xsens.md 1.8). */
void qt_to_R(const double q[4], double R[9]);
/* Unit quaternion of rotation matrix R, with w >= 0 (Shepperd's method). */
void qt_from_R(const double R[9], double q[4]);
/* Rotate vector v by q: r = q (x) v (x) conj(q).  r may alias v. */
void qt_rotate(const double q[4], const double v[3], double r[3]);
/* Quaternion of a rotation by angle (rad) about unit axis. */
void qt_from_axis_angle(const double axis[3], double angle, double q[4]);

/* Matrix helpers.  C = A B;  C = A^T B;  C = A B^T (C may not alias).
 * qt_mat_mul, qt_mat_vec, qt_mat_tvec, qt_dot and qt_cross are inline
 * (below): the dynamics' inner loop calls them. */
static inline void qt_mat_mul(const double A[9], const double B[9],
                              double C[9]);
void qt_mat_tmul(const double A[9], const double B[9], double C[9]);
void qt_mat_mult(const double A[9], const double B[9], double C[9]);
/* r = A v;  r = A^T v (r may not alias v). */
static inline void qt_mat_vec(const double A[9], const double v[3],
                              double r[3]);
static inline void qt_mat_tvec(const double A[9], const double v[3],
                               double r[3]);
/* Elementary rotations about x, y, z by angle a (rad). */
void qt_rx(double a, double R[9]);
void qt_ry(double a, double R[9]);
void qt_rz(double a, double R[9]);
void qt_identity(double R[9]);

/* 3-vector helpers: a . b;  r = a x b (r may alias a or b). */
static inline double qt_dot(const double a[3], const double b[3]);
static inline void qt_cross(const double a[3], const double b[3],
                            double r[3]);

/* ---- the inline helpers ---------------------------------------------- */

static inline void qt_mat_mul(const double A[9], const double B[9],
                              double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] +
                           A[3 * i + 2] * B[6 + j];
}

static inline void qt_mat_vec(const double A[9], const double v[3],
                              double r[3])
{
    for (int i = 0; i < 3; i++)
        r[i] = A[3 * i] * v[0] + A[3 * i + 1] * v[1] + A[3 * i + 2] * v[2];
}

static inline void qt_mat_tvec(const double A[9], const double v[3],
                               double r[3])
{
    for (int i = 0; i < 3; i++)
        r[i] = A[i] * v[0] + A[3 + i] * v[1] + A[6 + i] * v[2];
}

static inline double qt_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void qt_cross(const double a[3], const double b[3],
                            double r[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    r[0] = x, r[1] = y, r[2] = z;
}

#endif
