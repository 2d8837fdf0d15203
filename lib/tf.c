/* tf.c - linear test plants: transfer function, canonical state space,
 * RK4 (see tf.h). */
#include "tf.h"

#include <math.h>
#include <string.h>

int tf_init(tf_model *m, const double *num, size_t n_num, const double *den,
            size_t n_den, const char *what, bf_err *e)
{
    size_t i0 = 0, j0 = 0;
    memset(m, 0, sizeof *m);
    for (size_t i = 0; i < n_num; i++)
        if (!isfinite(num[i]))
            return bf_fail(e, BF_EX_USAGE, "%s.num: coefficient %zu is not "
                           "a finite number", what, i + 1);
    for (size_t i = 0; i < n_den; i++)
        if (!isfinite(den[i]))
            return bf_fail(e, BF_EX_USAGE, "%s.den: coefficient %zu is not "
                           "a finite number", what, i + 1);
    while (j0 < n_den && den[j0] == 0.0)
        j0++;
    if (j0 == n_den)
        return bf_fail(e, BF_EX_USAGE, "%s.den: the denominator is empty or "
                       "all zero; give coefficients in descending powers of s, "
                       "e.g. den: [1, 1] for s + 1", what);
    while (i0 < n_num && num[i0] == 0.0)
        i0++;
    int n = (int)(n_den - j0) - 1;
    int mdeg = i0 == n_num ? -1 : (int)(n_num - i0) - 1;
    if (n > TF_MAX_ORDER)
        return bf_fail(e, BF_EX_USAGE, "%s.den: order %d is above the "
                       "maximum %d", what, n, TF_MAX_ORDER);
    if (mdeg > n)
        return bf_fail(e, BF_EX_USAGE, "%s: the numerator's degree (%d) is "
                       "above the denominator's (%d): improper transfer "
                       "functions cannot be simulated", what, mdeg, n);
    m->n = n;
    double lead = den[j0];
    for (int k = 0; k <= n; k++)
        m->a[k] = den[j0 + (size_t)k] / lead;
    /* numerator padded on the left to degree n */
    for (int k = 0; k <= mdeg; k++)
        m->b[n - mdeg + k] = num[i0 + (size_t)k] / lead;
    m->d = m->b[0];
    for (int i = 1; i <= n; i++)
        m->c[i - 1] = m->b[n - i + 1] - m->a[n - i + 1] * m->d;
    return 0;
}

static double complex horner(const double *p, int n, double complex s)
{
    double complex r = 0;
    for (int k = 0; k <= n; k++)
        r = r * s + p[k];
    return r;
}

double complex tf_eval(const tf_model *m, double complex s)
{
    return horner(m->b, m->n, s) / horner(m->a, m->n, s);
}

double tf_pole_bound(const tf_model *m)
{
    double mx = 0;
    if (m->n == 0)
        return 0;
    for (int k = 1; k <= m->n; k++)
        if (fabs(m->a[k]) > mx)
            mx = fabs(m->a[k]);
    return 1.0 + mx;
}

void tf_sim_init(tf_sim *s, const tf_model *m, double dt, tf_input_fn u,
                 const void *uctx)
{
    memset(s, 0, sizeof *s);
    s->m = m;
    s->dt = dt;
    s->u = u;
    s->uctx = uctx;
}

double tf_sim_output(const tf_sim *s)
{
    const tf_model *m = s->m;
    double y = m->d * s->u(s->uctx, s->t);
    for (int i = 0; i < m->n; i++)
        y += m->c[i] * s->x[i];
    return y;
}

/* dx = A x + B u for the companion form (tf.h). */
static void deriv(const tf_model *m, const double *x, double u, double *dx)
{
    int n = m->n;
    for (int i = 0; i + 1 < n; i++)
        dx[i] = x[i + 1];
    double last = u;
    for (int i = 0; i < n; i++)
        last -= m->a[n - i] * x[i];
    dx[n - 1] = last;
}

void tf_sim_step(tf_sim *s)
{
    const tf_model *m = s->m;
    int n = m->n;
    double h = s->dt, t = s->t;
    if (n == 0) {
        s->t = t + h;
        return;
    }
    double k1[TF_MAX_ORDER], k2[TF_MAX_ORDER], k3[TF_MAX_ORDER],
        k4[TF_MAX_ORDER], xt[TF_MAX_ORDER] = { 0 };
    double um = s->u(s->uctx, t + 0.5 * h);
    deriv(m, s->x, s->u(s->uctx, t), k1);
    for (int i = 0; i < n; i++)
        xt[i] = s->x[i] + 0.5 * h * k1[i];
    deriv(m, xt, um, k2);
    for (int i = 0; i < n; i++)
        xt[i] = s->x[i] + 0.5 * h * k2[i];
    deriv(m, xt, um, k3);
    for (int i = 0; i < n; i++)
        xt[i] = s->x[i] + h * k3[i];
    deriv(m, xt, s->u(s->uctx, t + h), k4);
    for (int i = 0; i < n; i++)
        s->x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    s->t = t + h;
}
