/* lock.c - flock(2), OFD fcntl(2) locks and lock files (see lock.h). */
#include "lock.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "bf.h"

int lk_forced(void)
{
    const char *m = getenv("BF_LOCK");
    if (!m || !*m || !strcmp(m, "auto"))
        return LK_AUTO;
    if (!strcmp(m, "flock"))
        return LK_FLOCK;
    if (!strcmp(m, "fcntl"))
        return LK_FCNTL;
    if (!strcmp(m, "lockfile"))
        return LK_FILE;
    return LK_AUTO; /* unknown values: automatic (documented values only) */
}

int lk_unsupported(int err)
{
    return err == ENOLCK || err == EOPNOTSUPP || err == ENOTSUP ||
           err == ENOSYS || err == EINVAL;
}

/* A whole-file OFD lock (per open file description, like flock: released
 * when the last descriptor of this open goes, not by another close). */
static int ofd_try(int fd, int exclusive)
{
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = exclusive ? F_WRLCK : F_RDLCK;
    fl.l_whence = SEEK_SET;
    fl.l_start = 0;
    fl.l_len = 0; /* to the end, whatever the size */
    for (;;) {
        if (fcntl(fd, F_OFD_SETLK, &fl) == 0)
            return 0;
        if (errno == EINTR)
            continue;
        return errno == EAGAIN || errno == EACCES ? EWOULDBLOCK : errno;
    }
}

static int flock_try(int fd, int exclusive)
{
    for (;;) {
        if (flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0)
            return 0;
        if (errno == EINTR)
            continue;
        return errno == EWOULDBLOCK ? EWOULDBLOCK : errno;
    }
}

int lk_try(int fd, int exclusive, int *method)
{
    int forced = lk_forced();
    if (forced == LK_FCNTL) {
        *method = LK_FCNTL;
        return ofd_try(fd, exclusive);
    }
    *method = LK_FLOCK;
    int r = flock_try(fd, exclusive);
    if (forced == LK_FLOCK || !lk_unsupported(r))
        return r;
    *method = LK_FCNTL;
    return ofd_try(fd, exclusive);
}

/* "<dir>/.<base>.lock" */
static char *lock_name(const char *path)
{
    const char *sl = strrchr(path, '/');
    size_t nd = sl ? (size_t)(sl - path) + 1 : 0;
    size_t n = strlen(path) + 8;
    char *p = bf_malloc(n);
    snprintf(p, n, "%.*s.%s.lock", (int)nd, path, sl ? sl + 1 : path);
    return p;
}

/* Is the lock file's holder a dead process of this host?  (Another host's
 * holder cannot be checked: it stays.) */
static int holder_dead(const char *text)
{
    char host[256] = "", me[256] = "";
    long pid = 0;
    if (sscanf(text, "%255s %ld", host, &pid) != 2 || pid <= 0)
        return 0;
    if (gethostname(me, sizeof me - 1) != 0 || strcmp(host, me) != 0)
        return 0;
    return kill((pid_t)pid, 0) != 0 && errno == ESRCH;
}

/* The first line of file p into text (n bytes), "" if unreadable. */
static void read_line(const char *p, char *text, size_t n)
{
    text[0] = '\0';
    int r = open(p, O_RDONLY | O_CLOEXEC);
    if (r >= 0) {
        ssize_t k = read(r, text, n - 1);
        text[k > 0 ? k : 0] = '\0';
        close(r);
    }
    text[strcspn(text, "\n")] = '\0';
}

#define TAKEOVER_STALE_S 30 /* a takeover file older than this is stale */

/* Remove the lock file p of a dead holder `text`.  Only the process that
 * creates p.takeover (O_EXCL) may remove p: no one else can, and while p
 * exists no live writer can take the lock, so the holder read again under
 * the takeover file is the one removed. */
static void take_over(const char *p, const char *text)
{
    size_t n = strlen(p) + 10;
    char *t = bf_malloc(n), again[320];
    snprintf(t, n, "%s.takeover", p);
    int f = open(t, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (f < 0) {
        struct stat st;
        if (errno == EEXIST && stat(t, &st) == 0 &&
            time(NULL) - st.st_mtime > TAKEOVER_STALE_S)
            unlink(t); /* its taker died too */
        free(t);
        return;
    }
    close(f);
    read_line(p, again, sizeof again);
    if (!strcmp(again, text))
        unlink(p);
    unlink(t);
    free(t);
}

int lk_file_try(const char *path, char **lock_path, char *holder,
                size_t holder_n)
{
    char *p = lock_name(path);
    *lock_path = NULL;
    if (holder_n)
        holder[0] = '\0';
    for (int attempt = 0; attempt < 2; attempt++) {
        int f = open(p, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (f >= 0) {
            char me[256] = "?", line[320];
            gethostname(me, sizeof me - 1);
            int k = snprintf(line, sizeof line, "%s %ld\n", me,
                             (long)getpid());
            int ok = write(f, line, (size_t)k) == k && fsync(f) == 0;
            int err = errno;
            close(f);
            if (!ok) {
                unlink(p);
                free(p);
                return err ? err : EIO;
            }
            *lock_path = p;
            return 0;
        }
        if (errno != EEXIST) {
            int err = errno;
            free(p);
            return err;
        }
        char text[320];
        read_line(p, text, sizeof text);
        if (holder_n)
            snprintf(holder, holder_n, "%s", text[0] ? text : "unknown");
        if (attempt > 0 || !holder_dead(text))
            break;
        take_over(p, text);
    }
    free(p);
    return EWOULDBLOCK;
}

void lk_file_release(char *lock_path)
{
    if (!lock_path)
        return;
    unlink(lock_path);
    free(lock_path);
}
