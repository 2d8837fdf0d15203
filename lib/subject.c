/* subject.c - the subject of a stage run (see subject.h). */
#include "subject.h"

#include <stdlib.h>

#include "config.h"

int subj_load(cli_stage *st, body_model *out)
{
    bf_err *e = &st->err;
    const char *path = NULL;
    cfg_doc *d = NULL;
    if (cfg_path(cfg_root(st->config), "subject", NULL,
                 "subject file (configs/subjects/); absent = the default "
                 "subject", &path, e))
        return e->code;
    if (!path) {
        body_default(out);
        return 0;
    }
    int rc = cfg_load(path, &d, e);
    if (!rc)
        rc = body_from_config(cfg_root(d), out, e);
    if (!rc)
        rc = cfg_finish(cfg_root(d), e);
    if (!rc) {
        char *y = cfg_emit(cfg_root(d), 0);
        cli_hash_text(st, y);
        free(y);
    }
    cfg_free(d);
    if (rc)
        bf_context(e, "subject: ");
    return rc;
}
