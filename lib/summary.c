/* summary.c - the key numbers of one session (see summary.h). */
#include "summary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <xxhash.h>

#include "skel.h"

enum { NDOF = SK_NDOF };

uint64_t sm_mix(uint64_t h, const void *p, size_t len)
{
    uint64_t two[2] = {h, XXH3_64bits(p, len)};
    return XXH3_64bits(two, sizeof two);
}

static void mix_name(sm_session *m, const char *what, const char *name)
{
    m->hash = sm_mix(m->hash, what, strlen(what) + 1);
    m->hash = sm_mix(m->hash, name, strlen(name) + 1);
}

/* A numeric dataset into *v (n values; malloc'd), hashed.  Missing = 1
 * (not an error: *v = NULL), other failures the error code. */
static int rd(ss_file *s, sm_session *m, const char *path, size_t *n,
              double **v, bf_err *e)
{
    int rank;
    size_t dims[3];
    *v = NULL;
    *n = 0;
    if (!ss_exists(s, path)) {
        mix_name(m, "absent", path);
        return 1;
    }
    if (ss_read(s, path, &rank, dims, v, e))
        return e->code;
    *n = dims[0] * dims[1] * dims[2];
    mix_name(m, "dataset", path);
    m->hash = sm_mix(m->hash, dims, sizeof dims);
    m->hash = sm_mix(m->hash, *v, *n * sizeof **v);
    return 0;
}

/* The first value of a dataset, NaN when absent or empty. */
static int rd1(ss_file *s, sm_session *m, const char *path, double *x,
               bf_err *e)
{
    size_t n;
    double *v;
    int rc = rd(s, m, path, &n, &v, e);
    *x = rc == 0 && n > 0 ? v[0] : NAN;
    free(v);
    return rc > 1 ? rc : 0;
}

/* A number attribute (NaN when absent), hashed. */
static int attr_num(ss_file *s, sm_session *m, const char *obj,
                    const char *name, double *x, bf_err *e)
{
    bf_err e2;
    bf_err_clear(&e2);
    *x = NAN;
    int rc = ss_read_attr_double(s, obj, name, x, &e2);
    if (rc && rc != BF_EX_NOINPUT) {
        *e = e2;
        return rc;
    }
    mix_name(m, obj, name);
    m->hash = sm_mix(m->hash, x, sizeof *x);
    return 0;
}

/* A string attribute (malloc'd; "" when absent), hashed. */
static int attr_str(ss_file *s, sm_session *m, const char *obj,
                    const char *name, char **x, bf_err *e)
{
    bf_err e2;
    bf_err_clear(&e2);
    int rc = ss_read_attr_string(s, obj, name, x, &e2);
    if (rc && rc != BF_EX_NOINPUT) {
        *e = e2;
        return rc;
    }
    if (!*x)
        *x = bf_strdup("");
    mix_name(m, obj, name);
    mix_name(m, "=", *x);
    return 0;
}

static int strings(ss_file *s, sm_session *m, const char *path, size_t *n,
                   char ***v, bf_err *e)
{
    *v = NULL;
    *n = 0;
    if (!ss_exists(s, path))
        return 1;
    if (ss_read_strings(s, path, n, v, e))
        return e->code;
    for (size_t i = 0; i < *n; i++)
        mix_name(m, path, (*v)[i]);
    return 0;
}

static int children(ss_file *s, sm_session *m, const char *group,
                    size_t *n, char ***v, bf_err *e)
{
    *v = NULL;
    *n = 0;
    if (!ss_exists(s, group))
        return 0;
    if (ss_list_children(s, group, n, v, e))
        return e->code;
    /* a name that breaks the name rule (a file not written by bodyflight)
     * is left out and counted, as `bfq ls` does: no caller sees it */
    size_t k = 0;
    for (size_t i = 0; i < *n; i++) {
        if (!bf_name_ok((*v)[i])) {
            free((*v)[i]);
            m->n_unsafe++;
            continue;
        }
        (*v)[k++] = (*v)[i];
        mix_name(m, group, (*v)[k - 1]);
    }
    *n = k;
    return 0;
}

static int read_pca(ss_file *s, sm_session *m, bf_err *e)
{
    size_t n;
    double *v = NULL;
    int rc;
    if ((rc = rd(s, m, "/pca/explained", &n, &v, e)) > 1)
        return rc;
    m->pc1_explained = rc == 0 && n ? v[0] : NAN;
    free(v);
    if ((rc = rd(s, m, "/pca/dominant_frequency", &n, &v, e)) > 1)
        return rc;
    m->pc1_frequency = rc == 0 && n ? v[0] : NAN;
    free(v);
    if ((rc = rd1(s, m, "/pca/yaw_rate_frequency", &m->yaw_rate_frequency, e)))
        return rc;
    if ((rc = rd(s, m, "/pca/pc", &n, &v, e)) > 1)
        return rc;
    if (rc == 0 && n != (size_t)NDOF * NDOF) {
        free(v);
        return bf_fail(e, BF_EX_DATAERR, "%s: /pca/pc: expected 45 x 45 "
                       "values, found %zu", ss_path(s), n);
    }
    m->pc = rc == 0 ? v : NULL;
    if ((rc = strings(s, m, "/pca/dof_names", &m->n_dof, &m->dof_names, e)) > 1)
        return rc;
    return 0;
}

static int read_similarity(ss_file *s, sm_session *m, double thr, bf_err *e)
{
    long long *n = NULL;
    double *sim = NULL, *ts = NULL;
    size_t nn = 0, ns, nts;
    int rc = 0;
    m->sim_1 = m->n_needed = m->n_max = m->sim_at_max = NAN;
    m->sim_1_index = -1;
    if (!ss_exists(s, "/similarity/n"))
        return 0;
    if (ss_read_ints(s, "/similarity/n", &nn, &n, e))
        return e->code;
    mix_name(m, "dataset", "/similarity/n");
    m->hash = sm_mix(m->hash, n, nn * sizeof *n);
    if ((rc = rd(s, m, "/similarity/sim", &ns, &sim, e)) > 1)
        goto done;
    rc = 0;
    if (ns != nn) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: /similarity/sim has %zu values "
                     "and /similarity/n %zu", ss_path(s), ns, nn);
        goto done;
    }
    for (size_t i = 0; i < nn; i++) {
        if (n[i] == 1) {
            m->sim_1 = sim[i];
            m->sim_1_index = (int)i;
        }
        if (n[i] < NDOF && sim[i] >= thr &&
            (isnan(m->n_needed) || (double)n[i] < m->n_needed))
            m->n_needed = (double)n[i];
        if (n[i] < NDOF && (isnan(m->n_max) || (double)n[i] > m->n_max)) {
            m->n_max = (double)n[i];
            m->sim_at_max = sim[i];
        }
    }
    if ((rc = rd(s, m, "/similarity/trim_settled", &nts, &ts, e)) > 1)
        goto done;
    rc = 0;
    for (size_t i = 0; ts && i < nts; i++)
        m->similarity_unsettled += ts[i] == 0;
done:
    free(n);
    free(sim);
    free(ts);
    return rc;
}

static int read_runs(ss_file *s, sm_session *m, bf_err *e)
{
    char **names = NULL, p[512];
    size_t n = 0;
    int rc = children(s, m, "/sim", &n, &names, e);
    m->runs = bf_calloc(n ? n : 1, sizeof *m->runs);
    for (size_t i = 0; rc == 0 && i < n; i++) {
        snprintf(p, sizeof p, "/sim/%s/yaw_rate_rms", names[i]);
        if (!ss_exists(s, p))
            continue;
        sm_run *r = &m->runs[m->n_runs];
        double ts;
        snprintf(p, sizeof p, "/sim/%s", names[i]);
        if ((rc = rd1(s, m, strcat(p, "/yaw_rate_rms"), &r->rms, e)))
            break;
        snprintf(p, sizeof p, "/sim/%s", names[i]);
        if ((rc = attr_num(s, m, p, "yaw_rate_rms_measured", &r->rms_measured, e)) ||
            (rc = attr_num(s, m, p, "trim_settled", &ts, e)))
            break;
        r->trim_settled = isnan(ts) ? -1 : ts != 0;
        r->name = bf_strdup(names[i]);
        m->n_runs++;
    }
    ss_free_strings(names, n);
    return rc;
}

/* Which PC of the session (1-based) the pattern p (45) is, or 0. */
static int pattern_pc(const sm_session *m, const double *p)
{
    if (!m->pc)
        return 0;
    double pn = 0;
    for (int k = 0; k < NDOF; k++)
        pn += p[k] * p[k];
    if (!(pn > 0))
        return 0;
    for (int i = 0; i < NDOF; i++) {
        double d = 0, cn = 0;
        for (int k = 0; k < NDOF; k++) {
            d += p[k] * m->pc[k * NDOF + i];
            cn += m->pc[k * NDOF + i] * m->pc[k * NDOF + i];
        }
        if (cn > 0 && d / sqrt(pn * cn) >= SM_PC_MATCH)
            return i + 1;
    }
    return 0;
}

static int read_plants(ss_file *s, sm_session *m, bf_err *e)
{
    char **names = NULL, g[512], p[600];
    size_t n = 0;
    int rc = children(s, m, "/freqresp", &n, &names, e);
    m->plants = bf_calloc(n ? n : 1, sizeof *m->plants);
    for (size_t i = 0; rc == 0 && i < n; i++) {
        snprintf(g, sizeof g, "/freqresp/%s", names[i]);
        snprintf(p, sizeof p, "%s/margins", g);
        if (!ss_exists(s, p))
            continue;
        sm_plant *pl = &m->plants[m->n_plants++];
        double ts;
        pl->name = bf_strdup(names[i]);
        static const struct { const char *ds; size_t off; } f[] = {
            {"margins/gain_margin_db", offsetof(sm_plant, gm_db)},
            {"margins/w_phase_crossover", offsetof(sm_plant, w_pc)},
            {"margins/phase_margin_deg", offsetof(sm_plant, pm_deg)},
            {"margins/w_gain_crossover", offsetof(sm_plant, w_gc)},
            {"margins/kp", offsetof(sm_plant, kp)},
            {"margins/delay", offsetof(sm_plant, delay)}};
        for (size_t k = 0; rc == 0 && k < BF_LEN(f); k++) {
            snprintf(p, sizeof p, "%s/%s", g, f[k].ds);
            rc = rd1(s, m, p, (double *)((char *)pl + f[k].off), e);
        }
        if (rc || (rc = attr_str(s, m, g, "momentum", &pl->momentum, e)) ||
            (rc = attr_str(s, m, g, "output", &pl->output, e)) ||
            (rc = attr_num(s, m, g, "trim_settled", &ts, e)))
            break;
        pl->trim_settled = isnan(ts) ? -1 : ts != 0;
        snprintf(p, sizeof p, "%s/pattern", g);
        size_t np;
        double *pat = NULL;
        if ((rc = rd(s, m, p, &np, &pat, e)) > 1)
            break;
        rc = 0;
        pl->pc = pat && np == NDOF ? pattern_pc(m, pat) : 0;
        free(pat);
        char a[600], b[600], c[600];
        snprintf(a, sizeof a, "%s/omega", g);
        snprintf(b, sizeof b, "%s/gain_db", g);
        snprintf(c, sizeof c, "%s/phase_deg", g);
        pl->has_curve = ss_exists(s, a) && ss_exists(s, b) && ss_exists(s, c);
    }
    ss_free_strings(names, n);
    return rc;
}

static int read_cases(ss_file *s, sm_session *m, bf_err *e)
{
    char **names = NULL, g[512], p[600];
    size_t n = 0;
    int rc = children(s, m, "/track", &n, &names, e);
    m->cases = bf_calloc(n ? n : 1, sizeof *m->cases);
    for (size_t i = 0; rc == 0 && i < n; i++) {
        snprintf(g, sizeof g, "/track/%s", names[i]);
        snprintf(p, sizeof p, "%s/metrics/rms_error", g);
        if (!ss_exists(s, p))
            continue;
        sm_case *c = &m->cases[m->n_cases++];
        c->name = bf_strdup(names[i]);
        if ((rc = rd1(s, m, p, &c->rms_error, e)))
            break;
        snprintf(p, sizeof p, "%s/metrics/delay", g);
        if ((rc = rd1(s, m, p, &c->delay, e)) ||
            (rc = attr_str(s, m, g, "metrics_note", &c->note, e)))
            break;
    }
    ss_free_strings(names, n);
    return rc;
}

static int read_fit(ss_file *s, sm_session *m, bf_err *e)
{
    size_t nn = 0, nv = 0;
    double *v = NULL;
    int rc;
    if (!ss_exists(s, "/fit/coefficients") ||
        !ss_exists(s, "/fit/coefficient_names"))
        return 0;
    if ((rc = strings(s, m, "/fit/coefficient_names", &nn, &m->fit_names, e)) > 1 ||
        (rc = rd(s, m, "/fit/coefficients", &nv, &v, e)) > 1) {
        free(v);
        return rc;
    }
    if (nv != nn) {
        free(v);
        return bf_fail(e, BF_EX_DATAERR, "%s: /fit/coefficients has %zu "
                       "values and /fit/coefficient_names %zu", ss_path(s),
                       nv, nn);
    }
    m->fit_values = v;
    m->n_fit = nn;
    size_t nu = 0;
    char **u = NULL;
    if ((rc = strings(s, m, "/fit/coefficient_units", &nu, &u, e)) > 1)
        return rc;
    if (u && nu == nn)
        m->fit_units = u;
    else
        ss_free_strings(u, nu);
    return 0;
}

static int read_xsens(ss_file *s, sm_session *m, bf_err *e)
{
    int rc;
    char *label = NULL;
    m->start_epoch_s = NAN;
    if (!ss_exists(s, "/xsens"))
        return 0;
    if ((rc = attr_str(s, m, "/xsens", "subject_label", &label, e)))
        return rc;
    if (*label)
        m->subject_label = label;
    else
        free(label);
    double t0;
    if ((rc = rd1(s, m, "/xsens/epoch_ms", &t0, e)))
        return rc;
    /* the frames' ms attribute is Unix epoch ms in MVN's exports; a
     * file counting from 0 (synthetic recordings) carries no date:
     * before 2000-01-01 is not taken as one */
    if (t0 >= 946684800000.0)
        m->start_epoch_s = floor(t0 / 1000.0);
    return 0;
}

int sm_read(ss_file *s, double sim_threshold, sm_session *out, bf_err *e)
{
    int rc;
    memset(out, 0, sizeof *out);
    out->path = bf_strdup(ss_path(s));
    out->pc1_explained = out->pc1_frequency = out->yaw_rate_frequency = NAN;
    out->sim_1 = out->n_needed = out->n_max = out->sim_at_max = NAN;
    out->sim_1_index = -1;
    out->start_epoch_s = NAN;
    if ((rc = ss_list_groups(s, &out->n_groups, &out->groups, e)))
        return rc;
    for (size_t i = 0; i < out->n_groups; i++)
        mix_name(out, "group", out->groups[i]);
    if ((rc = read_pca(s, out, e)) || (rc = read_similarity(s, out, sim_threshold, e)) ||
        (rc = read_runs(s, out, e)) || (rc = read_plants(s, out, e)) ||
        (rc = read_cases(s, out, e)) || (rc = read_fit(s, out, e)) ||
        (rc = read_xsens(s, out, e)))
        return rc;
    return 0;
}

void sm_free(sm_session *m)
{
    if (!m)
        return;
    free(m->path);
    ss_free_strings(m->groups, m->n_groups);
    free(m->pc);
    ss_free_strings(m->dof_names, m->n_dof);
    for (size_t i = 0; i < m->n_runs; i++)
        free(m->runs[i].name);
    free(m->runs);
    for (size_t i = 0; i < m->n_plants; i++) {
        free(m->plants[i].name);
        free(m->plants[i].momentum);
        free(m->plants[i].output);
    }
    free(m->plants);
    for (size_t i = 0; i < m->n_cases; i++) {
        free(m->cases[i].name);
        free(m->cases[i].note);
    }
    free(m->cases);
    ss_free_strings(m->fit_names, m->n_fit);
    if (m->fit_units)
        ss_free_strings(m->fit_units, m->n_fit);
    free(m->fit_values);
    free(m->subject_label);
    memset(m, 0, sizeof *m);
}

const sm_run *sm_validation(const sm_session *m)
{
    for (size_t i = 0; i < m->n_runs; i++)
        if (strcmp(m->runs[i].name, "recorded") == 0)
            return &m->runs[i];
    return m->n_runs ? &m->runs[0] : NULL;
}

const sm_case *sm_first_case(const sm_session *m)
{
    return m->n_cases ? &m->cases[0] : NULL;
}

double sm_pc_cosine(const double *pa, int a, const double *pb, int b)
{
    double d = 0, na = 0, nb = 0;
    for (int k = 0; k < NDOF; k++) {
        double x = pa[k * NDOF + a], y = pb[k * NDOF + b];
        d += x * y;
        na += x * x;
        nb += y * y;
    }
    return na > 0 && nb > 0 ? fabs(d) / sqrt(na * nb) : NAN;
}
