/*
 * stickfig - joint positions of a movement component for the animated
 * stick figure (plots/stickfig.gp; the paper's online-resource
 * animations).
 *
 *   stickfig SESSION PC A F FRAMES > figure.dat
 *   stickfig --pose SESSION DATASET... > poses.dat
 *
 * Poses Eq. 4, pose(t) = N_pose + A sin(2 pi F t) PC_i, with N_pose =
 * /pca/neutral_pose and PC_i = column PC (1-based) of /pca/pc, at FRAMES
 * instants t_k = k / (F FRAMES), k = 0..FRAMES-1 (one period, so the
 * animation loops), A in rad, F in Hz.  Each pose goes through sk_forward
 * (1.80 m subject) and is printed as 3-D line segments in metres, in a
 * belly-to-earth display frame fixed to the pelvis: x = B's X (to the
 * skydiver's right), y = B's Z (toward the head), z = -B's Y (up, the
 * back, when flying belly-to-earth).  Per frame: the 15 bones (parent
 * joint centre -> child joint centre; the upper arms from the neck base,
 * i.e. the shoulder girdle) and 5 extremities (top of the head,
 * hands, feet: model.md 3 lengths along each segment's own axes), one
 * line "x1 y1 z1 x2 y2 z2" per segment (plot `with vectors`: a blank-line
 * separated form would be read by splot as a grid and cross-linked),
 * frames separated by two blank lines (gnuplot's `index`).  A comment line before each frame gives
 * k, t (s) and the pattern angle (rad).
 *
 * --pose prints one frame per DATASET instead: each a stored pose of 45
 * joint angles (rad), e.g. /pca/neutral_pose and a freqresp plant's
 * /freqresp/<plant>/neutral_pose (the paper's Fig. 8: a neutral pose and
 * its modification); the comment line names the dataset.
 * Exit codes as the stages: 64 usage, 65 bad data, 66 missing input.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bf.h"
#include "session.h"
#include "skel.h"

static int usage(void)
{
    fputs("usage: stickfig SESSION PC A F FRAMES\n"
          "       stickfig --pose SESSION DATASET...\n"
          "  PC      movement component, 1..45 (column of /pca/pc)\n"
          "  A       amplitude of the pattern angle (rad)\n"
          "  F       frequency (Hz, > 0); FRAMES instants cover one period\n"
          "  FRAMES  number of frames, 1..10000\n"
          "  DATASET a stored pose: 45 joint angles (rad), one frame each\n",
          stderr);
    return BF_EX_USAGE;
}

static int parse_num(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return errno || end == s || *end || !isfinite(*v) ? -1 : 0;
}

/* One segment a -> b of B as a line "x1 y1 z1 x2 y2 z2" of the display
 * frame: (X, Y, Z) -> (X, Z, -Y). */
static void put_segment(const double a[3], const double b[3])
{
    printf("%.5f %.5f %.5f %.5f %.5f %.5f\n", a[0], a[2], -a[1], b[0], b[2],
           -b[1]);
}

/* Point at offset d (segment frame) from joint centre of seg, in B. */
static void along(const sk_pose *ps, int seg, const double d[3], double out[3])
{
    const double *R = ps->R[seg];
    for (int i = 0; i < 3; i++)
        out[i] = ps->joint[seg][i] + R[3 * i] * d[0] + R[3 * i + 1] * d[1] +
                 R[3 * i + 2] * d[2];
}

/* One frame: 15 bones and the 5 extremities. */
static void put_pose(const sk_pose *ps)
{
    /* model.md 3: head 0.251 m up from the neck; hand 0.19 m and foot
     * (0, 0.26, -0.07) m (ventral, down) from the wrist / ankle. */
    static const double head[3] = {0, 0, 0.251}, hand[3] = {0, 0, -0.19},
                        foot[3] = {0, 0.26, -0.07};
    static const struct { int seg; const double *d; } ends[] = {
        {SK_HEAD, head}, {SK_R_HAND, hand}, {SK_L_HAND, hand},
        {SK_R_FOOT, foot}, {SK_L_FOOT, foot}};
    /* the arms hang from the neck base (the shoulder girdle: both points
     * are fixed in the thorax), the rest from the parent's joint centre */
    for (int s = 1; s < SK_NSEG; s++) {
        int from = s == SK_R_UPPERARM || s == SK_L_UPPERARM ? SK_HEAD : sk_parent(s);
        put_segment(ps->joint[from], ps->joint[s]);
    }
    for (size_t i = 0; i < sizeof ends / sizeof ends[0]; i++) {
        double p[3];
        along(ps, ends[i].seg, ends[i].d, p);
        put_segment(ps->joint[ends[i].seg], p);
    }
}

/* The end of a run: on success stdout must have been written whole;
 * any error is printed.  Returns the exit code. */
static int finish(int rc, bf_err *e)
{
    if (!rc && (fflush(stdout) != 0 || ferror(stdout)))
        rc = bf_fail(e, BF_EX_IOERR, "cannot write the output (standard output)");
    if (e->code)
        fprintf(stderr, "stickfig: %s\n", e->msg);
    return rc;
}

/* --pose: one frame per stored pose. */
static int main_pose(int argc, char **argv)
{
    bf_err e;
    ss_file *s = NULL;
    double *ang = NULL;
    size_t r, c;
    int rc;
    bf_err_clear(&e);
    if ((rc = ss_open_read(argv[2], &s, &e)) != 0)
        goto done;
    for (int k = 3; k < argc; k++) {
        sk_pose ps;
        free(ang);
        ang = NULL;
        if ((rc = ss_read_matrix_finite(s, argv[k], SK_NDOF, 1, &r, &c, &ang,
                                        &e)))
            goto done;
        sk_forward(ang, 1.0, &ps);
        printf("%s# frame %d pose %s; display frame x right, y head, z "
               "back (m)\n", k > 3 ? "\n\n" : "", k - 3, argv[k]);
        put_pose(&ps);
    }
done:
    rc = finish(rc, &e);
    free(ang);
    ss_close(s);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "--pose") == 0)
        return argc >= 4 ? main_pose(argc, argv) : usage();
    bf_err e;
    ss_file *s = NULL;
    double *neutral = NULL, *pc = NULL;
    double pcv, A, F, frames;
    size_t r, c;
    int rc;
    bf_err_clear(&e);
    if (argc != 6 || parse_num(argv[2], &pcv) || parse_num(argv[3], &A) ||
        parse_num(argv[4], &F) || parse_num(argv[5], &frames))
        return usage();
    if (pcv != floor(pcv) || pcv < 1 || pcv > SK_NDOF || !(F > 0) ||
        frames != floor(frames) || frames < 1 || frames > 10000) {
        fprintf(stderr, "stickfig: PC must be 1..45, F > 0, FRAMES 1..10000\n");
        return BF_EX_USAGE;
    }
    int i = (int)pcv - 1;
    long nf = (long)frames;
    if ((rc = ss_open_read(argv[1], &s, &e)) != 0 ||
        (rc = ss_read_matrix_finite(s, "/pca/neutral_pose", SK_NDOF, 1, &r,
                                    &c, &neutral, &e)) != 0 ||
        (rc = ss_read_matrix_finite(s, "/pca/pc", SK_NDOF, SK_NDOF, &r, &c,
                                    &pc, &e)) != 0)
        goto done;
    printf("# stickfig %s: pose = N_pose + %g sin(2 pi %g t) PC%d "
           "(Eq. 4); display frame x right, y head, z back (m)\n",
           argv[1], A, F, i + 1);
    for (long k = 0; k < nf; k++) {
        double t = (double)k / (F * (double)nf);
        double alpha = A * sin(2 * M_PI * F * t), ang[SK_NDOF];
        sk_pose ps;
        for (int d = 0; d < SK_NDOF; d++)
            ang[d] = neutral[d] + alpha * pc[d * SK_NDOF + i];
        sk_forward(ang, 1.0, &ps);
        printf("%s# frame %ld t %.6f alpha %.6f\n", k ? "\n\n" : "", k, t, alpha);
        put_pose(&ps);
    }
done:
    rc = finish(rc, &e);
    free(neutral);
    free(pc);
    ss_close(s);
    return rc;
}
