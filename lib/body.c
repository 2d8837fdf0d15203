/* body.c - subject model and mass properties (see body.h; model.md 3, 5).
 *
 * The hot path is body_mass_props(), called twice per RK4 step: it is
 * written with local inline 3x3 helpers (the qt_* helpers live in another
 * translation unit and cannot be inlined) and uses the kinematic constants
 * body_build() took from skel. */
#include "body.h"

#include <math.h>
#include <string.h>

#include "quat.h"

/* de Leva (1996) male, at 1.80 m stature (model.md 3 table).  cg_first is
 * the CG distance from de Leva's first endpoint (the top for the head and
 * the trunk, the proximal joint for limbs, the heel for the foot). */
typedef struct deleva_row {
    double frac, L, cg_first, r[3];
} deleva_row;

enum { KIND_TRUNK, KIND_HEAD, KIND_LIMB, KIND_HAND, KIND_FOOT };

static const deleva_row deleva[SK_NSEG] = {
    [SK_PELVIS] = {0.1117, 0.151, 0.092, {0.551, 0.615, 0.587}},
    [SK_ABDOMEN] = {0.1633, 0.223, 0.100, {0.383, 0.482, 0.468}},
    [SK_THORAX] = {0.1596, 0.250, 0.127, {0.320, 0.505, 0.465}},
    [SK_HEAD] = {0.0694, 0.251, 0.126, {0.315, 0.303, 0.261}},
    [SK_R_UPPERARM] = {0.0271, 0.291, 0.168, {0.269, 0.285, 0.158}},
    [SK_R_FOREARM] = {0.0162, 0.278, 0.127, {0.265, 0.276, 0.121}},
    [SK_R_HAND] = {0.0061, 0.089, 0.070, {0.513, 0.628, 0.401}},
    [SK_L_UPPERARM] = {0.0271, 0.291, 0.168, {0.269, 0.285, 0.158}},
    [SK_L_FOREARM] = {0.0162, 0.278, 0.127, {0.265, 0.276, 0.121}},
    [SK_L_HAND] = {0.0061, 0.089, 0.070, {0.513, 0.628, 0.401}},
    [SK_R_THIGH] = {0.1416, 0.437, 0.179, {0.329, 0.329, 0.149}},
    [SK_R_SHANK] = {0.0433, 0.449, 0.197, {0.246, 0.251, 0.102}},
    [SK_R_FOOT] = {0.0137, 0.267, 0.118, {0.245, 0.124, 0.257}},
    [SK_L_THIGH] = {0.1416, 0.437, 0.179, {0.329, 0.329, 0.149}},
    [SK_L_SHANK] = {0.0433, 0.449, 0.197, {0.246, 0.251, 0.102}},
    [SK_L_FOOT] = {0.0137, 0.267, 0.118, {0.245, 0.124, 0.257}},
};

/* Solids at 1.80 m (model.md 3, "Segment geometry"): trunk elliptic
 * cylinders (half-width X, half-depth Y), limb cylinders (radius), head
 * ellipsoid (semi-axes), hand and foot boxes (extents X, Y, Z). */
static const double solid_dim[SK_NSEG][3] = {
    [SK_PELVIS] = {0.17, 0.11, 0},   [SK_ABDOMEN] = {0.15, 0.11, 0},
    [SK_THORAX] = {0.16, 0.11, 0},   [SK_HEAD] = {0.078, 0.10, 0.115},
    [SK_R_UPPERARM] = {0.045, 0, 0}, [SK_R_FOREARM] = {0.0375, 0, 0},
    [SK_R_HAND] = {0.03, 0.085, 0.19},
    [SK_L_UPPERARM] = {0.045, 0, 0}, [SK_L_FOREARM] = {0.0375, 0, 0},
    [SK_L_HAND] = {0.03, 0.085, 0.19},
    [SK_R_THIGH] = {0.0775, 0, 0},   [SK_R_SHANK] = {0.045, 0, 0},
    [SK_R_FOOT] = {0.09, 0.26, 0.07},
    [SK_L_THIGH] = {0.0775, 0, 0},   [SK_L_SHANK] = {0.045, 0, 0},
    [SK_L_FOOT] = {0.09, 0.26, 0.07},
};

static int seg_kind(int s)
{
    switch (s) {
    case SK_PELVIS: case SK_ABDOMEN: case SK_THORAX: return KIND_TRUNK;
    case SK_HEAD: return KIND_HEAD;
    case SK_R_HAND: case SK_L_HAND: return KIND_HAND;
    case SK_R_FOOT: case SK_L_FOOT: return KIND_FOOT;
    default: return KIND_LIMB;
    }
}

const char *const body_momentum_names[] = {"full", "rigid", NULL};

void body_subject_default(body_subject *s)
{
    memset(s, 0, sizeof *s);
    s->momentum = BODY_MOMENTUM_RIGID; /* the paper's simulator (model.md 4) */
    s->stature = 1.80;
    s->mass = 80.0;
    s->jumpsuit = 1.0;
    s->helmet_mass = 1.2;
    s->helmet_pos[2] = 0.13;
    s->helmet_pad = 0.02;
    s->container_mass = 9.0;
    s->container_size[0] = 0.35;
    s->container_size[1] = 0.15;
    s->container_size[2] = 0.50;
    s->container_pos[1] = -0.185;
    s->belt_mass = 0.0;
    s->C_D = 0.85;
    s->C_L = 1.0;
    s->C_M = 0.05;
    s->C_pitch = 0.3;
    s->C_roll = 0.3;
    s->C_yaw = 0.5;
    s->rho = 1.2;
    s->g = 9.81;
}

double body_isa_density(double h)
{
    double x = 1 - 2.25577e-5 * h; /* model.md 5 */
    return x > 0 ? 1.225 * pow(x, 4.2559) : 0.0;
}

/* Add rigid piece (m2, c2, I2) to (m, c, I), all in one frame: parallel
 * axis theorem about the new common CG. */
static void fold_in(body_segment *sg, double m2, const double c2[3],
                    const double I2[9])
{
    double m1 = sg->mass, m = m1 + m2, c[3], d1[3], d2[3];
    if (m2 <= 0)
        return;
    for (int i = 0; i < 3; i++) {
        c[i] = (m1 * sg->cg[i] + m2 * c2[i]) / m;
        d1[i] = sg->cg[i] - c[i];
        d2[i] = c2[i] - c[i];
    }
    double n1 = qt_dot(d1, d1), n2 = qt_dot(d2, d2);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            sg->inertia[3 * i + j] +=
                I2[3 * i + j] + m1 * ((i == j) * n1 - d1[i] * d1[j]) +
                m2 * ((i == j) * n2 - d2[i] * d2[j]);
    memcpy(sg->cg, c, sizeof c);
    sg->mass = m;
}

/* Segment solid: aerodynamic centre and projected areas (model.md 3, 5). */
static void segment_solid(const body_subject *su, double sc, int s,
                          body_segment *sg)
{
    double L = deleva[s].L * sc, f = su->jumpsuit;
    const double *d = solid_dim[s];
    double a, bb, cc;
    memset(sg->aero_centre, 0, sizeof sg->aero_centre);
    switch (seg_kind(s)) {
    case KIND_TRUNK: /* elliptic cylinder, half-axes a (X), bb (Y) */
        a = d[0] * sc * f, bb = d[1] * sc * f;
        sg->area[0] = 2 * bb * L;
        sg->area[1] = 2 * a * L;
        sg->area[2] = BF_PI * a * bb;
        sg->aero_centre[2] = L / 2;
        break;
    case KIND_HEAD: { /* ellipsoid; the helmet pads each semi-axis */
        double pad = su->helmet_mass > 0 ? su->helmet_pad : 0;
        a = d[0] * sc + pad, bb = d[1] * sc + pad, cc = d[2] * sc + pad;
        sg->area[0] = BF_PI * bb * cc;
        sg->area[1] = BF_PI * a * cc;
        sg->area[2] = BF_PI * a * bb;
        sg->aero_centre[2] = L / 2;
        break;
    }
    case KIND_LIMB: /* cylinder along -Z from the proximal joint */
        a = d[0] * sc * f;
        sg->area[0] = sg->area[1] = 2 * a * L;
        sg->area[2] = BF_PI * a * a;
        sg->aero_centre[2] = -L / 2;
        break;
    case KIND_HAND: /* box, axes as the forearm's, from the wrist */
        a = d[0] * sc, bb = d[1] * sc, cc = d[2] * sc;
        sg->area[0] = bb * cc;
        sg->area[1] = a * cc;
        sg->area[2] = a * bb;
        sg->aero_centre[2] = -cc / 2;
        break;
    default: /* foot box; its centre is given (model.md 3) */
        a = d[0] * sc, bb = d[1] * sc, cc = d[2] * sc;
        sg->area[0] = bb * cc;
        sg->area[1] = a * cc;
        sg->area[2] = a * bb;
        sg->aero_centre[1] = 0.08 * sc;
        sg->aero_centre[2] = -0.045 * sc;
        break;
    }
}

static int check_range(bf_err *e, const char *what, double v, double lo,
                       double hi)
{
    if (!(v >= lo && v <= hi)) /* also rejects NaN */
        return bf_fail(e, BF_EX_USAGE,
                       "subject: %s = %g is out of range [%g, %g]", what, v,
                       lo, hi);
    return 0;
}

int body_build(const body_subject *su, body_model *b, bf_err *e)
{
    int rc;
    if ((rc = check_range(e, "stature (m)", su->stature, 1.0, 2.5)) ||
        (rc = check_range(e, "mass (kg)", su->mass, 20.0, 250.0)) ||
        (rc = check_range(e, "jumpsuit factor", su->jumpsuit, 1.0, 1.5)) ||
        (rc = check_range(e, "helmet mass (kg)", su->helmet_mass, 0, 5)) ||
        (rc = check_range(e, "helmet pad (m)", su->helmet_pad, 0, 0.1)) ||
        (rc = check_range(e, "container mass (kg)", su->container_mass, 0,
                          40)) ||
        (rc = check_range(e, "belt mass (kg)", su->belt_mass, 0, 10)) ||
        (rc = check_range(e, "C_D", su->C_D, 0, 10)) ||
        (rc = check_range(e, "C_L", su->C_L, 0, 10)) ||
        (rc = check_range(e, "C_M", su->C_M, 0, 10)) ||
        (rc = check_range(e, "C_roll", su->C_roll, 0, 10)) ||
        (rc = check_range(e, "C_pitch", su->C_pitch, 0, 10)) ||
        (rc = check_range(e, "C_yaw", su->C_yaw, 0, 10)) ||
        (rc = check_range(e, "air density (kg/m^3)", su->rho, 0, 2)) ||
        (rc = check_range(e, "gravity (m/s^2)", su->g, 0, 30)))
        return rc;
    for (int i = 0; i < 3; i++)
        if ((rc = check_range(e, "container size (m)", su->container_size[i],
                              0, 2)) ||
            (rc = check_range(e, "moment bias (N m)", su->moment_bias[i],
                              -100, 100)))
            return rc;
    if (su->momentum != BODY_MOMENTUM_FULL &&
        su->momentum != BODY_MOMENTUM_RIGID)
        return bf_fail(e, BF_EX_USAGE, "body: momentum formulation %d is "
                       "neither full (%d) nor rigid (%d)", su->momentum,
                       BODY_MOMENTUM_FULL, BODY_MOMENTUM_RIGID);

    memset(b, 0, sizeof *b);
    b->subject = *su;
    b->stature = su->stature;
    b->mass_nominal = su->mass;
    b->scale = su->stature / 1.80;
    double sc = b->scale;

    /* Kinematic constants from skel: zero-pose frames and joints in B. */
    double zero[SK_NDOF] = {0};
    sk_pose z;
    sk_forward(zero, sc, &z);
    for (int s = 0; s < SK_NSEG; s++) {
        int p = sk_parent(s);
        if (p < 0) {
            qt_identity(b->R0[s]);
            continue;
        }
        double d[3];
        qt_mat_tmul(z.R[p], z.R[s], b->R0[s]);
        for (int i = 0; i < 3; i++)
            d[i] = z.joint[s][i] - z.joint[p][i];
        qt_mat_tvec(z.R[p], d, b->offset[s]);
    }

    /* Segments: de Leva mass, CG, inertia (model.md 3) and solids. */
    double total = 0;
    for (int s = 0; s < SK_NSEG; s++) {
        const deleva_row *r = &deleva[s];
        body_segment *sg = &b->seg[s];
        double L = r->L * sc;
        sg->mass = r->frac * su->mass;
        sg->length = L;
        switch (seg_kind(s)) {
        case KIND_TRUNK: case KIND_HEAD: /* upward, first endpoint = top */
            sg->cg[2] = L - r->cg_first * sc;
            break;
        case KIND_FOOT: /* given in the foot frame (model.md 3) */
            sg->cg[1] = 0.068 * sc;
            sg->cg[2] = -0.05 * sc;
            break;
        default: /* limbs and hand: along -Z from the proximal joint */
            sg->cg[2] = -r->cg_first * sc;
            break;
        }
        for (int i = 0; i < 3; i++) {
            double k = r->r[i] * L;
            sg->inertia[4 * i] = sg->mass * k * k;
        }
        segment_solid(su, sc, s, sg);
    }

    /* Equipment (model.md 3): container box on the thorax, helmet point
     * mass on the head, belt at the pelvis CG. */
    {
        const double *ex = su->container_size;
        double m = su->container_mass, I[9] = {0};
        I[0] = m / 12 * (ex[1] * ex[1] + ex[2] * ex[2]);
        I[4] = m / 12 * (ex[0] * ex[0] + ex[2] * ex[2]);
        I[8] = m / 12 * (ex[0] * ex[0] + ex[1] * ex[1]);
        fold_in(&b->seg[SK_THORAX], m, su->container_pos, I);
    }
    {
        double I[9] = {0};
        fold_in(&b->seg[SK_HEAD], su->helmet_mass, su->helmet_pos, I);
        double c[3];
        memcpy(c, b->seg[SK_PELVIS].cg, sizeof c);
        fold_in(&b->seg[SK_PELVIS], su->belt_mass, c, I);
    }
    for (int s = 0; s < SK_NSEG; s++)
        total += b->seg[s].mass;
    b->total_mass = total;

    b->C_D = su->C_D, b->C_L = su->C_L, b->C_M = su->C_M;
    b->C_roll = su->C_roll, b->C_pitch = su->C_pitch, b->C_yaw = su->C_yaw;
    memcpy(b->moment_bias, su->moment_bias, sizeof b->moment_bias);
    b->rho = su->rho;
    b->g = su->g;
    b->momentum = su->momentum;
    b->l_ref = su->stature;
    {
        double box[SK_NDOF], below[3] = {0, 1, 0};
        sk_box_pose(box);
        b->S_ref = body_exposed_area(b, box, below);
    }
    return 0;
}

void body_default(body_model *out)
{
    body_subject s;
    bf_err e;
    bf_err_clear(&e);
    body_subject_default(&s);
    body_build(&s, out, &e); /* the defaults are in range */
}

/* ---- forward kinematics with rates, mass properties ------------------ */

/* R = Rz(psi) Ry(theta) Rx(phi) (skel.h convention; test_body checks it
 * against sk_euler_to_R) and, if w, the joint's angular velocity in the
 * joint reference frame (parent R0):
 * w = psi' e_z + theta' Rz e_y + phi' Rz Ry e_x. */
static inline void euler_R(const double a[3], const double ad[3],
                           double R[9], double w[3])
{
    double sf = sin(a[0]), cf = cos(a[0]);
    double st = sin(a[1]), ct = cos(a[1]);
    double sp = sin(a[2]), cp = cos(a[2]);
    R[0] = cp * ct, R[1] = -sp * cf + cp * st * sf, R[2] = sp * sf + cp * st * cf;
    R[3] = sp * ct, R[4] = cp * cf + sp * st * sf, R[5] = -cp * sf + sp * st * cf;
    R[6] = -st, R[7] = ct * sf, R[8] = ct * cf;
    if (w) {
        w[0] = -sp * ad[1] + cp * ct * ad[0];
        w[1] = cp * ad[1] + sp * ct * ad[0];
        w[2] = ad[2] - st * ad[0];
    }
}

/* Symmetric 3x3 inverse by cofactors. */
static void sym_inv(const double A[9], double X[9])
{
    double c00 = A[4] * A[8] - A[5] * A[7];
    double c01 = A[5] * A[6] - A[3] * A[8];
    double c02 = A[3] * A[7] - A[4] * A[6];
    double det = A[0] * c00 + A[1] * c01 + A[2] * c02;
    double id = det != 0 ? 1 / det : 0;
    X[0] = c00 * id, X[3] = c01 * id, X[6] = c02 * id;
    X[1] = (A[2] * A[7] - A[1] * A[8]) * id;
    X[4] = (A[0] * A[8] - A[2] * A[6]) * id;
    X[7] = (A[1] * A[6] - A[0] * A[7]) * id;
    X[2] = (A[1] * A[5] - A[2] * A[4]) * id;
    X[5] = (A[2] * A[3] - A[0] * A[5]) * id;
    X[8] = (A[0] * A[4] - A[1] * A[3]) * id;
}

void body_mass_props(const body_model *b, const double q[SK_NDOF],
                     const double qdot[SK_NDOF], body_props *o)
{
    static const double zero3[3] = {0, 0, 0};
    double jrate[SK_NSEG][3]; /* joint-centre velocities in B */
    double J[SK_NSEG][9];     /* R_k I_k R_k^T */
    sk_pose *P = &o->pose;
    double M = 0, r[3] = {0, 0, 0}, rd[3] = {0, 0, 0};

    /* Forward kinematics with rates (model.md 2, 3): pelvis = B. */
    qt_identity(P->R[0]);
    memset(P->joint[0], 0, sizeof P->joint[0]);
    memset(o->seg_w_rel[0], 0, sizeof o->seg_w_rel[0]);
    memset(jrate[0], 0, sizeof jrate[0]);
    for (int s = 1; s < SK_NSEG; s++) {
        int p = sk_parent(s);
        double Mp[9], Rj[9], wj[3], off[3];
        euler_R(&q[3 * (s - 1)], qdot ? &qdot[3 * (s - 1)] : zero3, Rj,
                qdot ? wj : NULL);
        qt_mat_mul(P->R[p], b->R0[s], Mp);
        qt_mat_mul(Mp, Rj, P->R[s]);
        qt_mat_vec(P->R[p], b->offset[s], off);
        for (int i = 0; i < 3; i++)
            P->joint[s][i] = P->joint[p][i] + off[i];
        if (qdot) {
            double wb[3], c[3];
            qt_mat_vec(Mp, wj, wb);
            qt_cross(o->seg_w_rel[p], off, c);
            for (int i = 0; i < 3; i++) {
                o->seg_w_rel[s][i] = o->seg_w_rel[p][i] + wb[i];
                jrate[s][i] = jrate[p][i] + c[i];
            }
        } else {
            memset(o->seg_w_rel[s], 0, sizeof o->seg_w_rel[s]);
            memset(jrate[s], 0, sizeof jrate[s]);
        }
    }

    /* Segment CGs, aerodynamic centres and their rates in B. */
    for (int s = 0; s < SK_NSEG; s++) {
        const body_segment *sg = &b->seg[s];
        const double *R = P->R[s], *w = o->seg_w_rel[s];
        double rc[3], ra[3], c1[3], c2[3];
        qt_mat_vec(R, sg->cg, rc);
        qt_mat_vec(R, sg->aero_centre, ra);
        qt_cross(w, rc, c1);
        qt_cross(w, ra, c2);
        for (int i = 0; i < 3; i++) {
            o->seg_cg[s][i] = P->joint[s][i] + rc[i];
            o->seg_ac[s][i] = P->joint[s][i] + ra[i];
            o->seg_cg_rate[s][i] = jrate[s][i] + c1[i];
            o->seg_ac_rate[s][i] = jrate[s][i] + c2[i];
            r[i] += sg->mass * o->seg_cg[s][i];
            rd[i] += sg->mass * o->seg_cg_rate[s][i];
        }
        M += sg->mass;
        /* J = R I R^T (symmetric) */
        double T[9];
        qt_mat_mul(R, sg->inertia, T);
        for (int i = 0; i < 3; i++)
            for (int j = i; j < 3; j++)
                J[s][3 * i + j] = J[s][3 * j + i] =
                    T[3 * i] * R[3 * j] + T[3 * i + 1] * R[3 * j + 1] +
                    T[3 * i + 2] * R[3 * j + 2];
    }
    for (int i = 0; i < 3; i++)
        r[i] /= M, rd[i] /= M;

    /* Inertia about the CG and relative angular momentum (model.md 3). */
    double I[9] = {0}, h[3] = {0, 0, 0};
    for (int s = 0; s < SK_NSEG; s++) {
        double m = b->seg[s].mass, d[3], dd[3], x[3], Jw[3];
        for (int i = 0; i < 3; i++) {
            d[i] = o->seg_cg[s][i] - r[i];
            dd[i] = o->seg_cg_rate[s][i] - rd[i];
        }
        double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                I[3 * i + j] += J[s][3 * i + j] + m * ((i == j) * n2 - d[i] * d[j]);
        qt_mat_vec(J[s], o->seg_w_rel[s], Jw);
        qt_cross(d, dd, x);
        for (int i = 0; i < 3; i++)
            h[i] += Jw[i] + m * x[i];
    }
    memcpy(o->cg, r, sizeof r);
    memcpy(o->cg_rate, rd, sizeof rd);
    memcpy(o->inertia, I, sizeof I);
    memcpy(o->h_rel, h, sizeof h);
    sym_inv(I, o->inertia_inv);
    o->mass = M;
}

double body_exposed_area(const body_model *b, const double q[SK_NDOF],
                         const double dir[3])
{
    sk_pose P;
    double A = 0;
    sk_forward(q, b->scale, &P);
    for (int s = 0; s < SK_NSEG; s++) {
        double e[3];
        qt_mat_tvec(P.R[s], dir, e);
        for (int i = 0; i < 3; i++)
            A += b->seg[s].area[i] * e[i] * e[i];
    }
    return A;
}
