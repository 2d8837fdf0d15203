/*
 * mvnx.h - streaming reader of Xsens MVN exports (prefix mvnx_): MVNX
 * (XML) versions 3 and 4, and the spreadsheet sheet "Segment Orientation -
 * Quat" saved as CSV (xsens.md 1, 2.1).
 *
 * Both readers stream: the header is filled first, then the callback gets
 * one motion frame (type="normal") at a time; the memory used is bounded
 * by the size of one frame, whatever the file size.  Nothing of a frame
 * outlives the callback: copy what you keep.
 *
 * What is checked (each failure is BF_EX_DATAERR with a message naming the
 * file, the line and the frame index):
 *   - well-formed XML (a truncated file is reported as such), root <mvnx>,
 *     version 3 or 4 (version 2 is refused), no DOCTYPE (so no entities:
 *     an entity bomb fails at once), no network access;
 *   - <segments> before <frames>; segmentCount / jointCount agree;
 *   - per frame: <orientation> and <position> present, value counts equal
 *     entities x components, every value a finite C-locale number (the
 *     user's locale never matters), every quaternion within
 *     opts.max_norm_error of unit norm;
 *   - motion frame indices strictly increasing; gaps (missing frames) are
 *     an error listing the first gaps unless opts.allow_gaps;
 *   - the optional parts of a frame (`ms`, jointAngle) present in every
 *     motion frame or in none;
 *   - at least one motion frame.
 * A missing or unreadable file is BF_EX_NOINPUT / BF_EX_IOERR.
 */
#ifndef BF_MVNX_H
#define BF_MVNX_H

#include <stddef.h>

#include "bf.h"

enum {
    MVNX_MAX_SEG = 64,    /* segments accepted in <segments> (23 + props) */
    MVNX_MAX_JOINT = 64,  /* joints accepted in <joints> */
    MVNX_MAX_CALIB = 8,   /* calibration frames accepted */
    MVNX_MAX_GAPS = 8     /* gaps described in messages */
};

/* Reader options; mvnx_opts_default() gives the documented defaults. */
typedef struct mvnx_opts {
    double max_norm_error;  /* largest accepted | |q| - 1 |; 1e-3 */
    int allow_gaps;         /* 1: gaps in the motion frame index are
                               counted (mvnx_header.n_gaps), not errors */
    int csv_decimal_comma;  /* CSV only: numbers use ',' as decimal mark
                               (then the separator must be ';' or tab) */
} mvnx_opts;

void mvnx_opts_default(mvnx_opts *o);

/* A calibration frame (type != "normal"), in the file's segment order. */
typedef struct mvnx_calib {
    char type[32];       /* "identity", "tpose", "tpose-isb", "npose", ...:
                            [A-Za-z0-9_.-]+ (checked), so usable as a
                            group name */
    double *orientation; /* n_segments x 4, q_GB scalar first */
    double *position;    /* n_segments x 3, m, global */
} mvnx_calib;

/* Everything before the first motion frame.  Strings are malloc'd (NULL
 * when absent) and free text is kept opaque; originalFilename is never
 * read (it is PII).  Free with mvnx_header_free. */
typedef struct mvnx_header {
    const char *format;     /* "mvnx" or "csv" (static) */
    int version;            /* MVNX version 3 or 4; 0 for CSV */
    double frame_rate;      /* Hz (subject frameRate, or the CSV rate) */
    char *mvn_version, *mvn_build;  /* <mvn version build> */
    char *comment;          /* <mvnx><comment> (at most 64 KiB kept) */
    char *subject_label, *rec_date, *configuration, *subject_comment;
    int n_segments;         /* segments in file order (23 for a suit) */
    char *segment_labels[MVNX_MAX_SEG];
    int n_joints;           /* from <joints>; 0 when absent (then
                               jointAngle is not read) */
    char *joint_labels[MVNX_MAX_JOINT];
    int n_calib;
    mvnx_calib calib[MVNX_MAX_CALIB];
    /* Filled as reading proceeds; final when the reader returns 0. */
    size_t n_frames;        /* motion frames delivered */
    size_t n_gaps;          /* gaps in the index (only with allow_gaps) */
    long long n_missing;    /* frames missing in those gaps */
} mvnx_header;

/* One motion frame; pointers are valid during the callback only. */
typedef struct mvnx_frame {
    long long index;        /* `index` attribute (CSV: Frame column) */
    int has_time;           /* 0 for CSV */
    double time_ms;         /* `time`: ms since the first motion frame */
    int has_epoch;          /* `ms` attribute present */
    long long epoch_ms;     /* `ms`: UTC epoch ms */
    const double *orientation;  /* n_segments x 4, q_GB scalar first, raw
                                   (signs as in the file) */
    const double *position;     /* n_segments x 3, m; NULL for CSV */
    const double *joint_angle;  /* n_joints x 3, deg (x, y, z of ZXY,
                                   xsens.md 6.1); NULL when absent */
    long line;              /* line of the <frame> start tag / CSV row */
} mvnx_frame;

/* Called once per motion frame, in file order, the header complete.
 * Return 0 to go on; anything else stops reading and is returned by the
 * reader (fill e with the reason). */
typedef int (*mvnx_frame_cb)(void *ctx, const mvnx_header *h,
                             const mvnx_frame *f, bf_err *e);

/* Stream an MVNX file.  opts NULL = defaults.  h is cleared first and
 * owned by the caller afterwards (mvnx_header_free, also on error).
 * Returns 0, or BF_EX_NOINPUT / BF_EX_IOERR / BF_EX_DATAERR (message names
 * the file, line and frame), or the callback's code. */
int mvnx_read(const char *path, const mvnx_opts *opts, mvnx_header *h,
              mvnx_frame_cb cb, void *ctx, bf_err *e);

/* Stream the "Segment Orientation - Quat" sheet saved as CSV: a header
 * line "Frame" + 92 columns "<Segment> q0".."<Segment> q3" (xsens.md 2.1;
 * spaced or unspaced segment names, any case, optional quotes), separator
 * ',', ';' or tab (detected from the header), then one row per frame.  The
 * CSV has no frame rate: rate_hz (> 0) gives it.  The header gets the 23
 * MVN segment labels, no joints, no calibration; frames have no position,
 * time or epoch.  Same checks and return codes as mvnx_read. */
int mvnx_read_csv(const char *path, double rate_hz, const mvnx_opts *opts,
                  mvnx_header *h, mvnx_frame_cb cb, void *ctx, bf_err *e);

/* Calibration frame of the given type, or NULL. */
const mvnx_calib *mvnx_find_calib(const mvnx_header *h, const char *type);

/* Release what the header owns and clear it.  NULL ok. */
void mvnx_header_free(mvnx_header *h);

#endif
