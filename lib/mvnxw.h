/*
 * mvnxw.h - writing MVNX version 4 files (prefix mw_), for synthetic
 * recordings.  The layout follows xsens.md section 1 so that our reader
 * and Xsens-compatible tools read it: root <mvnx version="4"> in the MVNX
 * namespace, <subject> with frameRate, 23 <segments>, 22 <joints> with
 * connectors, calibration frames by type, then normal frames with
 * <orientation> (23 x 4, scalar first, segment -> global, native MVN axes)
 * and <position> (23 x 3, m, global).
 *
 * The file is written to "PATH.tmp" and renamed on mw_close, so a reader
 * never sees a half-written recording.
 */
#ifndef BF_MVNXW_H
#define BF_MVNXW_H

#include "bf.h"

typedef struct mw_writer mw_writer;

typedef struct mw_header {
    double frame_rate;         /* Hz */
    const char *subject_label; /* free text */
    const char *comment;       /* free text (e.g. generator and seed) */
    const char *rec_date;      /* free text */
    const char *configuration; /* "FullBody" */
} mw_header;

/* Create the temporary file and write the header (segments, joints).
 * Returns 0 or BF_EX_CANTCREAT naming the file. */
int mw_open(const char *path, const mw_header *h, mw_writer **out, bf_err *e);

/* One calibration frame ("identity", "tpose", "tpose-isb"); all must come
 * before the first normal frame.  q: 23 x 4, p: 23 x 3. */
int mw_calibration(mw_writer *w, const char *type, const double *q,
                   const double *p, bf_err *e);

/* One normal frame: index (0-based), time in ms since the first normal
 * frame. */
int mw_frame(mw_writer *w, long index, double time_ms, const double *q,
             const double *p, bf_err *e);

/* Finish the document, flush, fsync and rename over the target. Frees w. */
int mw_close(mw_writer *w, bf_err *e);

/* Discard the temporary file.  Frees w; NULL ok. */
void mw_abort(mw_writer *w);

/* Encoding a pose of the project's skeleton (model.md 1, 2) as Xsens
 * segment data, the inverse of joints.h's decoding.  angles: SK_NDOF joint
 * angles (rad); scale: the body scale (skel.h); q_IB: attitude of the
 * pelvis frame B (scalar first, B -> global); pB: B's origin (m, global).
 * Fills xq (23 x 4, native MVN axes, segment -> global, scalar first) and
 * xp (23 x 3, m): mapped segments from the forward kinematics, the merged
 * ones (L5, T12, Neck) mid-way between their neighbours, the shoulders on
 * T8 mid-way from the head to the shoulder joints, the toes on the feet.
 * No noise: a generator adds its own. */
void mw_encode_pose(const double *angles, double scale, const double q_IB[4],
                    const double pB[3], double *xq, double *xp);

/* The three calibration frames of a body of this scale (xsens.md 1.6):
 * "identity" and "tpose" (every orientation exactly identity, positions of
 * the zero pose upright with the pelvis 0.95 scale m above the floor) and
 * "tpose-isb" (the arm chain in ISB axes).  Returns as mw_calibration. */
int mw_calibrations(mw_writer *w, double scale, bf_err *e);

/* The <comment> of an MVNX file's header (the provenance mw_header.comment
 * recorded), read with the project's MVNX reader, which stops at the first
 * motion frame.  *comment: malloc'd text (owned by the caller), NULL when
 * the file has none.  Returns 0, or mvnx_read's code (BF_EX_NOINPUT when
 * the file is missing, BF_EX_DATAERR when it is not MVNX). */
int mw_read_comment(const char *path, char **comment, bf_err *e);

/* Label of Xsens joint j (0..21), "?" outside. */
const char *mw_joint_label(int j);

#endif
