/* sfd.c - HDF5 file driver whose write errors never reach libhdf5 (see
 * sfd.h).  Semantics of the callbacks follow HDF5's VFD contract
 * (H5FDpublic.h): addresses are byte offsets, EOA is the end of the
 * allocated address space (kept for HDF5), EOF the end of the file. */
#include "sfd.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bf.h"

#define SFD_MAXADDR ((haddr_t)INT64_MAX)

/* Bytes HDF5 wrote after the first failure, kept for reading back. */
typedef struct extent {
    haddr_t addr;
    size_t size;
    unsigned char *data;
} extent;

typedef struct sfd_file {
    H5FD_t pub;          /* must come first (HDF5 casts) */
    int fd;
    haddr_t eoa, eof;
    dev_t dev;
    ino_t ino;
    sfd_status *st;
    extent *ext;
    size_t n_ext, cap_ext;
    size_t raw_kept;
} sfd_file;

typedef struct sfd_info { sfd_status *st; } sfd_info;

static hid_t sfd_id = H5I_INVALID_HID; /* driver registered with libhdf5 */
static pthread_mutex_t sfd_lock = PTHREAD_MUTEX_INITIALIZER;

static herr_t sfd_term(void)
{
    sfd_id = H5I_INVALID_HID;
    return 0;
}

static H5FD_t *sfd_open(const char *name, unsigned flags, hid_t fapl,
                        haddr_t maxaddr)
{
    const sfd_info *info = H5Pget_driver_info(fapl);
    int of = (flags & H5F_ACC_RDWR) ? O_RDWR : O_RDONLY;
    struct stat sb;
    (void)maxaddr;
    if (!info || !info->st || !name || !*name)
        return NULL;
    if (flags & H5F_ACC_TRUNC)
        of |= O_TRUNC;
    if (flags & H5F_ACC_CREAT)
        of |= O_CREAT;
    if (flags & H5F_ACC_EXCL)
        of |= O_EXCL;
    int fd = open(name, of | O_CLOEXEC, 0666);
    if (fd < 0)
        return NULL;
    if (fstat(fd, &sb) != 0) {
        close(fd);
        return NULL;
    }
    sfd_file *f = bf_calloc(1, sizeof *f);
    f->fd = fd;
    f->eof = (haddr_t)sb.st_size;
    f->dev = sb.st_dev;
    f->ino = sb.st_ino;
    f->st = info->st;
    return &f->pub;
}

static herr_t sfd_close(H5FD_t *pf)
{
    sfd_file *f = (sfd_file *)pf;
    for (size_t i = 0; i < f->n_ext; i++)
        free(f->ext[i].data);
    free(f->ext);
    int r = close(f->fd);
    free(f);
    return r == 0 ? 0 : -1;
}

static int sfd_cmp(const H5FD_t *pa, const H5FD_t *pb)
{
    const sfd_file *a = (const sfd_file *)pa, *b = (const sfd_file *)pb;
    if (a->dev != b->dev)
        return a->dev < b->dev ? -1 : 1;
    if (a->ino != b->ino)
        return a->ino < b->ino ? -1 : 1;
    return 0;
}

static herr_t sfd_query(const H5FD_t *pf, unsigned long *flags)
{
    (void)pf;
    if (flags)
        *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA |
                 H5FD_FEAT_DATA_SIEVE | H5FD_FEAT_AGGREGATE_SMALLDATA;
    return 0;
}

static haddr_t sfd_get_eoa(const H5FD_t *pf, H5FD_mem_t type)
{
    (void)type;
    return ((const sfd_file *)pf)->eoa;
}

static herr_t sfd_set_eoa(H5FD_t *pf, H5FD_mem_t type, haddr_t addr)
{
    (void)type;
    ((sfd_file *)pf)->eoa = addr;
    return 0;
}

static haddr_t sfd_get_eof(const H5FD_t *pf, H5FD_mem_t type)
{
    (void)type;
    return ((const sfd_file *)pf)->eof;
}

/* Keep a write in memory (after a failure, or in discard mode). */
static void keep(sfd_file *f, H5FD_mem_t type, haddr_t addr, size_t size,
                 const void *buf)
{
    for (size_t i = f->n_ext; i-- > 0;)
        if (f->ext[i].addr == addr && f->ext[i].size == size) {
            memcpy(f->ext[i].data, buf, size); /* rewritten in place */
            return;
        }
    if (type == H5FD_MEM_DRAW && f->raw_kept + size > SFD_KEEP_RAW_BYTES) {
        f->st->dropped += size;
        return;
    }
    if (f->n_ext == f->cap_ext) {
        f->cap_ext = f->cap_ext ? 2 * f->cap_ext : 64;
        f->ext = bf_realloc(f->ext, f->cap_ext * sizeof *f->ext);
    }
    extent *x = &f->ext[f->n_ext++];
    x->addr = addr;
    x->size = size;
    x->data = bf_malloc(size);
    memcpy(x->data, buf, size);
    f->st->kept += size;
    if (type == H5FD_MEM_DRAW)
        f->raw_kept += size;
}

static herr_t sfd_read(H5FD_t *pf, H5FD_mem_t type, hid_t dxpl, haddr_t addr,
                       size_t size, void *buf)
{
    sfd_file *f = (sfd_file *)pf;
    unsigned char *p = buf;
    (void)type;
    (void)dxpl;
    if (addr > SFD_MAXADDR || size > SFD_MAXADDR - addr)
        return -1;
    size_t done = 0;
    while (done < size) {
        ssize_t k = pread(f->fd, p + done, size - done,
                          (off_t)(addr + done));
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0)
            return -1;
        if (k == 0)
            break;
        done += (size_t)k;
    }
    memset(p + done, 0, size - done); /* past the end of the file */
    for (size_t i = 0; i < f->n_ext; i++) {
        const extent *x = &f->ext[i];
        if (x->addr >= addr + size || x->addr + x->size <= addr)
            continue;
        haddr_t lo = x->addr > addr ? x->addr : addr;
        haddr_t hi = x->addr + x->size < addr + size ? x->addr + x->size
                                                     : addr + size;
        memcpy(p + (lo - addr), x->data + (lo - x->addr), hi - lo);
    }
    return 0;
}

static herr_t sfd_write(H5FD_t *pf, H5FD_mem_t type, hid_t dxpl,
                        haddr_t addr, size_t size, const void *buf)
{
    sfd_file *f = (sfd_file *)pf;
    const unsigned char *p = buf;
    (void)dxpl;
    if (addr > SFD_MAXADDR || size > SFD_MAXADDR - addr)
        return -1;
    size_t done = 0;
    while (!f->st->err && !f->st->discard && done < size) {
        ssize_t k = pwrite(f->fd, p + done, size - done,
                           (off_t)(addr + done));
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            f->st->err = k < 0 ? errno : EIO;
        else
            done += (size_t)k;
    }
    if (done < size)
        keep(f, type, addr + done, size - done, p + done);
    if (addr + size > f->eof)
        f->eof = addr + size;
    return 0;
}

static herr_t sfd_truncate(H5FD_t *pf, hid_t dxpl, hbool_t closing)
{
    sfd_file *f = (sfd_file *)pf;
    (void)dxpl;
    (void)closing;
    if (f->eoa == f->eof)
        return 0;
    if (!f->st->err && !f->st->discard &&
        ftruncate(f->fd, (off_t)f->eoa) != 0)
        f->st->err = errno;
    f->eof = f->eoa;
    return 0;
}

static const H5FD_class_t sfd_class = {
    .name = "bodyflight_session",
    .maxaddr = SFD_MAXADDR,
    .fc_degree = H5F_CLOSE_WEAK,
    .terminate = sfd_term,
    .fapl_size = sizeof(sfd_info),
    .open = sfd_open,
    .close = sfd_close,
    .cmp = sfd_cmp,
    .query = sfd_query,
    .get_eoa = sfd_get_eoa,
    .set_eoa = sfd_set_eoa,
    .get_eof = sfd_get_eof,
    .read = sfd_read,
    .write = sfd_write,
    .truncate = sfd_truncate,
    .fl_map = H5FD_FLMAP_DICHOTOMY,
};

int sfd_set_fapl(hid_t fapl, sfd_status *st)
{
    hid_t id;
    memset(st, 0, sizeof *st);
    pthread_mutex_lock(&sfd_lock);
    if (sfd_id < 0 || H5Iget_type(sfd_id) != H5I_VFL)
        sfd_id = H5FDregister(&sfd_class);
    id = sfd_id;
    pthread_mutex_unlock(&sfd_lock);
    if (id < 0)
        return -1;
    sfd_info info = {st};
    return H5Pset_driver(fapl, id, &info) < 0 ? -1 : 0;
}
