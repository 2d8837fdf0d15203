/* test_pca_stages.c - the pca, similarity and dofrank stages on synthetic
 * sessions: a turn driven by one planted component among symmetric ones,
 * constant wrists, and bad input.  Fixtures are written with the session
 * API; stages run from $BF_BIN (default build/bin). */
#include "harness.h"
#include "bf.h"
#include "session.h"
#include "skel.h"

#include <string.h>
#include <hdf5.h>
#include <sys/wait.h>

enum { M = SK_NDOF };

static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

enum fixture { FX_TURN, FX_SHORT, FX_NAN, FX_CONSTANT, FX_NO_EULER };

/* The planted turning pattern (antisymmetric under the mirror rule:
 * midline theta/psi, R.phi = -L.phi, R.psi = L.psi), unit norm. */
static void turn_pattern(double p[M])
{
    memset(p, 0, M * sizeof *p);
    p[sk_dof_index("Neck.psi")] = 0.55;
    p[sk_dof_index("Neck.theta")] = 0.30;
    p[sk_dof_index("RightHip.phi")] = -0.45;
    p[sk_dof_index("LeftHip.phi")] = 0.45;
    p[sk_dof_index("RightHip.psi")] = -0.2;
    p[sk_dof_index("LeftHip.psi")] = -0.2;
    double nn = 0;
    for (int k = 0; k < M; k++)
        nn += p[k] * p[k];
    for (int k = 0; k < M; k++)
        p[k] /= sqrt(nn);
}

/* A session file whose /euler holds n frames at fs Hz. */
static int make_session(const char *path, enum fixture fx, size_t n, double fs)
{
    ss_file *s = NULL;
    bf_err e;
    bf_err_clear(&e);
    remove(path);
    double *a = bf_malloc(M * n * sizeof *a), *t = bf_malloc(n * sizeof *t);
    double *yaw = bf_malloc(n * sizeof *yaw);
    double box[M], P1[M], P2[M] = {0}, P3[M] = {0};
    sk_box_pose(box);
    turn_pattern(P1);
    P2[sk_dof_index("RightElbow.phi")] = P2[sk_dof_index("LeftElbow.phi")] = sqrt(0.5);
    P3[sk_dof_index("RightKnee.phi")] = P3[sk_dof_index("LeftKnee.phi")] = 0.6;
    P3[sk_dof_index("Lumbar.phi")] = sqrt(1 - 0.72);
    unsigned long long seed = 42;
    for (size_t j = 0; j < n; j++) {
        double tt = (double)j / fs, w = 2 * BF_PI;
        t[j] = 10.0 + tt;
        double a1 = 0.35 * sin(w * 0.25 * tt) + 0.08 * sin(w * 0.6 * tt + 1);
        double a2 = 0.15 * sin(w * 0.7 * tt);
        double a3 = 0.10 * sin(w * 1.1 * tt + 0.5);
        yaw[j] = 0.8 * sin(w * 0.25 * tt - 0.5) + 0.02 * urand(&seed);
        for (int k = 0; k < M; k++) {
            int wrist = k / 3 == SK_R_WRIST || k / 3 == SK_L_WRIST;
            double x = box[k] + a1 * P1[k] + a2 * P2[k] + a3 * P3[k];
            if (!wrist)
                x += 2e-4 * urand(&seed);
            a[k * n + j] = fx == FX_CONSTANT ? box[k] : x;
        }
    }
    if (fx == FX_NAN)
        a[sk_dof_index("RightKnee.phi") * n + n / 2] = NAN;
    const char *names[M];
    for (int k = 0; k < M; k++)
        names[k] = sk_dof_name(k);
    int rc = ss_begin(path, fx == FX_NO_EULER ? "xsens" : "euler",
                      SS_CREATE_YES, 0, &s, &e);
    if (!rc && fx == FX_NO_EULER)
        rc = ss_write_vector(s, "/xsens/time", n, t, "s", &e);
    else if (!rc)
        rc = ss_write_matrix(s, "/euler/angles", M, n, a, "rad", &e) ||
             ss_write_vector(s, "/euler/time", n, t, "s", &e) ||
             ss_write_vector(s, "/euler/yaw_rate", n, yaw, "rad/s", &e) ||
             ss_write_strings(s, "/euler/dof_names", M, names, &e) ||
             ss_attach_scale(s, "/euler/angles", 0, "/euler/dof_names", "dof", &e) ||
             ss_attach_scale(s, "/euler/angles", 1, "/euler/time", "time", &e);
    if (!rc) {
        ss_prov p = {.program = fx == FX_NO_EULER ? "xsens2h5" : "euler",
                     .version = BF_VERSION, .config_yaml = "{}\n",
                     .n_inputs = 0, .inputs = NULL, .input_hashes = NULL};
        rc = ss_provenance(s, &p, &e) || ss_commit(s, "test fixture", &e);
    }
    if (rc)
        fprintf(stderr, "fixture %s: %s\n", path, e.msg);
    ss_close(s);
    free(a);
    free(t);
    free(yaw);
    return rc;
}

/* Run a stage; its stdout+stderr go to log.  Returns the exit status. */
static int run(const char *stage, const char *args, const char *log)
{
    char cmd[2048];
    const char *bin = getenv("BF_BIN");
    snprintf(cmd, sizeof cmd, "%s/%s %s >%s 2>&1", bin ? bin : "build/bin",
             stage, args, log);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int log_has(const char *log, const char *needle)
{
    FILE *f = fopen(log, "r");
    char buf[16384];
    size_t n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f)
        fclose(f);
    buf[n] = 0;
    if (!strstr(buf, needle)) {
        fprintf(stderr, "     log %s lacks '%s':\n%s\n", log, needle, buf);
        return 0;
    }
    return 1;
}

static double *read_ds(const char *path, const char *ds, size_t *rows,
                       size_t *cols)
{
    ss_file *s;
    bf_err e;
    double *d = NULL;
    bf_err_clear(&e);
    if (ss_open_read(path, &s, &e) == 0) {
        if (ss_read_matrix(s, ds, 0, 0, rows, cols, &d, &e))
            fprintf(stderr, "     %s\n", e.msg);
        ss_close(s);
    } else {
        fprintf(stderr, "     %s\n", e.msg);
    }
    return d;
}

static char ses[512], cfgp[512], lg[512];
static const size_t NF = 960; /* 16 s at 60 Hz */
static const double FS = 60.0;

static void test_pca_stage(th_state *t)
{
    char args[1200];
    th_tmp(ses, sizeof ses, "pca_stage.h5");
    th_tmp(cfgp, sizeof cfgp, "pca_stage.yaml");
    th_tmp(lg, sizeof lg, "pca_stage.log");
    FILE *f = fopen(cfgp, "w");
    fputs("similarity:\n  n: [0, 1, 2, 45]\n  trim: 2\n"
          "dofrank:\n  trim: 2\n  runs:\n"
          "    top: {component: 1, top: 3}\n"
          "    head_and_hips: {component: 1, engage: [\"Neck.*\", \"*Hip.*\"]}\n"
          "    no_head: {component: 1, exclude: [\"Neck.*\"]}\n"
          "    paper_names: {component: 1, engage: [Head, RightHip, LeftHip]}\n", f);
    fclose(f);
    TH_EQ(t, make_session(ses, FX_TURN, NF, FS), 0);
    snprintf(args, sizeof args, "-v --config %s %s", cfgp, ses);
    TH_EQ(t, run("pca", args, lg), 0);
    size_t r, c;
    double *pc = read_ds(ses, "/pca/pc", &r, &c);
    double *ctl = read_ds(ses, "/pca/control_signals", &r, &c);
    double *neu = read_ds(ses, "/pca/neutral_pose", &r, &c);
    double *ang = read_ds(ses, "/euler/angles", &r, &c);
    double *tp = read_ds(ses, "/pca/time", &r, &c);
    double *te = read_ds(ses, "/euler/time", &r, &c);
    double *fd = read_ds(ses, "/pca/dominant_frequency", &r, &c);
    double *yc = read_ds(ses, "/pca/yaw_coherence", &r, &c);
    double *ex = read_ds(ses, "/pca/explained", &r, &c);
    TH_CHECK(t, pc && ctl && neu && ang && tp && te && fd && yc && ex);
    if (pc && ctl && neu && ang && tp && te && fd && yc && ex) {
        double P1[M], cs = 0, rec = 0;
        turn_pattern(P1);
        for (int k = 0; k < M; k++)
            cs += P1[k] * pc[k * M + 0];
        printf("  pca stage: PC1 . planted %.6f, explained %.3f, dominant "
               "%.4f Hz, coherence with yaw rate %.3f\n", cs, ex[0], fd[0], yc[0]);
        TH_CHECK(t, fabs(cs) > 0.999);
        TH_NEAR(t, fd[0], 0.25, 0.01);
        TH_CHECK(t, yc[0] > 0.8);
        /* Eq. 3 to the storage precision of the control signals (float32,
         * schema/pca.yaml): each within 2^-24 of its value, so the
         * reconstruction within 2^-24 sum_i |PC_ki alpha_i| (+ double
         * rounding); a wrong PC or signal is off by far more */
        double worst_ratio = 0;
        for (size_t k = 0; k < M; k++)
            for (size_t j = 0; j < NF; j++) {
                double x = neu[k], bound = 1e-12;
                for (size_t i = 0; i < M; i++) {
                    x += pc[k * M + i] * ctl[i * NF + j];
                    bound += 0x1p-24 * fabs(pc[k * M + i] * ctl[i * NF + j]);
                }
                rec = fmax(rec, fabs(x - ang[k * NF + j]));
                worst_ratio = fmax(worst_ratio,
                                   fabs(x - ang[k * NF + j]) / bound);
            }
        printf("  pca stage: Eq. 3 reconstruction within %.3g rad, %.2f of "
               "the float32 bound\n", rec, worst_ratio);
        TH_CHECK(t, worst_ratio <= 1);
        TH_CHECK(t, rec < 1e-6);
        TH_CHECK(t, memcmp(tp, te, NF * sizeof *tp) == 0);
    }
    free(pc), free(ctl), free(neu), free(ang), free(tp), free(te);
    free(fd), free(yc), free(ex);
    TH_CHECK(t, log_has(lg, "PCA (SVD"));
    /* unchanged inputs and settings: up to date */
    TH_EQ(t, run("pca", args, lg), 0);
    TH_CHECK(t, log_has(lg, "up to date"));
}

static void test_similarity_stage(th_state *t)
{
    char args[1200];
    snprintf(args, sizeof args, "-v --config %s %s", cfgp, ses);
    TH_EQ(t, run("similarity", args, lg), 0);
    size_t r, c, rn, cn, ro, co;
    double *sim = read_ds(ses, "/similarity/sim", &r, &c);
    double *n = read_ds(ses, "/similarity/n", &rn, &cn);
    double *om = read_ds(ses, "/similarity/omega", &ro, &co);
    double *ref = read_ds(ses, "/similarity/reference", &r, &c);
    TH_CHECK(t, sim && n && om && ref);
    if (sim && n && om && ref) {
        printf("  similarity: Sim_0 %.3f Sim_1 %.4f Sim_2 %.4f Sim_45 %.3f\n",
               sim[0], sim[1], sim[2], sim[3]);
        TH_EQ(t, rn, 4);
        TH_EQ(t, (long)n[3], 45);
        TH_CHECK(t, sim[0] == 0.0);
        TH_CHECK(t, sim[3] == 1.0);
        TH_CHECK(t, sim[1] > 0.9);
        TH_CHECK(t, sim[2] > 0.9);
        TH_EQ(t, co, NF);
        TH_CHECK(t, memcmp(om + 3 * NF, ref, NF * sizeof *ref) == 0);
        double peak = 0;
        for (size_t j = 0; j < NF; j++)
            peak = fmax(peak, fabs(ref[j]));
        printf("  similarity: peak |Omega_45| %.3f rad/s\n", peak);
        TH_CHECK(t, peak > 0.05); /* the planted component turns the body */
    }
    free(sim), free(n), free(om), free(ref);
}

static void test_dofrank_stage(th_state *t)
{
    char args[1200];
    snprintf(args, sizeof args, "-v --config %s %s", cfgp, ses);
    TH_EQ(t, run("dofrank", args, lg), 0);
    size_t r, c, rm, cm;
    double *m = read_ds(ses, "/dofrank/top/m", &rm, &cm);
    double *st = read_ds(ses, "/dofrank/top/sim", &r, &c);
    double *hh = read_ds(ses, "/dofrank/head_and_hips/sim", &r, &c);
    double *nh = read_ds(ses, "/dofrank/no_head/sim", &r, &c);
    double *s1 = read_ds(ses, "/similarity/sim", &r, &c);
    double *pn = read_ds(ses, "/dofrank/paper_names/sim", &r, &c);
    TH_CHECK(t, m && st && hh && nh && s1 && pn);
    if (m && st && hh && nh && s1 && pn) {
        /* the paper's joint names select the same DOFs as the globs */
        TH_CHECK(t, pn[0] == hh[0]);
        printf("  dofrank: top 1..3 Sim %.3f %.3f %.3f; head+hips %.4f; "
               "no head %.4f; all DOFs %.4f\n", st[0], st[1], st[2], hh[0],
               nh[0], s1[1]);
        TH_EQ(t, rm, 3);
        TH_EQ(t, (long)m[0], 1);
        TH_EQ(t, (long)m[2], 3);
        /* the planted pattern lives in head and hips only */
        TH_NEAR(t, hh[0], s1[1], 0.02);
        TH_CHECK(t, hh[0] > 0.9);
    }
    free(m), free(st), free(hh), free(nh), free(s1), free(pn);
    ss_file *s;
    bf_err e;
    char **names = NULL;
    size_t nn = 0;
    bf_err_clear(&e);
    if (ss_open_read(ses, &s, &e) == 0) {
        if (ss_read_strings(s, "/dofrank/top/dofs", &nn, &names, &e) == 0) {
            TH_EQ(t, nn, 3);
            TH_CHECK(t, strcmp(names[0], "Neck.psi") == 0);
            ss_free_strings(names, nn);
        }
        ss_close(s);
    }
    TH_EQ(t, e.code, 0);
}

static void test_bad_input(th_state *t)
{
    char s2[512], args[1200], bad[512];
    th_tmp(s2, sizeof s2, "pca_bad.h5");
    th_tmp(bad, sizeof bad, "pca_bad.yaml");
    snprintf(args, sizeof args, "-q %s", s2);

    TH_EQ(t, make_session(s2, FX_NO_EULER, 100, FS), 0);
    TH_EQ(t, run("pca", args, lg), BF_EX_NOINPUT);
    TH_CHECK(t, log_has(lg, "/euler/angles"));
    TH_EQ(t, run("similarity", args, lg), BF_EX_NOINPUT);
    TH_CHECK(t, log_has(lg, "/pca/"));

    TH_EQ(t, make_session(s2, FX_TURN, 30, FS), 0);
    TH_EQ(t, run("pca", args, lg), BF_EX_DATAERR);
    TH_CHECK(t, log_has(lg, "30 frames"));

    TH_EQ(t, make_session(s2, FX_NAN, 200, FS), 0);
    TH_EQ(t, run("pca", args, lg), BF_EX_DATAERR);
    TH_CHECK(t, log_has(lg, "RightKnee.phi"));

    TH_EQ(t, make_session(s2, FX_CONSTANT, 200, FS), 0);
    TH_EQ(t, run("pca", args, lg), BF_EX_DATAERR);
    TH_CHECK(t, log_has(lg, "constant"));

    /* a window too short, a glob matching nothing, a bad run */
    TH_EQ(t, make_session(s2, FX_TURN, 200, FS), 0);
    snprintf(args, sizeof args, "-q --set pca.window.duration=0.5 %s", s2);
    TH_EQ(t, run("pca", args, lg), BF_EX_DATAERR);
    TH_CHECK(t, log_has(lg, "window"));
    FILE *f = fopen(bad, "w");
    fputs("pca:\n  exclude: [\"Nope.*\"]\n"
          "dofrank:\n  runs:\n    both: {component: 1, top: 3, engage: [\"Neck.*\"]}\n", f);
    fclose(f);
    snprintf(args, sizeof args, "-q --config %s %s", bad, s2);
    TH_EQ(t, run("pca", args, lg), BF_EX_USAGE);
    TH_CHECK(t, log_has(lg, "pca.exclude: no DOF matches 'Nope.*'"));
    TH_EQ(t, run("dofrank", args, lg), BF_EX_USAGE);
    TH_CHECK(t, log_has(lg, "either 'top'"));
    /* every DOF-selecting key names itself and the selector that matched
     * nothing (exit 64) */
    snprintf(args, sizeof args, "-q --set 'pca.weights={Nope: 0}' %s", s2);
    TH_EQ(t, run("pca", args, lg), BF_EX_USAGE);
    TH_CHECK(t, log_has(lg, "pca.weights.Nope: no DOF matches 'Nope'"));
    snprintf(args, sizeof args, "-q --set 'dofrank.runs={r: {component: 1, "
             "exclude: [Neck.*, RightHipp]}}' %s", s2);
    TH_EQ(t, run("dofrank", args, lg), BF_EX_USAGE);
    TH_CHECK(t, log_has(lg, "dofrank.runs.r.exclude: no DOF matches "
                            "'RightHipp'; did you mean"));
    /* the paper's alias in pca.weights: Head = the three Neck DOFs, so
     * weight 0 on it is the same analysis as excluding Neck.* */
    char s3[512];
    th_tmp(s3, sizeof s3, "pca_bad_alias.h5");
    TH_EQ(t, make_session(s3, FX_TURN, 200, FS), 0);
    snprintf(args, sizeof args, "-q --set 'pca.weights={Head: 0}' %s", s3);
    TH_EQ(t, run("pca", args, lg), 0);
    snprintf(args, sizeof args, "-q --set 'pca.exclude=[\"Neck.*\"]' %s", s2);
    TH_EQ(t, run("pca", args, lg), 0);
    {
        size_t r2, c2, r3, c3;
        double *p2 = read_ds(s2, "/pca/pc", &r2, &c2);
        double *p3 = read_ds(s3, "/pca/pc", &r3, &c3);
        TH_CHECK(t, p2 && p3 && r2 == r3 && c2 == c3 &&
                        memcmp(p2, p3, r2 * c2 * sizeof *p2) == 0);
        /* and it excluded something: a Neck DOF moves in its own unit
         * component */
        int unit = 0;
        for (int i = 0; p3 && i < M; i++)
            unit |= fabs(p3[sk_dof_index("Neck.psi") * M + i]) == 1.0;
        TH_CHECK(t, unit);
        free(p2), free(p3);
    }
    /* exclusion and a window work; excluded neck rows are unit vectors */
    snprintf(args, sizeof args,
             "-q --set 'pca.exclude=[\"Neck.*\"]' --set pca.window.start=0.5 %s", s2);
    TH_EQ(t, run("pca", args, lg), 0);
    size_t r, c;
    double *tp = read_ds(s2, "/pca/time", &r, &c);
    TH_CHECK(t, tp && r == 170);
    free(tp);
}

int main(int argc, char **argv)
{
    /* Benchmark fixture: test_pca_stages --make-session PATH SECONDS FS
     * writes the synthetic turning session (45 x SECONDS*FS frames). */
    if (argc == 5 && strcmp(argv[1], "--make-session") == 0) {
        double secs = atof(argv[3]), fs = atof(argv[4]);
        if (!(secs > 0 && fs > 0))
            return 64;
        return make_session(argv[2], FX_TURN, (size_t)lround(secs * fs), fs) ? 1 : 0;
    }
    /* Test fixture: test_pca_stages --link PATH SRC DST adds a hard link
     * DST (any name HDF5 takes, e.g. hostile ones no stage would write) to
     * the object SRC of a session, as a file made elsewhere could have. */
    if (argc == 5 && strcmp(argv[1], "--link") == 0) {
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
        hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
        H5Pset_file_locking(fapl, 0, 1);
        hid_t f = H5Fopen(argv[2], H5F_ACC_RDWR, fapl);
        H5Pclose(fapl);
        int bad = f < 0 || H5Lcreate_hard(f, argv[3], f, argv[4], H5P_DEFAULT,
                                          H5P_DEFAULT) < 0;
        if (f >= 0 && H5Fclose(f) < 0)
            bad = 1;
        return bad ? 1 : 0;
    }
    th_state t = TH_INIT("test_pca_stages");
    TH_RUN(&t, test_pca_stage);
    TH_RUN(&t, test_similarity_stage);
    TH_RUN(&t, test_dofrank_stage);
    TH_RUN(&t, test_bad_input);
    return th_done(&t);
}
