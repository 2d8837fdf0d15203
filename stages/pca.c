/*
 * pca - movement components of a session by PCA (paper Eq. 1-3,
 * Sections 2.4.1 and 2.4.5), their dominant frequencies, their coherence
 * with the measured yaw rate and the lag correlations of the top control
 * signals.  Reads /euler/{angles,time,yaw_rate}, writes /pca
 * (schema/pca.yaml).  -v prints the elapsed time of each step.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "cli.h"
#include "config.h"
#include "pca.h"
#include "pose.h"
#include "posecfg.h"
#include "spectra.h"
#include "session.h"
#include "skel.h"

enum { M = SK_NDOF };

static const cli_spec spec = {
    .stage = "pca",
    .usage = "pca [options] SESSION.h5",
    .summary = "movement components of /euler by PCA (Eq. 1-3), their "
               "spectra, coherence with the yaw rate and lag correlations",
    .n_positional = 1,
    .creates_session = 0,
};

typedef struct settings {
    double start, duration;     /* window (s from the first frame; 0 = all) */
    double weight[M];           /* 0 = excluded */
    double f_min;               /* Hz */
    double segment;             /* s, Welch segment */
    long n_synergy;             /* top components for lag correlation */
    double max_lag;             /* s */
} settings;

static int read_settings(cli_stage *st, settings *o)
{
    bf_err *e = &st->err;
    cfg_sec *sec = cli_section(st);
    cfg_sec *win = cfg_sub(sec, "window", "time window analysed");
    if (cfg_double(win, "start", 0, 0, 86400,
                   "start of the window, s after the first frame",
                   &o->start, e) ||
        cfg_double(win, "duration", 0, 0, 86400,
                   "length of the window, s (0 = to the end)", &o->duration,
                   e))
        return e->code;

    for (int k = 0; k < M; k++)
        o->weight[k] = 1.0;
    cfg_sec *w = cfg_sub(sec, "weights",
                         "DOF weights (DOF selector - label, joint, glob, Abdomen / Head: "
                         "weight >= 0), applied "
                         "in order; the SVD is of diag(w) * data");
    int nw = cfg_map_size(w, e);
    if (nw < 0 || e->code)
        return e->code ? e->code : BF_EX_USAGE;
    for (int i = 0; i < nw; i++) {
        const char *key = cfg_map_key(w, (size_t)i);
        double v;
        unsigned char hit[M] = {0};
        if (cfg_double(w, key, 1.0, 0, 1e6, "weight", &v, e) ||
            pose_select_dofs(w, key, key, hit, e))
            return e->code;
        for (int k = 0; k < M; k++)
            if (hit[k])
                o->weight[k] = v;
    }
    const char *const *ex;
    size_t nex;
    if (cfg_strings(sec, "exclude", NULL, 0,
                    "DOFs left out of the analysis (labels, joints or globs); they "
                    "keep their own zero-eigenvalue components",
                    &ex, &nex, e))
        return e->code;
    for (size_t i = 0; i < nex; i++) {
        unsigned char hit[M] = {0};
        if (pose_select_dofs(sec, "exclude", ex[i], hit, e))
            return e->code;
        for (int k = 0; k < M; k++)
            if (hit[k])
                o->weight[k] = 0;
    }

    cfg_sec *sp = cfg_sub(sec, "spectrum", "dominant frequency and coherence");
    if (cfg_double(sp, "min_frequency", 0.05, 0, 1000,
                   "lowest frequency a dominant frequency may have, Hz "
                   "(ignores slow drift)", &o->f_min, e) ||
        cfg_double_gt(sp, "segment", 8.0, 0, 3600,
                      "Welch segment length for the coherence with the yaw "
                      "rate, s (rounded to a power of 2 of frames)",
                      &o->segment, e))
        return e->code;
    cfg_sec *sy = cfg_sub(sec, "synergy",
                          "lag and correlation of the top control signals "
                          "(Section 2.4.5)");
    if (cfg_int(sy, "components", 6, 2, M, "how many top components",
                &o->n_synergy, e) ||
        cfg_double(sy, "max_lag", 2.0, 0, 3600,
                   "largest lag searched, s", &o->max_lag, e))
        return e->code;
    return 0;
}

/* Frames [j0, j1) of the window; error if it holds too few. */
static int window(const settings *o, const double *t, size_t n, size_t *j0,
                  size_t *j1, bf_err *e)
{
    double a = t[0] + o->start;
    double b = o->duration > 0 ? a + o->duration : INFINITY;
    size_t i = 0;
    while (i < n && t[i] < a - 1e-9)
        i++;
    size_t j = i;
    while (j < n && t[j] <= b + 1e-9)
        j++;
    *j0 = i, *j1 = j;
    if (j - i < M)
        return bf_fail(e, BF_EX_DATAERR,
                       "/euler/angles: only %zu frames%s (%.3f s): PCA of 45 "
                       "DOFs needs at least 45 frames",
                       j - i,
                       (o->start > 0 || o->duration > 0) ? " in the window"
                                                         : "",
                       j > i ? t[j - 1] - t[i] : 0.0);
    return 0;
}

/* Power of 2 frames nearest to seconds * fs, halved until at least 3
 * segments fit; 0 if the recording is too short for a coherence.  The
 * doubling stops at the recording's length: a segment longer than the
 * recording is the recording (and L cannot overflow). */
static size_t welch_length(double seconds, double fs, size_t n)
{
    double want = seconds * fs;
    size_t L = 16;
    while ((double)L * 1.41421356 < want && L <= n)
        L <<= 1;
    while (L > 16 && L > n / 2)
        L >>= 1;
    return L <= n / 2 ? L : 0;
}

static int write_all(cli_stage *st, const settings *o, const pca_result *r,
                     const double *time, const double *yaw)
{
    ss_file *s = st->session;
    bf_err *e = &st->err;
    size_t n = r->n;
    const char *const *names = sk_dof_names();
    double t0 = bf_now();

    /* sampling rate, checked for even sampling */
    double fs = (double)(n - 1) / (time[n - 1] - time[0]);
    double worst = 0;
    for (size_t j = 1; j < n; j++)
        worst = fmax(worst, fabs((time[j] - time[j - 1]) * fs - 1));
    if (worst > 0.5)
        cli_info(st, "warning: frames are unevenly spaced (dropped frames? up to %.0f %% off "
                 "the mean interval); spectra assume %.6g Hz",
                 100 * worst, fs);

    /* dominant frequency of each control signal and of the yaw rate */
    double domf[M], fyaw = spec_dominant_frequency(yaw, n, fs, o->f_min);
    for (int i = 0; i < M; i++)
        domf[i] = spec_dominant_frequency(r->control + (size_t)i * n, n, fs,
                                          o->f_min);
    /* coherence with the yaw rate */
    size_t L = welch_length(o->segment, fs, n), nb = L ? L / 2 + 1 : 1, K = 0;
    double *coh = bf_malloc(M * nb * sizeof *coh), *cf = bf_malloc(nb * sizeof *cf);
    double ycoh[M];
    if (L) {
        K = spec_coherence(r->control, M, n, yaw, L, coh);
        for (size_t b = 0; b < nb; b++)
            cf[b] = (double)b * fs / (double)L;
    } else {
        cli_info(st, "warning: %zu frames are too few for a coherence "
                 "estimate; /pca/coherence is NaN", n);
        for (size_t i = 0; i < M * nb; i++)
            coh[i] = NAN;
        cf[0] = 0;
    }
    for (int i = 0; i < M; i++) {
        double bi = isfinite(fyaw) && L ? fyaw * (double)L / fs : NAN;
        ycoh[i] = isfinite(bi) ? coh[(size_t)i * nb + (size_t)lround(bi)] : NAN;
    }
    /* lag correlation of the top control signals (Section 2.4.5) */
    size_t ms = (size_t)o->n_synergy;
    size_t maxlag = (size_t)lround(o->max_lag * fs);
    if (maxlag >= n)
        maxlag = n - 1;
    long *lag = bf_malloc(ms * ms * sizeof *lag);
    double *corr = bf_malloc(ms * ms * sizeof *corr);
    double *lag_s = bf_malloc(ms * ms * sizeof *lag_s);
    spec_lag_correlation(r->control, ms, n, maxlag, lag, corr);
    for (size_t i = 0; i < ms * ms; i++)
        lag_s[i] = (double)lag[i] / fs;
    double t1 = bf_now();

    size_t dims2[2];
    int rc = 0;
    if ((rc = ss_write_strings(s, "/pca/dof_names", M, names, e)) ||
        (rc = ss_write_vector(s, "/pca/time", n, time, "s", e)) ||
        (rc = ss_write_vector(s, "/pca/neutral_pose", M, r->neutral, "rad", e)) ||
        (rc = ss_attach_scale(s, "/pca/neutral_pose", 0, "/pca/dof_names", "dof", e)) ||
        (rc = ss_write_matrix(s, "/pca/pc", M, M, r->pc, "1", e)) ||
        (rc = ss_attach_scale(s, "/pca/pc", 0, "/pca/dof_names", "dof", e)) ||
        (rc = ss_write_vector(s, "/pca/singular_values", M, r->singular, "rad", e)) ||
        (rc = ss_write_vector(s, "/pca/eigenvalues", M, r->eigenvalues, "rad^2", e)) ||
        (rc = ss_write_vector(s, "/pca/explained", M, r->explained, "1", e)) ||
        (rc = ss_write_vector(s, "/pca/cumulative", M, r->cumulative, "1", e)) ||
        (rc = ss_write_vector(s, "/pca/singular_fractions", M, r->singular_fractions, "1", e)) ||
        (rc = ss_write_matrix_f32(s, "/pca/control_signals", M, n, r->control,
                                  "rad", e)) ||
        (rc = ss_attach_scale(s, "/pca/control_signals", 1, "/pca/time", "time", e)) ||
        (rc = ss_write_vector(s, "/pca/dominant_frequency", M, domf, "Hz", e)) ||
        (rc = ss_write_vector(s, "/pca/yaw_rate_frequency", 1, &fyaw, "Hz", e)) ||
        (rc = ss_write_vector(s, "/pca/coherence_frequency", nb, cf, "Hz", e)) ||
        (rc = ss_write_matrix(s, "/pca/coherence", M, nb, coh, "1", e)) ||
        (rc = ss_attach_scale(s, "/pca/coherence", 1, "/pca/coherence_frequency", "frequency", e)) ||
        (rc = ss_write_vector(s, "/pca/yaw_coherence", M, ycoh, "1", e)))
        goto done;
    dims2[0] = dims2[1] = ms;
    if ((rc = ss_write(s, "/pca/synergy/lag", 2, dims2, lag_s, "s", e)) ||
        (rc = ss_write(s, "/pca/synergy/correlation", 2, dims2, corr, "1", e)))
        goto done;
    if ((rc = ss_write_attr_string(s, "/pca", "sign_rule", PCA_SIGN_RULE, e)) ||
        (rc = ss_write_attr_string(s, "/pca", "eigenvalue_convention",
              "eigenvalues = s^2/(N-1) (covariance eigenvalues); explained = "
              "eigenvalues / sum: the paper's normalised eigenvalues (Fig. 3, "
              "'PC6 eigenvalue 0.11'); singular_fractions = s / sum s", e)) ||
        (rc = ss_write_attr_double(s, "/pca", "rank", (double)r->rank, e)) ||
        (rc = ss_write_attr_double(s, "/pca", "constant_dofs", (double)r->n_constant, e)) ||
        (rc = ss_write_attr_double(s, "/pca", "weighted", (double)r->weighted, e)) ||
        (rc = ss_write_attr_double(s, "/pca", "sampling_rate", fs, e)) ||
        (rc = ss_write_attr_double(s, "/pca", "window_start", time[0], e)) ||
        (rc = ss_write_attr_double(s, "/pca", "window_end", time[n - 1], e)) ||
        (rc = ss_write_attr_double(s, "/pca/coherence", "segment_frames", (double)L, e)) ||
        (rc = ss_write_attr_double(s, "/pca/coherence", "segments", (double)K, e)) ||
        (rc = ss_write_attr_double(s, "/pca/synergy/lag", "max_lag", (double)maxlag / fs, e)))
        goto done;

    cli_verbose(st, "spectra, coherence (%zu segments of %zu frames) and lag "
                "correlations: %.3f s; writing the datasets: %.3f s", K, L,
                t1 - t0, bf_now() - t1);
    cli_info(st, "45 DOFs x %zu frames (%.1f s at %.4g Hz), rank %zu, %zu "
             "constant DOFs; yaw rate at %.3f Hz", n, time[n - 1] - time[0],
             fs, r->rank, r->n_constant, fyaw);
    for (int i = 0; i < 6; i++)
        cli_info(st, "  PC%-2d explained %5.3f (cum. %5.3f)  dominant %6.3f Hz"
                 "  coherence with yaw rate %4.2f", i + 1, r->explained[i],
                 r->cumulative[i], domf[i], ycoh[i]);
done:
    free(coh);
    free(cf);
    free(lag);
    free(corr);
    free(lag_s);
    return rc;
}

int main(int argc, char **argv)
{
    cli_stage st;
    settings o;
    double *angles = NULL, *time = NULL, *yaw = NULL, *win = NULL;
    pca_result r;
    memset(&r, 0, sizeof r);
    if (cli_start(&st, argc, argv, &spec))
        return cli_end(&st);
    if (read_settings(&st, &o) || cli_settings_done(&st) || st.done)
        return cli_end(&st);
    static const char *const inputs[] = {"/euler/angles", "/euler/time",
                                         "/euler/yaw_rate"};
    if (cli_open(&st, inputs, BF_LEN(inputs)) || st.up_to_date)
        return cli_end(&st);

    bf_err *e = &st.err;
    size_t rows, n, nt, ny, c1;
    double t0 = bf_now();
    if (ss_read_matrix_finite(st.session, "/euler/angles", M, 0, &rows, &n,
                              &angles, e) ||
        ss_read_matrix_finite(st.session, "/euler/time", n, 1, &nt, &c1, &time,
                              e) ||
        ss_read_matrix(st.session, "/euler/yaw_rate", n, 1, &ny, &c1, &yaw, e))
        goto done;
    for (size_t j = 1; j < n; j++)
        if (!(time[j] > time[j - 1])) {
            bf_fail(e, BF_EX_DATAERR,
                    "%s: /euler/time is not strictly increasing at frame %zu",
                    ss_path(st.session), j);
            goto done;
        }
    for (size_t j = 0; j < n; j++)
        if (!isfinite(yaw[j])) {
            bf_fail(e, BF_EX_DATAERR,
                    "%s: /euler/yaw_rate is not finite at frame %zu "
                    "(t = %.4f s)", ss_path(st.session), j, time[j]);
            goto done;
        }
    size_t j0, j1;
    if (n < 1) {
        bf_fail(e, BF_EX_DATAERR, "%s: /euler/angles has no frames",
                ss_path(st.session));
        goto done;
    }
    if (window(&o, time, n, &j0, &j1, e)) {
        bf_context(e, "%s: ", ss_path(st.session));
        goto done;
    }
    size_t nw = j1 - j0;
    win = bf_malloc(M * nw * sizeof *win);
    for (size_t k = 0; k < M; k++)
        memcpy(win + k * nw, angles + k * n + j0, nw * sizeof *win);
    double t1 = bf_now();
    pca_opts po = {.weight = o.weight, .names = sk_dof_names()};
    if (pca_compute(win, M, nw, &po, &r, e)) {
        bf_context(e, "%s: /euler/angles: ", ss_path(st.session));
        goto done;
    }
    double t2 = bf_now();
    cli_verbose(&st, "read /euler: %.3f s; PCA (SVD of the centred 45 x %zu "
                "data, control signals): %.3f s", t1 - t0, nw, t2 - t1);
    if (write_all(&st, &o, &r, time + j0, yaw + j0))
        goto done;
    double t3 = bf_now();
    if (cli_commit(&st))
        goto done;
    cli_verbose(&st, "write and commit: %.3f s; total %.3f s", bf_now() - t3,
                bf_now() - t0);
done:
    pca_free(&r);
    free(angles);
    free(time);
    free(yaw);
    free(win);
    return cli_end(&st);
}
