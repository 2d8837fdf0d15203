/* config.c - YAML configuration on libyaml (see config.h).
 *
 * The file is parsed (libyaml event API) into a tree of `node`s that keep
 * their file:line:column; everything lives in the document's arena.  A
 * cfg_sec is a reading view on one mapping node: it records, in access
 * order, every key an accessor asked for together with the value used
 * (already formatted for emission) and its doc string.  That record is the
 * effective tree that cfg_emit prints and cfg_finish checks against.
 */
#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#define MAX_DEPTH 64        /* nesting limit of the parser (hostile input) */
#define MAX_ALIASES 10000   /* alias references per document */
#define MAX_FILE (64u << 20) /* configs are small; refuse huge files */

/* ---------------------------------------------------------------- arena */

typedef struct blk {
    struct blk *next;
    size_t used, cap;
    max_align_t data[];
} blk;

enum nkind { NK_SCALAR, NK_SEQ, NK_MAP, NK_NULL };

typedef struct loc {
    const char *file;   /* file name, or "--set a.b=v" */
    const char *dir;    /* directory for relative paths it sets */
    int line, col;      /* 1-based; 0 = no position (command line) */
} loc;

typedef struct node node;
typedef struct entry {
    const char *key;
    loc kloc;
    node *val;
} entry;

struct node {
    enum nkind kind;
    int plain;          /* scalar: written without quotes or !!str */
    int flow;           /* collection: flow style ([..] / {..}) */
    int shared;         /* referenced by an alias */
    const char *text;   /* scalar text (NUL-free) */
    loc at;
    size_t n, cap;
    node **items;       /* NK_SEQ */
    entry *ents;        /* NK_MAP, file order */
};

/* Effective tree. */
enum ekind { EF_NULL, EF_SCALAR, EF_LIST, EF_SEC, EF_SEQ }; /* 0: asked, no value */
typedef struct eitem {
    node *raw;          /* element as written (when not read as section) */
    cfg_sec *sec;       /* element read as a section */
} eitem;
typedef struct eff {
    const char *key, *doc;
    enum ekind kind;
    const char *text;           /* EF_SCALAR: emitted form */
    const char **items;         /* EF_LIST: emitted forms */
    size_t n;                   /* EF_LIST / EF_SEQ length */
    cfg_sec *sec;               /* EF_SEC */
    eitem *seq;                 /* EF_SEQ */
} eff;

struct cfg_sec {
    cfg_doc *d;
    const char *key;    /* key in the parent (NULL for the root) */
    long index;         /* element index for sequence items, else -1 */
    const char *name;   /* dotted name for messages ("" = root) */
    const char *where;  /* location of the mapping (or nearest ancestor) */
    node *map;          /* the mapping, NULL when absent or null */
    node *bad;          /* the value when it is not a mapping */
    eff *effs;
    size_t neff, capeff;
    cfg_sec **kids;
    size_t nkids, capkids;
};

struct cfg_doc {
    blk *arena;
    const char *file, *dir;
    node *root;
    cfg_sec *root_sec;
    locale_t c_loc;     /* "C" locale object for number I/O */
};

static void *ar_alloc(cfg_doc *d, size_t n)
{
    n = (n + sizeof(max_align_t) - 1) / sizeof(max_align_t) *
        sizeof(max_align_t);
    if (!d->arena || d->arena->cap - d->arena->used < n) {
        size_t cap = n > 16384 ? n : 16384;
        blk *b = bf_malloc(sizeof *b + cap);
        b->next = d->arena, b->used = 0, b->cap = cap;
        d->arena = b;
    }
    void *p = (char *)d->arena->data + d->arena->used;
    d->arena->used += n;
    return memset(p, 0, n);
}

static char *ar_strndup(cfg_doc *d, const char *s, size_t n)
{
    char *p = ar_alloc(d, n + 1);
    memcpy(p, s, n);
    p[n] = '\0';
    return p;
}

static char *ar_strdup(cfg_doc *d, const char *s)
{
    return ar_strndup(d, s, strlen(s));
}

static char *ar_printf(cfg_doc *d, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static char *ar_printf(cfg_doc *d, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *p = ar_alloc(d, (size_t)n + 1);
    va_start(ap, fmt);
    vsnprintf(p, (size_t)n + 1, fmt, ap);
    va_end(ap);
    return p;
}

/* Grow an arena array of `size`-byte elements to hold at least need. */
static void *ar_grow(cfg_doc *d, void *old, size_t size, size_t n,
                     size_t *cap, size_t need)
{
    if (need <= *cap)
        return old;
    size_t c = *cap ? *cap * 2 : 8;
    while (c < need)
        c *= 2;
    void *p = ar_alloc(d, c * size);
    if (n)
        memcpy(p, old, n * size);
    *cap = c;
    return p;
}

/* --------------------------------------------------------- text buffer */

typedef struct sbuf {
    char *p;
    size_t n, cap;
} sbuf;

static void sb_addn(sbuf *b, const char *s, size_t n)
{
    if (b->n + n + 1 > b->cap) {
        size_t c = b->cap ? b->cap * 2 : 256;
        while (c < b->n + n + 1)
            c *= 2;
        b->p = bf_realloc(b->p, c);
        b->cap = c;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

static void sb_add(sbuf *b, const char *s) { sb_addn(b, s, strlen(s)); }

static void sb_indent(sbuf *b, int ind)
{
    for (int i = 0; i < ind; i++)
        sb_addn(b, " ", 1);
}

/* ------------------------------------------------------ scalar grammar */

static int is_null_text(const char *t)
{
    return !*t || !strcmp(t, "~") || !strcmp(t, "null") ||
           !strcmp(t, "Null") || !strcmp(t, "NULL");
}

/* 1 true, 0 false, -1 not a boolean. */
static int bool_value(const char *t)
{
    static const char *const yes[] = {"true", "True", "TRUE", "yes", "Yes",
                                      "YES",  "on",   "On",   "ON"};
    static const char *const no[] = {"false", "False", "FALSE", "no", "No",
                                     "NO",    "off",   "Off",   "OFF"};
    for (size_t i = 0; i < BF_LEN(yes); i++) {
        if (!strcmp(t, yes[i]))
            return 1;
        if (!strcmp(t, no[i]))
            return 0;
    }
    return -1;
}

/* Integer forms of the YAML 1.2 core schema: [-+]?[0-9]+, 0x.., 0o...
 * Returns 0 ok, 1 not an integer, 2 out of range of long. */
static int parse_long(const char *t, long *out)
{
    const char *p = t;
    int base = 10, neg = 0;
    if (*p == '-' || *p == '+')
        neg = *p++ == '-';
    if (p[0] == '0' && (p[1] == 'x' || p[1] == 'o') && p == t) {
        base = p[1] == 'x' ? 16 : 8;
        p += 2;
    }
    if (!*p)
        return 1;
    for (const char *q = p; *q; q++)
        if (base == 16 ? !isxdigit((unsigned char)*q)
                       : (*q < '0' || *q > (base == 8 ? '7' : '9')))
            return 1;
    errno = 0;
    unsigned long long u = strtoull(p, NULL, base);
    if (errno == ERANGE)
        return 2;
    if (neg) {
        if (u > (unsigned long long)LONG_MAX + 1ULL)
            return 2;
        *out = u == (unsigned long long)LONG_MAX + 1ULL ? LONG_MIN
                                                         : -(long)u;
    } else {
        if (u > (unsigned long long)LONG_MAX)
            return 2;
        *out = (long)u;
    }
    return 0;
}

/* Float forms of the YAML 1.2 core schema, in the C locale.  Returns 0 ok,
 * 1 not a number, 2 overflow (finite text beyond DBL_MAX). */
static int parse_double(const cfg_doc *d, const char *t, double *out)
{
    const char *p = t;
    int neg = 0;
    if (*p == '-' || *p == '+')
        neg = *p++ == '-';
    if (!strcmp(p, ".inf") || !strcmp(p, ".Inf") || !strcmp(p, ".INF")) {
        *out = neg ? -INFINITY : INFINITY;
        return 0;
    }
    if (p == t && (!strcmp(p, ".nan") || !strcmp(p, ".NaN") ||
                   !strcmp(p, ".NAN"))) {
        *out = NAN;
        return 0;
    }
    long l;
    if (p[0] == '0' && (p[1] == 'x' || p[1] == 'o')) {
        int r = parse_long(t, &l);
        if (r == 0)
            *out = (double)l;
        return r;
    }
    /* [0-9]+ (. [0-9]*)? | . [0-9]+, then ([eE] [-+]? [0-9]+)? */
    const char *q = p;
    size_t ndig = 0;
    while (isdigit((unsigned char)*q))
        q++, ndig++;
    if (*q == '.') {
        q++;
        while (isdigit((unsigned char)*q))
            q++, ndig++;
    }
    if (!ndig)
        return 1;
    if (*q == 'e' || *q == 'E') {
        q++;
        if (*q == '-' || *q == '+')
            q++;
        if (!isdigit((unsigned char)*q))
            return 1;
        while (isdigit((unsigned char)*q))
            q++;
    }
    if (*q)
        return 1;
    char *end;
    errno = 0;
    double x = d->c_loc ? strtod_l(t, &end, d->c_loc) : strtod(t, &end);
    if (*end)
        return 1;
    if (errno == ERANGE && isinf(x))
        return 2;
    *out = x;
    return 0;
}

/* Shortest of %.15g, %.16g, %.17g that reads back as x, in the C locale;
 * .inf / -.inf / .nan for the non-finite. */
static const char *fmt_double(cfg_doc *d, double x)
{
    if (isnan(x))
        return ".nan";
    if (isinf(x))
        return x > 0 ? ".inf" : "-.inf";
    char buf[40];
    locale_t old = d->c_loc ? uselocale(d->c_loc) : (locale_t)0;
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*g", prec, x);
        double y = d->c_loc ? strtod_l(buf, NULL, d->c_loc)
                            : strtod(buf, NULL);
        if (y == x)
            break;
    }
    if (old)
        uselocale(old);
    return ar_strdup(d, buf);
}

/* Length of a Unicode line break YAML recognises beyond \n and \r
 * (NEL U+0085, LS U+2028, PS U+2029) at p, else 0. */
static int unicode_break(const unsigned char *p)
{
    if (p[0] == 0xc2 && p[1] == 0x85)
        return 2;
    if (p[0] == 0xe2 && p[1] == 0x80 && (p[2] == 0xa8 || p[2] == 0xa9))
        return 3;
    return 0;
}

/* Characters a scalar may contain and still be emitted plain, in block
 * and flow context alike (anything else is double-quoted). */
static int plain_safe(const char *t)
{
    const unsigned char *p = (const unsigned char *)t;
    if (!*p || !strncmp(t, "---", 3) || !strncmp(t, "...", 3))
        return 0;
    for (const unsigned char *q = p; *q; q++)
        if (unicode_break(q))
            return 0;
    if (!(isalnum(*p) || *p >= 0x80 || strchr("_./$+(~", *p) ||
          (*p == '-' && p[1] && p[1] != ' ')))
        return 0;
    for (; *p; p++)
        if (!(isalnum(*p) || *p >= 0x80 || strchr("_./-+()$ =^~", *p)))
            return 0;
    return p[-1] != ' ';
}

/* Would a plain scalar with this text read as something other than a
 * string (null, boolean, number)? */
static int resolves(const cfg_doc *d, const char *t)
{
    double x;
    long l;
    return is_null_text(t) || bool_value(t) >= 0 || parse_long(t, &l) != 1 ||
           parse_double(d, t, &x) != 1;
}

/* Double-quoted YAML string. */
static void sb_quoted(sbuf *b, const char *t)
{
    sb_addn(b, "\"", 1);
    for (const unsigned char *p = (const unsigned char *)t; *p; p++) {
        char esc[8];
        int ub = unicode_break(p);
        if (ub) {
            sb_add(b, ub == 2 ? "\\N" : p[2] == 0xa8 ? "\\L" : "\\P");
            p += ub - 1;
        } else if (*p == '"' || *p == '\\') {
            esc[0] = '\\', esc[1] = (char)*p;
            sb_addn(b, esc, 2);
        } else if (*p == '\n') {
            sb_addn(b, "\\n", 2);
        } else if (*p == '\t') {
            sb_addn(b, "\\t", 2);
        } else if (*p < 0x20 || *p == 0x7f) {
            snprintf(esc, sizeof esc, "\\x%02x", *p);
            sb_add(b, esc);
        } else {
            sb_addn(b, (const char *)p, 1);
        }
    }
    sb_addn(b, "\"", 1);
}

/* Emitted form of a string value: plain when safe and unambiguous. */
static const char *fmt_string(cfg_doc *d, const char *t)
{
    if (plain_safe(t) && !resolves(d, t))
        return t;
    sbuf b = {0};
    sb_quoted(&b, t);
    const char *r = ar_strdup(d, b.p);
    free(b.p);
    return r;
}

/* Emitted form of a scalar as written: plain stays plain when safe (its
 * meaning is kept), everything else is double-quoted. */
static void sb_raw_scalar(sbuf *b, const node *v)
{
    if (v->kind == NK_NULL)
        sb_add(b, "null");
    else if (v->plain && plain_safe(v->text))
        sb_add(b, v->text);
    else
        sb_quoted(b, v->text);
}

static const char *fmt_key(cfg_doc *d, const char *k)
{
    if (plain_safe(k) && !is_null_text(k) && bool_value(k) < 0)
        return k;
    sbuf b = {0};
    sb_quoted(&b, k);
    const char *r = ar_strdup(d, b.p);
    free(b.p);
    return r;
}

/* --------------------------------------------------------- edit distance */

static int lower(int c) { return tolower((unsigned char)c); }

/* Optimal string alignment distance (Levenshtein + adjacent
 * transpositions), case-insensitive. */
static size_t edit_distance(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    size_t *r0 = bf_calloc(nb + 1, sizeof *r0);
    size_t *r1 = bf_calloc(nb + 1, sizeof *r1);
    size_t *r2 = bf_calloc(nb + 1, sizeof *r2);
    for (size_t j = 0; j <= nb; j++)
        r1[j] = j;
    for (size_t i = 1; i <= na; i++) {
        r2[0] = i;
        for (size_t j = 1; j <= nb; j++) {
            size_t cost = lower(a[i - 1]) != lower(b[j - 1]);
            size_t v = r1[j - 1] + cost;
            if (r1[j] + 1 < v)
                v = r1[j] + 1;
            if (r2[j - 1] + 1 < v)
                v = r2[j - 1] + 1;
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1]) && r0[j - 2] + 1 < v)
                v = r0[j - 2] + 1;
            r2[j] = v;
        }
        size_t *t = r0;
        r0 = r1, r1 = r2, r2 = t;
    }
    size_t dist = r1[nb];
    free(r0), free(r1), free(r2);
    return dist;
}

const char *cfg_closest(const char *word, const char *const *cands, size_t n)
{
    size_t limit = (strlen(word) + 1) / 3, best = SIZE_MAX;
    const char *pick = NULL;
    for (size_t i = 0; i < n; i++) {
        if (!cands[i])
            continue;
        size_t dd = edit_distance(word, cands[i]);
        if (dd <= limit && dd < best)
            best = dd, pick = cands[i];
    }
    return pick;
}

/* ------------------------------------------------------------ messages */

static const char *where_of(cfg_doc *d, const loc *l)
{
    if (l->line <= 0)
        return l->file;
    return ar_printf(d, "%s:%d:%d", l->file, l->line, l->col);
}

/* "sim.dt" from section name and key. */
static const char *keyname(const cfg_sec *s, const char *key)
{
    if (!s->name[0])
        return key;
    return ar_printf(s->d, "%s.%s", s->name, key);
}

/* What the user wrote, for "got ..." in messages. */
static const char *describe(cfg_doc *d, const node *v)
{
    switch (v->kind) {
    case NK_SEQ:
        return "a sequence";
    case NK_MAP:
        return "a mapping";
    case NK_NULL:
        return "null";
    default:
        break;
    }
    size_t n = strlen(v->text);
    int cut = n > 60;
    if (v->plain)
        return ar_printf(d, "'%.*s%s'", cut ? 57 : (int)n, v->text,
                         cut ? "..." : "");
    return ar_printf(d, "the quoted string \"%.*s%s\"", cut ? 57 : (int)n,
                     v->text, cut ? "..." : "");
}

/* --------------------------------------------------------------- parser */

typedef struct anchor {
    const char *name;
    node *val;
} anchor;

typedef struct yp {
    cfg_doc *d;
    yaml_parser_t p;
    const char *file, *dir;
    const char *text;
    size_t len;
    int positions;  /* 0: nodes get no line:col (--set values) */
    anchor *anchors;
    size_t nanch, capanch, naliases;
    bf_err *e;
} yp;

static loc mark_loc(const yp *P, yaml_mark_t m)
{
    loc l = {P->file, P->dir, 0, 0};
    if (P->positions) {
        l.line = (int)m.line + 1;
        l.col = (int)m.column + 1;
    }
    return l;
}

static int syntax_error(yp *P)
{
    yaml_parser_t *p = &P->p;
    const char *problem = p->problem ? p->problem : "malformed YAML";
    size_t line = p->problem_mark.line, col = p->problem_mark.column;
    if (p->error == YAML_READER_ERROR) {
        /* the reader reports a byte offset: turn it into line:column */
        line = 0, col = 0;
        for (size_t i = 0; i < p->problem_offset && i < P->len; i++)
            if (P->text[i] == '\n')
                line++, col = 0;
            else
                col++;
    }
    char ctx[256] = "";
    if (p->error == YAML_SCANNER_ERROR && p->problem_mark.index < P->len &&
        P->text[p->problem_mark.index] == '\t')
        snprintf(ctx, sizeof ctx, " (a tab: indent with spaces)");
    else if (p->context)
        snprintf(ctx, sizeof ctx, " (%s at %zu:%zu)", p->context,
                 p->context_mark.line + 1, p->context_mark.column + 1);
    if (!P->positions)
        return bf_fail(P->e, BF_EX_USAGE,
                       "%s: YAML syntax error: %s (at column %zu; to pass "
                       "text, quote it for YAML inside shell quotes: "
                       "KEY='\"text\"')",
                       P->file, problem, col + 1);
    return bf_fail(P->e, BF_EX_USAGE, "%s:%zu:%zu: YAML syntax error: %s%s",
                   P->file, line + 1, col + 1, problem, ctx);
}

static int next_event(yp *P, yaml_event_t *ev)
{
    if (!yaml_parser_parse(&P->p, ev))
        return syntax_error(P);
    return 0;
}

static int node_error(yp *P, yaml_mark_t m, const char *what)
{
    loc l = mark_loc(P, m);
    return bf_fail(P->e, BF_EX_USAGE, "%s: %s", where_of(P->d, &l), what);
}

static node *new_node(cfg_doc *d, enum nkind k, loc at)
{
    node *v = ar_alloc(d, sizeof *v);
    v->kind = k;
    v->at = at;
    v->text = "";
    return v;
}

static int check_tag(yp *P, const yaml_char_t *tag, yaml_mark_t m,
                     const char *allowed, int *is_str)
{
    if (!tag)
        return 0;
    const char *t = (const char *)tag;
    if (!strcmp(t, "tag:yaml.org,2002:str") || !strcmp(t, "!")) {
        if (is_str) {
            *is_str = 1;
            return 0;
        }
    } else if (allowed && !strcmp(t, allowed)) {
        return 0;
    }
    return node_error(P, m,
                      ar_printf(P->d,
                                "YAML tag '%s' is not supported (write the "
                                "value without a tag)",
                                t));
}

static int parse_node(yp *P, yaml_event_t *ev, int depth, node **out);

static int parse_seq(yp *P, node *v, int depth)
{
    for (;;) {
        yaml_event_t ev;
        if (next_event(P, &ev))
            return P->e->code;
        if (ev.type == YAML_SEQUENCE_END_EVENT) {
            yaml_event_delete(&ev);
            return 0;
        }
        node *item = NULL;
        int rc = parse_node(P, &ev, depth + 1, &item);
        yaml_event_delete(&ev);
        if (rc)
            return rc;
        v->items = ar_grow(P->d, v->items, sizeof *v->items, v->n, &v->cap,
                           v->n + 1);
        v->items[v->n++] = item;
    }
}

static int parse_map(yp *P, node *v, int depth)
{
    for (;;) {
        yaml_event_t ev;
        if (next_event(P, &ev))
            return P->e->code;
        if (ev.type == YAML_MAPPING_END_EVENT) {
            yaml_event_delete(&ev);
            return 0;
        }
        yaml_mark_t km = ev.start_mark;
        int rc = 0;
        if (ev.type != YAML_SCALAR_EVENT) {
            rc = node_error(P, km, "mapping keys must be plain words "
                                   "(key: value), not a sequence, a "
                                   "mapping or an alias");
        } else if (memchr(ev.data.scalar.value, 0, ev.data.scalar.length)) {
            rc = node_error(P, km, "NUL character in a key");
        } else if (ev.data.scalar.anchor) {
            rc = node_error(P, km, "anchors on keys are not supported");
        } else if (ev.data.scalar.length == 0) {
            rc = node_error(P, km, "empty key");
        } else if (ev.data.scalar.style == YAML_PLAIN_SCALAR_STYLE &&
                   !strcmp((const char *)ev.data.scalar.value, "<<")) {
            rc = node_error(P, km, "merge keys (<<) are not supported: "
                                   "write the keys out");
        } else {
            int is_str = 0;
            rc = check_tag(P, ev.data.scalar.tag, km, NULL, &is_str);
        }
        if (rc) {
            yaml_event_delete(&ev);
            return rc;
        }
        const char *key = ar_strndup(P->d, (const char *)ev.data.scalar.value,
                                     ev.data.scalar.length);
        yaml_event_delete(&ev);
        for (size_t i = 0; i < v->n; i++)
            if (!strcmp(v->ents[i].key, key)) {
                loc l = mark_loc(P, km);
                if (!l.line)
                    return bf_fail(P->e, BF_EX_USAGE, "%s: duplicate key "
                                                      "'%s'",
                                   l.file, key);
                return bf_fail(P->e, BF_EX_USAGE,
                               "%s: duplicate key '%s' (first at line %d)",
                               where_of(P->d, &l), key,
                               v->ents[i].kloc.line);
            }
        if (next_event(P, &ev))
            return P->e->code;
        node *val = NULL;
        rc = parse_node(P, &ev, depth + 1, &val);
        yaml_event_delete(&ev);
        if (rc)
            return rc;
        v->ents = ar_grow(P->d, v->ents, sizeof *v->ents, v->n, &v->cap,
                          v->n + 1);
        v->ents[v->n].key = key;
        v->ents[v->n].kloc = mark_loc(P, km);
        v->ents[v->n].val = val;
        v->n++;
    }
}

/* Build the node that starts with event ev (owned by the caller). */
static int parse_node(yp *P, yaml_event_t *ev, int depth, node **out)
{
    cfg_doc *d = P->d;
    loc at = mark_loc(P, ev->start_mark);
    const yaml_char_t *anch = NULL;
    node *v = NULL;
    int rc = 0;
    if (depth > MAX_DEPTH)
        return node_error(P, ev->start_mark, "nesting too deep");
    switch (ev->type) {
    case YAML_ALIAS_EVENT: {
        const char *name = (const char *)ev->data.alias.anchor;
        if (++P->naliases > MAX_ALIASES)
            return node_error(P, ev->start_mark, "too many aliases");
        for (size_t i = P->nanch; i-- > 0;)
            if (!strcmp(P->anchors[i].name, name)) {
                *out = P->anchors[i].val;
                (*out)->shared = 1;
                return 0;
            }
        return node_error(P, ev->start_mark,
                          ar_printf(d, "undefined alias '*%s' (to mean the "
                                       "text, quote it: \"*%s\")",
                                    name, name));
    }
    case YAML_SCALAR_EVENT: {
        int is_str = 0;
        anch = ev->data.scalar.anchor;
        if (check_tag(P, ev->data.scalar.tag, ev->start_mark, NULL, &is_str))
            return P->e->code;
        if (memchr(ev->data.scalar.value, 0, ev->data.scalar.length))
            return node_error(P, ev->start_mark, "NUL character in a value");
        const char *t = ar_strndup(d, (const char *)ev->data.scalar.value,
                                   ev->data.scalar.length);
        int plain = ev->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && !is_str;
        v = new_node(d, plain && is_null_text(t) ? NK_NULL : NK_SCALAR, at);
        v->text = t;
        v->plain = plain;
        break;
    }
    case YAML_SEQUENCE_START_EVENT:
        anch = ev->data.sequence_start.anchor;
        if (check_tag(P, ev->data.sequence_start.tag, ev->start_mark,
                      "tag:yaml.org,2002:seq", NULL))
            return P->e->code;
        v = new_node(d, NK_SEQ, at);
        v->flow = ev->data.sequence_start.style == YAML_FLOW_SEQUENCE_STYLE;
        rc = parse_seq(P, v, depth);
        break;
    case YAML_MAPPING_START_EVENT:
        anch = ev->data.mapping_start.anchor;
        if (check_tag(P, ev->data.mapping_start.tag, ev->start_mark,
                      "tag:yaml.org,2002:map", NULL))
            return P->e->code;
        v = new_node(d, NK_MAP, at);
        v->flow = ev->data.mapping_start.style == YAML_FLOW_MAPPING_STYLE;
        rc = parse_map(P, v, depth);
        break;
    default:
        return node_error(P, ev->start_mark, "unexpected YAML event");
    }
    if (rc)
        return rc;
    if (anch) { /* registered once complete: no alias can form a cycle */
        P->anchors = ar_grow(d, P->anchors, sizeof *P->anchors, P->nanch,
                             &P->capanch, P->nanch + 1);
        P->anchors[P->nanch].name = ar_strdup(d, (const char *)anch);
        P->anchors[P->nanch++].val = v;
    }
    *out = v;
    return 0;
}

/* Parse one YAML document of text into *out (NULL for an empty stream). */
static int parse_text(cfg_doc *d, const char *file, const char *dir,
                      int positions, const char *text, size_t len,
                      node **out, bf_err *e)
{
    yp P = {.d = d, .file = file, .dir = dir, .text = text, .len = len,
            .positions = positions, .e = e};
    yaml_event_t ev;
    int rc = 0, have_ev = 0;
    *out = NULL;
    if (!yaml_parser_initialize(&P.p))
        return bf_fail(e, BF_EX_SOFTWARE, "%s: cannot initialise libyaml",
                       file);
    yaml_parser_set_input_string(&P.p, (const unsigned char *)text, len);
    if ((rc = next_event(&P, &ev))) /* stream start */
        goto done;
    yaml_event_delete(&ev);
    if ((rc = next_event(&P, &ev)))
        goto done;
    have_ev = 1;
    if (ev.type == YAML_STREAM_END_EVENT)
        goto done;
    yaml_event_delete(&ev), have_ev = 0;  /* document start */
    if ((rc = next_event(&P, &ev)))
        goto done;
    have_ev = 1;
    if ((rc = parse_node(&P, &ev, 0, out)))
        goto done;
    yaml_event_delete(&ev), have_ev = 0;
    if ((rc = next_event(&P, &ev)))  /* document end */
        goto done;
    yaml_event_delete(&ev);
    if ((rc = next_event(&P, &ev)))
        goto done;
    have_ev = 1;
    if (ev.type != YAML_STREAM_END_EVENT)
        rc = node_error(&P, ev.start_mark,
                        "only one YAML document is allowed (remove '---')");
done:
    if (have_ev)
        yaml_event_delete(&ev);
    yaml_parser_delete(&P.p);
    if (rc)
        *out = NULL;
    return rc;
}

/* ------------------------------------------------------------ documents */

static cfg_sec *new_sec(cfg_doc *d, const char *key, long index,
                        const char *name, const char *where, node *v)
{
    cfg_sec *s = ar_alloc(d, sizeof *s);
    s->d = d;
    s->key = key;
    s->index = index;
    s->name = name;
    s->where = where;
    if (v && v->kind == NK_MAP)
        s->map = v;
    else if (v && v->kind != NK_NULL)
        s->bad = v;
    return s;
}

static cfg_doc *doc_new(const char *file, const char *dir)
{
    cfg_doc tmp = {0};
    cfg_doc *d = ar_alloc(&tmp, sizeof *d);
    d->arena = tmp.arena;
    d->file = ar_strdup(d, file);
    d->dir = ar_strdup(d, dir);
    d->c_loc = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    return d;
}

cfg_doc *cfg_new(void)
{
    cfg_doc *d = doc_new("(no config file)", ".");
    d->root = new_node(d, NK_MAP, (loc){d->file, d->dir, 0, 0});
    return d;
}

void cfg_free(cfg_doc *d)
{
    if (!d)
        return;
    if (d->c_loc)
        freelocale(d->c_loc);
    blk *b = d->arena;
    while (b) {
        blk *next = b->next;
        free(b);
        b = next;
    }
}

static int load_text(cfg_doc *d, const char *text, size_t len, bf_err *e)
{
    node *root = NULL;
    if (parse_text(d, d->file, d->dir, 1, text, len, &root, e))
        return e->code;
    if (root && root->kind != NK_MAP && root->kind != NK_NULL)
        return bf_fail(e, BF_EX_USAGE,
                       "%s: the top level of a config must be a mapping "
                       "(key: value lines), got %s",
                       where_of(d, &root->at), describe(d, root));
    if (!root || root->kind == NK_NULL)
        root = new_node(d, NK_MAP, (loc){d->file, d->dir, 1, 1});
    d->root = root;
    return 0;
}

int cfg_load_string(const char *name, const char *text, cfg_doc **out,
                    bf_err *e)
{
    cfg_doc *d = doc_new(name, ".");
    *out = NULL;
    if (load_text(d, text, strlen(text), e)) {
        cfg_free(d);
        return e->code;
    }
    *out = d;
    return 0;
}

static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return bf_strdup(".");
    if (slash == path)
        return bf_strdup("/");
    size_t n = (size_t)(slash - path);
    char *r = bf_malloc(n + 1);
    memcpy(r, path, n);
    r[n] = '\0';
    return r;
}

int cfg_load(const char *path, cfg_doc **out, bf_err *e)
{
    FILE *f = NULL;
    char *text = NULL, *dir = NULL;
    cfg_doc *d = NULL;
    size_t len = 0, cap = 0;
    int rc = 0;
    *out = NULL;
    if ((rc = bf_fopen_regular(path, "config file", &f, e)) != 0)
        goto done;
    for (;;) {
        if (len + 4096 > cap) {
            cap = cap ? cap * 2 : 8192;
            text = bf_realloc(text, cap + 1);
        }
        size_t got = fread(text + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
        if (len > MAX_FILE) {
            rc = bf_fail(e, BF_EX_USAGE,
                         "config file '%s' is larger than %u MB: not a "
                         "config?",
                         path, MAX_FILE >> 20);
            goto done;
        }
    }
    if (ferror(f)) {
        rc = bf_fail(e, BF_EX_IOERR, "cannot read config file '%s': %s",
                     path, strerror(errno));
        goto done;
    }
    text[len] = '\0';
    dir = dir_of(path);
    d = doc_new(path, dir);
    if ((rc = load_text(d, text, len, e)))
        goto done;
    *out = d, d = NULL;
done:
    if (f)
        fclose(f);
    free(text);
    free(dir);
    cfg_free(d);
    return rc;
}

const char *cfg_dir(const cfg_doc *d) { return d->dir; }

/* ------------------------------------------------------------- --set */

static node *copy_map(cfg_doc *d, const node *m)
{
    node *c = new_node(d, NK_MAP, m->at);
    c->flow = m->flow;
    c->n = c->cap = m->n;
    c->ents = ar_alloc(d, (m->n ? m->n : 1) * sizeof *c->ents);
    if (m->n)
        memcpy(c->ents, m->ents, m->n * sizeof *c->ents);
    return c;
}

static entry *map_find(node *m, const char *key)
{
    for (size_t i = 0; i < m->n; i++)
        if (!strcmp(m->ents[i].key, key))
            return &m->ents[i];
    return NULL;
}

static entry *map_add(cfg_doc *d, node *m, const char *key, loc kl)
{
    m->ents = ar_grow(d, m->ents, sizeof *m->ents, m->n, &m->cap, m->n + 1);
    entry *en = &m->ents[m->n++];
    en->key = ar_strdup(d, key);
    en->kloc = kl;
    en->val = NULL;
    return en;
}

int cfg_set(cfg_doc *d, const char *assignment, bf_err *e)
{
    const char *eq = strchr(assignment, '=');
    const char *label = ar_printf(d, "--set %s", assignment);
    if (d->root_sec && (d->root_sec->neff || d->root_sec->nkids))
        return bf_fail(e, BF_EX_SOFTWARE,
                       "%s: cfg_set called after the config was read", label);
    if (!eq || eq == assignment)
        return bf_fail(e, BF_EX_USAGE,
                       "%s: expected KEY=VALUE, e.g. --set sim.dt=0.001",
                       label);
    char *path = ar_strndup(d, assignment, (size_t)(eq - assignment));
    const char *value = eq + 1;
    node *val = NULL;
    if (parse_text(d, label, ".", 0, value, strlen(value), &val, e))
        return e->code;
    if (!val)
        val = new_node(d, NK_NULL, (loc){label, ".", 0, 0});
    if ((val->kind == NK_SEQ || val->kind == NK_MAP) && !val->flow)
        return bf_fail(e, BF_EX_USAGE,
                       "%s: the value must be one YAML flow value such as "
                       "0.5, text, [1, 2] or {pc: 1} (quote text that "
                       "contains ': ' or starts with '- ')",
                       label);
    loc kl = {label, ".", 0, 0};
    node *m = d->root;
    const char *done_path = NULL;
    for (char *comp = path;;) {
        char *dot = strchr(comp, '.');
        if (dot)
            *dot = '\0';
        if (!*comp)
            return bf_fail(e, BF_EX_USAGE,
                           "%s: empty component in key '%.*s'", label,
                           (int)(eq - assignment), assignment);
        done_path = done_path ? ar_printf(d, "%s.%s", done_path, comp) : comp;
        entry *en = map_find(m, comp);
        if (!en)
            en = map_add(d, m, comp, kl);
        else
            en->kloc = kl;
        if (!dot) {
            en->val = val;
            return 0;
        }
        node *next = en->val;
        if (next && next->kind != NK_MAP && next->kind != NK_NULL)
            return bf_fail(e, BF_EX_USAGE,
                           "%s: '%s' is %s at %s, not a mapping", label,
                           done_path, describe(d, next),
                           where_of(d, &next->at));
        if (!next || next->kind == NK_NULL)
            next = new_node(d, NK_MAP, kl);
        else if (next->shared) /* an anchored mapping: change only here */
            next = copy_map(d, next);
        en->val = next;
        m = next;
        comp = dot + 1;
    }
}

/* ------------------------------------------------------------- sections */

cfg_sec *cfg_root(cfg_doc *d)
{
    if (!d->root_sec)
        d->root_sec = new_sec(d, NULL, -1, "", where_of(d, &d->root->at),
                              d->root);
    return d->root_sec;
}

const char *cfg_name(const cfg_sec *s) { return s->name; }

static node *lookup(const cfg_sec *s, const char *key)
{
    if (!s->map)
        return NULL;
    entry *en = map_find(s->map, key);
    return en ? en->val : NULL;
}

/* The effective entry of key (created at the end: access order). */
static eff *eff_get(cfg_sec *s, const char *key, const char *doc)
{
    for (size_t i = 0; i < s->neff; i++)
        if (!strcmp(s->effs[i].key, key)) {
            if (doc && !s->effs[i].doc)
                s->effs[i].doc = doc;
            return &s->effs[i];
        }
    s->effs = ar_grow(s->d, s->effs, sizeof *s->effs, s->neff, &s->capeff,
                      s->neff + 1);
    eff *f = &s->effs[s->neff++];
    f->key = ar_strdup(s->d, key);
    f->doc = doc ? ar_strdup(s->d, doc) : NULL;
    return f;
}

static void eff_scalar(cfg_sec *s, const char *key, const char *doc,
                       const char *text)
{
    eff *f = eff_get(s, key, doc);
    f->kind = text ? EF_SCALAR : EF_NULL;
    f->text = text;
}

static cfg_sec *find_kid(cfg_sec *s, const char *key, long index)
{
    for (size_t i = 0; i < s->nkids; i++)
        if (s->kids[i]->index == index && !strcmp(s->kids[i]->key, key))
            return s->kids[i];
    return NULL;
}

static void add_kid(cfg_sec *s, cfg_sec *k)
{
    s->kids = ar_grow(s->d, s->kids, sizeof *s->kids, s->nkids, &s->capkids,
                      s->nkids + 1);
    s->kids[s->nkids++] = k;
}

/* Error for a section whose value is not a mapping. */
static int sec_ok(cfg_sec *s, bf_err *e)
{
    if (!s->bad)
        return 0;
    return bf_fail(e, BF_EX_USAGE,
                   "%s: %s: expected a mapping (key: value lines), got %s",
                   s->where, s->name[0] ? s->name : "top level",
                   describe(s->d, s->bad));
}

cfg_sec *cfg_sub(cfg_sec *s, const char *key, const char *doc)
{
    cfg_sec *k = find_kid(s, key, -1);
    if (!k) {
        node *v = lookup(s, key);
        k = new_sec(s->d, ar_strdup(s->d, key), -1, keyname(s, key),
                    v ? where_of(s->d, &v->at) : s->where, v);
        add_kid(s, k);
    }
    eff *f = eff_get(s, key, doc);
    f->kind = EF_SEC;
    f->sec = k;
    return k;
}

static enum cfg_kind kind_of(const node *v)
{
    if (!v)
        return CFG_ABSENT;
    switch (v->kind) {
    case NK_SCALAR:
        return CFG_SCALAR;
    case NK_SEQ:
        return CFG_SEQ;
    case NK_MAP:
        return CFG_MAP;
    default:
        return CFG_NULL;
    }
}

enum cfg_kind cfg_kind(cfg_sec *s, const char *key)
{
    return kind_of(lookup(s, key));
}

/* The i-th element of the sequence under key, or NULL. */
static node *item_of(cfg_sec *s, const char *key, size_t i)
{
    node *v = lookup(s, key);
    return v && v->kind == NK_SEQ && i < v->n ? v->items[i] : NULL;
}

enum cfg_kind cfg_item_kind(cfg_sec *s, const char *key, size_t i)
{
    return kind_of(item_of(s, key, i));
}

const char *cfg_where_item(cfg_sec *s, const char *key, size_t i)
{
    node *it = item_of(s, key, i);
    return it ? where_of(s->d, &it->at) : cfg_where(s, key);
}

const char *cfg_where(cfg_sec *s, const char *key)
{
    node *v = key ? lookup(s, key) : NULL;
    return v ? where_of(s->d, &v->at) : s->where;
}

/* ------------------------------------------------------------ accessors */

/* "a number > 0", "an integer in [1, 10]", ... */
static const char *range_text(cfg_doc *d, const char *what, double lo,
                              int lo_excl, double hi)
{
    int has_lo = lo > -INFINITY, has_hi = hi < INFINITY;
    if (has_lo && has_hi)
        return ar_printf(d, "%s in %c%s, %s]", what, lo_excl ? '(' : '[',
                         fmt_double(d, lo), fmt_double(d, hi));
    if (has_lo)
        return ar_printf(d, "%s %s %s", what, lo_excl ? ">" : ">=",
                         fmt_double(d, lo));
    if (has_hi)
        return ar_printf(d, "%s <= %s", what, fmt_double(d, hi));
    return what;
}

static eff *eff_get(cfg_sec *s, const char *key, const char *doc);

/* A key whose read failed still counts as asked for (cfg_finish must not
 * call it unknown); it is emitted as null. */
static void mark_asked(cfg_sec *s, const char *key)
{
    eff_get(s, key, NULL);
}

static int bad_value(cfg_sec *s, const char *key, const node *v,
                     const char *expected, bf_err *e)
{
    mark_asked(s, key);
    return bf_fail(e, BF_EX_USAGE, "%s: %s: expected %s, got %s",
                   where_of(s->d, &v->at), keyname(s, key), expected,
                   describe(s->d, v));
}

/* Read key as a number with bounds (lo exclusive when lo_excl). */
static int get_double(cfg_sec *s, const char *key, double def, double lo,
                      int lo_excl, double hi, const char *doc, double *out,
                      bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    node *v = lookup(s, key);
    double x = def;
    if (v && v->kind != NK_NULL) {
        int r = v->kind == NK_SCALAR && v->plain
                    ? parse_double(s->d, v->text, &x)
                    : 1;
        if (r == 2) {
            mark_asked(s, key);
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s: number %s is too large (write .inf for "
                           "infinity)",
                           where_of(s->d, &v->at), keyname(s, key), v->text);
        }
        if (r || isnan(x) || x < lo || (lo_excl && x == lo) || x > hi)
            return bad_value(s, key, v,
                             range_text(s->d, "a number", lo, lo_excl, hi),
                             e);
    }
    /* a NaN default ("unset") is emitted as null, which reads back as it */
    eff_scalar(s, key, doc, isnan(x) ? NULL : fmt_double(s->d, x));
    *out = x;
    return 0;
}

int cfg_double(cfg_sec *s, const char *key, double def, double min,
               double max, const char *doc, double *out, bf_err *e)
{
    return get_double(s, key, def, min, 0, max, doc, out, e);
}

int cfg_double_gt(cfg_sec *s, const char *key, double def, double min_excl,
                  double max, const char *doc, double *out, bf_err *e)
{
    return get_double(s, key, def, min_excl, 1, max, doc, out, e);
}

int cfg_int(cfg_sec *s, const char *key, long def, long min, long max,
            const char *doc, long *out, bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    node *v = lookup(s, key);
    long x = def;
    if (v && v->kind != NK_NULL) {
        const char *want;
        if (min > LONG_MIN && max < LONG_MAX)
            want = ar_printf(s->d, "an integer in [%ld, %ld]", min, max);
        else if (min > LONG_MIN)
            want = ar_printf(s->d, "an integer >= %ld", min);
        else if (max < LONG_MAX)
            want = ar_printf(s->d, "an integer <= %ld", max);
        else
            want = "an integer";
        int r = v->kind == NK_SCALAR && v->plain ? parse_long(v->text, &x)
                                                 : 1;
        if (r || x < min || x > max)
            return bad_value(s, key, v, want, e);
    }
    eff_scalar(s, key, doc, ar_printf(s->d, "%ld", x));
    *out = x;
    return 0;
}

int cfg_bool(cfg_sec *s, const char *key, int def, const char *doc,
             int *out, bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    node *v = lookup(s, key);
    int x = def ? 1 : 0;
    if (v && v->kind != NK_NULL) {
        x = v->kind == NK_SCALAR && v->plain ? bool_value(v->text) : -1;
        if (x < 0)
            return bad_value(s, key, v, "true or false", e);
    }
    eff_scalar(s, key, doc, x ? "true" : "false");
    *out = x;
    return 0;
}

/* The string under key (NULL = absent or null), type-checked. */
static int get_text(cfg_sec *s, const char *key, const char *what,
                    node **vout, bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    node *v = lookup(s, key);
    *vout = NULL;
    if (!v || v->kind == NK_NULL)
        return 0;
    if (v->kind != NK_SCALAR)
        return bad_value(s, key, v, what, e);
    *vout = v;
    return 0;
}

int cfg_string(cfg_sec *s, const char *key, const char *def,
               const char *doc, const char **out, bf_err *e)
{
    node *v;
    if (get_text(s, key, "a string", &v, e))
        return e->code;
    const char *x = v ? v->text : def ? ar_strdup(s->d, def) : NULL;
    eff_scalar(s, key, doc, x ? fmt_string(s->d, x) : NULL);
    *out = x;
    return 0;
}

int cfg_path(cfg_sec *s, const char *key, const char *def, const char *doc,
             const char **out, bf_err *e)
{
    node *v;
    if (get_text(s, key, "a file path", &v, e))
        return e->code;
    const char *x = v ? v->text : def;
    const char *dir = v ? v->at.dir : s->d->dir;
    if (v && !*x)
        return bad_value(s, key, v, "a non-empty file path", e);
    eff_scalar(s, key, doc, x ? fmt_string(s->d, x) : NULL);
    if (!x)
        *out = NULL;
    else if (x[0] == '/' || !strcmp(dir, "."))
        *out = ar_strdup(s->d, x);
    else if (!strcmp(dir, "/"))
        *out = ar_printf(s->d, "/%s", x);
    else
        *out = ar_printf(s->d, "%s/%s", dir, x);
    return 0;
}

static const char *join_choices(cfg_doc *d, const char *const *choices)
{
    sbuf b = {0};
    for (size_t i = 0; choices[i]; i++) {
        if (i)
            sb_add(&b, ", ");
        sb_add(&b, choices[i]);
    }
    const char *r = ar_strdup(d, b.p ? b.p : "");
    free(b.p);
    return r;
}

int cfg_enum(cfg_sec *s, const char *key, const char *const *choices,
             int def, const char *doc, int *out, bf_err *e)
{
    node *v;
    const char *names = join_choices(s->d, choices);
    if (get_text(s, key, ar_printf(s->d, "one of %s", names), &v, e))
        return e->code;
    size_t n = 0;
    while (choices[n])
        n++;
    int x = def;
    if (v) {
        x = -1;
        for (size_t i = 0; i < n; i++)
            if (!strcmp(v->text, choices[i]))
                x = (int)i;
        if (x < 0) {
            const char *near = cfg_closest(v->text, choices, n);
            mark_asked(s, key);
            return bf_fail(e, BF_EX_USAGE,
                           "%s: %s: expected one of %s, got %s%s%s%s",
                           where_of(s->d, &v->at), keyname(s, key), names,
                           describe(s->d, v),
                           near ? "; did you mean '" : "", near ? near : "",
                           near ? "'?" : "");
        }
    } else if (def < 0 || (size_t)def >= n) {
        mark_asked(s, key);
        return bf_fail(e, BF_EX_USAGE, "%s: %s: missing key '%s' (one of %s)",
                       s->where, s->name[0] ? s->name : "top level", key,
                       names);
    }
    eff_scalar(s, key, doc, fmt_string(s->d, choices[x]));
    *out = x;
    return 0;
}

/* Elements of a scalar-or-sequence value: items[0..n-1] (the node itself
 * when it is a scalar). */
static int list_items(cfg_sec *s, const char *key, node *v, const char *what,
                      node ***items, size_t *n, bf_err *e)
{
    if (v->kind == NK_SCALAR) {
        *items = ar_alloc(s->d, sizeof **items);
        (*items)[0] = v;
        *n = 1;
        return 0;
    }
    if (v->kind != NK_SEQ)
        return bad_value(s, key, v, what, e);
    *items = v->items;
    *n = v->n;
    return 0;
}

int cfg_doubles(cfg_sec *s, const char *key, const double *def, size_t ndef,
                const char *doc, const double **out, size_t *n, bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    node *v = lookup(s, key), **items = NULL;
    size_t m = ndef;
    double *x;
    if (v && v->kind != NK_NULL) {
        if (list_items(s, key, v, "a list of numbers such as [1, 2.5]",
                       &items, &m, e))
            return e->code;
        x = ar_alloc(s->d, (m ? m : 1) * sizeof *x);
        for (size_t i = 0; i < m; i++) {
            node *it = items[i];
            int r = it->kind == NK_SCALAR && it->plain
                        ? parse_double(s->d, it->text, &x[i])
                        : 1;
            if (r || isnan(x[i])) {
                mark_asked(s, key);
                return bf_fail(e, BF_EX_USAGE, "%s: %s[%zu]: expected a "
                                               "number, got %s",
                               where_of(s->d, &it->at), keyname(s, key), i,
                               describe(s->d, it));
            }
        }
    } else {
        x = ar_alloc(s->d, (m ? m : 1) * sizeof *x);
        if (m)
            memcpy(x, def, m * sizeof *x);
    }
    eff *f = eff_get(s, key, doc);
    f->kind = EF_LIST;
    f->n = m;
    f->items = ar_alloc(s->d, (m ? m : 1) * sizeof *f->items);
    for (size_t i = 0; i < m; i++)
        f->items[i] = fmt_double(s->d, x[i]);
    *out = x;
    *n = m;
    return 0;
}

int cfg_strings(cfg_sec *s, const char *key, const char *const *def,
                size_t ndef, const char *doc, const char *const **out,
                size_t *n, bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    node *v = lookup(s, key), **items = NULL;
    size_t m = ndef;
    const char **x;
    if (v && v->kind != NK_NULL) {
        if (list_items(s, key, v, "a list of strings such as [a, b]", &items,
                       &m, e))
            return e->code;
        x = ar_alloc(s->d, (m ? m : 1) * sizeof *x);
        for (size_t i = 0; i < m; i++) {
            if (items[i]->kind != NK_SCALAR) {
                mark_asked(s, key);
                return bf_fail(e, BF_EX_USAGE, "%s: %s[%zu]: expected a "
                                               "string, got %s",
                               where_of(s->d, &items[i]->at),
                               keyname(s, key), i, describe(s->d, items[i]));
            }
            x[i] = items[i]->text;
        }
    } else {
        x = ar_alloc(s->d, (m ? m : 1) * sizeof *x);
        for (size_t i = 0; i < m; i++)
            x[i] = ar_strdup(s->d, def[i]);
    }
    eff *f = eff_get(s, key, doc);
    f->kind = EF_LIST;
    f->n = m;
    f->items = ar_alloc(s->d, (m ? m : 1) * sizeof *f->items);
    for (size_t i = 0; i < m; i++)
        f->items[i] = fmt_string(s->d, x[i]);
    *out = x;
    *n = m;
    return 0;
}

/* ----------------------------------------------- user-keyed mappings */

int cfg_map_size(cfg_sec *s, bf_err *e)
{
    if (sec_ok(s, e))
        return -1;
    return s->map ? (int)s->map->n : 0;
}

const char *cfg_map_key(cfg_sec *s, size_t i)
{
    return s->map && i < s->map->n ? s->map->ents[i].key : NULL;
}

int cfg_map_entry(cfg_sec *s, size_t i, cfg_sec **out, bf_err *e)
{
    *out = NULL;
    if (sec_ok(s, e))
        return e->code;
    if (!s->map || i >= s->map->n)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: entry %zu of %s out of range",
                       s->where, i, s->name);
    cfg_sec *k = cfg_sub(s, s->map->ents[i].key, NULL);
    if (sec_ok(k, e))
        return e->code;
    *out = k;
    return 0;
}

int cfg_map_name(cfg_sec *s, size_t i, const char *what,
                 const char *const *reserved, const char **out, bf_err *e)
{
    *out = NULL;
    if (sec_ok(s, e))
        return e->code;
    const char *k = cfg_map_key(s, i);
    if (!k)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: entry %zu of %s out of range",
                       s->where, i, s->name);
    int taken = 0;
    for (size_t j = 0; reserved && reserved[j]; j++)
        taken |= strcmp(k, reserved[j]) == 0;
    if (!bf_name_ok(k) || taken) {
        char shown[3 * BF_NAME_MAX];
        size_t n = 0;
        for (const char *c = k; *c && n + 4 < sizeof shown; c++)
            shown[n++] = (unsigned char)*c < 0x20 || *c == 0x7f ? '?' : *c;
        shown[n] = '\0';
        return bf_fail(e, BF_EX_USAGE,
                       "%s: %s: %s name '%s%s' %s; a name is %s", cfg_where(s, k),
                       s->name, what, shown, k[n] ? "..." : "",
                       taken ? "is reserved (a dataset of the group)"
                             : "is not allowed",
                       BF_NAME_RULE);
    }
    *out = k;
    return 0;
}

/* ---------------------------------------------------------- sequences */

/* The effective sequence entry of key (NULL + error when not a
 * sequence). */
static eff *seq_eff(cfg_sec *s, const char *key, bf_err *e)
{
    if (sec_ok(s, e))
        return NULL;
    node *v = lookup(s, key);
    if (v && v->kind != NK_SEQ && v->kind != NK_NULL) {
        mark_asked(s, key);
        bad_value(s, key, v, "a sequence ('- item' lines or [a, b])", e);
        return NULL;
    }
    eff *f = eff_get(s, key, NULL);
    if (f->kind != EF_SEQ) {
        f->kind = EF_SEQ;
        f->n = v && v->kind == NK_SEQ ? v->n : 0;
        f->seq = ar_alloc(s->d, (f->n ? f->n : 1) * sizeof *f->seq);
        for (size_t i = 0; i < f->n; i++)
            f->seq[i].raw = v->items[i];
    }
    return f;
}

int cfg_seq_size(cfg_sec *s, const char *key, bf_err *e)
{
    eff *f = seq_eff(s, key, e);
    return f ? (int)f->n : -1;
}

int cfg_seq_entry(cfg_sec *s, const char *key, size_t i, cfg_sec **out,
                  bf_err *e)
{
    *out = NULL;
    eff *f = seq_eff(s, key, e);
    if (!f)
        return e->code;
    if (i >= f->n)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s[%zu] out of range (%zu)",
                       s->where, keyname(s, key), i, f->n);
    if (!f->seq[i].sec) {
        node *it = f->seq[i].raw;
        cfg_sec *k = new_sec(s->d, f->key, (long)i,
                             ar_printf(s->d, "%s[%zu]", keyname(s, key), i),
                             where_of(s->d, &it->at), it);
        add_kid(s, k);
        f->seq[i].sec = k;
    }
    if (sec_ok(f->seq[i].sec, e))
        return e->code;
    *out = f->seq[i].sec;
    return 0;
}

int cfg_seq_scalar(cfg_sec *s, const char *key, size_t i, const char **out,
                   bf_err *e)
{
    *out = NULL;
    eff *f = seq_eff(s, key, e);
    if (!f)
        return e->code;
    if (i >= f->n)
        return bf_fail(e, BF_EX_SOFTWARE, "%s: %s[%zu] out of range (%zu)",
                       s->where, keyname(s, key), i, f->n);
    node *it = f->seq[i].raw;
    if (it->kind != NK_SCALAR)
        return bf_fail(e, BF_EX_USAGE, "%s: %s[%zu]: expected a scalar, got "
                                       "%s",
                       where_of(s->d, &it->at), keyname(s, key), i,
                       describe(s->d, it));
    *out = it->text;
    return 0;
}

/* --------------------------------------------------------- unknown keys */

static int has_eff(const cfg_sec *s, const char *key)
{
    for (size_t i = 0; i < s->neff; i++)
        if (!strcmp(s->effs[i].key, key))
            return 1;
    return 0;
}

/* "unknown key 'x' in sim; did you mean 'y'?" (or the list of keys). */
static int unknown_key(cfg_sec *s, const entry *en, const char *const *known,
                       size_t n, bf_err *e)
{
    cfg_doc *d = s->d;
    const char *near = cfg_closest(en->key, known, n);
    const char *in = s->name[0] ? ar_printf(d, " in %s", s->name)
                                : " at the top level";
    const char *hint;
    if (near) {
        hint = ar_printf(d, "; did you mean '%s'?", near);
    } else if (!n) {
        hint = " (this section takes no keys)";
    } else {
        sbuf b = {0};
        sb_add(&b, " (known keys: ");
        for (size_t i = 0; i < n && i < 20; i++) {
            if (i)
                sb_add(&b, ", ");
            sb_add(&b, known[i]);
        }
        sb_add(&b, n > 20 ? ", ...)" : ")");
        hint = ar_strdup(d, b.p);
        free(b.p);
    }
    return bf_fail(e, BF_EX_USAGE, "%s: unknown key '%s'%s%s",
                   where_of(d, &en->kloc), en->key, in, hint);
}

int cfg_finish(cfg_sec *s, bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    if (s->map) {
        const char **known = ar_alloc(s->d, (s->neff + 1) * sizeof *known);
        for (size_t i = 0; i < s->neff; i++)
            known[i] = s->effs[i].key;
        for (size_t i = 0; i < s->map->n; i++)
            if (!has_eff(s, s->map->ents[i].key))
                return unknown_key(s, &s->map->ents[i], known, s->neff, e);
    }
    for (size_t i = 0; i < s->nkids; i++)
        if (cfg_finish(s->kids[i], e))
            return e->code;
    return 0;
}

int cfg_was_read(const cfg_sec *s, const char *key)
{
    return has_eff(s, key);
}

int cfg_check_keys(cfg_sec *s, const char *const *allowed, size_t n,
                   bf_err *e)
{
    if (sec_ok(s, e))
        return e->code;
    for (size_t i = 0; s->map && i < s->map->n; i++) {
        size_t j = 0;
        while (j < n && strcmp(allowed[j], s->map->ents[i].key))
            j++;
        if (j == n)
            return unknown_key(s, &s->map->ents[i], allowed, n, e);
    }
    return 0;
}

/* ----------------------------------------------------------------- emit */

static void emit_sec(sbuf *b, const cfg_sec *s, int ind, int docs);

/* Text of a node as written, at indentation ind (block lines) or inline
 * (scalars, empty and all-scalar collections). */
static int inline_node(const node *v)
{
    if (v->kind == NK_SCALAR || v->kind == NK_NULL || v->n == 0)
        return 1;
    if (v->kind == NK_MAP)
        return 0;
    for (size_t i = 0; i < v->n; i++)
        if (v->items[i]->kind == NK_SEQ || v->items[i]->kind == NK_MAP)
            return 0;
    return 1;
}

static void emit_inline(sbuf *b, const node *v)
{
    if (v->kind == NK_SEQ) {
        sb_add(b, "[");
        for (size_t i = 0; i < v->n; i++) {
            if (i)
                sb_add(b, ", ");
            sb_raw_scalar(b, v->items[i]);
        }
        sb_add(b, "]");
    } else if (v->kind == NK_MAP) {
        sb_add(b, "{}");
    } else {
        sb_raw_scalar(b, v);
    }
}

static void emit_raw_block(sbuf *b, cfg_doc *d, const node *v, int ind);

/* One "- item" of a block sequence at indentation ind. */
static void emit_item(sbuf *b, cfg_doc *d, const node *raw,
                      const cfg_sec *sec, int ind, int docs)
{
    if (sec ? sec->neff == 0 : inline_node(raw)) {
        sb_indent(b, ind);
        sb_add(b, "- ");
        if (sec)
            sb_add(b, "{}");
        else
            emit_inline(b, raw);
        sb_add(b, "\n");
        return;
    }
    /* Emit the block at ind + 2, then turn its first indent into "- ". */
    size_t start = b->n;
    if (sec)
        emit_sec(b, sec, ind + 2, docs);
    else
        emit_raw_block(b, d, raw, ind + 2);
    b->p[start + (size_t)ind] = '-';
}

static void emit_raw_block(sbuf *b, cfg_doc *d, const node *v, int ind)
{
    if (v->kind == NK_SEQ) {
        for (size_t i = 0; i < v->n; i++)
            emit_item(b, d, v->items[i], NULL, ind, 0);
        return;
    }
    for (size_t i = 0; i < v->n; i++) {
        const node *x = v->ents[i].val;
        sb_indent(b, ind);
        sb_add(b, fmt_key(d, v->ents[i].key));
        if (inline_node(x)) {
            sb_add(b, ": ");
            emit_inline(b, x);
            sb_add(b, "\n");
        } else {
            sb_add(b, ":\n");
            emit_raw_block(b, d, x, ind + 2);
        }
    }
}

static void emit_doc(sbuf *b, const char *doc, int ind)
{
    const char *p = doc;
    while (*p) {
        const char *nl = strchr(p, '\n');
        size_t n = nl ? (size_t)(nl - p) : strlen(p);
        sb_indent(b, ind);
        sb_add(b, "# ");
        sb_addn(b, p, n);
        sb_add(b, "\n");
        p += n + (nl != NULL);
    }
}

static void emit_sec(sbuf *b, const cfg_sec *s, int ind, int docs)
{
    cfg_doc *d = s->d;
    for (size_t i = 0; i < s->neff; i++) {
        const eff *f = &s->effs[i];
        if (docs && f->doc && *f->doc)
            emit_doc(b, f->doc, ind);
        sb_indent(b, ind);
        sb_add(b, fmt_key(d, f->key));
        sb_add(b, ":");
        switch (f->kind) {
        case EF_SCALAR:
            sb_add(b, " ");
            sb_add(b, f->text);
            sb_add(b, "\n");
            break;
        case EF_NULL:
            sb_add(b, " null\n");
            break;
        case EF_LIST:
            sb_add(b, " [");
            for (size_t j = 0; j < f->n; j++) {
                if (j)
                    sb_add(b, ", ");
                sb_add(b, f->items[j]);
            }
            sb_add(b, "]\n");
            break;
        case EF_SEC:
            if (!f->sec->neff) {
                sb_add(b, " {}\n");
            } else {
                sb_add(b, "\n");
                emit_sec(b, f->sec, ind + 2, docs);
            }
            break;
        case EF_SEQ: {
            int flat = 1;
            for (size_t j = 0; j < f->n; j++)
                if (f->seq[j].sec || (f->seq[j].raw->kind != NK_SCALAR &&
                                      f->seq[j].raw->kind != NK_NULL))
                    flat = 0;
            if (flat) {
                sb_add(b, " [");
                for (size_t j = 0; j < f->n; j++) {
                    if (j)
                        sb_add(b, ", ");
                    sb_raw_scalar(b, f->seq[j].raw);
                }
                sb_add(b, "]\n");
            } else {
                sb_add(b, "\n");
                for (size_t j = 0; j < f->n; j++)
                    emit_item(b, d, f->seq[j].raw, f->seq[j].sec, ind + 2,
                              docs);
            }
            break;
        }
        }
    }
}

char *cfg_emit(cfg_sec *s, int with_docs)
{
    sbuf b = {0};
    sb_add(&b, "");
    emit_sec(&b, s, 0, with_docs);
    return b.p;
}
