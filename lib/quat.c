/* quat.c - quaternion and rotation-matrix helpers (see quat.h). */
#include "quat.h"

#include <math.h>
#include <string.h>

void qt_mul(const double a[4], const double b[4], double r[4])
{
    double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    r[0] = w, r[1] = x, r[2] = y, r[3] = z;
}

void qt_conj(const double q[4], double r[4])
{
    r[0] = q[0], r[1] = -q[1], r[2] = -q[2], r[3] = -q[3];
}

double qt_norm(const double q[4])
{
    return sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
}

double qt_normalize(double q[4])
{
    double n = qt_norm(q);
    if (n > 0)
        for (int i = 0; i < 4; i++)
            q[i] /= n;
    return n;
}

void qt_to_R(const double q[4], double R[9])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}

/* Shepperd: pick the largest of 4w^2, 4x^2, 4y^2, 4z^2 for stability. */
void qt_from_R(const double R[9], double q[4])
{
    double tr = R[0] + R[4] + R[8];
    double c[4] = {1 + tr, 1 + R[0] - R[4] - R[8], 1 - R[0] + R[4] - R[8],
                   1 - R[0] - R[4] + R[8]};
    int k = 0;
    for (int i = 1; i < 4; i++)
        if (c[i] > c[k])
            k = i;
    double s = 2 * sqrt(c[k]);
    switch (k) {
    case 0:
        q[0] = s / 4, q[1] = (R[7] - R[5]) / s, q[2] = (R[2] - R[6]) / s,
        q[3] = (R[3] - R[1]) / s;
        break;
    case 1:
        q[0] = (R[7] - R[5]) / s, q[1] = s / 4, q[2] = (R[1] + R[3]) / s,
        q[3] = (R[2] + R[6]) / s;
        break;
    case 2:
        q[0] = (R[2] - R[6]) / s, q[1] = (R[1] + R[3]) / s, q[2] = s / 4,
        q[3] = (R[5] + R[7]) / s;
        break;
    default:
        q[0] = (R[3] - R[1]) / s, q[1] = (R[2] + R[6]) / s,
        q[2] = (R[5] + R[7]) / s, q[3] = s / 4;
        break;
    }
    if (q[0] < 0)
        for (int i = 0; i < 4; i++)
            q[i] = -q[i];
    qt_normalize(q);
}

void qt_rotate(const double q[4], const double v[3], double r[3])
{
    double R[9], t[3];
    qt_to_R(q, R);
    qt_mat_vec(R, v, t);
    memcpy(r, t, sizeof t);
}

void qt_from_axis_angle(const double axis[3], double angle, double q[4])
{
    double s = sin(angle / 2);
    q[0] = cos(angle / 2), q[1] = axis[0] * s, q[2] = axis[1] * s,
    q[3] = axis[2] * s;
}

void qt_mat_tmul(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] =
                A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}

void qt_mat_mult(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] +
                           A[3 * i + 2] * B[3 * j + 2];
}

void qt_identity(double R[9])
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(R, I, sizeof I);
}

void qt_rx(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    memcpy(R, M, sizeof M);
}

void qt_ry(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

void qt_rz(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}

