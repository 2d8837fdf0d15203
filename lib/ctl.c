/* ctl.c - actuation limits and command holds (see ctl.h). */
#include "ctl.h"

#include <math.h>

double ctl_law(double kp, double kf, double kd, double ref, double y, double dref)
{
    return kp * (ref - y) + kf * ref + kd * dref; /* Eq. 13, 16 */
}

void ctl_limit_init(ctl_limit *l, double angle, double rate)
{
    l->angle = angle, l->rate = rate;
    l->n_updates = l->n_angle_sat = l->n_rate_sat = l->n_any_sat = 0;
}

/* Eq. 15: max |alpha| and max |d alpha/dt|. */
double ctl_limit_apply(ctl_limit *l, double prev, double want, double dt)
{
    double a = want;
    int sat_a = 0, sat_r = 0;
    if (a > l->angle)
        a = l->angle, sat_a = 1;
    else if (a < -l->angle)
        a = -l->angle, sat_a = 1;
    double step = l->rate * dt;
    if (a > prev + step)
        a = prev + step, sat_r = 1;
    else if (a < prev - step)
        a = prev - step, sat_r = 1;
    l->n_updates++;
    l->n_angle_sat += sat_a;
    l->n_rate_sat += sat_r;
    l->n_any_sat += sat_a || sat_r;
    return a;
}

double ctl_limit_saturation(const ctl_limit *l)
{
    return l->n_updates ? (double)l->n_any_sat / (double)l->n_updates : 0.0;
}

void ctl_hold_set(ctl_hold *h, double t0, double dt, double a0, double a1)
{
    h->t0 = t0, h->dt = dt, h->a0 = a0, h->a1 = a1;
}

double ctl_hold_eval(const ctl_hold *h, double t)
{
    if (h->dt <= 0)
        return h->a1;
    /* the line, also outside the step (ctl.h) */
    return h->a0 + (h->a1 - h->a0) * (t - h->t0) / h->dt;
}
