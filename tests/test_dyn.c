/* test_dyn.c - the physics checks of model.md 7 on the dynamics:
 * conservation in vacuum (independent momentum recomputation, falling
 * cat), torque-free spin (energy, polhode), symmetry, mirror, heading
 * invariance, RK4 order, calibration (fall rate, stability, PC1 turn),
 * trim reporting.  Prints the RHS rate as information. */
#include <yaml.h>

#include "harness.h"
#include "bf.h"
#include "body.h"
#include "dyn.h"
#include "freq.h"
#include "quat.h"
#include "skel.h"
#include "skyplant.h"

#undef I /* complex.h's imaginary unit (freq.h); I names inertias here */

/* ---- pose programs for the tests ------------------------------------- */

enum { SIG_SINE, SIG_STEP, SIG_CONE_COS };

typedef struct term {
    int kind;
    double amp, freq, phase; /* sine: amp sin(2 pi f t + phase) */
    double t0, ramp;         /* step: amp, raised-cosine ramp from t0 */
    double v[SK_NDOF];
} term;

typedef struct prog {
    double neutral[SK_NDOF];
    int n;
    term term[4];
} prog;

static double signal(const term *s, double t)
{
    switch (s->kind) {
    case SIG_SINE:
        return s->amp * sin(2 * BF_PI * s->freq * t + s->phase);
    case SIG_CONE_COS: /* amp (1 - cos): returns to 0 every period */
        return s->amp * (1 - cos(2 * BF_PI * s->freq * t));
    default:
        if (t <= s->t0)
            return 0;
        if (t >= s->t0 + s->ramp)
            return s->amp;
        return s->amp * 0.5 * (1 - cos(BF_PI * (t - s->t0) / s->ramp));
    }
}

static void prog_cb(void *ctx, double t, double q[SK_NDOF])
{
    const prog *p = ctx;
    memcpy(q, p->neutral, sizeof p->neutral);
    for (int i = 0; i < p->n; i++) {
        double a = signal(&p->term[i], t);
        for (int k = 0; k < SK_NDOF; k++)
            q[k] += a * p->term[i].v[k];
    }
}

static void prog_box(prog *p)
{
    memset(p, 0, sizeof *p);
    sk_box_pose(p->neutral);
}

static term *prog_add(prog *p, int kind, double amp, double freq,
                      const double v[SK_NDOF])
{
    term *s = &p->term[p->n++];
    memset(s, 0, sizeof *s);
    s->kind = kind, s->amp = amp, s->freq = freq;
    memcpy(s->v, v, sizeof s->v);
    return s;
}

static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

static void random_pattern(unsigned long long *seed, double scale,
                           double v[SK_NDOF])
{
    for (int k = 0; k < SK_NDOF; k++)
        v[k] = scale * urand(seed);
}

/* ---- the published pattern, read from tests/data ----------------------- */

static yaml_node_t *map_get(yaml_document_t *d, yaml_node_t *m,
                            const char *key)
{
    if (!m || m->type != YAML_MAPPING_NODE)
        return NULL;
    for (yaml_node_pair_t *p = m->data.mapping.pairs.start;
         p < m->data.mapping.pairs.top; p++) {
        yaml_node_t *k = yaml_document_get_node(d, p->key);
        if (k && k->type == YAML_SCALAR_NODE &&
            strcmp((const char *)k->data.scalar.value, key) == 0)
            return yaml_document_get_node(d, p->value);
    }
    return NULL;
}

/* PC[k] = value_deg * pi / 180 (the file's header); 0 on success. */
static int read_published(const char *who, const char *pc, double v[SK_NDOF])
{
    char path[512];
    yaml_parser_t parser;
    yaml_document_t doc;
    int rc = -1;
    FILE *f = fopen(th_data(path, sizeof path, "published_patterns.yaml"), "rb");
    memset(v, 0, sizeof(double) * SK_NDOF);
    if (!f)
        return -1;
    yaml_parser_initialize(&parser);
    yaml_parser_set_input_file(&parser, f);
    if (!yaml_parser_load(&parser, &doc))
        goto done_parser;
    yaml_node_t *m = map_get(&doc, map_get(&doc, yaml_document_get_root_node(&doc), who), pc);
    if (m && m->type == YAML_MAPPING_NODE) {
        rc = 0;
        for (yaml_node_pair_t *p = m->data.mapping.pairs.start;
             p < m->data.mapping.pairs.top; p++) {
            yaml_node_t *k = yaml_document_get_node(&doc, p->key);
            yaml_node_t *x = yaml_document_get_node(&doc, p->value);
            int i = sk_dof_index((const char *)k->data.scalar.value);
            if (i < 0) {
                rc = -1;
                break;
            }
            v[i] = atof((const char *)x->data.scalar.value) * BF_DEG;
        }
    }
    yaml_document_delete(&doc);
done_parser:
    yaml_parser_delete(&parser);
    fclose(f);
    return rc;
}

/* ---- helpers ------------------------------------------------------------- */

static double vnorm(const double v[3]) { return sqrt(qt_dot(v, v)); }

/* rotation angle between two attitudes */
static double quat_angle(const double a[4], const double b[4])
{
    double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    return 2 * acos(fmin(1.0, d));
}

static void vacuum(dyn_sim *sim)
{
    sim->aero = 0;
    memset(sim->gravity, 0, sizeof sim->gravity);
    memset(sim->s.v, 0, sizeof sim->s.v);
}

/* Total angular momentum about the CG and CG velocity recomputed from
 * every segment's inertial motion: 4th-order central differences of its
 * attitude and CG over the ring of 5 samples (centre = sample 2). */
typedef struct ring {
    double R[5][SK_NSEG][9], x[5][SK_NSEG][3];
    int n;
} ring;

static void ring_push(ring *r, dyn_sim *sim)
{
    static dyn_segments sv;
    dyn_segment_view(sim, &sv);
    memmove(r->R[0], r->R[1], sizeof r->R[0] * 4);
    memmove(r->x[0], r->x[1], sizeof r->x[0] * 4);
    memcpy(r->R[4], sv.R, sizeof r->R[4]);
    memcpy(r->x[4], sv.cg, sizeof r->x[4]);
    if (r->n < 5)
        r->n++;
}

static double d4(double a, double b, double d, double e, double h)
{
    return (a - 8 * b + 8 * d - e) / (12 * h);
}

static void ring_momentum(const ring *r, const body_model *b, double h,
                          double L[3], double vcg[3])
{
    double M = 0, xc[3] = {0, 0, 0}, vc[3] = {0, 0, 0};
    double xd[SK_NSEG][3];
    for (int s = 0; s < SK_NSEG; s++) {
        double m = b->seg[s].mass;
        for (int i = 0; i < 3; i++) {
            xd[s][i] = d4(r->x[0][s][i], r->x[1][s][i], r->x[3][s][i],
                          r->x[4][s][i], h);
            xc[i] += m * r->x[2][s][i];
            vc[i] += m * xd[s][i];
        }
        M += m;
    }
    for (int i = 0; i < 3; i++)
        xc[i] /= M, vc[i] /= M, L[i] = 0;
    for (int s = 0; s < SK_NSEG; s++) {
        double Rd[9], W[9], w[3], T[9], J[9], Jw[3], d[3], dv[3], x[3];
        const double *R = r->R[2][s];
        for (int i = 0; i < 9; i++)
            Rd[i] = d4(r->R[0][s][i], r->R[1][s][i], r->R[3][s][i],
                       r->R[4][s][i], h);
        qt_mat_mult(Rd, R, W); /* Rdot R^T = [w]x, inertial */
        w[0] = 0.5 * (W[7] - W[5]);
        w[1] = 0.5 * (W[2] - W[6]);
        w[2] = 0.5 * (W[3] - W[1]);
        qt_mat_mul(R, b->seg[s].inertia, T);
        qt_mat_mult(T, R, J);
        qt_mat_vec(J, w, Jw);
        for (int i = 0; i < 3; i++) {
            d[i] = r->x[2][s][i] - xc[i];
            dv[i] = xd[s][i] - vc[i];
        }
        qt_cross(d, dv, x);
        for (int i = 0; i < 3; i++)
            L[i] += Jw[i] + b->seg[s].mass * x[i];
    }
    memcpy(vcg, vc, sizeof vc);
}

/* ---- 1. vacuum: momentum and CG velocity, falling cat ------------------ */

/* Duration: 60 s as model.md 7 asks (about 1 s in the sanitizer build). */
#define VACUUM_SECONDS 60.0

static void test_vacuum_momentum(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    static ring r;
    prog p;
    unsigned long long seed = 2024;
    double v[SK_NDOF];
    body_default(&b);
    b.momentum = BODY_MOMENTUM_FULL; /* check 1 applies to it (model.md 7) */
    prog_box(&p);
    random_pattern(&seed, 0.3, v);
    prog_add(&p, SIG_SINE, 1.0, 0.7, v);
    random_pattern(&seed, 0.3, v);
    prog_add(&p, SIG_SINE, 1.0, 1.3, v)->phase = 0.4;
    double dt = 1.0 / 240;
    dyn_init(&sim, &b, prog_cb, &p, dt);
    vacuum(&sim);
    double v0[3] = {1.0, -2.0, 3.0}, H0[3] = {5.0, -3.0, 8.0};
    memcpy(sim.s.v, v0, sizeof v0);
    memcpy(sim.s.H, H0, sizeof H0);
    memset(&r, 0, sizeof r);
    ring_push(&r, &sim);
    double L0[3], worst_L = 0, worst_v = 0, vc[3], L[3];
    int have0 = 0;
    long n = lround(VACUUM_SECONDS / dt);
    double hrel_max = 0;
    for (long k = 0; k < n; k++) {
        dyn_step(&sim);
        ring_push(&r, &sim);
        if (r.n < 5)
            continue;
        ring_momentum(&r, &b, dt, L, vc);
        if (!have0) {
            memcpy(L0, L, sizeof L);
            have0 = 1;
        }
        double dL[3], dv[3];
        for (int i = 0; i < 3; i++)
            dL[i] = L[i] - L0[i], dv[i] = vc[i] - v0[i];
        worst_L = fmax(worst_L, vnorm(dL) / vnorm(L0));
        worst_v = fmax(worst_v, vnorm(dv) / vnorm(v0));
        hrel_max = fmax(hrel_max, vnorm(sim.slot[sim.end_slot].bp.h_rel));
    }
    printf("  vacuum %g s: momentum drift %.2e, CG velocity drift %.2e "
           "(|h_rel| up to %.2f of |H| %.2f)\n",
           VACUUM_SECONDS, worst_L, worst_v, hrel_max, vnorm(H0));
    TH_CHECK(t, worst_L < 1e-6);
    TH_CHECK(t, worst_v < 1e-6);
    /* the recomputation agrees with the state's H (not only constant) */
    TH_NEAR(t, L0[0], H0[0], 1e-6 * vnorm(H0));
    TH_NEAR(t, L0[2], H0[2], 1e-6 * vnorm(H0));
    TH_CHECK(t, hrel_max > 1.0); /* the limbs really moved */
}

/* Zero total momentum, a limb cycle that returns to its start: the body
 * still turns (falling cat), and the recomputed momentum stays 0. */
/* The box pose with both arms sweeping a cone (shoulder phi ~ sin, theta
 * ~ 1 - cos, 2 s period): a limb cycle that returns to its start. */
static void falling_cat_arms(prog *p)
{
    double v1[SK_NDOF] = {0}, v2[SK_NDOF] = {0};
    prog_box(p);
    v1[3 * SK_R_SHOULDER] = v1[3 * SK_L_SHOULDER] = 0.6;
    v2[3 * SK_R_SHOULDER + 1] = v2[3 * SK_L_SHOULDER + 1] = 0.6;
    prog_add(p, SIG_SINE, 1.0, 0.5, v1);
    prog_add(p, SIG_CONE_COS, 1.0, 0.5, v2);
}

static void test_falling_cat(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    static ring r;
    prog p;
    body_default(&b);
    b.momentum = BODY_MOMENTUM_FULL; /* check 1 applies to it (model.md 7) */
    falling_cat_arms(&p);
    double dt = 1.0 / 240, q0[4];
    dyn_init(&sim, &b, prog_cb, &p, dt);
    vacuum(&sim);
    memcpy(q0, sim.s.q, sizeof q0);
    memset(&r, 0, sizeof r);
    ring_push(&r, &sim);
    double worst = 0, L[3], vc[3], angle_half = 0;
    long n = lround(8.0 / dt); /* 4 cycles of 2 s */
    for (long k = 0; k < n; k++) {
        dyn_step(&sim);
        ring_push(&r, &sim);
        if (r.n == 5) {
            ring_momentum(&r, &b, dt, L, vc);
            worst = fmax(worst, vnorm(L));
        }
        if (k + 1 == n / 2)
            angle_half = quat_angle(q0, sim.s.q);
    }
    double qs[SK_NDOF], qe[SK_NDOF], dq = 0;
    prog_cb(&p, 0, qs);
    prog_cb(&p, sim.s.t, qe);
    for (int k = 0; k < SK_NDOF; k++)
        dq = fmax(dq, fabs(qe[k] - qs[k]));
    double angle = quat_angle(q0, sim.s.q);
    printf("  falling cat: after 2 and 4 arm cycles at H = 0 the body turned "
           "%.2f and %.2f deg (|L| <= %.1e)\n",
           angle_half / BF_DEG, angle / BF_DEG, worst);
    TH_CHECK(t, dq < 1e-12);          /* the pose is back where it began */
    TH_CHECK(t, angle > 5 * BF_DEG);  /* and yet the body reoriented */
    TH_NEAR(t, angle / angle_half, 2.0, 0.2); /* by the same each cycle */
    TH_CHECK(t, worst < 1e-6);
}

/* ---- 2. torque-free rigid spin ----------------------------------------- */

static void euler_rhs(const double I[9], const double Ii[9], const double w[3],
                      double wd[3])
{
    double Iw[3], c[3];
    qt_mat_vec(I, w, Iw);
    qt_cross(Iw, w, c); /* I w' = (I w) x w */
    qt_mat_vec(Ii, c, wd);
}

static void test_rigid_spin(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    static body_props bp;
    prog p;
    body_default(&b);
    prog_box(&p);
    double dt = 1.0 / 240;
    dyn_init(&sim, &b, prog_cb, &p, dt);
    vacuum(&sim);
    body_mass_props(&b, p.neutral, NULL, &bp);
    double w0[3] = {0.3, 1.0, 2.0}, HB[3], R[9], w[3];
    qt_mat_vec(bp.inertia, w0, HB);
    qt_to_R(sim.s.q, R);
    qt_mat_vec(R, HB, sim.s.H);
    double T0 = 0.5 * qt_dot(w0, HB), worst_T = 0, worst_w = 0;
    memcpy(w, w0, sizeof w);
    long n = lround(60.0 / dt);
    int sub = 8;
    double h = dt / sub;
    for (long k = 0; k < n; k++) {
        dyn_step(&sim);
        for (int j = 0; j < sub; j++) { /* independent RK4 of Euler's eq. */
            double k1[3], k2[3], k3[3], k4[3], x[3];
            euler_rhs(bp.inertia, bp.inertia_inv, w, k1);
            for (int i = 0; i < 3; i++) x[i] = w[i] + 0.5 * h * k1[i];
            euler_rhs(bp.inertia, bp.inertia_inv, x, k2);
            for (int i = 0; i < 3; i++) x[i] = w[i] + 0.5 * h * k2[i];
            euler_rhs(bp.inertia, bp.inertia_inv, x, k3);
            for (int i = 0; i < 3; i++) x[i] = w[i] + h * k3[i];
            euler_rhs(bp.inertia, bp.inertia_inv, x, k4);
            for (int i = 0; i < 3; i++)
                w[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        }
        dyn_out o;
        dyn_output(&sim, &o);
        double Iw[3], d[3];
        qt_mat_vec(bp.inertia, o.w_body, Iw);
        worst_T = fmax(worst_T, fabs(0.5 * qt_dot(o.w_body, Iw) - T0) / T0);
        for (int i = 0; i < 3; i++)
            d[i] = o.w_body[i] - w[i];
        worst_w = fmax(worst_w, vnorm(d) / vnorm(w0));
    }
    printf("  rigid spin 60 s: energy drift %.2e, polhode vs Euler's "
           "equations %.2e\n", worst_T, worst_w);
    TH_CHECK(t, worst_T < 1e-6);
    TH_CHECK(t, worst_w < 1e-6);
    /* non-principal: the body rate really changes direction */
    double d[3];
    for (int i = 0; i < 3; i++)
        d[i] = w[i] - w0[i];
    TH_CHECK(t, vnorm(d) > 0.1);
}

/* ---- 3-5. symmetry, mirror, heading ---------------------------------------- */

static void test_symmetric_still_air(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    prog p;
    unsigned long long seed = 5;
    double v[SK_NDOF], m[SK_NDOF];
    body_default(&b);
    prog_box(&p);
    random_pattern(&seed, 0.1, v);
    sk_mirror(v, m);
    for (int k = 0; k < SK_NDOF; k++)
        v[k] += m[k]; /* symmetric limb motion */
    prog_add(&p, SIG_SINE, 1.0, 0.8, v);
    dyn_init(&sim, &b, prog_cb, &p, 1.0 / 240);
    double wy = 0, py = 0, pitch = 0;
    for (int k = 0; k < 10 * 240; k++) {
        dyn_out o;
        dyn_step(&sim);
        dyn_output(&sim, &o);
        wy = fmax(wy, fabs(o.yaw_rate));
        py = fmax(py, fabs(o.p[1]));
        pitch = fmax(pitch, fabs(o.pitch_rate));
    }
    printf("  symmetric pose 10 s: |yaw rate| <= %.1e, |lateral| <= %.1e "
           "(pitch rate up to %.2f)\n", wy, py, pitch);
    TH_CHECK(t, wy < 1e-9);
    TH_CHECK(t, py < 1e-9);
    TH_CHECK(t, pitch > 0.01); /* the motion did something */
}

static int load_pc1(th_state *t, double pc[SK_NDOF])
{
    int rc = read_published("instructor", "PC1", pc);
    TH_CHECK(t, rc == 0);
    double n = 0;
    for (int k = 0; k < SK_NDOF; k++)
        n += pc[k] * pc[k];
    TH_NEAR(t, sqrt(n), 1.0, 0.05); /* unit-norm eigenvector, rounded */
    return rc;
}

static void test_mirror_patterns(th_state *t)
{
    static body_model b;
    static dyn_sim sa, sb;
    prog pa, pb;
    double pc[SK_NDOF], mpc[SK_NDOF];
    dyn_trim_report ra, rb;
    bf_err e;
    bf_err_clear(&e);
    if (load_pc1(t, pc))
        return;
    sk_mirror(pc, mpc);
    body_default(&b);
    prog_box(&pa);
    prog_box(&pb);
    prog_add(&pa, SIG_SINE, 0.3, 0.4, pc);
    prog_add(&pb, SIG_SINE, 0.3, 0.4, mpc);
    dyn_init(&sa, &b, prog_cb, &pa, 1.0 / 240);
    dyn_init(&sb, &b, prog_cb, &pb, 1.0 / 240);
    TH_EQ(t, dyn_trim(&sa, 5.0, &ra, &e), 0);
    TH_EQ(t, dyn_trim(&sb, 5.0, &rb, &e), 0);
    double dw = 0, dy = 0, dxz = 0, wmax = 0;
    for (int k = 0; k < 10 * 240; k++) {
        dyn_out oa, ob;
        dyn_step(&sa);
        dyn_step(&sb);
        dyn_output(&sa, &oa);
        dyn_output(&sb, &ob);
        dw = fmax(dw, fabs(oa.yaw_rate + ob.yaw_rate));
        dy = fmax(dy, fabs(oa.p[1] + ob.p[1]));
        dxz = fmax(dxz, fmax(fabs(oa.p[0] - ob.p[0]), fabs(oa.p[2] - ob.p[2])));
        wmax = fmax(wmax, fabs(oa.yaw_rate));
    }
    printf("  mirror: yaw rates opposite to %.1e (|yaw| up to %.2f rad/s), "
           "lateral %.1e, x/z %.1e\n", dw, wmax, dy, dxz);
    TH_CHECK(t, dw < 1e-9);
    TH_CHECK(t, dy < 1e-9);
    TH_CHECK(t, dxz < 1e-9);
    TH_CHECK(t, wmax > 0.05);
}

static void rotate_heading(dyn_state *s, double psi)
{
    double z[3] = {0, 0, 1}, qz[4];
    qt_from_axis_angle(z, psi, qz);
    qt_mul(qz, s->q, s->q);
    qt_rotate(qz, s->v, s->v);
    qt_rotate(qz, s->H, s->H);
    qt_rotate(qz, s->p, s->p);
}

static void test_heading_invariance(th_state *t)
{
    static body_model b;
    static dyn_sim sa, sb;
    prog p;
    double pc[SK_NDOF];
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    if (load_pc1(t, pc))
        return;
    body_default(&b);
    prog_box(&p);
    prog_add(&p, SIG_SINE, 0.3, 0.3, pc);
    dyn_init(&sa, &b, prog_cb, &p, 1.0 / 240);
    TH_EQ(t, dyn_trim(&sa, 5.0, &r, &e), 0);
    sb = sa;
    rotate_heading(&sb.s, 1.0);
    double dw = 0, dh = 0, wmax = 0;
    for (int k = 0; k < 10 * 240; k++) {
        dyn_out oa, ob;
        dyn_step(&sa);
        dyn_step(&sb);
        dyn_output(&sa, &oa);
        dyn_output(&sb, &ob);
        dw = fmax(dw, fabs(oa.yaw_rate - ob.yaw_rate));
        dh = fmax(dh, fabs(fabs(oa.fall_rate - ob.fall_rate)));
        wmax = fmax(wmax, fabs(oa.yaw_rate));
    }
    printf("  heading +1 rad: yaw rate changes by %.1e, fall rate %.1e\n", dw, dh);
    TH_CHECK(t, dw < 1e-9);
    TH_CHECK(t, dh < 1e-9);
    TH_CHECK(t, wmax > 0.05);
}

/* ---- 6. RK4 order -------------------------------------------------------- */

static void test_rk4_order(th_state *t)
{
    static body_model b;
    static dyn_sim sim, base;
    prog p;
    double pc[SK_NDOF];
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    if (load_pc1(t, pc))
        return;
    body_default(&b);
    prog_box(&p);
    prog_add(&p, SIG_SINE, 0.4, 1.0, pc);
    dyn_init(&base, &b, prog_cb, &p, 1.0 / 240);
    TH_EQ(t, dyn_trim(&base, 5.0, &r, &e), 0);
    /* a perturbed start so that all modes are excited */
    base.s.H[0] += 3, base.s.H[2] -= 2;
    const double T = 2.0;
    const int nsteps[4] = {120, 240, 480, 3840};
    dyn_state end[4];
    for (int i = 0; i < 4; i++) {
        dyn_init(&sim, &b, prog_cb, &p, T / nsteps[i]);
        sim.s = base.s;
        for (int k = 0; k < nsteps[i]; k++)
            dyn_step(&sim);
        end[i] = sim.s;
    }
    /* error: the state vector scaled by typical sizes (attitude 1 rad,
     * v 50 m/s, p 100 m, H 10 kg m^2/s) */
    double err[3];
    for (int i = 0; i < 3; i++) {
        double x = 0, c = 0;
        for (int j = 0; j < 4; j++)
            c += end[i].q[j] * end[3].q[j];
        double sg = c < 0 ? -1 : 1; /* q and -q are the same attitude */
        for (int j = 0; j < 4; j++)
            x += pow(end[i].q[j] - sg * end[3].q[j], 2);
        for (int j = 0; j < 3; j++)
            x += pow((end[i].v[j] - end[3].v[j]) / 50, 2) +
                 pow((end[i].p[j] - end[3].p[j]) / 100, 2) +
                 pow((end[i].H[j] - end[3].H[j]) / 10, 2);
        err[i] = sqrt(x);
    }
    printf("  RK4 errors at dt = 1/60, 1/120, 1/240 s over 2 s: %.2e %.2e "
           "%.2e (ratios %.1f, %.1f)\n", err[0], err[1], err[2],
           err[0] / err[1], err[1] / err[2]);
    TH_CHECK(t, err[0] / err[1] > 12 && err[0] / err[1] < 21);
    TH_CHECK(t, err[1] / err[2] > 12 && err[1] / err[2] < 21);
}

/* ---- 7. calibration (model.md 5) ---------------------------------------- */

static void test_fall_rate_and_trim(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    prog p;
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    prog_box(&p);
    dyn_init(&sim, &b, prog_cb, &p, 1.0 / 240);
    /* analytic terminal speed of the t=0 pose: drag balances weight */
    {
        double below[3] = {0, 1, 0};
        double A = body_exposed_area(&b, p.neutral, below);
        double V = sqrt(2 * b.total_mass * b.g / (b.rho * b.C_D * A));
        TH_NEAR(t, -sim.s.v[2], V, 1e-12);
        static body_props bp;
        double F[3], M[3], w[3] = {0, 0, 0}, R[9], f[3];
        body_mass_props(&b, p.neutral, NULL, &bp);
        dyn_aero(&sim, &sim.s, &bp, w, F, M);
        qt_to_R(sim.s.q, R);
        qt_mat_vec(R, F, f);
        TH_NEAR(t, f[2], b.total_mass * b.g, 1e-9);
    }
    TH_EQ(t, dyn_trim(&sim, 20.0, &r, &e), 0);
    printf("  box trim: fall rate %.2f m/s, settled %d, |w| %.1e rad/s, "
           "|a| %.1e m/s^2, tilt %.1f deg\n", r.fall_rate, r.settled,
           r.residual_rate, r.residual_accel, r.tilt / BF_DEG);
    TH_CHECK(t, r.settled);
    TH_CHECK(t, r.fall_rate >= 55 && r.fall_rate <= 60);
    TH_NEAR(t, sim.s.t, 0, 0);
    TH_NEAR(t, sim.s.p[0], 0, 0);
    TH_NEAR(t, sim.s.p[1], 0, 0);
    dyn_out o;
    dyn_output(&sim, &o);
    TH_NEAR(t, o.heading, 0, 1e-12);

    /* bad duration */
    bf_err_clear(&e);
    TH_EQ(t, dyn_trim(&sim, -1, &r, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "trim") != NULL);
}

/* Elevation angles of B's X (roll) and Z (pitch) axes. */
static void roll_pitch(const double q[4], double *roll, double *pitch)
{
    double R[9];
    qt_to_R(q, R);
    *roll = asin(R[6]);
    *pitch = asin(R[8]);
}

static void test_stability(th_state *t)
{
    static body_model b;
    static dyn_sim trim, sim;
    prog p;
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    prog_box(&p);
    dyn_init(&trim, &b, prog_cb, &p, 1.0 / 240);
    TH_EQ(t, dyn_trim(&trim, 20.0, &r, &e), 0);
    double r0, p0;
    roll_pitch(trim.s.q, &r0, &p0);
    for (int axis = 0; axis < 2; axis++) { /* roll about Z_B, pitch about X_B */
        double ax[3] = {axis == 1, 0, axis == 0}, dq[4];
        sim = trim;
        qt_from_axis_angle(ax, 10 * BF_DEG, dq);
        qt_mul(sim.s.q, dq, sim.s.q);
        double r1, p1, e0;
        roll_pitch(sim.s.q, &r1, &p1);
        e0 = fmax(fabs(r1 - r0), fabs(p1 - p0));
        for (int k = 0; k < 10 * 240; k++)
            dyn_step(&sim);
        roll_pitch(sim.s.q, &r1, &p1);
        double err = fmax(fabs(r1 - r0), fabs(p1 - p0));
        printf("  %s 10 deg: %.1f deg off trim at once, %.2f deg after 10 s\n",
               axis ? "pitch" : "roll", e0 / BF_DEG, err / BF_DEG);
        TH_CHECK(t, e0 > 5 * BF_DEG);
        TH_CHECK(t, err < 2 * BF_DEG);
    }
}

/* Step of 0.3 rad * PC1 (raised cosine over 0.2 s at t = 1 s) around the
 * trimmed box pose: sustained turn, time constant = time from the middle
 * of the ramp to 63 % of the final rate (mean over 10-12 s).
 * What sets it (measured): at the trim attitude the PC1 pose's own yaw
 * moment is +6 N m, opposite to the turn it ends in; within about 1 s the
 * body rolls about 8 deg and the moment becomes -9 N m (bank to turn).
 * The rise (about 1.9 s) is this roll-in plus the yaw lag (the free yaw
 * rate decays with 0.44 s in the box pose). */
static void turn_response(const body_model *b, const dyn_sim *trim,
                          const double pc[SK_NDOF], double amp,
                          double *final, double *tau, double *lo,
                          double *hi)
{
    static dyn_sim sim;
    static prog p;
    prog_box(&p);
    term *s = prog_add(&p, SIG_STEP, amp, 0, pc);
    s->t0 = 1.0, s->ramp = 0.2;
    sim = *trim;
    sim.ctx = &p;
    memset(sim.slot, 0, sizeof sim.slot);
    sim.end_slot = -1;
    (void)b;
    int n = 12 * 240;
    static double y[12 * 240];
    for (int k = 0; k < n; k++) {
        dyn_out o;
        dyn_step(&sim);
        dyn_output(&sim, &o);
        y[k] = o.yaw_rate;
    }
    double wf = 0;
    for (int k = 10 * 240; k < n; k++)
        wf += y[k] / (2 * 240);
    *final = wf;
    *tau = -1;
    for (int k = 0; k < n; k++)
        if (y[k] * wf > 0 && fabs(y[k]) >= 0.632 * fabs(wf)) {
            *tau = (k + 1) / 240.0 - 1.1;
            break;
        }
    *lo = INFINITY, *hi = -INFINITY;
    for (int k = 6 * 240; k < n; k++)
        *lo = fmin(*lo, y[k]), *hi = fmax(*hi, y[k]);
}

static void test_pc1_turn(th_state *t)
{
    static body_model b;
    static dyn_sim trim;
    prog p;
    double pc[SK_NDOF];
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    if (load_pc1(t, pc))
        return;
    /* both formulations of model.md 4 (rigid: the default) */
    for (int f = 0; f < 2; f++) {
        int mom = f ? BODY_MOMENTUM_FULL : BODY_MOMENTUM_RIGID;
        body_default(&b);
        b.momentum = mom;
        prog_box(&p);
        dyn_init(&trim, &b, prog_cb, &p, 1.0 / 240);
        TH_EQ(t, dyn_trim(&trim, 20.0, &r, &e), 0);
        double wp, tp, lp, hp, wn, tn, ln, hn;
        turn_response(&b, &trim, pc, 0.3, &wp, &tp, &lp, &hp);
        turn_response(&b, &trim, pc, -0.3, &wn, &tn, &ln, &hn);
        printf("  PC1 step +0.3 rad (%s): yaw rate %.3f rad/s, time constant "
               "%.2f s; -0.3 rad: %.3f rad/s, %.2f s\n",
               body_momentum_names[mom], wp, tp, wn, tn);
        TH_CHECK(t, fabs(wp) > 0.2);
        TH_CHECK(t, wp * wn < 0);                      /* the other way */
        /* The turn pinned in direction and size: +0.3 rad of the published
         * PC1 turns clockwise seen from above (negative yaw rate, z up) at
         * 0.517 rad/s, -0.3 rad the other way at 0.507 rad/s, in either
         * formulation (a steady turn has no limb motion); time constants
         * 1.76 and 1.69 s (rigid), 1.90 and 1.84 s (full).  Measured on this
         * model; the tolerances (3 % and 0.1 s) are far inside what a wrong
         * force or moment gives: lift reversed turns the other way, doubled
         * rotary damping roughly halves the rate. */
        TH_NEAR(t, wp, -0.517, 0.015);
        TH_NEAR(t, wn, 0.507, 0.015);
        TH_NEAR(t, tp, f ? 1.90 : 1.76, 0.1);
        TH_NEAR(t, tn, f ? 1.84 : 1.69, 0.1);
        TH_NEAR(t, fabs(wn), fabs(wp), 0.3 * fabs(wp)); /* about as fast */
        TH_CHECK(t, tp >= 0.5 && tp <= 2.0);
        TH_CHECK(t, tn >= 0.5 && tn <= 2.0);
        /* sustained: from 6 s on, within 25 % of the final rate */
        TH_CHECK(t, lp > wp - 0.25 * fabs(wp) && hp < wp + 0.25 * fabs(wp));
        TH_CHECK(t, ln > wn - 0.25 * fabs(wn) && hn < wn + 0.25 * fabs(wn));
    }
}

/* A pose that keeps turning is reported as not settled, with its rate. */
static void test_trim_unsettled(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    prog p;
    double pc[SK_NDOF];
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    if (load_pc1(t, pc))
        return;
    body_default(&b);
    prog_box(&p);
    for (int k = 0; k < SK_NDOF; k++)
        p.neutral[k] += 0.3 * pc[k];
    dyn_init(&sim, &b, prog_cb, &p, 1.0 / 240);
    TH_EQ(t, dyn_trim(&sim, 20.0, &r, &e), 0);
    printf("  trim of box + 0.3 PC1: settled %d, residual yaw rate %.3f rad/s\n",
           r.settled, r.residual_yaw_rate);
    TH_EQ(t, r.settled, 0);
    TH_CHECK(t, fabs(r.residual_yaw_rate) > 0.2);
    TH_CHECK(t, r.residual_rate >= fabs(r.residual_yaw_rate) - 1e-12);
}

/* The plate law of model.md 5 on a single flat segment. */
static void test_plate_forces(th_state *t)
{
    static body_model b;
    static dyn_sim sim;
    static body_props bp;
    prog p;
    body_default(&b);
    for (int s = 0; s < SK_NSEG; s++)
        memset(b.seg[s].area, 0, sizeof b.seg[s].area);
    b.seg[SK_PELVIS].area[1] = 0.5; /* a plate with normal Y */
    b.C_roll = b.C_pitch = b.C_yaw = 0;
    memset(&p, 0, sizeof p); /* zero pose: B axes = segment axes */
    dyn_init(&sim, &b, prog_cb, &p, 1.0 / 240);
    body_mass_props(&b, p.neutral, NULL, &bp);
    double w[3] = {0, 0, 0}, F[3], M[3];
    for (int i = 0; i < 5; i++) {
        double a = i * 20 * BF_DEG, V = 50, R[9];
        /* motion direction in B: e = (0, cos a, sin a) */
        double eB[3] = {0, cos(a), sin(a)};
        qt_to_R(sim.s.q, R);
        qt_mat_vec(R, eB, sim.s.v);
        for (int j = 0; j < 3; j++)
            sim.s.v[j] *= V;
        dyn_aero(&sim, &sim.s, &bp, w, F, M);
        double q = 0.5 * b.rho * V * V, S = 0.5;
        double drag = -qt_dot(F, eB);
        double lift = F[1] * sin(a) - F[2] * cos(a); /* component _|_ e */
        TH_NEAR(t, drag, q * b.C_D * S * cos(a) * cos(a), 1e-9);
        TH_NEAR(t, fabs(lift), q * b.C_L * S * cos(a) * sin(a), 1e-9);
        TH_NEAR(t, F[0], 0, 1e-12);
    }
}

/* The benchmark figure behind `make bench`: `test_dyn --bench SECONDS`
 * flies the box pose with two sine-driven 45-DOF patterns for SECONDS at
 * dt = 1/240 on one core and prints RHS evaluations per second and the
 * real-time factor. */
static int bench(double seconds)
{
    static body_model b;
    prog p;
    unsigned long long seed = 77;
    double v[SK_NDOF];
    dyn_bench_result r;
    body_default(&b);
    prog_box(&p);
    random_pattern(&seed, 0.2, v);
    prog_add(&p, SIG_SINE, 1.0, 0.7, v);
    random_pattern(&seed, 0.2, v);
    prog_add(&p, SIG_SINE, 1.0, 1.9, v);
    dyn_bench(&b, prog_cb, &p, seconds, 1.0 / 240, &r);
    printf("sim, %.0f s at dt = 1/240 on one core: %.3f CPU s, %.0f x real time, "
           "%.0f RHS evaluations/s (%ld steps)\n", seconds, r.cpu_s,
           r.realtime_factor, r.rhs_per_s, r.steps);
    return 0;
}

/* ---- the rigid formulation (body.h, enum body_momentum) ----------------- */

/* The falling-cat program of test_falling_cat under the paper's rigid
 * formulation: at H = 0 the body cannot turn at all (w_B = I^-1 R^T H = 0),
 * and the momentum of the segments' own motion, recomputed independently,
 * is not conserved: model.md 7 check 1 fails, which is why full is the
 * default.  With the pose held, the two formulations are the same
 * simulation (h_rel = 0). */
static void test_rigid_formulation(th_state *t)
{
    static body_model b;
    static dyn_sim sim, sf, sr;
    static ring r;
    prog p;
    double q0[4], dt = 1.0 / 240;
    body_default(&b);
    b.momentum = BODY_MOMENTUM_RIGID;
    falling_cat_arms(&p);
    dyn_init(&sim, &b, prog_cb, &p, dt);
    TH_EQ(t, sim.momentum, BODY_MOMENTUM_RIGID); /* taken from the body */
    vacuum(&sim);
    memcpy(q0, sim.s.q, sizeof q0);
    memset(&r, 0, sizeof r);
    ring_push(&r, &sim);
    double Lmax = 0, L[3], vc[3];
    for (long k = 0; k < lround(4.0 / dt); k++) {
        dyn_step(&sim);
        ring_push(&r, &sim);
        if (r.n == 5) {
            ring_momentum(&r, &b, dt, L, vc);
            Lmax = fmax(Lmax, vnorm(L));
        }
    }
    double angle = quat_angle(q0, sim.s.q);
    printf("  rigid formulation, falling-cat arms at H = 0: turned %.1e deg; "
           "segment momentum up to %.2f kg m^2/s (full: < 1e-6)\n",
           angle / BF_DEG, Lmax);
    TH_CHECK(t, angle < 1e-9);
    TH_CHECK(t, Lmax > 0.1);

    /* held pose in air, from a perturbed attitude: identical runs */
    body_default(&b);
    prog_box(&p);
    dyn_init(&sf, &b, prog_cb, &p, dt);
    double ax[3] = {0.3 / 1.044030650891055, 0, 1 / 1.044030650891055};
    double qp[4], qn[4];
    qt_from_axis_angle(ax, 10 * BF_DEG, qp);
    qt_mul(sf.s.q, qp, qn);
    memcpy(sf.s.q, qn, sizeof qn);
    sr = sf;
    sr.momentum = BODY_MOMENTUM_RIGID;
    double dmax = 0, bmax = 0;
    dyn_out of, orr;
    for (long k = 0; k < lround(5.0 / dt); k++) {
        dyn_step(&sf);
        dyn_step(&sr);
        dyn_output(&sf, &of);
        dyn_output(&sr, &orr);
        for (int i = 0; i < 3; i++)
            dmax = fmax(dmax, fabs(of.w_body[i] - orr.w_body[i]));
        bmax = fmax(bmax, fabs(orr.yaw_rate_body - orr.yaw_rate));
    }
    TH_CHECK(t, dmax == 0);   /* h_rel = 0: the same arithmetic */
    TH_CHECK(t, bmax < 1e-15); /* rigid: pelvis rate = whole-body rate */
}

/* The operating point (skyplant.h): a neutral pose made asymmetric by
 * 0.1 rad of an antisymmetric turning pattern keeps turning after the
 * trim; the search along that pattern must find the symmetric pose again,
 * alpha_0 = -0.1 rad (physics check 3 of model.md 7: a symmetric pose has
 * zero yaw), to within the yaw tolerance over the pattern's gain.  With a
 * bound below 0.1 rad no angle trims it: the neutral is kept. */
static void test_operating_point(th_state *t)
{
    static body_model b;
    static skp_plant p, q;
    pose_pattern pat;
    double box[SK_NDOF], neutral[SK_NDOF];
    bf_err e;
    bf_err_clear(&e);
    memset(&pat, 0, sizeof pat);
    if (load_pc1(t, pat.v))
        return;
    /* the antisymmetric part of PC1 (pattern - mirror(pattern)) / 2 */
    double m[SK_NDOF], n = 0;
    sk_mirror(pat.v, m);
    for (int k = 0; k < SK_NDOF; k++) {
        pat.v[k] = 0.5 * (pat.v[k] - m[k]);
        n += pat.v[k] * pat.v[k];
    }
    for (int k = 0; k < SK_NDOF; k++)
        pat.v[k] /= sqrt(n);
    body_default(&b);
    b.momentum = BODY_MOMENTUM_RIGID;
    sk_box_pose(box);
    box[3 * SK_R_KNEE] += 25 * BF_DEG; /* the demo's hovering box */
    box[3 * SK_L_KNEE] += 25 * BF_DEG;
    memcpy(neutral, box, sizeof box);
    pose_pattern_apply(&pat, 0.1, neutral);
    TH_EQ(t, skp_init(&p, &b, neutral, &pat, NULL, SKP_YAW_RATE, 20.0, 1.0 / 240,
                      0.3, 0.2, &e), 0);
    TH_CHECK(t, p.op.searched && p.op.converged);
    TH_CHECK(t, fabs(p.op.yaw_rate_neutral) > 10 * TRIM_YAW_TOL);
    TH_CHECK(t, fabs(p.op.yaw_rate) < TRIM_YAW_TOL);
    TH_CHECK(t, fabs(p.trim.residual_yaw_rate) < TRIM_YAW_TOL);
    /* |r| < tol at the root: |alpha_0 + 0.1| < tol / |gain| */
    double gain = p.op.yaw_rate_neutral / 0.1;
    TH_CHECK(t, fabs(p.op.offset + 0.1) < TRIM_YAW_TOL / fabs(gain) + 1e-6);
    TH_CHECK(t, p.op.trims <= 12);
    double d = 0;
    for (int k = 0; k < SK_NDOF; k++)
        d = fmax(d, fabs(p.pose0[k] - box[k]));
    TH_CHECK(t, d < 0.05 * 0.1 + 1e-6); /* back near the symmetric box */
    /* a bound the root lies beyond: the neutral, not a made-up point */
    TH_EQ(t, skp_init(&q, &b, neutral, &pat, NULL, SKP_YAW_RATE, 20.0, 1.0 / 240,
                      0.05, 0.2, &e), 0);
    TH_CHECK(t, q.op.searched && !q.op.converged && q.op.offset == 0);
    TH_CHECK(t, memcmp(q.pose0, neutral, sizeof neutral) == 0);
    /* no search asked for */
    TH_EQ(t, skp_init(&q, &b, neutral, &pat, NULL, SKP_YAW_RATE, 20.0, 1.0 / 240,
                      0, 0.2, &e), 0);
    TH_CHECK(t, !q.op.searched && q.op.offset == 0);
}

/* The kinematic counter-rotation in the frequency domain (Eq. 9 on the
 * published Instructor PC1 about a hovering neutral pose).  Full
 * formulation: at high frequency the pelvis yaw rate is the counter-
 * rotation, y = -(R I^-1 dh_rel/dalpha')_z alpha' (model.md 3, 4), so
 * G(jw) -> -c jw with c from the mass properties alone.  The rigid
 * formulation has no such term: it rolls off (the paper's Fig. 6 shape).
 * At low frequency the two agree (the counter-rotation vanishes). */
static void test_counter_rotation_response(th_state *t)
{
    static body_model b;
    static skp_plant full, rigid;
    static body_model br;
    static body_props bp;
    pose_pattern pat;
    double neutral[SK_NDOF];
    bf_err e;
    bf_err_clear(&e);
    memset(&pat, 0, sizeof pat);
    if (load_pc1(t, pat.v))
        return;
    double n = 0;
    for (int k = 0; k < SK_NDOF; k++)
        n += pat.v[k] * pat.v[k];
    for (int k = 0; k < SK_NDOF; k++)
        pat.v[k] /= sqrt(n);
    body_default(&b);
    b.momentum = BODY_MOMENTUM_FULL;
    sk_box_pose(neutral); /* the demo's hovering neutral: knees 25 deg less flexed */
    neutral[3 * SK_R_KNEE] += 25 * BF_DEG;
    neutral[3 * SK_L_KNEE] += 25 * BF_DEG;
    br = b;
    br.momentum = BODY_MOMENTUM_RIGID;
    TH_EQ(t, skp_init(&full, &b, neutral, &pat, NULL, SKP_YAW_RATE, 20.0,
                      1.0 / 240, 0, 0.2, &e), 0);
    TH_EQ(t, skp_init(&rigid, &br, neutral, &pat, NULL, SKP_YAW_RATE, 20.0,
                      1.0 / 240, 0, 0.2, &e), 0);
    TH_EQ(t, full.body.momentum, BODY_MOMENTUM_FULL);
    TH_EQ(t, rigid.body.momentum, BODY_MOMENTUM_RIGID);

    /* c = (R_IB I^-1 h_rel)_z for a unit pattern rate, at the trim */
    double R[9], wb[3], wi[3];
    body_mass_props(&b, neutral, pat.v, &bp);
    qt_to_R(full.trimmed.s.q, R);
    qt_mat_vec(bp.inertia_inv, bp.h_rel, wb);
    qt_mat_vec(R, wb, wi);
    double c = wi[2];

    fr_opts o;
    fr_opts_default(&o);
    double A = 0.05, w_hi = 100, w_lo = 0.05;
    fr_freq fh, rh, fl, rl;
    TH_EQ(t, fr_frequency(&full.fr, w_hi, &A, 1, &o, &fh, &e), 0);
    TH_EQ(t, fr_frequency(&rigid.fr, w_hi, &A, 1, &o, &rh, &e), 0);
    TH_EQ(t, fr_frequency(&full.fr, w_lo, &A, 1, &o, &fl, &e), 0);
    TH_EQ(t, fr_frequency(&rigid.fr, w_lo, &A, 1, &o, &rl, &e), 0);
    double complex expect = -c * _Complex_I * w_hi;
    double rel = cabs(fh.pt[0].H / expect - 1);
    printf("  counter-rotation: c = %.4f rad per rad; at %g rad/s full "
           "%.2f dB (analytic %.2f dB, |rel err| %.3f), rigid %.2f dB; at "
           "%g rad/s full %.2f, rigid %.2f dB\n", c, w_hi,
           fh.pt[0].gain_db, 20 * log10(cabs(expect)), rel, rh.pt[0].gain_db,
           w_lo, fl.pt[0].gain_db, rl.pt[0].gain_db);
    TH_CHECK(t, fabs(c) > 0.01);                   /* a real effect */
    TH_CHECK(t, rel < 0.1);                        /* -c jw, gain and phase */
    TH_CHECK(t, rh.pt[0].gain_db < fh.pt[0].gain_db - 40);
    TH_NEAR(t, fl.pt[0].gain_db, rl.pt[0].gain_db, 0.3);
    fr_freq_free(&fh);
    fr_freq_free(&rh);
    fr_freq_free(&fl);
    fr_freq_free(&rl);
}

/* dyn_continue: a trimmed state flown again by another pose callback at
 * another step is the same flight as the trimmed simulation itself
 * continued that way (dyn_set_pose, same step), with its own counters;
 * the trimmed original is left as it was. */
static void test_continue(th_state *t)
{
    static body_model b;
    static dyn_sim trim, a, c;
    prog hold, move;
    dyn_trim_report r;
    bf_err e;
    bf_err_clear(&e);
    body_default(&b);
    prog_box(&hold);
    prog_box(&move);
    double v[SK_NDOF] = {0};
    v[SK_NDOF - 1] = 1; /* one DOF swinging */
    v[3] = -0.5;
    prog_add(&move, SIG_CONE_COS, 0.4, 0.7, v);
    dyn_init(&trim, &b, prog_cb, &hold, 1.0 / 60);
    TH_EQ(t, dyn_trim(&trim, 2.0, &r, &e), 0);
    dyn_state before = trim.s;
    long evals = trim.rhs_evals;
    a = trim;
    a.dt = 1.0 / 120; /* what dyn_continue does, by hand */
    dyn_set_pose(&a, prog_cb, &move);
    dyn_continue(&c, &trim, prog_cb, &move, 1.0 / 120);
    TH_EQ(t, c.rhs_evals, 0);
    TH_EQ(t, c.props_evals, 0);
    TH_CHECK(t, c.dt == 1.0 / 120);
    for (int k = 0; k < 240; k++) {
        dyn_step(&a);
        dyn_step(&c);
    }
    TH_CHECK(t, memcmp(&a.s, &c.s, sizeof a.s) == 0);
    TH_EQ(t, c.rhs_evals, a.rhs_evals - evals);
    TH_CHECK(t, c.s.t > 1.99 && fabs(c.s.H[0]) + fabs(c.s.H[1]) +
                                    fabs(c.s.H[2]) > 0); /* it moved */
    TH_CHECK(t, memcmp(&trim.s, &before, sizeof before) == 0);
    TH_EQ(t, trim.rhs_evals, evals);
}

static void test_bench_info(th_state *t)
{
    static body_model b;
    prog p;
    unsigned long long seed = 77;
    double v[SK_NDOF];
    dyn_bench_result r;
    body_default(&b);
    prog_box(&p);
    random_pattern(&seed, 0.2, v);
    prog_add(&p, SIG_SINE, 1.0, 0.7, v);
    random_pattern(&seed, 0.2, v);
    prog_add(&p, SIG_SINE, 1.0, 1.9, v);
    dyn_bench(&b, prog_cb, &p, 20.0, 1.0 / 240, &r);
    printf("  info (this build): %.0f RHS evaluations/s, %.0f x real time at "
           "dt = 1/240 (%ld steps, %ld pose compositions)\n",
           r.rhs_per_s, r.realtime_factor, r.steps, r.props_evals);
    TH_EQ(t, r.rhs_evals, 4 * r.steps);
    TH_EQ(t, r.props_evals, 2 * r.steps + 1); /* 2 per step, cache works */
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--bench") == 0)
        return bench(atof(argv[2]));
    th_state t = TH_INIT("test_dyn");
    TH_RUN(&t, test_vacuum_momentum);
    TH_RUN(&t, test_falling_cat);
    TH_RUN(&t, test_rigid_spin);
    TH_RUN(&t, test_symmetric_still_air);
    TH_RUN(&t, test_mirror_patterns);
    TH_RUN(&t, test_heading_invariance);
    TH_RUN(&t, test_rk4_order);
    TH_RUN(&t, test_fall_rate_and_trim);
    TH_RUN(&t, test_stability);
    TH_RUN(&t, test_pc1_turn);
    TH_RUN(&t, test_trim_unsettled);
    TH_RUN(&t, test_plate_forces);
    TH_RUN(&t, test_rigid_formulation);
    TH_RUN(&t, test_counter_rotation_response);
    TH_RUN(&t, test_operating_point);
    TH_RUN(&t, test_continue);
    TH_RUN(&t, test_bench_info);
    return th_done(&t);
}
