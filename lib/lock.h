/*
 * lock.h - whole-file locks for session files, where flock(2) works and
 * where it does not (prefix lk_).
 *
 * Methods (what is guaranteed where):
 *   1. flock(2) on the file (LK_FLOCK).  What HDF5 itself, h5py and HDFView
 *      take, so a session open in one of them is not replaced under it.
 *      Local filesystems; NFS (the Linux client turns flock into NFS byte-
 *      range locks, coherent across clients); Lustre mounted with -o flock;
 *      GPFS.
 *   2. fcntl(2) open-file-description locks on the whole file (LK_FCNTL,
 *      F_OFD_SETLK), used when flock fails with ENOLCK, EOPNOTSUPP, ENOSYS
 *      or EINVAL (Lustre without -o flock, some FUSE and cluster
 *      filesystems).  POSIX byte-range locks: coherent across a cluster
 *      where the filesystem implements them.  On a local Linux filesystem
 *      they do not see flock holders, so an h5py reader there is not
 *      protected (it is where flock works, and flock is then used).
 *   3. a lock file beside the session (LK_FILE, ".NAME.h5.lock", created
 *      O_EXCL, holding "host pid"), when neither lock works (NFS mounted
 *      with nolock): writers exclude each other; readers take no lock,
 *      which is safe for them since a commit is a rename(2) (a reader keeps
 *      the complete old file it opened).  A lock file left by a writer
 *      that died on this host is removed by the next one; one from another
 *      host stays until removed by hand (the message names it).
 * BF_LOCK=flock, fcntl or lockfile in the environment forces a method for
 * filesystems whose flock succeeds without protecting anything across
 * machines (Lustre -o localflock: use BF_LOCK=fcntl where fcntl locks are
 * coherent).  Every program using a session must then use the same value.
 */
#ifndef BF_LOCK_H
#define BF_LOCK_H

#include <stddef.h>

enum lk_method { LK_AUTO = 0, LK_FLOCK = 1, LK_FCNTL = 2, LK_FILE = 3 };

/* The method BF_LOCK forces, or LK_AUTO. */
int lk_forced(void);

/* 1 if errno value err from flock/fcntl means "this filesystem does not
 * do that kind of lock" (ENOLCK, EOPNOTSUPP, ENOSYS, EINVAL). */
int lk_unsupported(int err);

/* Lock open file fd, shared or exclusive, without waiting: flock, or an
 * OFD fcntl lock when flock is unsupported here (or when forced).  The
 * lock goes when fd is closed.  Returns 0, EWOULDBLOCK while another
 * holds a conflicting lock, or an errno (lk_unsupported(): neither method
 * works on this filesystem).  *method: the one that answered. */
int lk_try(int fd, int exclusive, int *method);

/* Take the lock file of session `path` without waiting.  Returns 0
 * (*lock_path is the malloc'd name, release with lk_file_release),
 * EWOULDBLOCK (held: holder describes "HOST pid N"), or an errno.  A lock
 * file of a dead process on this host is removed first. */
int lk_file_try(const char *path, char **lock_path, char *holder,
                size_t holder_n);

/* Remove a lock file taken by lk_file_try and free the name.  NULL ok. */
void lk_file_release(char *lock_path);

#endif
