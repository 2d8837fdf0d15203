/* zpool.c - shuffle + deflate of HDF5 chunks in worker threads (see
 * zpool.h). */
#include "zpool.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <libdeflate.h>

#include "bf.h"

enum { JOB_QUEUED, JOB_RUNNING, JOB_DONE };

/* What one compressing thread needs: its compressor and scratch. */
typedef struct zp_ctx {
    struct libdeflate_compressor *c;
    unsigned char *tmp;
    size_t tmp_n;
} zp_ctx;

struct zp_pool {
    pthread_mutex_t lock;
    pthread_cond_t work;  /* a job was queued, or stop */
    pthread_cond_t done;  /* a job finished */
    zp_job *head, *tail;  /* in flight, oldest first */
    size_t n;
    int stop;
    int level;
    int nthreads;
    pthread_t *tid;
    zp_ctx *ctx;          /* nthreads + 1: the last one is the caller's */
};

void zp_shuffle(const unsigned char *in, size_t n, size_t elsize,
                unsigned char *out)
{
    size_t ne = elsize ? n / elsize : 0;
    if (elsize <= 1) {
        memcpy(out, in, n);
        return;
    }
    /* fixed sizes first: the compiler vectorises the strided loops */
    if (elsize == 4) {
        for (size_t k = 0; k < 4; k++) {
            unsigned char *o = out + k * ne;
            for (size_t i = 0; i < ne; i++)
                o[i] = in[4 * i + k];
        }
    } else if (elsize == 8) {
        for (size_t k = 0; k < 8; k++) {
            unsigned char *o = out + k * ne;
            for (size_t i = 0; i < ne; i++)
                o[i] = in[8 * i + k];
        }
    } else {
        for (size_t k = 0; k < elsize; k++)
            for (size_t i = 0; i < ne; i++)
                out[k * ne + i] = in[elsize * i + k];
    }
    /* HDF5 copies a trailing partial element as it is */
    memcpy(out + ne * elsize, in + ne * elsize, n - ne * elsize);
}

/* Shuffle, then deflate when that makes the chunk smaller. */
static void compress_job(zp_ctx *c, zp_job *j)
{
    if (c->tmp_n < j->raw_n) {
        free(c->tmp);
        c->tmp = bf_malloc(j->raw_n);
        c->tmp_n = j->raw_n;
    }
    zp_shuffle(j->raw, j->raw_n, j->elsize, c->tmp);
    size_t bound = libdeflate_zlib_compress_bound(c->c, j->raw_n);
    j->out = bf_malloc(bound ? bound : 1);
    size_t k = libdeflate_zlib_compress(c->c, c->tmp, j->raw_n, j->out, bound);
    if (k > 0 && k < j->raw_n) {
        j->out_n = k;
        j->deflated = 1;
    } else {
        memcpy(j->out, c->tmp, j->raw_n);
        j->out_n = j->raw_n;
        j->deflated = 0;
    }
    /* the raw bytes are no longer needed: release them early (memory) */
    free(j->raw);
    j->raw = NULL;
}

/* The oldest queued job (marked running), or NULL.  Lock held. */
static zp_job *take_queued(zp_pool *p)
{
    for (zp_job *j = p->head; j; j = j->next)
        if (j->state == JOB_QUEUED) {
            j->state = JOB_RUNNING;
            return j;
        }
    return NULL;
}

/* Compress j outside the lock, then mark it done.  Lock held on entry and
 * on return. */
static void run_job(zp_pool *p, zp_ctx *c, zp_job *j)
{
    pthread_mutex_unlock(&p->lock);
    compress_job(c, j);
    pthread_mutex_lock(&p->lock);
    j->state = JOB_DONE;
    pthread_cond_broadcast(&p->done);
}

typedef struct worker_arg { zp_pool *p; zp_ctx *c; } worker_arg;

static void *worker(void *arg)
{
    worker_arg *w = arg;
    zp_pool *p = w->p;
    zp_ctx *c = w->c;
    free(w);
    pthread_mutex_lock(&p->lock);
    for (;;) {
        zp_job *j = p->stop ? NULL : take_queued(p);
        if (j) {
            run_job(p, c, j);
            continue;
        }
        if (p->stop)
            break;
        pthread_cond_wait(&p->work, &p->lock);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

int zp_default_workers(int max)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    int w = n > 1 ? (int)(n - 1) : 0;
    return w > max ? max : w;
}

zp_pool *zp_new(int workers, int level)
{
    zp_pool *p = bf_calloc(1, sizeof *p);
    if (workers < 0)
        workers = 0;
    p->level = level < 1 ? 1 : level > 12 ? 12 : level;
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->work, NULL);
    pthread_cond_init(&p->done, NULL);
    p->ctx = bf_calloc((size_t)workers + 1, sizeof *p->ctx);
    for (int i = 0; i <= workers; i++) {
        p->ctx[i].c = libdeflate_alloc_compressor(p->level);
        if (!p->ctx[i].c) {
            fprintf(stderr, "zpool: out of memory (libdeflate)\n");
            abort();
        }
    }
    p->tid = bf_calloc((size_t)workers + 1, sizeof *p->tid);
    for (int i = 0; i < workers; i++) {
        worker_arg *w = bf_malloc(sizeof *w);
        w->p = p;
        w->c = &p->ctx[i];
        if (pthread_create(&p->tid[i], NULL, worker, w) != 0) {
            free(w);
            break; /* go on with the threads that started */
        }
        p->nthreads = i + 1;
    }
    /* the caller's compressor (the last) goes right after the threads' */
    for (int i = p->nthreads; i < workers; i++)
        libdeflate_free_compressor(p->ctx[i].c);
    if (p->nthreads < workers) {
        p->ctx[p->nthreads] = p->ctx[workers];
        p->ctx[workers].c = NULL;
    }
    return p;
}

void zp_submit(zp_pool *p, zp_job *j)
{
    j->state = JOB_QUEUED;
    j->next = NULL;
    j->out = NULL;
    j->out_n = 0;
    j->deflated = 0;
    pthread_mutex_lock(&p->lock);
    if (p->tail)
        p->tail->next = j;
    else
        p->head = j;
    p->tail = j;
    p->n++;
    pthread_cond_signal(&p->work);
    pthread_mutex_unlock(&p->lock);
}

size_t zp_in_flight(const zp_pool *p)
{
    return p->n; /* only the caller's thread changes n */
}

zp_job *zp_next(zp_pool *p, int wait)
{
    zp_job *j = NULL;
    pthread_mutex_lock(&p->lock);
    while (p->head && p->head->state != JOB_DONE && wait) {
        zp_job *q = take_queued(p);
        if (q)
            run_job(p, &p->ctx[p->nthreads], q);
        else
            pthread_cond_wait(&p->done, &p->lock);
    }
    if (p->head && p->head->state == JOB_DONE) {
        j = p->head;
        p->head = j->next;
        if (!p->head)
            p->tail = NULL;
        p->n--;
        j->next = NULL;
    }
    pthread_mutex_unlock(&p->lock);
    return j;
}

void zp_job_free(zp_job *j)
{
    if (!j)
        return;
    free(j->raw);
    free(j->out);
    free(j);
}

void zp_free(zp_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->stop = 1;
    pthread_cond_broadcast(&p->work);
    pthread_mutex_unlock(&p->lock);
    for (int i = 0; i < p->nthreads; i++)
        pthread_join(p->tid[i], NULL);
    /* no thread runs now: every job is queued or done */
    for (zp_job *j = p->head, *nx; j; j = nx) {
        nx = j->next;
        zp_job_free(j);
    }
    for (int i = 0; i <= p->nthreads; i++) {
        if (p->ctx[i].c)
            libdeflate_free_compressor(p->ctx[i].c);
        free(p->ctx[i].tmp);
    }
    pthread_cond_destroy(&p->done);
    pthread_cond_destroy(&p->work);
    pthread_mutex_destroy(&p->lock);
    free(p->ctx);
    free(p->tid);
    free(p);
}
