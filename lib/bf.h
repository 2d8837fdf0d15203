/*
 * bf.h - the few things every bodyflight module shares: error reports,
 * exit codes (design.md, "Command-line conventions"), unit helpers.
 *
 * Error convention: a function that can fail returns 0 on success or one of
 * the BF_EX_* exit codes, and fills the caller's bf_err with a message that
 * names the file, dataset or config key and what to do.  The first failure
 * wins: bf_fail on an error that is already set keeps the first message, so
 * callers may add context with bf_context().
 */
#ifndef BF_H
#define BF_H

#include <stddef.h>
#include <stdio.h>

#define BF_VERSION "0.3.0"
#define BF_NAME "bodyflight"
#define BF_SCHEMA_VERSION 1

enum bf_exit {
    BF_OK = 0,
    BF_EX_USAGE = 64,     /* bad command line or config */
    BF_EX_DATAERR = 65,   /* bad input data */
    BF_EX_NOINPUT = 66,   /* missing input file or dataset */
    BF_EX_SOFTWARE = 70,  /* internal error */
    BF_EX_CANTCREAT = 73, /* cannot create output */
    BF_EX_IOERR = 74      /* I/O error */
};

typedef struct bf_err {
    int code;        /* 0 while no error */
    char msg[2048];  /* human-readable, no trailing newline */
} bf_err;

/* Reset e to "no error". */
void bf_err_clear(bf_err *e);

/* Record an error (printf-style message) unless one is already recorded.
 * Returns the code actually stored in e (so `return bf_fail(...)` works). */
int bf_fail(bf_err *e, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefix the recorded message with context, e.g. "session.h5: ".  No-op
 * when no error is recorded.  Returns e->code. */
int bf_context(bf_err *e, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Open `path` for reading, only if it is a regular file: the open itself
 * cannot block (O_NONBLOCK, so a FIFO never hangs the caller), then
 * fstat.  A directory, FIFO, socket or device is BF_EX_USAGE naming the
 * file as `what` ("config file", "recording"); a missing file is
 * BF_EX_NOINPUT, other failures BF_EX_IOERR.  On success *fd is an
 * ordinary blocking descriptor (O_CLOEXEC) the caller closes. */
int bf_open_regular(const char *path, const char *what, int *fd, bf_err *e);
/* The same as a stdio stream ("rb"); the caller fcloses *f. */
int bf_fopen_regular(const char *path, const char *what, FILE **f,
                     bf_err *e);

/* Seconds on a monotonic clock (CLOCK_MONOTONIC): for durations and
 * deadlines only, not a date. */
double bf_now(void);

/* Allocation that never returns NULL: aborts with a message on failure
 * (out of memory is not a recoverable input error here). */
void *bf_malloc(size_t n);
void *bf_calloc(size_t n, size_t size);
void *bf_realloc(void *p, size_t n);
char *bf_strdup(const char *s);

/* --- work limits ------------------------------------------------------
 * Every size computed from settings (steps = duration / dt, frequencies x
 * periods x steps per period, FFT lengths, ...) or declared by a file (a
 * dataset's shape) is checked against these limits before anything is
 * allocated or looped over, so that every accepted setting and every file
 * is safe to run: an impossible request is refused, naming the keys (or
 * the dataset) and the size it would need, instead of overflowing,
 * exhausting memory or running for days. */
#define BF_WORK_MAX_BYTES 4294967296.0 /* 4 GiB: one array a stage holds */
#define BF_WORK_MAX_STEPS 1e9          /* integration steps of one run of a
                                          stage (about an hour of CPU) */
#define BF_WORK_MAX_OPS 1e11           /* multiply-adds of one inner loop
                                          (correlations, transforms) */

/* Check a size computed in double (so a product of settings cannot wrap;
 * an overflow shows as +inf): 0 if need is finite and at most limit.
 * Else records `code` (BF_EX_USAGE for settings, BF_EX_DATAERR for files)
 * with "<prefix>: would need <need> <unit> (the limit is <limit>); <hint>"
 * (prefix printf-style: location and keys, e.g.
 * "f.yaml:3:5: sim.runs.a: duration / dt"; hint may be NULL) and returns
 * it. */
/* For settings (code BF_EX_USAGE) the limit is multiplied by the
 * environment variable BF_WORK_SCALE when set (0 < s <= 1: a smaller
 * machine, or tests that try every extreme setting quickly; an invalid
 * value is itself BF_EX_USAGE); declared file extents are not scaled. */
int bf_work_limit(bf_err *e, int code, double need, double limit,
                  const char *unit, const char *hint, const char *fmt, ...)
    __attribute__((format(printf, 7, 8)));

/* Names that a config gives to a session, a sim run, a dofrank run, a
 * freqresp plant, a track case or channel become file names, HDF5 group
 * names and figure labels, and reach the shell and gnuplot (only ever as
 * data).  The one rule: 1..BF_NAME_MAX characters of [A-Za-z0-9_.+-], the
 * first a letter or digit, so a name is never empty, ".", "..", an option
 * ("-x"), a path ("a/b") or hidden (".x").  Returns 1 if `name` obeys it. */
#define BF_NAME_MAX 64
#define BF_NAME_RULE                                                        \
    "1 to 64 letters, digits, '_', '.', '+' or '-', starting with a letter " \
    "or digit"
int bf_name_ok(const char *name);

#define BF_PI 3.14159265358979323846
#define BF_DEG (BF_PI / 180.0) /* multiply degrees by this to get rad */
#define BF_LEN(a) (sizeof(a) / sizeof((a)[0]))

#endif
