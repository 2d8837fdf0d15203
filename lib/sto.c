/* sto.c - OpenSim storage files (see sto.h). */
#include "sto.h"

#include <errno.h>
#include <string.h>

#include "txt.h"

static int bad_label(const char *s)
{
    return !*s || strpbrk(s, " \t\r\n") != NULL;
}

int sto_write(FILE *f, const char *name, const tbl *t, double scale,
              int in_degrees, const char *const *comments, size_t n_comments,
              const char *what, bf_err *e)
{
    if (strpbrk(name, "=\r\n"))
        return bf_fail(e, BF_EX_SOFTWARE, "sto_write: bad name '%s'", name);
    for (size_t i = 0; i < n_comments; i++)
        if (strpbrk(comments[i], "=\r\n"))
            return bf_fail(e, BF_EX_SOFTWARE,
                           "sto_write: a header comment holds '=' or a line "
                           "break (OpenSim would read it as metadata): %s",
                           comments[i]);
    if (bad_label(t->time.label))
        return bf_fail(e, BF_EX_SOFTWARE, "sto_write: bad time label");
    for (size_t c = 0; c < t->n_cols; c++)
        if (bad_label(t->cols[c].label))
            return bf_fail(e, BF_EX_SOFTWARE,
                           "sto_write: column label '%s' is empty or holds "
                           "white space", t->cols[c].label);
    fprintf(f, "%s\nversion=1\nnRows=%zu\nnColumns=%zu\ninDegrees=%s\n", name,
            t->n_rows, t->n_cols + 1, in_degrees ? "yes" : "no");
    for (size_t i = 0; i < n_comments; i++)
        fprintf(f, "%s\n", comments[i]);
    fputs("endheader\ntime", f);
    for (size_t c = 0; c < t->n_cols; c++)
        fprintf(f, "\t%s", t->cols[c].label);
    fputc('\n', f);
    for (size_t r = 0; r < t->n_rows; r++) {
        txt_put_num(f, t->time.v[r]);
        for (size_t c = 0; c < t->n_cols; c++) {
            fputc('\t', f);
            txt_put_num(f, t->cols[c].v[r] * scale);
        }
        fputc('\n', f);
    }
    if (ferror(f)) /* errno: the failed write's (ENOSPC, EFBIG, ...) */
        return bf_fail(e, BF_EX_IOERR, "%s: write failed: %s", what,
                       strerror(errno));
    return 0;
}
