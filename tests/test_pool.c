/* test_pool.c - the worker pool (lib/pool.h): results independent of the
 * thread count, the lowest failing job's error, stopping, bad batches. */
#include "harness.h"

#include <pthread.h>
#include <stdint.h>
#include <time.h>

#include "pool.h"

enum { N_JOBS = 97 };

/* Deterministic, uneven work per job: an xorshift chain of i-dependent
 * length, so threads finish out of order. */
static uint64_t work(size_t i)
{
    uint64_t x = 0x9e3779b97f4a7c15ull ^ (uint64_t)i;
    size_t len = 2000 + (i * 7919) % 50000;
    for (size_t k = 0; k < len; k++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
    }
    return x;
}

typedef struct sums {
    uint64_t out[N_JOBS];
    int ran[N_JOBS];
    size_t progress_calls, last_done;
    size_t fail_a, fail_b; /* failing jobs (N_JOBS: none) */
} sums;

static int job_fn(void *ctx, size_t i, pool *p, bf_err *e)
{
    sums *s = ctx;
    s->out[i] = work(i);
    s->ran[i] = 1;
    if (i == s->fail_b && s->fail_a != s->fail_b) {
        /* the lower failing job is slow: a pool that reported the first
         * failure in time would report the other */
        struct timespec nap = {0, 30000000};
        nanosleep(&nap, NULL);
    }
    if (i == s->fail_a || i == s->fail_b)
        return bf_fail(e, BF_EX_DATAERR, "job %zu failed", i);
    return 0;
}

static void on_progress(void *ctx, size_t done, size_t total)
{
    sums *s = ctx;
    s->progress_calls++;
    s->last_done = done;
    (void)total;
}

static int run(sums *s, int threads, int *used, bf_err *e)
{
    pool_batch b = {.n = N_JOBS, .threads = threads, .job = job_fn, .ctx = s,
                    .progress = on_progress, .progress_ctx = s};
    bf_err_clear(e);
    return pool_run(&b, used, e);
}

static void test_threads_agree(th_state *t)
{
    static sums ref, s;
    bf_err e;
    memset(&ref, 0, sizeof ref);
    ref.fail_a = ref.fail_b = N_JOBS;
    int used;
    TH_EQ(t, run(&ref, 1, &used, &e), 0);
    TH_EQ(t, used, 1);
    TH_EQ(t, ref.progress_calls, N_JOBS);
    TH_EQ(t, ref.last_done, N_JOBS);
    for (size_t i = 0; i < N_JOBS; i++)
        TH_CHECK(t, ref.ran[i] && ref.out[i] == work(i));
    const int threads[] = {2, 7, 0};
    for (size_t k = 0; k < BF_LEN(threads); k++) {
        memset(&s, 0, sizeof s);
        s.fail_a = s.fail_b = N_JOBS;
        TH_EQ(t, run(&s, threads[k], &used, &e), 0);
        TH_CHECK(t, memcmp(s.out, ref.out, sizeof s.out) == 0);
        TH_EQ(t, s.progress_calls, N_JOBS);
        TH_EQ(t, s.last_done, N_JOBS);
        TH_CHECK(t, used >= 1 && used <= pool_threads(threads[k]));
    }
    TH_CHECK(t, pool_threads(0) >= 1);
    TH_EQ(t, pool_threads(7), 7);
}

/* Jobs 11 (slowly) and 40 fail; 11 is reported whatever the thread count, jobs
 * below it all ran, and with one thread nothing after it ran. */
static void test_lowest_error(th_state *t)
{
    static sums s;
    const int threads[] = {1, 2, 7};
    for (size_t k = 0; k < BF_LEN(threads); k++) {
        memset(&s, 0, sizeof s);
        s.fail_a = 40;
        s.fail_b = 11;
        bf_err e;
        TH_EQ(t, run(&s, threads[k], NULL, &e), BF_EX_DATAERR);
        TH_CHECK(t, strcmp(e.msg, "job 11 failed") == 0);
        for (size_t i = 0; i <= 11; i++)
            TH_CHECK(t, s.ran[i]);
        TH_CHECK(t, s.progress_calls <= N_JOBS);
        if (threads[k] == 1) {
            TH_EQ(t, s.progress_calls, 11); /* none after the failure */
            for (size_t i = 12; i < N_JOBS; i++)
                TH_CHECK(t, !s.ran[i]);
        }
    }
    /* only the last job fails */
    memset(&s, 0, sizeof s);
    s.fail_a = s.fail_b = N_JOBS - 1;
    bf_err e;
    TH_EQ(t, run(&s, 7, NULL, &e), BF_EX_DATAERR);
    TH_CHECK(t, strcmp(e.msg, "job 96 failed") == 0);
    for (size_t i = 0; i < N_JOBS; i++)
        TH_CHECK(t, s.ran[i]);
}

/* Job 1 runs until pool_stopped says an earlier job failed; job 0 fails
 * once job 1 is running.  Job 1's own return code is not reported. */
typedef struct stopper {
    pthread_mutex_t lock;
    int started, saw_stop;
} stopper;

static int stop_fn(void *ctx, size_t i, pool *p, bf_err *e)
{
    stopper *s = ctx;
    struct timespec nap = {0, 1000000};
    if (i == 1) {
        pthread_mutex_lock(&s->lock);
        s->started = 1;
        pthread_mutex_unlock(&s->lock);
        for (int k = 0; k < 10000 && !pool_stopped(p, 1); k++)
            nanosleep(&nap, NULL);
        s->saw_stop = pool_stopped(p, 1);
        return bf_fail(e, BF_EX_SOFTWARE, "job 1 stopped");
    }
    if (i == 0) {
        for (int k = 0; k < 10000; k++) {
            pthread_mutex_lock(&s->lock);
            int go = s->started;
            pthread_mutex_unlock(&s->lock);
            if (go)
                break;
            nanosleep(&nap, NULL);
        }
        return bf_fail(e, BF_EX_IOERR, "job 0 failed");
    }
    return 0;
}

static void test_stop(th_state *t)
{
    stopper s = {.started = 0};
    pthread_mutex_init(&s.lock, NULL);
    pool_batch b = {.n = 2, .threads = 2, .job = stop_fn, .ctx = &s};
    bf_err e;
    bf_err_clear(&e);
    int used;
    TH_EQ(t, pool_run(&b, &used, &e), BF_EX_IOERR);
    TH_CHECK(t, strcmp(e.msg, "job 0 failed") == 0);
    if (used == 2) /* both jobs ran at once */
        TH_CHECK(t, s.saw_stop);
    pthread_mutex_destroy(&s.lock);
}

static void test_bad_batch(th_state *t)
{
    bf_err e;
    bf_err_clear(&e);
    pool_batch b = {.n = 3, .threads = -1, .job = job_fn};
    TH_EQ(t, pool_run(&b, NULL, &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    b.threads = 1;
    b.job = NULL;
    TH_EQ(t, pool_run(&b, NULL, &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    pool_batch empty = {.n = 0, .threads = 3, .job = job_fn};
    int used = -1;
    TH_EQ(t, pool_run(&empty, &used, &e), 0);
    TH_EQ(t, used, 0);
}

int main(void)
{
    th_state t = TH_INIT("test_pool");
    TH_RUN(&t, test_threads_agree);
    TH_RUN(&t, test_lowest_error);
    TH_RUN(&t, test_stop);
    TH_RUN(&t, test_bad_batch);
    return th_done(&t);
}
