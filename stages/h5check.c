/* h5check - check a session file against the schema (schema/session.yaml
 * and one schema/<stage>.yaml per group; the format is described in
 * schema/session.yaml).
 *
 *   h5check [-q] [-g /GROUP]... SESSION.h5 [SCHEMA_DIR]
 *   h5check --template OUT.h5 [SCHEMA_DIR]
 *
 * Reports every problem as "SESSION: /object: what" and exits 0 when the
 * file conforms, 65 when it does not, 66 when it is missing, 64 on bad
 * usage or a bad schema file (named with file:line:column). */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <regex.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5.h>
#include <hdf5_hl.h>

#include "bf.h"
#include "config.h"
#include "session.h"

#define HC_MAXDIM 8
#define HC_MAXUNITS 4

typedef struct hc_attr {
    char *name, *dtype, *pattern;
    int optional, has_value, is_array;
    long long value;
} hc_attr;

typedef struct hc_dset {
    char *path, *dtype;
    char *units[HC_MAXUNITS]; /* accepted values of `units` (nunits) */
    int nunits;
    int rank, nscales, optional, matches;
    char *shape[HC_MAXDIM], *scales[HC_MAXDIM];
    hc_attr *attrs;
    size_t nattrs;
} hc_dset;

/* A subgroup entry of `groups:` (its attributes). */
typedef struct hc_sub {
    char *path;
    int optional, matches;
    hc_attr *attrs;
    size_t nattrs;
} hc_sub;

typedef struct hc_stage {
    char *file, *stage, *group;
    hc_attr *attrs;
    size_t nattrs;
    hc_dset *dsets;
    size_t ndsets;
    hc_sub *subs;
    size_t nsubs;
    char **reads; /* the '/' entries of reads: (dataset path patterns) */
    size_t nreads;
} hc_stage;

typedef struct hc_schema {
    char *file; /* session.yaml */
    hc_attr *root, *prov;
    size_t nroot, nprov;
    hc_stage *stages;
    size_t nstages;
} hc_schema;

/* A symbolic dimension's value within one scope (group + placeholders). */
typedef struct hc_bind { char *key, *from; long long value; } hc_bind;

typedef struct hc_ctx {
    const char *session;
    int quiet, problems, ndatasets;
    hc_bind *binds;
    size_t nbinds;
} hc_ctx;

static void problem(hc_ctx *c, const char *obj, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void problem(hc_ctx *c, const char *obj, const char *fmt, ...)
{
    va_list ap;
    printf("%s: %s: ", c->session, obj);
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    putchar('\n');
    c->problems++;
}

/* ---- schema files (read with config.h) -------------------------------- */

/* Schema files are YAML read through config.h: every message names the
 * schema's FILE:LINE:COL (cfg_where).  The schema's own key checks (the
 * allowed and required keys of each entry) are made here, since its
 * messages list the allowed keys. */

static int yfail(bf_err *e, const char *where, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Fail with "FILE:LINE:COL: what" (where: cfg_where / cfg_where_item). */
static int yfail(bf_err *e, const char *where, const char *fmt, ...)
{
    char what[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return bf_fail(e, BF_EX_USAGE, "%s: %s", where, what);
}

static int has(cfg_sec *m, const char *key)
{
    return cfg_kind(m, key) != CFG_ABSENT;
}

/* The text of the scalar under key, or NULL (absent, or not a scalar). */
static const char *yscalar(cfg_sec *m, const char *key)
{
    const char *v = NULL;
    bf_err tmp;
    bf_err_clear(&tmp);
    if (cfg_kind(m, key) != CFG_SCALAR ||
        cfg_string(m, key, NULL, NULL, &v, &tmp))
        return NULL;
    return v;
}

/* Every key of m must be in `allowed` (NULL-terminated), and every key of
 * `need` (NULL-terminated, may be NULL) must be present (config.h refuses
 * a key given twice when it loads the file). */
static int ykeys(cfg_sec *m, const char *what, const char *const *allowed,
                 const char *const *need, bf_err *e)
{
    bf_err tmp;
    bf_err_clear(&tmp);
    int n = cfg_map_size(m, &tmp);
    if (n < 0)
        return yfail(e, cfg_where(m, NULL), "%s must be a mapping (key: "
                     "value lines)", what);
    for (int i = 0; i < n; i++) {
        const char *k = cfg_map_key(m, (size_t)i);
        int ok = 0;
        for (int j = 0; allowed[j]; j++)
            ok |= !strcmp(k, allowed[j]);
        if (!ok) {
            char list[256];
            size_t o = 0;
            list[0] = '\0';
            for (int j = 0; allowed[j] && o < sizeof list; j++)
                o += (size_t)snprintf(list + o, sizeof list - o, " %s",
                                      allowed[j]);
            return yfail(e, cfg_where(m, k), "%s: unknown key '%s' "
                         "(allowed:%s)", what, k, list);
        }
    }
    for (int i = 0; need && need[i]; i++)
        if (!has(m, need[i]))
            return yfail(e, cfg_where(m, NULL), "%s: key '%s' is required",
                         what, need[i]);
    return 0;
}

/* The non-empty string under key, malloc'd; NULL when absent and not
 * needed (else an error). */
static char *ystr(cfg_sec *m, const char *key, int need, bf_err *e)
{
    const char *v = yscalar(m, key);
    if (!has(m, key) && !need)
        return NULL;
    if (!v || !*v) {
        yfail(e, cfg_where(m, key), "'%s' must be a non-empty string", key);
        return NULL;
    }
    return bf_strdup(v);
}

static int ybool(cfg_sec *m, const char *key, int *out, bf_err *e)
{
    return cfg_bool(m, key, 0, NULL, out, e);
}

/* `meaning` (required everywhere: the schema is the user's documentation)
 * must be a non-empty string. */
static int ymeaning(cfg_sec *m, bf_err *e)
{
    const char *v = yscalar(m, "meaning");
    if (!v || !*v)
        return yfail(e, cfg_where(m, "meaning"), "'meaning' must be a "
                     "non-empty string");
    return 0;
}

/* Length of the list under key (0 when absent); a value that is not a
 * list is an error saying `how` it is written. */
static int ylist(cfg_sec *m, const char *key, const char *how, bf_err *e)
{
    enum cfg_kind k = cfg_kind(m, key);
    if (k == CFG_ABSENT)
        return 0;
    if (k != CFG_SEQ) {
        yfail(e, cfg_where(m, key), "'%s' must be a list (%s)", key, how);
        return -1;
    }
    return cfg_seq_size(m, key, e);
}

/* "packed" (datasets only): fixed-point numbers, int32 with attributes
 * decimals (int32) and scale_factor (float64 = 10^-decimals), value =
 * stored / 10^decimals; or float64 when the source had numbers that are
 * not such decimals (see ss_stream_begin). */
static const char *const DTYPES[] = {"float64", "float32", "int64", "int32",
                                     "string", "packed", NULL};

static int check_dtype(const char *where, const char *dt, bf_err *e)
{
    for (int i = 0; DTYPES[i]; i++)
        if (dt && !strcmp(dt, DTYPES[i]))
            return 0;
    return yfail(e, where, "dtype '%s' is not one of float64 float32 int64 "
                 "int32 string packed", dt ? dt : "?");
}

/* Attributes h5check itself accounts for on datasets: `units` (checked
 * against the dataset's units:) and HDF5's dimension-scale bookkeeping. */
static const char *const DS_IMPLICIT[] = {"units", "CLASS", "NAME",
                                          "REFERENCE_LIST", "DIMENSION_LIST",
                                          NULL};
/* The same for a packed dataset (its decimals and scale_factor). */
static const char *const DS_IMPLICIT_PACKED[] = {
    "units", "CLASS", "NAME", "REFERENCE_LIST", "DIMENSION_LIST", "decimals",
    "scale_factor", NULL};

/* The list of attribute declarations under key of m.  on_dataset: names
 * of DS_IMPLICIT are refused (they are not declared by hand). */
static int load_attrs(cfg_sec *parent, const char *key, int on_dataset,
                      hc_attr **out, size_t *n, bf_err *e)
{
    static const char *const keys[] = {"name", "dtype", "units", "pattern",
                                       "value", "optional", "shape",
                                       "meaning", NULL};
    static const char *const need[] = {"name", "dtype", "meaning", NULL};
    *out = NULL;
    *n = 0;
    int k = ylist(parent, key, "- name: ...", e);
    if (k < 0)
        return e->code;
    *out = bf_calloc(k ? (size_t)k : 1, sizeof **out);
    for (size_t i = 0; i < (size_t)k; i++) {
        cfg_sec *m;
        hc_attr *a = &(*out)[i];
        if (cfg_seq_entry(parent, key, i, &m, e))
            return e->code;
        *n = i + 1;
        if (ykeys(m, "attribute", keys, need, e) || ymeaning(m, e))
            return e->code;
        a->name = ystr(m, "name", 1, e);
        a->dtype = ystr(m, "dtype", 1, e);
        a->pattern = ystr(m, "pattern", 0, e);
        if (e->code)
            return e->code;
        for (size_t j = 0; j < i; j++)
            if (!strcmp((*out)[j].name, a->name))
                return yfail(e, cfg_where(m, NULL), "attribute '%s' "
                             "declared twice", a->name);
        for (int j = 0; on_dataset && DS_IMPLICIT[j]; j++)
            if (!strcmp(a->name, DS_IMPLICIT[j]))
                return yfail(e, cfg_where(m, NULL), "attribute '%s' is "
                             "implied (units: and scales: declare it)",
                             a->name);
        bf_err tmp;
        bf_err_clear(&tmp);
        if (has(m, "shape") && (cfg_kind(m, "shape") != CFG_SEQ ||
                                cfg_seq_size(m, "shape", &tmp) != 1))
            return yfail(e, cfg_where(m, "shape"), "attribute %s: shape "
                         "must be [symbol] (a 1-D array)", a->name);
        a->is_array = has(m, "shape");
        if (has(m, "value")) {
            const char *v = yscalar(m, "value");
            char *end = NULL;
            a->value = v ? strtoll(v, &end, 10) : 0;
            if (!v || !*v || *end)
                return yfail(e, cfg_where(m, "value"), "attribute %s: value "
                             "must be an integer", a->name);
            a->has_value = 1;
        }
        if (a->pattern) {
            regex_t re;
            if (regcomp(&re, a->pattern, REG_EXTENDED | REG_NOSUB))
                return yfail(e, cfg_where(m, "pattern"), "pattern '%s' is "
                             "not an extended regular expression",
                             a->pattern);
            regfree(&re);
        }
        if (ybool(m, "optional", &a->optional, e) ||
            check_dtype(cfg_where(m, "dtype"), a->dtype, e))
            return e->code;
    }
    return 0;
}

/* Does path lie strictly inside group g ("/g/...")? */
static int inside(const char *path, const char *g)
{
    size_t k = strlen(g);
    return !strncmp(path, g, k) && path[k] == '/' && path[k + 1];
}

/* A shape entry: a non-negative integer or a symbol (an identifier). */
static int shape_entry_ok(const char *v)
{
    if (!v || !*v)
        return 0;
    if (isdigit((unsigned char)v[0])) {
        for (const char *p = v; *p; p++)
            if (!isdigit((unsigned char)*p))
                return 0;
        return 1;
    }
    if (!isalpha((unsigned char)v[0]) && v[0] != '_')
        return 0;
    for (const char *p = v; *p; p++)
        if (!isalnum((unsigned char)*p) && *p != '_')
            return 0;
    return 1;
}

/* units: a string, or a list of the values accepted ([rad/s, m/s] for a
 * dataset whose units follow a configured output). */
static int load_units(cfg_sec *m, hc_dset *d, bf_err *e)
{
    enum cfg_kind kind = cfg_kind(m, "units");
    if (kind == CFG_ABSENT)
        return 0;
    bf_err tmp;
    bf_err_clear(&tmp);
    int k = kind == CFG_SEQ ? cfg_seq_size(m, "units", &tmp) : 1;
    if (k <= 0 || k > HC_MAXUNITS)
        return yfail(e, cfg_where(m, "units"), "units: a string or a list "
                     "of 1 to %d strings", HC_MAXUNITS);
    for (size_t i = 0; i < (size_t)k; i++) {
        const char *v = NULL;
        if (kind != CFG_SEQ)
            v = yscalar(m, "units");
        else if (cfg_item_kind(m, "units", i) == CFG_SCALAR)
            cfg_seq_scalar(m, "units", i, &v, &tmp);
        if (!v || !*v)
            return yfail(e, cfg_where_item(m, "units", i), "units must be "
                         "non-empty strings");
        d->units[d->nunits++] = bf_strdup(v);
    }
    return 0;
}

static int load_dsets(cfg_sec *root, hc_stage *st, bf_err *e)
{
    static const char *const keys[] = {"path", "shape", "dtype", "units",
                                       "scales", "attributes", "optional",
                                       "meaning", NULL};
    static const char *const need[] = {"path", "shape", "dtype", "meaning",
                                       NULL};
    int k = ylist(root, "datasets", "- path: ...", e);
    if (k < 0)
        return e->code;
    st->dsets = bf_calloc(k ? (size_t)k : 1, sizeof *st->dsets);
    for (size_t i = 0; i < (size_t)k; i++) {
        cfg_sec *m;
        hc_dset *d = &st->dsets[i];
        if (cfg_seq_entry(root, "datasets", i, &m, e))
            return e->code;
        st->ndsets = i + 1;
        if (ykeys(m, "dataset", keys, need, e) || ymeaning(m, e))
            return e->code;
        d->path = ystr(m, "path", 1, e);
        d->dtype = ystr(m, "dtype", 1, e);
        if (e->code || load_units(m, d, e) ||
            ybool(m, "optional", &d->optional, e) ||
            check_dtype(cfg_where(m, "dtype"), d->dtype, e))
            return e->code;
        if (!inside(d->path, st->group))
            return yfail(e, cfg_where(m, NULL), "path %s is outside the "
                         "stage's group", d->path);
        for (size_t j = 0; j < i; j++)
            if (!strcmp(st->dsets[j].path, d->path))
                return yfail(e, cfg_where(m, NULL), "dataset %s declared "
                             "twice", d->path);
        if (strcmp(d->dtype, "string") && !d->nunits)
            return yfail(e, cfg_where(m, NULL), "numeric dataset %s needs "
                         "units", d->path);
        if (!strcmp(d->dtype, "string") && d->nunits)
            return yfail(e, cfg_where(m, "units"), "string dataset %s "
                         "cannot have units", d->path);
        if (cfg_kind(m, "shape") != CFG_SEQ)
            return yfail(e, cfg_where(m, "shape"), "%s: shape must be a "
                         "list ([45, N])", d->path);
        int r = cfg_seq_size(m, "shape", e);
        for (size_t j = 0; j < (size_t)r; j++) {
            const char *v = NULL;
            if (cfg_item_kind(m, "shape", j) == CFG_SCALAR &&
                cfg_seq_scalar(m, "shape", j, &v, e))
                return e->code;
            if (d->rank == HC_MAXDIM)
                return yfail(e, cfg_where(m, "shape"), "%s: too many "
                             "dimensions", d->path);
            if (!shape_entry_ok(v))
                return yfail(e, cfg_where_item(m, "shape", j), "shape "
                             "entry '%s' is neither an integer nor a symbol "
                             "(letters, digits, _)", v ? v : "?");
            d->shape[d->rank++] = bf_strdup(v);
        }
        if (has(m, "scales") && cfg_kind(m, "scales") != CFG_SEQ)
            return yfail(e, cfg_where(m, "scales"), "%s: scales must be a "
                         "list", d->path);
        r = has(m, "scales") ? cfg_seq_size(m, "scales", e) : 0;
        for (size_t j = 0; j < (size_t)r; j++) {
            const char *v = NULL;
            if (cfg_item_kind(m, "scales", j) == CFG_SCALAR &&
                cfg_seq_scalar(m, "scales", j, &v, e))
                return e->code;
            if (d->nscales == d->rank)
                return yfail(e, cfg_where(m, "scales"), "%s: more scales "
                             "than dimensions", d->path);
            int none = !v || !*v || !strcmp(v, "~") || !strcmp(v, "null");
            if (!none && strchr(v, '/'))
                return yfail(e, cfg_where_item(m, "scales", j), "scale '%s': "
                             "the name of a sibling dataset (same HDF5 "
                             "group), or ~", v);
            d->scales[d->nscales++] = none ? NULL : bf_strdup(v);
        }
        if (load_attrs(m, "attributes", 1, &d->attrs, &d->nattrs, e))
            return e->code;
    }
    return 0;
}

static int load_subs(cfg_sec *root, hc_stage *st, bf_err *e)
{
    static const char *const keys[] = {"path", "attributes", "optional",
                                       "meaning", NULL};
    static const char *const need[] = {"path", "meaning", NULL};
    int k = ylist(root, "groups", "- path: ...", e);
    if (k < 0)
        return e->code;
    st->subs = bf_calloc(k ? (size_t)k : 1, sizeof *st->subs);
    for (size_t i = 0; i < (size_t)k; i++) {
        cfg_sec *m;
        hc_sub *g = &st->subs[i];
        if (cfg_seq_entry(root, "groups", i, &m, e))
            return e->code;
        st->nsubs = i + 1;
        if (ykeys(m, "group", keys, need, e) || ymeaning(m, e))
            return e->code;
        g->path = ystr(m, "path", 1, e);
        if (e->code || ybool(m, "optional", &g->optional, e))
            return e->code;
        if (!inside(g->path, st->group))
            return yfail(e, cfg_where(m, NULL), "group %s is not a subgroup "
                         "of the stage's group", g->path);
        if (load_attrs(m, "attributes", 0, &g->attrs, &g->nattrs, e))
            return e->code;
    }
    return 0;
}

/* reads: a list of strings; '/' entries are dataset paths (kept), others
 * describe files in words. */
static int load_reads(cfg_sec *root, hc_stage *st, bf_err *e)
{
    int k = ylist(root, "reads", "- /euler/angles", e);
    if (k < 0)
        return e->code;
    st->reads = bf_calloc(k ? (size_t)k : 1, sizeof *st->reads);
    for (size_t i = 0; i < (size_t)k; i++) {
        const char *v = NULL;
        if (cfg_item_kind(root, "reads", i) == CFG_SCALAR &&
            cfg_seq_scalar(root, "reads", i, &v, e))
            return e->code;
        const char *where = cfg_where_item(root, "reads", i);
        if (!v || !*v)
            return yfail(e, where, "a reads entry must be a dataset path or "
                         "words");
        if (v[0] != '/')
            continue;
        if (!strcmp(v, st->group) || inside(v, st->group))
            return yfail(e, where, "reads %s: a stage reads upstream groups, "
                         "not its own", v);
        st->reads[st->nreads++] = bf_strdup(v);
    }
    return 0;
}

/* config: documentation of the stage's config section, checked for form:
 * key -> {type, default, units?, meaning}. */
static int check_config_doc(cfg_sec *root, bf_err *e)
{
    static const char *const keys[] = {"type", "default", "units", "meaning",
                                       NULL};
    static const char *const need[] = {"type", "default", "meaning", NULL};
    enum cfg_kind kind = cfg_kind(root, "config");
    if (kind == CFG_ABSENT)
        return 0;
    if (kind != CFG_MAP)
        return yfail(e, cfg_where(root, "config"), "'config' must be a "
                     "mapping (key: {type, default, meaning})");
    cfg_sec *map = cfg_sub(root, "config", NULL);
    int n = cfg_map_size(map, e);
    for (int i = 0; i < n; i++) {
        cfg_sec *vn;
        char what[160];
        snprintf(what, sizeof what, "config key %s",
                 cfg_map_key(map, (size_t)i));
        if (cfg_map_entry(map, (size_t)i, &vn, e) ||
            ykeys(vn, what, keys, need, e) || ymeaning(vn, e))
            return e->code;
    }
    return n < 0 ? e->code : 0;
}

/* Parse one schema file; session.yaml fills root/prov, others a stage. */
static int load_file(const char *path, hc_schema *s, int is_session,
                     bf_err *e)
{
    static const char *const skeys[] = {"schema_version", "root_attributes",
                                        "provenance_attributes", NULL};
    static const char *const keys[] = {"stage", "group", "meaning", "reads",
                                       "config", "attributes", "datasets",
                                       "groups", NULL};
    static const char *const need[] = {"stage", "group", "meaning",
                                       "datasets", NULL};
    cfg_doc *d = NULL;
    int rc = 0;
    if ((rc = cfg_load(path, &d, e)))
        return rc;
    cfg_sec *root = cfg_root(d);
    if (is_session) {
        if (ykeys(root, "session schema", skeys, skeys, e) ||
            load_attrs(root, "root_attributes", 0, &s->root, &s->nroot, e) ||
            load_attrs(root, "provenance_attributes", 0, &s->prov, &s->nprov,
                       e))
            rc = e->code;
        goto done;
    }
    s->stages = bf_realloc(s->stages, (s->nstages + 1) * sizeof *s->stages);
    hc_stage *st = &s->stages[s->nstages++];
    memset(st, 0, sizeof *st);
    st->file = bf_strdup(path);
    if (ykeys(root, "stage schema", keys, need, e) || ymeaning(root, e)) {
        rc = e->code;
        goto done;
    }
    st->stage = ystr(root, "stage", 1, e);
    st->group = ystr(root, "group", 1, e);
    if (e->code) {
        rc = e->code;
        goto done;
    }
    if (st->group[0] != '/' || !st->group[1] || strchr(st->group + 1, '/'))
        rc = yfail(e, cfg_where(root, "group"), "group '%s' must be a "
                   "top-level group (/name)", st->group);
    if (!rc)
        rc = load_reads(root, st, e);
    if (!rc)
        rc = check_config_doc(root, e);
    if (!rc)
        rc = load_attrs(root, "attributes", 0, &st->attrs, &st->nattrs, e);
    if (!rc)
        rc = load_dsets(root, st, e);
    if (!rc)
        rc = load_subs(root, st, e);
    for (size_t i = 0; i < st->nattrs && !rc; i++)
        for (size_t j = 0; j < s->nprov && !rc; j++)
            if (!strcmp(st->attrs[i].name, s->prov[j].name))
                rc = yfail(e, cfg_where(root, "attributes"), "attribute '%s' "
                           "is a provenance attribute (session.yaml)",
                           st->attrs[i].name);
done:
    cfg_free(d);
    return rc;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* "a" + "b" + "c", malloc'd. */
static char *cat3(const char *a, const char *b, const char *c)
{
    size_t n = strlen(a) + strlen(b) + strlen(c) + 1;
    char *r = bf_malloc(n);
    snprintf(r, n, "%s%s%s", a, b, c);
    return r;
}

static int load_schema(const char *dir, hc_schema *s, bf_err *e)
{
    char *path = cat3(dir, "/", "session.yaml");
    int rc = load_file(path, s, 1, e);
    s->file = path;
    if (rc)
        return rc;
    DIR *d = opendir(dir);
    if (!d)
        return bf_fail(e, BF_EX_NOINPUT, "%s: cannot read schema directory: "
                       "%s", dir, strerror(errno));
    char **names = NULL;
    size_t n = 0;
    struct dirent *de;
    while ((de = readdir(d)) != NULL) {
        size_t k = strlen(de->d_name);
        if (k > 5 && !strcmp(de->d_name + k - 5, ".yaml") &&
            strcmp(de->d_name, "session.yaml") && de->d_name[0] != '.') {
            names = bf_realloc(names, (n + 1) * sizeof *names);
            names[n++] = bf_strdup(de->d_name);
        }
    }
    closedir(d);
    if (n)
        qsort(names, n, sizeof *names, cmp_str);
    for (size_t i = 0; i < n && rc == 0; i++) {
        path = cat3(dir, "/", names[i]);
        rc = load_file(path, s, 0, e);
        free(path);
        for (size_t j = 0; j + 1 < s->nstages && rc == 0; j++)
            if (!strcmp(s->stages[j].group, s->stages[s->nstages - 1].group))
                rc = bf_fail(e, BF_EX_USAGE, "%s: group %s is also described "
                             "by %s", s->stages[s->nstages - 1].file,
                             s->stages[j].group, s->stages[j].file);
    }
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return rc;
}

static void free_attrs(hc_attr *a, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        free(a[i].name);
        free(a[i].dtype);
        free(a[i].pattern);
    }
    free(a);
}

static void free_schema(hc_schema *s)
{
    free_attrs(s->root, s->nroot);
    free_attrs(s->prov, s->nprov);
    for (size_t i = 0; i < s->nstages; i++) {
        hc_stage *st = &s->stages[i];
        free_attrs(st->attrs, st->nattrs);
        for (size_t j = 0; j < st->ndsets; j++) {
            hc_dset *d = &st->dsets[j];
            for (int k = 0; k < d->rank; k++)
                free(d->shape[k]);
            for (int k = 0; k < d->nscales; k++)
                free(d->scales[k]);
            free_attrs(d->attrs, d->nattrs);
            free(d->path);
            free(d->dtype);
            for (int k = 0; k < d->nunits; k++)
                free(d->units[k]);
        }
        for (size_t j = 0; j < st->nsubs; j++) {
            free_attrs(st->subs[j].attrs, st->subs[j].nattrs);
            free(st->subs[j].path);
        }
        for (size_t j = 0; j < st->nreads; j++)
            free(st->reads[j]);
        free(st->reads);
        free(st->subs);
        free(st->dsets);
        free(st->file);
        free(st->stage);
        free(st->group);
    }
    free(s->stages);
    free(s->file);
}

/* ---- HDF5 inspection -------------------------------------------------- */

/* Schema dtype name of an HDF5 type ("float64", "string", ...). */
static const char *dtype_name(hid_t t)
{
    H5T_class_t c = H5Tget_class(t);
    size_t sz = H5Tget_size(t);
    if (c == H5T_STRING)
        return "string";
    if (c == H5T_FLOAT)
        return sz == 8 ? "float64" : sz == 4 ? "float32" : "float (other)";
    if (c == H5T_INTEGER) {
        int sgn = H5Tget_sign(t) == H5T_SGN_2;
        if (sz == 8)
            return sgn ? "int64" : "uint64";
        if (sz == 4)
            return sgn ? "int32" : "uint32";
        return "integer (other)";
    }
    return "other";
}

/* A scalar string attribute's value, malloc'd; NULL if it is not one. */
static char *attr_text(hid_t a)
{
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a), mt = H5I_INVALID_HID;
    char *r = NULL;
    if (t < 0 || sp < 0 || H5Tget_class(t) != H5T_STRING ||
        H5Sget_simple_extent_npoints(sp) != 1)
        goto done;
    if (H5Tis_variable_str(t) > 0) {
        char *v = NULL;
        mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
        if (H5Aread(a, mt, &v) >= 0) {
            r = bf_strdup(v ? v : "");
            H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, &v);
        }
    } else {
        size_t len = H5Tget_size(t);
        char *v = bf_calloc(1, len + 1);
        mt = H5Tcopy(t);
        if (H5Aread(a, mt, v) >= 0)
            r = v;
        else
            free(v);
    }
done:
    if (mt >= 0)
        H5Tclose(mt);
    if (sp >= 0)
        H5Sclose(sp);
    if (t >= 0)
        H5Tclose(t);
    return r;
}

/* The string attribute `name` of obj, malloc'd; NULL if absent or not a
 * scalar string. */
static char *attr_text_by_name(hid_t obj, const char *name)
{
    if (H5Aexists(obj, name) <= 0)
        return NULL;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    char *r = a >= 0 ? attr_text(a) : NULL;
    if (a >= 0)
        H5Aclose(a);
    return r;
}

/* Check the declared attributes of obj (named `where` in messages; `file`
 * is the schema file declaring them) and that it has no undeclared ones
 * (`also`: declared elsewhere, NULL-terminated, may be NULL). */
static void check_attrs(hc_ctx *c, hid_t obj, const char *where,
                        const char *file, const hc_attr *decl, size_t n,
                        const hc_attr *decl2, size_t n2,
                        const char *const *also)
{
    for (size_t i = 0; i < n + n2; i++) {
        const hc_attr *d = i < n ? &decl[i] : &decl2[i - n];
        if (H5Aexists(obj, d->name) <= 0) {
            if (!d->optional)
                problem(c, where, "attribute '%s' is missing (required by "
                        "%s)", d->name, file);
            continue;
        }
        hid_t a = H5Aopen(obj, d->name, H5P_DEFAULT);
        hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
        const char *dt = dtype_name(t);
        int rank = H5Sget_simple_extent_ndims(sp);
        if (strcmp(dt, d->dtype))
            problem(c, where, "attribute '%s' is %s, schema says %s", d->name,
                    dt, d->dtype);
        else if (d->is_array ? rank != 1
                             : H5Sget_simple_extent_npoints(sp) != 1)
            problem(c, where, "attribute '%s' should be %s", d->name,
                    d->is_array ? "a 1-D array" : "a single value");
        else if (d->has_value) {
            long long v = 0;
            if (H5Aread(a, H5T_NATIVE_LLONG, &v) < 0 || v != d->value)
                problem(c, where, "attribute '%s' is %lld, should be %lld",
                        d->name, v, d->value);
        } else if (d->pattern && !d->is_array) {
            regex_t re;
            if (regcomp(&re, d->pattern, REG_EXTENDED | REG_NOSUB) == 0) {
                char *text = attr_text(a);
                if (!text || regexec(&re, text, 0, NULL, 0) != 0)
                    problem(c, where, "attribute '%s' = '%s' does not match "
                            "%s", d->name, text ? text : "", d->pattern);
                free(text);
                regfree(&re);
            }
        }
        H5Sclose(sp);
        H5Tclose(t);
        H5Aclose(a);
    }
    H5O_info_t info;
    if (H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS) < 0)
        return;
    for (hsize_t i = 0; i < info.num_attrs; i++) {
        ssize_t nl = H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC,
                                        i, NULL, 0, H5P_DEFAULT);
        if (nl < 0)
            continue;
        char *name = bf_malloc((size_t)nl + 1); /* any length */
        if (H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, name,
                               (size_t)nl + 1, H5P_DEFAULT) < 0) {
            free(name);
            continue;
        }
        int known = 0;
        for (size_t j = 0; j < n && !known; j++)
            known = !strcmp(decl[j].name, name);
        for (size_t j = 0; j < n2 && !known; j++)
            known = !strcmp(decl2[j].name, name);
        for (size_t j = 0; also && also[j] && !known; j++)
            known = !strcmp(also[j], name);
        if (!known)
            problem(c, where, "attribute '%s' is not in the schema (%s)",
                    name, file);
        free(name);
    }
}

/* Does `path` match pattern `pat` (components; "<x>" matches one)?  With
 * prefix, path may match the first components of pat only (a group on the
 * way to a dataset).  The placeholder values go to scope ("x=v;"). */
static int match(const char *pat, const char *path, int prefix, char *scope,
                 size_t n)
{
    if (scope)
        scope[0] = '\0';
    const char *p = pat, *q = path;
    while (*p == '/' && *q == '/') {
        p++;
        q++;
        size_t kp = strcspn(p, "/"), kq = strcspn(q, "/");
        if (kq == 0)
            return 0;
        if (kp > 2 && p[0] == '<' && p[kp - 1] == '>') {
            if (scope) {
                size_t used = strlen(scope);
                snprintf(scope + used, n - used, "%.*s=%.*s;", (int)(kp - 2),
                         p + 1, (int)kq, q);
            }
        } else if (kp != kq || strncmp(p, q, kp)) {
            return 0;
        }
        p += kp;
        q += kq;
    }
    if (*q)
        return 0;
    return prefix ? *p == '/' : *p == '\0';
}

/* Is symbol sym group-wide in st: used by a dataset without placeholders?
 * (Then it has one value in the whole group; otherwise one value per
 * placeholder values, e.g. per run.) */
static int group_wide(const hc_stage *st, const char *sym)
{
    for (size_t i = 0; i < st->ndsets; i++) {
        if (strchr(st->dsets[i].path, '<'))
            continue;
        for (int k = 0; k < st->dsets[i].rank; k++)
            if (!strcmp(st->dsets[i].shape[k], sym))
                return 1;
    }
    return 0;
}

/* Bind or check symbolic dimension `sym` in `scope`. */
static void bind_dim(hc_ctx *c, const hc_stage *st, const char *path,
                     int dim, const char *sym, const char *scope, long long v)
{
    if (group_wide(st, sym))
        scope = "";
    size_t k = strlen(sym) + strlen(scope) + 2;
    char *key = bf_malloc(k);
    snprintf(key, k, "%s|%s", sym, scope);
    for (size_t i = 0; i < c->nbinds; i++) {
        if (strcmp(c->binds[i].key, key))
            continue;
        if (c->binds[i].value != v)
            problem(c, path, "dimension %d is %lld, but %s = %lld in %s", dim,
                    v, sym, c->binds[i].value, c->binds[i].from);
        free(key);
        return;
    }
    c->binds = bf_realloc(c->binds, (c->nbinds + 1) * sizeof *c->binds);
    c->binds[c->nbinds].key = key;
    c->binds[c->nbinds].from = bf_strdup(path);
    c->binds[c->nbinds++].value = v;
}

/* Path of the dataset declared as scale `sc` of dataset `path` (its
 * sibling). */
static void scale_path(const char *path, const char *sc, char *out, size_t n)
{
    const char *sl = strrchr(path, '/');
    snprintf(out, n, "%.*s/%s", (int)(sl - path), path, sc);
}

typedef struct hc_scales { char names[4][1024]; int n; } hc_scales;

static herr_t scale_visit(hid_t did, unsigned dim, hid_t sid, void *data)
{
    hc_scales *l = data;
    (void)did;
    (void)dim;
    if (l->n < 4 &&
        H5Iget_name(sid, l->names[l->n], sizeof l->names[l->n]) > 0)
        l->n++;
    return 0;
}

/* The scales attached to dimension dim of ds must be exactly the declared
 * one (or none when none is declared). */
static void check_scales(hc_ctx *c, hid_t ds, const char *path,
                         const hc_dset *d, int dim)
{
    const char *decl = dim < d->nscales ? d->scales[dim] : NULL;
    char want[1024];
    hc_scales got = {.n = 0};
    if (H5DSget_num_scales(ds, (unsigned)dim) > 0)
        H5DSiterate_scales(ds, (unsigned)dim, NULL, scale_visit, &got);
    H5Eclear2(H5E_DEFAULT);
    if (decl)
        scale_path(path, decl, want, sizeof want);
    int found = 0;
    for (int i = 0; i < got.n; i++) {
        if (decl && !strcmp(got.names[i], want))
            found = 1;
        else
            problem(c, path, "dimension %d has dimension scale %s attached; "
                    "schema says %s", dim, got.names[i],
                    decl ? want : "none (scales: ~)");
    }
    if (decl && !found)
        problem(c, path, "dimension %d has no dimension scale %s attached",
                dim, want);
}

/* A packed dataset: int32 with decimals 0..22 and scale_factor =
 * 10^-decimals, or float64 without them. */
static void check_packed(hc_ctx *c, hid_t ds, const char *path,
                         const char *dt)
{
    int has_d = H5Aexists(ds, "decimals") > 0;
    int has_s = H5Aexists(ds, "scale_factor") > 0;
    if (!strcmp(dt, "float64")) {
        if (has_d || has_s)
            problem(c, path, "float64 (packed: the unpacked form) with a "
                    "decimals or scale_factor attribute");
        return;
    }
    if (strcmp(dt, "int32")) {
        problem(c, path, "dtype is %s, schema says packed (int32 with "
                "decimals, or float64)", dt);
        return;
    }
    long long k = -1;
    double sf = 0;
    hid_t a = has_d ? H5Aopen(ds, "decimals", H5P_DEFAULT) : H5I_INVALID_HID;
    hid_t t = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
    if (a < 0 || H5Tget_class(t) != H5T_INTEGER ||
        H5Aread(a, H5T_NATIVE_LLONG, &k) < 0 || k < 0 || k > 22)
        problem(c, path, "packed int32 without an integer attribute "
                "decimals (0..22)");
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    a = has_s ? H5Aopen(ds, "scale_factor", H5P_DEFAULT) : H5I_INVALID_HID;
    t = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
    if (a < 0 || H5Tget_class(t) != H5T_FLOAT ||
        H5Aread(a, H5T_NATIVE_DOUBLE, &sf) < 0)
        problem(c, path, "packed int32 without a float attribute "
                "scale_factor");
    else if (k >= 0 && fabs(sf * pow(10, (double)k) - 1) > 1e-12)
        problem(c, path, "scale_factor %g is not 10^-%lld (decimals)", sf, k);
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    H5Eclear2(H5E_DEFAULT);
}

static void check_dataset(hc_ctx *c, hid_t fid, const char *path,
                          const hc_stage *st, hc_dset *d, const char *scope)
{
    hid_t ds = H5Dopen2(fid, path, H5P_DEFAULT);
    hid_t t = H5Dget_type(ds), sp = H5Dget_space(ds);
    hsize_t dims[H5S_MAX_RANK];
    int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
    const char *dt = dtype_name(t);
    d->matches++;
    c->ndatasets++;
    int packed = !strcmp(d->dtype, "packed");
    if (packed)
        check_packed(c, ds, path, dt);
    else if (strcmp(dt, d->dtype))
        problem(c, path, "dtype is %s, schema says %s", dt, d->dtype);
    if (rank != d->rank) {
        char shape[256];
        size_t o = 0;
        for (int i = 0; i < d->rank && o < sizeof shape; i++)
            o += (size_t)snprintf(shape + o, sizeof shape - o, "%s%s",
                                  i ? ", " : "", d->shape[i]);
        if (!d->rank)
            shape[0] = '\0';
        problem(c, path, "rank %d, schema says %d (shape [%s])", rank,
                d->rank, shape);
    } else {
        for (int i = 0; i < rank; i++) {
            char *end;
            long long want = strtoll(d->shape[i], &end, 10);
            if (*end == '\0') {
                if ((long long)dims[i] != want)
                    problem(c, path, "dimension %d is %llu, schema says %lld",
                            i, (unsigned long long)dims[i], want);
            } else {
                bind_dim(c, st, path, i, d->shape[i], scope,
                         (long long)dims[i]);
            }
        }
        for (int i = 0; i < rank; i++)
            check_scales(c, ds, path, d, i);
    }
    if (d->nunits) {
        char *units = attr_text_by_name(ds, "units"), want[256];
        int ok = 0;
        size_t o = 0;
        for (int i = 0; i < d->nunits; i++) {
            ok |= units && !strcmp(units, d->units[i]);
            if (o < sizeof want)
                o += (size_t)snprintf(want + o, sizeof want - o, "%s'%s'",
                                      i ? " or " : "", d->units[i]);
        }
        if (H5Aexists(ds, "units") <= 0)
            problem(c, path, "no units attribute (schema says %s)", want);
        else if (!units)
            problem(c, path, "units attribute is not a string");
        else if (!ok)
            problem(c, path, "units '%s', schema says %s", units, want);
        free(units);
    }
    check_attrs(c, ds, path, st->file, d->attrs, d->nattrs, NULL, 0,
                packed ? DS_IMPLICIT_PACKED
                : d->nunits ? DS_IMPLICIT : DS_IMPLICIT + 1);
    H5Eclear2(H5E_DEFAULT);
    H5Sclose(sp);
    H5Tclose(t);
    H5Dclose(ds);
}

typedef struct hc_objs { size_t n; char **name; int *type; } hc_objs;

static void objs_add(hc_objs *l, const char *name, int type)
{
    l->name = bf_realloc(l->name, (l->n + 1) * sizeof *l->name);
    l->type = bf_realloc(l->type, (l->n + 1) * sizeof *l->type);
    l->name[l->n] = bf_strdup(name);
    l->type[l->n++] = type;
}

static void objs_free(hc_objs *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->name[i]);
    free(l->name);
    free(l->type);
    l->n = 0;
    l->name = NULL;
    l->type = NULL;
}

static herr_t collect(hid_t o, const char *name, const H5O_info_t *info,
                      void *data)
{
    (void)o;
    if (strcmp(name, "."))
        objs_add(data, name, (int)info->type);
    return 0;
}

/* Number of <placeholders> in a path pattern: an object matched by
 * several entries takes the one with the fewest (the most specific), so
 * /runs/ref is not taken for a /runs/<run> group. */
static int placeholders(const char *pat)
{
    int n = 0;
    for (; *pat; pat++)
        n += *pat == '<';
    return n;
}

/* Every dataset the group's `inputs` attribute names must be in reads:. */
static void check_reads(hc_ctx *c, hid_t g, const hc_stage *st)
{
    char *inputs = attr_text_by_name(g, "inputs");
    for (char *line = inputs, *next; line && *line; line = next) {
        next = line + strcspn(line, "\n");
        if (*next)
            *next++ = '\0';
        if (line[0] != '/')
            continue; /* "file:<path> hash" */
        line[strcspn(line, " ")] = '\0';
        int ok = 0;
        for (size_t i = 0; i < st->nreads && !ok; i++)
            ok = match(st->reads[i], line, 0, NULL, 0);
        if (!ok)
            problem(c, st->group, "input %s (attribute inputs) is not in "
                    "the schema's reads: (%s)", line, st->file);
    }
    free(inputs);
}

static void check_group(hc_ctx *c, hid_t fid, const hc_schema *s,
                        hc_stage *st)
{
    hid_t g = H5Gopen2(fid, st->group, H5P_DEFAULT);
    hc_objs objs = {0, NULL, NULL};
    check_attrs(c, g, st->group, st->file, s->prov, s->nprov, st->attrs,
                st->nattrs, NULL);
    char *program = attr_text_by_name(g, "program");
    if (program && strcmp(program, st->stage))
        problem(c, st->group, "attribute 'program' is '%s', but %s says the "
                "group is written by %s", program, st->file, st->stage);
    free(program);
    check_reads(c, g, st);
    for (size_t i = 0; i < c->nbinds; i++) { /* symbols are per group */
        free(c->binds[i].key);
        free(c->binds[i].from);
    }
    c->nbinds = 0;
    H5Ovisit2(g, H5_INDEX_NAME, H5_ITER_INC, collect, &objs, H5O_INFO_BASIC);
    for (size_t i = 0; i < objs.n; i++) {
        char scope[512];
        size_t np = strlen(st->group) + strlen(objs.name[i]) + 2;
        char *path = bf_malloc(np); /* any length */
        snprintf(path, np, "%s/%s", st->group, objs.name[i]);
        int found = 0;
        if (objs.type[i] == H5O_TYPE_DATASET) {
            hc_dset *d = NULL; /* the most specific entry matching */
            for (size_t j = 0; j < st->ndsets; j++)
                if (match(st->dsets[j].path, path, 0, NULL, 0) &&
                    (!d || placeholders(st->dsets[j].path) <
                               placeholders(d->path)))
                    d = &st->dsets[j];
            if (d) {
                match(d->path, path, 0, scope, sizeof scope);
                check_dataset(c, fid, path, st, d, scope);
                found = 1;
            }
        } else if (objs.type[i] == H5O_TYPE_GROUP) {
            hc_sub *sub = NULL;
            for (size_t j = 0; j < st->nsubs; j++)
                if (match(st->subs[j].path, path, 0, NULL, 0) &&
                    (!sub || placeholders(st->subs[j].path) <
                                 placeholders(sub->path)))
                    sub = &st->subs[j];
            found = sub != NULL;
            for (size_t j = 0; j < st->ndsets && !found; j++)
                found = match(st->dsets[j].path, path, 1, NULL, 0);
            for (size_t j = 0; j < st->nsubs && !found; j++)
                found = match(st->subs[j].path, path, 1, NULL, 0);
            if (found) {
                hid_t sg = H5Gopen2(fid, path, H5P_DEFAULT);
                if (sub)
                    sub->matches++;
                check_attrs(c, sg, path, st->file, sub ? sub->attrs : NULL,
                            sub ? sub->nattrs : 0, NULL, 0, NULL);
                H5Gclose(sg);
            }
        }
        if (!found)
            problem(c, path, "%s is not in the schema (%s)",
                    objs.type[i] == H5O_TYPE_GROUP ? "group"
                    : objs.type[i] == H5O_TYPE_DATASET ? "dataset"
                                                        : "object",
                    st->file);
        free(path);
    }
    objs_free(&objs);
    for (size_t j = 0; j < st->ndsets; j++)
        if (!st->dsets[j].optional && st->dsets[j].matches == 0)
            problem(c, st->dsets[j].path, "missing (required by %s)",
                    st->file);
    for (size_t j = 0; j < st->nsubs; j++)
        if (!st->subs[j].optional && st->subs[j].matches == 0)
            problem(c, st->subs[j].path, "group missing (required by %s)",
                    st->file);
    H5Gclose(g);
}

/* Top-level names only: their objects are looked at once known intact
 * (ss_damage). */
static herr_t collect_link(hid_t g, const char *name, const H5L_info_t *li,
                           void *data)
{
    (void)g;
    (void)li;
    objs_add(data, name, -1);
    return 0;
}
/* ---- --template: a small conforming session made from the schema ----- */

/* Value of a shape entry: the integer, or 5, 6, ... for the symbols in
 * order of first appearance. */
static size_t dim_value(const char *v, char syms[][32], int *nsym)
{
    char *end;
    long long k = strtoll(v, &end, 10);
    if (*end == '\0' && k >= 0)
        return (size_t)k;
    for (int i = 0; i < *nsym; i++)
        if (!strcmp(syms[i], v))
            return (size_t)(5 + i);
    if (*nsym < 64)
        snprintf(syms[(*nsym)++], 32, "%s", v);
    return (size_t)(5 + *nsym - 1);
}

/* Path with every <placeholder> replaced by "example". */
static void instance(const char *pat, char *out, size_t n)
{
    size_t o = 0;
    for (const char *p = pat; *p && o + 1 < n;) {
        if (*p == '<' && strchr(p, '>')) {
            o += (size_t)snprintf(out + o, n - o, "example");
            p = strchr(p, '>') + 1;
        } else {
            out[o++] = *p++;
        }
    }
    out[o < n ? o : n - 1] = '\0';
}

/* Example values of the declared attributes of obj. */
static int template_attrs(ss_file *f, const char *file, const char *obj,
                          const hc_attr *a, size_t n, bf_err *e)
{
    int rc = 0;
    for (size_t i = 0; i < n && rc == 0; i++) {
        if (!strcmp(a[i].dtype, "string") && !a[i].is_array)
            rc = ss_write_attr_string(f, obj, a[i].name, "example", e);
        else if (!strcmp(a[i].dtype, "float64") && !a[i].is_array)
            rc = ss_write_attr_double(f, obj, a[i].name,
                                      a[i].has_value ? (double)a[i].value
                                                     : 1.0, e);
        else
            rc = bf_fail(e, BF_EX_SOFTWARE, "%s: %s: attribute %s: "
                         "--template cannot write %s%s", file, obj,
                         a[i].name, a[i].is_array ? "an array of " : "",
                         a[i].dtype);
    }
    return rc;
}

static int template_group(const char *out, const hc_stage *st, bf_err *e)
{
    ss_file *f = NULL;
    char syms[64][32], path[1024], sc[1024];
    int nsym = 0;
    int rc = ss_begin(out, st->group + 1, SS_CREATE_YES, 0, &f, e);
    for (size_t i = 0; i < st->ndsets && rc == 0; i++) {
        const hc_dset *d = &st->dsets[i];
        size_t dims[HC_MAXDIM], total = 1;
        for (int k = 0; k < d->rank; k++) {
            dims[k] = dim_value(d->shape[k], syms, &nsym);
            total *= dims[k];
        }
        instance(d->path, path, sizeof path);
        if (!strcmp(d->dtype, "string") && d->rank == 1) {
            const char **v = bf_calloc(total ? total : 1, sizeof *v);
            for (size_t k = 0; k < total; k++)
                v[k] = "example";
            rc = ss_write_strings(f, path, total, v, e);
            free(v);
        } else if (!strcmp(d->dtype, "int64") && d->rank == 1) {
            long long *v = bf_calloc(total ? total : 1, sizeof *v);
            rc = ss_write_ints(f, path, total, v, e);
            if (!rc && d->nunits && strcmp(d->units[0], "1"))
                rc = ss_write_attr_string(f, path, "units", d->units[0], e);
            free(v);
        } else if ((!strcmp(d->dtype, "float64") ||
                    !strcmp(d->dtype, "float32") ||
                    !strcmp(d->dtype, "packed")) && d->rank <= 3) {
            double *v = bf_calloc(total ? total : 1, sizeof *v);
            rc = !strcmp(d->dtype, "float32")
                     ? ss_write_f32(f, path, d->rank, dims, v, d->units[0], e)
                     : ss_write(f, path, d->rank, dims, v, d->units[0], e);
            free(v);
        } else {
            rc = bf_fail(e, BF_EX_SOFTWARE, "%s: %s: --template cannot write "
                         "a rank-%d %s dataset", st->file, d->path, d->rank,
                         d->dtype);
        }
    }
    for (size_t i = 0; i < st->ndsets && rc == 0; i++) {
        const hc_dset *d = &st->dsets[i];
        instance(d->path, path, sizeof path);
        for (int k = 0; k < d->nscales && rc == 0; k++) {
            if (!d->scales[k])
                continue;
            scale_path(path, d->scales[k], sc, sizeof sc);
            rc = ss_attach_scale(f, path, (unsigned)k, sc, d->scales[k], e);
        }
        if (rc == 0)
            rc = template_attrs(f, st->file, path, d->attrs, d->nattrs, e);
    }
    for (size_t i = 0; i < st->nsubs && rc == 0; i++) {
        instance(st->subs[i].path, path, sizeof path);
        rc = template_attrs(f, st->file, path, st->subs[i].attrs,
                            st->subs[i].nattrs, e);
    }
    if (rc == 0)
        rc = template_attrs(f, st->file, st->group, st->attrs, st->nattrs, e);
    ss_prov p = {st->stage, BF_VERSION, "{}\n", 0, NULL, NULL};
    if (rc == 0)
        rc = ss_provenance(f, &p, e);
    if (rc == 0)
        rc = ss_commit(f, "h5check --template", e);
    ss_close(f);
    return rc;
}

/* Schema directory: argument, $BF_SCHEMA_DIR, beside the program in the
 * source tree (build/bin/../../schema), installed share dir, ./schema. */
static char *schema_dir(const char *arg)
{
    const char *env = getenv("BF_SCHEMA_DIR");
    char exe[PATH_MAX];
    struct stat st;
    if (arg) {
        char *r = realpath(arg, NULL);
        return r ? r : bf_strdup(arg);
    }
    if (env && *env)
        return bf_strdup(env);
    ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k > 0) {
        exe[k] = '\0';
        char *sl = strrchr(exe, '/');
        if (sl)
            *sl = '\0';
        const char *rel[] = {"/../../schema", "/../share/bodyflight/schema"};
        for (int i = 0; i < 2; i++) {
            char *d = cat3(exe, rel[i], ""), *f = cat3(d, "/", "session.yaml");
            int ok = stat(f, &st) == 0;
            free(f);
            char *r = ok ? realpath(d, NULL) : NULL;
            if (r) {
                free(d);
                return r;
            }
            free(d);
        }
    }
    return bf_strdup("schema");
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: h5check [-q] [-g /GROUP]... SESSION.h5 [SCHEMA_DIR]\n"
            "       h5check --template OUT.h5 [SCHEMA_DIR]\n"
            "Check a bodyflight session file against the schema: every\n"
            "group, dataset and attribute declared; shapes, dtypes, units,\n"
            "dimension scales, provenance and the inputs read as\n"
            "schema/*.yaml say (the format is described in\n"
            "schema/session.yaml).  Exit 0 if it conforms, 65 if not, 64 for\n"
            "a bad schema file.  -g checks only the groups named (and the\n"
            "root attributes).  SCHEMA_DIR defaults to $BF_SCHEMA_DIR or the\n"
            "schema/ directory of this installation.  --template writes a\n"
            "small session (zeros, symbolic dimensions 5, 6, ...) following\n"
            "every stage schema: an example for readers of the file.\n");
}

int main(int argc, char **argv)
{
    hc_ctx c = {0};
    hc_schema s = {0};
    bf_err e;
    ss_file *sf = NULL;
    hid_t fid = H5I_INVALID_HID, fapl = H5I_INVALID_HID;
    const char *pos[2] = {NULL, NULL};
    int npos = 0, rc = 0, template = 0, ngroups = 0, nchecked = 0;
    const char **groups = bf_calloc((size_t)argc, sizeof *groups);
    char *dir = NULL;
    hc_objs top = {0, NULL, NULL};
    bf_err_clear(&e);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(stdout);
            goto done;
        }
        if (!strcmp(argv[i], "--version")) {
            printf("h5check (%s) %s\n", BF_NAME, BF_VERSION);
            goto done;
        }
        if (!strcmp(argv[i], "-q")) {
            c.quiet = 1;
        } else if (!strcmp(argv[i], "--template")) {
            template = 1;
        } else if (!strcmp(argv[i], "-g") && i + 1 < argc &&
                   argv[i + 1][0] == '/') {
            groups[ngroups++] = argv[++i];
        } else if (argv[i][0] == '-' || npos == 2) {
            fprintf(stderr, "h5check: unexpected argument '%s'%s\n", argv[i],
                    !strcmp(argv[i], "-g") ? " (give -g /GROUP)" : "");
            usage(stderr);
            rc = BF_EX_USAGE;
            goto done;
        } else {
            pos[npos++] = argv[i];
        }
    }
    if (npos < 1 || (template && ngroups)) {
        usage(stderr);
        rc = BF_EX_USAGE;
        goto done;
    }
    c.session = pos[0];
    dir = schema_dir(pos[1]);
    rc = load_schema(dir, &s, &e);
    if (rc == 0 && template) {
        struct stat st;
        if (stat(c.session, &st) == 0)
            rc = bf_fail(&e, BF_EX_CANTCREAT, "%s: exists; --template writes "
                         "a new file", c.session);
        for (size_t i = 0; i < s.nstages && rc == 0; i++)
            rc = template_group(c.session, &s.stages[i], &e);
        if (rc)
            fprintf(stderr, "h5check: %s\n", e.msg);
        goto done;
    }
    if (rc == 0)
        rc = ss_open_read(c.session, &sf, &e);
    if (rc) {
        fprintf(stderr, "h5check: %s\n", e.msg);
        goto done;
    }
    fapl = H5Pcreate(H5P_FILE_ACCESS);
    /* sf holds our shared lock and has the file open already: HDF5 shares
     * the open file, so the access properties must match session.c's. */
    H5Pset_file_locking(fapl, 0, 1);
    H5Pset_fclose_degree(fapl, H5F_CLOSE_SEMI);
    fid = H5Fopen(c.session, H5F_ACC_RDONLY, fapl);
    if (fid < 0) {
        fprintf(stderr, "h5check: %s: cannot open\n", c.session);
        rc = BF_EX_DATAERR;
        goto done;
    }
    hid_t root = H5Gopen2(fid, "/", H5P_DEFAULT);
    check_attrs(&c, root, "/", s.file, s.root, s.nroot, NULL, 0, NULL);
    H5Literate(root, H5_INDEX_NAME, H5_ITER_INC, NULL, collect_link, &top);
    for (size_t i = 0; i < top.n; i++) {
        H5O_info_t info;
        if (!ss_damage(sf, top.name[i]) &&
            H5Oget_info_by_name2(root, top.name[i], &info, H5O_INFO_BASIC,
                                 H5P_DEFAULT) >= 0)
            top.type[i] = (int)info.type;
    }
    H5Gclose(root);
    for (size_t i = 0; i < top.n; i++) {
        char g[1024];
        snprintf(g, sizeof g, "/%s", top.name[i]);
        hc_stage *st = NULL;
        int wanted = ngroups == 0;
        for (int j = 0; j < ngroups && !wanted; j++)
            wanted = !strcmp(groups[j], g);
        if (!wanted)
            continue;
        nchecked++;
        for (size_t j = 0; j < s.nstages && !st; j++)
            if (!strcmp(s.stages[j].group, g))
                st = &s.stages[j];
        const char *why = ss_damage(sf, top.name[i]);
        if (why)
            problem(&c, g, "damaged, not checked (%s)", why);
        else if (top.type[i] != H5O_TYPE_GROUP)
            problem(&c, g, "top-level object is not a stage group");
        else if (!st)
            problem(&c, g, "no schema describes this group (looked in %s)",
                    dir);
        else
            check_group(&c, fid, &s, st);
    }
    for (int j = 0; j < ngroups; j++) {
        int found = 0;
        for (size_t i = 0; i < top.n && !found; i++)
            found = !strcmp(groups[j] + 1, top.name[i]);
        if (!found)
            problem(&c, groups[j], "group missing (asked for with -g)");
    }
    if (c.problems) {
        printf("%s: %d problem%s (schema %s)\n", c.session, c.problems,
               c.problems == 1 ? "" : "s", dir);
        rc = BF_EX_DATAERR;
    } else if (!c.quiet) {
        printf("%s: conforms to the schema (%d group%s%s, %d datasets)\n",
               c.session, nchecked, nchecked == 1 ? "" : "s",
               ngroups ? " checked" : "", c.ndatasets);
    }
done:
    free(groups);
    objs_free(&top);
    for (size_t i = 0; i < c.nbinds; i++) {
        free(c.binds[i].key);
        free(c.binds[i].from);
    }
    free(c.binds);
    if (fid >= 0)
        H5Fclose(fid);
    if (fapl >= 0)
        H5Pclose(fapl);
    ss_close(sf);
    free_schema(&s);
    free(dir);
    return rc;
}
