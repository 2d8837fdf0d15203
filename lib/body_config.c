/* body_config.c - body_from_config: a subject YAML section -> body_model
 * (body.h).  Keys, units and ranges are documented in
 * configs/subjects/default.yaml; defaults are body_subject_default(). */
#include <math.h>
#include <string.h>

#include "body_config.h"

/* A 3-vector under key (default def); wrong length is a located error. */
static int vec3(cfg_sec *s, const char *key, const double def[3],
                double lo, double hi, const char *doc, double out[3],
                bf_err *e)
{
    const double *v;
    size_t n;
    int rc = cfg_doubles(s, key, def, 3, doc, &v, &n, e);
    if (rc)
        return rc;
    if (n != 3)
        return bf_fail(e, BF_EX_USAGE, "%s: %s.%s: expected 3 numbers, got %zu",
                       cfg_where(s, key), cfg_name(s), key, n);
    for (int i = 0; i < 3; i++) {
        if (!(v[i] >= lo && v[i] <= hi))
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s.%s: element %d = %g is out of range "
                           "[%g, %g]", cfg_where(s, key), cfg_name(s), key,
                           i + 1, v[i], lo, hi);
        out[i] = v[i];
    }
    return 0;
}

int body_from_config(cfg_sec *root, body_model *out, bf_err *e)
{
    body_subject d, s;
    int rc;
    body_subject_default(&d);
    s = d;

    if ((rc = cfg_double(root, "stature", d.stature, 1.0, 2.5,
                         "body height (m); de Leva lengths scale with it",
                         &s.stature, e)) ||
        (rc = cfg_double(root, "mass", d.mass, 20, 250,
                         "body mass without equipment (kg)", &s.mass, e)) ||
        (rc = cfg_double(root, "jumpsuit", d.jumpsuit, 1.0, 1.5,
                         "width factor of trunk and limb solids: 1.0 tight "
                         ".. 1.3 baggy (max 1.5)", &s.jumpsuit, e)) ||
        (rc = cfg_double(root, "belt", d.belt_mass, 0, 10,
                         "weight belt at the pelvis CG (kg)", &s.belt_mass,
                         e)) ||
        (rc = cfg_double_gt(root, "gravity", d.g, 0, 30,
                            "gravitational acceleration (m/s^2)", &s.g, e)))
        return rc;
    double sc = s.stature / 1.80;

    cfg_sec *h = cfg_sub(root, "helmet", "helmet: mass, position, padding");
    double hpos[3] = {0, 0, 0.13 * sc};
    if ((rc = cfg_double(h, "mass", d.helmet_mass, 0, 5,
                         "helmet mass (kg); 0 = no helmet", &s.helmet_mass,
                         e)) ||
        (rc = vec3(h, "position", hpos, -0.5, 0.5,
                   "helmet CG in the head frame (m); default (0, 0, 0.13) "
                   "x stature/1.80", s.helmet_pos, e)) ||
        (rc = cfg_double(h, "pad", d.helmet_pad, 0, 0.1,
                         "added to each semi-axis of the head ellipsoid (m)",
                         &s.helmet_pad, e)))
        return rc;

    cfg_sec *c = cfg_sub(root, "container",
                         "parachute container: rigid box on the back, mass "
                         "and inertia only");
    if ((rc = cfg_double(c, "mass", d.container_mass, 0, 40,
                         "container mass (kg): sport 9, student 12, 0 = none",
                         &s.container_mass, e)) ||
        (rc = vec3(c, "size", d.container_size, 0, 2,
                   "width (X), depth (Y), length (Z) of the box (m)",
                   s.container_size, e)))
        return rc;
    double cpos[3] = {0, -(0.11 * sc + 0.5 * s.container_size[1]), 0};
    if ((rc = vec3(c, "position", cpos, -1, 1,
                   "box centre in the thorax frame (m); default: on the "
                   "back, y = -(0.11 stature/1.80 + depth/2)",
                   s.container_pos, e)))
        return rc;

    cfg_sec *a = cfg_sub(root, "aero", "the six aerodynamic coefficients "
                                       "(model.md 5)");
    if ((rc = cfg_double(a, "C_D", d.C_D, 0, 10, "drag coefficient",
                         &s.C_D, e)) ||
        (rc = cfg_double(a, "C_L", d.C_L, 0, 10, "lift coefficient",
                         &s.C_L, e)) ||
        (rc = cfg_double(a, "C_M", d.C_M, 0, 10,
                         "segment moment coefficient", &s.C_M, e)) ||
        (rc = cfg_double(a, "C_pitch", d.C_pitch, 0, 10,
                         "pitch damping (about B's X axis)", &s.C_pitch, e)) ||
        (rc = cfg_double(a, "C_yaw", d.C_yaw, 0, 10,
                         "yaw damping (about B's Y axis)", &s.C_yaw, e)) ||
        (rc = cfg_double(a, "C_roll", d.C_roll, 0, 10,
                         "roll damping (about B's Z axis)", &s.C_roll, e)) ||
        (rc = vec3(a, "moment_bias", d.moment_bias, -100, 100,
                   "constant aerodynamic moment about the CG, B axes (N m): "
                   "rig or suit asymmetry", s.moment_bias, e)))
        return rc;

    cfg_sec *air = cfg_sub(root, "air", "air density: fixed, or ISA at an "
                                        "altitude");
    int has_alt = cfg_kind(air, "altitude") != CFG_ABSENT &&
                  cfg_kind(air, "altitude") != CFG_NULL;
    if (has_alt && cfg_kind(air, "density") != CFG_ABSENT &&
        cfg_kind(air, "density") != CFG_NULL)
        return bf_fail(e, BF_EX_USAGE,
                       "%s: %s: give density or altitude, not both",
                       cfg_where(air, "altitude"), cfg_name(air));
    if (has_alt) {
        double alt;
        if ((rc = cfg_double(air, "altitude", 0, -500, 11000,
                             "altitude (m) for the ISA density "
                             "1.225 (1 - 2.25577e-5 h)^4.2559", &alt, e)))
            return rc;
        s.rho = body_isa_density(alt);
    } else if ((rc = cfg_double(air, "density", d.rho, 0, 2,
                                "air density (kg/m^3); wind tunnel 1.2",
                                &s.rho, e))) {
        return rc;
    }

    if ((rc = cfg_enum(root, "momentum", body_momentum_names, d.momentum,
                       "angular momentum of limb motion (model.md 4): full "
                       "= the pelvis counter-rotates to it; rigid = the "
                       "paper's Newton-Euler on one body of changing inertia",
                       &s.momentum, e)))
        return rc;
    if ((rc = cfg_finish(root, e)))
        return rc;
    if ((rc = body_build(&s, out, e)))
        return bf_context(e, "%s: ", cfg_where(root, NULL));
    return 0;
}

int body_momentum_override(cfg_sec *s, int *out, bf_err *e)
{
    static const char *const names[] = {"subject", "full", "rigid", NULL};
    int v, rc = cfg_enum(s, "momentum", names, 0,
                         "angular momentum of limb motion (model.md 4): "
                         "subject = the subject file's; full = the pelvis "
                         "counter-rotates to it; rigid = the paper's "
                         "Newton-Euler on one body of changing inertia",
                         &v, e);
    *out = rc ? -1 : v - 1; /* names[1 + BODY_MOMENTUM_x] */
    return rc;
}
