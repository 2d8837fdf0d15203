/* test_body.c - subject model: de Leva composition against the reference
 * values of model.md 3, kinematics against skel, analytic limb rates
 * against finite differences, mirror symmetry, scaling, bad input. */
#include "harness.h"
#include "bf.h"
#include "body.h"
#include "quat.h"
#include "skel.h"

static double urand(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

/* |a - b| <= rel * |b| */
#define NEAR_REL(t, a, b, rel) TH_NEAR(t, a, b, (rel) * fabs(b))

/* model.md 3 reference values (default subject, 9 kg container, 1.2 kg
 * helmet): tolerance 1 % (values are given to 2-3 digits; the last digit
 * of the rounded reference is the limit for small entries). */
static void test_reference_values(th_state *t)
{
    body_model b;
    body_props p;
    double q[SK_NDOF] = {0}, below[3] = {0, 1, 0};
    body_default(&b);
    TH_NEAR(t, b.total_mass, 90.2, 1e-12);

    body_mass_props(&b, q, NULL, &p);
    TH_NEAR(t, p.mass, 90.2, 1e-12);
    TH_NEAR(t, p.cg[0], 0.0, 1e-15);
    TH_NEAR(t, p.cg[1], -0.017, 0.0005);
    TH_NEAR(t, p.cg[2], 0.145, 0.0005);
    NEAR_REL(t, p.inertia[0], 16.9, 0.01);
    NEAR_REL(t, p.inertia[4], 19.3, 0.01);
    NEAR_REL(t, p.inertia[8], 3.34, 0.01);
    TH_NEAR(t, p.inertia[5], 0.54, 0.005);
    TH_NEAR(t, p.inertia[1], 0.0, 1e-12);
    TH_NEAR(t, p.inertia[2], 0.0, 1e-12);

    sk_box_pose(q);
    body_mass_props(&b, q, NULL, &p);
    TH_NEAR(t, p.cg[0], 0.0, 1e-15);
    TH_NEAR(t, p.cg[1], -0.109, 0.0005);
    TH_NEAR(t, p.cg[2], 0.163, 0.0005);
    NEAR_REL(t, p.inertia[0], 13.7, 0.01);
    NEAR_REL(t, p.inertia[4], 15.5, 0.01);
    NEAR_REL(t, p.inertia[8], 4.82, 0.01);
    TH_NEAR(t, p.inertia[5], 0.37, 0.005);
    NEAR_REL(t, body_exposed_area(&b, q, below), 0.549, 0.005);
    NEAR_REL(t, b.S_ref, 0.549, 0.005);
    TH_NEAR(t, b.l_ref, 1.80, 1e-15);
}

/* Segment masses sum to the subject plus equipment; inertia is symmetric
 * positive definite and its inverse is one. */
static void test_mass_and_inverse(th_state *t)
{
    body_subject s;
    body_model b;
    body_props p;
    bf_err e;
    bf_err_clear(&e);
    body_subject_default(&s);
    s.belt_mass = 4;
    s.container_mass = 12;
    TH_EQ(t, body_build(&s, &b, &e), 0);
    TH_NEAR(t, b.total_mass, 80 + 4 + 12 + 1.2, 1e-12);
    unsigned long long seed = 7;
    double q[SK_NDOF];
    for (int k = 0; k < SK_NDOF; k++)
        q[k] = urand(&seed);
    body_mass_props(&b, q, NULL, &p);
    double worst = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double x = 0;
            for (int l = 0; l < 3; l++)
                x += p.inertia[3 * i + l] * p.inertia_inv[3 * l + j];
            worst = fmax(worst, fabs(x - (i == j)));
            TH_NEAR(t, p.inertia[3 * i + j], p.inertia[3 * j + i], 1e-14);
        }
    TH_CHECK(t, worst < 1e-12);
    TH_CHECK(t, p.inertia[0] > 0 && p.inertia[4] > 0 && p.inertia[8] > 0);
}

/* body_mass_props' own forward kinematics equals skel's. */
static void test_fk_matches_skel(th_state *t)
{
    body_model b;
    body_props p;
    sk_pose ref;
    unsigned long long seed = 99;
    double worst = 0;
    body_default(&b);
    for (int trial = 0; trial < 50; trial++) {
        double q[SK_NDOF];
        for (int k = 0; k < SK_NDOF; k++)
            q[k] = 2.5 * urand(&seed);
        body_mass_props(&b, q, NULL, &p);
        sk_forward(q, b.scale, &ref);
        for (int s = 0; s < SK_NSEG; s++) {
            for (int i = 0; i < 9; i++)
                worst = fmax(worst, fabs(p.pose.R[s][i] - ref.R[s][i]));
            for (int i = 0; i < 3; i++)
                worst = fmax(worst, fabs(p.pose.joint[s][i] - ref.joint[s][i]));
        }
    }
    TH_CHECK(t, worst < 1e-14);
}

/* Analytic segment angular velocities, CG rates and h_rel against
 * central differences of body_mass_props along a random motion. */
static void test_rates_vs_finite_differences(th_state *t)
{
    body_model b;
    body_default(&b);
    unsigned long long seed = 3;
    double q0[SK_NDOF], qd[SK_NDOF], qp[SK_NDOF], qm[SK_NDOF];
    double h = 1e-6, ew = 0, ec = 0, eh = 0, ea = 0;
    for (int k = 0; k < SK_NDOF; k++) {
        q0[k] = 1.5 * urand(&seed);
        qd[k] = 2.0 * urand(&seed);
        qp[k] = q0[k] + h * qd[k];
        qm[k] = q0[k] - h * qd[k];
    }
    static body_props p, pp, pm;
    body_mass_props(&b, q0, qd, &p);
    body_mass_props(&b, qp, NULL, &pp);
    body_mass_props(&b, qm, NULL, &pm);
    double href[3] = {0, 0, 0};
    for (int s = 0; s < SK_NSEG; s++) {
        /* W = Rdot R^T is skew; w = vee(W) */
        double Rd[9], W[9], w[3], cd[3], d[3], x[3], Jw[3], T[9], J[9];
        for (int i = 0; i < 9; i++)
            Rd[i] = (pp.pose.R[s][i] - pm.pose.R[s][i]) / (2 * h);
        qt_mat_mult(Rd, p.pose.R[s], W);
        w[0] = 0.5 * (W[7] - W[5]);
        w[1] = 0.5 * (W[2] - W[6]);
        w[2] = 0.5 * (W[3] - W[1]);
        for (int i = 0; i < 3; i++) {
            ew = fmax(ew, fabs(w[i] - p.seg_w_rel[s][i]));
            cd[i] = (pp.seg_cg[s][i] - pm.seg_cg[s][i]) / (2 * h);
            ec = fmax(ec, fabs(cd[i] - p.seg_cg_rate[s][i]));
            ea = fmax(ea, fabs((pp.seg_ac[s][i] - pm.seg_ac[s][i]) / (2 * h) -
                               p.seg_ac_rate[s][i]));
            d[i] = p.seg_cg[s][i] - p.cg[i];
        }
        /* h_rel from its definition, with the finite-difference rates */
        double rd[3];
        for (int i = 0; i < 3; i++)
            rd[i] = (pp.cg[i] - pm.cg[i]) / (2 * h);
        for (int i = 0; i < 3; i++)
            cd[i] -= rd[i];
        qt_mat_mul(p.pose.R[s], b.seg[s].inertia, T);
        qt_mat_mult(T, p.pose.R[s], J);
        qt_mat_vec(J, w, Jw);
        qt_cross(d, cd, x);
        for (int i = 0; i < 3; i++)
            href[i] += Jw[i] + b.seg[s].mass * x[i];
    }
    for (int i = 0; i < 3; i++)
        eh = fmax(eh, fabs(href[i] - p.h_rel[i]));
    TH_CHECK(t, ew < 1e-7);
    TH_CHECK(t, ec < 1e-7);
    TH_CHECK(t, ea < 1e-7);
    TH_CHECK(t, eh < 1e-6);
    /* and the rates are not trivially zero */
    TH_CHECK(t, fabs(p.h_rel[0]) + fabs(p.h_rel[1]) + fabs(p.h_rel[2]) > 0.1);
}

/* Mirror rule (model.md 6): the mirrored pose's mass properties are the
 * reflection x -> -x; h_rel (a pseudo-vector) maps (hx, hy, hz) ->
 * (hx, -hy, -hz). */
static void test_mirror(th_state *t)
{
    body_model b;
    body_default(&b);
    unsigned long long seed = 11;
    double q[SK_NDOF], qd[SK_NDOF], mq[SK_NDOF], mqd[SK_NDOF];
    for (int k = 0; k < SK_NDOF; k++)
        q[k] = urand(&seed), qd[k] = urand(&seed);
    sk_mirror(q, mq);
    sk_mirror(qd, mqd);
    static body_props p, m;
    body_mass_props(&b, q, qd, &p);
    body_mass_props(&b, mq, mqd, &m);
    TH_NEAR(t, m.cg[0], -p.cg[0], 1e-14);
    TH_NEAR(t, m.cg[1], p.cg[1], 1e-14);
    TH_NEAR(t, m.cg[2], p.cg[2], 1e-14);
    static const double sgn[9] = {1, -1, -1, -1, 1, 1, -1, 1, 1};
    for (int i = 0; i < 9; i++)
        TH_NEAR(t, m.inertia[i], sgn[i] * p.inertia[i], 1e-12);
    TH_NEAR(t, m.h_rel[0], p.h_rel[0], 1e-12);
    TH_NEAR(t, m.h_rel[1], -p.h_rel[1], 1e-12);
    TH_NEAR(t, m.h_rel[2], -p.h_rel[2], 1e-12);
    double d1[3] = {1, 0.3, 0.2}, d2[3] = {-1, 0.3, 0.2};
    TH_NEAR(t, body_exposed_area(&b, mq, d2), body_exposed_area(&b, q, d1),
            1e-14);
}

/* Stature scaling: without equipment, lengths scale by s and inertia by
 * s^2 at equal mass; mass fractions stay. */
static void test_scaling(th_state *t)
{
    body_subject s;
    body_model a, c;
    body_props pa, pc;
    bf_err e;
    bf_err_clear(&e);
    body_subject_default(&s);
    s.helmet_mass = s.container_mass = 0;
    TH_EQ(t, body_build(&s, &a, &e), 0);
    s.stature = 1.62; /* 0.9 x */
    TH_EQ(t, body_build(&s, &c, &e), 0);
    double q[SK_NDOF], k = 0.9;
    sk_box_pose(q);
    body_mass_props(&a, q, NULL, &pa);
    body_mass_props(&c, q, NULL, &pc);
    for (int i = 0; i < 3; i++)
        TH_NEAR(t, pc.cg[i], k * pa.cg[i], 1e-14);
    for (int i = 0; i < 9; i++)
        TH_NEAR(t, pc.inertia[i], k * k * pa.inertia[i], 1e-12);
    TH_NEAR(t, c.S_ref, k * k * a.S_ref, 1e-12);
    TH_NEAR(t, c.total_mass, 80, 1e-12);
}

/* Jumpsuit: widths x f, so a limb's side areas scale by f, its end area by
 * f^2; head, hands and feet are not covered. */
static void test_jumpsuit(th_state *t)
{
    body_subject s;
    body_model a, c;
    bf_err e;
    bf_err_clear(&e);
    body_subject_default(&s);
    TH_EQ(t, body_build(&s, &a, &e), 0);
    s.jumpsuit = 1.3;
    TH_EQ(t, body_build(&s, &c, &e), 0);
    TH_NEAR(t, c.seg[SK_R_THIGH].area[0], 1.3 * a.seg[SK_R_THIGH].area[0], 1e-15);
    TH_NEAR(t, c.seg[SK_R_THIGH].area[2], 1.69 * a.seg[SK_R_THIGH].area[2], 1e-15);
    TH_NEAR(t, c.seg[SK_THORAX].area[1], 1.3 * a.seg[SK_THORAX].area[1], 1e-15);
    TH_NEAR(t, c.seg[SK_HEAD].area[1], a.seg[SK_HEAD].area[1], 0);
    TH_NEAR(t, c.seg[SK_L_HAND].area[0], a.seg[SK_L_HAND].area[0], 0);
    TH_CHECK(t, c.S_ref > 1.2 * a.S_ref);
    /* areas of the documented solids at 1.80 m: thigh 2 r L, thorax
     * 2 a_X L, head with helmet pi (a_X + 0.02)(a_Z + 0.02) */
    TH_NEAR(t, a.seg[SK_R_THIGH].area[0], 2 * 0.0775 * 0.437, 1e-15);
    TH_NEAR(t, a.seg[SK_THORAX].area[1], 2 * 0.16 * 0.250, 1e-15);
    TH_NEAR(t, a.seg[SK_HEAD].area[1], BF_PI * 0.098 * 0.135, 1e-15);
}

/* Projected areas of every solid at 1.80 m, from model.md 3 "Segment
 * geometry" (area[i] = the solid seen along segment axis i): elliptic
 * trunk cylinders 2 b L (X), 2 a L (Y), pi a b (Z); limb cylinders 2 r L,
 * 2 r L, pi r^2; boxes (hand, foot) the products of their extents; the
 * head ellipsoid pi b c, pi a c, pi a b with the helmet's 0.02 m pad. */
static void test_solid_areas(th_state *t)
{
    body_model b;
    body_default(&b);
    static const struct { int seg; double a, bb, L; } trunk[] = {
        {SK_PELVIS, 0.17, 0.11, 0.151}, {SK_ABDOMEN, 0.15, 0.11, 0.223},
        {SK_THORAX, 0.16, 0.11, 0.250}};
    for (int i = 0; i < 3; i++) {
        const double *A = b.seg[trunk[i].seg].area;
        TH_NEAR(t, A[0], 2 * trunk[i].bb * trunk[i].L, 1e-15);
        TH_NEAR(t, A[1], 2 * trunk[i].a * trunk[i].L, 1e-15);
        TH_NEAR(t, A[2], BF_PI * trunk[i].a * trunk[i].bb, 1e-15);
    }
    static const struct { int seg; double r, L; } limb[] = {
        {SK_R_UPPERARM, 0.045, 0.291}, {SK_L_FOREARM, 0.0375, 0.278},
        {SK_L_THIGH, 0.0775, 0.437},   {SK_R_SHANK, 0.045, 0.449}};
    for (int i = 0; i < 4; i++) {
        const double *A = b.seg[limb[i].seg].area;
        TH_NEAR(t, A[0], 2 * limb[i].r * limb[i].L, 1e-15);
        TH_NEAR(t, A[1], 2 * limb[i].r * limb[i].L, 1e-15);
        TH_NEAR(t, A[2], BF_PI * limb[i].r * limb[i].r, 1e-15);
    }
    static const struct { int seg; double x, y, z; } box[] = {
        {SK_R_HAND, 0.03, 0.085, 0.19}, {SK_L_FOOT, 0.09, 0.26, 0.07}};
    for (int i = 0; i < 2; i++) {
        const double *A = b.seg[box[i].seg].area;
        TH_NEAR(t, A[0], box[i].y * box[i].z, 1e-15);
        TH_NEAR(t, A[1], box[i].x * box[i].z, 1e-15);
        TH_NEAR(t, A[2], box[i].x * box[i].y, 1e-15);
    }
    const double *H = b.seg[SK_HEAD].area, ha = 0.098, hb = 0.12, hc = 0.135;
    TH_NEAR(t, H[0], BF_PI * hb * hc, 1e-15);
    TH_NEAR(t, H[1], BF_PI * ha * hc, 1e-15);
    TH_NEAR(t, H[2], BF_PI * ha * hb, 1e-15);
}

/* The container is a solid box (model.md 3): its own inertia about an
 * axis depends on the two extents across that axis only, I_XX = m (y^2 +
 * z^2) / 12 and so on.  Widening it changes I_YY and I_ZZ of the thorax
 * by exactly m (x'^2 - x^2) / 12 and leaves I_XX alone. */
static void test_container_inertia(th_state *t)
{
    body_subject s;
    body_model a, c;
    bf_err e;
    bf_err_clear(&e);
    body_subject_default(&s);
    TH_EQ(t, body_build(&s, &a, &e), 0);
    double x0 = s.container_size[0], x1 = 0.6, m = s.container_mass;
    s.container_size[0] = x1;
    TH_EQ(t, body_build(&s, &c, &e), 0);
    const double *Ia = a.seg[SK_THORAX].inertia, *Ic = c.seg[SK_THORAX].inertia;
    double d = m * (x1 * x1 - x0 * x0) / 12;
    TH_NEAR(t, Ic[0], Ia[0], 1e-14);
    TH_NEAR(t, Ic[4] - Ia[4], d, 1e-14);
    TH_NEAR(t, Ic[8] - Ia[8], d, 1e-14);
    for (int i = 0; i < 9; i++)
        if (i % 4)
            TH_NEAR(t, Ic[i], Ia[i], 1e-14);
    /* the same for the depth (Y) and the length (Z) */
    body_subject_default(&s);
    s.container_size[1] = 0.25;
    TH_EQ(t, body_build(&s, &c, &e), 0);
    d = m * (0.25 * 0.25 - 0.15 * 0.15) / 12;
    TH_NEAR(t, c.seg[SK_THORAX].inertia[4], Ia[4], 1e-14);
    TH_NEAR(t, c.seg[SK_THORAX].inertia[0] - Ia[0], d, 1e-14);
    TH_NEAR(t, c.seg[SK_THORAX].inertia[8] - Ia[8], d, 1e-14);
    body_subject_default(&s);
    s.container_size[2] = 0.7;
    TH_EQ(t, body_build(&s, &c, &e), 0);
    d = m * (0.7 * 0.7 - 0.5 * 0.5) / 12;
    TH_NEAR(t, c.seg[SK_THORAX].inertia[8], Ia[8], 1e-14);
    TH_NEAR(t, c.seg[SK_THORAX].inertia[0] - Ia[0], d, 1e-14);
    TH_NEAR(t, c.seg[SK_THORAX].inertia[4] - Ia[4], d, 1e-14);
}

static void test_bad_subject(th_state *t)
{
    body_subject s;
    body_model b;
    bf_err e;
    struct { const char *word; double *field; double bad; } cases[] = {
        {"mass", &s.mass, -80},       {"stature", &s.stature, -1.8},
        {"jumpsuit", &s.jumpsuit, 1.6}, {"jumpsuit", &s.jumpsuit, 0.9},
        {"belt", &s.belt_mass, -1},   {"C_D", &s.C_D, NAN},
        {"density", &s.rho, -0.1},
    };
    for (size_t i = 0; i < BF_LEN(cases); i++) {
        body_subject_default(&s);
        *cases[i].field = cases[i].bad;
        bf_err_clear(&e);
        TH_EQ(t, body_build(&s, &b, &e), BF_EX_USAGE);
        TH_CHECK(t, strstr(e.msg, cases[i].word) != NULL);
    }
}

static void test_isa(th_state *t)
{
    TH_NEAR(t, body_isa_density(0), 1.225, 1e-15);
    TH_NEAR(t, body_isa_density(4000), 0.8194, 5e-4); /* ISA table */
    TH_CHECK(t, body_isa_density(50000) == 0);
}

int main(void)
{
    th_state t = TH_INIT("test_body");
    TH_RUN(&t, test_reference_values);
    TH_RUN(&t, test_mass_and_inverse);
    TH_RUN(&t, test_fk_matches_skel);
    TH_RUN(&t, test_rates_vs_finite_differences);
    TH_RUN(&t, test_mirror);
    TH_RUN(&t, test_scaling);
    TH_RUN(&t, test_jumpsuit);
    TH_RUN(&t, test_solid_areas);
    TH_RUN(&t, test_container_inertia);
    TH_RUN(&t, test_bad_subject);
    TH_RUN(&t, test_isa);
    return th_done(&t);
}
