/* pool.c - one worker pool for independent jobs (see pool.h). */
#include "pool.h"

#include <assert.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

struct pool {
    const pool_batch *b;
    pthread_mutex_t lock;
    size_t next;        /* next job to take */
    size_t done;        /* jobs finished */
    size_t failed;      /* lowest failing index, b->n if none */
    bf_err err;         /* its error */
};

int pool_threads(int threads)
{
    if (threads > 0)
        return threads;
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    return nc > 0 ? (nc < 4096 ? (int)nc : 4096) : 1;
}

int pool_stopped(pool *p, size_t i)
{
    pthread_mutex_lock(&p->lock);
    int stop = p->failed < i;
    pthread_mutex_unlock(&p->lock);
    return stop;
}

void pool_locked(pool *p, void (*fn)(void *arg), void *arg)
{
    pthread_mutex_lock(&p->lock);
    fn(arg);
    pthread_mutex_unlock(&p->lock);
}

static void *worker(void *arg)
{
    pool *p = arg;
    const pool_batch *b = p->b;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        size_t i = p->next;
        int stop = i >= b->n || i > p->failed;
        if (!stop)
            p->next++;
        pthread_mutex_unlock(&p->lock);
        if (stop)
            return NULL;
        bf_err e;
        bf_err_clear(&e);
        int rc = b->job(b->ctx, i, p, &e);
        pthread_mutex_lock(&p->lock);
        assert(p->done < b->n);
        p->done++;
        if (rc && i < p->failed) {
            p->failed = i;
            p->err = e;
            if (!p->err.code) /* a job that failed without saying why */
                p->err.code = rc;
        }
        if (b->progress && p->failed == b->n)
            b->progress(b->progress_ctx, p->done, b->n);
        pthread_mutex_unlock(&p->lock);
    }
}

int pool_run(const pool_batch *b, int *used, bf_err *e)
{
    if (used)
        *used = 0;
    if (!b || !b->job || b->threads < 0)
        return bf_fail(e, BF_EX_SOFTWARE, "pool_run: threads %d, job %s",
                       b ? b->threads : 0, b && b->job ? "set" : "NULL");
    if (b->n == 0)
        return 0;
    size_t nt = (size_t)pool_threads(b->threads);
    if (nt > b->n)
        nt = b->n;
    pool p = {.b = b, .failed = b->n};
    bf_err_clear(&p.err);
    pthread_mutex_init(&p.lock, NULL);
    pthread_t *th = bf_calloc(nt, sizeof *th);
    size_t started = 0;
    while (started + 1 < nt &&
           pthread_create(&th[started], NULL, worker, &p) == 0)
        started++;
    worker(&p); /* the calling thread works too */
    for (size_t k = 0; k < started; k++)
        pthread_join(th[k], NULL);
    free(th);
    pthread_mutex_destroy(&p.lock);
    if (used)
        *used = (int)started + 1;
    if (p.failed < b->n) {
        assert(p.err.code);
        return bf_fail(e, p.err.code, "%s", p.err.msg);
    }
    assert(p.done == b->n);
    return 0;
}
