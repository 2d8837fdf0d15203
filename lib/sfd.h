/*
 * sfd.h - the HDF5 file driver of a session transaction's new file
 * (prefix sfd_): POSIX pread/pwrite, like HDF5's default "sec2" driver,
 * except that a failing write never reaches libhdf5.
 *
 * Why: libhdf5 1.10 does not survive write errors.  When the disk fills
 * up (ENOSPC) or the file size limit is hit (EFBIG) under H5Ocopy,
 * H5Dwrite or H5Fclose, it crashes (SIGSEGV in H5Ocopy, in H5Fclose, or
 * in its atexit handler once a close has failed).  This driver turns
 * every write error into a recorded status: the write "succeeds" for
 * HDF5, its bytes are kept in memory so that HDF5 reads back what it
 * wrote, and from then on nothing more goes to disk.  The session layer
 * checks the status after every step and abandons the transaction (the
 * new file is discarded; the session is untouched).
 *
 * Memory: after a failure, metadata written is kept (small); raw data is
 * kept up to SFD_KEEP_RAW_BYTES and dropped beyond (reads of dropped
 * bytes give zeros; the file is being discarded anyway).  The session
 * layer stops at its next call, so little is written after a failure.
 *
 * The driver is registered with libhdf5 once per process (the library's
 * registry is process-global); everything else lives in the caller's
 * sfd_status.
 */
#ifndef BF_SFD_H
#define BF_SFD_H

#include <stddef.h>

#include <hdf5.h>

#define SFD_KEEP_RAW_BYTES (64u << 20)

/* What happened to the file's writes; owned by the caller, who must keep
 * it alive (and at the same address) until the file is closed. */
typedef struct sfd_status {
    int err;            /* errno of the first failed write, 0 if none */
    int discard;        /* set by the caller: write nothing more to disk */
    size_t kept;        /* bytes held in memory instead of on disk */
    size_t dropped;     /* raw bytes dropped (beyond SFD_KEEP_RAW_BYTES) */
} sfd_status;

/* Make a file access property list use this driver, reporting into *st
 * (zeroed here).  Returns 0, or -1 with the HDF5 error stack set. */
int sfd_set_fapl(hid_t fapl, sfd_status *st);

#endif
