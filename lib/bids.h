/*
 * bids.h - Motion-BIDS (prefix bids_): the `motion` datatype of BIDS 1.9+
 * written from a session, and read back as Xsens frames.
 *
 * Written (bids_write), for labels sub, [ses], task, tracksys, [run]:
 *
 *   dataset_description.json, README, participants.tsv, participants.json
 *                                        (a new dataset only)
 *   sub-<s>/[ses-<x>/]sub-<s>[_ses-<x>]_scans.tsv   (when acq_time is known)
 *   sub-<s>/[ses-<x>/]motion/<base>_motion.tsv      one row per frame, no
 *                                        header (the column names are the
 *                                        rows of _channels.tsv, in order)
 *                            <base>_channels.tsv    name component type
 *                                        tracked_point units reference_frame
 *                            <base>_channels.json   the reference frames
 *                            <base>_motion.json     TaskName,
 *                                        SamplingFrequency, ...
 *   with <base> = sub-<s>[_ses-<x>]_task-<t>_tracksys-<y>[_run-<n>];
 *   and, with analysis tables (bids_recording.deriv), a derivative dataset
 *   derivatives/bodyflight/ (its own dataset_description.json) holding
 *   sub-<s>/[ses-<x>/]motion/<base>_desc-<d>_<suffix>.tsv and .json.
 *
 * Channels, in this order:
 *   latency                  LATENCY  s from the first frame (gaps kept)
 *   <Segment>_quat_w/x/y/z   ORNT     the 23 MVN segments' orientation
 *                                     q_GB (segment -> global), MVN native
 *                                     segment axes (all identity in the
 *                                     `identity` pose; xsens.md 1.6), units
 *                                     n/a (a unit quaternion)
 *   <Segment>_pos_x/y/z      POS      segment origin, m, global frame
 *   <Joint>_phi/theta/psi    JNTANG   the 45 joint angles in deg, component
 *                                     x, y, z = the rotation about the
 *                                     child segment's X, Y, Z axis
 *                                     (model.md 2: R = Rz(psi) Ry(theta)
 *                                     Rx(phi), extrinsic order XYZ)
 * Global frame: MVN's, right-handed, z up, heading arbitrary (SpatialAxes
 * "__S").  Values are written exactly (txt_num); a DOF not measured in the
 * recording is "n/a".
 *
 * Read (bids_read_motion): a _motion.tsv with its _channels.tsv and
 * _motion.json beside it, streamed through the frame callback of mvnx.h.
 */
#ifndef BF_BIDS_H
#define BF_BIDS_H

#include <stddef.h>

#include "bf.h"
#include "mvnx.h"
#include "table.h"

enum { BIDS_LABEL_MAX = 64 };

/* BIDS label of `in`: its letters and digits only ([A-Za-z0-9], BIDS
 * 1.9 "label"), at most BIDS_LABEL_MAX - 1 of them.  Returns the length
 * (0: nothing usable was left). */
size_t bids_label(const char *in, char out[BIDS_LABEL_MAX]);

/* The entities of one recording (already labels: bids_label). */
typedef struct bids_labels {
    const char *subject, *session;   /* session NULL or "" = none */
    const char *task, *tracksys;
    long run;                        /* 0 = no run entity */
} bids_labels;

/* What is written.  Arrays are row-major; n frames. */
typedef struct bids_recording {
    size_t n;
    double rate;                 /* Hz (> 0) */
    const double *time;          /* n, s (latency = time - time[0]) */
    const char *const *segment_labels;  /* SK_NXSENS MVN labels */
    const double *quat;          /* n x 23 x 4, native axes, scalar first */
    const double *pos;           /* n x 23 x 3 m; NULL = none */
    const double *angles;        /* 45 x n rad; NULL = none */
    const long long *dof_valid;  /* 45 (0 = "n/a"); NULL = all valid */
    /* a partial suit (model.md 1): the MVN configuration ("UpperBody")
     * and which of the 23 segments it measures; NULL = all measured.
     * Channels of unmeasured segments (and the joint angles they move)
     * get status "bad" with status_description "not measured in the MVN
     * <configuration> configuration", which bids_read_motion reads back
     * as the recording's configuration. */
    const char *configuration;
    const unsigned char *measured;   /* 23 */
    /* metadata; NULL / 0 = unknown, left out */
    const char *software_versions;
    const char *task_description;
    double height, mass;         /* m, kg */
    int has_epoch;
    long long epoch_ms;          /* UTC of the first frame (acq_time) */
    const char *dataset_name;
    const char *const *authors;
    size_t n_authors;
    /* analysis results for derivatives/bodyflight/ (n_deriv = 0: none):
     * table k becomes <base>_desc-<deriv_desc[k]>_<deriv_suffix[k]>.tsv
     * with a JSON sidecar of its columns' descriptions and units */
    const tbl *deriv;
    const char *const *deriv_desc;
    const char *const *deriv_suffix;
    size_t n_deriv;
} bids_recording;

/* Write the recording under the dataset folder `root`.  add = 0: a new
 * dataset; root must not exist or be empty.  add = 1: root is an existing
 * BIDS dataset (dataset_description.json); sub-<s> (or, when it exists,
 * sub-<s>/ses-<x>) must not exist yet, nor in derivatives/bodyflight;
 * participants.tsv gets the subject's row (created if absent).  Atomic:
 * on any error nothing under root has changed (the new folders are
 * renamed in last and removed again if a later rename fails; an empty
 * derivatives/ folder may stay).  Returns 0, BF_EX_CANTCREAT (output exists, cannot
 * create), BF_EX_IOERR, or BF_EX_DATAERR (participants.tsv unreadable). */
int bids_write(const char *root, const bids_labels *L,
               const bids_recording *r, int add, bf_err *e);

/* Stream a Motion-BIDS recording: `path` is its _motion.tsv; the
 * _channels.tsv and _motion.json of the same name prefix must be beside
 * it.  The frames delivered are those of an MVN body model: 23 segments in
 * MVN order, orientations from the ORNT quat_w/x/y/z channels whose
 * tracked_point is an MVN segment label (any case), in MVN native axes (as
 * bids_write writes them; h->version = 4).  The 16 segments the skeleton
 * maps (model.md 1) are required; a segment merged into one of them (L5,
 * T12, Neck, shoulders, toes) that has no channels takes the orientation
 * of the segment it is merged into.  Positions (POS x/y/z, m, cm or mm)
 * are delivered when all 23 segments have them, else frames have none.
 * A channel with status "bad" and a status_description "... MVN <X>
 * configuration" sets h->configuration to X (what bids_write writes for
 * a partial suit; euler then refuses or flags the joints it cannot
 * measure).
 * A LATENCY channel (s or ms) gives the frame index round(latency * rate),
 * so gaps survive; without one the index is the row number.  The rate is
 * the JSON's SamplingFrequency.  A header row in _motion.tsv (not
 * standard, but written by some tools) is recognised and skipped.
 * Checks as mvnx_read (values finite C-locale numbers, quaternions within
 * opts->max_norm_error of unit norm, indices increasing, gaps only with
 * allow_gaps), each error naming the file and line; missing segments are
 * listed by name.  Returns 0, BF_EX_NOINPUT / BF_EX_IOERR / BF_EX_DATAERR,
 * or the callback's code.  h is cleared first; free it with
 * mvnx_header_free (also on error). */
int bids_read_motion(const char *path, const mvnx_opts *opts, mvnx_header *h,
                     mvnx_frame_cb cb, void *ctx, bf_err *e);

/* The MVN segment (index, MVN order) that Xsens segment x is merged into
 * by the skeleton's mapping (model.md 1: L5 -> L3, T12 / Neck /
 * shoulders -> T8, toes -> feet); -1 for the 16 mapped segments. */
int bids_merged_into(int x);

/* 1 if path names a Motion-BIDS data file ("..._motion.tsv"). */
int bids_is_motion_file(const char *path);

#endif
