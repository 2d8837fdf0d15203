/*
 * mvnx.h - streaming reader of Xsens MVN exports (prefix mvnx_): MVNX
 * (XML) versions 3 and 4, and the spreadsheet sheet "Segment Orientation -
 * Quat" saved as CSV (xsens.md 1, 2.1).
 *
 * Both readers stream: the header is filled first, then the callback gets
 * one motion frame (type="normal") at a time; the memory used is bounded
 * by the size of one frame, whatever the file size.  Nothing of a frame
 * outlives the callback: copy what you keep.  The MVNX reader is libxml2's
 * SAX2 push parser fed from read(2): no tree is built.
 *
 * Every per-frame numeric element of xsens.md 1.5 is read (mvnx_field):
 * segment kinematics, foot contacts, sensor data, joint angles, centre of
 * mass; the per-frame <marker> text too.  Each value comes both as a
 * double (what strtod gives for the text) and, when the text is a plain
 * decimal ("-0.146731": at most 18 digits, no exponent), as the printed
 * number exactly: an integer and a count of decimals (mvnx_values), so a
 * consumer can store the recording losslessly as fixed-point integers.
 *
 * What is checked (each failure is BF_EX_DATAERR with a message naming the
 * file, the line and the frame index):
 *   - well-formed XML (a truncated file is reported as such), root <mvnx>,
 *     version 3 or 4 (version 2 is refused), no DOCTYPE (so no entities:
 *     an entity bomb fails at once), no network access;
 *   - <segments> before <frames>; segmentCount / sensorCount / jointCount
 *     agree with the lists;
 *   - per frame: <orientation> and <position> present, every element's
 *     value count equal to entities x components (entities from the
 *     header's lists; when a list is absent, from the frames' count
 *     attribute, else from the first motion frame), every value a finite
 *     C-locale number (the user's locale never matters), every segment
 *     quaternion within opts.max_norm_error of unit norm;
 *   - motion frame indices strictly increasing, by a constant stride (the
 *     greatest common divisor of the steps: 1, or k for an export that
 *     kept every k-th frame); steps longer than the stride are gaps, an
 *     error listing the first ones unless opts.allow_gaps;
 *   - the optional parts of a frame (`time`, `ms`, each element) present in
 *     every motion frame or in none;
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
    MVNX_MAX_LIST = 64,   /* sensors, ergonomic joints, foot contacts */
    MVNX_MAX_POINT = 1024,/* segment points (<points>) */
    MVNX_MAX_CALIB = 8,   /* calibration frames accepted */
    MVNX_MAX_GAPS = 8,    /* gaps described in messages */
    MVNX_MARKER_MAX = 4096 /* bytes of one <marker> text kept */
};

/* The entity lists a per-frame element is laid out over (xsens.md 1.5:
 * "entity-major", in the order of the header's list). */
enum mvnx_entity {
    MVNX_SEGMENTS,       /* <segments> */
    MVNX_SENSORS,        /* <sensors> (or frames@sensorCount) */
    MVNX_JOINTS,         /* <joints> (or frames@jointCount) */
    MVNX_ERGO_JOINTS,    /* <ergonomicJointAngles> */
    MVNX_FOOT_CONTACTS,  /* <footContactDefinition> */
    MVNX_BODY,           /* one entity: the whole body (centre of mass) */
    MVNX_NENTITY
};

/* The per-frame numeric elements of xsens.md 1.5. */
enum mvnx_field {
    MVNX_ORIENTATION, MVNX_POSITION, MVNX_VELOCITY, MVNX_ACCELERATION,
    MVNX_ANGULAR_VELOCITY, MVNX_ANGULAR_ACCELERATION, MVNX_FOOT_CONTACT,
    MVNX_SENSOR_FREE_ACCELERATION, MVNX_SENSOR_ACCELERATION,
    MVNX_SENSOR_ANGULAR_VELOCITY, MVNX_SENSOR_MAGNETIC_FIELD,
    MVNX_SENSOR_ORIENTATION, MVNX_JOINT_ANGLE, MVNX_JOINT_ANGLE_XZY,
    MVNX_JOINT_ANGLE_ERGO, MVNX_JOINT_ANGLE_ERGO_XZY, MVNX_CENTER_OF_MASS,
    MVNX_NFIELD
};

/* What a per-frame element is (static table, mvnx_field_info). */
typedef struct mvnx_field_desc {
    const char *element;  /* MVNX element name, "sensorFreeAcceleration" */
    const char *name;     /* the same in snake_case (a dataset name) */
    int entity;           /* enum mvnx_entity */
    int components;       /* values per entity */
    const char *units;    /* "1", "m", "m/s", "rad/s", "deg", ... */
    const char *meaning;  /* one line: frame, convention */
} mvnx_field_desc;

/* Description of field f (0..MVNX_NFIELD-1), NULL outside. */
const mvnx_field_desc *mvnx_field_info(int f);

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
    int n_joints;           /* from <joints> (labels), else frames@
                               jointCount or the first jointAngle (labels
                               NULL); 0 when the file has no joints */
    char *joint_labels[MVNX_MAX_JOINT];
    /* The other entity lists, as segments and joints; counts are -1 until
     * known (a list, a count attribute, or the first motion frame), then
     * final when the first motion frame is delivered; labels NULL when the
     * file gives none. */
    int n_sensors, n_ergo, n_contacts;
    char *sensor_labels[MVNX_MAX_LIST];
    char *ergo_labels[MVNX_MAX_LIST];   /* T8_Head, ... */
    char *contact_labels[MVNX_MAX_LIST];/* LeftFoot_Heel, ... */
    /* Segment points (<points>, xsens.md 1.3): label, segment (0-based,
     * file order) and position in the segment frame (m; v3 pos_s, v4
     * pos_b). */
    int n_points;
    char **point_labels;    /* n_points */
    int *point_segment;     /* n_points */
    double *point_pos;      /* n_points x 3 */
    int has_field[MVNX_NFIELD]; /* elements the motion frames carry (final
                                   once the first frame is delivered) */
    char *ignored_elements; /* names of the per-frame elements not read
                               (e.g. finger tracking), space-separated;
                               NULL if none */
    int n_calib;
    mvnx_calib calib[MVNX_MAX_CALIB];
    /* Filled as reading proceeds; final when the reader returns 0. */
    size_t n_frames;        /* motion frames delivered */
    long long index_stride; /* index step of the export (1, or k when every
                               k-th frame was exported); 0 for one frame */
    size_t n_gaps;          /* gaps in the index (only with allow_gaps) */
    long long n_missing;    /* frames missing in those gaps (strides) */
    size_t n_markers;       /* motion frames with a <marker> */
    /* the `time` attribute's rate: index steps per second between the
     * first and the last motion frame (0 when unknown) */
    double time_rate;
} mvnx_header;

/* One element's values in one frame. */
typedef struct mvnx_values {
    int n;                  /* entities x components; 0 = absent */
    const double *v;        /* the values (as strtod gives them) */
    const long long *packed;/* the printed numbers exactly: v[i] is the
                               double nearest packed[i] / 10^decimals; NULL
                               when some value is not a plain decimal of
                               at most 18 digits */
    int decimals;           /* the most decimals of any value (values
                               with fewer are scaled: "1" -> 1000000 at 6) */
} mvnx_values;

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
    /* every element (orientation, position and joint_angle above are
     * field[...].v); CSV: orientation only */
    mvnx_values field[MVNX_NFIELD];
    /* `time` as printed (packed, decimals), when has_time and it is a
     * plain decimal (time_packable) */
    int time_packable;
    long long time_packed;
    int time_decimals;
    const char *marker;     /* <marker> text (at most MVNX_MARKER_MAX
                               bytes, UTF-8 as in the file), NULL if none */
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
