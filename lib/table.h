/*
 * table.h - session datasets as one table of labelled columns (prefix
 * tbl_), for spreadsheets (CSV) and OpenSim storage files (lib/sto.h).
 *
 * Rows are the time axis: the dimension of a dataset that carries a
 * numeric 1-D dimension scale (its values become the first column, e.g.
 * /euler/time), else dimension 0: then the first column holds the labels
 * of dimension 0's string scale when it has one (/pca/pc: the DOF names,
 * column label the scale's name), else the row index (label "index",
 * units "1").  Every other dimension is flattened into
 * columns in C order, so /euler/angles (45 x N, scales dof_names and
 * time) gives N rows of 45 columns, /xsens/orientation (N x 23 x 4) 92.
 * Column labels join, with '.', the string dimension scale's entry of
 * each flattened dimension ("RightElbow.phi", "Pelvis.3") or the 1-based
 * index where a dimension has none; a dataset with a dimension without
 * labels is prefixed with its name ("attitude.1"), as is a dataset with no
 * other dimension ("yaw_rate").  Units: the dataset's `units` attribute
 * ("" when absent), the time column's from its scale.
 */
#ifndef BF_TABLE_H
#define BF_TABLE_H

#include <stddef.h>
#include <stdio.h>

#include "bf.h"
#include "session.h"

typedef struct tbl_col {
    char *label;
    char *units;
    char *source;        /* dataset it came from */
    char *description;   /* its `description` attribute, or NULL */
    double *v;           /* n_rows values */
} tbl_col;

typedef struct tbl {
    size_t n_rows, n_cols;
    tbl_col time;        /* the row axis (label "time", "index", ...) */
    char **row_labels;   /* n_rows labels of a string row axis (then
                            time.v is the row index), else NULL */
    tbl_col *cols;
} tbl;

/* Build the table of datasets dsets[0..n-1] of session s.  They must
 * share the row axis: the same number of rows, and the same time scale
 * (same values) where they have one.  Returns 0, or BF_EX_NOINPUT (a
 * missing dataset), BF_EX_DATAERR (not numeric, rank > 3, row axes that
 * differ: the message names the datasets).  Free with tbl_free (also on
 * error). */
int tbl_from_session(ss_file *s, const char *const *dsets, size_t n, tbl *t,
                     bf_err *e);

/* Release what t owns and clear it. */
void tbl_free(tbl *t);

/* Write t as CSV (RFC 4180, ',' separator, '\n' line ends): a header line
 * "time [s],Lumbar.phi [rad],..." (label, then the units in brackets when
 * known; fields with ',', '"' or a line break are quoted), then one line
 * per row, every value in the shortest form that reads back exactly
 * (txt_num).  Returns 0 or BF_EX_IOERR naming `what`. */
int tbl_write_csv(FILE *f, const tbl *t, const char *what, bf_err *e);

/* Write t as a BIDS tabular file (TSV): a header of the bare labels (the
 * units belong in the JSON sidecar), tabs and line breaks inside labels
 * become spaces, non-finite values "n/a", numbers as in tbl_write_csv. */
int tbl_write_tsv(FILE *f, const tbl *t, const char *what, bf_err *e);

#endif
