/*
 * summary.h - the key numbers of one session (prefix sm_), read from its
 * file for the cohort comparison (stages/cohort.c) and the HTML report
 * (stages/report.c).  Read-only: nothing is written to the session.
 *
 * What a session contributes (NaN / empty where its group is absent):
 *   /pca         explained fraction, dominant frequency of PC1, the yaw
 *                rate's frequency, the components (45 x 45, column i =
 *                PC_(i+1)) and their DOF names
 *   /similarity  Sim_1 and the fewest components n < 45 with
 *                Sim_n >= threshold (Eq. 7)
 *   /sim         per run with a validation (yaw_rate_rms): the RMS of
 *                simulated - measured yaw rate, the RMS of the measured
 *   /freqresp    per plant: margins of the first amplitude (GM, PM and
 *                their crossovers), kp, delay, momentum, output, whether
 *                the trim settled, and which PC of the session its
 *                pattern is (|cos| >= SM_PC_MATCH)
 *   /track       per case: RMS error, delay, and the note when the delay
 *                is undefined
 *   /fit         coefficient names and values, when the group exists
 *   /xsens       the subject label and the recording's UTC start
 *                (/xsens/epoch_ms), when present
 * A run, plant or case whose name breaks the name rule of bf.h is left out
 * (counted in n_unsafe), so no caller ever handles such a name.
 * Every value read is mixed into `hash` (the dataset or attribute name,
 * its shape and bytes), so two reads of an unchanged session give the same
 * hash and a change to anything read gives another: the cohort stage's
 * up-to-date check.
 */
#ifndef BF_SUMMARY_H
#define BF_SUMMARY_H

#include <stddef.h>
#include <stdint.h>

#include "bf.h"
#include "session.h"

#define SM_PC_MATCH 0.9999 /* |cos| for "this plant's pattern is PC_i" */

typedef struct sm_plant {
    char *name;
    char *momentum;      /* "full", "rigid", or "" when not recorded */
    char *output;        /* "yaw_rate", ...; "" for tf plants */
    double gm_db, w_pc;  /* gain margin (dB) at the phase crossover, rad/s */
    double pm_deg, w_gc; /* phase margin (deg) at the gain crossover */
    double kp, delay;    /* the open loop kp G e^{-j w delay}; 1/rad, s */
    int trim_settled;    /* 1, 0, or -1 when not recorded */
    int pc;              /* 1-based PC of the session the pattern equals,
                            0 when none (modified, tf, switched) */
    int has_curve;       /* omega, gain_db and phase_deg exist */
} sm_plant;

typedef struct sm_run {
    char *name;
    double rms;          /* rad/s, simulated - measured yaw rate */
    double rms_measured; /* rad/s, of the measured yaw rate */
    int trim_settled;    /* 1, 0, -1 unknown */
} sm_run;

typedef struct sm_case {
    char *name;
    double rms_error; /* rad/s */
    double delay;     /* s */
    char *note;       /* why delay is NaN, or "" */
} sm_case;

typedef struct sm_session {
    char *path;
    char **groups;   /* top-level groups, sorted */
    size_t n_groups;
    /* /pca */
    double pc1_explained, pc1_frequency, yaw_rate_frequency; /* 1, Hz, Hz */
    double *pc;      /* 45 x 45 row-major (row = DOF), NULL when absent */
    char **dof_names;
    size_t n_dof;
    /* /similarity */
    double sim_1;    /* Sim_1, NaN when n = 1 was not flown */
    double n_needed; /* fewest n < 45 with Sim_n >= threshold, else NaN */
    double n_max;    /* largest n < 45 flown (NaN: none) */
    double sim_at_max; /* its Sim */
    int sim_1_index; /* index of n = 1 in /similarity/sim, -1 */
    int similarity_unsettled; /* flights whose trim did not settle */
    sm_run *runs;
    size_t n_runs;
    sm_plant *plants;
    size_t n_plants;
    sm_case *cases;
    size_t n_cases;
    char **fit_names;
    double *fit_values;
    char **fit_units;    /* /fit/coefficient_units, or NULL */
    size_t n_fit;
    char *subject_label; /* /xsens attribute, or NULL */
    double start_epoch_s; /* UTC Unix seconds of the first frame, or NaN */
    size_t n_unsafe;      /* runs, plants, cases left out: their names
                             break the name rule of bf.h (a file not
                             written by bodyflight) */
    uint64_t hash;
} sm_session;

/* Read the key numbers of the open session s (any stage groups may be
 * missing) into *out (zeroed first; free with sm_free).  sim_threshold:
 * the Sim_n >= threshold criterion (0.75 in the paper's reading).
 * Returns 0, or an error naming the file and dataset when a dataset that
 * exists cannot be read or has the wrong shape (BF_EX_DATAERR). */
int sm_read(ss_file *s, double sim_threshold, sm_session *out, bf_err *e);
void sm_free(sm_session *m);

/* The first validation run (the one named "recorded" when there is one),
 * the first track case, or NULL. */
const sm_run *sm_validation(const sm_session *m);
const sm_case *sm_first_case(const sm_session *m);

/* |cos| of column a of pa (45 x 45 row-major) with column b of pb, the
 * cosine of two unit patterns' directions (sign-free: a PC's sign is a
 * convention).  NaN when either is zero. */
double sm_pc_cosine(const double *pa, int a, const double *pb, int b);

/* Mix len bytes into a running hash (xxh3 of the previous hash and the
 * bytes' hash). */
uint64_t sm_mix(uint64_t h, const void *p, size_t len);

#endif
