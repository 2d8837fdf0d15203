/* pca.c - movement components, spectra and pose tracks (see pca.h). */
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

/* ------------------------------------------------------------------ */
/* FFT and spectra                                                     */
/* ------------------------------------------------------------------ */

/* A radix-2 plan: twiddles exp(-2 pi i j / n), j < n/2, from cos/sin
 * directly (no recurrence, so errors stay at rounding level). */
typedef struct fft_plan {
    size_t n;
    double *c, *s;
} fft_plan;

static void plan_init(fft_plan *p, size_t n)
{
    p->n = n;
    p->c = bf_malloc((n / 2 + 1) * sizeof(double));
    p->s = bf_malloc((n / 2 + 1) * sizeof(double));
    for (size_t j = 0; j <= n / 2; j++) {
        double a = -2.0 * BF_PI * (double)j / (double)n;
        p->c[j] = cos(a);
        p->s[j] = sin(a);
    }
}

static void plan_free(fft_plan *p)
{
    free(p->c);
    free(p->s);
}

static void fft_run(const fft_plan *p, double *re, double *im, int inverse)
{
    size_t n = p->n;
    for (size_t i = 1, j = 0; i < n; i++) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1)
            j ^= bit;
        j ^= bit;
        if (i < j) {
            double t = re[i];
            re[i] = re[j], re[j] = t;
            t = im[i];
            im[i] = im[j], im[j] = t;
        }
    }
    double sg = inverse ? -1.0 : 1.0;
    for (size_t len = 2; len <= n; len <<= 1) {
        size_t half = len / 2, step = n / len;
        for (size_t b = 0; b < n; b += len)
            for (size_t k = 0; k < half; k++) {
                double wr = p->c[k * step], wi = sg * p->s[k * step];
                size_t u = b + k, v = u + half;
                double xr = re[v] * wr - im[v] * wi;
                double xi = re[v] * wi + im[v] * wr;
                re[v] = re[u] - xr, im[v] = im[u] - xi;
                re[u] += xr, im[u] += xi;
            }
    }
}

void pca_fft(double *re, double *im, size_t n, int inverse)
{
    fft_plan p;
    if (n < 2)
        return;
    plan_init(&p, n);
    fft_run(&p, re, im, inverse);
    plan_free(&p);
}

/* Smallest power of 2 >= n (n <= SIZE_MAX / 2 + 1: data sizes are far
 * below, see check_extent in session.c). */
static size_t pow2_at_least(size_t n)
{
    size_t p = 1;
    while (p < n && p <= ((size_t)-1 >> 1))
        p <<= 1;
    return p;
}

static double hann(size_t j, size_t n)
{
    return 0.5 - 0.5 * cos(2.0 * BF_PI * (double)j / (double)n);
}

double pca_dominant_frequency(const double *x, size_t n, double fs,
                              double f_min)
{
    if (n < 4 || !(fs > 0))
        return NAN;
    size_t nf = pow2_at_least(2 * n);
    double *re = bf_calloc(nf, sizeof *re), *im = bf_calloc(nf, sizeof *im);
    double mean = 0, var = 0, f = NAN;
    for (size_t j = 0; j < n; j++)
        mean += x[j];
    mean /= (double)n;
    for (size_t j = 0; j < n; j++) {
        re[j] = (x[j] - mean) * hann(j, n);
        var += (x[j] - mean) * (x[j] - mean);
    }
    if (var > 0) {
        fft_plan p;
        plan_init(&p, nf);
        fft_run(&p, re, im, 0);
        plan_free(&p);
        size_t lo = (size_t)ceil(f_min * (double)nf / fs), hi = nf / 2;
        if (lo < 1)
            lo = 1;
        size_t best = 0;
        double bp = -1;
        for (size_t b = lo; b <= hi; b++) {
            double pw = re[b] * re[b] + im[b] * im[b];
            if (pw > bp)
                bp = pw, best = b;
        }
        if (best > 0) {
            double pos = (double)best;
            if (best > 1 && best < hi) {
                double pm = re[best - 1] * re[best - 1] + im[best - 1] * im[best - 1];
                double pp = re[best + 1] * re[best + 1] + im[best + 1] * im[best + 1];
                if (pm > 0 && pp > 0) {
                    double lm = log(pm), l0 = log(bp), lp = log(pp);
                    double den = lm - 2 * l0 + lp;
                    if (den < 0)
                        pos += 0.5 * (lm - lp) / den;
                }
            }
            f = pos * fs / (double)nf;
        }
    }
    free(re);
    free(im);
    return f;
}

/* Windowed, mean-removed segment s of x into (re, im), FFT'd. */
static void seg_fft(const fft_plan *p, const double *x, size_t start,
                    const double *win, double *re, double *im)
{
    size_t L = p->n;
    double mean = 0;
    for (size_t j = 0; j < L; j++)
        mean += x[start + j];
    mean /= (double)L;
    for (size_t j = 0; j < L; j++) {
        re[j] = (x[start + j] - mean) * win[j];
        im[j] = 0;
    }
    fft_run(p, re, im, 0);
}

size_t pca_coherence(const double *X, size_t rows, size_t n, const double *y,
                     size_t seg_len, double *coh)
{
    size_t L = seg_len, hop = seg_len / 2, nb = seg_len / 2 + 1;
    if (L < 2 || L > n)
        return 0;
    size_t K = 1 + (n - L) / hop;
    fft_plan p;
    plan_init(&p, L);
    double *win = bf_malloc(L * sizeof *win);
    for (size_t j = 0; j < L; j++)
        win[j] = hann(j, L);
    /* The yaw-rate segments once: K x nb complex, and its auto-spectrum. */
    double *yr = bf_malloc(K * L * sizeof *yr), *yi = bf_malloc(K * L * sizeof *yi);
    double *syy = bf_calloc(nb, sizeof *syy);
    for (size_t s = 0; s < K; s++) {
        seg_fft(&p, y, s * hop, win, yr + s * L, yi + s * L);
        for (size_t b = 0; b < nb; b++)
            syy[b] += yr[s * L + b] * yr[s * L + b] + yi[s * L + b] * yi[s * L + b];
    }
    double *re = bf_malloc(L * sizeof *re), *im = bf_malloc(L * sizeof *im);
    double *sxx = bf_malloc(nb * sizeof *sxx);
    double *cr = bf_malloc(nb * sizeof *cr), *ci = bf_malloc(nb * sizeof *ci);
    for (size_t r = 0; r < rows; r++) {
        memset(sxx, 0, nb * sizeof *sxx);
        memset(cr, 0, nb * sizeof *cr);
        memset(ci, 0, nb * sizeof *ci);
        for (size_t s = 0; s < K; s++) {
            seg_fft(&p, X + r * n, s * hop, win, re, im);
            const double *br = yr + s * L, *bi = yi + s * L;
            for (size_t b = 0; b < nb; b++) {
                sxx[b] += re[b] * re[b] + im[b] * im[b];
                /* X * conj(Y) */
                cr[b] += re[b] * br[b] + im[b] * bi[b];
                ci[b] += im[b] * br[b] - re[b] * bi[b];
            }
        }
        for (size_t b = 0; b < nb; b++) {
            double den = sxx[b] * syy[b];
            double c = den > 0 ? (cr[b] * cr[b] + ci[b] * ci[b]) / den : 0;
            coh[r * nb + b] = c > 1 ? 1 : c;
        }
    }
    free(re);
    free(im);
    free(sxx);
    free(cr);
    free(ci);
    free(yr);
    free(yi);
    free(syy);
    free(win);
    plan_free(&p);
    return K;
}

void pca_lag_correlation(const double *X, size_t rows, size_t n,
                         size_t max_lag, long *lag, double *corr)
{
    if (max_lag >= n)
        max_lag = n - 1;
    size_t nf = pow2_at_least(n + max_lag + 1);
    fft_plan p;
    plan_init(&p, nf);
    double *fr = bf_calloc(rows * nf, sizeof *fr);
    double *fi = bf_calloc(rows * nf, sizeof *fi);
    /* prefix sums of squares: cum[r*(n+1) + t] = sum_{u<t} x_r(u)^2 */
    double *cum = bf_calloc(rows * (n + 1), sizeof *cum);
    double *re = bf_malloc(nf * sizeof *re), *im = bf_malloc(nf * sizeof *im);
    for (size_t r = 0; r < rows; r++) {
        double *c = cum + r * (n + 1);
        for (size_t j = 0; j < n; j++) {
            fr[r * nf + j] = X[r * n + j];
            c[j + 1] = c[j] + X[r * n + j] * X[r * n + j];
        }
        fft_run(&p, fr + r * nf, fi + r * nf, 0);
    }
    for (size_t i = 0; i < rows; i++) {
        const double *ci_ = cum + i * (n + 1);
        lag[i * rows + i] = 0;
        corr[i * rows + i] = ci_[n] > 0 ? 1.0 : 0.0;
        for (size_t j = i + 1; j < rows; j++) {
            const double *cj = cum + j * (n + 1);
            long bl = 0;
            double bc = 0;
            if (ci_[n] > 0 && cj[n] > 0) {
                /* c[tau] = sum_t x_i(t) x_j(t + tau) = IFFT(conj(F_i) F_j) */
                const double *ar = fr + i * nf, *ai = fi + i * nf;
                const double *br = fr + j * nf, *bi = fi + j * nf;
                for (size_t b = 0; b < nf; b++) {
                    re[b] = ar[b] * br[b] + ai[b] * bi[b];
                    im[b] = ar[b] * bi[b] - ai[b] * br[b];
                }
                fft_run(&p, re, im, 1);
                double best = -1;
                for (size_t a = 0; a <= max_lag; a++)
                    for (int sgn = 1; sgn >= -1; sgn -= 2) {
                        if (a == 0 && sgn < 0)
                            continue;
                        /* energies of the two overlapping parts */
                        double ei, ej;
                        if (sgn > 0)
                            ei = ci_[n - a], ej = cj[n] - cj[a];
                        else
                            ei = ci_[n] - ci_[a], ej = cj[n - a];
                        if (!(ei > 0 && ej > 0))
                            continue;
                        size_t idx = sgn > 0 ? a : nf - a;
                        double c = re[idx] / ((double)nf * sqrt(ei * ej));
                        if (fabs(c) > best + 1e-12) {
                            best = fabs(c);
                            bc = c;
                            bl = sgn * (long)a;
                        }
                    }
            }
            lag[i * rows + j] = bl;
            lag[j * rows + i] = -bl;
            corr[i * rows + j] = corr[j * rows + i] = bc;
        }
    }
    free(re);
    free(im);
    free(fr);
    free(fi);
    free(cum);
    plan_free(&p);
}

/* ------------------------------------------------------------------ */
/* Pose tracks (Eq. 5, 8)                                              */
/* ------------------------------------------------------------------ */

/* Eq. 6 */
double pca_err(const double *ref, const double *x, size_t n, double dt)
{
    double s = 0;
    for (size_t k = 0; k < n; k++)
        s += fabs(ref[k] - (x ? x[k] : 0.0));
    return s * dt;
}
