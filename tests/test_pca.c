/* test_pca.c - PCA against planted components and an independent
 * covariance eigen-decomposition, sign rule, degenerate input, spectra,
 * lag correlation, pose tracks. */
#include "harness.h"
#include "bf.h"
#include "pca.h"
#include "pca_sim.h"
#include "spectra.h"
#include "skel.h"

#include <lapacke.h>
#include <string.h>

enum { M = SK_NDOF };

/* Deterministic uniform numbers in [-1, 1) (xorshift64*). */
static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

/* Rows 0..r-1 of a (r x n) made orthonormal (modified Gram-Schmidt, twice). */
static void orthonormalise_rows(double *a, size_t r, size_t n)
{
    for (size_t i = 0; i < r; i++)
        for (int pass = 0; pass < 2; pass++) {
            for (size_t j = 0; j < i; j++) {
                double d = 0;
                for (size_t k = 0; k < n; k++)
                    d += a[i * n + k] * a[j * n + k];
                for (size_t k = 0; k < n; k++)
                    a[i * n + k] -= d * a[j * n + k];
            }
            double nn = 0;
            for (size_t k = 0; k < n; k++)
                nn += a[i * n + k] * a[i * n + k];
            for (size_t k = 0; k < n; k++)
                a[i * n + k] /= sqrt(nn);
        }
}

/* A planted data set: K orthonormal patterns Q (K x 45, row p = pattern
 * p) with exactly uncorrelated zero-mean signals of variances var[p], plus
 * independent noise of standard deviation noise, around a neutral pose. */
typedef struct planted {
    size_t n, K;
    double Q[M * M];
    double var[M];
    double neutral[M];
    double *data; /* 45 x n */
} planted;

static void make_planted(planted *p, size_t n, size_t K, const double *var,
                         double noise, unsigned long long seed)
{
    p->n = n;
    p->K = K;
    for (size_t i = 0; i < K * M; i++)
        p->Q[i] = urand(&seed);
    orthonormalise_rows(p->Q, K, M);
    double *sig = bf_malloc((K + 1) * n * sizeof *sig);
    for (size_t i = 0; i < (K + 1) * n; i++)
        sig[i] = urand(&seed);
    /* row 0 = constant (removes the means), rows 1..K orthonormal to it */
    for (size_t j = 0; j < n; j++)
        sig[j] = 1.0;
    orthonormalise_rows(sig, K + 1, n);
    p->data = bf_malloc(M * n * sizeof(double));
    for (size_t k = 0; k < M; k++) {
        p->neutral[k] = 0.3 * urand(&seed);
        for (size_t j = 0; j < n; j++) {
            double x = p->neutral[k] + noise * urand(&seed) * sqrt(3.0);
            for (size_t q = 0; q < K; q++) {
                p->var[q] = var[q];
                x += p->Q[q * M + k] * sig[(q + 1) * n + j] *
                     sqrt(var[q] * (double)(n - 1));
            }
            p->data[k * n + j] = x;
        }
    }
    free(sig);
}

static double max_reconstruction_error(const pca_result *r, const double *data)
{
    double worst = 0;
    for (size_t k = 0; k < r->m; k++)
        for (size_t j = 0; j < r->n; j++) {
            double x = r->neutral[k];
            for (size_t i = 0; i < r->m; i++)
                x += r->pc[k * r->m + i] * r->control[i * r->n + j];
            double d = fabs(x - data[k * r->n + j]);
            if (d > worst)
                worst = d;
        }
    return worst;
}

static double col_dot(const double *a, size_t ia, const double *b, size_t ib)
{
    double d = 0;
    for (size_t k = 0; k < M; k++)
        d += a[k * M + ia] * b[k * M + ib];
    return d;
}

static int sign_rule_holds(const double *pc, size_t i)
{
    double big = 0;
    for (size_t k = 0; k < M; k++)
        big = fmax(big, fabs(pc[k * M + i]));
    for (size_t k = 0; k < M; k++)
        if (fabs(pc[k * M + i]) >= big - PCA_SIGN_TIE)
            return pc[k * M + i] > 0;
    return 0;
}

static void test_planted(th_state *t)
{
    const double var[6] = {0.30, 0.12, 0.05, 0.02, 0.008, 0.003};
    const double noise = 2e-3;
    planted p;
    make_planted(&p, 6000, 6, var, noise, 0x1234567ULL);
    pca_result r;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(p.data, M, p.n, NULL, &r, &e), 0);
    if (e.code)
        return;
    /* planted patterns recovered */
    double worst_cos = 1;
    for (size_t q = 0; q < 6; q++) {
        double c = 0;
        for (size_t k = 0; k < M; k++)
            c += r.pc[k * M + q] * p.Q[q * M + k];
        worst_cos = fmin(worst_cos, fabs(c));
    }
    printf("  planted: worst |cos| %.9f\n", worst_cos);
    TH_CHECK(t, worst_cos > 0.9999);
    /* eigenvalue fractions: planted variance + noise variance per axis */
    double nv = noise * noise, tot = 45 * nv;
    for (size_t q = 0; q < 6; q++)
        tot += var[q];
    for (size_t q = 0; q < 6; q++) {
        TH_NEAR(t, r.explained[q], (var[q] + nv) / tot, 2e-4);
        TH_NEAR(t, r.eigenvalues[q], var[q] + nv,
                8 * sqrt(var[q]) * noise / sqrt((double)p.n) + 1e-6);
    }
    TH_NEAR(t, r.cumulative[M - 1], 1.0, 1e-12);
    for (size_t k = 0; k < M; k++)
        TH_NEAR(t, r.neutral[k], p.neutral[k], 1e-4);
    /* exact reconstruction, orthonormality, zero-mean control signals */
    double rec = max_reconstruction_error(&r, p.data);
    printf("  planted: reconstruction error %.3g rad\n", rec);
    TH_CHECK(t, rec < 1e-10);
    double orth = 0, mean = 0;
    for (size_t i = 0; i < M; i++)
        for (size_t j = 0; j < M; j++)
            orth = fmax(orth, fabs(col_dot(r.pc, i, r.pc, j) - (i == j)));
    for (size_t i = 0; i < M; i++) {
        double s = 0;
        for (size_t j = 0; j < p.n; j++)
            s += r.control[i * p.n + j];
        mean = fmax(mean, fabs(s / (double)p.n));
    }
    TH_CHECK(t, orth < 1e-12);
    TH_CHECK(t, mean < 1e-12);
    int signs_ok = 1, sorted = 1;
    for (size_t i = 0; i < M; i++) {
        signs_ok &= sign_rule_holds(r.pc, i);
        if (i)
            sorted &= r.singular[i] <= r.singular[i - 1];
        TH_NEAR(t, r.eigenvalues[i],
                r.singular[i] * r.singular[i] / (double)(p.n - 1), 1e-15);
    }
    TH_CHECK(t, signs_ok);
    TH_CHECK(t, sorted);
    TH_EQ(t, r.rank, M);
    TH_EQ(t, r.n_constant, 0);

    /* Independent computation: eigen-decomposition of the covariance
     * matrix built here from the data (LAPACK dsyev). */
    double C[M * M], w[M], mu[M];
    for (size_t k = 0; k < M; k++) {
        double s = 0;
        for (size_t j = 0; j < p.n; j++)
            s += p.data[k * p.n + j];
        mu[k] = s / (double)p.n;
    }
    for (size_t a = 0; a < M; a++)
        for (size_t b = 0; b <= a; b++) {
            double s = 0;
            for (size_t j = 0; j < p.n; j++)
                s += (p.data[a * p.n + j] - mu[a]) * (p.data[b * p.n + j] - mu[b]);
            C[a * M + b] = C[b * M + a] = s / (double)(p.n - 1);
        }
    TH_EQ(t, LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'U', M, C, M, w), 0);
    double worst_ev = 0, worst_vec = 1;
    for (size_t i = 0; i < M; i++) {
        size_t ci = M - 1 - i; /* dsyev: ascending */
        worst_ev = fmax(worst_ev, fabs(w[ci] - r.eigenvalues[i]) / w[M - 1]);
        if (i < 6)
            worst_vec = fmin(worst_vec, fabs(col_dot(C, ci, r.pc, i)));
    }
    printf("  vs covariance eigenproblem: eigenvalues %.3g (rel), "
           "worst |cos| %.15f\n", worst_ev, worst_vec);
    TH_CHECK(t, worst_ev < 1e-12);
    TH_CHECK(t, worst_vec > 1 - 1e-10);
    pca_free(&r);
    free(p.data);
}

/* Signs are a function of the data, not of frame order or of the run. */
static void test_sign_stability(th_state *t)
{
    const double var[4] = {0.2, 0.1, 0.05, 0.02};
    planted p;
    make_planted(&p, 3000, 4, var, 1e-3, 0xBEEFULL);
    pca_result a, b, c;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(p.data, M, p.n, NULL, &a, &e), 0);
    TH_EQ(t, pca_compute(p.data, M, p.n, NULL, &b, &e), 0);
    TH_CHECK(t, memcmp(a.pc, b.pc, sizeof(double) * M * M) == 0);
    TH_CHECK(t, memcmp(a.control, b.control, sizeof(double) * M * p.n) == 0);
    /* permuted frames (a random shuffle) */
    double *perm = bf_malloc(M * p.n * sizeof *perm);
    size_t *idx = bf_malloc(p.n * sizeof *idx);
    unsigned long long s = 77;
    for (size_t j = 0; j < p.n; j++)
        idx[j] = j;
    for (size_t j = p.n - 1; j > 0; j--) {
        size_t q = (size_t)((urand(&s) + 1) * 0.5 * (double)(j + 1));
        if (q > j)
            q = j;
        size_t tmp = idx[j];
        idx[j] = idx[q], idx[q] = tmp;
    }
    for (size_t k = 0; k < M; k++)
        for (size_t j = 0; j < p.n; j++)
            perm[k * p.n + j] = p.data[k * p.n + idx[j]];
    TH_EQ(t, pca_compute(perm, M, p.n, NULL, &c, &e), 0);
    double worst = 0, worst_ctl = 0;
    for (size_t i = 0; i < M; i++) {
        double d = col_dot(a.pc, i, c.pc, i);
        worst = fmax(worst, fabs(1 - d)); /* same sign: +1 */
    }
    for (size_t i = 0; i < 8; i++)
        for (size_t j = 0; j < p.n; j++)
            worst_ctl = fmax(worst_ctl, fabs(a.control[i * p.n + idx[j]] -
                                             c.control[i * p.n + j]));
    printf("  permuted frames: worst 1 - cos %.3g, control diff %.3g\n",
           worst, worst_ctl);
    TH_CHECK(t, worst < 1e-10);
    TH_CHECK(t, worst_ctl < 1e-9);
    pca_free(&a);
    pca_free(&b);
    pca_free(&c);
    free(perm);
    free(idx);
    free(p.data);

    /* An exact tie: a noise-free antisymmetric pattern whose two largest
     * entries have equal magnitude and opposite signs. The lowest DOF
     * index decides, whatever the frame order. */
    size_t n = 400;
    double *d = bf_malloc(M * n * sizeof *d), *dp = bf_malloc(M * n * sizeof *dp);
    double pat[M] = {0};
    int ka = sk_dof_index("RightHip.phi"), kb = sk_dof_index("LeftHip.phi");
    pat[ka] = -0.6, pat[kb] = 0.6, pat[sk_dof_index("Neck.psi")] = 0.4;
    pat[sk_dof_index("RightElbow.phi")] = 0.2;
    for (size_t k = 0; k < M; k++)
        for (size_t j = 0; j < n; j++) {
            double ph = 2 * BF_PI * (double)j / (double)n;
            d[k * n + j] = 0.1 + pat[k] * sin(3 * ph) + (k == 5) * 0.01 * cos(7 * ph);
            dp[k * n + j] = 0.1 + pat[k] * sin(3 * 2 * BF_PI * (double)((j * 7 + 3) % n) / (double)n) +
                            (k == 5) * 0.01 * cos(7 * 2 * BF_PI * (double)((j * 7 + 3) % n) / (double)n);
        }
    TH_EQ(t, pca_compute(d, M, n, NULL, &a, &e), 0);
    TH_EQ(t, pca_compute(dp, M, n, NULL, &b, &e), 0);
    if (!e.code) {
        /* RightHip.phi (lower index than LeftHip.phi) is made positive */
        TH_CHECK(t, a.pc[ka * M + 0] > 0);
        TH_CHECK(t, b.pc[ka * M + 0] > 0);
        TH_NEAR(t, a.pc[ka * M] * a.pc[kb * M], -0.36 / 0.92, 1e-12);
        TH_EQ(t, a.rank, 2);
        for (size_t i = 0; i < M; i++)
            TH_NEAR(t, col_dot(a.pc, i, b.pc, i), 1.0, 1e-9);
        TH_CHECK(t, max_reconstruction_error(&a, d) < 1e-12);
    }
    pca_free(&a);
    pca_free(&b);
    free(d);
    free(dp);
}

/* Constant DOFs (wrists), excluded DOFs, weights. */
static void test_constant_and_weights(th_state *t)
{
    const double var[5] = {0.2, 0.1, 0.05, 0.02, 0.01};
    planted p;
    make_planted(&p, 2000, 5, var, 1e-3, 0xC0FFEEULL);
    const int wrists[] = {SK_R_WRIST, SK_L_WRIST};
    for (int w = 0; w < 2; w++)
        for (int a = 0; a < 3; a++) {
            int k = 3 * wrists[w] + a;
            for (size_t j = 0; j < p.n; j++)
                p.data[k * p.n + j] = 0.1 * (a + 1); /* constant, not 0 */
        }
    pca_result r;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(p.data, M, p.n, NULL, &r, &e), 0);
    if (e.code)
        return;
    TH_EQ(t, r.n_constant, 6);
    TH_EQ(t, r.rank, M - 6);
    TH_CHECK(t, max_reconstruction_error(&r, p.data) < 1e-10);
    /* trailing components are exactly the constant DOFs' unit vectors */
    int unit_ok = 1, zero_ok = 1;
    for (size_t i = M - 6; i < M; i++) {
        int hits = 0;
        for (size_t k = 0; k < M; k++) {
            double v = r.pc[k * M + i];
            if (v == 1.0)
                hits += (k / 3 == SK_R_WRIST || k / 3 == SK_L_WRIST);
            else if (v != 0.0)
                unit_ok = 0;
        }
        unit_ok &= hits == 1;
        zero_ok &= r.eigenvalues[i] == 0 && r.explained[i] == 0;
        for (size_t j = 0; j < p.n; j++)
            zero_ok &= r.control[i * p.n + j] == 0.0;
    }
    TH_CHECK(t, unit_ok);
    TH_CHECK(t, zero_ok);
    TH_NEAR(t, r.neutral[3 * SK_L_WRIST + 2], 0.1 * 3, 0);
    TH_NEAR(t, r.cumulative[M - 7], 1.0, 1e-12);
    pca_free(&r);

    /* Exclusion (weight 0) of the neck: range components have no neck,
     * the neck moves in its own unit-vector components, data still exact. */
    double w[M];
    for (int k = 0; k < M; k++)
        w[k] = (k / 3 == SK_NECK) ? 0.0 : 1.0;
    pca_opts o = {.weight = w, .names = NULL};
    TH_EQ(t, pca_compute(p.data, M, p.n, &o, &r, &e), 0);
    if (!e.code) {
        double neck = 0;
        for (size_t i = 0; i < r.rank; i++)
            for (int a = 0; a < 3; a++)
                neck = fmax(neck, fabs(r.pc[(3 * SK_NECK + a) * M + i]));
        TH_CHECK(t, neck == 0.0);
        TH_EQ(t, r.rank, M - 9);
        TH_CHECK(t, max_reconstruction_error(&r, p.data) < 1e-10);
        TH_EQ(t, r.weighted, 0);
    }
    pca_free(&r);

    /* Uniform weight 2 = no weighting (PCA is scale invariant); patterns
     * are unit norm and control signals exact coordinates. */
    pca_result u, s2;
    for (int k = 0; k < M; k++)
        w[k] = 2.0;
    TH_EQ(t, pca_compute(p.data, M, p.n, NULL, &u, &e), 0);
    TH_EQ(t, pca_compute(p.data, M, p.n, &o, &s2, &e), 0);
    if (!e.code) {
        double dpc = 0, dctl = 0;
        for (size_t i = 0; i < M * M; i++)
            dpc = fmax(dpc, fabs(u.pc[i] - s2.pc[i]));
        for (size_t i = 0; i < 5 * p.n; i++)
            dctl = fmax(dctl, fabs(u.control[i] - s2.control[i]));
        TH_CHECK(t, dpc < 1e-9);
        TH_CHECK(t, dctl < 1e-9);
    }
    pca_free(&s2);

    /* Real weighting: components = normalised diag(1/w) * (components of
     * diag(w) * data), compared with an unweighted PCA of the weighted data. */
    unsigned long long sd = 99;
    for (int k = 0; k < M; k++)
        w[k] = 0.5 + 0.5 * (urand(&sd) + 1);
    double *wd = bf_malloc(M * p.n * sizeof *wd);
    for (size_t k = 0; k < M; k++)
        for (size_t j = 0; j < p.n; j++)
            wd[k * p.n + j] = w[k] * p.data[k * p.n + j];
    pca_result ref;
    TH_EQ(t, pca_compute(p.data, M, p.n, &o, &s2, &e), 0);
    TH_EQ(t, pca_compute(wd, M, p.n, NULL, &ref, &e), 0);
    if (!e.code) {
        TH_EQ(t, s2.weighted, 1);
        double worst = 1, unit = 0;
        for (size_t i = 0; i < 5; i++) {
            double v[M], nn = 0, c = 0;
            for (size_t k = 0; k < M; k++) {
                v[k] = ref.pc[k * M + i] / w[k];
                nn += v[k] * v[k];
            }
            for (size_t k = 0; k < M; k++)
                c += v[k] / sqrt(nn) * s2.pc[k * M + i];
            worst = fmin(worst, fabs(c));
            TH_NEAR(t, s2.singular[i], ref.singular[i], 1e-9 * ref.singular[0]);
        }
        for (size_t i = 0; i < M; i++)
            unit = fmax(unit, fabs(col_dot(s2.pc, i, s2.pc, i) - 1));
        TH_CHECK(t, worst > 1 - 1e-10);
        TH_CHECK(t, unit < 1e-12);
        TH_CHECK(t, max_reconstruction_error(&s2, p.data) < 1e-10);
    }
    pca_free(&s2);
    pca_free(&ref);
    pca_free(&u);
    free(wd);
    free(p.data);
}

static void test_bad_input(th_state *t)
{
    size_t n = 100;
    double *d = bf_calloc(M * n, sizeof *d);
    pca_result r;
    bf_err e;
    const char *names[M];
    for (int k = 0; k < M; k++)
        names[k] = sk_dof_name(k);
    pca_opts o = {.weight = NULL, .names = names};

    bf_err_clear(&e);
    TH_EQ(t, pca_compute(d, M, n, &o, &r, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "constant") != NULL);

    bf_err_clear(&e);
    TH_EQ(t, pca_compute(d, M, 44, &o, &r, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "44 frames") != NULL);
    TH_CHECK(t, r.pc == NULL);

    for (size_t i = 0; i < M * n; i++)
        d[i] = 0.01 * (double)(i % 17);
    d[sk_dof_index("RightElbow.phi") * n + 37] = NAN;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(d, M, n, &o, &r, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "RightElbow.phi") && strstr(e.msg, "frame 37"));

    d[sk_dof_index("RightElbow.phi") * n + 37] = 0;
    double w[M];
    for (int k = 0; k < M; k++)
        w[k] = 0;
    o.weight = w;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(d, M, n, &o, &r, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "excluded") != NULL);
    w[3] = -1;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(d, M, n, &o, &r, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "Thorax.phi") != NULL);

    /* exactly 45 frames works (rank <= 44) */
    o.weight = NULL;
    bf_err_clear(&e);
    TH_EQ(t, pca_compute(d, M, 45, &o, &r, &e), 0);
    TH_CHECK(t, r.rank <= 44);
    pca_free(&r);
    free(d);
}

static void test_fft(th_state *t)
{
    enum { N = 64 };
    double re[N], im[N], r0[N], i0[N];
    unsigned long long s = 5;
    for (int j = 0; j < N; j++)
        re[j] = r0[j] = urand(&s), im[j] = i0[j] = urand(&s);
    spec_fft(re, im, N, 0);
    double worst = 0;
    for (int k = 0; k < N; k++) {
        double xr = 0, xi = 0;
        for (int j = 0; j < N; j++) {
            double a = -2 * BF_PI * j * k / N;
            xr += r0[j] * cos(a) - i0[j] * sin(a);
            xi += r0[j] * sin(a) + i0[j] * cos(a);
        }
        worst = fmax(worst, fmax(fabs(xr - re[k]), fabs(xi - im[k])));
    }
    TH_CHECK(t, worst < 1e-12);
    spec_fft(re, im, N, 1);
    worst = 0;
    for (int j = 0; j < N; j++)
        worst = fmax(worst, fabs(re[j] / N - r0[j]) + fabs(im[j] / N - i0[j]));
    TH_CHECK(t, worst < 1e-14);
}

static void test_spectra(th_state *t)
{
    const double fs = 240.0;
    size_t n = 240 * 60;
    double *x = bf_malloc(n * sizeof *x), *y = bf_malloc(n * sizeof *y);
    double *X = bf_malloc(3 * n * sizeof *X);
    unsigned long long s = 11;
    for (size_t j = 0; j < n; j++) {
        double tt = (double)j / fs;
        x[j] = sin(2 * BF_PI * 0.25 * tt + 0.3) + 0.2 * urand(&s) +
               1.5 * sin(2 * BF_PI * 0.02 * tt); /* slow drift */
    }
    double f = spec_dominant_frequency(x, n, fs, 0.05);
    printf("  dominant frequency %.5f Hz (planted 0.25)\n", f);
    TH_NEAR(t, f, 0.25, 0.002);
    TH_NEAR(t, spec_dominant_frequency(x, n, fs, 0.0), 0.02, 0.002);
    for (size_t j = 0; j < n; j++)
        y[j] = 1.0;
    TH_CHECK(t, isnan(spec_dominant_frequency(y, n, fs, 0)));
    double f2 = 3.7;
    for (size_t j = 0; j < n; j++)
        y[j] = cos(2 * BF_PI * f2 * (double)j / fs);
    TH_NEAR(t, spec_dominant_frequency(y, n, fs, 0), f2, 1e-3);

    /* coherence: row 0 = y delayed and scaled (coherence ~ 1), row 1 =
     * y + independent noise of equal power (0.5), row 2 independent (~0) */
    for (size_t j = 0; j < n; j++)
        y[j] = urand(&s);
    for (size_t j = 0; j < n; j++) {
        X[j] = -2.0 * (j >= 3 ? y[j - 3] : 0);
        X[n + j] = y[j] + urand(&s);
        X[2 * n + j] = urand(&s);
    }
    size_t L = 512, nb = L / 2 + 1;
    double *coh = bf_malloc(3 * nb * sizeof *coh);
    size_t K = spec_coherence(X, 3, n, y, L, coh);
    TH_EQ(t, K, 1 + (n - L) / (L / 2));
    double lo0 = 1, m1 = 0, m2 = 0;
    for (size_t b = 1; b < nb - 1; b++) {
        lo0 = fmin(lo0, coh[b]);
        m1 += coh[nb + b];
        m2 += coh[2 * nb + b];
    }
    m1 /= (double)(nb - 2), m2 /= (double)(nb - 2);
    printf("  coherence: delayed min %.4f, half-noise mean %.4f, "
           "independent mean %.4f (K = %zu)\n", lo0, m1, m2, K);
    TH_CHECK(t, lo0 > 0.95);
    TH_NEAR(t, m1, 0.5, 0.03);
    TH_CHECK(t, m2 < 0.05);
    free(coh);

    /* lag correlation: row 1 = -row 0 delayed 25 frames; row 2 independent */
    size_t nn = 4000;
    for (size_t j = 0; j < nn; j++) {
        double tt = (double)j / fs, td = ((double)j - 25) / fs;
        X[j] = sin(2 * BF_PI * 0.5 * tt) + 0.3 * sin(2 * BF_PI * 1.7 * tt);
        X[nn + j] = -sin(2 * BF_PI * 0.5 * td) - 0.3 * sin(2 * BF_PI * 1.7 * td);
        X[2 * nn + j] = urand(&s);
    }
    long lag[9];
    double corr[9];
    spec_lag_correlation(X, 3, nn, 120, lag, corr);
    printf("  lag correlation: lag %ld corr %.4f; independent %.4f\n",
           lag[1], corr[1], corr[2]);
    TH_EQ(t, lag[1], 25);
    TH_EQ(t, lag[3], -25);
    TH_NEAR(t, corr[1], -1.0, 1e-9);
    TH_NEAR(t, corr[3], corr[1], 0);
    TH_NEAR(t, corr[0], 1.0, 0);
    TH_CHECK(t, fabs(corr[2]) < 0.1);
    free(x);
    free(y);
    free(X);
}

/* The Eq. 5 / 8 pose function as a pose program (pca_job_program): exact
 * at the frames, exact for cubic control signals on an uneven grid, C1 at
 * the knots and across the ends (the end slope continues one frame), the
 * mask and the components chosen; a time that does not increase fails. */
static void test_job_program(th_state *t)
{
    size_t n = 50;
    pose_env env;
    pose_env_init(&env);
    env.has_pca = 1;
    env.n_frames = n;
    env.control = bf_calloc(M * n, sizeof *env.control);
    env.time = bf_malloc(n * sizeof *env.time);
    pca_job job;
    memset(&job, 0, sizeof job);
    for (int k = 0; k < M; k++) {
        env.neutral[k] = 0.01 * k;
        job.mask[k] = k != 4;
        for (int i = 0; i < M; i++)
            env.pc[k * M + i] = (k == i) ? 1.0 : 0.0;
    }
    env.pc[4 * M + 1] = 0.6, env.pc[1 * M + 1] = 0.8; /* PC2: DOFs 1 and 4 */
#define CUBIC(tt) (1.0 + 0.5 * (tt) - 0.3 * (tt) * (tt) + 0.05 * (tt) * (tt) * (tt))
#define CUBIC_D(tt) (0.5 - 0.6 * (tt) + 0.15 * (tt) * (tt))
    for (size_t j = 0; j < n; j++) {
        env.time[j] = 2.0 + 0.1 * (double)j + 0.02 * sin((double)j); /* uneven */
        double tt = env.time[j] - env.time[0];
        env.control[0 * n + j] = CUBIC(tt);
        env.control[1 * n + j] = sin(tt);
        env.control[2 * n + j] = 5.0; /* not used */
    }
    job.use[0] = job.use[1] = 1;
    pose_program *pp = NULL;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pca_job_program(&env, &job, &pp, &e), 0);
    double t0 = -1, span = -1; /* it replays the whole recording */
    TH_EQ(t, pose_program_recorded(pp, &t0, &span), 1);
    TH_NEAR(t, t0, env.time[0], 0);
    TH_NEAR(t, span, env.time[n - 1] - env.time[0], 1e-12);
    double q[M], worst_frame = 0, worst_cubic = 0;
    for (size_t j = 0; j < n; j++) {
        pose_eval(pp, env.time[j] - env.time[0], q);
        worst_frame = fmax(worst_frame, fabs(q[0] - env.neutral[0] - env.control[j]));
        worst_frame = fmax(worst_frame, fabs(q[1] - env.neutral[1] - 0.8 * env.control[n + j]));
        worst_frame = fmax(worst_frame, fabs(q[4] - env.neutral[4])); /* masked */
        worst_frame = fmax(worst_frame, fabs(q[2] - env.neutral[2])); /* not used */
    }
    double T = env.time[n - 1] - env.time[0];
    for (double tt = 0; tt <= T; tt += 0.0137) {
        pose_eval(pp, tt, q);
        worst_cubic = fmax(worst_cubic, fabs(q[0] - env.neutral[0] - CUBIC(tt)));
    }
    TH_CHECK(t, worst_frame < 1e-14);
    TH_CHECK(t, worst_cubic < 1e-12);
    /* C1 at a knot: one-sided difference quotients agree */
    double tk = env.time[20] - env.time[0], h = 1e-6, qa[M], qb[M], qc[M];
    pose_eval(pp, tk - h, qa);
    pose_eval(pp, tk, qb);
    pose_eval(pp, tk + h, qc);
    TH_NEAR(t, (qb[1] - qa[1]) / h, (qc[1] - qb[1]) / h, 1e-5);
    /* across the ends the rate the simulator takes (central differences,
     * dyn.h) is the recording's slope, not half of it */
    for (int end = 0; end < 2; end++) {
        double te = end ? T : 0;
        pose_eval(pp, te - h, qa);
        pose_eval(pp, te + h, qc);
        TH_NEAR(t, (qc[0] - qa[0]) / (2 * h), CUBIC_D(te), 1e-5);
    }
    /* extrapolation is bounded: one mean frame of slope, then held */
    pose_eval(pp, 1e6, q);
    TH_NEAR(t, q[0] - env.neutral[0], CUBIC(T) + T / (double)(n - 1) * CUBIC_D(T), 1e-9);
    pose_program_free(pp);
    /* all components and DOFs reconstruct the data at the frames (Eq. 3) */
    memset(job.use, 1, sizeof job.use);
    memset(job.mask, 1, sizeof job.mask);
    TH_EQ(t, pca_job_program(&env, &job, &pp, &e), 0);
    pose_eval(pp, env.time[7] - env.time[0], q);
    TH_NEAR(t, q[4] - env.neutral[4], 0.6 * env.control[n + 7], 1e-15);
    TH_NEAR(t, q[2] - env.neutral[2], 5.0, 1e-15);
    pose_program_free(pp);

    env.time[7] = env.time[6];
    TH_EQ(t, pca_job_program(&env, &job, &pp, &e), BF_EX_DATAERR);
    TH_CHECK(t, pp == NULL && strstr(e.msg, "sample 7") != NULL);
#undef CUBIC
#undef CUBIC_D
    pose_env_free(&env);
}

static void test_err(th_state *t)
{
    double a[4] = {1, -2, 3, 0}, b[4] = {1, -1, 2, 0.5};
    TH_NEAR(t, pca_err(a, b, 4, 0.5), 1.25, 1e-15);
    TH_NEAR(t, pca_err(a, NULL, 4, 0.5), 3.0, 1e-15);
    TH_NEAR(t, pca_err(a, a, 4, 0.5), 0.0, 0);
    /* Eq. 7: Sim = 1 - Err / Err_0 = 1 - 1.25 / 3 */
    double err = -1;
    TH_NEAR(t, pca_similarity(a, b, 4, 0.5, &err), 1 - 1.25 / 3.0, 1e-15);
    TH_NEAR(t, err, 1.25, 1e-15);
    TH_NEAR(t, pca_similarity(a, a, 4, 0.5, NULL), 1.0, 0);
    TH_NEAR(t, pca_similarity(a, NULL, 4, 0.5, &err), 0.0, 0);
    TH_NEAR(t, err, 3.0, 1e-15);
    double zero[4] = {0, 0, 0, 0}; /* a reference that does not turn */
    TH_CHECK(t, isnan(pca_similarity(zero, b, 4, 0.5, &err)));
    TH_NEAR(t, err, 2.25, 1e-15);
}

int main(void)
{
    th_state t = TH_INIT("test_pca");
    TH_RUN(&t, test_planted);
    TH_RUN(&t, test_sign_stability);
    TH_RUN(&t, test_constant_and_weights);
    TH_RUN(&t, test_bad_input);
    TH_RUN(&t, test_fft);
    TH_RUN(&t, test_spectra);
    TH_RUN(&t, test_job_program);
    TH_RUN(&t, test_err);
    return th_done(&t);
}
