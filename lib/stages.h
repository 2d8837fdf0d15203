/*
 * stages.h - the stage registry (prefix stg_): the one table of every
 * stage executable, its config section, what it reads and writes, the
 * figures plots/draw.sh draws from its output and its place in the
 * per-session pipeline.  cli.c takes the top-level config keys from it;
 * pipeline.sh and plots/draw.sh read it through `bfq stages` (one line a
 * stage, see stg_print), so adding a stage is one row here, its
 * stages/NAME.c, its schema/NAME.yaml and, if it has figures, a draw_NAME
 * function in plots/draw.sh.
 */
#ifndef BF_STAGES_H
#define BF_STAGES_H

#include <stdio.h>

/* How a stage is run. */
typedef enum stg_kind {
    STG_SESSION, /* SESSION.h5 (or RECORDING SESSION.h5): pipeline.sh runs
                    it on each session when `order` > 0 */
    STG_RECORDING, /* writes the recording a session config's section
                      describes (synth, before the stages) */
    STG_TOOL,      /* run by hand on a session (export) */
    STG_COHORT     /* many sessions into a folder; its own config file */
} stg_kind;

typedef struct stg_stage {
    const char *name;    /* the executable, "pca" */
    const char *section; /* its config section (top-level key) */
    stg_kind kind;
    int order;           /* place in the per-session pipeline, 1 = first;
                            0 = not a per-session pipeline stage */
    const char *reads;   /* session groups it reads, space-separated
                            ("recording" = the RECORDING argument), "" none */
    const char *writes;  /* the group (or file) it writes */
    const char *figures; /* the group plots/draw.sh draws figures of
                            (draw_<figures>), NULL = none */
} stg_stage;

/* The table, in pipeline order first (order 1, 2, ...), then the stages
 * outside it; *n gets the number of rows.  Static storage. */
const stg_stage *stg_all(size_t *n);

/* The row of stage `name`, or NULL. */
const stg_stage *stg_find(const char *name);

/* Top-level keys of a session config that are not stage sections (shared
 * settings and the sections pipeline.sh reads); *n gets the count. */
const char *const *stg_shared_keys(size_t *n);

/* Print the table for scripts: one line a stage, in table order, fields
 * separated by one tab, "-" for an empty field:
 *   NAME SECTION KIND ORDER READS WRITES FIGURES
 * KIND is session, recording, tool or cohort; READS is space-separated.
 * Every field is a plain word (letters, digits, '_', space in READS), so
 * `while IFS=$'\t' read -r name section kind order reads writes figures`
 * reads it as data.  Returns 0, or -1 when writing to f failed. */
int stg_print(FILE *f);

#endif
