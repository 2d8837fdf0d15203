/*
 * pool.h - one worker pool for independent jobs (prefix pool_).
 *
 * pool_run runs jobs 0 .. n-1 of a batch on worker threads (the caller's
 * thread works too) and returns when every job that needs to run has run.
 * Jobs must be independent: each writes only its own outputs, so results
 * do not depend on the thread count or the order in which threads take
 * jobs.  The batch's threads are started and joined inside pool_run; no
 * thread outlives the call and nothing is global.
 *
 * First-error semantics, deterministic: the error reported is that of the
 * failing job of LOWEST index, whatever the thread count.  Once job k has
 * failed, jobs of index > k are no longer started, and a running one sees
 * pool_stopped() turn true at its next check; jobs of index < k still run
 * (one of them may fail too and then is the one reported).
 *
 * `threads`: the one meaning every stage's `threads` key has: 0 = all
 * online cores (sysconf(_SC_NPROCESSORS_ONLN)), n >= 1 = at most n threads
 * (never more than there are jobs).
 *
 * lib/zpool.c (chunk compression) does not use this pool: it is a
 * streaming FIFO (jobs are submitted while earlier ones run, and handed
 * back in submission order while the producer goes on), not a batch of
 * known size.
 */
#ifndef BF_POOL_H
#define BF_POOL_H

#include <stddef.h>

#include "bf.h"

/* The range of every `threads` key (cfg_int(sec, "threads", 0, 0,
 * POOL_THREADS_MAX, "...; " POOL_THREADS_DOC, ...)). */
#define POOL_THREADS_MAX 1024
#define POOL_THREADS_DOC "0 = all cores"

typedef struct pool pool;

/* Job i of a batch: 0 or a BF_EX_* code with e filled.  p is the running
 * pool (for pool_stopped / pool_locked); ctx the batch's. */
typedef int (*pool_job_fn)(void *ctx, size_t i, pool *p, bf_err *e);

/* Called under the pool's lock after each finished job (done of total
 * finished so far, in completion order), unless a job has failed. */
typedef void (*pool_progress_fn)(void *ctx, size_t done, size_t total);

typedef struct pool_batch {
    size_t n;                  /* jobs */
    int threads;               /* 0 = all cores, else at most this many */
    pool_job_fn job;
    void *ctx;                 /* passed to job */
    pool_progress_fn progress; /* may be NULL */
    void *progress_ctx;
} pool_batch;

/* The worker count `threads` means (0 = the online cores, at least 1). */
int pool_threads(int threads);

/* Run the batch.  Returns 0, or the lowest-index failing job's code with
 * its message in e (unchanged, so it reads as that job's), or
 * BF_EX_SOFTWARE for a malformed batch (threads < 0, no job function).
 * *used (may be NULL) receives the threads that ran (the caller's
 * included; fewer than asked if a thread could not be started). */
int pool_run(const pool_batch *b, int *used, bf_err *e);

/* 1 if job i's result is no longer needed (a job of lower index failed):
 * a long job checks this now and then and returns early (any code). */
int pool_stopped(pool *p, size_t i);

/* Call fn(arg) under the pool's lock (for shared progress counters
 * updated from inside a job). */
void pool_locked(pool *p, void (*fn)(void *arg), void *arg);

#endif
