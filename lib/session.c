/* session.c - the session file: HDF5 I/O, transactions, locks, provenance
 * (see session.h and design.md "The session file"). */
#include "session.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <xxhash.h>

#define CHUNK_MIN_BYTES (64u << 10)   /* smaller datasets are contiguous */
#define CHUNK_BYTES (256u << 10)      /* target size of one chunk */
#define DEFLATE_LEVEL 4
#define HASH_BLOCK_BYTES (1u << 20)   /* ss_hash_dataset reads this much */
#define LOCK_POLL_NS 20000000L        /* lock retry interval: 20 ms */

struct ss_file {
    char *path;
    char *stage;      /* NULL for a reader */
    char *group;      /* "/<stage>" */
    int lock_fd;      /* flock'd session file; -1 while creating */
    hid_t old_fid;    /* the file as it was; H5I_INVALID_HID while creating */
    hid_t new_fid;    /* the transaction's new file */
    char *tmp_path;   /* new file's name while it must be removed on close */
    int tmp_fd;       /* flock'd new file (marks it live for cleaners) */
    int creating;     /* no session existed at ss_begin */
    int committed;
    mode_t mode;      /* permissions for the new file */
};

/* ---------------------------------------------------------------------- */
/* HDF5 error reports                                                       */

/* Innermost HDF5 error description (with errno text when the VFD gives
 * one), then the stack is cleared. */
typedef struct h5_detail { char text[512]; int taken; } h5_detail;

static herr_t h5_walk(unsigned n, const H5E_error2_t *err, void *data)
{
    h5_detail *d = data;
    (void)n;
    if (d->taken || !err->desc)
        return 0;
    const char *m = strstr(err->desc, "error message = '");
    if (m) {
        m += strlen("error message = '");
        const char *end = strchr(m, '\'');
        size_t k = end ? (size_t)(end - m) : strlen(m);
        if (k >= sizeof d->text)
            k = sizeof d->text - 1;
        memcpy(d->text, m, k);
        d->text[k] = '\0';
    } else {
        snprintf(d->text, sizeof d->text, "%s", err->desc);
    }
    d->taken = 1;
    return 0;
}

static const char *h5_why(h5_detail *d)
{
    d->text[0] = '\0';
    d->taken = 0;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk, d);
    H5Eclear2(H5E_DEFAULT);
    return d->text[0] ? d->text : "unknown HDF5 error";
}

/* bf_fail with "<path>: <obj>: <what> (HDF5: <innermost error>)". */
static int h5_fail(const ss_file *s, bf_err *e, int code, const char *obj,
                   const char *what)
{
    h5_detail d;
    const char *why = h5_why(&d);
    if (obj)
        return bf_fail(e, code, "%s: %s: %s (HDF5: %s)", s->path, obj, what,
                       why);
    return bf_fail(e, code, "%s: %s (HDF5: %s)", s->path, what, why);
}

/* ---------------------------------------------------------------------- */
/* property lists and small helpers                                         */

static hid_t make_fapl(void)
{
    hid_t p = H5Pcreate(H5P_FILE_ACCESS);
    if (p < 0)
        return p;
    /* v1.8 format: readable by every HDF5 >= 1.8 (MATLAB, h5py, HDFView),
     * and no timestamps in object headers. */
    H5Pset_libver_bounds(p, H5F_LIBVER_V18, H5F_LIBVER_V18);
    /* We hold our own flock(2) on the file; HDF5's would conflict. */
    H5Pset_file_locking(p, 0, 1);
    /* H5Fclose fails (instead of silently deferring) if objects are open. */
    H5Pset_fclose_degree(p, H5F_CLOSE_SEMI);
    return p;
}

static hid_t make_gcpl(hid_t cls)
{
    hid_t p = H5Pcreate(cls);
    if (p >= 0)
        H5Pset_obj_track_times(p, 0);
    return p;
}

static void close_id(hid_t *id, herr_t (*fn)(hid_t))
{
    if (*id >= 0)
        fn(*id);
    *id = H5I_INVALID_HID;
}

static hid_t vlen_str_type(void)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0)
        return t;
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
}

/* UTC time "YYYY-MM-DDTHH:MM:SSZ": now, or SOURCE_DATE_EPOCH if set. */
static void utc_now(char buf[32])
{
    time_t t = time(NULL);
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    if (sde && *sde) {
        char *end;
        long long v = strtoll(sde, &end, 10);
        if (*end == '\0' && v >= 0)
            t = (time_t)v;
    }
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(buf, 32, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

static void hex16(uint64_t h, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

/* 1 if every prefix of `path` ("/a", "/a/b", ...) is a link in fid and the
 * last names an object. */
static int path_exists(hid_t fid, const char *path)
{
    if (fid < 0 || !path || path[0] != '/')
        return 0;
    if (path[1] == '\0')
        return 1;
    size_t n = strlen(path);
    char *buf = bf_malloc(n + 1);
    int ok = 1;
    for (size_t i = 1; i <= n && ok; i++) {
        if (path[i] == '/' || path[i] == '\0') {
            memcpy(buf, path, i);
            buf[i] = '\0';
            ok = H5Lexists(fid, buf, H5P_DEFAULT) > 0;
        }
    }
    if (ok)
        ok = H5Oexists_by_name(fid, path, H5P_DEFAULT) > 0;
    free(buf);
    H5Eclear2(H5E_DEFAULT);
    return ok;
}

/* Stage whose group holds an object ("/euler/angles" -> "euler"). */
static void first_component(const char *obj, char *out, size_t n)
{
    const char *p = obj[0] == '/' ? obj + 1 : obj;
    size_t k = strcspn(p, "/");
    if (k >= n)
        k = n - 1;
    memcpy(out, p, k);
    out[k] = '\0';
}

static int missing(const ss_file *s, const char *obj, bf_err *e)
{
    char st[128];
    if (s->old_fid < 0)
        return bf_fail(e, BF_EX_NOINPUT,
                       "%s: %s: not found (the session is being created "
                       "by this transaction)", s->path, obj);
    first_component(obj, st, sizeof st);
    return bf_fail(e, BF_EX_NOINPUT,
                   "%s: %s: no such dataset or group (written by the '%s' "
                   "stage: run it first)", s->path, obj, st);
}

/* ---------------------------------------------------------------------- */
/* locks and files                                                          */

/* flock(fd, op) retrying until `deadline` (monotonic seconds).  Returns 0,
 * EWOULDBLOCK on timeout or another errno. */
static int lock_until(int fd, int op, double deadline)
{
    for (;;) {
        if (flock(fd, op | LOCK_NB) == 0)
            return 0;
        if (errno == EINTR)
            continue;
        if (errno != EWOULDBLOCK)
            return errno;
        if (bf_now() >= deadline)
            return EWOULDBLOCK;
        struct timespec ts = {0, LOCK_POLL_NS};
        nanosleep(&ts, NULL);
    }
}

/* Open `path` and flock it (op), making sure that after locking the path
 * still names the locked inode (a committing writer may have renamed a new
 * file over it: then retry on the new one).  *fd = -1 and 0 returned when
 * the file does not exist. */
static int open_locked(const char *path, int op, double wait_s, int *fd,
                       struct stat *st, bf_err *e)
{
    double deadline = bf_now() + (wait_s > 0 ? wait_s : 0);
    *fd = -1;
    for (;;) {
        int f = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (f < 0) {
            if (errno == ENOENT)
                return 0;
            return bf_fail(e, errno == EACCES ? BF_EX_NOINPUT : BF_EX_IOERR,
                           "%s: cannot open: %s", path, strerror(errno));
        }
        if (fstat(f, st) != 0 || !S_ISREG(st->st_mode)) {
            close(f);
            return bf_fail(e, BF_EX_DATAERR,
                           "%s: not a regular file (expected an HDF5 "
                           "session file)", path);
        }
        int r = lock_until(f, op, deadline);
        if (r == EWOULDBLOCK) {
            close(f);
            return bf_fail(e, BF_EX_IOERR,
                           "%s: locked by another %s (waited %.0f s); run "
                           "again when it has finished", path,
                           op == LOCK_EX ? "program using it"
                                         : "program writing it",
                           wait_s > 0 ? wait_s : 0);
        }
        if (r != 0) {
            close(f);
            return bf_fail(e, BF_EX_IOERR, "%s: cannot lock: %s", path,
                           strerror(r));
        }
        struct stat now;
        if (stat(path, &now) == 0 && now.st_ino == st->st_ino &&
            now.st_dev == st->st_dev) {
            *fd = f;
            return 0;
        }
        close(f); /* replaced (or removed) while we waited: look again */
    }
}

/* Does the open file carry the HDF5 signature (at 0, 512, 1024, ...)? */
static int has_hdf5_signature(int fd, off_t size)
{
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n',
                                         0x1a, '\n'};
    for (off_t off = 0; off + 8 <= size; off = off ? off * 2 : 512) {
        unsigned char b[8];
        if (pread(fd, b, 8, off) != 8)
            return 0;
        if (memcmp(b, sig, 8) == 0)
            return 1;
    }
    return 0;
}

/* Read an integer-valued numeric attribute; 0 if absent. */
static int attr_int(hid_t obj, const char *name, long long *v)
{
    if (H5Aexists(obj, name) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return 0;
    }
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    hid_t t = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
    hid_t sp = a >= 0 ? H5Aget_space(a) : H5I_INVALID_HID;
    int ok = 0;
    if (t >= 0 && sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1) {
        H5T_class_t c = H5Tget_class(t);
        if (c == H5T_INTEGER) {
            ok = H5Aread(a, H5T_NATIVE_LLONG, v) >= 0;
        } else if (c == H5T_FLOAT) {
            double d;
            ok = H5Aread(a, H5T_NATIVE_DOUBLE, &d) >= 0;
            *v = (long long)d;
        }
    }
    close_id(&sp, H5Sclose);
    close_id(&t, H5Tclose);
    close_id(&a, H5Aclose);
    H5Eclear2(H5E_DEFAULT);
    return ok;
}

/* Open the (locked) session with HDF5 and check it is ours. */
static int open_h5(ss_file *s, int fd, const struct stat *st, bf_err *e)
{
    int rc = 0;
    hid_t fapl = H5I_INVALID_HID, root = H5I_INVALID_HID;
    if (!has_hdf5_signature(fd, st->st_size)) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: not an HDF5 file (expected a bodyflight session; "
                     "create one with xsens2h5)", s->path);
        goto done;
    }
    fapl = make_fapl();
    s->old_fid = H5Fopen(s->path, H5F_ACC_RDONLY, fapl);
    if (s->old_fid < 0) {
        rc = h5_fail(s, e, BF_EX_DATAERR, NULL,
                     "cannot be read as HDF5 (truncated or damaged?)");
        goto done;
    }
    root = H5Gopen2(s->old_fid, "/", H5P_DEFAULT);
    long long v;
    if (root < 0 || !attr_int(root, "schema_version", &v)) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: not a bodyflight session (no integer root "
                     "attribute schema_version)", s->path);
        goto done;
    }
    if (v > BF_SCHEMA_VERSION || v < 1) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: schema_version %lld is %s; this bodyflight (%s) "
                     "reads schema_version %d%s", s->path, v,
                     v < 1 ? "invalid" : "newer than this program knows",
                     BF_VERSION, BF_SCHEMA_VERSION,
                     v < 1 ? "" : ": use a newer bodyflight");
        goto done;
    }
done:
    close_id(&root, H5Gclose);
    close_id(&fapl, H5Pclose);
    return rc;
}

static ss_file *ss_new(const char *path)
{
    ss_file *s = bf_calloc(1, sizeof *s);
    s->path = bf_strdup(path);
    s->lock_fd = -1;
    s->tmp_fd = -1;
    s->old_fid = H5I_INVALID_HID;
    s->new_fid = H5I_INVALID_HID;
    return s;
}

int ss_open_read_wait(const char *path, double wait_s, ss_file **out,
                      bf_err *e)
{
    struct stat st;
    int rc;
    ss_file *s = ss_new(path);
    *out = NULL;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    rc = open_locked(path, LOCK_SH, wait_s, &s->lock_fd, &st, e);
    if (rc == 0 && s->lock_fd < 0)
        rc = bf_fail(e, BF_EX_NOINPUT, "%s: no such session file", path);
    if (rc == 0)
        rc = open_h5(s, s->lock_fd, &st, e);
    if (rc) {
        ss_close(s);
        return rc;
    }
    *out = s;
    return 0;
}

int ss_open_read(const char *path, ss_file **out, bf_err *e)
{
    return ss_open_read_wait(path, SS_READ_WAIT_S, out, e);
}

/* Directory part and base name of a path ("a/b.h5" -> "a", "b.h5"). */
static void split_path(const char *path, char **dir, char **base)
{
    const char *sl = strrchr(path, '/');
    if (!sl) {
        *dir = bf_strdup(".");
        *base = bf_strdup(path);
    } else {
        size_t k = sl == path ? 1 : (size_t)(sl - path);
        *dir = bf_malloc(k + 1);
        memcpy(*dir, path, k);
        (*dir)[k] = '\0';
        *base = bf_strdup(sl + 1);
    }
}

/* Is `name` ".<base>.XXXXXX.tmp" (X lowercase hex): a transaction file? */
static int is_temp_name(const char *name, const char *base)
{
    size_t nb = strlen(base), n = strlen(name);
    if (n != nb + 12 || name[0] != '.' || strncmp(name + 1, base, nb) != 0 ||
        name[nb + 1] != '.' || strcmp(name + nb + 8, ".tmp") != 0)
        return 0;
    for (size_t i = nb + 2; i < nb + 8; i++)
        if (!((name[i] >= '0' && name[i] <= '9') ||
              (name[i] >= 'a' && name[i] <= 'f')))
            return 0;
    return 1;
}

/* Remove transaction files of this session whose writer is gone (killed):
 * a live writer holds a flock on its file.  A name that is a second link
 * to the session itself (a creator killed between link and unlink) goes
 * too.  Called with the session's exclusive lock held. */
static void clean_stale(const char *dir, const char *base,
                        const struct stat *session)
{
    DIR *d = opendir(dir);
    struct dirent *de;
    if (!d)
        return;
    while ((de = readdir(d)) != NULL) {
        if (!is_temp_name(de->d_name, base))
            continue;
        size_t n = strlen(dir) + strlen(de->d_name) + 2;
        char *p = bf_malloc(n);
        snprintf(p, n, "%s/%s", dir, de->d_name);
        int f = open(p, O_RDONLY | O_CLOEXEC);
        struct stat st;
        if (f >= 0) {
            if (fstat(f, &st) == 0 && st.st_ino == session->st_ino &&
                st.st_dev == session->st_dev)
                unlink(p);
            else if (flock(f, LOCK_EX | LOCK_NB) == 0)
                unlink(p);
            close(f);
        }
        free(p);
    }
    closedir(d);
}

/* Create and flock the transaction's new file beside the session (st:
 * the locked session, unless creating). */
static int make_temp(ss_file *s, const struct stat *st, bf_err *e)
{
    char *dir, *base;
    int rc = 0;
    split_path(s->path, &dir, &base);
    if (!s->creating)
        clean_stale(dir, base, st);
    size_t n = strlen(dir) + strlen(base) + 16;
    char *p = bf_malloc(n);
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    for (unsigned attempt = 0;; attempt++) {
        struct { long long pid, sec, nsec, attempt; const void *self; } seed =
            {getpid(), ts.tv_sec, ts.tv_nsec, attempt, s};
        unsigned long x = (unsigned long)(ss_hash_bytes(&seed, sizeof seed) &
                                          0xffffffu);
        snprintf(p, n, "%s/.%s.%06lx.tmp", dir, base, x);
        int f = open(p, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (f >= 0) {
            if (flock(f, LOCK_EX | LOCK_NB) != 0 ||
                (!s->creating && fchmod(f, s->mode) != 0)) {
                rc = bf_fail(e, BF_EX_CANTCREAT, "%s: cannot prepare: %s", p,
                             strerror(errno));
                unlink(p);
                close(f);
                goto done;
            }
            s->tmp_fd = f;
            s->tmp_path = p;
            p = NULL;
            goto done;
        }
        if (errno != EEXIST || attempt > 100) {
            rc = bf_fail(e, BF_EX_CANTCREAT,
                         "%s: cannot create a new session file in %s: %s",
                         s->path, dir, strerror(errno));
            goto done;
        }
    }
done:
    free(p);
    free(dir);
    free(base);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* attributes                                                               */

/* Replace attribute `name` of obj with a scalar variable-length string. */
static herr_t put_attr_str(hid_t obj, const char *name, const char *val)
{
    herr_t r = -1;
    hid_t t = vlen_str_type(), sp = H5Screate(H5S_SCALAR), a = -1;
    if (H5Aexists(obj, name) > 0)
        H5Adelete(obj, name);
    if (t >= 0 && sp >= 0)
        a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0)
        r = H5Awrite(a, t, &val);
    close_id(&a, H5Aclose);
    close_id(&sp, H5Sclose);
    close_id(&t, H5Tclose);
    return r;
}

static herr_t put_attr_strs(hid_t obj, const char *name, size_t n,
                            const char *const *vals)
{
    herr_t r = -1;
    hsize_t d = n;
    hid_t t = vlen_str_type(), sp = H5Screate_simple(1, &d, NULL), a = -1;
    if (H5Aexists(obj, name) > 0)
        H5Adelete(obj, name);
    if (t >= 0 && sp >= 0)
        a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0)
        r = n ? H5Awrite(a, t, vals) : 0;
    close_id(&a, H5Aclose);
    close_id(&sp, H5Sclose);
    close_id(&t, H5Tclose);
    return r;
}

static herr_t put_attr_num(hid_t obj, const char *name, hid_t ftype,
                           hid_t mtype, const void *val)
{
    herr_t r = -1;
    hid_t sp = H5Screate(H5S_SCALAR), a = -1;
    if (H5Aexists(obj, name) > 0)
        H5Adelete(obj, name);
    if (sp >= 0)
        a = H5Acreate2(obj, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0)
        r = H5Awrite(a, mtype, val);
    close_id(&a, H5Aclose);
    close_id(&sp, H5Sclose);
    return r;
}

/* Read a string attribute (scalar or 1-D, fixed or variable length) as
 * *n malloc'd strings.  Returns 0, or -1 if not a string attribute. */
static int get_attr_strs(hid_t a, size_t *n, char ***out)
{
    int rc = -1;
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a), mt = H5I_INVALID_HID;
    char *buf = NULL;
    *n = 0;
    *out = NULL;
    if (t < 0 || sp < 0 || H5Tget_class(t) != H5T_STRING)
        goto done;
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    if (np < 0)
        goto done;
    size_t k = (size_t)np;
    char **v = bf_calloc(k ? k : 1, sizeof *v);
    if (H5Tis_variable_str(t) > 0) {
        mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
        char **raw = bf_calloc(k ? k : 1, sizeof *raw);
        if (k && H5Aread(a, mt, raw) < 0) {
            free(raw);
            free(v);
            goto done;
        }
        for (size_t i = 0; i < k; i++)
            v[i] = bf_strdup(raw[i] ? raw[i] : "");
        if (k)
            H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, raw);
        free(raw);
    } else {
        size_t len = H5Tget_size(t);
        mt = H5Tcopy(t);
        buf = bf_calloc(k ? k : 1, len + 1);
        if (k && H5Aread(a, mt, buf) < 0) {
            free(v);
            goto done;
        }
        for (size_t i = 0; i < k; i++) {
            const char *src = buf + i * len;
            size_t m = strnlen(src, len);
            while (m && src[m - 1] == ' ' &&
                   H5Tget_strpad(t) == H5T_STR_SPACEPAD)
                m--;
            v[i] = bf_malloc(m + 1);
            memcpy(v[i], src, m);
            v[i][m] = '\0';
        }
    }
    *n = k;
    *out = v;
    rc = 0;
done:
    free(buf);
    close_id(&mt, H5Tclose);
    close_id(&sp, H5Sclose);
    close_id(&t, H5Tclose);
    H5Eclear2(H5E_DEFAULT);
    return rc;
}

/* Copy every attribute of src to dst (name order), except dimension-scale
 * bookkeeping (re-made by reattach_scales), `skip`, and attributes holding
 * references (they cannot point into another file). */
static int copy_attrs(hid_t src, hid_t dst, const char *skip)
{
    H5O_info_t info;
    if (H5Oget_info2(src, &info, H5O_INFO_NUM_ATTRS) < 0)
        return -1;
    for (hsize_t i = 0; i < info.num_attrs; i++) {
        int bad = 0;
        hid_t a = H5Aopen_by_idx(src, ".", H5_INDEX_NAME, H5_ITER_INC, i,
                                 H5P_DEFAULT, H5P_DEFAULT);
        hid_t ft = H5I_INVALID_HID, mt = H5I_INVALID_HID;
        hid_t sp = H5I_INVALID_HID, da = H5I_INVALID_HID;
        char name[256];
        void *buf = NULL;
        if (a < 0 || H5Aget_name(a, sizeof name, name) < 0) {
            bad = 1;
            goto next;
        }
        if (!strcmp(name, "DIMENSION_LIST") ||
            !strcmp(name, "REFERENCE_LIST") || (skip && !strcmp(name, skip)))
            goto next;
        ft = H5Aget_type(a);
        sp = H5Aget_space(a);
        if (ft < 0 || sp < 0) {
            bad = 1;
            goto next;
        }
        if (H5Tdetect_class(ft, H5T_REFERENCE) > 0)
            goto next;
        mt = H5Tget_native_type(ft, H5T_DIR_ASCEND);
        hssize_t np = H5Sget_simple_extent_npoints(sp);
        if (mt < 0 || np < 0) {
            bad = 1;
            goto next;
        }
        buf = bf_calloc((size_t)np ? (size_t)np : 1, H5Tget_size(mt));
        if (H5Aread(a, mt, buf) < 0) {
            bad = 1;
            goto next;
        }
        da = H5Acreate2(dst, name, ft, sp, H5P_DEFAULT, H5P_DEFAULT);
        if (da < 0 || H5Awrite(da, mt, buf) < 0)
            bad = 1;
        H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, buf);
    next:
        free(buf);
        close_id(&da, H5Aclose);
        close_id(&mt, H5Tclose);
        close_id(&sp, H5Sclose);
        close_id(&ft, H5Tclose);
        close_id(&a, H5Aclose);
        if (bad)
            return -1;
    }
    return 0;
}

/* ---------------------------------------------------------------------- */
/* copying the other stages' groups                                         */

typedef struct name_list { size_t n, cap; char **v; int *kind; } name_list;

static void nl_add(name_list *l, const char *name, int kind)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 16;
        l->v = bf_realloc(l->v, l->cap * sizeof *l->v);
        l->kind = bf_realloc(l->kind, l->cap * sizeof *l->kind);
    }
    l->v[l->n] = bf_strdup(name);
    l->kind[l->n++] = kind;
}

static void nl_free(name_list *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    free(l->kind);
    l->n = l->cap = 0;
    l->v = NULL;
    l->kind = NULL;
}

static herr_t collect_link(hid_t g, const char *name, const H5L_info_t *info,
                           void *data)
{
    (void)g;
    nl_add(data, name, (int)info->type);
    return 0;
}

static herr_t collect_obj(hid_t o, const char *name, const H5O_info_t *info,
                          void *data)
{
    (void)o;
    nl_add(data, name, (int)info->type);
    return 0;
}

typedef struct scale_ctx { char name[1024]; } scale_ctx;

static herr_t scale_name(hid_t did, unsigned dim, hid_t sid, void *data)
{
    scale_ctx *c = data;
    (void)did;
    (void)dim;
    if (H5Iget_name(sid, c->name, sizeof c->name) <= 0)
        c->name[0] = '\0';
    return 1; /* visit one scale at a time (see reattach_scales) */
}

/* Re-create the dimension-scale attachments of dataset `path` (absolute)
 * in the new file, pointing to the same paths as in the old one. */
static int reattach_scales(hid_t old_fid, hid_t new_fid, const char *path)
{
    int rc = 0;
    hid_t so = H5Dopen2(old_fid, path, H5P_DEFAULT), sn = H5I_INVALID_HID;
    hid_t sp = so >= 0 ? H5Dget_space(so) : H5I_INVALID_HID;
    int rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    for (int d = 0; d < rank && rc == 0; d++) {
        int ns = H5DSget_num_scales(so, (unsigned)d);
        for (int k = 0; k < ns && rc == 0; k++) {
            scale_ctx c = {""};
            int idx = k;
            if (H5DSiterate_scales(so, (unsigned)d, &idx, scale_name, &c) < 0 ||
                !c.name[0] || !path_exists(new_fid, c.name))
                continue; /* scale not in the new file (stage's own group) */
            if (sn < 0)
                sn = H5Dopen2(new_fid, path, H5P_DEFAULT);
            hid_t sc = H5Dopen2(new_fid, c.name, H5P_DEFAULT);
            if (sn < 0 || sc < 0 || H5DSattach_scale(sn, sc, (unsigned)d) < 0)
                rc = -1;
            close_id(&sc, H5Dclose);
        }
    }
    H5Eclear2(H5E_DEFAULT);
    close_id(&sn, H5Dclose);
    close_id(&sp, H5Sclose);
    close_id(&so, H5Dclose);
    return rc;
}

/* Copy top-level object `name` with H5Ocopy (data chunks are copied as
 * stored), then its attributes object by object (H5Ocopy's own attribute
 * copy breaks dimension-scale references across files in HDF5 1.10), then
 * re-attach its dimension scales. */
static int copy_tree(ss_file *s, const char *name, bf_err *e)
{
    int rc = 0;
    name_list objs = {0};
    hid_t ocp = H5Pcreate(H5P_OBJECT_COPY), top = H5I_INVALID_HID;
    char path[1024], what[1100];
    snprintf(what, sizeof what, "/%s", name);
    if (ocp < 0 || H5Pset_copy_object(ocp, H5O_COPY_WITHOUT_ATTR_FLAG) < 0 ||
        H5Ocopy(s->old_fid, name, s->new_fid, name, ocp, H5P_DEFAULT) < 0) {
        rc = h5_fail(s, e, BF_EX_IOERR, what, "cannot copy into the new file");
        goto done;
    }
    top = H5Oopen(s->old_fid, name, H5P_DEFAULT);
    if (top < 0 || H5Ovisit2(top, H5_INDEX_NAME, H5_ITER_INC, collect_obj,
                             &objs, H5O_INFO_BASIC) < 0) {
        rc = h5_fail(s, e, BF_EX_DATAERR, what, "cannot list its objects");
        goto done;
    }
    for (int pass = 0; pass < 2 && rc == 0; pass++) {
        for (size_t i = 0; i < objs.n && rc == 0; i++) {
            if (!strcmp(objs.v[i], "."))
                snprintf(path, sizeof path, "/%s", name);
            else
                snprintf(path, sizeof path, "/%s/%s", name, objs.v[i]);
            if (pass == 0) {
                hid_t a = H5Oopen(s->old_fid, path, H5P_DEFAULT);
                hid_t b = H5Oopen(s->new_fid, path, H5P_DEFAULT);
                if (a < 0 || b < 0 || copy_attrs(a, b, NULL) < 0)
                    rc = h5_fail(s, e, BF_EX_IOERR, path,
                                 "cannot copy attributes into the new file");
                close_id(&a, H5Oclose);
                close_id(&b, H5Oclose);
            } else if (objs.kind[i] == H5O_TYPE_DATASET &&
                       reattach_scales(s->old_fid, s->new_fid, path) < 0) {
                rc = h5_fail(s, e, BF_EX_IOERR, path,
                             "cannot re-attach dimension scales");
            }
        }
    }
done:
    nl_free(&objs);
    close_id(&top, H5Oclose);
    close_id(&ocp, H5Pclose);
    return rc;
}

/* Fill the new file: root attributes and every top-level link of the old
 * file except the stage's own group. */
static int copy_session(ss_file *s, bf_err *e)
{
    int rc = 0;
    name_list links = {0};
    hid_t ro = H5Gopen2(s->old_fid, "/", H5P_DEFAULT);
    hid_t rn = H5Gopen2(s->new_fid, "/", H5P_DEFAULT);
    char *val = NULL;
    if (ro < 0 || rn < 0 || copy_attrs(ro, rn, "history") < 0) {
        rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot copy root attributes");
        goto done;
    }
    if (H5Literate(ro, H5_INDEX_NAME, H5_ITER_INC, NULL, collect_link,
                   &links) < 0) {
        rc = h5_fail(s, e, BF_EX_DATAERR, "/", "cannot list the groups");
        goto done;
    }
    for (size_t i = 0; i < links.n && rc == 0; i++) {
        const char *nm = links.v[i];
        if (!strcmp(nm, s->stage))
            continue;
        if (links.kind[i] == H5L_TYPE_HARD) {
            rc = copy_tree(s, nm, e);
            continue;
        }
        H5L_info_t li;
        if (H5Lget_info(ro, nm, &li, H5P_DEFAULT) < 0)
            continue;
        val = bf_malloc(li.u.val_size + 1);
        if (H5Lget_val(ro, nm, val, li.u.val_size, H5P_DEFAULT) < 0) {
            free(val);
            val = NULL;
            continue;
        }
        herr_t r = 0;
        if (li.type == H5L_TYPE_SOFT) {
            val[li.u.val_size] = '\0';
            r = H5Lcreate_soft(val, rn, nm, H5P_DEFAULT, H5P_DEFAULT);
        } else if (li.type == H5L_TYPE_EXTERNAL) {
            const char *ef, *eo;
            unsigned fl;
            if (H5Lunpack_elink_val(val, li.u.val_size, &fl, &ef, &eo) >= 0)
                r = H5Lcreate_external(ef, eo, rn, nm, H5P_DEFAULT,
                                       H5P_DEFAULT);
        }
        free(val);
        val = NULL;
        if (r < 0)
            rc = h5_fail(s, e, BF_EX_IOERR, nm, "cannot copy link");
    }
done:
    nl_free(&links);
    close_id(&rn, H5Gclose);
    close_id(&ro, H5Gclose);
    return rc;
}

static int valid_stage(const char *stage)
{
    if (!stage || !*stage || !strcmp(stage, ".") || !strcmp(stage, ".."))
        return 0;
    for (const char *p = stage; *p; p++)
        if (*p == '/' || *p == ' ' || *p == '\n')
            return 0;
    return 1;
}

/* The transaction's new file, created on first need: root attributes of
 * a new session, or a copy of the old file without the stage's group.
 * Returns 0 or an error naming the file (the session is unchanged). */
static int ensure_new(ss_file *s, bf_err *e)
{
    int rc = 0;
    hid_t fcpl = H5I_INVALID_HID, fapl = H5I_INVALID_HID;
    hid_t root = H5I_INVALID_HID;
    if (s->new_fid >= 0)
        return 0;
    if (!s->stage || s->committed || !s->tmp_path)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: not in an open write "
                       "transaction", s->path);
    fcpl = make_gcpl(H5P_FILE_CREATE);
    fapl = make_fapl();
    s->new_fid = H5Fcreate(s->tmp_path, H5F_ACC_TRUNC, fcpl, fapl);
    if (s->new_fid < 0) {
        rc = h5_fail(s, e, BF_EX_CANTCREAT, NULL,
                     "cannot create the new session file");
        goto done;
    }
    if (s->creating) {
        char when[32], sw[64];
        int v = BF_SCHEMA_VERSION;
        utc_now(when);
        snprintf(sw, sizeof sw, "%s %s", BF_NAME, BF_VERSION);
        root = H5Gopen2(s->new_fid, "/", H5P_DEFAULT);
        if (root < 0 ||
            put_attr_num(root, "schema_version", H5T_STD_I32LE, H5T_NATIVE_INT,
                         &v) < 0 ||
            put_attr_str(root, "software", sw) < 0 ||
            put_attr_str(root, "created", when) < 0)
            rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot write root attributes");
    } else {
        rc = copy_session(s, e);
    }
done:
    close_id(&root, H5Gclose);
    close_id(&fapl, H5Pclose);
    close_id(&fcpl, H5Pclose);
    if (rc && s->new_fid >= 0) {
        if (H5Fclose(s->new_fid) < 0)
            H5Eclear2(H5E_DEFAULT);
        s->new_fid = H5I_INVALID_HID;
    }
    return rc;
}

int ss_begin(const char *path, const char *stage, enum ss_create create,
             double wait_s, ss_file **out, bf_err *e)
{
    struct stat st;
    int rc = 0;
    ss_file *s = ss_new(path);
    *out = NULL;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (!valid_stage(stage)) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "%s: invalid stage name '%s'", path,
                     stage ? stage : "(null)");
        goto done;
    }
    s->stage = bf_strdup(stage);
    s->group = bf_malloc(strlen(stage) + 2);
    sprintf(s->group, "/%s", stage);
    rc = open_locked(path, LOCK_EX, wait_s, &s->lock_fd, &st, e);
    if (rc)
        goto done;
    if (s->lock_fd < 0) {
        if (create != SS_CREATE_YES) {
            rc = bf_fail(e, BF_EX_NOINPUT,
                         "%s: no such session file (create it with "
                         "xsens2h5)", path);
            goto done;
        }
        s->creating = 1;
    } else {
        s->mode = st.st_mode & 07777;
        rc = open_h5(s, s->lock_fd, &st, e);
        if (rc)
            goto done;
    }
    rc = make_temp(s, &st, e);
    if (rc)
        goto done;
    /* a new session is written at once (root attributes); an existing one
     * is copied only when the stage writes (ensure_new): an up-to-date
     * stage never copies the file */
    if (s->creating)
        rc = ensure_new(s, e);
done:
    if (rc) {
        ss_close(s);
        return rc;
    }
    *out = s;
    return 0;
}

/* Old history lines + one new line (at most SS_HISTORY_MAX kept). */
static int write_history(ss_file *s, const char *command_line, bf_err *e)
{
    int rc = 0;
    size_t n = 0;
    char **old = NULL, when[32];
    hid_t ro = H5I_INVALID_HID, a = H5I_INVALID_HID;
    hid_t rn = H5Gopen2(s->new_fid, "/", H5P_DEFAULT);
    if (s->old_fid >= 0) {
        ro = H5Gopen2(s->old_fid, "/", H5P_DEFAULT);
        if (ro >= 0 && H5Aexists(ro, "history") > 0)
            a = H5Aopen(ro, "history", H5P_DEFAULT);
        if (a >= 0 && get_attr_strs(a, &n, &old) < 0)
            n = 0;
        H5Eclear2(H5E_DEFAULT);
    }
    utc_now(when);
    const char *cl = command_line ? command_line : "";
    size_t len = strlen(when) + strlen(s->stage) + strlen(BF_VERSION) +
                 strlen(cl) + 4;
    char *line = bf_malloc(len);
    snprintf(line, len, "%s %s %s %s", when, s->stage, BF_VERSION, cl);
    for (char *p = line; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    size_t keep = n + 1 > SS_HISTORY_MAX ? SS_HISTORY_MAX - 1 : n;
    const char **lines = bf_calloc(keep + 1, sizeof *lines);
    for (size_t i = 0; i < keep; i++)
        lines[i] = old[n - keep + i];
    lines[keep] = line;
    if (rn < 0 || put_attr_strs(rn, "history", keep + 1, lines) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot write history");
    free(lines);
    free(line);
    ss_free_strings(old, n);
    close_id(&a, H5Aclose);
    close_id(&ro, H5Gclose);
    close_id(&rn, H5Gclose);
    return rc;
}

static int fsync_dir(const char *path)
{
    char *dir, *base;
    split_path(path, &dir, &base);
    int f = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC), r = -1;
    if (f >= 0) {
        r = fsync(f);
        close(f);
    }
    free(dir);
    free(base);
    return r;
}

int ss_commit(ss_file *s, const char *command_line, bf_err *e)
{
    int rc;
    if (!s->stage || s->committed || !s->tmp_path)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: no open transaction to commit",
                       s->path);
    rc = ensure_new(s, e);
    if (rc)
        return rc;
    rc = write_history(s, command_line, e);
    if (rc)
        return rc;
    herr_t r = H5Fclose(s->new_fid);
    s->new_fid = H5I_INVALID_HID;
    if (r < 0)
        return h5_fail(s, e, BF_EX_IOERR, NULL,
                       "cannot finish writing the new session file; the "
                       "session is unchanged");
    if (fsync(s->tmp_fd) != 0)
        return bf_fail(e, BF_EX_IOERR,
                       "%s: cannot sync the new session file: %s; the "
                       "session is unchanged", s->path, strerror(errno));
    if (s->creating) {
        if (link(s->tmp_path, s->path) != 0) {
            int err = errno;
            if (err == EEXIST)
                return bf_fail(e, BF_EX_CANTCREAT,
                               "%s: created by another program while this "
                               "stage ran; run the stage again", s->path);
            return bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create: %s",
                           s->path, strerror(err));
        }
        unlink(s->tmp_path);
    } else if (rename(s->tmp_path, s->path) != 0) {
        return bf_fail(e, BF_EX_IOERR,
                       "%s: cannot replace the session file: %s; it is "
                       "unchanged", s->path, strerror(errno));
    }
    free(s->tmp_path);
    s->tmp_path = NULL;
    s->committed = 1;
    if (fsync_dir(s->path) != 0)
        return bf_fail(e, BF_EX_IOERR,
                       "%s: written, but cannot sync its directory: %s",
                       s->path, strerror(errno));
    return 0;
}

void ss_close(ss_file *s)
{
    if (!s)
        return;
    if (s->new_fid >= 0 && H5Fclose(s->new_fid) < 0)
        H5Eclear2(H5E_DEFAULT);
    if (s->tmp_path)
        unlink(s->tmp_path);
    if (s->tmp_fd >= 0)
        close(s->tmp_fd);
    if (s->old_fid >= 0 && H5Fclose(s->old_fid) < 0)
        H5Eclear2(H5E_DEFAULT);
    if (s->lock_fd >= 0)
        close(s->lock_fd);
    free(s->tmp_path);
    free(s->group);
    free(s->stage);
    free(s->path);
    free(s);
}

const char *ss_path(const ss_file *s)
{
    return s->path;
}

/* ---------------------------------------------------------------------- */
/* reading                                                                  */

int ss_exists(ss_file *s, const char *obj)
{
    return path_exists(s->old_fid, obj);
}

/* Open dataset `dset` of the old file. */
static int open_dset(ss_file *s, const char *dset, hid_t *did, bf_err *e)
{
    *did = H5I_INVALID_HID;
    if (!path_exists(s->old_fid, dset))
        return missing(s, dset, e);
    H5O_info_t info;
    if (H5Oget_info_by_name2(s->old_fid, dset, &info, H5O_INFO_BASIC,
                             H5P_DEFAULT) < 0 ||
        info.type != H5O_TYPE_DATASET) {
        H5Eclear2(H5E_DEFAULT);
        return bf_fail(e, BF_EX_DATAERR, "%s: %s: is not a dataset", s->path,
                       dset);
    }
    *did = H5Dopen2(s->old_fid, dset, H5P_DEFAULT);
    if (*did < 0)
        return h5_fail(s, e, BF_EX_DATAERR, dset, "cannot open");
    return 0;
}

/* Shape of an open dataset; rank > 3 is an error. */
static int dset_shape(ss_file *s, hid_t did, const char *dset, int *rank,
                      hsize_t dims[3], bf_err *e)
{
    hid_t sp = H5Dget_space(did);
    int r = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    if (r < 0 || r > 3) {
        close_id(&sp, H5Sclose);
        if (r < 0)
            return h5_fail(s, e, BF_EX_DATAERR, dset, "cannot read its shape");
        return bf_fail(e, BF_EX_DATAERR, "%s: %s: rank %d, expected at most 3",
                       s->path, dset, r);
    }
    dims[0] = dims[1] = dims[2] = 1;
    H5Sget_simple_extent_dims(sp, dims, NULL);
    close_id(&sp, H5Sclose);
    *rank = r;
    return 0;
}

static const char *class_name(H5T_class_t c)
{
    switch (c) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return "float";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_REFERENCE: return "reference";
    case H5T_ENUM: return "enum";
    default: return "non-numeric";
    }
}

static H5T_class_t dset_class(hid_t did)
{
    hid_t t = H5Dget_type(did);
    H5T_class_t c = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    close_id(&t, H5Tclose);
    return c;
}

int ss_read(ss_file *s, const char *dset, int *rank, size_t dims[3],
            double **data, bf_err *e)
{
    hid_t did;
    hsize_t hd[3];
    int r, rc;
    *data = NULL;
    rc = open_dset(s, dset, &did, e);
    if (rc == 0)
        rc = dset_shape(s, did, dset, &r, hd, e);
    if (rc == 0) {
        H5T_class_t c = dset_class(did);
        if (c != H5T_FLOAT && c != H5T_INTEGER)
            rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: is a %s dataset, expected "
                         "numbers", s->path, dset, class_name(c));
    }
    if (rc == 0) {
        size_t n = (size_t)hd[0] * (size_t)hd[1] * (size_t)hd[2];
        double *buf = bf_malloc(n * sizeof *buf);
        if (n && H5Dread(did, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                         H5P_DEFAULT, buf) < 0) {
            free(buf);
            rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot read");
        } else {
            *rank = r;
            for (int i = 0; i < 3; i++)
                dims[i] = (size_t)hd[i];
            *data = buf;
        }
    }
    close_id(&did, H5Dclose);
    return rc;
}

int ss_read_matrix(ss_file *s, const char *dset, size_t expect_rows,
                   size_t expect_cols, size_t *rows, size_t *cols,
                   double **data, bf_err *e)
{
    int rank, rc;
    size_t d[3];
    *data = NULL;
    rc = ss_read(s, dset, &rank, d, data, e);
    if (rc)
        return rc;
    if (rank > 2)
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: %s: expected a matrix, found rank %d (%zu x %zu x "
                     "%zu)", s->path, dset, rank, d[0], d[1], d[2]);
    else if (expect_rows && d[0] != expect_rows)
        rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: expected %zu rows, found %zu",
                     s->path, dset, expect_rows, d[0]);
    else if (expect_cols && d[1] != expect_cols)
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: %s: expected %zu columns, found %zu", s->path, dset,
                     expect_cols, d[1]);
    if (rc) {
        free(*data);
        *data = NULL;
        return rc;
    }
    *rows = d[0];
    *cols = d[1];
    return 0;
}

/* Read every string of an open 1-D (or scalar) string dataset. */
static int read_dset_strings(ss_file *s, hid_t did, const char *dset,
                             size_t *n, char ***strs, bf_err *e)
{
    int rc = 0, rank;
    hsize_t hd[3];
    hid_t ft = H5Dget_type(did), mt = H5I_INVALID_HID, sp = H5I_INVALID_HID;
    char *buf = NULL;
    char **raw = NULL, **v = NULL;
    size_t k = 0;
    if (ft < 0 || H5Tget_class(ft) != H5T_STRING) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: is not a string dataset",
                     s->path, dset);
        goto done;
    }
    rc = dset_shape(s, did, dset, &rank, hd, e);
    if (rc)
        goto done;
    if (rank > 1) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: rank %d, expected a 1-D list "
                     "of strings", s->path, dset, rank);
        goto done;
    }
    k = (size_t)hd[0];
    v = bf_calloc(k ? k : 1, sizeof *v);
    if (H5Tis_variable_str(ft) > 0) {
        mt = H5Tget_native_type(ft, H5T_DIR_ASCEND);
        raw = bf_calloc(k ? k : 1, sizeof *raw);
        if (k && H5Dread(did, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw) < 0) {
            rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot read");
            goto done;
        }
        for (size_t i = 0; i < k; i++)
            v[i] = bf_strdup(raw[i] ? raw[i] : "");
        sp = H5Dget_space(did);
        if (k)
            H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, raw);
    } else {
        size_t len = H5Tget_size(ft);
        mt = H5Tcopy(ft);
        buf = bf_calloc(k ? k : 1, len + 1);
        if (k && H5Dread(did, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
            rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot read");
            goto done;
        }
        for (size_t i = 0; i < k; i++) {
            const char *src = buf + i * len;
            size_t m = strnlen(src, len);
            while (m && src[m - 1] == ' ' &&
                   H5Tget_strpad(ft) == H5T_STR_SPACEPAD)
                m--;
            v[i] = bf_malloc(m + 1);
            memcpy(v[i], src, m);
            v[i][m] = '\0';
        }
    }
done:
    if (rc) {
        ss_free_strings(v, k);
        v = NULL;
        k = 0;
    }
    *n = k;
    *strs = v;
    free(raw);
    free(buf);
    close_id(&sp, H5Sclose);
    close_id(&mt, H5Tclose);
    close_id(&ft, H5Tclose);
    return rc;
}

int ss_read_strings(ss_file *s, const char *dset, size_t *n, char ***strs,
                    bf_err *e)
{
    hid_t did;
    *n = 0;
    *strs = NULL;
    int rc = open_dset(s, dset, &did, e);
    if (rc == 0)
        rc = read_dset_strings(s, did, dset, n, strs, e);
    close_id(&did, H5Dclose);
    return rc;
}

void ss_free_strings(char **strs, size_t n)
{
    if (!strs)
        return;
    for (size_t i = 0; i < n; i++)
        free(strs[i]);
    free(strs);
}

int ss_read_ints(ss_file *s, const char *dset, size_t *n, long long **data,
                 bf_err *e)
{
    hid_t did;
    hsize_t hd[3];
    int rank;
    *n = 0;
    *data = NULL;
    int rc = open_dset(s, dset, &did, e);
    if (rc == 0)
        rc = dset_shape(s, did, dset, &rank, hd, e);
    if (rc == 0 && dset_class(did) != H5T_INTEGER)
        rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: is a %s dataset, expected "
                     "integers", s->path, dset, class_name(dset_class(did)));
    if (rc == 0 && rank > 1)
        rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: rank %d, expected 1-D",
                     s->path, dset, rank);
    if (rc == 0) {
        size_t k = (size_t)hd[0];
        long long *buf = bf_malloc(k * sizeof *buf);
        if (k && H5Dread(did, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                         buf) < 0) {
            free(buf);
            rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot read");
        } else {
            *n = k;
            *data = buf;
        }
    }
    close_id(&did, H5Dclose);
    return rc;
}

int ss_list_groups(ss_file *s, size_t *n, char ***names, bf_err *e)
{
    name_list l = {0};
    *n = 0;
    *names = NULL;
    if (s->old_fid < 0)
        return 0;
    hid_t root = H5Gopen2(s->old_fid, "/", H5P_DEFAULT);
    int rc = 0;
    if (root < 0 || H5Literate(root, H5_INDEX_NAME, H5_ITER_INC, NULL,
                               collect_link, &l) < 0)
        rc = h5_fail(s, e, BF_EX_DATAERR, "/", "cannot list the groups");
    close_id(&root, H5Gclose);
    char **v = bf_calloc(l.n ? l.n : 1, sizeof *v);
    size_t k = 0;
    for (size_t i = 0; i < l.n && rc == 0; i++) {
        H5O_info_t info;
        if (H5Oget_info_by_name2(s->old_fid, l.v[i], &info, H5O_INFO_BASIC,
                                 H5P_DEFAULT) >= 0 &&
            info.type == H5O_TYPE_GROUP)
            v[k++] = bf_strdup(l.v[i]);
        H5Eclear2(H5E_DEFAULT);
    }
    nl_free(&l);
    if (rc) {
        ss_free_strings(v, k);
        return rc;
    }
    *n = k;
    *names = v;
    return 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int ss_list_children(ss_file *s, const char *group, size_t *n, char ***names,
                     bf_err *e)
{
    name_list l = {0};
    H5O_info_t info;
    hid_t g = H5I_INVALID_HID;
    int rc = 0;
    *n = 0;
    *names = NULL;
    if (!path_exists(s->old_fid, group))
        return missing(s, group, e);
    if (H5Oget_info_by_name2(s->old_fid, group, &info, H5O_INFO_BASIC,
                             H5P_DEFAULT) < 0 || info.type != H5O_TYPE_GROUP) {
        H5Eclear2(H5E_DEFAULT);
        return bf_fail(e, BF_EX_DATAERR, "%s: %s: not a group", s->path, group);
    }
    g = H5Gopen2(s->old_fid, group, H5P_DEFAULT);
    if (g < 0 || H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, NULL, collect_link,
                            &l) < 0)
        rc = h5_fail(s, e, BF_EX_DATAERR, group, "cannot list the group");
    close_id(&g, H5Gclose);
    if (rc) {
        nl_free(&l);
        return rc;
    }
    qsort(l.v, l.n, sizeof *l.v, cmp_str);
    *n = l.n;
    *names = l.n ? l.v : bf_calloc(1, sizeof **names);
    if (!l.n)
        free(l.v);
    free(l.kind);
    return 0;
}

/* Open attribute `name` of `obj` in the old file. */
static int open_attr(ss_file *s, const char *obj, const char *name, hid_t *a,
                     bf_err *e)
{
    *a = H5I_INVALID_HID;
    if (!path_exists(s->old_fid, obj))
        return missing(s, obj, e);
    if (H5Aexists_by_name(s->old_fid, obj, name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return bf_fail(e, BF_EX_NOINPUT, "%s: %s: no attribute '%s'", s->path,
                       obj, name);
    }
    *a = H5Aopen_by_name(s->old_fid, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (*a < 0)
        return h5_fail(s, e, BF_EX_DATAERR, obj, "cannot open attribute");
    return 0;
}

int ss_read_attr_string(ss_file *s, const char *obj, const char *name,
                        char **value, bf_err *e)
{
    hid_t a;
    size_t n = 0;
    char **v = NULL;
    *value = NULL;
    int rc = open_attr(s, obj, name, &a, e);
    if (rc == 0 && get_attr_strs(a, &n, &v) < 0)
        rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: attribute '%s' is not a "
                     "string", s->path, obj, name);
    if (rc == 0) {
        size_t len = 1;
        for (size_t i = 0; i < n; i++)
            len += strlen(v[i]) + 1;
        char *out = bf_malloc(len), *p = out;
        for (size_t i = 0; i < n; i++) {
            size_t k = strlen(v[i]);
            memcpy(p, v[i], k);
            p += k;
            if (i + 1 < n)
                *p++ = '\n';
        }
        *p = '\0';
        *value = out;
    }
    ss_free_strings(v, n);
    close_id(&a, H5Aclose);
    return rc;
}

int ss_read_attr_double(ss_file *s, const char *obj, const char *name,
                        double *value, bf_err *e)
{
    hid_t a, t = H5I_INVALID_HID, sp = H5I_INVALID_HID;
    int rc = open_attr(s, obj, name, &a, e);
    if (rc == 0) {
        t = H5Aget_type(a);
        sp = H5Aget_space(a);
        H5T_class_t c = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
        if ((c != H5T_FLOAT && c != H5T_INTEGER) ||
            H5Sget_simple_extent_npoints(sp) != 1)
            rc = bf_fail(e, BF_EX_DATAERR, "%s: %s: attribute '%s' is not a "
                         "single number", s->path, obj, name);
        else if (H5Aread(a, H5T_NATIVE_DOUBLE, value) < 0)
            rc = h5_fail(s, e, BF_EX_IOERR, obj, "cannot read attribute");
    }
    close_id(&sp, H5Sclose);
    close_id(&t, H5Tclose);
    close_id(&a, H5Aclose);
    return rc;
}

int ss_dim_scale(ss_file *s, const char *dset, unsigned dim, char **scale,
                 bf_err *e)
{
    hid_t did;
    *scale = NULL;
    if (open_dset(s, dset, &did, e))
        return e->code;
    hid_t sp = H5Dget_space(did);
    int rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    close_id(&sp, H5Sclose);
    if (rank >= 0 && dim < (unsigned)rank &&
        H5DSget_num_scales(did, dim) > 0) {
        scale_ctx c = {""};
        if (H5DSiterate_scales(did, dim, NULL, scale_name, &c) >= 0 &&
            c.name[0])
            *scale = bf_strdup(c.name);
    }
    H5Eclear2(H5E_DEFAULT);
    close_id(&did, H5Dclose);
    return 0;
}

/* ---------------------------------------------------------------------- */
/* writing                                                                  */

/* Check that obj is "/<stage>" (allow_group) or "/<stage>/a/b" with no
 * empty, "." or ".." component; then make sure the new file exists (the
 * first write copies the old file into it). */
static int check_write(ss_file *s, const char *obj, int allow_group,
                       bf_err *e)
{
    if (!s->stage || s->committed || !s->tmp_path)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: not in an open write "
                       "transaction", s->path, obj ? obj : "(null)");
    size_t g = strlen(s->group);
    if (!obj || strncmp(obj, s->group, g) != 0 ||
        (obj[g] != '/' && obj[g] != '\0') || (obj[g] == '\0' && !allow_group))
        return bf_fail(e, BF_EX_SOFTWARE,
                       "%s: %s: the '%s' stage may only write inside %s/",
                       s->path, obj ? obj : "(null)", s->stage, s->group);
    for (const char *p = obj + g; *p;) {
        p++; /* past '/' */
        size_t k = strcspn(p, "/");
        if (k == 0 || (k == 1 && p[0] == '.') ||
            (k == 2 && p[0] == '.' && p[1] == '.'))
            return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: invalid object name",
                           s->path, obj);
        p += k;
    }
    return ensure_new(s, e);
}

/* Create the groups above obj (and obj itself if `self`) in the new file. */
static int make_groups(ss_file *s, const char *obj, int self, bf_err *e)
{
    int rc = 0;
    size_t n = strlen(obj);
    char *buf = bf_malloc(n + 1);
    hid_t gcpl = make_gcpl(H5P_GROUP_CREATE);
    for (size_t i = 1; i <= n && rc == 0; i++) {
        if (obj[i] != '/' && !(obj[i] == '\0' && self))
            continue;
        memcpy(buf, obj, i);
        buf[i] = '\0';
        htri_t ex = H5Lexists(s->new_fid, buf, H5P_DEFAULT);
        if (ex > 0)
            continue;
        hid_t g = H5Gcreate2(s->new_fid, buf, H5P_DEFAULT, gcpl, H5P_DEFAULT);
        if (g < 0)
            rc = h5_fail(s, e, BF_EX_IOERR, buf, "cannot create group");
        close_id(&g, H5Gclose);
    }
    close_id(&gcpl, H5Pclose);
    free(buf);
    return rc;
}

/* Dataset creation properties: no timestamps, no fill; above
 * CHUNK_MIN_BYTES chunked (leading dimension split first, so whole rows
 * stay together) with shuffle + deflate.  Depends on the shape only. */
static hid_t make_dcpl(int rank, const hsize_t *dims, hid_t ft, int compress)
{
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    size_t elsize = H5Tget_size(ft);
    if (p < 0)
        return p;
    H5Pset_obj_track_times(p, 0);
    if (H5Tis_variable_str(ft) <= 0) /* HDF5 needs fills for VL data */
        H5Pset_fill_time(p, H5D_FILL_TIME_NEVER);
    size_t total = elsize;
    for (int i = 0; i < rank; i++)
        total *= (size_t)dims[i];
    if (!compress || rank < 1 || total <= CHUNK_MIN_BYTES)
        return p;
    hsize_t chunk[3];
    size_t budget = CHUNK_BYTES / elsize;
    int d = 0;
    for (; d < rank; d++) {
        size_t rest = 1;
        for (int j = d + 1; j < rank; j++)
            rest *= (size_t)dims[j];
        if (rest <= budget) {
            size_t c = budget / rest;
            chunk[d] = c < dims[d] ? c : dims[d];
            if (chunk[d] < 1)
                chunk[d] = 1;
            for (int j = d + 1; j < rank; j++)
                chunk[j] = dims[j];
            break;
        }
        chunk[d] = 1;
    }
    H5Pset_chunk(p, rank, chunk);
    H5Pset_shuffle(p);
    H5Pset_deflate(p, DEFLATE_LEVEL);
    return p;
}

/* Create dataset `dset` of the new file and write `buf` (memory type mt). */
static int write_dset(ss_file *s, const char *dset, hid_t ft, hid_t mt,
                      int rank, const hsize_t *dims, const void *buf,
                      int compress, const char *units, bf_err *e)
{
    int rc = check_write(s, dset, 0, e);
    hid_t sp = H5I_INVALID_HID, dcpl = H5I_INVALID_HID, d = H5I_INVALID_HID;
    size_t total = 1;
    if (rc)
        return rc;
    for (int i = 0; i < rank; i++)
        total *= (size_t)dims[i];
    if (total && !buf)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: no data", s->path, dset);
    if (path_exists(s->new_fid, dset))
        return bf_fail(e, BF_EX_SOFTWARE,
                       "%s: %s: already written in this transaction", s->path,
                       dset);
    rc = make_groups(s, dset, 0, e);
    if (rc)
        return rc;
    sp = H5Screate_simple(rank, dims, NULL);
    dcpl = make_dcpl(rank, dims, ft, compress);
    if (sp >= 0 && dcpl >= 0)
        d = H5Dcreate2(s->new_fid, dset, ft, sp, H5P_DEFAULT, dcpl,
                       H5P_DEFAULT);
    if (d < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot create dataset");
    else if (total && H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot write");
    else if (units && put_attr_str(d, "units", units) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot write units");
    close_id(&d, H5Dclose);
    close_id(&dcpl, H5Pclose);
    close_id(&sp, H5Sclose);
    return rc;
}

int ss_write(ss_file *s, const char *dset, int rank, const size_t dims[],
             const double *data, const char *units, bf_err *e)
{
    hsize_t hd[3];
    if (rank < 1 || rank > 3)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: rank %d not in 1..3",
                       s->path, dset, rank);
    if (!units || !*units)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: numeric datasets need "
                       "units (\"1\" if none)", s->path, dset);
    for (int i = 0; i < rank; i++)
        hd[i] = dims[i];
    return write_dset(s, dset, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, hd,
                      data, 1, units, e);
}

int ss_write_vector(ss_file *s, const char *dset, size_t n,
                    const double *data, const char *units, bf_err *e)
{
    size_t d[1] = {n};
    return ss_write(s, dset, 1, d, data, units, e);
}

int ss_write_matrix(ss_file *s, const char *dset, size_t rows, size_t cols,
                    const double *data, const char *units, bf_err *e)
{
    size_t d[2] = {rows, cols};
    return ss_write(s, dset, 2, d, data, units, e);
}

int ss_write_strings(ss_file *s, const char *dset, size_t n,
                     const char *const *strs, bf_err *e)
{
    hsize_t d = n;
    const char **v = bf_calloc(n ? n : 1, sizeof *v);
    for (size_t i = 0; i < n; i++)
        v[i] = strs[i] ? strs[i] : "";
    hid_t t = vlen_str_type();
    int rc = write_dset(s, dset, t, t, 1, &d, v, 0, NULL, e);
    close_id(&t, H5Tclose);
    free(v);
    return rc;
}

int ss_write_ints(ss_file *s, const char *dset, size_t n,
                  const long long *data, bf_err *e)
{
    hsize_t d = n;
    return write_dset(s, dset, H5T_STD_I64LE, H5T_NATIVE_LLONG, 1, &d, data, 1,
                      "1", e);
}

/* Open object obj of the new file for attribute writing. */
static int open_for_attr(ss_file *s, const char *obj, hid_t *o, bf_err *e)
{
    *o = H5I_INVALID_HID;
    int rc = check_write(s, obj, 1, e);
    if (rc)
        return rc;
    if (!strcmp(obj, s->group)) {
        rc = make_groups(s, obj, 1, e);
        if (rc)
            return rc;
    } else if (!path_exists(s->new_fid, obj)) {
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: write the object before "
                       "its attributes", s->path, obj);
    }
    *o = H5Oopen(s->new_fid, obj, H5P_DEFAULT);
    if (*o < 0)
        return h5_fail(s, e, BF_EX_IOERR, obj, "cannot open");
    return 0;
}

int ss_write_attr_string(ss_file *s, const char *obj, const char *name,
                         const char *value, bf_err *e)
{
    hid_t o;
    int rc = open_for_attr(s, obj, &o, e);
    if (rc == 0 && put_attr_str(o, name, value ? value : "") < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, obj, "cannot write attribute");
    close_id(&o, H5Oclose);
    return rc;
}

int ss_write_attr_double(ss_file *s, const char *obj, const char *name,
                         double value, bf_err *e)
{
    hid_t o;
    int rc = open_for_attr(s, obj, &o, e);
    if (rc == 0 && put_attr_num(o, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                &value) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, obj, "cannot write attribute");
    close_id(&o, H5Oclose);
    return rc;
}

/* Length of a dimension of dataset `path` of the new file, or -1. */
static long long new_dim(ss_file *s, const char *path, unsigned dim, int *rank)
{
    hid_t d = H5Dopen2(s->new_fid, path, H5P_DEFAULT);
    hid_t sp = d >= 0 ? H5Dget_space(d) : H5I_INVALID_HID;
    hsize_t dims[H5S_MAX_RANK];
    long long r = -1;
    *rank = sp >= 0 ? H5Sget_simple_extent_dims(sp, dims, NULL) : -1;
    if (*rank > 0 && dim < (unsigned)*rank)
        r = (long long)dims[dim];
    close_id(&sp, H5Sclose);
    close_id(&d, H5Dclose);
    H5Eclear2(H5E_DEFAULT);
    return r;
}

int ss_attach_scale(ss_file *s, const char *dset, unsigned dim,
                    const char *scale, const char *label, bf_err *e)
{
    int rc = check_write(s, dset, 0, e);
    if (rc == 0)
        rc = check_write(s, scale, 0, e);
    if (rc)
        return rc;
    const char *sd = strrchr(dset, '/'), *ss = strrchr(scale, '/');
    if (!strcmp(dset, scale))
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: cannot be its own "
                       "dimension scale", s->path, dset);
    if (sd - dset != ss - scale || strncmp(dset, scale, (size_t)(sd - dset)))
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: dimension scale %s must "
                       "be in the same group", s->path, dset, scale);
    int rd, rs;
    long long nd = new_dim(s, dset, dim, &rd), ns = new_dim(s, scale, 0, &rs);
    if (rd < 0 || rs < 0)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: write %s and %s before "
                       "attaching", s->path, dset, dset, scale);
    if (nd < 0)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: has no dimension %u",
                       s->path, dset, dim);
    if (rs != 1 || ns != nd)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: scale %s (length %lld, "
                       "rank %d) does not fit dimension %u (length %lld)",
                       s->path, dset, scale, ns, rs, dim, nd);
    hid_t d = H5Dopen2(s->new_fid, dset, H5P_DEFAULT);
    hid_t c = H5Dopen2(s->new_fid, scale, H5P_DEFAULT);
    if (d < 0 || c < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot open");
    else if (H5DSis_scale(c) <= 0 && H5DSset_scale(c, label ? label : "") < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, scale, "cannot make a dimension scale");
    else if (H5DSattach_scale(d, c, dim) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot attach dimension scale");
    close_id(&c, H5Dclose);
    close_id(&d, H5Dclose);
    return rc;
}

int ss_write_series(ss_file *s, const char *group, size_t n,
                    const ss_series *ts, size_t n_ts, bf_err *e)
{
    size_t lg = strlen(group) + 2;
    char *t = bf_malloc(lg + 4), *d = NULL;
    int rc = 0;
    snprintf(t, lg + 4, "%s/time", group);
    for (size_t i = 0; i < n_ts && !rc; i++) {
        if (!ts[i].data)
            continue;
        size_t ld = lg + strlen(ts[i].name);
        d = bf_realloc(d, ld);
        snprintf(d, ld, "%s/%s", group, ts[i].name);
        rc = ts[i].cols == 1
                 ? ss_write_vector(s, d, n, ts[i].data, ts[i].units, e)
                 : ss_write_matrix(s, d, n, ts[i].cols, ts[i].data,
                                   ts[i].units, e);
        if (!rc)
            rc = ss_attach_scale(s, d, 0, t, "time", e);
    }
    free(t);
    free(d);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* hashing and provenance                                                   */

uint64_t ss_hash_bytes(const void *p, size_t n)
{
    return XXH3_64bits(p, n);
}

static void hash_u64(XXH3_state_t *st, uint64_t v)
{
    unsigned char b[8];
    for (int i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
    XXH3_64bits_update(st, b, 8);
}

int ss_hash_dataset(ss_file *s, const char *dset, uint64_t *h, bf_err *e)
{
    hid_t did, fsp = H5I_INVALID_HID, msp = H5I_INVALID_HID;
    hid_t mt = H5I_INVALID_HID, ft = H5I_INVALID_HID;
    hsize_t dims[H5S_MAX_RANK];
    void *buf = NULL;
    XXH3_state_t *st = NULL;
    int rc = open_dset(s, dset, &did, e);
    if (rc)
        return rc;
    ft = H5Dget_type(did);
    fsp = H5Dget_space(did);
    int rank = fsp >= 0 ? H5Sget_simple_extent_dims(fsp, dims, NULL) : -1;
    H5T_class_t c = ft >= 0 ? H5Tget_class(ft) : H5T_NO_CLASS;
    if (rank < 0 || c == H5T_NO_CLASS) {
        rc = h5_fail(s, e, BF_EX_DATAERR, dset, "cannot read type and shape");
        goto done;
    }
    st = XXH3_createState();
    XXH3_64bits_reset(st);
    hash_u64(st, (uint64_t)c);
    hash_u64(st, (uint64_t)rank);
    size_t total = 1, row = 1;
    for (int i = 0; i < rank; i++) {
        hash_u64(st, dims[i]);
        total *= (size_t)dims[i];
        if (i > 0)
            row *= (size_t)dims[i];
    }
    if (c == H5T_STRING) {
        size_t n;
        char **v;
        rc = read_dset_strings(s, did, dset, &n, &v, e);
        if (rc)
            goto done;
        for (size_t i = 0; i < n; i++) {
            size_t k = strlen(v[i]);
            hash_u64(st, k);
            XXH3_64bits_update(st, v[i], k);
        }
        ss_free_strings(v, n);
    } else if (total > 0) {
        /* Canonical little-endian values, rows streamed in blocks. */
        if (c == H5T_FLOAT)
            mt = H5Tcopy(H5T_IEEE_F64LE);
        else if (c == H5T_INTEGER)
            mt = H5Tcopy(H5T_STD_I64LE);
        else
            mt = H5Tcopy(ft);
        size_t es = H5Tget_size(mt);
        if (rank == 0) {
            buf = bf_malloc(es);
            if (H5Dread(did, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
                rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot read");
                goto done;
            }
            XXH3_64bits_update(st, buf, es);
        } else {
            size_t per = HASH_BLOCK_BYTES / (row * es);
            if (per < 1)
                per = 1;
            if (per > dims[0])
                per = (size_t)dims[0];
            buf = bf_malloc(per * row * es);
            for (hsize_t r0 = 0; r0 < dims[0]; r0 += per) {
                hsize_t start[H5S_MAX_RANK] = {0}, cnt[H5S_MAX_RANK];
                for (int i = 0; i < rank; i++)
                    cnt[i] = dims[i];
                start[0] = r0;
                cnt[0] = dims[0] - r0 < per ? dims[0] - r0 : per;
                close_id(&msp, H5Sclose);
                msp = H5Screate_simple(rank, cnt, NULL);
                if (H5Sselect_hyperslab(fsp, H5S_SELECT_SET, start, NULL, cnt,
                                        NULL) < 0 ||
                    H5Dread(did, mt, msp, fsp, H5P_DEFAULT, buf) < 0) {
                    rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot read");
                    goto done;
                }
                XXH3_64bits_update(st, buf, (size_t)cnt[0] * row * es);
            }
        }
    }
    *h = XXH3_64bits_digest(st);
done:
    if (st)
        XXH3_freeState(st);
    free(buf);
    close_id(&msp, H5Sclose);
    close_id(&fsp, H5Sclose);
    close_id(&mt, H5Tclose);
    close_id(&ft, H5Tclose);
    close_id(&did, H5Dclose);
    return rc;
}

int ss_hash_file(const char *path, uint64_t *h, bf_err *e)
{
    int f, rc = 0;
    if (bf_open_regular(path, "input file", &f, e))
        return e->code;
    XXH3_state_t *st = XXH3_createState();
    XXH3_64bits_reset(st);
    char *buf = bf_malloc(HASH_BLOCK_BYTES);
    for (;;) {
        ssize_t k = read(f, buf, HASH_BLOCK_BYTES);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            rc = bf_fail(e, BF_EX_IOERR, "%s: read error: %s", path,
                         strerror(errno));
            break;
        }
        if (k == 0)
            break;
        XXH3_64bits_update(st, buf, (size_t)k);
    }
    if (rc == 0)
        *h = XXH3_64bits_digest(st);
    free(buf);
    XXH3_freeState(st);
    close(f);
    return rc;
}

/* The `inputs` attribute text: "name hash" lines joined by '\n'. */
static char *inputs_text(const ss_prov *p)
{
    size_t len = 1;
    for (size_t i = 0; i < p->n_inputs; i++)
        len += strlen(p->inputs[i]) + 18;
    char *out = bf_malloc(len), *q = out;
    *q = '\0';
    for (size_t i = 0; i < p->n_inputs; i++) {
        char hx[17];
        hex16(p->input_hashes[i], hx);
        q += sprintf(q, "%s%s %s", i ? "\n" : "", p->inputs[i], hx);
    }
    return out;
}

static int same_attr_str(ss_file *s, const char *obj, const char *name,
                         const char *want)
{
    bf_err e;
    char *v = NULL;
    bf_err_clear(&e);
    int same = ss_read_attr_string(s, obj, name, &v, &e) == 0 &&
               !strcmp(v, want);
    free(v);
    return same;
}

int ss_up_to_date(ss_file *s, const ss_prov *p)
{
    if (!s->stage || s->old_fid < 0 || !path_exists(s->old_fid, s->group))
        return 0;
    hid_t g = H5Gopen2(s->old_fid, s->group, H5P_DEFAULT);
    long long complete = 0;
    int ok = g >= 0 && attr_int(g, "complete", &complete) && complete == 1;
    close_id(&g, H5Gclose);
    char hx[17], *in = inputs_text(p);
    const char *cfg = p->config_yaml ? p->config_yaml : "";
    hex16(ss_hash_bytes(cfg, strlen(cfg)), hx);
    ok = ok && same_attr_str(s, s->group, "program", p->program) &&
         same_attr_str(s, s->group, "version",
                       p->version ? p->version : BF_VERSION) &&
         same_attr_str(s, s->group, "config_hash", hx) &&
         same_attr_str(s, s->group, "inputs", in);
    free(in);
    return ok;
}

int ss_provenance(ss_file *s, const ss_prov *p, bf_err *e)
{
    const char *cfg = p->config_yaml ? p->config_yaml : "";
    char hx[17], *in = inputs_text(p);
    int one = 1, rc;
    hid_t g = H5I_INVALID_HID;
    hex16(ss_hash_bytes(cfg, strlen(cfg)), hx);
    rc = open_for_attr(s, s->group, &g, e);
    if (rc == 0 &&
        (put_attr_str(g, "program", p->program ? p->program : s->stage) < 0 ||
         put_attr_str(g, "version", p->version ? p->version : BF_VERSION) < 0 ||
         put_attr_str(g, "config", cfg) < 0 ||
         put_attr_str(g, "config_hash", hx) < 0 ||
         put_attr_str(g, "inputs", in) < 0 ||
         put_attr_num(g, "complete", H5T_STD_I32LE, H5T_NATIVE_INT, &one) < 0))
        rc = h5_fail(s, e, BF_EX_IOERR, s->group,
                     "cannot write provenance attributes");
    close_id(&g, H5Oclose);
    free(in);
    return rc;
}
