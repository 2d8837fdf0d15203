/*
 * zpool.h - chunk compression off the HDF5 thread (prefix zp_).
 *
 * HDF5's built-in shuffle and deflate filters (H5Z_FILTER_SHUFFLE then
 * H5Z_FILTER_DEFLATE) computed outside the library, so that a chunk can be
 * stored with a direct chunk write (H5Dwrite_chunk) while the caller's
 * thread, the only one that calls HDF5, goes on producing data.  The
 * output is exactly what HDF5's own filters would accept on reading:
 * HDF5's byte shuffle, then a zlib stream (RFC 1950, libdeflate), or only
 * the shuffled bytes when deflating would not make them smaller (then the
 * chunk is stored with the deflate filter's bit set in its filter mask,
 * as HDF5 itself does for an optional filter that fails).
 *
 * Jobs go through one FIFO: zp_submit queues a job, worker threads
 * compress the oldest queued ones, and zp_next hands finished jobs back in
 * submission order (so the caller writes chunks in a reproducible order:
 * the same data gives the same file).  A caller that waits in zp_next
 * compresses a queued job itself meanwhile, so no core is idle and a pool
 * with 0 workers (one core) still works.  Nothing here touches HDF5.
 */
#ifndef BF_ZPOOL_H
#define BF_ZPOOL_H

#include <stddef.h>

/* One chunk.  The caller fills the input fields; zp fills the output. */
typedef struct zp_job {
    unsigned char *raw;  /* in: raw_n bytes, malloc'd; owned by the job */
    size_t raw_n;        /* bytes (a multiple of elsize) */
    size_t elsize;       /* element size for the shuffle (1, 4, 8) */
    void *tag;           /* in: the caller's (which dataset, which chunk) */
    size_t index;        /* in: the caller's */
    /* out, valid once zp_next returned the job: */
    unsigned char *out;  /* out_n bytes, malloc'd; owned by the job */
    size_t out_n;
    int deflated;        /* 1: shuffle + deflate; 0: shuffled bytes only */
    /* private */
    int state;
    struct zp_job *next;
} zp_job;

typedef struct zp_pool zp_pool;

/* A pool of `workers` threads (0: everything is compressed by the caller
 * in zp_next) deflating at libdeflate `level` (1..12).  Never NULL: when
 * a thread cannot be started the pool goes on with those that did. */
zp_pool *zp_new(int workers, int level);

/* Worker threads for a machine: one fewer than its online processors (the
 * caller's thread is busy producing), at least 0, at most max. */
int zp_default_workers(int max);

/* Queue job j (ownership passes to the pool until zp_next returns it). */
void zp_submit(zp_pool *p, zp_job *j);

/* Jobs submitted and not yet returned by zp_next. */
size_t zp_in_flight(const zp_pool *p);

/* The oldest job once it is finished, or NULL when nothing is in flight.
 * wait = 0: NULL also while the oldest job is unfinished; wait = 1: help
 * and wait until it is finished.  The caller owns the returned job (free
 * it with zp_job_free). */
zp_job *zp_next(zp_pool *p, int wait);

/* Free a job and its buffers.  NULL ok. */
void zp_job_free(zp_job *j);

/* Stop the workers and free every job still in flight.  NULL ok. */
void zp_free(zp_pool *p);

/* The shuffle alone (HDF5's H5Z_FILTER_SHUFFLE): byte k of element i goes
 * to out[k * (n / elsize) + i]; n is a multiple of elsize.  Exposed for
 * tests. */
void zp_shuffle(const unsigned char *in, size_t n, size_t elsize,
                unsigned char *out);

#endif
