/* test_posecore.c - the pose core alone (pose.h + signals.h, no YAML, no
 * HDF5): programs built in C against the analytic Eq. 3 pose, a
 * sign-switched pair (Eq. 11), Eq. 8 masks, DOF selection, recorded
 * control signals from a hand-filled pose_env, and a deferred program's
 * binding contract (pose_program_ops). */
#include "harness.h"
#include "bf.h"
#include "pose.h"
#include "signals.h"
#include "skel.h"

/* Two orthogonal unit patterns on a few DOFs. */
static void patterns(double p1[SK_NDOF], double p2[SK_NDOF])
{
    memset(p1, 0, SK_NDOF * sizeof *p1);
    memset(p2, 0, SK_NDOF * sizeof *p2);
    p1[sk_dof_index("RightShoulder.phi")] = 0.6;
    p1[sk_dof_index("LeftShoulder.phi")] = -0.8;
    p2[sk_dof_index("RightHip.theta")] = 1.0;
}

/* Eq. 3: pose(t) = neutral + sum_i signal_i(t) pattern_i, exactly. */
static void test_eq3(th_state *t)
{
    double neutral[SK_NDOF], p1[SK_NDOF], p2[SK_NDOF];
    sk_box_pose(neutral);
    patterns(p1, p2);
    pose_program *pp = pose_program_new(neutral);
    pose_pattern a = {0}, b = {0};
    memcpy(a.v, p1, sizeof a.v);
    memcpy(b.v, p2, sizeof b.v);
    pose_program_add(pp, &a, sig_sine(0.7, 0.5, 0.1));
    pose_program_add(pp, &b, sig_step(-0.3, 1.0, 0));
    TH_EQ(t, pose_program_terms(pp), 2);
    TH_EQ(t, pose_program_needs(pp), 0);
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pose_program_bind(pp, NULL, &e), 0); /* built bound */
    double worst = 0;
    for (double tt = 0; tt < 3; tt += 0.0625) {
        double q[SK_NDOF];
        pose_eval(pp, tt, q);
        double s1 = 0.7 * sin(2 * BF_PI * 0.5 * tt + 0.1);
        double s2 = tt > 1.0 ? -0.3 : 0;
        for (int k = 0; k < SK_NDOF; k++)
            worst = fmax(worst, fabs(q[k] - (neutral[k] + s1 * p1[k] +
                                             s2 * p2[k])));
    }
    TH_CHECK(t, worst < 1e-15);
    /* pose_eval_cb is pose_eval */
    double q1[SK_NDOF], q2[SK_NDOF];
    pose_eval(pp, 0.3, q1);
    pose_eval_cb(pp, 0.3, q2);
    TH_CHECK(t, memcmp(q1, q2, sizeof q1) == 0);
    double t0, span;
    TH_EQ(t, pose_program_recorded(pp, &t0, &span), 0);
    pose_program_free(pp);
}

/* Eq. 11: a switched pair uses |a| * negative when a < 0. */
static void test_eq11(th_state *t)
{
    double zero[SK_NDOF] = {0}, p1[SK_NDOF], p2[SK_NDOF];
    patterns(p1, p2);
    pose_pattern sw = {0};
    sw.switched = 1;
    memcpy(sw.v, p1, sizeof sw.v);
    memcpy(sw.neg, p2, sizeof sw.neg);
    pose_program *pp = pose_program_new(zero);
    pose_program_add(pp, &sw, sig_sine(2, 0.25, 0));
    int hip = sk_dof_index("RightHip.theta"),
        sh = sk_dof_index("RightShoulder.phi");
    double q[SK_NDOF];
    pose_eval(pp, 1, q); /* a = 2 > 0: positive half */
    TH_NEAR(t, q[sh], 2 * 0.6, 1e-15);
    TH_NEAR(t, q[hip], 0, 0);
    pose_eval(pp, 3, q); /* a = -2 < 0: |a| * negative half */
    TH_NEAR(t, q[hip], 2.0, 1e-15);
    TH_NEAR(t, q[sh], 0, 0);
    /* pose_pattern_apply directly: unswitched patterns are linear */
    double acc[SK_NDOF] = {0};
    pose_pattern lin = {0};
    memcpy(lin.v, p1, sizeof lin.v);
    pose_pattern_apply(&lin, -0.5, acc);
    TH_NEAR(t, acc[sh], -0.3, 1e-16);
    pose_program_free(pp);
}

/* Eq. 8 top-m and the DOF selectors. */
static void test_selection(th_state *t)
{
    double v[SK_NDOF] = {0};
    unsigned char sel[SK_NDOF], cand[SK_NDOF];
    v[3] = -0.9, v[10] = 0.5, v[20] = 0.5, v[30] = 0.1;
    sk_top_m(v, NULL, 2, sel, NULL);
    TH_CHECK(t, sel[3] && sel[10] && !sel[20] && !sel[30]); /* |v|, ties low */
    memset(cand, 1, sizeof cand);
    cand[3] = 0;
    sk_top_m(v, cand, 2, sel, NULL);
    TH_CHECK(t, !sel[3] && sel[10] && sel[20]);
    memset(sel, 0, sizeof sel);
    TH_EQ(t, sk_dof_select("RightHip", sel), 3);
    TH_EQ(t, sk_dof_select("Head", sel), 3); /* the paper's name */
    TH_CHECK(t, sel[sk_dof_index("Neck.phi")]);
    TH_EQ(t, sk_dof_select("*Knee.theta", sel), 2);
    TH_EQ(t, sk_dof_select("Nope.*", sel), 0);
    TH_EQ(t, pose_dof_index("Abdomen.psi"), sk_dof_index("Lumbar.psi"));
    TH_EQ(t, pose_dof_index("RightHip"), -1);
    TH_EQ(t, pose_dof_index("*Hip.phi"), -1);
    TH_CHECK(t, sk_glob_match("R*.?hi", "RightElbow.phi"));
    TH_CHECK(t, !sk_glob_match("R*.?hi", "LeftElbow.phi"));
}

/* Recorded control signals from an env filled by hand. */
static void test_recorded(th_state *t)
{
    enum { N = 121 };
    static double time[N], control[SK_NDOF * N];
    pose_env env;
    pose_env_init(&env);
    for (int k = 0; k < N; k++) {
        time[k] = 5 + 0.05 * k;
        for (int c = 0; c < SK_NDOF; c++) /* a line per signal: Hermite-exact */
            control[c * N + k] = 0.1 * (c + 1) * (time[k] - 5);
    }
    env.has_pca = 1;
    env.n_frames = N;
    env.time = time;
    env.control = control;
    pose_signal *sg;
    double t0, span;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pose_recorded_control(&env, 3, 2.0, 1.0, 0, 2, &sg, &t0, &span,
                                   &e), 0);
    TH_NEAR(t, t0, 6, 1e-12);
    TH_NEAR(t, span, 5, 1e-12);
    /* 2 * 0.3 * (t + 1): t = 0 is 1 s into the recording */
    TH_NEAR(t, pose_signal_eval(sg, 0.5), 2 * 0.3 * 1.5, 1e-12);
    double d;
    TH_NEAR(t, sig_eval_deriv(sg, 0.5, &d), 0.9, 1e-12);
    TH_NEAR(t, d, 0.6, 1e-12);
    TH_NEAR(t, sig_span(sg), 5, 1e-12);
    pose_signal_free(sg);
    /* the same through the stable name, with a low-pass: a line passes */
    TH_EQ(t, pose_signal_recorded(&env, 1, 0, 2, 2, &sg, &e), 0);
    TH_NEAR(t, pose_signal_eval(sg, 2), 0.2, 1e-9);
    pose_signal_free(sg);
    /* errors: a component out of range, a start beyond the data, no /pca */
    TH_EQ(t, pose_signal_recorded(&env, 46, 0, 0, 2, &sg, &e), BF_EX_USAGE);
    bf_err_clear(&e);
    TH_EQ(t, pose_signal_recorded(&env, 1, 6, 0, 2, &sg, &e), BF_EX_USAGE);
    TH_CHECK(t, sg == NULL && strstr(e.msg, "(program): recorded: start 6 s"));
    bf_err_clear(&e);
    env.has_pca = 0;
    TH_EQ(t, pose_recorded_control(&env, 1, 1, 0, 0, 2, &sg, &t0, &span, &e),
          BF_EX_NOINPUT);
    TH_CHECK(t, strstr(e.msg, "/pca/control_signals") &&
                    strstr(e.msg, "the session"));
}

/* A deferred program: bind runs once, through the binder's setters;
 * needs/files/free are the spec's. */
typedef struct fake_spec {
    int binds, freed;
    const char *files[1];
    int *freed_flag;
} fake_spec;

static int fake_bind(void *v, const pose_env *env, pose_program *pp,
                     bf_err *e)
{
    fake_spec *fs = v;
    double neutral[SK_NDOF] = {0};
    fs->binds++;
    if (!env)
        return bf_fail(e, BF_EX_NOINPUT, "fake: no env");
    neutral[0] = 0.25;
    pose_program_set_neutral(pp, neutral);
    pose_pattern p = {0};
    p.v[0] = 1;
    pose_program_add(pp, &p, sig_constant(0.5));
    pose_program_note_recording(pp, 2, 7);
    pose_program_note_recording(pp, 9, 3); /* shortest span, first t0 */
    return 0;
}
static unsigned fake_needs(const void *v) { return POSE_NEEDS_ANGLES; }
static size_t fake_files(const void *v, const char *const **files)
{
    *files = ((const fake_spec *)v)->files;
    return 1;
}
static void fake_free(void *v) { *((fake_spec *)v)->freed_flag = 1; }

static void test_deferred(th_state *t)
{
    static const pose_program_ops ops = {fake_bind, fake_needs, fake_files,
                                         fake_free};
    int freed = 0;
    fake_spec fs = {0, 0, {"file:x.yaml"}, &freed};
    pose_program *pp = pose_program_deferred(&ops, &fs);
    pose_program_set_description(pp, "fake");
    TH_EQ(t, pose_program_needs(pp), POSE_NEEDS_ANGLES);
    const char *const *files;
    TH_EQ(t, pose_program_files(pp, &files), 1);
    TH_CHECK(t, !strcmp(files[0], "file:x.yaml"));
    TH_CHECK(t, !strcmp(pose_program_description(pp), "fake"));
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, pose_program_bind(pp, NULL, &e), BF_EX_NOINPUT);
    bf_err_clear(&e);
    pose_env env;
    pose_env_init(&env);
    TH_EQ(t, pose_program_bind(pp, &env, &e), 0);
    TH_EQ(t, pose_program_bind(pp, &env, &e), 0); /* once */
    TH_EQ(t, fs.binds, 2);
    double q[SK_NDOF], t0, span;
    pose_eval(pp, 1, q);
    TH_NEAR(t, q[0], 0.75, 0);
    TH_EQ(t, pose_program_recorded(pp, &t0, &span), 1);
    TH_NEAR(t, t0, 2, 0);
    TH_NEAR(t, span, 3, 0);
    pose_program_free(pp);
    TH_EQ(t, freed, 1);
}

int main(void)
{
    th_state t = TH_INIT("test_posecore");
    TH_RUN(&t, test_eq3);
    TH_RUN(&t, test_eq11);
    TH_RUN(&t, test_selection);
    TH_RUN(&t, test_recorded);
    TH_RUN(&t, test_deferred);
    return th_done(&t);
}
