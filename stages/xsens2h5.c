/*
 * xsens2h5 - import an Xsens MVN recording into the /xsens group of a
 * session file (created if missing).
 *
 *   xsens2h5 [options] RECORDING SESSION.h5
 *
 * RECORDING is an MVNX file (versions 3 and 4; xsens.md 1) or the
 * "Segment Orientation - Quat" sheet of the MVN spreadsheet export saved as
 * CSV (xsens.md 2.1; its frame rate must be given as xsens2h5.frame_rate),
 * or a Motion-BIDS _motion.tsv with its _channels.tsv and _motion.json
 * (lib/bids.h: quaternion channels of the MVN segments, native axes).
 * The file is streamed (lib/mvnx.h) and so is the import: each motion
 * frame's values go into chunked, extendible datasets (ss_stream), whose
 * chunks worker threads compress while this thread parses, so memory stays
 * bounded whatever the recording's length.  Every per-frame element the
 * file carries is imported, each number exactly as printed: a packed
 * dataset (int32 at the element's decimals, CF scale_factor) unless some
 * value does not fit one, which makes the import start over with that
 * dataset widened (more decimals, or float64 holding strtod's values).
 * Quaternions are stored raw, as in the file (sign continuity is the euler
 * stage's business).
 *
 * Writes (schema/xsens2h5.yaml; S = 23 segments, J joints, E ergonomic
 * joints, C foot contacts, P segment points, M markers):
 *   /xsens/<element>           N x entities x components for each per-frame
 *                              element present (orientation, position,
 *                              velocity, ..., sensor_orientation,
 *                              joint_angle, ..., center_of_mass: the names
 *                              of mvnx_field_info), dimension scales time
 *                              and the entity names
 *   /xsens/time                N          s, (index - index0) / frame_rate
 *   /xsens/time_ms             N          ms, the `time` attribute (MVNX)
 *   /xsens/epoch_ms            N          ms, UTC epoch `ms` (when present)
 *   /xsens/frame_index         N          int64, `index` / CSV Frame
 *   /xsens/segment_names, joint_names, sensor_names, ergo_joint_names,
 *   foot_contact_names          the header's lists
 *   /xsens/point_names, point_position (P x 3, m), point_segment
 *   /xsens/marker_frame, marker_text  (M: frames with a <marker>)
 *   /xsens/calibration/<type>/orientation  S x 4, /position S x 3 (m)
 * and attributes of /xsens: mvnx_version (a number: 3 or 4; for CSV
 * xsens2h5.csv_version), frame_rate, index_stride, sample_rate,
 * time_rate, configuration, mvn_version, mvn_build, subject_label,
 * rec_date, comment, subject_comment, source_format ("mvnx" / "csv"),
 * elements_not_imported, n_missing_frames (with allow_gaps).  The
 * recording's originalFilename is never copied.
 *
 * On any error nothing is written: the session stays as it was.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "bf.h"
#include "bids.h"
#include "cli.h"
#include "config.h"
#include "mvnx.h"
#include "session.h"
#include "skel.h"

static const cli_spec spec = {
    .stage = "xsens2h5",
    .usage = "xsens2h5 [options] RECORDING SESSION.h5",
    .summary = "import an Xsens MVN recording (MVNX 3/4, or the quaternion "
               "sheet as CSV) into /xsens",
    .n_positional = 2,
    .creates_session = 1,
    .group = "xsens"};

enum fmt { FMT_AUTO, FMT_MVNX, FMT_CSV, FMT_BIDS };

typedef struct settings {
    int format;          /* enum fmt */
    double frame_rate;   /* Hz; 0 = from the file */
    double max_norm_error;
    int allow_gaps;
    int csv_decimal_comma;
    long csv_version;
} settings;

static int read_settings(cli_stage *st, settings *s)
{
    static const char *const formats[] = {"auto", "mvnx", "csv", "bids",
                                          NULL};
    cfg_sec *sec = cli_section(st);
    bf_err *e = &st->err;
    int rc;
    if ((rc = cfg_enum(sec, "format", formats, FMT_AUTO,
                       "recording format: auto (by extension, else by "
                       "content), mvnx, csv or bids (a Motion-BIDS "
                       "_motion.tsv)",
                       &s->format, e)) ||
        (rc = cfg_double(sec, "frame_rate", 0, 0, 1e6,
                         "frame rate in Hz; required for CSV (which has "
                         "none); 0 = the MVNX frameRate (a different value "
                         "is an error)",
                         &s->frame_rate, e)) ||
        (rc = cfg_double_gt(sec, "max_quat_norm_error", 1e-3, 0, 1,
                            "largest accepted | |q| - 1 | of a segment "
                            "quaternion",
                            &s->max_norm_error, e)) ||
        (rc = cfg_bool(sec, "allow_gaps", 0,
                       "accept missing motion frames (gaps in the frame "
                       "index); /xsens/time keeps the true spacing",
                       &s->allow_gaps, e)) ||
        (rc = cfg_bool(sec, "csv_decimal_comma", 0,
                       "CSV numbers use ',' as decimal mark (separator ';' "
                       "or tab)",
                       &s->csv_decimal_comma, e)) ||
        (rc = cfg_int(sec, "csv_version", 4, 3, 4,
                      "MVNX version whose segment axes a CSV's quaternions "
                      "use (stored as mvnx_version): 4 = MVN 2018+ native "
                      "axes, 3 = MVN Studio 4.x (ISB arm axes)",
                      &s->csv_version, e)))
        return rc;
    return 0;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcasecmp(s + n - m, suffix) == 0;
}

/* Format of the recording: by extension, else the first non-blank byte
 * ('<' = XML). */
static int detect_format(const char *path, bf_err *e, int *fmt)
{
    if (bids_is_motion_file(path)) {
        *fmt = FMT_BIDS;
        return 0;
    }
    if (ends_with(path, ".mvnx") || ends_with(path, ".xml")) {
        *fmt = FMT_MVNX;
        return 0;
    }
    if (ends_with(path, ".csv") || ends_with(path, ".txt")) {
        *fmt = FMT_CSV;
        return 0;
    }
    FILE *f;
    if (bf_fopen_regular(path, "recording", &f, e))
        return e->code;
    int ch, n = 0;
    while ((ch = getc(f)) != EOF && n < 4096 &&
           (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n' ||
            ch == 0xEF || ch == 0xBB || ch == 0xBF))
        n++;
    fclose(f);
    *fmt = ch == '<' ? FMT_MVNX : FMT_CSV;
    return 0;
}

/* --- the import: frames streamed into chunked datasets ---------------- */

#define MAX_RESTARTS 40          /* bounded: each one widens one dataset */
#define MARKER_BYTES_MAX ((size_t)4 << 20)
#define PACK_MAX_DECIMALS 9

/* How each per-frame element is stored: packed int32 with at least
 * `dec` decimals, or float64.  A value that does not fit (more decimals,
 * out of int32 range, not a plain decimal) widens its dataset and the
 * import starts over: rare (MVN prints a fixed 6 decimals), bounded, and
 * the stored numbers are always exactly the file's. */
typedef struct plan {
    int f64[MVNX_NFIELD + 1];    /* the last slot: time_ms */
    int dec[MVNX_NFIELD + 1];
} plan;

enum { TIME_MS = MVNX_NFIELD };  /* plan slot of the `time` attribute */

/* One imported element: its stream and row layout. */
typedef struct col {
    ss_stream *s;
    int packed, dec;             /* int32 at dec decimals, or float64 */
    int nval;                    /* values per row (after the 23-segment cut) */
    int ent, comp;               /* entities, components per row */
} col;

typedef struct imp {
    cli_stage *st;
    const char *path;
    int csv;
    double want_rate;            /* xsens2h5.frame_rate (0: the file's) */
    plan *pl;
    int restart;                 /* 1: the plan changed, read again */
    int started;
    double rate;
    long long index0, last_index;
    size_t n;
    col c[MVNX_NFIELD + 1];      /* + time_ms */
    ss_stream *time, *index, *epoch;
    int has_time, has_epoch;
    int32_t *row32;
    double *row64;
    /* markers: row numbers and texts (bounded) */
    size_t n_markers, marker_bytes, marker_cap;
    long long *marker_row;
    char **marker_text;
} imp;

/* Entities of field f that are imported (segments past the 23 MVN ones,
 * props, are not). */
static int field_entities(const mvnx_header *h, int f)
{
    const mvnx_field_desc *d = mvnx_field_info(f);
    switch (d->entity) {
    case MVNX_SEGMENTS: return SK_NXSENS;
    case MVNX_SENSORS: return h->n_sensors;
    case MVNX_JOINTS: return h->n_joints;
    case MVNX_ERGO_JOINTS: return h->n_ergo;
    case MVNX_FOOT_CONTACTS: return h->n_contacts;
    default: return 1;
    }
}

/* Ask for a wider dataset for slot k and stop reading (the caller reads
 * the file again). */
static int widen(imp *I, int k, int dec, bf_err *e)
{
    if (dec > I->pl->dec[k] && dec <= PACK_MAX_DECIMALS && !I->pl->f64[k])
        I->pl->dec[k] = dec;
    else
        I->pl->f64[k] = 1;
    I->restart = 1;
    return bf_fail(e, BF_EX_SOFTWARE, "restart");
}

/* The values of one element as the stored row: int32 m * 10^(dec - d)
 * (exact), or the doubles.  Returns 0, or asks for a wider dataset. */
static int put_row(imp *I, int k, const mvnx_values *v, bf_err *e)
{
    col *c = &I->c[k];
    if (!c->packed)
        return ss_stream_append(c->s, v->v, 1, e);
    if (!v->packed || v->decimals > c->dec)
        return widen(I, k, v->packed ? v->decimals : 99, e);
    long long up = 1;
    for (int i = v->decimals; i < c->dec; i++)
        up *= 10;
    for (int i = 0; i < c->nval; i++) {
        long long p = v->packed[i];
        if (p > INT32_MAX || p < INT32_MIN)
            return widen(I, k, 99, e);
        p *= up; /* |p| < 2^31 10^9: no overflow */
        if (p > INT32_MAX || p < INT32_MIN)
            return widen(I, k, 99, e);
        I->row32[i] = (int32_t)p;
    }
    return ss_stream_append(c->s, I->row32, 1, e);
}

static int begin_col(imp *I, int k, const char *name, int row_rank,
                     const size_t *dims, int dec, const char *units,
                     bf_err *e)
{
    col *c = &I->c[k];
    char path[96];
    snprintf(path, sizeof path, "/xsens/%s", name);
    c->packed = !I->pl->f64[k];
    c->dec = dec > I->pl->dec[k] ? dec : I->pl->dec[k];
    if (c->packed && c->dec > PACK_MAX_DECIMALS) {
        I->pl->f64[k] = 1;
        c->packed = 0;
    }
    return ss_stream_begin(I->st->session, path, c->packed ? SS_I32 : SS_F64,
                           row_rank, dims, c->packed ? c->dec : -1, units,
                           &c->s, e);
}

/* First motion frame: check the body model and open the streams. */
static int start(imp *I, const mvnx_header *h, const mvnx_frame *f,
                 bf_err *e)
{
    if (h->n_segments < SK_NXSENS)
        return bf_fail(e, BF_EX_DATAERR,
                       "%s: %d segments, expected the 23 of an MVN body "
                       "model",
                       I->path, h->n_segments);
    for (int s = 0; s < SK_NXSENS; s++)
        if (strcmp(h->segment_labels[s], sk_xsens_label(s)) != 0)
            return bf_fail(e, BF_EX_DATAERR,
                           "%s: segment %d is '%s', expected '%s' (the MVN "
                           "segment order)",
                           I->path, s + 1, h->segment_labels[s],
                           sk_xsens_label(s));
    I->rate = h->frame_rate;
    if (!I->csv && I->want_rate > 0 && I->want_rate != I->rate)
        return bf_fail(e, BF_EX_USAGE,
                       "%s: xsens2h5.frame_rate = %g but the file says "
                       "frameRate = %g; leave frame_rate at 0 for MVNX input",
                       I->path, I->want_rate, I->rate);
    ss_file *s = I->st->session;
    int rc = 0, most = 1;
    for (int k = 0; k < MVNX_NFIELD && !rc; k++) {
        const mvnx_values *v = &f->field[k];
        if (!v->n)
            continue;
        const mvnx_field_desc *d = mvnx_field_info(k);
        int ent = field_entities(h, k);
        col *c = &I->c[k];
        c->ent = ent;
        c->comp = d->components;
        c->nval = ent * d->components;
        size_t dims[2] = {(size_t)ent, (size_t)d->components};
        int rank = d->entity == MVNX_BODY ? 1 : d->components == 1 ? 1 : 2;
        if (d->entity == MVNX_BODY)
            dims[0] = (size_t)d->components;
        rc = begin_col(I, k, d->name, rank, dims,
                       v->packed ? v->decimals : 99, d->units, e);
        if (c->nval > most)
            most = c->nval;
    }
    I->has_time = f->has_time;
    I->has_epoch = f->has_epoch;
    if (!rc && f->has_time) {
        I->c[TIME_MS].nval = I->c[TIME_MS].ent = I->c[TIME_MS].comp = 1;
        rc = begin_col(I, TIME_MS, "time_ms", 0, NULL,
                       f->time_packable ? f->time_decimals : 99, "ms", e);
    }
    if (!rc)
        rc = ss_stream_begin(s, "/xsens/time", SS_F64, 0, NULL, -1, "s",
                             &I->time, e);
    if (!rc)
        rc = ss_stream_begin(s, "/xsens/frame_index", SS_I64, 0, NULL, -1,
                             "1", &I->index, e);
    if (!rc && f->has_epoch)
        rc = ss_stream_begin(s, "/xsens/epoch_ms", SS_I64, 0, NULL, -1, "ms",
                             &I->epoch, e);
    I->row32 = bf_malloc((size_t)most * sizeof *I->row32);
    I->index0 = f->index;
    I->started = 1;
    return rc;
}

static int keep_marker(imp *I, const char *text, bf_err *e)
{
    size_t n = strlen(text);
    if (I->marker_bytes + n > MARKER_BYTES_MAX)
        return bf_fail(e, BF_EX_DATAERR,
                       "%s: more than %zu bytes of <marker> text: not an MVN "
                       "export",
                       I->path, MARKER_BYTES_MAX);
    if (I->n_markers == I->marker_cap) {
        I->marker_cap = I->marker_cap ? 2 * I->marker_cap : 16;
        I->marker_row = bf_realloc(I->marker_row,
                                   I->marker_cap * sizeof *I->marker_row);
        I->marker_text = bf_realloc(I->marker_text,
                                    I->marker_cap * sizeof *I->marker_text);
    }
    I->marker_row[I->n_markers] = (long long)I->n;
    I->marker_text[I->n_markers++] = bf_strdup(text);
    I->marker_bytes += n;
    return 0;
}

/* mvnx_frame_cb: one motion frame into the streams. */
static int on_frame(void *ctx, const mvnx_header *h, const mvnx_frame *f,
                    bf_err *e)
{
    imp *I = ctx;
    int rc = 0;
    if (!I->started && (rc = start(I, h, f, e)))
        return rc;
    for (int k = 0; k < MVNX_NFIELD && !rc; k++)
        if (I->c[k].s)
            rc = put_row(I, k, &f->field[k], e);
    if (!rc && I->has_time) {
        mvnx_values t = {1, &f->time_ms,
                         f->time_packable ? &f->time_packed : NULL,
                         f->time_decimals};
        rc = put_row(I, TIME_MS, &t, e);
    }
    double tm = (double)(f->index - I->index0) / I->rate;
    long long ix = f->index, ep = f->epoch_ms;
    if (!rc)
        rc = ss_stream_append(I->time, &tm, 1, e);
    if (!rc)
        rc = ss_stream_append(I->index, &ix, 1, e);
    if (!rc && I->epoch)
        rc = ss_stream_append(I->epoch, &ep, 1, e);
    if (!rc && f->marker)
        rc = keep_marker(I, f->marker, e);
    I->last_index = f->index;
    I->n++;
    return rc;
}

static void imp_clear(imp *I)
{
    free(I->row32);
    for (size_t i = 0; i < I->n_markers; i++)
        free(I->marker_text[i]);
    free(I->marker_text);
    free(I->marker_row);
    cli_stage *st = I->st;
    const char *path = I->path;
    int csv = I->csv;
    double want = I->want_rate;
    plan *pl = I->pl;
    memset(I, 0, sizeof *I);
    I->st = st;
    I->path = path;
    I->csv = csv;
    I->want_rate = want;
    I->pl = pl;
}

/* Optional string attribute (absent in the file: not written). */
static int put_str(ss_file *s, const char *name, const char *v, bf_err *e)
{
    return v ? ss_write_attr_string(s, "/xsens", name, v, e) : 0;
}

/* A label list as a names dataset (only when the file names them all). */
static int put_names(ss_file *s, const char *dset, int n, char *const *l,
                     bf_err *e)
{
    for (int i = 0; i < n; i++)
        if (!l[i])
            return 0;
    return n > 0 ? ss_write_strings(s, dset, (size_t)n,
                                    (const char *const *)l, e)
                 : 0;
}

/* The names dataset of an entity list and its scale label (NULL if the
 * file does not name the entities). */
static const char *names_of(const mvnx_header *h, int ent, const char **label)
{
    char *const *l = NULL;
    int n = 0;
    const char *d = NULL;
    switch (ent) {
    case MVNX_SEGMENTS:
        *label = "segment";
        return "/xsens/segment_names";
    case MVNX_SENSORS:
        l = h->sensor_labels, n = h->n_sensors, d = "/xsens/sensor_names";
        *label = "sensor";
        break;
    case MVNX_JOINTS:
        l = h->joint_labels, n = h->n_joints, d = "/xsens/joint_names";
        *label = "joint";
        break;
    case MVNX_ERGO_JOINTS:
        l = h->ergo_labels, n = h->n_ergo, d = "/xsens/ergo_joint_names";
        *label = "ergonomic joint";
        break;
    case MVNX_FOOT_CONTACTS:
        l = h->contact_labels, n = h->n_contacts,
        d = "/xsens/foot_contact_names";
        *label = "foot contact";
        break;
    default:
        return NULL;
    }
    if (n <= 0 || n > MVNX_MAX_LIST)
        return NULL;
    for (int i = 0; i < n; i++)
        if (!l[i])
            return NULL;
    return d;
}

/* After the last frame: end the streams, write the header's datasets,
 * attach the scales, write the attributes. */
static int finish_import(imp *I, const mvnx_header *h, long version,
                         bf_err *e)
{
    ss_file *s = I->st->session;
    int rc = 0;
    for (int k = 0; k <= MVNX_NFIELD && !rc; k++)
        if (I->c[k].s) {
            rc = ss_stream_end(I->c[k].s, e);
            I->c[k].s = NULL;
        }
    if (!rc)
        rc = ss_stream_end(I->time, e);
    if (!rc)
        rc = ss_stream_end(I->index, e);
    if (!rc && I->epoch)
        rc = ss_stream_end(I->epoch, e);
    I->time = I->index = I->epoch = NULL;
    const char *seg[SK_NXSENS];
    for (int k = 0; k < SK_NXSENS; k++)
        seg[k] = h->segment_labels[k];
    if (!rc)
        rc = ss_write_strings(s, "/xsens/segment_names", SK_NXSENS, seg, e);
    if (!rc)
        rc = put_names(s, "/xsens/joint_names", h->n_joints, h->joint_labels,
                       e);
    if (!rc && h->n_sensors > 0)
        rc = put_names(s, "/xsens/sensor_names", h->n_sensors,
                       h->sensor_labels, e);
    if (!rc && h->n_ergo > 0)
        rc = put_names(s, "/xsens/ergo_joint_names", h->n_ergo,
                       h->ergo_labels, e);
    if (!rc && h->n_contacts > 0)
        rc = put_names(s, "/xsens/foot_contact_names", h->n_contacts,
                       h->contact_labels, e);
    for (int k = 0; k < MVNX_NFIELD && !rc; k++) {
        if (!I->c[k].nval)
            continue;
        const mvnx_field_desc *d = mvnx_field_info(k);
        char path[96];
        snprintf(path, sizeof path, "/xsens/%s", d->name);
        rc = ss_attach_scale(s, path, 0, "/xsens/time", "time", e);
        const char *label = NULL, *names = names_of(h, d->entity, &label);
        if (!rc && names)
            rc = ss_attach_scale(s, path, 1, names, label, e);
        if (!rc)
            rc = ss_write_attr_string(s, path, "description", d->meaning, e);
    }
    if (!rc && I->has_time)
        rc = ss_attach_scale(s, "/xsens/time_ms", 0, "/xsens/time", "time",
                             e);
    for (int c = 0; c < h->n_calib && !rc; c++) {
        char qn[96], pn[96];
        snprintf(qn, sizeof qn, "/xsens/calibration/%s/orientation",
                 h->calib[c].type);
        snprintf(pn, sizeof pn, "/xsens/calibration/%s/position",
                 h->calib[c].type);
        if ((rc = ss_write_matrix(s, qn, SK_NXSENS, 4,
                                  h->calib[c].orientation, "1", e)) == 0)
            rc = ss_write_matrix(s, pn, SK_NXSENS, 3, h->calib[c].position,
                                 "m", e);
    }
    /* segment points of the 23 segments: "Segment/point" names */
    size_t np = 0;
    for (int i = 0; i < h->n_points; i++)
        np += h->point_segment[i] < SK_NXSENS;
    if (!rc && np) {
        char **pn = bf_calloc(np, sizeof *pn);
        double *pp = bf_malloc(np * 3 * sizeof *pp);
        long long *ps = bf_malloc(np * sizeof *ps);
        size_t j = 0;
        for (int i = 0; i < h->n_points; i++) {
            int sg = h->point_segment[i];
            if (sg >= SK_NXSENS)
                continue;
            size_t len = strlen(h->segment_labels[sg]) +
                         strlen(h->point_labels[i]) + 2;
            pn[j] = bf_malloc(len);
            snprintf(pn[j], len, "%s/%s", h->segment_labels[sg],
                     h->point_labels[i]);
            memcpy(pp + 3 * j, h->point_pos + 3 * i, 3 * sizeof *pp);
            ps[j++] = sg;
        }
        rc = ss_write_strings(s, "/xsens/point_names", np,
                              (const char *const *)pn, e);
        if (!rc)
            rc = ss_write_matrix(s, "/xsens/point_position", np, 3, pp, "m",
                                 e);
        if (!rc)
            rc = ss_write_ints(s, "/xsens/point_segment", np, ps, e);
        if (!rc)
            rc = ss_attach_scale(s, "/xsens/point_position", 0,
                                 "/xsens/point_names", "point", e);
        for (size_t i = 0; i < np; i++)
            free(pn[i]);
        free(pn);
        free(pp);
        free(ps);
    }
    if (!rc && I->n_markers) {
        rc = ss_write_ints(s, "/xsens/marker_frame", I->n_markers,
                           I->marker_row, e);
        if (!rc)
            rc = ss_write_strings(s, "/xsens/marker_text", I->n_markers,
                                  (const char *const *)I->marker_text, e);
    }
    long long stride = h->index_stride > 0 ? h->index_stride : 1;
    if (!rc &&
        ((rc = ss_write_attr_double(s, "/xsens", "mvnx_version",
                                    (double)version, e)) ||
         (rc = ss_write_attr_double(s, "/xsens", "frame_rate", I->rate, e)) ||
         (rc = ss_write_attr_double(s, "/xsens", "index_stride",
                                    (double)stride, e)) ||
         (rc = ss_write_attr_double(s, "/xsens", "sample_rate",
                                    I->rate / (double)stride, e)) ||
         (rc = ss_write_attr_string(s, "/xsens", "source_format", h->format,
                                    e)) ||
         (rc = put_str(s, "configuration", h->configuration, e)) ||
         (rc = put_str(s, "mvn_version", h->mvn_version, e)) ||
         (rc = put_str(s, "mvn_build", h->mvn_build, e)) ||
         (rc = put_str(s, "subject_label", h->subject_label, e)) ||
         (rc = put_str(s, "rec_date", h->rec_date, e)) ||
         (rc = put_str(s, "comment", h->comment, e)) ||
         (rc = put_str(s, "subject_comment", h->subject_comment, e)) ||
         (rc = put_str(s, "elements_not_imported", h->ignored_elements, e))))
        return rc;
    if (!rc && h->time_rate > 0)
        rc = ss_write_attr_double(s, "/xsens", "time_rate", h->time_rate, e);
    if (!rc && h->n_gaps)
        rc = ss_write_attr_double(s, "/xsens", "n_missing_frames",
                                  (double)h->n_missing, e);
    return rc;
}

/* Read the recording into /xsens, starting over with a wider plan when a
 * value does not fit its dataset. */
static int import(imp *I, int fmt, const settings *set, mvnx_header *h,
                  bf_err *e)
{
    mvnx_opts o;
    mvnx_opts_default(&o);
    o.max_norm_error = set->max_norm_error;
    o.allow_gaps = set->allow_gaps;
    o.csv_decimal_comma = set->csv_decimal_comma;
    for (int pass = 0;; pass++) {
        int rc = fmt == FMT_CSV
                     ? mvnx_read_csv(I->path, set->frame_rate, &o, h,
                                     on_frame, I, e)
                 : fmt == FMT_BIDS
                     ? bids_read_motion(I->path, &o, h, on_frame, I, e)
                     : mvnx_read(I->path, &o, h, on_frame, I, e);
        if (!rc || !I->restart)
            return rc;
        if (pass >= MAX_RESTARTS)
            return bf_fail(e, BF_EX_SOFTWARE, "%s: the import did not settle "
                           "on a storage plan", I->path);
        bf_err_clear(e);
        mvnx_header_free(h);
        imp_clear(I);
        if ((rc = ss_reset_group(I->st->session, e)))
            return rc;
    }
}

int main(int argc, char **argv)
{
    cli_stage st;
    settings set;
    mvnx_header h;
    imp I;
    plan pl;
    memset(&h, 0, sizeof h);
    memset(&I, 0, sizeof I);
    memset(&pl, 0, sizeof pl);
    char *input = NULL;
    if (cli_start(&st, argc, argv, &spec) || st.done)
        goto done;
    if (read_settings(&st, &set) || cli_settings_done(&st) || st.done)
        goto done;
    const char *rec = st.positional[0];
    bf_err *e = &st.err;
    int fmt = set.format;
    if (fmt == FMT_AUTO && detect_format(rec, e, &fmt))
        goto done;
    if (fmt == FMT_CSV && set.frame_rate <= 0) {
        bf_fail(e, BF_EX_USAGE,
                "%s: a CSV export has no frame rate: give it with "
                "xsens2h5.frame_rate (e.g. --set xsens2h5.frame_rate=240)",
                rec);
        goto done;
    }
    size_t len = strlen(rec) + 16;
    input = bf_malloc(3 * len);
    snprintf(input, len, "file:%s", rec);
    const char *inputs[3] = {input};
    if (fmt == FMT_BIDS) { /* its sidecars are part of the recording */
        int k = (int)(strlen(rec) - strlen("_motion.tsv"));
        snprintf(input + len, len, "file:%.*s_channels.tsv", k, rec);
        snprintf(input + 2 * len, len, "file:%.*s_motion.json", k, rec);
        inputs[1] = input + len;
        inputs[2] = input + 2 * len;
    }
    if (cli_open(&st, inputs, fmt == FMT_BIDS ? 3 : 1) || st.up_to_date)
        goto done;
    I.st = &st;
    I.path = rec;
    I.csv = fmt == FMT_CSV;
    I.want_rate = set.frame_rate;
    I.pl = &pl;
    if (import(&I, fmt, &set, &h, e))
        goto done;
    long version = fmt == FMT_CSV ? set.csv_version : h.version;
    if (finish_import(&I, &h, version, e))
        goto done;
    double span = (double)(I.last_index - I.index0) / I.rate;
    if (fmt == FMT_BIDS) {
        cli_info(&st, "%s: Motion-BIDS, %zu frames at %g Hz (%.2f s), "
                      "segment quaternions%s",
                 rec, I.n, I.rate, span,
                 I.c[MVNX_POSITION].nval ? " and positions" : " only");
    } else if (fmt == FMT_CSV) {
        cli_info(&st, "%s: CSV, %zu frames at %g Hz (%.2f s), quaternions "
                      "only",
                 rec, I.n, I.rate, span);
    } else {
        char cal[256] = "", el[1024] = "";
        for (int c = 0; c < h.n_calib; c++)
            snprintf(cal + strlen(cal), sizeof cal - strlen(cal), "%s%s",
                     c ? ", " : "", h.calib[c].type);
        for (int k = 0; k < MVNX_NFIELD; k++)
            if (I.c[k].nval)
                snprintf(el + strlen(el), sizeof el - strlen(el), "%s%s",
                         el[0] ? " " : "", mvnx_field_info(k)->element);
        cli_info(&st, "%s: MVNX %d, %s, %zu frames at %g Hz (%.2f s), "
                      "calibration frames: %s; elements: %s%s",
                 rec, h.version,
                 h.configuration ? h.configuration
                                 : "configuration not given",
                 I.n, I.rate, span, h.n_calib ? cal : "none", el,
                 I.n_markers ? ", marker" : "");
    }
    if (h.index_stride > 1)
        cli_info(&st, "every %lld-th frame was exported: %g Hz of the %g Hz "
                      "recording (/xsens sample_rate)",
                 h.index_stride, I.rate / (double)h.index_stride, I.rate);
    /* the time attribute is whole ms, up to 1.5 ms off the grid (xsens.md
     * 1.4): compare the spans, not the rates of a short recording */
    double span_ms = span * 1000,
           time_span_ms = h.time_rate > 0 ? (double)(I.last_index - I.index0) *
                                                1000 / h.time_rate
                                          : span_ms;
    if (fabs(time_span_ms - span_ms) > fmax(2.0, 0.02 * span_ms))
        cli_info(&st, "warning: the frames' time attribute advances %.4g "
                      "index steps per second, not the frameRate %g: "
                      "/xsens/time follows frameRate, /xsens/time_ms keeps "
                      "the recorded times",
                 h.time_rate, I.rate);
    if (h.ignored_elements)
        cli_info(&st, "not imported (unknown per-frame elements): %s",
                 h.ignored_elements);
    if (h.n_gaps)
        cli_info(&st, "warning: %zu gaps in the frame index, %lld frames "
                      "missing (accepted: allow_gaps)",
                 h.n_gaps, h.n_missing);
    cli_commit(&st);
done:
    free(input);
    imp_clear(&I);
    mvnx_header_free(&h);
    return cli_end(&st);
}
