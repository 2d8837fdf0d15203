/*
 * dofrank - which DOFs of a movement component matter (paper Section
 * 2.4.4, Eq. 8).  A run flies one component i with its recorded control
 * signal, engaging only a subset k_eng of its DOFs:
 *     pose[k] = N_pose[k] + alpha_i(t) PC_i[k]  (k in k_eng), N_pose[k] else
 * and compares the yaw rate with Omega_45 (the recorded pose) by Sim
 * (Eq. 6-7).  Two kinds of run under dofrank.runs.<name>:
 *   top: M      engage the m DOFs of largest |PC_i[k]|, m = 1..M
 *               (sk_top_m: ties to the lower DOF index)
 *   engage / exclude: DOF selectors (sk_dof_select: labels, joint names,
 *               globs, the paper's Head and Abdomen: "Head", "*Hip.*");
 *               engage = only those (default all), exclude = minus those:
 *               e.g. "head and hips only", "PC1 without the head"
 *               (Section 4.1).
 * Each flight is a pose program (pca_job_program).  Reads /pca, writes
 * /dofrank/<name> (schema/dofrank.yaml).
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
#include "pose.h"
#include "posecfg.h"
#include "session.h"
#include "skel.h"
#include "subject.h"

enum { M = SK_NDOF };

static const cli_spec spec = {
    .stage = "dofrank",
    .usage = "dofrank [options] SESSION.h5",
    .summary = "Sim of one movement component flown with a subset of its "
               "DOFs: ranked by |PC_i[k]| or named (Eq. 8)",
    .n_positional = 1,
    .creates_session = 0,
};

typedef struct run {
    const char *name;
    long component;          /* 1-based */
    long top;                /* > 0: ranked sweep 1..top; 0: subset */
    unsigned char mask[M];   /* subset: DOFs engaged */
    size_t first_job, n_jobs;
    int order[M];            /* ranked: DOF indices by |PC| (filled later,
                                sk_top_m) */
    cfg_sec *sec;
    int aero_setting, aero;  /* enum subj_aero: setting, resolved */
    size_t ref_job;          /* the reference flight with the run's aero */
} run;

/* Set hit[k] = v for the DOFs any selector of list key of s names. */
static int apply_selectors(cfg_sec *s, const char *key, const char *doc,
                           unsigned char *hit, unsigned char v, bf_err *e)
{
    const char *const *sel;
    size_t ns;
    if (cfg_strings(s, key, NULL, 0, doc, &sel, &ns, e))
        return e->code;
    for (size_t i = 0; i < ns; i++) {
        unsigned char m[M] = {0};
        if (pose_select_dofs(s, key, sel[i], m, e))
            return e->code;
        for (int k = 0; k < M; k++)
            if (m[k])
                hit[k] = v;
    }
    return 0;
}

static int read_runs(cli_stage *st, int def_aero, run **out, size_t *count)
{
    /* the group's own datasets (/dofrank/time, /dofrank/reference) */
    static const char *const reserved[] = {"reference", "time",
                                            "aero_coefficients",
                                            "aero_moment_bias", NULL};
    bf_err *e = &st->err;
    cfg_sec *sec = cli_section(st);
    int absent = cfg_kind(sec, "runs") == CFG_ABSENT;
    cfg_sec *rs = cfg_sub(sec, "runs",
                          "named runs: {component, top} for the ranked "
                          "sweep, or {component, engage, exclude} for a "
                          "named subset; absent = {pc1: {component: 1, "
                          "top: 10}}");
    if (absent) {
        run *r = bf_calloc(1, sizeof *r);
        r->name = "pc1";
        r->component = 1;
        r->top = 10;
        r->sec = sec;
        r->aero_setting = def_aero;
        *out = r;
        *count = 1;
        return 0;
    }
    int nr = cfg_map_size(rs, e);
    if (e->code)
        return e->code;
    if (nr == 0) { /* nothing configured: main says so and skips */
        *out = NULL;
        *count = 0;
        return 0;
    }
    run *r = bf_calloc((size_t)nr, sizeof *r);
    *out = r;
    *count = (size_t)nr;
    for (int i = 0; i < nr; i++) {
        cfg_sec *s;
        if (cfg_map_name(rs, (size_t)i, "run", reserved, &r[i].name, e) ||
            cfg_map_entry(rs, (size_t)i, &s, e) ||
            cfg_int(s, "component", 1, 1, M,
                    "movement component flown (1 = PC1)", &r[i].component, e) ||
            subj_aero_setting(s, def_aero, &r[i].aero_setting, e))
            return e->code;
        r[i].sec = s;
        int has_top = cfg_kind(s, "top") != CFG_ABSENT;
        int has_sub = cfg_kind(s, "engage") != CFG_ABSENT ||
                      cfg_kind(s, "exclude") != CFG_ABSENT;
        if (has_top == has_sub)
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s: give either 'top' (ranked sweep) or "
                           "'engage' / 'exclude' (a named subset)",
                           cfg_where(s, NULL), cfg_name(s));
        if (has_top) {
            if (cfg_int(s, "top", 10, 1, M,
                        "engage the top m DOFs by |PC_i[k]|, m = 1..top",
                        &r[i].top, e))
                return e->code;
            continue;
        }
        /* engage: only the listed DOFs (absent or [] = all) */
        unsigned char eng[M];
        memset(eng, 0, sizeof eng);
        if (apply_selectors(s, "engage", "DOFs engaged (labels, joints or "
                            "globs; absent or [] = all)", eng, 1, e))
            return e->code;
        int listed = 0;
        for (int k = 0; k < M; k++)
            listed |= eng[k];
        if (!listed)
            memset(eng, 1, sizeof eng);
        if (
            apply_selectors(s, "exclude", "DOFs left at the neutral pose "
                            "(labels, joints or globs)", eng, 0, e))
            return e->code;
        int any = 0;
        for (int k = 0; k < M; k++)
            any |= eng[k];
        if (!any)
            return bf_fail(e, BF_EX_USAGE, "%s: %s: no DOF is left engaged",
                           cfg_where(s, NULL), cfg_name(s));
        memcpy(r[i].mask, eng, sizeof eng);
    }
    return 0;
}

static int write_run(ss_file *s, const run *r, const pca_job *jobs,
                     size_t N, double dt, const body_model *flown,
                     int own_ref, bf_err *e)
{
    const double *o45 = jobs[r->ref_job].omega;
    double err0 = pca_err(o45, NULL, N, dt); /* Eq. 7 */
    char p[512];
    size_t nj = r->n_jobs;
    double *sim = bf_malloc(nj * sizeof *sim), *err = bf_malloc(nj * sizeof *err);
    double *omega = bf_malloc(nj * N * sizeof *omega);
    long long *m = bf_malloc(nj * sizeof *m);
    const char *names[M];
    size_t nn = 0;
    for (size_t j = 0; j < nj; j++) {
        const pca_job *jb = &jobs[r->first_job + j];
        sim[j] = pca_similarity(o45, jb->omega, N, dt, &err[j]); /* Eq. 7 */
        memcpy(omega + j * N, jb->omega, N * sizeof *omega);
        long long cnt = 0;
        for (int k = 0; k < M; k++)
            cnt += jb->mask[k];
        m[j] = cnt;
    }
    if (r->top)
        for (long k = 0; k < r->top; k++)
            names[nn++] = sk_dof_name(r->order[k]);
    else
        for (int k = 0; k < M; k++)
            if (r->mask[k])
                names[nn++] = sk_dof_name(k);
    int rc = 0;
#define P(suffix) (snprintf(p, sizeof p, "/dofrank/%s/%s", r->name, suffix), p)
    if ((rc = ss_write_ints(s, P("m"), nj, m, e)) ||
        (rc = ss_write_vector(s, P("sim"), nj, sim, "1", e)) ||
        (rc = ss_write_vector(s, P("err"), nj, err, "rad", e)) ||
        (rc = ss_write_matrix(s, P("omega"), nj, N, omega, "rad/s", e)) ||
        (rc = ss_write_strings(s, P("dofs"), nn, names, e)))
        goto done;
    if (own_ref && /* a reference flown with the run's own coefficients */
        ((rc = ss_write_vector(s, P("reference"), N, o45, "rad/s", e)) ||
         (rc = ss_write_attr_double(s, P("reference"), "err_0", err0, e))))
        goto done;
    snprintf(p, sizeof p, "/dofrank/%s", r->name);
    if ((rc = ss_write_attr_double(s, p, "component", (double)r->component, e)) ||
        (rc = ss_write_attr_string(s, p, "kind", r->top ? "top" : "subset", e)) ||
        (rc = subj_aero_record(s, p, r->aero, flown, e)))
        goto done;
#undef P
done:
    free(sim);
    free(err);
    free(omega);
    free(m);
    return rc;
}

int main(int argc, char **argv)
{
    cli_stage st;
    pca_sim_opts so;
    body_model body;
    pose_env env;
    run *runs = NULL;
    size_t n_runs = 0, n_jobs = 0;
    pca_job *jobs = NULL;
    pose_env_init(&env);
    if (cli_start(&st, argc, argv, &spec))
        return cli_end(&st);
    bf_err *e = &st.err;
    int aero_set, aero;
    cfg_sec *sec = cli_section(&st);
    if (subj_aero_setting(sec, SUBJ_AERO_AUTO, &aero_set, e) ||
        read_runs(&st, aero_set, &runs, &n_runs) ||
        pca_sim_settings(sec, &so, e) ||
        subj_load(&st, &body) || cli_settings_done(&st) || st.done)
        goto done;
    if (n_runs == 0) { /* a stage with nothing to do leaves the session alone */
        cli_info(&st, "no runs configured (dofrank.runs is empty): nothing "
                 "to do, the session is left as it was");
        goto done;
    }
    if (cli_begin(&st)) /* one open, under the lock */
        goto done;
    pca_sim_need(&st);
    int has_fit = subj_fit_present(&st), any_fit;
    if (subj_aero_resolve(sec, aero_set, has_fit, &aero, e))
        goto done;
    any_fit = aero == SUBJ_AERO_FIT;
    for (size_t i = 0; i < n_runs; i++) {
        if (subj_aero_resolve(runs[i].sec, runs[i].aero_setting, has_fit,
                              &runs[i].aero, e))
            goto done;
        any_fit |= runs[i].aero == SUBJ_AERO_FIT;
    }
    if (any_fit)
        subj_fit_need(&st);
    if (cli_check(&st) || st.up_to_date)
        goto done;
    /* the two bodies: the subject file's and the calibrated one */
    body_model bodies[3];
    bodies[SUBJ_AERO_SUBJECT] = body;
    bodies[SUBJ_AERO_FIT] = body;
    if (any_fit) {
        subj_fit fit;
        if (subj_fit_read(st.session, &fit, e))
            goto done;
        subj_fit_apply(&fit, &bodies[SUBJ_AERO_FIT]);
    }
    if (pca_sim_load(st.session, &env, e))
        goto done;
    size_t N = env.n_frames;

    /* jobs: the reference (all components, all DOFs) with the section's
     * coefficients, one with the other coefficients when a run flies
     * them, then each run's */
    size_t other_ref = 0;
    n_jobs = 1;
    for (size_t i = 0; i < n_runs; i++)
        if (runs[i].aero != aero && !other_ref)
            other_ref = n_jobs++;
    for (size_t i = 0; i < n_runs; i++) {
        runs[i].ref_job = runs[i].aero == aero ? 0 : other_ref;
        runs[i].first_job = n_jobs;
        runs[i].n_jobs = runs[i].top ? (size_t)runs[i].top : 1;
        n_jobs += runs[i].n_jobs;
    }
    jobs = bf_calloc(n_jobs, sizeof *jobs);
    memset(jobs[0].use, 1, M);
    memset(jobs[0].mask, 1, M);
    jobs[0].body = &bodies[aero];
    if (other_ref) {
        memset(jobs[other_ref].use, 1, M);
        memset(jobs[other_ref].mask, 1, M);
        jobs[other_ref].body = &bodies[aero == SUBJ_AERO_FIT
                                           ? SUBJ_AERO_SUBJECT
                                           : SUBJ_AERO_FIT];
    }
    for (size_t i = 0; i < n_runs; i++) {
        run *r = &runs[i];
        int c = (int)r->component - 1;
        if (r->top) { /* Eq. 8: DOFs by decreasing |PC_c[k]| */
            double v[M];
            unsigned char sel[M];
            for (int k = 0; k < M; k++)
                v[k] = env.pc[k * M + c];
            sk_top_m(v, NULL, (int)r->top, sel, r->order);
        }
        for (size_t j = 0; j < r->n_jobs; j++) {
            pca_job *jb = &jobs[r->first_job + j];
            jb->body = &bodies[r->aero];
            jb->use[c] = 1;
            if (r->top)
                for (size_t k = 0; k <= j; k++)
                    jb->mask[r->order[k]] = 1;
            else
                memcpy(jb->mask, r->mask, M);
        }
    }
    pca_flights fl;
    if (pca_fly(&st, &env, &so, &bodies[aero], jobs, n_jobs, 0, "", &fl))
        goto done;
    const double dt = fl.dt, err0 = fl.err0, *o45 = fl.reference;
    ss_file *s = st.session;
    if (ss_write_vector(s, "/dofrank/time", N, env.time, "s", e) ||
        ss_write_vector(s, "/dofrank/reference", N, o45, "rad/s", e) ||
        ss_attach_scale(s, "/dofrank/reference", 0, "/dofrank/time", "time", e) ||
        ss_write_attr_double(s, "/dofrank", "err_0", err0, e) ||
        ss_write_attr_double(s, "/dofrank", "dt", dt / so.substeps, e) ||
        ss_write_attr_double(s, "/dofrank", "trim", so.trim_s, e) ||
        subj_aero_record(s, "/dofrank", aero, &bodies[aero], e))
        goto done;
    for (size_t i = 0; i < n_runs; i++)
        if (write_run(s, &runs[i], jobs, N, dt, &bodies[runs[i].aero],
                      runs[i].ref_job != 0, e))
            goto done;
    double t_written = bf_now();
    if (cli_commit(&st))
        goto done;
    pca_fly_report(&st, &env, &so, n_jobs, &fl, t_written);
    for (size_t i = 0; i < n_runs; i++) {
        const run *r = &runs[i];
        const double *ref = jobs[r->ref_job].omega;
        for (size_t j = 0; j < r->n_jobs; j++) {
            double sj = pca_similarity(ref, jobs[r->first_job + j].omega, N,
                                       dt, NULL);
            if (r->top)
                cli_info(&st, "  %s: PC%ld top %zu DOFs (+%s): Sim = %6.3f",
                         r->name, r->component, j + 1,
                         sk_dof_name(r->order[j]), sj);
            else
                cli_info(&st, "  %s: PC%ld subset: Sim = %6.3f", r->name,
                         r->component, sj);
        }
    }
done:
    if (jobs)
        pca_jobs_free(jobs, n_jobs);
    free(jobs);
    free(runs);
    pose_env_free(&env);
    return cli_end(&st);
}
