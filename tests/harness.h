/*
 * harness.h - a minimal unit-test harness for bodyflight.
 *
 *   static void test_something(th_state *t) { TH_CHECK(t, x == 1); ... }
 *   int main(void) { th_state t = TH_INIT("test_name");
 *                    TH_RUN(&t, test_something); return th_done(&t); }
 *
 * Each TH_CHECK counts one assertion; th_done prints
 * "test_name: N passed, N failed" (tests/run.sh sums these lines) and returns
 * the exit status.  Data files are found under BF_TESTDATA (default
 * tests/data), scratch files under BF_TMP (default build/tmp).
 */
#ifndef TH_HARNESS_H
#define TH_HARNESS_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "quat.h"

typedef struct th_state {
    const char *name;
    int passed, failed;
    const char *current;
} th_state;

#define TH_INIT(n) { (n), 0, 0, "" }

static inline int th_report(th_state *t, int ok, const char *file, int line,
                            const char *what)
{
    if (ok) {
        t->passed++;
    } else {
        t->failed++;
        fprintf(stderr, "FAIL %s:%d [%s] %s\n", file, line, t->current, what);
    }
    return ok;
}

#define TH_CHECK(t, cond) th_report((t), (cond) ? 1 : 0, __FILE__, __LINE__, #cond)

/* |a - b| <= tol, with both values shown on failure. */
#define TH_NEAR(t, a, b, tol)                                                  \
    do {                                                                       \
        double th_a_ = (a), th_b_ = (b), th_tol_ = (tol);                      \
        if (!th_report((t), fabs(th_a_ - th_b_) <= th_tol_, __FILE__, __LINE__,\
                       #a " ~ " #b))                                           \
            fprintf(stderr, "     %.12g vs %.12g (diff %.3g, tol %.3g)\n",      \
                    th_a_, th_b_, fabs(th_a_ - th_b_), th_tol_);               \
    } while (0)

/* Integer equality with values shown on failure. */
#define TH_EQ(t, a, b)                                                         \
    do {                                                                       \
        long long th_a_ = (long long)(a), th_b_ = (long long)(b);              \
        if (!th_report((t), th_a_ == th_b_, __FILE__, __LINE__, #a " == " #b)) \
            fprintf(stderr, "     %lld vs %lld\n", th_a_, th_b_);              \
    } while (0)

#define TH_RUN(t, fn)                                                          \
    do {                                                                       \
        (t)->current = #fn;                                                    \
        fn(t);                                                                 \
    } while (0)

static inline int th_done(th_state *t)
{
    printf("%s: %d passed, %d failed\n", t->name, t->passed, t->failed);
    return t->failed ? 1 : 0;
}

/* Path of a test data file: BF_TESTDATA/name (static buffer per call site
 * is not used: the caller provides buf). */
static inline const char *th_data(char *buf, size_t n, const char *name)
{
    const char *d = getenv("BF_TESTDATA");
    snprintf(buf, n, "%s/%s", d ? d : "tests/data", name);
    return buf;
}

/* Path of a scratch file: BF_TMP/name; the directory is created. */
static inline const char *th_tmp(char *buf, size_t n, const char *name)
{
    const char *d = getenv("BF_TMP");
    if (!d)
        d = "build/tmp";
    mkdir("build", 0777);
    mkdir(d, 0777);
    snprintf(buf, n, "%s/%s", d, name);
    return buf;
}

/* Deterministic uniform numbers in [-1, 1) (xorshift64*; *s != 0). */
static inline double th_urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 -
           1.0;
}

/* A random unit quaternion from th_urand (rejecting near-zero draws). */
static inline void th_random_quat(unsigned long long *s, double q[4])
{
    do {
        for (int c = 0; c < 4; c++)
            q[c] = th_urand(s);
    } while (qt_norm(q) < 0.1);
    qt_normalize(q);
}

#endif
