/* test_fit.c - lib/fit (issue 12): the windows restart from the measured
 * state exactly (dyn_set_state round trip; a replay with the true
 * coefficients reproduces the recording), planted coefficients are
 * recovered from a noise-free recording flown in-process by the truth,
 * a parameter the recording cannot determine is reported as not
 * identifiable, the window split, and bad input. */
#include <hdf5.h>

#include "harness.h"
#include "bf.h"
#include "body.h"
#include "dyn.h"
#include "fit.h"
#include "pose.h"
#include "quat.h"
#include "skel.h"
#include "signals.h"

/* A recording flown by `truth` in-process: the box pose with two
 * patterns driven by sines (a turn with roll and pitch, and the knees),
 * rate Hz for dur s after a trim. */
typedef struct rec {
    pose_program *prog;
    size_t n;
    double *t, *q, *w, *yaw, *pelvis;
} rec;

static pose_program *program(int moving)
{
    double box[SK_NDOF];
    sk_box_pose(box);
    pose_program *pp = pose_program_new(box);
    if (!moving)
        return pp;
    pose_pattern a, b;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    a.v[sk_dof_index("RightHip.phi")] = 0.4;
    a.v[sk_dof_index("LeftShoulder.theta")] = 0.5;
    a.v[sk_dof_index("Lumbar.psi")] = 0.3;
    a.v[sk_dof_index("Neck.psi")] = 0.3;
    b.v[sk_dof_index("RightKnee.phi")] = 0.5;
    b.v[sk_dof_index("LeftKnee.phi")] = 0.5;
    pose_program_add(pp, &a, sig_sine(0.6, 0.23, 0.3));
    pose_program_add(pp, &b, sig_sine(0.4, 0.41, 1.0));
    return pp;
}

static void fly_truth(const body_model *truth, int moving, double rate,
                      double dur, rec *r)
{
    dyn_sim *sim = bf_malloc(sizeof *sim);
    dyn_trim_report tr;
    bf_err e;
    memset(r, 0, sizeof *r);
    r->prog = program(moving);
    double dt = 1 / rate;
    r->n = (size_t)llround(dur * rate) + 1;
    r->t = bf_malloc(r->n * sizeof *r->t);
    r->q = bf_malloc(4 * r->n * sizeof *r->q);
    r->w = bf_malloc(3 * r->n * sizeof *r->w);
    r->yaw = bf_malloc(r->n * sizeof *r->yaw);
    r->pelvis = bf_malloc(3 * r->n * sizeof *r->pelvis);
    dyn_init(sim, truth, pose_eval_cb, r->prog, dt);
    dyn_trim(sim, 10, &tr, &e);
    for (size_t k = 0; k < r->n; k++) {
        dyn_out o;
        double R[9], g[3];
        if (k)
            dyn_step(sim);
        dyn_output(sim, &o);
        r->t[k] = o.t;
        memcpy(&r->q[4 * k], o.q, sizeof o.q);
        memcpy(&r->w[3 * k], o.w_body, sizeof o.w_body);
        r->yaw[k] = o.yaw_rate;
        qt_to_R(o.q, R);
        qt_mat_vec(R, o.cg_B, g);
        for (int i = 0; i < 3; i++)
            r->pelvis[3 * k + i] = o.p[i] - g[i];
    }
    free(sim);
}

static void rec_free(rec *r)
{
    pose_program_free(r->prog);
    free(r->t);
    free(r->q);
    free(r->w);
    free(r->yaw);
    free(r->pelvis);
}

static const char *const names[5] = {"t", "q", "w", "yaw", "pelvis"};

/* The problem: windows of `win` s, every `every`-th held out. */
static void problem(fit_problem *P, const body_model *analysis,
                    const fit_recording *fr, double win, long every,
                    fit_window **w, size_t *nw)
{
    memset(P, 0, sizeof *P);
    *w = NULL;
    *nw = 0;
    fit_windows(fr, 0, win, every, 0, 0, -1, w, nw);
    P->body = *analysis;
    P->rec[0] = fr;
    P->win = *w;
    P->n_win = *nw;
    P->channels = P->available = (1u << FIT_NCHAN) - 1;
    static const double noise[FIT_NCHAN] = {0.15, 0.15, 0.15, 0.05,
                                            0.05, 0.45, 1.5};
    memcpy(P->noise, noise, sizeof noise);
    P->decimate = 2;
    P->dt = 1.0 / 120;
    P->threads = 2;
}

/* dyn_set_state gives back the body rate it was given (model.md 4), in
 * both formulations, while limbs move. */
static void test_set_state(th_state *t)
{
    body_model b;
    body_default(&b);
    pose_program *pp = program(1);
    for (int mom = 0; mom < 2; mom++) {
        b.momentum = mom;
        dyn_sim *sim = bf_malloc(sizeof *sim);
        dyn_init(sim, &b, pose_eval_cb, pp, 1.0 / 240);
        double p[3] = {1, 2, 3}, v[3] = {0.5, -0.3, -50};
        double q[4] = {0.3, 0.5, -0.6, 0.2}, w[3] = {0.4, -1.1, 0.7};
        dyn_set_state(sim, 1.7, p, v, q, w);
        dyn_out o;
        dyn_output(sim, &o);
        double qn[4] = {0.3, 0.5, -0.6, 0.2};
        qt_normalize(qn);
        for (int i = 0; i < 3; i++) {
            TH_NEAR(t, o.w_body[i], w[i], 1e-12);
            TH_NEAR(t, o.v[i], v[i], 0);
        }
        for (int i = 0; i < 4; i++)
            TH_NEAR(t, o.q[i], qn[i], 1e-15);
        TH_NEAR(t, o.t, 1.7, 0);
        free(sim);
    }
    pose_program_free(pp);
}

/* Flown with the truth's own coefficients, every window reproduces the
 * recording (only the central-difference start velocity differs). */
static void test_replay_exact(th_state *t)
{
    body_model truth;
    body_default(&truth);
    rec r;
    fly_truth(&truth, 1, 120, 8, &r);
    fit_recording fr;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, fit_recording_init(&fr, "mem", &truth, r.t, r.n, r.q, r.w,
                                r.yaw, r.pelvis, r.prog, 0, names, &e), 0);
    fit_problem P;
    fit_window *w;
    size_t nw;
    problem(&P, &truth, &fr, 2, 0, &w, &nw);
    TH_EQ(t, nw, 4);
    double th[FIT_NPARAM];
    fit_theta_of_body(&truth, 0, th);
    fit_flight f;
    TH_EQ(t, fit_fly(&P, th, &f, &e), 0);
    double rms[FIT_NCHAN * FIT_NSPLIT];
    fit_flight_rms(&P, &f, rms);
    for (int c = 0; c <= FIT_YAW_RATE; c++)
        TH_CHECK(t, rms[c * FIT_NSPLIT] < 1e-4);        /* rad/s */
    for (int c = FIT_ROLL; c <= FIT_PITCH; c++)
        TH_CHECK(t, rms[c * FIT_NSPLIT] < 3e-5);        /* rad */
    TH_CHECK(t, rms[FIT_HORIZONTAL * FIT_NSPLIT] < 2e-3);  /* m/s */
    TH_CHECK(t, rms[FIT_VERTICAL * FIT_NSPLIT] < 2e-3);
    /* and the motion is real: a 30 % drag change shows */
    th[FIT_C_D] *= 1.3;
    fit_flight g;
    fit_fly(&P, th, &g, &e);
    double rg[FIT_NCHAN * FIT_NSPLIT];
    fit_flight_rms(&P, &g, rg);
    TH_CHECK(t, rg[FIT_VERTICAL * FIT_NSPLIT] > 0.5);
    TH_CHECK(t, rg[FIT_YAW_RATE * FIT_NSPLIT] > 100 * rms[FIT_YAW_RATE *
                                                           FIT_NSPLIT]);
    fit_flight_free(&f);
    fit_flight_free(&g);
    fit_recording_free(&fr);
    free(w);
    rec_free(&r);
}

/* C_D, C_yaw and C_roll planted 30-40 % away: recovered from the default
 * start, reported identifiable, the residual gone. */
static void test_recovery(th_state *t)
{
    body_model truth, start;
    body_default(&truth);
    body_default(&start);
    truth.C_D = 1.1;
    truth.C_yaw = 0.7;
    truth.C_roll = 0.4;
    rec r;
    fly_truth(&truth, 1, 120, 12, &r);
    fit_recording fr;
    bf_err e;
    bf_err_clear(&e);
    fit_recording_init(&fr, "mem", &start, r.t, r.n, r.q, r.w, r.yaw,
                       r.pelvis, r.prog, 0, names, &e);
    fit_problem P;
    fit_window *w;
    size_t nw;
    problem(&P, &start, &fr, 2, 3, &w, &nw);
    TH_EQ(t, nw, 6);
    fit_opts o;
    fit_opts_default(&o, &start, 0);
    memset(o.free, 0, sizeof o.free);
    o.free[FIT_C_D] = o.free[FIT_C_YAW] = o.free[FIT_C_ROLL] = 1;
    fit_result *R = bf_calloc(1, sizeof *R);
    TH_EQ(t, fit_solve(&P, &o, R, &e), 0);
    TH_EQ(t, R->n_free, 3);
    /* within 2 standard errors and 5 %; C_D and C_yaw, well excited by
     * this recording, to 0.2 % (the start velocity's central difference
     * is the only error) */
    TH_NEAR(t, R->theta[FIT_C_D] / 1.1, 1, 2e-3);
    TH_NEAR(t, R->theta[FIT_C_YAW] / 0.7, 1, 2e-3);
    static const double want[3] = {1.1, 0.7, 0.4};
    static const int par[3] = {FIT_C_D, FIT_C_YAW, FIT_C_ROLL};
    for (int i = 0; i < 3; i++) {
        double z = fabs(log(R->theta[par[i]] / want[i]));
        TH_CHECK(t, z < 0.05 && z < 2 * R->std_error[par[i]]);
    }
    TH_NEAR(t, R->theta[FIT_C_L], start.C_L, 0); /* fixed */
    TH_CHECK(t, R->identifiable[FIT_C_D] && R->identifiable[FIT_C_YAW] &&
                R->identifiable[FIT_C_ROLL]);
    TH_CHECK(t, isnan(R->std_error[FIT_C_L]));
    TH_CHECK(t, R->cost_end < 1e-3 * R->cost_start);
    TH_CHECK(t, R->condition >= 1 && isfinite(R->condition));
    TH_CHECK(t, R->singular[0] >= R->singular[1] &&
                R->singular[1] >= R->singular[2] && R->singular[2] > 0);
    /* held-out windows improve too */
    fit_flight fb, fa;
    double rb[FIT_NCHAN * FIT_NSPLIT], ra[FIT_NCHAN * FIT_NSPLIT];
    double th0[FIT_NPARAM];
    fit_theta_of_body(&start, 0, th0);
    fit_fly(&P, th0, &fb, &e);
    fit_fly(&P, R->theta, &fa, &e);
    fit_flight_rms(&P, &fb, rb);
    fit_flight_rms(&P, &fa, ra);
    int k = FIT_YAW_RATE * FIT_NSPLIT + FIT_SPLIT_HELD_OUT;
    TH_CHECK(t, ra[k] < 0.05 * rb[k]);
    TH_CHECK(t, isnan(ra[FIT_YAW_RATE * FIT_NSPLIT + FIT_SPLIT_VALIDATION]));
    /* the same with one thread: the result does not depend on threads */
    P.threads = 1;
    fit_result *R1 = bf_calloc(1, sizeof *R1);
    fit_solve(&P, &o, R1, &e);
    TH_NEAR(t, R1->theta[FIT_C_YAW], R->theta[FIT_C_YAW], 0);
    TH_NEAR(t, R1->std_error[FIT_C_D], R->std_error[FIT_C_D], 0);
    free(R1);
    fit_flight_free(&fb);
    fit_flight_free(&fa);
    free(R);
    fit_recording_free(&fr);
    free(w);
    rec_free(&r);
}

/* A recording without rotation cannot determine the damping: C_yaw is
 * reported not identifiable (huge standard error), C_D is. */
static void test_unidentifiable(th_state *t)
{
    body_model truth, start;
    body_default(&truth);
    body_default(&start);
    truth.C_D = 1.0;
    rec r;
    fly_truth(&truth, 0, 60, 10, &r);
    fit_recording fr;
    bf_err e;
    bf_err_clear(&e);
    fit_recording_init(&fr, "mem", &start, r.t, r.n, r.q, r.w, r.yaw,
                       r.pelvis, r.prog, 0, names, &e);
    fit_problem P;
    fit_window *w;
    size_t nw;
    problem(&P, &start, &fr, 2, 0, &w, &nw);
    P.dt = 1.0 / 60;
    /* every window starts at the truth's terminal speed, which the start
     * coefficients do not hold: the vertical channel tells C_D */
    fit_opts o;
    fit_opts_default(&o, &start, 0);
    memset(o.free, 0, sizeof o.free);
    o.free[FIT_C_D] = o.free[FIT_C_YAW] = 1;
    fit_result *R = bf_calloc(1, sizeof *R);
    TH_EQ(t, fit_solve(&P, &o, R, &e), 0);
    TH_CHECK(t, R->identifiable[FIT_C_D]);
    TH_NEAR(t, R->theta[FIT_C_D], 1.0, 0.01);
    TH_CHECK(t, !R->identifiable[FIT_C_YAW]);
    TH_CHECK(t, R->rel_std_error[FIT_C_YAW] > 1);
    TH_CHECK(t, R->condition > 1e3);
    free(R);
    fit_recording_free(&fr);
    free(w);
    rec_free(&r);
}

static void test_windows(th_state *t)
{
    fit_recording fr;
    memset(&fr, 0, sizeof fr);
    double tt[1201];
    for (int k = 0; k <= 1200; k++)
        tt[k] = 5 + k / 60.0; /* 20 s at 60 Hz, starting at 5 s */
    fr.t = tt;
    fr.n = 1201;
    fit_window *w = NULL;
    size_t nw = 0;
    TH_EQ(t, fit_windows(&fr, 0, 3, 3, 0, 0, -1, &w, &nw), 6);
    for (size_t i = 0; i < nw; i++) {
        TH_EQ(t, w[i].k0, 180 * i);
        TH_EQ(t, w[i].k1, 180 * (i + 1));
        TH_EQ(t, w[i].split, i % 3 == 2 ? FIT_SPLIT_HELD_OUT : FIT_SPLIT_FIT);
    }
    /* a time range, and a validation recording appended */
    TH_EQ(t, fit_windows(&fr, 1, 5, 0, 0, 0, FIT_SPLIT_VALIDATION, &w, &nw),
          4);
    TH_EQ(t, nw, 10);
    TH_EQ(t, w[9].rec, 1);
    TH_EQ(t, w[9].split, FIT_SPLIT_VALIDATION);
    free(w);
    w = NULL;
    nw = 0;
    fit_windows(&fr, 0, 4, 0, 8, 12.5, -1, &w, &nw);
    TH_EQ(t, nw, 5);
    for (size_t i = 0; i < nw; i++) /* starts 0 4 8 12 16: 8, 12 held out */
        TH_EQ(t, w[i].split, i == 2 || i == 3);
    free(w);
    w = NULL;
    nw = 0;
    TH_EQ(t, fit_windows(&fr, 0, 21, 0, 0, 0, -1, &w, &nw), 0);
    free(w);
}

static void test_bad_input(th_state *t)
{
    body_model b;
    body_default(&b);
    rec r;
    fly_truth(&b, 1, 60, 8, &r);
    fit_recording fr;
    bf_err e;
    /* NaN in the data names the dataset and the frame */
    r.w[3 * 100 + 1] = NAN;
    bf_err_clear(&e);
    TH_EQ(t, fit_recording_init(&fr, "s.h5", &b, r.t, r.n, r.q, r.w, r.yaw,
                                r.pelvis, r.prog, 0, names, &e),
          BF_EX_DATAERR);
    TH_CHECK(t, strstr(e.msg, "s.h5: w:") && strstr(e.msg, "frame 100"));
    r.w[3 * 100 + 1] = 0;
    bf_err_clear(&e);
    fit_recording_init(&fr, "s.h5", &b, r.t, r.n, r.q, r.w, r.yaw, r.pelvis,
                       r.prog, 0, names, &e);
    fit_problem P;
    fit_window *w;
    size_t nw;
    problem(&P, &b, &fr, 2, 0, &w, &nw);
    fit_opts o;
    fit_opts_default(&o, &b, 0);
    fit_result *R = bf_calloc(1, sizeof *R);
    /* every parameter fixed */
    memset(o.free, 0, sizeof o.free);
    bf_err_clear(&e);
    TH_EQ(t, fit_solve(&P, &o, R, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "every parameter is fixed") != NULL);
    /* bounds that exclude the start */
    o.free[FIT_C_YAW] = 1;
    o.lo[FIT_C_YAW] = 0.6;
    bf_err_clear(&e);
    TH_EQ(t, fit_solve(&P, &o, R, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "C_yaw") && strstr(e.msg, "exclude"));
    /* more free parameters than fit windows allow */
    fit_opts_default(&o, &b, 0);
    bf_err_clear(&e);
    TH_EQ(t, fit_solve(&P, &o, R, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "4 fit windows for 6 free") != NULL);
    free(R);
    fit_recording_free(&fr);
    free(w);
    rec_free(&r);
}

static void test_names(th_state *t)
{
    TH_CHECK(t, strcmp(fit_param_names[FIT_C_ROLL], "C_roll") == 0);
    TH_CHECK(t, strcmp(fit_param_names[FIT_AIR_SPEED], "air_speed") == 0);
    TH_CHECK(t, fit_param_names[FIT_NPARAM] == NULL);
    TH_CHECK(t, fit_channel_names[FIT_NCHAN] == NULL);
    TH_CHECK(t, fit_component_names[FIT_NCOMP] == NULL);
    int k = 0;
    for (int c = 0; c < FIT_NCHAN; c++)
        for (int j = 0; j < fit_channel_width(c); j++, k++)
            TH_EQ(t, fit_component_channel(k), c);
    TH_EQ(t, k, FIT_NCOMP);
    TH_NEAR(t, fit_channel_paper_rms(FIT_YAW_RATE), 0.15, 0);
    TH_NEAR(t, fit_channel_paper_rms(FIT_HORIZONTAL), 0.45, 0);
    TH_NEAR(t, fit_channel_paper_rms(FIT_VERTICAL), 1.5, 0);
}

/* Fixture for fit_test.sh: set element `index` (row-major) of a float64
 * dataset of an HDF5 file to NaN, in place (a corrupt session the stages
 * never write themselves).  Returns 0 on success. */
static int poison(const char *path, const char *dset, long index)
{
    int rc = 1;
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = f < 0 ? -1 : H5Dopen2(f, dset, H5P_DEFAULT);
    hid_t sp = d < 0 ? -1 : H5Dget_space(d);
    if (sp >= 0) {
        hssize_t n = H5Sget_simple_extent_npoints(sp);
        double *x = malloc((size_t)n * sizeof *x);
        if (x && index < n &&
            H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x) >= 0) {
            x[index] = NAN;
            rc = H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                          x) < 0;
        }
        free(x);
        H5Sclose(sp);
    }
    if (d >= 0)
        H5Dclose(d);
    if (f >= 0)
        H5Fclose(f);
    return rc;
}

/* fit_flight_rms against the analytic answer: errors of +-(k + 1) on
 * component k, so every channel's RMS is its component's k + 1 whatever
 * the number of samples of a split (the horizontal channel: the RMS of
 * the error vector, sqrt(6^2 + 7^2)); a split without samples is NaN,
 * and so is a channel the recordings lack. */
static void test_flight_rms(th_state *t)
{
    enum { N = 10 };
    fit_window w[2] = {{.split = FIT_SPLIT_FIT}, {.split = FIT_SPLIT_HELD_OUT}};
    fit_problem P;
    memset(&P, 0, sizeof P);
    P.win = w;
    P.n_win = 2;
    P.available = ((1u << FIT_NCHAN) - 1) & ~(1u << FIT_PITCH);
    double sim[N * FIT_NCOMP], meas[N * FIT_NCOMP], rms[FIT_NCHAN * FIT_NSPLIT];
    size_t win[N];
    for (size_t j = 0; j < N; j++) {
        win[j] = j < 3 ? 0 : 1; /* 3 samples fit, 7 held out */
        for (int k = 0; k < FIT_NCOMP; k++) {
            meas[j * FIT_NCOMP + k] = 0.25 * k;
            sim[j * FIT_NCOMP + k] = 0.25 * k + (j % 2 ? 1.0 : -1.0) * (k + 1);
        }
    }
    fit_flight f = {.n_samples = N, .sim = sim, .meas = meas, .window = win};
    fit_flight_rms(&P, &f, rms);
    static const double want[FIT_NCHAN] = {1, 2, 3, 4, 5, 0, 8};
    for (int c = 0; c < FIT_NCHAN; c++)
        for (int sp = 0; sp < 2; sp++) {
            double r = rms[c * FIT_NSPLIT + sp];
            if (c == FIT_PITCH)
                TH_CHECK(t, isnan(r));
            else if (c == FIT_HORIZONTAL)
                TH_NEAR(t, r, sqrt(85.0), 1e-12);
            else
                TH_NEAR(t, r, want[c], 1e-12);
        }
    for (int c = 0; c < FIT_NCHAN; c++)
        TH_CHECK(t, isnan(rms[c * FIT_NSPLIT + FIT_SPLIT_VALIDATION]));
}

int main(int argc, char **argv)
{
    if (argc == 5 && strcmp(argv[1], "--poison") == 0)
        return poison(argv[2], argv[3], atol(argv[4]));
    th_state t = TH_INIT("test_fit");
    TH_RUN(&t, test_names);
    TH_RUN(&t, test_flight_rms);
    TH_RUN(&t, test_windows);
    TH_RUN(&t, test_set_state);
    TH_RUN(&t, test_replay_exact);
    TH_RUN(&t, test_recovery);
    TH_RUN(&t, test_unidentifiable);
    TH_RUN(&t, test_bad_input);
    return th_done(&t);
}
