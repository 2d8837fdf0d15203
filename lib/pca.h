/*
 * pca.h - movement components by PCA and what the paper does with them
 * (prefix pca_), paper Sections 2.4.1-2.4.5 (Eq. 1-8):
 *
 *   - pca_compute: neutral pose (row means, Eq. 3), SVD of the centred
 *     45 x N data (Eq. 1), the unit-norm movement components (columns of
 *     PC), singular values, eigenvalues and their fractions, control
 *     signals (Eq. 2), with a fixed sign rule;
 * Spectra of control signals are in spectra.h; the Eq. 5 / 8 pose
 * programs flown from these arrays (pose.h) and the Err / Sim measures of
 * Eq. 6-7 in pca_sim.h.
 *
 * Layout conventions (as in the session file): a data matrix is rows =
 * DOFs, columns = frames, row-major; pc[k * m + i] = DOF k of component i
 * (column i = component i, 0-based here, PC_{i+1} in the paper).
 *
 * "Eigenvalues".  The paper calls the diagonal of S (the singular values)
 * the eigenvalues and quotes them normalised to [0, 1] as "the percentage
 * of total posture variability a movement component is responsible for"
 * ("dominant components > 0.2", "PC6 eigenvalue 0.11", Fig. 3).  That
 * interpretation is the explained-variance fraction, so the paper's
 * numbers are `explained` here: lambda_i / sum lambda, with
 * lambda_i = s_i^2 / (N - 1) the eigenvalues of the covariance matrix
 * (`eigenvalues`).  s_i / sum s (`singular_fractions`) is kept too, for
 * comparison with a literal reading of "normalised S".
 */
#ifndef BF_PCA_H
#define BF_PCA_H

#include <stddef.h>

#include "bf.h"
#include "skel.h"

/* The sign rule, recorded as an attribute by the pca stage. */
#define PCA_SIGN_RULE                                                       \
    "each component's entry of largest |value| is positive; entries within " \
    "1e-9 of the largest |value| are ties, the lowest DOF index decides"
#define PCA_SIGN_TIE 1e-9

/* Results of pca_compute; every array is malloc'd and owned here. */
typedef struct pca_result {
    size_t m;                  /* DOFs (rows), 45 in the pipeline */
    size_t n;                  /* frames (columns) */
    double *neutral;           /* m: row means (rad), Eq. 3 */
    double *pc;                /* m x m, pc[k*m + i]: DOF k of component i;
                                  unit-norm columns (dimensionless) */
    double *singular;          /* m: singular values s_i of the (weighted)
                                  centred data, descending (rad) */
    double *eigenvalues;       /* m: s_i^2 / (N - 1) (rad^2) */
    double *explained;         /* m: eigenvalues / their sum (1): the
                                  paper's "normalised eigenvalues" */
    double *cumulative;        /* m: running sum of explained (1) */
    double *singular_fractions;/* m: s_i / sum s (1) */
    double *control;           /* m x n: control signals (rad), Eq. 2 */
    size_t rank;               /* components with s_i > 0 (numerically) */
    size_t n_constant;         /* DOFs exactly constant over the frames
                                  (excluded DOFs not counted) */
    int weighted;              /* 1 if weights other than 1 were used */
} pca_result;

/* Options of pca_compute. */
typedef struct pca_opts {
    /* m weights >= 0 or NULL (all 1).  The SVD is of diag(w) * centred
     * data; w = 0 excludes a DOF from the analysis.  Components are then
     * the unit-norm poses diag(1/w) v_i / |diag(1/w) v_i| (1 in place of
     * 1/w for w = 0), and the control signals their exact coordinates
     * (PC^-1 times the centred data), so neutral + PC * control still
     * reproduces the data exactly; without weights PC is orthogonal and
     * control = PC^T * centred data (Eq. 2).  An excluded DOF moves only
     * in one trailing zero-eigenvalue component equal to its unit vector;
     * likewise every exactly constant DOF (zero control signal). */
    const double *weight;
    /* DOF names for messages (m strings) or NULL ("row k"). */
    const char *const *names;
} pca_opts;

/* PCA of the m x n data (row-major, rad).  Requires n >= m >= 1, finite
 * data and at least one included DOF that is not constant.  Zero
 * singular values get a canonical basis of their null space (unit DOF
 * vectors where possible, chosen by a pivoted Gram-Schmidt), so results
 * are reproducible.  Every component then follows PCA_SIGN_RULE (control
 * signals flipped with it).  Returns 0 or BF_EX_DATAERR (too few frames,
 * non-finite value naming DOF and frame, everything constant, bad
 * weights), BF_EX_SOFTWARE (LAPACK failure).  out is zeroed on failure. */
int pca_compute(const double *data, size_t m, size_t n, const pca_opts *o,
                pca_result *out, bf_err *e);
void pca_free(pca_result *r);

/* Apply PCA_SIGN_RULE to v[0], v[stride], ... v[(m-1)*stride].  Returns
 * -1 if v was negated, else 1. */
int pca_sign_rule(double *v, size_t m, size_t stride);


#endif
