/*
 * skel.h - the skydiver skeleton (prefix sk_): the single source of the
 * segment tree, the 45 DOFs and their order, the frame and Euler
 * conventions of model.md sections 1-2, forward and inverse kinematics, the
 * mirror rule (model.md 6) and the Xsens 23 -> 16 segment mapping.
 *
 * Every other module (import, euler, body, dynamics, synthetic data) takes
 * these conventions from here and nowhere else.
 *
 * Frames: each segment frame has X lateral, Y anterior, Z longitudinal
 * (model.md 2).  B = pelvis frame.  In the zero pose (all angles 0, the
 * Xsens `identity` pose) the segment frames seen from the global frame
 * (x forward, y left, z up) are the columns of sk_zero_frame().
 * Joint rotation: R_joint = R0^T R_parent^T R_child, R0 the zero-pose
 * relative rotation, and R_joint = Rz(psi) Ry(theta) Rx(phi).
 */
#ifndef BF_SKEL_H
#define BF_SKEL_H

#include <stddef.h>

enum { SK_NSEG = 16, SK_NJOINT = 15, SK_NDOF = 45, SK_NXSENS = 23 };

/* Segments; joint j (0..14) moves segment j + 1 relative to its parent. */
enum sk_segment {
    SK_PELVIS, SK_ABDOMEN, SK_THORAX, SK_HEAD,
    SK_R_UPPERARM, SK_R_FOREARM, SK_R_HAND,
    SK_L_UPPERARM, SK_L_FOREARM, SK_L_HAND,
    SK_R_THIGH, SK_R_SHANK, SK_R_FOOT,
    SK_L_THIGH, SK_L_SHANK, SK_L_FOOT
};

/* Joints in canonical order (model.md 1). DOF k = 3*joint + angle, angle
 * 0 = phi (about X), 1 = theta (about Y), 2 = psi (about Z). */
enum sk_joint {
    SK_LUMBAR, SK_THORAX_J, SK_NECK,
    SK_R_SHOULDER, SK_R_ELBOW, SK_R_WRIST,
    SK_L_SHOULDER, SK_L_ELBOW, SK_L_WRIST,
    SK_R_HIP, SK_R_KNEE, SK_R_ANKLE,
    SK_L_HIP, SK_L_KNEE, SK_L_ANKLE
};

/* Names: "pelvis".."l_foot"; "Lumbar".."LeftAnkle"; "Lumbar.phi".. */
const char *sk_segment_name(int seg);
const char *sk_joint_name(int joint);
const char *sk_dof_name(int dof);
/* All SK_NDOF DOF labels in canonical order (static storage): what
 * dof_names datasets hold and did-you-mean suggestions search. */
const char *const *sk_dof_names(void);
/* DOF index of a label such as "RightElbow.phi"; -1 when unknown. */
int sk_dof_index(const char *name);
/* --- DOF selectors: the one grammar of every key that selects DOFs
 * (pose masks and edits, pca.weights / pca.exclude, dofrank engage /
 * exclude) ------------------------------------------------------------ */

/* fnmatch(3) glob of a DOF label ('*' any run, '?' one character,
 * [...] a set): 1 if name matches. */
int sk_glob_match(const char *glob, const char *name);
/* Mark the DOFs a selector names: an exact label ("RightElbow.phi"), a
 * glob ("*Hip.*"), or a joint name meaning its three DOFs ("RightHip").
 * The paper's joint names "Abdomen" (= Lumbar) and "Head" (= Neck) are
 * accepted as aliases, alone or before ".phi" etc.  Sets sel[k] = 1 for
 * the matches (others untouched); returns the number matched (0: the
 * caller reports the selector and its key, with SK_DOF_SELECTOR_HELP). */
int sk_dof_select(const char *selector, unsigned char sel[SK_NDOF]);
/* What a selector may be, for "matches no DOF" messages. */
#define SK_DOF_SELECTOR_HELP                                                \
    "DOFs are <Joint>.<phi|theta|psi>, e.g. RightElbow.phi; joints Lumbar " \
    "(or Abdomen), Thorax, Neck (or Head), Right/Left Shoulder, Elbow, "    \
    "Wrist, Hip, Knee, Ankle; a joint name means its three DOFs; globs "    \
    "such as *Hip.* allowed"
/* Eq. 8: sel[k] = 1 for the m entries of v with the largest |v[k]| among
 * the candidates (cand[k] != 0; NULL = all), ties to the lower index;
 * every other sel[k] = 0.  order (NULL or SK_NDOF ints) receives the
 * selected DOFs by rank (order[r] = the r-th largest, r < m); returns
 * the number selected (min(m, candidates)). */
int sk_top_m(const double v[SK_NDOF], const unsigned char *cand, int m,
             unsigned char sel[SK_NDOF], int *order);

/* Parent segment of seg; -1 for the pelvis. */
int sk_parent(int seg);
/* Segment moved by joint j (= j + 1); joint moving segment s (= s - 1). */
int sk_joint_child(int joint);

/* Zero-pose frame of seg in the global frame: C's columns are the
 * segment's X, Y, Z axes (model.md 2 table).  Row-major 3x3. */
void sk_zero_frame(int seg, double C[9]);

/* Euler (phi, theta, psi) -> R = Rz(psi) Ry(theta) Rx(phi), and back with
 * theta = -asin(R31), phi = atan2(R32, R33), psi = atan2(R21, R11). */
void sk_euler_to_R(const double ang[3], double R[9]);
void sk_R_to_euler(const double R[9], double ang[3]);

/* A posed skeleton, everything in B (pelvis frame), metres. */
typedef struct sk_pose {
    double R[SK_NSEG][9];     /* segment frame -> B */
    double joint[SK_NSEG][3]; /* proximal joint centre of each segment in B
                                 (pelvis: origin = hip-joint midpoint) */
} sk_pose;

/* Forward kinematics: 45 angles (rad, canonical order) -> segment frames
 * and joint centres in B.  scale = stature / 1.80 m multiplies the
 * zero-pose joint offsets of model.md 3. */
void sk_forward(const double angles[SK_NDOF], double scale, sk_pose *out);

/* Inverse kinematics: segment frames (project convention, any common
 * reference frame: R[s] maps segment s to that frame) -> 45 angles (rad).
 * Exact inverse of sk_forward away from theta = +-90 deg. */
void sk_inverse(const double R[SK_NSEG][9], double angles[SK_NDOF]);

/* Mirror rule (model.md 6): swap Right/Left joints and map
 * (phi, theta, psi) -> (phi, -theta, -psi) on every joint.  out may alias
 * in. */
void sk_mirror(const double in[SK_NDOF], double out[SK_NDOF]);

/* Default belly-to-earth box pose (model.md 6), rad. */
void sk_box_pose(double angles[SK_NDOF]);

/* Xsens: index (0..22, MVNX segment order of xsens.md 1.7) of the MVN
 * segment mapped to seg (model.md 1); label of Xsens segment i. */
int sk_xsens_index(int seg);
const char *sk_xsens_label(int i);

/* Angle unwrapping in time: x[i*stride] for i < n, in place, removing
 * jumps larger than pi. */
void sk_unwrap(double *x, size_t n, size_t stride);

#endif
