/* test_lossless.c - xsens2h5 stores every number of the recording exactly
 * as the file prints it.
 *
 * The recording's text is scanned here independently of lib/mvnx.c (a
 * plain string scan of the motion frames, a digit-by-digit reading of each
 * token), the session is read with the HDF5 library alone, and every value
 * of every per-frame element is compared: a packed (int32) dataset must
 * hold the token's digits as an integer at the dataset's decimals
 * ("-0.146731" at 6 decimals is -146731; "1" is 1000000; "-0.000000" is
 * 0), a float64 dataset the double strtod gives for the token.  The counts
 * must agree too: nothing dropped, nothing extra.  On the two real sample
 * files, on a generated 20-second recording (synth, 4800 frames: many
 * chunks), and on copies of the v4 sample with numbers that are printed
 * with fewer decimals, more decimals (the dataset is widened) or with an
 * exponent (the dataset becomes float64).
 *
 * The stages come from BF_BIN (default build/bin). */
#include "harness.h"

#include <ctype.h>
#include <stdint.h>
#include <unistd.h>

#include <hdf5.h>

#define V4 "mvnx/upperbody_v4_60hz.mvnx"
#define V3 "mvnx/fullbody_v3_240hz_4frames.mvnx"

/* The per-frame elements and the dataset each is stored in, with how many
 * entities of a row are imported (segments: the 23 of the body model;
 * 0 = all). */
static const struct { const char *el, *ds; int keep_entities, comp; } F[] = {
    {"orientation", "orientation", 23, 4},
    {"position", "position", 23, 3},
    {"velocity", "velocity", 23, 3},
    {"acceleration", "acceleration", 23, 3},
    {"angularVelocity", "angular_velocity", 23, 3},
    {"angularAcceleration", "angular_acceleration", 23, 3},
    {"footContacts", "foot_contacts", 0, 1},
    {"sensorFreeAcceleration", "sensor_free_acceleration", 0, 3},
    {"sensorAcceleration", "sensor_acceleration", 0, 3},
    {"sensorAngularVelocity", "sensor_angular_velocity", 0, 3},
    {"sensorMagneticField", "sensor_magnetic_field", 0, 3},
    {"sensorOrientation", "sensor_orientation", 0, 4},
    {"jointAngle", "joint_angle", 0, 3},
    {"jointAngleXZY", "joint_angle_xzy", 0, 3},
    {"jointAngleErgo", "joint_angle_ergo", 0, 3},
    {"jointAngleErgoXZY", "joint_angle_ergo_xzy", 0, 3},
    {"centerOfMass", "center_of_mass", 0, 3},
};
#define NF ((int)(sizeof F / sizeof F[0]))

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)len + 1);
    *n = fread(s, 1, (size_t)len, f);
    fclose(f);
    s[*n] = '\0';
    return s;
}

static void spit(const char *path, const char *s, size_t n)
{
    FILE *f = fopen(path, "wb");
    fwrite(s, 1, n, f);
    fclose(f);
}

/* One stored dataset, read whole with HDF5. */
typedef struct stored {
    int present, is_int, decimals;
    size_t rows, cols; /* cols = values per frame */
    int32_t *i;
    double *d;
} stored;

static void stored_free(stored *s)
{
    free(s->i);
    free(s->d);
    memset(s, 0, sizeof *s);
}

static int read_stored(hid_t f, const char *name, stored *out)
{
    char path[128];
    snprintf(path, sizeof path, "/xsens/%s", name);
    memset(out, 0, sizeof *out);
    if (H5Lexists(f, path, H5P_DEFAULT) <= 0)
        return 0;
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT), sp = H5Dget_space(d);
    hid_t t = H5Dget_type(d);
    hsize_t dims[3] = {0, 1, 1};
    int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
    out->present = 1;
    out->rows = (size_t)dims[0];
    out->cols = 1;
    for (int k = 1; k < rank; k++)
        out->cols *= (size_t)dims[k];
    size_t n = out->rows * out->cols;
    out->is_int = H5Tget_class(t) == H5T_INTEGER;
    if (out->is_int) {
        out->i = malloc((n ? n : 1) * sizeof *out->i);
        H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->i);
        hid_t a = H5Aopen(d, "decimals", H5P_DEFAULT);
        out->decimals = -1;
        if (a >= 0) {
            H5Aread(a, H5T_NATIVE_INT, &out->decimals);
            H5Aclose(a);
        }
    } else {
        out->d = malloc((n ? n : 1) * sizeof *out->d);
        H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->d);
    }
    H5Tclose(t);
    H5Sclose(sp);
    H5Dclose(d);
    return 1;
}

/* The printed number of token [s, e) as an integer at `dec` decimals:
 * the digits without the point, times 10^(dec - its decimals).  0 when
 * the token is not a plain decimal or has more decimals. */
static int token_value(const char *s, const char *e, int dec, long long *v)
{
    int neg = 0, k = -1, digits = 0;
    long long m = 0;
    if (s < e && (*s == '-' || *s == '+'))
        neg = *s++ == '-';
    for (; s < e; s++) {
        if (*s == '.' && k < 0) {
            k = 0;
            continue;
        }
        if (!isdigit((unsigned char)*s) || ++digits > 18)
            return 0;
        m = 10 * m + (*s - '0');
        if (k >= 0)
            k++;
    }
    if (k < 0)
        k = 0;
    if (!digits || k > dec)
        return 0;
    for (; k < dec; k++)
        m *= 10;
    *v = neg ? -m : m;
    return 1;
}

/* Compare the session with the recording's text; counts in *n_values and
 * *n_bad; the number of motion frames in *n_frames. */
static void compare(th_state *t, const char *mvnx, const char *h5,
                    long *n_values, long *n_frames)
{
    size_t len;
    char *txt = slurp(mvnx, &len);
    hid_t f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
    TH_CHECK(t, txt && f >= 0);
    if (!txt || f < 0) {
        free(txt);
        return;
    }
    stored st[NF], tm, ix;
    for (int k = 0; k < NF; k++)
        read_stored(f, F[k].ds, &st[k]);
    read_stored(f, "time_ms", &tm);
    H5Fclose(f);
    f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
    {   /* frame_index is int64 */
        hid_t d = H5Dopen2(f, "/xsens/frame_index", H5P_DEFAULT);
        hid_t sp = H5Dget_space(d);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(sp, &n, NULL);
        memset(&ix, 0, sizeof ix);
        ix.rows = (size_t)n;
        ix.d = malloc((n ? n : 1) * sizeof *ix.d);
        H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ix.d);
        H5Sclose(sp);
        H5Dclose(d);
    }
    H5Fclose(f);
    long frame = 0, values = 0, bad = 0, counted[NF] = {0};
    const char *p = txt;
    while ((p = strstr(p, "<frame ")) != NULL) {
        const char *tag_end = strchr(p, '>'), *end = strstr(p, "</frame>");
        if (!tag_end || !end)
            break;
        int normal = 0;
        for (const char *q = p; q < tag_end; q++)
            if (!strncmp(q, "type=\"normal\"", 13))
                normal = 1;
        if (!normal) {
            p = end;
            continue;
        }
        /* attributes index and time */
        const char *a = strstr(p, " index=\"");
        if (a && a < tag_end && ix.rows > (size_t)frame)
            bad += strtod(a + 8, NULL) != ix.d[frame];
        a = strstr(p, " time=\"");
        if (a && a < tag_end && tm.present && tm.rows > (size_t)frame) {
            const char *v = a + 7, *ve = strchr(v, '"');
            long long m;
            if (tm.is_int)
                bad += !token_value(v, ve, tm.decimals, &m) ||
                       m != tm.i[frame];
            values++;
        }
        for (int k = 0; k < NF; k++) {
            char open[64], close[64];
            snprintf(open, sizeof open, "<%s>", F[k].el);
            snprintf(close, sizeof close, "</%s>", F[k].el);
            const char *o = strstr(p, open);
            if (!o || o > end)
                continue;
            const char *v = o + strlen(open), *ve = strstr(v, close);
            if (!st[k].present || (size_t)frame >= st[k].rows) {
                bad++;
                continue;
            }
            size_t col = 0, keep = F[k].keep_entities
                                      ? (size_t)F[k].keep_entities * F[k].comp
                                      : st[k].cols;
            while (v < ve) {
                while (v < ve && isspace((unsigned char)*v))
                    v++;
                const char *te = v;
                while (te < ve && !isspace((unsigned char)*te))
                    te++;
                if (te == v)
                    break;
                if (col < keep) {
                    size_t at = (size_t)frame * st[k].cols + col;
                    if (col >= st[k].cols) {
                        bad++;
                    } else if (st[k].is_int) {
                        long long m;
                        if (!token_value(v, te, st[k].decimals, &m) ||
                            m != st[k].i[at]) {
                            if (bad < 5)
                                fprintf(stderr, "     %s: frame %ld %s[%zu]: "
                                        "'%.*s' stored as %d (decimals %d)\n",
                                        mvnx, frame, F[k].ds, col,
                                        (int)(te - v), v, st[k].i[at],
                                        st[k].decimals);
                            bad++;
                        }
                    } else {
                        char tok[64];
                        snprintf(tok, sizeof tok, "%.*s", (int)(te - v), v);
                        double x = strtod(tok, NULL);
                        bad += memcmp(&x, &st[k].d[at], sizeof x) != 0;
                    }
                    values++;
                    counted[k]++;
                }
                col++;
                v = te;
            }
            if (col < keep && col != keep)
                bad++;
        }
        frame++;
        p = end;
    }
    for (int k = 0; k < NF; k++)
        if (st[k].present)
            bad += (long)(st[k].rows * st[k].cols) != counted[k];
    TH_EQ(t, bad, 0);
    TH_EQ(t, (long)ix.rows, frame);
    *n_values = values;
    *n_frames = frame;
    for (int k = 0; k < NF; k++)
        stored_free(&st[k]);
    stored_free(&tm);
    stored_free(&ix);
    free(txt);
}

/* Import mvnx into a fresh session and compare.  Returns the values
 * compared (0 on failure). */
static long import_and_compare(th_state *t, const char *mvnx, const char *h5)
{
    const char *bin = getenv("BF_BIN") ? getenv("BF_BIN") : "build/bin";
    char cmd[2048];
    unlink(h5);
    snprintf(cmd, sizeof cmd, "'%s/xsens2h5' -q '%s' '%s'", bin, mvnx, h5);
    int rc = system(cmd);
    TH_EQ(t, rc, 0);
    if (rc)
        return 0;
    long values = 0, frames = 0;
    compare(t, mvnx, h5, &values, &frames);
    printf("  %s: %ld motion frames, %ld values equal to the text\n", mvnx,
           frames, values);
    return values;
}

/* dtype and decimals of one dataset: "int32 6" / "float64" */
static void kind_of(const char *h5, const char *ds, char *out, size_t n)
{
    stored s;
    hid_t f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
    snprintf(out, n, "?");
    if (f >= 0 && read_stored(f, ds, &s)) {
        if (s.is_int)
            snprintf(out, n, "int32 %d", s.decimals);
        else
            snprintf(out, n, "float64");
        stored_free(&s);
    }
    if (f >= 0)
        H5Fclose(f);
}

static void test_real(th_state *t)
{
    char src[512], h5[512];
    TH_CHECK(t, import_and_compare(t, th_data(src, sizeof src, V4),
                                   th_tmp(h5, sizeof h5, "ll_v4.h5")) ==
                    112L * (23 * 4 + 5 * 23 * 3 + 4 + 11 * 3 * 2 + 11 * 4 +
                            22 * 3 * 2 + 4 * 3 + 3 + 1));
    TH_CHECK(t, import_and_compare(t, th_data(src, sizeof src, V3),
                                   th_tmp(h5, sizeof h5, "ll_v3.h5")) > 4 * 700);
    char k[32];
    kind_of(h5, "orientation", k, sizeof k);
    TH_CHECK(t, !strcmp(k, "int32 6"));
}

/* A 20-second recording from synth (the demo elite, another seed): 4800
 * frames, 7 chunks per dataset. */
static void test_generated(th_state *t)
{
    const char *bin = getenv("BF_BIN") ? getenv("BF_BIN") : "build/bin";
    char mvnx[512], h5[512], cmd[2048];
    th_tmp(mvnx, sizeof mvnx, "ll_synth.mvnx");
    snprintf(cmd, sizeof cmd, "'%s/synth' -q --config configs/demo/elite.yaml "
             "--set synth.duration=20 --set synth.seed=5 '%s'", bin, mvnx);
    TH_EQ(t, system(cmd), 0);
    long v = import_and_compare(t, mvnx, th_tmp(h5, sizeof h5, "ll_synth.h5"));
    TH_CHECK(t, v >= 4800L * (92 + 69));
    unlink(mvnx);
}

/* A copy of the MVNX text s with the first tokens of element `el` of
 * motion frame `index` replaced by `with` (as many tokens as it holds),
 * malloc'd; NULL if not found. */
static char *set_tokens(const char *s, int index, const char *el,
                        const char *with)
{
    char pat[64], open[64];
    snprintf(pat, sizeof pat, " index=\"%d\" tc=", index);
    snprintf(open, sizeof open, "<%s>", el);
    const char *f = strstr(s, pat), *o = f ? strstr(f, open) : NULL;
    if (!o)
        return NULL;
    const char *v = o + strlen(open), *e = v;
    int ntok = 0;
    for (const char *w = with; *w;) { /* count the new tokens */
        while (*w == ' ')
            w++;
        if (!*w)
            break;
        ntok++;
        while (*w && *w != ' ')
            w++;
    }
    for (int k = 0; k < ntok; k++) { /* skip as many old ones */
        while (*e == ' ')
            e++;
        while (*e && *e != ' ' && *e != '<')
            e++;
    }
    size_t n = strlen(s), nw = strlen(with);
    char *out = malloc(n + nw + 2);
    size_t a = (size_t)(v - s);
    memcpy(out, s, a);
    memcpy(out + a, with, nw);
    strcpy(out + a + nw, e);
    return out;
}

/* Numbers printed otherwise than MVN's %f: stored exactly all the same. */
static void test_odd_numbers(th_state *t)
{
    char src[512], p[512], h5[512], k[32];
    size_t n;
    char *s = slurp(th_data(src, sizeof src, V4), &n);
    TH_CHECK(t, s != NULL);
    if (!s)
        return;
    /* fewer decimals and a negative zero: scaled, the dataset stays at 6 */
    char *a = set_tokens(s, 3, "velocity", "1 -0.000000 0.5 12");
    char *b = a ? set_tokens(a, 4, "velocity", "-2.25 .5 7.") : NULL;
    TH_CHECK(t, b != NULL);
    if (b) {
        spit(th_tmp(p, sizeof p, "ll_fewer.mvnx"), b, strlen(b));
        TH_CHECK(t, import_and_compare(t, p, th_tmp(h5, sizeof h5,
                                                   "ll_fewer.h5")) > 0);
        kind_of(h5, "velocity", k, sizeof k);
        TH_CHECK(t, !strcmp(k, "int32 6"));
    }
    free(a);
    free(b);
    /* more decimals in frame 50: the dataset is widened to 8 decimals,
     * the others keep 6 */
    a = set_tokens(s, 50, "acceleration", "0.12345678 -1.5");
    TH_CHECK(t, a != NULL);
    if (a) {
        spit(th_tmp(p, sizeof p, "ll_more.mvnx"), a, strlen(a));
        TH_CHECK(t, import_and_compare(t, p, th_tmp(h5, sizeof h5,
                                                   "ll_more.h5")) > 0);
        kind_of(h5, "acceleration", k, sizeof k);
        TH_CHECK(t, !strcmp(k, "int32 8"));
        kind_of(h5, "orientation", k, sizeof k);
        TH_CHECK(t, !strcmp(k, "int32 6"));
    }
    free(a);
    /* an exponent, and a number past int32 at 6 decimals: float64 with
     * strtod's values */
    a = set_tokens(s, 70, "angularVelocity", "1.5e-3");
    b = a ? set_tokens(a, 71, "centerOfMass", "4000.000001") : NULL;
    TH_CHECK(t, b != NULL);
    if (b) {
        spit(th_tmp(p, sizeof p, "ll_exp.mvnx"), b, strlen(b));
        TH_CHECK(t, import_and_compare(t, p, th_tmp(h5, sizeof h5,
                                                   "ll_exp.h5")) > 0);
        kind_of(h5, "angular_velocity", k, sizeof k);
        TH_CHECK(t, !strcmp(k, "float64"));
        kind_of(h5, "center_of_mass", k, sizeof k);
        TH_CHECK(t, !strcmp(k, "float64"));
    }
    free(a);
    free(b);
    free(s);
}

int main(void)
{
    th_state t = TH_INIT("test_lossless");
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    TH_RUN(&t, test_real);
    TH_RUN(&t, test_generated);
    TH_RUN(&t, test_odd_numbers);
    return th_done(&t);
}
