/* h5probe.c - probe an HDF5 file for damage in child processes (see
 * h5probe.h).
 *
 * Protocol on the pipe, child to parent: records "TAG LEN BYTES" (TAG one
 * byte, LEN 4 bytes little-endian): 'R' the root is intact, 'F' the file
 * is damaged (why), 'I' the index of the next top-level object among the
 * root's links, 'G' probing it (name), 'O' it is intact, 'D' it is
 * damaged (why), 'E' done.  A child that dies or goes
 * silent while on a 'G' leaves that object damaged; the parent starts a
 * new child for the objects after it. */
#include "h5probe.h"

#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <hdf5_hl.h>

#include "bf.h"

#define HP_MAX_READ_BYTES ((hssize_t)1 << 28) /* larger vlen data: damaged */

/* ---- child -------------------------------------------------------------- */

static herr_t innermost(unsigned n, const H5E_error2_t *err, void *data)
{
    char *buf = data;
    (void)n;
    if (!buf[0] && err->desc)
        snprintf(buf, 400, "%s", err->desc);
    return 0;
}

/* HDF5's innermost error message (then the stack is cleared). */
static void h5_message(char buf[400])
{
    buf[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, buf);
    H5Eclear2(H5E_DEFAULT);
    if (!buf[0])
        snprintf(buf, 400, "unknown HDF5 error");
}

/* Record the first failure: what was being read and HDF5's innermost
 * message, taken now (every later HDF5 call clears the error stack). */
static int fail(char why[400], const char *what)
{
    if (!why[0]) {
        char m[400];
        h5_message(m);
        snprintf(why, 400, "%.96s: %.300s", what, m); /* bounded */
    }
    H5Eclear2(H5E_DEFAULT);
    return -1;
}

static void send_rec(int fd, char tag, const char *text)
{
    size_t n = text ? strlen(text) : 0;
    unsigned char hdr[5] = {(unsigned char)tag, (unsigned char)n,
                            (unsigned char)(n >> 8), (unsigned char)(n >> 16),
                            (unsigned char)(n >> 24)};
    if (write(fd, hdr, 5) != 5 || (n && write(fd, text, n) != (ssize_t)n))
        _exit(1);
}

typedef struct names { size_t n, cap; char **v; } names;

static void names_add(names *l, const char *s)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 16;
        l->v = bf_realloc(l->v, l->cap * sizeof *l->v);
    }
    l->v[l->n++] = bf_strdup(s);
}

static herr_t link_name(hid_t g, const char *name, const H5L_info_t *info,
                        void *data)
{
    (void)g;
    (void)info;
    names_add(data, name);
    return 0;
}

static herr_t obj_name(hid_t o, const char *name, const H5O_info_t *info,
                       void *data)
{
    (void)o;
    (void)info;
    names_add(data, name);
    return 0;
}

int hp_attr_copied(const char *name, hid_t ft)
{
    if (!strcmp(name, "DIMENSION_LIST") || !strcmp(name, "REFERENCE_LIST"))
        return 0;
    return !(ft >= 0 && H5Tdetect_class(ft, H5T_REFERENCE) > 0);
}

/* Copy attribute a (its file type ft and space sp, read into buf as
 * memory type mt) to the scratch group as session.c's copy_attrs does
 * (hp_attr_copied): a datatype or global-heap string damaged past HDF5's
 * checks can read "fine" and crash only when written (H5Awrite ->
 * H5T_path_find).  Returns 0 or -1. */
static int copy_to_scratch(hid_t scratch, const char *name, hid_t ft,
                           hid_t sp, hid_t mt, const void *buf)
{
    if (scratch < 0 || !hp_attr_copied(name, ft))
        return 0;
    hid_t da = H5Acreate2(scratch, "probe", ft, sp, H5P_DEFAULT, H5P_DEFAULT);
    int rc = da >= 0 && H5Awrite(da, mt, buf) >= 0 ? 0 : -1;
    if (da >= 0)
        H5Aclose(da);
    if (da >= 0 && H5Adelete(scratch, "probe") < 0)
        rc = -1;
    return rc;
}

/* Read every attribute of obj completely, and copy it to the scratch
 * group (< 0: none). */
static int probe_attrs(hid_t obj, hid_t scratch, char why[400])
{
    H5O_info_t info;
    int rc = 0;
    if (H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS) < 0)
        return fail(why, "object header");
    for (hsize_t i = 0; i < info.num_attrs && rc == 0; i++) {
        hid_t a = H5Aopen_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i,
                                 H5P_DEFAULT, H5P_DEFAULT);
        hid_t t = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
        hid_t sp = a >= 0 ? H5Aget_space(a) : H5I_INVALID_HID;
        hid_t mt = t >= 0 ? H5Tget_native_type(t, H5T_DIR_ASCEND)
                          : H5I_INVALID_HID;
        ssize_t nl = a >= 0 ? H5Aget_name(a, 0, NULL) : -1;
        hssize_t np = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
        size_t es = mt >= 0 ? H5Tget_size(mt) : 0;
        rc = -1;
        if (nl >= 0 && np >= 0 && es > 0 &&
            (hssize_t)es * np <= HP_MAX_READ_BYTES) {
            char *name = bf_malloc((size_t)nl + 1);
            void *buf = bf_calloc((size_t)np ? (size_t)np : 1, es);
            if (H5Aget_name(a, (size_t)nl + 1, name) >= 0 &&
                H5Aread(a, mt, buf) >= 0) {
                rc = copy_to_scratch(scratch, name, t, sp, mt, buf);
                if (H5Tdetect_class(mt, H5T_VLEN) > 0 ||
                    H5Tis_variable_str(mt) > 0)
                    H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, buf);
            }
            free(buf);
            free(name);
        }
        if (rc)
            fail(why, "attribute");
        if (mt >= 0)
            H5Tclose(mt);
        if (sp >= 0)
            H5Sclose(sp);
        if (t >= 0)
            H5Tclose(t);
        if (a >= 0)
            H5Aclose(a);
    }
    return rc;
}

/* What readers do with a dataset's scales (session.c reattach_scales,
 * h5check): dereference DIMENSION_LIST and name the scale.  (The scale
 * itself is probed as an object of its group.) */
static herr_t scale_visit(hid_t did, unsigned dim, hid_t sid, void *data)
{
    char name[256], *why = data;
    (void)did;
    (void)dim;
    if (H5Iget_name(sid, name, sizeof name) < 0)
        fail(why, "dimension scale");
    return 0;
}

/* Everything a reader or writer of the session touches in a dataset:
 * type, shape, creation properties, the chunk index (walked by
 * H5Dget_storage_size), variable-length data, dimension scales. */
static int probe_dataset(hid_t d, char why[400])
{
    int rc = -1;
    hsize_t dims[H5S_MAX_RANK];
    hid_t t = H5Dget_type(d), sp = H5Dget_space(d), dcpl = H5Dget_create_plist(d);
    hid_t mt = H5I_INVALID_HID;
    int rank = sp >= 0 ? H5Sget_simple_extent_dims(sp, dims, NULL) : -1;
    if (t < 0 || rank < 0 || dcpl < 0 || H5Pget_layout(dcpl) < 0) {
        fail(why, "type, shape or layout");
        goto done;
    }
    int nf = H5Pget_nfilters(dcpl);
    for (int i = 0; i < nf; i++) {
        unsigned flags, cd[16];
        size_t ncd = 16;
        char fname[64];
        if (H5Pget_filter2(dcpl, (unsigned)i, &flags, &ncd, cd, sizeof fname,
                           fname, NULL) < 0) {
            fail(why, "filters");
            goto done;
        }
    }
    (void)H5Dget_storage_size(d); /* walks the chunk index */
    if (H5Eget_num(H5E_DEFAULT) > 0) {
        fail(why, "chunk index");
        goto done;
    }
    if (H5Tdetect_class(t, H5T_VLEN) > 0 || H5Tis_variable_str(t) > 0) {
        hssize_t np = H5Sget_simple_extent_npoints(sp);
        mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
        size_t es = mt >= 0 ? H5Tget_size(mt) : 0;
        /* es * np compared by division: 2^62 elements overflow it */
        if (np < 0 || es == 0 || np > HP_MAX_READ_BYTES / (hssize_t)es) {
            snprintf(why, 400, "declared %lld elements of variable-length "
                     "data (more than the %lld bytes a reader may take)",
                     (long long)np, (long long)HP_MAX_READ_BYTES);
            goto done;
        }
        void *buf = bf_calloc((size_t)np ? (size_t)np : 1, es);
        herr_t r = np ? H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) : 0;
        if (r >= 0 && np)
            H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, buf);
        free(buf);
        if (r < 0) {
            fail(why, "variable-length data");
            goto done;
        }
    }
    for (int k = 0; k < rank && !why[0]; k++) {
        int ns = H5DSget_num_scales(d, (unsigned)k);
        if (ns > 0 &&
            H5DSiterate_scales(d, (unsigned)k, NULL, scale_visit, why) < 0)
            fail(why, "dimension scales");
    }
    if (!why[0] && H5DSis_scale(d) > 0 && H5DSget_scale_name(d, NULL, 0) < 0)
        fail(why, "dimension scale name");
    rc = why[0] ? -1 : 0;
done:
    if (mt >= 0)
        H5Tclose(mt);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (sp >= 0)
        H5Sclose(sp);
    if (t >= 0)
        H5Tclose(t);
    return rc;
}

static herr_t link_visit(hid_t g, const char *name, const H5L_info_t *info,
                         void *data)
{
    char *why = data;
    if (info->type == H5L_TYPE_SOFT || info->type == H5L_TYPE_EXTERNAL) {
        H5L_info_t li;
        if (H5Lget_info(g, name, &li, H5P_DEFAULT) < 0 ||
            li.u.val_size > (1u << 20)) {
            fail(why, "link");
            return 0;
        }
        char *v = bf_malloc(li.u.val_size + 1);
        if (H5Lget_val(g, name, v, li.u.val_size, H5P_DEFAULT) < 0)
            fail(why, "link value");
        free(v);
    }
    return 0;
}

/* One object (path absolute): header, attributes, and what its kind has. */
static int probe_object(hid_t fid, hid_t scratch, const char *path,
                        char why[400])
{
    H5O_info_t info;
    int rc = -1;
    hid_t o = H5Oopen(fid, path, H5P_DEFAULT);
    if (o < 0 || H5Oget_info2(o, &info, H5O_INFO_BASIC | H5O_INFO_HDR) < 0) {
        fail(why, "object header");
        goto done;
    }
    if (probe_attrs(o, scratch, why) < 0)
        goto done;
    if (info.type == H5O_TYPE_DATASET) {
        rc = probe_dataset(o, why);
        goto done;
    }
    if (info.type == H5O_TYPE_GROUP) {
        H5G_info_t gi;
        if (H5Gget_info(o, &gi) < 0 ||
            H5Literate(o, H5_INDEX_NAME, H5_ITER_INC, NULL, link_visit,
                       why) < 0) {
            fail(why, "links");
            goto done;
        }
        if (why[0])
            goto done;
    }
    rc = 0;
done:
    if (o >= 0)
        H5Oclose(o);
    return rc;
}

/* The tree under top-level link `name`: every object H5Ovisit reaches. */
static int probe_tree(hid_t fid, hid_t scratch, const char *name,
                      char why[400])
{
    names objs = {0};
    size_t n = strlen(name) + 2;
    char *top = bf_malloc(n), *path = NULL;
    int rc = -1;
    hid_t o = H5I_INVALID_HID;
    snprintf(top, n, "/%s", name);
    H5L_info_t li;
    if (H5Lget_info(fid, top, &li, H5P_DEFAULT) < 0) {
        fail(why, "link");
        goto done;
    }
    if (li.type != H5L_TYPE_HARD) { /* soft or external: not followed */
        rc = 0;
        goto done;
    }
    o = H5Oopen(fid, top, H5P_DEFAULT);
    if (o < 0 || H5Ovisit2(o, H5_INDEX_NAME, H5_ITER_INC, obj_name, &objs,
                           H5O_INFO_BASIC) < 0) {
        fail(why, "list of objects");
        goto done;
    }
    rc = 0;
    for (size_t i = 0; i < objs.n && rc == 0; i++) {
        size_t k = strlen(top) + strlen(objs.v[i]) + 2;
        char w[400] = "";
        path = bf_realloc(path, k);
        if (!strcmp(objs.v[i], "."))
            snprintf(path, k, "%s", top);
        else
            snprintf(path, k, "%s/%s", top, objs.v[i]);
        rc = probe_object(fid, scratch, path, w);
        if (rc)
            snprintf(why, 400, "%.96s: %.300s", path,
                     w[0] ? w : "unreadable"); /* bounded */
    }
done:
    if (o >= 0)
        H5Oclose(o);
    for (size_t i = 0; i < objs.n; i++)
        free(objs.v[i]);
    free(objs.v);
    free(path);
    free(top);
    return rc;
}

static void child(const char *path, hid_t fapl, size_t start,
                  const char *only, int fd)
{
    char why[400];
    names top = {0};
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    /* the scratch file the attributes are copied to: in memory only (the
     * child exits without closing it) */
    hid_t core = H5Pcreate(H5P_FILE_ACCESS);
    hid_t scratch = H5I_INVALID_HID;
    if (core >= 0 && H5Pset_fapl_core(core, 1 << 16, 0) >= 0)
        scratch = H5Fcreate("h5probe-scratch", H5F_ACC_TRUNC, H5P_DEFAULT, core);
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, fapl);
    hid_t root = fid >= 0 ? H5Gopen2(fid, "/", H5P_DEFAULT) : H5I_INVALID_HID;
    why[0] = '\0';
    if (root < 0)
        fail(why, "superblock or root group");
    else if (probe_attrs(root, scratch, why) == 0 &&
             H5Literate(root, H5_INDEX_NAME, H5_ITER_INC, NULL, link_name,
                        &top) < 0)
        fail(why, "root group links");
    if (why[0]) {
        send_rec(fd, 'F', why);
        _exit(0);
    }
    send_rec(fd, 'R', NULL);
    for (size_t i = start; i < top.n; i++) {
        if (only && strcmp(only, top.v[i]))
            continue;
        char idx[24];
        snprintf(idx, sizeof idx, "%zu", i);
        send_rec(fd, 'I', idx); /* where to restart after a crash */
        send_rec(fd, 'G', top.v[i]);
        why[0] = '\0';
        if (probe_tree(fid, scratch, top.v[i], why))
            send_rec(fd, 'D', why);
        else
            send_rec(fd, 'O', NULL);
    }
    send_rec(fd, 'E', NULL);
    _exit(0);
}

/* ---- parent ------------------------------------------------------------- */

static void add_damage(hp_report *r, const char *name, const char *why)
{
    r->names = bf_realloc(r->names, (r->n + 1) * sizeof *r->names);
    r->whys = bf_realloc(r->whys, (r->n + 1) * sizeof *r->whys);
    r->names[r->n] = bf_strdup(name);
    r->whys[r->n] = bf_strdup(why);
    r->n++;
}

/* Read exactly n bytes before `deadline` (monotonic s); 0 ok, 1 EOF,
 * 2 timeout, -1 error. */
static int read_full(int fd, void *buf, size_t n, double deadline)
{
    unsigned char *p = buf;
    while (n) {
        double left = deadline - bf_now();
        if (left <= 0)
            return 2;
        struct pollfd pf = {fd, POLLIN, 0};
        int pr = poll(&pf, 1, (int)(left * 1000) + 1);
        if (pr < 0 && errno == EINTR)
            continue;
        if (pr < 0)
            return -1;
        if (pr == 0)
            return 2;
        ssize_t k = read(fd, p, n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0)
            return -1;
        if (k == 0)
            return 1;
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

int hp_probe(const char *path, hid_t fapl, double timeout_s,
             const char *only, hp_report *r)
{
    size_t start = 0, seen = 0; /* seen: index after the current object */
    memset(r, 0, sizeof *r);
    for (;;) {
        int pfd[2];
        if (pipe(pfd) != 0)
            return -1;
        fflush(NULL);
        pid_t pid = fork();
        if (pid < 0) {
            close(pfd[0]);
            close(pfd[1]);
            return -1;
        }
        if (pid == 0) {
            close(pfd[0]);
            child(path, fapl, start, only, pfd[1]);
        }
        close(pfd[1]);
        char *current = NULL; /* top-level object being probed */
        int root_ok = 0, finished = 0, timed_out = 0;
        for (;;) {
            unsigned char hdr[5];
            int k = read_full(pfd[0], hdr, 5, bf_now() + timeout_s);
            if (k) {
                timed_out = k == 2;
                break;
            }
            size_t n = (size_t)hdr[1] | (size_t)hdr[2] << 8 |
                       (size_t)hdr[3] << 16 | (size_t)hdr[4] << 24;
            char *text = bf_malloc(n + 1);
            if (n && read_full(pfd[0], text, n, bf_now() + timeout_s)) {
                free(text);
                break;
            }
            text[n] = '\0';
            switch (hdr[0]) {
            case 'R': root_ok = 1; break;
            case 'F':
                r->file_damaged = 1;
                snprintf(r->why, sizeof r->why, "%s", text);
                finished = 1;
                break;
            case 'I':
                seen = (size_t)strtoull(text, NULL, 10) + 1;
                break;
            case 'G':
                free(current);
                current = text;
                text = NULL;
                break;
            case 'D':
                if (current)
                    add_damage(r, current, text);
                free(current);
                current = NULL;
                break;
            case 'O':
                free(current);
                current = NULL;
                break;
            case 'E': finished = 1; break;
            }
            free(text);
        }
        close(pfd[0]);
        if (timed_out)
            kill(pid, SIGKILL);
        int status = 0;
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
            ;
        char why[128];
        if (timed_out)
            snprintf(why, sizeof why, "reading its metadata did not finish "
                     "in %.0f s", timeout_s);
        else if (WIFSIGNALED(status))
            snprintf(why, sizeof why, "libhdf5 crashed reading its metadata "
                     "(signal %d)", WTERMSIG(status));
        else
            snprintf(why, sizeof why, "the probe stopped (exit status %d)",
                     WIFEXITED(status) ? WEXITSTATUS(status) : -1);
        if (finished) {
            free(current);
            return 0;
        }
        if (!root_ok) { /* died before the root was read */
            r->file_damaged = 1;
            snprintf(r->why, sizeof r->why, "the superblock or root group: "
                     "%s", why);
            free(current);
            return 0;
        }
        if (!current) { /* died between objects: nothing to blame */
            free(current);
            return 0;
        }
        add_damage(r, current, why);
        free(current);
        start = seen; /* the objects after the one that killed it */
    }
}

const char *hp_damage(const hp_report *r, const char *name)
{
    for (size_t i = 0; i < r->n; i++)
        if (!strcmp(r->names[i], name))
            return r->whys[i];
    return NULL;
}

void hp_report_free(hp_report *r)
{
    for (size_t i = 0; i < r->n; i++) {
        free(r->names[i]);
        free(r->whys[i]);
    }
    free(r->names);
    free(r->whys);
    memset(r, 0, sizeof *r);
}
