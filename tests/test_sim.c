/* test_sim.c - the sim stage end to end: fixture sessions written with the
 * session API, the stage run as users run it ($BF_BIN/sim), outputs read
 * back and checked against physics and the pose-program identities:
 * Eq. 5 with n = 45 flies exactly like the recorded joint angles, the
 * validation RMS is what the datasets say, a symmetric pose does not
 * turn, a pattern and its mirror turn opposite ways (model.md 7), segment
 * positions are rigid where they must be; bad settings and missing inputs
 * fail with located messages. */
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "bf.h"
#include "config.h"
#include "session.h"
#include "skel.h"

enum { NF = 960 }; /* 4 s at 240 Hz */

static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

static int write_group(const char *path, const char *stage, enum ss_create cr,
                       int (*fill)(ss_file *, bf_err *), bf_err *e)
{
    ss_file *s = NULL;
    const char *const inputs[1] = {"fixture"};
    const uint64_t hashes[1] = {0};
    ss_prov p = {stage, BF_VERSION, "fixture: 1\n", 1, inputs, hashes};
    int rc = ss_begin(path, stage, cr, 5, &s, e);
    if (!rc)
        rc = fill(s, e);
    if (!rc)
        rc = ss_provenance(s, &p, e);
    if (!rc)
        rc = ss_commit(s, "test_sim fixture", e);
    ss_close(s);
    return rc;
}

/* The fixture's recording: neutral = box, orthonormal PCs (random, PC1 a
 * turning-like antisymmetric vector), smooth control signals. */
typedef struct fixture {
    double pc[SK_NDOF * SK_NDOF], neutral[SK_NDOF];
    double control[SK_NDOF * NF], time[NF], angles[SK_NDOF * NF], yaw[NF];
} fixture;

static fixture FX;

static void make_fixture(void)
{
    unsigned long long seed = 99;
    double cols[SK_NDOF][SK_NDOF];
    for (int i = 0; i < SK_NDOF; i++)
        for (int k = 0; k < SK_NDOF; k++)
            cols[i][k] = urand(&seed);
    for (int i = 0; i < SK_NDOF; i++) {
        for (int j = 0; j < i; j++) {
            double d = 0;
            for (int k = 0; k < SK_NDOF; k++)
                d += cols[i][k] * cols[j][k];
            for (int k = 0; k < SK_NDOF; k++)
                cols[i][k] -= d * cols[j][k];
        }
        double n = 0;
        for (int k = 0; k < SK_NDOF; k++)
            n += cols[i][k] * cols[i][k];
        for (int k = 0; k < SK_NDOF; k++)
            FX.pc[k * SK_NDOF + i] = cols[i][k] /= sqrt(n);
    }
    sk_box_pose(FX.neutral);
    for (int j = 0; j < NF; j++) {
        FX.time[j] = j / 240.0;
        FX.yaw[j] = 0.3 * sin(2 * BF_PI * 0.25 * FX.time[j]);
    }
    for (int i = 0; i < SK_NDOF; i++)
        for (int j = 0; j < NF; j++)
            FX.control[i * NF + j] = (i == 0 ? 0.3 : 0.02) *
                                     sin(2 * BF_PI * (0.3 + 0.1 * i) * FX.time[j] + i);
    for (int k = 0; k < SK_NDOF; k++)
        for (int j = 0; j < NF; j++) {
            double q = FX.neutral[k];
            for (int i = 0; i < SK_NDOF; i++)
                q += FX.pc[k * SK_NDOF + i] * FX.control[i * NF + j];
            FX.angles[k * NF + j] = q;
        }
}

static int fill_euler(ss_file *s, bf_err *e)
{
    return ss_write_matrix(s, "/euler/angles", SK_NDOF, NF, FX.angles, "rad", e) ||
           ss_write_vector(s, "/euler/time", NF, FX.time, "s", e) ||
           ss_write_vector(s, "/euler/yaw_rate", NF, FX.yaw, "rad/s", e);
}

static int fill_pca(ss_file *s, bf_err *e)
{
    return ss_write_matrix(s, "/pca/pc", SK_NDOF, SK_NDOF, FX.pc, "1", e) ||
           ss_write_vector(s, "/pca/neutral_pose", SK_NDOF, FX.neutral, "rad", e) ||
           ss_write_matrix(s, "/pca/control_signals", SK_NDOF, NF, FX.control, "rad", e) ||
           ss_write_vector(s, "/pca/time", NF, FX.time, "s", e);
}

static const char *bin(void)
{
    const char *b = getenv("BF_BIN");
    return b ? b : "build/bin";
}

/* Run sim with args; stderr+stdout to log.  Returns the exit status. */
static int run_sim(const char *args, const char *log)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s/sim %s >%s 2>&1", bin(), args, log);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int log_has(const char *log, const char *what)
{
    char buf[8192];
    FILE *f = fopen(log, "r");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strstr(buf, what) != NULL;
}

static double *read_ds(ss_file *s, const char *name, size_t *rows, size_t *cols)
{
    double *d = NULL;
    bf_err e;
    bf_err_clear(&e);
    if (ss_read_matrix(s, name, 0, 0, rows, cols, &d, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return NULL;
    }
    return d;
}

static char SES[512], NOPCA[512], CFG[512], LOG[512];

static void write_config(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static void test_runs(th_state *t)
{
    char cwd[1024], pub[1300], text[8192], args[2048];
    bf_err e;
    bf_err_clear(&e);
    if (!getcwd(cwd, sizeof cwd))
        cwd[0] = '\0';
    snprintf(pub, sizeof pub, "%s/%s/published_patterns.yaml", cwd,
             getenv("BF_TESTDATA") ? getenv("BF_TESTDATA") : "tests/data");
    unlink(SES);
    TH_EQ(t, write_group(SES, "euler", SS_CREATE_YES, fill_euler, &e), 0);
    TH_EQ(t, write_group(SES, "pca", SS_CREATE_NO, fill_pca, &e), 0);
    if (e.code)
        fprintf(stderr, "%s\n", e.msg);
    snprintf(text, sizeof text,
             "sim:\n"
             "  runs:\n"
             "    recorded: {recorded: true, trim: 2, record_segments: true}\n"
             "    recon45:\n"
             "      program: {neutral: pca, terms: [{reconstruct: {last: 45}}]}\n"
             "      validate: true\n"
             "      trim: 2\n"
             "    still: {program: {neutral: box}, duration: 2, trim: 2}\n"
             "    turn:\n"
             "      program: {neutral: box, terms: [{pattern: {file: %s, name: instructor.PC1},"
             " signal: {step: {amplitude: 0.5, rise: 0.2}}}]}\n"
             "      duration: 2\n"
             "      trim: 2\n"
             "      momentum: full\n"
             "    turn_rigid:\n"
             "      program: {neutral: box, terms: [{pattern: {file: %s, name: instructor.PC1},"
             " signal: {step: {amplitude: 0.5, rise: 0.2}}}]}\n"
             "      duration: 2\n"
             "      trim: 2\n"
             "      momentum: rigid\n"
             "    mirror:\n"
             "      program: {neutral: box, terms: [{pattern: {file: %s, name: instructor.PC1, mirror: true},"
             " signal: {step: {amplitude: 0.5, rise: 0.2}}}]}\n"
             "      duration: 2\n"
             "      trim: 2\n"
             "      momentum: full\n"
             "    eq04: {program: %s/configs/programs/eq04_animation.yaml, duration: 1, trim: 1, dt: 0.005}\n",
             pub, pub, pub, cwd);
    write_config(CFG, text);
    snprintf(args, sizeof args, "--config %s %s", CFG, SES);
    int rc = run_sim(args, LOG);
    TH_EQ(t, rc, 0);
    if (rc) {
        char cat[1200];
        snprintf(cat, sizeof cat, "cat %s >&2", LOG);
        if (system(cat)) {}
        return;
    }
    TH_CHECK(t, log_has(LOG, "run recorded: yaw rate RMS difference"));

    ss_file *s = NULL;
    TH_EQ(t, ss_open_read(SES, &s, &e), 0);
    if (!s)
        return;
    size_t r1, c1, r2, c2, r3, c3;
    double *time = read_ds(s, "/sim/recorded/time", &r1, &c1);
    double *yr = read_ds(s, "/sim/recorded/yaw_rate", &r1, &c1);
    double *ym = read_ds(s, "/sim/recorded/yaw_rate_measured", &r2, &c2);
    double *y45 = read_ds(s, "/sim/recon45/yaw_rate", &r3, &c3);
    /* the replay lasts the whole recording: N samples at 1/240 s */
    TH_EQ(t, r1, NF);
    TH_EQ(t, r3, NF);
    if (time && yr && ym && y45 && r1 == NF && r3 == NF) {
        TH_NEAR(t, time[NF - 1], (NF - 1) / 240.0, 1e-9);
        /* Eq. 5, n = 45, is the recorded pose: the same flight */
        double d = 0, ymax = 0, se = 0, me = 0;
        for (size_t j = 0; j < NF; j++) {
            d = fmax(d, fabs(yr[j] - y45[j]));
            ymax = fmax(ymax, fabs(yr[j]));
            se += (yr[j] - ym[j]) * (yr[j] - ym[j]);
            me = fmax(me, fabs(ym[j] - FX.yaw[j])); /* measured, at t0 + t */
        }
        TH_CHECK(t, ymax > 1e-3); /* the recorded motion does turn */
        TH_CHECK(t, d < 1e-9 * fmax(1, ymax));
        TH_CHECK(t, me < 1e-12);
        double rms;
        TH_EQ(t, ss_read_attr_double(s, "/sim/recorded", "yaw_rate_rms", &rms, &e), 0);
        TH_NEAR(t, rms, sqrt(se / NF), 1e-12);
        double rms45;
        TH_EQ(t, ss_read_attr_double(s, "/sim/recon45", "yaw_rate_rms", &rms45, &e), 0);
        TH_NEAR(t, rms45, rms, 1e-9);
        double settled;
        TH_EQ(t, ss_read_attr_double(s, "/sim/recorded", "trim_settled", &settled, &e), 0);
    }
    free(time), free(yr), free(ym), free(y45);

    /* a left-right symmetric pose in still air does not turn (model.md 7.3) */
    double *ys = read_ds(s, "/sim/still/yaw_rate", &r1, &c1);
    double *hp = read_ds(s, "/sim/still/horizontal_position", &r2, &c2);
    if (ys && hp) {
        double m = 0, lat = 0;
        for (size_t j = 0; j < r1; j++)
            m = fmax(m, fabs(ys[j]));
        for (size_t j = 0; j < r2; j++)
            lat = fmax(lat, fabs(hp[2 * j + 1]));
        TH_CHECK(t, m < 1e-9);
        TH_EQ(t, c2, 2);
        TH_CHECK(t, lat < 1e-9);
    }
    free(ys), free(hp);

    /* a pattern and its mirror image turn opposite ways (model.md 7.4) */
    double *yt = read_ds(s, "/sim/turn/yaw_rate", &r1, &c1);
    double *ymi = read_ds(s, "/sim/mirror/yaw_rate", &r2, &c2);
    if (yt && ymi && r1 == r2) {
        double m = 0, d = 0;
        for (size_t j = 0; j < r1; j++) {
            m = fmax(m, fabs(yt[j]));
            d = fmax(d, fabs(yt[j] + ymi[j]));
        }
        TH_CHECK(t, m > 1e-2);
        TH_CHECK(t, d < 1e-9 * fmax(1, m));
        TH_EQ(t, r1, 481); /* 2 s at 1/240 s: 480 steps, 481 samples */
    }
    /* the paper's rigid formulation (runs.<run>.momentum): no counter-
     * rotation while the limbs move (model.md 4); the same turn after */
    double *yr2 = read_ds(s, "/sim/turn_rigid/yaw_rate", &r2, &c2);
    if (yt && yr2 && r1 == r2) {
        double during = 0;
        for (size_t j = 0; j <= 48; j++) /* the 0.2 s rise */
            during = fmax(during, fabs(yt[j] - yr2[j]));
        double end = fabs(yt[r1 - 1] - yr2[r1 - 1]);
        printf("  step of PC1: full - rigid yaw rate up to %.3f rad/s during "
               "the rise, %.4f rad/s at 2 s (of %.3f)\n", during, end,
               yt[r1 - 1]);
        TH_CHECK(t, during > 0.05);
        TH_CHECK(t, end < 0.1 * fabs(yt[r1 - 1]));
    }
    char *mo = NULL;
    TH_EQ(t, ss_read_attr_string(s, "/sim/turn_rigid", "momentum", &mo, &e), 0);
    TH_CHECK(t, mo && strcmp(mo, "rigid") == 0);
    free(mo);
    mo = NULL;
    TH_EQ(t, ss_read_attr_string(s, "/sim/turn", "momentum", &mo, &e), 0);
    TH_CHECK(t, mo && strcmp(mo, "full") == 0);
    free(mo);
    free(yt), free(ymi), free(yr2);

    /* segments: N x 16 x 3 positions, unit quaternions, rigid pelvis */
    int rank;
    size_t dims[3];
    double *sp = NULL, *sq = NULL, *q = NULL;
    TH_EQ(t, ss_read(s, "/sim/recorded/segment_position", &rank, dims, &sp, &e), 0);
    TH_EQ(t, rank, 3);
    TH_CHECK(t, dims[0] == NF && dims[1] == SK_NSEG && dims[2] == 3);
    TH_EQ(t, ss_read(s, "/sim/recorded/segment_quaternion", &rank, dims, &sq, &e), 0);
    q = read_ds(s, "/sim/recorded/quaternion", &r1, &c1);
    if (sp && sq && q && dims[0] == NF) {
        double hw = 0, qn = 0, pq = 0;
        for (size_t j = 0; j < NF; j++) {
            const double *a = &sp[(j * SK_NSEG + SK_R_THIGH) * 3];
            const double *b = &sp[(j * SK_NSEG + SK_L_THIGH) * 3];
            hw = fmax(hw, fabs(sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                    (a[2] - b[2]) * (a[2] - b[2])) - 0.18));
            for (int sg = 0; sg < SK_NSEG; sg++) {
                const double *u = &sq[(j * SK_NSEG + sg) * 4];
                qn = fmax(qn, fabs(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3] - 1));
            }
            /* the pelvis segment frame is B: its quaternion is q_IB (up to sign) */
            const double *u = &sq[(j * SK_NSEG) * 4], *v = &q[4 * j];
            double dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2] + u[3] * v[3];
            pq = fmax(pq, 1 - fabs(dot));
        }
        TH_CHECK(t, hw < 1e-9);
        TH_CHECK(t, qn < 1e-12);
        TH_CHECK(t, pq < 1e-12);
    }
    free(sp), free(sq), free(q);
    size_t ra, ca;
    double *ang = read_ds(s, "/sim/recorded/angles", &ra, &ca);
    TH_CHECK(t, ang && ra == SK_NDOF && ca == NF);
    free(ang);
    /* the eq04 program from configs/ flew with the session's PC1 */
    double *te = read_ds(s, "/sim/eq04/time", &r1, &c1);
    TH_EQ(t, r1, 201);
    free(te);
    char *desc = NULL;
    TH_EQ(t, ss_read_attr_string(s, "/sim/eq04", "description", &desc, &e), 0);
    TH_CHECK(t, desc && strstr(desc, "Eq. 4"));
    free(desc);
    ss_close(s);

    /* unchanged settings and inputs: up to date */
    TH_EQ(t, run_sim(args, LOG), 0);
    TH_CHECK(t, log_has(LOG, "up to date"));
}

static void test_bad(th_state *t)
{
    char args[2048];
    bf_err e;
    bf_err_clear(&e);
    unlink(NOPCA);
    TH_EQ(t, write_group(NOPCA, "euler", SS_CREATE_YES, fill_euler, &e), 0);
    /* dt not positive: config error located in the file */
    write_config(CFG, "sim:\n  runs:\n    a: {program: {neutral: box}, dt: -0.01}\n");
    snprintf(args, sizeof args, "--config %s %s", CFG, NOPCA);
    TH_EQ(t, run_sim(args, LOG), BF_EX_USAGE);
    TH_CHECK(t, log_has(LOG, ":3:") && log_has(LOG, "sim.runs.a.dt"));
    /* a program needing /pca on a session without it */
    write_config(CFG, "sim:\n  runs:\n    a:\n      program:\n        terms:\n"
                      "          - {pattern: {pc: 2}, signal: {sine: {amplitude: 1, frequency: 1}}}\n");
    TH_EQ(t, run_sim(args, LOG), BF_EX_NOINPUT);
    TH_CHECK(t, log_has(LOG, ":6:") && log_has(LOG, "sim.runs.a.program.terms[0].pattern.pc") &&
                    log_has(LOG, "/pca"));
    /* a signal without amplitude, an unknown pattern form */
    write_config(CFG, "sim:\n  runs:\n    a:\n      program:\n        terms:\n"
                      "          - {pattern: {pc: 2}, signal: {sine: {frequency: 1}}}\n");
    TH_EQ(t, run_sim(args, LOG), BF_EX_USAGE);
    TH_CHECK(t, log_has(LOG, "missing key 'amplitude'"));
    write_config(CFG, "sim:\n  runs:\n    a:\n      program:\n        terms:\n"
                      "          - {pattern: {pca: 2}, signal: {constant: 1}}\n");
    TH_EQ(t, run_sim(args, LOG), BF_EX_USAGE);
    TH_CHECK(t, log_has(LOG, "did you mean 'pc'"));
    /* a program and the recorded flag together */
    write_config(CFG, "sim:\n  runs:\n    a: {recorded: true, program: {neutral: box}}\n");
    TH_EQ(t, run_sim(args, LOG), BF_EX_USAGE);
    TH_CHECK(t, log_has(LOG, "recorded: true"));
    /* --print-config works without a session */
    write_config(CFG, "sim:\n  runs:\n    a: {program: {neutral: box}}\n");
    snprintf(args, sizeof args, "--config %s --print-config", CFG);
    TH_EQ(t, run_sim(args, LOG), 0);
    TH_CHECK(t, log_has(LOG, "neutral: box") && log_has(LOG, "dt:"));
    /* a missing session */
    snprintf(args, sizeof args, "--config %s %s.missing", CFG, NOPCA);
    TH_EQ(t, run_sim(args, LOG), BF_EX_NOINPUT);
}

int main(void)
{
    th_state t = TH_INIT("test_sim");
    th_tmp(SES, sizeof SES, "sim_session.h5");
    th_tmp(NOPCA, sizeof NOPCA, "sim_nopca.h5");
    th_tmp(CFG, sizeof CFG, "sim_config.yaml");
    th_tmp(LOG, sizeof LOG, "sim_log.txt");
    make_fixture();
    TH_RUN(&t, test_runs);
    TH_RUN(&t, test_bad);
    return th_done(&t);
}
