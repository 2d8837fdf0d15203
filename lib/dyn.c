/* dyn.c - equations of motion, per-segment aerodynamics, RK4 and trim
 * (see dyn.h; model.md 4 and 5). */
#include "dyn.h"

#include <assert.h>

#include <math.h>
#include <string.h>
#include <time.h>

#include "quat.h"

/* ---- small inline helpers (hot path) --------------------------------- */

/* Rotation matrix of q / |q| (stage quaternions are slightly off unit). */
static inline void quat_R(const double q[4], double R[9])
{
    double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    double s = 2 / n2, w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1 - s * (y * y + z * z);
    R[1] = s * (x * y - w * z);
    R[2] = s * (x * z + w * y);
    R[3] = s * (x * y + w * z);
    R[4] = 1 - s * (x * x + z * z);
    R[5] = s * (y * z - w * x);
    R[6] = s * (x * z - w * y);
    R[7] = s * (y * z + w * x);
    R[8] = 1 - s * (x * x + y * y);
}

/* ---- pose composition cache ------------------------------------------ */

/* Angles and central-difference rates of the pose at t (model.md 4). */
static void pose_at(dyn_sim *sim, double t, double q[SK_NDOF],
                    double qd[SK_NDOF])
{
    if (sim->hold) {
        memcpy(q, sim->hold_q, sizeof sim->hold_q);
        memset(qd, 0, sizeof(double) * SK_NDOF);
        return;
    }
    double qp[SK_NDOF], qm[SK_NDOF];
    assert(sim->pose && sim->rate_h > 0);
    double tp = t + sim->rate_h, tm = t - sim->rate_h, inv = 1 / (tp - tm);
    sim->pose(sim->ctx, t, q);
    sim->pose(sim->ctx, tp, qp);
    sim->pose(sim->ctx, tm, qm);
    for (int k = 0; k < SK_NDOF; k++)
        qd[k] = (qp[k] - qm[k]) * inv;
}

/* Mass properties of the pose at t: reuse a slot holding exactly the same
 * angles and rates (the pose depends on t only through the callback), or
 * compose into the least recently used slot. */
static int props_slot(dyn_sim *sim, double t)
{
    double q[SK_NDOF], qd[SK_NDOF];
    pose_at(sim, t, q, qd);
    sim->nuse++;
    for (int i = 0; i < DYN_NSLOT; i++) {
        dyn_props_slot *sl = &sim->slot[i];
        if (sl->valid && memcmp(sl->q, q, sizeof q) == 0 &&
            memcmp(sl->qd, qd, sizeof qd) == 0) {
            sl->used = sim->nuse;
            return i;
        }
    }
    int lru = 0;
    for (int i = 0; i < DYN_NSLOT; i++) {
        if (!sim->slot[i].valid) {
            lru = i;
            break;
        }
        if (sim->slot[i].used < sim->slot[lru].used)
            lru = i;
    }
    assert(lru >= 0 && lru < DYN_NSLOT);
    dyn_props_slot *sl = &sim->slot[lru];
    memcpy(sl->q, q, sizeof q);
    memcpy(sl->qd, qd, sizeof qd);
    body_mass_props(sim->body, q, qd, &sl->bp);
    sl->valid = 1;
    sl->used = sim->nuse;
    sim->props_evals++;
    return lru;
}

static const body_props *props_at(dyn_sim *sim, double t)
{
    return &sim->slot[props_slot(sim, t)].bp;
}

/* ---- aerodynamics (model.md 5) --------------------------------------- */

/* F_B, M_B about the CG in B; R = R_IB. */
static void aero_R(const dyn_sim *sim, const double R[9], const double v[3],
                   const body_props *bp, const double w[3], double F[3],
                   double Mo[3])
{
    const body_model *b = sim->body;
    double rho = b->rho, u[3], vr[3];
    F[0] = F[1] = F[2] = Mo[0] = Mo[1] = Mo[2] = 0;
    if (!sim->aero || rho <= 0)
        return;
    for (int i = 0; i < 3; i++)
        vr[i] = v[i] - sim->wind[i];
    qt_mat_tvec(R, vr, u); /* CG velocity through the air, B axes */
    for (int k = 0; k < SK_NSEG; k++) {
        const body_segment *sg = &b->seg[k];
        const double *Rk = bp->pose.R[k];
        double d[3], vb[3], wd[3], vk[3];
        for (int i = 0; i < 3; i++)
            d[i] = bp->seg_ac[k][i] - bp->cg[i];
        qt_cross(w, d, wd);
        for (int i = 0; i < 3; i++)
            vb[i] = u[i] + wd[i] + bp->seg_ac_rate[k][i] - bp->cg_rate[i];
        qt_mat_tvec(Rk, vb, vk); /* segment axes */
        double V2 = qt_dot(vk, vk);
        if (V2 <= 1e-24)
            continue;
        double V = sqrt(V2), e[3], n[3], fk[3], mk[3], Fb[3], Mb[3], x[3];
        double qd = 0.5 * rho * V2;
        for (int i = 0; i < 3; i++) {
            e[i] = vk[i] / V;
            n[i] = sg->area[i] * e[i]; /* n = S e */
        }
        double D = qt_dot(e, n);      /* exposed area along the flow */
        for (int i = 0; i < 3; i++) /* drag along -e, lift the rest */
            fk[i] = -qd * (b->C_D * D * e[i] + b->C_L * (n[i] - D * e[i]));
        qt_cross(n, e, mk);           /* turns the segment broadside */
        double cm = qd * b->C_M * sg->length;
        for (int i = 0; i < 3; i++)
            mk[i] *= cm;
        qt_mat_vec(Rk, fk, Fb);
        qt_mat_vec(Rk, mk, Mb);
        qt_cross(d, Fb, x);
        for (int i = 0; i < 3; i++) {
            F[i] += Fb[i];
            Mo[i] += x[i] + Mb[i];
        }
    }
    /* Damping: -q S l (l / 2V) diag(C_pitch, C_yaw, C_roll) w, q and V of
     * the CG: = -rho V S l^2 / 4 (...) w. */
    double V = sqrt(qt_dot(u, u)), c = 0.25 * rho * V * b->S_ref * b->l_ref *
                                    b->l_ref;
    Mo[0] -= c * b->C_pitch * w[0];
    Mo[1] -= c * b->C_yaw * w[1];
    Mo[2] -= c * b->C_roll * w[2];
    /* constant body-frame moment: rig or suit asymmetry (body.h) */
    for (int i = 0; i < 3; i++)
        Mo[i] += b->moment_bias[i];
}

void dyn_aero(const dyn_sim *sim, const dyn_state *st, const body_props *bp,
              const double w_B[3], double F_B[3], double M_B[3])
{
    double R[9];
    quat_R(st->q, R);
    aero_R(sim, R, st->v, bp, w_B, F_B, M_B);
}

/* ---- equations of motion (model.md 4) -------------------------------- */

typedef struct deriv {
    double p[3], v[3], q[4], H[3];
} deriv;

/* Body angular velocity (model.md 4): w_B = I^-1 (R^T H - h_rel), or
 * I^-1 R^T H under the rigid formulation (body.h, enum body_momentum). */
static void body_rate(const dyn_sim *sim, const double R[9],
                      const double H[3], const body_props *bp, double w[3])
{
    double hb[3];
    qt_mat_tvec(R, H, hb);
    if (sim->momentum == BODY_MOMENTUM_FULL)
        for (int i = 0; i < 3; i++)
            hb[i] -= bp->h_rel[i];
    qt_mat_vec(bp->inertia_inv, hb, w);
}

static void rhs(dyn_sim *sim, const dyn_state *s, const body_props *bp,
                deriv *d)
{
    double R[9], w[3], F[3], Mo[3], f[3], m[3];
    quat_R(s->q, R);
    body_rate(sim, R, s->H, bp, w);
    aero_R(sim, R, s->v, bp, w, F, Mo);
    qt_mat_vec(R, F, f);
    qt_mat_vec(R, Mo, m);
    double im = 1 / bp->mass;
    for (int i = 0; i < 3; i++) {
        d->p[i] = s->v[i];
        d->v[i] = f[i] * im + sim->gravity[i];
        d->H[i] = m[i];
    }
    /* q' = 1/2 q (x) (0, w) */
    const double *q = s->q;
    d->q[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]);
    d->q[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
    d->q[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
    d->q[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
    sim->rhs_evals++;
}

static void axpy(const dyn_state *s, double h, const deriv *d, dyn_state *o)
{
    for (int i = 0; i < 3; i++) {
        o->p[i] = s->p[i] + h * d->p[i];
        o->v[i] = s->v[i] + h * d->v[i];
        o->H[i] = s->H[i] + h * d->H[i];
    }
    for (int i = 0; i < 4; i++)
        o->q[i] = s->q[i] + h * d->q[i];
}

void dyn_init(dyn_sim *sim, const body_model *body, dyn_pose_fn pose,
              void *ctx, double dt)
{
    static const double R0[9] = {0, 0, 1, -1, 0, 0, 0, -1, 0};
    assert(body && pose && dt > 0);
    memset(sim, 0, sizeof *sim);
    sim->body = body;
    sim->pose = pose;
    sim->ctx = ctx;
    sim->dt = dt;
    sim->gravity[2] = -body->g;
    sim->aero = 1;
    sim->momentum = body->momentum;
    sim->rate_h = 1e-5;
    sim->end_slot = -1;
    qt_from_R(R0, sim->s.q); /* Y_B down, Z_B north, X_B east */
    double q0[SK_NDOF], below[3] = {0, 1, 0};
    pose(ctx, 0.0, q0);
    double A = body_exposed_area(body, q0, below);
    double den = body->rho * body->C_D * A;
    sim->s.v[2] = den > 0 ? -sqrt(2 * body->total_mass * body->g / den) : 0;
}

void dyn_set_pose(dyn_sim *sim, dyn_pose_fn pose, void *ctx)
{
    assert(pose);
    sim->pose = pose;
    sim->ctx = ctx;
}

void dyn_continue(dyn_sim *sim, const dyn_sim *from, dyn_pose_fn pose,
                  void *ctx, double dt)
{
    assert(dt > 0 && sim != from);
    *sim = *from; /* a plain struct (dyn.h) */
    dyn_set_pose(sim, pose, ctx);
    sim->dt = dt;
    sim->rhs_evals = 0;
    sim->props_evals = 0;
}

void dyn_set_state(dyn_sim *sim, double t, const double p[3],
                   const double v[3], const double q[4], const double w_B[3])
{
    dyn_state *s = &sim->s;
    double qn[4], R[9], hb[3];
    memcpy(qn, q, sizeof qn);
    qt_normalize(qn);
    s->t = t;
    memcpy(s->p, p, sizeof s->p);
    memcpy(s->v, v, sizeof s->v);
    memcpy(s->q, qn, sizeof s->q);
    sim->hold = 0;
    const body_props *bp = props_at(sim, t);
    /* model.md 4: R^T H = I w_B + h_rel (full) or I w_B (rigid) */
    qt_mat_vec(bp->inertia, w_B, hb);
    if (sim->momentum == BODY_MOMENTUM_FULL)
        for (int i = 0; i < 3; i++)
            hb[i] += bp->h_rel[i];
    quat_R(s->q, R);
    qt_mat_vec(R, hb, s->H);
    sim->end_t = t;
    sim->end_slot = -1;
    {
        double zx = R[2], zy = R[5];
        sim->heading_prev = zx * zx + zy * zy > 1e-18 ? atan2(zy, zx) : 0;
    }
}

void dyn_step(dyn_sim *sim)
{
    dyn_state *s = &sim->s, st;
    double h = sim->dt, t = s->t;
    assert(h > 0 && sim->body && sim->pose); /* dyn_init's, dyn_continue's */
    const body_props *P0 = props_at(sim, t);
    deriv k1, k2, k3, k4;
    rhs(sim, s, P0, &k1);
    const body_props *Pm = props_at(sim, t + 0.5 * h);
    axpy(s, 0.5 * h, &k1, &st);
    rhs(sim, &st, Pm, &k2);
    axpy(s, 0.5 * h, &k2, &st);
    rhs(sim, &st, Pm, &k3);
    int i1 = props_slot(sim, t + h);
    assert(i1 >= 0 && i1 < DYN_NSLOT && sim->slot[i1].valid);
    const body_props *P1 = &sim->slot[i1].bp;
    axpy(s, h, &k3, &st);
    rhs(sim, &st, P1, &k4);
    double c = h / 6;
    for (int i = 0; i < 3; i++) {
        s->p[i] += c * (k1.p[i] + 2 * k2.p[i] + 2 * k3.p[i] + k4.p[i]);
        s->v[i] += c * (k1.v[i] + 2 * k2.v[i] + 2 * k3.v[i] + k4.v[i]);
        s->H[i] += c * (k1.H[i] + 2 * k2.H[i] + 2 * k3.H[i] + k4.H[i]);
    }
    for (int i = 0; i < 4; i++)
        s->q[i] += c * (k1.q[i] + 2 * k2.q[i] + 2 * k3.q[i] + k4.q[i]);
    qt_normalize(s->q);
    s->t = t + h;
    sim->end_t = s->t;
    sim->end_slot = i1;
}

/* Mass properties at the current state: those of the last step's end
 * when the state still is at that time, else composed afresh. */
static const body_props *props_now(dyn_sim *sim)
{
    assert(sim->end_slot < DYN_NSLOT);
    if (sim->end_slot >= 0 && sim->end_t == sim->s.t &&
        sim->slot[sim->end_slot].valid)
        return &sim->slot[sim->end_slot].bp;
    return props_at(sim, sim->s.t);
}

void dyn_output(dyn_sim *sim, dyn_out *o)
{
    const dyn_state *s = &sim->s;
    const body_props *bp = props_now(sim);
    double R[9];
    quat_R(s->q, R);
    memset(o, 0, sizeof *o);
    o->t = s->t;
    memcpy(o->p, s->p, sizeof o->p);
    memcpy(o->v, s->v, sizeof o->v);
    memcpy(o->q, s->q, sizeof o->q);
    body_rate(sim, R, s->H, bp, o->w_body);
    qt_mat_vec(R, o->w_body, o->w_inertial);
    o->yaw_rate = o->w_inertial[2];
    {
        double hb[3], wl[3], wi[3];
        qt_mat_tvec(R, s->H, hb);
        qt_mat_vec(bp->inertia_inv, hb, wl);
        qt_mat_vec(R, wl, wi);
        o->yaw_rate_body = wi[2];
    }
    o->pitch_rate = o->w_body[0];
    o->roll_rate = o->w_body[2];
    /* heading: azimuth of B's Z axis (column 2), unwrapped (model.md 2) */
    double zx = R[2], zy = R[5];
    if (zx * zx + zy * zy > 1e-18) {
        double raw = atan2(zy, zx), d = raw - sim->heading_prev;
        d -= 2 * BF_PI * floor((d + BF_PI) / (2 * BF_PI));
        sim->heading_prev += d;
    }
    o->heading = sim->heading_prev;
    o->fall_rate = -s->v[2];
    o->horiz_speed = hypot(s->v[0], s->v[1]);
    memcpy(o->cg_B, bp->cg, sizeof o->cg_B);
    /* pelvis (B origin) motion through the air, B axes */
    double vr[3], u[3], d[3], wd[3];
    for (int i = 0; i < 3; i++)
        vr[i] = s->v[i] - sim->wind[i];
    qt_mat_tvec(R, vr, u);
    for (int i = 0; i < 3; i++)
        d[i] = -bp->cg[i];
    qt_cross(o->w_body, d, wd);
    for (int i = 0; i < 3; i++)
        u[i] += wd[i] - bp->cg_rate[i];
    double V = sqrt(qt_dot(u, u));
    if (V > 0) {
        o->alpha = atan2(u[2], u[1]);
        o->beta = asin(fmax(-1.0, fmin(1.0, u[0] / V)));
    }
}

void dyn_segment_view(dyn_sim *sim, dyn_segments *o)
{
    const dyn_state *s = &sim->s;
    const body_props *bp = props_now(sim);
    double R[9], w[3], vr[3], u[3];
    quat_R(s->q, R);
    body_rate(sim, R, s->H, bp, w);
    for (int i = 0; i < 3; i++)
        vr[i] = s->v[i] - sim->wind[i];
    qt_mat_tvec(R, vr, u);
    for (int k = 0; k < SK_NSEG; k++) {
        double a[3], b[3], d[3], wd[3], vb[3];
        for (int i = 0; i < 3; i++) {
            a[i] = bp->pose.joint[k][i] - bp->cg[i];
            b[i] = bp->seg_cg[k][i] - bp->cg[i];
        }
        qt_mat_vec(R, a, o->pos[k]);
        qt_mat_vec(R, b, o->cg[k]);
        for (int i = 0; i < 3; i++) {
            o->pos[k][i] += s->p[i];
            o->cg[k][i] += s->p[i];
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double x = 0;
                for (int l = 0; l < 3; l++)
                    x += R[3 * i + l] * bp->pose.R[k][3 * l + j];
                o->R[k][3 * i + j] = x;
            }
        for (int i = 0; i < 3; i++)
            d[i] = bp->seg_ac[k][i] - bp->cg[i];
        qt_cross(w, d, wd);
        for (int i = 0; i < 3; i++)
            vb[i] = u[i] + wd[i] + bp->seg_ac_rate[k][i] - bp->cg_rate[i];
        double vk[3];
        qt_mat_tvec(bp->pose.R[k], vb, vk);
        double V = sqrt(qt_dot(vk, vk));
        o->speed[k] = V;
        for (int i = 0; i < 3; i++)
            o->e[k][i] = V > 0 ? vk[i] / V : 0;
        o->alpha[k] = V > 0 ? atan2(vk[2], vk[1]) : 0;
        o->beta[k] = V > 0 ? asin(fmax(-1.0, fmin(1.0, vk[0] / V))) : 0;
    }
}

/* ---- trim (model.md 4) ------------------------------------------------ */

int dyn_trim(dyn_sim *sim, double seconds, dyn_trim_report *rep, bf_err *e)
{
    if (!(seconds >= 0) || !isfinite(seconds))
        return bf_fail(e, BF_EX_USAGE,
                       "trim: duration %g s must be finite and >= 0",
                       seconds);
    assert(!sim->hold && sim->dt > 0); /* trims do not nest */
    sim->pose(sim->ctx, 0.0, sim->hold_q);
    sim->hold = 1;
    long n = lround(seconds / sim->dt);
    for (long k = 0; k < n; k++)
        dyn_step(sim);
    dyn_out o;
    deriv d;
    dyn_output(sim, &o);
    rhs(sim, &sim->s, props_now(sim), &d);
    memset(rep, 0, sizeof *rep);
    rep->residual_rate = sqrt(qt_dot(o.w_body, o.w_body));
    rep->residual_accel = sqrt(qt_dot(d.v, d.v));
    rep->residual_yaw_rate = o.yaw_rate;
    rep->fall_rate = o.fall_rate;
    {
        double R[9];
        quat_R(sim->s.q, R);
        double yz = -R[7]; /* B's Y axis . (0, 0, -1) */
        rep->tilt = acos(fmax(-1.0, fmin(1.0, yz)));
    }
    rep->settled = rep->residual_rate < DYN_TRIM_RATE_TOL &&
                   rep->residual_accel < DYN_TRIM_ACCEL_TOL;
    sim->hold = 0;
    sim->end_slot = -1;

    /* reset time, horizontal position and heading: rotate about the
     * inertial z axis by -heading */
    double R[9];
    quat_R(sim->s.q, R);
    double hd = (R[2] * R[2] + R[5] * R[5] > 1e-18) ? atan2(R[5], R[2]) : 0;
    double z[3] = {0, 0, 1}, qz[4], qn[4];
    qt_from_axis_angle(z, -hd, qz);
    qt_mul(qz, sim->s.q, qn);
    qt_normalize(qn);
    memcpy(sim->s.q, qn, sizeof qn);
    qt_rotate(qz, sim->s.v, sim->s.v);
    qt_rotate(qz, sim->s.H, sim->s.H);
    sim->s.p[0] = sim->s.p[1] = 0;
    sim->s.t = 0;
    sim->heading_prev = 0;
    return 0;
}

/* ---- benchmark ---------------------------------------------------------- */

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void dyn_bench(const body_model *body, dyn_pose_fn pose, void *ctx,
               double seconds, double dt, dyn_bench_result *r)
{
    dyn_sim sim;
    dyn_out o;
    double sink = 0;
    dyn_init(&sim, body, pose, ctx, dt);
    long n = lround(seconds / dt);
    double t0 = cpu_now();
    for (long k = 0; k < n; k++) {
        dyn_step(&sim);
        dyn_output(&sim, &o);
        sink += o.yaw_rate;
    }
    double t1 = cpu_now();
    memset(r, 0, sizeof *r);
    r->steps = n;
    r->rhs_evals = sim.rhs_evals;
    r->props_evals = sim.props_evals;
    r->cpu_s = t1 - t0;
    if (r->cpu_s > 0 && isfinite(sink)) {
        r->rhs_per_s = sim.rhs_evals / r->cpu_s;
        r->realtime_factor = n * dt / r->cpu_s;
    }
}
