/*
 * session.h - the session file (prefix ss_): one HDF5 file per recorded
 * session, conventions of design.md "The session file".
 *
 * A stage works in a transaction:
 *
 *     ss_file *s;
 *     if (ss_begin(path, "pca", SS_CREATE_NO, &s, &e)) ...  // locks, opens
 *     ss_read_matrix(s, "/euler/angles", ...)                // reads inputs
 *     ss_write_matrix(s, "/pca/pc", ...)                     // stages output
 *     ss_provenance(s, &prov, &e)                            // complete = 1
 *     ss_commit(s, &e)                                       // atomic
 *     ss_close(s)                                            // always
 *
 * Reads see the file as it was when the transaction began.  Writes go to
 * a new file beside the session (".NAME.h5.XXXXXX.tmp"), made one of two
 * ways:
 *   - copied in place: the session's bytes are copied (a reflink where the
 *     filesystem shares blocks, as XFS and btrfs do: no data is copied;
 *     else copy_file_range(2), in the kernel), the stage's old group is
 *     deleted from the copy and the stage writes its group afresh; the
 *     file tracks its free space persistently (HDF5 1.10 format), so the
 *     space of the old group is reused and reruns do not grow the file.
 *     Chosen for sessions of 4 MiB and more whose free space is under a
 *     quarter of the file and whose stage group is under half of it;
 *   - rewritten: every top-level group of the old file except the stage's
 *     own is copied into a fresh file (HDF5 object copies).  For small
 *     files, files of older versions (which do not track free space: the
 *     rewrite converts them), and every 16th commit (root attribute
 *     in_place_commits counts the others): HDF5 never reclaims the
 *     variable-length strings of deleted objects, the rewrite drops them.
 *   BF_COMMIT=copy or BF_COMMIT=rewrite in the environment forces one
 *   (copy still rewrites every 16th commit and files that do not track
 *   their free space); for diagnostics and benchmarks.
 * The new file is made on the stage's first write (or at ss_commit): a
 * stage that finds itself up to date (ss_up_to_date) and writes nothing
 * copies nothing.
 * ss_commit flushes, fsyncs and rename(2)s the new file over the session:
 * a stage that fails, is killed (even SIGKILL) or fills the disk leaves
 * the old file exactly as it was.  ss_close without ss_commit discards the
 * new file.  Copied groups keep their attributes and dimension scales
 * (re-attached in the new file); a stage may attach scales only within
 * its own group.  A temp file left by a killed writer is removed by the
 * next writer.
 * Creating a session is atomic too: the file appears (link(2)) only when
 * the creating transaction commits; a failed first stage leaves no file.
 *
 * Full disk: the new file is written through sfd.h, a file driver that
 * keeps write errors away from libhdf5 (which crashes on them); a full
 * file system (ENOSPC), the file size limit (EFBIG, `ulimit -f`) or any
 * other write error anywhere in the transaction fails it with
 * BF_EX_IOERR and a message naming the session and the cause; the new
 * file is removed and the session stays byte-identical.
 *
 * Links: a session path that is a symbolic link (or a chain of them) is
 * resolved once, when the transaction begins: the target is locked, the
 * new file is made in the target's directory and renamed over the
 * target, so the link stays a link and the target gets the new content
 * (a dangling link names the file to create).  A hard link is a second
 * name of the same inode: the commit replaces only the name the session
 * was opened with (rename(2) gives it a new inode); other hard links keep
 * the old content.  Use symbolic links to give a session two names.
 *
 * Locking: ss_begin takes an exclusive flock(2) on the session file (and
 * re-checks, after locking, that the path still names the locked inode);
 * a second writer waits up to `wait_s` seconds, then fails with a message
 * naming the file.  Readers (ss_open_read) take a shared lock.  The locks
 * are compatible with HDF5's own (h5py, HDFView hold flock(2) while a file
 * is open): a session open for writing elsewhere is not replaced under it.
 * HDF5's own locking is off for the handles opened here.
 *
 * Writes are only allowed inside the transaction's own group ("/pca/...").
 * Every numeric dataset gets a `units` attribute.  Object timestamps are
 * not stored, so the same runs give identical bytes.  Datasets above
 * 64 KiB are chunked with shuffle + deflate; their chunks are compressed
 * by worker threads (lib/zpool.h) and stored with direct chunk writes.
 *
 * Root attributes: schema_version (int), software ("bodyflight 0.3.0"),
 * created (UTC, "2024-05-01T12:00:00Z"), history (a 1-D array of
 * variable-length strings, one line per committed stage run, oldest first;
 * only the last SS_HISTORY_MAX lines are kept so reruns cannot grow the
 * file without bound).  With SOURCE_DATE_EPOCH set in the environment,
 * that time is used for `created` and history lines (reproducible files);
 * a value that is not whole seconds from 0 to 253402300799 (year 9999)
 * makes ss_begin fail with BF_EX_USAGE.  String attributes are scalar
 * variable-length UTF-8 strings; attribute names and object paths of any
 * length are copied exactly.
 *
 * Declared sizes: a dataset whose declared extent exceeds
 * BF_WORK_MAX_BYTES (bf.h; e.g. 45 x 2^62, a damaged or hostile file) is
 * refused with BF_EX_DATAERR naming it and its shape, before anything is
 * read, allocated or hashed.
 *
 * HDF5's automatic error printing is switched off by ss_open_read and
 * ss_begin; HDF5 errors come back as bf_err messages naming the file and
 * dataset.
 */
#ifndef BF_SESSION_H
#define BF_SESSION_H

#include <stddef.h>
#include <stdint.h>

#include "bf.h"

typedef struct ss_file ss_file;

enum ss_create { SS_CREATE_NO = 0, SS_CREATE_YES = 1 };

#define SS_HISTORY_MAX 500  /* history lines kept (oldest dropped) */
#define SS_READ_WAIT_S 30.0 /* ss_open_read's wait for a shared lock */

/* Open an existing session read-only (shared lock).  Returns 0 or
 * BF_EX_NOINPUT (missing), BF_EX_DATAERR (not HDF5, or incompatible
 * schema_version), BF_EX_IOERR. */
int ss_open_read(const char *path, ss_file **out, bf_err *e);
/* Same, waiting at most wait_s seconds for the shared lock (ss_open_read
 * waits SS_READ_WAIT_S); a timeout is BF_EX_IOERR naming the file. */
int ss_open_read_wait(const char *path, double wait_s, ss_file **out,
                      bf_err *e);

/* Begin a write transaction for `stage` (its group is "/<stage>").
 * With SS_CREATE_YES a missing session is created (root attributes
 * schema_version, software, created); otherwise a missing file is
 * BF_EX_NOINPUT.  wait_s: seconds to wait for the lock (0 = fail at once). */
int ss_begin(const char *path, const char *stage, enum ss_create create,
             double wait_s, ss_file **out, bf_err *e);

/* Commit the transaction atomically and append one `history` line
 * ("<UTC time> <stage> <version> <command line>").  After success the
 * session holds the new content; s stays valid only for ss_close. */
int ss_commit(ss_file *s, const char *command_line, bf_err *e);

/* Release everything; discards an uncommitted transaction.  NULL ok. */
void ss_close(ss_file *s);

/* Path the session was opened with. */
const char *ss_path(const ss_file *s);

/* Damage.  libhdf5 crashes on some damaged metadata, so before this
 * process touches a part of a session with HDF5, a child process reads
 * its metadata (h5probe.h): the root when the session is opened, every
 * top-level group too when a transaction begins (it copies them all), and
 * for a reader each group when it first uses it (a fork each: use a
 * session from one thread, and open it before starting threads; the
 * child never writes).  Damage in the superblock, the root group or
 * the root attributes: opening fails with BF_EX_DATAERR.  A damaged
 * group: NULL is returned here for an intact group ("sim" or "/sim"),
 * else what is wrong; every read of it fails with BF_EX_DATAERR naming
 * the group and the stage that rewrites it (ss_exists says 1), and a
 * stage's own damaged group is never up to date.  A write transaction
 * leaves damaged groups other than its own out of the new file (their
 * stage writes them again) and, when it commits, keeps the old file as
 * PATH.damaged (or PATH.damaged.N: a hard link, no copy), so damage in
 * one group never blocks the other stages and nothing readable is
 * thrown away. */
const char *ss_damage(ss_file *s, const char *group);

/* What the transaction has to tell the user (damaged groups left out,
 * where the damaged file is kept), lines joined by '\n'; "" if nothing.
 * Valid until ss_close. */
const char *ss_notes(const ss_file *s);

/* --- reading (inputs: the file as it was) --------------------------- */

/* 1 if the object (group or dataset) exists, else 0. */
int ss_exists(ss_file *s, const char *obj);

/* Read a numeric dataset of rank <= 3 as doubles.  dims[0..rank-1] are
 * filled (unused dims = 1); *data is malloc'd, caller frees.  A packed
 * dataset (integers with a `decimals` attribute, see ss_stream_begin)
 * reads as its values, exactly the doubles strtod gives for the decimal
 * numbers.  Errors name the file and dataset: missing = BF_EX_NOINPUT,
 * wrong rank = DATAERR. */
int ss_read(ss_file *s, const char *dset, int *rank, size_t dims[3],
            double **data, bf_err *e);

/* Read a 2-D dataset (rows x cols, row-major).  A 1-D dataset of length n
 * reads as n x 1.  expect_rows/expect_cols: required size, 0 = any. */
int ss_read_matrix(ss_file *s, const char *dset, size_t expect_rows,
                   size_t expect_cols, size_t *rows, size_t *cols,
                   double **data, bf_err *e);

/* ss_read_matrix for inputs that must be finite (poses, patterns,
 * control signals, times): a NaN or infinity anywhere is BF_EX_DATAERR
 * naming the dataset, the element (row, column) and the stage that
 * writes it, instead of surfacing later as a diverged simulation. */
int ss_read_matrix_finite(ss_file *s, const char *dset, size_t expect_rows,
                          size_t expect_cols, size_t *rows, size_t *cols,
                          double **data, bf_err *e);
/* ss_read with the same check. */
int ss_read_finite(ss_file *s, const char *dset, int *rank, size_t dims[3],
                   double **data, bf_err *e);

/* Read a 1-D string dataset: *strs is a malloc'd array of n malloc'd
 * strings; free with ss_free_strings. */
int ss_read_strings(ss_file *s, const char *dset, size_t *n, char ***strs,
                    bf_err *e);
void ss_free_strings(char **strs, size_t n);

/* Read a 1-D integer dataset (as written by ss_write_ints): *data is a
 * malloc'd array of *n values, caller frees.  A float dataset is DATAERR. */
int ss_read_ints(ss_file *s, const char *dset, size_t *n, long long **data,
                 bf_err *e);

/* Names of the top-level groups ("xsens", "euler", ...), sorted; free with
 * ss_free_strings. */
int ss_list_groups(ss_file *s, size_t *n, char ***names, bf_err *e);

/* Names of the links directly under `group` ("/sim" -> "a", "b"; groups
 * and datasets alike), sorted (strcmp); free with ss_free_strings.  An
 * empty group gives n = 0.  Missing group = BF_EX_NOINPUT, an object that
 * is not a group = BF_EX_DATAERR. */
int ss_list_children(ss_file *s, const char *group, size_t *n, char ***names,
                     bf_err *e);

/* Read a string / double attribute of an object ("/" for root).  A string
 * array attribute (history) reads as its lines joined by '\n'.  *value is
 * malloc'd, caller frees.  Missing object or attribute = BF_EX_NOINPUT. */
int ss_read_attr_string(ss_file *s, const char *obj, const char *name,
                        char **value, bf_err *e);
int ss_read_attr_double(ss_file *s, const char *obj, const char *name,
                        double *value, bf_err *e);

/* Path of the dimension scale attached to dimension `dim` of dataset
 * `dset` (the first one, as h5py's dims[dim][0]), e.g. "/euler/time";
 * *scale = NULL when none is attached (or dim >= rank).  *scale is
 * malloc'd, caller frees.  Missing dataset = BF_EX_NOINPUT. */
int ss_dim_scale(ss_file *s, const char *dset, unsigned dim, char **scale,
                 bf_err *e);

/* --- writing (inside the transaction's group only) ------------------- */

/* Write a numeric dataset of rank 1..3 (row-major doubles) with a `units`
 * attribute ("rad", "rad/s", "m", "s", "1", ...).  Intermediate groups are
 * created.  Large datasets are chunked and deflate-compressed. */
int ss_write(ss_file *s, const char *dset, int rank, const size_t dims[],
             const double *data, const char *units, bf_err *e);
/* Shorthands: 1-D of length n; 2-D rows x cols. */
int ss_write_vector(ss_file *s, const char *dset, size_t n,
                    const double *data, const char *units, bf_err *e);
int ss_write_matrix(ss_file *s, const char *dset, size_t rows, size_t cols,
                    const double *data, const char *units, bf_err *e);
/* The same stored as float32 (each value rounded to the nearest IEEE
 * single: relative error <= 2^-24, e.g. <= 2.4e-7 rad for an angle under
 * 4 rad): for full-rate derived data whose schema says that precision is
 * enough (finer than what it is derived from); half the size.  Reads give
 * doubles as always. */
int ss_write_f32(ss_file *s, const char *dset, int rank, const size_t dims[],
                 const double *data, const char *units, bf_err *e);
int ss_write_matrix_f32(ss_file *s, const char *dset, size_t rows,
                        size_t cols, const double *data, const char *units,
                        bf_err *e);
/* Write a 1-D variable-length string dataset. */
int ss_write_strings(ss_file *s, const char *dset, size_t n,
                     const char *const *strs, bf_err *e);
/* Write a 1-D integer dataset (counts, indices), int64, units "1". */
int ss_write_ints(ss_file *s, const char *dset, size_t n,
                  const long long *data, bf_err *e);
/* Attributes on an object of the transaction's group: the group itself
 * ("/pca", created if needed) or an object already written. */
int ss_write_attr_string(ss_file *s, const char *obj, const char *name,
                         const char *value, bf_err *e);
int ss_write_attr_double(ss_file *s, const char *obj, const char *name,
                         double value, bf_err *e);

/* Make `scale` (a 1-D dataset of the same group, e.g. /euler/time or
 * /euler/dof_names) a dimension scale named `label` and attach it to
 * dimension `dim` of `dset`. */
int ss_attach_scale(ss_file *s, const char *dset, unsigned dim,
                    const char *scale, const char *label, bf_err *e);

/* One time series of a group: n rows of `cols` values (row-major). */
typedef struct ss_series {
    const char *name;    /* dataset name in the group, e.g. "yaw_rate" */
    const double *data;  /* n x cols; NULL = not written */
    size_t cols;         /* 1 = a vector of length n, else an n x cols matrix */
    const char *units;   /* units attribute ("rad/s", "m", "1", ...) */
} ss_series;

/* Write each series with data as GROUP/NAME (n rows) and attach GROUP/time
 * (written before, 1-D of length n) as its dimension scale "time" on
 * dimension 0.  Returns 0 or the first error. */
int ss_write_series(ss_file *s, const char *group, size_t n,
                    const ss_series *ts, size_t n_ts, bf_err *e);

/* --- streamed datasets: long recordings in bounded memory ------------ */

/* Element types of a streamed dataset (stored little-endian). */
typedef enum ss_type { SS_F64, SS_I32, SS_I64, SS_U8 } ss_type;

typedef struct ss_stream ss_stream;

/* Begin dataset `dset` of the transaction's group as an extendible array
 * of rows, shape [n, row_dims[0], row_dims[1]] (row_rank 0, 1 or 2 of
 * them), n growing with each ss_stream_append.  Rows are gathered into
 * chunks of about 256 KiB, which worker threads compress (HDF5's built-in
 * shuffle + deflate filters, so any HDF5 reader reads them) and the
 * caller's thread stores with direct chunk writes: memory stays bounded
 * whatever n, and the caller's thread only copies rows.
 * decimals >= 0 (integer types only) makes a packed fixed-point dataset:
 * value = stored integer / 10^decimals, with attributes `decimals` (int32)
 * and `scale_factor` (float64 10^-decimals, the CF convention for packed
 * data, which netCDF-aware readers apply); ss_read returns the values.
 * decimals < 0: the numbers as stored.  units as for ss_write.
 * The session owns the stream: it ends with ss_stream_end, or goes with
 * ss_reset_group / ss_close.  ss_commit refuses while a stream is open. */
int ss_stream_begin(ss_file *s, const char *dset, ss_type type, int row_rank,
                    const size_t row_dims[], int decimals, const char *units,
                    ss_stream **out, bf_err *e);

/* Append n rows (n x row elements of the stream's type, native order,
 * copied).  Returns 0 or BF_EX_IOERR when storing a chunk failed (then
 * only ss_close remains). */
int ss_stream_append(ss_stream *st, const void *rows, size_t n, bf_err *e);

/* Rows appended so far. */
size_t ss_stream_rows(const ss_stream *st);

/* Store the last rows and give the dataset its final length; st is freed
 * (also on error). */
int ss_stream_end(ss_stream *st, bf_err *e);

/* Discard everything the transaction wrote into its own group (datasets,
 * open streams, attributes), so the stage can start it over. */
int ss_reset_group(ss_file *s, bf_err *e);

/* --- provenance and incremental reruns (design.md) ------------------- */

/* 64-bit content hash (xxh3) of a dataset: dtype, shape and data, in the
 * file as it was.  Missing dataset = BF_EX_NOINPUT. */
int ss_hash_dataset(ss_file *s, const char *dset, uint64_t *h, bf_err *e);
/* Hash of a byte string / of a whole file outside the session. */
uint64_t ss_hash_bytes(const void *p, size_t n);
int ss_hash_file(const char *path, uint64_t *h, bf_err *e);

/* What a stage records about the run that produced its group. */
typedef struct ss_prov {
    const char *program;       /* stage name */
    const char *version;       /* BF_VERSION */
    const char *config_yaml;   /* canonical YAML of the section used */
    size_t n_inputs;
    const char *const *inputs; /* names: "/euler/angles", "file:<path>" */
    const uint64_t *input_hashes;
} ss_prov;

/* 1 if the transaction's group exists (in the file as it was) with
 * complete = 1, the same program, the same software version (a new
 * release may compute differently, so it reruns), the same config hash
 * and the same input names and hashes, in the same order, as p; else 0. */
int ss_up_to_date(ss_file *s, const ss_prov *p);

/* Write provenance attributes on the stage group: program, version,
 * config (YAML), config_hash (16 lowercase hex digits of the xxh3 of
 * config_yaml), inputs ("name hash" lines joined by '\n', hash as 16 hex
 * digits), then complete = 1 (int).  Call it last, before ss_commit. */
int ss_provenance(ss_file *s, const ss_prov *p, bf_err *e);

#endif
