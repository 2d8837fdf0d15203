/* test_skyplant.c - the skydiver as an fr_plant (lib/skyplant.c): every
 * output is the simulator's state variable skyplant.h names, computed here
 * again from an independent replay of the same run; the heading-frame
 * velocities are a rotation of the inertial ones (their norm is the
 * horizontal speed, throughout a turn of more than a radian); units. */
#include "harness.h"
#include "bf.h"
#include "skyplant.h"

/* The input of the runs: a step of the pattern angle at t = 0.5 s. */
static double step_u(const void *ctx, double t)
{
    (void)ctx;
    return t < 0.5 ? 0 : 0.4;
}

typedef struct replay {
    const skp_plant *p;
} replay;

/* pose = pose_0 + u(t) pattern (skyplant.h, Eq. 4) */
static void replay_pose(void *ctx, double t, double q[SK_NDOF])
{
    const replay *r = ctx;
    double a = step_u(NULL, t);
    for (int k = 0; k < SK_NDOF; k++)
        q[k] = r->p->pose0[k] + a * r->p->pattern.v[k];
}

/* What skyplant.h promises for output `out` of simulator outputs o. */
static double expected(int out, const dyn_out *o)
{
    double c = cos(o->heading), s = sin(o->heading);
    switch (out) {
    case SKP_YAW_RATE: return o->yaw_rate;
    case SKP_ROLL_RATE: return o->w_body[2];
    case SKP_PITCH_RATE: return o->w_body[0];
    case SKP_FALL_RATE: return -o->v[2];
    case SKP_FORWARD_VEL: return c * o->v[0] + s * o->v[1];
    case SKP_LATERAL_VEL: return -s * o->v[0] + c * o->v[1];
    case SKP_HORIZ_SPEED: return hypot(o->v[0], o->v[1]);
    default: return o->yaw_rate_body;
    }
}

static void test_outputs(th_state *t)
{
    static skp_plant p;
    static body_model b;
    static dyn_sim sim;
    double neutral[SK_NDOF];
    pose_pattern pat;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    sk_box_pose(neutral);
    memset(&pat, 0, sizeof pat);
    /* an asymmetric pattern: the right arm swept forward, the left leg
     * spread: it banks and turns */
    pat.v[3 * SK_R_SHOULDER + 2] = 0.6;
    pat.v[3 * SK_L_HIP + 1] = 0.8;
    TH_EQ(t, skp_init(&p, &b, neutral, &pat, NULL, SKP_YAW_RATE, 5.0, 1.0 / 240,
                      0, 0.05, &e), 0);
    enum { N = 2400 }; /* 10 s at 1/240 */
    static double y[SKP_N_OUTPUTS][N];
    double y0[SKP_N_OUTPUTS];
    for (int out = 0; out < SKP_N_OUTPUTS; out++) {
        void *run = NULL;
        p.output = out;
        TH_EQ(t, p.fr.ops->start(p.fr.ctx, 1.0 / 240, step_u, NULL, &run,
                                 &y0[out], &e), 0);
        TH_EQ(t, p.fr.ops->advance(run, N, y[out], &e), 0);
        TH_CHECK(t, p.fr.ops->cost(run) == 4 * N); /* RK4: 4 per step */
        p.fr.ops->stop(run);
    }
    /* the same run replayed on the simulator directly */
    replay r = {&p};
    sim = p.trimmed;
    sim.pose = replay_pose;
    sim.ctx = &r;
    sim.dt = 1.0 / 240;
    dyn_out o;
    dyn_output(&sim, &o);
    double worst = 0, worst_norm = 0, turned = 0;
    for (int out = 0; out < SKP_N_OUTPUTS; out++)
        worst = fmax(worst, fabs(y0[out] - expected(out, &o)));
    for (int k = 0; k < N; k++) {
        dyn_step(&sim);
        dyn_output(&sim, &o);
        for (int out = 0; out < SKP_N_OUTPUTS; out++)
            worst = fmax(worst, fabs(y[out][k] - expected(out, &o)));
        double f = y[SKP_FORWARD_VEL][k], l = y[SKP_LATERAL_VEL][k],
               h = y[SKP_HORIZ_SPEED][k];
        worst_norm = fmax(worst_norm, fabs(hypot(f, l) - h));
        turned = fmax(turned, fabs(o.heading));
    }
    printf("  skyplant outputs vs a replay: worst %.1e; |heading-frame "
           "velocity| - horizontal speed %.1e over a turn of %.2f rad\n",
           worst, worst_norm, turned);
    TH_CHECK(t, worst < 1e-12);       /* the same arithmetic */
    TH_CHECK(t, worst_norm < 1e-12);  /* a rotation */
    TH_CHECK(t, turned > 1.0);        /* ... by a sizeable angle */
    TH_CHECK(t, y[SKP_HORIZ_SPEED][N - 1] > 0.5);
}

static void test_names_units(th_state *t)
{
    static const char *const want[] = {
        "yaw_rate", "roll_rate", "pitch_rate", "fall_rate",
        "forward_velocity", "lateral_velocity", "horizontal_speed",
        "body_yaw_rate"};
    static const int rate[] = {1, 1, 1, 0, 0, 0, 0, 1};
    int n = 0;
    while (skp_output_names[n])
        n++;
    TH_EQ(t, n, SKP_N_OUTPUTS);
    for (int i = 0; i < SKP_N_OUTPUTS && i < n; i++) {
        TH_CHECK(t, strcmp(skp_output_names[i], want[i]) == 0);
        TH_CHECK(t, strcmp(skp_output_units(i), rate[i] ? "rad/s" : "m/s") ==
                        0);
    }
    /* bad arguments */
    static skp_plant p;
    static body_model b;
    double neutral[SK_NDOF] = {0};
    pose_pattern pat;
    bf_err e;
    memset(&pat, 0, sizeof pat);
    body_default(&b);
    bf_err_clear(&e);
    TH_EQ(t, skp_init(&p, &b, neutral, &pat, NULL, SKP_N_OUTPUTS, 1, 0.01, 0, 0.1, &e),
          BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_EQ(t, skp_init(&p, &b, neutral, &pat, NULL, SKP_YAW_RATE, 1, 0, 0, 0.1, &e),
          BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "trim step") != NULL);
}

/* trim_pattern (trim.h): a neutral that keeps turning, a plant pattern
 * that cannot turn the body (both knees: symmetric), and a turning trim
 * pattern: the operating point moves along the trim pattern only, to a
 * zero yaw rate; along the plant's own pattern the search fails. */
static void test_trim_pattern(th_state *t)
{
    static skp_plant p, q;
    static body_model b;
    double neutral[SK_NDOF];
    pose_pattern knees, turn;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    b.momentum = BODY_MOMENTUM_RIGID;
    sk_box_pose(neutral);
    neutral[3 * SK_R_SHOULDER + 2] += 0.05; /* a slow turn */
    memset(&knees, 0, sizeof knees);
    knees.v[3 * SK_R_KNEE] = knees.v[3 * SK_L_KNEE] = 0.5;
    turn = knees;
    memset(turn.v, 0, sizeof turn.v);
    turn.v[3 * SK_R_SHOULDER + 2] = 1.0;
    TH_EQ(t, skp_init(&p, &b, neutral, &knees, &turn, SKP_YAW_RATE, 20.0,
                      1.0 / 120, 0.3, 0.05, &e), 0);
    TH_CHECK(t, p.op.searched && p.op.converged);
    TH_CHECK(t, fabs(p.op.yaw_rate_neutral) > 10 * TRIM_YAW_TOL);
    TH_CHECK(t, fabs(p.op.yaw_rate) < TRIM_YAW_TOL);
    TH_NEAR(t, p.op.offset, -0.05, 0.01); /* undoes the planted turn */
    double worst = 0;
    for (int k = 0; k < SK_NDOF; k++)
        worst = fmax(worst, fabs(p.pose0[k] - (neutral[k] + p.op.offset * turn.v[k])));
    TH_CHECK(t, worst < 1e-15);
    TH_CHECK(t, memcmp(p.pattern.v, knees.v, sizeof knees.v) == 0);
    TH_EQ(t, skp_init(&q, &b, neutral, &knees, NULL, SKP_YAW_RATE, 20.0,
                      1.0 / 120, 0.3, 0.05, &e), 0);
    TH_CHECK(t, q.op.searched && !q.op.converged && q.op.offset == 0);
}

int main(void)
{
    th_state t = TH_INIT("test_skyplant");
    TH_RUN(&t, test_names_units);
    TH_RUN(&t, test_outputs);
    TH_RUN(&t, test_trim_pattern);
    return th_done(&t);
}
