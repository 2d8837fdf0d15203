/*
 * body.h - the subject model (prefix body_): de Leva segment parameters
 * scaled by stature and mass, segment solids for aerodynamic areas,
 * equipment, the six aerodynamic coefficients and air density
 * (model.md sections 3 and 5).  Loaded from a subject YAML file
 * (configs/subjects/default.yaml documents every key).
 *
 * body_mass_props() composes mass, CG, inertia and the relative angular
 * momentum of limb motion for one pose (model.md 3).
 */
#ifndef BF_BODY_H
#define BF_BODY_H

#include "bf.h"
#include "config.h"
#include "skel.h"

/* One rigid piece: a segment, or equipment fixed to a segment. */
typedef struct body_segment {
    double mass;          /* kg */
    double cg[3];         /* CG in the segment frame, from the proximal
                             joint (m) */
    double inertia[9];    /* about its CG, segment axes (kg m^2) */
    double aero_centre[3];/* centre of the solid, segment frame (m) */
    double area[3];       /* projected area seen along X, Y, Z (m^2),
                             jumpsuit factor applied */
    double length;        /* reference length L_k for C_M (m) */
} body_segment;

typedef struct body_model {
    double stature, mass_nominal;   /* m, kg (subject, without equipment) */
    double scale;                   /* stature / 1.80 */
    body_segment seg[SK_NSEG];      /* equipment folded in (container on
                                       thorax, helmet on head, belt on
                                       pelvis) */
    double total_mass;              /* kg, equipment included */
    double C_D, C_L, C_M, C_roll, C_pitch, C_yaw; /* model.md 5 */
    double rho;                     /* air density, kg/m^3 */
    double S_ref, l_ref;            /* m^2, m (damping reference) */
    double g;                       /* 9.81 m/s^2 */
} body_model;

/* Read a subject section (the root of a subject file).  Unknown keys and
 * out-of-range values (negative mass, ...) are config errors. */
int body_from_config(cfg_sec *subject, body_model *out, bf_err *e);
/* The default subject (model.md 3 defaults, 9 kg container, helmet). */
void body_default(body_model *out);

/* Mass properties of a pose, in B (model.md 3). */
typedef struct body_props {
    double cg[3];         /* CG in B (m) */
    double inertia[9];    /* about the CG, B axes (kg m^2) */
    double h_rel[3];      /* relative angular momentum about the CG from
                             limb motion, B axes (kg m^2/s) */
    sk_pose pose;         /* segment frames and joints in B */
    double seg_cg[SK_NSEG][3];      /* segment CGs in B */
    double seg_w_rel[SK_NSEG][3];   /* segment angular velocity rel. B, in B */
    double seg_cg_rate[SK_NSEG][3]; /* d/dt of segment CG in B */
} body_props;

/* Compose mass properties for angles q and angle rates qdot (rad/s;
 * NULL = rigid).  Pure. */
void body_mass_props(const body_model *b, const double q[SK_NDOF],
                     const double qdot[SK_NDOF], body_props *out);

#endif
