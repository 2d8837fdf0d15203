/* test_export.c - the export modules: exact numbers and atomic outputs
 * (txt), BIDS labels and the Motion-BIDS reader on hand-made files
 * (bids), the stage options of the command line (cli). */
#include <errno.h>
#include <stdint.h>
#include <unistd.h>

#include "harness.h"

#include "bids.h"
#include "cli.h"
#include "skel.h"
#include "txt.h"

static const char *tmpdir(void)
{
    const char *d = getenv("BF_TMP");
    return d && *d ? d : "build/tmp";
}

/* Random doubles over many magnitudes: written and re-read, the same bits;
 * and the shortest form (0.1 is "0.1"). */
static void test_txt_num(th_state *t)
{
    char b[TXT_NUM_MAX];
    TH_CHECK(t, !strcmp(txt_num(b, 0.1), "0.1"));
    TH_CHECK(t, !strcmp(txt_num(b, 240), "240"));
    TH_CHECK(t, !strcmp(txt_num(b, -0.0), "-0"));
    TH_CHECK(t, !strcmp(txt_num(b, 1.0 / 3.0), "0.3333333333333333"));
    TH_CHECK(t, !strcmp(txt_num(b, NAN), "nan"));
    TH_CHECK(t, !strcmp(txt_num(b, -INFINITY), "-inf"));
    uint64_t s = 0x9e3779b97f4a7c15ull;
    int bad = 0, longer = 0;
    for (int i = 0; i < 200000; i++) {
        s ^= s << 13, s ^= s >> 7, s ^= s << 17;
        double v;
        uint64_t bits = s;
        memcpy(&v, &bits, sizeof v);
        if (!isfinite(v))
            continue;
        txt_num(b, v);
        double r = strtod(b, NULL);
        bad += memcmp(&r, &v, sizeof v) != 0;
        longer += strlen(b) > 24;
    }
    TH_EQ(t, bad, 0);
    TH_EQ(t, longer, 0);
}

static void test_bids_label(th_state *t)
{
    char l[BIDS_LABEL_MAX];
    TH_EQ(t, bids_label("Anna-M_01", l), 7);
    TH_CHECK(t, !strcmp(l, "AnnaM01"));
    TH_EQ(t, bids_label("_-_ .", l), 0);
    TH_EQ(t, bids_label("\xc3\xa9t\xc3\xa9", l), 1); /* "été": only t */
    TH_EQ(t, bids_label(NULL, l), 0);
    char longs[200];
    memset(longs, 'a', sizeof longs - 1);
    longs[sizeof longs - 1] = '\0';
    TH_EQ(t, bids_label(longs, l), BIDS_LABEL_MAX - 1);
    TH_CHECK(t, bids_is_motion_file("a/sub-1_task-x_tracksys-y_motion.tsv"));
    TH_CHECK(t, !bids_is_motion_file("a/sub-1_task-x_channels.tsv"));
    TH_CHECK(t, !bids_is_motion_file("_motion.tsv"));
}

/* Atomic outputs: nothing under the target until commit; abort leaves
 * nothing; a non-empty folder and an existing file are refused. */
static void test_txt_out(th_state *t)
{
    char dir[512], target[600], f[700];
    snprintf(dir, sizeof dir, "%s/test_export_out", tmpdir());
    txt_remove_tree(dir);
    mkdir(tmpdir(), 0777);
    TH_CHECK(t, mkdir(dir, 0777) == 0);
    snprintf(target, sizeof target, "%s/ds", dir);
    bf_err e;
    bf_err_clear(&e);
    txt_out o;
    FILE *fp = NULL;
    TH_EQ(t, txt_out_begin(&o, target, 1, 0, &e), 0);
    TH_EQ(t, txt_mkdirs(&o, "sub-1/motion", &e), 0);
    TH_EQ(t, txt_fopen(&o, "sub-1/motion/a.tsv", &fp, &e), 0);
    fputs("1\t2\n", fp);
    TH_EQ(t, txt_fclose(fp, target, &e), 0);
    struct stat st;
    TH_CHECK(t, stat(target, &st) != 0); /* not there before the commit */
    TH_EQ(t, txt_out_commit(&o, &e), 0);
    snprintf(f, sizeof f, "%s/sub-1/motion/a.tsv", target);
    TH_CHECK(t, stat(f, &st) == 0 && st.st_size == 4);
    txt_out_abort(&o);
    TH_CHECK(t, stat(f, &st) == 0); /* abort after commit keeps it */
    /* a non-empty folder is refused, nothing created beside it */
    bf_err_clear(&e);
    TH_EQ(t, txt_out_begin(&o, target, 1, 0, &e), BF_EX_CANTCREAT);
    TH_CHECK(t, strstr(e.msg, "not empty") != NULL);
    txt_out_abort(&o);
    /* a file: abort removes the temporary */
    snprintf(target, sizeof target, "%s/x.csv", dir);
    bf_err_clear(&e);
    TH_EQ(t, txt_out_begin(&o, target, 0, 0, &e), 0);
    char *tmp = bf_strdup(o.tmp);
    TH_CHECK(t, stat(tmp, &st) == 0);
    txt_out_abort(&o);
    TH_CHECK(t, stat(tmp, &st) != 0 && stat(target, &st) != 0);
    free(tmp);
    /* an existing file: refused without replace, replaced with it */
    FILE *w = fopen(target, "w");
    fputs("old\n", w);
    fclose(w);
    bf_err_clear(&e);
    TH_EQ(t, txt_out_begin(&o, target, 0, 0, &e), BF_EX_CANTCREAT);
    txt_out_abort(&o);
    bf_err_clear(&e);
    TH_EQ(t, txt_out_begin(&o, target, 0, 1, &e), 0);
    TH_EQ(t, txt_fopen(&o, "", &fp, &e), 0);
    fputs("new\n", fp);
    TH_EQ(t, txt_fclose(fp, target, &e), 0);
    TH_EQ(t, txt_out_commit(&o, &e), 0);
    txt_out_abort(&o);
    char line[16] = "";
    w = fopen(target, "r");
    TH_CHECK(t, w && fgets(line, sizeof line, w));
    if (w)
        fclose(w);
    TH_CHECK(t, !strcmp(line, "new\n"));
    /* a missing parent folder */
    snprintf(target, sizeof target, "%s/no/such/x.csv", dir);
    bf_err_clear(&e);
    TH_EQ(t, txt_out_begin(&o, target, 0, 0, &e), BF_EX_CANTCREAT);
    txt_out_abort(&o);
    txt_remove_tree(dir);
}

/* A hand-made Motion-BIDS recording: channels in another order than ours,
 * a header row in the data, the 16 mapped segments only, positions in
 * mm for some segments only, a latency channel in ms. */
typedef struct got {
    int n;
    long long index[8];
    double q[8][SK_NXSENS][4];
    int has_pos;
} got;

static int take(void *ctx, const mvnx_header *h, const mvnx_frame *f,
                bf_err *e)
{
    got *g = ctx;
    (void)e;
    if (g->n < 8) {
        g->index[g->n] = f->index;
        memcpy(g->q[g->n], f->orientation, sizeof g->q[0]);
        g->has_pos = f->position != NULL;
    }
    g->n++;
    (void)h;
    return 0;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* Channels file and data rows for the 16 mapped segments: segment k's
 * quaternion in frame i is (cos a, sin a, 0, 0), a = 0.01 (k + 1) (i + 1),
 * written x, y, z, w (another order than ours). */
static void make_recording(const char *base, int drop_seg, int gap,
                           const char *json)
{
    char path[700], *ch = bf_malloc(1 << 16), *data = bf_malloc(1 << 16);
    strcpy(ch, "type\tname\tunits\ttracked_point\tcomponent\n"
               "LATENCY\tt\tms\tn/a\tn/a\n");
    strcpy(data, "t");
    static const char *const comp[4] = {"quat_x", "quat_y", "quat_z",
                                        "quat_w"};
    for (int s = 0; s < SK_NSEG; s++) {
        if (s == drop_seg)
            continue;
        const char *lab = sk_xsens_label(sk_xsens_index(s));
        for (int c = 0; c < 4; c++) {
            /* lower case labels: matched case-insensitively */
            char low[64];
            size_t k = 0;
            for (; lab[k] && k < sizeof low - 1; k++)
                low[k] = (char)(lab[k] | 0x20);
            low[k] = '\0';
            sprintf(ch + strlen(ch), "ORNT\t%s_%s\tn/a\t%s\t%s\n", lab,
                    comp[c], low, comp[c]);
            sprintf(data + strlen(data), "\t%s_%s", lab, comp[c]);
        }
    }
    strcat(data, "\n"); /* a header row: recognised and skipped */
    for (int i = 0; i < 3; i++) {
        double ms = (i + (gap && i == 2)) * 1000.0 / 60.0;
        sprintf(data + strlen(data), "%.17g", ms);
        for (int s = 0; s < SK_NSEG; s++) {
            if (s == drop_seg)
                continue;
            double a = 0.01 * (s + 1) * (i + 1);
            sprintf(data + strlen(data), "\t%.17g\t0\t0\t%.17g", sin(a),
                    cos(a));
        }
        strcat(data, "\n");
    }
    snprintf(path, sizeof path, "%s_channels.tsv", base);
    write_file(path, ch);
    snprintf(path, sizeof path, "%s_motion.tsv", base);
    write_file(path, data);
    snprintf(path, sizeof path, "%s_motion.json", base);
    write_file(path, json);
    free(ch);
    free(data);
}

static void test_bids_read(th_state *t)
{
    char base[600], path[700];
    snprintf(base, sizeof base, "%s/test_export_r_task-x_tracksys-y",
             tmpdir());
    snprintf(path, sizeof path, "%s_motion.tsv", base);
    const char *json = "{\"TaskName\": \"x\", \"SamplingFrequency\": 60, "
                       "\"SoftwareVersions\": \"MVN 2022.0\"}";
    make_recording(base, -1, 0, json);
    mvnx_header h;
    got g;
    bf_err e;
    memset(&g, 0, sizeof g);
    bf_err_clear(&e);
    int rc = bids_read_motion(path, NULL, &h, take, &g, &e);
    if (rc)
        fprintf(stderr, "     %s\n", e.msg);
    TH_EQ(t, rc, 0);
    TH_EQ(t, g.n, 3);
    TH_EQ(t, h.n_segments, SK_NXSENS);
    TH_NEAR(t, h.frame_rate, 60, 0);
    TH_CHECK(t, h.mvn_version && !strcmp(h.mvn_version, "MVN 2022.0"));
    TH_CHECK(t, !strcmp(h.format, "bids") && h.version == 4);
    TH_EQ(t, g.index[2], 2);
    TH_CHECK(t, !g.has_pos);
    /* RightHand (project segment 6) in frame 1, scalar first */
    int rh = sk_xsens_index(SK_R_HAND);
    TH_NEAR(t, g.q[1][rh][0], cos(0.01 * 7 * 2), 0);
    TH_NEAR(t, g.q[1][rh][1], sin(0.01 * 7 * 2), 0);
    /* unmapped segments take the one they are merged into */
    int toe = -1, foot = sk_xsens_index(SK_R_FOOT), l5 = -1,
        l3 = sk_xsens_index(SK_ABDOMEN);
    for (int k = 0; k < SK_NXSENS; k++) {
        if (!strcmp(sk_xsens_label(k), "RightToe"))
            toe = k;
        if (!strcmp(sk_xsens_label(k), "L5"))
            l5 = k;
    }
    TH_CHECK(t, toe >= 0 && !memcmp(g.q[2][toe], g.q[2][foot],
                                    sizeof g.q[2][toe]));
    TH_CHECK(t, l5 >= 0 && !memcmp(g.q[0][l5], g.q[0][l3], sizeof g.q[0][l5]));
    mvnx_header_free(&h);

    /* a gap in the latency: an error, accepted with allow_gaps */
    make_recording(base, -1, 1, json);
    bf_err_clear(&e);
    memset(&g, 0, sizeof g);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "gaps") != NULL);
    mvnx_header_free(&h);
    mvnx_opts o;
    mvnx_opts_default(&o);
    o.allow_gaps = 1;
    bf_err_clear(&e);
    memset(&g, 0, sizeof g);
    TH_EQ(t, bids_read_motion(path, &o, &h, take, &g, &e), 0);
    TH_EQ(t, g.index[2], 3);
    TH_EQ(t, h.n_missing, 1);
    mvnx_header_free(&h);

    /* a mapped segment missing: named */
    make_recording(base, SK_L_SHANK, 0, json);
    bf_err_clear(&e);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "LeftLowerLeg") != NULL);
    mvnx_header_free(&h);

    /* no SamplingFrequency; a sidecar that is not JSON */
    make_recording(base, -1, 0, "{\"TaskName\": \"x\"}");
    bf_err_clear(&e);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "SamplingFrequency") != NULL);
    mvnx_header_free(&h);
    make_recording(base, -1, 0, "{\"TaskName\": ");
    bf_err_clear(&e);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "_motion.json: line") != NULL);
    mvnx_header_free(&h);

    /* a row with a value missing; a value that is not a number */
    make_recording(base, -1, 0, json);
    FILE *f = fopen(path, "a");
    fputs("50\t1\t0\n", f);
    fclose(f);
    bf_err_clear(&e);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "line 5: 3 values") != NULL);
    mvnx_header_free(&h);
    make_recording(base, -1, 0, json);
    f = fopen(path, "a");
    fputs("50", f);
    for (int k = 0; k < 4 * SK_NSEG; k++)
        fputs(k == 5 ? "\t0,5" : "\t0.5", f);
    fputs("\n", f);
    fclose(f);
    bf_err_clear(&e);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "'0,5', not a finite number") != NULL);
    mvnx_header_free(&h);

    /* the channels file missing */
    snprintf(path, sizeof path, "%s_channels.tsv", base);
    unlink(path);
    snprintf(path, sizeof path, "%s_motion.tsv", base);
    bf_err_clear(&e);
    TH_EQ(t, bids_read_motion(path, NULL, &h, take, &g, &e), BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, "_channels.tsv") != NULL);
    mvnx_header_free(&h);
}

/* Deterministic mutation fuzzing of the three files of a recording: the
 * reader never crashes, returns 0 or 65, and names the file. */
static unsigned long long next_rand(unsigned long long *s)
{
    *s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
    return *s;
}

static char *slurp_file(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = bf_malloc((size_t)len + 1);
    *n = fread(b, 1, (size_t)len, f);
    b[*n] = '\0';
    fclose(f);
    return b;
}

static void test_bids_fuzz(th_state *t)
{
    static const char *const suffix[3] = {"_motion.tsv", "_channels.tsv",
                                          "_motion.json"};
    static const char alpha[] = "\t\n .-+0123456789eEnaNI/_{}\":,";
    char base[600], path[700], motion[700];
    snprintf(base, sizeof base, "%s/test_export_f_task-x_tracksys-y",
             tmpdir());
    snprintf(motion, sizeof motion, "%s_motion.tsv", base);
    unsigned long long seed = 0xB1D5;
    int bad_code = 0, no_msg = 0, ok = 0, refused = 0, n_all = 0;
    for (int file = 0; file < 3; file++) {
        make_recording(base, -1, 0,
                       "{\"TaskName\": \"x\", \"SamplingFrequency\": 60}");
        snprintf(path, sizeof path, "%s%s", base, suffix[file]);
        size_t len;
        char *src = slurp_file(path, &len);
        TH_CHECK(t, src != NULL);
        if (!src)
            continue;
        char *buf = bf_malloc(2 * len + 64);
        for (int i = 0; i < 150; i++) {
            size_t n = len;
            memcpy(buf, src, len);
            int ops = 1 + (int)(next_rand(&seed) % 3);
            for (int o = 0; o < ops && n > 8; o++) {
                size_t at = next_rand(&seed) % n,
                       span = 1 + next_rand(&seed) % 40;
                if (at + span > n)
                    span = n - at;
                switch (next_rand(&seed) % 4) {
                case 0: /* overwrite */
                    for (size_t k = 0; k < span && k < 4; k++)
                        buf[at + k] = alpha[next_rand(&seed) %
                                            (sizeof alpha - 1)];
                    break;
                case 1: /* delete */
                    memmove(buf + at, buf + at + span, n - at - span);
                    n -= span;
                    break;
                case 2: /* duplicate */
                    memmove(buf + at + span, buf + at, n - at);
                    n += span;
                    break;
                default: /* truncate */
                    n = at + 1;
                }
            }
            FILE *f = fopen(path, "wb");
            fwrite(buf, 1, n, f);
            fclose(f);
            mvnx_header h;
            got g;
            bf_err e;
            memset(&g, 0, sizeof g);
            bf_err_clear(&e);
            int rc = bids_read_motion(motion, NULL, &h, take, &g, &e);
            ok += rc == 0;
            refused += rc == BF_EX_DATAERR;
            bad_code += rc != 0 && rc != BF_EX_DATAERR;
            no_msg += rc && !strstr(e.msg, base);
            n_all++;
            mvnx_header_free(&h);
        }
        free(buf);
        free(src);
    }
    TH_EQ(t, bad_code, 0);
    TH_EQ(t, no_msg, 0);
    TH_CHECK(t, refused > n_all / 3);
    printf("  fuzz Motion-BIDS: %d mutants, %d read, %d refused\n", n_all,
           ok, refused);
}

/* Stage options: "--format bids" and "--out=PATH" keep the text as
 * given; a missing value and a near miss are usage errors. */
static void test_cli_options(th_state *t)
{
    static const cli_spec spec = {.stage = "demo_opt",
                                  .usage = "demo_opt SESSION.h5",
                                  .summary = "options",
                                  .n_positional = 1};
    static const cli_option opts[] = {{"--format", "F", "f"},
                                      {"--out", "P", "p"}};
    static const cli_ext ext = {.options = opts, .n_options = 2};
    cli_stage st;
    char *a1[] = {"demo_opt", "--format", "bids", "s.h5",
                  "--out=a: [b]/c", NULL};
    TH_EQ(t, cli_start_ext(&st, 5, a1, &spec, &ext), 0);
    TH_CHECK(t, st.option_values[0] && !strcmp(st.option_values[0], "bids"));
    TH_CHECK(t, st.option_values[1] &&
                    !strcmp(st.option_values[1], "a: [b]/c"));
    TH_CHECK(t, st.session_path && !strcmp(st.session_path, "s.h5"));
    cli_end(&st);
    char *a2[] = {"demo_opt", "s.h5", "--out", NULL};
    TH_EQ(t, cli_start_ext(&st, 3, a2, &spec, &ext), BF_EX_USAGE);
    TH_CHECK(t, strstr(st.err.msg, "--out needs P") != NULL);
    st.err.code = 0; /* not printed */
    cli_end(&st);
    char *a3[] = {"demo_opt", "s.h5", "--fromat", "x", NULL};
    TH_EQ(t, cli_start_ext(&st, 4, a3, &spec, &ext), BF_EX_USAGE);
    TH_CHECK(t, strstr(st.err.msg, "did you mean '--format'") != NULL);
    st.err.code = 0;
    cli_end(&st);
    /* without the extension the option is unknown */
    TH_EQ(t, cli_start(&st, 5, a1, &spec), BF_EX_USAGE);
    st.err.code = 0;
    cli_end(&st);
}

int main(void)
{
    th_state t = TH_INIT("test_export");
    TH_RUN(&t, test_txt_num);
    TH_RUN(&t, test_bids_label);
    TH_RUN(&t, test_txt_out);
    TH_RUN(&t, test_bids_read);
    TH_RUN(&t, test_bids_fuzz);
    TH_RUN(&t, test_cli_options);
    return th_done(&t);
}
