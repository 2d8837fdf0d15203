/*
 * xsens2h5 - import an Xsens MVN recording into the /xsens group of a
 * session file (created if missing).
 *
 *   xsens2h5 [options] RECORDING SESSION.h5
 *
 * RECORDING is an MVNX file (versions 3 and 4; xsens.md 1), the
 * "Segment Orientation - Quat" sheet of the MVN spreadsheet export saved as
 * CSV (xsens.md 2.1; its frame rate must be given as xsens2h5.frame_rate),
 * or a Motion-BIDS _motion.tsv with its _channels.tsv and _motion.json
 * (lib/bids.h: quaternion channels of the MVN segments, native axes).
 * The file is streamed (lib/mvnx.h); the frames are gathered in memory and
 * written at the end (about 1.9 KB per frame).  Quaternions are stored raw,
 * as in the file (sign continuity is the euler stage's business).
 *
 * Writes (schema/xsens2h5.yaml):
 *   /xsens/orientation         N x S x 4  segment -> global, scalar first
 *   /xsens/position            N x S x 3  m (MVNX only: a CSV has none, so
 *                                         the dataset is absent, not NaN)
 *   /xsens/time                N          s, (index - index0) / frame_rate
 *   /xsens/time_ms             N          ms, the `time` attribute (MVNX)
 *   /xsens/epoch_ms            N          ms, UTC epoch `ms` (when present)
 *   /xsens/frame_index         N          int64, `index` / CSV Frame
 *   /xsens/segment_names       S          (S = 23)
 *   /xsens/calibration/<type>/orientation  S x 4, /position S x 3 (m)
 *   /xsens/joint_angle         N x J x 3  deg, MVN jointAngle (when present)
 *   /xsens/joint_names         J          from <joints>
 * and attributes of /xsens: mvnx_version (a number: 3 or 4; for CSV
 * xsens2h5.csv_version), frame_rate, configuration,
 * mvn_version, mvn_build, subject_label, rec_date, comment,
 * subject_comment, source_format ("mvnx" / "csv"), n_missing_frames (with
 * allow_gaps).  The recording's originalFilename is never copied.
 *
 * On any error nothing is written: the session stays as it was.
 */
#include <math.h>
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

/* The motion frames gathered while the file streams. */
typedef struct frames {
    const char *path;
    size_t n, cap;
    int nj;                      /* joints per frame (0: no jointAngle) */
    int has_time, has_epoch, has_pos;
    double *q, *p, *ja, *time_ms; /* n x 23 x 4, n x 23 x 3, n x nj x 3 */
    long long *index, *epoch;
} frames;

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

/* mvnx_frame_cb: check the segment list once, then copy the frame. */
static int gather(void *ctx, const mvnx_header *h, const mvnx_frame *f,
                  bf_err *e)
{
    frames *F = ctx;
    if (F->n == 0) {
        if (h->n_segments < SK_NXSENS)
            return bf_fail(e, BF_EX_DATAERR,
                           "%s: %d segments, expected the 23 of an MVN "
                           "body model",
                           F->path, h->n_segments);
        for (int s = 0; s < SK_NXSENS; s++)
            if (strcmp(h->segment_labels[s], sk_xsens_label(s)) != 0)
                return bf_fail(e, BF_EX_DATAERR,
                               "%s: segment %d is '%s', expected '%s' (the "
                               "MVN segment order)",
                               F->path, s + 1, h->segment_labels[s],
                               sk_xsens_label(s));
        F->nj = f->joint_angle ? h->n_joints : 0;
        F->has_time = f->has_time;
        F->has_epoch = f->has_epoch;
        F->has_pos = f->position != NULL;
    }
    if (F->n == F->cap) {
        size_t cap = F->cap ? 2 * F->cap : 1024, nj = (size_t)F->nj;
        F->q = bf_realloc(F->q, cap * SK_NXSENS * 4 * sizeof(double));
        F->p = bf_realloc(F->p, F->has_pos ? cap * SK_NXSENS * 3 * sizeof(double) : 1);
        F->ja = bf_realloc(F->ja, nj ? cap * nj * 3 * sizeof(double) : 1);
        F->time_ms = bf_realloc(F->time_ms, cap * sizeof(double));
        F->index = bf_realloc(F->index, cap * sizeof(long long));
        F->epoch = bf_realloc(F->epoch, cap * sizeof(long long));
        F->cap = cap;
    }
    size_t i = F->n++;
    /* segments past the 23 (props) are not imported */
    memcpy(F->q + i * SK_NXSENS * 4, f->orientation,
           SK_NXSENS * 4 * sizeof(double));
    if (F->has_pos)
        memcpy(F->p + i * SK_NXSENS * 3, f->position,
               SK_NXSENS * 3 * sizeof(double));
    if (F->nj)
        memcpy(F->ja + i * (size_t)F->nj * 3, f->joint_angle,
               (size_t)F->nj * 3 * sizeof(double));
    F->time_ms[i] = f->time_ms;
    F->index[i] = f->index;
    F->epoch[i] = f->epoch_ms;
    return 0;
}

static void frames_free(frames *F)
{
    free(F->q);
    free(F->p);
    free(F->ja);
    free(F->time_ms);
    free(F->index);
    free(F->epoch);
}

/* Optional string attribute (absent in the file: not written). */
static int put_str(ss_file *s, const char *name, const char *v, bf_err *e)
{
    return v ? ss_write_attr_string(s, "/xsens", name, v, e) : 0;
}

static int write_xsens(cli_stage *st, const mvnx_header *h, const frames *F,
                       double rate, long version)
{
    ss_file *s = st->session;
    bf_err *e = &st->err;
    const size_t n = F->n, S = SK_NXSENS, J = (size_t)F->nj;
    int rc = 0;
    double *t = bf_malloc(n * sizeof *t), *ep = NULL;
    for (size_t i = 0; i < n; i++)
        t[i] = (double)(F->index[i] - F->index[0]) / rate;
    const char *seg[SK_NXSENS];
    for (size_t k = 0; k < S; k++)
        seg[k] = h->segment_labels[k];
    size_t dq[3] = {n, S, 4}, dp[3] = {n, S, 3}, dj[3] = {n, J, 3};
    if ((rc = ss_write(s, "/xsens/orientation", 3, dq, F->q, "1", e)) ||
        (rc = ss_write_vector(s, "/xsens/time", n, t, "s", e)) ||
        (rc = ss_write_ints(s, "/xsens/frame_index", n, F->index, e)) ||
        (rc = ss_write_strings(s, "/xsens/segment_names", S, seg, e)) ||
        (rc = ss_attach_scale(s, "/xsens/orientation", 0, "/xsens/time",
                              "time", e)) ||
        (rc = ss_attach_scale(s, "/xsens/orientation", 1,
                              "/xsens/segment_names", "segment", e)))
        goto done;
    if (F->has_pos &&
        ((rc = ss_write(s, "/xsens/position", 3, dp, F->p, "m", e)) ||
         (rc = ss_attach_scale(s, "/xsens/position", 0, "/xsens/time",
                               "time", e)) ||
         (rc = ss_attach_scale(s, "/xsens/position", 1,
                               "/xsens/segment_names", "segment", e))))
        goto done;
    if (F->has_time &&
        (rc = ss_write_vector(s, "/xsens/time_ms", n, F->time_ms, "ms", e)))
        goto done;
    if (F->has_epoch) { /* float64 like the schema: exact below 2^53 ms */
        ep = bf_malloc(n * sizeof *ep);
        for (size_t i = 0; i < n; i++)
            ep[i] = (double)F->epoch[i];
        if ((rc = ss_write_vector(s, "/xsens/epoch_ms", n, ep, "ms", e)))
            goto done;
    }
    if (J) {
        const char *const *jn = (const char *const *)h->joint_labels;
        if ((rc = ss_write(s, "/xsens/joint_angle", 3, dj, F->ja, "deg", e)) ||
            (rc = ss_write_strings(s, "/xsens/joint_names", J, jn, e)) ||
            (rc = ss_attach_scale(s, "/xsens/joint_angle", 0, "/xsens/time",
                                  "time", e)) ||
            (rc = ss_attach_scale(s, "/xsens/joint_angle", 1,
                                  "/xsens/joint_names", "joint", e)))
            goto done;
    }
    for (int c = 0; c < h->n_calib; c++) {
        char qn[96], pn[96];
        snprintf(qn, sizeof qn, "/xsens/calibration/%s/orientation",
                 h->calib[c].type);
        snprintf(pn, sizeof pn, "/xsens/calibration/%s/position",
                 h->calib[c].type);
        if ((rc = ss_write_matrix(s, qn, S, 4, h->calib[c].orientation, "1",
                                  e)) ||
            (rc = ss_write_matrix(s, pn, S, 3, h->calib[c].position, "m", e)))
            goto done;
    }
    if ((rc = ss_write_attr_double(s, "/xsens", "mvnx_version",
                                   (double)version, e)) ||
        (rc = ss_write_attr_double(s, "/xsens", "frame_rate", rate, e)) ||
        (rc = ss_write_attr_string(s, "/xsens", "source_format", h->format,
                                   e)) ||
        (rc = put_str(s, "configuration", h->configuration, e)) ||
        (rc = put_str(s, "mvn_version", h->mvn_version, e)) ||
        (rc = put_str(s, "mvn_build", h->mvn_build, e)) ||
        (rc = put_str(s, "subject_label", h->subject_label, e)) ||
        (rc = put_str(s, "rec_date", h->rec_date, e)) ||
        (rc = put_str(s, "comment", h->comment, e)) ||
        (rc = put_str(s, "subject_comment", h->subject_comment, e)))
        goto done;
    if (h->n_gaps)
        rc = ss_write_attr_double(s, "/xsens", "n_missing_frames",
                                  (double)h->n_missing, e);
done:
    free(t);
    free(ep);
    return rc;
}

int main(int argc, char **argv)
{
    cli_stage st;
    settings set;
    mvnx_header h;
    frames F;
    memset(&h, 0, sizeof h);
    memset(&F, 0, sizeof F);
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

    mvnx_opts o;
    mvnx_opts_default(&o);
    o.max_norm_error = set.max_norm_error;
    o.allow_gaps = set.allow_gaps;
    o.csv_decimal_comma = set.csv_decimal_comma;
    F.path = rec;
    int rc = fmt == FMT_CSV    ? mvnx_read_csv(rec, set.frame_rate, &o, &h,
                                               gather, &F, e)
             : fmt == FMT_BIDS ? bids_read_motion(rec, &o, &h, gather, &F, e)
                               : mvnx_read(rec, &o, &h, gather, &F, e);
    if (rc)
        goto done;
    double rate = h.frame_rate;
    if (fmt != FMT_CSV && set.frame_rate > 0 && set.frame_rate != rate) {
        bf_fail(e, BF_EX_USAGE,
                "%s: xsens2h5.frame_rate = %g but the file says frameRate = "
                "%g; leave frame_rate at 0 for MVNX input",
                rec, set.frame_rate, rate);
        goto done;
    }
    long version = fmt == FMT_CSV ? set.csv_version : h.version;
    if (write_xsens(&st, &h, &F, rate, version))
        goto done;
    char cal[256] = "";
    for (int c = 0; c < h.n_calib; c++)
        snprintf(cal + strlen(cal), sizeof cal - strlen(cal), "%s%s",
                 c ? ", " : "", h.calib[c].type);
    if (fmt == FMT_BIDS)
        cli_info(&st, "%s: Motion-BIDS, %zu frames at %g Hz (%.2f s), "
                      "segment quaternions%s",
                 rec, F.n, rate,
                 (double)(F.index[F.n - 1] - F.index[0]) / rate,
                 F.has_pos ? " and positions" : " only");
    else if (fmt == FMT_CSV)
        cli_info(&st, "%s: CSV, %zu frames at %g Hz (%.2f s), quaternions "
                      "only",
                 rec, F.n, rate,
                 (double)(F.index[F.n - 1] - F.index[0]) / rate);
    else
        cli_info(&st, "%s: MVNX %d, %s, %zu frames at %g Hz (%.2f s), "
                      "calibration frames: %s%s",
                 rec, h.version, h.configuration ? h.configuration
                                                 : "configuration not given",
                 F.n, rate, (double)(F.index[F.n - 1] - F.index[0]) / rate,
                 h.n_calib ? cal : "none",
                 F.nj ? ", MVN jointAngle" : "");
    if (h.n_gaps)
        cli_info(&st, "warning: %zu gaps in the frame index, %lld frames "
                      "missing (accepted: allow_gaps)",
                 h.n_gaps, h.n_missing);
    cli_commit(&st);
done:
    free(input);
    frames_free(&F);
    mvnx_header_free(&h);
    return cli_end(&st);
}
