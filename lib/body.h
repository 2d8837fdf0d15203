/*
 * body.h - the subject model (prefix body_): de Leva segment parameters
 * scaled by stature and mass, segment solids for aerodynamic areas,
 * equipment, the six aerodynamic coefficients and air density
 * (model.md sections 3 and 5).  A model layer: no YAML here; a subject
 * YAML file (configs/subjects/default.yaml documents every key) is read by
 * body_config.h.
 *
 * Two layers: body_subject holds what a subject file says (stature, mass,
 * equipment, coefficients); body_build() turns it into a body_model, the
 * per-segment constants the dynamics need (mass, CG, inertia, solid
 * centre, areas, kinematic constants).  body_mass_props() composes mass,
 * CG, inertia and the relative angular momentum of limb motion for one
 * pose (model.md 3).
 */
#ifndef BF_BODY_H
#define BF_BODY_H

#include "bf.h"
#include "skel.h"

/* One rigid piece: a segment, with the equipment fixed to it folded in. */
typedef struct body_segment {
    double mass;          /* kg */
    double cg[3];         /* CG in the segment frame, from the proximal
                             joint (m) */
    double inertia[9];    /* about its CG, segment axes (kg m^2) */
    double aero_centre[3];/* centre of the solid, segment frame (m) */
    double area[3];       /* projected area seen along X, Y, Z (m^2),
                             jumpsuit factor applied */
    double length;        /* reference length L_k for C_M (m): the de Leva
                             length of model.md 3 */
} body_segment;

/* What a subject file sets (model.md 3 and 5); every field has the
 * default of body_subject_default(). */
/* How limb motion enters the angular momentum balance (model.md 4).
 *   BODY_MOMENTUM_RIGID (default): the paper's simulator (its Sec. 2.1:
 *       Newton-Euler on one body whose inertia tensor changes with the
 *       pose), H = I w_B: limb motion changes I(t) but carries no momentum
 *       of its own, so w_B = I^-1 R^T H, the whole body's (locked) angular
 *       velocity.  The paper's plants, margins and step responses are
 *       this formulation's, so analyses compared with the paper use it.
 *   BODY_MOMENTUM_FULL: H = I w_B + h_rel; a limb sweeping relative to the
 *       pelvis carries angular momentum of its own, so the pelvis
 *       counter-rotates: w_B = I^-1 (R^T H - h_rel).  The complete
 *       physics: conserves the momentum of the segments' own motion
 *       (model.md 7, check 1, which applies to it).
 * They differ by the kinematic counter-rotation -I^-1 h_rel, which grows
 * with the rate of limb motion (+20 dB/decade in a frequency response). */
enum body_momentum { BODY_MOMENTUM_FULL, BODY_MOMENTUM_RIGID };

/* Config names of the formulations, enum order, NULL-terminated: "full",
 * "rigid". */
extern const char *const body_momentum_names[];

typedef struct body_subject {
    double stature;          /* m (> 0) */
    double mass;             /* kg, the body without equipment (> 0) */
    double jumpsuit;         /* width factor 1.0 (tight) .. 1.5 (baggy),
                                applied to trunk and limb widths */
    double helmet_mass;      /* kg (0 = no helmet) */
    double helmet_pos[3];    /* helmet CG in the head frame (m, at the
                                subject's size) */
    double helmet_pad;       /* added to each semi-axis of the head
                                ellipsoid when helmet_mass > 0 (m) */
    double container_mass;   /* kg (0 = none; student rig 12) */
    double container_size[3];/* width X, depth Y, length Z (m) */
    double container_pos[3]; /* centre in the thorax frame (m) */
    double belt_mass;        /* kg, at the pelvis CG */
    double C_D, C_L, C_M, C_roll, C_pitch, C_yaw; /* model.md 5 */
    double moment_bias[3];   /* constant aerodynamic moment about the CG,
                                B axes (N m): rig or suit asymmetry
                                (default 0; model.md 5, issue 12) */
    double rho;              /* air density (kg/m^3) */
    double g;                /* m/s^2 */
    int momentum;            /* enum body_momentum */
} body_subject;

typedef struct body_model {
    double stature, mass_nominal;   /* m, kg (subject, without equipment) */
    double scale;                   /* stature / 1.80 */
    body_segment seg[SK_NSEG];      /* equipment folded in (container on
                                       thorax, helmet on head, belt on
                                       pelvis) */
    double total_mass;              /* kg, equipment included */
    double C_D, C_L, C_M, C_roll, C_pitch, C_yaw; /* model.md 5 */
    double moment_bias[3];          /* N m, B axes, added to M_cg when the
                                       air acts (dyn.h) */
    double rho;                     /* air density, kg/m^3 */
    double S_ref, l_ref;            /* m^2, m (damping reference): S_ref =
                                       body_exposed_area of the default box
                                       pose seen from below, l_ref =
                                       stature */
    double g;                       /* 9.81 m/s^2 */
    int momentum;                   /* enum body_momentum (model.md 4) */
    /* Kinematic constants taken from skel (sk_forward of the zero pose)
     * at build time: R0 of the joint moving each segment and the offset
     * parent joint -> this joint in the parent frame (scaled). */
    double R0[SK_NSEG][9];
    double offset[SK_NSEG][3];
    body_subject subject;           /* what it was built from */
} body_model;

/* The defaults of model.md 3 and 5: male, 1.80 m, 80 kg, tight jumpsuit,
 * 1.2 kg helmet, 9 kg container, no belt, default coefficients,
 * rho = 1.2 (tunnel). */
void body_subject_default(body_subject *s);

/* Check ranges and build the model.  Returns 0, or BF_EX_USAGE with a
 * message naming the field (callers reading a file report keys through
 * body_from_config (body_config.h), which checks the same ranges with
 * locations). */
int body_build(const body_subject *s, body_model *out, bf_err *e);

/* The default subject (model.md 3 defaults, 9 kg container, helmet). */
void body_default(body_model *out);

/* ISA air density at altitude h (m): 1.225 (1 - 2.25577e-5 h)^4.2559
 * (model.md 5); h above 44 km returns 0. */
double body_isa_density(double h);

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
    /* Added for the dynamics (model.md 4, 5): */
    double mass;                    /* total mass (kg) */
    double inertia_inv[9];          /* inverse of inertia */
    double cg_rate[3];              /* r' = d/dt of the CG in B (m/s) */
    double seg_ac[SK_NSEG][3];      /* aerodynamic centres a_k in B (m) */
    double seg_ac_rate[SK_NSEG][3]; /* a_k' in B (m/s) */
} body_props;

/* Compose mass properties for angles q and angle rates qdot (rad/s;
 * NULL = rigid).  Forward kinematics with analytic velocities (the
 * joint-rate chain of R = Rz(psi) Ry(theta) Rx(phi)).  Pure. */
void body_mass_props(const body_model *b, const double q[SK_NDOF],
                     const double qdot[SK_NDOF], body_props *out);

/* Exposed area of pose q seen along unit direction dir (B axes):
 * sum_k e_k . S_k e_k with e_k = R_k^T dir (model.md 3, 5) (m^2).  The
 * area from below in a belly-to-earth pose is dir = (0, 1, 0). */
double body_exposed_area(const body_model *b, const double q[SK_NDOF],
                         const double dir[3]);

#endif
