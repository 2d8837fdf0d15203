/* h5check - check a session file against the schema (schema/session.yaml
 * and one schema/<stage>.yaml per group; the format is described in
 * schema/session.yaml).
 *
 *   h5check [-q] SESSION.h5 [SCHEMA_DIR]
 *
 * Reports every problem as "SESSION: /object: what" and exits 0 when the
 * file conforms, 65 when it does not, 66 when it is missing, 64 on bad
 * usage or a bad schema file. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <regex.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <yaml.h>

#include "bf.h"
#include "session.h"

#define HC_MAXDIM 8

typedef struct hc_attr {
    char *name, *dtype, *units, *pattern;
    int optional, has_value, is_array;
    long long value;
} hc_attr;

typedef struct hc_dset {
    char *path, *dtype, *units;
    int rank, nscales, optional, matches;
    char *shape[HC_MAXDIM], *scales[HC_MAXDIM];
} hc_dset;

typedef struct hc_stage {
    char *file, *stage, *group;
    hc_attr *attrs;
    size_t nattrs;
    hc_dset *dsets;
    size_t ndsets;
} hc_stage;

typedef struct hc_schema {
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

/* ---- schema files (libyaml document API) ------------------------------ */

typedef struct hc_yaml {
    const char *file;
    yaml_document_t doc;
    bf_err *e;
} hc_yaml;

static int yfail(hc_yaml *y, yaml_node_t *n, const char *fmt, const char *a)
{
    char what[512];
    snprintf(what, sizeof what, fmt, a);
    return bf_fail(y->e, BF_EX_USAGE, "%s:%zu:%zu: %s", y->file,
                   n ? n->start_mark.line + 1 : 0,
                   n ? n->start_mark.column + 1 : 0, what);
}

static const char *yscalar(yaml_node_t *n)
{
    return n && n->type == YAML_SCALAR_NODE ? (const char *)n->data.scalar.value
                                            : NULL;
}

static yaml_node_t *yget(hc_yaml *y, yaml_node_t *map, const char *key)
{
    if (!map || map->type != YAML_MAPPING_NODE)
        return NULL;
    for (yaml_node_pair_t *p = map->data.mapping.pairs.start;
         p < map->data.mapping.pairs.top; p++) {
        const char *k = yscalar(yaml_document_get_node(&y->doc, p->key));
        if (k && !strcmp(k, key))
            return yaml_document_get_node(&y->doc, p->value);
    }
    return NULL;
}

/* Every key of map must be in `allowed` (NULL-terminated). */
static int ykeys(hc_yaml *y, yaml_node_t *map, const char *const *allowed)
{
    if (!map || map->type != YAML_MAPPING_NODE)
        return yfail(y, map, "expected a mapping%s", "");
    for (yaml_node_pair_t *p = map->data.mapping.pairs.start;
         p < map->data.mapping.pairs.top; p++) {
        yaml_node_t *kn = yaml_document_get_node(&y->doc, p->key);
        const char *k = yscalar(kn);
        int ok = 0;
        for (int i = 0; k && allowed[i]; i++)
            ok |= !strcmp(k, allowed[i]);
        if (!ok)
            return yfail(y, kn, "unknown key '%s'", k ? k : "?");
    }
    return 0;
}

static char *ystr(hc_yaml *y, yaml_node_t *map, const char *key, int need)
{
    yaml_node_t *n = yget(y, map, key);
    const char *v = yscalar(n);
    if (!n && !need)
        return NULL;
    if (!v) {
        yfail(y, n ? n : map, "'%s' must be a string", key);
        return NULL;
    }
    return bf_strdup(v);
}

static int ybool(hc_yaml *y, yaml_node_t *map, const char *key, int *out)
{
    yaml_node_t *n = yget(y, map, key);
    const char *v = yscalar(n);
    *out = 0;
    if (!n)
        return 0;
    if (v && (!strcmp(v, "true") || !strcmp(v, "yes")))
        *out = 1;
    else if (!v || (strcmp(v, "false") && strcmp(v, "no")))
        return yfail(y, n, "'%s' must be true or false", key);
    return 0;
}

static const char *const DTYPES[] = {"float64", "float32", "int64", "int32",
                                     "string", NULL};

static int check_dtype(hc_yaml *y, yaml_node_t *n, const char *dt)
{
    for (int i = 0; DTYPES[i]; i++)
        if (dt && !strcmp(dt, DTYPES[i]))
            return 0;
    return yfail(y, n, "dtype '%s' is not one of float64 float32 int64 "
                 "int32 string", dt ? dt : "?");
}

static int load_attrs(hc_yaml *y, yaml_node_t *seq, hc_attr **out, size_t *n)
{
    static const char *const keys[] = {"name", "dtype", "units", "pattern",
                                       "value", "optional", "shape",
                                       "meaning", NULL};
    *out = NULL;
    *n = 0;
    if (!seq)
        return 0;
    if (seq->type != YAML_SEQUENCE_NODE)
        return yfail(y, seq, "expected a list of attributes%s", "");
    size_t k = (size_t)(seq->data.sequence.items.top -
                        seq->data.sequence.items.start);
    *out = bf_calloc(k ? k : 1, sizeof **out);
    for (size_t i = 0; i < k; i++) {
        yaml_node_t *m = yaml_document_get_node(
            &y->doc, seq->data.sequence.items.start[i]);
        hc_attr *a = &(*out)[i];
        *n = i + 1;
        if (ykeys(y, m, keys))
            return y->e->code;
        a->name = ystr(y, m, "name", 1);
        a->dtype = ystr(y, m, "dtype", 1);
        a->units = ystr(y, m, "units", 0);
        a->pattern = ystr(y, m, "pattern", 0);
        a->is_array = yget(y, m, "shape") != NULL;
        const char *v = yscalar(yget(y, m, "value"));
        if (v) {
            a->has_value = 1;
            a->value = strtoll(v, NULL, 10);
        }
        if (y->e->code || ybool(y, m, "optional", &a->optional) ||
            check_dtype(y, yget(y, m, "dtype"), a->dtype))
            return y->e->code;
    }
    return 0;
}

static int load_dsets(hc_yaml *y, yaml_node_t *seq, hc_stage *st)
{
    static const char *const keys[] = {"path", "producer", "shape", "dtype",
                                       "units", "scales", "optional",
                                       "meaning", NULL};
    if (!seq)
        return 0;
    if (seq->type != YAML_SEQUENCE_NODE)
        return yfail(y, seq, "'datasets' must be a list%s", "");
    size_t k = (size_t)(seq->data.sequence.items.top -
                        seq->data.sequence.items.start);
    st->dsets = bf_calloc(k ? k : 1, sizeof *st->dsets);
    for (size_t i = 0; i < k; i++) {
        yaml_node_t *m = yaml_document_get_node(
            &y->doc, seq->data.sequence.items.start[i]);
        hc_dset *d = &st->dsets[i];
        st->ndsets = i + 1;
        if (ykeys(y, m, keys))
            return y->e->code;
        d->path = ystr(y, m, "path", 1);
        d->dtype = ystr(y, m, "dtype", 1);
        d->units = ystr(y, m, "units", 0);
        if (y->e->code || ybool(y, m, "optional", &d->optional) ||
            check_dtype(y, yget(y, m, "dtype"), d->dtype))
            return y->e->code;
        size_t g = strlen(st->group);
        if (strncmp(d->path, st->group, g) || d->path[g] != '/')
            return yfail(y, m, "path %s is outside the stage's group",
                         d->path);
        if (strcmp(d->dtype, "string") && !d->units)
            return yfail(y, m, "numeric dataset %s needs units", d->path);
        yaml_node_t *sh = yget(y, m, "shape");
        if (!sh || sh->type != YAML_SEQUENCE_NODE)
            return yfail(y, sh ? sh : m, "%s: shape must be a list",
                         d->path);
        for (yaml_node_item_t *it = sh->data.sequence.items.start;
             it < sh->data.sequence.items.top; it++) {
            const char *v = yscalar(yaml_document_get_node(&y->doc, *it));
            if (!v || d->rank == HC_MAXDIM)
                return yfail(y, sh, "%s: bad shape", d->path);
            d->shape[d->rank++] = bf_strdup(v);
        }
        yaml_node_t *sc = yget(y, m, "scales");
        if (sc && sc->type != YAML_SEQUENCE_NODE)
            return yfail(y, sc, "%s: scales must be a list", d->path);
        for (yaml_node_item_t *it = sc ? sc->data.sequence.items.start : NULL;
             sc && it < sc->data.sequence.items.top; it++) {
            const char *v = yscalar(yaml_document_get_node(&y->doc, *it));
            if (d->nscales == d->rank)
                return yfail(y, sc, "%s: more scales than dimensions",
                             d->path);
            d->scales[d->nscales++] =
                v && strcmp(v, "~") && strcmp(v, "null") && *v
                    ? bf_strdup(v) : NULL;
        }
    }
    return 0;
}

/* Parse one schema file; session.yaml fills root/prov, others a stage. */
static int load_file(const char *path, hc_schema *s, int is_session,
                     bf_err *e)
{
    hc_yaml y;
    memset(&y, 0, sizeof y);
    y.file = path;
    y.e = e;
    yaml_parser_t parser;
    FILE *f = fopen(path, "rb");
    int rc = 0, have_doc = 0;
    if (!f)
        return bf_fail(e, BF_EX_NOINPUT, "%s: cannot open schema: %s", path,
                       strerror(errno));
    yaml_parser_initialize(&parser);
    yaml_parser_set_input_file(&parser, f);
    if (!yaml_parser_load(&parser, &y.doc)) {
        rc = bf_fail(e, BF_EX_USAGE, "%s:%zu:%zu: %s", path,
                     parser.problem_mark.line + 1,
                     parser.problem_mark.column + 1,
                     parser.problem ? parser.problem : "YAML error");
        goto done;
    }
    have_doc = 1;
    yaml_node_t *root = yaml_document_get_root_node(&y.doc);
    if (is_session) {
        static const char *const keys[] = {"schema_version", "root_attributes",
                                           "provenance_attributes", NULL};
        if (ykeys(&y, root, keys) ||
            load_attrs(&y, yget(&y, root, "root_attributes"), &s->root,
                       &s->nroot) ||
            load_attrs(&y, yget(&y, root, "provenance_attributes"), &s->prov,
                       &s->nprov))
            rc = e->code;
        goto done;
    }
    static const char *const keys[] = {"stage", "group", "meaning",
                                       "attributes", "datasets", NULL};
    s->stages = bf_realloc(s->stages, (s->nstages + 1) * sizeof *s->stages);
    hc_stage *st = &s->stages[s->nstages++];
    memset(st, 0, sizeof *st);
    st->file = bf_strdup(path);
    if (ykeys(&y, root, keys)) {
        rc = e->code;
        goto done;
    }
    st->stage = ystr(&y, root, "stage", 1);
    st->group = ystr(&y, root, "group", 1);
    if (e->code) {
        rc = e->code;
        goto done;
    }
    if (st->group[0] != '/' || strchr(st->group + 1, '/'))
        rc = yfail(&y, root, "group '%s' must be a top-level group (/name)",
                   st->group);
    if (!rc)
        rc = load_attrs(&y, yget(&y, root, "attributes"), &st->attrs,
                        &st->nattrs);
    if (!rc)
        rc = load_dsets(&y, yget(&y, root, "datasets"), st);
done:
    if (have_doc)
        yaml_document_delete(&y.doc);
    yaml_parser_delete(&parser);
    fclose(f);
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
    free(path);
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
        free(a[i].units);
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
            free(d->path);
            free(d->dtype);
            free(d->units);
        }
        free(st->dsets);
        free(st->file);
        free(st->stage);
        free(st->group);
    }
    free(s->stages);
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

/* A scalar string attribute's value into buf; 0, or -1 if not one. */
static int attr_text(hid_t a, char *buf, size_t n)
{
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a), mt = H5I_INVALID_HID;
    int rc = -1;
    buf[0] = '\0';
    if (t < 0 || sp < 0 || H5Tget_class(t) != H5T_STRING ||
        H5Sget_simple_extent_npoints(sp) != 1)
        goto done;
    if (H5Tis_variable_str(t) > 0) {
        char *v = NULL;
        mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
        if (H5Aread(a, mt, &v) >= 0) {
            snprintf(buf, n, "%s", v ? v : "");
            H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, &v);
            rc = 0;
        }
    } else {
        size_t len = H5Tget_size(t);
        char *v = bf_calloc(1, len + 1);
        mt = H5Tcopy(t);
        if (H5Aread(a, mt, v) >= 0) {
            snprintf(buf, n, "%s", v);
            rc = 0;
        }
        free(v);
    }
done:
    if (mt >= 0)
        H5Tclose(mt);
    if (sp >= 0)
        H5Sclose(sp);
    if (t >= 0)
        H5Tclose(t);
    return rc;
}

/* Check the declared attributes of obj (named `where` in messages) and
 * that it has no undeclared ones (`also` are declared too). */
static void check_attrs(hc_ctx *c, hid_t obj, const char *where,
                        const hc_attr *decl, size_t n, const hc_attr *also,
                        size_t nalso)
{
    for (size_t i = 0; i < n; i++) {
        const hc_attr *d = &decl[i];
        if (H5Aexists(obj, d->name) <= 0) {
            if (!d->optional)
                problem(c, where, "attribute '%s' is missing", d->name);
            continue;
        }
        hid_t a = H5Aopen(obj, d->name, H5P_DEFAULT);
        hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
        const char *dt = dtype_name(t);
        int rank = H5Sget_simple_extent_ndims(sp);
        char text[4096];
        if (strcmp(dt, d->dtype))
            problem(c, where, "attribute '%s' is %s, schema says %s", d->name,
                    dt, d->dtype);
        else if (d->is_array ? rank != 1 : H5Sget_simple_extent_npoints(sp) != 1)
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
                if (attr_text(a, text, sizeof text) < 0 ||
                    regexec(&re, text, 0, NULL, 0) != 0)
                    problem(c, where, "attribute '%s' = '%s' does not match "
                            "%s", d->name, text, d->pattern);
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
        char name[256];
        if (H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, name,
                               sizeof name, H5P_DEFAULT) < 0)
            continue;
        int known = 0;
        for (size_t j = 0; j < n && !known; j++)
            known = !strcmp(decl[j].name, name);
        for (size_t j = 0; j < nalso && !known; j++)
            known = !strcmp(also[j].name, name);
        if (!known)
            problem(c, where, "attribute '%s' is not in the schema", name);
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

/* Bind or check symbolic dimension `sym` in `scope`. */
static void bind_dim(hc_ctx *c, const char *path, int dim, const char *sym,
                     const char *scope, long long v)
{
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

static void check_dataset(hc_ctx *c, hid_t fid, const char *path,
                          hc_dset *d, const char *scope)
{
    hid_t ds = H5Dopen2(fid, path, H5P_DEFAULT);
    hid_t t = H5Dget_type(ds), sp = H5Dget_space(ds);
    hsize_t dims[H5S_MAX_RANK];
    int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
    const char *dt = dtype_name(t);
    d->matches++;
    c->ndatasets++;
    if (strcmp(dt, d->dtype))
        problem(c, path, "dtype is %s, schema says %s", dt, d->dtype);
    if (rank != d->rank) {
        problem(c, path, "rank %d, schema says %d (shape [%s%s%s%s])", rank,
                d->rank, d->shape[0] ? d->shape[0] : "",
                d->rank > 1 ? ", " : "", d->rank > 1 ? d->shape[1] : "",
                d->rank > 2 ? ", ..." : "");
    } else {
        for (int i = 0; i < rank; i++) {
            char *end;
            long long want = strtoll(d->shape[i], &end, 10);
            if (*end == '\0') {
                if ((long long)dims[i] != want)
                    problem(c, path, "dimension %d is %llu, schema says %lld",
                            i, (unsigned long long)dims[i], want);
            } else {
                bind_dim(c, path, i, d->shape[i], scope, (long long)dims[i]);
            }
        }
    }
    char units[256];
    int has_units = H5Aexists(ds, "units") > 0;
    hid_t ua = has_units ? H5Aopen(ds, "units", H5P_DEFAULT) : -1;
    if (d->units) {
        if (!has_units)
            problem(c, path, "no units attribute (schema says '%s')",
                    d->units);
        else if (attr_text(ua, units, sizeof units) < 0)
            problem(c, path, "units attribute is not a string");
        else if (strcmp(units, d->units))
            problem(c, path, "units '%s', schema says '%s'", units, d->units);
    }
    if (ua >= 0)
        H5Aclose(ua);
    for (int i = 0; i < d->nscales && rank == d->rank; i++) {
        if (!d->scales[i])
            continue;
        char sp_path[1024];
        const char *sl = strrchr(path, '/');
        snprintf(sp_path, sizeof sp_path, "%.*s/%s", (int)(sl - path), path,
                 d->scales[i]);
        hid_t sc = H5Lexists(fid, sp_path, H5P_DEFAULT) > 0
                       ? H5Dopen2(fid, sp_path, H5P_DEFAULT) : -1;
        if (sc < 0 || H5DSis_attached(ds, sc, (unsigned)i) <= 0)
            problem(c, path, "dimension %d has no dimension scale %s "
                    "attached", i, sp_path);
        if (sc >= 0)
            H5Dclose(sc);
    }
    H5Eclear2(H5E_DEFAULT);
    H5Sclose(sp);
    H5Tclose(t);
    H5Dclose(ds);
}

typedef struct hc_objs { size_t n; char **name; int *type; } hc_objs;

static herr_t collect(hid_t o, const char *name, const H5O_info_t *info,
                      void *data)
{
    hc_objs *l = data;
    (void)o;
    if (!strcmp(name, "."))
        return 0;
    l->name = bf_realloc(l->name, (l->n + 1) * sizeof *l->name);
    l->type = bf_realloc(l->type, (l->n + 1) * sizeof *l->type);
    l->name[l->n] = bf_strdup(name);
    l->type[l->n++] = (int)info->type;
    return 0;
}

static void check_group(hc_ctx *c, hid_t fid, const hc_schema *s,
                        hc_stage *st)
{
    hid_t g = H5Gopen2(fid, st->group, H5P_DEFAULT);
    hc_objs objs = {0, NULL, NULL};
    size_t na = s->nprov + st->nattrs;
    hc_attr *all = bf_calloc(na ? na : 1, sizeof *all);
    if (s->nprov)
        memcpy(all, s->prov, s->nprov * sizeof *all);
    if (st->nattrs)
        memcpy(all + s->nprov, st->attrs, st->nattrs * sizeof *all);
    check_attrs(c, g, st->group, all, na, NULL, 0);
    free(all);
    for (size_t i = 0; i < c->nbinds; i++) { /* symbols are per group */
        free(c->binds[i].key);
        free(c->binds[i].from);
    }
    c->nbinds = 0;
    H5Ovisit2(g, H5_INDEX_NAME, H5_ITER_INC, collect, &objs, H5O_INFO_BASIC);
    for (size_t i = 0; i < objs.n; i++) {
        char path[1024], scope[512];
        snprintf(path, sizeof path, "%s/%s", st->group, objs.name[i]);
        int found = 0;
        for (size_t j = 0; j < st->ndsets && !found; j++) {
            hc_dset *d = &st->dsets[j];
            if (objs.type[i] == H5O_TYPE_DATASET &&
                match(d->path, path, 0, scope, sizeof scope)) {
                check_dataset(c, fid, path, d, scope);
                found = 1;
            } else if (objs.type[i] == H5O_TYPE_GROUP &&
                       match(d->path, path, 1, NULL, 0)) {
                found = 1;
            }
        }
        if (!found)
            problem(c, path, "%s is not in the schema (%s)",
                    objs.type[i] == H5O_TYPE_GROUP ? "group" : "dataset",
                    st->file);
        free(objs.name[i]);
    }
    free(objs.name);
    free(objs.type);
    for (size_t j = 0; j < st->ndsets; j++)
        if (!st->dsets[j].optional && st->dsets[j].matches == 0)
            problem(c, st->dsets[j].path, "missing (required by %s)",
                    st->file);
    H5Gclose(g);
}

static herr_t collect_link(hid_t g, const char *name, const H5L_info_t *li,
                           void *data)
{
    hc_objs *l = data;
    H5O_info_t info;
    (void)li;
    int type = H5Oget_info_by_name2(g, name, &info, H5O_INFO_BASIC,
                                    H5P_DEFAULT) >= 0 ? (int)info.type : -1;
    l->name = bf_realloc(l->name, (l->n + 1) * sizeof *l->name);
    l->type = bf_realloc(l->type, (l->n + 1) * sizeof *l->type);
    l->name[l->n] = bf_strdup(name);
    l->type[l->n++] = type;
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
            free(v);
        } else if (!strcmp(d->dtype, "float64") && d->rank <= 3) {
            double *v = bf_calloc(total ? total : 1, sizeof *v);
            rc = ss_write(f, path, d->rank, dims, v, d->units, e);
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
            snprintf(sc, sizeof sc, "%.*s/%s",
                     (int)(strrchr(path, '/') - path), path, d->scales[k]);
            rc = ss_attach_scale(f, path, (unsigned)k, sc, d->scales[k], e);
        }
    }
    for (size_t i = 0; i < st->nattrs && rc == 0; i++) {
        const hc_attr *a = &st->attrs[i];
        if (!strcmp(a->dtype, "string"))
            rc = ss_write_attr_string(f, st->group, a->name, "example", e);
        else if (!strcmp(a->dtype, "float64"))
            rc = ss_write_attr_double(f, st->group, a->name, 1.0, e);
        else
            rc = bf_fail(e, BF_EX_SOFTWARE, "%s: attribute %s: --template "
                         "cannot write %s", st->file, a->name, a->dtype);
    }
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
            "usage: h5check [-q] SESSION.h5 [SCHEMA_DIR]\n"
            "       h5check --template OUT.h5 [SCHEMA_DIR]\n"
            "Check a bodyflight session file against the schema: every group\n"
            "and dataset declared, shapes, dtypes, units, dimension scales and\n"
            "provenance as schema/*.yaml say.  Exit 0 if it conforms, 65 if\n"
            "not.  SCHEMA_DIR defaults to $BF_SCHEMA_DIR or the schema/\n"
            "directory of this installation.  --template writes a small\n"
            "session (zeros, symbolic dimensions 5, 6, ...) following every\n"
            "stage schema: an example for readers of the file.\n");
}

int main(int argc, char **argv)
{
    hc_ctx c = {0};
    hc_schema s = {0};
    bf_err e;
    ss_file *sf = NULL;
    hid_t fid = H5I_INVALID_HID, fapl = H5I_INVALID_HID;
    const char *pos[2] = {NULL, NULL};
    int npos = 0, rc = 0, template = 0;
    char *dir = NULL;
    hc_objs top = {0, NULL, NULL};
    bf_err_clear(&e);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--version")) {
            printf("h5check (%s) %s\n", BF_NAME, BF_VERSION);
            return 0;
        }
        if (!strcmp(argv[i], "-q")) {
            c.quiet = 1;
        } else if (!strcmp(argv[i], "--template")) {
            template = 1;
        } else if (argv[i][0] == '-' || npos == 2) {
            fprintf(stderr, "h5check: unexpected argument '%s'\n", argv[i]);
            usage(stderr);
            return BF_EX_USAGE;
        } else {
            pos[npos++] = argv[i];
        }
    }
    if (npos < 1) {
        usage(stderr);
        return BF_EX_USAGE;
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
    check_attrs(&c, root, "/", s.root, s.nroot, NULL, 0);
    H5Literate(root, H5_INDEX_NAME, H5_ITER_INC, NULL, collect_link, &top);
    H5Gclose(root);
    for (size_t i = 0; i < top.n; i++) {
        char g[1024];
        snprintf(g, sizeof g, "/%s", top.name[i]);
        hc_stage *st = NULL;
        for (size_t j = 0; j < s.nstages && !st; j++)
            if (!strcmp(s.stages[j].group, g))
                st = &s.stages[j];
        if (top.type[i] != H5O_TYPE_GROUP)
            problem(&c, g, "top-level object is not a stage group");
        else if (!st)
            problem(&c, g, "no schema describes this group (looked in %s)",
                    dir);
        else
            check_group(&c, fid, &s, st);
        free(top.name[i]);
    }
    if (c.problems) {
        printf("%s: %d problem%s (schema %s)\n", c.session, c.problems,
               c.problems == 1 ? "" : "s", dir);
        rc = BF_EX_DATAERR;
    } else if (!c.quiet) {
        printf("%s: conforms to the schema (%zu group%s, %d datasets)\n",
               c.session, top.n, top.n == 1 ? "" : "s", c.ndatasets);
    }
done:
    free(top.name);
    free(top.type);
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
