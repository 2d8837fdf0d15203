/* test_durability.c - the durability order of a session commit, observed
 * without a power loss: this program defines the libc calls that write,
 * sync, rename and link files, so that every call made by lib/session.c
 * and by libhdf5 (whose references this executable's definitions take
 * precedence over) passes through a log before reaching libc.
 *
 * The promise of session.h ("a stage that fails, is killed or fills the
 * disk leaves the old file exactly as it was", and a committed session
 * survives a crash) needs, for the file that ends up at the session's
 * path:  every write  <  fsync of that file  <  rename / link onto the
 * path  <  fsync of the directory.  A crash between any two steps then
 * leaves either the old session or the complete new one.  The log names
 * files by inode, so the order is checked on the very file that ends up
 * at the path, whatever descriptor or temporary name reached it.
 *
 * Faults are injected in the same calls: a failing file sync or rename
 * must leave the session byte-identical and no temporary file behind. */
#include "harness.h"
#include "session.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

/* ---- the interposed calls ---------------------------------------------- */

enum ev_kind { EV_WRITE, EV_SYNC, EV_DIRSYNC, EV_RENAME, EV_LINK };

typedef struct ev {
    int kind;
    dev_t dev;
    ino_t ino;          /* the file written, synced, renamed or linked */
    char to[512];       /* EV_RENAME, EV_LINK: the new name */
} ev;

enum { LOG_MAX = 4096 };

/* The log and the fault switches: state of this test program only (the
 * interposed functions cannot take a context argument). */
static struct {
    int on;             /* log calls */
    int n, overflow;
    ev log[LOG_MAX];
    int fail_file_sync; /* fsync/fdatasync of a regular file fails: EIO */
    int fail_dir_sync;  /* fsync of a directory fails: EIO */
    int fail_rename;    /* rename fails: EXDEV */
} g;

static void *real(const char *name)
{
    void *f = dlsym(RTLD_NEXT, name);
    if (!f) {
        fprintf(stderr, "test_durability: no libc %s\n", name);
        abort();
    }
    return f;
}

static void log_ev(int kind, dev_t dev, ino_t ino, const char *to)
{
    if (!g.on)
        return;
    /* consecutive writes to one file are one event */
    if (kind == EV_WRITE && g.n > 0 && g.log[g.n - 1].kind == EV_WRITE &&
        g.log[g.n - 1].ino == ino && g.log[g.n - 1].dev == dev)
        return;
    if (g.n == LOG_MAX) {
        g.overflow = 1;
        return;
    }
    ev *v = &g.log[g.n++];
    v->kind = kind;
    v->dev = dev;
    v->ino = ino;
    snprintf(v->to, sizeof v->to, "%s", to ? to : "");
}

static void log_fd_write(int fd)
{
    struct stat st;
    if (g.on && fstat(fd, &st) == 0 && S_ISREG(st.st_mode))
        log_ev(EV_WRITE, st.st_dev, st.st_ino, NULL);
}

ssize_t write(int fd, const void *buf, size_t n)
{
    static ssize_t (*f)(int, const void *, size_t);
    if (!f)
        f = (ssize_t (*)(int, const void *, size_t))real("write");
    ssize_t r = f(fd, buf, n);
    if (r > 0)
        log_fd_write(fd);
    return r;
}

ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    static ssize_t (*f)(int, const void *, size_t, off_t);
    if (!f)
        f = (ssize_t (*)(int, const void *, size_t, off_t))real("pwrite");
    ssize_t r = f(fd, buf, n, off);
    if (r > 0)
        log_fd_write(fd);
    return r;
}

ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    static ssize_t (*f)(int, const void *, size_t, off_t);
    if (!f)
        f = (ssize_t (*)(int, const void *, size_t, off_t))real("pwrite64");
    ssize_t r = f(fd, buf, n, off);
    if (r > 0)
        log_fd_write(fd);
    return r;
}

ssize_t writev(int fd, const struct iovec *iov, int cnt)
{
    static ssize_t (*f)(int, const struct iovec *, int);
    if (!f)
        f = (ssize_t (*)(int, const struct iovec *, int))real("writev");
    ssize_t r = f(fd, iov, cnt);
    if (r > 0)
        log_fd_write(fd);
    return r;
}

ssize_t pwritev(int fd, const struct iovec *iov, int cnt, off_t off)
{
    static ssize_t (*f)(int, const struct iovec *, int, off_t);
    if (!f)
        f = (ssize_t (*)(int, const struct iovec *, int, off_t))real("pwritev");
    ssize_t r = f(fd, iov, cnt, off);
    if (r > 0)
        log_fd_write(fd);
    return r;
}

/* fsync and fdatasync: both make the file's data durable. */
static int sync_common(int fd, int (*f)(int))
{
    struct stat st;
    if (g.on && fstat(fd, &st) == 0) {
        int dir = S_ISDIR(st.st_mode);
        if ((dir && g.fail_dir_sync) || (!dir && g.fail_file_sync)) {
            errno = EIO;
            return -1;
        }
        int r = f(fd);
        if (r == 0)
            log_ev(dir ? EV_DIRSYNC : EV_SYNC, st.st_dev, st.st_ino, NULL);
        return r;
    }
    return f(fd);
}

int fsync(int fd)
{
    static int (*f)(int);
    if (!f)
        f = (int (*)(int))real("fsync");
    return sync_common(fd, f);
}

int fdatasync(int fd)
{
    static int (*f)(int);
    if (!f)
        f = (int (*)(int))real("fdatasync");
    return sync_common(fd, f);
}

int rename(const char *from, const char *to)
{
    static int (*f)(const char *, const char *);
    if (!f)
        f = (int (*)(const char *, const char *))real("rename");
    struct stat st;
    int known = g.on && lstat(from, &st) == 0;
    if (g.on && g.fail_rename) {
        errno = EXDEV;
        return -1;
    }
    int r = f(from, to);
    if (r == 0 && known)
        log_ev(EV_RENAME, st.st_dev, st.st_ino, to);
    return r;
}

int renameat(int dfrom, const char *from, int dto, const char *to)
{
    static int (*f)(int, const char *, int, const char *);
    if (!f)
        f = (int (*)(int, const char *, int, const char *))real("renameat");
    struct stat st;
    int known = g.on && fstatat(dfrom, from, &st, AT_SYMLINK_NOFOLLOW) == 0;
    if (g.on && g.fail_rename) {
        errno = EXDEV;
        return -1;
    }
    int r = f(dfrom, from, dto, to);
    if (r == 0 && known)
        log_ev(EV_RENAME, st.st_dev, st.st_ino, to);
    return r;
}

int link(const char *from, const char *to)
{
    static int (*f)(const char *, const char *);
    if (!f)
        f = (int (*)(const char *, const char *))real("link");
    struct stat st;
    int known = g.on && lstat(from, &st) == 0;
    int r = f(from, to);
    if (r == 0 && known)
        log_ev(EV_LINK, st.st_dev, st.st_ino, to);
    return r;
}

int linkat(int dfrom, const char *from, int dto, const char *to, int flags)
{
    static int (*f)(int, const char *, int, const char *, int);
    if (!f)
        f = (int (*)(int, const char *, int, const char *, int))real("linkat");
    struct stat st;
    int known = g.on && fstatat(dfrom, from, &st, AT_SYMLINK_NOFOLLOW) == 0;
    int r = f(dfrom, from, dto, to, flags);
    if (r == 0 && known)
        log_ev(EV_LINK, st.st_dev, st.st_ino, to);
    return r;
}

/* ---- helpers -------------------------------------------------------------- */

static void log_start(void)
{
    g.n = 0;
    g.overflow = 0;
    g.on = 1;
}

static void log_stop(void) { g.on = 0; }

static const char *kind_name(int k)
{
    static const char *const names[] = {"write", "fsync", "fsync(dir)",
                                        "rename", "link"};
    return names[k];
}

static void log_print(const char *why)
{
    fprintf(stderr, "  call log (%s), %d events:\n", why, g.n);
    for (int i = 0; i < g.n; i++)
        fprintf(stderr, "    %3d %-10s inode %llu %s\n", i,
                kind_name(g.log[i].kind), (unsigned long long)g.log[i].ino,
                g.log[i].to);
}

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        *n = 0;
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long k = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)k + 1);
    *n = fread(b, 1, (size_t)k, f);
    fclose(f);
    return b;
}

/* Files in the session's directory other than the session itself. */
static int count_others(const char *dir, const char *base)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *de;
    while (d && (de = readdir(d)) != NULL)
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..") &&
            strcmp(de->d_name, base))
            n++;
    if (d)
        closedir(d);
    return n;
}

/* Begin a transaction of `stage` on path and stage a small dataset. */
static ss_file *stage_group(th_state *t, const char *path, const char *stage,
                            enum ss_create create, double v)
{
    ss_file *s = NULL;
    bf_err e;
    bf_err_clear(&e);
    char dset[64];
    double x[64];
    for (int i = 0; i < 64; i++)
        x[i] = v + i;
    snprintf(dset, sizeof dset, "/%s/x", stage);
    if (ss_begin(path, stage, create, 5, &s, &e) != 0 ||
        ss_write_vector(s, dset, 64, x, "1", &e) != 0) {
        TH_CHECK(t, !"could not stage a group");
        fprintf(stderr, "  %s\n", e.msg);
        ss_close(s);
        return NULL;
    }
    return s;
}

/* The order on the file now at `path` (inode st), published by `publish`
 * (EV_RENAME or EV_LINK) onto path, then its directory dir_st synced. */
static void check_order(th_state *t, const char *path, const struct stat *st,
                        const struct stat *dir_st, int publish)
{
    int last_write = -1, n_writes = 0, sync = -1, pub = -1, dsync = -1;
    int writes_after_sync = 0, other_publish = 0;
    TH_CHECK(t, !g.overflow);
    for (int i = 0; i < g.n; i++) {
        const ev *v = &g.log[i];
        int mine = v->dev == st->st_dev && v->ino == st->st_ino;
        switch (v->kind) {
        case EV_WRITE:
            if (mine) {
                n_writes++;
                last_write = i;
                writes_after_sync += sync >= 0;
            }
            break;
        case EV_SYNC:
            if (mine && pub < 0)
                sync = i; /* the last sync before the publish */
            break;
        case EV_RENAME:
        case EV_LINK:
            if (mine && strcmp(v->to, path) == 0) {
                if (v->kind == publish && pub < 0)
                    pub = i;
                else
                    other_publish++;
            }
            break;
        case EV_DIRSYNC:
            if (v->dev == dir_st->st_dev && v->ino == dir_st->st_ino &&
                pub >= 0 && dsync < 0)
                dsync = i;
            break;
        }
    }
    int ok = 1;
    ok &= TH_CHECK(t, n_writes > 0);        /* the content was written ... */
    ok &= TH_CHECK(t, sync > last_write);   /* ... then synced ...         */
    ok &= TH_CHECK(t, writes_after_sync == 0);
    ok &= TH_CHECK(t, pub > sync);          /* ... then put at the path ... */
    ok &= TH_CHECK(t, other_publish == 0);
    ok &= TH_CHECK(t, dsync > pub);         /* ... then the name synced    */
    if (!ok)
        log_print(publish == EV_RENAME ? "replace" : "create");
}

/* ---- the tests ------------------------------------------------------------ */

/* A directory of its own for each test (count_others sees only it). */
static void session_paths(char *dir, size_t nd, char *path, size_t np,
                          const char *name)
{
    char sub[128];
    snprintf(sub, sizeof sub, "durability-%s", name);
    th_tmp(dir, nd, sub);
    mkdir(dir, 0777);
    snprintf(path, np, "%s/%s", dir, name);
}

/* Creating a session: write, fsync, link(2) onto the path, fsync dir. */
static void test_create_order(th_state *t)
{
    char dir[512], path[600];
    session_paths(dir, sizeof dir, path, sizeof path, "create.h5");
    unlink(path);
    ss_file *s = stage_group(t, path, "xsens", SS_CREATE_YES, 1);
    if (!s)
        return;
    bf_err e;
    bf_err_clear(&e);
    log_start();
    int rc = ss_commit(s, "xsens rec.mvnx create.h5", &e);
    log_stop();
    ss_close(s);
    TH_EQ(t, rc, 0);
    struct stat st, dst;
    TH_CHECK(t, stat(path, &st) == 0 && stat(dir, &dst) == 0);
    check_order(t, path, &st, &dst, EV_LINK);
    TH_EQ(t, count_others(dir, "create.h5"), 0);
}

/* Replacing a session: write, fsync, rename(2) over it, fsync dir. */
static void test_replace_order(th_state *t)
{
    char dir[512], path[600];
    session_paths(dir, sizeof dir, path, sizeof path, "replace.h5");
    unlink(path);
    ss_file *s = stage_group(t, path, "xsens", SS_CREATE_YES, 1);
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, s && ss_commit(s, "xsens", &e) == 0);
    ss_close(s);
    struct stat before;
    TH_CHECK(t, stat(path, &before) == 0);
    s = stage_group(t, path, "pca", SS_CREATE_NO, 2);
    if (!s)
        return;
    log_start();
    int rc = ss_commit(s, "pca replace.h5", &e);
    log_stop();
    ss_close(s);
    TH_EQ(t, rc, 0);
    struct stat st, dst;
    TH_CHECK(t, stat(path, &st) == 0 && stat(dir, &dst) == 0);
    TH_CHECK(t, st.st_ino != before.st_ino); /* a new file replaced it */
    check_order(t, path, &st, &dst, EV_RENAME);
    TH_EQ(t, count_others(dir, "replace.h5"), 0);
}

/* A commit that cannot make the new file durable (fsync fails), or cannot
 * put it in place (rename fails), fails with an I/O error naming the
 * session and leaves it byte-identical, with no temporary file. */
static void test_faults_leave_session(th_state *t)
{
    char dir[512], path[600];
    session_paths(dir, sizeof dir, path, sizeof path, "fault.h5");
    unlink(path);
    ss_file *s = stage_group(t, path, "xsens", SS_CREATE_YES, 1);
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, s && ss_commit(s, "xsens", &e) == 0);
    ss_close(s);
    size_t n0;
    char *orig = slurp(path, &n0);
    TH_CHECK(t, orig != NULL && n0 > 0);
    for (int fault = 0; fault < 2 && orig; fault++) {
        s = stage_group(t, path, "pca", SS_CREATE_NO, 2 + fault);
        if (!s)
            break;
        bf_err_clear(&e);
        g.fail_file_sync = fault == 0;
        g.fail_rename = fault == 1;
        log_start();
        int rc = ss_commit(s, "pca fault.h5", &e);
        log_stop();
        g.fail_file_sync = g.fail_rename = 0;
        ss_close(s);
        TH_EQ(t, rc, BF_EX_IOERR);
        TH_CHECK(t, strstr(e.msg, path) != NULL);
        TH_CHECK(t, strstr(e.msg, "unchanged") != NULL);
        size_t n1;
        char *now = slurp(path, &n1);
        int same = now && n1 == n0 && memcmp(now, orig, n0) == 0;
        if (!TH_CHECK(t, same))
            fprintf(stderr, "  fault %s: the session changed\n",
                    fault ? "rename" : "fsync");
        free(now);
        TH_EQ(t, count_others(dir, "fault.h5"), 0);
        /* and the session still reads, without the failed group */
        ss_file *r = NULL;
        TH_CHECK(t, ss_open_read(path, &r, &e) == 0 &&
                        ss_exists(r, "/xsens/x") && !ss_exists(r, "/pca"));
        ss_close(r);
    }
    free(orig);
    /* a directory that cannot be synced: the new content is in place, but
     * the commit says it may not survive a crash */
    s = stage_group(t, path, "pca", SS_CREATE_NO, 9);
    if (!s)
        return;
    bf_err_clear(&e);
    g.fail_dir_sync = 1;
    log_start();
    int rc = ss_commit(s, "pca fault.h5", &e);
    log_stop();
    g.fail_dir_sync = 0;
    ss_close(s);
    TH_EQ(t, rc, BF_EX_IOERR);
    TH_CHECK(t, strstr(e.msg, path) != NULL);
    TH_CHECK(t, strstr(e.msg, "directory") != NULL);
    ss_file *r = NULL;
    TH_CHECK(t, ss_open_read(path, &r, &e) == 0 && ss_exists(r, "/pca/x"));
    ss_close(r);
    TH_EQ(t, count_others(dir, "fault.h5"), 0);
}

/* The log sees what it must: without these, the order checks above would
 * pass on an empty log. */
static void test_interposer_sees_calls(th_state *t)
{
    char dir[512], a[600], b[600];
    session_paths(dir, sizeof dir, a, sizeof a, "probe.a");
    snprintf(b, sizeof b, "%s/probe.b", dir);
    log_start();
    int fd = open(a, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    TH_CHECK(t, fd >= 0);
    TH_EQ(t, write(fd, "x", 1), 1);
    TH_EQ(t, pwrite(fd, "y", 1, 1), 1);
    TH_EQ(t, fsync(fd), 0);
    close(fd);
    TH_EQ(t, rename(a, b), 0);
    log_stop();
    TH_EQ(t, g.n, 3); /* the two writes are one event */
    if (g.n == 3) {
        TH_EQ(t, g.log[0].kind, EV_WRITE);
        TH_EQ(t, g.log[1].kind, EV_SYNC);
        TH_EQ(t, g.log[2].kind, EV_RENAME);
        TH_CHECK(t, strcmp(g.log[2].to, b) == 0);
        TH_CHECK(t, g.log[0].ino == g.log[2].ino);
    }
    unlink(b);
}

int main(void)
{
    th_state t = TH_INIT("test_durability");
    TH_RUN(&t, test_interposer_sees_calls);
    TH_RUN(&t, test_create_order);
    TH_RUN(&t, test_replace_order);
    TH_RUN(&t, test_faults_leave_session);
    return th_done(&t);
}
