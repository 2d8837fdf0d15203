/* bids.c - Motion-BIDS writer and reader (see bids.h). */
#include "bids.h"

#include <ctype.h>
#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>

#include <jansson.h>

#include "skel.h"
#include "table.h"
#include "txt.h"

#define BIDS_VERSION "1.10.0"  /* headerless _motion.tsv is 1.10's wording */
#define JSON_FLAGS (JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17))

static const char *const axis_name[3] = {"phi", "theta", "psi"};
static const char *const xyz[3] = {"x", "y", "z"};
static const char *const quat_comp[4] = {"quat_w", "quat_x", "quat_y",
                                          "quat_z"};

size_t bids_label(const char *in, char out[BIDS_LABEL_MAX])
{
    size_t n = 0;
    for (const unsigned char *p = (const unsigned char *)(in ? in : "");
         *p && n < BIDS_LABEL_MAX - 1; p++)
        if (isascii(*p) && isalnum(*p))
            out[n++] = (char)*p;
    out[n] = '\0';
    return n;
}

int bids_is_motion_file(const char *path)
{
    size_t n = strlen(path), m = strlen("_motion.tsv");
    return n > m && strcmp(path + n - m, "_motion.tsv") == 0;
}

/* ---------------------------------------------------------------------- */
/* writing                                                                  */

/* JSON string of s; bytes that are not UTF-8 become '?' (jansson refuses
 * invalid UTF-8, and free text from a recording is not guaranteed). */
static json_t *jstr(const char *s)
{
    json_t *j = json_string(s);
    if (j)
        return j;
    char *c = bf_strdup(s);
    for (unsigned char *p = (unsigned char *)c; *p; p++)
        if (*p >= 0x80)
            *p = '?';
    j = json_string(c);
    free(c);
    return j ? j : json_string("");
}

static int write_json(const txt_out *o, const char *rel, json_t *j,
                      bf_err *e)
{
    FILE *f = NULL;
    int rc = txt_fopen(o, rel, &f, e);
    if (!rc) {
        if (json_dumpf(j, f, JSON_FLAGS) != 0)
            rc = bf_fail(e, BF_EX_IOERR, "%s: cannot write '%s'", o->target,
                         rel);
        fputc('\n', f);
        int rc2 = txt_fclose(f, o->target, e);
        if (!rc)
            rc = rc2;
    }
    json_decref(j);
    return rc;
}

static int write_text(const txt_out *o, const char *rel, const char *text,
                      bf_err *e)
{
    FILE *f = NULL;
    if (txt_fopen(o, rel, &f, e))
        return e->code;
    fputs(text, f);
    return txt_fclose(f, o->target, e);
}

/* "sub-S[_ses-X]" and the motion file base name. */
static void names(const bids_labels *L, char *subses, size_t n1, char *base,
                  size_t n2)
{
    int ses = L->session && *L->session;
    snprintf(subses, n1, "sub-%s%s%s", L->subject, ses ? "_ses-" : "",
             ses ? L->session : "");
    char run[32] = "";
    if (L->run > 0)
        snprintf(run, sizeof run, "_run-%ld", L->run);
    snprintf(base, n2, "%s_task-%s_tracksys-%s%s", subses, L->task,
             L->tracksys, run);
}

/* status and status_description of a channel of segment x (-1: none) or
 * DOF k (-1: none), for a partial suit. */
static void put_status(FILE *f, const bids_recording *r, int x, int k)
{
    if (!r->measured)
        return;
    int bad = (x >= 0 && !r->measured[x]) ||
              (k >= 0 && r->dof_valid && !r->dof_valid[k]);
    if (bad)
        fprintf(f, "\tbad\tnot measured in the MVN %s configuration",
                r->configuration ? r->configuration : "partial");
    else
        fputs("\tn/a\tn/a", f);
}

static int write_channels(const txt_out *o, const char *rel,
                          const bids_recording *r, bf_err *e)
{
    FILE *f = NULL;
    if (txt_fopen(o, rel, &f, e))
        return e->code;
    fprintf(f, "name\tcomponent\ttype\ttracked_point\tunits\treference_frame\t"
               "description%s\n",
            r->measured ? "\tstatus\tstatus_description" : "");
    fputs("latency\tn/a\tLATENCY\tn/a\ts\tn/a\ttime from the first frame "
          "(frame index / SamplingFrequency)", f);
    put_status(f, r, -1, -1);
    fputc('\n', f);
    for (int s = 0; s < SK_NXSENS; s++)
        for (int c = 0; c < 4; c++) {
            fprintf(f, "%s_%s\t%s\tORNT\t%s\tn/a\tglobal\tsegment to global "
                       "rotation (unit quaternion), MVN native segment axes",
                    r->segment_labels[s], quat_comp[c], quat_comp[c],
                    r->segment_labels[s]);
            put_status(f, r, s, -1);
            fputc('\n', f);
        }
    if (r->pos)
        for (int s = 0; s < SK_NXSENS; s++)
            for (int c = 0; c < 3; c++) {
                fprintf(f, "%s_pos_%s\t%s\tPOS\t%s\tm\tglobal\tsegment "
                           "origin",
                        r->segment_labels[s], xyz[c], xyz[c],
                        r->segment_labels[s]);
                put_status(f, r, s, -1);
                fputc('\n', f);
            }
    if (r->angles)
        for (int k = 0; k < SK_NDOF; k++) {
            fprintf(f, "%s_%s\t%s\tJNTANG\t%s\tdeg\tjoint\tbodyflight joint "
                       "angle %s%s",
                    sk_joint_name(k / 3), axis_name[k % 3], xyz[k % 3],
                    sk_joint_name(k / 3), sk_dof_name(k),
                    !r->dof_valid || r->dof_valid[k]
                        ? ""
                        : " (not measured in this recording: n/a)");
            put_status(f, r, -1, k);
            fputc('\n', f);
        }
    return txt_fclose(f, o->target, e);
}

static json_t *channels_json(void)
{
    json_t *levels = json_object();
    json_object_set_new(
        levels, "global",
        json_pack("{s:s, s:s, s:s}", "SpatialAxes", "__S", "RotationRule",
                  "right-hand", "Description",
                  "Xsens MVN global frame: right-handed, z up (superior), "
                  "x and y horizontal with an arbitrary heading (x to "
                  "magnetic north by default). Quaternions are scalar first "
                  "in the files' column order w, x, y, z and rotate segment "
                  "axes into the global frame."));
    json_object_set_new(
        levels, "joint",
        json_pack("{s:s, s:s, s:s}", "RotationOrder", "XYZ", "RotationRule",
                  "right-hand", "Description",
                  "bodyflight joint angles (model.md 2): the child "
                  "segment's frame relative to its parent's, measured from "
                  "the zero pose (the Xsens identity pose), R = Rz(psi) "
                  "Ry(theta) Rx(phi) (intrinsic Z, Y', X''; extrinsic X, "
                  "then Y, then Z). Segment frames: X lateral, Y anterior, "
                  "Z longitudinal (toward the head for trunk, head and "
                  "legs, toward the trunk for the arms). Components x, y, "
                  "z are phi, theta, psi. These are not ISB or OpenSim "
                  "joint coordinates."));
    json_t *rf = json_pack("{s:s, s:o}", "Description",
                           "frame in which a channel's values are expressed",
                           "Levels", levels);
    json_t *j = json_object();
    json_object_set_new(j, "reference_frame", rf);
    json_object_set_new(j, "description",
                        json_pack("{s:s}", "Description",
                                  "what the channel holds"));
    return j;
}

static json_t *motion_json(const bids_labels *L, const bids_recording *r)
{
    double t0 = r->time[0], t1 = r->time[r->n - 1];
    int nq = 4 * SK_NXSENS, np = r->pos ? 3 * SK_NXSENS : 0,
        na = r->angles ? SK_NDOF : 0;
    json_t *j = json_object();
    json_object_set_new(j, "TaskName", jstr(L->task));
    if (r->task_description)
        json_object_set_new(j, "TaskDescription", jstr(r->task_description));
    json_object_set_new(j, "SamplingFrequency", json_real(r->rate));
    json_object_set_new(j, "TrackingSystemName", jstr(L->tracksys));
    json_object_set_new(j, "Manufacturer", json_string("Xsens"));
    json_object_set_new(j, "ManufacturersModelName", json_string("MVN"));
    if (r->software_versions)
        json_object_set_new(j, "SoftwareVersions",
                            jstr(r->software_versions));
    json_object_set_new(j, "RecordingType", json_string("continuous"));
    /* duration covered by the samples: last - first + one period */
    json_object_set_new(j, "RecordingDuration",
                        json_real(t1 - t0 + 1.0 / r->rate));
    json_object_set_new(j, "MotionChannelCount",
                        json_integer(1 + nq + np + na));
    json_object_set_new(j, "ORNTChannelCount", json_integer(nq));
    json_object_set_new(j, "POSChannelCount", json_integer(np));
    json_object_set_new(j, "JNTANGChannelCount", json_integer(na));
    json_object_set_new(j, "LATENCYChannelCount", json_integer(1));
    json_object_set_new(j, "TrackedPointsCount",
                        json_integer(SK_NXSENS + (na ? SK_NJOINT : 0)));
    json_object_set_new(j, "MissingValues", json_string("n/a"));
    json_object_set_new(j, "SubjectArtefactDescription", json_string("n/a"));
    return j;
}

/* The _motion.tsv rows. */
static int write_motion(const txt_out *o, const char *rel,
                        const bids_recording *r, bf_err *e)
{
    FILE *f = NULL;
    char *buf = bf_malloc(1 << 20);
    if (txt_fopen(o, rel, &f, e)) {
        free(buf);
        return e->code;
    }
    setvbuf(f, buf, _IOFBF, 1 << 20);
    const double deg = 180.0 / BF_PI;
    for (size_t i = 0; i < r->n; i++) {
        txt_put_num(f, r->time[i] - r->time[0]);
        const double *q = r->quat + i * SK_NXSENS * 4;
        for (int k = 0; k < SK_NXSENS * 4; k++) {
            fputc('\t', f);
            txt_put_num(f, q[k]);
        }
        if (r->pos) {
            const double *p = r->pos + i * SK_NXSENS * 3;
            for (int k = 0; k < SK_NXSENS * 3; k++) {
                fputc('\t', f);
                txt_put_num(f, p[k]);
            }
        }
        if (r->angles)
            for (int k = 0; k < SK_NDOF; k++) {
                fputc('\t', f);
                if (r->dof_valid && !r->dof_valid[k])
                    fputs("n/a", f);
                else
                    txt_put_num(f, r->angles[(size_t)k * r->n + i] * deg);
            }
        fputc('\n', f);
    }
    int rc = txt_fclose(f, o->target, e);
    free(buf);
    return rc;
}

/* acq_time of the first frame: "YYYY-MM-DDThh:mm:ss.mmm" (UTC). */
static void acq_time(long long epoch_ms, char out[40])
{
    time_t t = (time_t)(epoch_ms / 1000);
    long ms = (long)(epoch_ms % 1000);
    if (ms < 0) {
        ms += 1000;
        t -= 1;
    }
    struct tm tm;
    gmtime_r(&t, &tm);
    size_t k = strftime(out, 40, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(out + k, 40 - k, ".%03ld", ms);
}

/* The files of one recording: `dir` is the subject (or session) folder
 * inside the output ("" = the output itself, "sub-01/" ...). */
static int write_recording(const txt_out *o, const char *dir,
                           const bids_labels *L, const bids_recording *r,
                           bf_err *e)
{
    char subses[160], base[256], rel[1024], mdir[512];
    names(L, subses, sizeof subses, base, sizeof base);
    snprintf(mdir, sizeof mdir, "%smotion", dir);
    if (txt_mkdirs(o, mdir, e))
        return e->code;
    snprintf(rel, sizeof rel, "%s/%s_channels.tsv", mdir, base);
    if (write_channels(o, rel, r, e))
        return e->code;
    snprintf(rel, sizeof rel, "%s/%s_channels.json", mdir, base);
    if (write_json(o, rel, channels_json(), e))
        return e->code;
    snprintf(rel, sizeof rel, "%s/%s_motion.json", mdir, base);
    if (write_json(o, rel, motion_json(L, r), e))
        return e->code;
    snprintf(rel, sizeof rel, "%s/%s_motion.tsv", mdir, base);
    if (write_motion(o, rel, r, e))
        return e->code;
    if (r->has_epoch) {
        char t[40], text[1400];
        acq_time(r->epoch_ms, t);
        snprintf(text, sizeof text, "filename\tacq_time\nmotion/%s_motion.tsv"
                 "\t%s\n", base, t);
        snprintf(rel, sizeof rel, "%s%s_scans.tsv", dir, subses);
        if (write_text(o, rel, text, e))
            return e->code;
    }
    return 0;
}

/* participants.tsv row of the subject: participant_id height mass. */
static void participant_row(const bids_labels *L, const bids_recording *r,
                            char *out, size_t n)
{
    char h[TXT_NUM_MAX] = "n/a", m[TXT_NUM_MAX] = "n/a";
    if (r->height > 0)
        txt_num(h, r->height);
    if (r->mass > 0)
        txt_num(m, r->mass);
    snprintf(out, n, "sub-%s\t%s\t%s\n", L->subject, h, m);
}

static json_t *participants_json(void)
{
    return json_pack(
        "{s:{s:s}, s:{s:s, s:s}, s:{s:s, s:s}}", "participant_id",
        "Description", "participant label", "height", "Description",
        "stature (subject file of the bodyflight session config; n/a when "
        "the config names none)", "Units", "m", "mass", "Description",
        "body mass without equipment (subject file; n/a when the config "
        "names none)", "Units", "kg");
}

static int write_dataset_files(const txt_out *o, const bids_labels *L,
                               const bids_recording *r, bf_err *e)
{
    json_t *authors = json_array();
    for (size_t i = 0; i < r->n_authors; i++)
        json_array_append_new(authors, jstr(r->authors[i]));
    json_t *dd = json_object();
    json_object_set_new(dd, "Name", jstr(r->dataset_name ? r->dataset_name
                                                         : "bodyflight export"));
    json_object_set_new(dd, "BIDSVersion", json_string(BIDS_VERSION));
    json_object_set_new(dd, "DatasetType", json_string("raw"));
    if (r->n_authors)
        json_object_set_new(dd, "Authors", authors);
    else
        json_decref(authors);
    json_object_set_new(dd, "GeneratedBy",
                        json_pack("[{s:s, s:s}]", "Name", BF_NAME, "Version",
                                  BF_VERSION));
    char row[256];
    participant_row(L, r, row, sizeof row);
    char *tsv = bf_malloc(strlen(row) + 64);
    sprintf(tsv, "participant_id\theight\tmass\n%s", row);
    int rc = write_json(o, "dataset_description.json", dd, e);
    if (!rc)
        rc = write_json(o, "participants.json", participants_json(), e);
    if (!rc)
        rc = write_text(o, "participants.tsv", tsv, e);
    if (!rc)
        rc = write_text(
            o, "README",
            "Motion-BIDS dataset exported by bodyflight (" BF_NAME " "
            BF_VERSION ") from session files.\n\n"
            "Each recording is an Xsens MVN inertial motion capture of a "
            "skydiver: the 23 MVN segments' orientations (unit quaternions, "
            "segment to global, MVN native segment axes) and positions, and "
            "the 45 joint angles of bodyflight's 16-segment skeleton "
            "(degrees; see the _channels.json reference frames).\n", e);
    free(tsv);
    return rc;
}

/* Read a whole small text file (participants.tsv); NULL if absent. */
static char *slurp(const char *path, int *missing)
{
    FILE *f = fopen(path, "rb");
    *missing = !f && errno == ENOENT;
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    char *b = bf_malloc(cap);
    size_t k;
    while ((k = fread(b + n, 1, cap - n - 1, f)) > 0) {
        n += k;
        if (n + 1 == cap)
            b = bf_realloc(b, cap *= 2);
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(b);
        return NULL;
    }
    b[n] = '\0';
    return b;
}

/* participants.tsv of an existing dataset with the subject's row added
 * (columns as the file has them; ours filled, others n/a).  *out NULL =
 * the subject is listed already. */
static int participants_add(const char *path, const bids_labels *L,
                            const bids_recording *r, char **out, bf_err *e)
{
    int missing;
    char *old = slurp(path, &missing);
    char id[96], h[TXT_NUM_MAX] = "n/a", m[TXT_NUM_MAX] = "n/a";
    *out = NULL;
    snprintf(id, sizeof id, "sub-%s", L->subject);
    if (r->height > 0)
        txt_num(h, r->height);
    if (r->mass > 0)
        txt_num(m, r->mass);
    if (!old) {
        if (!missing)
            return bf_fail(e, BF_EX_IOERR, "%s: cannot read it: %s", path,
                           strerror(errno));
        char row[256];
        participant_row(L, r, row, sizeof row);
        *out = bf_malloc(strlen(row) + 64);
        sprintf(*out, "participant_id\theight\tmass\n%s", row);
        return 0;
    }
    size_t hl = strcspn(old, "\n");
    if (strncmp(old, "participant_id", 14) != 0) {
        free(old);
        return bf_fail(e, BF_EX_DATAERR,
                       "%s: the first line must be the header, starting with "
                       "participant_id", path);
    }
    /* listed already? */
    for (char *p = old + hl + (old[hl] != '\0'); *p;
         p += strcspn(p, "\n") + (p[strcspn(p, "\n")] == '\n')) {
        size_t k = strcspn(p, "\t\n");
        if (k == strlen(id) && strncmp(p, id, k) == 0) {
            free(old);
            return 0;
        }
    }
    size_t n = strlen(old), cols = 1;
    for (const char *c = old; c < old + hl; c++)
        cols += *c == '\t';
    /* the old text, a line break, one value (<= 95 chars) per column */
    size_t cap = n + 4 + cols * (sizeof id + TXT_NUM_MAX + 2);
    char *res = bf_malloc(cap), *w = res;
    memcpy(w, old, n);
    w += n;
    if (n && w[-1] != '\n')
        *w++ = '\n';
    int col = 0;
    for (const char *c = old; c < old + hl; col++) {
        size_t k = strcspn(c, "\t\r\n");
        const char *v = "n/a";
        if (k == 14 && !strncmp(c, "participant_id", 14))
            v = id;
        else if (k == 6 && !strncmp(c, "height", 6))
            v = h;
        else if (k == 4 && !strncmp(c, "mass", 4))
            v = m;
        w += sprintf(w, "%s%s", col ? "\t" : "", v);
        c += k;
        if (*c == '\t')
            c++;
        else
            break;
    }
    *w = '\0';
    strcat(res, "\n");
    free(old);
    *out = res;
    return 0;
}

/* The derivative tables of one recording into `dir` ("" or "sub-01/..."
 * inside o): <base>_desc-<d>_<suffix>.tsv with a JSON sidecar describing
 * each column (Description, Units). */
static int write_derivatives(const txt_out *o, const char *dir,
                             const bids_labels *L, const bids_recording *r,
                             bf_err *e)
{
    char subses[160], base[256], rel[1024], mdir[512];
    names(L, subses, sizeof subses, base, sizeof base);
    snprintf(mdir, sizeof mdir, "%smotion", dir);
    if (txt_mkdirs(o, mdir, e))
        return e->code;
    for (size_t k = 0; k < r->n_deriv; k++) {
        const tbl *t = &r->deriv[k];
        FILE *f = NULL;
        snprintf(rel, sizeof rel, "%s/%s_desc-%s_%s.tsv", mdir, base,
                 r->deriv_desc[k], r->deriv_suffix[k]);
        if (txt_fopen(o, rel, &f, e))
            return e->code;
        int rc = tbl_write_tsv(f, t, o->target, e);
        int rc2 = txt_fclose(f, o->target, e);
        if (rc || rc2)
            return e->code;
        json_t *j = json_object();
        json_t *tc = json_object();
        json_object_set_new(tc, "Description",
                            jstr(t->row_labels ? "row label"
                                               : t->time.source
                                                     ? "time (s)"
                                                     : "row index"));
        if (*t->time.units && !t->row_labels)
            json_object_set_new(tc, "Units", jstr(t->time.units));
        json_object_set_new(j, t->time.label, tc);
        for (size_t c = 0; c < t->n_cols; c++) {
            const tbl_col *col = &t->cols[c];
            json_t *cj = json_object();
            char d[512];
            snprintf(d, sizeof d, "%s%s(session dataset %s)",
                     col->description ? col->description : "",
                     col->description ? " " : "", col->source);
            json_object_set_new(cj, "Description", jstr(d));
            if (*col->units)
                json_object_set_new(cj, "Units", jstr(col->units));
            json_object_set_new(j, col->label, cj);
        }
        snprintf(rel, sizeof rel, "%s/%s_desc-%s_%s.json", mdir, base,
                 r->deriv_desc[k], r->deriv_suffix[k]);
        if (write_json(o, rel, j, e))
            return e->code;
    }
    return 0;
}

static int write_deriv_description(const txt_out *o, const char *rel,
                                   bf_err *e)
{
    return write_json(
        o, rel,
        json_pack("{s:s, s:s, s:s, s:[{s:s, s:s, s:s}]}", "Name",
                  "bodyflight analysis", "BIDSVersion", BIDS_VERSION,
                  "DatasetType", "derivative", "GeneratedBy", "Name", BF_NAME,
                  "Version", BF_VERSION, "Description",
                  "joint angles, body attitude and yaw rate (euler), "
                  "movement components (pca) and similarity of a skydiver's "
                  "session, from the raw Motion-BIDS recording"),
        e);
}

/* Where one recording goes in an existing dataset folder `base` (the raw
 * dataset or derivatives/bodyflight): *unit is the folder to create
 * (sub-<s>, or sub-<s>/ses-<x> when the subject is there already) and
 * sdir the recording's folder inside it ("ses-<x>/" or "").  A unit that
 * exists is BF_EX_CANTCREAT. */
static int plan_unit(const char *base, const bids_labels *L, char **unit,
                     char sdir[128], bf_err *e)
{
    struct stat st;
    int ses = L->session && *L->session;
    size_t n = strlen(base) + 256;
    *unit = bf_malloc(n);
    snprintf(*unit, n, "%s/sub-%s", base, L->subject);
    sdir[0] = '\0';
    if (ses)
        snprintf(sdir, 128, "ses-%s/", L->session);
    if (stat(*unit, &st) != 0)
        return 0;
    if (!ses)
        return bf_fail(e, BF_EX_CANTCREAT,
                       "%s: sub-%s exists in the dataset; give another "
                       "export.subject, or an export.session for a new "
                       "session of this subject", base, L->subject);
    snprintf(*unit, n, "%s/sub-%s/ses-%s", base, L->subject, L->session);
    if (stat(*unit, &st) == 0)
        return bf_fail(e, BF_EX_CANTCREAT,
                       "%s: sub-%s/ses-%s exists in the dataset; give "
                       "another export.session", base, L->subject,
                       L->session);
    sdir[0] = '\0'; /* the unit is the session folder itself */
    return 0;
}

int bids_write(const char *root, const bids_labels *L,
               const bids_recording *r, int add, bf_err *e)
{
    txt_out o, po, dout;
    memset(&o, 0, sizeof o);
    memset(&po, 0, sizeof po);
    memset(&dout, 0, sizeof dout);
    char *ptsv = NULL, *unit = NULL, *dunit = NULL, *ppath = NULL,
         *droot = NULL;
    char sdir[128] = "", ddir[300] = "";
    int rc = 0, ses = L->session && *L->session, done_raw = 0, done_der = 0;
    if (!r->n || !(r->rate > 0))
        return bf_fail(e, BF_EX_SOFTWARE, "bids_write: no frames");
    if (!add) {
        char dir[256], deriv[300];
        snprintf(dir, sizeof dir, "sub-%s/%s%s%s", L->subject,
                 ses ? "ses-" : "", ses ? L->session : "", ses ? "/" : "");
        snprintf(deriv, sizeof deriv, "derivatives/bodyflight/%s", dir);
        if ((rc = txt_out_begin(&o, root, 1, 0, e)) ||
            (rc = write_dataset_files(&o, L, r, e)) ||
            (rc = write_recording(&o, dir, L, r, e)))
            goto done;
        if (r->n_deriv &&
            ((rc = txt_mkdirs(&o, "derivatives/bodyflight", e)) ||
             (rc = write_deriv_description(
                  &o, "derivatives/bodyflight/dataset_description.json", e)) ||
             (rc = write_derivatives(&o, deriv, L, r, e))))
            goto done;
        rc = txt_out_commit(&o, e);
        goto done;
    }
    /* add to an existing dataset: check everything, write everything
     * beside, then rename the new folders in (undone on a failure) */
    struct stat st;
    ppath = bf_malloc(strlen(root) + 64);
    sprintf(ppath, "%s/dataset_description.json", root);
    if (stat(ppath, &st) != 0 || !S_ISREG(st.st_mode)) {
        rc = bf_fail(e, BF_EX_CANTCREAT,
                     "%s: not a BIDS dataset (no dataset_description.json); "
                     "export.bids.add needs an existing dataset, or leave "
                     "it false to write a new one", root);
        goto done;
    }
    sprintf(ppath, "%s/participants.tsv", root);
    if ((rc = plan_unit(root, L, &unit, sdir, e)))
        goto done;
    if (r->n_deriv) {
        droot = bf_malloc(strlen(root) + 64);
        sprintf(droot, "%s/derivatives/bodyflight", root);
        if (stat(droot, &st) == 0) {
            if ((rc = plan_unit(droot, L, &dunit, ddir, e)))
                goto done;
        } else {
            /* a new derivatives dataset: the unit is bodyflight/ */
            char *parent = bf_malloc(strlen(root) + 32);
            sprintf(parent, "%s/derivatives", root);
            int bad = mkdir(parent, 0777) != 0 && errno != EEXIST;
            free(parent);
            if (bad) {
                rc = bf_fail(e, BF_EX_CANTCREAT,
                             "%s: cannot create derivatives/: %s", root,
                             strerror(errno));
                goto done;
            }
            dunit = bf_strdup(droot);
            snprintf(ddir, sizeof ddir, "sub-%s/%s%s%s", L->subject,
                     ses ? "ses-" : "", ses ? L->session : "",
                     ses ? "/" : "");
        }
    }
    if ((rc = participants_add(ppath, L, r, &ptsv, e)) ||
        (rc = txt_out_begin(&o, unit, 1, 0, e)) ||
        (rc = write_recording(&o, sdir, L, r, e)))
        goto done;
    if (dunit &&
        ((rc = txt_out_begin(&dout, dunit, 1, 0, e)) ||
         (!strcmp(dunit, droot) &&
          (rc = write_deriv_description(&dout, "dataset_description.json",
                                        e))) ||
         (rc = write_derivatives(&dout, ddir, L, r, e))))
        goto done;
    if (ptsv && ((rc = txt_out_begin(&po, ppath, 0, 1, e)) ||
                 (rc = write_text(&po, "", ptsv, e))))
        goto done;
    if ((rc = txt_out_commit(&o, e)))
        goto done;
    done_raw = 1;
    if (dunit && (rc = txt_out_commit(&dout, e)))
        goto done;
    done_der = dunit != NULL;
    if (ptsv && (rc = txt_out_commit(&po, e)))
        goto done;
    done_raw = done_der = 0; /* all in */
done:
    if (rc && done_raw)
        txt_remove_tree(unit); /* undo: the dataset stays as it was */
    if (rc && done_der)
        txt_remove_tree(dunit);
    txt_out_abort(&o);
    txt_out_abort(&po);
    txt_out_abort(&dout);
    free(ptsv);
    free(unit);
    free(dunit);
    free(droot);
    free(ppath);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* reading                                                                  */

/* model.md 1: L5 into L3's abdomen; T12, Neck and the shoulders into
 * T8's thorax; the toes into the feet. */
int bids_merged_into(int x)
{
    static const char *const pairs[][2] = {
        {"L5", "L3"},          {"T12", "T8"},        {"Neck", "T8"},
        {"RightShoulder", "T8"}, {"LeftShoulder", "T8"},
        {"RightToe", "RightFoot"}, {"LeftToe", "LeftFoot"}};
    for (size_t i = 0; i < BF_LEN(pairs); i++)
        if (!strcmp(sk_xsens_label(x), pairs[i][0]))
            for (int k = 0; k < SK_NXSENS; k++)
                if (!strcmp(sk_xsens_label(k), pairs[i][1]))
                    return k;
    return -1;
}

static int xsens_of(const char *label)
{
    for (int k = 0; k < SK_NXSENS; k++)
        if (!strcasecmp(label, sk_xsens_label(k)))
            return k;
    return -1;
}

/* Split line (modified) at tabs into at most max fields; returns count. */
static size_t split_tabs(char *line, char **f, size_t max)
{
    size_t n = 0;
    line[strcspn(line, "\r\n")] = '\0';
    for (char *p = line;;) {
        if (n < max)
            f[n] = p;
        n++;
        char *t = strchr(p, '\t');
        if (!t)
            break;
        *t = '\0';
        p = t + 1;
    }
    return n;
}

typedef struct chan_map {
    char *configuration;       /* from a "bad" channel's description */
    size_t n_chan;
    long quat[SK_NXSENS][4];   /* column or -1 */
    long pos[SK_NXSENS][3];
    double pos_scale;
    long latency;
    double latency_scale;
    char **names;              /* n_chan channel names */
} chan_map;

static void chan_free(chan_map *m)
{
    for (size_t i = 0; m->names && i < m->n_chan; i++)
        free(m->names[i]);
    free(m->names);
    free(m->configuration);
}

/* "... MVN <X> configuration" -> X (malloc'd), or NULL. */
static char *config_of(const char *desc)
{
    const char *p = strstr(desc, "MVN ");
    if (!p)
        return NULL;
    p += 4;
    size_t k = strcspn(p, " \t");
    if (!k || k > 64 || strncmp(p + k, " configuration", 14) != 0)
        return NULL;
    char *c = bf_malloc(k + 1);
    memcpy(c, p, k);
    c[k] = '\0';
    return c;
}

static int read_channels(const char *path, chan_map *m, bf_err *e)
{
    FILE *f = NULL;
    char *line = NULL, *fld[64];
    size_t cap = 0;
    long lno = 0;
    int rc = 0;
    long ci[5] = {-1, -1, -1, -1, -1}; /* name component type tp units */
    long cstat = -1, cdesc = -1;       /* status, status_description */
    static const char *const need[5] = {"name", "component", "type",
                                        "tracked_point", "units"};
    memset(m, 0, sizeof *m);
    memset(m->quat, -1, sizeof m->quat);
    memset(m->pos, -1, sizeof m->pos);
    m->latency = -1;
    m->pos_scale = 0;
    if ((rc = bf_fopen_regular(path, "channels file", &f, e)))
        goto done;
    while (getline(&line, &cap, f) > 0) {
        lno++;
        size_t nf = split_tabs(line, fld, BF_LEN(fld));
        if (nf > BF_LEN(fld))
            nf = BF_LEN(fld);
        if (lno == 1) {
            for (size_t k = 0; k < nf; k++) {
                for (int c = 0; c < 5; c++)
                    if (!strcmp(fld[k], need[c]))
                        ci[c] = (long)k;
                if (!strcmp(fld[k], "status"))
                    cstat = (long)k;
                if (!strcmp(fld[k], "status_description"))
                    cdesc = (long)k;
            }
            for (int c = 0; c < 5; c++)
                if (ci[c] < 0) {
                    rc = bf_fail(e, BF_EX_DATAERR,
                                 "%s: line 1: no '%s' column (a Motion-BIDS "
                                 "channels file has name, component, type, "
                                 "tracked_point, units)", path, need[c]);
                    goto done;
                }
            continue;
        }
        if (nf == 1 && !*fld[0])
            continue; /* blank line */
        for (int c = 0; c < 5; c++)
            if ((size_t)ci[c] >= nf) {
                rc = bf_fail(e, BF_EX_DATAERR,
                             "%s: line %ld: %zu fields, the header has more",
                             path, lno, nf);
                goto done;
            }
        size_t idx = m->n_chan++;
        m->names = bf_realloc(m->names, m->n_chan * sizeof *m->names);
        m->names[idx] = bf_strdup(fld[ci[0]]);
        const char *comp = fld[ci[1]], *type = fld[ci[2]],
                   *tp = fld[ci[3]], *units = fld[ci[4]];
        if (!m->configuration && cstat >= 0 && cdesc >= 0 &&
            (size_t)cstat < nf && (size_t)cdesc < nf &&
            !strcmp(fld[cstat], "bad"))
            m->configuration = config_of(fld[cdesc]);
        int x = xsens_of(tp);
        if (!strcmp(type, "ORNT") && x >= 0) {
            for (int c = 0; c < 4; c++)
                if (!strcmp(comp, quat_comp[c])) {
                    if (m->quat[x][c] >= 0) {
                        rc = bf_fail(e, BF_EX_DATAERR,
                                     "%s: line %ld: a second %s channel of "
                                     "%s", path, lno, comp, tp);
                        goto done;
                    }
                    m->quat[x][c] = (long)idx;
                }
        } else if (!strcmp(type, "POS") && x >= 0) {
            double sc = !strcmp(units, "m")    ? 1
                        : !strcmp(units, "cm") ? 0.01
                        : !strcmp(units, "mm") ? 0.001
                                               : 0;
            for (int c = 0; c < 3; c++)
                if (!strcmp(comp, xyz[c])) {
                    if (sc == 0 || (m->pos_scale != 0 && sc != m->pos_scale)) {
                        rc = bf_fail(e, BF_EX_DATAERR,
                                     "%s: line %ld: position units '%s' "
                                     "(expected m, cm or mm, the same for "
                                     "all segments)", path, lno, units);
                        goto done;
                    }
                    m->pos_scale = sc;
                    m->pos[x][c] = (long)idx;
                }
        } else if (!strcmp(type, "LATENCY") && m->latency < 0) {
            m->latency_scale = !strcmp(units, "ms") ? 0.001 : 1;
            m->latency = (long)idx;
        }
    }
    if (ferror(f)) {
        rc = bf_fail(e, BF_EX_IOERR, "%s: read error: %s", path,
                     strerror(errno));
        goto done;
    }
    if (lno == 0) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: empty channels file", path);
        goto done;
    }
    /* the 16 mapped segments are required */
    char missing[1024] = "";
    int nmiss = 0;
    for (int s = 0; s < SK_NSEG; s++) {
        int x = sk_xsens_index(s);
        int have = 1;
        for (int c = 0; c < 4; c++)
            have &= m->quat[x][c] >= 0;
        if (!have) {
            snprintf(missing + strlen(missing), sizeof missing - strlen(missing),
                     "%s%s", nmiss++ ? ", " : "", sk_xsens_label(x));
        }
    }
    if (nmiss) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: no quaternion orientation channels (type ORNT, "
                     "components quat_w, quat_x, quat_y, quat_z, "
                     "tracked_point the MVN segment) for %d of the 16 "
                     "segments the skeleton needs: %s", path, nmiss, missing);
        goto done;
    }
    for (int x = 0; x < SK_NXSENS; x++) {
        int partial = 0, have = 1;
        for (int c = 0; c < 4; c++) {
            partial |= m->quat[x][c] >= 0;
            have &= m->quat[x][c] >= 0;
        }
        if (partial && !have) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: segment %s has only some of quat_w, quat_x, "
                         "quat_y, quat_z", path, sk_xsens_label(x));
            goto done;
        }
    }
done:
    free(line);
    if (f)
        fclose(f);
    return rc;
}

/* SamplingFrequency (and SoftwareVersions) of the _motion.json. */
static int read_sidecar(const char *path, mvnx_header *h, bf_err *e)
{
    json_error_t je;
    FILE *f = NULL;
    if (bf_fopen_regular(path, "motion sidecar", &f, e))
        return e->code;
    json_t *j = json_loadf(f, JSON_REJECT_DUPLICATES, &je);
    fclose(f);
    if (!j)
        return bf_fail(e, BF_EX_DATAERR, "%s: line %d, column %d: %s", path,
                       je.line, je.column, je.text);
    int rc = 0;
    json_t *sf = json_is_object(j) ? json_object_get(j, "SamplingFrequency")
                                   : NULL;
    if (!sf || !json_is_number(sf) || !(json_number_value(sf) > 0) ||
        !isfinite(json_number_value(sf))) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: SamplingFrequency must be a number > 0 (Hz): the "
                     "frame rate of the recording", path);
    } else {
        h->frame_rate = json_number_value(sf);
        json_t *sv = json_object_get(j, "SoftwareVersions");
        if (json_is_string(sv))
            h->mvn_version = bf_strdup(json_string_value(sv));
    }
    json_decref(j);
    return rc;
}

static int parse_num(const char *s, locale_t c, double *v)
{
    char *end;
    if (!*s)
        return -1;
    errno = 0;
    *v = strtod_l(s, &end, c);
    return *end || errno == ERANGE || !isfinite(*v) ? -1 : 0;
}

int bids_read_motion(const char *path, const mvnx_opts *opts, mvnx_header *h,
                     mvnx_frame_cb cb, void *ctx, bf_err *e)
{
    mvnx_opts def;
    chan_map m;
    FILE *f = NULL;
    char *line = NULL, *chpath = NULL, *jpath = NULL, **fld = NULL;
    size_t cap = 0;
    double q[SK_NXSENS * 4], p[SK_NXSENS * 3];
    long lno = 0;
    int rc = 0, has_pos = 1;
    long long prev = 0, gaps_listed = 0;
    char gaps[512] = "";
    locale_t c = (locale_t)0;
    memset(h, 0, sizeof *h);
    memset(&m, 0, sizeof m);
    if (!opts) {
        mvnx_opts_default(&def);
        opts = &def;
    }
    h->format = "bids";
    h->version = 4;
    if (!bids_is_motion_file(path))
        return bf_fail(e, BF_EX_USAGE,
                       "%s: a Motion-BIDS recording is named "
                       "..._motion.tsv", path);
    size_t pl = strlen(path) - strlen("_motion.tsv");
    chpath = bf_malloc(pl + 32);
    jpath = bf_malloc(pl + 32);
    sprintf(chpath, "%.*s_channels.tsv", (int)pl, path);
    sprintf(jpath, "%.*s_motion.json", (int)pl, path);
    if ((rc = bf_fopen_regular(path, "recording", &f, e)) ||
        (rc = read_channels(chpath, &m, e)) ||
        (rc = read_sidecar(jpath, h, e)))
        goto done;
    c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (m.configuration) {
        h->configuration = m.configuration;
        m.configuration = NULL;
    }
    h->n_segments = SK_NXSENS;
    for (int x = 0; x < SK_NXSENS; x++) {
        h->segment_labels[x] = bf_strdup(sk_xsens_label(x));
        for (int k = 0; k < 3; k++)
            has_pos &= m.pos[x][k] >= 0;
    }
    fld = bf_malloc((m.n_chan + 1) * sizeof *fld);
    while (getline(&line, &cap, f) > 0) {
        lno++;
        size_t nf = split_tabs(line, fld, m.n_chan + 1);
        if (nf == 1 && !*fld[0])
            continue;
        double v;
        if (lno == 1 && m.n_chan && parse_num(fld[0], c, &v) &&
            !strcmp(fld[0], m.names[0]))
            continue; /* a header row (not standard): skip */
        if (nf != m.n_chan) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: line %ld: %zu values, but %s lists %zu "
                         "channels", path, lno, nf, chpath, m.n_chan);
            goto done;
        }
        for (int x = 0; x < SK_NXSENS; x++) {
            int from = m.quat[x][0] >= 0 ? x : bids_merged_into(x);
            double nn = 0;
            for (int k = 0; k < 4; k++) {
                const char *s = fld[m.quat[from][k]];
                if (parse_num(s, c, &q[4 * x + k])) {
                    rc = bf_fail(e, BF_EX_DATAERR,
                                 "%s: line %ld: %s is '%s', not a finite "
                                 "number", path, lno,
                                 m.names[m.quat[from][k]], s);
                    goto done;
                }
                nn += q[4 * x + k] * q[4 * x + k];
            }
            if (fabs(sqrt(nn) - 1) > opts->max_norm_error) {
                rc = bf_fail(e, BF_EX_DATAERR,
                             "%s: line %ld: the %s quaternion has norm %.6g "
                             "(more than %g from 1)", path, lno,
                             sk_xsens_label(from), sqrt(nn),
                             opts->max_norm_error);
                goto done;
            }
            for (int k = 0; has_pos && k < 3; k++) {
                const char *s = fld[m.pos[x][k]];
                if (parse_num(s, c, &p[3 * x + k])) {
                    rc = bf_fail(e, BF_EX_DATAERR,
                                 "%s: line %ld: %s is '%s', not a finite "
                                 "number", path, lno, m.names[m.pos[x][k]],
                                 s);
                    goto done;
                }
                p[3 * x + k] *= m.pos_scale;
            }
        }
        long long index = (long long)h->n_frames;
        if (m.latency >= 0) {
            const char *s = fld[m.latency];
            if (parse_num(s, c, &v)) {
                rc = bf_fail(e, BF_EX_DATAERR,
                             "%s: line %ld: latency is '%s', not a finite "
                             "number", path, lno, s);
                goto done;
            }
            double x = v * m.latency_scale * h->frame_rate;
            if (!(fabs(x) < 9e15)) {
                rc = bf_fail(e, BF_EX_DATAERR,
                             "%s: line %ld: latency %s is out of range",
                             path, lno, s);
                goto done;
            }
            index = llround(x);
        }
        if (h->n_frames && index <= prev) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: line %ld: frame %lld does not follow frame "
                         "%lld (latency must increase by at least one "
                         "sample)", path, lno, index, prev);
            goto done;
        }
        if (h->n_frames && index > prev + 1) {
            h->n_gaps++;
            h->n_missing += index - prev - 1;
            if (gaps_listed++ < MVNX_MAX_GAPS)
                snprintf(gaps + strlen(gaps), sizeof gaps - strlen(gaps),
                         "%s%lld..%lld", gaps_listed > 1 ? ", " : "",
                         prev + 1, index - 1);
        }
        prev = index;
        mvnx_frame fr = {.index = index,
                         .orientation = q,
                         .position = has_pos ? p : NULL,
                         .line = lno};
        /* the elements as the importer stores them: doubles (packed NULL:
         * a BIDS file's numbers are not MVN's fixed 6 decimals) */
        fr.field[MVNX_ORIENTATION].n = SK_NXSENS * 4;
        fr.field[MVNX_ORIENTATION].v = q;
        if (has_pos) {
            fr.field[MVNX_POSITION].n = SK_NXSENS * 3;
            fr.field[MVNX_POSITION].v = p;
        }
        h->n_frames++;
        if ((rc = cb(ctx, h, &fr, e)) != 0)
            goto done;
    }
    if (ferror(f)) {
        rc = bf_fail(e, BF_EX_IOERR, "%s: read error: %s", path,
                     strerror(errno));
        goto done;
    }
    if (!h->n_frames) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: no frames", path);
        goto done;
    }
    if (h->n_gaps && !opts->allow_gaps)
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: %zu gaps in the latency channel (%lld frames "
                     "missing: %s%s); set allow_gaps to accept them", path,
                     h->n_gaps, h->n_missing, gaps,
                     h->n_gaps > MVNX_MAX_GAPS ? ", ..." : "");
done:
    if (c)
        freelocale(c);
    if (f)
        fclose(f);
    free(line);
    free(fld);
    free(chpath);
    free(jpath);
    chan_free(&m);
    return rc;
}
