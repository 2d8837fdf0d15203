/* test_session.c - the session file: round trips, errors, atomic commits
 * under SIGKILL and write errors, locking, reruns, hashing, provenance. */
#include "harness.h"
#include "lock.h"
#include "session.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <xxhash.h>

/* ---- helpers ---------------------------------------------------------- */

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        *n = 0;
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long k = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)k + 1);
    *n = fread(b, 1, (size_t)k, f);
    fclose(f);
    return b;
}

static int same_bytes(const char *a, size_t na, const char *path)
{
    size_t nb;
    char *b = slurp(path, &nb);
    int same = b && na == nb && memcmp(a, b, na) == 0;
    free(b);
    return same;
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

/* Number of transaction files (".<base>.XXXXXX.tmp") beside path. */
static int count_temps(const char *path)
{
    const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    char dir[512];
    snprintf(dir, sizeof dir, "%.*s", (int)(base - path - 1), path);
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *de;
    size_t nb = strlen(base);
    while (d && (de = readdir(d)) != NULL)
        if (de->d_name[0] == '.' && !strncmp(de->d_name + 1, base, nb) &&
            strstr(de->d_name, ".tmp"))
            n++;
    if (d)
        closedir(d);
    return n;
}

static void fresh(char *buf, size_t n, const char *name)
{
    th_tmp(buf, n, name);
    unlink(buf);
}

static uint64_t rng_next(uint64_t *x)
{
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    return *x;
}

/* Incompressible test data. */
static double *noise(size_t n, uint64_t seed)
{
    double *v = malloc(n * sizeof *v);
    uint64_t x = seed * 2654435761u + 1;
    for (size_t i = 0; i < n; i++)
        v[i] = (double)(rng_next(&x) >> 11) * 0x1p-53 - 0.5;
    return v;
}

static const char *const DOFS3[3] = {"pelvis.phi", "pelvis.theta",
                                     "pelvis.psi"};

/* Commit an /euler group: angles (3 x n, rad) with dof_names and time
 * scales, value offset `v`. */
static int write_euler(const char *path, size_t n, double v, bf_err *e)
{
    ss_file *s;
    int rc = ss_begin(path, "euler", SS_CREATE_YES, 5, &s, e);
    if (rc)
        return rc;
    double *a = malloc(3 * n * sizeof *a), *t = malloc(n * sizeof *t);
    for (size_t i = 0; i < 3 * n; i++)
        a[i] = v + 0.001 * (double)i;
    for (size_t i = 0; i < n; i++)
        t[i] = (double)i / 240.0;
    const char *in[1] = {"file:rec.mvnx"};
    uint64_t ih[1] = {42};
    ss_prov p = {"euler", BF_VERSION, "euler: {}\n", 1, in, ih};
    if (!rc) rc = ss_write_matrix(s, "/euler/angles", 3, n, a, "rad", e);
    if (!rc) rc = ss_write_strings(s, "/euler/dof_names", 3, DOFS3, e);
    if (!rc) rc = ss_write_vector(s, "/euler/time", n, t, "s", e);
    if (!rc) rc = ss_attach_scale(s, "/euler/angles", 0, "/euler/dof_names",
                                  "dof", e);
    if (!rc) rc = ss_attach_scale(s, "/euler/angles", 1, "/euler/time",
                                  "time", e);
    if (!rc) rc = ss_provenance(s, &p, e);
    if (!rc) rc = ss_commit(s, "euler session.h5", e);
    ss_close(s);
    free(a);
    free(t);
    return rc;
}

/* Commit a /pca group holding a rows x cols matrix of value v. */
static int write_pca(const char *path, size_t rows, size_t cols, double v,
                     bf_err *e)
{
    ss_file *s;
    int rc = ss_begin(path, "pca", SS_CREATE_NO, 5, &s, e);
    if (rc)
        return rc;
    double *a = malloc(rows * cols * sizeof *a);
    for (size_t i = 0; i < rows * cols; i++)
        a[i] = v;
    rc = ss_write_matrix(s, "/pca/pc", rows, cols, a, "1", e);
    if (!rc) rc = ss_write_attr_double(s, "/pca", "value", v, e);
    if (!rc) rc = ss_commit(s, "pca --force session.h5", e);
    ss_close(s);
    free(a);
    return rc;
}

/* Raw HDF5 access for checks the API does not offer. */
static hid_t raw_open(const char *path, unsigned flags)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_file_locking(fapl, 0, 1);
    hid_t f = H5Fopen(path, flags, fapl);
    H5Pclose(fapl);
    return f;
}

/* Are /euler/angles' dimension scales attached and labelled right? */
static int euler_scales_ok(const char *path)
{
    hid_t f = raw_open(path, H5F_ACC_RDONLY);
    if (f < 0)
        return 0;
    hid_t a = H5Dopen2(f, "/euler/angles", H5P_DEFAULT);
    hid_t t = H5Dopen2(f, "/euler/time", H5P_DEFAULT);
    hid_t d = H5Dopen2(f, "/euler/dof_names", H5P_DEFAULT);
    char l0[32] = "", l1[32] = "";
    int ok = a >= 0 && t >= 0 && d >= 0 && H5DSis_attached(a, d, 0) > 0 &&
             H5DSis_attached(a, t, 1) > 0 && H5DSis_attached(a, t, 0) == 0 &&
             H5DSget_num_scales(a, 0) == 1 && H5DSget_num_scales(a, 1) == 1 &&
             H5DSget_scale_name(t, l1, sizeof l1) > 0 &&
             H5DSget_scale_name(d, l0, sizeof l0) > 0 &&
             !strcmp(l0, "dof") && !strcmp(l1, "time");
    H5Dclose(d);
    H5Dclose(t);
    H5Dclose(a);
    H5Fclose(f);
    return ok;
}

/* ---- round trips ------------------------------------------------------ */

static void test_round_trip(th_state *t)
{
    char path[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(path, sizeof path, "rt.h5");
    setenv("SOURCE_DATE_EPOCH", "1714564800", 1); /* 2024-05-01T12:00:00Z */
    TH_EQ(t, ss_begin(path, "xsens", SS_CREATE_NO, 0, &s, &e), BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, path) != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_begin(path, "xsens", SS_CREATE_YES, 0, &s, &e), 0);
    TH_CHECK(t, file_size(path) < 0); /* appears only at commit */
    size_t d3[3] = {5, 23, 4};
    double r3[5 * 23 * 4], v[7], m[6];
    for (size_t i = 0; i < BF_LEN(r3); i++)
        r3[i] = sin((double)i);
    for (int i = 0; i < 7; i++)
        v[i] = 1.0 / (i + 1);
    for (int i = 0; i < 6; i++)
        m[i] = 10 * i + 0.25;
    long long ints[4] = {-3, 0, 7, 9007199254740993LL};
    const char *names[3] = {"Pelvis", "L5", "caf\xc3\xa9"};
    TH_EQ(t, ss_write(s, "/xsens/orientation", 3, d3, r3, "1", &e), 0);
    TH_EQ(t, ss_write_vector(s, "/xsens/time", 7, v, "s", &e), 0);
    TH_EQ(t, ss_write_matrix(s, "/xsens/calibration/npose/m", 2, 3, m, "m",
                             &e), 0);
    TH_EQ(t, ss_write_strings(s, "/xsens/segment_names", 3, names, &e), 0);
    TH_EQ(t, ss_write_ints(s, "/xsens/frame_index", 4, ints, &e), 0);
    TH_EQ(t, ss_write_vector(s, "/xsens/empty", 0, NULL, "s", &e), 0);
    TH_EQ(t, ss_write_attr_string(s, "/xsens", "comment", "free text\nline 2",
                                  &e), 0);
    TH_EQ(t, ss_write_attr_double(s, "/xsens", "frame_rate", 240.0, &e), 0);
    TH_EQ(t, ss_write_attr_string(s, "/xsens/time", "note", "n", &e), 0);
    TH_EQ(t, e.code, 0);
    if (e.code)
        fprintf(stderr, "%s\n", e.msg);
    TH_EQ(t, ss_commit(s, "xsens2h5 rec.mvnx\nrt.h5", &e), 0);
    ss_close(s);
    TH_EQ(t, count_temps(path), 0);

    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    if (e.code) {
        fprintf(stderr, "%s\n", e.msg);
        return;
    }
    int rank;
    size_t dims[3], rows, cols, n;
    double *data;
    TH_EQ(t, ss_read(s, "/xsens/orientation", &rank, dims, &data, &e), 0);
    TH_EQ(t, rank, 3);
    TH_EQ(t, dims[0] * 10000 + dims[1] * 100 + dims[2], 52304);
    TH_CHECK(t, data && memcmp(data, r3, sizeof r3) == 0);
    free(data);
    TH_EQ(t, ss_read_matrix(s, "/xsens/calibration/npose/m", 2, 3, &rows,
                            &cols, &data, &e), 0);
    TH_CHECK(t, data && rows == 2 && cols == 3 && !memcmp(data, m, sizeof m));
    free(data);
    TH_EQ(t, ss_read_matrix(s, "/xsens/time", 7, 1, &rows, &cols, &data, &e),
          0);
    TH_CHECK(t, data && rows == 7 && cols == 1 && !memcmp(data, v, sizeof v));
    free(data);
    TH_EQ(t, ss_read(s, "/xsens/empty", &rank, dims, &data, &e), 0);
    TH_EQ(t, rank * 10 + (int)dims[0], 10);
    free(data);
    char **strs;
    TH_EQ(t, ss_read_strings(s, "/xsens/segment_names", &n, &strs, &e), 0);
    TH_EQ(t, n, 3);
    TH_CHECK(t, n == 3 && !strcmp(strs[0], "Pelvis") &&
                    !strcmp(strs[2], "caf\xc3\xa9"));
    ss_free_strings(strs, n);
    long long *iv;
    TH_EQ(t, ss_read_ints(s, "/xsens/frame_index", &n, &iv, &e), 0);
    TH_CHECK(t, n == 4 && !memcmp(iv, ints, sizeof ints));
    free(iv);
    char *str;
    double x;
    TH_EQ(t, ss_read_attr_string(s, "/xsens/orientation", "units", &str, &e),
          0);
    TH_CHECK(t, str && !strcmp(str, "1"));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/xsens/frame_index", "units", &str, &e),
          0);
    TH_CHECK(t, str && !strcmp(str, "1"));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/xsens/calibration/npose/m", "units",
                                 &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "m"));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/xsens", "comment", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "free text\nline 2"));
    free(str);
    TH_EQ(t, ss_read_attr_double(s, "/xsens", "frame_rate", &x, &e), 0);
    TH_NEAR(t, x, 240.0, 0);
    TH_EQ(t, ss_read_attr_double(s, "/", "schema_version", &x, &e), 0);
    TH_NEAR(t, x, BF_SCHEMA_VERSION, 0);
    TH_EQ(t, ss_read_attr_string(s, "/", "software", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "bodyflight " BF_VERSION));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/", "created", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "2024-05-01T12:00:00Z"));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/", "history", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "2024-05-01T12:00:00Z xsens " BF_VERSION
                                    " xsens2h5 rec.mvnx rt.h5"));
    free(str);
    TH_EQ(t, ss_exists(s, "/xsens/calibration/npose"), 1);
    TH_EQ(t, ss_exists(s, "/xsens/nope/deeper"), 0);
    TH_EQ(t, ss_exists(s, "/"), 1);
    char **groups;
    TH_EQ(t, ss_list_groups(s, &n, &groups, &e), 0);
    TH_CHECK(t, n == 1 && !strcmp(groups[0], "xsens"));
    ss_free_strings(groups, n);
    TH_CHECK(t, !strcmp(ss_path(s), path));
    TH_EQ(t, e.code, 0);
    if (e.code)
        fprintf(stderr, "%s\n", e.msg);
    ss_close(s);

    /* A second stage appends one history line; the first group stays. */
    TH_EQ(t, write_euler(path, 10, 0, &e), 0);
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_read_attr_string(s, "/", "history", &str, &e), 0);
    TH_CHECK(t, str && strstr(str, "rt.h5\n2024-05-01T12:00:00Z euler ") &&
                    !strchr(strchr(str, '\n') + 1, '\n'));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/xsens", "comment", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "free text\nline 2"));
    free(str);
    TH_EQ(t, ss_read_strings(s, "/xsens/segment_names", &n, &strs, &e), 0);
    TH_CHECK(t, n == 3 && !strcmp(strs[1], "L5"));
    ss_free_strings(strs, n);
    ss_close(s);
    TH_CHECK(t, euler_scales_ok(path));
    unsetenv("SOURCE_DATE_EPOCH");
}

/* ss_write_series: every series with data written n x cols with its
 * units, GROUP/time attached as scale "time" on dimension 0; NULL data
 * skipped; a series whose length does not match the time scale fails. */
static void test_series(th_state *t)
{
    char path[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(path, sizeof path, "series.h5");
    enum { N = 5 };
    double tm[N], y[N], p[N * 3];
    for (int i = 0; i < N; i++) {
        tm[i] = 0.1 * i, y[i] = sin(i);
        for (int k = 0; k < 3; k++)
            p[3 * i + k] = 10 * i + k;
    }
    const ss_series ts[] = {{"yaw_rate", y, 1, "rad/s"},
                            {"skipped", NULL, 2, "m"},
                            {"position", p, 3, "m"}};
    TH_EQ(t, ss_begin(path, "sim", SS_CREATE_YES, 0, &s, &e), 0);
    TH_EQ(t, ss_write_vector(s, "/sim/a/time", N, tm, "s", &e), 0);
    TH_EQ(t, ss_write_series(s, "/sim/a", N, ts, BF_LEN(ts), &e), 0);
    /* a time scale of another length: the first series fails, named */
    TH_EQ(t, ss_write_vector(s, "/sim/b/time", N - 1, tm, "s", &e), 0);
    TH_CHECK(t, ss_write_series(s, "/sim/b", N, ts, 1, &e) != 0);
    TH_CHECK(t, strstr(e.msg, "/sim/b/yaw_rate") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_commit(s, "test", &e), 0);
    ss_close(s);

    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    size_t r, c;
    double *d = NULL;
    char *u = NULL;
    TH_EQ(t, ss_read_matrix(s, "/sim/a/position", N, 3, &r, &c, &d, &e), 0);
    TH_CHECK(t, d && !memcmp(d, p, sizeof p));
    free(d);
    d = NULL;
    TH_EQ(t, ss_read_matrix(s, "/sim/a/yaw_rate", N, 1, &r, &c, &d, &e), 0);
    TH_CHECK(t, d && !memcmp(d, y, sizeof y));
    free(d);
    TH_EQ(t, ss_read_attr_string(s, "/sim/a/yaw_rate", "units", &u, &e), 0);
    TH_CHECK(t, u && !strcmp(u, "rad/s"));
    free(u);
    TH_EQ(t, ss_exists(s, "/sim/a/skipped"), 0);
    ss_close(s);
    hid_t f = raw_open(path, H5F_ACC_RDONLY);
    hid_t a = H5Dopen2(f, "/sim/a/position", H5P_DEFAULT);
    hid_t tt = H5Dopen2(f, "/sim/a/time", H5P_DEFAULT);
    char l[32] = "";
    TH_CHECK(t, a >= 0 && tt >= 0 && H5DSis_attached(a, tt, 0) > 0 &&
                    H5DSget_scale_name(tt, l, sizeof l) > 0 &&
                    !strcmp(l, "time"));
    H5Dclose(tt);
    H5Dclose(a);
    H5Fclose(f);
}

/* ---- errors ----------------------------------------------------------- */

static void test_errors(th_state *t)
{
    char path[512], bad[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(path, sizeof path, "err.h5");

    TH_EQ(t, ss_open_read(path, &s, &e), BF_EX_NOINPUT);
    TH_CHECK(t, s == NULL && strstr(e.msg, path));

    /* Not HDF5: text and empty files. */
    th_tmp(bad, sizeof bad, "err_text.h5");
    FILE *f = fopen(bad, "w");
    fputs("<mvnx>not hdf5</mvnx>\n", f);
    fclose(f);
    bf_err_clear(&e);
    TH_EQ(t, ss_open_read(bad, &s, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, bad) && strstr(e.msg, "not an HDF5 file"));
    bf_err_clear(&e);
    TH_EQ(t, ss_begin(bad, "pca", SS_CREATE_YES, 0, &s, &e), BF_EX_DATAERR);
    f = fopen(bad, "w");
    fclose(f);
    bf_err_clear(&e);
    TH_EQ(t, ss_open_read(bad, &s, &e), BF_EX_DATAERR);
    TH_EQ(t, count_temps(bad), 0);

    bf_err_clear(&e);
    TH_EQ(t, write_euler(path, 44, 0, &e), 0);
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    if (e.code)
        return;
    size_t rows, cols, n;
    double *data = NULL;
    char **strs;
    TH_EQ(t, ss_read_matrix(s, "/euler/angles", 3, 45, &rows, &cols, &data,
                            &e), BF_EX_DATAERR);
    char want[700];
    snprintf(want, sizeof want, "%s: /euler/angles: expected 45 columns, "
             "found 44", path);
    TH_CHECK(t, !strcmp(e.msg, want) && data == NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_read_matrix(s, "/euler/angles", 45, 0, &rows, &cols, &data,
                            &e), BF_EX_DATAERR);
    snprintf(want, sizeof want, "%s: /euler/angles: expected 45 rows, found 3",
             path);
    TH_CHECK(t, !strcmp(e.msg, want));
    bf_err_clear(&e);
    TH_EQ(t, ss_read_matrix(s, "/pca/pc", 0, 0, &rows, &cols, &data, &e),
          BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, path) && strstr(e.msg, "/pca/pc") &&
                    strstr(e.msg, "'pca' stage"));
    bf_err_clear(&e);
    TH_EQ(t, ss_read_strings(s, "/euler/angles", &n, &strs, &e),
          BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "/euler/angles") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_read_matrix(s, "/euler/dof_names", 0, 0, &rows, &cols, &data,
                            &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "string dataset") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_read_matrix(s, "/euler", 0, 0, &rows, &cols, &data, &e),
          BF_EX_DATAERR);
    bf_err_clear(&e);
    char *str;
    TH_EQ(t, ss_read_attr_string(s, "/euler", "nope", &str, &e),
          BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, "'nope'") != NULL);
    bf_err_clear(&e);
    double x;
    TH_EQ(t, ss_read_attr_double(s, "/euler/angles", "units", &x, &e),
          BF_EX_DATAERR);
    bf_err_clear(&e);
    long long *iv;
    TH_EQ(t, ss_read_ints(s, "/euler/time", &n, &iv, &e), BF_EX_DATAERR);
    bf_err_clear(&e);
    /* Writing into a read-only session is refused. */
    TH_EQ(t, ss_write_vector(s, "/euler/x", 1, &x, "1", &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    ss_close(s);

    /* Writes outside the stage's group, bad names, missing units. */
    long before = file_size(path);
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    double v[3] = {1, 2, 3};
    TH_EQ(t, ss_write_vector(s, "/euler/angles", 3, v, "rad", &e),
          BF_EX_SOFTWARE);
    TH_CHECK(t, strstr(e.msg, "/euler/angles") && strstr(e.msg, "/pca/"));
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pcax/a", 3, v, "1", &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pca", 3, v, "1", &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pca/../euler/x", 3, v, "1", &e),
          BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pca//x", 3, v, "1", &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pca/x", 3, v, NULL, &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_attr_string(s, "/euler", "a", "b", &e), BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_attr_string(s, "/pca/missing", "a", "b", &e),
          BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pca/x", 3, v, "1", &e), 0);
    TH_EQ(t, ss_write_vector(s, "/pca/x", 3, v, "1", &e), BF_EX_SOFTWARE);
    TH_CHECK(t, strstr(e.msg, "already written") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_write_vector(s, "/pca/y", 2, v, "1", &e), 0);
    TH_EQ(t, ss_attach_scale(s, "/pca/x", 0, "/pca/y", "y", &e),
          BF_EX_SOFTWARE); /* length mismatch */
    TH_CHECK(t, strstr(e.msg, "/pca/y") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_attach_scale(s, "/pca/x", 0, "/euler/time", "t", &e),
          BF_EX_SOFTWARE);
    bf_err_clear(&e);
    /* Reads see the old file: the stage's new data is not there. */
    TH_EQ(t, ss_exists(s, "/pca/x"), 0);
    TH_EQ(t, ss_exists(s, "/euler/time"), 1);
    ss_close(s);
    TH_EQ(t, file_size(path), before);
    TH_EQ(t, count_temps(path), 0);

    bf_err_clear(&e);
    TH_EQ(t, ss_begin(path, "a/b", SS_CREATE_NO, 0, &s, &e), BF_EX_SOFTWARE);

    /* A newer schema_version, a foreign HDF5 file, a truncated file. */
    char newer[512];
    fresh(newer, sizeof newer, "err_newer.h5");
    bf_err_clear(&e);
    TH_EQ(t, write_euler(newer, 4, 0, &e), 0);
    hid_t fid = raw_open(newer, H5F_ACC_RDWR);
    hid_t root = H5Gopen2(fid, "/", H5P_DEFAULT), sp = H5Screate(H5S_SCALAR);
    H5Adelete(root, "schema_version");
    hid_t a = H5Acreate2(root, "schema_version", H5T_STD_I32LE, sp,
                         H5P_DEFAULT, H5P_DEFAULT);
    int sv = 99;
    H5Awrite(a, H5T_NATIVE_INT, &sv);
    H5Aclose(a);
    H5Sclose(sp);
    H5Gclose(root);
    H5Fclose(fid);
    TH_EQ(t, ss_open_read(newer, &s, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, newer) && strstr(e.msg, "schema_version 99") &&
                    strstr(e.msg, "newer"));
    bf_err_clear(&e);
    TH_EQ(t, ss_begin(newer, "pca", SS_CREATE_NO, 0, &s, &e), BF_EX_DATAERR);

    fresh(bad, sizeof bad, "err_foreign.h5");
    fid = H5Fcreate(bad, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(fid);
    bf_err_clear(&e);
    TH_EQ(t, ss_open_read(bad, &s, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "schema_version") != NULL);

    size_t nb;
    char *bytes = slurp(path, &nb);
    fresh(bad, sizeof bad, "err_trunc.h5");
    f = fopen(bad, "wb");
    fwrite(bytes, 1, nb / 2, f);
    fclose(f);
    free(bytes);
    bf_err_clear(&e);
    int rc = ss_open_read(bad, &s, &e);
    if (rc == 0) { /* superblock may survive: then the data must not */
        size_t r2, c2;
        rc = ss_read_matrix(s, "/euler/angles", 0, 0, &r2, &c2, &data, &e);
        free(data);
        ss_close(s);
    }
    TH_CHECK(t, rc == BF_EX_DATAERR || rc == BF_EX_IOERR ||
                    rc == BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, bad) != NULL);
}

/* ---- atomicity -------------------------------------------------------- */

/* A stage that fails (ss_close without commit) changes nothing. */
static void test_failed_stage(th_state *t)
{
    char path[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(path, sizeof path, "fail.h5");
    TH_EQ(t, write_euler(path, 100, 0, &e), 0);
    TH_EQ(t, write_pca(path, 4, 5, 1.0, &e), 0);
    size_t n;
    char *before = slurp(path, &n);
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    TH_EQ(t, count_temps(path), 1);
    double *big = noise(200000, 1);
    TH_EQ(t, ss_write_vector(s, "/pca/big", 200000, big, "1", &e), 0);
    ss_close(s);
    free(big);
    TH_CHECK(t, same_bytes(before, n, path));
    TH_EQ(t, count_temps(path), 0);
    free(before);

    /* A creator killed between link(2) and unlink(2) leaves a second link
     * to the session under a temp name: the next writer removes it. */
    char extra[600];
    snprintf(extra, sizeof extra, "%.*s/.fail.h5.00beef.tmp",
             (int)(strrchr(path, '/') - path), path);
    TH_EQ(t, link(path, extra), 0);
    TH_EQ(t, count_temps(path), 1);
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    ss_close(s);
    TH_EQ(t, count_temps(path), 0);
    TH_CHECK(t, file_size(path) > 0);

    /* A failed creating transaction leaves no file at all. */
    char p2[512];
    fresh(p2, sizeof p2, "fail_new.h5");
    TH_EQ(t, ss_begin(p2, "xsens", SS_CREATE_YES, 0, &s, &e), 0);
    TH_EQ(t, ss_write_vector(s, "/xsens/t", 1, &(double){1}, "s", &e), 0);
    ss_close(s);
    TH_EQ(t, file_size(p2), -1);
    TH_EQ(t, count_temps(p2), 0);
}

/* Kill a writer with SIGKILL at many instants: before its rename the old
 * file must be byte-identical; at any instant the file must be a complete
 * commit. */
static void test_sigkill(th_state *t)
{
    char path[512];
    bf_err e;
    bf_err_clear(&e);
    fresh(path, sizeof path, "kill.h5");
    TH_EQ(t, write_euler(path, 100, 0, &e), 0);
    TH_EQ(t, write_pca(path, 4, 5, 0.0, &e), 0);
    size_t n;
    char *before = slurp(path, &n);

    /* (a) killed in the middle of writing a large dataset. */
    for (int round = 0; round < 3; round++) {
        int pfd[2];
        TH_CHECK(t, pipe(pfd) == 0);
        pid_t pid = fork();
        if (pid == 0) {
            ss_file *s;
            bf_err ce;
            bf_err_clear(&ce);
            close(pfd[0]);
            if (ss_begin(path, "pca", SS_CREATE_NO, 5, &s, &ce))
                _exit(3);
            double *big = noise(400000, 7);
            for (int k = 0;; k++) {
                char name[64];
                snprintf(name, sizeof name, "/pca/big%d", k);
                if (k == 1 && write(pfd[1], "x", 1) != 1)
                    _exit(4);
                if (ss_write_vector(s, name, 400000, big, "1", &ce))
                    _exit(5);
            }
        }
        close(pfd[1]);
        char c;
        TH_EQ(t, read(pfd[0], &c, 1), 1);
        struct timespec ts = {0, 1000000L * round * 7};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        int st;
        waitpid(pid, &st, 0);
        close(pfd[0]);
        TH_CHECK(t, WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
        TH_CHECK(t, same_bytes(before, n, path));
        TH_EQ(t, count_temps(path), 1); /* left behind by the victim */
        ss_file *s;
        TH_EQ(t, ss_open_read(path, &s, &e), 0);
        double x = -1;
        TH_EQ(t, ss_read_attr_double(s, "/pca", "value", &x, &e), 0);
        TH_NEAR(t, x, 0.0, 0);
        ss_close(s);
    }
    /* The next writer removes the dead writer's file. */
    ss_file *s;
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    TH_EQ(t, count_temps(path), 1); /* its own */
    ss_close(s);
    TH_EQ(t, count_temps(path), 0);
    free(before);

    /* (b) a writer committing versions 1, 2, 3, ... in a loop is killed at
     * arbitrary instants (including inside ss_commit): the session always
     * holds one complete version. */
    int last = 0;
    for (int round = 0; round < 6; round++) {
        pid_t pid = fork();
        if (pid == 0) {
            for (int k = last + 1;; k++) {
                bf_err ce;
                bf_err_clear(&ce);
                if (write_pca(path, 50, 400, (double)k, &ce))
                    _exit(3);
            }
        }
        struct timespec ts = {0, 3000000L + 9000000L * round};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        int st;
        waitpid(pid, &st, 0);
        TH_CHECK(t, WIFSIGNALED(st));
        TH_EQ(t, ss_open_read(path, &s, &e), 0);
        if (e.code) {
            fprintf(stderr, "%s\n", e.msg);
            return;
        }
        double v = -1, *d = NULL;
        size_t r, c;
        TH_EQ(t, ss_read_attr_double(s, "/pca", "value", &v, &e), 0);
        int consistent = 1;
        if (ss_read_matrix(s, "/pca/pc", 0, 0, &r, &c, &d, &e) == 0) {
            for (size_t i = 0; i < r * c; i++)
                consistent &= d[i] == v;
            consistent &= r * c == 50 * 400 || v == 0;
        }
        TH_CHECK(t, consistent && v >= last);
        last = (int)v;
        free(d);
        ss_close(s);
        TH_CHECK(t, euler_scales_ok(path));
    }
    bf_err_clear(&e);
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    ss_close(s);
    TH_EQ(t, count_temps(path), 0);
}

/* A write error (file size limit standing in for a full disk) fails the
 * stage with an I/O error and changes nothing. */
static void test_write_error(th_state *t)
{
    char path[512];
    bf_err e;
    bf_err_clear(&e);
    fresh(path, sizeof path, "full.h5");
    TH_EQ(t, write_euler(path, 100, 0, &e), 0);
    size_t n;
    char *before = slurp(path, &n);
    int pfd[2];
    TH_CHECK(t, pipe(pfd) == 0);
    pid_t pid = fork();
    if (pid == 0) {
        ss_file *s;
        bf_err ce;
        bf_err_clear(&ce);
        close(pfd[0]);
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {(rlim_t)n + (1u << 20), (rlim_t)n + (1u << 20)};
        setrlimit(RLIMIT_FSIZE, &rl);
        int rc = ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &ce);
        double *big = noise(1000000, 3); /* 8 MB, incompressible */
        if (!rc)
            rc = ss_write_vector(s, "/pca/big", 1000000, big, "1", &ce);
        if (!rc)
            rc = ss_commit(s, "pca", &ce);
        ss_close(s);
        free(big);
        if (write(pfd[1], ce.msg, strlen(ce.msg) + 1) < 0)
            _exit(99);
        _exit(rc);
    }
    close(pfd[1]);
    char msg[2048] = "";
    ssize_t k = read(pfd[0], msg, sizeof msg - 1);
    (void)k;
    close(pfd[0]);
    int st;
    waitpid(pid, &st, 0);
    TH_CHECK(t, WIFEXITED(st) && WEXITSTATUS(st) == BF_EX_IOERR);
    TH_CHECK(t, strstr(msg, path) != NULL);
    if (!strstr(msg, "File too large"))
        fprintf(stderr, "     write-error message: %s\n", msg);
    TH_CHECK(t, strstr(msg, "File too large") != NULL);
    TH_CHECK(t, same_bytes(before, n, path));
    TH_EQ(t, count_temps(path), 0);
    TH_CHECK(t, euler_scales_ok(path));
    free(before);
}

/* ---- reruns ----------------------------------------------------------- */

static void test_reruns(th_state *t)
{
    char path[512], twin[512];
    bf_err e;
    bf_err_clear(&e);
    setenv("SOURCE_DATE_EPOCH", "1714564800", 1);
    fresh(path, sizeof path, "rerun.h5");
    fresh(twin, sizeof twin, "rerun_twin.h5");
    TH_EQ(t, write_euler(path, 2000, 0, &e), 0);
    TH_EQ(t, write_euler(twin, 2000, 0, &e), 0);
    long size[21];
    for (int k = 1; k <= 20; k++) {
        TH_EQ(t, write_pca(path, 45, 2000, 0.5, &e), 0);
        size[k] = file_size(path);
    }
    /* Rerunning the pca stage replaces /pca: only the history (one
     * 16-byte reference + one ~50-byte line in the global heap per run)
     * may grow. */
    long per_run = (size[20] - size[2]) / 18;
    printf("rerun: sizes %ld (1) %ld (2) %ld (20) bytes, %ld per run\n",
           size[1], size[2], size[20], per_run);
    TH_CHECK(t, size[20] - size[1] <= 19 * 96);
    TH_CHECK(t, size[1] < 45 * 2000 * 8 / 2 + 100000);
    /* Identical content gives identical bytes. */
    TH_EQ(t, write_pca(twin, 45, 2000, 0.5, &e), 0);
    size_t na;
    char *a = slurp(twin, &na);
    fresh(twin, sizeof twin, "rerun_twin2.h5");
    TH_EQ(t, write_euler(twin, 2000, 0, &e), 0);
    TH_EQ(t, write_pca(twin, 45, 2000, 0.5, &e), 0);
    TH_CHECK(t, same_bytes(a, na, twin));
    free(a);
    /* ... also for a copied group (euler copied twice by pca reruns). */
    char p3[512], p4[512];
    fresh(p3, sizeof p3, "rerun_c1.h5");
    fresh(p4, sizeof p4, "rerun_c2.h5");
    for (int k = 0; k < 2; k++) {
        const char *p = k ? p4 : p3;
        TH_EQ(t, write_euler(p, 50, 1, &e), 0);
        TH_EQ(t, write_pca(p, 3, 3, 1, &e), 0);
        TH_EQ(t, write_pca(p, 3, 3, 2, &e), 0);
    }
    a = slurp(p3, &na);
    TH_CHECK(t, same_bytes(a, na, p4));
    free(a);

    /* The history keeps the last SS_HISTORY_MAX lines. */
    hid_t fid = raw_open(path, H5F_ACC_RDWR);
    hid_t root = H5Gopen2(fid, "/", H5P_DEFAULT);
    hsize_t nl = SS_HISTORY_MAX + 100;
    char **lines = malloc(nl * sizeof *lines);
    for (hsize_t i = 0; i < nl; i++) {
        lines[i] = malloc(32);
        snprintf(lines[i], 32, "line %d", (int)i);
    }
    hid_t ty = H5Tcopy(H5T_C_S1);
    H5Tset_size(ty, H5T_VARIABLE);
    H5Tset_cset(ty, H5T_CSET_UTF8);
    hid_t sp = H5Screate_simple(1, &nl, NULL);
    H5Adelete(root, "history");
    hid_t at = H5Acreate2(root, "history", ty, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(at, ty, lines);
    H5Aclose(at);
    H5Sclose(sp);
    H5Tclose(ty);
    H5Gclose(root);
    H5Fclose(fid);
    for (hsize_t i = 0; i < nl; i++)
        free(lines[i]);
    free(lines);
    TH_EQ(t, write_pca(path, 2, 2, 0.5, &e), 0);
    ss_file *s;
    char *h;
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_read_attr_string(s, "/", "history", &h, &e), 0);
    int count = 1;
    for (char *p = h; p && *p; p++)
        count += *p == '\n';
    TH_EQ(t, count, SS_HISTORY_MAX);
    TH_CHECK(t, h && !strncmp(h, "line 101\n", 9) &&
                    strstr(h, "line 599\n2024-05-01T12:00:00Z pca "));
    free(h);
    ss_close(s);
    unsetenv("SOURCE_DATE_EPOCH");
}


/* ---- in-place commits -------------------------------------------------- */

static long long root_int(const char *path, const char *name)
{
    hid_t f = raw_open(path, H5F_ACC_RDONLY);
    long long v = -1;
    if (f >= 0 && H5Aexists(f, name) > 0) {
        hid_t a = H5Aopen(f, name, H5P_DEFAULT);
        H5Aread(a, H5T_NATIVE_LLONG, &v);
        H5Aclose(a);
    }
    if (f >= 0)
        H5Fclose(f);
    H5Eclear2(H5E_DEFAULT);
    return v;
}

static int persists_free_space(const char *path)
{
    hid_t f = raw_open(path, H5F_ACC_RDONLY);
    hid_t p = f >= 0 ? H5Fget_create_plist(f) : H5I_INVALID_HID;
    H5F_fspace_strategy_t st;
    hbool_t persist = 0;
    hsize_t th;
    if (p < 0 || H5Pget_file_space_strategy(p, &st, &persist, &th) < 0)
        persist = 0;
    if (p >= 0)
        H5Pclose(p);
    if (f >= 0)
        H5Fclose(f);
    return persist;
}

/* Commits that copy the file and rewrite the stage's group in place keep
 * every other group intact, reuse the freed space (the file stays the
 * size of its content), and a rewrite every IN_PLACE_MAX commits drops the
 * variable-length strings HDF5 does not reclaim; a SIGKILL at any instant
 * leaves one complete version. */
static void test_in_place(th_state *t)
{
    char path[512];
    bf_err e;
    bf_err_clear(&e);
    setenv("BF_COMMIT", "copy", 1);
    fresh(path, sizeof path, "inplace.h5");
    TH_EQ(t, write_euler(path, 2000, 0, &e), 0);
    long size[41], most = 0, least = 1L << 40;
    int cycled = 0;
    for (int k = 1; k <= 40; k++) {
        TH_EQ(t, write_pca(path, 45, 2000, (double)k, &e), 0);
        size[k] = file_size(path);
        long long c = root_int(path, "in_place_commits");
        if (k > 2) {
            most = size[k] > most ? size[k] : most;
            least = size[k] < least ? size[k] : least;
        }
        cycled += c == -1; /* a rewrite: the counter is gone */
    }
    printf("in place: sizes %ld (1) %ld (2), %ld..%ld (3..40) bytes, %d "
           "rewrites\n", size[1], size[2], least, most, cycled);
    /* the pca group (720 kB raw) is rewritten 40 times: the file keeps
     * its size, up to the strings of 16 commits */
    TH_CHECK(t, most - size[2] <= 16 * 8192);
    TH_CHECK(t, cycled >= 2 && cycled <= 4);
    TH_CHECK(t, size[2] < 2 * size[1]);
    TH_CHECK(t, euler_scales_ok(path));
    ss_file *s;
    double v = 0, *d = NULL;
    size_t r, c;
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_read_attr_double(s, "/pca", "value", &v, &e), 0);
    TH_NEAR(t, v, 40, 0);
    TH_EQ(t, ss_read_matrix(s, "/euler/angles", 3, 2000, &r, &c, &d, &e), 0);
    TH_NEAR(t, d ? d[5999] : 0, 0.001 * 5999, 0);
    free(d);
    char *h = NULL;
    TH_EQ(t, ss_read_attr_string(s, "/", "history", &h, &e), 0);
    int lines = 1;
    for (char *q = h; q && *q; q++)
        lines += *q == '\n';
    TH_EQ(t, lines, 41);
    free(h);
    ss_close(s);
    TH_CHECK(t, persists_free_space(path));

    /* killed at arbitrary instants of copying and committing */
    int last = 40;
    for (int round = 0; round < 4; round++) {
        pid_t pid = fork();
        if (pid == 0) {
            for (int k = last + 1;; k++) {
                bf_err ce;
                bf_err_clear(&ce);
                if (write_pca(path, 45, 2000, (double)k, &ce))
                    _exit(3);
            }
        }
        struct timespec ts = {0, 2000000L + 7000000L * round};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        int st;
        waitpid(pid, &st, 0);
        TH_CHECK(t, WIFSIGNALED(st));
        TH_EQ(t, ss_open_read(path, &s, &e), 0);
        v = -1;
        TH_EQ(t, ss_read_attr_double(s, "/pca", "value", &v, &e), 0);
        int consistent = 1;
        if (ss_read_matrix(s, "/pca/pc", 45, 2000, &r, &c, &d, &e) == 0)
            for (size_t i = 0; i < r * c; i++)
                consistent &= d[i] == v;
        else
            consistent = 0;
        free(d);
        d = NULL;
        ss_close(s);
        TH_CHECK(t, consistent && v >= last);
        last = (int)v;
        TH_CHECK(t, euler_scales_ok(path));
    }
    unsetenv("BF_COMMIT");
}

/* A session written by an older bodyflight (HDF5 1.8 format, free space
 * not tracked) is rewritten by its next commit, into the 1.10 format with
 * persistent free-space tracking; the content is kept. */
static void test_convert_old(th_state *t)
{
    char path[512];
    bf_err e;
    bf_err_clear(&e);
    fresh(path, sizeof path, "old18.h5");
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18);
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    int one = 1;
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, "schema_version", H5T_STD_I32LE, sp, H5P_DEFAULT,
                         H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT, &one);
    H5Aclose(a);
    hsize_t n = 5;
    hid_t sp1 = H5Screate_simple(1, &n, NULL);
    hid_t g = H5Gcreate2(f, "/xsens", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t d = H5Dcreate2(g, "time", H5T_IEEE_F64LE, sp1, H5P_DEFAULT,
                         H5P_DEFAULT, H5P_DEFAULT);
    double tv[5] = {0, 1, 2, 3, 4};
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, tv);
    H5Dclose(d);
    H5Gclose(g);
    H5Sclose(sp1);
    H5Sclose(sp);
    H5Fclose(f);
    TH_CHECK(t, !persists_free_space(path));
    setenv("BF_COMMIT", "copy", 1); /* asks for in place: not possible */
    TH_EQ(t, write_pca(path, 2, 2, 1.0, &e), 0);
    unsetenv("BF_COMMIT");
    TH_CHECK(t, persists_free_space(path));
    TH_EQ(t, root_int(path, "in_place_commits"), -1);
    ss_file *s;
    double *v = NULL;
    size_t r, c;
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_read_matrix(s, "/xsens/time", 5, 1, &r, &c, &v, &e), 0);
    TH_NEAR(t, v ? v[4] : 0, 4, 0);
    free(v);
    ss_close(s);
}

/* Streamed datasets: rows across many chunks (and a final partial one)
 * read back exactly, packed ones as their values; a short stream gets
 * chunks of its own length; a stream left open refuses the commit. */
static void test_streams(th_state *t)
{
    char path[512];
    bf_err e;
    bf_err_clear(&e);
    fresh(path, sizeof path, "stream.h5");
    ss_file *s;
    TH_EQ(t, ss_begin(path, "xsens", SS_CREATE_YES, 0, &s, &e), 0);
    size_t rd[2] = {23, 4};
    ss_stream *q, *x, *n, *o, *dup;
    TH_EQ(t, ss_stream_begin(s, "/xsens/q", SS_I32, 2, rd, 6, "1", &q, &e), 0);
    TH_EQ(t, ss_stream_begin(s, "/xsens/x", SS_F64, 0, NULL, -1, "s", &x, &e),
          0);
    TH_EQ(t, ss_stream_begin(s, "/xsens/n", SS_I64, 0, NULL, -1, "1", &n, &e),
          0);
    TH_EQ(t, ss_stream_begin(s, "/xsens/o", SS_U8, 1, rd, -1, "1", &o, &e), 0);
    TH_EQ(t, ss_stream_begin(s, "/xsens/q", SS_I32, 2, rd, 6, "1", &dup, &e),
          BF_EX_SOFTWARE);
    bf_err_clear(&e);
    const size_t N = 5000; /* 7 chunks of 712 rows and a partial one */
    uint64_t rng = 99;
    int32_t row[92];
    long long sum = 0;
    for (size_t i = 0; i < N; i++) {
        for (int k = 0; k < 92; k++) {
            row[k] = (int32_t)(rng_next(&rng) % 2000001) - 1000000;
            sum += row[k];
        }
        double xv = (double)i / 240;
        long long nv = (long long)i * 1000003LL;
        TH_CHECK(t, ss_stream_append(q, row, 1, &e) == 0 &&
                        ss_stream_append(x, &xv, 1, &e) == 0 &&
                        ss_stream_append(n, &nv, 1, &e) == 0);
    }
    unsigned char few[3 * 23] = {1, 2, 3};
    TH_EQ(t, ss_stream_append(o, few, 3, &e), 0);
    TH_EQ(t, ss_stream_rows(q), N);
    TH_EQ(t, ss_commit(s, "test", &e), BF_EX_SOFTWARE); /* still open */
    TH_CHECK(t, strstr(e.msg, "not ended") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, ss_stream_end(q, &e), 0);
    TH_EQ(t, ss_stream_end(x, &e), 0);
    TH_EQ(t, ss_stream_end(n, &e), 0);
    TH_EQ(t, ss_stream_end(o, &e), 0);
    ss_prov p = {"xsens2h5", BF_VERSION, "{}\n", 0, NULL, NULL};
    TH_EQ(t, ss_provenance(s, &p, &e), 0);
    TH_EQ(t, ss_commit(s, "test", &e), 0);
    ss_close(s);
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    int rank;
    size_t dims[3];
    double *v = NULL;
    TH_EQ(t, ss_read(s, "/xsens/q", &rank, dims, &v, &e), 0);
    TH_CHECK(t, rank == 3 && dims[0] == N && dims[1] == 23 && dims[2] == 4);
    double vs = 0;
    int exact = 1;
    rng = 99;
    for (size_t i = 0; v && i < N * 92; i++) {
        int32_t m = (int32_t)(rng_next(&rng) % 2000001) - 1000000;
        double want = (double)m / 1e6;
        exact &= memcmp(&want, &v[i], sizeof want) == 0;
        vs += v[i];
    }
    TH_CHECK(t, exact); /* m / 10^6, the correctly rounded value */
    TH_NEAR(t, vs, (double)sum / 1e6, 1e-6);
    free(v);
    long long *iv = NULL;
    size_t ni = 0;
    TH_EQ(t, ss_read_ints(s, "/xsens/n", &ni, &iv, &e), 0);
    TH_CHECK(t, ni == N && iv && iv[N - 1] == (long long)(N - 1) * 1000003LL);
    free(iv);
    TH_EQ(t, ss_read(s, "/xsens/o", &rank, dims, &v, &e), 0);
    TH_CHECK(t, dims[0] == 3 && v && v[0] == 1 && v[2] == 3 && v[68] == 0);
    free(v);
    ss_close(s);
    /* the short stream is chunked to its 3 rows; q in 712-row chunks */
    hid_t f = raw_open(path, H5F_ACC_RDONLY);
    hsize_t ch[3] = {0, 0, 0};
    hid_t d = H5Dopen2(f, "/xsens/o", H5P_DEFAULT), pl = H5Dget_create_plist(d);
    H5Pget_chunk(pl, 3, ch);
    TH_EQ(t, ch[0], 3);
    H5Pclose(pl);
    H5Dclose(d);
    d = H5Dopen2(f, "/xsens/q", H5P_DEFAULT);
    pl = H5Dget_create_plist(d);
    H5Pget_chunk(pl, 3, ch);
    TH_EQ(t, ch[0], 712);
    TH_EQ(t, H5Pget_nfilters(pl), 2); /* shuffle, deflate: any HDF5 reads it */
    H5Pclose(pl);
    H5Dclose(d);
    H5Fclose(f);
}

/* Each locking method of lock.h (forced with BF_LOCK, as on a filesystem
 * where flock is unsupported) keeps a second writer out; readers share
 * with flock and fcntl locks and are kept out by a writer; a lock file
 * lets readers in, names its holder, is taken over from a writer that
 * died on this host, and not from another host. */
static pid_t spawn(const char *mode, const char *path, int fd);

static void test_lock_methods(th_state *t)
{
    char path[512], lf[600];
    bf_err e;
    ss_file *s, *r;
    int st;
    bf_err_clear(&e);
    TH_CHECK(t, lk_unsupported(ENOLCK) && lk_unsupported(EOPNOTSUPP) &&
                    lk_unsupported(ENOSYS) && !lk_unsupported(EWOULDBLOCK) &&
                    !lk_unsupported(EBADF));
    static const char *const m[3] = {"flock", "fcntl", "lockfile"};
    for (int k = 0; k < 3; k++) {
        setenv("BF_LOCK", m[k], 1);
        fresh(path, sizeof path, "lockm.h5");
        TH_EQ(t, write_euler(path, 10, 0, &e), 0);
        /* readers share */
        TH_EQ(t, ss_open_read(path, &r, &e), 0);
        TH_EQ(t, ss_open_read_wait(path, 0, &s, &e), 0);
        ss_close(s);
        ss_close(r);
        TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
        pid_t pid = spawn(k < 2 ? "busy" : "busy-writer", path, -1);
        waitpid(pid, &st, 0);
        TH_CHECK(t, WIFEXITED(st) && WEXITSTATUS(st) == 0);
        snprintf(lf, sizeof lf, "%.*s/.lockm.h5.lock",
                 (int)(strrchr(path, '/') - path), path);
        TH_EQ(t, access(lf, F_OK) == 0, k == 2);
        TH_EQ(t, ss_write_attr_double(s, "/pca", "value", 3, &e), 0);
        TH_EQ(t, ss_commit(s, "pca", &e), 0);
        ss_close(s);
        TH_EQ(t, access(lf, F_OK) == 0, 0); /* released */
        /* the commit happened */
        TH_EQ(t, ss_open_read(path, &r, &e), 0);
        TH_CHECK(t, ss_exists(r, "/pca") && ss_exists(r, "/euler/angles"));
        ss_close(r);
    }
    /* lock files left behind */
    char host[256] = "";
    gethostname(host, sizeof host - 1);
    pid_t dead = fork();
    if (dead == 0)
        _exit(0);
    waitpid(dead, &st, 0); /* a pid that no longer runs */
    FILE *f = fopen(lf, "w");
    fprintf(f, "%s %ld\n", host, (long)dead);
    fclose(f);
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    TH_EQ(t, ss_commit(s, "pca", &e), 0);
    ss_close(s);
    TH_EQ(t, access(lf, F_OK) == 0, 0);
    f = fopen(lf, "w");
    fprintf(f, "another-host.example 4242\n");
    fclose(f);
    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0.1, &s, &e), BF_EX_IOERR);
    TH_CHECK(t, strstr(e.msg, path) && strstr(e.msg, "another-host.example "
                                                     "pid") == NULL &&
                    strstr(e.msg, "another-host.example 4242") &&
                    strstr(e.msg, "remove the lock file"));
    ss_close(s);
    unlink(lf);
    unsetenv("BF_LOCK");
}

/* How many references to /euler/time or /euler/dof_names (forward, on
 * angles) and to /euler/angles (back, on the scales) h5dump, an
 * independent reader, finds. */
static int h5dump_scale_refs(const char *path)
{
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "{ h5dump -A -d /euler/angles %s; h5dump -A -d "
             "/euler/time -d /euler/dof_names %s; } 2>/dev/null | grep -o "
             "'DATASET [0-9]* \"/euler/[a-z_]*\"' | sort -u | wc -l", path,
             path);
    FILE *p = popen(cmd, "r");
    int hits = -1;
    if (p) {
        if (fscanf(p, "%d", &hits) != 1)
            hits = -1;
        pclose(p);
    }
    return hits;
}

/* Other stages' groups survive a commit with data, attributes and
 * dimension scales; rerunning a stage replaces only its group. */
static void test_copy_groups(th_state *t)
{
    char path[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(path, sizeof path, "copy.h5");
    TH_EQ(t, write_euler(path, 30000, 0, &e), 0); /* chunked, compressed */
    TH_CHECK(t, euler_scales_ok(path));
    uint64_t h1, h2;
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/angles", &h1, &e), 0);
    ss_close(s);
    TH_EQ(t, write_pca(path, 3, 3, 7, &e), 0);
    TH_EQ(t, write_pca(path, 3, 3, 8, &e), 0);
    TH_CHECK(t, euler_scales_ok(path));
    TH_EQ(t, h5dump_scale_refs(path), 3);
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/angles", &h2, &e), 0);
    TH_CHECK(t, h1 == h2);
    char *str;
    TH_EQ(t, ss_read_attr_string(s, "/euler/angles", "units", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "rad"));
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/euler", "inputs", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, "file:rec.mvnx 000000000000002a"));
    free(str);
    ss_close(s);
    /* Rerun euler with other values: pca kept, euler replaced. */
    TH_EQ(t, write_euler(path, 30000, 5, &e), 0);
    TH_CHECK(t, euler_scales_ok(path));
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    double v = 0, *d;
    size_t r, c;
    TH_EQ(t, ss_read_attr_double(s, "/pca", "value", &v, &e), 0);
    TH_NEAR(t, v, 8, 0);
    TH_EQ(t, ss_read_matrix(s, "/euler/angles", 3, 30000, &r, &c, &d, &e), 0);
    TH_NEAR(t, d ? d[0] : -1, 5.0, 0);
    TH_NEAR(t, d ? d[89999] : -1, 5 + 0.001 * 89999, 1e-12);
    free(d);
    ss_close(s);
}

/* ---- locking ---------------------------------------------------------- */

/* Lock tests run their second process as this program re-executed
 * ("child MODE PATH [FD]"), so that it shares no file descriptors or HDF5
 * state with the parent, as a real second stage would. */
static pid_t spawn(const char *mode, const char *path, int fd)
{
    pid_t pid = fork();
    if (pid == 0) {
        char fds[16];
        snprintf(fds, sizeof fds, "%d", fd);
        execl("/proc/self/exe", "test_session", "child", mode, path, fds,
              (char *)NULL);
        _exit(127);
    }
    return pid;
}

static int child_main(const char *mode, const char *path, int fd)
{
    ss_file *s = NULL;
    bf_err ce;
    int rc;
    bf_err_clear(&ce);
    if (!strcmp(mode, "busy")) {
        /* The session is locked by a writer: fail at once, naming it. */
        rc = ss_begin(path, "euler", SS_CREATE_NO, 0, &s, &ce);
        if (rc != BF_EX_IOERR || !strstr(ce.msg, path) ||
            !strstr(ce.msg, "locked"))
            return 1;
        bf_err_clear(&ce);
        rc = ss_open_read_wait(path, 0.05, &s, &ce);
        return rc == BF_EX_IOERR && strstr(ce.msg, path) ? 0 : 2;
    }
    if (!strcmp(mode, "wait")) {
        /* Wait for the writer, then see its commit. */
        if (write(fd, "x", 1) != 1)
            return 9;
        close(fd);
        rc = ss_begin(path, "euler", SS_CREATE_NO, 30, &s, &ce);
        double v = 0, one = 1;
        if (!rc)
            rc = ss_read_attr_double(s, "/pca", "value", &v, &ce);
        if (!rc && v != 2)
            rc = 7;
        if (!rc)
            rc = ss_write_vector(s, "/euler/angles", 1, &one, "rad", &ce);
        if (!rc)
            rc = ss_commit(s, "euler", &ce);
        ss_close(s);
        if (rc)
            fprintf(stderr, "child wait: %s\n", ce.msg);
        return rc;
    }
    if (!strcmp(mode, "busy-writer")) {
        /* another writer holds the session: fail at once, naming it; a
         * reader goes on (lock files: readers take no lock) */
        rc = ss_begin(path, "euler", SS_CREATE_NO, 0, &s, &ce);
        if (rc != BF_EX_IOERR || !strstr(ce.msg, path) ||
            !strstr(ce.msg, "locked"))
            return 1;
        fprintf(stderr, "%s\n", ce.msg);
        bf_err_clear(&ce);
        rc = ss_open_read_wait(path, 0.05, &s, &ce);
        ss_close(s);
        return rc == 0 ? 0 : 2;
    }
    if (!strcmp(mode, "create")) {
        rc = ss_begin(path, "xsens", SS_CREATE_YES, 0, &s, &ce);
        if (!rc)
            rc = ss_commit(s, "child", &ce);
        ss_close(s);
        if (rc)
            fprintf(stderr, "child create: %s\n", ce.msg);
        return rc;
    }
    return 100;
}

static void test_lock(th_state *t)
{
    char path[512];
    bf_err e;
    ss_file *s, *r;
    bf_err_clear(&e);
    fresh(path, sizeof path, "lock.h5");
    TH_EQ(t, write_euler(path, 10, 0, &e), 0);
    TH_EQ(t, write_pca(path, 2, 2, 1, &e), 0);

    /* Readers share. */
    TH_EQ(t, ss_open_read(path, &r, &e), 0);
    TH_EQ(t, ss_open_read_wait(path, 0, &s, &e), 0);
    ss_close(s);
    ss_close(r);

    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    /* A second writer (another process) fails at once, naming the file;
     * a reader too. */
    pid_t pid = spawn("busy", path, -1);
    int st;
    waitpid(pid, &st, 0);
    TH_CHECK(t, WIFEXITED(st) && WEXITSTATUS(st) == 0);
    /* A waiting writer gets the lock once this one commits, and sees the
     * new file (not the inode it first locked). */
    int pfd[2];
    TH_CHECK(t, pipe(pfd) == 0);
    pid = spawn("wait", path, pfd[1]);
    close(pfd[1]);
    char c;
    TH_EQ(t, read(pfd[0], &c, 1), 1);
    close(pfd[0]);
    struct timespec ts = {0, 100000000L}; /* let it block on the lock */
    nanosleep(&ts, NULL);
    TH_EQ(t, ss_write_attr_double(s, "/pca", "value", 2, &e), 0);
    TH_EQ(t, ss_commit(s, "pca", &e), 0);
    ss_close(s);
    waitpid(pid, &st, 0);
    TH_CHECK(t, WIFEXITED(st) && WEXITSTATUS(st) == 0);
    TH_EQ(t, ss_open_read(path, &r, &e), 0);
    double v = 0;
    size_t n, cols;
    double *d;
    TH_EQ(t, ss_read_attr_double(r, "/pca", "value", &v, &e), 0);
    TH_NEAR(t, v, 2, 0);
    TH_EQ(t, ss_read_matrix(r, "/euler/angles", 1, 1, &n, &cols, &d, &e), 0);
    free(d);
    ss_close(r);

    /* Two processes creating the same session: exactly one wins, the other
     * gets a clear error; the file is complete. */
    char p2[512];
    fresh(p2, sizeof p2, "lock_new.h5");
    TH_EQ(t, ss_begin(p2, "xsens", SS_CREATE_YES, 0, &s, &e), 0);
    pid = spawn("create", p2, -1);
    waitpid(pid, &st, 0);
    TH_CHECK(t, WIFEXITED(st) && WEXITSTATUS(st) == 0);
    TH_EQ(t, ss_commit(s, "parent", &e), BF_EX_CANTCREAT);
    TH_CHECK(t, strstr(e.msg, p2) && strstr(e.msg, "another program"));
    ss_close(s);
    TH_EQ(t, count_temps(p2), 0);
    bf_err_clear(&e);
    TH_EQ(t, ss_open_read(p2, &r, &e), 0);
    char *h = NULL;
    TH_EQ(t, ss_read_attr_string(r, "/", "history", &h, &e), 0);
    TH_CHECK(t, h && strstr(h, " child"));
    free(h);
    ss_close(r);
}

/* ---- hashing and provenance ------------------------------------------- */

static void test_hash(th_state *t)
{
    char p1[512], p2[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(p1, sizeof p1, "hash1.h5");
    fresh(p2, sizeof p2, "hash2.h5");
    size_t rows = 45, cols = 8000, nv = rows * cols; /* 3 hash blocks */
    double *m = noise(nv, 5);
    TH_EQ(t, ss_begin(p1, "euler", SS_CREATE_YES, 0, &s, &e), 0);
    TH_EQ(t, ss_write_matrix(s, "/euler/angles", rows, cols, m, "rad", &e), 0);
    TH_EQ(t, ss_write_matrix(s, "/euler/flat", 1, nv, m, "rad", &e), 0);
    TH_EQ(t, ss_write_matrix(s, "/euler/t", 6, 1, m, "rad", &e), 0);
    TH_EQ(t, ss_write_matrix(s, "/euler/t2", 2, 3, m, "rad", &e), 0);
    long long iv[6] = {1, 2, 3, 4, 5, 6};
    double dv[6] = {1, 2, 3, 4, 5, 6};
    TH_EQ(t, ss_write_ints(s, "/euler/i", 6, iv, &e), 0);
    TH_EQ(t, ss_write_vector(s, "/euler/d", 6, dv, "1", &e), 0);
    TH_EQ(t, ss_write_strings(s, "/euler/names", 3, DOFS3, &e), 0);
    TH_EQ(t, ss_commit(s, "", &e), 0);
    ss_close(s);
    m[nv - 1] += 1e-12;
    TH_EQ(t, ss_begin(p2, "euler", SS_CREATE_YES, 0, &s, &e), 0);
    TH_EQ(t, ss_write_matrix(s, "/euler/angles", rows, cols, m, "rad", &e), 0);
    TH_EQ(t, ss_commit(s, "", &e), 0);
    ss_close(s);
    m[nv - 1] -= 1e-12;

    /* The documented hash: xxh3 of class, rank, dims, LE values. */
    XXH3_state_t *st = XXH3_createState();
    XXH3_64bits_reset(st);
    uint64_t hdr[4] = {H5T_FLOAT, 2, rows, cols};
    XXH3_64bits_update(st, hdr, sizeof hdr);
    XXH3_64bits_update(st, m, nv * sizeof *m);
    uint64_t want = XXH3_64bits_digest(st);
    XXH3_freeState(st);

    uint64_t ha, hb, hf, ht, ht2, hi, hd, hn, hx;
    TH_EQ(t, ss_open_read(p1, &s, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/angles", &ha, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/flat", &hf, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/t", &ht, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/t2", &ht2, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/i", &hi, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/d", &hd, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/names", &hn, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/none", &hx, &e), BF_EX_NOINPUT);
    ss_close(s);
    TH_CHECK(t, ha == want);
    TH_CHECK(t, ha != hf);  /* same data, other shape */
    TH_CHECK(t, ht != ht2);
    TH_CHECK(t, hi != hd);  /* same values, other class */
    TH_CHECK(t, hn != 0 && hn != hi);
    TH_EQ(t, ss_open_read(p2, &s, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/angles", &hb, &e), 0);
    ss_close(s);
    TH_CHECK(t, ha != hb);  /* one value changed by 1e-12 */

    uint64_t fh;
    size_t n;
    char *bytes = slurp(p1, &n);
    TH_EQ(t, ss_hash_file(p1, &fh, &e), 0);
    TH_CHECK(t, fh == XXH3_64bits(bytes, n));
    TH_CHECK(t, ss_hash_bytes(bytes, n) == fh);
    free(bytes);
    bf_err_clear(&e);
    TH_EQ(t, ss_hash_file("/nonexistent/x.mvnx", &fh, &e), BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, "/nonexistent/x.mvnx") != NULL);
    free(m);
}

static int up_to_date(const char *path, const ss_prov *p)
{
    ss_file *s;
    bf_err e;
    bf_err_clear(&e);
    if (ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e))
        return -1;
    int r = ss_up_to_date(s, p);
    ss_close(s);
    return r;
}

static void test_up_to_date(th_state *t)
{
    char path[512];
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    fresh(path, sizeof path, "prov.h5");
    TH_EQ(t, write_euler(path, 20, 0, &e), 0);
    uint64_t h[2];
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/angles", &h[0], &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/time", &h[1], &e), 0);
    ss_close(s);
    const char *in[2] = {"/euler/angles", "/euler/time"};
    ss_prov p = {"pca", BF_VERSION, "pca:\n  components: 8\n", 2, in, h};
    TH_EQ(t, up_to_date(path, &p), 0); /* never ran */

    /* A commit without provenance (no complete = 1) is not up to date. */
    TH_EQ(t, write_pca(path, 2, 2, 1, &e), 0);
    TH_EQ(t, up_to_date(path, &p), 0);

    TH_EQ(t, ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e), 0);
    TH_EQ(t, ss_write_vector(s, "/pca/x", 1, &(double){1}, "1", &e), 0);
    TH_EQ(t, ss_provenance(s, &p, &e), 0);
    TH_EQ(t, ss_commit(s, "pca", &e), 0);
    ss_close(s);
    TH_EQ(t, up_to_date(path, &p), 1);

    ss_prov q = p;
    q.config_yaml = "pca:\n  components: 9\n";
    TH_EQ(t, up_to_date(path, &q), 0);
    q = p; /* another release of the program */
    q.version = "0.0.1";
    TH_EQ(t, up_to_date(path, &q), 0);
    uint64_t h2[2] = {h[0], h[1] ^ 1};
    q = p;
    q.input_hashes = h2;
    TH_EQ(t, up_to_date(path, &q), 0);
    q = p;
    q.n_inputs = 1;
    TH_EQ(t, up_to_date(path, &q), 0);
    const char *in2[2] = {"/euler/time", "/euler/angles"};
    q = p;
    q.inputs = in2;
    TH_EQ(t, up_to_date(path, &q), 0);
    q = p;
    q.program = "sim";
    TH_EQ(t, up_to_date(path, &q), 0);

    /* Upstream rerun with different output makes pca stale. */
    TH_EQ(t, write_euler(path, 20, 1, &e), 0);
    TH_EQ(t, ss_open_read(path, &s, &e), 0);
    uint64_t h3[2];
    TH_EQ(t, ss_hash_dataset(s, "/euler/angles", &h3[0], &e), 0);
    TH_EQ(t, ss_hash_dataset(s, "/euler/time", &h3[1], &e), 0);
    char *str;
    TH_EQ(t, ss_read_attr_string(s, "/pca", "config_hash", &str, &e), 0);
    TH_CHECK(t, str && strlen(str) == 16 &&
                    strspn(str, "0123456789abcdef") == 16);
    free(str);
    TH_EQ(t, ss_read_attr_string(s, "/pca", "config", &str, &e), 0);
    TH_CHECK(t, str && !strcmp(str, p.config_yaml));
    free(str);
    double c = 0;
    TH_EQ(t, ss_read_attr_double(s, "/pca", "complete", &c, &e), 0);
    TH_NEAR(t, c, 1, 0);
    ss_close(s);
    TH_CHECK(t, h3[0] != h[0] && h3[1] == h[1]);
    TH_EQ(t, up_to_date(path, &p), 1); /* recorded hashes are the old ones */
    q = p;
    q.input_hashes = h3;
    TH_EQ(t, up_to_date(path, &q), 0);
}

/* "test_session bench FILE": time the transactions of a realistic
 * session (2 min at 240 Hz: N = 28800 frames) and print the figures. */
static int bench(const char *path)
{
    enum { N = 28800 };
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    unlink(path);
    double *q = malloc((size_t)N * 23 * 4 * sizeof *q);
    double *a = malloc((size_t)45 * N * sizeof *a);
    for (size_t i = 0; i < (size_t)N * 23 * 4; i++)
        q[i] = sin(1e-3 * (double)i);
    for (size_t i = 0; i < (size_t)45 * N; i++)
        a[i] = 0.3 * sin(2 * BF_PI * 0.7 * (double)(i % N) / 240.0 +
                         (double)(i / N));
    size_t d3[3] = {N, 23, 4};
    double t0 = bf_now();
    int rc = ss_begin(path, "xsens", SS_CREATE_YES, 0, &s, &e);
    if (!rc) rc = ss_write(s, "/xsens/orientation", 3, d3, q, "1", &e);
    d3[2] = 3;
    if (!rc) rc = ss_write(s, "/xsens/position", 3, d3, q, "m", &e);
    if (!rc) rc = ss_commit(s, "bench", &e);
    ss_close(s);
    double t1 = bf_now();
    if (!rc) rc = ss_begin(path, "euler", SS_CREATE_NO, 0, &s, &e);
    if (!rc) rc = ss_write_matrix(s, "/euler/angles", 45, N, a, "rad", &e);
    if (!rc) rc = ss_commit(s, "bench", &e);
    ss_close(s);
    double t2 = bf_now();
    uint64_t h = 0;
    size_t r, c;
    double *back = NULL;
    if (!rc) rc = ss_begin(path, "pca", SS_CREATE_NO, 0, &s, &e);
    double t3 = bf_now();
    if (!rc) rc = ss_read_matrix(s, "/euler/angles", 45, N, &r, &c, &back, &e);
    double t4 = bf_now();
    if (!rc) rc = ss_hash_dataset(s, "/euler/angles", &h, &e);
    double t5 = bf_now();
    if (!rc) rc = ss_write_matrix(s, "/pca/pc", 45, 45, a, "1", &e);
    if (!rc) rc = ss_commit(s, "bench", &e);
    ss_close(s);
    double t6 = bf_now();
    free(back);
    free(q);
    free(a);
    if (rc) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 1;
    }
    double raw = ((double)N * 23 * 7 + 45.0 * N) * 8 / 1e6;
    printf("session bench, N = %d frames (%.1f MB of doubles), file %.1f MB\n",
           N, raw, (double)file_size(path) / 1e6);
    printf("  create + write /xsens (%.1f MB):   %.3f s\n",
           (double)N * 23 * 7 * 8 / 1e6, t1 - t0);
    printf("  commit /euler 45 x N (%.1f MB):    %.3f s\n", 45.0 * N * 8 / 1e6,
           t2 - t1);
    printf("  begin pca (copy /xsens, /euler):   %.3f s\n", t3 - t2);
    printf("  read /euler/angles:                %.3f s\n", t4 - t3);
    printf("  hash /euler/angles:                %.3f s\n", t5 - t4);
    printf("  write /pca + commit:               %.3f s\n", t6 - t5);
    return 0;
}

/* ---- fixtures for tests/hostile_test.sh -------------------------------- */

/* FILE read-write with plain HDF5 (not session.c: these fixtures are
 * what another program, or damage, could leave). */
static hid_t raw_rw(const char *path)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = raw_open(path, H5F_ACC_RDWR);
    if (f < 0)
        fprintf(stderr, "%s: cannot open\n", path);
    return f;
}

static herr_t first_scale(hid_t did, unsigned dim, hid_t sid, void *data)
{
    (void)did;
    (void)dim;
    *(hid_t *)data = H5Dopen2(sid, ".", H5P_DEFAULT); /* our own handle */
    return 1;
}

/* Datasets that have the scale `sc` attached, and on which dimension:
 * collected by H5Ovisit so that --declare can detach and reattach them. */
typedef struct scale_users {
    hid_t f, sc;
    size_t n;
    char path[64][256];
    unsigned dim[64];
} scale_users;

static herr_t find_users(hid_t obj, const char *name, const H5O_info_t *info,
                         void *data)
{
    scale_users *u = data;
    if (info->type != H5O_TYPE_DATASET || u->n >= 64)
        return 0;
    hid_t d = H5Dopen2(obj, name, H5P_DEFAULT);
    if (d < 0)
        return 0;
    hid_t sp = H5Dget_space(d);
    int r = H5Sget_simple_extent_ndims(sp);
    H5Sclose(sp);
    for (int k = 0; k < r && u->n < 64; k++)
        if (H5DSis_attached(d, u->sc, (unsigned)k) > 0) {
            snprintf(u->path[u->n], sizeof u->path[0], "/%s", name);
            u->dim[u->n++] = (unsigned)k;
        }
    H5Dclose(d);
    return 0;
}

/* --declare FILE DSET D0 [D1 [D2]]: replace DSET by a dataset of the same
 * type class declaring that shape, with no data written (chunked,
 * allocated late: the file stays small whatever it declares), keeping
 * its units attribute. */
static int declare_main(int argc, char **argv)
{
    const char *path = argv[2], *dset = argv[3];
    int rank = argc - 4, rc = 1;
    hsize_t dims[3], chunk[3];
    for (int i = 0; i < rank; i++) {
        dims[i] = strtoull(argv[4 + i], NULL, 10);
        chunk[i] = dims[i] < 16 ? (dims[i] ? dims[i] : 1) : 16;
    }
    hid_t f = raw_rw(path), d = -1, t = -1, dcpl = -1, sp = -1, nd = -1;
    char units[64] = "";
    if (f < 0)
        return 1;
    d = H5Dopen2(f, dset, H5P_DEFAULT);
    if (d < 0)
        goto done;
    t = H5Dget_type(d);
    if (H5Aexists(d, "units") > 0) {
        char *v = NULL;
        hid_t a = H5Aopen(d, "units", H5P_DEFAULT), at = H5Aget_type(a);
        if (H5Tis_variable_str(at) > 0 && H5Aread(a, at, &v) >= 0 && v) {
            snprintf(units, sizeof units, "%s", v);
            H5free_memory(v);
        }
        H5Tclose(at);
        H5Aclose(a);
    }
    /* detach its dimension scales first, so that the scales' back
     * references stay valid: the file is intact but for the shape */
    hid_t osp = H5Dget_space(d);
    int orank = H5Sget_simple_extent_ndims(osp);
    H5Sclose(osp);
    for (int k = 0; k < orank; k++) {
        while (H5DSget_num_scales(d, (unsigned)k) > 0) {
            hid_t sc = -1;
            int idx = 0;
            if (H5DSiterate_scales(d, (unsigned)k, &idx, first_scale, &sc) < 0 ||
                sc < 0 || H5DSdetach_scale(d, sc, (unsigned)k) < 0) {
                if (sc >= 0)
                    H5Dclose(sc);
                goto done;
            }
            H5Dclose(sc);
        }
    }
    /* a dimension scale itself (time, names): detached from the datasets
     * that use it, reattached to the new one below */
    static scale_users users;
    memset(&users, 0, sizeof users);
    char scale_name[64] = "";
    int is_scale = H5DSis_scale(d) > 0;
    if (is_scale) {
        users.f = f;
        users.sc = d;
        H5DSget_scale_name(d, scale_name, sizeof scale_name);
        H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, find_users, &users);
        for (size_t i = 0; i < users.n; i++) {
            hid_t ud = H5Dopen2(f, users.path[i], H5P_DEFAULT);
            if (ud < 0 || H5DSdetach_scale(ud, d, users.dim[i]) < 0) {
                if (ud >= 0)
                    H5Dclose(ud);
                goto done;
            }
            H5Dclose(ud);
        }
    }
    H5Dclose(d);
    d = -1;
    if (H5Ldelete(f, dset, H5P_DEFAULT) < 0)
        goto done;
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, rank, chunk);
    H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_INCR);
    sp = H5Screate_simple(rank, dims, NULL);
    nd = H5Dcreate2(f, dset, t, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (nd < 0)
        goto done;
    if (is_scale) {
        if (H5DSset_scale(nd, scale_name[0] ? scale_name : NULL) < 0)
            goto done;
        for (size_t i = 0; i < users.n; i++) {
            hid_t ud = H5Dopen2(f, users.path[i], H5P_DEFAULT);
            herr_t r = ud >= 0 ? H5DSattach_scale(ud, nd, users.dim[i]) : -1;
            if (ud >= 0)
                H5Dclose(ud);
            if (r < 0)
                goto done;
        }
    }
    if (units[0]) {
        hid_t st = H5Tcopy(H5T_C_S1), ss = H5Screate(H5S_SCALAR);
        H5Tset_size(st, H5T_VARIABLE);
        const char *u = units;
        hid_t a = H5Acreate2(nd, "units", st, ss, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, st, &u);
        H5Aclose(a);
        H5Sclose(ss);
        H5Tclose(st);
    }
    rc = 0;
done:
    if (rc)
        fprintf(stderr, "--declare %s %s: failed\n", path, dset);
    if (nd >= 0)
        H5Dclose(nd);
    if (sp >= 0)
        H5Sclose(sp);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (t >= 0)
        H5Tclose(t);
    H5Fclose(f);
    return rc;
}

/* --poke FILE DSET INDEX VALUE: overwrite element INDEX (row-major) of a
 * numeric dataset with VALUE (nan, inf, -inf or a number). */
static int poke_main(char **argv)
{
    hid_t f = raw_rw(argv[2]);
    if (f < 0)
        return 1;
    hid_t d = H5Dopen2(f, argv[3], H5P_DEFAULT);
    hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
    int rc = 1;
    hssize_t n = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    hsize_t k = strtoull(argv[4], NULL, 10);
    if (n > 0 && (hssize_t)k < n) {
        double *buf = malloc((size_t)n * sizeof *buf);
        if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                    buf) >= 0) {
            buf[k] = strtod(argv[5], NULL);
            rc = H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                          H5P_DEFAULT, buf) < 0;
        }
        free(buf);
    }
    if (rc)
        fprintf(stderr, "--poke %s %s %s: failed\n", argv[2], argv[3],
                argv[4]);
    if (sp >= 0)
        H5Sclose(sp);
    if (d >= 0)
        H5Dclose(d);
    H5Fclose(f);
    return rc;
}

/* --user-meta FILE GROUP LEN: the metadata a user may add with h5py: on
 * GROUP a string attribute whose name is LEN characters ('a'..'z'
 * repeated) with value "kept", and under GROUP a chain of subgroups whose
 * path is LEN characters long or more, ending in a 1-D dataset "leaf".
 * Prints the attribute name and the dataset path. */
static int user_meta_main(char **argv)
{
    hid_t f = raw_rw(argv[2]);
    size_t len = strtoul(argv[4], NULL, 10);
    int rc = 1;
    if (f < 0 || len < 1)
        return 1;
    char *name = malloc(len + 1), *path = malloc(len + strlen(argv[3]) + 300);
    for (size_t i = 0; i < len; i++)
        name[i] = (char)('a' + i % 26);
    name[len] = '\0';
    hid_t g = H5Gopen2(f, argv[3], H5P_DEFAULT);
    hid_t st = H5Tcopy(H5T_C_S1), ss = H5Screate(H5S_SCALAR);
    H5Tset_size(st, H5T_VARIABLE);
    const char *v = "kept";
    hid_t a = g >= 0 ? H5Acreate2(g, name, st, ss, H5P_DEFAULT, H5P_DEFAULT)
                     : -1;
    if (a >= 0 && H5Awrite(a, st, &v) >= 0)
        rc = 0;
    if (a >= 0)
        H5Aclose(a);
    /* subgroups of 200-character names until the path reaches len */
    strcpy(path, argv[3]);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    while (strlen(path) < len) {
        size_t k = strlen(path);
        path[k] = '/';
        for (size_t i = 0; i < 200; i++)
            path[k + 1 + i] = (char)('A' + i % 26);
        path[k + 201] = '\0';
    }
    strcat(path, "/leaf");
    hsize_t dim = 3;
    double x[3] = {1, 2, 3};
    hid_t sp = H5Screate_simple(1, &dim, NULL);
    hid_t d = H5Dcreate2(f, path, H5T_IEEE_F64LE, sp, lcpl, H5P_DEFAULT,
                         H5P_DEFAULT);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                          H5P_DEFAULT, x) < 0)
        rc = 1;
    if (rc == 0)
        printf("%s\n%s\n", name, path);
    if (d >= 0)
        H5Dclose(d);
    H5Sclose(sp);
    H5Pclose(lcpl);
    H5Sclose(ss);
    H5Tclose(st);
    if (g >= 0)
        H5Gclose(g);
    H5Fclose(f);
    free(name);
    free(path);
    return rc;
}

/* "test_session bench-commit FILE MB": a session of MB megabytes (an
 * /xsens group holding that much incompressible data in 256 KiB chunks),
 * then commits of a small stage group on top of it, rewriting the file
 * (HDF5 object copies of every other group into a new file) and copying it
 * (a kernel-side copy, then the group rewritten in place); prints the
 * median of 3 commits of each and the file size after. */
static int bench_commit(const char *path, long mb)
{
    bf_err e;
    ss_file *s;
    bf_err_clear(&e);
    unlink(path);
    int rc = ss_begin(path, "xsens", SS_CREATE_YES, 0, &s, &e);
    double tv[4] = {0, 1, 2, 3};
    if (!rc) rc = ss_write_vector(s, "/xsens/time", 4, tv, "s", &e);
    if (!rc) rc = ss_commit(s, "bench", &e);
    ss_close(s);
    if (rc) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    /* the bulk: contiguous, uncompressed, written in 16 MiB slabs */
    hid_t f = raw_open(path, H5F_ACC_RDWR);
    hsize_t n = (hsize_t)mb * 1000000 / 8, slab = 2u << 20;
    hid_t fsp = H5Screate_simple(1, &n, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hsize_t chunk = 32768; /* 256 KiB chunks, as the session's datasets */
    H5Pset_chunk(dcpl, 1, &chunk);
    hid_t d = H5Dcreate2(f, "/xsens/bulk", H5T_IEEE_F64LE, fsp, H5P_DEFAULT,
                         dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    double *buf = malloc(slab * sizeof *buf);
    uint64_t x = 12345;
    for (hsize_t at = 0; at < n; at += slab) {
        hsize_t k = n - at < slab ? n - at : slab;
        for (hsize_t i = 0; i < k; i++)
            buf[i] = (double)(rng_next(&x) >> 11);
        hid_t msp = H5Screate_simple(1, &k, NULL);
        H5Sselect_hyperslab(fsp, H5S_SELECT_SET, &at, NULL, &k, NULL);
        H5Dwrite(d, H5T_NATIVE_DOUBLE, msp, fsp, H5P_DEFAULT, buf);
        H5Sclose(msp);
    }
    free(buf);
    H5Dclose(d);
    H5Sclose(fsp);
    H5Fclose(f);
    printf("commit on a %ld MB session (%ld bytes):", mb, file_size(path));
    static const char *const modes[2] = {"rewrite", "copy"};
    for (int m = 0; m < 2; m++) {
        setenv("BF_COMMIT", modes[m], 1);
        double tk[3];
        for (int k = 0; k < 3; k++) {
            double t0 = bf_now();
            if (write_pca(path, 45, 2000, (double)k, &e)) {
                fprintf(stderr, "%s\n", e.msg);
                return 1;
            }
            tk[k] = bf_now() - t0;
        }
        for (int i = 0; i < 3; i++) /* median */
            for (int j = i + 1; j < 3; j++)
                if (tk[j] < tk[i]) {
                    double w = tk[i];
                    tk[i] = tk[j];
                    tk[j] = w;
                }
        printf(" %s %.2f s%s", m ? "copy + in place" : "rewrite", tk[1],
               m ? "" : ",");
    }
    unsetenv("BF_COMMIT");
    printf(" (median of 3; file %ld bytes after)\n", file_size(path));
    unlink(path);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 5 && argc <= 7 && !strcmp(argv[1], "--declare"))
        return declare_main(argc, argv);
    if (argc == 6 && !strcmp(argv[1], "--poke"))
        return poke_main(argv);
    if (argc == 5 && !strcmp(argv[1], "--user-meta"))
        return user_meta_main(argv);
    if (argc == 4 && !strcmp(argv[1], "bench-commit"))
        return bench_commit(argv[2], atol(argv[3]));
    if (argc == 3 && !strcmp(argv[1], "bench"))
        return bench(argv[2]);
    if (argc == 5 && !strcmp(argv[1], "child"))
        return child_main(argv[2], argv[3], atoi(argv[4]));
    th_state t = TH_INIT("test_session");
    TH_RUN(&t, test_round_trip);
    TH_RUN(&t, test_series);
    TH_RUN(&t, test_errors);
    TH_RUN(&t, test_failed_stage);
    TH_RUN(&t, test_sigkill);
    TH_RUN(&t, test_write_error);
    TH_RUN(&t, test_reruns);
    TH_RUN(&t, test_in_place);
    TH_RUN(&t, test_convert_old);
    TH_RUN(&t, test_streams);
    TH_RUN(&t, test_copy_groups);
    TH_RUN(&t, test_lock);
    TH_RUN(&t, test_lock_methods);
    TH_RUN(&t, test_hash);
    TH_RUN(&t, test_up_to_date);
    return th_done(&t);
}
