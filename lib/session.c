/* session.c - the session file: HDF5 I/O, transactions, locks, provenance
 * (see session.h and design.md "The session file"). */
#include "session.h"

#include <assert.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <linux/fs.h> /* FICLONE */

#include <hdf5.h>
#include <hdf5_hl.h>
#include <xxhash.h>

#include "h5probe.h"
#include "lock.h"
#include "sfd.h"
#include "zpool.h"

#define CHUNK_MIN_BYTES (64u << 10)   /* smaller datasets are contiguous */
#define CHUNK_BYTES (256u << 10)      /* target size of one chunk */
#define DEFLATE_LEVEL 4
#define HASH_BLOCK_BYTES (1u << 20)   /* ss_hash_dataset reads this much */
#define LOCK_POLL_NS 20000000L        /* lock retry interval: 20 ms */
#define PROBE_TIMEOUT_S 10.0          /* per top-level group (h5probe.h) */

struct ss_file {
    char *path;       /* as given (messages) */
    char *real;       /* the file itself: symbolic links resolved */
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
    sfd_status io;    /* write errors of the new file (sfd.h) */
    hp_report damage; /* damaged top-level groups of the old file */
    int probed_all;   /* every top-level group probed (writers: at once) */
    char **probed;    /* readers: groups probed so far (lazily) */
    size_t n_probed;
    char *notes;      /* ss_notes: damaged groups left out, or NULL */
    size_t n_dropped; /* groups left out of the new file */
    zp_pool *zp;      /* chunk compression (created on first use) */
    struct ss_stream *streams; /* open streamed datasets */
    int write_rc;     /* first error of a chunk write, 0 if none */
    int in_place;     /* the new file is a copy of the old one */
    char *lockfile;   /* lock file held (lock.h fallback), or NULL */
    off_t old_size;   /* bytes of the session at ss_begin (0: creating) */
};

static void streams_drop(ss_file *s);
static int streams_open(ss_file *s, bf_err *e);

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
    /* v1.10 format: compact chunk indexes (extensible / fixed arrays: a
     * few hundred bytes per dataset, not a 2 KiB B-tree node) and
     * persistent free-space tracking (make_fcpl).  Readable by HDF5 >=
     * 1.10 (h5py, MATLAB R2021b+, HDFView 3); h5format_convert or
     * h5repack make a copy for older readers.  No timestamps in object
     * headers. */
    H5Pset_libver_bounds(p, H5F_LIBVER_V110, H5F_LIBVER_V110);
    /* We hold our own flock(2) on the file; HDF5's would conflict. */
    H5Pset_file_locking(p, 0, 1);
    /* H5Fclose fails (instead of silently deferring) if objects are open. */
    H5Pset_fclose_degree(p, H5F_CLOSE_SEMI);
    /* A bounded metadata cache (HDF5 lets it grow to 32 MiB): a long
     * streamed import's chunk indexes must not grow the memory used. */
    H5AC_cache_config_t mdc;
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    if (H5Pget_mdc_config(p, &mdc) >= 0) {
        mdc.set_initial_size = 1;
        mdc.initial_size = (size_t)2 << 20;
        mdc.max_size = (size_t)8 << 20;
        mdc.min_size = (size_t)1 << 20;
        H5Pset_mdc_config(p, &mdc);
    }
    return p;
}

static hid_t make_gcpl(hid_t cls)
{
    hid_t p = H5Pcreate(cls);
    if (p >= 0)
        H5Pset_obj_track_times(p, 0);
    return p;
}

/* File creation properties: persistent free-space tracking, so that the
 * space of a group deleted in an in-place commit is reused by later
 * writes, in this session and the next (the file does not grow with
 * reruns). */
static hid_t make_fcpl(void)
{
    hid_t p = make_gcpl(H5P_FILE_CREATE);
    if (p >= 0)
        H5Pset_file_space_strategy(p, H5F_FSPACE_STRATEGY_FSM_AGGR, 1, 1);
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

#define SDE_MAX 253402300799LL /* 9999-12-31T23:59:59Z */

/* UTC time "YYYY-MM-DDTHH:MM:SSZ": now, or SOURCE_DATE_EPOCH if set (the
 * reproducible-builds convention: decimal seconds since 1970-01-01 UTC).
 * A SOURCE_DATE_EPOCH that is not such a number, or beyond year 9999, is
 * a usage error (BF_EX_USAGE) rather than a garbage date in the file. */
static int utc_now(char buf[32], bf_err *e)
{
    time_t t = time(NULL);
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    if (sde && *sde) {
        long long v = 0;
        const char *p = sde;
        for (; *p >= '0' && *p <= '9' && v <= SDE_MAX; p++)
            v = v * 10 + (*p - '0');
        if (*p || v > SDE_MAX)
            return bf_fail(e, BF_EX_USAGE,
                           "SOURCE_DATE_EPOCH='%.40s%s': expected whole "
                           "seconds since 1970-01-01 UTC, 0 to %lld (year "
                           "9999); fix or unset it", sde,
                           strlen(sde) > 40 ? "..." : "", SDE_MAX);
        t = (time_t)v;
    }
    struct tm tm;
    if (!gmtime_r(&t, &tm) ||
        strftime(buf, 32, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
        return bf_fail(e, BF_EX_SOFTWARE, "cannot format the time %lld",
                       (long long)t);
    return 0;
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

/* Top-level group holding an object ("/euler/angles" -> "euler"),
 * malloc'd. */
static char *top_name(const char *obj)
{
    const char *p = obj[0] == '/' ? obj + 1 : obj;
    size_t k = strcspn(p, "/");
    char *out = bf_malloc(k + 1);
    memcpy(out, p, k);
    out[k] = '\0';
    return out;
}

static int missing(const ss_file *s, const char *obj, bf_err *e)
{
    if (s->old_fid < 0)
        return bf_fail(e, BF_EX_NOINPUT,
                       "%s: %s: not found (the session is being created "
                       "by this transaction)", s->path, obj);
    char *st = top_name(obj);
    bf_fail(e, BF_EX_NOINPUT, "%s: %s: no such dataset or group (written "
            "by the '%s' stage: run it first)", s->path, obj, st);
    free(st);
    return e->code;
}

/* Probe top-level group g (NULL: all of them) unless done already, and
 * add what is damaged to s->damage (h5probe.h). */
static void probe_group(ss_file *s, const char *g)
{
    hp_report r;
    if (s->probed_all)
        return;
    for (size_t i = 0; g && i < s->n_probed; i++)
        if (!strcmp(s->probed[i], g))
            return;
    hid_t fapl = make_fapl();
    int rc = hp_probe(s->real, fapl, PROBE_TIMEOUT_S, g, &r);
    int err = errno;
    close_id(&fapl, H5Pclose);
    if (rc != 0) { /* no child: say so where the group is used */
        char why[160];
        snprintf(why, sizeof why, "it could not be checked: no process "
                 "to check it (%s)", strerror(err));
        memset(&r, 0, sizeof r);
        if (g) {
            r.n = 1;
            r.names = bf_calloc(1, sizeof *r.names);
            r.whys = bf_calloc(1, sizeof *r.whys);
            r.names[0] = bf_strdup(g);
            r.whys[0] = bf_strdup(why);
        }
    }
    for (size_t i = 0; i < r.n; i++)
        if (!hp_damage(&s->damage, r.names[i])) {
            size_t k = s->damage.n++;
            s->damage.names = bf_realloc(s->damage.names,
                                         s->damage.n * sizeof(char *));
            s->damage.whys = bf_realloc(s->damage.whys,
                                        s->damage.n * sizeof(char *));
            s->damage.names[k] = r.names[i];
            s->damage.whys[k] = r.whys[i];
            r.names[i] = r.whys[i] = NULL;
        }
    hp_report_free(&r);
    if (!g) {
        s->probed_all = 1;
        return;
    }
    s->probed = bf_realloc(s->probed, (s->n_probed + 1) * sizeof *s->probed);
    s->probed[s->n_probed++] = bf_strdup(g);
}

/* What is wrong with the top-level group holding obj, or NULL; the group
 * is probed on first use. */
static const char *damage_of(ss_file *s, const char *obj)
{
    if (s->old_fid < 0 || !obj)
        return NULL;
    char *g = top_name(obj);
    probe_group(s, g);
    const char *why = hp_damage(&s->damage, g);
    free(g);
    return why;
}

/* BF_EX_DATAERR for obj of a damaged group, naming what rewrites it. */
static int damaged(const ss_file *s, const char *obj, const char *why,
                   bf_err *e)
{
    char *g = top_name(obj);
    if (!strcmp(g, "xsens"))
        bf_fail(e, BF_EX_DATAERR, "%s: %s: the group /%s is damaged (%s); "
                "import the recording again (xsens2h5 --force)", s->path, obj,
                g, why);
    else
        bf_fail(e, BF_EX_DATAERR, "%s: %s: the group /%s is damaged (%s); "
                "run the '%s' stage again to rewrite it", s->path, obj, g,
                why, g);
    free(g);
    return e->code;
}

/* A write of the new file failed (full disk, file size limit, I/O
 * error; sfd.h): the transaction cannot go on. */
static int io_check(const ss_file *s, bf_err *e)
{
    if (!s->io.err)
        return 0;
    return bf_fail(e, BF_EX_IOERR,
                   "%s: cannot write the new session file beside it: %s; "
                   "%s (free some space on that file system, or raise the "
                   "file size limit, and run again)", s->path,
                   strerror(s->io.err),
                   s->creating ? "no session was created"
                               : "the session is unchanged");
}

/* ---------------------------------------------------------------------- */
/* locks and files                                                          */

/* Lock fd (op: LOCK_SH / LOCK_EX) retrying until `deadline` (monotonic
 * seconds), by flock or its fallbacks (lock.h): an OFD fcntl lock where
 * flock is unsupported, the lock file beside `path` where neither works
 * (*lockfile is then set; readers take no lock there).  Returns 0,
 * EWOULDBLOCK on timeout (holder: who holds a lock file) or another
 * errno. */
static int lock_until(int fd, int op, double deadline, const char *path,
                      char **lockfile, char *holder, size_t holder_n)
{
    int excl = op == LOCK_EX, use_file = lk_forced() == LK_FILE, method;
    for (;;) {
        int r = EWOULDBLOCK;
        if (!use_file) {
            r = lk_try(fd, excl, &method);
            if (r == 0)
                return 0;
            if (lk_unsupported(r) && lk_forced() == LK_AUTO)
                use_file = 1; /* neither flock nor fcntl on this mount */
            else if (r != EWOULDBLOCK)
                return r;
        }
        if (use_file) {
            if (!excl || *lockfile)
                return 0;
            r = lk_file_try(path, lockfile, holder, holder_n);
            if (r == 0)
                return 0;
            if (r != EWOULDBLOCK)
                return r;
        }
        if (bf_now() >= deadline)
            return EWOULDBLOCK;
        struct timespec ts = {0, LOCK_POLL_NS};
        nanosleep(&ts, NULL);
    }
}

/* Open `path` and lock it (op), making sure that after locking the path
 * still names the locked inode (a committing writer may have renamed a new
 * file over it: then retry on the new one).  *fd = -1 and 0 returned when
 * the file does not exist.  *lockfile: the lock file taken (lock_until,
 * beside the link's target), released by the caller. */
static int open_locked(const ss_file *s, int op, double wait_s, int *fd,
                       struct stat *st, char **lockfile, bf_err *e)
{
    const char *path = s->path;
    double deadline = bf_now() + (wait_s > 0 ? wait_s : 0);
    *fd = -1;
    for (;;) {
        /* a writer opens it writable when it may: an exclusive fcntl lock
         * (the fallback) needs that; a read-only file is still replaced by
         * rename, so then read-only */
        int f = op == LOCK_EX ? open(s->real, O_RDWR | O_NONBLOCK | O_CLOEXEC)
                              : -1;
        if (f < 0)
            f = open(s->real, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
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
        char holder[320] = "";
        int r = lock_until(f, op, deadline, s->real, lockfile, holder,
                           sizeof holder);
        if (r == EWOULDBLOCK && holder[0]) {
            close(f);
            return bf_fail(e, BF_EX_IOERR,
                           "%s: locked by another program (lock file beside "
                           "it, held by %s; waited %.0f s); run again when "
                           "it has finished, or remove the lock file if no "
                           "bodyflight program runs there", path, holder,
                           wait_s > 0 ? wait_s : 0);
        }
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
        if (stat(s->real, &now) == 0 && now.st_ino == st->st_ino &&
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
    /* libhdf5 crashes on some damaged metadata: find the damage in a
     * child process first, then never touch it (h5probe.h).  A writer
     * copies every group: all are probed now; a reader probes the root
     * now and each group when it first uses it. */
    if (hp_probe(s->real, fapl, PROBE_TIMEOUT_S, s->stage ? NULL : "",
                 &s->damage) != 0) {
        rc = bf_fail(e, BF_EX_IOERR, "%s: cannot start a process to check "
                     "the file: %s", s->path, strerror(errno));
        goto done;
    }
    s->probed_all = s->stage != NULL;
    if (s->damage.file_damaged) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: damaged, cannot be read (%s); restore it from a "
                     "copy, or import the recording again into a new "
                     "session", s->path, s->damage.why);
        goto done;
    }
    s->old_fid = H5Fopen(s->real, H5F_ACC_RDONLY, fapl);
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
    s->real = bf_strdup(path);
    s->lock_fd = -1;
    s->tmp_fd = -1;
    s->old_fid = H5I_INVALID_HID;
    s->new_fid = H5I_INVALID_HID;
    return s;
}

/* Resolve symbolic links in the last component of the path, once: the
 * session is the file a link points to, so that a commit replaces the
 * target (rename in the target's directory) instead of turning the link
 * into a regular file.  A dangling link names the file to create. */
static int resolve_links(ss_file *s, bf_err *e)
{
    char *p = bf_strdup(s->path);
    for (int hops = 0;; hops++) {
        struct stat st;
        if (lstat(p, &st) != 0 || !S_ISLNK(st.st_mode))
            break; /* the file itself, or nothing yet (created there) */
        if (hops >= 40) {
            free(p);
            return bf_fail(e, BF_EX_NOINPUT, "%s: too many levels of "
                           "symbolic links", s->path);
        }
        size_t cap = (size_t)st.st_size + 1;
        if (cap < 2 || cap > (1u << 16))
            cap = 1u << 16;
        char *t = bf_malloc(cap);
        ssize_t k = readlink(p, t, cap - 1);
        if (k < 0) {
            int err = errno;
            free(t);
            free(p);
            return bf_fail(e, BF_EX_NOINPUT, "%s: cannot read the symbolic "
                           "link: %s", s->path, strerror(err));
        }
        t[k] = '\0';
        if (t[0] != '/' && strchr(p, '/')) { /* relative to the link's dir */
            size_t d = (size_t)(strrchr(p, '/') - p) + 1;
            char *j = bf_malloc(d + (size_t)k + 1);
            memcpy(j, p, d);
            memcpy(j + d, t, (size_t)k + 1);
            free(t);
            t = j;
        }
        free(p);
        p = t;
    }
    free(s->real);
    s->real = p;
    return 0;
}

int ss_open_read_wait(const char *path, double wait_s, ss_file **out,
                      bf_err *e)
{
    struct stat st;
    int rc;
    ss_file *s = ss_new(path);
    *out = NULL;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    rc = resolve_links(s, e);
    if (rc == 0)
        rc = open_locked(s, LOCK_SH, wait_s, &s->lock_fd, &st, &s->lockfile,
                         e);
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
        /* writable when possible: an exclusive fcntl lock needs it */
        int f = open(p, O_RDWR | O_CLOEXEC), method, r;
        if (f < 0)
            f = open(p, O_RDONLY | O_CLOEXEC);
        struct stat st;
        if (f >= 0) {
            if (fstat(f, &st) == 0 && st.st_ino == session->st_ino &&
                st.st_dev == session->st_dev)
                unlink(p);
            else if ((r = lk_try(f, 1, &method)) == 0 || lk_unsupported(r))
                unlink(p); /* no live writer holds it */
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
    split_path(s->real, &dir, &base);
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
            int method, lr = lk_try(f, 1, &method);
            if ((lr != 0 && !lk_unsupported(lr)) ||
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
    size_t tsz = H5Tget_size(t);
    if (np < 0 || (double)np * (double)(tsz > 8 ? tsz : 8) > BF_WORK_MAX_BYTES)
        goto done; /* damaged or hostile: not a string we could hold */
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
        char *name = NULL;
        void *buf = NULL;
        ssize_t nl = a >= 0 ? H5Aget_name(a, 0, NULL) : -1;
        if (nl < 0) {
            bad = 1;
            goto next;
        }
        name = bf_malloc((size_t)nl + 1); /* names of any length, kept */
        if (H5Aget_name(a, (size_t)nl + 1, name) < 0) {
            bad = 1;
            goto next;
        }
        if (!hp_attr_copied(name, H5I_INVALID_HID) ||
            (skip && !strcmp(name, skip)))
            goto next;
        ft = H5Aget_type(a);
        sp = H5Aget_space(a);
        if (ft < 0 || sp < 0) {
            bad = 1;
            goto next;
        }
        if (!hp_attr_copied(name, ft))
            goto next;
        mt = H5Tget_native_type(ft, H5T_DIR_ASCEND);
        hssize_t np = H5Sget_simple_extent_npoints(sp);
        if (mt < 0 || np < 0 ||
            (double)np * (double)H5Tget_size(mt) > BF_WORK_MAX_BYTES) {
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
        free(name);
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

typedef struct scale_ctx { char *name; } scale_ctx; /* malloc'd or NULL */

static herr_t scale_name(hid_t did, unsigned dim, hid_t sid, void *data)
{
    scale_ctx *c = data;
    (void)did;
    (void)dim;
    ssize_t n = H5Iget_name(sid, NULL, 0); /* paths of any length */
    if (n > 0) {
        c->name = bf_malloc((size_t)n + 1);
        if (H5Iget_name(sid, c->name, (size_t)n + 1) <= 0) {
            free(c->name);
            c->name = NULL;
        }
    }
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
            scale_ctx c = {NULL};
            int idx = k;
            if (H5DSiterate_scales(so, (unsigned)d, &idx, scale_name, &c) < 0 ||
                !c.name || !path_exists(new_fid, c.name)) {
                free(c.name);
                continue; /* scale not in the new file (stage's own group) */
            }
            if (sn < 0)
                sn = H5Dopen2(new_fid, path, H5P_DEFAULT);
            hid_t sc = H5Dopen2(new_fid, c.name, H5P_DEFAULT);
            if (sn < 0 || sc < 0 || H5DSattach_scale(sn, sc, (unsigned)d) < 0)
                rc = -1;
            close_id(&sc, H5Dclose);
            free(c.name);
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
    size_t nw = strlen(name) + 2;
    char *path = NULL, *what = bf_malloc(nw); /* paths of any length */
    snprintf(what, nw, "/%s", name);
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
            size_t np = nw + strlen(objs.v[i]) + 1;
            path = bf_realloc(path, np);
            if (!strcmp(objs.v[i], "."))
                snprintf(path, np, "/%s", name);
            else
                snprintf(path, np, "/%s/%s", name, objs.v[i]);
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
    free(path);
    free(what);
    nl_free(&objs);
    close_id(&top, H5Oclose);
    close_id(&ocp, H5Pclose);
    return rc;
}

/* Record that damaged top-level object `name` is left out of the new
 * file (ss_notes). */
static void note_dropped(ss_file *s, const char *name, const char *why)
{
    size_t old = s->notes ? strlen(s->notes) : 0;
    size_t add = strlen(name) * 2 + strlen(why) + 200;
    s->notes = bf_realloc(s->notes, old + add);
    snprintf(s->notes + old, add,
             "%s/%s is damaged (%s): it is left out of the new file, and "
             "the damaged file is kept beside it; run the '%s' stage to "
             "write it again", old ? "\n" : "", name, why,
             strcmp(name, "xsens") ? name : "xsens2h5");
    s->n_dropped++;
}

/* Fill the new file: root attributes and every top-level link of the old
 * file except the stage's own group and damaged groups. */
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
        const char *why = hp_damage(&s->damage, nm);
        if (why) { /* cannot be copied; the stage's own rerun rewrites it */
            note_dropped(s, nm, why);
            continue;
        }
        if (links.kind[i] == H5L_TYPE_HARD) {
            rc = io_check(s, e);
            if (rc == 0)
                rc = copy_tree(s, nm, e);
            if (s->io.err) { /* HDF5's error after a failed write: */
                if (rc)        /* name the write error instead */
                    bf_err_clear(e);
                rc = io_check(s, e);
            }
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

/* ---------------------------------------------------------------------- */
/* in-place commits: copy the file, then rewrite only the stage's group     */

#define COMPACT_FRACTION 4 /* rewrite when free space > 1/4 of the file */
#define IN_PLACE_MIN_BYTES ((off_t)4 << 20) /* smaller files: rewrite */
#define IN_PLACE_MAX 16   /* in-place commits between two rewrites */
#define IN_PLACE_ATTR "in_place_commits"

/* Commit strategy: BF_COMMIT=copy (in place whenever the file allows it,
 * whatever its size) or rewrite (never in place), for diagnostics and
 * benchmarks; otherwise automatic (in_place_wanted). */
static int commit_mode(void)
{
    const char *m = getenv("BF_COMMIT");
    if (m && !strcmp(m, "copy"))
        return 1;
    if (m && !strcmp(m, "rewrite"))
        return -1;
    return 0;
}

/* Bytes of raw data the datasets under the stage's group hold. */
typedef struct group_bytes { hid_t fid; const char *group; hsize_t n; } group_bytes;

static herr_t add_dset_bytes(hid_t g, const char *name, const H5O_info_t *info,
                             void *data)
{
    group_bytes *b = data;
    if (info->type == H5O_TYPE_DATASET) {
        hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
        if (d >= 0) {
            b->n += H5Dget_storage_size(d);
            H5Dclose(d);
        }
    }
    return 0;
}

/* Copy and rewrite in place when the old file tracks its free space
 * persistently (sessions written by this version; older ones are
 * rewritten once, which converts them), has little free space (else a
 * rewrite compacts it), and the stage's own group is not most of it
 * (then copying the other groups is cheaper). */
static int in_place_wanted(ss_file *s, off_t size)
{
    int mode = commit_mode();
    if (mode < 0)
        return 0;
    hid_t fcpl = H5Fget_create_plist(s->old_fid);
    H5F_fspace_strategy_t strategy;
    hbool_t persist = 0;
    hsize_t threshold;
    if (fcpl < 0 ||
        H5Pget_file_space_strategy(fcpl, &strategy, &persist, &threshold) < 0)
        persist = 0;
    close_id(&fcpl, H5Pclose);
    H5Eclear2(H5E_DEFAULT);
    if (!persist)
        return 0; /* HDF5 would lose the freed space at close */
    /* HDF5 never reclaims the global-heap space of variable-length strings
     * (history, provenance, names) of deleted objects: after IN_PLACE_MAX
     * in-place commits a rewrite drops it; small files are rewritten (it
     * is cheap and keeps them compact) */
    long long count = 0;
    hid_t root = H5Gopen2(s->old_fid, "/", H5P_DEFAULT);
    if (root >= 0)
        attr_int(root, IN_PLACE_ATTR, &count);
    close_id(&root, H5Gclose);
    if (count >= IN_PLACE_MAX)
        return 0;
    if (mode > 0)
        return 1;
    if (size < IN_PLACE_MIN_BYTES)
        return 0;
    hssize_t free_bytes = H5Fget_freespace(s->old_fid);
    group_bytes own = {s->old_fid, s->group, 0};
    if (path_exists(s->old_fid, s->group)) {
        hid_t g = H5Gopen2(s->old_fid, s->group, H5P_DEFAULT);
        if (g >= 0)
            H5Ovisit2(g, H5_INDEX_NAME, H5_ITER_INC, add_dset_bytes, &own,
                      H5O_INFO_BASIC);
        close_id(&g, H5Gclose);
    }
    H5Eclear2(H5E_DEFAULT);
    return free_bytes >= 0 && free_bytes <= size / COMPACT_FRACTION &&
           own.n <= (hsize_t)size / 2;
}

/* Copy size bytes of src into dst: a reflink where the filesystem shares
 * blocks (FICLONE: btrfs, XFS, ...), else copy_file_range(2) (copied in
 * the kernel, or on the server for NFS 4.2), else read/write.  Returns 0
 * or an errno. */
static int copy_bytes(int src, int dst, off_t size)
{
#ifdef FICLONE
    if (ioctl(dst, FICLONE, src) == 0)
        return 0;
#endif
    off_t in = 0, out = 0;
    int err = 0;
    while (in < size) {
        ssize_t k = copy_file_range(src, &in, dst, &out, (size_t)(size - in),
                                    0);
        if (k > 0)
            continue;
        if (k < 0 && errno == EINTR)
            continue;
        err = k < 0 ? errno : EIO; /* 0: the file ended early */
        break;
    }
    if (in >= size)
        return 0;
    if (err != EXDEV && err != ENOSYS && err != EOPNOTSUPP && err != EINVAL)
        return err;
    /* not between these files (another filesystem, an old kernel): copy
     * the rest through a buffer */
    char *buf = bf_malloc(1u << 20);
    err = 0;
    for (off_t at = in; at < size && !err;) {
        ssize_t k = pread(src, buf, 1u << 20, at);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0) {
            err = k < 0 ? errno : EIO;
            break;
        }
        for (ssize_t w = 0; w < k && !err;) {
            ssize_t r = pwrite(dst, buf + w, (size_t)(k - w), at + w);
            if (r < 0 && errno == EINTR)
                continue;
            if (r <= 0)
                err = r < 0 ? errno : EIO;
            else
                w += r;
        }
        at += k;
    }
    free(buf);
    return err;
}

/* Root attribute in_place_commits: in-place commits since the last
 * rewrite (absent after a rewrite). */
static int put_commit_count(ss_file *s, bf_err *e)
{
    hid_t ro = s->old_fid >= 0 ? H5Gopen2(s->old_fid, "/", H5P_DEFAULT)
                               : H5I_INVALID_HID;
    hid_t rn = H5Gopen2(s->new_fid, "/", H5P_DEFAULT);
    long long old = 0;
    int rc = 0;
    if (ro >= 0)
        attr_int(ro, IN_PLACE_ATTR, &old);
    if (rn < 0) {
        rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot open the root group");
    } else if (s->in_place) {
        int v = (int)old + 1;
        if (put_attr_num(rn, IN_PLACE_ATTR, H5T_STD_I32LE, H5T_NATIVE_INT,
                         &v) < 0)
            rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot write "
                         IN_PLACE_ATTR);
    } else if (H5Aexists(rn, IN_PLACE_ATTR) > 0 &&
               H5Adelete(rn, IN_PLACE_ATTR) < 0) {
        rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot delete " IN_PLACE_ATTR);
    }
    H5Eclear2(H5E_DEFAULT);
    close_id(&rn, H5Gclose);
    close_id(&ro, H5Gclose);
    return rc;
}

/* The new file as a copy of the old one without the stage's group: its
 * space goes to the free-space tracking and is reused by the stage's
 * writes, so the file does not grow. */
static int begin_in_place(ss_file *s, off_t size, bf_err *e)
{
    int err = copy_bytes(s->lock_fd, s->tmp_fd, size);
    if (err)
        return bf_fail(e, err == ENOSPC || err == EDQUOT ? BF_EX_IOERR
                                                         : BF_EX_CANTCREAT,
                       "%s: cannot copy the session into %s: %s", s->path,
                       s->tmp_path, strerror(err));
    hid_t fapl = make_fapl();
    s->new_fid = H5Fopen(s->tmp_path, H5F_ACC_RDWR, fapl);
    close_id(&fapl, H5Pclose);
    if (s->new_fid < 0)
        return h5_fail(s, e, BF_EX_CANTCREAT, NULL,
                       "cannot open the copy of the session");
    if (H5Lexists(s->new_fid, s->group, H5P_DEFAULT) > 0 &&
        H5Ldelete(s->new_fid, s->group, H5P_DEFAULT) < 0)
        return h5_fail(s, e, BF_EX_IOERR, s->group,
                       "cannot remove the stage's old group from the copy");
    H5Eclear2(H5E_DEFAULT);
    s->in_place = 1;
    return 0;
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
    if (!s->creating && in_place_wanted(s, s->old_size))
        return begin_in_place(s, s->old_size, e);
    fcpl = make_fcpl();
    fapl = make_fapl();
    if (fapl >= 0 && sfd_set_fapl(fapl, &s->io) == 0)
        s->new_fid = H5Fcreate(s->tmp_path, H5F_ACC_TRUNC, fcpl, fapl);
    if (s->new_fid < 0) {
        rc = h5_fail(s, e, BF_EX_CANTCREAT, NULL,
                     "cannot create the new session file");
        goto done;
    }
    if (s->creating) {
        char when[32], sw[64];
        int v = BF_SCHEMA_VERSION;
        if ((rc = utc_now(when, e)))
            goto done;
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
    if (rc == 0)
        rc = io_check(s, e);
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
    char now[32];
    *out = NULL;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if ((rc = utc_now(now, e))) /* a bad SOURCE_DATE_EPOCH: before work */
        goto done;
    if (!valid_stage(stage)) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "%s: invalid stage name '%s'", path,
                     stage ? stage : "(null)");
        goto done;
    }
    s->stage = bf_strdup(stage);
    s->group = bf_malloc(strlen(stage) + 2);
    sprintf(s->group, "/%s", stage);
    rc = resolve_links(s, e);
    if (rc == 0)
        rc = open_locked(s, LOCK_EX, wait_s, &s->lock_fd, &st, &s->lockfile,
                         e);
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
    s->old_size = s->creating ? 0 : st.st_size;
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

/* --- reproducible bytes: the superblock extension's timestamps -------- */

/* Bob Jenkins' lookup3 hashlittle (public domain), the checksum of HDF5's
 * metadata (H5_checksum_metadata), byte by byte. */
#define ROT32(x, k) (((x) << (k)) | ((x) >> (32 - (k))))
static uint32_t lookup3(const unsigned char *k, size_t n)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (uint32_t)n;
    while (n > 12) {
        a += k[0] + ((uint32_t)k[1] << 8) + ((uint32_t)k[2] << 16) +
             ((uint32_t)k[3] << 24);
        b += k[4] + ((uint32_t)k[5] << 8) + ((uint32_t)k[6] << 16) +
             ((uint32_t)k[7] << 24);
        c += k[8] + ((uint32_t)k[9] << 8) + ((uint32_t)k[10] << 16) +
             ((uint32_t)k[11] << 24);
        a -= c; a ^= ROT32(c, 4);  c += b;
        b -= a; b ^= ROT32(a, 6);  a += c;
        c -= b; c ^= ROT32(b, 8);  b += a;
        a -= c; a ^= ROT32(c, 16); c += b;
        b -= a; b ^= ROT32(a, 19); a += c;
        c -= b; c ^= ROT32(b, 4);  b += a;
        n -= 12;
        k += 12;
    }
    switch (n) { /* the last bytes, falling through */
    case 12: c += (uint32_t)k[11] << 24; /* fall through */
    case 11: c += (uint32_t)k[10] << 16; /* fall through */
    case 10: c += (uint32_t)k[9] << 8;   /* fall through */
    case 9: c += k[8];                   /* fall through */
    case 8: b += (uint32_t)k[7] << 24;   /* fall through */
    case 7: b += (uint32_t)k[6] << 16;   /* fall through */
    case 6: b += (uint32_t)k[5] << 8;    /* fall through */
    case 5: b += k[4];                   /* fall through */
    case 4: a += (uint32_t)k[3] << 24;   /* fall through */
    case 3: a += (uint32_t)k[2] << 16;   /* fall through */
    case 2: a += (uint32_t)k[1] << 8;    /* fall through */
    case 1: a += k[0]; break;
    case 0: return c;
    }
    c ^= b; c -= ROT32(b, 14);
    a ^= c; a -= ROT32(c, 11);
    b ^= a; b -= ROT32(a, 25);
    c ^= b; c -= ROT32(b, 16);
    a ^= c; a -= ROT32(c, 4);
    b ^= a; b -= ROT32(a, 14);
    c ^= b; c -= ROT32(b, 24);
    return c;
}

static uint64_t le_get(const unsigned char *p, int n)
{
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; i--)
        v = (v << 8) | p[i];
    return v;
}

/* HDF5 creates the superblock extension (which holds the persistent
 * free-space information) with the library's default object creation
 * properties, so it records access, modification, change and birth times,
 * updated at every close: with SOURCE_DATE_EPOCH set, give them that time
 * (and the header its checksum), so the same runs give the same bytes.
 * The header is only rewritten when its checksum, recomputed first,
 * matches: a layout not understood here is left alone. */
static void fix_ext_times(int fd)
{
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    char *end;
    long long when = sde && *sde ? strtoll(sde, &end, 10) : -1;
    if (when < 0 || *end || when > 0xffffffffLL)
        return;
    unsigned char sb[48], oh[4096];
    if (pread(fd, sb, sizeof sb, 0) != (ssize_t)sizeof sb ||
        memcmp(sb, "\x89HDF\r\n\x1a\n", 8) != 0 || sb[8] < 2 ||
        sb[9] != 8 || sb[10] != 8)
        return;
    uint64_t ext = le_get(sb + 20, 8);
    if (ext == UINT64_MAX)
        return;
    ssize_t got = pread(fd, oh, sizeof oh, (off_t)ext);
    if (got < 32 || memcmp(oh, "OHDR", 4) != 0 || oh[4] != 2 ||
        !(oh[5] & 0x20))
        return;
    size_t at = 6 + 16 + ((oh[5] & 0x10) ? 4 : 0);
    int sz = 1 << (oh[5] & 3);
    uint64_t chunk0 = le_get(oh + at, sz);
    size_t len = at + (size_t)sz + (size_t)chunk0;
    if (len + 4 > (size_t)got ||
        lookup3(oh, len) != (uint32_t)le_get(oh + len, 4))
        return;
    for (int i = 0; i < 4; i++)
        for (int b = 0; b < 4; b++)
            oh[6 + 4 * i + b] = (unsigned char)((uint64_t)when >> (8 * b));
    uint32_t c = lookup3(oh, len);
    for (int b = 0; b < 4; b++)
        oh[len + (size_t)b] = (unsigned char)(c >> (8 * b));
    if (pwrite(fd, oh + 6, 16, (off_t)ext + 6) != 16 ||
        pwrite(fd, oh + len, 4, (off_t)(ext + len)) != 4)
        return; /* the times stay what they were: only reproducibility */
}

/* Old history lines + one new line (at most SS_HISTORY_MAX kept). */
static int write_history(ss_file *s, const char *command_line, bf_err *e)
{
    int rc = 0;
    size_t n = 0;
    char **old = NULL, when[32], *line = NULL;
    const char **lines = NULL;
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
    if ((rc = utc_now(when, e)))
        goto done;
    const char *cl = command_line ? command_line : "";
    size_t len = strlen(when) + strlen(s->stage) + strlen(BF_VERSION) +
                 strlen(cl) + 4;
    line = bf_malloc(len);
    snprintf(line, len, "%s %s %s %s", when, s->stage, BF_VERSION, cl);
    for (char *p = line; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    size_t keep = n + 1 > SS_HISTORY_MAX ? SS_HISTORY_MAX - 1 : n;
    lines = bf_calloc(keep + 1, sizeof *lines);
    for (size_t i = 0; i < keep; i++)
        lines[i] = old[n - keep + i];
    lines[keep] = line;
    if (rn < 0 || put_attr_strs(rn, "history", keep + 1, lines) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, "/", "cannot write history");
done:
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

/* Before replacing a session whose damaged groups were left out: keep
 * the old file under a new name, PATH.damaged (or .damaged.N), a hard
 * link to its inode, so that nothing is lost that a repair tool might
 * still read. */
static int keep_damaged(ss_file *s, bf_err *e)
{
    size_t n = strlen(s->real) + 32;
    char *p = bf_malloc(n);
    int rc = 0;
    for (int i = 0;; i++) {
        if (i)
            snprintf(p, n, "%s.damaged.%d", s->real, i);
        else
            snprintf(p, n, "%s.damaged", s->real);
        if (link(s->real, p) == 0)
            break;
        if (errno != EEXIST || i >= 999) {
            rc = bf_fail(e, BF_EX_CANTCREAT,
                         "%s: cannot keep the damaged file as %s: %s; the "
                         "session is unchanged", s->path, p, strerror(errno));
            break;
        }
    }
    if (rc == 0) {
        size_t old = strlen(s->notes), add = strlen(p) + 64;
        s->notes = bf_realloc(s->notes, old + add);
        snprintf(s->notes + old, add, "\nthe damaged file is kept as %s", p);
    }
    free(p);
    return rc;
}

int ss_commit(ss_file *s, const char *command_line, bf_err *e)
{
    int rc;
    if (!s->stage || s->committed || !s->tmp_path)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: no open transaction to commit",
                       s->path);
    if (s->streams)
        return streams_open(s, e);
    streams_drop(s); /* the compression threads are no longer needed */
    rc = ensure_new(s, e);
    if (rc == 0)
        rc = io_check(s, e);
    if (rc == 0)
        rc = write_history(s, command_line, e);
    if (rc == 0)
        rc = put_commit_count(s, e);
    if (rc == 0)
        rc = io_check(s, e);
    if (rc)
        return rc;
    assert(s->new_fid >= 0 && !s->streams); /* ensure_new, streams_drop */
    herr_t r = H5Fclose(s->new_fid);
    s->new_fid = H5I_INVALID_HID;
    if (s->io.err)
        return io_check(s, e);
    if (r < 0)
        return h5_fail(s, e, BF_EX_IOERR, NULL,
                       "cannot finish writing the new session file; the "
                       "session is unchanged");
    fix_ext_times(s->tmp_fd);
    if (fsync(s->tmp_fd) != 0)
        return bf_fail(e, BF_EX_IOERR,
                       "%s: cannot sync the new session file: %s; the "
                       "session is unchanged", s->path, strerror(errno));
    if (s->creating) {
        if (link(s->tmp_path, s->real) != 0) {
            int err = errno;
            if (err == EEXIST)
                return bf_fail(e, BF_EX_CANTCREAT,
                               "%s: created by another program while this "
                               "stage ran; run the stage again", s->path);
            return bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create: %s",
                           s->path, strerror(err));
        }
        unlink(s->tmp_path);
    } else if (s->n_dropped && keep_damaged(s, e)) {
        return e->code;
    } else if (rename(s->tmp_path, s->real) != 0) {
        return bf_fail(e, BF_EX_IOERR,
                       "%s: cannot replace the session file: %s; it is "
                       "unchanged", s->path, strerror(errno));
    }
    free(s->tmp_path);
    s->tmp_path = NULL;
    s->committed = 1;
    assert(s->new_fid < 0); /* committed: nothing left open to write */
    if (fsync_dir(s->real) != 0)
        return bf_fail(e, BF_EX_IOERR,
                       "%s: written, but cannot sync its directory: %s",
                       s->path, strerror(errno));
    return 0;
}

void ss_close(ss_file *s)
{
    if (!s)
        return;
    s->io.discard = 1; /* an uncommitted new file is removed: no more I/O */
    streams_drop(s);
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
    lk_file_release(s->lockfile);
    free(s->tmp_path);
    free(s->group);
    free(s->stage);
    free(s->path);
    free(s->real);
    free(s->notes);
    hp_report_free(&s->damage);
    ss_free_strings(s->probed, s->n_probed);
    free(s);
}

const char *ss_path(const ss_file *s)
{
    return s->path;
}

const char *ss_damage(ss_file *s, const char *group)
{
    if (s->old_fid < 0)
        return NULL;
    const char *g = group[0] == '/' ? group + 1 : group;
    probe_group(s, g);
    return hp_damage(&s->damage, g);
}

const char *ss_notes(const ss_file *s)
{
    return s->notes ? s->notes : "";
}

/* ---------------------------------------------------------------------- */
/* reading                                                                  */

int ss_exists(ss_file *s, const char *obj)
{
    if (damage_of(s, obj)) /* reading it says what is wrong */
        return 1;
    return path_exists(s->old_fid, obj);
}

/* Open dataset `dset` of the old file. */
static int open_dset(ss_file *s, const char *dset, hid_t *did, bf_err *e)
{
    *did = H5I_INVALID_HID;
    const char *why = damage_of(s, dset);
    if (why)
        return damaged(s, dset, why, e);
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

/* Refuse a declared extent no session dataset can have (a damaged or
 * hostile file: 45 x 2^62 doubles) before reading or hashing it: rank
 * dims of es-byte elements must fit BF_WORK_MAX_BYTES. */
static int check_extent(const ss_file *s, const char *dset, int rank,
                        const hsize_t *dims, size_t es, bf_err *e)
{
    char shape[256] = "";
    double bytes = (double)es;
    for (int i = 0; i < rank; i++) {
        size_t k = strlen(shape);
        snprintf(shape + k, sizeof shape - k, "%s%llu", i ? " x " : "",
                 (unsigned long long)dims[i]);
        bytes *= (double)dims[i];
    }
    return bf_work_limit(e, BF_EX_DATAERR, bytes, BF_WORK_MAX_BYTES, "bytes",
                         "the file is damaged, or was not written by "
                         "bodyflight", "%s: %s: declared %s%s", s->path, dset,
                         rank ? shape : "scalar",
                         rank ? " elements" : "");
}

/* Shape of an open dataset; rank > 3 is an error, and so is an extent
 * larger than check_extent allows. */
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
    hid_t t = H5Dget_type(did);
    size_t es = t >= 0 ? H5Tget_size(t) : 0;
    close_id(&t, H5Tclose);
    return check_extent(s, dset, r, dims, es > 8 ? es : 8, e);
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

/* Decimals of a packed (fixed-point) integer dataset, or -1. */
static int packed_decimals(hid_t did)
{
    long long k = -1;
    if (dset_class(did) != H5T_INTEGER || !attr_int(did, "decimals", &k) ||
        k < 0 || k > 22)
        return -1;
    return (int)k;
}

/* Physical values of a packed dataset read as doubles: m / 10^decimals,
 * one correctly rounded division of two exact doubles (|m| < 2^53), so
 * the value is the double nearest the decimal number m * 10^-decimals,
 * the one strtod gives for the printed text. */
static void unpack(hid_t did, double *v, size_t n)
{
    int k = packed_decimals(did);
    if (k <= 0)
        return;
    double p = 1;
    for (int i = 0; i < k; i++)
        p *= 10;
    for (size_t i = 0; i < n; i++)
        v[i] /= p;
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
            unpack(did, buf, n);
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

/* What index `at` of dimension `dim` of dset stands for, from its
 * dimension scale: the label ("Lumbar.phi") of a string scale, "name v"
 * ("time 0.0417") of a numeric one; "" when it has none.  For messages
 * only: any failure just leaves out = "". */
static void dim_label(ss_file *s, const char *dset, unsigned dim, size_t at,
                      char *out, size_t len)
{
    bf_err e2;
    char *sc = NULL, **names = NULL;
    double *v = NULL;
    size_t n = 0, dd[3];
    int rank;
    out[0] = '\0';
    bf_err_clear(&e2);
    if (ss_dim_scale(s, dset, dim, &sc, &e2) || !sc)
        goto done;
    if (ss_read_strings(s, sc, &n, &names, &e2) == 0) {
        if (at < n)
            snprintf(out, len, "%s", names[at]);
        ss_free_strings(names, n);
    } else {
        bf_err_clear(&e2); /* not strings: a numeric scale (time) */
        if (ss_read(s, sc, &rank, dd, &v, &e2) == 0 && rank == 1 &&
            at < dd[0]) {
            const char *base = strrchr(sc, '/');
            snprintf(out, len, "%s %.6g", base ? base + 1 : sc, v[at]);
        }
    }
done:
    free(v);
    free(sc);
}

/* BF_EX_DATAERR (and *data freed) unless every value is finite.  The
 * message names the element by index and by its dimension scales'
 * labels. */
static int require_finite(ss_file *s, const char *dset, int rank,
                          const size_t dims[3], double **data, bf_err *e)
{
    size_t n = dims[0] * dims[1] * dims[2];
    for (size_t i = 0; i < n; i++)
        if (!isfinite((*data)[i])) {
            char at[96], *st = top_name(dset);
            size_t i2 = i % dims[2], i1 = i / dims[2] % dims[1],
                   i0 = i / dims[2] / dims[1];
            if (rank <= 1)
                snprintf(at, sizeof at, "%zu", i);
            else if (rank == 2)
                snprintf(at, sizeof at, "(%zu, %zu)", i / dims[1],
                         i % dims[1]);
            else
                snprintf(at, sizeof at, "(%zu, %zu, %zu)", i0, i1, i2);
            size_t idx[3] = {rank <= 1 ? i : rank == 2 ? i / dims[1] : i0,
                             rank == 2 ? i % dims[1] : i1, i2};
            char lab[3][80], what[260] = "";
            for (int k = 0; k < rank && k < 3; k++) {
                dim_label(s, dset, (unsigned)k, idx[k], lab[k],
                          sizeof lab[k]);
                if (lab[k][0])
                    snprintf(what + strlen(what), sizeof what - strlen(what),
                             "%s%s", what[0] ? ", " : " (", lab[k]);
            }
            if (what[0])
                strcat(what, ")");
            bf_fail(e, BF_EX_DATAERR,
                    "%s: %s: element %s%s is %g: bad input (a damaged file, "
                    "or not written by the '%s' stage); run '%s' again",
                    s->path, dset, at, what, (*data)[i], st, st);
            free(st);
            free(*data);
            *data = NULL;
            return e->code;
        }
    return 0;
}

int ss_read_finite(ss_file *s, const char *dset, int *rank, size_t dims[3],
                   double **data, bf_err *e)
{
    int rc = ss_read(s, dset, rank, dims, data, e);
    if (rc)
        return rc;
    return require_finite(s, dset, *rank, dims, data, e);
}

int ss_read_matrix_finite(ss_file *s, const char *dset, size_t expect_rows,
                          size_t expect_cols, size_t *rows, size_t *cols,
                          double **data, bf_err *e)
{
    int rc = ss_read_matrix(s, dset, expect_rows, expect_cols, rows, cols,
                            data, e);
    if (rc)
        return rc;
    size_t d[3] = {*rows, *cols, 1};
    return require_finite(s, dset, 2, d, data, e);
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
    probe_group(s, NULL); /* every group's header is looked at below */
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
        if (hp_damage(&s->damage, l.v[i])) /* listed; reading it fails */
            v[k++] = bf_strdup(l.v[i]);
        else if (H5Oget_info_by_name2(s->old_fid, l.v[i], &info,
                                      H5O_INFO_BASIC, H5P_DEFAULT) >= 0 &&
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
    const char *why = damage_of(s, group);
    if (why)
        return damaged(s, group, why, e);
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
    const char *why = damage_of(s, obj);
    if (why)
        return damaged(s, obj, why, e);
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
        scale_ctx c = {NULL};
        if (H5DSiterate_scales(did, dim, NULL, scale_name, &c) >= 0 &&
            c.name && c.name[0]) {
            *scale = c.name; /* ownership to the caller */
            c.name = NULL;
        }
        free(c.name);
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
    if (s->io.err)
        return io_check(s, e);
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

/* Chunk shape of a compressed dataset: the leading dimensions split first
 * (chunk 1), then one dimension cut to fit CHUNK_BYTES, the rest whole, so
 * whole rows stay together and every chunk is one contiguous run of the
 * row-major data.  Returns 0 when the dataset is too small to chunk
 * (<= CHUNK_MIN_BYTES: stored contiguous, uncompressed). */
static int chunk_shape(int rank, const hsize_t *dims, size_t elsize,
                       hsize_t chunk[3])
{
    size_t total = elsize;
    for (int i = 0; i < rank; i++)
        total *= (size_t)dims[i];
    if (rank < 1 || rank > 3 || total <= CHUNK_MIN_BYTES)
        return 0;
    size_t budget = CHUNK_BYTES / elsize;
    for (int d = 0; d < rank; d++) {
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
            return 1;
        }
        chunk[d] = 1;
    }
    return 1; /* rank 1 with one element past the budget: cannot happen */
}

/* Dataset creation properties: no timestamps, no fill; with `chunk`
 * (rank dims) chunked with HDF5's shuffle + deflate filters (the chunks
 * themselves are compressed by zpool and stored with direct chunk
 * writes).  maxdims NULL = fixed size. */
static hid_t make_dcpl(int rank, const hsize_t *chunk, hid_t ft)
{
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    if (p < 0)
        return p;
    H5Pset_obj_track_times(p, 0);
    if (H5Tis_variable_str(ft) <= 0) /* HDF5 needs fills for VL data */
        H5Pset_fill_time(p, H5D_FILL_TIME_NEVER);
    if (!chunk)
        return p;
    H5Pset_chunk(p, rank, chunk);
    H5Pset_shuffle(p);
    H5Pset_deflate(p, DEFLATE_LEVEL);
    return p;
}

static int write_chunks(ss_file *s, hid_t did, const char *dset, int rank,
                        const hsize_t *dims, const hsize_t *chunk,
                        size_t elsize, const void *buf, bf_err *e);

/* Create dataset `dset` of the new file and write `buf` (memory type mt,
 * the same size as ft). */
static int write_dset(ss_file *s, const char *dset, hid_t ft, hid_t mt,
                      int rank, const hsize_t *dims, const void *buf,
                      int compress, const char *units, bf_err *e)
{
    int rc = check_write(s, dset, 0, e);
    hid_t sp = H5I_INVALID_HID, dcpl = H5I_INVALID_HID, d = H5I_INVALID_HID;
    size_t total = 1;
    hsize_t chunk[3];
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
    int chunked = compress && H5Tis_variable_str(ft) <= 0 &&
                  chunk_shape(rank, dims, H5Tget_size(ft), chunk);
    sp = H5Screate_simple(rank, dims, NULL);
    dcpl = make_dcpl(rank, chunked ? chunk : NULL, ft);
    if (sp >= 0 && dcpl >= 0)
        d = H5Dcreate2(s->new_fid, dset, ft, sp, H5P_DEFAULT, dcpl,
                       H5P_DEFAULT);
    if (d < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot create dataset");
    else if (chunked && H5Tequal(mt, ft) > 0) /* bytes as stored */
        rc = write_chunks(s, d, dset, rank, dims, chunk, H5Tget_size(ft), buf,
                          e);
    else if (total && H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot write");
    if (!rc && units && put_attr_str(d, "units", units) < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, dset, "cannot write units");
    close_id(&d, H5Dclose);
    close_id(&dcpl, H5Pclose);
    close_id(&sp, H5Sclose);
    if (s->io.err) { /* report the failed write, not HDF5's consequence */
        if (rc)
            bf_err_clear(e);
        return io_check(s, e);
    }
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

int ss_write_f32(ss_file *s, const char *dset, int rank, const size_t dims[],
                 const double *data, const char *units, bf_err *e)
{
    hsize_t hd[3];
    size_t n = 1;
    if (rank < 1 || rank > 3)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: rank %d not in 1..3",
                       s->path, dset, rank);
    if (!units || !*units)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: numeric datasets need "
                       "units (\"1\" if none)", s->path, dset);
    for (int i = 0; i < rank; i++) {
        hd[i] = dims[i];
        n *= dims[i];
    }
    if (n && !data)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: no data", s->path, dset);
    float *f = bf_malloc((n ? n : 1) * sizeof *f);
    for (size_t i = 0; i < n; i++)
        f[i] = (float)data[i]; /* IEEE round to nearest */
    int rc = write_dset(s, dset, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, rank, hd,
                        f, 1, units, e);
    free(f);
    return rc;
}

int ss_write_matrix_f32(ss_file *s, const char *dset, size_t rows,
                        size_t cols, const double *data, const char *units,
                        bf_err *e)
{
    size_t d[2] = {rows, cols};
    return ss_write_f32(s, dset, 2, d, data, units, e);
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
    size_t fes = H5Tget_size(ft); /* what hashing reads: 8-byte values */
    rc = check_extent(s, dset, rank, dims, fes > 8 ? fes : 8, e);
    if (rc)
        goto done;
    st = XXH3_createState();
    XXH3_64bits_reset(st);
    hash_u64(st, (uint64_t)c);
    hash_u64(st, (uint64_t)rank);
    if (packed_decimals(did) >= 0) /* the same integers mean other values */
        hash_u64(st, 0x706b6400u + (uint64_t)packed_decimals(did));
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
    if (!s->stage || s->old_fid < 0 || damage_of(s, s->group) ||
        !path_exists(s->old_fid, s->group))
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

/* ---------------------------------------------------------------------- */
/* compressed chunks: zpool workers, direct chunk writes, streams           */

#define ZP_LEVEL 1          /* libdeflate level (measured: tests/bench) */
#define ZP_MAX_WORKERS 4
#define ZP_MAX_IN_FLIGHT(s) (2 * (size_t)zp_workers_of(s) + 4)
#define SKIP_DEFLATE (1u << 1) /* filter mask: pipeline = shuffle, deflate */

/* Where a chunk goes: a dataset and its chunk grid. */
typedef struct chunk_target {
    hid_t did;
    int rank;
    hsize_t dims[3];   /* dataset shape (dims[0] grows for a stream) */
    hsize_t chunk[3];
    hsize_t extent0;   /* current length of dimension 0 in the file */
    const char *name;  /* for messages */
    int stream;        /* 1: an extendible stream */
    const size_t *rows; /* a stream's rows appended so far */
} chunk_target;

struct ss_stream {
    ss_file *s;
    struct ss_stream *next;    /* the session's list of open streams */
    char *name, *units;
    hid_t ftype;               /* stored type */
    int decimals;              /* packed: >= 0 */
    chunk_target tg;
    size_t elsize, row_bytes;  /* bytes of one element / one row */
    size_t chunk_rows;
    unsigned char *buf;        /* the chunk being filled */
    size_t buf_rows;
    size_t rows;               /* rows appended */
    size_t chunks;             /* chunks submitted */
};

static int zp_workers_of(ss_file *s)
{
    (void)s;
    return zp_default_workers(ZP_MAX_WORKERS);
}

static zp_pool *pool_of(ss_file *s)
{
    if (!s->zp)
        s->zp = zp_new(zp_workers_of(s), ZP_LEVEL);
    return s->zp;
}

/* Offset (in elements, per dimension) of chunk `index` of t, counting
 * chunks in row-major order of the chunk grid. */
static void chunk_offset(const chunk_target *t, size_t index, hsize_t *off)
{
    for (int d = t->rank - 1; d >= 0; d--) {
        hsize_t per = t->stream && d == 0
                          ? (hsize_t)-1
                          : (t->dims[d] + t->chunk[d] - 1) / t->chunk[d];
        hsize_t k = d == 0 ? (hsize_t)index : (hsize_t)index % per;
        off[d] = k * t->chunk[d];
        if (d > 0)
            index /= (size_t)per;
    }
}

/* Store one finished job (unless a write failed before: then drop it). */
static void put_chunk(ss_file *s, zp_job *j)
{
    chunk_target *t = j->tag;
    hsize_t off[3] = {0, 0, 0};
    if (s->write_rc == 0) {
        chunk_offset(t, j->index, off);
        if (t->stream) {
            hsize_t need = off[0] + t->chunk[0];
            if (need > *t->rows)
                need = *t->rows;
            if (need > t->extent0) {
                hsize_t ext[3] = {need, t->dims[1], t->dims[2]};
                if (H5Dset_extent(t->did, ext) < 0)
                    s->write_rc = -1;
                else
                    t->extent0 = need;
            }
        }
        if (s->write_rc == 0 &&
            H5Dwrite_chunk(t->did, H5P_DEFAULT,
                           j->deflated ? 0u : SKIP_DEFLATE, off, j->out_n,
                           j->out) < 0)
            s->write_rc = -1; /* pump() makes the message */
    }
    zp_job_free(j);
}

/* Store the oldest jobs (waiting for them, and helping to compress)
 * until at most `limit` are in flight.  Only the count decides which
 * chunks are stored when, never how fast a worker was: the file's layout
 * depends on the data alone (identical content gives identical bytes). */
static int pump(ss_file *s, size_t limit, const char *dset, bf_err *e)
{
    while (zp_in_flight(s->zp) > limit)
        put_chunk(s, zp_next(s->zp, 1));
    if (s->write_rc)
        return h5_fail(s, e, BF_EX_IOERR, dset, "cannot write");
    return 0;
}

/* Queue one chunk (raw: chunk bytes, malloc'd; ownership passes). */
static int submit_chunk(ss_file *s, chunk_target *t, size_t index,
                        unsigned char *raw, size_t n, size_t elsize,
                        bf_err *e)
{
    zp_job *j = bf_calloc(1, sizeof *j);
    j->raw = raw;
    j->raw_n = n;
    j->elsize = elsize;
    j->tag = t;
    j->index = index;
    zp_submit(pool_of(s), j);
    return pump(s, ZP_MAX_IN_FLIGHT(s), t->name, e);
}

/* Compress and store every chunk of a fixed-size dataset (make_dcpl's
 * shape: each chunk is one contiguous run of buf; an edge chunk is padded
 * with zeros to the full chunk size, as HDF5 stores it). */
static int write_chunks(ss_file *s, hid_t did, const char *dset, int rank,
                        const hsize_t *dims, const hsize_t *chunk,
                        size_t elsize, const void *buf, bf_err *e)
{
    chunk_target t = {did, rank, {1, 1, 1}, {1, 1, 1}, 0, dset, 0, NULL};
    size_t nchunks = 1, chunk_n = elsize;
    int rc = 0;
    for (int d = 0; d < rank; d++) {
        t.dims[d] = dims[d];
        t.chunk[d] = chunk[d];
        nchunks *= (size_t)((dims[d] + chunk[d] - 1) / chunk[d]);
        chunk_n *= (size_t)chunk[d];
    }
    int d_cut = 0;
    for (int d = 0; d < rank; d++)
        if (t.chunk[d] != t.dims[d])
            d_cut = d;
    s->write_rc = 0;
    for (size_t k = 0; k < nchunks && rc == 0; k++) {
        hsize_t off[3] = {0, 0, 0};
        chunk_offset(&t, k, off);
        /* the chunk's elements: one run of the row-major data, along the
         * last dimension the chunk cuts (d_cut) and whole after it */
        size_t start = 0, stride = 1, count = 0;
        for (int d = rank - 1; d >= 0; d--) {
            start += (size_t)off[d] * stride;
            if (d == d_cut) {
                hsize_t left = t.dims[d] - off[d];
                count = (size_t)(left < t.chunk[d] ? left : t.chunk[d]) *
                        stride;
            }
            stride *= (size_t)t.dims[d];
        }
        unsigned char *raw = bf_malloc(chunk_n);
        size_t bytes = count * elsize;
        if (bytes > chunk_n)
            bytes = chunk_n;
        memcpy(raw, (const unsigned char *)buf + start * elsize, bytes);
        memset(raw + bytes, 0, chunk_n - bytes);
        rc = submit_chunk(s, &t, k, raw, chunk_n, elsize, e);
    }
    if (rc == 0)
        rc = pump(s, 0, dset, e);
    else /* t goes out of scope: no job may refer to it */
        while (zp_in_flight(s->zp))
            zp_job_free(zp_next(s->zp, 1));
    return rc;
}

/* --- streams ----------------------------------------------------------- */

static hid_t stream_ftype(ss_type type, size_t *elsize)
{
    switch (type) {
    case SS_F64: *elsize = 8; return H5T_IEEE_F64LE;
    case SS_I32: *elsize = 4; return H5T_STD_I32LE;
    case SS_I64: *elsize = 8; return H5T_STD_I64LE;
    case SS_U8: *elsize = 1; return H5T_STD_U8LE;
    }
    *elsize = 0;
    return H5I_INVALID_HID;
}

/* Attributes of a packed (fixed-point) dataset: decimals and the CF
 * scale_factor 10^-decimals. */
static herr_t put_packed_attrs(hid_t d, int decimals)
{
    double sf = 1;
    for (int i = 0; i < decimals; i++)
        sf /= 10;
    if (put_attr_num(d, "decimals", H5T_STD_I32LE, H5T_NATIVE_INT,
                     &decimals) < 0 ||
        put_attr_num(d, "scale_factor", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                     &sf) < 0)
        return -1;
    return 0;
}

static void stream_free(ss_stream *st)
{
    ss_file *s = st->s;
    for (ss_stream **p = &s->streams; *p; p = &(*p)->next)
        if (*p == st) {
            *p = st->next;
            break;
        }
    close_id(&st->tg.did, H5Dclose);
    free(st->buf);
    free(st->name);
    free(st->units);
    free(st);
}

static void streams_drop(ss_file *s)
{
    zp_free(s->zp); /* drops the chunks in flight */
    s->zp = NULL;
    while (s->streams)
        stream_free(s->streams);
}

static int streams_open(ss_file *s, bf_err *e)
{
    return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: streamed dataset not ended "
                   "before the commit", s->path, s->streams->name);
}

int ss_stream_begin(ss_file *s, const char *dset, ss_type type, int row_rank,
                    const size_t row_dims[], int decimals, const char *units,
                    ss_stream **out, bf_err *e)
{
    size_t elsize;
    hid_t ft = stream_ftype(type, &elsize);
    int rc = check_write(s, dset, 0, e);
    *out = NULL;
    if (rc)
        return rc;
    if (ft < 0 || row_rank < 0 || row_rank > 2 ||
        (decimals >= 0 && (type == SS_F64 || decimals > 22)))
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: invalid stream (type %d, "
                       "row rank %d, decimals %d)", s->path, dset, (int)type,
                       row_rank, decimals);
    if (!units || !*units)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: numeric datasets need "
                       "units (\"1\" if none)", s->path, dset);
    if (path_exists(s->new_fid, dset))
        return bf_fail(e, BF_EX_SOFTWARE,
                       "%s: %s: already written in this transaction", s->path,
                       dset);
    for (ss_stream *o = s->streams; o; o = o->next)
        if (!strcmp(o->name, dset))
            return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: already streamed in "
                           "this transaction", s->path, dset);
    size_t row_bytes = elsize;
    for (int i = 0; i < row_rank; i++)
        row_bytes *= row_dims[i];
    if (row_bytes == 0)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s: empty rows", s->path, dset);
    if ((rc = make_groups(s, dset, 0, e)))
        return rc;
    ss_stream *st = bf_calloc(1, sizeof *st);
    st->s = s;
    st->name = bf_strdup(dset);
    st->units = bf_strdup(units);
    st->ftype = ft;
    st->decimals = decimals;
    st->elsize = elsize;
    st->row_bytes = row_bytes;
    st->tg.rank = 1 + row_rank;
    st->tg.dims[0] = 0;
    st->tg.dims[1] = row_rank > 0 ? row_dims[0] : 1;
    st->tg.dims[2] = row_rank > 1 ? row_dims[1] : 1;
    st->chunk_rows = CHUNK_BYTES / st->row_bytes;
    if (st->chunk_rows < 1)
        st->chunk_rows = 1;
    st->tg.name = st->name;
    st->tg.stream = 1;
    st->tg.rows = &st->rows;
    st->tg.did = H5I_INVALID_HID;
    st->buf = bf_malloc(st->chunk_rows * st->row_bytes);
    st->next = s->streams;
    s->streams = st;
    *out = st;
    return 0;
}

/* Create the stream's dataset with chunks of `rows` rows: at the first
 * full chunk, or at the end (then the chunks fit a short recording). */
static int stream_create(ss_stream *st, size_t rows, bf_err *e)
{
    ss_file *s = st->s;
    hid_t sp = H5I_INVALID_HID, dcpl = H5I_INVALID_HID;
    int rc = 0;
    st->tg.chunk[0] = rows ? rows : 1;
    for (int i = 1; i < 3; i++)
        st->tg.chunk[i] = st->tg.dims[i];
    hsize_t max[3] = {H5S_UNLIMITED, st->tg.dims[1], st->tg.dims[2]};
    sp = H5Screate_simple(st->tg.rank, st->tg.dims, max);
    dcpl = make_dcpl(st->tg.rank, st->tg.chunk, st->ftype);
    if (sp >= 0 && dcpl >= 0)
        st->tg.did = H5Dcreate2(s->new_fid, st->name, st->ftype, sp,
                                H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (st->tg.did < 0)
        rc = h5_fail(s, e, BF_EX_IOERR, st->name, "cannot create dataset");
    else if (put_attr_str(st->tg.did, "units", st->units) < 0 ||
             (st->decimals >= 0 &&
              put_packed_attrs(st->tg.did, st->decimals) < 0))
        rc = h5_fail(s, e, BF_EX_IOERR, st->name, "cannot write attributes");
    close_id(&dcpl, H5Pclose);
    close_id(&sp, H5Sclose);
    return rc;
}

/* Queue the stream's full (or, at the end, partial) chunk. */
static int stream_flush(ss_stream *st, bf_err *e)
{
    if (st->tg.did < 0) {
        int rc = stream_create(st, st->chunk_rows, e);
        if (rc)
            return rc;
    }
    size_t n = st->chunk_rows * st->row_bytes, used = st->buf_rows *
                                                     st->row_bytes;
    unsigned char *raw = st->buf;
    memset(raw + used, 0, n - used);
    st->buf = bf_malloc(n);
    st->buf_rows = 0;
    return submit_chunk(st->s, &st->tg, st->chunks++, raw, n, st->elsize, e);
}

int ss_stream_append(ss_stream *st, const void *rows, size_t n, bf_err *e)
{
    const unsigned char *p = rows;
    while (n > 0) {
        size_t take = st->chunk_rows - st->buf_rows;
        if (take > n)
            take = n;
        memcpy(st->buf + st->buf_rows * st->row_bytes, p,
               take * st->row_bytes);
        st->buf_rows += take;
        st->rows += take;
        p += take * st->row_bytes;
        n -= take;
        if (st->buf_rows == st->chunk_rows) {
            int rc = stream_flush(st, e);
            if (rc)
                return rc;
        }
    }
    return 0;
}

size_t ss_stream_rows(const ss_stream *st)
{
    return st->rows;
}

int ss_stream_end(ss_stream *st, bf_err *e)
{
    ss_file *s = st->s;
    int rc = 0;
    if (st->tg.did < 0) { /* fewer rows than a chunk: chunks of that size */
        st->chunk_rows = st->rows ? st->rows : 1;
        rc = stream_create(st, st->chunk_rows, e);
    }
    if (!rc && st->buf_rows)
        rc = stream_flush(st, e);
    if (!rc)
        rc = pump(s, 0, st->name, e);
    if (!rc && st->tg.extent0 != st->rows) {
        hsize_t ext[3] = {st->rows, st->tg.dims[1], st->tg.dims[2]};
        if (H5Dset_extent(st->tg.did, ext) < 0)
            rc = h5_fail(s, e, BF_EX_IOERR, st->name, "cannot set its length");
    }
    if (rc) { /* chunks of this stream may still be queued: drop them all */
        streams_drop(s);
        return rc;
    }
    stream_free(st);
    return 0;
}

int ss_reset_group(ss_file *s, bf_err *e)
{
    int rc = check_write(s, s->group ? s->group : "/", 1, e);
    if (rc)
        return rc;
    streams_drop(s);
    s->write_rc = 0;
    if (H5Lexists(s->new_fid, s->group, H5P_DEFAULT) > 0 &&
        H5Ldelete(s->new_fid, s->group, H5P_DEFAULT) < 0)
        return h5_fail(s, e, BF_EX_IOERR, s->group, "cannot discard");
    H5Eclear2(H5E_DEFAULT);
    return 0;
}
