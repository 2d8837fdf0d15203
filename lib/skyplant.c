/* skyplant.c - the skydiver as an fr_plant (see skyplant.h). */
#include "skyplant.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const skp_output_names[] = {
    "yaw_rate",         "roll_rate",        "pitch_rate",       "fall_rate",
    "forward_velocity", "lateral_velocity", "horizontal_speed",
    "body_yaw_rate", NULL};

const char *skp_output_units(int output)
{
    return output <= SKP_PITCH_RATE || output == SKP_BODY_YAW_RATE ? "rad/s" : "m/s";
}

/* The output variable of a simulator output record. */
static double skp_output_value(int output, const dyn_out *o)
{
    switch (output) {
    case SKP_YAW_RATE:
        return o->yaw_rate;
    case SKP_ROLL_RATE:
        return o->roll_rate;
    case SKP_PITCH_RATE:
        return o->pitch_rate;
    case SKP_FALL_RATE:
        return o->fall_rate;
    case SKP_FORWARD_VEL:
    case SKP_LATERAL_VEL: {
        /* heading frame: forward = azimuth of B's Z axis (model.md 2) */
        double c = cos(o->heading), s = sin(o->heading);
        return output == SKP_FORWARD_VEL ? c * o->v[0] + s * o->v[1]
                                         : -s * o->v[0] + c * o->v[1];
    }
    case SKP_BODY_YAW_RATE:
        return o->yaw_rate_body;
    default:
        return o->horiz_speed;
    }
}

typedef struct skp_run {
    dyn_sim sim;
    const skp_plant *pl;
    fr_input_fn u;
    const void *uctx;
} skp_run;

/* pose(t) = pose_0 + alpha(t) pattern (Eq. 4; Eq. 11 when switched),
 * pose_0 the operating pose. */
static void run_pose_cb(void *ctx, double t, double q[SK_NDOF])
{
    const skp_run *r = ctx;
    memcpy(q, r->pl->pose0, SK_NDOF * sizeof *q);
    pose_pattern_apply(&r->pl->pattern, r->u(r->uctx, t), q);
}

static int skp_start(const void *plant, double dt, fr_input_fn u,
                     const void *uctx, void **run, double *y0, bf_err *e)
{
    (void)e;
    const skp_plant *pl = plant;
    skp_run *r = bf_malloc(sizeof *r);
    r->pl = pl;
    r->u = u;
    r->uctx = uctx;
    dyn_continue(&r->sim, &pl->trimmed, run_pose_cb, r, dt);
    dyn_out o;
    dyn_output(&r->sim, &o);
    *y0 = skp_output_value(pl->output, &o);
    *run = r;
    return 0;
}

static int skp_advance(void *run, size_t n, double *y, bf_err *e)
{
    (void)e;
    skp_run *r = run;
    dyn_out o;
    for (size_t k = 0; k < n; k++) {
        dyn_step(&r->sim);
        dyn_output(&r->sim, &o);
        y[k] = skp_output_value(r->pl->output, &o);
    }
    return 0;
}

static long skp_cost(const void *run)
{
    return ((const skp_run *)run)->sim.rhs_evals;
}

static void skp_stop(void *run) { free(run); }

static const fr_plant_ops skp_ops = {skp_start, skp_advance, skp_cost,
                                     skp_stop};

int skp_init(skp_plant *p, const body_model *body,
             const double neutral[SK_NDOF], const pose_pattern *pattern,
             const pose_pattern *trim_pattern, int output, double trim_s,
             double trim_dt, double max_offset, double dt_max, bf_err *e)
{
    int rc;
    memset(p, 0, sizeof *p);
    if (output < 0 || output >= SKP_N_OUTPUTS)
        return bf_fail(e, BF_EX_SOFTWARE, "skyplant: bad output %d", output);
    if (!(trim_dt > 0) || !(dt_max > 0))
        return bf_fail(e, BF_EX_USAGE, "skyplant: the trim step (%g s) and "
                       "dt_max (%g s) must be > 0", trim_dt, dt_max);
    p->body = *body;
    memcpy(p->neutral, neutral, sizeof p->neutral);
    p->pattern = *pattern;
    p->trim_pattern = trim_pattern ? *trim_pattern : *pattern;
    p->output = output;
    p->trim_seconds = trim_s;
    if ((rc = trim_operating_point(&p->body, neutral, &p->trim_pattern, trim_s, trim_dt,
                                  max_offset, p->pose0, &p->trimmed,
                                  &p->trim, &p->op, e)))
        return rc; /* p->trimmed holds p->pose0 (trim.h) */
    p->fr.ops = &skp_ops;
    p->fr.ctx = p;
    p->fr.dt_max = dt_max;
    return 0;
}
