/*
 * cohort - compare sessions (the paper's Sec. 4: the Student against the
 * Instructor, Fig. 6).  Reads any number of session files (never writes
 * them) and writes DIR/cohort.h5 (group /cohort, schema/cohort.yaml) with
 * the same conventions as a session file (atomic commit, provenance, up
 * to date when nothing it read changed), plus DIR/cohort.csv (the key
 * numbers), DIR/cohort_plants.csv (every plant's margins) and
 * DIR/cohort_reference.csv (each PC against the reference's).
 *
 *   - key numbers per session: Sim_1 and the components needed for
 *     Sim_n >= threshold (Eq. 7), PC1's explained fraction and dominant
 *     frequency, the yaw rate's, the margins of the session's key plant
 *     (the first overlay plant it has), tracking RMS error and delay (the
 *     first track case), validation RMS (the `recorded` sim run, else the
 *     first validated), and the /fit coefficients when the session has them;
 *   - the Fig. 6 overlay: the plants the `overlay` selectors pick, copied
 *     into /cohort/overlay/pNNN (the layout of /freqresp/<plant>, so the
 *     figure is drawn as a session's Bode plot is);
 *   - the reference: every key number minus the reference's, and the
 *     |cosine| of each PC with the reference's best-matching PC;
 *   - dates and skydivers (the config's `sessions`, else the recording's
 *     subject label and UTC start) for the before/after figure.
 *
 * A session's name is its folder's when the file is called session.h5
 * (pipeline.sh's OUT/<name>/session.h5), else the file name without .h5.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "bf.h"
#include "cli.h"
#include "config.h"
#include "session.h"
#include "skel.h"
#include "summary.h"

enum { NDOF = SK_NDOF };

static const cli_spec spec = {
    .stage = "cohort",
    .usage = "cohort [options] SESSION.h5... -o DIR",
    .summary = "compare sessions: key numbers, plants of several sessions on "
               "one Bode plot (Fig. 6), a reference session, before/after",
    .n_positional = CLI_MANY_SESSIONS,
    .creates_session = 1,
};

/* The fixed key numbers (columns of /cohort/key_numbers before the fit
 * coefficients). */
enum {
    K_SIM1, K_NEEDED, K_EXPL, K_PC1F, K_YAWF, K_GM, K_WPC, K_PM, K_WGC,
    K_TRMS, K_TDELAY, K_VRMS, K_FIXED
};
static const char *const key_names[K_FIXED] = {
    "sim_1", "components_needed", "pc1_explained", "pc1_frequency",
    "yaw_rate_frequency", "gain_margin", "w_phase_crossover", "phase_margin",
    "w_gain_crossover", "track_rms_error", "track_delay", "validation_rms"};
static const char *const key_units[K_FIXED] = {
    "1", "1", "1", "Hz", "Hz", "dB", "rad/s", "deg", "rad/s", "rad/s", "s",
    "rad/s"};

typedef struct selector {
    const char *session; /* NULL = every session */
    const char *plant;   /* by name, or NULL */
    long pc;             /* by PC (1-based), or 0 */
    int momentum;        /* 0 any, 1 full, 2 rigid */
} selector;

typedef struct settings {
    const char *reference;
    long components;
    double threshold;
    selector *sel;
    size_t n_sel;
    /* sessions.<name>: skydiver, date */
    size_t n_meta;
    const char **meta_name, **meta_skydiver, **meta_date;
} settings;

/* One plant curve copied into the overlay. */
typedef struct curve {
    size_t session;
    char *plant, *label, *momentum, *output;
    double trim_settled;
    size_t W, A, M, G;
    double *omega, *amplitude, *gain, *phase; /* W, A, A x W, A x W */
    double *gm, *wpc, *pm, *wgc, *gcs;        /* M, M, M, M, G x 3 */
    double kp, delay;
} curve;

typedef struct session {
    const char *path;
    char *name;
    char *skydiver, *date; /* "" when unknown */
    double date_days;      /* days since 1970-01-01 UTC, NaN */
    sm_session m;
    int key_plant;         /* index into m.plants, -1 */
} session;

static const char *const momentum_names[] = {"any", "full", "rigid", NULL};

static int read_settings(cli_stage *st, settings *cf)
{
    cfg_sec *sec = cli_section(st);
    bf_err *e = &st->err;
    memset(cf, 0, sizeof *cf);
    if (cfg_string(sec, "reference", NULL, "the reference session's name "
                   "(the instructor, say); null = the first session",
                   &cf->reference, e) ||
        cfg_int(sec, "components", 6, 1, NDOF, "PCs of each session set "
                "against the reference's (|cosine| with its best match)",
                &cf->components, e) ||
        cfg_double(sec, "sim_threshold", 0.75, 0, 1, "components needed: "
                   "the fewest n with Sim_n >= this (Eq. 7)", &cf->threshold,
                   e))
        return e->code;
    int n = cfg_seq_size(sec, "overlay", e);
    if (n < 0)
        return e->code;
    cf->n_sel = n ? (size_t)n : 1;
    cf->sel = bf_calloc(cf->n_sel, sizeof *cf->sel);
    if (n == 0)
        cf->sel[0].pc = 1; /* each session's PC1 */
    for (int i = 0; i < n; i++) {
        cfg_sec *es;
        selector *s = &cf->sel[i];
        if (cfg_seq_entry(sec, "overlay", (size_t)i, &es, e) ||
            cfg_string(es, "session", NULL, "only this session (null = every "
                       "session)", &s->session, e) ||
            cfg_string(es, "plant", NULL, "the freqresp plant of this name",
                       &s->plant, e) ||
            cfg_int(es, "pc", 0, 0, NDOF, "or: the plant whose pattern is "
                    "the session's PC of this number (1 = PC1)", &s->pc, e) ||
            cfg_enum(es, "momentum", momentum_names, 0, "with pc: the "
                     "formulation flown (any, full, rigid)", &s->momentum, e))
            return e->code;
        if ((s->plant != NULL) == (s->pc > 0))
            return bf_fail(e, BF_EX_USAGE, "%s: cohort.overlay[%d]: give "
                           "either `plant: NAME` or `pc: N`, not %s",
                           cfg_where(es, NULL), i,
                           s->plant ? "both" : "neither");
        if (s->session && !bf_name_ok(s->session))
            return bf_fail(e, BF_EX_USAGE, "%s: cohort.overlay[%d].session: "
                           "'%s' is not a session name (%s)",
                           cfg_where(es, "session"), i, s->session,
                           BF_NAME_RULE);
    }
    cfg_sec *ms = cfg_sub(sec, "sessions", "per session name: skydiver "
                          "(who flew it) and date (YYYY-MM-DD), for the "
                          "before/after comparison; default: the "
                          "recording's subject label and start");
    int nm = cfg_map_size(ms, e);
    if (nm < 0)
        return e->code;
    cf->meta_name = bf_calloc((size_t)nm + 1, sizeof *cf->meta_name);
    cf->meta_skydiver = bf_calloc((size_t)nm + 1, sizeof *cf->meta_skydiver);
    cf->meta_date = bf_calloc((size_t)nm + 1, sizeof *cf->meta_date);
    for (int i = 0; i < nm; i++) {
        cfg_sec *es;
        if (cfg_map_name(ms, (size_t)i, "session", NULL, &cf->meta_name[i], e) ||
            cfg_map_entry(ms, (size_t)i, &es, e) ||
            cfg_string(es, "skydiver", NULL, "who flew the session",
                       &cf->meta_skydiver[i], e) ||
            cfg_string(es, "date", NULL, "when (YYYY-MM-DD, UTC)",
                       &cf->meta_date[i], e))
            return e->code;
        struct tm tm;
        const char *end;
        if (cf->meta_date[i] &&
            (!(end = strptime(cf->meta_date[i], "%Y-%m-%d", &tm)) || *end))
            return bf_fail(e, BF_EX_USAGE, "%s: cohort.sessions.%s.date: "
                           "expected YYYY-MM-DD, got '%s'",
                           cfg_where(es, "date"), cf->meta_name[i],
                           cf->meta_date[i]);
        cf->n_meta++;
    }
    return 0;
}

static void free_settings(settings *cf)
{
    free(cf->sel);
    free(cf->meta_name);
    free(cf->meta_skydiver);
    free(cf->meta_date);
}

/* The session name of a path (see the file comment), malloc'd; NULL when
 * it breaks the name rule. */
static char *name_of(const char *path)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    char *r;
    if (strcmp(b, "session.h5") == 0) {
        char *abs = realpath(path, NULL);
        if (!abs)
            return NULL;
        char *slash = strrchr(abs, '/');
        *slash = '\0';
        slash = strrchr(abs, '/');
        r = bf_strdup(slash ? slash + 1 : abs);
        free(abs);
    } else {
        size_t n = strlen(b);
        r = bf_strdup(b);
        if (n > 3 && strcmp(r + n - 3, ".h5") == 0)
            r[n - 3] = '\0';
    }
    if (!bf_name_ok(r)) {
        free(r);
        return NULL;
    }
    return r;
}

static double days_of(const char *date)
{
    struct tm tm;
    memset(&tm, 0, sizeof tm);
    const char *end = strptime(date, "%Y-%m-%d", &tm);
    if (!end || *end)
        return NAN;
    return (double)timegm(&tm) / 86400.0;
}

/* Read a numeric dataset of the session into *v (n values), mixing it
 * into the session's hash.  Absent: *v = NULL, n = 0, returns 0. */
static int rd_any(ss_file *f, sm_session *m, const char *path, size_t *n,
                  size_t dims[3], double **v, bf_err *e)
{
    int rank;
    *v = NULL;
    *n = 0;
    dims[0] = dims[1] = dims[2] = 0;
    if (!ss_exists(f, path))
        return 0;
    if (ss_read(f, path, &rank, dims, v, e))
        return e->code;
    *n = dims[0] * dims[1] * dims[2];
    m->hash = sm_mix(m->hash, path, strlen(path));
    m->hash = sm_mix(m->hash, *v, *n * sizeof **v);
    return 0;
}

/* Copy plant p of session si (file f) into a new curve. */
static int read_curve(ss_file *f, session *ss, size_t si, const sm_plant *p,
                      curve *c, bf_err *e)
{
    char g[600], q[700];
    size_t n, d[3];
    memset(c, 0, sizeof *c);
    c->session = si;
    c->plant = bf_strdup(p->name);
    size_t ll = strlen(ss->name) + strlen(p->name) + 2;
    c->label = bf_malloc(ll);
    snprintf(c->label, ll, "%s %s", ss->name, p->name);
    c->momentum = bf_strdup(p->momentum);
    c->output = bf_strdup(p->output);
    c->trim_settled = p->trim_settled < 0 ? NAN : p->trim_settled;
    c->kp = p->kp;
    c->delay = p->delay;
    snprintf(g, sizeof g, "/freqresp/%s", p->name);
#define RD(field, sub, cnt)                                                  \
    do {                                                                     \
        snprintf(q, sizeof q, "%s/%s", g, sub);                              \
        if (rd_any(f, &ss->m, q, &n, d, &c->field, e))                        \
            return e->code;                                                  \
        cnt;                                                                 \
    } while (0)
    RD(omega, "omega", c->W = n);
    RD(amplitude, "amplitude", c->A = n);
    RD(gain, "gain_db", (void)0);
    if (n != c->A * c->W || c->W == 0 || c->A == 0)
        return bf_fail(e, BF_EX_DATAERR, "%s: %s/gain_db: expected %zu x %zu "
                       "values (amplitude x omega), found %zu", ss->path, g,
                       c->A, c->W, n);
    RD(phase, "phase_deg", (void)0);
    if (n != c->A * c->W)
        return bf_fail(e, BF_EX_DATAERR, "%s: %s/phase_deg: expected %zu x "
                       "%zu values, found %zu", ss->path, g, c->A, c->W, n);
    RD(gm, "margins/gain_margin_db", c->M = n);
    RD(wpc, "margins/w_phase_crossover", (void)0);
    if (n != c->M)
        goto bad_margins;
    RD(pm, "margins/phase_margin_deg", (void)0);
    if (n != c->M)
        goto bad_margins;
    RD(wgc, "margins/w_gain_crossover", (void)0);
    if (n != c->M)
        goto bad_margins;
    RD(gcs, "margins/gain_crossovers", c->G = d[0]);
    if (c->gcs && d[1] != 3)
        return bf_fail(e, BF_EX_DATAERR, "%s: %s/margins/gain_crossovers: "
                       "expected 3 columns", ss->path, g);
#undef RD
    return 0;
bad_margins:
    return bf_fail(e, BF_EX_DATAERR, "%s: %s/margins: the margin datasets "
                   "differ in length", ss->path, g);
}

static void free_curve(curve *c)
{
    free(c->plant);
    free(c->label);
    free(c->momentum);
    free(c->output);
    free(c->omega);
    free(c->amplitude);
    free(c->gain);
    free(c->phase);
    free(c->gm);
    free(c->wpc);
    free(c->pm);
    free(c->wgc);
    free(c->gcs);
}

/* Does plant p of a session match selector s? */
static int matches(const selector *s, const char *sname,
                   const sm_plant *p)
{
    if (!p->has_curve || (s->session && strcmp(s->session, sname)))
        return 0;
    if (s->plant)
        return strcmp(s->plant, p->name) == 0;
    if (p->pc != s->pc)
        return 0;
    return s->momentum == 0 ||
           strcmp(p->momentum[0] ? p->momentum : "full",
                  momentum_names[s->momentum]) == 0;
}

/* Open session i, read its summary and the overlay plants it has. */
static int read_session(cli_stage *st, const settings *cf, session *ss,
                        size_t si, curve **cv, size_t *ncv)
{
    ss_file *f = NULL;
    int rc;
    if ((rc = ss_open_read(ss->path, &f, &st->err)))
        return rc;
    if ((rc = sm_read(f, cf->threshold, &ss->m, &st->err)))
        goto done;
    ss->key_plant = -1;
    for (size_t k = 0; k < cf->n_sel; k++) {
        const selector *s = &cf->sel[k];
        for (size_t j = 0; j < ss->m.n_plants; j++) {
            if (!matches(s, ss->name, &ss->m.plants[j]))
                continue;
            if (ss->key_plant < 0)
                ss->key_plant = (int)j;
            *cv = bf_realloc(*cv, (*ncv + 1) * sizeof **cv);
            if ((rc = read_curve(f, ss, si, &ss->m.plants[j], &(*cv)[*ncv],
                                 &st->err))) {
                free_curve(&(*cv)[*ncv]);
                goto done;
            }
            (*ncv)++;
            if (s->pc)
                break; /* the first plant of that PC */
        }
    }
done:
    ss_close(f);
    return rc;
}

/* A CSV field: quoted, " doubled. */
static void csv_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    fputc('"', f);
}

static void csv_num(FILE *f, double x)
{
    if (isfinite(x))
        fprintf(f, "%.9g", x);
}

/* Open DIR/NAME's temporary for writing. */
static FILE *csv_open(const char *dir, const char *name, char **tmp,
                      bf_err *e)
{
    size_t n = strlen(dir) + strlen(name) + 16;
    *tmp = bf_malloc(n);
    snprintf(*tmp, n, "%s/.%s.tmp", dir, name);
    FILE *f = fopen(*tmp, "w");
    if (!f)
        bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create: %m", *tmp);
    return f;
}

static int csv_close(FILE *f, const char *dir, const char *name, char *tmp,
                     bf_err *e)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *dst = bf_malloc(n);
    snprintf(dst, n, "%s/%s", dir, name);
    int bad = ferror(f) | (fclose(f) != 0);
    if (bad || rename(tmp, dst)) {
        bf_fail(e, BF_EX_IOERR, "%s: cannot write: %m", dst);
        unlink(tmp);
    }
    free(dst);
    free(tmp);
    return e->code;
}

typedef struct table {
    size_t S, K;
    const char **names, **units; /* K */
    double *key;                 /* S x K */
    double *diff;                /* S x K */
    double *cosine;              /* S x C */
    double *match;               /* S x C: 1-based PC of the reference, 0 */
    size_t C, ref;
} table;

static int write_csv(const char *dir, const session *ss, const table *t,
                     bf_err *e)
{
    char *tmp;
    FILE *f = csv_open(dir, "cohort.csv", &tmp, e);
    if (!f)
        return e->code;
    fputs("session,skydiver,date,key_plant", f);
    for (size_t k = 0; k < t->K; k++) {
        fputc(',', f);
        csv_str(f, t->names[k]);
    }
    fputc('\n', f);
    for (size_t s = 0; s < t->S; s++) {
        csv_str(f, ss[s].name);
        fputc(',', f);
        csv_str(f, ss[s].skydiver);
        fputc(',', f);
        csv_str(f, ss[s].date);
        fputc(',', f);
        csv_str(f, ss[s].key_plant >= 0 ? ss[s].m.plants[ss[s].key_plant].name : "");
        for (size_t k = 0; k < t->K; k++) {
            fputc(',', f);
            csv_num(f, t->key[s * t->K + k]);
        }
        fputc('\n', f);
    }
    if (csv_close(f, dir, "cohort.csv", tmp, e))
        return e->code;

    if (!(f = csv_open(dir, "cohort_plants.csv", &tmp, e)))
        return e->code;
    fputs("session,plant,pc,momentum,gain_margin_db,w_phase_crossover,"
          "phase_margin_deg,w_gain_crossover,trim_settled\n", f);
    for (size_t s = 0; s < t->S; s++)
        for (size_t j = 0; j < ss[s].m.n_plants; j++) {
            const sm_plant *p = &ss[s].m.plants[j];
            csv_str(f, ss[s].name);
            fputc(',', f);
            csv_str(f, p->name);
            fprintf(f, ",%d,", p->pc);
            csv_str(f, p->momentum);
            fputc(',', f);
            csv_num(f, p->gm_db);
            fputc(',', f);
            csv_num(f, p->w_pc);
            fputc(',', f);
            csv_num(f, p->pm_deg);
            fputc(',', f);
            csv_num(f, p->w_gc);
            fprintf(f, ",%d\n", p->trim_settled);
        }
    if (csv_close(f, dir, "cohort_plants.csv", tmp, e))
        return e->code;

    if (!(f = csv_open(dir, "cohort_reference.csv", &tmp, e)))
        return e->code;
    fputs("session,reference", f);
    for (size_t c = 0; c < t->C; c++)
        fprintf(f, ",pc%zu_cosine,pc%zu_match", c + 1, c + 1);
    for (size_t k = 0; k < t->K; k++) {
        fputs(",", f);
        fputs("diff.", f);
        fputs(t->names[k], f); /* fixed names or fit coefficient names */
    }
    fputc('\n', f);
    for (size_t s = 0; s < t->S; s++) {
        csv_str(f, ss[s].name);
        fputc(',', f);
        csv_str(f, ss[t->ref].name);
        for (size_t c = 0; c < t->C; c++) {
            fputc(',', f);
            csv_num(f, t->cosine[s * t->C + c]);
            fprintf(f, ",%.0f", t->match[s * t->C + c]);
        }
        for (size_t k = 0; k < t->K; k++) {
            fputc(',', f);
            csv_num(f, t->diff[s * t->K + k]);
        }
        fputc('\n', f);
    }
    return csv_close(f, dir, "cohort_reference.csv", tmp, e);
}

/* Everything /cohort holds (schema/cohort.yaml). */
static int write_group(ss_file *o, const session *ss, const table *t,
                       const curve *cv, size_t ncv, bf_err *e)
{
    size_t S = t->S;
    const char **sv = bf_calloc(S + 1, sizeof *sv);
    double *dv = bf_calloc(S + 1, sizeof *dv);
    int rc = 0;
#define STRS(ds, expr)                                                       \
    do {                                                                     \
        for (size_t s = 0; s < S; s++)                                       \
            sv[s] = (expr);                                                  \
        if ((rc = ss_write_strings(o, "/cohort/" ds, S, sv, e)))             \
            goto done;                                                       \
    } while (0)
    STRS("sessions", ss[s].name);
    STRS("files", ss[s].path);
    STRS("skydiver", ss[s].skydiver);
    STRS("date", ss[s].date);
    STRS("key_plant", ss[s].key_plant >= 0 ? ss[s].m.plants[ss[s].key_plant].name : "");
#undef STRS
    for (size_t s = 0; s < S; s++)
        dv[s] = ss[s].date_days;
    if ((rc = ss_write_vector(o, "/cohort/date_days", S, dv, "d", e)) ||
        (rc = ss_write_strings(o, "/cohort/key_names", t->K, t->names, e)) ||
        (rc = ss_write_strings(o, "/cohort/key_units", t->K, t->units, e)) ||
        (rc = ss_write_matrix(o, "/cohort/key_numbers", S, t->K, t->key,
                              "mixed", e)) ||
        (rc = ss_write_matrix(o, "/cohort/difference", S, t->K, t->diff,
                              "mixed", e)) ||
        (rc = ss_write_matrix(o, "/cohort/pc_cosine", S, t->C, t->cosine,
                              "1", e)))
        goto done;
    if ((rc = ss_write_matrix(o, "/cohort/pc_match", S, t->C, t->match,
                              "1", e)))
        goto done;
    if ((rc = ss_write_attr_string(o, "/cohort", "reference", ss[t->ref].name,
                                   e)) ||
        (rc = ss_write_attr_double(o, "/cohort", "reference_index",
                                   (double)t->ref, e)) ||
        (rc = ss_write_attr_double(o, "/cohort", "components", (double)t->C,
                                   e)))
        goto done;
    /* every plant of every session */
    size_t P = 0;
    for (size_t s = 0; s < S; s++)
        P += ss[s].m.n_plants;
    if (P) {
        long long *si = bf_calloc(P, sizeof *si), *pc = bf_calloc(P, sizeof *pc),
                  *ts = bf_calloc(P, sizeof *ts);
        const char **pn = bf_calloc(P, sizeof *pn), **mo = bf_calloc(P, sizeof *mo);
        double *v[4];
        for (int k = 0; k < 4; k++)
            v[k] = bf_calloc(P, sizeof **v);
        size_t i = 0;
        for (size_t s = 0; s < S; s++)
            for (size_t j = 0; j < ss[s].m.n_plants; j++, i++) {
                const sm_plant *p = &ss[s].m.plants[j];
                si[i] = (long long)s;
                pc[i] = p->pc;
                ts[i] = p->trim_settled;
                pn[i] = p->name;
                mo[i] = p->momentum;
                v[0][i] = p->gm_db;
                v[1][i] = p->w_pc;
                v[2][i] = p->pm_deg;
                v[3][i] = p->w_gc;
            }
        if (!(rc = ss_write_ints(o, "/cohort/plants/session", P, si, e)) &&
            !(rc = ss_write_strings(o, "/cohort/plants/plant", P, pn, e)) &&
            !(rc = ss_write_ints(o, "/cohort/plants/pc", P, pc, e)) &&
            !(rc = ss_write_strings(o, "/cohort/plants/momentum", P, mo, e)) &&
            !(rc = ss_write_ints(o, "/cohort/plants/trim_settled", P, ts, e)) &&
            !(rc = ss_write_vector(o, "/cohort/plants/gain_margin_db", P, v[0], "dB", e)) &&
            !(rc = ss_write_vector(o, "/cohort/plants/w_phase_crossover", P, v[1], "rad/s", e)) &&
            !(rc = ss_write_vector(o, "/cohort/plants/phase_margin_deg", P, v[2], "deg", e)))
            rc = ss_write_vector(o, "/cohort/plants/w_gain_crossover", P, v[3], "rad/s", e);
        free(si);
        free(pc);
        free(ts);
        free(pn);
        free(mo);
        for (int k = 0; k < 4; k++)
            free(v[k]);
        if (rc)
            goto done;
    }
    /* the Fig. 6 overlay, one group per curve in /freqresp/<plant> form */
    for (size_t k = 0; k < ncv; k++) {
        const curve *c = &cv[k];
        char g[64], q[128];
        snprintf(g, sizeof g, "/cohort/overlay/p%03zu", k + 1);
#define W(ds, call)                                                          \
    do {                                                                     \
        snprintf(q, sizeof q, "%s/%s", g, ds);                               \
        if ((rc = (call)))                                                   \
            goto done;                                                       \
    } while (0)
        W("omega", ss_write_vector(o, q, c->W, c->omega, "rad/s", e));
        W("amplitude", ss_write_vector(o, q, c->A, c->amplitude, "rad", e));
        W("gain_db", ss_write_matrix(o, q, c->A, c->W, c->gain, "dB", e));
        W("phase_deg", ss_write_matrix(o, q, c->A, c->W, c->phase, "deg", e));
        if (c->M) {
            W("margins/gain_margin_db", ss_write_vector(o, q, c->M, c->gm, "dB", e));
            W("margins/w_phase_crossover", ss_write_vector(o, q, c->M, c->wpc, "rad/s", e));
            W("margins/phase_margin_deg", ss_write_vector(o, q, c->M, c->pm, "deg", e));
            W("margins/w_gain_crossover", ss_write_vector(o, q, c->M, c->wgc, "rad/s", e));
        }
        if (c->G)
            W("margins/gain_crossovers", ss_write_matrix(o, q, c->G, 3, c->gcs, "1", e));
        W("margins/kp", ss_write_vector(o, q, 1, &c->kp, "1", e));
        W("margins/delay", ss_write_vector(o, q, 1, &c->delay, "s", e));
#undef W
        if ((rc = ss_write_attr_string(o, g, "session", ss[c->session].name, e)) ||
            (rc = ss_write_attr_string(o, g, "plant", c->plant, e)) ||
            (rc = ss_write_attr_string(o, g, "label", c->label, e)) ||
            (rc = ss_write_attr_string(o, g, "output", c->output, e)) ||
            (c->momentum[0] &&
             (rc = ss_write_attr_string(o, g, "momentum", c->momentum, e))) ||
            (isfinite(c->trim_settled) &&
             (rc = ss_write_attr_double(o, g, "trim_settled", c->trim_settled, e))))
            goto done;
    }
done:
    free(sv);
    free(dv);
    return rc;
}

/* The key numbers of session s (K columns; fit columns by name). */
static void key_row(const session *s, const table *t, double *row)
{
    const sm_session *m = &s->m;
    for (size_t k = 0; k < t->K; k++)
        row[k] = NAN;
    row[K_SIM1] = m->sim_1;
    row[K_NEEDED] = m->n_needed;
    row[K_EXPL] = m->pc1_explained;
    row[K_PC1F] = m->pc1_frequency;
    row[K_YAWF] = m->yaw_rate_frequency;
    if (s->key_plant >= 0) {
        const sm_plant *p = &m->plants[s->key_plant];
        row[K_GM] = p->gm_db;
        row[K_WPC] = p->w_pc;
        row[K_PM] = p->pm_deg;
        row[K_WGC] = p->w_gc;
    }
    const sm_case *c = sm_first_case(m);
    if (c) {
        row[K_TRMS] = c->rms_error;
        row[K_TDELAY] = c->delay;
    }
    const sm_run *r = sm_validation(m);
    if (r)
        row[K_VRMS] = r->rms;
    for (size_t i = 0; i < m->n_fit; i++)
        for (size_t k = K_FIXED; k < t->K; k++)
            if (strcmp(t->names[k] + 4, m->fit_names[i]) == 0)
                row[k] = m->fit_values[i];
}

static int same_dofs(const sm_session *a, const sm_session *b)
{
    if (!a->pc || !b->pc || a->n_dof != NDOF || b->n_dof != NDOF)
        return 0;
    for (size_t k = 0; k < NDOF; k++)
        if (strcmp(a->dof_names[k], b->dof_names[k]))
            return 0;
    return 1;
}

int main(int argc, char **argv)
{
    cli_stage st;
    settings cf;
    session *ss = NULL;
    curve *cv = NULL;
    size_t ncv = 0, S = 0;
    char *out_path = NULL, **in_names = NULL;
    uint64_t *in_hash = NULL;
    table t;
    memset(&t, 0, sizeof t);
    memset(&cf, 0, sizeof cf);
    if (cli_start(&st, argc, argv, &spec) || read_settings(&st, &cf) ||
        cli_settings_done(&st))
        goto end;
    S = st.n_sessions;
    ss = bf_calloc(S, sizeof *ss);
    for (size_t i = 0; i < S; i++) {
        ss[i].path = st.sessions[i];
        ss[i].key_plant = -1;
        if (strpbrk(ss[i].path, "\n\r")) {
            bf_fail(&st.err, BF_EX_USAGE, "session %zu: a path with a line "
                    "break cannot be recorded in the inputs (one per line); "
                    "rename its folder", i + 1);
            goto end;
        }
        if (!(ss[i].name = name_of(ss[i].path))) {
            bf_fail(&st.err, access(ss[i].path, F_OK) ? BF_EX_NOINPUT : BF_EX_USAGE,
                    "%s: %s", ss[i].path,
                    access(ss[i].path, F_OK)
                        ? "no such session file"
                        : "the file (or, for session.h5, its folder) does not "
                          "make a session name: " BF_NAME_RULE);
            goto end;
        }
        for (size_t j = 0; j < i; j++)
            if (strcmp(ss[i].name, ss[j].name) == 0) {
                bf_fail(&st.err, BF_EX_USAGE, "%s and %s: both are session "
                        "'%s'; each session of a cohort needs its own name",
                        ss[j].path, ss[i].path, ss[i].name);
                goto end;
            }
    }
    /* the reference */
    t.ref = 0;
    if (cf.reference) {
        size_t i = 0;
        while (i < S && strcmp(ss[i].name, cf.reference))
            i++;
        if (i == S) {
            bf_fail(&st.err, BF_EX_USAGE, "%s: cohort.reference: no session "
                    "'%s' among the %zu given (the first is '%s')",
                    cfg_where(cli_section(&st), "reference"), cf.reference, S,
                    ss[0].name);
            goto end;
        }
        t.ref = i;
    }
    /* read every session */
    in_names = bf_calloc(S, sizeof *in_names);
    in_hash = bf_calloc(S, sizeof *in_hash);
    for (size_t i = 0; i < S; i++) {
        if (read_session(&st, &cf, &ss[i], i, &cv, &ncv))
            goto end;
        if (ss[i].m.n_unsafe)
            cli_info(&st, "%s: %zu runs, plants or cases left out: their "
                     "names break the name rule (%s)", ss[i].path,
                     ss[i].m.n_unsafe, BF_NAME_RULE);
        const char *sky = NULL, *date = NULL;
        for (size_t k = 0; k < cf.n_meta; k++)
            if (strcmp(cf.meta_name[k], ss[i].name) == 0) {
                sky = cf.meta_skydiver[k];
                date = cf.meta_date[k];
            }
        ss[i].skydiver = bf_strdup(sky ? sky : ss[i].m.subject_label ? ss[i].m.subject_label : ss[i].name);
        ss[i].date_days = NAN;
        if (date) {
            ss[i].date = bf_strdup(date);
            ss[i].date_days = days_of(date);
        } else if (isfinite(ss[i].m.start_epoch_s)) {
            char buf[32];
            time_t tt = (time_t)ss[i].m.start_epoch_s;
            struct tm tm;
            strftime(buf, sizeof buf, "%Y-%m-%d", gmtime_r(&tt, &tm));
            ss[i].date = bf_strdup(buf);
            ss[i].date_days = ss[i].m.start_epoch_s / 86400.0;
        } else {
            ss[i].date = bf_strdup("");
        }
        size_t n = strlen(ss[i].path) + 6;
        in_names[i] = bf_malloc(n);
        snprintf(in_names[i], n, "file:%s", ss[i].path);
        in_hash[i] = ss[i].m.hash;
    }
    /* the key-number columns: fixed, then the fit coefficients (union) */
    t.S = S;
    t.C = (size_t)cf.components;
    size_t cap = K_FIXED;
    for (size_t i = 0; i < S; i++)
        cap += ss[i].m.n_fit;
    t.names = bf_calloc(cap, sizeof *t.names);
    t.units = bf_calloc(cap, sizeof *t.units);
    char **owned = bf_calloc(cap, sizeof *owned);
    for (size_t k = 0; k < K_FIXED; k++) {
        t.names[k] = key_names[k];
        t.units[k] = key_units[k];
    }
    t.K = K_FIXED;
    for (size_t i = 0; i < S; i++)
        for (size_t j = 0; j < ss[i].m.n_fit; j++) {
            size_t k = K_FIXED;
            while (k < t.K && strcmp(t.names[k] + 4, ss[i].m.fit_names[j]))
                k++;
            if (k < t.K)
                continue;
            size_t n = strlen(ss[i].m.fit_names[j]) + 5;
            owned[k] = bf_malloc(n);
            snprintf(owned[k], n, "fit.%s", ss[i].m.fit_names[j]);
            t.names[k] = owned[k];
            t.units[k] = ss[i].m.fit_units ? ss[i].m.fit_units[j] : "";
            t.K++;
        }
    t.key = bf_calloc(S * t.K, sizeof *t.key);
    t.diff = bf_calloc(S * t.K, sizeof *t.diff);
    t.cosine = bf_calloc(S * t.C, sizeof *t.cosine);
    t.match = bf_calloc(S * t.C, sizeof *t.match);
    for (size_t i = 0; i < S; i++)
        key_row(&ss[i], &t, &t.key[i * t.K]);
    for (size_t i = 0; i < S; i++) {
        for (size_t k = 0; k < t.K; k++)
            t.diff[i * t.K + k] = t.key[i * t.K + k] - t.key[t.ref * t.K + k];
        /* each PC against the reference's best match (|cos|) */
        int ok = same_dofs(&ss[i].m, &ss[t.ref].m);
        for (size_t c = 0; c < t.C; c++) {
            double best = NAN;
            double arg = 0;
            for (size_t r = 0; ok && r < t.C; r++) {
                double x = sm_pc_cosine(ss[i].m.pc, (int)c, ss[t.ref].m.pc, (int)r);
                if (isfinite(x) && (isnan(best) || x > best)) {
                    best = x;
                    arg = (double)r + 1;
                }
            }
            t.cosine[i * t.C + c] = best;
            t.match[i * t.C + c] = arg;
        }
    }
    /* the output folder, then the transaction on DIR/cohort.h5 */
    if (mkdir(st.output_dir, 0777) && access(st.output_dir, W_OK)) {
        bf_fail(&st.err, BF_EX_CANTCREAT, "%s: cannot create the output "
                "folder (-o): %m", st.output_dir);
        goto cleanup;
    }
    size_t n = strlen(st.output_dir) + 16;
    out_path = bf_malloc(n);
    snprintf(out_path, n, "%s/cohort.h5", st.output_dir);
    st.session_path = out_path;
    {
        int rc = cli_open_hashed(&st, (const char *const *)in_names, in_hash, S);
        /* up to date: the CSV files are rewritten only when missing */
        char *csv = bf_malloc(strlen(st.output_dir) + 32);
        sprintf(csv, "%s/cohort_reference.csv", st.output_dir);
        int have_csv = access(csv, F_OK) == 0;
        free(csv);
        if (rc && !(st.up_to_date && !have_csv))
            goto cleanup;
        if (st.up_to_date) {
            write_csv(st.output_dir, ss, &t, &st.err);
            goto cleanup;
        }
    }
    if (write_group(st.session, ss, &t, cv, ncv, &st.err) ||
        write_csv(st.output_dir, ss, &t, &st.err) || cli_commit(&st))
        goto cleanup;
    cli_info(&st, "%zu sessions, reference %s, %zu overlay plants, %zu key "
             "numbers each", S, ss[t.ref].name, ncv, t.K);
cleanup:
    for (size_t k = K_FIXED; k < t.K; k++)
        free(owned[k]);
    free(owned);
end:
    for (size_t i = 0; ss && i < S; i++) {
        free(ss[i].name);
        free(ss[i].skydiver);
        free(ss[i].date);
        sm_free(&ss[i].m);
        if (in_names)
            free(in_names[i]);
    }
    for (size_t k = 0; k < ncv; k++)
        free_curve(&cv[k]);
    free(cv);
    free(ss);
    free(in_names);
    free(in_hash);
    free(out_path);
    free(t.names);
    free(t.units);
    free(t.key);
    free(t.diff);
    free(t.cosine);
    free(t.match);
    free_settings(&cf);
    return cli_end(&st);
}
