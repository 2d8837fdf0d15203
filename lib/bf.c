/* bf.c - error reports and checked allocation (see bf.h). */
#include "bf.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

void bf_err_clear(bf_err *e)
{
    e->code = 0;
    e->msg[0] = '\0';
}

int bf_fail(bf_err *e, int code, const char *fmt, ...)
{
    va_list ap;
    if (e->code != 0)
        return e->code;
    e->code = code ? code : BF_EX_SOFTWARE;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    return e->code;
}

int bf_context(bf_err *e, const char *fmt, ...)
{
    char pre[512], old[sizeof e->msg];
    va_list ap;
    if (e->code == 0)
        return 0;
    va_start(ap, fmt);
    vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    memcpy(old, e->msg, sizeof old);
    size_t np = strlen(pre);
    if (np >= sizeof e->msg)
        np = sizeof e->msg - 1;
    memcpy(e->msg, pre, np);
    size_t room = sizeof e->msg - 1 - np, no = strlen(old);
    memcpy(e->msg + np, old, no < room ? no : room);
    e->msg[np + (no < room ? no : room)] = '\0';
    return e->code;
}

/* BF_WORK_SCALE from the environment: 1 when unset, -1 when invalid. */
static double work_scale(void)
{
    const char *v = getenv("BF_WORK_SCALE");
    if (!v || !*v)
        return 1;
    char *end;
    double x = strtod(v, &end); /* the C locale: stages never set one */
    return *end == '\0' && x > 0 && x <= 1 ? x : -1;
}

int bf_work_limit(bf_err *e, int code, double need, double limit,
                  const char *unit, const char *hint, const char *fmt, ...)
{
    char pre[1024];
    va_list ap;
    if (code == BF_EX_USAGE) { /* settings: the user may lower the limit */
        double k = work_scale();
        if (k < 0)
            return bf_fail(e, BF_EX_USAGE, "BF_WORK_SCALE='%.40s': expected "
                           "a number in (0, 1], e.g. 0.01 (unset it for the "
                           "full limits)", getenv("BF_WORK_SCALE"));
        limit *= k;
    }
    if (need <= limit) /* false for NaN */
        return 0;
    va_start(ap, fmt);
    vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    return bf_fail(e, code, "%s: would need %.3g %s (the limit is %.3g)%s%s",
                   pre, need, unit, limit, hint ? "; " : "",
                   hint ? hint : "");
}

int bf_name_ok(const char *name)
{
    size_t n = 0;
    if (!name)
        return 0;
    for (const char *c = name; *c; c++, n++) {
        int alnum = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                    (*c >= '0' && *c <= '9');
        if (!alnum && (n == 0 || !strchr("_.+-", *c)))
            return 0;
    }
    return n >= 1 && n <= BF_NAME_MAX;
}

int bf_open_regular(const char *path, const char *what, int *fd, bf_err *e)
{
    struct stat st;
    *fd = -1;
    int f = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (f < 0)
        return bf_fail(e, errno == ENOENT ? BF_EX_NOINPUT
                          : errno == EISDIR ? BF_EX_USAGE : BF_EX_IOERR,
                       "cannot open %s '%s': %s", what, path,
                       strerror(errno));
    if (fstat(f, &st) != 0) {
        int err = errno;
        close(f);
        return bf_fail(e, BF_EX_IOERR, "%s '%s': %s", what, path,
                       strerror(err));
    }
    if (!S_ISREG(st.st_mode)) {
        close(f);
        return bf_fail(e, BF_EX_USAGE, "%s '%s' is %s, not a regular file",
                       what, path,
                       S_ISDIR(st.st_mode)    ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "a device");
    }
    int fl = fcntl(f, F_GETFL);
    if (fl < 0 || fcntl(f, F_SETFL, fl & ~O_NONBLOCK) < 0) {
        int err = errno;
        close(f);
        return bf_fail(e, BF_EX_IOERR, "%s '%s': %s", what, path,
                       strerror(err));
    }
    *fd = f;
    return 0;
}

int bf_fopen_regular(const char *path, const char *what, FILE **f,
                     bf_err *e)
{
    int fd;
    *f = NULL;
    if (bf_open_regular(path, what, &fd, e))
        return e->code;
    if (!(*f = fdopen(fd, "rb"))) {
        int err = errno;
        close(fd);
        return bf_fail(e, BF_EX_IOERR, "%s '%s': %s", what, path,
                       strerror(err));
    }
    return 0;
}

double bf_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void *oom(size_t n)
{
    fprintf(stderr, "bodyflight: out of memory (%zu bytes)\n", n);
    abort();
}

void *bf_malloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    return p ? p : oom(n);
}

void *bf_calloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);
    return p ? p : oom(n * size);
}

void *bf_realloc(void *p, size_t n)
{
    void *q = realloc(p, n ? n : 1);
    return q ? q : oom(n);
}

char *bf_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    return memcpy(bf_malloc(n), s, n);
}
