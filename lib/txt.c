/* txt.c - exact numbers and atomic text outputs (see txt.h). */
#include "txt.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

char *txt_num(char buf[TXT_NUM_MAX], double v)
{
    if (isnan(v))
        return strcpy(buf, "nan");
    if (isinf(v))
        return strcpy(buf, v > 0 ? "inf" : "-inf");
    /* The stages never call setlocale, so printf and strtod use the C
     * locale's '.' (the same as the readers, which use strtod_l "C"). */
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, TXT_NUM_MAX, "%.*g", p, v);
        if (p == 17 || strtod(buf, NULL) == v)
            break;
    }
    return buf;
}

void txt_put_num(FILE *f, double v)
{
    char b[TXT_NUM_MAX];
    fputs(txt_num(b, v), f);
}

/* "dir/.base.tmp.XXXXXX" for target "dir/base". */
static char *temp_template(const char *target)
{
    const char *slash = strrchr(target, '/');
    size_t dl = slash ? (size_t)(slash - target) + 1 : 0;
    const char *base = slash ? slash + 1 : target;
    size_t n = dl + strlen(base) + 16;
    char *t = bf_malloc(n);
    snprintf(t, n, "%.*s.%s.tmp.XXXXXX", (int)dl, target, base);
    return t;
}

/* Directory part of path ("." when none), malloc'd. */
static char *parent_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return bf_strdup(".");
    if (slash == path)
        return bf_strdup("/");
    char *d = bf_strdup(path);
    d[slash - path] = '\0';
    return d;
}

/* 1 if directory `path` has an entry other than . and .. */
static int dir_has_entries(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return 1;
    struct dirent *de;
    int any = 0;
    while (!any && (de = readdir(d)) != NULL)
        any = strcmp(de->d_name, ".") && strcmp(de->d_name, "..");
    closedir(d);
    return any;
}

int txt_out_begin(txt_out *o, const char *target, int is_dir, int replace,
                  bf_err *e)
{
    struct stat st;
    char *parent = NULL;
    int rc = 0;
    memset(o, 0, sizeof *o);
    size_t n = strlen(target);
    while (n > 1 && target[n - 1] == '/')
        n--; /* "out/" names the directory "out" */
    o->target = bf_malloc(n + 1);
    memcpy(o->target, target, n);
    o->target[n] = '\0';
    o->is_dir = is_dir;
    if (!n || !strcmp(o->target, ".") || !strcmp(o->target, "..") ||
        (strlen(o->target) >= 2 &&
         (!strcmp(o->target + strlen(o->target) - 2, "/.") ||
          (strlen(o->target) >= 3 &&
           !strcmp(o->target + strlen(o->target) - 3, "/..")))))
        return bf_fail(e, BF_EX_CANTCREAT,
                       "%s: not a usable output name (give a new file or "
                       "folder name)", target);
    if (lstat(o->target, &st) == 0) {
        if (is_dir && !S_ISDIR(st.st_mode))
            return bf_fail(e, BF_EX_CANTCREAT,
                           "%s: exists and is not a folder; give a new "
                           "folder for the output", o->target);
        if (is_dir && dir_has_entries(o->target))
            return bf_fail(e, BF_EX_CANTCREAT,
                           "%s: the output folder exists and is not empty; "
                           "give a new folder (nothing was written)",
                           o->target);
        if (!is_dir && S_ISDIR(st.st_mode))
            return bf_fail(e, BF_EX_CANTCREAT,
                           "%s: is a folder; give a file name for the output",
                           o->target);
        if (!is_dir && !S_ISREG(st.st_mode))
            return bf_fail(e, BF_EX_CANTCREAT,
                           "%s: exists and is not a regular file", o->target);
        if (!is_dir && !replace)
            return bf_fail(e, BF_EX_CANTCREAT,
                           "%s: the output file exists; remove it or give "
                           "--force to replace it (nothing was written)",
                           o->target);
    } else if (errno != ENOENT) {
        return bf_fail(e, BF_EX_CANTCREAT, "%s: %s", o->target,
                       strerror(errno));
    }
    parent = parent_of(o->target);
    if (stat(parent, &st) != 0 || !S_ISDIR(st.st_mode)) {
        rc = bf_fail(e, BF_EX_CANTCREAT,
                     "%s: the folder '%s' does not exist; create it first",
                     o->target, parent);
        goto done;
    }
    o->tmp = temp_template(o->target);
    if (is_dir) {
        if (!mkdtemp(o->tmp)) {
            rc = bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create a folder "
                         "beside it: %s", o->target, strerror(errno));
            free(o->tmp);
            o->tmp = NULL;
            goto done;
        }
        /* mkdtemp makes 0700; give the folder the usual umask mode */
        mode_t um = umask(0);
        umask(um);
        chmod(o->tmp, 0777 & ~um);
    } else {
        int fd = mkostemp(o->tmp, O_CLOEXEC);
        if (fd < 0) {
            rc = bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create a file "
                         "beside it: %s", o->target, strerror(errno));
            free(o->tmp);
            o->tmp = NULL;
            goto done;
        }
        mode_t um = umask(0);
        umask(um);
        fchmod(fd, 0666 & ~um);
        close(fd);
    }
done:
    free(parent);
    return rc;
}

char *txt_out_path(const txt_out *o, const char *rel)
{
    size_t n = strlen(o->tmp) + strlen(rel) + 2;
    char *p = bf_malloc(n);
    snprintf(p, n, "%s%s%s", o->tmp, *rel ? "/" : "", rel);
    return p;
}

int txt_mkdirs(const txt_out *o, const char *rel, bf_err *e)
{
    char *p = txt_out_path(o, rel);
    size_t base = strlen(o->tmp) + 1;
    int rc = 0;
    for (char *q = p + base;; q++) {
        if (*q == '/' || *q == '\0') {
            char c = *q;
            *q = '\0';
            if (mkdir(p, 0777) != 0 && errno != EEXIST) {
                rc = bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create '%s': %s",
                             o->target, rel, strerror(errno));
                break;
            }
            *q = c;
            if (!c)
                break;
        }
    }
    free(p);
    return rc;
}

int txt_fopen(const txt_out *o, const char *rel, FILE **f, bf_err *e)
{
    char *p = txt_out_path(o, rel);
    *f = fopen(p, "w");
    int rc = *f ? 0
                : bf_fail(e, BF_EX_CANTCREAT, "%s: cannot write '%s': %s",
                          o->target, *rel ? rel : o->target, strerror(errno));
    free(p);
    return rc;
}

int txt_fclose(FILE *f, const char *what, bf_err *e)
{
    if (!f)
        return e->code;
    int bad = fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0;
    int err = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        err = errno;
    }
    if (bad)
        return bf_fail(e, BF_EX_IOERR, "%s: write failed: %s", what,
                       strerror(err));
    return 0;
}

/* fsync a directory (new entries durable). */
static int fsync_dir(const char *path)
{
    int fd = open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

static int sync_entry(const char *path, const struct stat *sb, int flag,
                      struct FTW *ftw)
{
    (void)sb, (void)ftw;
    if (flag == FTW_D || flag == FTW_DP)
        return fsync_dir(path) ? -1 : 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    int rc = fsync(fd);
    close(fd);
    return rc ? -1 : 0;
}

int txt_out_commit(txt_out *o, bf_err *e)
{
    if (!o->tmp)
        return bf_fail(e, BF_EX_SOFTWARE, "txt_out_commit without an output");
    if (o->is_dir && nftw(o->tmp, sync_entry, 16, FTW_PHYS) != 0)
        return bf_fail(e, BF_EX_IOERR, "%s: cannot flush the output: %s",
                       o->target, strerror(errno));
    struct stat st;
    if (o->is_dir && lstat(o->target, &st) == 0 && S_ISDIR(st.st_mode) &&
        dir_has_entries(o->target))
        return bf_fail(e, BF_EX_CANTCREAT,
                       "%s: the output folder is no longer empty; nothing "
                       "was written", o->target);
    if (rename(o->tmp, o->target) != 0)
        return bf_fail(e, BF_EX_CANTCREAT, "%s: cannot create it: %s",
                       o->target, strerror(errno));
    char *parent = parent_of(o->target);
    fsync_dir(parent);
    free(parent);
    free(o->tmp);
    o->tmp = NULL;
    return 0;
}

static int remove_entry(const char *path, const struct stat *sb, int flag,
                        struct FTW *ftw)
{
    (void)sb, (void)flag, (void)ftw;
    return remove(path) ? -1 : 0;
}

int txt_remove_tree(const char *path)
{
    return nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

void txt_out_abort(txt_out *o)
{
    if (o->tmp)
        txt_remove_tree(o->tmp);
    free(o->tmp);
    free(o->target);
    memset(o, 0, sizeof *o);
}
