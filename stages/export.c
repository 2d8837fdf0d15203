/*
 * export - a session in the formats of other tools (read-only on the
 * session: nothing is written into it).
 *
 *   export [options] SESSION.h5 --format bids|opensim|csv --out DIR|FILE
 *
 *   bids     a Motion-BIDS dataset (BIDS 1.9+ `motion` datatype) in the
 *            new folder DIR, or (export.bids.add) one subject / session
 *            added to the existing dataset DIR: segment quaternions and
 *            positions of /xsens (native MVN axes), the 45 joint angles
 *            of /euler in degrees (lib/bids.h); with
 *            export.bids.derivatives the analysis results as tables under
 *            derivatives/bodyflight/;
 *   opensim  the 45 joint angles (and, with export.opensim.attitude, the
 *            body attitude) in degrees as an OpenSim storage file FILE
 *            (.sto or .mot; lib/sto.h);
 *   csv      any datasets on one time axis (export.csv.datasets, default
 *            /euler/angles) as CSV FILE, one column per label of their
 *            dimension scales, time first (lib/table.h).
 *
 * Every output is written beside its target and renamed into place: an
 * error leaves nothing half-written.  A folder that exists with content
 * is refused; an existing file is replaced only with --force.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "bids.h"
#include "cli.h"
#include "config.h"
#include "joints.h"
#include "quat.h"
#include "session.h"
#include "skel.h"
#include "sto.h"
#include "subject.h"
#include "table.h"
#include "txt.h"

static const cli_spec spec = {
    .stage = "export",
    .usage = "export [options] SESSION.h5 --format bids|opensim|csv "
             "--out DIR|FILE",
    .summary = "write a session as Motion-BIDS, an OpenSim storage file or "
               "CSV (the session is only read)",
    .n_positional = 1,
    .creates_session = 0};

static const cli_option options[] = {
    {"--format", "FORMAT", "bids (a folder), opensim (.sto/.mot) or csv"},
    {"--out", "PATH", "the output: a new folder (bids) or a file"}};

static const cli_ext ext = {
    .options = options,
    .n_options = 2,
    .force_help = "replace an existing output file (a folder is never "
                  "replaced)"};

enum fmt { FMT_BIDS, FMT_OPENSIM, FMT_CSV };

typedef struct settings {
    const char *subject, *session, *task, *tracksys;
    long run;
    const char *task_description, *dataset_name;
    const char *const *authors;
    size_t n_authors;
    int bids_add, bids_positions, bids_angles, bids_acq_time, bids_deriv;
    int osim_attitude;
    const char *const *csv_dsets;
    size_t n_csv;
} settings;

static int read_settings(cli_stage *st, settings *s)
{
    cfg_sec *sec = cli_section(st);
    bf_err *e = &st->err;
    static const char *const def_csv[] = {"/euler/angles"};
    cfg_sec *b = cfg_sub(sec, "bids", "Motion-BIDS (--format bids)");
    cfg_sec *o = cfg_sub(sec, "opensim", "OpenSim storage file "
                                         "(--format opensim)");
    cfg_sec *c = cfg_sub(sec, "csv", "CSV (--format csv)");
    if (cfg_string(sec, "subject", NULL,
                   "BIDS subject label (letters and digits are kept); "
                   "absent = the session name, else the recording's "
                   "subject label", &s->subject, e) ||
        cfg_string(sec, "session", NULL,
                   "BIDS session label (ses-<label>); absent = none",
                   &s->session, e) ||
        cfg_string(sec, "task", "flight", "BIDS task label (TaskName)",
                   &s->task, e) ||
        cfg_string(sec, "tracksys", "xsens",
                   "BIDS tracking system label (tracksys-<label>, "
                   "TrackingSystemName)", &s->tracksys, e) ||
        cfg_int(sec, "run", 0, 0, 999999,
                "BIDS run index (run-<index>); 0 = none", &s->run, e) ||
        cfg_string(sec, "task_description", NULL,
                   "TaskDescription of the recording (free text)",
                   &s->task_description, e) ||
        cfg_string(sec, "dataset_name", "bodyflight export",
                   "Name in dataset_description.json", &s->dataset_name, e) ||
        cfg_strings(sec, "authors", NULL, 0,
                    "Authors in dataset_description.json", &s->authors,
                    &s->n_authors, e) ||
        cfg_bool(b, "add", 0,
                 "add the recording to the existing BIDS dataset --out "
                 "(a new subject, or a new session of a subject) instead "
                 "of writing a new dataset", &s->bids_add, e) ||
        cfg_bool(b, "positions", 1,
                 "write the segment positions (POS channels) when the "
                 "session has them", &s->bids_positions, e) ||
        cfg_bool(b, "joint_angles", 1,
                 "write the 45 joint angles (JNTANG channels, deg)",
                 &s->bids_angles, e) ||
        cfg_bool(b, "acq_time", 1,
                 "write the UTC time of the first frame (scans.tsv "
                 "acq_time) when the recording has it",
                 &s->bids_acq_time, e) ||
        cfg_bool(b, "derivatives", 0,
                 "also write the analysis results (euler's body motion, "
                 "pca's components and control signals, similarity) as "
                 "tables under derivatives/bodyflight/", &s->bids_deriv,
                 e) ||
        cfg_bool(o, "attitude", 0,
                 "add the body attitude (pelvis frame in the inertial "
                 "frame) as Body_phi, Body_theta, Body_psi",
                 &s->osim_attitude, e) ||
        cfg_strings(c, "datasets", def_csv, BF_LEN(def_csv),
                    "session datasets written side by side (one time axis)",
                    &s->csv_dsets, &s->n_csv, e))
        return e->code;
    return 0;
}

/* A label of the settings, sanitised; an explicit one that keeps nothing
 * is an error naming the key. */
static int label_of(cli_stage *st, const char *key, const char *value,
                    char out[BIDS_LABEL_MAX])
{
    if (bids_label(value, out))
        return 0;
    cfg_sec *sec = cli_section(st);
    return bf_fail(&st->err, BF_EX_USAGE,
                   "%s: export.%s: '%s' has no letter or digit; BIDS labels "
                   "are made of letters and digits only",
                   cfg_where(sec, key), key, value);
}

/* The subject label: export.subject, else the session name, else the
 * recording's subject_label, else the session file's name. */
static int subject_label(cli_stage *st, ss_file *s, const settings *set,
                         char out[BIDS_LABEL_MAX])
{
    if (set->subject)
        return label_of(st, "subject", set->subject, out);
    char *name = NULL, *sl = NULL;
    bf_err tmp;
    bf_err_clear(&tmp);
    if (st->config_path || cfg_kind(cfg_root(st->config), "name") != CFG_ABSENT)
        if (!cli_session_name(st->config, st->config_path, &name, &tmp) &&
            bids_label(name, out)) {
            free(name);
            return 0;
        }
    free(name);
    if (!ss_read_attr_string(s, "/xsens", "subject_label", &sl, &tmp) &&
        bids_label(sl, out)) {
        free(sl);
        return 0;
    }
    free(sl);
    const char *b = strrchr(st->session_path, '/');
    char *base = bf_strdup(b ? b + 1 : st->session_path);
    char *dot = strrchr(base, '.');
    if (dot)
        *dot = '\0';
    size_t n = bids_label(base, out);
    free(base);
    if (n)
        return 0;
    return bf_fail(&st->err, BF_EX_USAGE,
                   "%s: no subject label can be made from the session name, "
                   "the recording or the file name; set export.subject",
                   st->session_path);
}

/* /euler must be there for every format. */
static int need_euler(cli_stage *st, ss_file *s)
{
    if (ss_exists(s, "/euler/angles") && ss_exists(s, "/euler/time"))
        return 0;
    return bf_fail(&st->err, BF_EX_NOINPUT,
                   "%s: no /euler/angles: run `euler %s` first (every export "
                   "format holds the 45 joint angles)",
                   st->session_path, st->session_path);
}

static char *opt_attr(ss_file *s, const char *obj, const char *name)
{
    char *v = NULL;
    bf_err tmp;
    bf_err_clear(&tmp);
    if (ss_read_attr_string(s, obj, name, &v, &tmp))
        return NULL;
    return v;
}

/* The analysis tables of derivatives/bodyflight/: each one whose
 * datasets are all in the session. */
static const struct deriv_def {
    const char *desc, *suffix;
    const char *dsets[6];
} deriv_defs[] = {
    {"euler", "timeseries",
     {"/euler/yaw_rate", "/euler/heading", "/euler/angular_velocity",
      "/euler/attitude"}},
    {"pca", "timeseries", {"/pca/control_signals"}},
    {"pca", "patterns", {"/pca/neutral_pose", "/pca/pc"}},
    {"pca", "components",
     {"/pca/eigenvalues", "/pca/explained", "/pca/cumulative",
      "/pca/dominant_frequency", "/pca/yaw_coherence"}},
    {"similarity", "components",
     {"/similarity/n", "/similarity/sim", "/similarity/err"}}};

static int deriv_tables(cli_stage *st, ss_file *s, tbl *t, const char **desc,
                        const char **suffix, size_t *n)
{
    *n = 0;
    for (size_t k = 0; k < BF_LEN(deriv_defs); k++) {
        const struct deriv_def *d = &deriv_defs[k];
        size_t nd = 0;
        int all = 1;
        while (nd < BF_LEN(d->dsets) && d->dsets[nd])
            all &= ss_exists(s, d->dsets[nd++]);
        if (!all)
            continue;
        if (tbl_from_session(s, d->dsets, nd, &t[*n], &st->err)) {
            tbl_free(&t[*n]);
            bf_context(&st->err, "export.bids.derivatives: ");
            return st->err.code;
        }
        desc[*n] = d->desc;
        suffix[*n] = d->suffix;
        ++*n;
    }
    return 0;
}

static int export_bids(cli_stage *st, ss_file *s, const settings *set,
                       const char *out)
{
    tbl dt[BF_LEN(deriv_defs)];
    const char *ddesc[BF_LEN(deriv_defs)], *dsuf[BF_LEN(deriv_defs)];
    size_t nd = 0;
    memset(dt, 0, sizeof dt);
    bf_err *e = &st->err;
    int rank, rc = 0;
    size_t dims[3], n, nt, one, r45, ne, nseg = 0, nvalid = 0;
    double *q = NULL, *pos = NULL, *ang = NULL, *t = NULL, *np = NULL,
           *ep = NULL, rate = 0, ver = 4;
    long long *valid = NULL;
    char **seg = NULL, *mvn = NULL, *sv = NULL, *config = NULL;
    unsigned char avail[SK_NSEG], measured[SK_NXSENS];
    int partial = 0;
    char sub[BIDS_LABEL_MAX], ses[BIDS_LABEL_MAX] = "", task[BIDS_LABEL_MAX],
        trk[BIDS_LABEL_MAX];
    body_model body;
    if ((rc = need_euler(st, s)))
        goto done;
    if (!ss_exists(s, "/xsens/orientation")) {
        rc = bf_fail(e, BF_EX_NOINPUT,
                     "%s: no /xsens/orientation: import the recording with "
                     "xsens2h5 first", st->session_path);
        goto done;
    }
    if ((rc = ss_read(s, "/xsens/orientation", &rank, dims, &q, e)))
        goto done;
    n = dims[0];
    if (rank != 3 || dims[1] != SK_NXSENS || dims[2] != 4 || n < 1) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: /xsens/orientation is not N x 23 x 4",
                     st->session_path);
        goto done;
    }
    if ((rc = ss_read_matrix(s, "/xsens/time", n, 1, &nt, &one, &t, e)) ||
        (rc = ss_read_strings(s, "/xsens/segment_names", &nseg, &seg, e)) ||
        (rc = ss_read_attr_double(s, "/xsens", "frame_rate", &rate, e)) ||
        (rc = ss_read_attr_double(s, "/xsens", "mvnx_version", &ver, e)) ||
        (rc = ss_read_matrix(s, "/euler/angles", SK_NDOF, 0, &r45, &ne, &ang,
                             e)) ||
        (rc = ss_read_ints(s, "/euler/dof_valid", &nvalid, &valid, e)))
        goto done;
    if (ne != n || nvalid != SK_NDOF) {
        rc = bf_fail(e, BF_EX_DATAERR,
                     "%s: /euler/angles has %zu frames, /xsens %zu: /euler "
                     "is stale, run euler again", st->session_path, ne, n);
        goto done;
    }
    for (size_t k = 0; k < SK_NXSENS; k++)
        if (nseg != SK_NXSENS || strcmp(seg[k], sk_xsens_label((int)k))) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: /xsens/segment_names is not the MVN segment "
                         "list", st->session_path);
            goto done;
        }
    /* native segment axes (model.md 2): the arm chain of MVNX v3 */
    if ((int)ver == 3) {
        size_t r, c;
        if ((rc = ss_read_matrix(s, "/xsens/calibration/npose/orientation",
                                 SK_NXSENS, 4, &r, &c, &np, e)))
            goto done;
    }
    jt_xsens x;
    if ((rc = jt_xsens_init(&x, (int)ver, np, NULL, NULL, e)))
        goto done;
    if ((int)ver != 4)
        for (size_t i = 0; i < n; i++)
            for (int k = 0; k < SK_NXSENS; k++) {
                double a[4], *p = q + (i * SK_NXSENS + (size_t)k) * 4;
                memcpy(a, p, sizeof a);
                qt_mul(a, x.to_native[k], p);
            }
    if (set->bids_positions && ss_exists(s, "/xsens/position")) {
        size_t pd[3];
        if ((rc = ss_read(s, "/xsens/position", &rank, pd, &pos, e)))
            goto done;
        if (rank != 3 || pd[0] != n || pd[1] != SK_NXSENS || pd[2] != 3) {
            rc = bf_fail(e, BF_EX_DATAERR,
                         "%s: /xsens/position is not N x 23 x 3",
                         st->session_path);
            goto done;
        }
    }
    /* a partial suit: which segments it measures (model.md 1) */
    config = opt_attr(s, "/xsens", "configuration");
    if (config && jt_config_segments(config, avail) == 0) {
        memset(measured, 1, sizeof measured);
        for (int g = 0; g < SK_NSEG; g++)
            if (!avail[g]) {
                partial = 1;
                measured[sk_xsens_index(g)] = 0;
            }
        /* a segment merged into an unmeasured one (the toes into the
         * feet, the shoulders into the thorax) is not measured either */
        for (int xi = 0; partial && xi < SK_NXSENS; xi++) {
            int into = bids_merged_into(xi);
            if (into >= 0 && !measured[into])
                measured[xi] = 0;
        }
    }
    bids_recording rec = {.n = n,
                          .rate = rate,
                          .time = t,
                          .segment_labels = (const char *const *)seg,
                          .quat = q,
                          .pos = pos,
                          .angles = set->bids_angles ? ang : NULL,
                          .dof_valid = valid,
                          .configuration = partial ? config : NULL,
                          .measured = partial ? measured : NULL,
                          .task_description = set->task_description,
                          .dataset_name = set->dataset_name,
                          .authors = set->authors,
                          .n_authors = set->n_authors};
    mvn = opt_attr(s, "/xsens", "mvn_version");
    if (mvn) {
        size_t k = strlen(mvn) + 8;
        sv = bf_malloc(k);
        /* an MVNX says "2019.0.0" (MVN's version number) */
        snprintf(sv, k, "%s%s", *mvn >= '0' && *mvn <= '9' ? "MVN " : "",
                 mvn);
        rec.software_versions = sv;
    }
    if (set->bids_acq_time && ss_exists(s, "/xsens/epoch_ms")) {
        size_t r, c;
        if ((rc = ss_read_matrix(s, "/xsens/epoch_ms", n, 1, &r, &c, &ep, e)))
            goto done;
        rec.has_epoch = 1;
        rec.epoch_ms = llround(ep[0]);
    }
    if (cfg_kind(cfg_root(st->config), "subject") != CFG_ABSENT) {
        if ((rc = subj_load(st, &body)))
            goto done;
        rec.height = body.stature;
        rec.mass = body.mass_nominal;
    }
    if ((rc = subject_label(st, s, set, sub)) ||
        (set->session && (rc = label_of(st, "session", set->session, ses))) ||
        (rc = label_of(st, "task", set->task, task)) ||
        (rc = label_of(st, "tracksys", set->tracksys, trk)))
        goto done;
    bids_labels L = {.subject = sub, .session = ses, .task = task,
                     .tracksys = trk, .run = set->run};
    if (set->bids_deriv &&
        (rc = deriv_tables(st, s, dt, ddesc, dsuf, &nd)))
        goto done;
    rec.deriv = dt;
    rec.deriv_desc = ddesc;
    rec.deriv_suffix = dsuf;
    rec.n_deriv = nd;
    if ((rc = bids_write(out, &L, &rec, set->bids_add, e)))
        goto done;
    cli_info(st, "%s %s: sub-%s%s%s, task-%s, tracksys-%s: %zu frames at "
                 "%g Hz, %d channels",
             set->bids_add ? "added to" : "wrote Motion-BIDS", out, sub,
             *ses ? " ses-" : "", ses, task, trk, n, rate,
             1 + 4 * SK_NXSENS + (pos ? 3 * SK_NXSENS : 0) +
                 (set->bids_angles ? SK_NDOF : 0));
    if (nd)
        cli_info(st, "derivatives/bodyflight: %zu analysis tables", nd);
done:
    for (size_t k = 0; k < nd; k++)
        tbl_free(&dt[k]);
    free(q), free(pos), free(ang), free(t), free(np), free(ep), free(valid);
    free(mvn), free(sv), free(config);
    ss_free_strings(seg, nseg);
    return rc;
}

/* Body attitude as three more columns, R(q_IB) = Rz(psi) Ry(theta)
 * Rx(phi) (the joint-angle convention of model.md 2), unwrapped. */
static int add_attitude(cli_stage *st, ss_file *s, tbl *t)
{
    size_t r, c;
    double *att = NULL;
    if (ss_read_matrix(s, "/euler/attitude", t->n_rows, 4, &r, &c, &att,
                       &st->err))
        return st->err.code;
    static const char *const lab[3] = {"Body_phi", "Body_theta", "Body_psi"};
    t->cols = bf_realloc(t->cols, (t->n_cols + 3) * sizeof *t->cols);
    for (int k = 0; k < 3; k++) {
        tbl_col *col = &t->cols[t->n_cols + (size_t)k];
        memset(col, 0, sizeof *col);
        col->label = bf_strdup(lab[k]);
        col->units = bf_strdup("rad");
        col->source = bf_strdup("/euler/attitude");
        col->v = bf_malloc((t->n_rows ? t->n_rows : 1) * sizeof(double));
    }
    for (size_t i = 0; i < t->n_rows; i++) {
        double R[9], a[3];
        qt_to_R(att + 4 * i, R);
        sk_R_to_euler(R, a);
        for (int k = 0; k < 3; k++)
            t->cols[t->n_cols + (size_t)k].v[i] = a[k];
    }
    for (int k = 0; k < 3; k++)
        sk_unwrap(t->cols[t->n_cols + (size_t)k].v, t->n_rows, 1);
    t->n_cols += 3;
    free(att);
    return 0;
}

static int export_opensim(cli_stage *st, ss_file *s, const settings *set,
                          const char *out)
{
    bf_err *e = &st->err;
    const char *ds[1] = {"/euler/angles"};
    tbl t;
    txt_out o;
    FILE *f = NULL;
    char *name = NULL;
    int rc;
    memset(&t, 0, sizeof t);
    memset(&o, 0, sizeof o);
    if ((rc = need_euler(st, s)) || (rc = tbl_from_session(s, ds, 1, &t, e)))
        goto done;
    for (size_t c = 0; c < t.n_cols; c++)
        for (char *p = t.cols[c].label; *p; p++)
            if (*p == '.')
                *p = '_'; /* "RightElbow.phi" -> "RightElbow_phi" */
    if (set->osim_attitude && (rc = add_attitude(st, s, &t)))
        goto done;
    /* the storage name: the session's */
    const char *b = strrchr(st->session_path, '/');
    name = bf_strdup(b ? b + 1 : st->session_path);
    for (char *p = name; *p; p++)
        if (*p == '=' || *p == '\r' || *p == '\n')
            *p = '_';
    static const char *const comments[] = {
        "",
        "bodyflight joint angles (model.md 2), in degrees; time in seconds.",
        "NOT OpenSim model coordinates: no OpenSim model defines these "
        "joints or axes, so they do not drive a model as they are.",
        "Column <Joint>_<axis>: the rotation of the joint's child segment "
        "relative to its parent, measured from the zero pose (the Xsens "
        "identity pose: upright, arms out sideways, palms down).",
        "Euler convention: R_joint is Rz(psi) Ry(theta) Rx(phi), intrinsic "
        "Z then Y' then X'' (extrinsic X, Y, Z), about the child's axes.",
        "Segment frames: X lateral, Y anterior (ventral), Z longitudinal "
        "(up for trunk, head and legs; toward the trunk for the arms); "
        "right-handed.",
        "phi: about X (flexion, knee and elbow flexion), theta: about Y "
        "(lateral tilt, abduction), psi: about Z (axial rotation).",
        "Joints: Lumbar (pelvis-abdomen), Thorax, Neck, shoulders, elbows, "
        "wrists, hips, knees, ankles.",
        "Body_phi, Body_theta, Body_psi (when present): the pelvis frame in "
        "the inertial frame (x north, y west, z up), same convention.",
        ""};
    if ((rc = txt_out_begin(&o, out, 0, st->force, e)) ||
        (rc = txt_fopen(&o, "", &f, e)))
        goto done;
    rc = sto_write(f, name, &t, 180.0 / BF_PI, 1, comments, BF_LEN(comments),
                   out, e);
    int rc2 = txt_fclose(f, out, e);
    if (!rc)
        rc = rc2;
    if (!rc)
        rc = txt_out_commit(&o, e);
    if (!rc)
        cli_info(st, "wrote %s: %zu rows x %zu angles in degrees (OpenSim "
                     "storage)", out, t.n_rows, t.n_cols);
done:
    txt_out_abort(&o);
    tbl_free(&t);
    free(name);
    return rc;
}

static int export_csv(cli_stage *st, ss_file *s, const settings *set,
                      const char *out)
{
    bf_err *e = &st->err;
    tbl t;
    txt_out o;
    FILE *f = NULL;
    int rc;
    memset(&t, 0, sizeof t);
    memset(&o, 0, sizeof o);
    for (size_t i = 0; i < set->n_csv; i++)
        if (!strncmp(set->csv_dsets[i], "/euler/", 7) &&
            (rc = need_euler(st, s)))
            goto done;
    if (!set->n_csv) {
        rc = bf_fail(e, BF_EX_USAGE, "export.csv.datasets is empty: name "
                     "the datasets to write");
        goto done;
    }
    if ((rc = tbl_from_session(s, set->csv_dsets, set->n_csv, &t, e)) ||
        (rc = txt_out_begin(&o, out, 0, st->force, e)) ||
        (rc = txt_fopen(&o, "", &f, e)))
        goto done;
    rc = tbl_write_csv(f, &t, out, e);
    int rc2 = txt_fclose(f, out, e);
    if (!rc)
        rc = rc2;
    if (!rc)
        rc = txt_out_commit(&o, e);
    if (!rc)
        cli_info(st, "wrote %s: %zu rows x %zu columns (and %s)", out,
                 t.n_rows, t.n_cols, t.time.label);
done:
    txt_out_abort(&o);
    tbl_free(&t);
    return rc;
}

int main(int argc, char **argv)
{
    static const char *const formats[] = {"bids", "opensim", "csv"};
    cli_stage st;
    settings set;
    ss_file *s = NULL;
    memset(&set, 0, sizeof set);
    if (cli_start_ext(&st, argc, argv, &spec, &ext) || st.done)
        goto done;
    if (read_settings(&st, &set) || cli_settings_done(&st) || st.done)
        goto done;
    const char *fmt = st.option_values[0], *out = st.option_values[1];
    int f = -1;
    for (int k = 0; fmt && k < 3; k++)
        if (!strcmp(fmt, formats[k]))
            f = k;
    if (f < 0) {
        const char *near = fmt ? cfg_closest(fmt, formats, 3) : NULL;
        bf_fail(&st.err, BF_EX_USAGE,
                "%s%s%s%s%s\nusage: %s", fmt ? "unknown --format '" : "",
                fmt ? fmt : "--format bids|opensim|csv is required",
                fmt ? "' (bids, opensim or csv)" : "",
                near ? "; did you mean " : "", near ? near : "", spec.usage);
        goto done;
    }
    if (!out) {
        bf_fail(&st.err, BF_EX_USAGE, "--out %s is required\nusage: %s",
                f == FMT_BIDS ? "DIR" : "FILE", spec.usage);
        goto done;
    }
    if (ss_open_read(st.session_path, &s, &st.err))
        goto done;
    if (f == FMT_BIDS)
        export_bids(&st, s, &set, out);
    else if (f == FMT_OPENSIM)
        export_opensim(&st, s, &set, out);
    else
        export_csv(&st, s, &set, out);
done:
    ss_close(s);
    return cli_end(&st);
}
