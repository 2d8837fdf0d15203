/*
 * bfq - query helper for pipeline.sh and the plot scripts.
 *
 *   bfq get CONFIG KEY [DEFAULT]     print a scalar of a YAML config
 *                                    (dotted KEY; relative paths are NOT
 *                                    resolved: use `path`)
 *   bfq path CONFIG KEY [DEFAULT]    the same, resolved against the
 *                                    config's directory
 *   bfq keys CONFIG KEY              the keys of a mapping, one a line
 *   bfq kind CONFIG KEY              absent, scalar, seq, map or null
 *   bfq list CONFIG KEY              the items of a sequence, one a line
 *   bfq name CONFIG                  the session name (top-level `name`, else
 *                                    the file's base name), checked against
 *                                    the name rule of bf.h: exit 64 naming
 *                                    the key when it breaks it
 *   bfq stages                       the stage registry (lib/stages.h), a
 *                                    line a stage, tab-separated: NAME
 *                                    SECTION KIND ORDER READS WRITES
 *                                    FIGURES ("-" when empty); pipeline.sh
 *                                    and plots/draw.sh read it
 *   bfq dump SESSION SPEC...         datasets as whitespace columns
 *   bfq attr SESSION OBJECT NAME     print an attribute
 *   bfq has SESSION OBJECT           exit 0 if the object exists, else 1
 *   bfq ls SESSION GROUP             names directly under GROUP ("/" for
 *                                    the top level), sorted, one a line;
 *                                    a name that breaks the name rule of
 *                                    bf.h (from a file not written by
 *                                    bodyflight) is left out, with a note
 *                                    on stderr, so scripts only ever see
 *                                    names that are safe as file names
 *   bfq strings SESSION DSET         a 1-D string dataset (DOF or channel
 *                                    names), one string a line; a line
 *                                    break or tab inside a string prints
 *                                    as a space
 *
 * dump SPECs: DSET (1-D: one column; 2-D: printed as stored, a line per
 * row), DSET:T (2-D transposed: a line per column), DSET:rowK and
 * DSET:colK (one row / column of a 2-D dataset as a column, 0-based).
 * Columns of several SPECs are pasted side by side and must have the same
 * length.  Numbers print with %.9g.  Exit codes as the stages (design.md).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "cli.h"
#include "config.h"
#include "session.h"
#include "stages.h"

typedef struct column_set {
    size_t n_rows;       /* lines to print */
    size_t n_cols;       /* columns in total */
    double **cols;       /* n_cols arrays of n_rows values (owned) */
} column_set;

static int usage(void)
{
    fputs("usage: bfq get|path CONFIG KEY [DEFAULT] | keys|kind|list CONFIG KEY |\n"
          "       name CONFIG | stages |\n"
          "       dump SESSION SPEC... | attr SESSION OBJECT NAME | has SESSION OBJECT |\n"
          "       ls SESSION GROUP | strings SESSION DSET\n",
          stderr);
    return BF_EX_USAGE;
}

/* Walk a dotted key down from the root; returns the parent section and
 * sets *leaf to the last component (points into buf). */
static cfg_sec *walk(cfg_doc *d, char *buf, const char **leaf)
{
    cfg_sec *s = cfg_root(d);
    char *p = buf, *dot;
    while ((dot = strchr(p, '.')) != NULL) {
        *dot = '\0';
        s = cfg_sub(s, p, "");
        p = dot + 1;
    }
    *leaf = p;
    return s;
}

static int cmd_name(int argc, char **argv, bf_err *e)
{
    cfg_doc *d = NULL;
    char *name = NULL;
    int rc;
    if (argc != 1)
        return usage();
    if ((rc = cfg_load(argv[0], &d, e)) == 0 &&
        (rc = cli_session_name(d, argv[0], &name, e)) == 0)
        printf("%s\n", name);
    free(name);
    cfg_free(d);
    return rc;
}

static int cmd_config(const char *cmd, int argc, char **argv, bf_err *e)
{
    cfg_doc *d = NULL;
    char key[512];
    const char *leaf, *val = NULL;
    int rc;
    if (argc < 2 || argc > 3)
        return usage();
    if ((rc = cfg_load(argv[0], &d, e)) != 0)
        goto done;
    snprintf(key, sizeof key, "%s", argv[1]);
    cfg_sec *s = walk(d, key, &leaf);
    if (strcmp(cmd, "kind") == 0) {
        static const char *const kinds[] = {"absent", "scalar", "seq", "map", "null"};
        printf("%s\n", kinds[cfg_kind(s, leaf)]);
        rc = 0;
        goto done;
    }
    if (strcmp(cmd, "keys") == 0 || strcmp(cmd, "list") == 0) {
        if (strcmp(cmd, "keys") == 0) {
            cfg_sec *m = cfg_sub(s, leaf, "");
            int n = cfg_map_size(m, e);
            for (int i = 0; i < n; i++)
                printf("%s\n", cfg_map_key(m, (size_t)i));
            rc = n < 0 ? e->code : 0;
        } else {
            int n = cfg_seq_size(s, leaf, e);
            for (int i = 0; i < n && e->code == 0; i++)
                if (cfg_seq_scalar(s, leaf, (size_t)i, &val, e) == 0)
                    printf("%s\n", val);
            rc = e->code;
        }
        goto done;
    }
    const char *def = argc == 3 ? argv[2] : NULL;
    if (strcmp(cmd, "path") == 0)
        rc = cfg_path(s, leaf, def, "", &val, e);
    else
        rc = cfg_string(s, leaf, def, "", &val, e);
    if (rc == 0 && val == NULL)
        rc = bf_fail(e, BF_EX_USAGE, "%s: key '%s' is not set", argv[0], argv[1]);
    if (rc == 0)
        printf("%s\n", val);
done:
    cfg_free(d);
    return rc;
}

/* Parse "DSET", "DSET:T", "DSET:rowK", "DSET:colK" and append its columns. */
static int add_spec(ss_file *s, const char *spec, column_set *cs, bf_err *e)
{
    char name[512];
    const char *colon = strrchr(spec, ':');
    const char *sel = NULL;
    size_t rows, cols, nr, nc;
    double *data = NULL;
    int rc;
    snprintf(name, sizeof name, "%s", spec);
    if (colon && (strcmp(colon, ":T") == 0 || strncmp(colon, ":row", 4) == 0 ||
                  strncmp(colon, ":col", 4) == 0)) {
        name[colon - spec] = '\0';
        sel = colon + 1;
    }
    if ((rc = ss_read_matrix(s, name, 0, 0, &rows, &cols, &data, e)) != 0)
        return rc;
    /* decide the printed shape: nr lines of nc columns, element (i, j) */
    int mode = 0; /* 0 as stored, 1 transposed, 2 row k, 3 col k */
    size_t k = 0;
    if (sel && sel[0] == 'T')
        mode = 1;
    else if (sel) {
        char *end;
        errno = 0;
        unsigned long v = strtoul(sel + 3, &end, 10);
        if (errno || *end || end == sel + 3) {
            rc = bf_fail(e, BF_EX_USAGE, "bad selector '%s' in '%s'", sel, spec);
            goto done;
        }
        k = v;
        mode = sel[0] == 'r' ? 2 : 3;
        if ((mode == 2 && k >= rows) || (mode == 3 && k >= cols)) {
            rc = bf_fail(e, BF_EX_USAGE, "%s: %s out of range (%zu x %zu)",
                         name, sel, rows, cols);
            goto done;
        }
    }
    nr = mode == 0 ? rows : mode == 1 ? cols : mode == 2 ? cols : rows;
    nc = mode == 0 ? cols : mode == 1 ? rows : 1;
    if (cs->n_cols > 0 && nr != cs->n_rows) {
        rc = bf_fail(e, BF_EX_USAGE, "%s has %zu lines, earlier columns %zu",
                     spec, nr, cs->n_rows);
        goto done;
    }
    cs->n_rows = nr;
    cs->cols = bf_realloc(cs->cols, (cs->n_cols + nc) * sizeof *cs->cols);
    for (size_t j = 0; j < nc; j++) {
        double *c = bf_malloc(nr * sizeof *c);
        for (size_t i = 0; i < nr; i++) {
            switch (mode) {
            case 0: c[i] = data[i * cols + j]; break;
            case 1: c[i] = data[j * cols + i]; break;
            case 2: c[i] = data[k * cols + i]; break;
            default: c[i] = data[i * cols + k]; break;
            }
        }
        cs->cols[cs->n_cols++] = c;
    }
done:
    free(data);
    return rc;
}

static int cmd_session(const char *cmd, int argc, char **argv, bf_err *e)
{
    ss_file *s = NULL;
    column_set cs = {0, 0, NULL};
    char *str = NULL;
    int rc;
    if (argc < 2)
        return usage();
    if ((rc = ss_open_read(argv[0], &s, e)) != 0)
        return rc;
    if (strcmp(cmd, "has") == 0) {
        rc = ss_exists(s, argv[1]) ? 0 : 1;
    } else if (strcmp(cmd, "ls") == 0) {
        size_t n = 0;
        char **names = NULL;
        if (argc != 2)
            rc = usage();
        else if ((rc = ss_list_children(s, argv[1], &n, &names, e)) == 0)
            for (size_t i = 0; i < n; i++) {
                if (bf_name_ok(names[i]))
                    printf("%s\n", names[i]);
                else
                    fprintf(stderr, "bfq: %s: %s: an entry whose name is "
                            "not %s is left out\n", argv[0], argv[1],
                            BF_NAME_RULE);
            }
        ss_free_strings(names, n);
    } else if (strcmp(cmd, "strings") == 0) {
        size_t n = 0;
        char **strs = NULL;
        if (argc != 2)
            rc = usage();
        else if ((rc = ss_read_strings(s, argv[1], &n, &strs, e)) == 0)
            for (size_t i = 0; i < n; i++) {
                for (char *c = strs[i]; *c; c++)
                    if (*c == '\n' || *c == '\r' || *c == '\t')
                        *c = ' ';
                printf("%s\n", strs[i]);
            }
        ss_free_strings(strs, n);
    } else if (strcmp(cmd, "attr") == 0) {
        double v;
        if (argc != 3) {
            rc = usage();
        } else if (ss_read_attr_string(s, argv[1], argv[2], &str, e) == 0) {
            printf("%s\n", str);
        } else {
            bf_err e2;
            bf_err_clear(&e2);
            if (ss_read_attr_double(s, argv[1], argv[2], &v, &e2) == 0) {
                bf_err_clear(e);
                printf("%.17g\n", v);
            }
            rc = e->code;
        }
    } else {
        for (int i = 1; i < argc && rc == 0; i++)
            rc = add_spec(s, argv[i], &cs, e);
        for (size_t i = 0; rc == 0 && i < cs.n_rows; i++)
            for (size_t j = 0; j < cs.n_cols; j++)
                printf(j + 1 < cs.n_cols ? "%.9g " : "%.9g\n", cs.cols[j][i]);
    }
    for (size_t j = 0; j < cs.n_cols; j++)
        free(cs.cols[j]);
    free(cs.cols);
    free(str);
    ss_close(s);
    return rc;
}

int main(int argc, char **argv)
{
    bf_err e;
    int rc;
    bf_err_clear(&e);
    if (argc == 2 && !strcmp(argv[1], "stages")) {
        if (stg_print(stdout)) {
            fprintf(stderr, "bfq: stages: cannot write the table to "
                            "stdout\n");
            return BF_EX_IOERR;
        }
        return 0;
    }
    if (argc < 3)
        return usage();
    const char *cmd = argv[1];
    if (!strcmp(cmd, "name"))
        rc = cmd_name(argc - 2, argv + 2, &e);
    else if (!strcmp(cmd, "get") || !strcmp(cmd, "path") || !strcmp(cmd, "keys") || !strcmp(cmd, "kind") ||
        !strcmp(cmd, "list"))
        rc = cmd_config(cmd, argc - 2, argv + 2, &e);
    else if (!strcmp(cmd, "dump") || !strcmp(cmd, "attr") || !strcmp(cmd, "has") ||
             !strcmp(cmd, "ls") || !strcmp(cmd, "strings"))
        rc = cmd_session(cmd, argc - 2, argv + 2, &e);
    else
        return usage();
    if (e.code)
        fprintf(stderr, "bfq: %s\n", e.msg);
    return rc;
}
