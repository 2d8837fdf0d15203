/* mvnx.c - streaming MVNX (XML, libxml2 xmlTextReader) and CSV reader of
 * Xsens MVN exports (see mvnx.h; format: xsens.md 1 and 2.1). */
#include "mvnx.h"

#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlreader.h>

#include "skel.h"

#define MAX_DEPTH 16               /* element path kept for context */
#define TEXT_MAX ((size_t)8 << 20) /* longest numeric element text */
#define COMMENT_MAX ((size_t)64 << 10)
#define CSV_LINE_MAX ((size_t)1 << 20)
#define CSV_NCOL (1 + 4 * SK_NXSENS)

enum el {
    EL_OTHER, EL_MVNX, EL_MVN, EL_COMMENT, EL_SUBJECT, EL_SEGMENTS,
    EL_SEGMENT, EL_JOINTS, EL_JOINT, EL_FRAMES, EL_FRAME, EL_ORIENT,
    EL_POS, EL_JANGLE
};

typedef struct buf {
    char *p;
    size_t n, cap;
} buf;

/* State of one read (MVNX or CSV). */
typedef struct rd {
    const char *path;
    mvnx_opts o;
    mvnx_header *h;
    mvnx_frame_cb cb;
    void *ctx;
    bf_err *e;
    locale_t c;              /* "C" locale for strtod_l */
    xmlTextReaderPtr r;
    /* first libxml2 error */
    int xml_err;
    long xml_line;
    char xml_msg[400];
    /* document structure */
    int path_el[MAX_DEPTH];
    int root_seen, root_closed;
    int version_attr;        /* version attribute seen on <mvnx> */
    int subject_seen, segments_seen, segments_done, joints_seen;
    int frames_seen;
    long seg_count_attr;     /* subject segmentCount, -1 if absent */
    /* text being collected */
    int coll_el, coll_depth; /* EL_OTHER when not collecting */
    buf text;
    /* current <frame> */
    int in_frame, normal;
    long frame_line;
    char type[32];
    long long index;
    int has_index, has_time, has_epoch;
    double time_ms;
    long long epoch_ms;
    int got_or, got_pos, got_ja;
    double *q, *p, *ja;      /* MAX_SEG*4, MAX_SEG*3, MAX_JOINT*3 */
    /* motion frame sequence */
    int first_has_time, first_has_epoch, first_has_ja;
    long long prev_index;
    char gaps[640];
    size_t gaps_listed;
} rd;

void mvnx_opts_default(mvnx_opts *o)
{
    o->max_norm_error = 1e-3;
    o->allow_gaps = 0;
    o->csv_decimal_comma = 0;
}

/* Excel / CSV column prefixes of the 23 segments (xsens.md 2.1). */
static const char *const excel_names[SK_NXSENS] = {
    "Pelvis", "L5", "L3", "T12", "T8", "Neck", "Head", "Right Shoulder",
    "Right Upper Arm", "Right Forearm", "Right Hand", "Left Shoulder",
    "Left Upper Arm", "Left Forearm", "Left Hand", "Right Upper Leg",
    "Right Lower Leg", "Right Foot", "Right Toe", "Left Upper Leg",
    "Left Lower Leg", "Left Foot", "Left Toe"};

/* --- small helpers ------------------------------------------------------ */

/* Record "PATH:LINE: message" (line <= 0: "PATH: message"). */
static int rd_fail(rd *R, long line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int rd_fail(rd *R, long line, const char *fmt, ...)
{
    char msg[1600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (line > 0)
        return bf_fail(R->e, BF_EX_DATAERR, "%s:%ld: %s", R->path, line, msg);
    return bf_fail(R->e, BF_EX_DATAERR, "%s: %s", R->path, msg);
}

/* Append n bytes to b; returns -1 (b unchanged) when it would pass max. */
static int buf_add(buf *b, const char *s, size_t n, size_t max)
{
    if (b->n + n > max)
        return -1;
    if (b->n + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + n + 1)
            cap *= 2;
        b->p = bf_realloc(b->p, cap);
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
    return 0;
}

static int is_ws(char ch)
{
    return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r';
}

/* Exact fast path for the plain decimals MVN writes ("-0.146731"):
 * at most 15 digits, so the digits m < 2^53 and 10^k (k <= 15) are exact
 * doubles and m / 10^k, one IEEE division, is the correctly rounded value
 * strtod gives (Clinger 1990).  Returns 0 (not that form: use strtod). */
static int fast_decimal(const char *s, double *out, const char **end)
{
    static const double p10[16] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,
                                   1e6, 1e7, 1e8,  1e9,  1e10, 1e11,
                                   1e12, 1e13, 1e14, 1e15};
    const char *p = s;
    int neg = *p == '-';
    if (*p == '-' || *p == '+')
        p++;
    uint64_t m = 0;
    int nd = 0, k = 0;
    for (; *p >= '0' && *p <= '9'; p++, nd++)
        m = 10 * m + (uint64_t)(*p - '0');
    if (*p == '.')
        for (p++; *p >= '0' && *p <= '9'; p++, nd++, k++)
            m = 10 * m + (uint64_t)(*p - '0');
    if (nd == 0 || nd > 15 || (*p && !is_ws(*p)))
        return 0;
    double x = (double)m / p10[k];
    *out = neg ? -x : x;
    *end = p;
    return 1;
}

/* Parse whitespace-separated numbers of s (C locale) into v[0..max-1].
 * Returns the number of values found (values past max are counted, not
 * stored) or -1 on a malformed token (*bad points at it). */
static long parse_numbers(const char *s, locale_t c, double *v, size_t max,
                          const char **bad)
{
    long n = 0;
    for (;;) {
        while (is_ws(*s))
            s++;
        if (!*s)
            return n;
        const char *end;
        double x;
        if (!fast_decimal(s, &x, &end)) {
            char *e2;
            x = strtod_l(s, &e2, c);
            end = e2;
            if (end == s || (*end && !is_ws(*end))) {
                *bad = s;
                return -1;
            }
        }
        if ((size_t)n < max)
            v[n] = x;
        n++;
        s = end;
    }
}

/* Whole-string number (surrounding blanks allowed); 0 or -1. */
static int parse_double(const char *s, locale_t c, double *out)
{
    char *end;
    while (is_ws(*s))
        s++;
    if (!*s)
        return -1;
    double x = strtod_l(s, &end, c);
    if (end == s)
        return -1;
    while (is_ws(*end))
        end++;
    if (*end)
        return -1;
    *out = x;
    return 0;
}

static int parse_ll(const char *s, long long *out)
{
    char *end;
    while (is_ws(*s))
        s++;
    if (!*s)
        return -1;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (end == s || errno == ERANGE)
        return -1;
    while (is_ws(*end))
        end++;
    if (*end)
        return -1;
    *out = x;
    return 0;
}

/* Short printable excerpt of untrusted text for messages. */
static const char *excerpt(const char *s, char *out, size_t n)
{
    size_t i = 0;
    for (; s[i] && !is_ws(s[i]) && i + 4 < n && i < 40; i++)
        out[i] = (s[i] >= 32 && s[i] < 127) ? s[i] : '?';
    out[i] = '\0';
    if (s[i] && !is_ws(s[i]))
        strcat(out, "...");
    return out;
}

/* --- checks shared by MVNX and CSV ---------------------------------- */

/* "motion frame index 57" / "calibration frame 'tpose'" */
static const char *frame_desc(const rd *R, int normal, char *out, size_t n)
{
    if (normal && R->has_index)
        snprintf(out, n, "motion frame index %lld", R->index);
    else if (normal)
        snprintf(out, n, "motion frame");
    else
        snprintf(out, n, "calibration frame '%s'", R->type);
    return out;
}

static const char *seg_label(const mvnx_header *h, int s)
{
    return s < h->n_segments && h->segment_labels[s] ? h->segment_labels[s]
                                                      : "?";
}

/* Finite values and unit quaternions (|norm - 1| <= max_norm_error). */
static int check_values(rd *R, int normal, long line, const double *q,
                        const double *p, const double *ja)
{
    char d[96];
    const mvnx_header *h = R->h;
    for (int s = 0; s < h->n_segments; s++) {
        const double *x = q + 4 * s;
        if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]) ||
            !isfinite(x[3]))
            return rd_fail(R, line,
                           "%s: orientation of segment %d (%s) is not finite "
                           "(%g, %g, %g, %g)",
                           frame_desc(R, normal, d, sizeof d), s + 1,
                           seg_label(h, s), x[0], x[1], x[2], x[3]);
        double nrm = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] +
                          x[3] * x[3]);
        if (!(fabs(nrm - 1.0) <= R->o.max_norm_error))
            return rd_fail(R, line,
                           "%s: orientation of segment %d (%s) is not a unit "
                           "quaternion: (%g, %g, %g, %g) has norm %.6g "
                           "(|norm - 1| > %g)",
                           frame_desc(R, normal, d, sizeof d), s + 1,
                           seg_label(h, s), x[0], x[1], x[2], x[3], nrm,
                           R->o.max_norm_error);
    }
    for (int k = 0; p && k < 3 * h->n_segments; k++)
        if (!isfinite(p[k]))
            return rd_fail(R, line,
                           "%s: position of segment %d (%s) is not finite",
                           frame_desc(R, normal, d, sizeof d), k / 3 + 1,
                           seg_label(h, k / 3));
    for (int k = 0; ja && k < 3 * h->n_joints; k++)
        if (!isfinite(ja[k]))
            return rd_fail(R, line, "%s: jointAngle of joint %s is not finite",
                           frame_desc(R, normal, d, sizeof d),
                           h->joint_labels[k / 3]);
    return 0;
}

/* Index order, gaps, consistency of optional parts, then the callback. */
static int deliver(rd *R, const mvnx_frame *f)
{
    mvnx_header *h = R->h;
    if (h->n_frames == 0) {
        R->first_has_time = f->has_time;
        R->first_has_epoch = f->has_epoch;
        R->first_has_ja = f->joint_angle != NULL;
    } else {
        static const char *const what[3] = {"a time attribute",
                                            "an ms attribute", "jointAngle"};
        int had[3] = {R->first_has_time, R->first_has_epoch,
                      R->first_has_ja};
        int has[3] = {f->has_time, f->has_epoch, f->joint_angle != NULL};
        for (int i = 0; i < 3; i++)
            if (had[i] != has[i])
                return rd_fail(R, f->line,
                               "motion frame index %lld %s %s but the first "
                               "motion frame %s: inconsistent export",
                               f->index, has[i] ? "has" : "lacks", what[i],
                               had[i] ? "has it" : "does not");
        if (f->index <= R->prev_index)
            return rd_fail(R, f->line,
                           "motion frame index %lld follows index %lld: "
                           "indices must increase",
                           f->index, R->prev_index);
        if (f->index != R->prev_index + 1) {
            long long miss = f->index - R->prev_index - 1;
            h->n_gaps++;
            h->n_missing += miss;
            if (R->gaps_listed < MVNX_MAX_GAPS) {
                size_t len = strlen(R->gaps);
                char one[96];
                if (miss == 1)
                    snprintf(one, sizeof one, "%s%lld (line %ld)",
                             len ? ", " : "", R->prev_index + 1, f->line);
                else
                    snprintf(one, sizeof one, "%s%lld-%lld (line %ld)",
                             len ? ", " : "", R->prev_index + 1,
                             f->index - 1, f->line);
                snprintf(R->gaps + len, sizeof R->gaps - len, "%s", one);
                R->gaps_listed++;
            }
        }
    }
    R->prev_index = f->index;
    h->n_frames++;
    int rc = R->cb ? R->cb(R->ctx, h, f, R->e) : 0;
    if (rc && !R->e->code)
        bf_fail(R->e, rc, "%s:%ld: reading stopped at motion frame index %lld",
                R->path, f->line, f->index);
    return rc ? R->e->code : 0;
}

/* End-of-file checks common to both formats. */
static int finish(rd *R)
{
    mvnx_header *h = R->h;
    if (h->n_frames == 0)
        return rd_fail(R, 0, "no motion frames (type=\"normal\") in the "
                             "file: nothing to import");
    if (h->n_gaps && !R->o.allow_gaps)
        return rd_fail(R, 0,
                       "%zu gap%s in the motion frame index, %lld frame%s "
                       "missing: %s%s (dropped frames in the recording; "
                       "re-export, or accept gaps explicitly)",
                       h->n_gaps, h->n_gaps == 1 ? "" : "s", h->n_missing,
                       h->n_missing == 1 ? "" : "s", R->gaps,
                       h->n_gaps > R->gaps_listed ? ", ..." : "");
    return 0;
}

static void rd_init(rd *R, const char *path, const mvnx_opts *o,
                    mvnx_header *h, mvnx_frame_cb cb, void *ctx, bf_err *e)
{
    memset(R, 0, sizeof *R);
    R->path = path;
    if (o)
        R->o = *o;
    else
        mvnx_opts_default(&R->o);
    R->h = h;
    R->cb = cb;
    R->ctx = ctx;
    R->e = e;
    R->seg_count_attr = -1;
    memset(h, 0, sizeof *h);
}

static void rd_free(rd *R)
{
    free(R->text.p);
    free(R->q);
    free(R->p);
    free(R->ja);
    if (R->c)
        freelocale(R->c);
}

/* --- MVNX ---------------------------------------------------------- */

static void xml_error(void *arg, const char *msg, xmlParserSeverities sev,
                      xmlTextReaderLocatorPtr loc)
{
    rd *R = arg;
    if (R->xml_err || sev == XML_PARSER_SEVERITY_WARNING ||
        sev == XML_PARSER_SEVERITY_VALIDITY_WARNING)
        return;
    R->xml_err = 1;
    R->xml_line = loc ? xmlTextReaderLocatorLineNumber(loc) : 0;
    snprintf(R->xml_msg, sizeof R->xml_msg, "%s", msg ? msg : "error");
    size_t n = strlen(R->xml_msg);
    for (size_t i = 0; i < n; i++)
        if (R->xml_msg[i] == '\n' || R->xml_msg[i] == '\r')
            R->xml_msg[i] = ' ';
    while (n && (R->xml_msg[n - 1] == '\n' || R->xml_msg[n - 1] == ' '))
        R->xml_msg[--n] = '\0';
}

/* Line of the current node (element lines are clamped at 65535 by
 * libxml2; past that, the parser's line, a few lines ahead at most). */
static long cur_line(rd *R)
{
    xmlNodePtr n = xmlTextReaderCurrentNode(R->r);
    long l = n ? xmlGetLineNo(n) : -1;
    if (l <= 0 || l >= 65535)
        l = xmlTextReaderGetParserLineNumber(R->r);
    return l;
}

/* Attribute value (malloc'd by libxml2; free with xmlFree) or NULL. */
static char *attr(rd *R, const char *name)
{
    return (char *)xmlTextReaderGetAttribute(R->r, (const xmlChar *)name);
}

static char *attr_dup(rd *R, const char *name)
{
    char *a = attr(R, name), *s = a ? bf_strdup(a) : NULL;
    xmlFree(a);
    return s;
}

static int refuse_v2(rd *R)
{
    return rd_fail(R, cur_line(R),
                   "MVNX version 2 (Moven 2008) is not supported; export "
                   "version 3 or 4");
}

static int root_start(rd *R, const char *name)
{
    if (strcmp(name, "mvnx") != 0) {
        char x[64];
        return rd_fail(R, cur_line(R),
                       "root element is <%s>, not <mvnx>: not an Xsens MVNX "
                       "file",
                       excerpt(name, x, sizeof x));
    }
    char *v = attr(R, "version");
    long long ver = 0;
    int rc = 0;
    if (v) {
        char x[64];
        if (parse_ll(v, &ver) != 0)
            rc = rd_fail(R, cur_line(R), "MVNX version '%s' is not a number",
                         excerpt(v, x, sizeof x));
        else if (ver == 2)
            rc = refuse_v2(R);
        else if (ver != 3 && ver != 4)
            rc = rd_fail(R, cur_line(R),
                         "MVNX version %lld is not supported (versions 3 "
                         "and 4 are)",
                         ver);
        R->version_attr = 1;
        R->h->version = (int)ver;
    }
    xmlFree(v);
    return rc;
}

static int subject_start(rd *R)
{
    mvnx_header *h = R->h;
    long line = cur_line(R);
    if (!R->version_attr)
        return rd_fail(R, line, "<mvnx> has no version attribute: cannot "
                                "tell the MVNX version (3 or 4 expected)");
    if (R->subject_seen)
        return rd_fail(R, line, "more than one <subject>: multi-subject "
                                "MVNX files are not supported; export one "
                                "subject per file");
    R->subject_seen = 1;
    char *fr = attr(R, "frameRate"), *sc = attr(R, "segmentCount");
    int rc = 0;
    double rate = 0;
    long long n = 0;
    char x[64];
    if (!fr)
        rc = rd_fail(R, line, "<subject> has no frameRate attribute");
    else if (parse_double(fr, R->c, &rate) != 0 || !isfinite(rate) ||
             rate <= 0 || rate > 1e6)
        rc = rd_fail(R, line, "<subject> frameRate '%s' is not a rate in Hz",
                     excerpt(fr, x, sizeof x));
    else if (sc && (parse_ll(sc, &n) != 0 || n < 1 || n > MVNX_MAX_SEG))
        rc = rd_fail(R, line, "<subject> segmentCount '%s' is not 1..%d",
                     excerpt(sc, x, sizeof x), MVNX_MAX_SEG);
    xmlFree(fr);
    xmlFree(sc);
    if (rc)
        return rc;
    h->frame_rate = rate;
    R->seg_count_attr = sc ? (long)n : -1;
    /* originalFilename is deliberately not read (PII, xsens.md 1.3). */
    h->subject_label = attr_dup(R, "label");
    h->rec_date = attr_dup(R, "recDate");
    h->configuration = attr_dup(R, "configuration");
    return 0;
}

static int label_start(rd *R, int joint)
{
    mvnx_header *h = R->h;
    int *n = joint ? &h->n_joints : &h->n_segments;
    int max = joint ? MVNX_MAX_JOINT : MVNX_MAX_SEG;
    if (*n >= max)
        return rd_fail(R, cur_line(R), "more than %d %s", max,
                       joint ? "joints in <joints>" : "segments in <segments>");
    char *l = attr_dup(R, "label");
    if (!l || !*l) {
        free(l);
        return rd_fail(R, cur_line(R), "<%s> %d has no label",
                       joint ? "joint" : "segment", *n + 1);
    }
    (joint ? h->joint_labels : h->segment_labels)[(*n)++] = l;
    return 0;
}

static int frames_start(rd *R)
{
    mvnx_header *h = R->h;
    long line = cur_line(R);
    if (!R->subject_seen || !R->segments_done || h->n_segments == 0)
        return rd_fail(R, line, "<frames> before any <segments>: the "
                                "segment list is needed to read frames");
    if (R->frames_seen)
        return rd_fail(R, line, "more than one <frames> element");
    R->frames_seen = 1;
    if (R->seg_count_attr >= 0 && R->seg_count_attr != h->n_segments)
        return rd_fail(R, line,
                       "<subject> segmentCount=%ld but <segments> lists %d",
                       R->seg_count_attr, h->n_segments);
    char *sc = attr(R, "segmentCount"), *jc = attr(R, "jointCount");
    long long ns = -1, nj = -1;
    int rc = 0;
    if (sc && (parse_ll(sc, &ns) != 0 || ns != h->n_segments))
        rc = rd_fail(R, line, "<frames> segmentCount='%s' but <segments> "
                              "lists %d",
                     sc, h->n_segments);
    else if (jc && R->joints_seen &&
             (parse_ll(jc, &nj) != 0 || nj != h->n_joints))
        rc = rd_fail(R, line, "<frames> jointCount='%s' but <joints> lists %d",
                     jc, h->n_joints);
    xmlFree(sc);
    xmlFree(jc);
    return rc;
}

static int type_ok(const char *t)
{
    size_t n = strlen(t);
    if (n == 0 || n >= 32)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char ch = t[i];
        if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
              (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' ||
              ch == '.'))
            return 0;
    }
    return strcmp(t, ".") && strcmp(t, "..");
}

static int frame_start(rd *R)
{
    mvnx_header *h = R->h;
    long line = cur_line(R);
    char x[64];
    R->in_frame = 1;
    R->frame_line = line;
    R->got_or = R->got_pos = R->got_ja = 0;
    R->has_index = R->has_time = R->has_epoch = 0;
    char *t = attr(R, "type");
    if (!t) {
        xmlFree(t);
        return rd_fail(R, line, "<frame> has no type attribute");
    }
    int ok = type_ok(t);
    snprintf(R->type, sizeof R->type, "%s", ok ? t : "?");
    if (!ok) {
        int rc = rd_fail(R, line, "<frame> type '%s' is not a frame type",
                         excerpt(t, x, sizeof x));
        xmlFree(t);
        return rc;
    }
    xmlFree(t);
    R->normal = strcmp(R->type, "normal") == 0;
    if (!R->normal) {
        if (h->n_frames > 0)
            return rd_fail(R, line,
                           "calibration frame '%s' after motion frames: not "
                           "the layout of an MVN export",
                           R->type);
        if (mvnx_find_calib(h, R->type))
            return rd_fail(R, line, "two calibration frames of type '%s'",
                           R->type);
        if (h->n_calib >= MVNX_MAX_CALIB)
            return rd_fail(R, line, "more than %d calibration frames",
                           MVNX_MAX_CALIB);
        return 0;
    }
    char *ix = attr(R, "index"), *tm = attr(R, "time"), *ms = attr(R, "ms");
    int rc = 0;
    if (!ix)
        rc = rd_fail(R, line, "motion frame without an index attribute");
    else if (parse_ll(ix, &R->index) != 0)
        rc = rd_fail(R, line, "motion frame index '%s' is not an integer",
                     excerpt(ix, x, sizeof x));
    else
        R->has_index = 1;
    if (!rc && tm) {
        if (parse_double(tm, R->c, &R->time_ms) != 0 || !isfinite(R->time_ms))
            rc = rd_fail(R, line, "motion frame index %lld: time '%s' is not "
                                  "a number of ms",
                         R->index, excerpt(tm, x, sizeof x));
        R->has_time = 1;
    }
    if (!rc && ms) {
        if (parse_ll(ms, &R->epoch_ms) != 0)
            rc = rd_fail(R, line, "motion frame index %lld: ms '%s' is not "
                                  "an integer (epoch ms)",
                         R->index, excerpt(ms, x, sizeof x));
        R->has_epoch = 1;
    }
    xmlFree(ix);
    xmlFree(tm);
    xmlFree(ms);
    return rc;
}

/* Parse the collected text of <orientation>/<position>/<jointAngle>. */
static int values_end(rd *R, int el)
{
    const mvnx_header *h = R->h;
    int comp = el == EL_ORIENT ? 4 : 3;
    int ent = el == EL_JANGLE ? h->n_joints : h->n_segments;
    double *dst = el == EL_ORIENT ? R->q : el == EL_POS ? R->p : R->ja;
    const char *name = el == EL_ORIENT ? "orientation"
                       : el == EL_POS  ? "position"
                                       : "jointAngle";
    int *got = el == EL_ORIENT ? &R->got_or : el == EL_POS ? &R->got_pos
                                                           : &R->got_ja;
    char d[96], x[64];
    const char *bad = NULL;
    if (*got)
        return rd_fail(R, R->frame_line, "%s: two <%s> elements",
                       frame_desc(R, R->normal, d, sizeof d), name);
    long n = parse_numbers(R->text.p ? R->text.p : "", R->c, dst,
                           (size_t)ent * comp, &bad);
    if (n < 0)
        return rd_fail(R, R->frame_line, "%s: <%s> holds '%s', not a number",
                       frame_desc(R, R->normal, d, sizeof d), name,
                       excerpt(bad, x, sizeof x));
    if (n != (long)ent * comp)
        return rd_fail(R, R->frame_line,
                       "%s: <%s> has %ld values, expected %d (%d %s x %d)",
                       frame_desc(R, R->normal, d, sizeof d), name, n,
                       ent * comp, ent,
                       el == EL_JANGLE ? "joints" : "segments", comp);
    *got = 1;
    return 0;
}

static int frame_end(rd *R)
{
    mvnx_header *h = R->h;
    char d[96];
    R->in_frame = 0;
    if (!R->got_or || !R->got_pos)
        return rd_fail(R, R->frame_line, "%s has no <%s>",
                       frame_desc(R, R->normal, d, sizeof d),
                       R->got_or ? "position" : "orientation");
    const double *ja = R->normal && R->got_ja ? R->ja : NULL;
    if (check_values(R, R->normal, R->frame_line, R->q, R->p, ja))
        return R->e->code;
    size_t ns = (size_t)h->n_segments;
    if (!R->normal) {
        mvnx_calib *c = &h->calib[h->n_calib++];
        snprintf(c->type, sizeof c->type, "%s", R->type);
        c->orientation = bf_malloc(ns * 4 * sizeof(double));
        c->position = bf_malloc(ns * 3 * sizeof(double));
        memcpy(c->orientation, R->q, ns * 4 * sizeof(double));
        memcpy(c->position, R->p, ns * 3 * sizeof(double));
        return 0;
    }
    mvnx_frame f = {R->index, R->has_time, R->time_ms, R->has_epoch,
                    R->epoch_ms, R->q, R->p, ja, R->frame_line};
    return deliver(R, &f);
}

static void collect(rd *R, int el, int depth)
{
    R->coll_el = el;
    R->coll_depth = depth;
    R->text.n = 0;
    if (R->text.p)
        R->text.p[0] = '\0';
}

static int element_start(rd *R, int depth)
{
    const char *name = (const char *)xmlTextReaderConstLocalName(R->r);
    if (!name)
        name = "";
    if (depth == 0) {
        if (R->root_seen)
            return rd_fail(R, cur_line(R), "more than one root element");
        R->root_seen = 1;
        R->path_el[0] = EL_MVNX;
        return root_start(R, name);
    }
    if (!strcmp(name, "mvnxInfo") || !strcmp(name, "F"))
        return refuse_v2(R);
    if (depth >= MAX_DEPTH)
        return 0;
    int parent = R->path_el[depth - 1], el = EL_OTHER, rc = 0;
    switch (parent) {
    case EL_MVNX:
        if (!strcmp(name, "mvn")) {
            el = EL_MVN;
            if (!R->h->mvn_version) {
                R->h->mvn_version = attr_dup(R, "version");
                R->h->mvn_build = attr_dup(R, "build");
            }
        } else if (!strcmp(name, "comment")) {
            el = EL_COMMENT;
        } else if (!strcmp(name, "subject")) {
            el = EL_SUBJECT;
            rc = subject_start(R);
        }
        break;
    case EL_SUBJECT:
        if (!strcmp(name, "comment")) {
            el = EL_COMMENT;
        } else if (!strcmp(name, "segments")) {
            el = EL_SEGMENTS;
            if (R->segments_seen)
                rc = rd_fail(R, cur_line(R), "more than one <segments>");
            R->segments_seen = 1;
        } else if (!strcmp(name, "joints")) {
            el = EL_JOINTS;
            if (R->joints_seen)
                rc = rd_fail(R, cur_line(R), "more than one <joints>");
            R->joints_seen = 1;
        } else if (!strcmp(name, "frames")) {
            el = EL_FRAMES;
            rc = frames_start(R);
        }
        break;
    case EL_SEGMENTS:
        if (!strcmp(name, "segment")) {
            el = EL_SEGMENT;
            rc = label_start(R, 0);
        }
        break;
    case EL_JOINTS:
        if (!strcmp(name, "joint")) {
            el = EL_JOINT;
            rc = label_start(R, 1);
        }
        break;
    case EL_FRAMES:
        if (!strcmp(name, "frame")) {
            el = EL_FRAME;
            rc = frame_start(R);
        }
        break;
    case EL_FRAME:
        if (!strcmp(name, "orientation"))
            el = EL_ORIENT;
        else if (!strcmp(name, "position"))
            el = EL_POS;
        else if (!strcmp(name, "jointAngle") && R->normal && R->h->n_joints)
            el = EL_JANGLE;
        break;
    default:
        break;
    }
    R->path_el[depth] = el;
    if (el == EL_COMMENT || el == EL_ORIENT || el == EL_POS ||
        el == EL_JANGLE)
        collect(R, el, depth);
    return rc;
}

static int element_end(rd *R, int depth)
{
    if (depth >= MAX_DEPTH)
        return 0;
    if (depth == 0)
        R->root_closed = 1;
    int el = R->path_el[depth], rc = 0;
    if (R->coll_el != EL_OTHER && R->coll_depth == depth) {
        if (el == EL_COMMENT) {
            char **dst = depth == 1 ? &R->h->comment : &R->h->subject_comment;
            if (!*dst)
                *dst = bf_strdup(R->text.p ? R->text.p : "");
        } else {
            rc = values_end(R, el);
        }
        R->coll_el = EL_OTHER;
    }
    if (rc)
        return rc;
    switch (el) {
    case EL_SEGMENTS:
        R->segments_done = 1;
        break;
    case EL_FRAME:
        rc = frame_end(R);
        break;
    default:
        break;
    }
    R->path_el[depth] = EL_OTHER;
    return rc;
}

static int text_node(rd *R, int depth)
{
    if (R->coll_el == EL_OTHER || depth != R->coll_depth + 1)
        return 0;
    const char *v = (const char *)xmlTextReaderConstValue(R->r);
    if (!v)
        return 0;
    size_t n = strlen(v);
    if (R->coll_el == EL_COMMENT) {
        size_t room = COMMENT_MAX - R->text.n;
        buf_add(&R->text, v, n < room ? n : room, COMMENT_MAX);
        return 0;
    }
    /* node boundaries (a comment inside the text) separate values */
    if (buf_add(&R->text, " ", 1, TEXT_MAX) || buf_add(&R->text, v, n, TEXT_MAX)) {
        char d[96];
        return rd_fail(R, R->frame_line, "%s: element text longer than %zu "
                                         "bytes",
                       frame_desc(R, R->normal, d, sizeof d), TEXT_MAX);
    }
    return 0;
}

/* Report a libxml2 error (or an unexpected end) in a useful way.  In
 * libxml2's incremental mode a file cut short is reported as "Extra
 * content at the end of the document": with the root still open, say that
 * the file is truncated. */
static int xml_fail(rd *R)
{
    char where[160] = "";
    const char *msg = R->xml_err ? R->xml_msg : "read error";
    if (R->h->n_frames)
        snprintf(where, sizeof where, " (last complete motion frame: index "
                                      "%lld)",
                 R->prev_index);
    if (!R->root_seen)
        return rd_fail(R, R->xml_line, "no XML root element: not an MVNX "
                                       "file (%s)",
                       msg);
    if (!R->root_closed && strstr(msg, "Extra content at the end")) {
        /* the reader reports the end of a frame only once it has seen
         * what follows, so a cut just after </frame> looks like a cut
         * inside that frame: name it as "at" */
        char at[128] = "";
        if (R->in_frame && R->normal && R->has_index)
            snprintf(at, sizeof at, ", at motion frame index %lld",
                     R->index);
        return rd_fail(R, xmlTextReaderGetParserLineNumber(R->r),
                       "the file ends before </mvnx>: truncated%s%s", at,
                       where);
    }
    return rd_fail(R, R->xml_line, "not well-formed XML%s%s: %s",
                   R->root_closed ? "" : " (or truncated)", where, msg);
}

int mvnx_read(const char *path, const mvnx_opts *opts, mvnx_header *h,
              mvnx_frame_cb cb, void *ctx, bf_err *e)
{
    rd R;
    int fd = -1, rc = 0;
    rd_init(&R, path, opts, h, cb, ctx, e);
    h->format = "mvnx";
    if ((rc = bf_open_regular(path, "recording", &fd, e)) != 0)
        goto done;
    struct stat st;
    if (fstat(fd, &st) != 0) {
        rc = bf_fail(e, BF_EX_IOERR, "%s: %s", path, strerror(errno));
        goto done;
    }
    if (st.st_size == 0) {
        rc = rd_fail(&R, 0, "the file is empty (0 bytes): not an MVNX file");
        goto done;
    }
    R.c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (!R.c) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "cannot create the C locale");
        goto done;
    }
    R.q = bf_malloc(MVNX_MAX_SEG * 4 * sizeof(double));
    R.p = bf_malloc(MVNX_MAX_SEG * 3 * sizeof(double));
    R.ja = bf_malloc(MVNX_MAX_JOINT * 3 * sizeof(double));
    /* No DTD loading, no entity substitution, no network; default size
     * limits (no XML_PARSE_HUGE: an MVNX text node is a few KB). */
    R.r = xmlReaderForFd(fd, path, NULL,
                         XML_PARSE_NONET | XML_PARSE_BIG_LINES |
                             XML_PARSE_NOCDATA);
    if (!R.r) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "%s: cannot create an XML reader",
                     path);
        goto done;
    }
    xmlTextReaderSetErrorHandler(R.r, xml_error, &R);
    int ret;
    while ((ret = xmlTextReaderRead(R.r)) == 1 && !R.xml_err) {
        int type = xmlTextReaderNodeType(R.r);
        int depth = xmlTextReaderDepth(R.r);
        if (depth < 0) {
            ret = -1;
            break;
        }
        switch (type) {
        case XML_READER_TYPE_DOCUMENT_TYPE:
            rc = rd_fail(&R, cur_line(&R),
                         "the file has a DOCTYPE: MVN never writes one, and "
                         "DTDs and entities are refused (not an MVN export)");
            break;
        case XML_READER_TYPE_ENTITY_REFERENCE:
        case XML_READER_TYPE_ENTITY:
            rc = rd_fail(&R, cur_line(&R), "entity references are refused");
            break;
        case XML_READER_TYPE_ELEMENT:
            rc = element_start(&R, depth);
            if (!rc && xmlTextReaderIsEmptyElement(R.r))
                rc = element_end(&R, depth);
            break;
        case XML_READER_TYPE_END_ELEMENT:
            rc = element_end(&R, depth);
            break;
        case XML_READER_TYPE_TEXT:
        case XML_READER_TYPE_CDATA:
        case XML_READER_TYPE_SIGNIFICANT_WHITESPACE:
            rc = text_node(&R, depth);
            break;
        default:
            break;
        }
        if (rc)
            goto done;
    }
    if (ret != 0 || R.xml_err) {
        rc = xml_fail(&R);
        goto done;
    }
    if (!R.root_seen) {
        rc = rd_fail(&R, 0, "no <mvnx> root element: not an MVNX file");
        goto done;
    }
    if (!R.subject_seen) {
        rc = rd_fail(&R, 0, "no <subject> element: not an MVN export");
        goto done;
    }
    rc = finish(&R);
done:
    if (R.r)
        xmlFreeTextReader(R.r);
    if (fd >= 0)
        close(fd);
    rd_free(&R);
    return rc ? rc : e->code;
}

/* --- CSV ----------------------------------------------------------- */

/* Read one line (without \n / \r\n) into b; 1 = line, 0 = EOF, -1 = too
 * long, -2 = read error, -3 = NUL byte. */
static int csv_line(FILE *f, buf *b)
{
    int ch, any = 0;
    b->n = 0;
    if (b->p)
        b->p[0] = '\0';
    while ((ch = getc(f)) != EOF) {
        any = 1;
        if (ch == '\n')
            break;
        if (ch == '\0')
            return -3;
        char c = (char)ch;
        if (buf_add(b, &c, 1, CSV_LINE_MAX))
            return -1;
    }
    if (ferror(f))
        return -2;
    if (!any)
        return 0;
    if (b->n && b->p[b->n - 1] == '\r')
        b->p[--b->n] = '\0';
    if (!b->p)
        buf_add(b, "", 0, CSV_LINE_MAX);
    return 1;
}

/* Split s in place on sep (double quotes group, "" escapes); field
 * pointers into s.  Returns the field count (fields past max are counted,
 * not stored). */
static size_t csv_split(char *s, char sep, char **fld, size_t max)
{
    size_t n = 0;
    char *r = s;
    for (;;) {
        char *w = r, *start = r;
        int quoted = 0;
        while (*r == ' ')
            r++, w++, start++;
        if (*r == '"') {
            quoted = 1;
            r++;
        }
        while (*r) {
            if (quoted && *r == '"') {
                if (r[1] == '"') {
                    *w++ = '"';
                    r += 2;
                    continue;
                }
                quoted = 0;
                r++;
                continue;
            }
            if (!quoted && *r == sep)
                break;
            *w++ = *r++;
        }
        int more = *r == sep;
        *w = '\0';
        if (n < max)
            fld[n] = start;
        n++;
        if (!more)
            return n;
        r++;
    }
}

/* Lowercase, without blanks and underscores: "Right Forearm q0" and
 * "RightForeArm_q0" compare equal. */
static void norm_name(const char *s, char *out, size_t n)
{
    size_t k = 0;
    for (; *s && k + 1 < n; s++) {
        char ch = *s;
        if (ch == ' ' || ch == '_' || ch == '\t')
            continue;
        out[k++] = (ch >= 'A' && ch <= 'Z') ? (char)(ch - 'A' + 'a') : ch;
    }
    out[k] = '\0';
}

/* Drop trailing empty fields (a trailing separator). */
static size_t csv_trim(char **fld, size_t n)
{
    while (n > 0 && n <= CSV_NCOL + 8) {
        const char *s = fld[n - 1];
        while (is_ws(*s))
            s++;
        if (*s)
            break;
        n--;
    }
    return n;
}

static int csv_header(rd *R, char *line, char *sep)
{
    char *fld[CSV_NCOL + 8];
    if ((unsigned char)line[0] == 0xEF && (unsigned char)line[1] == 0xBB &&
        (unsigned char)line[2] == 0xBF)
        memmove(line, line + 3, strlen(line + 3) + 1);
    size_t cnt[3] = {0, 0, 0};
    const char seps[3] = {',', ';', '\t'};
    for (const char *s = line; *s; s++)
        for (int i = 0; i < 3; i++)
            cnt[i] += *s == seps[i];
    int best = cnt[1] > cnt[0] ? 1 : 0;
    if (cnt[2] > cnt[best])
        best = 2;
    if (cnt[best] == 0)
        return rd_fail(R, 1, "the header line has no ',', ';' or tab "
                             "separator: not a CSV of the 'Segment "
                             "Orientation - Quat' sheet");
    *sep = seps[best];
    if (R->o.csv_decimal_comma && *sep == ',')
        return rd_fail(R, 1, "decimal commas were asked for but the "
                             "separator is ','");
    size_t n = csv_trim(fld, csv_split(line, *sep, fld, BF_LEN(fld)));
    char a[128], b[128], x[64];
    norm_name(n ? fld[0] : "", a, sizeof a);
    if (n == 0 || strcmp(a, "frame") != 0)
        return rd_fail(R, 1, "the first column is '%s', not 'Frame': not a "
                             "CSV of the 'Segment Orientation - Quat' sheet",
                       excerpt(n ? fld[0] : "", x, sizeof x));
    if (n != CSV_NCOL)
        return rd_fail(R, 1, "the header has %zu columns, expected %d (Frame "
                             "and q0..q3 of 23 segments: the 'Segment "
                             "Orientation - Quat' sheet)",
                       n, CSV_NCOL);
    for (int s = 0; s < SK_NXSENS; s++)
        for (int k = 0; k < 4; k++) {
            char want[64];
            snprintf(want, sizeof want, "%s q%d", excel_names[s], k);
            norm_name(fld[1 + 4 * s + k], a, sizeof a);
            norm_name(want, b, sizeof b);
            if (strcmp(a, b) != 0)
                return rd_fail(R, 1, "column %d is '%.60s', expected '%s' "
                                     "(segment order of the 'Segment "
                                     "Orientation - Quat' sheet)",
                               2 + 4 * s + k, fld[1 + 4 * s + k], want);
        }
    return 0;
}

static int csv_number(rd *R, char *s, double *out)
{
    if (R->o.csv_decimal_comma)
        for (char *p = s; *p; p++)
            if (*p == ',')
                *p = '.';
    return parse_double(s, R->c, out);
}

static int csv_row(rd *R, char *line, char sep, long lineno)
{
    char *fld[CSV_NCOL + 8], x[64];
    size_t n = csv_trim(fld, csv_split(line, sep, fld, BF_LEN(fld)));
    if (n != CSV_NCOL)
        return rd_fail(R, lineno, "%zu columns, expected %d like the header",
                       n, CSV_NCOL);
    double fr;
    if (csv_number(R, fld[0], &fr) != 0 || !isfinite(fr) || fr != floor(fr) ||
        fabs(fr) > 9007199254740992.0)
        return rd_fail(R, lineno, "Frame '%s' is not a frame number",
                       excerpt(fld[0], x, sizeof x));
    R->index = (long long)fr;
    R->has_index = 1;
    for (int k = 0; k < 4 * SK_NXSENS; k++)
        if (csv_number(R, fld[1 + k], &R->q[k]) != 0)
            return rd_fail(R, lineno, "frame %lld: column '%s q%d' holds '%s', "
                                      "not a number",
                           R->index, excel_names[k / 4], k % 4,
                           excerpt(fld[1 + k], x, sizeof x));
    if (check_values(R, 1, lineno, R->q, NULL, NULL))
        return R->e->code;
    mvnx_frame f = {R->index, 0, 0, 0, 0, R->q, NULL, NULL, lineno};
    return deliver(R, &f);
}

int mvnx_read_csv(const char *path, double rate_hz, const mvnx_opts *opts,
                  mvnx_header *h, mvnx_frame_cb cb, void *ctx, bf_err *e)
{
    rd R;
    FILE *f = NULL;
    buf line = {0};
    int rc = 0;
    char sep = ',';
    rd_init(&R, path, opts, h, cb, ctx, e);
    h->format = "csv";
    if (!(isfinite(rate_hz) && rate_hz > 0 && rate_hz <= 1e6)) {
        rc = bf_fail(e, BF_EX_USAGE, "%s: a CSV export has no frame rate: a "
                                     "rate in Hz (> 0) must be given",
                     path);
        goto done;
    }
    h->frame_rate = rate_hz;
    h->n_segments = SK_NXSENS;
    for (int s = 0; s < SK_NXSENS; s++)
        h->segment_labels[s] = bf_strdup(sk_xsens_label(s));
    R.c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (!R.c) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "cannot create the C locale");
        goto done;
    }
    R.q = bf_malloc(MVNX_MAX_SEG * 4 * sizeof(double));
    if ((rc = bf_fopen_regular(path, "recording", &f, e)) != 0)
        goto done;
    long lineno = 0;
    int got_header = 0;
    for (;;) {
        int r = csv_line(f, &line);
        lineno++;
        if (r == 0)
            break;
        if (r == -1) {
            rc = rd_fail(&R, lineno, "line longer than %zu bytes: not a CSV "
                                     "export",
                         CSV_LINE_MAX);
            goto done;
        }
        if (r == -2) {
            rc = bf_fail(e, BF_EX_IOERR, "%s: read error", path);
            goto done;
        }
        if (r == -3) {
            rc = rd_fail(&R, lineno, "NUL byte: a binary file, not a CSV "
                                     "export");
            goto done;
        }
        const char *s = line.p;
        while (is_ws(*s))
            s++;
        if (!*s)
            continue; /* blank line */
        if (!got_header) {
            rc = csv_header(&R, line.p, &sep);
            got_header = 1;
        } else {
            rc = csv_row(&R, line.p, sep, lineno);
        }
        if (rc)
            goto done;
    }
    if (!got_header) {
        rc = rd_fail(&R, 0, "the file is empty: not a CSV export");
        goto done;
    }
    rc = finish(&R);
done:
    if (f)
        fclose(f);
    free(line.p);
    rd_free(&R);
    return rc ? rc : e->code;
}

/* --- header -------------------------------------------------------- */

const mvnx_calib *mvnx_find_calib(const mvnx_header *h, const char *type)
{
    for (int i = 0; i < h->n_calib; i++)
        if (strcmp(h->calib[i].type, type) == 0)
            return &h->calib[i];
    return NULL;
}

void mvnx_header_free(mvnx_header *h)
{
    if (!h)
        return;
    free(h->mvn_version);
    free(h->mvn_build);
    free(h->comment);
    free(h->subject_label);
    free(h->rec_date);
    free(h->configuration);
    free(h->subject_comment);
    for (int i = 0; i < h->n_segments; i++)
        free(h->segment_labels[i]);
    for (int i = 0; i < h->n_joints; i++)
        free(h->joint_labels[i]);
    for (int i = 0; i < h->n_calib; i++) {
        free(h->calib[i].orientation);
        free(h->calib[i].position);
    }
    memset(h, 0, sizeof *h);
}
