/*
 * txt.h - text files written for other programs (prefix txt_): numbers
 * that read back exactly, and outputs that appear whole or not at all.
 *
 * Numbers: txt_num gives the shortest of %.15g, %.16g and %.17g that
 * strtod reads back as the same double, so a value written and re-read is
 * bit-identical, and 0.1 stays "0.1".  Always the C locale's '.'.
 *
 * Atomic outputs: txt_out_begin makes a temporary sibling of the target
 * (".NAME.tmp.XXXXXX" in the same directory: same file system), the caller
 * writes into it (txt_out_path / txt_fopen), txt_out_commit fsyncs and
 * rename(2)s it onto the target.  txt_out_abort (also after a failed
 * commit) removes the temporary, recursively for a directory: a failed or
 * interrupted export leaves no half-written output under the target name.
 *
 * A directory target must not exist or be empty (rename(2) replaces an
 * empty directory); one that holds anything is BF_EX_CANTCREAT.  A file
 * target that exists is replaced only when `replace` is set.
 */
#ifndef BF_TXT_H
#define BF_TXT_H

#include <stdio.h>

#include "bf.h"

enum { TXT_NUM_MAX = 32 };

/* Shortest exact decimal form of v into buf (finite v: at most 24 chars;
 * non-finite: "nan", "inf", "-inf").  Returns buf. */
char *txt_num(char buf[TXT_NUM_MAX], double v);

/* fputs of txt_num(v). */
void txt_put_num(FILE *f, double v);

/* An output being written. */
typedef struct txt_out {
    char *target;   /* final path */
    char *tmp;      /* temporary sibling (NULL once committed/aborted) */
    int is_dir;
} txt_out;

/* Start an output at `target` (a directory when is_dir).  The parent
 * directory must exist (BF_EX_CANTCREAT otherwise).  Errors name the
 * target: an existing non-empty directory, an existing file without
 * `replace`, a file where a directory is wanted (and the reverse) are
 * BF_EX_CANTCREAT. */
int txt_out_begin(txt_out *o, const char *target, int is_dir, int replace,
                  bf_err *e);

/* Path of `rel` ("a/b.tsv"; "" = the output itself) inside the temporary
 * output, malloc'd (caller frees). */
char *txt_out_path(const txt_out *o, const char *rel);

/* Create the directories of `rel` (every component, "sub-01/motion")
 * inside a directory output.  Returns 0 or BF_EX_CANTCREAT. */
int txt_mkdirs(const txt_out *o, const char *rel, bf_err *e);

/* Open `rel` inside the output for writing ("" for a file output); *f is
 * closed with txt_fclose.  Returns 0 or BF_EX_CANTCREAT naming the file. */
int txt_fopen(const txt_out *o, const char *rel, FILE **f, bf_err *e);

/* fflush, fsync and fclose f, checking every write that went before
 * (ferror): BF_EX_IOERR naming `what` (the target) on failure.  f is
 * closed in every case; NULL is a no-op returning e's code. */
int txt_fclose(FILE *f, const char *what, bf_err *e);

/* Make the output appear under its target name (fsync of the directory
 * included).  Returns 0 or BF_EX_IOERR / BF_EX_CANTCREAT (the temporary
 * stays for txt_out_abort). */
int txt_out_commit(txt_out *o, bf_err *e);

/* Remove an uncommitted temporary output and release o.  Safe to call
 * after txt_out_commit (then it only releases) and on a zeroed o. */
void txt_out_abort(txt_out *o);

/* Remove a file or directory tree (no symlinks followed).  Returns 0 or
 * -1 (errno). */
int txt_remove_tree(const char *path);

#endif
