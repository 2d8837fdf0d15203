/*
 * joints.h - joint angles and body attitude from Xsens segment
 * quaternions (prefix jt_).  Pure functions on arrays: no HDF5, no I/O.
 *
 * Two analyses live here:
 *   - the project's 45 DOFs (model.md 1-2): the 23 MVN segment quaternions
 *     are mapped to the 16 project segments, brought to native MVN axes
 *     (MVNX v3 stores the arm chain in ISB axes), turned into project
 *     segment frames R_k = R(q_native,k) C_k (C_k = sk_zero_frame) and
 *     inverted with sk_inverse; then unwrapped in time;
 *   - MVN's own `jointAngle` (xsens.md 6.3): the 22 Xsens joints in ISB
 *     axes, ZXY (or XZY) Euler angles with MVN's sign convention, in
 *     degrees.  It serves as an importer check against the values the
 *     recording software stored.
 * and the body attitude (pelvis frame B in the inertial frame I), body
 * angular velocity, yaw rate and heading (model.md 2).
 *
 * Layouts: quaternions are scalar-first, segment -> global (as in MVNX);
 * a recording's orientations are n x 23 x 4 row-major (frame-major, as
 * stored in /xsens/orientation); 45-DOF angle matrices are 45 x n (row =
 * DOF, canonical order of skel.h), radians.
 */
#ifndef BF_JOINTS_H
#define BF_JOINTS_H

#include <stddef.h>

#include "bf.h"
#include "skel.h"

enum { JT_NMVN_MAX = 32 }; /* most MVN joints handled (22 in MVN) */

/* How a recording encodes segment orientations, from its MVNX version and
 * calibration frames.  Built by jt_xsens_init; read-only afterwards. */
typedef struct jt_xsens {
    int version;                     /* MVNX version, 3 or 4 */
    double to_native[SK_NXSENS][4];  /* q_native = q (x) to_native[i] */
    double to_isb[SK_NXSENS][4];     /* q_isb    = q (x) to_isb[i]    */
    int has_isb;                     /* to_isb known (v3 always; v4 when
                                        tpose and tpose-isb were given) */
} jt_xsens;

/* Xsens segment indices (xsens.md 1.7, 0-based) of the arm chain: the
 * segments MVNX v3 stores in ISB axes (upper arm, forearm, hand). */
int jt_is_arm_chain(int xsens_index);

/* Build the encoding of a recording (model.md 2, xsens.md 1.6).
 *   v3: npose (23 x 4) required: arm chain q_native = q (x) conj(q_npose);
 *       to_isb = identity (v3 already stores ISB arm axes).
 *   v4: native axes already: to_native = identity.  tpose and tpose_isb
 *       (23 x 4 each) are optional; when both are given
 *       to_isb[i] = conj(q_tpose) (x) q_tpose_isb, else has_isb = 0.
 * Calibration quaternions are normalised; NULL for absent.  Returns 0, or
 * BF_EX_DATAERR (unsupported version, missing npose for v3, non-finite or
 * far-from-unit calibration quaternion: the message names the
 * calibration type and segment). */
int jt_xsens_init(jt_xsens *x, int version, const double *npose,
                  const double *tpose, const double *tpose_isb, bf_err *e);

/* Check n frames of 23 quaternions (n x 23 x 4): every component finite
 * and | |q| - 1 | <= tol.  Returns 0, or BF_EX_DATAERR naming the first
 * bad frame (0-based) and segment label; `what` names the data in the
 * message (e.g. "/xsens/orientation"). */
int jt_check_quaternions(const double *q, size_t n, double tol,
                         const char *what, bf_err *e);

/* One frame: 23 file quaternions (23 x 4) -> the 16 project segment frames
 * in the inertial frame, R[s] maps segment s axes to global axes:
 * R_s = R(q_native) C_s, q_native from the mapped MVN segment
 * (sk_xsens_index), normalised (model.md 2). */
void jt_segment_frames(const jt_xsens *x, const double *q,
                       double R[SK_NSEG][9]);

/* n frames (n x 23 x 4) -> angles (45 x n, rad): sk_inverse of the
 * segment frames, each DOF then unwrapped in time (sk_unwrap), so a DOF
 * never jumps by more than pi between frames. */
void jt_angles(const jt_xsens *x, const double *q, size_t n,
               double *angles);

/* Body attitude q_IB (n x 4, scalar first): the pelvis project frame in
 * the inertial frame, R(q_IB) = R(q_native,pelvis) C_pelvis (model.md 2).
 * Sign-continuous: q_IB[0] has w >= 0 and consecutive quaternions have a
 * non-negative dot product. */
void jt_attitude(const jt_xsens *x, const double *q, size_t n, double *att);

/* Body angular velocity w_B (n x 3, rad/s, components in B) of an
 * attitude sequence att (n x 4) at times t (n, s, strictly increasing).
 * Method: the relative rotation of each interval, conj(q_k) (x) q_k+1 =
 * exp(w dt / 2), gives w at the interval midpoint exactly for a constant
 * body rate (log map, no small-angle approximation); the midpoint values
 * are interpolated linearly in time to the frames (extrapolated at both
 * ends).  Second order in dt for smooth motion, exact (to rounding) for
 * constant w_B on any time grid.  n = 1 gives w = 0.  Returns 0, or
 * BF_EX_DATAERR when t is not strictly increasing or not finite (message
 * names the index). */
int jt_body_rates(const double *att, const double *t, size_t n,
                  double *w_body, bf_err *e);

/* Yaw rate Omega (n, rad/s): the inertial z component of the body
 * angular velocity, (R(q_IB) w_B)_z (model.md 2); positive = turning
 * counter-clockwise seen from above. */
void jt_yaw_rate(const double *att, const double *w_body, size_t n,
                 double *yaw);

/* Heading (n, rad, unwrapped): azimuth atan2(Z_y, Z_x) of the body's Z
 * axis (head direction) projected on the horizontal plane (model.md 2).
 * Where Z is within `vertical` rad of the vertical the azimuth is
 * ill-defined; there the azimuth of the horizontal direction of the
 * body's sagittal (Y-Z) plane, e_z x X, is used instead (it equals Z's
 * azimuth when the body is not rolled) and valid[i] = 0; elsewhere
 * valid[i] = 1.  valid may be NULL. */
void jt_heading(const double *att, size_t n, double vertical,
                double *heading, unsigned char *valid);

/* --- recording configurations (partial suits) ------------------------ */

/* Project segments measured by an MVN body configuration (the `configuration`
 * attribute of the MVNX subject: "FullBody", "UpperBody", "LowerBody",
 * with or without "NoHands"; case, spaces, '_' and '-' ignored; NULL or ""
 * = full body, as in MVNX files that do not say).  avail[s] = 1 when
 * segment s is measured.  Returns 0, or -1 for an unknown configuration
 * (avail then all 0). */
int jt_config_segments(const char *configuration,
                       unsigned char avail[SK_NSEG]);

/* DOF validity from segment availability: DOF k is valid when both the
 * parent and the child segment of its joint are measured.  Returns the
 * number of valid DOFs. */
int jt_dof_valid(const unsigned char avail[SK_NSEG],
                 unsigned char valid[SK_NDOF]);

/* --- MVN's jointAngle (xsens.md 6.3) --------------------------------- */

enum jt_euler_seq { JT_ZXY = 0, JT_XZY = 1 };

/* The Xsens joint tree: for each joint its parent (connector1) and child
 * (connector2) segment, 0-based MVN indices, and MVN's anatomical sign
 * convention per component (x, y, z), from the label. */
typedef struct jt_mvn_tree {
    size_t n;
    int parent[JT_NMVN_MAX], child[JT_NMVN_MAX];
    double sign[JT_NMVN_MAX][3];
} jt_mvn_tree;

/* Index (0..22) of an MVN segment label ("RightUpperArm"), or of the
 * segment part of a connector ("RightUpperArm/jRightElbow"); -1 when
 * unknown. */
int jt_xsens_segment(const char *label);

/* MVN's sign convention of joint `label` (xsens.md 6.3 step 5): midline
 * joints negate z; jRight* negate x (knee and ball of foot: x and z);
 * jLeft* negate y (knee and ball of foot: y and z). */
void jt_mvn_signs(const char *label, double sign[3]);

/* Build the tree from n joints' labels and connector strings (as in the
 * MVNX <joints> element: "Pelvis/jL5S1").  Returns 0, or BF_EX_DATAERR
 * (too many joints, unknown segment in a connector: message names it). */
int jt_mvn_tree_init(jt_mvn_tree *tr, size_t n, const char *const *labels,
                     const char *const *connector1,
                     const char *const *connector2, bf_err *e);

/* The standard 22-joint MVN tree (xsens.md 1.7): parent/child from the
 * segment table, labels as in MVN 2018+ (j*T4Shoulder). */
void jt_mvn_tree_default(jt_mvn_tree *tr);

/* Build the tree from joint labels only (when the connectors are not at
 * hand), looking each label up in the standard tree; j*C7Shoulder (MVN
 * 4.x) is the same joint as j*T4Shoulder.  Returns 0, or BF_EX_DATAERR
 * naming an unknown label. */
int jt_mvn_tree_from_labels(jt_mvn_tree *tr, size_t n,
                            const char *const *labels, bf_err *e);

/* One frame's MVN joint angles (tr->n x 3, degrees, stored as (x, y, z)
 * like MVNX jointAngle / jointAngleXZY) from 23 file quaternions
 * (xsens.md 6.3: ISB arm offset, R = R(q'_P)^T R(q'_C), basis change
 * K R K^T, Euler decomposition, sign convention).  Requires x->has_isb. */
void jt_mvn_joint_angles(const jt_xsens *x, const jt_mvn_tree *tr,
                         const double *q, enum jt_euler_seq seq,
                         double *deg);

#endif
