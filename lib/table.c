/* table.c - session datasets as a table of labelled columns (see table.h). */
#include "table.h"

#include <assert.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "txt.h"

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

static void col_free(tbl_col *c)
{
    free(c->label);
    free(c->units);
    free(c->source);
    free(c->description);
    free(c->v);
    memset(c, 0, sizeof *c);
}

void tbl_free(tbl *t)
{
    col_free(&t->time);
    ss_free_strings(t->row_labels, t->row_labels ? t->n_rows : 0);
    for (size_t i = 0; i < t->n_cols; i++)
        col_free(&t->cols[i]);
    free(t->cols);
    memset(t, 0, sizeof *t);
}

/* String attribute of obj, NULL when absent (malloc'd). */
static char *attr_of(ss_file *s, const char *obj, const char *name)
{
    char *u = NULL;
    bf_err tmp;
    bf_err_clear(&tmp);
    if (ss_read_attr_string(s, obj, name, &u, &tmp))
        return NULL;
    return u;
}

/* Units attribute of obj, "" when absent (malloc'd). */
static char *units_of(ss_file *s, const char *obj)
{
    char *u = attr_of(s, obj, "units");
    return u ? u : bf_strdup("");
}

/* One dataset: its dimensions, which one is the row axis, its labels. */
typedef struct dinfo {
    int rank;
    size_t dims[3];
    double *data;
    int row;                 /* row dimension */
    char *time_scale;        /* numeric scale of the row dim, or NULL */
    char **labels[3];        /* string scale entries per dim, or NULL */
    size_t n_labels[3];
    char *label_scale[3];    /* the string scales' paths */
} dinfo;

static void dinfo_free(dinfo *d)
{
    free(d->data);
    free(d->time_scale);
    for (int k = 0; k < 3; k++) {
        ss_free_strings(d->labels[k], d->n_labels[k]);
        free(d->label_scale[k]);
    }
    memset(d, 0, sizeof *d);
}

static int probe(ss_file *s, const char *dset, dinfo *d, bf_err *e)
{
    memset(d, 0, sizeof *d);
    if (ss_read(s, dset, &d->rank, d->dims, &d->data, e))
        return e->code;
    d->row = -1;
    for (int k = 0; k < d->rank; k++) {
        char *sc = NULL;
        if (ss_dim_scale(s, dset, (unsigned)k, &sc, e))
            return e->code;
        if (!sc)
            continue;
        bf_err tmp;
        bf_err_clear(&tmp);
        size_t n = 0;
        char **strs = NULL;
        if (!ss_read_strings(s, sc, &n, &strs, &tmp)) {
            if (n == d->dims[k]) {
                d->labels[k] = strs;
                d->n_labels[k] = n;
                d->label_scale[k] = sc;
            } else {
                ss_free_strings(strs, n);
                free(sc);
            }
        } else if (d->row < 0) {
            d->row = k;
            d->time_scale = sc;
        } else {
            free(sc);
        }
    }
    if (d->row < 0)
        d->row = 0;
    return 0;
}

/* Label of column c of dataset d (flattened non-row dims, C order). */
static char *col_label(const char *dset, const dinfo *d, size_t c)
{
    int other[3], no = 0, unlabelled = 0;
    for (int k = 0; k < d->rank; k++)
        if (k != d->row) {
            other[no++] = k;
            unlabelled |= !d->labels[k];
        }
    size_t idx[3], rem = c;
    assert(d->rank <= 3 && d->row >= 0 && d->row < (d->rank ? d->rank : 1));
    for (int j = no - 1; j >= 0; j--) {
        idx[j] = rem % d->dims[other[j]];
        rem /= d->dims[other[j]];
    }
    assert(rem == 0); /* c < the product of the other dims */
    size_t cap = 256;
    char *out = bf_malloc(cap);
    out[0] = '\0';
    if (unlabelled || no == 0)
        snprintf(out, cap, "%s", base_name(dset));
    for (int j = 0; j < no; j++) {
        char num[32];
        assert(!d->labels[other[j]] || idx[j] < d->n_labels[other[j]]);
        const char *part = d->labels[other[j]]
                               ? d->labels[other[j]][idx[j]]
                               : (snprintf(num, sizeof num, "%zu", idx[j] + 1),
                                  num);
        size_t need = strlen(out) + strlen(part) + 2;
        if (need > cap)
            out = bf_realloc(out, cap = need);
        if (*out)
            strcat(out, ".");
        strcat(out, part);
    }
    return out;
}

int tbl_from_session(ss_file *s, const char *const *dsets, size_t n, tbl *t,
                     bf_err *e)
{
    dinfo d;
    int rc = 0;
    memset(t, 0, sizeof *t);
    memset(&d, 0, sizeof d);
    const char *first = NULL;
    for (size_t i = 0; i < n; i++) {
        if ((rc = probe(s, dsets[i], &d, e)))
            goto done;
        size_t rows = d.dims[d.row], cols = 1;
        for (int k = 0; k < d.rank; k++)
            if (k != d.row)
                cols *= d.dims[k];
        if (i == 0) {
            first = dsets[i];
            t->n_rows = rows;
            t->time.v = bf_malloc((rows ? rows : 1) * sizeof(double));
            if (d.time_scale) {
                size_t r2, c2;
                double *tv = NULL;
                if ((rc = ss_read_matrix(s, d.time_scale, rows, 1, &r2, &c2,
                                         &tv, e)))
                    goto done;
                memcpy(t->time.v, tv, rows * sizeof(double));
                free(tv);
                t->time.label = bf_strdup(base_name(d.time_scale));
                t->time.units = units_of(s, d.time_scale);
                t->time.source = bf_strdup(d.time_scale);
            } else {
                for (size_t r = 0; r < rows; r++)
                    t->time.v[r] = (double)r;
                if (d.labels[d.row]) { /* a string axis: its labels */
                    t->row_labels = d.labels[d.row];
                    d.labels[d.row] = NULL;
                    d.n_labels[d.row] = 0;
                    t->time.label = bf_strdup(base_name(d.label_scale[d.row]));
                    t->time.units = bf_strdup("");
                    t->time.source = bf_strdup(d.label_scale[d.row]);
                } else {
                    t->time.label = bf_strdup("index");
                    t->time.units = bf_strdup("1");
                }
            }
        } else {
            if (rows != t->n_rows) {
                rc = bf_fail(e, BF_EX_DATAERR,
                             "%s: %s has %zu rows on its time axis, %s has "
                             "%zu: only datasets on the same time axis make "
                             "one table", ss_path(s), dsets[i], rows, first,
                             t->n_rows);
                goto done;
            }
            const char *ts = t->row_labels ? NULL : t->time.source;
            if (t->row_labels) {
                int same = d.labels[d.row] != NULL;
                for (size_t r = 0; same && r < rows; r++)
                    same = !strcmp(d.labels[d.row][r], t->row_labels[r]);
                if (!same) {
                    rc = bf_fail(e, BF_EX_DATAERR,
                                 "%s: %s and %s do not share their row "
                                 "labels (%s); export them to separate "
                                 "files", ss_path(s), first, dsets[i],
                                 t->time.source);
                    goto done;
                }
            } else if ((ts == NULL) != (d.time_scale == NULL) ||
                       (ts && strcmp(ts, d.time_scale) != 0)) {
                /* different scales: the same values will do */
                size_t r2, c2;
                double *tv = NULL;
                int same = 0;
                if (ts && d.time_scale &&
                    !ss_read_matrix(s, d.time_scale, rows, 1, &r2, &c2, &tv,
                                    e)) {
                    same = memcmp(tv, t->time.v, rows * sizeof(double)) == 0;
                    free(tv);
                }
                if (e->code)
                    goto done;
                if (!same) {
                    rc = bf_fail(e, BF_EX_DATAERR,
                                 "%s: %s and %s do not share a time axis "
                                 "(%s vs %s); export them to separate files",
                                 ss_path(s), first, dsets[i],
                                 ts ? ts : "none",
                                 d.time_scale ? d.time_scale : "none");
                    goto done;
                }
            }
        }
        /* strides of the row-major data */
        size_t stride[3] = {1, 1, 1}, total = 1;
        for (int k = d.rank - 2; k >= 0; k--)
            stride[k] = stride[k + 1] * d.dims[k + 1];
        for (int k = 0; k < d.rank; k++)
            total *= d.dims[k];
        int other[3], no = 0;
        for (int k = 0; k < d.rank; k++)
            if (k != d.row)
                other[no++] = k;
        char *units = units_of(s, dsets[i]);
        char *desc = attr_of(s, dsets[i], "description");
        t->cols = bf_realloc(t->cols, (t->n_cols + cols) * sizeof *t->cols);
        for (size_t c = 0; c < cols; c++) {
            tbl_col *col = &t->cols[t->n_cols + c];
            memset(col, 0, sizeof *col);
            col->label = col_label(dsets[i], &d, c);
            col->units = bf_strdup(units);
            col->source = bf_strdup(dsets[i]);
            col->description = desc ? bf_strdup(desc) : NULL;
            col->v = bf_malloc((rows ? rows : 1) * sizeof(double));
            size_t rem = c, off = 0;
            for (int j = no - 1; j >= 0; j--) {
                off += (rem % d.dims[other[j]]) * stride[other[j]];
                rem /= d.dims[other[j]];
            }
            assert(rows == 0 ||
                   off + (rows - 1) * stride[d.row] < total); /* in data */
            (void)total;
            for (size_t r = 0; r < rows; r++)
                col->v[r] = d.data[off + r * stride[d.row]];
        }
        t->n_cols += cols;
        free(units);
        free(desc);
        dinfo_free(&d);
    }
done:
    dinfo_free(&d);
    return rc;
}

/* One CSV field, quoted when it must be. */
static void put_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

static void put_header(FILE *f, const tbl_col *c)
{
    size_t n = strlen(c->label) + strlen(c->units) + 4;
    char *h = bf_malloc(n);
    if (*c->units)
        snprintf(h, n, "%s [%s]", c->label, c->units);
    else
        snprintf(h, n, "%s", c->label);
    put_field(f, h);
    free(h);
}

int tbl_write_csv(FILE *f, const tbl *t, const char *what, bf_err *e)
{
    put_header(f, &t->time);
    for (size_t c = 0; c < t->n_cols; c++) {
        fputc(',', f);
        put_header(f, &t->cols[c]);
    }
    fputc('\n', f);
    for (size_t r = 0; r < t->n_rows; r++) {
        if (t->row_labels)
            put_field(f, t->row_labels[r]);
        else
            txt_put_num(f, t->time.v[r]);
        for (size_t c = 0; c < t->n_cols; c++) {
            fputc(',', f);
            txt_put_num(f, t->cols[c].v[r]);
        }
        fputc('\n', f);
    }
    if (ferror(f)) /* errno: the failed write's (ENOSPC, EFBIG, ...) */
        return bf_fail(e, BF_EX_IOERR, "%s: write failed: %s", what,
                       strerror(errno));
    return 0;
}

/* A TSV field: tabs and line breaks become spaces. */
static void put_tsv(FILE *f, const char *s)
{
    for (; *s; s++)
        fputc(*s == '\t' || *s == '\r' || *s == '\n' ? ' ' : *s, f);
}

static void put_tsv_num(FILE *f, double v)
{
    if (v != v || v - v != 0)
        fputs("n/a", f);
    else
        txt_put_num(f, v);
}

int tbl_write_tsv(FILE *f, const tbl *t, const char *what, bf_err *e)
{
    put_tsv(f, t->time.label);
    for (size_t c = 0; c < t->n_cols; c++) {
        fputc('\t', f);
        put_tsv(f, t->cols[c].label);
    }
    fputc('\n', f);
    for (size_t r = 0; r < t->n_rows; r++) {
        if (t->row_labels)
            put_tsv(f, t->row_labels[r]);
        else
            put_tsv_num(f, t->time.v[r]);
        for (size_t c = 0; c < t->n_cols; c++) {
            fputc('\t', f);
            put_tsv_num(f, t->cols[c].v[r]);
        }
        fputc('\n', f);
    }
    if (ferror(f)) /* errno: the failed write's (ENOSPC, EFBIG, ...) */
        return bf_fail(e, BF_EX_IOERR, "%s: write failed: %s", what,
                       strerror(errno));
    return 0;
}
