/*
 * h5probe.h - find the damaged parts of an HDF5 file without risking the
 * calling process (prefix hp_).
 *
 * libhdf5 1.10 crashes (SIGSEGV, heap corruption) on some damaged files:
 * its checksums catch damaged object headers, B-tree nodes and heaps, but
 * several of its error paths then free or dereference garbage (e.g.
 * H5G__dense_iterate, H5Ocopy), and the global heap of variable-length
 * data and the version-1 B-trees of chunked datasets carry no checksum at
 * all.  hp_probe reads every piece of metadata a session reader or
 * writer will touch in a child process (fork), one top-level object at a
 * time; the child crashing, failing or hanging marks that object damaged,
 * and the caller then never touches it.  Raw data is not read (corrupt
 * numbers or compressed chunks give errors or wrong values, not crashes).
 *
 * Call it before this process opens the file with HDF5, and before
 * starting threads (fork).
 */
#ifndef BF_H5PROBE_H
#define BF_H5PROBE_H

#include <stddef.h>

#include <hdf5.h>

typedef struct hp_report {
    int file_damaged;   /* 1: the superblock, root group or root attributes
                           are damaged: the file cannot be used at all */
    char why[512];      /* what failed, when file_damaged */
    size_t n;           /* damaged top-level objects */
    char **names;       /* their link names under "/" */
    char **whys;        /* what failed for each: HDF5's innermost error
                           message, or the signal / timeout of the child */
} hp_report;

/* Probe `path` (opened read-only with access properties fapl) in child
 * processes: the root always, then every top-level object (only = NULL)
 * or only the one named `only` ("" = none).  Each child gets at most
 * timeout_s seconds per top-level object.  Fills *r (free with
 * hp_report_free).  Returns 0, or -1 when no child could be started
 * (errno set; *r then reports nothing damaged). */
int hp_probe(const char *path, hid_t fapl, double timeout_s,
             const char *only, hp_report *r);

/* 1 if a session's copy of an object (session.c) copies its attribute
 * `name` of file type ft (ft < 0: judged by the name alone): not the
 * dimension-scale bookkeeping DIMENSION_LIST and REFERENCE_LIST (re-made
 * when the scales are reattached), not references (they cannot point into
 * another file).  The probe copies exactly these. */
int hp_attr_copied(const char *name, hid_t ft);

/* NULL if top-level object `name` is intact, else what is wrong. */
const char *hp_damage(const hp_report *r, const char *name);

void hp_report_free(hp_report *r);

#endif
