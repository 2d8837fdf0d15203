/*
 * fulldisk.c - an LD_PRELOAD interposer that makes the disk "fill up":
 * after FULLDISK_AFTER bytes written to regular files by this process,
 * every further write to a regular file fails with ENOSPC (or EFBIG with
 * FULLDISK_ERRNO=EFBIG), as a full file system or `ulimit -f` would do.
 * Writes to pipes, terminals and /dev/null (stderr, logs) are not counted
 * and never fail.  The first failing write may be short (like a real full
 * disk: the bytes that fit are written).  fallocate / posix_fallocate are
 * refused too once the budget is spent.
 *
 * With FULLDISK_LOG=FILE, the bytes written to regular files are
 * appended to FILE at exit (one number a line): how much a run needs.
 *
 * Built by tests/fulldisk_test.sh (cc -shared -fPIC); no privileges, no
 * tmpfs, so it works in every CI container.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static long long budget = -1; /* bytes left; -1 = not read yet */
static long long written;     /* bytes let through */
static int fail_errno = ENOSPC;

static void init(void)
{
    if (budget >= 0)
        return;
    const char *a = getenv("FULLDISK_AFTER");
    const char *en = getenv("FULLDISK_ERRNO");
    budget = a ? atoll(a) : (1LL << 62);
    if (budget < 0)
        budget = 0;
    if (en && !strcmp(en, "EFBIG"))
        fail_errno = EFBIG;
}

static int counted(int fd)
{
    struct stat st;
    return fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

/* How many of n bytes may be written now (0: fail with fail_errno). */
static size_t take(int fd, size_t n)
{
    if (!counted(fd))
        return n;
    pthread_mutex_lock(&lock);
    init();
    size_t k = (long long)n <= budget ? n : (size_t)budget;
    budget -= (long long)k;
    written += (long long)k;
    pthread_mutex_unlock(&lock);
    return k;
}

typedef ssize_t (*write_fn)(int, const void *, size_t);
typedef ssize_t (*pwrite_fn)(int, const void *, size_t, off_t);
typedef ssize_t (*writev_fn)(int, const struct iovec *, int);
typedef int (*fallocate_fn)(int, int, off_t, off_t);
typedef int (*posix_fallocate_fn)(int, off_t, off_t);

/* The next definition of `name` (libc's). */
#define REAL(name) \
    static name##_fn real_##name; \
    if (!real_##name) real_##name = (name##_fn)dlsym(RTLD_NEXT, #name)

ssize_t write(int fd, const void *buf, size_t n)
{
    REAL(write);
    size_t k = n ? take(fd, n) : 0;
    if (n && k == 0) {
        errno = fail_errno;
        return -1;
    }
    return real_write(fd, buf, k);
}

ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    REAL(pwrite);
    size_t k = n ? take(fd, n) : 0;
    if (n && k == 0) {
        errno = fail_errno;
        return -1;
    }
    return real_pwrite(fd, buf, k, off);
}

ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    return pwrite(fd, buf, n, off);
}

ssize_t writev(int fd, const struct iovec *iov, int cnt)
{
    REAL(writev);
    size_t n = 0;
    for (int i = 0; i < cnt; i++)
        n += iov[i].iov_len;
    if (n && counted(fd)) {
        /* all or nothing: simpler than splitting the vector */
        pthread_mutex_lock(&lock);
        init();
        int ok = (long long)n <= budget;
        if (ok) {
            budget -= (long long)n;
            written += (long long)n;
        } else {
            budget = 0;
        }
        pthread_mutex_unlock(&lock);
        if (!ok) {
            errno = fail_errno;
            return -1;
        }
    }
    return real_writev(fd, iov, cnt);
}

static int spent(void)
{
    pthread_mutex_lock(&lock);
    init();
    int r = budget <= 0;
    pthread_mutex_unlock(&lock);
    return r;
}

int fallocate(int fd, int mode, off_t off, off_t len)
{
    REAL(fallocate);
    if (counted(fd) && spent()) {
        errno = fail_errno;
        return -1;
    }
    return real_fallocate(fd, mode, off, len);
}

int posix_fallocate(int fd, off_t off, off_t len)
{
    REAL(posix_fallocate);
    if (counted(fd) && spent())
        return fail_errno;
    return real_posix_fallocate(fd, off, len);
}

/* FULLDISK_LOG: report the bytes written (appended; O_APPEND writes of a
 * few bytes are atomic, so concurrent processes do not mix lines). */
__attribute__((destructor)) static void report(void)
{
    const char *log = getenv("FULLDISK_LOG");
    if (!log)
        return;
    int fd = open(log, O_WRONLY | O_APPEND | O_CREAT, 0644);
    if (fd < 0)
        return;
    char line[32];
    int k = snprintf(line, sizeof line, "%lld\n", written);
    REAL(write);
    if (k > 0 && real_write(fd, line, (size_t)k) != k)
        k = -1;
    close(fd);
}
