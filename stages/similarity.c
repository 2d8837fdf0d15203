/*
 * similarity - how many movement components a manoeuvre needs (paper
 * Section 2.4.3, Eq. 5-7).  For each n of a list, the session is flown in
 * the skydiver simulator with pose_n(t) = neutral + sum_{i<=n} alpha_i(t)
 * PC_i (Eq. 5, recorded control signals), and its yaw rate Omega_n is
 * compared with Omega_45, the flight of the exact recorded pose:
 *     Err_n = sum_k |Omega_45(k) - Omega_n(k)| dt          (Eq. 6)
 *     Sim_n = 1 - Err_n / Err_0,  Err_0 = sum_k |Omega_45(k)| dt  (Eq. 7)
 * n = 0 follows Eq. 7's definition (Err_0, Sim_0 = 0: "the skydiver does
 * not manoeuvre"); the simulated flight of the neutral pose is still
 * stored as its Omega row, and its own similarity as the attribute
 * sim_neutral_simulated.  Reads /pca, writes /similarity
 * (schema/similarity.yaml).  Simulations run in parallel (threads).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "body.h"
#include "cli.h"
#include "config.h"
#include "pca.h"
#include "pca_sim.h"
#include "session.h"
#include "skel.h"
#include "subject.h"

enum { M = SK_NDOF };

static const cli_spec spec = {
    .stage = "similarity",
    .usage = "similarity [options] SESSION.h5",
    .summary = "Sim_n and Err_n of the flights with the first n movement "
               "components against the recorded pose (Eq. 5-7)",
    .n_positional = 1,
    .creates_session = 0,
};

/* The list of n: integers in [0, 45], each once. */
static int read_counts(cfg_sec *sec, long **out, size_t *count, bf_err *e)
{
    static const double def[] = {0, 1, 2, 3, 4, 5, 6, 7, 8,
                                 9, 10, 11, 12, 13, 14, 15, 45};
    const double *v;
    size_t nv;
    if (cfg_doubles(sec, "n", def, BF_LEN(def),
                    "numbers of leading components flown (Eq. 5); 45 = the "
                    "recorded pose", &v, &nv, e))
        return e->code;
    if (nv == 0)
        return bf_fail(e, BF_EX_USAGE, "%s: %s.n: the list is empty",
                       cfg_where(sec, "n"), cfg_name(sec));
    long *n = bf_malloc(nv * sizeof *n);
    for (size_t i = 0; i < nv; i++) {
        if (v[i] != floor(v[i]) || v[i] < 0 || v[i] > M) {
            free(n);
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s.n: expected whole numbers 0..45, got %g",
                           cfg_where(sec, "n"), cfg_name(sec), v[i]);
        }
        n[i] = (long)v[i];
        for (size_t j = 0; j < i; j++)
            if (n[j] == n[i]) {
                free(n);
                return bf_fail(e, BF_EX_USAGE, "%s: %s.n: %ld is listed twice",
                               cfg_where(sec, "n"), cfg_name(sec), (long)v[i]);
            }
    }
    *out = n;
    *count = nv;
    return 0;
}

int main(int argc, char **argv)
{
    cli_stage st;
    pca_sim_opts so;
    body_model body;
    pose_env env;
    long *ns = NULL;
    size_t count = 0, n_jobs = 0;
    pca_job *jobs = NULL;
    double *omega = NULL, *sim = NULL, *err = NULL;
    long long *nll = NULL, *settled = NULL;
    pose_env_init(&env);
    if (cli_start(&st, argc, argv, &spec))
        return cli_end(&st);
    bf_err *e = &st.err;
    cfg_sec *sec = cli_section(&st);
    int aero_set, aero;
    subj_fit fit;
    if (read_counts(sec, &ns, &count, e) || pca_sim_settings(sec, &so, e) ||
        subj_aero_setting(sec, SUBJ_AERO_AUTO, &aero_set, e) ||
        subj_load(&st, &body) || cli_settings_done(&st) || st.done)
        goto done;
    if (cli_begin(&st)) /* one open, under the lock */
        goto done;
    pca_sim_need(&st);
    if (subj_aero_resolve(sec, aero_set, subj_fit_present(&st), &aero, e))
        goto done;
    if (aero == SUBJ_AERO_FIT)
        subj_fit_need(&st);
    if (cli_check(&st) || st.up_to_date)
        goto done;
    if (aero == SUBJ_AERO_FIT) {
        if (subj_fit_read(st.session, &fit, e))
            goto done;
        subj_fit_apply(&fit, &body);
    }
    if (pca_sim_load(st.session, &env, e))
        goto done;
    size_t N = env.n_frames;

    /* jobs: one per n, plus the reference (45) unless listed */
    size_t ref = count;
    for (size_t i = 0; i < count; i++)
        if (ns[i] == M)
            ref = i;
    n_jobs = count + (ref == count);
    jobs = bf_calloc(n_jobs, sizeof *jobs);
    for (size_t j = 0; j < n_jobs; j++) {
        long n = j < count ? ns[j] : M;
        for (int i = 0; i < M; i++) {
            jobs[j].use[i] = i < n;
            jobs[j].mask[i] = 1;
        }
    }
    pca_flights fl;
    if (pca_fly(&st, &env, &so, &body, jobs, n_jobs, ref,
                "; see /similarity/trim_settled", &fl))
        goto done;

    /* Eq. 6-7 */
    const double dt = fl.dt, err0 = fl.err0, *o45 = fl.reference;
    double sim_neutral = NAN;
    omega = bf_malloc(count * N * sizeof *omega);
    sim = bf_malloc(count * sizeof *sim);
    err = bf_malloc(count * sizeof *err);
    nll = bf_malloc(count * sizeof *nll);
    settled = bf_malloc(n_jobs * sizeof *settled);
    for (size_t j = 0; j < n_jobs; j++)
        settled[j] = jobs[j].trim.settled;
    for (size_t i = 0; i < count; i++) {
        memcpy(omega + i * N, jobs[i].omega, N * sizeof *omega);
        nll[i] = ns[i];
        sim[i] = pca_similarity(o45, ns[i] == 0 ? NULL : jobs[i].omega, N,
                                dt, &err[i]);
        if (ns[i] == 0 && err0 > 0)
            sim_neutral = pca_similarity(o45, jobs[i].omega, N, dt, NULL);
    }

    ss_file *s = st.session;
    size_t tsn = count + (ref == count);
    if (ss_write_ints(s, "/similarity/n", count, nll, e) ||
        ss_write_vector(s, "/similarity/time", N, env.time, "s", e) ||
        ss_write_vector(s, "/similarity/sim", count, sim, "1", e) ||
        ss_write_vector(s, "/similarity/err", count, err, "rad", e) ||
        ss_write_matrix_f32(s, "/similarity/omega", count, N, omega, "rad/s",
                            e) ||
        ss_attach_scale(s, "/similarity/omega", 1, "/similarity/time", "time", e) ||
        ss_write_f32(s, "/similarity/reference", 1, (size_t[]){N}, o45,
                     "rad/s", e) ||
        ss_attach_scale(s, "/similarity/reference", 0, "/similarity/time", "time", e) ||
        ss_write_ints(s, "/similarity/trim_settled", tsn, settled, e) ||
        ss_write_attr_double(s, "/similarity", "err_0", err0, e) ||
        ss_write_attr_double(s, "/similarity/sim", "sim_neutral_simulated", sim_neutral, e) ||
        ss_write_attr_double(s, "/similarity", "dt", dt / so.substeps, e) ||
        ss_write_attr_double(s, "/similarity", "trim", so.trim_s, e) ||
        subj_aero_record(s, "/similarity", aero, &body, e) ||
        ss_write_attr_string(s, "/similarity", "definition",
            "Eq. 6-7: err_n = sum |reference - omega_n| dt, sim_n = 1 - "
            "err_n / err_0, err_0 = sum |reference| dt; reference = flight "
            "of the recorded pose (all 45 components); n = 0 per Eq. 7 "
            "(sim 0), its omega row is the simulated neutral pose", e))
        goto done;
    double t_written = bf_now();
    if (cli_commit(&st))
        goto done;
    pca_fly_report(&st, &env, &so, n_jobs, &fl, t_written);
    cli_info(&st, "Err_0 = %.4g rad", err0);
    for (size_t i = 0; i < count; i++)
        cli_info(&st, "  Sim_%-2ld = %6.3f", ns[i], sim[i]);
done:
    if (jobs)
        pca_jobs_free(jobs, n_jobs);
    free(jobs);
    free(ns);
    free(omega);
    free(sim);
    free(err);
    free(nll);
    free(settled);
    pose_env_free(&env);
    return cli_end(&st);
}
