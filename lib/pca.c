/* pca.c - movement components (see pca.h). */
#include "pca.h"

#include <cblas.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ */
/* PCA (Eq. 1-3)                                                       */
/* ------------------------------------------------------------------ */

void pca_free(pca_result *r)
{
    if (!r)
        return;
    free(r->neutral);
    free(r->pc);
    free(r->singular);
    free(r->eigenvalues);
    free(r->explained);
    free(r->cumulative);
    free(r->singular_fractions);
    free(r->control);
    memset(r, 0, sizeof *r);
}

int pca_sign_rule(double *v, size_t m, size_t stride)
{
    double big = 0;
    for (size_t k = 0; k < m; k++)
        if (fabs(v[k * stride]) > big)
            big = fabs(v[k * stride]);
    for (size_t k = 0; k < m; k++) {
        double a = v[k * stride];
        if (fabs(a) >= big - PCA_SIGN_TIE) {
            if (a >= 0)
                return 1;
            for (size_t j = 0; j < m; j++)
                v[j * stride] = -v[j * stride];
            return -1;
        }
    }
    return 1;
}

static const char *row_name(const pca_opts *o, size_t k, char *buf, size_t n)
{
    if (o && o->names && o->names[k])
        return o->names[k];
    snprintf(buf, n, "row %zu", k);
    return buf;
}

/* Checks of pca_compute's input; names the first bad value. */
static int check_input(const double *data, size_t m, size_t n,
                       const pca_opts *o, bf_err *e)
{
    char nb[32];
    if (m == 0)
        return bf_fail(e, BF_EX_DATAERR, "PCA of zero DOFs");
    if (n < m || n < 2)
        return bf_fail(e, BF_EX_DATAERR,
                       "only %zu frames: PCA of %zu DOFs needs at least %zu "
                       "frames (record longer, or widen the time window)",
                       n, m, m > 2 ? m : 2);
    for (size_t k = 0; k < m; k++)
        for (size_t j = 0; j < n; j++)
            if (!isfinite(data[k * n + j]))
                return bf_fail(e, BF_EX_DATAERR,
                               "angle of %s at frame %zu is not finite (%g)",
                               row_name(o, k, nb, sizeof nb), j,
                               data[k * n + j]);
    if (o && o->weight)
        for (size_t k = 0; k < m; k++)
            if (!isfinite(o->weight[k]) || o->weight[k] < 0)
                return bf_fail(e, BF_EX_DATAERR,
                               "weight of %s is %g: weights must be >= 0",
                               row_name(o, k, nb, sizeof nb), o->weight[k]);
    return 0;
}

/* Row means with one correction pass (accurate to rounding), exact for
 * constant rows; centred data into xc; returns the count of constant
 * rows and sets constant[k]. */
static size_t centre(const double *data, size_t m, size_t n, double *neutral,
                     double *xc, unsigned char *constant)
{
    size_t nconst = 0;
    for (size_t k = 0; k < m; k++) {
        const double *x = data + k * n;
        double *c = xc + k * n;
        int same = 1;
        for (size_t j = 1; j < n && same; j++)
            same = x[j] == x[0];
        constant[k] = (unsigned char)same;
        if (same) {
            neutral[k] = x[0];
            memset(c, 0, n * sizeof *c);
            nconst++;
            continue;
        }
        double s = 0, r = 0;
        for (size_t j = 0; j < n; j++)
            s += x[j];
        double mean = s / (double)n;
        for (size_t j = 0; j < n; j++)
            r += x[j] - mean;
        mean += r / (double)n;
        neutral[k] = mean;
        for (size_t j = 0; j < n; j++)
            c[j] = x[j] - mean;
    }
    return nconst;
}

/* Columns rank..m-1 of V (m x m, row-major, column i = vector i): a
 * canonical orthonormal basis of the complement of columns 0..rank-1,
 * built from unit DOF vectors by Gram-Schmidt with pivoting on the
 * largest residual (ties to the lowest DOF). */
static void null_basis(double *V, size_t m, size_t rank)
{
    double *R = bf_malloc(m * m * sizeof *R); /* R[k*m + j]: residual of e_k */
    double *q = bf_malloc(m * sizeof *q);
    unsigned char *used = bf_calloc(m, 1);
    for (size_t k = 0; k < m; k++) {
        double *r = R + k * m;
        for (size_t j = 0; j < m; j++)
            r[j] = j == k;
        for (int pass = 0; pass < 2; pass++)
            for (size_t i = 0; i < rank; i++) {
                double d = 0;
                for (size_t j = 0; j < m; j++)
                    d += V[j * m + i] * r[j];
                for (size_t j = 0; j < m; j++)
                    r[j] -= d * V[j * m + i];
            }
    }
    for (size_t i = rank; i < m; i++) {
        size_t best = m;
        double bn = -1;
        for (size_t k = 0; k < m; k++) {
            if (used[k])
                continue;
            double nn = 0;
            for (size_t j = 0; j < m; j++)
                nn += R[k * m + j] * R[k * m + j];
            nn = sqrt(nn);
            if (nn > bn + 1e-9) {
                bn = nn;
                best = k;
            }
        }
        used[best] = 1;
        for (size_t j = 0; j < m; j++)
            q[j] = R[best * m + j];
        /* reorthogonalise against everything accepted so far */
        for (int pass = 0; pass < 2; pass++)
            for (size_t c = 0; c < i; c++) {
                double d = 0;
                for (size_t j = 0; j < m; j++)
                    d += V[j * m + c] * q[j];
                for (size_t j = 0; j < m; j++)
                    q[j] -= d * V[j * m + c];
            }
        double nq = 0;
        for (size_t j = 0; j < m; j++)
            nq += q[j] * q[j];
        nq = sqrt(nq);
        for (size_t j = 0; j < m; j++)
            V[j * m + i] = q[j] / nq;
        for (size_t k = 0; k < m; k++) {
            if (used[k])
                continue;
            double d = 0;
            for (size_t j = 0; j < m; j++)
                d += V[j * m + i] * R[k * m + j];
            for (size_t j = 0; j < m; j++)
                R[k * m + j] -= d * V[j * m + i];
        }
    }
    free(q);
    free(used);
    free(R);
}

int pca_compute(const double *data, size_t m, size_t n, const pca_opts *o,
                pca_result *out, bf_err *e)
{
    int rc = 0;
    double *xc = NULL, *xw = NULL, *V = NULL, *B = NULL, *superb = NULL;
    unsigned char *constant = NULL;
    memset(out, 0, sizeof *out);
    if ((rc = check_input(data, m, n, o, e)))
        return rc;
    const double *w = o ? o->weight : NULL;
    int weighted = 0;
    size_t n_incl = m;
    if (w) {
        n_incl = 0;
        for (size_t k = 0; k < m; k++) {
            weighted |= w[k] != 1.0 && w[k] != 0.0;
            n_incl += w[k] > 0;
        }
        if (n_incl == 0) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "every DOF is excluded (all weights 0): nothing to "
                         "analyse");
            goto done;
        }
    }

    out->m = m;
    out->n = n;
    out->weighted = weighted;
    out->neutral = bf_malloc(m * sizeof(double));
    out->pc = bf_malloc(m * m * sizeof(double));
    out->singular = bf_calloc(m, sizeof(double));
    out->eigenvalues = bf_calloc(m, sizeof(double));
    out->explained = bf_calloc(m, sizeof(double));
    out->cumulative = bf_calloc(m, sizeof(double));
    out->singular_fractions = bf_calloc(m, sizeof(double));
    out->control = bf_malloc(m * n * sizeof(double));
    xc = bf_malloc(m * n * sizeof *xc);
    xw = bf_malloc(m * n * sizeof *xw);
    V = bf_malloc(m * m * sizeof *V);
    B = bf_malloc(m * m * sizeof *B);
    superb = bf_malloc((m > 1 ? m : 2) * sizeof *superb);
    constant = bf_calloc(m, 1);

    /* Eq. 3: neutral pose = row means; data centred row by row. */
    size_t nconst = centre(data, m, n, out->neutral, xc, constant);
    size_t nconst_incl = 0;
    for (size_t k = 0; k < m; k++) {
        double g = w ? w[k] : 1.0;
        nconst_incl += constant[k] && g > 0;
        for (size_t j = 0; j < n; j++)
            xw[k * n + j] = g * xc[k * n + j];
    }
    (void)nconst;
    out->n_constant = nconst_incl;
    if (nconst_incl == n_incl) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "all %zu analysed DOFs are constant over the %zu "
                     "frames: no movement to decompose",
                     n_incl, n);
        goto done;
    }

    /* Eq. 1: data^T = U S PC^T.  The row-major m x n matrix xw is the
     * column-major n x m matrix data^T; its right singular vectors (VT,
     * column-major m x m) are the components, and VT read row-major is
     * exactly V[k*m + i] = DOF k of component i. */
    lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'A',
                                     (lapack_int)n, (lapack_int)m, xw,
                                     (lapack_int)n, out->singular, NULL, 1,
                                     V, (lapack_int)m, superb);
    if (info != 0) {
        rc = bf_fail(e, BF_EX_SOFTWARE,
                     "SVD of the %zu x %zu data failed (LAPACK dgesvd info "
                     "%d)", m, n, (int)info);
        goto done;
    }

    /* Numerical rank; components beyond it get a canonical basis. */
    double tol = out->singular[0] * (double)(m > n ? m : n) * DBL_EPSILON;
    size_t rank = 0;
    while (rank < m && out->singular[rank] > tol)
        rank++;
    for (size_t i = rank; i < m; i++)
        out->singular[i] = 0;
    out->rank = rank;
    /* A DOF whose analysed row is zero (constant or excluded) has exactly
     * zero weight in every component of s > 0 (v = X^T u / s); clear the
     * rounding LAPACK leaves there, so such DOFs get exact unit vectors. */
    for (size_t k = 0; k < m; k++)
        if (constant[k] || (w && w[k] == 0))
            for (size_t i = 0; i < rank; i++)
                V[k * m + i] = 0;
    for (size_t i = 0; i < rank; i++) {
        double nn = 0;
        for (size_t k = 0; k < m; k++)
            nn += V[k * m + i] * V[k * m + i];
        nn = sqrt(nn);
        for (size_t k = 0; k < m; k++)
            V[k * m + i] /= nn;
    }
    if (rank < m)
        null_basis(V, m, rank);

    /* Patterns in pose space: PC_i = M v_i / |M v_i|, M = diag(1/w)
     * (1 where w = 0); exact coordinates B = D V^T M^-1.  Without weights
     * M = D = I: PC = V and B = PC^T (Eq. 2). */
    for (size_t i = 0; i < m; i++) {
        double d = 0;
        for (size_t k = 0; k < m; k++) {
            double mk = (w && w[k] > 0) ? 1.0 / w[k] : 1.0;
            double p = mk * V[k * m + i];
            out->pc[k * m + i] = p;
            d += p * p;
        }
        d = sqrt(d);
        for (size_t k = 0; k < m; k++)
            out->pc[k * m + i] /= d;
        if (pca_sign_rule(out->pc + i, m, m) < 0)
            for (size_t k = 0; k < m; k++)
                V[k * m + i] = -V[k * m + i];
        for (size_t k = 0; k < m; k++) {
            double minv = (w && w[k] > 0) ? w[k] : 1.0;
            B[i * m + k] = d * V[k * m + i] * minv;
        }
    }

    /* Eq. 2: ControlSignals = PC^T * data (centred), in general B * data. */
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)m, (int)n,
                (int)m, 1.0, B, (int)m, xc, (int)n, 0.0, out->control,
                (int)n);

    double sl = 0, ss = 0, cum = 0;
    for (size_t i = 0; i < m; i++) {
        out->eigenvalues[i] =
            out->singular[i] * out->singular[i] / (double)(n - 1);
        sl += out->eigenvalues[i];
        ss += out->singular[i];
    }
    for (size_t i = 0; i < m; i++) {
        out->explained[i] = out->eigenvalues[i] / sl;
        cum += out->explained[i];
        out->cumulative[i] = cum;
        out->singular_fractions[i] = out->singular[i] / ss;
    }
    if (rank == m)
        out->cumulative[m - 1] = 1.0;

done:
    free(xc);
    free(xw);
    free(V);
    free(B);
    free(superb);
    free(constant);
    if (rc)
        pca_free(out);
    return rc;
}
