/* test_pose.c - the pose-program language (lib/pose.h): the paper's
 * Eq. 4, 5, 8, 10, 11, 17, 18 and the Section 4.3 edits, as written in
 * configs/programs/, checked against the arithmetic; DOF selection; file
 * patterns; bad input with located messages (posecfg.h over pose.h; the
 * pose core alone is test_posecore). */
#include "harness.h"
#include "bf.h"
#include "config.h"
#include "inputs.h"
#include "pose.h"
#include "posecfg.h"
#include "signals.h"
#include "skel.h"

#define PROG(name) "configs/programs/" name

enum { NF = 2400 }; /* 10 s at 240 Hz */

/* Deterministic numbers in [-1, 1). */
static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

/* Column i (0-based) of the env's PC matrix. */
static void pc_col(const pose_env *env, int i, double v[SK_NDOF])
{
    for (int k = 0; k < SK_NDOF; k++)
        v[k] = env->pc[k * SK_NDOF + i];
}

/* Published pattern (degrees per rad) read straight from the YAML text by
 * the config module, independent of pose.c. */
static void published(const char *who, const char *pc, double v[SK_NDOF])
{
    char path[256];
    cfg_doc *d;
    bf_err e;
    bf_err_clear(&e);
    memset(v, 0, SK_NDOF * sizeof *v);
    if (cfg_load(th_data(path, sizeof path, "published_patterns.yaml"), &d, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return;
    }
    cfg_sec *p = cfg_sub(cfg_sub(cfg_root(d), who, NULL), pc, NULL);
    for (int k = 0; k < SK_NDOF; k++) {
        double deg;
        if (cfg_kind(p, sk_dof_name(k)) == CFG_SCALAR &&
            cfg_double(p, sk_dof_name(k), 0, -360, 360, NULL, &deg, &e) == 0)
            v[k] = deg * BF_DEG;
    }
    cfg_free(d);
}

/* A session-like env: orthonormal PCs whose first columns follow the
 * published patterns (Gram-Schmidt keeps PC1's direction exactly),
 * neutral = box pose + offsets, smooth control signals, and the joint
 * angles of Eq. 3 they compose. */
static void make_env(pose_env *env)
{
    unsigned long long seed = 12345;
    double cols[SK_NDOF][SK_NDOF];
    pose_env_init(env);
    env->source = "test.h5";
    for (int i = 0; i < SK_NDOF; i++)
        for (int k = 0; k < SK_NDOF; k++)
            cols[i][k] = urand(&seed);
    published("instructor", "PC1", cols[0]);
    published("elite", "PC2", cols[1]);
    published("elite", "PC3", cols[2]);
    published("student", "PC6", cols[5]);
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
        for (int k = 0; k < SK_NDOF; k++) {
            cols[i][k] /= sqrt(n);
            env->pc[k * SK_NDOF + i] = cols[i][k];
        }
    }
    sk_box_pose(env->neutral);
    for (int k = 0; k < SK_NDOF; k++)
        env->neutral[k] += 0.05 * urand(&seed);
    env->has_pca = 1;
    env->n_frames = env->n_angle_frames = NF;
    env->control = bf_malloc(SK_NDOF * NF * sizeof *env->control);
    env->time = bf_malloc(NF * sizeof *env->time);
    env->angles = bf_malloc(SK_NDOF * NF * sizeof *env->angles);
    env->angle_time = bf_malloc(NF * sizeof *env->angle_time);
    for (int j = 0; j < NF; j++)
        env->time[j] = env->angle_time[j] = 3.0 + j / 240.0;
    for (int i = 0; i < SK_NDOF; i++) {
        double f = 0.1 + 0.05 * i, a = 0.5 / (1 + i), ph = urand(&seed);
        for (int j = 0; j < NF; j++)
            env->control[i * NF + j] = a * sin(2 * BF_PI * f * j / 240.0 + ph);
    }
    for (int k = 0; k < SK_NDOF; k++)
        for (int j = 0; j < NF; j++) {
            double q = env->neutral[k];
            for (int i = 0; i < SK_NDOF; i++)
                q += env->pc[k * SK_NDOF + i] * env->control[i * NF + j];
            env->angles[k * NF + j] = q;
        }
}

/* Parse a program from a file and bind it; NULL on failure (printed). */
static pose_program *load_program(const char *path, const pose_env *env,
                                  cfg_doc **doc)
{
    pose_program *pp = NULL;
    bf_err e;
    bf_err_clear(&e);
    if (cfg_load(path, doc, &e) == 0 &&
        pose_program_parse_section(cfg_root(*doc), &pp, &e) == 0 &&
        cfg_finish(cfg_root(*doc), &e) == 0 && pose_program_bind(pp, env, &e) == 0)
        return pp;
    fprintf(stderr, "%s: %s\n", path, e.msg);
    pose_program_free(pp);
    return NULL;
}

/* Parse and bind a program given as YAML text (document root). */
static int text_program(const char *text, const pose_env *env,
                        pose_program **pp, cfg_doc **doc, bf_err *e)
{
    bf_err_clear(e);
    *pp = NULL;
    *doc = NULL;
    if (cfg_load_string("prog.yaml", text, doc, e) ||
        pose_program_parse_section(cfg_root(*doc), pp, e) ||
        cfg_finish(cfg_root(*doc), e) || pose_program_bind(*pp, env, e))
        return e->code;
    return 0;
}

static double max_diff(const double *a, const double *b)
{
    double m = 0;
    for (int k = 0; k < SK_NDOF; k++) {
        double d = fabs(a[k] - b[k]);
        m = d > m || isnan(d) ? (isnan(d) ? INFINITY : d) : m;
    }
    return m;
}

/* max that propagates NaN (fmax would drop it) */
static double wmax(double a, double b) { return isnan(a) || isnan(b) ? NAN : a > b ? a : b; }

static double norm(const double *v)
{
    double s = 0;
    for (int k = 0; k < SK_NDOF; k++)
        s += v[k] * v[k];
    return sqrt(s);
}

/* --- the paper's equations ------------------------------------------- */

static void test_eq04(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL, *wrap = NULL;
    bf_err e;
    make_env(&env);
    /* through a run-style include: program: PATH */
    bf_err_clear(&e);
    pose_program *pp = NULL;
    TH_EQ(t, cfg_load_string("run.yaml", "program: " PROG("eq04_animation.yaml") "\n",
                             &wrap, &e), 0);
    TH_EQ(t, pose_program_parse(cfg_root(wrap), "program", &pp, &e), 0);
    if (!pp)
        goto done;
    const char *const *files;
    TH_EQ(t, pose_program_files(pp, &files), 1);
    TH_CHECK(t, strstr(files[0], "file:") == files[0] &&
                    strstr(files[0], "eq04_animation.yaml"));
    TH_EQ(t, pose_program_needs(pp), POSE_NEEDS_PCA);
    TH_EQ(t, pose_program_bind(pp, &env, &e), 0);
    double worst = 0, pc1[SK_NDOF];
    pc_col(&env, 0, pc1);
    for (double tt = 0; tt < 3; tt += 0.037) {
        double q[SK_NDOF], want[SK_NDOF];
        pose_eval(pp, tt, q);
        for (int k = 0; k < SK_NDOF; k++) /* Eq. 4, A = 1 rad, f = 1 Hz */
            want[k] = env.neutral[k] + 1.0 * sin(2 * BF_PI * 1.0 * tt) * pc1[k];
        worst = wmax(worst, max_diff(q, want));
    }
    TH_CHECK(t, worst < 1e-15);
    TH_CHECK(t, strstr(pose_program_description(pp), "Eq. 4") != NULL);
    double t0, span;
    TH_EQ(t, pose_program_recorded(pp, &t0, &span), 0);
done:
    pose_program_free(pp);
    cfg_free(wrap);
    cfg_free(d);
    pose_env_free(&env);
}

static void test_eq05(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    bf_err e;
    make_env(&env);
    pose_program *pp = load_program(PROG("eq05_reconstruct.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (!pp)
        goto done;
    TH_EQ(t, pose_program_needs(pp), POSE_NEEDS_PCA | POSE_NEEDS_CONTROL);
    TH_EQ(t, pose_program_terms(pp), 9);
    double t0, span;
    TH_EQ(t, pose_program_recorded(pp, &t0, &span), 1);
    TH_NEAR(t, t0, 3.0, 1e-12);
    TH_NEAR(t, span, (NF - 1) / 240.0, 1e-9);
    /* filtered at 10 Hz, the (<= 2.3 Hz) control signals pass nearly
     * unchanged: pose_9 close to neutral + sum_{i<=9} alpha_i PC_i */
    double worst = 0;
    for (int j = 0; j < NF; j += 7) {
        double q[SK_NDOF], want[SK_NDOF];
        pose_eval(pp, j / 240.0, q);
        for (int k = 0; k < SK_NDOF; k++) {
            want[k] = env.neutral[k];
            for (int i = 0; i < 9; i++)
                want[k] += env.pc[k * SK_NDOF + i] * env.control[i * NF + j];
        }
        worst = wmax(worst, max_diff(q, want));
    }
    TH_CHECK(t, worst < 2e-3);
    pose_program_free(pp);
    cfg_free(d);
    /* unfiltered, all 45: the recorded pose exactly at the samples, and
     * between samples the Hermite interpolant */
    TH_EQ(t, text_program("neutral: pca\nterms:\n  - reconstruct: {last: 45, lowpass: 0}\n",
                          &env, &pp, &d, &e), 0);
    if (!pp)
        goto done;
    worst = 0;
    for (int j = 0; j < NF; j += 5) {
        double q[SK_NDOF];
        pose_eval(pp, j / 240.0, q);
        for (int k = 0; k < SK_NDOF; k++)
            worst = wmax(worst, fabs(q[k] - env.angles[k * NF + j]));
    }
    TH_CHECK(t, worst < 1e-12);
done:
    pose_program_free(pp);
    cfg_free(d);
    pose_env_free(&env);
}

static void test_eq08(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    make_env(&env);
    pose_program *pp = load_program(PROG("eq08_top6.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (!pp)
        goto done;
    double pc1[SK_NDOF];
    pc_col(&env, 0, pc1);
    /* the 6 largest |PC1[k]|, by an independent selection sort */
    unsigned char top[SK_NDOF] = {0};
    for (int r = 0; r < 6; r++) {
        int best = -1;
        for (int k = 0; k < SK_NDOF; k++)
            if (!top[k] && (best < 0 || fabs(pc1[k]) > fabs(pc1[best])))
                best = k;
        top[best] = 1;
    }
    /* instructor PC1 (Table 1): head and hips dominate, as the paper says */
    TH_CHECK(t, top[sk_dof_index("RightHip.phi")] && top[sk_dof_index("LeftHip.phi")] &&
                    top[sk_dof_index("Neck.psi")] && top[sk_dof_index("Neck.theta")]);
    int engaged = 0, at_neutral = 1;
    double worst = 0;
    for (int j = 100; j < NF; j += 50) {
        double q[SK_NDOF], tt = j / 240.0;
        pose_eval(pp, tt, q);
        for (int k = 0; k < SK_NDOF; k++) {
            if (!top[k]) {
                at_neutral &= q[k] == env.neutral[k]; /* exactly */
            } else if (fabs(q[k] - env.neutral[k]) > 1e-6) {
                engaged++;
                /* engaged DOFs move in proportion to PC1[k] */
                int k0 = sk_dof_index("RightHip.phi");
                double ratio = (q[k] - env.neutral[k]) / (q[k0] - env.neutral[k0]);
                worst = wmax(worst, fabs(ratio - pc1[k] / pc1[k0]));
            }
        }
    }
    TH_CHECK(t, at_neutral);
    TH_CHECK(t, engaged > 0);
    TH_CHECK(t, worst < 1e-9);
    pose_program_free(pp);
    cfg_free(d);
    /* head and hips: exactly Neck.* and the 6 hip DOFs may move */
    pp = load_program(PROG("eq08_head_hips.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (pp) {
        double q[SK_NDOF];
        int moved = 0, wrong = 0, expect = 0;
        pose_eval(pp, 1.0, q);
        for (int k = 0; k < SK_NDOF; k++) {
            const char *n = sk_dof_name(k);
            int allowed = strncmp(n, "Neck.", 5) == 0 || strstr(n, "Hip.") != NULL;
            expect += allowed && pc1[k] != 0;
            if (q[k] != env.neutral[k])
                moved++, wrong += !allowed;
        }
        TH_EQ(t, wrong, 0);
        TH_EQ(t, moved, expect);
        TH_CHECK(t, expect >= 6);
    }
done:
    pose_program_free(pp);
    cfg_free(d);
    pose_env_free(&env);
}

static void test_eq10(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    make_env(&env);
    pose_program *pp = load_program(PROG("eq10_anti_orbit.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (pp) {
        double pc1[SK_NDOF], pc4[SK_NDOF], worst = 0, w = 2 * BF_PI * 0.2;
        pc_col(&env, 0, pc1);
        pc_col(&env, 3, pc4);
        for (double tt = 0; tt < 10; tt += 0.1) {
            double q[SK_NDOF], want[SK_NDOF];
            pose_eval(pp, tt, q);
            for (int k = 0; k < SK_NDOF; k++)
                want[k] = env.neutral[k] + pc1[k] * 1.2 * sin(w * tt) +
                          pc4[k] * 0.8 * sin(w * tt + BF_PI);
            worst = wmax(worst, max_diff(q, want));
        }
        TH_CHECK(t, worst < 1e-15);
    }
    pose_program_free(pp);
    cfg_free(d);
    pose_env_free(&env);
}

/* Eq. 11 (and the pair of Eq. 17): PC2 with |alpha| for alpha < 0, PC3
 * for alpha >= 0. */
static void test_eq11_eq17(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    make_env(&env);
    double pc1[SK_NDOF], pc2[SK_NDOF], pc3[SK_NDOF];
    pc_col(&env, 0, pc1);
    pc_col(&env, 1, pc2);
    pc_col(&env, 2, pc3);
    pose_program *pp = load_program(PROG("eq11_switched.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (pp) {
        double worst = 0;
        int neg = 0, pos = 0;
        for (double tt = 0.01; tt < 5; tt += 0.1) {
            double q[SK_NDOF], want[SK_NDOF], a = 0.5 * sin(2 * BF_PI * 0.2 * tt);
            pose_eval(pp, tt, q);
            for (int k = 0; k < SK_NDOF; k++)
                want[k] = env.neutral[k] + (a < 0 ? -a * pc2[k] : a * pc3[k]);
            neg += a < 0, pos += a > 0;
            worst = wmax(worst, max_diff(q, want));
        }
        TH_CHECK(t, worst < 1e-15);
        TH_CHECK(t, neg > 5 && pos > 5);
        /* the elite's PC2 and PC3 are mirror images (model.md 6): a
         * negative signal turns one way, a positive one the other */
    }
    pose_program_free(pp);
    cfg_free(d);
    pp = load_program(PROG("eq17_superposition.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (pp) {
        double worst = 0, w = 2 * BF_PI * 0.2;
        for (double tt = 0; tt < 5; tt += 0.05) {
            double q[SK_NDOF], want[SK_NDOF];
            double a1 = 0.15 * 3.5 * sin(w * tt);        /* Eq. 13 feed-forward */
            double a23 = 0.16 * 3.5 * w * cos(w * tt);   /* Eq. 16 */
            pose_eval(pp, tt, q);
            for (int k = 0; k < SK_NDOF; k++)            /* Eq. 17 */
                want[k] = env.neutral[k] + a1 * pc1[k] +
                          (a23 < 0 ? -a23 * pc2[k] : a23 * pc3[k]);
            worst = wmax(worst, max_diff(q, want));
        }
        TH_CHECK(t, worst < 1e-14);
    }
    pose_program_free(pp);
    cfg_free(d);
    pose_env_free(&env);
}

/* Largest deviation of pp from Eq. 18 with k = 0.8, the negative half
 * PC2 - k PC4 and the positive half PC3 - k PC6, driven by
 * 0.5 sin(2 pi 0.2 t), over 5 s. */
static double eq18_worst(const pose_program *pp, const pose_env *env)
{
    double pc[7][SK_NDOF], worst = 0;
    for (int i = 1; i <= 6; i++)
        pc_col(env, i - 1, pc[i]);
    for (double tt = 0.01; tt < 5; tt += 0.1) {
        double q[SK_NDOF], want[SK_NDOF], a = 0.5 * sin(2 * BF_PI * 0.2 * tt);
        pose_eval(pp, tt, q);
        for (int k = 0; k < SK_NDOF; k++)
            want[k] = env->neutral[k] + (a < 0 ? -a * (pc[2][k] - 0.8 * pc[4][k])
                                               : a * (pc[3][k] - 0.8 * pc[6][k]));
        worst = wmax(worst, max_diff(q, want));
    }
    return worst;
}

static void test_eq18(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    make_env(&env);
    pose_program *pp = load_program(PROG("eq18_synergy.yaml"), &env, &d);
    TH_CHECK(t, pp != NULL);
    if (pp)
        TH_CHECK(t, eq18_worst(pp, &env) < 1e-15);
    pose_program_free(pp);
    cfg_free(d);
    /* the same with the synergy form (track's `synergy:` key): k extra
     * subtracted on each half, and a base that is itself a switched pair
     * refused at bind time, naming the key */
    bf_err e;
    TH_EQ(t, text_program("neutral: pca\nterms:\n  - pattern:\n"
                          "      synergy:\n        k: 0.8\n"
                          "        negative: {base: {pc: 2}, extra: {pc: 4}}\n"
                          "        positive: {base: {pc: 3}, extra: {pc: 6}}\n"
                          "    signal: {sine: {amplitude: 0.5, frequency: 0.2}}\n",
                          &env, &pp, &d, &e), 0);
    if (pp)
        TH_CHECK(t, eq18_worst(pp, &env) < 1e-15);
    pose_program_free(pp);
    cfg_free(d);
    TH_EQ(t, text_program("neutral: pca\nterms:\n  - pattern:\n"
                          "      synergy:\n"
                          "        negative: {base: {switch: {negative: {pc: 1}, "
                          "positive: {pc: 2}}}, extra: {pc: 4}}\n"
                          "        positive: {base: {pc: 3}, extra: {pc: 6}}\n"
                          "    signal: {constant: 1}\n", &env, &pp, &d, &e),
          BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "prog.yaml:5:") && strstr(e.msg, "pattern.synergy:") &&
                    strstr(e.msg, "not switch pairs"));
    pose_program_free(pp);
    cfg_free(d);
    pose_env_free(&env);
}

/* The datasets behind a needs mask (inputs.h), for provenance. */
static void test_needs_datasets(th_state *t)
{
    const char *n[8];
    TH_EQ(t, pose_needs_datasets(POSE_WANTS_PCA, 0, n), 0);
    TH_EQ(t, pose_needs_datasets(POSE_WANTS_PCA, 1, n), 2);
    TH_CHECK(t, !strcmp(n[0], "/pca/pc") && !strcmp(n[1], "/pca/neutral_pose"));
    TH_EQ(t, pose_needs_datasets(POSE_NEEDS_CONTROL | POSE_NEEDS_YAW_RATE, 0, n),
          4);
    TH_CHECK(t, !strcmp(n[0], "/pca/control_signals") &&
                    !strcmp(n[2], "/euler/yaw_rate") && !strcmp(n[3], "/euler/time"));
    /* /euler/time once when both the angles and the yaw rate are needed */
    TH_EQ(t, pose_needs_datasets(POSE_NEEDS_PCA | POSE_NEEDS_CONTROL |
                                 POSE_NEEDS_ANGLES | POSE_NEEDS_YAW_RATE, 0, n), 7);
    TH_CHECK(t, !strcmp(n[4], "/euler/angles") && !strcmp(n[5], "/euler/time") &&
                    !strcmp(n[6], "/euler/yaw_rate"));
}

/* Section 4.3: the edits of the Student's PC6, renormalised. */
static void test_sec43(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    make_env(&env);
    const int LT = sk_dof_index("Lumbar.theta"), LP = sk_dof_index("Lumbar.psi");
    const int TT = sk_dof_index("Thorax.theta"), TP = sk_dof_index("Thorax.psi");
    const int RE = sk_dof_index("RightElbow.phi"), LE = sk_dof_index("LeftElbow.phi");
    const int RS = sk_dof_index("RightShoulder.psi"), LS = sk_dof_index("LeftShoulder.psi");
    double pc6[SK_NDOF], v[3][SK_NDOF], neu[3][SK_NDOF];
    pc_col(&env, 5, pc6);
    const char *files[3] = {PROG("sec43_pc6a.yaml"), PROG("sec43_pc6b.yaml"),
                            PROG("sec43_pc6c.yaml")};
    for (int f = 0; f < 3; f++) {
        pose_program *pp = load_program(files[f], &env, &d);
        TH_CHECK(t, pp != NULL);
        if (!pp) {
            cfg_free(d);
            continue;
        }
        /* the pattern: pose at a signal of 1 rad minus the pose at 0 */
        double q0[SK_NDOF], q1[SK_NDOF];
        pose_eval(pp, 0.0, q0);
        pose_eval(pp, 0.25, q1); /* sin(2 pi 0.25) = 1 */
        for (int k = 0; k < SK_NDOF; k++) {
            v[f][k] = q1[k] - q0[k];
            neu[f][k] = q0[k];
        }
        TH_NEAR(t, norm(v[f]), 1.0, 1e-12); /* renormalised */
        pose_program_free(pp);
        cfg_free(d);
    }
    /* PC6a: torso tilt 2.5 / 0.5 deg, no axial rotation, others as PC6,
     * all divided by the same norm */
    double want[SK_NDOF];
    memcpy(want, pc6, sizeof want);
    want[LT] = 2.5 * BF_DEG, want[LP] = 0, want[TT] = 0.5 * BF_DEG, want[TP] = 0;
    double nw = norm(want);
    for (int k = 0; k < SK_NDOF; k++)
        want[k] /= nw;
    TH_CHECK(t, max_diff(v[0], want) < 1e-14);
    TH_NEAR(t, v[0][LT] / v[0][TT], 5.0, 1e-12);
    TH_EQ(t, v[0][LP] == 0 && v[0][TP] == 0, 1);
    TH_CHECK(t, max_diff(neu[0], env.neutral) == 0);
    /* PC6b: abdomen 1.5, thorax 2; neutral shoulders' internal rotation
     * decreased by 35 deg (right -35, left +35 by the mirror rule) */
    memcpy(want, pc6, sizeof want);
    want[LT] = 1.5 * BF_DEG, want[LP] = 0, want[TT] = 2 * BF_DEG, want[TP] = 0;
    nw = norm(want);
    for (int k = 0; k < SK_NDOF; k++)
        want[k] /= nw;
    TH_CHECK(t, max_diff(v[1], want) < 1e-14);
    TH_NEAR(t, neu[1][RS], env.neutral[RS] - 35 * BF_DEG, 1e-15);
    TH_NEAR(t, neu[1][LS], env.neutral[LS] + 35 * BF_DEG, 1e-15);
    int others_same = 1;
    for (int k = 0; k < SK_NDOF; k++)
        if (k != RS && k != LS)
            others_same &= neu[1][k] == env.neutral[k];
    TH_CHECK(t, others_same);
    /* PC6c: as PC6b with both elbows' phi x 1.7 before renormalising */
    want[RE] *= 1.7, want[LE] *= 1.7;
    nw = norm(want);
    for (int k = 0; k < SK_NDOF; k++)
        want[k] /= nw;
    TH_CHECK(t, max_diff(v[2], want) < 1e-14);
    TH_NEAR(t, (v[2][RE] / v[2][LT]) / (v[1][RE] / v[1][LT]), 1.7, 1e-12);
    TH_CHECK(t, max_diff(neu[2], neu[1]) == 0);
    pose_env_free(&env);
}

/* --- patterns, masks, selection ---------------------------------------- */

/* The grammar itself is skel's (test_skel); here the config-facing
 * wrapper: matches, and a selector that matches nothing names the file,
 * the key and the selector. */
static void test_selection(th_state *t)
{
    cfg_doc *d = NULL;
    bf_err e;
    bf_err_clear(&e);
    unsigned char sel[SK_NDOF] = {0};
    TH_EQ(t, cfg_load_string("sel.yaml", "mask:\n  dofs: [Head, Nope.*]\n",
                             &d, &e), 0);
    cfg_sec *m = cfg_sub(cfg_root(d), "mask", NULL);
    TH_EQ(t, pose_select_dofs(m, "dofs", "Head", sel, &e), 0);
    TH_CHECK(t, sel[sk_dof_index("Neck.phi")] && sel[sk_dof_index("Neck.psi")]);
    TH_EQ(t, pose_select_dofs(m, "dofs", "Nope.*", sel, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "sel.yaml") && strstr(e.msg, "mask.dofs") &&
                    strstr(e.msg, "'Nope.*'"));
    bf_err_clear(&e);
    TH_EQ(t, pose_select_dofs(m, "dofs", "RigthHip.phi", sel, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "did you mean 'RightHip.phi'"));
    cfg_free(d);
}

static void test_pattern_forms(th_state *t)
{
    pose_env env;
    cfg_doc *d = NULL;
    bf_err e;
    pose_pattern p;
    make_env(&env);
    double pc2[SK_NDOF], pc4[SK_NDOF];
    pc_col(&env, 1, pc2);
    pc_col(&env, 3, pc4);
    bf_err_clear(&e);
    const char *text =
        "combo: {pattern: {combo: [{pc: 2}, {pc: 4, weight: -0.7}]}}\n"
        "file: {pattern: {file: PUB, name: instructor.PC1}}\n"
        "inline: {pattern: {dofs: {RightHip.phi: -25, LeftHip.phi: 20, Abdomen.theta: 2.5}}}\n"
        "hips: {pattern: {pc: 1, mask: {glob: \"*Hip.*\"}, normalize: true}}\n"
        "excl: {pattern: {pc: 1, mask: {top: 6, exclude: [Neck]}}}\n"
        "mirror: {pattern: {file: PUB, name: elite.PC2, mirror: true}}\n"
        "anti: {pattern: {file: PUB, name: elite.PC1, part: antisymmetric}}\n"
        "sym: {pattern: {file: PUB, name: elite.PC1, part: symmetric}}\n"
        "anti23: {pattern: {file: PUB, name: elite.PC2, part: antisymmetric}}\n"
        "sw: {pattern: {switch: {negative: {pc: 2}, positive: {pc: 3}}, weight: 2}}\n";
    char pub[256], buf[4096];
    th_data(pub, sizeof pub, "published_patterns.yaml");
    /* substitute the data path */
    size_t o = 0;
    for (const char *c = text; *c && o < sizeof buf - 300;) {
        if (strncmp(c, "PUB", 3) == 0) {
            o += (size_t)snprintf(buf + o, sizeof buf - o, "%s", pub);
            c += 3;
        } else {
            buf[o++] = *c++;
        }
    }
    buf[o] = '\0';
    TH_EQ(t, cfg_load_string("pat.yaml", buf, &d, &e), 0);
    cfg_sec *r = cfg_root(d);
    /* linear combination PC2 - k PC4 equals the arithmetic */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "combo", NULL), "pattern", &env, &p, &e), 0);
    double want[SK_NDOF];
    for (int k = 0; k < SK_NDOF; k++)
        want[k] = pc2[k] - 0.7 * pc4[k];
    TH_CHECK(t, !p.switched && max_diff(p.v, want) < 1e-16);
    /* published pattern: degrees per rad -> rad */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "file", NULL), "pattern", NULL, &p, &e), 0);
    TH_NEAR(t, p.v[sk_dof_index("RightHip.phi")], -25 * BF_DEG, 1e-16);
    TH_NEAR(t, p.v[sk_dof_index("Lumbar.theta")], 2.5 * BF_DEG, 1e-16);
    TH_NEAR(t, p.v[sk_dof_index("LeftWrist.phi")], 0, 0);
    TH_NEAR(t, norm(p.v), 1.0, 0.05); /* a unit PC, up to the table's rounding */
    /* the spec lists the file for provenance and needs no session */
    pose_pattern_spec *ps;
    const char *const *files;
    TH_EQ(t, pose_pattern_spec_parse(cfg_sub(r, "file", NULL), "pattern", &ps, &e), 0);
    TH_EQ(t, pose_pattern_spec_needs(ps), 0);
    TH_EQ(t, pose_pattern_spec_files(ps, &files), 1);
    TH_CHECK(t, strstr(files[0], "published_patterns.yaml") != NULL);
    pose_pattern_spec_free(ps);
    /* inline degrees, with the paper's Abdomen alias */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "inline", NULL), "pattern", NULL, &p, &e), 0);
    TH_NEAR(t, p.v[sk_dof_index("LeftHip.phi")], 20 * BF_DEG, 1e-16);
    TH_NEAR(t, p.v[sk_dof_index("Lumbar.theta")], 2.5 * BF_DEG, 1e-16);
    /* glob mask then renormalised: unit norm, only hips nonzero, parallel
     * to PC1's hip entries */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "hips", NULL), "pattern", &env, &p, &e), 0);
    TH_NEAR(t, norm(p.v), 1.0, 1e-14);
    double pc1[SK_NDOF], hn = 0;
    pc_col(&env, 0, pc1);
    for (int k = 0; k < SK_NDOF; k++)
        if (strstr(sk_dof_name(k), "Hip."))
            hn += pc1[k] * pc1[k];
    for (int k = 0; k < SK_NDOF; k++)
        want[k] = strstr(sk_dof_name(k), "Hip.") ? pc1[k] / sqrt(hn) : 0;
    TH_CHECK(t, max_diff(p.v, want) < 1e-15);
    /* top 6 excluding the head: no Neck DOF, 6 nonzero */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "excl", NULL), "pattern", &env, &p, &e), 0);
    int nz = 0, neck = 0;
    for (int k = 0; k < SK_NDOF; k++)
        if (p.v[k] != 0)
            nz++, neck += strncmp(sk_dof_name(k), "Neck.", 5) == 0;
    TH_EQ(t, nz, 6);
    TH_EQ(t, neck, 0);
    /* mirror of the elite's PC2 is its PC3 (model.md 6: cosine 1.000) */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "mirror", NULL), "pattern", NULL, &p, &e), 0);
    double pe3[SK_NDOF], dot = 0;
    published("elite", "PC3", pe3);
    for (int k = 0; k < SK_NDOF; k++)
        dot += p.v[k] * pe3[k];
    TH_NEAR(t, dot / (norm(p.v) * norm(pe3)), 1.0, 1e-3);
    /* part (model.md 6): the antisymmetric part reverses under the mirror
     * rule, the symmetric part is kept, and the two sum to the whole; the
     * antisymmetric part of PC2 is half of PC2 - PC3 (mirror images) */
    double anti[SK_NDOF], sym[SK_NDOF], mir[SK_NDOF], pe1[SK_NDOF], pe2[SK_NDOF];
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "anti", NULL), "pattern", NULL, &p, &e), 0);
    memcpy(anti, p.v, sizeof anti);
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "sym", NULL), "pattern", NULL, &p, &e), 0);
    memcpy(sym, p.v, sizeof sym);
    published("elite", "PC1", pe1);
    sk_mirror(anti, mir);
    double dmax = 0, smax = 0, amax = 0;
    for (int k = 0; k < SK_NDOF; k++) {
        dmax = fmax(dmax, fabs(anti[k] + sym[k] - pe1[k]));
        amax = fmax(amax, fabs(mir[k] + anti[k]));
    }
    sk_mirror(sym, mir);
    for (int k = 0; k < SK_NDOF; k++)
        smax = fmax(smax, fabs(mir[k] - sym[k]));
    TH_CHECK(t, dmax < 1e-15 && amax < 1e-15 && smax < 1e-15);
    TH_CHECK(t, norm(anti) > 0.9 * norm(pe1)); /* PC1 turns: mostly antisymmetric */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "anti23", NULL), "pattern", NULL, &p, &e), 0);
    published("elite", "PC2", pe2);
    dmax = 0;
    for (int k = 0; k < SK_NDOF; k++)
        dmax = fmax(dmax, fabs(p.v[k] - 0.5 * (pe2[k] - pe3[k])));
    TH_CHECK(t, dmax < 1e-15);
    /* switch with a switch-level weight applies to both halves */
    TH_EQ(t, pose_parse_pattern(cfg_sub(r, "sw", NULL), "pattern", &env, &p, &e), 0);
    TH_CHECK(t, p.switched);
    double q[SK_NDOF] = {0}, pc3[SK_NDOF];
    pc_col(&env, 2, pc3);
    pose_pattern_apply(&p, -0.5, q); /* |a| 2 PC2 */
    for (int k = 0; k < SK_NDOF; k++)
        want[k] = 0.5 * 2 * pc2[k];
    TH_CHECK(t, max_diff(q, want) < 1e-16);
    memset(q, 0, sizeof q);
    pose_pattern_apply(&p, 0.25, q); /* a 2 PC3 */
    for (int k = 0; k < SK_NDOF; k++)
        want[k] = 0.25 * 2 * pc3[k];
    TH_CHECK(t, max_diff(q, want) < 1e-16);
    TH_EQ(t, cfg_finish(r, &e), 0);
    if (e.code)
        fprintf(stderr, "%s\n", e.msg);
    cfg_free(d);
    pose_env_free(&env);
}

static void test_signal_forms(th_state *t)
{
    cfg_doc *d = NULL;
    bf_err e;
    pose_signal *s;
    bf_err_clear(&e);
    TH_EQ(t, cfg_load_string("sig.yaml",
                             "a: {signal: {constant: 0.3}}\n"
                             "b: {signal: {ramp: {amplitude: 2, at: 1, duration: 4}}}\n"
                             "c: {signal: {square: {amplitude: 0.3, frequency: 0.5, duty: 0.25}}}\n"
                             "d: {signal: {chirp: {amplitude: 1, f0: 0.1, f1: 2.1, duration: 10}}}\n"
                             "e: {signal: {sum: [{constant: 0.5}, {sine: {amplitude: 1, frequency: 1}},"
                             " {step: {amplitude: 1, at: 0.5, rise: 0.2}}]}}\n",
                             &d, &e), 0);
    cfg_sec *r = cfg_root(d);
    TH_EQ(t, pose_parse_signal(cfg_sub(r, "a", NULL), "signal", NULL, &s, &e), 0);
    TH_NEAR(t, pose_signal_eval(s, 7), 0.3, 0);
    pose_signal_free(s);
    TH_EQ(t, pose_parse_signal(cfg_sub(r, "b", NULL), "signal", NULL, &s, &e), 0);
    TH_NEAR(t, pose_signal_eval(s, 2), 0.5, 1e-15);
    pose_signal_free(s);
    TH_EQ(t, pose_parse_signal(cfg_sub(r, "c", NULL), "signal", NULL, &s, &e), 0);
    TH_NEAR(t, pose_signal_eval(s, 0.1), 0.3, 0);
    TH_NEAR(t, pose_signal_eval(s, 1.1), -0.3, 0);
    pose_signal_free(s);
    TH_EQ(t, pose_parse_signal(cfg_sub(r, "d", NULL), "signal", NULL, &s, &e), 0);
    TH_NEAR(t, pose_signal_eval(s, 5), sin(2 * BF_PI * (0.5 + 2.0 * 25 / 20)), 1e-12);
    pose_signal_free(s);
    TH_EQ(t, pose_parse_signal(cfg_sub(r, "e", NULL), "signal", NULL, &s, &e), 0);
    TH_NEAR(t, pose_signal_eval(s, 0.25), 0.5 + 1 + 0, 1e-15);
    TH_NEAR(t, pose_signal_eval(s, 0.6), 0.5 + sin(2 * BF_PI * 0.6) + 0.5, 1e-15);
    pose_signal_free(s);
    TH_EQ(t, cfg_finish(r, &e), 0);
    cfg_free(d);
}

/* Neutral forms and the recorded-angles replay. */
static void test_neutral_replay(th_state *t)
{
    pose_env env, none;
    pose_program *pp;
    cfg_doc *d;
    bf_err e;
    double box[SK_NDOF], q[SK_NDOF];
    make_env(&env);
    pose_env_init(&none);
    sk_box_pose(box);
    /* absent neutral: pca when the session has it, else the box pose */
    TH_EQ(t, text_program("terms: []\n", &env, &pp, &d, &e), 0);
    pose_eval(pp, 0, q);
    TH_CHECK(t, max_diff(q, env.neutral) == 0);
    TH_EQ(t, pose_program_needs(pp), POSE_WANTS_PCA);
    pose_program_free(pp), cfg_free(d);
    TH_EQ(t, text_program("description: x\n", &none, &pp, &d, &e), 0);
    pose_eval(pp, 0, q);
    TH_CHECK(t, max_diff(q, box) == 0);
    pose_program_free(pp), cfg_free(d);
    TH_EQ(t, text_program("neutral: {from: box, edits: [{dof: \"*Knee.phi\", set: -90},"
                          " {dof: Neck.phi, scale: 0.5}]}\n",
                          &env, &pp, &d, &e), 0);
    pose_eval(pp, 0, q);
    TH_NEAR(t, q[sk_dof_index("LeftKnee.phi")], -90 * BF_DEG, 1e-15);
    TH_NEAR(t, q[sk_dof_index("Neck.phi")], 17.5 * BF_DEG, 1e-15);
    TH_NEAR(t, q[sk_dof_index("Lumbar.phi")], box[sk_dof_index("Lumbar.phi")], 0);
    pose_program_free(pp), cfg_free(d);
    /* replay: exactly the recorded angles at the samples, from `start` */
    TH_EQ(t, text_program("recorded: {lowpass: 0, start: 1.0}\n", &env, &pp, &d, &e), 0);
    TH_EQ(t, pose_program_needs(pp), POSE_NEEDS_ANGLES);
    double worst = 0, t0, span;
    for (int j = 240; j < NF; j += 11) {
        pose_eval(pp, (j - 240) / 240.0, q);
        for (int k = 0; k < SK_NDOF; k++)
            worst = wmax(worst, fabs(q[k] - env.angles[k * NF + j]));
    }
    TH_CHECK(t, worst < 1e-12);
    TH_EQ(t, pose_program_recorded(pp, &t0, &span), 1);
    TH_NEAR(t, t0, 4.0, 1e-12);
    TH_NEAR(t, span, (NF - 1) / 240.0 - 1.0, 1e-9);
    pose_program_free(pp), cfg_free(d);
    /* replay plus a pattern on top, default 10 Hz filter */
    TH_EQ(t, text_program("recorded: all\nterms:\n  - {pattern: {pc: 2}, signal: {constant: 0.1}}\n",
                          &env, &pp, &d, &e), 0);
    pose_eval(pp, 2.0, q);
    TH_NEAR(t, q[0], env.angles[480] + 0.1 * env.pc[1], 1e-3);
    pose_program_free(pp), cfg_free(d);
    /* built in C */
    pose_pattern p;
    memset(&p, 0, sizeof p);
    p.v[4] = 1;
    pp = pose_program_new(box);
    pose_program_add(pp, &p, sig_sine(0.5, 1, 0));
    pose_signal *rs;
    TH_EQ(t, pose_signal_recorded(&env, 3, 0, 0, 2, &rs, &e), 0);
    pose_program_add(pp, &p, rs);
    pose_eval(pp, 0.25, q);
    TH_NEAR(t, q[4], box[4] + 0.5 + env.control[2 * NF + 60], 1e-12);
    pose_program_free(pp);
    pose_env_free(&env);
}

/* --- bad input ----------------------------------------------------------- */

/* Parse (and bind against env) a program; returns the code, message in e. */
static int bad(const char *text, const pose_env *env, bf_err *e)
{
    pose_program *pp;
    cfg_doc *d;
    int rc = text_program(text, env, &pp, &d, e);
    pose_program_free(pp);
    cfg_free(d);
    return rc;
}

/* e.msg starts with "prog.yaml:LINE:COL: " and mentions each word. */
static int located(const bf_err *e, const char *w1, const char *w2)
{
    int line, col;
    if (sscanf(e->msg, "prog.yaml:%d:%d:", &line, &col) != 2)
        return 0;
    return (!w1 || strstr(e->msg, w1)) && (!w2 || strstr(e->msg, w2));
}

static void test_bad_input(th_state *t)
{
    pose_env env, none;
    bf_err e;
    make_env(&env);
    pose_env_init(&none);
    none.source = "nopca.h5";
    struct {
        const char *text, *w1, *w2;
        int code;
        const pose_env *env;
    } cases[] = {
        {"terms:\n  - {pattern: {pcc: 1}, signal: {constant: 1}}\n", "did you mean 'pc'", "pattern", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 46}, signal: {constant: 1}}\n", "pc", "46", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1, part: antisymetric}, signal: {constant: 1}}\n", "part", "antisymmetric", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 0}, signal: {constant: 1}}\n", "pc", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1}, signal: {sine: {frequency: 1}}}\n", "amplitude", "sine", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1}, signal: {sinus: {amplitude: 1}}}\n", "did you mean 'sine'", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1}, signal: {step: {at: 1}}}\n", "amplitude", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1, normalise: true}, signal: {constant: 1}}\n", "normalize", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 3}, signal: {constant: 1}}\n", "/pca", "nopca.h5", BF_EX_NOINPUT, &none},
        {"terms:\n  - {pattern: {dofs: {RigthHip.phi: 3}}, signal: {constant: 1}}\n", "did you mean 'RightHip.phi'", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1, mask: {dofs: [\"*Hipp.*\"]}}, signal: {constant: 1}}\n", "no DOF matches", "mask", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {dofs: {Neck.phi: 10}}, signal: {recorded: 2}}\n", "control_signals", "nopca.h5", BF_EX_NOINPUT, &none},
        {"neutral: pca\n", "neutral", "nopca.h5", BF_EX_NOINPUT, &none},
        {"recorded: all\n", "/euler/angles", "nopca.h5", BF_EX_NOINPUT, &none},
        {"recorded: all\nneutral: box\n", "neutral", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1, mask: {top: 3}, normalize: true, edits: [{dof: \"*\", set: 0}]},"
         " signal: {constant: 1}}\n", "zero", "normalised", BF_EX_DATAERR, &env},
        {"terms:\n  - {pattern: {pc: 1, edits: [{dof: Neck.phi, set: 1, add: 2}]}, signal: {constant: 1}}\n",
         "both", "edit", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {combo: [{switch: {negative: {pc: 1}, positive: {pc: 2}}}]}, signal: {constant: 1}}\n",
         "switch", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {switch: {negative: {pc: 1}}}, signal: {constant: 1}}\n", "positive", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {file: nonexistent.yaml, name: a.PC1}, signal: {constant: 1}}\n", "nonexistent.yaml", NULL, 0, &env},
        {"terms:\n  - {pattern: {pc: 1}, signal: {recorded: {component: 1, start: 100}}}\n", "beyond the recording", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1}, signal: {recorded: {component: 1, lowpass: 200}}}\n", "half the sampling rate", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1}}\n", "signal", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {patern: {pc: 1}}\n", "did you mean 'pattern'", NULL, BF_EX_USAGE, &env},
        {"terms:\n  - {reconstruct: {first: 5, last: 2}}\n", "last", "first", BF_EX_USAGE, &env},
        {"terms:\n  - {pattern: {pc: 1}, signal: {square: {amplitude: 1, frequency: 1, duty: 0.5, rise: 0.6}}}\n",
         "rise", NULL, BF_EX_USAGE, &env},
    };
    for (size_t i = 0; i < BF_LEN(cases); i++) {
        int rc = bad(cases[i].text, cases[i].env, &e);
        int ok = cases[i].code ? rc == cases[i].code : rc != 0;
        ok = ok && located(&e, cases[i].w1, cases[i].w2);
        if (!th_report(t, ok, __FILE__, __LINE__, cases[i].text))
            fprintf(stderr, "     got %d: %s\n", rc, e.msg);
    }
    /* the published-pattern file without the named pattern lists what is
     * there */
    char buf[512], pub[256];
    snprintf(buf, sizeof buf, "terms:\n  - {pattern: {file: %s, name: instructor.PC9},"
             " signal: {constant: 1}}\n", th_data(pub, sizeof pub, "published_patterns.yaml"));
    TH_EQ(t, bad(buf, &env, &e), BF_EX_USAGE);
    TH_CHECK(t, located(&e, "instructor.PC9", "PC1"));
    pose_env_free(&env);
}

int main(void)
{
    th_state t = TH_INIT("test_pose");
    TH_RUN(&t, test_eq04);
    TH_RUN(&t, test_eq05);
    TH_RUN(&t, test_eq08);
    TH_RUN(&t, test_eq10);
    TH_RUN(&t, test_eq11_eq17);
    TH_RUN(&t, test_eq18);
    TH_RUN(&t, test_needs_datasets);
    TH_RUN(&t, test_sec43);
    TH_RUN(&t, test_selection);
    TH_RUN(&t, test_pattern_forms);
    TH_RUN(&t, test_signal_forms);
    TH_RUN(&t, test_neutral_replay);
    TH_RUN(&t, test_bad_input);
    return th_done(&t);
}
