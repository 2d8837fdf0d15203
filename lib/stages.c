/* stages.c - the stage registry (see stages.h). */
#include "stages.h"

#include <string.h>

#include "bf.h"

/* Pipeline order is data flow order: xsens2h5 imports, euler converts,
 * fit calibrates the aerodynamics the later stages may fly, pca finds the
 * patterns, then the stages that fly or compare them. */
static const stg_stage table[] = {
    {"xsens2h5", "xsens2h5", STG_SESSION, 1, "recording", "xsens", NULL},
    {"euler", "euler", STG_SESSION, 2, "xsens", "euler", NULL},
    {"fit", "fit", STG_SESSION, 3, "euler xsens", "fit", "fit"},
    {"pca", "pca", STG_SESSION, 4, "euler", "pca", "pca"},
    {"sim", "sim", STG_SESSION, 5, "pca euler fit", "sim", "sim"},
    {"similarity", "similarity", STG_SESSION, 6, "pca fit", "similarity",
     "similarity"},
    {"dofrank", "dofrank", STG_SESSION, 7, "pca fit", "dofrank", "dofrank"},
    {"freqresp", "freqresp", STG_SESSION, 8, "pca euler fit", "freqresp",
     "freqresp"},
    {"track", "track", STG_SESSION, 9, "pca euler fit", "track", "track"},
    {"synth", "synth", STG_RECORDING, 0, "", "recording", NULL},
    {"export", "export", STG_TOOL, 0, "xsens euler", "export", NULL},
    {"cohort", "cohort", STG_COHORT, 0, "pca sim freqresp track fit",
     "cohort", "cohort"},
};

static const char *const shared_keys[] = {"name", "recording", "subject",
                                          "session", "plots", "pipeline"};

const stg_stage *stg_all(size_t *n)
{
    *n = BF_LEN(table);
    return table;
}

const stg_stage *stg_find(const char *name)
{
    for (size_t i = 0; i < BF_LEN(table); i++)
        if (strcmp(table[i].name, name) == 0)
            return &table[i];
    return NULL;
}

const char *const *stg_shared_keys(size_t *n)
{
    *n = BF_LEN(shared_keys);
    return shared_keys;
}

static const char *field(const char *s)
{
    return s && *s ? s : "-";
}

int stg_print(FILE *f)
{
    static const char *const kinds[] = {"session", "recording", "tool",
                                        "cohort"};
    for (size_t i = 0; i < BF_LEN(table); i++) {
        const stg_stage *t = &table[i];
        if (fprintf(f, "%s\t%s\t%s\t%d\t%s\t%s\t%s\n", t->name,
                    field(t->section), kinds[t->kind], t->order,
                    field(t->reads), field(t->writes),
                    field(t->figures)) < 0)
            return -1;
    }
    return fflush(f) ? -1 : 0;
}
