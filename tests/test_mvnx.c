/* test_mvnx.c - the MVNX / CSV reader on the real sample files, on
 * hostile and damaged copies of them, under a comma-decimal locale, on a
 * large synthetic file (streaming), and CSV round trips.
 *
 *   test_mvnx              the unit tests
 *   test_mvnx --bench N    benchmark: read a synthetic N-frame full v4
 *                          MVNX, print MB/s and peak RSS
 *   test_mvnx --make-big N PATH   write that synthetic file (for the
 *                          xsens2h5 benchmark) */
#include "harness.h"

#include <locale.h>
#include <stdint.h>
#include <sys/resource.h>
#include <sys/time.h>

#include "bf.h"
#include "mvnx.h"
#include "mvnxw.h"
#include "skel.h"

#define V4 "mvnx/upperbody_v4_60hz.mvnx"
#define V3 "mvnx/fullbody_v3_240hz_4frames.mvnx"

/* --- collecting frames ---------------------------------------------- */

typedef struct coll {
    size_t n, cap;
    long long *index, *epoch;
    double *time, *q, *p, *ja; /* n x 92, n x 69, n x 66 */
    int has_pos, has_ja, has_time, has_epoch;
    int keep;                  /* 0: count only (streaming test) */
    long long last_index;
    double q0_sum;
} coll;

static int collect_cb(void *ctx, const mvnx_header *h, const mvnx_frame *f,
                      bf_err *e)
{
    coll *c = ctx;
    (void)e;
    if (h->n_segments != SK_NXSENS)
        return bf_fail(e, BF_EX_DATAERR, "test expects 23 segments");
    c->last_index = f->index;
    c->q0_sum += f->orientation[0];
    c->has_pos = f->position != NULL;
    c->has_ja = f->joint_angle != NULL;
    c->has_time = f->has_time;
    c->has_epoch = f->has_epoch;
    if (!c->keep) {
        c->n++;
        return 0;
    }
    if (c->n == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 64;
        c->index = bf_realloc(c->index, c->cap * sizeof *c->index);
        c->epoch = bf_realloc(c->epoch, c->cap * sizeof *c->epoch);
        c->time = bf_realloc(c->time, c->cap * sizeof *c->time);
        c->q = bf_realloc(c->q, c->cap * 92 * sizeof *c->q);
        c->p = bf_realloc(c->p, c->cap * 69 * sizeof *c->p);
        c->ja = bf_realloc(c->ja, c->cap * 66 * sizeof *c->ja);
    }
    size_t i = c->n++;
    c->index[i] = f->index;
    c->epoch[i] = f->epoch_ms;
    c->time[i] = f->time_ms;
    memcpy(c->q + 92 * i, f->orientation, 92 * sizeof(double));
    if (f->position)
        memcpy(c->p + 69 * i, f->position, 69 * sizeof(double));
    if (f->joint_angle && h->n_joints == 22)
        memcpy(c->ja + 66 * i, f->joint_angle, 66 * sizeof(double));
    return 0;
}

static void coll_free(coll *c)
{
    free(c->index);
    free(c->epoch);
    free(c->time);
    free(c->q);
    free(c->p);
    free(c->ja);
    memset(c, 0, sizeof *c);
}

/* Read path with opts; returns the code, frames in c, message in e. */
static int read_mvnx(const char *path, const mvnx_opts *o, mvnx_header *h,
                     coll *c, bf_err *e)
{
    memset(c, 0, sizeof *c);
    c->keep = 1;
    bf_err_clear(e);
    return mvnx_read(path, o, h, collect_cb, c, e);
}

/* --- file helpers ----------------------------------------------------- */

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = bf_malloc((size_t)len + 1);
    size_t got = fread(s, 1, (size_t)len, f);
    fclose(f);
    s[got] = '\0';
    *n = got;
    return s;
}

static void spit(const char *path, const char *s, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        exit(2);
    }
    fwrite(s, 1, n, f);
    fclose(f);
}

/* Write a + b (the bytes of a up to cut_a, then from b on). */
static void spit_splice(const char *path, const char *s, size_t cut,
                        const char *ins, const char *rest)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        exit(2);
    }
    fwrite(s, 1, cut, f);
    fputs(ins, f);
    fputs(rest, f);
    fclose(f);
}

/* Start of the "<frame" tag of motion frame idx in an MVNX text. */
static const char *frame_at(const char *s, int idx)
{
    char pat[48];
    snprintf(pat, sizeof pat, " index=\"%d\" tc=", idx);
    const char *p = strstr(s, pat);
    if (!p)
        return NULL;
    while (p > s && strncmp(p, "<frame ", 7) != 0)
        p--;
    return p;
}

/* First value of the <orientation> of motion frame idx. */
static const char *orient_at(const char *s, int idx)
{
    const char *f = frame_at(s, idx);
    const char *o = f ? strstr(f, "<orientation>") : NULL;
    return o ? o + strlen("<orientation>") : NULL;
}

static int contains(const char *msg, const char *what)
{
    int ok = strstr(msg, what) != NULL;
    if (!ok)
        fprintf(stderr, "     message '%s' lacks '%s'\n", msg, what);
    return ok;
}

static long peak_rss_kb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

/* --- real files ------------------------------------------------------ */

static void test_v4_real(th_state *t)
{
    char path[512];
    mvnx_header h;
    coll c;
    bf_err e;
    int rc = read_mvnx(th_data(path, sizeof path, V4), NULL, &h, &c, &e);
    TH_EQ(t, rc, 0);
    if (rc)
        fprintf(stderr, "     %s\n", e.msg);
    TH_CHECK(t, strcmp(h.format, "mvnx") == 0);
    TH_EQ(t, h.version, 4);
    TH_NEAR(t, h.frame_rate, 60, 0);
    TH_CHECK(t, h.configuration && strcmp(h.configuration, "UpperBody") == 0);
    TH_CHECK(t, h.mvn_version && strcmp(h.mvn_version, "2019.0.0") == 0);
    TH_CHECK(t, h.mvn_build && strncmp(h.mvn_build, "Version 2018.0.0", 16) == 0);
    TH_CHECK(t, h.subject_label && strcmp(h.subject_label, "MVN System 1") == 0);
    TH_CHECK(t, h.rec_date && strcmp(h.rec_date, "Tue Nov 13 05:17:11.827 2018") == 0);
    TH_CHECK(t, h.comment && h.comment[0] == '\0');
    TH_EQ(t, h.n_segments, 23);
    int labels_ok = h.n_segments == 23;
    for (int s = 0; labels_ok && s < 23; s++)
        labels_ok = strcmp(h.segment_labels[s], sk_xsens_label(s)) == 0;
    TH_CHECK(t, labels_ok);
    TH_EQ(t, h.n_joints, 22);
    if (h.n_joints == 22) {
        TH_CHECK(t, strcmp(h.joint_labels[0], "jL5S1") == 0);
        TH_CHECK(t, strcmp(h.joint_labels[6], "jRightT4Shoulder") == 0);
        TH_CHECK(t, strcmp(h.joint_labels[15], "jRightKnee") == 0);
        TH_CHECK(t, strcmp(h.joint_labels[21], "jLeftBallFoot") == 0);
    }
    /* calibration frames by type */
    TH_EQ(t, h.n_calib, 3);
    const mvnx_calib *id = mvnx_find_calib(&h, "identity");
    const mvnx_calib *tp = mvnx_find_calib(&h, "tpose");
    const mvnx_calib *isb = mvnx_find_calib(&h, "tpose-isb");
    TH_CHECK(t, id && tp && isb && !mvnx_find_calib(&h, "npose"));
    if (id && tp && isb) {
        int all_identity = 1;
        for (int s = 0; s < 23; s++)
            all_identity &= id->orientation[4 * s] == 1.0 &&
                            id->orientation[4 * s + 1] == 0.0 &&
                            id->orientation[4 * s + 2] == 0.0 &&
                            id->orientation[4 * s + 3] == 0.0;
        TH_CHECK(t, all_identity);
        TH_NEAR(t, id->position[2], 0.865664, 1e-12); /* pelvis z */
        const double *ua = isb->orientation + 4 * 8;  /* RightUpperArm */
        TH_NEAR(t, ua[0], 0.707107, 1e-12);
        TH_NEAR(t, ua[1], -0.707107, 1e-12);
        TH_NEAR(t, ua[2], 0, 0);
        TH_NEAR(t, ua[3], 0, 0);
        TH_NEAR(t, tp->orientation[0], 0.998708, 1e-12);
        TH_NEAR(t, tp->orientation[2], -0.050823, 1e-12);
        /* tpose and tpose-isb share positions (xsens.md 1.6) */
        TH_CHECK(t, memcmp(tp->position, isb->position, 69 * sizeof(double)) == 0);
    }
    /* motion frames */
    TH_EQ(t, h.n_frames, 112);
    TH_EQ(t, c.n, 112);
    TH_EQ(t, h.n_gaps, 0);
    TH_CHECK(t, c.has_pos && c.has_ja && c.has_time && c.has_epoch);
    if (c.n == 112) {
        TH_EQ(t, c.index[0], 0);
        TH_EQ(t, c.index[111], 111);
        TH_NEAR(t, c.q[0], 0.988107, 1e-12);
        TH_NEAR(t, c.q[1], 0.008481, 1e-12);
        TH_NEAR(t, c.q[2], -0.146731, 1e-12);
        TH_NEAR(t, c.q[3], -0.045195, 1e-12);
        TH_EQ(t, c.epoch[0], 1542082631842LL);
        TH_NEAR(t, c.time[0], 0, 0);
        TH_NEAR(t, c.time[1], 17, 0);
        /* ms - ms(first) == time exactly (xsens.md 1.4) */
        int same = 1;
        for (size_t i = 0; i < c.n; i++)
            same &= (double)(c.epoch[i] - c.epoch[0]) == c.time[i];
        TH_CHECK(t, same);
        /* jointAngle of frame 0: jL5S1 (x, y, z) */
        TH_NEAR(t, c.ja[0], -0.857073, 1e-12);
        TH_NEAR(t, c.ja[2], 16.309278, 1e-12);
        /* every quaternion is unit to the file's 6 decimals */
        double worst = 0;
        for (size_t k = 0; k < c.n * 23; k++) {
            const double *q = c.q + 4 * k;
            double d = fabs(sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] +
                                 q[3] * q[3]) - 1);
            worst = d > worst ? d : worst;
        }
        TH_CHECK(t, worst < 2e-6);
        /* every value is bit-identical to strtod's on the file text */
        size_t len;
        char *txt = slurp(path, &len);
        long mism = 0, count = 0;
        static const char *const tags[3] = {"<orientation>", "<position>",
                                            "<jointAngle>"};
        const int per[3] = {92, 69, 66};
        const double *got[3] = {c.q, c.p, c.ja};
        for (int i = 0; txt && i < 112; i++)
            for (int k = 0; k < 3; k++) {
                const char *f = frame_at(txt, i);
                char *x = f ? strstr(f, tags[k]) : NULL;
                if (!x) {
                    mism++;
                    continue;
                }
                x += strlen(tags[k]);
                for (int j = 0; j < per[k]; j++, count++) {
                    double v = strtod(x, &x);
                    mism += memcmp(&v, &got[k][per[k] * i + j], sizeof v) != 0;
                }
            }
        TH_EQ(t, count, 112 * (92 + 69 + 66));
        TH_EQ(t, mism, 0);
        free(txt);
    }
    coll_free(&c);
    mvnx_header_free(&h);
}

static void test_v3_real(th_state *t)
{
    char path[512];
    mvnx_header h;
    coll c;
    bf_err e;
    int rc = read_mvnx(th_data(path, sizeof path, V3), NULL, &h, &c, &e);
    TH_EQ(t, rc, 0);
    if (rc)
        fprintf(stderr, "     %s\n", e.msg);
    TH_EQ(t, h.version, 3);
    TH_NEAR(t, h.frame_rate, 240, 0);
    TH_CHECK(t, h.configuration == NULL); /* absent in MVN 4.x files */
    TH_CHECK(t, h.mvn_version && strcmp(h.mvn_version, "4.2.4") == 0);
    TH_CHECK(t, h.comment && strcmp(h.comment, "Bowing arm") == 0);
    TH_CHECK(t, h.rec_date && strcmp(h.rec_date, "gio nov 3 16:59:46 2016") == 0);
    TH_EQ(t, h.n_segments, 23);
    TH_EQ(t, h.n_joints, 22);
    if (h.n_joints == 22) {
        TH_CHECK(t, strcmp(h.joint_labels[6], "jRightC7Shoulder") == 0);
        TH_CHECK(t, strcmp(h.joint_labels[10], "jLeftC7Shoulder") == 0);
    }
    TH_EQ(t, h.n_calib, 2);
    const mvnx_calib *np = mvnx_find_calib(&h, "npose");
    const mvnx_calib *tp = mvnx_find_calib(&h, "tpose");
    TH_CHECK(t, np && tp && !mvnx_find_calib(&h, "identity"));
    if (tp) { /* v3 tpose == v4 tpose-isb: arm axes ISB-style (1.6) */
        TH_NEAR(t, tp->orientation[4 * 8], 0.707107, 1e-12);
        TH_NEAR(t, tp->orientation[4 * 8 + 1], -0.707107, 1e-12);
    }
    TH_EQ(t, c.n, 4);
    if (c.n == 4) {
        TH_EQ(t, c.index[2], 2);
        TH_NEAR(t, c.time[3], 12, 0);
        const double *knee = c.ja + 66 * 2 + 3 * 15; /* jRightKnee */
        TH_NEAR(t, knee[0], 2.528243, 1e-12);
        TH_NEAR(t, knee[1], -10.207265, 1e-12);
        TH_NEAR(t, knee[2], 3.179121, 1e-12);
    }
    coll_free(&c);
    mvnx_header_free(&h);
}

/* --- damaged and hostile inputs --------------------------------------- */

/* Expect `code` and a message naming the file and containing `what`. */
static void expect_fail(th_state *t, const char *path, const mvnx_opts *o,
                        int code, const char *what, const char *what2)
{
    mvnx_header h;
    coll c;
    bf_err e;
    double t0 = bf_now();
    int rc = read_mvnx(path, o, &h, &c, &e);
    double dt = bf_now() - t0;
    TH_EQ(t, rc, code);
    TH_CHECK(t, contains(e.msg, path));
    if (what)
        TH_CHECK(t, contains(e.msg, what));
    if (what2)
        TH_CHECK(t, contains(e.msg, what2));
    if (getenv("MVNX_VERBOSE"))
        fprintf(stderr, "  [%.3f s] %s\n", dt, e.msg);
    coll_free(&c);
    mvnx_header_free(&h);
}

static void test_damaged(th_state *t)
{
    char src[512], p[512];
    size_t n;
    char *s = slurp(th_data(src, sizeof src, V4), &n);
    TH_CHECK(t, s != NULL);
    if (!s)
        return;

    /* truncated in the middle of motion frame 50 */
    const char *f50 = frame_at(s, 50);
    TH_CHECK(t, f50 != NULL);
    spit(th_tmp(p, sizeof p, "trunc.mvnx"), s, (size_t)(f50 - s) + 2000);
    expect_fail(t, p, NULL, BF_EX_DATAERR,
                "ends before </mvnx>: truncated, at motion frame index 50",
                "last complete motion frame: index 49");
    /* cut between two frames, and cut in the header */
    spit(th_tmp(p, sizeof p, "trunc2.mvnx"), s, (size_t)(f50 - s));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "ends before </mvnx>: truncated",
                "index 49");
    spit(th_tmp(p, sizeof p, "trunc3.mvnx"), s, 5000);
    expect_fail(t, p, NULL, BF_EX_DATAERR, "truncated", NULL);

    /* one orientation value missing in frame 5 */
    const char *o5 = orient_at(s, 5);
    spit_splice(th_tmp(p, sizeof p, "count.mvnx"), s, (size_t)(o5 - s), "",
                o5 + strlen("0.988107 "));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "motion frame index 5",
                "91 values, expected 92");

    /* a NaN quaternion in frame 7 */
    const char *o7 = orient_at(s, 7);
    spit_splice(th_tmp(p, sizeof p, "nan.mvnx"), s, (size_t)(o7 - s), "NaN",
                o7 + strlen("0.988107"));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "motion frame index 7",
                "not finite");

    /* a far-from-unit quaternion in frame 9; accepted with a wide limit */
    const char *o9 = orient_at(s, 9);
    spit_splice(th_tmp(p, sizeof p, "nonunit.mvnx"), s, (size_t)(o9 - s),
                "0.978107", o9 + strlen("0.988107"));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "motion frame index 9",
                "Pelvis) is not a unit quaternion");
    {
        mvnx_opts o;
        mvnx_opts_default(&o);
        o.max_norm_error = 0.02;
        mvnx_header h;
        coll c;
        bf_err e;
        TH_EQ(t, read_mvnx(p, &o, &h, &c, &e), 0);
        TH_EQ(t, c.n, 112);
        coll_free(&c);
        mvnx_header_free(&h);
        /* the limit is |norm - 1| itself: this quaternion (frame 9's
         * pelvis, as edited) passes just above it and fails just below */
        double dev = 1 - sqrt(0.978107 * 0.978107 + 0.016055 * 0.016055 +
                              0.140698 * 0.140698 + 0.046201 * 0.046201);
        o.max_norm_error = dev * 1.001;
        TH_EQ(t, read_mvnx(p, &o, &h, &c, &e), 0);
        coll_free(&c);
        mvnx_header_free(&h);
        o.max_norm_error = dev * 0.999;
        expect_fail(t, p, &o, BF_EX_DATAERR, "motion frame index 9",
                    "Pelvis) is not a unit quaternion");
    }

    /* a bad number token */
    spit_splice(th_tmp(p, sizeof p, "token.mvnx"), s, (size_t)(o9 - s),
                "0,988107", o9 + strlen("0.988107"));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "motion frame index 9",
                "'0,988107', not a number");

    /* missing frames 10..12 and 50: a gap list; accepted with allow_gaps */
    {
        const char *f10 = frame_at(s, 10), *f13 = frame_at(s, 13);
        const char *f51 = frame_at(s, 51);
        FILE *f = fopen(th_tmp(p, sizeof p, "gaps.mvnx"), "wb");
        fwrite(s, 1, (size_t)(f10 - s), f);
        fwrite(f13, 1, (size_t)(f50 - f13), f);
        fputs(f51, f);
        fclose(f);
        expect_fail(t, p, NULL, BF_EX_DATAERR, "2 gaps", "10-12 (line");
        expect_fail(t, p, NULL, BF_EX_DATAERR, "4 frames missing", ", 50 (line");
        mvnx_opts o;
        mvnx_opts_default(&o);
        o.allow_gaps = 1;
        mvnx_header h;
        coll c;
        bf_err e;
        TH_EQ(t, read_mvnx(p, &o, &h, &c, &e), 0);
        TH_EQ(t, c.n, 108);
        TH_EQ(t, h.n_gaps, 2);
        TH_EQ(t, h.n_missing, 4);
        TH_EQ(t, c.index[10], 13);
        coll_free(&c);
        mvnx_header_free(&h);
    }

    /* frames out of order: 20 after 21 */
    {
        const char *f20 = frame_at(s, 20), *f21 = frame_at(s, 21);
        const char *f22 = frame_at(s, 22);
        FILE *f = fopen(th_tmp(p, sizeof p, "order.mvnx"), "wb");
        fwrite(s, 1, (size_t)(f20 - s), f);
        fwrite(f21, 1, (size_t)(f22 - f21), f);
        fwrite(f20, 1, (size_t)(f21 - f20), f);
        fputs(f22, f);
        fclose(f);
        expect_fail(t, p, NULL, BF_EX_DATAERR,
                    "motion frame index 20 follows index 21", NULL);
    }

    /* no motion frames at all */
    {
        const char *f0 = frame_at(s, 0), *end = strstr(s, "</frames>");
        spit_splice(th_tmp(p, sizeof p, "noframes.mvnx"), s,
                    (size_t)(f0 - s), "", end);
        expect_fail(t, p, NULL, BF_EX_DATAERR, "no motion frames", NULL);
    }

    /* jointAngle missing in one frame only */
    {
        const char *f30 = frame_at(s, 30);
        const char *ja = strstr(f30, "<jointAngle>");
        const char *jend = strstr(ja, "</jointAngle>") + strlen("</jointAngle>");
        spit_splice(th_tmp(p, sizeof p, "nojoint.mvnx"), s, (size_t)(ja - s),
                    "", jend);
        expect_fail(t, p, NULL, BF_EX_DATAERR, "motion frame index 30 lacks "
                                               "jointAngle", NULL);
    }

    /* position missing in a calibration frame */
    {
        const char *cal = strstr(s, "type=\"tpose\"");
        const char *pos = strstr(cal, "<position>");
        const char *pend = strstr(pos, "</position>") + strlen("</position>");
        spit_splice(th_tmp(p, sizeof p, "calpos.mvnx"), s, (size_t)(pos - s),
                    "", pend);
        expect_fail(t, p, NULL, BF_EX_DATAERR,
                    "calibration frame 'tpose' has no <position>", NULL);
    }
    free(s);
}

static void test_not_mvnx(th_state *t)
{
    char p[512];
    const char *html = "<?xml version=\"1.0\"?>\n<html><body>x</body></html>\n";
    spit(th_tmp(p, sizeof p, "html.mvnx"), html, strlen(html));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "root element is <html>, not <mvnx>",
                NULL);

    const char *v2 = "<?xml version=\"1.0\"?>\n<mvnx version=\"2\">\n"
                     "<mvnxInfo frameCount=\"1\" frameRate=\"120\"/>\n"
                     "<F v=\"1 0 0 0 0 0 0\"/></mvnx>\n";
    spit(th_tmp(p, sizeof p, "v2.mvnx"), v2, strlen(v2));
    expect_fail(t, p, NULL, BF_EX_DATAERR,
                "MVNX version 2 (Moven 2008) is not supported; export "
                "version 3 or 4",
                NULL);
    const char *v2b = "<mvnx><mvnxInfo frameCount=\"1\"/></mvnx>";
    spit(th_tmp(p, sizeof p, "v2b.mvnx"), v2b, strlen(v2b));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "MVNX version 2 (Moven 2008)", NULL);
    const char *v7 = "<mvnx version=\"7\"><subject/></mvnx>";
    spit(th_tmp(p, sizeof p, "v7.mvnx"), v7, strlen(v7));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "MVNX version 7 is not supported",
                NULL);
    const char *nov = "<mvnx><subject frameRate=\"60\"/></mvnx>";
    spit(th_tmp(p, sizeof p, "nover.mvnx"), nov, strlen(nov));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "no version attribute", NULL);
    const char *noseg = "<mvnx version=\"4\"><subject frameRate=\"60\">"
                        "<frames/></subject></mvnx>";
    spit(th_tmp(p, sizeof p, "noseg.mvnx"), noseg, strlen(noseg));
    expect_fail(t, p, NULL, BF_EX_DATAERR, "<frames> before any <segments>",
                NULL);

    spit(th_tmp(p, sizeof p, "empty.mvnx"), "", 0);
    expect_fail(t, p, NULL, BF_EX_DATAERR, "empty", NULL);
    spit(th_tmp(p, sizeof p, "blank.mvnx"), "  \n\n", 4);
    expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);

    /* binary garbage (deterministic) */
    {
        char g[8192];
        unsigned long long x = 0x9E3779B97F4A7C15ULL;
        for (size_t i = 0; i < sizeof g; i++) {
            x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
            g[i] = (char)((x * 2685821657736338717ULL) >> 56);
        }
        spit(th_tmp(p, sizeof p, "garbage.mvnx"), g, sizeof g);
        expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);
        g[0] = '<'; /* garbage that starts like XML */
        spit(th_tmp(p, sizeof p, "garbage2.mvnx"), g, sizeof g);
        expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);
    }

    /* a missing file */
    expect_fail(t, th_tmp(p, sizeof p, "does-not-exist.mvnx"), NULL,
                BF_EX_NOINPUT, "cannot open", NULL);
}

static void test_hostile(th_state *t)
{
    char p[512];
    /* billion laughs: refused at the DOCTYPE, nothing expanded */
    {
        FILE *f = fopen(th_tmp(p, sizeof p, "laughs.mvnx"), "wb");
        fputs("<?xml version=\"1.0\"?>\n<!DOCTYPE mvnx [\n"
              "<!ENTITY lol \"lol\">\n", f);
        for (int i = 1; i <= 9; i++) {
            fprintf(f, "<!ENTITY lol%d \"", i);
            for (int k = 0; k < 10; k++) {
                if (i == 1)
                    fputs("&lol;", f);
                else
                    fprintf(f, "&lol%d;", i - 1);
            }
            fputs("\">\n", f);
        }
        fputs("]>\n<mvnx version=\"4\"><comment>&lol9;</comment></mvnx>\n", f);
        fclose(f);
        double t0 = bf_now();
        long rss0 = peak_rss_kb();
        expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);
        /* information only: time and memory of the refusal */
        printf("  billion laughs refused in %.4f s, peak RSS +%ld kB\n",
               bf_now() - t0, peak_rss_kb() - rss0);
    }
    /* external entity (XXE) */
    {
        const char *x = "<?xml version=\"1.0\"?>\n<!DOCTYPE mvnx [<!ENTITY x "
                        "SYSTEM \"file:///etc/passwd\">]>\n<mvnx version=\"4\">"
                        "<comment>&x;</comment></mvnx>\n";
        spit(th_tmp(p, sizeof p, "xxe.mvnx"), x, strlen(x));
        expect_fail(t, p, NULL, BF_EX_DATAERR, "DOCTYPE", NULL);
    }
    /* 100000 nested elements: libxml2's depth limit, no crash */
    {
        FILE *f = fopen(th_tmp(p, sizeof p, "deep.mvnx"), "wb");
        fputs("<mvnx version=\"4\">", f);
        for (int i = 0; i < 100000; i++)
            fputs("<a>", f);
        fclose(f);
        expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);
    }
    /* an undeclared entity in a value */
    {
        const char *x = "<mvnx version=\"4\"><comment>&foo;</comment></mvnx>";
        spit(th_tmp(p, sizeof p, "undecl.mvnx"), x, strlen(x));
        expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);
    }
    /* a 12 MB orientation text node (past libxml2's default text limit
     * or ours): an error, not a crash */
    {
        char src[512];
        size_t n;
        char *s = slurp(th_data(src, sizeof src, V4), &n);
        const char *o0 = orient_at(s, 0);
        FILE *f = fopen(th_tmp(p, sizeof p, "longtext.mvnx"), "wb");
        fwrite(s, 1, (size_t)(o0 - s), f);
        for (int i = 0; i < 1200000; i++)
            fputs("0.000000 ", f);
        fputs(o0, f);
        fclose(f);
        free(s);
        expect_fail(t, p, NULL, BF_EX_DATAERR, NULL, NULL);
    }
}

/* --- locale ------------------------------------------------------------ */

/* Switch to a comma-decimal locale: de_DE.UTF-8 if installed, else built
 * with localedef into BF_TMP (LOCPATH).  Returns 0 if none is available. */
static int comma_locale(void)
{
    if (setlocale(LC_ALL, "de_DE.UTF-8"))
        return 1;
    char dir[512], cmd[1200];
    th_tmp(dir, sizeof dir, "locale");
    mkdir(dir, 0777);
    snprintf(cmd, sizeof cmd,
             "localedef -i de_DE -f UTF-8 %s/de_DE.UTF-8 >/dev/null 2>&1",
             dir);
    setenv("LOCPATH", dir, 1);
    if (setlocale(LC_ALL, "de_DE.UTF-8")) /* built by an earlier run */
        return 1;
    if (system(cmd) != 0)
        return 0;
    return setlocale(LC_ALL, "de_DE.UTF-8") != NULL;
}

static void test_locale(th_state *t)
{
    char path[512];
    mvnx_header h0, h1;
    coll c0, c1;
    bf_err e;
    TH_EQ(t, read_mvnx(th_data(path, sizeof path, V4), NULL, &h0, &c0, &e), 0);
    if (!comma_locale()) {
        printf("  NOTE: no de_DE.UTF-8 locale (and localedef failed): "
               "locale test skipped\n");
        coll_free(&c0);
        mvnx_header_free(&h0);
        return;
    }
    TH_CHECK(t, strcmp(localeconv()->decimal_point, ",") == 0);
    TH_NEAR(t, strtod("0,5", NULL), 0.5, 0); /* the locale is active */
    int rc = read_mvnx(path, NULL, &h1, &c1, &e);
    setlocale(LC_ALL, "C");
    TH_EQ(t, rc, 0);
    TH_EQ(t, c1.n, c0.n);
    TH_NEAR(t, h1.frame_rate, 60, 0);
    if (c1.n == c0.n && c0.n) {
        TH_CHECK(t, memcmp(c0.q, c1.q, c0.n * 92 * sizeof(double)) == 0);
        TH_CHECK(t, memcmp(c0.p, c1.p, c0.n * 69 * sizeof(double)) == 0);
        TH_CHECK(t, memcmp(c0.ja, c1.ja, c0.n * 66 * sizeof(double)) == 0);
    }
    coll_free(&c0);
    coll_free(&c1);
    mvnx_header_free(&h0);
    mvnx_header_free(&h1);
}

/* --- streaming ------------------------------------------------------- */

/* Write an MVNX of n motion frames: the v4 header and calibration frames,
 * then frame 0 repeated with new index/time/ms (full = all elements, else
 * orientation + position only).  Returns the file size or 0. */
static size_t make_big(const char *out, long n, int full)
{
    char src[512];
    size_t len;
    char *s = slurp(th_data(src, sizeof src, V4), &len);
    if (!s)
        return 0;
    const char *f0 = frame_at(s, 0), *f1 = frame_at(s, 1);
    const char *body = strstr(f0, ">") + 1; /* after <frame ...> */
    const char *tail = strstr(s, "</frames>");
    const char *pend = strstr(body, "</position>") + strlen("</position>");
    const char *bend = full ? strstr(body, "</frame>") : pend;
    FILE *f = fopen(out, "wb");
    if (!f) {
        free(s);
        return 0;
    }
    fwrite(s, 1, (size_t)(f0 - s), f);
    for (long i = 0; i < n; i++) {
        long long ms = 1542082631842LL + (i * 1000 + 30) / 60;
        fprintf(f, "<frame time=\"%lld\" index=\"%ld\" tc=\"00:00:00:00\" "
                   "ms=\"%lld\" type=\"normal\">",
                ms - 1542082631842LL, i, ms);
        fwrite(body, 1, (size_t)(bend - body), f);
        fputs("\n\t\t\t</frame>\n\t\t\t", f);
    }
    (void)f1;
    fputs(tail, f);
    long size = ftell(f);
    fclose(f);
    free(s);
    return (size_t)size;
}

static void test_streaming(th_state *t)
{
    char p[512];
    const long N = 20000;
    size_t size = make_big(th_tmp(p, sizeof p, "big.mvnx"), N, 0);
    TH_CHECK(t, size > 0);
    mvnx_header h;
    coll c = {0};
    bf_err e;
    bf_err_clear(&e);
    long rss0 = peak_rss_kb();
    double t0 = bf_now();
    int rc = mvnx_read(p, NULL, &h, collect_cb, &c, &e);
    double dt = bf_now() - t0;
    TH_EQ(t, rc, 0);
    if (rc)
        fprintf(stderr, "     %s\n", e.msg);
    TH_EQ(t, c.n, N);
    TH_EQ(t, h.n_frames, N);
    TH_EQ(t, c.last_index, N - 1);
    TH_NEAR(t, c.q0_sum, N * 0.988107, 1e-6 * N);
    printf("  streaming: %ld frames, %.1f MB in %.2f s; peak RSS %ld kB "
           "before, %ld kB after (information)\n",
           N, size / 1e6, dt, rss0, peak_rss_kb());
    mvnx_header_free(&h);
    remove(p);
}

static int bench(long n)
{
    char p[512];
    size_t size = make_big(th_tmp(p, sizeof p, "bench.mvnx"), n, 1);
    if (!size)
        return 1;
    mvnx_header h;
    coll c = {0};
    bf_err e;
    bf_err_clear(&e);
    long rss0 = peak_rss_kb();
    double t0 = bf_now();
    int rc = mvnx_read(p, NULL, &h, collect_cb, &c, &e);
    double dt = bf_now() - t0;
    if (rc)
        fprintf(stderr, "%s\n", e.msg);
    printf("mvnx bench: %zu frames (full v4 layout), %.1f MB in %.2f s = "
           "%.0f MB/s, %.0f frames/s; peak RSS %ld kB (before read %ld kB)\n",
           c.n, size / 1e6, dt, size / 1e6 / dt, c.n / dt, peak_rss_kb(), rss0);
    mvnx_header_free(&h);
    remove(p);
    return rc ? 1 : 0;
}

/* --- CSV --------------------------------------------------------------- */

static const char *const excel[23] = {
    "Pelvis", "L5", "L3", "T12", "T8", "Neck", "Head", "Right Shoulder",
    "Right Upper Arm", "Right Forearm", "Right Hand", "Left Shoulder",
    "Left Upper Arm", "Left Forearm", "Left Hand", "Right Upper Leg",
    "Right Lower Leg", "Right Foot", "Right Toe", "Left Upper Leg",
    "Left Lower Leg", "Left Foot", "Left Toe"};

/* Write the quaternions of c as the CSV sheet.  sep, quote (0/1), crlf,
 * BOM, decimal comma; skip: a frame index to leave out (-1 none). */
static void write_csv(const char *path, const coll *c, char sep, int quote,
                      int crlf, int bom, int comma, long skip)
{
    FILE *f = fopen(path, "wb");
    const char *nl = crlf ? "\r\n" : "\n", *qu = quote ? "\"" : "";
    if (bom)
        fputs("\xEF\xBB\xBF", f);
    fprintf(f, "%sFrame%s", qu, qu);
    for (int s = 0; s < 23; s++)
        for (int k = 0; k < 4; k++)
            fprintf(f, "%c%s%s q%d%s", sep, qu, excel[s], k, qu);
    fputs(nl, f);
    for (size_t i = 0; i < c->n; i++) {
        if ((long)c->index[i] == skip)
            continue;
        fprintf(f, "%lld", c->index[i]);
        for (int k = 0; k < 92; k++) {
            char num[32];
            snprintf(num, sizeof num, "%.6f", c->q[92 * i + k]);
            if (comma)
                *strchr(num, '.') = ',';
            fprintf(f, "%c%s", sep, num);
        }
        fputs(nl, f);
    }
    fclose(f);
}

static int read_csv(const char *path, double rate, const mvnx_opts *o,
                    mvnx_header *h, coll *c, bf_err *e)
{
    memset(c, 0, sizeof *c);
    c->keep = 1;
    bf_err_clear(e);
    return mvnx_read_csv(path, rate, o, h, collect_cb, c, e);
}

static void expect_csv_fail(th_state *t, const char *path, double rate,
                            int code, const char *what, const char *what2)
{
    mvnx_header h;
    coll c;
    bf_err e;
    int rc = read_csv(path, rate, NULL, &h, &c, &e);
    TH_EQ(t, rc, code);
    TH_CHECK(t, contains(e.msg, path));
    if (what)
        TH_CHECK(t, contains(e.msg, what));
    if (what2)
        TH_CHECK(t, contains(e.msg, what2));
    if (getenv("MVNX_VERBOSE"))
        fprintf(stderr, "  %s\n", e.msg);
    coll_free(&c);
    mvnx_header_free(&h);
}

static void test_csv(th_state *t)
{
    char path[512], p[512];
    mvnx_header h0;
    coll c0;
    bf_err e;
    TH_EQ(t, read_mvnx(th_data(path, sizeof path, V4), NULL, &h0, &c0, &e), 0);
    struct { char sep; int quote, crlf, bom, comma; } v[] = {
        {',', 0, 0, 0, 0}, {';', 1, 1, 1, 0}, {'\t', 0, 0, 0, 0},
        {';', 0, 1, 0, 1}};
    for (size_t k = 0; k < BF_LEN(v); k++) {
        char name[32];
        snprintf(name, sizeof name, "quat%zu.csv", k);
        write_csv(th_tmp(p, sizeof p, name), &c0, v[k].sep, v[k].quote,
                  v[k].crlf, v[k].bom, v[k].comma, -1);
        mvnx_opts o;
        mvnx_opts_default(&o);
        o.csv_decimal_comma = v[k].comma;
        mvnx_header h;
        coll c;
        int rc = read_csv(p, 60, &o, &h, &c, &e);
        TH_EQ(t, rc, 0);
        if (rc)
            fprintf(stderr, "     %s\n", e.msg);
        TH_CHECK(t, strcmp(h.format, "csv") == 0);
        TH_EQ(t, h.version, 0);
        TH_NEAR(t, h.frame_rate, 60, 0);
        TH_EQ(t, h.n_segments, 23);
        TH_CHECK(t, h.n_segments == 23 &&
                        strcmp(h.segment_labels[9], "RightForeArm") == 0);
        TH_EQ(t, h.n_joints, 0);
        TH_EQ(t, h.n_calib, 0);
        TH_EQ(t, c.n, c0.n);
        TH_CHECK(t, !c.has_pos && !c.has_ja && !c.has_time && !c.has_epoch);
        if (c.n == c0.n) { /* the same doubles as the MVNX (6 decimals) */
            TH_CHECK(t, memcmp(c.q, c0.q, c.n * 92 * sizeof(double)) == 0);
            TH_CHECK(t, memcmp(c.index, c0.index, c.n * sizeof(long long)) == 0);
        }
        coll_free(&c);
        mvnx_header_free(&h);
    }
    /* under a comma-decimal locale the ',' CSV still reads the same */
    if (comma_locale()) {
        mvnx_header h;
        coll c;
        int rc = read_csv(th_tmp(p, sizeof p, "quat0.csv"), 60, NULL, &h, &c, &e);
        setlocale(LC_ALL, "C");
        TH_EQ(t, rc, 0);
        TH_CHECK(t, c.n == c0.n && memcmp(c.q, c0.q, c.n * 92 * sizeof(double)) == 0);
        coll_free(&c);
        mvnx_header_free(&h);
    }

    /* bad CSVs */
    th_tmp(p, sizeof p, "quat0.csv");
    expect_csv_fail(t, p, 0, BF_EX_USAGE, "no frame rate", NULL);
    write_csv(th_tmp(p, sizeof p, "gap.csv"), &c0, ',', 0, 0, 0, 0, 40);
    expect_csv_fail(t, p, 60, BF_EX_DATAERR, "1 gap", "40 (line 42)");
    {
        size_t n;
        char *s = slurp(th_tmp(p, sizeof p, "quat0.csv"), &n);
        char *hdr_end = strchr(s, '\n');
        /* swapped header columns */
        char *l5 = strstr(s, "L5 q0");
        l5[4] = '1';
        spit(th_tmp(p, sizeof p, "hdr.csv"), s, n);
        expect_csv_fail(t, p, 60, BF_EX_DATAERR, ":1: column 6 is 'L5 q1'",
                        "expected 'L5 q0'");
        l5[4] = '0';
        /* a short row on line 4 */
        char *l4 = strchr(strchr(hdr_end + 1, '\n') + 1, '\n') + 1;
        char *l4_end = strchr(l4, '\n');
        char *last = l4_end;
        while (*last != ',')
            last--;
        spit_splice(th_tmp(p, sizeof p, "short.csv"), s, (size_t)(last - s),
                    "", l4_end);
        expect_csv_fail(t, p, 60, BF_EX_DATAERR, ":4: 92 columns", NULL);
        /* NaN and a non-unit quaternion on line 3 */
        char *l3 = strchr(hdr_end + 1, '\n') + 1;
        char *v0 = strchr(l3, ',') + 1;
        spit_splice(th_tmp(p, sizeof p, "nan.csv"), s, (size_t)(v0 - s), "nan",
                    v0 + 8);
        expect_csv_fail(t, p, 60, BF_EX_DATAERR, ":3: motion frame index 1",
                        "not finite");
        spit_splice(th_tmp(p, sizeof p, "unit.csv"), s, (size_t)(v0 - s),
                    "0.5", v0 + 8);
        expect_csv_fail(t, p, 60, BF_EX_DATAERR, ":3: motion frame index 1",
                        "not a unit quaternion");
        spit_splice(th_tmp(p, sizeof p, "word.csv"), s, (size_t)(v0 - s),
                    "abc", v0 + 8);
        expect_csv_fail(t, p, 60, BF_EX_DATAERR, ":3: frame 1",
                        "'Pelvis q0' holds 'abc'");
        /* header only */
        spit(th_tmp(p, sizeof p, "hdronly.csv"), s, (size_t)(hdr_end - s) + 1);
        expect_csv_fail(t, p, 60, BF_EX_DATAERR, "no motion frames", NULL);
        free(s);
    }
    spit(th_tmp(p, sizeof p, "empty.csv"), "", 0);
    expect_csv_fail(t, p, 60, BF_EX_DATAERR, "empty", NULL);
    const char *other = "Frame,Pelvis x,Pelvis y,Pelvis z\n0,1,2,3\n";
    spit(th_tmp(p, sizeof p, "pos.csv"), other, strlen(other));
    expect_csv_fail(t, p, 60, BF_EX_DATAERR, "4 columns, expected 93", NULL);
    spit(th_tmp(p, sizeof p, "bin.csv"), "Frame\0\1\2", 8);
    expect_csv_fail(t, p, 60, BF_EX_DATAERR, "NUL byte", NULL);
    coll_free(&c0);
    mvnx_header_free(&h0);
}

/* --- one value too many, in every multi-value element ------------------ */

/* An element of the bad-input corpus: element `elem` of motion frame
 * `index` (>= 0), or of the calibration frame of type `calib`. */
typedef struct extra_site {
    const char *elem;      /* "orientation", "position", "jointAngle" */
    int index;             /* motion frame index, or -1: calibration */
    const char *calib;     /* calibration frame type when index < 0 */
    int values;            /* values the element must hold */
} extra_site;

/* Every multi-value element the reader reads: in a motion frame, and
 * (orientation, position) in a calibration frame.  Motion frames in the
 * middle of the recording (a frame turned into something else by a fuzz
 * mutation then leaves a gap, which is refused too). */
static const extra_site V3_SITES[] = {
    {"orientation", 1, NULL, 92}, {"position", 2, NULL, 69},
    {"jointAngle", 1, NULL, 66},  {"orientation", -1, "tpose", 92},
    {"position", -1, "npose", 69}};
static const extra_site V4_SITES[] = {
    {"orientation", 40, NULL, 92}, {"position", 41, NULL, 69},
    {"jointAngle", 42, NULL, 66},  {"orientation", -1, "identity", 92},
    {"position", -1, "tpose", 69}};
#define N_SITES(a) (sizeof(a) / sizeof(a)[0])

/* s with " 0.25" added at the end of the element of x: a malloc'd copy of
 * length *n; [*lo, *hi) are the element's bytes (tags included) in it.
 * NULL when s has no such element. */
static char *with_extra(const char *s, const extra_site *x, size_t *n,
                        size_t *lo, size_t *hi)
{
    static const char add[] = " 0.25";
    char pat[48];
    const char *f;
    if (x->index >= 0) {
        f = frame_at(s, x->index);
    } else {
        snprintf(pat, sizeof pat, "type=\"%s\"", x->calib);
        f = strstr(s, pat);
    }
    snprintf(pat, sizeof pat, "<%s>", x->elem);
    const char *op = f ? strstr(f, pat) : NULL;
    snprintf(pat, sizeof pat, "</%s>", x->elem);
    const char *cl = op ? strstr(op, pat) : NULL;
    if (!cl)
        return NULL;
    size_t len = strlen(s), cut = (size_t)(cl - s), k = sizeof add - 1;
    char *r = bf_malloc(len + k + 1);
    memcpy(r, s, cut);
    memcpy(r + cut, add, k);
    memcpy(r + cut + k, cl, len - cut + 1);
    *n = len + k;
    *lo = (size_t)(op - s);
    *hi = cut + k + strlen(pat);
    return r;
}

/* One value too many is refused, never truncated: the message names the
 * file, the frame, the element and both counts. */
static void test_extra_values(th_state *t)
{
    const char *files[2] = {V3, V4};
    const extra_site *sites[2] = {V3_SITES, V4_SITES};
    size_t n_sites[2] = {N_SITES(V3_SITES), N_SITES(V4_SITES)};
    char src[512], p[512];
    for (int fi = 0; fi < 2; fi++) {
        size_t len;
        char *s = slurp(th_data(src, sizeof src, files[fi]), &len);
        TH_CHECK(t, s != NULL);
        for (size_t k = 0; s && k < n_sites[fi]; k++) {
            const extra_site *x = &sites[fi][k];
            size_t n, lo, hi;
            char *m = with_extra(s, x, &n, &lo, &hi);
            if (!TH_CHECK(t, m != NULL))
                continue;
            spit(th_tmp(p, sizeof p, "extra.mvnx"), m, n);
            char where[64], what[96];
            if (x->index >= 0)
                snprintf(where, sizeof where, "motion frame index %d: ",
                         x->index);
            else
                snprintf(where, sizeof where, "calibration frame '%s': ",
                         x->calib);
            snprintf(what, sizeof what, "<%s> has %d values, expected %d",
                     x->elem, x->values + 1, x->values);
            expect_fail(t, p, NULL, BF_EX_DATAERR, where, what);
            free(m);
        }
        free(s);
    }
    /* the CSV sheet: a row with one column too many */
    coll c0;
    mvnx_header h0;
    bf_err e;
    TH_EQ(t, read_mvnx(th_data(src, sizeof src, V4), NULL, &h0, &c0, &e), 0);
    write_csv(th_tmp(p, sizeof p, "extra0.csv"), &c0, ',', 0, 0, 0, 0, -1);
    coll_free(&c0);
    mvnx_header_free(&h0);
    size_t n;
    char *s = slurp(p, &n);
    char *l3 = strchr(strchr(s, '\n') + 1, '\n') + 1; /* line 3 */
    char *l3_end = strchr(l3, '\n');
    spit_splice(th_tmp(p, sizeof p, "extra.csv"), s, (size_t)(l3_end - s),
                ",0.25", l3_end);
    expect_csv_fail(t, p, 60, BF_EX_DATAERR, ":3: 94 columns", "expected 93");
    free(s);
}

/* --- round trip through the project's MVNX writer ---------------------- */

static double urand(unsigned long long *x)
{
    *x ^= *x >> 12, *x ^= *x << 25, *x ^= *x >> 27;
    return (double)((*x * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

static void test_writer_roundtrip(th_state *t)
{
    enum { N = 300 };
    char p[512];
    static double q[N][92], pos[N][69];
    double cq[92], cp[69];
    unsigned long long seed = 12345;
    for (int i = 0; i < N; i++)
        for (int s = 0; s < 23; s++) {
            double *x = q[i] + 4 * s, nrm = 0;
            for (int k = 0; k < 4; k++)
                x[k] = urand(&seed), nrm += x[k] * x[k];
            for (int k = 0; k < 4; k++)
                x[k] /= sqrt(nrm);
            for (int k = 0; k < 3; k++)
                pos[i][3 * s + k] = 2 * urand(&seed);
        }
    for (int s = 0; s < 23; s++) {
        cq[4 * s] = 1, cq[4 * s + 1] = cq[4 * s + 2] = cq[4 * s + 3] = 0;
        cp[3 * s] = 0.01 * s, cp[3 * s + 1] = 0, cp[3 * s + 2] = 1;
    }
    mw_header wh = {240, "roundtrip", "a & b < c", "today", "FullBody"};
    mw_writer *w;
    bf_err e;
    bf_err_clear(&e);
    int rc = mw_open(th_tmp(p, sizeof p, "roundtrip.mvnx"), &wh, &w, &e);
    TH_EQ(t, rc, 0);
    if (rc)
        return;
    mw_calibration(w, "identity", cq, cp, &e);
    mw_calibration(w, "tpose", cq, cp, &e);
    for (int i = 0; i < N; i++)
        mw_frame(w, i, i * 1000.0 / 240, q[i], pos[i], &e);
    TH_EQ(t, mw_close(w, &e), 0);
    mvnx_header h;
    coll c;
    rc = read_mvnx(p, NULL, &h, &c, &e);
    TH_EQ(t, rc, 0);
    if (rc)
        fprintf(stderr, "     %s\n", e.msg);
    TH_EQ(t, h.version, 4);
    TH_NEAR(t, h.frame_rate, 240, 0);
    TH_CHECK(t, h.comment && strcmp(h.comment, "a & b < c") == 0);
    TH_EQ(t, h.n_calib, 2);
    TH_EQ(t, h.n_joints, 22);
    int jl = h.n_joints == 22;
    for (int j = 0; jl && j < 22; j++)
        jl = strcmp(h.joint_labels[j], mw_joint_label(j)) == 0;
    TH_CHECK(t, jl);
    TH_EQ(t, c.n, N);
    if (c.n == N) {
        double dq = 0, dp = 0;
        for (int i = 0; i < N; i++) {
            for (int k = 0; k < 92; k++)
                dq = fmax(dq, fabs(c.q[92 * i + k] - q[i][k]));
            for (int k = 0; k < 69; k++)
                dp = fmax(dp, fabs(c.p[69 * i + k] - pos[i][k]));
        }
        TH_CHECK(t, dq <= 5.0000001e-7); /* the writer's 6 decimals */
        TH_CHECK(t, dp <= 5.0000001e-7);
        TH_EQ(t, c.index[N - 1], N - 1);
        TH_NEAR(t, c.time[N - 1], (long)((N - 1) * 1000.0 / 240 + 0.5), 0);
    }
    coll_free(&c);
    mvnx_header_free(&h);
}

/* --- mutation fuzzing (deterministic): never a crash, always 0 or 65 ---- */

/* Apply 1-4 random edits of src into dst.  keep (NULL: none) is a byte
 * range [keep[0], keep[1]) of src that no edit touches; it is moved along
 * as edits before it shift the text. */
static void mutate_keep(char *dst, size_t *n, const char *src, size_t len,
                        unsigned long long *seed, size_t cap, size_t *keep)
{
    static const char alpha[] = "<>/\"= .-+0123456789eEnaNI&;#x!?[]\n\t";
    memcpy(dst, src, len);
    *n = len;
    int ops = 1 + (int)((urand(seed) + 1) * 2);
    for (int o = 0; o < ops && *n > 16; o++) {
        size_t at = (size_t)((urand(seed) + 1) / 2 * (double)(*n - 1));
        size_t span = 1 + (size_t)((urand(seed) + 1) * 40);
        int op = (int)((urand(seed) + 1) * 2.5);
        if (at + span > *n)
            span = *n - at;
        if (keep) {
            size_t end = op == 3 ? *n : at + span; /* truncate: to the end */
            if (at < keep[1] && end > keep[0])
                continue;                          /* would touch it */
            if (at < keep[0] && op == 1)
                keep[0] -= span, keep[1] -= span;
            else if (at < keep[0] && op == 2 && *n + span < cap)
                keep[0] += span, keep[1] += span;
        }
        if (op == 0) { /* overwrite bytes */
            for (size_t k = 0; k < span && k < 4; k++)
                dst[at + k] = alpha[(size_t)((urand(seed) + 1) / 2 *
                                             (sizeof alpha - 1.001))];
        } else if (op == 1) { /* delete */
            memmove(dst + at, dst + at + span, *n - at - span);
            *n -= span;
        } else if (op == 2 && *n + span < cap) { /* duplicate */
            memmove(dst + at + span, dst + at, *n - at);
            *n += span;
        } else if (op == 3) { /* truncate */
            *n = at + 1;
        } else { /* random byte */
            dst[at] = (char)(urand(seed) * 128);
        }
    }
}

static void mutate(char *dst, size_t *n, const char *src, size_t len,
                   unsigned long long *seed, size_t cap)
{
    mutate_keep(dst, n, src, len, seed, cap, NULL);
}

/* Fuzz seeds with one value too many in one element each (V3_SITES):
 * every mutant that leaves that element intact must still be refused (it
 * holds 93, 70 or 67 values, which no segment or joint count makes
 * right); none may be read by dropping the extra value. */
static void test_fuzz_extra_seeds(th_state *t)
{
    char src[512], p[512];
    size_t len;
    char *s = slurp(th_data(src, sizeof src, V3), &len);
    TH_CHECK(t, s != NULL);
    if (!s)
        return;
    const char *env = getenv("MVNX_FUZZ");
    const int N = env && atoi(env) > 0 ? atoi(env) / 3 + 1 : 100;
    unsigned long long seed = 0xBADC0DE;
    int total_read = 0;
    th_tmp(p, sizeof p, "fuzzx.mvnx");
    for (size_t k = 0; k < N_SITES(V3_SITES); k++) {
        size_t n0, lo, hi, n;
        char *m = with_extra(s, &V3_SITES[k], &n0, &lo, &hi);
        if (!TH_CHECK(t, m != NULL))
            continue;
        size_t cap = 2 * n0 + 4096;
        char *buf = bf_malloc(cap);
        int read_ok = 0, bad_code = 0, no_msg = 0;
        for (int i = 0; i < N; i++) {
            size_t keep[2] = {lo, hi};
            /* mutant 0 is the seed itself */
            if (i == 0)
                memcpy(buf, m, n0), n = n0;
            else
                mutate_keep(buf, &n, m, n0, &seed, cap, keep);
            spit(p, buf, n);
            mvnx_header h;
            coll c;
            bf_err e;
            int rc = read_mvnx(p, NULL, &h, &c, &e);
            read_ok += rc == 0;
            bad_code += rc != 0 && rc != BF_EX_DATAERR;
            no_msg += rc && !strstr(e.msg, p);
            coll_free(&c);
            mvnx_header_free(&h);
        }
        total_read += read_ok;
        TH_EQ(t, read_ok, 0);
        if (read_ok || bad_code || no_msg)
            fprintf(stderr, "  seed with an extra value in <%s>: %d of %d "
                    "mutants read\n", V3_SITES[k].elem, read_ok, N);
        TH_EQ(t, bad_code, 0);
        TH_EQ(t, no_msg, 0);
        free(buf);
        free(m);
    }
    printf("  fuzz MVNX, seeds with an extra value: %zu seeds x %d mutants, "
           "%d read\n", N_SITES(V3_SITES), N, total_read);
    free(s);
}

static void test_fuzz(th_state *t)
{
    char src[512], p[512];
    size_t len, n;
    char *s = slurp(th_data(src, sizeof src, V3), &len);
    TH_CHECK(t, s != NULL);
    if (!s)
        return;
    size_t cap = 2 * len + 4096;
    char *buf = bf_malloc(cap);
    unsigned long long seed = 0xC0FFEE;
    const char *env = getenv("MVNX_FUZZ"); /* more mutants: MVNX_FUZZ=N */
    const int N = env && atoi(env) > 0 ? atoi(env) : 300;
    int bad_code = 0, no_msg = 0, ok = 0, refused = 0;
    th_tmp(p, sizeof p, "fuzz.mvnx");
    for (int i = 0; i < N; i++) {
        mutate(buf, &n, s, len, &seed, cap);
        spit(p, buf, n);
        mvnx_header h;
        coll c;
        bf_err e;
        int rc = read_mvnx(p, NULL, &h, &c, &e);
        if (rc == 0)
            ok++;
        else if (rc == BF_EX_DATAERR)
            refused++;
        else
            bad_code++;
        if (rc && (!e.msg[0] || !strstr(e.msg, p)))
            no_msg++;
        coll_free(&c);
        mvnx_header_free(&h);
    }
    TH_EQ(t, bad_code, 0);
    TH_EQ(t, no_msg, 0);
    TH_CHECK(t, refused > N / 3); /* the mutations do damage */
    printf("  fuzz MVNX: %d mutants, %d read, %d refused\n", N, ok, refused);

    /* the same on a CSV */
    coll c0;
    mvnx_header h0;
    bf_err e;
    TH_EQ(t, read_mvnx(th_data(src, sizeof src, V4), NULL, &h0, &c0, &e), 0);
    write_csv(th_tmp(p, sizeof p, "fuzzsrc.csv"), &c0, ';', 1, 1, 0, 0, -1);
    coll_free(&c0);
    mvnx_header_free(&h0);
    free(s);
    free(buf);
    s = slurp(p, &len);
    cap = 2 * len + 4096;
    buf = bf_malloc(cap);
    th_tmp(p, sizeof p, "fuzz.csv");
    bad_code = no_msg = ok = refused = 0;
    for (int i = 0; i < N; i++) {
        mutate(buf, &n, s, len, &seed, cap);
        spit(p, buf, n);
        mvnx_header h;
        coll c;
        int rc = read_csv(p, 60, NULL, &h, &c, &e);
        ok += rc == 0;
        refused += rc == BF_EX_DATAERR;
        bad_code += rc != 0 && rc != BF_EX_DATAERR;
        no_msg += rc && !strstr(e.msg, p);
        coll_free(&c);
        mvnx_header_free(&h);
    }
    TH_EQ(t, bad_code, 0);
    TH_EQ(t, no_msg, 0);
    TH_CHECK(t, refused > N / 3);
    printf("  fuzz CSV: %d mutants, %d read, %d refused\n", N, ok, refused);
    free(s);
    free(buf);
}


/* --- number forms ------------------------------------------------------ */

typedef struct forms { size_t n, bad, packed; char tok[2000][32]; } forms;

/* Every jointAngle value equals strtod's double for its token, bit for
 * bit, and when packed, the token's digits at the element's decimals. */
static int forms_cb(void *ctx, const mvnx_header *h, const mvnx_frame *f,
                    bf_err *e)
{
    forms *F = ctx;
    const mvnx_values *v = &f->field[MVNX_JOINT_ANGLE];
    (void)h, (void)e;
    for (int i = 0; i < v->n; i++) {
        size_t at = (size_t)f->index * 66 + (size_t)i;
        if (at >= F->n)
            continue;
        double want = strtod(F->tok[at], NULL);
        F->bad += memcmp(&want, &v->v[i], sizeof want) != 0;
        if (v->packed) {
            /* digits of the token, scaled to the element's decimals */
            const char *q = F->tok[at];
            int neg = *q == '-', k = -1;
            long long m = 0;
            q += *q == '-' || *q == '+';
            for (; *q; q++) {
                if (*q == '.') {
                    k = 0;
                    continue;
                }
                m = 10 * m + (*q - '0');
                k += k >= 0;
            }
            for (k = k < 0 ? 0 : k; k < v->decimals; k++)
                m *= 10;
            F->bad += (neg ? -m : m) != v->packed[i];
            F->packed++;
        }
    }
    return 0;
}

/* Number forms of every length the readers take apart digit by digit or
 * eight at a time: integer parts of 0 to 9 digits, 0 to 9 decimals,
 * signs, leading zeros, "5." and ".5", exponents. */
static void test_number_forms(th_state *t)
{
    char src[512], p[512];
    size_t len;
    char *s = slurp(th_data(src, sizeof src, V4), &len);
    TH_CHECK(t, s != NULL);
    if (!s)
        return;
    forms *F = calloc(1, sizeof *F);
    unsigned long long x = 0x1234567ULL;
    for (size_t i = 0; i < 20 * 66; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        int ni = (int)(x % 10), nf = (int)((x >> 8) % 10), form = (int)((x >> 16) % 16);
        char *o = F->tok[i];
        if (form == 0) {
            snprintf(o, 32, "%.3e", (double)(x % 100000) / 7.0);
        } else {
            int k = 0;
            if (form & 1)
                o[k++] = '-';
            else if (form == 2)
                o[k++] = '+';
            for (int d = 0; d < ni; d++)
                o[k++] = (char)('0' + (x >> (20 + 3 * d)) % 10);
            if (nf || ni == 0 || form == 4) {
                o[k++] = '.';
                for (int d = 0; d < nf; d++)
                    o[k++] = (char)('0' + (x >> (30 + 3 * d)) % 10);
            }
            if (ni == 0 && nf == 0)
                o[k++] = '0';
            o[k] = '\0';
        }
    }
    F->n = 20 * 66;
    /* write the tokens into the jointAngle of motion frames 0..19 */
    FILE *f = fopen(th_tmp(p, sizeof p, "forms.mvnx"), "wb");
    const char *at = s;
    for (int fr = 0; fr < 20; fr++) {
        const char *fs = frame_at(s, fr), *ja = strstr(fs, "<jointAngle>");
        const char *je = strstr(ja, "</jointAngle>");
        fwrite(at, 1, (size_t)(ja - at) + strlen("<jointAngle>"), f);
        for (int k = 0; k < 66; k++)
            fprintf(f, k ? " %s" : "%s", F->tok[fr * 66 + k]);
        at = je;
    }
    fputs(at, f);
    fclose(f);
    mvnx_header h;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, mvnx_read(p, NULL, &h, forms_cb, F, &e), 0);
    TH_EQ(t, F->bad, 0);
    TH_CHECK(t, F->packed == 0); /* exponents in each frame: no packing */
    mvnx_header_free(&h);
    /* the same without exponents: every frame packs */
    for (size_t i = 0; i < F->n; i++)
        if (strchr(F->tok[i], 'e'))
            snprintf(F->tok[i], 32, "%zu.25", i);
    f = fopen(p, "wb");
    at = s;
    for (int fr = 0; fr < 20; fr++) {
        const char *fs = frame_at(s, fr), *ja = strstr(fs, "<jointAngle>");
        const char *je = strstr(ja, "</jointAngle>");
        fwrite(at, 1, (size_t)(ja - at) + strlen("<jointAngle>"), f);
        for (int k = 0; k < 66; k++)
            fprintf(f, k ? " %s" : "%s", F->tok[fr * 66 + k]);
        at = je;
    }
    fputs(at, f);
    fclose(f);
    F->bad = F->packed = 0;
    bf_err_clear(&e);
    TH_EQ(t, mvnx_read(p, NULL, &h, forms_cb, F, &e), 0);
    TH_EQ(t, F->bad, 0);
    TH_EQ(t, F->packed, 20 * 66);
    mvnx_header_free(&h);
    free(F);
    free(s);
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--bench") == 0)
        return bench(atol(argv[2]));
    if (argc == 4 && strcmp(argv[1], "--make-big") == 0)
        return make_big(argv[3], atol(argv[2]), 1) ? 0 : 1;
    th_state t = TH_INIT("test_mvnx");
    TH_RUN(&t, test_v4_real);
    TH_RUN(&t, test_v3_real);
    TH_RUN(&t, test_damaged);
    TH_RUN(&t, test_extra_values);
    TH_RUN(&t, test_not_mvnx);
    TH_RUN(&t, test_hostile);
    TH_RUN(&t, test_locale);
    TH_RUN(&t, test_streaming);
    TH_RUN(&t, test_csv);
    TH_RUN(&t, test_writer_roundtrip);
    TH_RUN(&t, test_fuzz);
    TH_RUN(&t, test_fuzz_extra_seeds);
    TH_RUN(&t, test_number_forms);
    return th_done(&t);
}
