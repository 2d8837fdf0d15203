/*
 * spectra.h - spectra of sampled signals (prefix spec_): a radix-2 FFT,
 * the dominant frequency of a signal (periodogram peak), Welch
 * magnitude-squared coherence, and lag and correlation of pairs of
 * signals.  The paper uses them on control signals (Section 4.1: "the
 * same fundamental frequency as the recorded yaw rate"; Section 2.4.5:
 * candidate synergies).  Pure functions of their arguments.
 */
#ifndef BF_SPECTRA_H
#define BF_SPECTRA_H

#include <stddef.h>

/* In-place complex FFT of length n (a power of 2): X_k = sum_j x_j
 * exp(-2 pi i jk/n) (inverse: + sign, no 1/n).  re, im: n values. */
void spec_fft(double *re, double *im, size_t n, int inverse);

/* Dominant frequency (Hz) of x (n samples at fs Hz): the peak of the
 * periodogram of the Hann-windowed, mean-removed signal zero-padded to a
 * power of 2 >= 2n, over frequencies >= f_min (and > 0), refined by a
 * parabola through the log-power of the peak bin and its neighbours.
 * Returns NaN if x is constant or n < 4. */
double spec_dominant_frequency(const double *x, size_t n, double fs,
                               double f_min);

/* Welch-averaged magnitude-squared coherence of each of the `rows`
 * signals X[r*n .. r*n+n-1] with y (n samples): Hann-windowed segments of
 * seg_len samples (a power of 2, <= n), 50 % overlap, mean removed per
 * segment; trailing samples that fill no segment are not used.
 * coh[r*(seg_len/2+1) + b] is the coherence at b * fs / seg_len Hz, in
 * [0, 1] (0 where either spectrum vanishes).  Returns the number of
 * segments averaged (with 1 segment the coherence is 1 everywhere). */
size_t spec_coherence(const double *X, size_t rows, size_t n, const double *y,
                      size_t seg_len, double *coh);

/* Lag and correlation of pairs of signals (Section 2.4.5): for rows i, j
 * of X (rows x n, zero-mean signals such as control signals), the lag
 * tau in [-max_lag, max_lag] frames maximising |r_ij(tau)|,
 * r_ij(tau) = sum_t x_i(t) x_j(t + tau) / sqrt(E_i E_j) (sum over the
 * overlap), and r_ij at that lag.  tau > 0: x_j follows x_i by tau frames.
 * lag[i*rows + j] (frames; lag[j][i] = -lag[i][j]) and corr[i*rows + j]
 * (signed, symmetric, diagonal 1); a signal of zero energy gives 0 and 0.
 * Ties in |r| go to the smaller |tau|.  max_lag < n. */
void spec_lag_correlation(const double *X, size_t rows, size_t n,
                          size_t max_lag, long *lag, double *corr);

#endif
