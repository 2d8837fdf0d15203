/* spectra.c - FFT, dominant frequency, coherence, lag correlation (see
 * spectra.h). */
#include "spectra.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"

/* A radix-2 plan: twiddles exp(-2 pi i j / n), j < n/2, from cos/sin
 * directly (no recurrence, so errors stay at rounding level). */
typedef struct fft_plan {
    size_t n;
    double *c, *s;
} fft_plan;

static void plan_init(fft_plan *p, size_t n)
{
    assert(n >= 2 && (n & (n - 1)) == 0); /* radix 2 */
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

void spec_fft(double *re, double *im, size_t n, int inverse)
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

double spec_dominant_frequency(const double *x, size_t n, double fs,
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

size_t spec_coherence(const double *X, size_t rows, size_t n, const double *y,
                      size_t seg_len, double *coh)
{
    size_t L = seg_len, hop = seg_len / 2, nb = seg_len / 2 + 1;
    if (L < 2 || L > n)
        return 0;
    size_t K = 1 + (n - L) / hop;
    assert(K >= 1 && (K - 1) * hop + L <= n); /* segments inside x */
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

void spec_lag_correlation(const double *X, size_t rows, size_t n,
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
