/* posecfg.c - YAML -> pose specs -> bound programs (see posecfg.h; paper
 * Eq. 3, 4, 5, 8, 10, 11, 17, 18 and Section 4.3; YAML forms documented in
 * configs/README.md). */
#include "posecfg.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------- */
/* Locations and messages                                                 */

/* Where a node was written, kept from parse time for bind-time errors. */
typedef struct where_t {
    char loc[256]; /* FILE:LINE:COL */
    char key[256]; /* dotted config key */
} where_t;

static void where_set(where_t *w, cfg_sec *s, const char *key)
{
    const char *name = cfg_name(s), *loc = cfg_where(s, key);
    snprintf(w->loc, sizeof w->loc, "%s", loc ? loc : "?");
    if (key && name && *name)
        snprintf(w->key, sizeof w->key, "%s.%s", name, key);
    else
        snprintf(w->key, sizeof w->key, "%s", key ? key : name ? name : "");
}

static int fail_at(bf_err *e, int code, const where_t *w, const char *fmt,
                   ...) __attribute__((format(printf, 4, 5)));
static int fail_at(bf_err *e, int code, const where_t *w, const char *fmt,
                   ...)
{
    char msg[1536];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return bf_fail(e, code, "%s: %s: %s", w->loc, w->key, msg);
}

static int fail_key(bf_err *e, cfg_sec *s, const char *key, const char *fmt,
                    ...) __attribute__((format(printf, 4, 5)));
static int fail_key(bf_err *e, cfg_sec *s, const char *key, const char *fmt,
                    ...)
{
    where_t w;
    char msg[1536];
    va_list ap;
    where_set(&w, s, key);
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return bf_fail(e, BF_EX_USAGE, "%s: %s: %s", w.loc, w.key, msg);
}

static const char *src_name(const pose_env *env)
{
    return pose_env_name(env);
}

/* Ranges of the numbers of pose programs (design.md "Pose programs"):
 * physically sensible, and finite so that no signal evaluates to NaN. */
#define POSE_ANGLE_MAX 100.0   /* rad: amplitudes of pattern angles */
#define POSE_FREQ_MAX 1000.0   /* Hz: signal frequencies, low-pass cutoffs */
#define POSE_TIME_MAX 86400.0  /* s: times, durations, rise times */
#define POSE_PHASE_MAX 1e6     /* rad */
#define POSE_GAIN_MAX 1000.0   /* factors: weights, gains, scale edits */

/* A required number: absent is an error naming the key. */
static int req_double(cfg_sec *s, const char *key, double min, double max,
                      const char *doc, double *out, bf_err *e)
{
    enum cfg_kind k = cfg_kind(s, key);
    if (k == CFG_ABSENT || k == CFG_NULL)
        return fail_key(e, s, NULL, "missing key '%s' (%s)", key, doc);
    return cfg_double(s, key, 0, min, max, doc, out, e);
}

static int req_double_gt(cfg_sec *s, const char *key, double min_excl,
                         double max, const char *doc, double *out, bf_err *e)
{
    enum cfg_kind k = cfg_kind(s, key);
    if (k == CFG_ABSENT || k == CFG_NULL)
        return fail_key(e, s, NULL, "missing key '%s' (%s)", key, doc);
    return cfg_double_gt(s, key, 0, min_excl, max, doc, out, e);
}

/* A required mapping under key: absent or not a mapping is an error that
 * shows an example ("a pattern such as {pc: 1}").  *out = the section. */
static int req_map(cfg_sec *s, const char *key, const char *what,
                   const char *example, const char *also, const char *doc,
                   cfg_sec **out, bf_err *e)
{
    enum cfg_kind k = cfg_kind(s, key);
    if (k == CFG_ABSENT)
        return fail_key(e, s, NULL, "missing key '%s' (a %s such as %s)", key,
                        what, example);
    if (k != CFG_MAP)
        return fail_key(e, s, key, "expected a %s mapping such as %s%s", what,
                        example, also);
    *out = cfg_sub(s, key, doc);
    return 0;
}

static int in_list(const char *word, const char *const *list)
{
    for (size_t i = 0; list[i]; i++)
        if (strcmp(word, list[i]) == 0)
            return (int)i;
    return -1;
}

/* The mapping node must hold exactly one of forms[]; *which = its index.
 * Keys in neither forms nor others are left for cfg_finish, except that
 * with no form at all the closest unknown key gets a did-you-mean. */
static int one_form(cfg_sec *node, const char *what, const char *const *forms,
                    const char *const *others, int *which, bf_err *e)
{
    int n = cfg_map_size(node, e);
    if (n < 0 || e->code)
        return e->code ? e->code : BF_EX_USAGE;
    int found = -1;
    const char *unknown = NULL;
    size_t nforms = 0;
    char list[512] = "";
    while (forms[nforms])
        nforms++;
    for (size_t i = 0; i < nforms; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s",
                 i ? ", " : "", forms[i]);
    for (int i = 0; i < n; i++) {
        const char *k = cfg_map_key(node, (size_t)i);
        int f = in_list(k, forms);
        if (f >= 0) {
            if (found >= 0)
                return fail_key(e, node, k,
                                "give only one of %s in a %s; got both '%s' "
                                "and '%s'", list, what, forms[found], k);
            found = f;
        } else if (!others || in_list(k, others) < 0) {
            if (!unknown)
                unknown = k;
        }
    }
    if (found < 0) {
        const char *sug = unknown ? cfg_closest(unknown, forms, nforms) : NULL;
        if (unknown && sug)
            return fail_key(e, node, unknown,
                            "unknown %s form '%s'; did you mean '%s'? "
                            "(forms: %s)", what, unknown, sug, list);
        return fail_key(e, node, unknown, "a %s needs one of: %s", what,
                        list);
    }
    *which = found;
    return 0;
}

/* ---------------------------------------------------------------------- */
/* DOF selection                                                          */

/* Closest DOF label to word, or NULL. */
static const char *closest_dof(const char *word)
{
    return cfg_closest(word, sk_dof_names(), SK_NDOF);
}

int pose_select_dofs(cfg_sec *s, const char *key, const char *selector,
                     unsigned char sel[SK_NDOF], bf_err *e)
{
    if (sk_dof_select(selector, sel) > 0)
        return 0;
    const char *sug = closest_dof(selector);
    if (sug)
        return fail_key(e, s, key, "no DOF matches '%s'; did you mean '%s'?",
                        selector, sug);
    return fail_key(e, s, key, "no DOF matches '%s' (%s)", selector,
                    SK_DOF_SELECTOR_HELP);
}

/* Read a mapping {DOF label: degrees} into v (rad). */
static int read_dof_values(cfg_sec *m, double v[SK_NDOF], bf_err *e)
{
    int n = cfg_map_size(m, e);
    if (e->code)
        return e->code;
    memset(v, 0, SK_NDOF * sizeof *v);
    for (int i = 0; i < n; i++) {
        const char *k = cfg_map_key(m, (size_t)i);
        int d = pose_dof_index(k);
        if (d < 0) {
            const char *sug = closest_dof(k);
            if (sug)
                return fail_key(e, m, k, "unknown DOF '%s'; did you mean "
                                "'%s'?", k, sug);
            return fail_key(e, m, k, "unknown DOF '%s' (expected "
                            "<Joint>.<phi|theta|psi>, e.g. RightHip.phi)", k);
        }
        double deg;
        if (cfg_double(m, k, 0, -360, 360, "degrees per rad of signal", &deg,
                       e))
            return e->code;
        v[d] = deg * BF_DEG;
    }
    return 0;
}

/* ---------------------------------------------------------------------- */
/* Edits                                                                  */

enum edit_op { ED_SET, ED_ADD, ED_SCALE };
typedef struct pose_edit {
    unsigned char sel[SK_NDOF];
    enum edit_op op;
    double value; /* rad (set, add) or factor (scale) */
} pose_edit;

/* Parse the list of edits under key ({dof, set | add | scale}); `unit`
 * names what set/add values are, in degrees, for the docs. */
static int parse_edits(cfg_sec *s, const char *key, const char *unit,
                       pose_edit **out, size_t *n_out, bf_err *e)
{
    static const char *const ops[] = {"set", "add", "scale", NULL};
    static const char *const other[] = {"dof", NULL};
    *out = NULL;
    *n_out = 0;
    enum cfg_kind k = cfg_kind(s, key);
    if (k == CFG_ABSENT || k == CFG_NULL)
        return 0;
    if (k != CFG_SEQ)
        return fail_key(e, s, key, "expected a list of edits such as "
                        "[{dof: Lumbar.theta, set: 2.5}]");
    int n = cfg_seq_size(s, key, e);
    if (e->code)
        return e->code;
    pose_edit *ed = bf_calloc((size_t)(n ? n : 1), sizeof *ed);
    for (int i = 0; i < n; i++) {
        cfg_sec *it;
        const char *dof;
        int op;
        if (cfg_seq_entry(s, key, (size_t)i, &it, e))
            goto fail;
        if (cfg_kind(it, "dof") == CFG_ABSENT) {
            fail_key(e, it, NULL, "an edit needs 'dof' (a DOF name or glob)");
            goto fail;
        }
        if (cfg_string(it, "dof", NULL, "DOF name or glob to edit", &dof, e))
            goto fail;
        if (pose_select_dofs(it, "dof", dof, ed[i].sel, e))
            goto fail;
        if (one_form(it, "edit", ops, other, &op, e))
            goto fail;
        ed[i].op = (enum edit_op)op;
        if (op == ED_SCALE) {
            if (cfg_double(it, "scale", 1, -POSE_GAIN_MAX, POSE_GAIN_MAX,
                           "multiply the value by this factor", &ed[i].value,
                           e))
                goto fail;
        } else {
            double deg;
            char doc[128];
            snprintf(doc, sizeof doc, "%s the value (%s)",
                     op == ED_SET ? "set" : "add to", unit);
            if (cfg_double(it, ops[op], 0, -360, 360, doc, &deg, e))
                goto fail;
            ed[i].value = deg * BF_DEG;
        }
    }
    *out = ed;
    *n_out = (size_t)n;
    return 0;
fail:
    free(ed);
    return e->code;
}

static void apply_edits(const pose_edit *ed, size_t n, double v[SK_NDOF])
{
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < SK_NDOF; k++) {
            if (!ed[i].sel[k])
                continue;
            if (ed[i].op == ED_SET)
                v[k] = ed[i].value;
            else if (ed[i].op == ED_ADD)
                v[k] += ed[i].value;
            else
                v[k] *= ed[i].value;
        }
}

/* ---------------------------------------------------------------------- */
/* File lists (provenance)                                                */

typedef struct file_list {
    char **v;
    size_t n;
} file_list;

static void files_add(file_list *f, const char *path)
{
    char buf[4200];
    snprintf(buf, sizeof buf, "file:%s", path);
    for (size_t i = 0; i < f->n; i++)
        if (strcmp(f->v[i], buf) == 0)
            return;
    f->v = bf_realloc(f->v, (f->n + 1) * sizeof *f->v);
    f->v[f->n++] = bf_strdup(buf);
}

static void files_merge(file_list *dst, const file_list *src)
{
    for (size_t i = 0; i < src->n; i++)
        files_add(dst, src->v[i] + 5);
}

static void files_free(file_list *f)
{
    for (size_t i = 0; i < f->n; i++)
        free(f->v[i]);
    free(f->v);
    f->v = NULL;
    f->n = 0;
}

/* ---------------------------------------------------------------------- */
/* Patterns                                                               */

enum pat_base { PB_PC, PB_FILE, PB_DOFS, PB_COMBO, PB_SWITCH, PB_SYNERGY };

struct pose_pattern_spec {
    enum pat_base base;
    int pc;                       /* 1..45 */
    double vec[SK_NDOF];          /* PB_FILE, PB_DOFS (rad per rad) */
    pose_pattern_spec **items;    /* PB_COMBO */
    size_t n_items;
    pose_pattern_spec *neg, *pos; /* PB_SWITCH */
    pose_pattern_spec *syn[4];    /* PB_SYNERGY: negative base, extra,
                                     positive base, extra */
    double k;                     /* PB_SYNERGY (Eq. 18) */
    int mirror;
    int part;                     /* 0 whole, +1 symmetric, -1 antisymmetric */
    pose_edit *edits;
    size_t n_edits;
    int has_mask, top;
    unsigned char cand[SK_NDOF];  /* mask candidates (dofs/glob/all minus
                                     exclude) */
    int normalize;
    double weight;
    where_t where;                /* the pattern node */
    file_list files;
};

static const char *const pat_forms[] = {"pc", "file", "dofs", "combo",
                                        "switch", "synergy", NULL};
static const char *const pat_mods[] = {"name", "mirror", "part", "edits",
                                       "mask", "normalize", "weight", NULL};

void pose_pattern_spec_free(pose_pattern_spec *ps)
{
    if (!ps)
        return;
    for (size_t i = 0; i < ps->n_items; i++)
        pose_pattern_spec_free(ps->items[i]);
    free(ps->items);
    pose_pattern_spec_free(ps->neg);
    pose_pattern_spec_free(ps->pos);
    for (int i = 0; i < 4; i++)
        pose_pattern_spec_free(ps->syn[i]);
    free(ps->edits);
    files_free(&ps->files);
    free(ps);
}

/* Read the named pattern (dotted path of mappings, e.g. instructor.PC1)
 * from a published-patterns YAML file. */
static int read_pattern_file(cfg_sec *node, const char *path,
                             const char *name, double v[SK_NDOF], bf_err *e)
{
    cfg_doc *d = NULL;
    char buf[512], *save = NULL;
    int rc = 0;
    if (cfg_load(path, &d, e)) {
        where_t w;
        where_set(&w, node, "file");
        bf_context(e, "%s: %s: cannot read pattern file: ", w.loc, w.key);
        return e->code;
    }
    cfg_sec *sec = cfg_root(d);
    snprintf(buf, sizeof buf, "%s", name);
    for (char *part = strtok_r(buf, ".", &save); part;
         part = strtok_r(NULL, ".", &save)) {
        if (cfg_kind(sec, part) != CFG_MAP) {
            char have[512] = "";
            int n = cfg_map_size(sec, e);
            bf_err_clear(e);
            for (int i = 0; i < n && strlen(have) < 400; i++)
                snprintf(have + strlen(have), sizeof have - strlen(have),
                         "%s%s", i ? ", " : "", cfg_map_key(sec, (size_t)i));
            rc = fail_key(e, node, "name",
                          "no pattern '%s' in %s ('%s' not found; there: "
                          "%s)", name, path, part, *have ? have : "nothing");
            goto done;
        }
        sec = cfg_sub(sec, part, NULL);
    }
    rc = read_dof_values(sec, v, e);
done:
    cfg_free(d);
    return rc;
}

static int parse_mask(cfg_sec *node, pose_pattern_spec *ps, bf_err *e)
{
    enum cfg_kind k = cfg_kind(node, "mask");
    if (k == CFG_ABSENT || k == CFG_NULL)
        return 0;
    if (k != CFG_MAP)
        return fail_key(e, node, "mask", "expected a mapping such as "
                        "{dofs: [\"*Hip.*\"], top: 6}");
    cfg_sec *m = cfg_sub(node, "mask", "engage only some DOFs (Eq. 8)");
    const char *const *list;
    size_t n;
    int any = 0;
    long top;
    memset(ps->cand, 0, sizeof ps->cand);
    static const char *const keys[] = {"dofs", "glob"};
    for (size_t kk = 0; kk < 2; kk++) {
        if (cfg_kind(m, keys[kk]) == CFG_ABSENT)
            continue;
        if (cfg_strings(m, keys[kk], NULL, 0,
                        "DOF names, joint names or globs to engage", &list,
                        &n, e))
            return e->code;
        for (size_t i = 0; i < n; i++)
            if (pose_select_dofs(m, keys[kk], list[i], ps->cand, e))
                return e->code;
        any = 1;
    }
    if (!any)
        memset(ps->cand, 1, sizeof ps->cand);
    if (cfg_kind(m, "exclude") != CFG_ABSENT) {
        unsigned char ex[SK_NDOF] = {0};
        if (cfg_strings(m, "exclude", NULL, 0, "DOFs never engaged", &list,
                        &n, e))
            return e->code;
        for (size_t i = 0; i < n; i++)
            if (pose_select_dofs(m, "exclude", list[i], ex, e))
                return e->code;
        for (int d = 0; d < SK_NDOF; d++)
            if (ex[d])
                ps->cand[d] = 0;
        any = 1;
    }
    if (cfg_int(m, "top", 0, 0, SK_NDOF,
                "engage the m DOFs of largest |value| (0 = all selected)",
                &top, e))
        return e->code;
    if (!any && top == 0)
        return fail_key(e, node, "mask", "a mask needs dofs, glob, exclude "
                        "or top");
    ps->has_mask = 1;
    ps->top = (int)top;
    return 0;
}

static int parse_pattern_node(cfg_sec *node, int allow_switch,
                              pose_pattern_spec **out, bf_err *e);

/* The Eq. 18 synergy mapping under key of s into ps (base PB_SYNERGY). */
static int parse_synergy(cfg_sec *s, const char *key, pose_pattern_spec *ps,
                         bf_err *e)
{
    static const char *const side[2] = {"negative", "positive"};
    where_set(&ps->where, s, key);
    if (cfg_kind(s, key) != CFG_MAP)
        return fail_key(e, s, key, "expected {k: 0.8, negative: {base: "
                        "PATTERN, extra: PATTERN}, positive: {...}}");
    cfg_sec *sy = cfg_sub(s, key,
                          "Eq. 18: |alpha| (neg.base - k neg.extra) when "
                          "alpha < 0, alpha (pos.base - k pos.extra) "
                          "otherwise");
    if (cfg_double(sy, "k", 0.8, -100, 100,
                   "weight of the extra patterns", &ps->k, e))
        return e->code;
    for (int i = 0; i < 2; i++) {
        cfg_sec *ss = cfg_sub(sy, side[i], i ? "used when alpha >= 0 "
                                               "(e.g. base PC3, extra PC6)"
                                             : "used with |alpha| when alpha "
                                               "< 0 (e.g. base PC2, extra "
                                               "PC4)");
        if (cfg_kind(sy, side[i]) != CFG_MAP)
            return fail_key(e, sy, side[i], "expected {base: PATTERN, extra: "
                            "PATTERN}");
        if (pose_pattern_spec_parse(ss, "base", &ps->syn[2 * i], e) ||
            pose_pattern_spec_parse(ss, "extra", &ps->syn[2 * i + 1], e))
            return e->code;
    }
    for (int i = 0; i < 4; i++)
        files_merge(&ps->files, &ps->syn[i]->files);
    return 0;
}

static int parse_pattern_node(cfg_sec *node, int allow_switch,
                              pose_pattern_spec **out, bf_err *e)
{
    pose_pattern_spec *ps = bf_calloc(1, sizeof *ps);
    int form;
    long pc;
    *out = NULL;
    where_set(&ps->where, node, NULL);
    if (one_form(node, "pattern", pat_forms, pat_mods, &form, e))
        goto fail;
    ps->base = (enum pat_base)form;
    switch (ps->base) {
    case PB_PC:
        if (cfg_int(node, "pc", 1, 1, SK_NDOF,
                    "principal component of the session (1 = most dominant)",
                    &pc, e))
            goto fail;
        ps->pc = (int)pc;
        where_set(&ps->where, node, "pc");
        break;
    case PB_FILE: {
        const char *path, *name;
        if (cfg_path(node, "file", NULL, "published-patterns YAML file",
                     &path, e))
            goto fail;
        if (cfg_kind(node, "name") == CFG_ABSENT) {
            fail_key(e, node, "file", "a pattern from a file needs 'name' "
                     "(e.g. instructor.PC1)");
            goto fail;
        }
        if (cfg_string(node, "name", NULL,
                       "pattern in the file, e.g. instructor.PC1", &name, e))
            goto fail;
        if (read_pattern_file(node, path, name, ps->vec, e))
            goto fail;
        files_add(&ps->files, path);
        break;
    }
    case PB_DOFS:
        if (cfg_kind(node, "dofs") != CFG_MAP) {
            fail_key(e, node, "dofs", "expected a mapping {DOF: degrees per "
                     "rad}, e.g. {RightHip.phi: -25}");
            goto fail;
        }
        if (read_dof_values(cfg_sub(node, "dofs",
                                    "pattern values, degrees per rad of "
                                    "signal"), ps->vec, e))
            goto fail;
        break;
    case PB_COMBO: {
        if (cfg_kind(node, "combo") != CFG_SEQ) {
            fail_key(e, node, "combo", "expected a list of patterns, e.g. "
                     "[{pc: 2}, {pc: 4, weight: -0.8}]");
            goto fail;
        }
        int n = cfg_seq_size(node, "combo", e);
        if (e->code)
            goto fail;
        if (n < 1) {
            fail_key(e, node, "combo", "a combination needs at least one "
                     "pattern");
            goto fail;
        }
        ps->items = bf_calloc((size_t)n, sizeof *ps->items);
        for (int i = 0; i < n; i++) {
            cfg_sec *it;
            if (cfg_seq_entry(node, "combo", (size_t)i, &it, e) ||
                parse_pattern_node(it, 0, &ps->items[i], e))
                goto fail;
            ps->n_items++;
            files_merge(&ps->files, &ps->items[i]->files);
        }
        break;
    }
    case PB_SWITCH: {
        if (!allow_switch) {
            fail_key(e, node, "switch", "a switched pair cannot be part of "
                     "another switch or of a combination");
            goto fail;
        }
        if (cfg_kind(node, "switch") != CFG_MAP) {
            fail_key(e, node, "switch", "expected {negative: PATTERN, "
                     "positive: PATTERN}");
            goto fail;
        }
        cfg_sec *sw = cfg_sub(node, "switch",
                              "sign-switched pair (Eq. 11, 17, 18)");
        static const char *const halves[] = {"negative", "positive"};
        for (int h = 0; h < 2; h++) {
            if (cfg_kind(sw, halves[h]) != CFG_MAP) {
                fail_key(e, sw, cfg_kind(sw, halves[h]) == CFG_ABSENT
                                    ? NULL : halves[h],
                         "a switched pair needs '%s': a pattern mapping "
                         "(used %s)", halves[h],
                         h ? "when the signal is >= 0"
                           : "with |signal| when the signal is < 0");
                goto fail;
            }
            pose_pattern_spec **dst = h ? &ps->pos : &ps->neg;
            if (parse_pattern_node(cfg_sub(sw, halves[h], NULL), 0, dst, e))
                goto fail;
            files_merge(&ps->files, &(*dst)->files);
        }
        break;
    }
    case PB_SYNERGY:
        if (!allow_switch) {
            fail_key(e, node, "synergy", "a synergy (a switched pair) cannot "
                     "be part of a switch or of a combination");
            goto fail;
        }
        if (parse_synergy(node, "synergy", ps, e))
            goto fail;
        break;
    }
    if (cfg_bool(node, "mirror", 0,
                 "left-right mirror image (model.md 6) before editing",
                 &ps->mirror, e))
        goto fail;
    {
        static const char *const parts[] = {"whole", "symmetric", "antisymmetric", NULL};
        int part;
        if (cfg_enum(node, "part", parts, 0,
                     "keep the part of the pattern that the mirror rule "
                     "(model.md 6) keeps (symmetric: (P + mirror P) / 2, "
                     "which cannot turn a symmetric body) or reverses "
                     "(antisymmetric: (P - mirror P) / 2, the turning part), "
                     "or the whole pattern", &part, e))
            goto fail;
        ps->part = part == 1 ? 1 : part == 2 ? -1 : 0;
    }
    if (parse_edits(node, "edits", "degrees per rad of signal", &ps->edits,
                    &ps->n_edits, e))
        goto fail;
    if (parse_mask(node, ps, e))
        goto fail;
    if (cfg_bool(node, "normalize", 0,
                 "rescale to unit norm after edits and mask", &ps->normalize,
                 e))
        goto fail;
    if (cfg_double(node, "weight", 1, -POSE_GAIN_MAX, POSE_GAIN_MAX,
                   "multiply the pattern by this factor (last)", &ps->weight,
                   e))
        goto fail;
    *out = ps;
    return 0;
fail:
    pose_pattern_spec_free(ps);
    return e->code;
}

int pose_pattern_spec_parse(cfg_sec *s, const char *key,
                            pose_pattern_spec **out, bf_err *e)
{
    cfg_sec *node = NULL;
    *out = NULL;
    if (req_map(s, key, "pattern", "{pc: 1}",
                " or {file: F, name: instructor.PC1}", "movement pattern",
                &node, e))
        return e->code;
    return parse_pattern_node(node, 1, out, e);
}

unsigned pose_pattern_spec_needs(const pose_pattern_spec *ps)
{
    unsigned n = ps->base == PB_PC ? POSE_NEEDS_PCA : 0;
    for (size_t i = 0; i < ps->n_items; i++)
        n |= pose_pattern_spec_needs(ps->items[i]);
    if (ps->neg)
        n |= pose_pattern_spec_needs(ps->neg);
    if (ps->pos)
        n |= pose_pattern_spec_needs(ps->pos);
    for (int i = 0; i < 4; i++)
        if (ps->syn[i])
            n |= pose_pattern_spec_needs(ps->syn[i]);
    return n;
}

size_t pose_pattern_spec_files(const pose_pattern_spec *ps,
                               const char *const **files)
{
    *files = (const char *const *)ps->files.v;
    return ps->files.n;
}

/* Modifiers in their documented order: mirror, part, edits, mask,
 * normalize, weight. */
static int apply_modifiers(const pose_pattern_spec *ps, double v[SK_NDOF],
                           bf_err *e)
{
    if (ps->mirror)
        sk_mirror(v, v);
    if (ps->part) { /* model.md 6: P = sym + anti, mirror(P) = sym - anti */
        double m[SK_NDOF];
        sk_mirror(v, m);
        for (int k = 0; k < SK_NDOF; k++)
            v[k] = 0.5 * (v[k] + ps->part * m[k]);
    }
    apply_edits(ps->edits, ps->n_edits, v);
    if (ps->has_mask) { /* Eq. 8: unengaged DOFs stay at neutral */
        unsigned char sel[SK_NDOF];
        if (ps->top > 0)
            sk_top_m(v, ps->cand, ps->top, sel, NULL);
        else
            memcpy(sel, ps->cand, sizeof sel);
        for (int k = 0; k < SK_NDOF; k++)
            if (!sel[k])
                v[k] = 0;
    }
    if (ps->normalize) {
        double nn = 0;
        for (int k = 0; k < SK_NDOF; k++)
            nn += v[k] * v[k];
        nn = sqrt(nn);
        if (!(nn > 0))
            return fail_at(e, BF_EX_DATAERR, &ps->where,
                           "the pattern is zero after edits and mask; it "
                           "cannot be normalised");
        for (int k = 0; k < SK_NDOF; k++)
            v[k] /= nn;
    }
    for (int k = 0; k < SK_NDOF; k++)
        v[k] *= ps->weight;
    return 0;
}

static int bind_vector(const pose_pattern_spec *ps, const pose_env *env,
                       double v[SK_NDOF], bf_err *e)
{
    switch (ps->base) {
    case PB_PC:
        if (!env || !env->has_pca)
            return fail_at(e, BF_EX_NOINPUT, &ps->where,
                           "PC%d needs the session's principal components "
                           "(/pca/pc), but %s has none; run the pca stage "
                           "first, or use a pattern from a file",
                           ps->pc, src_name(env));
        for (int k = 0; k < SK_NDOF; k++)
            v[k] = env->pc[k * SK_NDOF + (ps->pc - 1)];
        break;
    case PB_FILE:
    case PB_DOFS:
        memcpy(v, ps->vec, sizeof ps->vec);
        break;
    case PB_COMBO:
        memset(v, 0, SK_NDOF * sizeof *v);
        for (size_t i = 0; i < ps->n_items; i++) {
            double w[SK_NDOF];
            if (bind_vector(ps->items[i], env, w, e))
                return e->code;
            for (int k = 0; k < SK_NDOF; k++)
                v[k] += w[k];
        }
        break;
    case PB_SWITCH:
    case PB_SYNERGY:
        return bf_fail(e, BF_EX_SOFTWARE, "pose: switch bound as a vector");
    }
    return apply_modifiers(ps, v, e);
}

int pose_pattern_spec_bind(const pose_pattern_spec *ps, const pose_env *env,
                           pose_pattern *out, bf_err *e)
{
    memset(out, 0, sizeof *out);
    if (ps->base == PB_SYNERGY) {
        pose_pattern p[4];
        for (int j = 0; j < 4; j++) {
            if (pose_pattern_spec_bind(ps->syn[j], env, &p[j], e))
                return e->code;
            if (p[j].switched)
                return fail_at(e, BF_EX_USAGE, &ps->where,
                               "base and extra patterns must be single "
                               "patterns, not switch pairs");
        }
        /* Eq. 18: neg = base - k extra (used with |alpha|), pos likewise */
        out->switched = 1;
        for (int k = 0; k < SK_NDOF; k++) {
            out->neg[k] = p[0].v[k] - ps->k * p[1].v[k];
            out->v[k] = p[2].v[k] - ps->k * p[3].v[k];
        }
        /* synergy-level modifiers act on each half, as for a switch */
        if (apply_modifiers(ps, out->neg, e) || apply_modifiers(ps, out->v, e))
            return e->code;
        return 0;
    }
    if (ps->base != PB_SWITCH)
        return bind_vector(ps, env, out->v, e);
    out->switched = 1;
    if (bind_vector(ps->neg, env, out->neg, e) ||
        bind_vector(ps->pos, env, out->v, e))
        return e->code;
    /* switch-level modifiers act on each half */
    if (apply_modifiers(ps, out->neg, e) || apply_modifiers(ps, out->v, e))
        return e->code;
    return 0;
}

int pose_synergy_spec_parse(cfg_sec *s, const char *key,
                            pose_pattern_spec **out, bf_err *e)
{
    pose_pattern_spec *ps = bf_calloc(1, sizeof *ps);
    *out = NULL;
    ps->base = PB_SYNERGY;
    ps->weight = 1;
    if (parse_synergy(s, key, ps, e)) {
        pose_pattern_spec_free(ps);
        return e->code;
    }
    *out = ps;
    return 0;
}

int pose_parse_pattern(cfg_sec *s, const char *key, const pose_env *env,
                       pose_pattern *out, bf_err *e)
{
    pose_pattern_spec *ps;
    if (pose_pattern_spec_parse(s, key, &ps, e))
        return e->code;
    int rc = pose_pattern_spec_bind(ps, env, out, e);
    pose_pattern_spec_free(ps);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* Neutral pose                                                           */

enum { NEUTRAL_AUTO, NEUTRAL_PCA, NEUTRAL_BOX };
static const char *const neutral_from[] = {"auto", "pca", "box", NULL};

struct pose_neutral_spec {
    int from;
    pose_edit *edits;
    size_t n_edits;
    where_t where;
};

void pose_neutral_spec_free(pose_neutral_spec *ns)
{
    if (!ns)
        return;
    free(ns->edits);
    free(ns);
}

int pose_neutral_spec_parse(cfg_sec *s, const char *key,
                            pose_neutral_spec **out, bf_err *e)
{
    pose_neutral_spec *ns = bf_calloc(1, sizeof *ns);
    enum cfg_kind k = cfg_kind(s, key);
    *out = NULL;
    where_set(&ns->where, s, k == CFG_ABSENT ? NULL : key);
    if (k == CFG_SCALAR) {
        if (cfg_enum(s, key, neutral_from, NEUTRAL_AUTO,
                     "neutral pose: auto (= pca if the session has it, "
                     "else box), pca or box", &ns->from, e))
            goto fail;
    } else if (k == CFG_MAP || k == CFG_ABSENT || k == CFG_NULL) {
        cfg_sec *n = cfg_sub(s, key, "neutral pose of the program");
        if (cfg_enum(n, "from", neutral_from, NEUTRAL_AUTO,
                     "auto (= pca if the session has it, else box), pca "
                     "(the session's mean pose) or box (model.md 6)",
                     &ns->from, e))
            goto fail;
        if (parse_edits(n, "edits", "degrees", &ns->edits, &ns->n_edits, e))
            goto fail;
        where_set(&ns->where, n, cfg_kind(n, "from") == CFG_ABSENT ? NULL
                                                                   : "from");
    } else {
        fail_key(e, s, key, "expected pca, box, auto or {from: ..., edits: "
                 "[...]}");
        goto fail;
    }
    *out = ns;
    return 0;
fail:
    pose_neutral_spec_free(ns);
    return e->code;
}

unsigned pose_neutral_spec_needs(const pose_neutral_spec *ns)
{
    return ns->from == NEUTRAL_PCA ? POSE_NEEDS_PCA
         : ns->from == NEUTRAL_AUTO ? POSE_WANTS_PCA : 0;
}

int pose_neutral_spec_bind(const pose_neutral_spec *ns, const pose_env *env,
                           double neutral[SK_NDOF], bf_err *e)
{
    int from = ns->from;
    if (from == NEUTRAL_AUTO)
        from = env && env->has_pca ? NEUTRAL_PCA : NEUTRAL_BOX;
    if (from == NEUTRAL_PCA) {
        if (!env || !env->has_pca)
            return fail_at(e, BF_EX_NOINPUT, &ns->where,
                           "the neutral pose from pca needs "
                           "/pca/neutral_pose, but %s has none; run the pca "
                           "stage first, or use from: box",
                           src_name(env));
        memcpy(neutral, env->neutral, SK_NDOF * sizeof *neutral);
    } else {
        sk_box_pose(neutral);
    }
    apply_edits(ns->edits, ns->n_edits, neutral);
    return 0;
}

int pose_parse_neutral(cfg_sec *s, const char *key, const pose_env *env,
                       double neutral[SK_NDOF], bf_err *e)
{
    pose_neutral_spec *ns;
    if (pose_neutral_spec_parse(s, key, &ns, e))
        return e->code;
    int rc = pose_neutral_spec_bind(ns, env, neutral, e);
    pose_neutral_spec_free(ns);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* Recorded data                                                          */

/* Recording span bookkeeping during a bind. */
typedef struct rec_info {
    int any;
    double t0, span;
} rec_info;

static void rec_note(rec_info *ri, double t0, double span)
{
    if (!ri)
        return;
    if (!ri->any || span < ri->span)
        ri->span = span;
    if (!ri->any)
        ri->t0 = t0;
    ri->any = 1;
}

/* Recorded control signal `component` with the error located at w. */
static int bind_recorded_pc(const pose_env *env, const where_t *w,
                            int component, double gain, double start,
                            double lowpass, int order, rec_info *ri,
                            pose_signal **out, bf_err *e)
{
    double t0, span;
    if (pose_recorded_control(env, component, gain, start, lowpass, order,
                              out, &t0, &span, e))
        return bf_context(e, "%s: %s: ", w->loc, w->key);
    rec_note(ri, t0, span);
    return 0;
}

/* ---------------------------------------------------------------------- */
/* Signals                                                                */

enum sig_form { SF_SINE, SF_STEP, SF_RAMP, SF_SQUARE, SF_CONSTANT, SF_CHIRP,
                SF_RECORDED, SF_SUM, SF_TURNS };
static const char *const sig_forms[] = {"sine", "step", "ramp", "square",
                                        "constant", "chirp", "recorded",
                                        "sum", "turns", NULL};

/* What `recorded` reads: a control signal of /pca, or the yaw rate. */
enum rec_source { RS_CONTROL, RS_YAW_RATE };
static const char *const rec_sources[] = {"control", "yaw_rate", NULL};


struct pose_signal_spec {
    enum sig_form form;
    double A, f, f1, phase, at, dur, duty, rise, gain, start, lowpass;
    double offset;                /* sine */
    double angle, pause;          /* turns (angle in rad; A = rate, at =
                                     start) */
    long count;
    int alternate;
    int order, log, component, source;
    pose_signal_spec **items;
    size_t n_items;
    where_t where;
};

void pose_signal_spec_free(pose_signal_spec *ss)
{
    if (!ss)
        return;
    for (size_t i = 0; i < ss->n_items; i++)
        pose_signal_spec_free(ss->items[i]);
    free(ss->items);
    free(ss);
}

/* lowpass / order / start of a recorded source, shared by the recorded
 * signal, `reconstruct` terms and the recorded-angles program. */
static int parse_recorded_opts(cfg_sec *m, double def_lowpass,
                               double *lowpass, int *order,
                               double *start, bf_err *e)
{
    long o;
    if (cfg_double(m, "lowpass", def_lowpass, 0, POSE_FREQ_MAX,
                   "zero-phase Butterworth cutoff (Hz) applied to the "
                   "recording before interpolation; 0 = no filter",
                   lowpass, e))
        return e->code;
    if (cfg_int(m, "order", 2, 2, 4,
                "Butterworth order per pass (2 or 4; run forward and "
                "backward, so the zero-phase filter has twice this order)",
                &o, e))
        return e->code;
    if (o == 3)
        return fail_key(e, m, "order", "the Butterworth order must be 2 or "
                        "4, got 3");
    *order = (int)o;
    if (cfg_double(m, "start", 0, 0, POSE_TIME_MAX,
                   "seconds into the recording at program time 0", start,
                   e))
        return e->code;
    return 0;
}

/* ref: parsing a reference (yaw rate, rad/s; `recorded` defaults to the
 * yaw rate) rather than a pattern's signal (rad; `recorded` defaults to a
 * control signal). */
static int parse_signal_node(cfg_sec *node, int ref, pose_signal_spec **out,
                             bf_err *e);

static int parse_signal_form(cfg_sec *node, int ref, pose_signal_spec *ss,
                             bf_err *e)
{
    const char *unit = ref ? "rad/s" : "rad";
    const char *key = sig_forms[ss->form];
    enum cfg_kind k = cfg_kind(node, key);
    if (ss->form == SF_CONSTANT && k == CFG_SCALAR)
        return cfg_double(node, key, 0, -POSE_ANGLE_MAX, POSE_ANGLE_MAX,
                          ref ? "constant value (rad/s)"
                              : "constant value (rad)", &ss->A, e);
    if (ss->form == SF_RECORDED && k == CFG_SCALAR) {
        long c;
        if (cfg_int(node, key, 1, 1, SK_NDOF,
                    "control signal number of /pca (pairs with pc: i)", &c,
                    e))
            return e->code;
        ss->component = (int)c;
        ss->source = RS_CONTROL;
        ss->gain = 1;
        ss->lowpass = POSE_LOWPASS_MOTION;
        ss->order = 2;
        return 0;
    }
    if (ss->form == SF_SUM) {
        if (k != CFG_SEQ)
            return fail_key(e, node, key, "expected a list of signals");
        int n = cfg_seq_size(node, key, e);
        if (e->code)
            return e->code;
        if (n < 1)
            return fail_key(e, node, key, "a sum needs at least one signal");
        ss->items = bf_calloc((size_t)n, sizeof *ss->items);
        for (int i = 0; i < n; i++) {
            cfg_sec *it;
            if (cfg_seq_entry(node, key, (size_t)i, &it, e) ||
                parse_signal_node(it, ref, &ss->items[i], e))
                return e->code;
            ss->n_items++;
        }
        return 0;
    }
    if (k != CFG_MAP)
        return fail_key(e, node, key, "expected a mapping, e.g. %s",
                        ss->form == SF_SINE ? "{amplitude: 1, frequency: 1}"
                        : ss->form == SF_RECORDED ? "{component: 1} or 1"
                        : ss->form == SF_TURNS ? "{angle: 360, rate: 3.5}"
                        : ss->form == SF_CONSTANT ? "0.3 or {amplitude: 0.3}"
                        : "{amplitude: 1, ...}");
    cfg_sec *m = cfg_sub(node, key, NULL);
    const double A = POSE_ANGLE_MAX, F = POSE_FREQ_MAX, T = POSE_TIME_MAX,
                 PH = POSE_PHASE_MAX, G = POSE_GAIN_MAX;
    switch (ss->form) {
    case SF_SINE: /* Eq. 4 */
        if (req_double(m, "amplitude", -A, A, unit, &ss->A, e) ||
            req_double_gt(m, "frequency", 0, F, "Hz", &ss->f, e) ||
            cfg_double(m, "phase", 0, -PH, PH, "rad", &ss->phase, e) ||
            cfg_double(m, "offset", 0, -A, A, "added constant", &ss->offset,
                       e))
            return e->code;
        break;
    case SF_STEP:
        if (req_double(m, "amplitude", -A, A, unit, &ss->A, e) ||
            cfg_double(m, "at", 0, -T, T, "time of the step (s)",
                       &ss->at, e) ||
            cfg_double(m, "rise", 0, 0, T,
                       "rise time of a smooth (C1) step (s); 0 = ideal",
                       &ss->rise, e))
            return e->code;
        break;
    case SF_RAMP:
        if (req_double(m, "amplitude", -A, A, "final value (rad)",
                       &ss->A, e) ||
            cfg_double(m, "at", 0, -T, T, "start of the ramp (s)",
                       &ss->at, e) ||
            req_double_gt(m, "duration", 0, T,
                          "time to reach the amplitude (s)", &ss->dur, e))
            return e->code;
        break;
    case SF_SQUARE:
        if (req_double(m, "amplitude", -A, A, unit, &ss->A, e) ||
            req_double_gt(m, "frequency", 0, F, "Hz", &ss->f, e) ||
            cfg_double(m, "phase", 0, -PH, PH, "rad", &ss->phase, e) ||
            cfg_double(m, "duty", 0.5, 0, 1,
                       "fraction of each period at +amplitude", &ss->duty,
                       e) ||
            cfg_double(m, "rise", 0, 0, T,
                       "duration of each smooth (C1) edge (s); 0 = ideal",
                       &ss->rise, e))
            return e->code;
        if (ss->duty <= 0 || ss->duty >= 1)
            return fail_key(e, m, "duty", "must lie strictly between 0 and "
                            "1, got %g", ss->duty);
        if (ss->rise > fmin(ss->duty, 1 - ss->duty) / ss->f)
            return fail_key(e, m, "rise", "%g s is longer than the shorter "
                            "half of the period (%g s)", ss->rise,
                            fmin(ss->duty, 1 - ss->duty) / ss->f);
        break;
    case SF_CONSTANT:
        if (req_double(m, "amplitude", -A, A, unit, &ss->A, e))
            return e->code;
        break;
    case SF_CHIRP: {
        static const char *const sweeps[] = {"linear", "log", NULL};
        if (req_double(m, "amplitude", -A, A, unit, &ss->A, e) ||
            req_double(m, "f0", 0, F, "start frequency (Hz)", &ss->f, e) ||
            req_double(m, "f1", 0, F, "end frequency (Hz)", &ss->f1, e) ||
            req_double_gt(m, "duration", 0, T, "sweep time (s)", &ss->dur,
                          e) ||
            cfg_double(m, "phase", 0, -PH, PH, "rad", &ss->phase, e) ||
            cfg_enum(m, "sweep", sweeps, 0,
                     "frequency sweep: linear or log (exponential)",
                     &ss->log, e))
            return e->code;
        if (ss->log && !(ss->f > 0 && ss->f1 > 0))
            return fail_key(e, m, "sweep", "a log sweep needs f0 > 0 and "
                            "f1 > 0");
        break;
    }
    case SF_RECORDED: {
        long c = 0;
        if (cfg_enum(m, "of", rec_sources, ref ? RS_YAW_RATE : RS_CONTROL,
                     "what is replayed: control (signal `component` of "
                     "/pca) or yaw_rate (/euler/yaw_rate)", &ss->source, e))
            return e->code;
        if (ss->source == RS_CONTROL) {
            if (cfg_kind(m, "component") == CFG_ABSENT)
                return fail_key(e, m, NULL, "missing key 'component' "
                                "(control signal number of /pca, 1..45)");
            if (cfg_int(m, "component", 1, 1, SK_NDOF,
                        "control signal number of /pca (pairs with pc: i)",
                        &c, e))
                return e->code;
        } else if (cfg_kind(m, "component") != CFG_ABSENT) {
            return fail_key(e, m, "component", "the recorded yaw rate has "
                            "no component (remove it, or use of: control)");
        }
        if (cfg_double(m, "gain", 1, -G, G, "multiplies the signal",
                       &ss->gain, e) ||
            parse_recorded_opts(m, ss->source == RS_YAW_RATE
                                       ? POSE_LOWPASS_YAW_RATE
                                       : POSE_LOWPASS_MOTION,
                                &ss->lowpass, &ss->order, &ss->start, e))
            return e->code;
        ss->component = (int)c;
        break;
    }
    case SF_TURNS: {
        double deg;
        int alt;
        if (req_double(m, "angle", -1e6, 1e6, "turn angle (deg); the sign "
                       "gives the first turn's direction (+ = "
                       "counter-clockwise from above)", &deg, e) ||
            req_double_gt(m, "rate", 0, A, "height of each pulse (rad/s)",
                          &ss->A, e) ||
            cfg_double(m, "rise", 0.2, 0, T, "C1 smoothstep edge duration "
                       "(s)", &ss->rise, e) ||
            cfg_double(m, "pause", 1, 0, T, "pause between turns (s)",
                       &ss->pause, e) ||
            cfg_double(m, "start", 0.5, 0, T, "first turn starts (s)",
                       &ss->at, e) ||
            cfg_int(m, "count", 0, 0, 1000000, "number of turns, 0 = no end",
                    &ss->count, e) ||
            cfg_bool(m, "alternate", 1, "alternate the turn direction", &alt,
                     e))
            return e->code;
        if (deg == 0)
            return fail_key(e, m, "angle", "a turn needs a nonzero angle");
        ss->angle = deg * BF_DEG;
        ss->alternate = alt;
        if (fabs(ss->angle) / ss->A < ss->rise)
            return fail_key(e, m, NULL, "a turn of %g deg at %g rad/s lasts "
                            "%g s, shorter than its rise time %g s; lower "
                            "rise or rate", deg, ss->A,
                            fabs(ss->angle) / ss->A, ss->rise);
        break;
    }
    case SF_SUM:
        break;
    }
    return 0;
}

static int parse_signal_node(cfg_sec *node, int ref, pose_signal_spec **out,
                             bf_err *e)
{
    pose_signal_spec *ss = bf_calloc(1, sizeof *ss);
    int form;
    *out = NULL;
    where_set(&ss->where, node, NULL);
    if (one_form(node, ref ? "reference" : "signal", sig_forms, NULL, &form,
                 e))
        goto fail;
    ss->form = (enum sig_form)form;
    where_set(&ss->where, node, sig_forms[form]);
    if (parse_signal_form(node, ref, ss, e))
        goto fail;
    *out = ss;
    return 0;
fail:
    pose_signal_spec_free(ss);
    return e->code;
}

int pose_signal_spec_parse(cfg_sec *s, const char *key,
                           pose_signal_spec **out, bf_err *e)
{
    cfg_sec *node = NULL;
    *out = NULL;
    if (req_map(s, key, "signal", "{sine: {amplitude: 1, frequency: 1}}", "",
                "control signal (rad)", &node, e))
        return e->code;
    return parse_signal_node(node, 0, out, e);
}

unsigned pose_signal_spec_needs(const pose_signal_spec *ss)
{
    unsigned n = ss->form != SF_RECORDED ? 0
               : ss->source == RS_YAW_RATE ? POSE_NEEDS_YAW_RATE
               : POSE_NEEDS_PCA | POSE_NEEDS_CONTROL;
    for (size_t i = 0; i < ss->n_items; i++)
        n |= pose_signal_spec_needs(ss->items[i]);
    return n;
}

static int bind_signal(const pose_signal_spec *ss, const pose_env *env,
                       rec_info *ri, pose_signal **out, bf_err *e)
{
    *out = NULL;
    switch (ss->form) {
    case SF_SINE:
        *out = sig_sine(ss->A, ss->f, ss->phase);
        if (ss->offset != 0) {
            sig_signal *t[2] = {*out, sig_constant(ss->offset)};
            *out = sig_sum(t, 2);
        }
        break;
    case SF_TURNS: /* checked at parse time: never NULL */
        *out = sig_turns(ss->angle, ss->A, ss->rise, ss->pause, ss->at,
                         ss->count, ss->angle > 0, ss->alternate);
        break;
    case SF_STEP:
        *out = sig_step(ss->A, ss->at, ss->rise);
        break;
    case SF_RAMP:
        *out = sig_ramp(ss->A, ss->at, ss->dur);
        break;
    case SF_SQUARE:
        *out = sig_square(ss->A, ss->f, ss->phase, ss->duty, ss->rise);
        break;
    case SF_CONSTANT:
        *out = sig_constant(ss->A);
        break;
    case SF_CHIRP:
        *out = sig_chirp(ss->A, ss->f, ss->f1, ss->dur, ss->phase, ss->log);
        break;
    case SF_RECORDED:
        if (ss->source == RS_YAW_RATE) {
            double t0, span;
            if (pose_recorded_yaw_rate(env, ss->gain, ss->start, ss->lowpass,
                                       ss->order, out, &t0, &span, e))
                return bf_context(e, "%s: %s: ", ss->where.loc,
                                  ss->where.key);
            rec_note(ri, t0, span);
            return 0;
        }
        return bind_recorded_pc(env, &ss->where, ss->component, ss->gain,
                                ss->start, ss->lowpass, ss->order, ri, out,
                                e);
    case SF_SUM: {
        sig_signal **t = bf_calloc(ss->n_items, sizeof *t);
        for (size_t i = 0; i < ss->n_items; i++)
            if (bind_signal(ss->items[i], env, ri, &t[i], e)) {
                for (size_t j = 0; j < i; j++)
                    sig_free(t[j]);
                free(t);
                return e->code;
            }
        *out = sig_sum(t, ss->n_items);
        free(t);
        break;
    }
    }
    return 0;
}

int pose_signal_spec_bind(const pose_signal_spec *ss, const pose_env *env,
                          pose_signal **out, bf_err *e)
{
    return bind_signal(ss, env, NULL, out, e);
}

int pose_parse_signal(cfg_sec *s, const char *key, const pose_env *env,
                      pose_signal **out, bf_err *e)
{
    pose_signal_spec *ss;
    if (pose_signal_spec_parse(s, key, &ss, e))
        return e->code;
    int rc = pose_signal_spec_bind(ss, env, out, e);
    pose_signal_spec_free(ss);
    return rc;
}


/* ---------------------------------------------------------------------- */
/* Programs                                                               */

typedef struct pose_term_spec {
    pose_pattern_spec *pattern;   /* pattern x signal term */
    pose_signal_spec *signal;
    int rec_first, rec_last;      /* reconstruct term (Eq. 5), 0 = none */
    double rec_lowpass, rec_start;
    int rec_order;
    where_t where;
} pose_term_spec;

/* A parsed program: what pose_program_deferred binds (pose.h). */
typedef struct program_spec {
    const char *description;
    pose_neutral_spec *neutral_spec;
    int replay;                   /* base = recorded joint angles */
    double rp_lowpass, rp_start;
    int rp_order;
    where_t rp_where;
    pose_term_spec *specs;
    size_t n_specs;
    cfg_doc *doc;                 /* program file, when included */
    file_list files;
} program_spec;

static void spec_free(void *v)
{
    program_spec *ps = v;
    if (!ps)
        return;
    for (size_t i = 0; i < ps->n_specs; i++) {
        pose_pattern_spec_free(ps->specs[i].pattern);
        pose_signal_spec_free(ps->specs[i].signal);
    }
    free(ps->specs);
    pose_neutral_spec_free(ps->neutral_spec);
    files_free(&ps->files);
    cfg_free(ps->doc);
    free(ps);
}

static unsigned spec_needs(const void *v)
{
    const program_spec *ps = v;
    unsigned n = ps->replay ? POSE_NEEDS_ANGLES : 0;
    if (ps->neutral_spec)
        n |= pose_neutral_spec_needs(ps->neutral_spec);
    for (size_t i = 0; i < ps->n_specs; i++) {
        const pose_term_spec *t = &ps->specs[i];
        if (t->rec_first)
            n |= POSE_NEEDS_PCA | POSE_NEEDS_CONTROL;
        if (t->pattern)
            n |= pose_pattern_spec_needs(t->pattern);
        if (t->signal)
            n |= pose_signal_spec_needs(t->signal);
    }
    if (n & POSE_NEEDS_PCA)
        n &= ~(unsigned)POSE_WANTS_PCA;
    return n;
}

static size_t spec_files(const void *v, const char *const **files)
{
    const program_spec *ps = v;
    *files = (const char *const *)ps->files.v;
    return ps->files.n;
}

static int spec_bind(void *v, const pose_env *env, pose_program *pp,
                     bf_err *e)
{
    const program_spec *ps = v;
    rec_info ri = {0, 0, 0};
    if (ps->replay) {
        sig_curve *c;
        double t0, span;
        if (pose_recorded_angles(env, ps->rp_start, ps->rp_lowpass,
                                 ps->rp_order, &c, &t0, &span, e))
            return bf_context(e, "%s: %s: ", ps->rp_where.loc,
                              ps->rp_where.key);
        pose_program_set_base(pp, c, t0);
        rec_note(&ri, t0, span);
    } else if (ps->neutral_spec) {
        double neutral[SK_NDOF];
        if (pose_neutral_spec_bind(ps->neutral_spec, env, neutral, e))
            return e->code;
        pose_program_set_neutral(pp, neutral);
    }
    for (size_t i = 0; i < ps->n_specs && !e->code; i++) {
        const pose_term_spec *t = &ps->specs[i];
        if (t->rec_first) { /* Eq. 5: sum_{i=first}^{last} alpha_i PC_i */
            for (int c = t->rec_first; c <= t->rec_last; c++) {
                pose_pattern p;
                sig_signal *sg;
                memset(&p, 0, sizeof p);
                if (bind_recorded_pc(env, &t->where, c, 1.0, t->rec_start,
                                     t->rec_lowpass, t->rec_order, &ri, &sg,
                                     e))
                    break;
                for (int k = 0; k < SK_NDOF; k++)
                    p.v[k] = env->pc[k * SK_NDOF + (c - 1)];
                pose_program_add(pp, &p, sg);
            }
            continue;
        }
        pose_pattern p;
        sig_signal *sg;
        if (pose_pattern_spec_bind(t->pattern, env, &p, e) ||
            bind_signal(t->signal, env, &ri, &sg, e))
            break;
        pose_program_add(pp, &p, sg);
    }
    if (ri.any)
        pose_program_note_recording(pp, ri.t0, ri.span);
    return e->code;
}

static const pose_program_ops spec_ops = {spec_bind, spec_needs, spec_files,
                                          spec_free};

static const char *const term_keys[] = {"pattern", "signal", "reconstruct",
                                        NULL};

static int parse_term(cfg_sec *t, pose_term_spec *ts, bf_err *e)
{
    where_set(&ts->where, t, NULL);
    if (cfg_kind(t, "reconstruct") != CFG_ABSENT) {
        if (cfg_kind(t, "pattern") != CFG_ABSENT ||
            cfg_kind(t, "signal") != CFG_ABSENT)
            return fail_key(e, t, "reconstruct", "a reconstruct term takes "
                            "neither pattern nor signal");
        if (cfg_kind(t, "reconstruct") != CFG_MAP)
            return fail_key(e, t, "reconstruct", "expected {first: 1, last: "
                            "N}");
        cfg_sec *r = cfg_sub(t, "reconstruct",
                             "PC_i x recorded control signal i for i = "
                             "first..last (Eq. 5)");
        long first, last;
        where_set(&ts->where, t, "reconstruct");
        if (cfg_int(r, "first", 1, 1, SK_NDOF, "first component", &first,
                    e))
            return e->code;
        if (cfg_kind(r, "last") == CFG_ABSENT)
            return fail_key(e, r, NULL, "missing key 'last' (last component "
                            "of the reconstruction, 1..45)");
        if (cfg_int(r, "last", SK_NDOF, 1, SK_NDOF, "last component", &last,
                    e))
            return e->code;
        if (last < first)
            return fail_key(e, r, "last", "last (%ld) is before first (%ld)",
                            last, first);
        ts->rec_first = (int)first;
        ts->rec_last = (int)last;
        return parse_recorded_opts(r, POSE_LOWPASS_MOTION, &ts->rec_lowpass,
                                   &ts->rec_order, &ts->rec_start, e);
    }
    if (cfg_kind(t, "pattern") == CFG_ABSENT) {
        int n = cfg_map_size(t, e);
        for (int i = 0; i < n && !e->code; i++) {
            const char *k = cfg_map_key(t, (size_t)i);
            const char *sug = cfg_closest(k, term_keys, 3);
            if (sug && strcmp(sug, k) != 0)
                return fail_key(e, t, k, "unknown key '%s' in a term; did "
                                "you mean '%s'?", k, sug);
        }
        return fail_key(e, t, NULL, "a term needs 'pattern' and 'signal' "
                        "(or 'reconstruct')");
    }
    if (pose_pattern_spec_parse(t, "pattern", &ts->pattern, e) ||
        pose_signal_spec_parse(t, "signal", &ts->signal, e))
        return e->code;
    return 0;
}

/* Parse a program mapping into *out (owned by the caller). */
static int parse_spec(cfg_sec *s, program_spec **out, bf_err *e)
{
    program_spec *pp = bf_calloc(1, sizeof *pp);
    *out = NULL;
    if (cfg_string(s, "description", NULL, "what the program shows",
                   &pp->description, e))
        goto fail;
    enum cfg_kind rk = cfg_kind(s, "recorded");
    if (rk != CFG_ABSENT && rk != CFG_NULL) {
        where_set(&pp->rp_where, s, "recorded");
        if (cfg_kind(s, "neutral") != CFG_ABSENT) {
            fail_key(e, s, "neutral", "a program replaying the recorded "
                     "joint angles (recorded:) has no neutral pose; remove "
                     "one of the two");
            goto fail;
        }
        if (rk == CFG_SCALAR) {
            static const char *const all[] = {"all", NULL};
            int dummy;
            if (cfg_enum(s, "recorded", all, 0,
                         "replay the session's joint angles (/euler)",
                         &dummy, e))
                goto fail;
            pp->rp_lowpass = POSE_LOWPASS_MOTION;
            pp->rp_order = 2;
        } else if (rk == CFG_MAP) {
            if (parse_recorded_opts(cfg_sub(s, "recorded",
                                            "replay the session's joint "
                                            "angles (/euler)"),
                                    POSE_LOWPASS_MOTION, &pp->rp_lowpass,
                                    &pp->rp_order,
                                    &pp->rp_start, e))
                goto fail;
        } else {
            fail_key(e, s, "recorded", "expected 'all' or {lowpass: 10, "
                     "start: 0}");
            goto fail;
        }
        pp->replay = 1;
    } else if (pose_neutral_spec_parse(s, "neutral", &pp->neutral_spec, e)) {
        goto fail;
    }
    enum cfg_kind tk = cfg_kind(s, "terms");
    if (tk != CFG_ABSENT && tk != CFG_NULL) {
        if (tk != CFG_SEQ) {
            fail_key(e, s, "terms", "expected a list of terms such as "
                     "- {pattern: {pc: 1}, signal: {sine: {amplitude: 1, "
                     "frequency: 1}}}");
            goto fail;
        }
        int n = cfg_seq_size(s, "terms", e);
        if (e->code)
            goto fail;
        pp->specs = bf_calloc((size_t)(n ? n : 1), sizeof *pp->specs);
        for (int i = 0; i < n; i++) {
            cfg_sec *t;
            pp->n_specs++;
            if (cfg_seq_entry(s, "terms", (size_t)i, &t, e) ||
                parse_term(t, &pp->specs[i], e))
                goto fail;
            if (pp->specs[i].pattern)
                files_merge(&pp->files, &pp->specs[i].pattern->files);
        }
    }
    *out = pp;
    return 0;
fail:
    spec_free(pp);
    return e->code;
}

static pose_program *deferred(program_spec *ps)
{
    pose_program *pp = pose_program_deferred(&spec_ops, ps);
    pose_program_set_description(pp, ps->description);
    return pp;
}

int pose_program_parse_section(cfg_sec *s, pose_program **out, bf_err *e)
{
    program_spec *ps;
    *out = NULL;
    if (parse_spec(s, &ps, e))
        return e->code;
    *out = deferred(ps);
    return 0;
}

int pose_program_parse(cfg_sec *s, const char *key, pose_program **out,
                       bf_err *e)
{
    enum cfg_kind k = cfg_kind(s, key);
    *out = NULL;
    if (k == CFG_MAP)
        return pose_program_parse_section(cfg_sub(s, key, "pose program"),
                                          out, e);
    if (k != CFG_SCALAR)
        return fail_key(e, s, k == CFG_ABSENT ? NULL : key,
                        "%s: expected a pose program (a mapping with "
                        "neutral and terms) or the path of a program file",
                        key);
    const char *path;
    cfg_doc *d = NULL;
    if (cfg_path(s, key, NULL, "pose program file (configs/programs/)",
                 &path, e))
        return e->code;
    if (cfg_load(path, &d, e)) {
        where_t w;
        where_set(&w, s, key);
        return bf_context(e, "%s: %s: cannot read the program file: ", w.loc,
                          w.key);
    }
    cfg_sec *root = cfg_root(d);
    program_spec *ps = NULL;
    if (parse_spec(root, &ps, e) || cfg_finish(root, e)) {
        spec_free(ps);
        cfg_free(d);
        return e->code;
    }
    ps->doc = d;
    files_add(&ps->files, path);
    *out = deferred(ps);
    return 0;
}

pose_program *pose_program_replay(cfg_sec *s, const char *key,
                                  double lowpass, int order, double start)
{
    program_spec *ps = bf_calloc(1, sizeof *ps);
    ps->replay = 1;
    ps->rp_lowpass = lowpass;
    ps->rp_order = order;
    ps->rp_start = start;
    where_set(&ps->rp_where, s, key);
    return deferred(ps);
}

/* ---------------------------------------------------------------------- */
/* References                                                             */

int pose_reference_parse(cfg_sec *s, const char *key, pose_signal_spec **out,
                         bf_err *e)
{
    enum cfg_kind k = cfg_kind(s, key);
    cfg_sec *node = NULL;
    *out = NULL;
    if (k == CFG_ABSENT || k == CFG_NULL) { /* Eq. 12 */
        pose_signal_spec *ss = bf_calloc(1, sizeof *ss);
        ss->form = SF_SINE;
        ss->A = 3.5;
        ss->f = 0.2;
        where_set(&ss->where, s, key);
        *out = ss;
        return 0;
    }
    if (req_map(s, key, "reference", "{sine: {amplitude: 3.5, frequency: "
                "0.2}}", "", "yaw-rate reference (rad/s): a signal, e.g. "
                "sine, step, turns, recorded, sum", &node, e))
        return e->code;
    return parse_signal_node(node, 1, out, e);
}
