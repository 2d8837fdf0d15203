/* skel.c - segment tree, DOF order, frames, kinematics (see skel.h,
 * model.md sections 1, 2, 3 "zero-pose joint centres" and 6). */
#include "skel.h"

#include <fnmatch.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bf.h"
#include "quat.h"

static const char *const seg_names[SK_NSEG] = {
    "pelvis", "abdomen", "thorax", "head",
    "r_upperarm", "r_forearm", "r_hand",
    "l_upperarm", "l_forearm", "l_hand",
    "r_thigh", "r_shank", "r_foot",
    "l_thigh", "l_shank", "l_foot"};

static const char *const joint_names[SK_NJOINT] = {
    "Lumbar", "Thorax", "Neck",
    "RightShoulder", "RightElbow", "RightWrist",
    "LeftShoulder", "LeftElbow", "LeftWrist",
    "RightHip", "RightKnee", "RightAnkle",
    "LeftHip", "LeftKnee", "LeftAnkle"};

static const char *const dof_names[SK_NDOF] = {
#define J(n) n ".phi", n ".theta", n ".psi"
    J("Lumbar"), J("Thorax"), J("Neck"),
    J("RightShoulder"), J("RightElbow"), J("RightWrist"),
    J("LeftShoulder"), J("LeftElbow"), J("LeftWrist"),
    J("RightHip"), J("RightKnee"), J("RightAnkle"),
    J("LeftHip"), J("LeftKnee"), J("LeftAnkle")
#undef J
};

static const int parent_of[SK_NSEG] = {
    -1, SK_PELVIS, SK_ABDOMEN, SK_THORAX,
    SK_THORAX, SK_R_UPPERARM, SK_R_FOREARM,
    SK_THORAX, SK_L_UPPERARM, SK_L_FOREARM,
    SK_PELVIS, SK_R_THIGH, SK_R_SHANK,
    SK_PELVIS, SK_L_THIGH, SK_L_SHANK};

/* Mirror partner of each joint (model.md 6). */
static const int mirror_joint[SK_NJOINT] = {
    SK_LUMBAR, SK_THORAX_J, SK_NECK,
    SK_L_SHOULDER, SK_L_ELBOW, SK_L_WRIST,
    SK_R_SHOULDER, SK_R_ELBOW, SK_R_WRIST,
    SK_L_HIP, SK_L_KNEE, SK_L_ANKLE,
    SK_R_HIP, SK_R_KNEE, SK_R_ANKLE};

/* Zero-pose proximal joint centres in B at 1.80 m (model.md 3):
 * X right, Y forward, Z up, origin at the hip-joint midpoint. */
static const double joint0[SK_NSEG][3] = {
    {0, 0, 0},          {0, 0, 0.151},       {0, 0, 0.374},
    {0, 0, 0.624},      {0.18, 0, 0.594},    {0.471, 0, 0.594},
    {0.749, 0, 0.594},  {-0.18, 0, 0.594},   {-0.471, 0, 0.594},
    {-0.749, 0, 0.594}, {0.09, 0, 0},        {0.09, 0, -0.437},
    {0.09, 0, -0.886},  {-0.09, 0, 0},       {-0.09, 0, -0.437},
    {-0.09, 0, -0.886}};

/* Xsens segment index (xsens.md 1.7, 0-based) of each project segment. */
static const int xsens_of[SK_NSEG] = {0, 2, 4, 6, 8, 9, 10, 12, 13, 14,
                                      15, 16, 17, 19, 20, 21};

static const char *const xsens_labels[SK_NXSENS] = {
    "Pelvis", "L5", "L3", "T12", "T8", "Neck", "Head",
    "RightShoulder", "RightUpperArm", "RightForeArm", "RightHand",
    "LeftShoulder", "LeftUpperArm", "LeftForeArm", "LeftHand",
    "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToe",
    "LeftUpperLeg", "LeftLowerLeg", "LeftFoot", "LeftToe"};

const char *sk_segment_name(int seg)
{
    return seg >= 0 && seg < SK_NSEG ? seg_names[seg] : "?";
}

const char *sk_joint_name(int joint)
{
    return joint >= 0 && joint < SK_NJOINT ? joint_names[joint] : "?";
}

const char *const *sk_dof_names(void) { return dof_names; }

const char *sk_dof_name(int dof)
{
    return dof >= 0 && dof < SK_NDOF ? dof_names[dof] : "?";
}

int sk_dof_index(const char *name)
{
    for (int k = 0; k < SK_NDOF; k++)
        if (strcmp(name, dof_names[k]) == 0)
            return k;
    return -1;
}

int sk_glob_match(const char *glob, const char *name)
{
    return fnmatch(glob, name, 0) == 0;
}

/* Rewrite the paper's joint names to the project's (Abdomen -> Lumbar,
 * Head -> Neck) and a bare joint name to "Joint.*". */
static void canonical_selector(const char *in, char *out, size_t n)
{
    static const char *const alias[][2] = {{"Abdomen", "Lumbar"},
                                           {"Head", "Neck"}};
    const char *rest = in, *pre = "";
    for (size_t i = 0; i < BF_LEN(alias); i++) {
        size_t l = strlen(alias[i][0]);
        if (strncmp(in, alias[i][0], l) == 0 &&
            (in[l] == '\0' || in[l] == '.')) {
            pre = alias[i][1];
            rest = in + l;
            break;
        }
    }
    snprintf(out, n, "%s%s%s", pre, rest, strchr(in, '.') ? "" : ".*");
}

int sk_dof_select(const char *selector, unsigned char sel[SK_NDOF])
{
    char c[256];
    int count = 0;
    canonical_selector(selector, c, sizeof c);
    for (int k = 0; k < SK_NDOF; k++)
        if (sk_glob_match(c, dof_names[k])) {
            sel[k] = 1;
            count++;
        }
    return count;
}

int sk_top_m(const double v[SK_NDOF], const unsigned char *cand, int m,
             unsigned char sel[SK_NDOF], int *order)
{
    int r = 0;
    memset(sel, 0, SK_NDOF);
    for (; r < m; r++) {
        int best = -1;
        for (int k = 0; k < SK_NDOF; k++) {
            if (sel[k] || (cand && !cand[k]))
                continue;
            if (best < 0 || fabs(v[k]) > fabs(v[best]))
                best = k;
        }
        if (best < 0)
            break;
        sel[best] = 1;
        if (order)
            order[r] = best;
    }
    return r;
}

int sk_parent(int seg) { return seg >= 0 && seg < SK_NSEG ? parent_of[seg] : -1; }
int sk_joint_child(int joint) { return joint + 1; }

/* model.md 2 table: columns X, Y, Z in global (x fwd, y left, z up). */
void sk_zero_frame(int seg, double C[9])
{
    static const double trunk[9] = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    static const double rarm[9] = {0, 1, 0, 0, 0, 1, 1, 0, 0};
    static const double larm[9] = {0, 1, 0, 0, 0, -1, -1, 0, 0};
    const double *src = trunk;
    if (seg >= SK_R_UPPERARM && seg <= SK_R_HAND)
        src = rarm;
    else if (seg >= SK_L_UPPERARM && seg <= SK_L_HAND)
        src = larm;
    memcpy(C, src, sizeof trunk);
}

void sk_euler_to_R(const double ang[3], double R[9])
{
    double Rx[9], Ry[9], Rz[9], T[9];
    qt_rx(ang[0], Rx);
    qt_ry(ang[1], Ry);
    qt_rz(ang[2], Rz);
    qt_mat_mul(Rz, Ry, T);
    qt_mat_mul(T, Rx, R);
}

void sk_R_to_euler(const double R[9], double ang[3])
{
    double s = -R[6];
    if (s > 1)
        s = 1;
    if (s < -1)
        s = -1;
    ang[1] = asin(s);
    ang[0] = atan2(R[7], R[8]);
    ang[2] = atan2(R[3], R[0]);
}

/* Zero-pose frame of seg expressed in B: Z_s = C_pelvis^T C_s. */
static void zero_in_B(int seg, double Z[9])
{
    double Cp[9], Cs[9];
    sk_zero_frame(SK_PELVIS, Cp);
    sk_zero_frame(seg, Cs);
    qt_mat_tmul(Cp, Cs, Z);
}

/* R0 of the joint moving seg: zero-pose child frame in the parent frame. */
static void zero_relative(int seg, double R0[9])
{
    double Zp[9], Zc[9];
    zero_in_B(parent_of[seg], Zp);
    zero_in_B(seg, Zc);
    qt_mat_tmul(Zp, Zc, R0);
}

void sk_forward(const double angles[SK_NDOF], double scale, sk_pose *out)
{
    qt_identity(out->R[SK_PELVIS]);
    memset(out->joint[SK_PELVIS], 0, sizeof out->joint[SK_PELVIS]);
    for (int s = 1; s < SK_NSEG; s++) {
        int p = parent_of[s];
        double R0[9], Rj[9], T[9], Zp[9], d[3], off[3];
        zero_relative(s, R0);
        sk_euler_to_R(&angles[3 * (s - 1)], Rj);
        qt_mat_mul(out->R[p], R0, T);
        qt_mat_mul(T, Rj, out->R[s]);
        /* offset parent joint -> this joint, in the parent frame */
        zero_in_B(p, Zp);
        for (int i = 0; i < 3; i++)
            d[i] = (joint0[s][i] - joint0[p][i]) * scale;
        qt_mat_tvec(Zp, d, off);
        qt_mat_vec(out->R[p], off, d);
        for (int i = 0; i < 3; i++)
            out->joint[s][i] = out->joint[p][i] + d[i];
    }
}

void sk_inverse(const double R[SK_NSEG][9], double angles[SK_NDOF])
{
    for (int s = 1; s < SK_NSEG; s++) {
        double R0[9], rel[9], Rj[9];
        zero_relative(s, R0);
        qt_mat_tmul(R[parent_of[s]], R[s], rel); /* R_parent^T R_child */
        qt_mat_tmul(R0, rel, Rj);                /* R0^T (...) */
        sk_R_to_euler(Rj, &angles[3 * (s - 1)]);
    }
}

void sk_mirror(const double in[SK_NDOF], double out[SK_NDOF])
{
    double tmp[SK_NDOF];
    for (int j = 0; j < SK_NJOINT; j++) {
        int m = mirror_joint[j];
        tmp[3 * m] = in[3 * j];
        tmp[3 * m + 1] = -in[3 * j + 1];
        tmp[3 * m + 2] = -in[3 * j + 2];
    }
    memcpy(out, tmp, sizeof tmp);
}

void sk_box_pose(double a[SK_NDOF])
{
    static const double deg[SK_NDOF] = {
        15, 0, 0,   5, 0, 0,   35, 0, 0,        /* lumbar thorax neck */
        0, 0, -90,  90, 0, 0,  0, 0, 0,         /* right arm */
        0, 0, 90,   90, 0, 0,  0, 0, 0,         /* left arm */
        -5, -25, 0, -70, 0, 0, -30, 0, 0,       /* right leg */
        -5, 25, 0,  -70, 0, 0, -30, 0, 0};      /* left leg */
    for (int k = 0; k < SK_NDOF; k++)
        a[k] = deg[k] * BF_DEG;
}

int sk_xsens_index(int seg) { return seg >= 0 && seg < SK_NSEG ? xsens_of[seg] : -1; }

const char *sk_xsens_label(int i)
{
    return i >= 0 && i < SK_NXSENS ? xsens_labels[i] : "?";
}

void sk_unwrap(double *x, size_t n, size_t stride)
{
    double offset = 0;
    for (size_t i = 1; i < n; i++) {
        double prev = x[(i - 1) * stride];
        double cur = x[i * stride] + offset;
        double d = cur - prev;
        if (d > BF_PI || d < -BF_PI) {
            double k = round(d / (2 * BF_PI));
            offset -= k * 2 * BF_PI;
            cur -= k * 2 * BF_PI;
        }
        x[i * stride] = cur;
    }
}
