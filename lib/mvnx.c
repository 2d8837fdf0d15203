/* mvnx.c - streaming MVNX (XML, libxml2's SAX2 push parser) and CSV
 * reader of Xsens MVN exports (see mvnx.h; format: xsens.md 1 and 2.1). */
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

#include <libxml/SAX2.h>
#include <libxml/parser.h>

#include "skel.h"

#define MAX_DEPTH 16               /* element path kept for context */
#define TEXT_MAX ((size_t)8 << 20) /* longest numeric element text */
#define COMMENT_MAX ((size_t)64 << 10)
#define CSV_LINE_MAX ((size_t)1 << 20)
#define CSV_NCOL (1 + 4 * SK_NXSENS)
#define READ_BLOCK ((size_t)256 << 10) /* bytes handed to the parser */
#define MAX_VALUES (MVNX_MAX_SEG * 4)  /* stored values of one element */
#define MAX_DIGITS 18                  /* of a packed number (int64) */
#define IGNORED_MAX 512                /* bytes of the ignored-element list */
#define N_STEPS 4                      /* distinct index steps counted */

/* Elements of the document tree we follow (the path_el stack). */
enum el {
    EL_OTHER, EL_MVNX, EL_MVN, EL_COMMENT, EL_SUBJECT, EL_SEGMENTS,
    EL_SEGMENT, EL_POINTS, EL_POINT, EL_POINT_POS, EL_SENSORS, EL_SENSOR,
    EL_JOINTS, EL_JOINT, EL_ERGOS, EL_ERGO, EL_CONTACTS, EL_CONTACT,
    EL_FRAMES, EL_FRAME, EL_FIELD, EL_MARKER
};

static const mvnx_field_desc fields[MVNX_NFIELD] = {
    {"orientation", "orientation", MVNX_SEGMENTS, 4, "1",
     "segment orientation q_GB, scalar first, segment to global"},
    {"position", "position", MVNX_SEGMENTS, 3, "m",
     "segment origin position in the global frame"},
    {"velocity", "velocity", MVNX_SEGMENTS, 3, "m/s",
     "segment origin velocity in the global frame"},
    {"acceleration", "acceleration", MVNX_SEGMENTS, 3, "m/s^2",
     "segment origin acceleration in the global frame"},
    {"angularVelocity", "angular_velocity", MVNX_SEGMENTS, 3, "rad/s",
     "segment angular velocity in the global frame"},
    {"angularAcceleration", "angular_acceleration", MVNX_SEGMENTS, 3,
     "rad/s^2", "segment angular acceleration in the global frame"},
    {"footContacts", "foot_contacts", MVNX_FOOT_CONTACTS, 1, "1",
     "foot contact flags (1 = contact), in footContactDefinition order"},
    {"sensorFreeAcceleration", "sensor_free_acceleration", MVNX_SENSORS, 3,
     "m/s^2", "sensor acceleration with gravity removed, global frame"},
    {"sensorAcceleration", "sensor_acceleration", MVNX_SENSORS, 3, "m/s^2",
     "sensor acceleration in the sensor frame (MVNX 3)"},
    {"sensorAngularVelocity", "sensor_angular_velocity", MVNX_SENSORS, 3,
     "rad/s", "sensor angular velocity in the sensor frame (MVNX 3)"},
    {"sensorMagneticField", "sensor_magnetic_field", MVNX_SENSORS, 3, "a.u.",
     "magnetic field in the sensor frame, normalised units"},
    {"sensorOrientation", "sensor_orientation", MVNX_SENSORS, 4, "1",
     "sensor orientation q_GS, scalar first, sensor to global"},
    {"jointAngle", "joint_angle", MVNX_JOINTS, 3, "deg",
     "joint angles (x, y, z) of a ZXY Euler sequence, ISB axes"},
    {"jointAngleXZY", "joint_angle_xzy", MVNX_JOINTS, 3, "deg",
     "joint angles (x, y, z) of an XZY Euler sequence"},
    {"jointAngleErgo", "joint_angle_ergo", MVNX_ERGO_JOINTS, 3, "deg",
     "ergonomic joint angles (x, y, z), ZXY"},
    {"jointAngleErgoXZY", "joint_angle_ergo_xzy", MVNX_ERGO_JOINTS, 3, "deg",
     "ergonomic joint angles (x, y, z), XZY"},
    {"centerOfMass", "center_of_mass", MVNX_BODY, 3, "m",
     "centre of mass position in the global frame"},
};

const mvnx_field_desc *mvnx_field_info(int f)
{
    return f >= 0 && f < MVNX_NFIELD ? &fields[f] : NULL;
}

typedef struct buf {
    char *p;
    size_t n, cap;
} buf;

/* One element of the frame being read. */
typedef struct fld_t {
    int seen;            /* in this frame */
    int n;               /* values stored (<= MAX_VALUES) */
    int packable, dec;   /* see mvnx_values */
    double *v;           /* MAX_VALUES */
    long long *m;        /* MAX_VALUES */
    signed char *k;      /* MAX_VALUES: decimals of each value */
} fld_t;

/* State of one read (MVNX or CSV). */
typedef struct rd {
    const char *path;
    mvnx_opts o;
    mvnx_header *h;
    mvnx_frame_cb cb;
    void *ctx;
    bf_err *e;
    locale_t c;              /* "C" locale for strtod_l */
    xmlParserCtxtPtr px;
    int rc;                  /* our refusal (the parser is stopped) */
    /* first libxml2 error */
    int xml_err, final_chunk, err_in_final;
    long xml_line;
    char xml_msg[400];
    /* the start tag being handled */
    const xmlChar **attrs;
    int nattrs;
    /* document structure */
    int depth;               /* of the next element (root = 0) */
    int path_el[MAX_DEPTH];
    int root_seen, root_closed;
    int version_attr;        /* version attribute seen on <mvnx> */
    int subject_seen, segments_seen, segments_done, frames_seen;
    int list_seen[MVNX_NENTITY];
    long seg_count_attr;     /* subject segmentCount, -1 if absent */
    int ent[MVNX_NENTITY];   /* entities per list, -1 while unknown */
    char *point_label;       /* of the <point> being read */
    int point_cap;
    /* text being collected */
    int coll_el, coll_depth, coll_field; /* EL_OTHER when not collecting */
    buf text;
    /* current <frame> */
    int in_frame, normal;
    long frame_line;
    char type[32];
    long long index;
    int has_index, has_time, has_epoch;
    double time_ms;
    long long epoch_ms;
    int time_packable, time_dec;
    long long time_m;
    fld_t f[MVNX_NFIELD];
    const char *field_name[MVNX_NFIELD]; /* interned names seen */
    buf marker;
    int has_marker;
    /* motion frame sequence */
    int first_has_time, first_has_epoch, first_has[MVNX_NFIELD];
    long long first_index, prev_index, stride;
    long long step_v[N_STEPS];
    size_t step_n[N_STEPS], n_steps;
    double first_time, last_time;
    /* candidate gaps: the first steps that differ from the first one */
    struct { long long from, to; long line; } cand[MVNX_MAX_GAPS + 1];
    size_t n_cand;
    char ignored[IGNORED_MAX];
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

static void buf_clear(buf *b)
{
    b->n = 0;
    if (b->p)
        b->p[0] = '\0';
}

static int is_ws(char ch)
{
    return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r';
}

static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,
                               1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                               1e12, 1e13, 1e14, 1e15, 1e16, 1e17,
                               1e18, 1e19, 1e20, 1e21, 1e22};

/* One number token at s (it ends at whitespace or the end of s).
 * A plain decimal ("-0.146731", "12", "1.", ".5") of at most MAX_DIGITS
 * significant digits and 22 decimals gives *plain = 1, *m = the digits as
 * an integer and *k = the decimals: the number is m * 10^-k exactly.  *v is
 * the double strtod gives: when m < 2^53, m and 10^k (k <= 22) are exact
 * doubles and m / 10^k, one IEEE division, is the correctly rounded value
 * (Clinger 1990); else strtod_l itself.  Other numbers
 * (exponents, inf, ...) go to strtod_l with *plain = 0.  Returns 0 on a
 * token that is not a number; *end is past the token. */
static int parse_token(const char *s, locale_t c, double *v, long long *m,
                       int *k, int *plain, const char **end)
{
    const char *p = s;
    int neg = *p == '-';
    if (*p == '-' || *p == '+')
        p++;
    /* the digits, in one tight loop (no overflow check: at most 18 digits
     * are trusted below, longer ones are redone carefully) */
    const char *d = p;
    uint64_t mm = 0;
    while ((unsigned)(*p - '0') < 10u)
        mm = 10 * mm + (uint64_t)(*p++ - '0');
    int kk = 0, ni = (int)(p - d);
    if (*p == '.') {
        const char *f = ++p;
        while ((unsigned)(*p - '0') < 10u)
            mm = 10 * mm + (uint64_t)(*p++ - '0');
        kk = (int)(p - f);
    }
    int digits = ni + kk;
    if (digits > MAX_DIGITS && digits > 0 && (!*p || is_ws(*p))) {
        /* long: leading zeros do not count ("0.0000000000000000001") */
        const char *q = d;
        int lead = 0;
        for (; q < p && (*q == '0' || *q == '.'); q++)
            lead += *q == '0';
        if (digits - lead <= MAX_DIGITS) {
            mm = 0;
            for (q = d; q < p; q++)
                if (*q != '.')
                    mm = 10 * mm + (uint64_t)(*q - '0');
            digits = MAX_DIGITS;
        }
    }
    if (digits > 0 && digits <= MAX_DIGITS && kk <= 22 &&
        (!*p || is_ws(*p))) {
        *m = neg ? -(long long)mm : (long long)mm;
        *k = kk;
        *plain = 1;
        if ((mm >> 53) == 0) {
            double x = (double)mm / p10[kk];
            *v = neg ? -x : x;
        } else {
            *v = strtod_l(s, NULL, c);
        }
        *end = p;
        return 1;
    }
    char *e2;
    double x = strtod_l(s, &e2, c);
    if (e2 == s || (*e2 && !is_ws(*e2)))
        return 0;
    *v = x;
    *m = 0;
    *k = 0;
    *plain = 0;
    *end = e2;
    return 1;
}

/* Finish F's n values: bring every packed value to the most decimals
 * (m * 10^(kmax - k), exact while it fits MAX_DIGITS digits). */
static void pack_values(fld_t *F, int n, int packable, int kmin, int kmax)
{
    F->n = n;
    F->dec = n ? kmax : 0;
    for (int i = 0; packable && kmin < kmax && i < n; i++) {
        int up = kmax - F->k[i];
        long long lim = 999999999999999999LL / (long long)p10[up];
        if (F->m[i] > lim || F->m[i] < -lim)
            packable = 0;
        else
            F->m[i] *= (long long)p10[up];
    }
    F->packable = packable;
}

/* Parse the whitespace-separated numbers of s into F (at most MAX_VALUES
 * stored; values past it are counted).  Returns the count, or -1 on a
 * malformed token (*bad points at it). */
static long parse_values(rd *R, const char *s, fld_t *F, const char **bad)
{
    long n = 0;
    int packable = 1, kmin = 99, kmax = 0;
    for (;;) {
        while (is_ws(*s))
            s++;
        if (!*s)
            break;
        double v;
        long long m;
        int k, plain;
        const char *end;
        if (!parse_token(s, R->c, &v, &m, &k, &plain, &end)) {
            *bad = s;
            return -1;
        }
        if (n < MAX_VALUES) {
            F->v[n] = v;
            F->m[n] = m;
            F->k[n] = (signed char)k;
        }
        packable &= plain;
        if (k < kmin)
            kmin = k;
        if (k > kmax)
            kmax = k;
        n++;
        s = end;
    }
    pack_values(F, n < MAX_VALUES ? (int)n : MAX_VALUES, packable, kmin, kmax);
    return n;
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

static long long gcd_ll(long long a, long long b)
{
    while (b) {
        long long r = a % b;
        a = b;
        b = r;
    }
    return a;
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

/* Label of entity i of list `ent`, or "?". */
static const char *ent_label(const mvnx_header *h, int ent, int i)
{
    char *const *l = NULL;
    int n = 0;
    switch (ent) {
    case MVNX_SEGMENTS: l = h->segment_labels; n = h->n_segments; break;
    case MVNX_JOINTS: l = h->joint_labels; n = h->n_joints; break;
    case MVNX_SENSORS: l = h->sensor_labels; n = h->n_sensors; break;
    case MVNX_ERGO_JOINTS: l = h->ergo_labels; n = h->n_ergo; break;
    case MVNX_FOOT_CONTACTS: l = h->contact_labels; n = h->n_contacts; break;
    default: return "body";
    }
    if (n > MVNX_MAX_LIST && ent != MVNX_SEGMENTS && ent != MVNX_JOINTS)
        n = MVNX_MAX_LIST;
    return i >= 0 && i < n && l[i] ? l[i] : "?";
}

static const char *ent_noun(int ent)
{
    static const char *const nouns[MVNX_NENTITY] = {
        "segment", "sensor", "joint", "ergonomic joint", "foot contact",
        "body"};
    return ent >= 0 && ent < MVNX_NENTITY ? nouns[ent] : "entity";
}

/* Finite values and unit segment quaternions (|norm - 1| <=
 * max_norm_error). */
static int check_values(rd *R, int normal, long line)
{
    char d[96];
    const mvnx_header *h = R->h;
    const double *q = R->f[MVNX_ORIENTATION].v;
    for (int s = 0; s < h->n_segments; s++) {
        const double *x = q + 4 * s;
        if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]) ||
            !isfinite(x[3]))
            return rd_fail(R, line,
                           "%s: orientation of segment %d (%s) is not finite "
                           "(%g, %g, %g, %g)",
                           frame_desc(R, normal, d, sizeof d), s + 1,
                           ent_label(h, MVNX_SEGMENTS, s), x[0], x[1], x[2],
                           x[3]);
        double nrm = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] +
                          x[3] * x[3]);
        if (!(fabs(nrm - 1.0) <= R->o.max_norm_error))
            return rd_fail(R, line,
                           "%s: orientation of segment %d (%s) is not a unit "
                           "quaternion: (%g, %g, %g, %g) has norm %.6g "
                           "(|norm - 1| > %g)",
                           frame_desc(R, normal, d, sizeof d), s + 1,
                           ent_label(h, MVNX_SEGMENTS, s), x[0], x[1], x[2],
                           x[3], nrm, R->o.max_norm_error);
    }
    for (int f = 1; f < MVNX_NFIELD; f++) {
        const fld_t *F = &R->f[f];
        if (!F->seen || F->packable) /* plain decimals are finite */
            continue;
        for (int k = 0; k < F->n; k++)
            if (!isfinite(F->v[k])) {
                int ent = fields[f].entity, i = k / fields[f].components;
                return rd_fail(R, line, "%s: %s of %s %d (%s) is not finite",
                               frame_desc(R, normal, d, sizeof d),
                               fields[f].element, ent_noun(ent), i + 1,
                               ent_label(h, ent, i));
            }
    }
    return 0;
}

/* Count an index step; keep the first steps that differ from the first
 * one as candidate gaps. */
static void note_step(rd *R, long long from, long long to, long line)
{
    long long step = to - from;
    R->n_steps++;
    R->stride = R->stride ? gcd_ll(R->stride, step) : step;
    int k = 0;
    for (; k < N_STEPS && R->step_n[k]; k++)
        if (R->step_v[k] == step)
            break;
    if (k < N_STEPS) {
        R->step_v[k] = step;
        R->step_n[k]++;
    }
    if ((R->n_steps == 1 || step != R->step_v[0]) &&
        R->n_cand < BF_LEN(R->cand)) {
        R->cand[R->n_cand].from = from;
        R->cand[R->n_cand].to = to;
        R->cand[R->n_cand].line = line;
        R->n_cand++;
    }
}

/* Gaps against the final stride: n_gaps, n_missing and (gaps != NULL) a
 * description of the first ones. */
static void count_gaps(rd *R, char *gaps, size_t ng, size_t *listed)
{
    mvnx_header *h = R->h;
    long long g = R->stride > 0 ? R->stride : 1;
    size_t regular = 0;
    for (int k = 0; k < N_STEPS; k++)
        if (R->step_n[k] && R->step_v[k] == g)
            regular = R->step_n[k];
    h->index_stride = R->stride;
    h->n_gaps = R->n_steps - regular;
    h->n_missing = R->n_steps ? (R->prev_index - R->first_index) / g -
                                    (long long)R->n_steps
                              : 0;
    if (!gaps)
        return;
    gaps[0] = '\0';
    *listed = 0;
    for (size_t i = 0; i < R->n_cand && *listed < MVNX_MAX_GAPS; i++) {
        long long a = R->cand[i].from + g, b = R->cand[i].to - g;
        if (R->cand[i].to - R->cand[i].from == g)
            continue;
        size_t len = strlen(gaps);
        char one[128];
        if (a == b)
            snprintf(one, sizeof one, "%s%lld (line %ld)", len ? ", " : "", a,
                     R->cand[i].line);
        else if (g == 1)
            snprintf(one, sizeof one, "%s%lld-%lld (line %ld)",
                     len ? ", " : "", a, b, R->cand[i].line);
        else
            snprintf(one, sizeof one, "%s%lld-%lld every %lld (line %ld)",
                     len ? ", " : "", a, b, g, R->cand[i].line);
        snprintf(gaps + len, ng - len, "%s", one);
        (*listed)++;
    }
}

/* Index order, consistency of optional parts, then the callback. */
static int deliver(rd *R, mvnx_frame *f)
{
    mvnx_header *h = R->h;
    for (int k = 0; k < MVNX_NFIELD; k++) {
        const fld_t *F = &R->f[k];
        mvnx_values *v = &f->field[k];
        v->n = F->seen ? F->n : 0;
        v->v = F->seen ? F->v : NULL;
        v->packed = F->seen && F->packable ? F->m : NULL;
        v->decimals = F->seen ? F->dec : 0;
    }
    if (h->n_frames == 0) {
        R->first_has_time = f->has_time;
        R->first_has_epoch = f->has_epoch;
        for (int k = 0; k < MVNX_NFIELD; k++) {
            R->first_has[k] = f->field[k].n > 0;
            h->has_field[k] = R->first_has[k];
        }
        R->first_index = f->index;
        R->first_time = f->time_ms;
    } else {
        int had[2] = {R->first_has_time, R->first_has_epoch};
        int has[2] = {f->has_time, f->has_epoch};
        static const char *const what[2] = {"a time attribute",
                                            "an ms attribute"};
        for (int i = 0; i < 2; i++)
            if (had[i] != has[i])
                return rd_fail(R, f->line,
                               "motion frame index %lld %s %s but the first "
                               "motion frame %s: inconsistent export",
                               f->index, has[i] ? "has" : "lacks", what[i],
                               had[i] ? "has it" : "does not");
        for (int k = 0; k < MVNX_NFIELD; k++)
            if (R->first_has[k] != (f->field[k].n > 0))
                return rd_fail(R, f->line,
                               "motion frame index %lld %s %s but the first "
                               "motion frame %s: inconsistent export",
                               f->index, R->first_has[k] ? "lacks" : "has",
                               fields[k].element,
                               R->first_has[k] ? "has it" : "does not");
        if (f->index <= R->prev_index)
            return rd_fail(R, f->line,
                           "motion frame index %lld follows index %lld: "
                           "indices must increase",
                           f->index, R->prev_index);
        note_step(R, R->prev_index, f->index, f->line);
    }
    R->prev_index = f->index;
    R->last_time = f->time_ms;
    h->n_frames++;
    h->n_markers += f->marker != NULL;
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
    char gaps[700];
    size_t listed = 0;
    if (h->n_frames == 0)
        return rd_fail(R, 0, "no motion frames (type=\"normal\") in the "
                             "file: nothing to import");
    count_gaps(R, gaps, sizeof gaps, &listed);
    if (R->first_has_time && R->last_time > R->first_time)
        h->time_rate = 1000.0 * (double)(R->prev_index - R->first_index) /
                       (R->last_time - R->first_time);
    if (h->n_gaps && !R->o.allow_gaps)
        return rd_fail(R, 0,
                       "%zu gap%s in the motion frame index, %lld frame%s "
                       "missing: %s%s (dropped frames in the recording; "
                       "re-export, or accept gaps explicitly)",
                       h->n_gaps, h->n_gaps == 1 ? "" : "s", h->n_missing,
                       h->n_missing == 1 ? "" : "s",
                       listed ? gaps : "(not listed)",
                       h->n_gaps > listed ? ", ..." : "");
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
    for (int i = 0; i < MVNX_NENTITY; i++)
        R->ent[i] = -1;
    R->ent[MVNX_BODY] = 1;
    for (int k = 0; k < MVNX_NFIELD; k++) {
        R->f[k].v = bf_malloc(MAX_VALUES * sizeof(double));
        R->f[k].m = bf_malloc(MAX_VALUES * sizeof(long long));
        R->f[k].k = bf_malloc(MAX_VALUES);
    }
    memset(h, 0, sizeof *h);
    h->n_sensors = h->n_ergo = h->n_contacts = -1;
}

static void rd_free(rd *R)
{
    free(R->text.p);
    free(R->marker.p);
    free(R->point_label);
    for (int k = 0; k < MVNX_NFIELD; k++) {
        free(R->f[k].v);
        free(R->f[k].m);
        free(R->f[k].k);
    }
    if (R->c)
        freelocale(R->c);
}

/* --- MVNX ---------------------------------------------------------- */

/* Stop the parser with our refusal rc (already recorded in R->e). */
static void stop(rd *R, int rc)
{
    if (rc && !R->rc) {
        R->rc = rc;
        xmlStopParser(R->px);
    }
}

static long cur_line(rd *R)
{
    return (long)xmlSAX2GetLineNumber(R->px);
}

/* Raw value of attribute `name` of the start tag being handled (not
 * NUL-terminated: *len bytes), or NULL. */
static const char *attr_raw(rd *R, const char *name, size_t *len)
{
    for (int i = 0; i < R->nattrs; i++) {
        const xmlChar **a = R->attrs + 5 * i;
        if (!a[2] && strcmp((const char *)a[0], name) == 0) {
            *len = (size_t)(a[4] - a[3]);
            return (const char *)a[3];
        }
    }
    return NULL;
}

/* Attribute value as a malloc'd string (NULL if absent).  libxml2 leaves
 * '&' as "&#38;" in attribute values when entities are not replaced:
 * decode it, so the value is the text the file means. */
static char *attr_dup(rd *R, const char *name)
{
    size_t n;
    const char *v = attr_raw(R, name, &n);
    if (!v)
        return NULL;
    char *s = bf_malloc(n + 1), *o = s;
    for (size_t i = 0; i < n;) {
        if (n - i >= 5 && memcmp(v + i, "&#38;", 5) == 0) {
            *o++ = '&';
            i += 5;
        } else {
            *o++ = v[i++];
        }
    }
    *o = '\0';
    return s;
}

/* Short attribute (a number) copied into out; 0 if absent or too long
 * (then out holds a truncated copy for messages, and *present = 1). */
static int attr_num(rd *R, const char *name, char *out, size_t cap,
                    int *present)
{
    size_t n;
    const char *v = attr_raw(R, name, &n);
    *present = v != NULL;
    if (!v) {
        out[0] = '\0';
        return 0;
    }
    size_t k = n < cap - 1 ? n : cap - 1;
    memcpy(out, v, k);
    out[k] = '\0';
    return n < cap - 1;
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
    char v[64], x[64];
    int present, ok = attr_num(R, "version", v, sizeof v, &present);
    long long ver = 0;
    if (!present)
        return 0;
    R->version_attr = 1;
    if (!ok || parse_ll(v, &ver) != 0)
        return rd_fail(R, cur_line(R), "MVNX version '%s' is not a number",
                       excerpt(v, x, sizeof x));
    R->h->version = (int)ver;
    if (ver == 2)
        return refuse_v2(R);
    if (ver != 3 && ver != 4)
        return rd_fail(R, cur_line(R),
                       "MVNX version %lld is not supported (versions 3 "
                       "and 4 are)",
                       ver);
    return 0;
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
    char fr[64], sc[64], x[64];
    int has_fr, has_sc;
    int ok_fr = attr_num(R, "frameRate", fr, sizeof fr, &has_fr);
    int ok_sc = attr_num(R, "segmentCount", sc, sizeof sc, &has_sc);
    double rate = 0;
    long long n = 0;
    if (!has_fr)
        return rd_fail(R, line, "<subject> has no frameRate attribute");
    if (!ok_fr || parse_double(fr, R->c, &rate) != 0 || !isfinite(rate) ||
        rate <= 0 || rate > 1e6)
        return rd_fail(R, line, "<subject> frameRate '%s' is not a rate in Hz",
                       excerpt(fr, x, sizeof x));
    if (has_sc && (!ok_sc || parse_ll(sc, &n) != 0 || n < 1 ||
                   n > MVNX_MAX_SEG))
        return rd_fail(R, line, "<subject> segmentCount '%s' is not 1..%d",
                       excerpt(sc, x, sizeof x), MVNX_MAX_SEG);
    h->frame_rate = rate;
    R->seg_count_attr = has_sc ? (long)n : -1;
    /* originalFilename is deliberately not read (PII, xsens.md 1.3). */
    h->subject_label = attr_dup(R, "label");
    h->rec_date = attr_dup(R, "recDate");
    h->configuration = attr_dup(R, "configuration");
    return 0;
}

/* A <segment>, <joint>, <sensor>, <ergonomicJointAngle> or
 * <contactDefinition> of a header list. */
static int label_start(rd *R, int ent, const char *what)
{
    mvnx_header *h = R->h;
    int *n, max = ent == MVNX_SEGMENTS ? MVNX_MAX_SEG
                  : ent == MVNX_JOINTS ? MVNX_MAX_JOINT
                                       : MVNX_MAX_LIST;
    char **labels;
    switch (ent) {
    case MVNX_SEGMENTS: n = &h->n_segments; labels = h->segment_labels; break;
    case MVNX_JOINTS: n = &h->n_joints; labels = h->joint_labels; break;
    case MVNX_SENSORS: n = &h->n_sensors; labels = h->sensor_labels; break;
    case MVNX_ERGO_JOINTS: n = &h->n_ergo; labels = h->ergo_labels; break;
    default: n = &h->n_contacts; labels = h->contact_labels; break;
    }
    if (*n < 0)
        *n = 0;
    if (*n >= max)
        return rd_fail(R, cur_line(R), "more than %d %s elements", max, what);
    char *l = attr_dup(R, "label");
    if (!l || !*l) {
        free(l);
        return rd_fail(R, cur_line(R), "<%s> %d has no label", what, *n + 1);
    }
    labels[(*n)++] = l;
    return 0;
}

/* A <point label><pos_b|pos_s>x y z</...></point> of the current
 * segment. */
static int point_end(rd *R)
{
    mvnx_header *h = R->h;
    fld_t *F = &R->f[MVNX_POSITION]; /* scratch: no frame is being read */
    const char *bad = NULL;
    char x[64];
    long n = parse_values(R, R->text.p ? R->text.p : "", F, &bad);
    if (n != 3)
        return rd_fail(R, cur_line(R), "segment %s point %s: %s (expected "
                       "3 coordinates)", h->segment_labels[h->n_segments - 1],
                       R->point_label ? R->point_label : "?",
                       n < 0 ? excerpt(bad, x, sizeof x) : "wrong count");
    if (h->n_points >= MVNX_MAX_POINT)
        return rd_fail(R, cur_line(R), "more than %d segment points",
                       MVNX_MAX_POINT);
    if (h->n_points == R->point_cap) {
        R->point_cap = R->point_cap ? 2 * R->point_cap : 128;
        h->point_labels = bf_realloc(h->point_labels,
                                     (size_t)R->point_cap * sizeof(char *));
        h->point_segment = bf_realloc(h->point_segment,
                                      (size_t)R->point_cap * sizeof(int));
        h->point_pos = bf_realloc(h->point_pos,
                                  (size_t)R->point_cap * 3 * sizeof(double));
    }
    int i = h->n_points++;
    h->point_labels[i] = bf_strdup(R->point_label ? R->point_label : "");
    h->point_segment[i] = h->n_segments - 1;
    memcpy(h->point_pos + 3 * i, F->v, 3 * sizeof(double));
    return 0;
}

/* Entity counts are fixed at <frames>: the lists, else the frames' count
 * attributes (checked against the lists), else left to the first motion
 * frame. */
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
    static const struct { const char *attr; int ent; } counts[3] = {
        {"segmentCount", MVNX_SEGMENTS}, {"sensorCount", MVNX_SENSORS},
        {"jointCount", MVNX_JOINTS}};
    R->ent[MVNX_SEGMENTS] = h->n_segments;
    R->list_seen[MVNX_SEGMENTS] = 1;
    int listed[MVNX_NENTITY] = {h->n_segments, h->n_sensors, h->n_joints,
                                h->n_ergo, h->n_contacts, 1};
    for (int e = 1; e < MVNX_BODY; e++)
        if (R->list_seen[e])
            R->ent[e] = listed[e] < 0 ? 0 : listed[e];
    for (int i = 0; i < 3; i++) {
        char v[64];
        int present, ok = attr_num(R, counts[i].attr, v, sizeof v, &present);
        long long n = -1;
        if (!present)
            continue;
        int e = counts[i].ent;
        if (!ok || parse_ll(v, &n) != 0 || n < 0 ||
            n > (e == MVNX_SEGMENTS ? MVNX_MAX_SEG : MVNX_MAX_LIST))
            return rd_fail(R, line, "<frames> %s='%s' is not a count",
                           counts[i].attr, v);
        if (R->list_seen[e] && n != R->ent[e])
            return rd_fail(R, line, "<frames> %s='%s' but <%s> lists %d",
                           counts[i].attr, v,
                           e == MVNX_SEGMENTS  ? "segments"
                           : e == MVNX_SENSORS ? "sensors"
                                               : "joints",
                           R->ent[e]);
        if (!R->list_seen[e])
            R->ent[e] = (int)n;
    }
    h->n_joints = R->ent[MVNX_JOINTS] > 0 ? R->ent[MVNX_JOINTS] : 0;
    h->n_sensors = R->ent[MVNX_SENSORS];
    h->n_ergo = R->ent[MVNX_ERGO_JOINTS];
    h->n_contacts = R->ent[MVNX_FOOT_CONTACTS];
    return 0;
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
    char t[64], x[64];
    R->in_frame = 1;
    R->frame_line = line;
    for (int k = 0; k < MVNX_NFIELD; k++)
        R->f[k].seen = 0;
    R->has_index = R->has_time = R->has_epoch = 0;
    R->has_marker = 0;
    buf_clear(&R->marker);
    int present, ok = attr_num(R, "type", t, sizeof t, &present);
    if (!present)
        return rd_fail(R, line, "<frame> has no type attribute");
    ok = ok && type_ok(t);
    snprintf(R->type, sizeof R->type, "%.31s", ok ? t : "?");
    if (!ok)
        return rd_fail(R, line, "<frame> type '%s' is not a frame type",
                       excerpt(t, x, sizeof x));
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
    char v[64];
    ok = attr_num(R, "index", v, sizeof v, &present);
    if (!present)
        return rd_fail(R, line, "motion frame without an index attribute");
    if (!ok || parse_ll(v, &R->index) != 0)
        return rd_fail(R, line, "motion frame index '%s' is not an integer",
                       excerpt(v, x, sizeof x));
    R->has_index = 1;
    ok = attr_num(R, "time", v, sizeof v, &present);
    if (present) {
        const char *s = v, *end;
        int plain, k = 0;
        while (is_ws(*s))
            s++;
        if (!ok || !parse_token(s, R->c, &R->time_ms, &R->time_m, &k, &plain,
                                &end) ||
            *end || !isfinite(R->time_ms))
            return rd_fail(R, line, "motion frame index %lld: time '%s' is "
                                    "not a number of ms",
                           R->index, excerpt(v, x, sizeof x));
        R->time_packable = plain;
        R->time_dec = k;
        R->has_time = 1;
    }
    ok = attr_num(R, "ms", v, sizeof v, &present);
    if (present) {
        if (!ok || parse_ll(v, &R->epoch_ms) != 0)
            return rd_fail(R, line, "motion frame index %lld: ms '%s' is not "
                                    "an integer (epoch ms)",
                           R->index, excerpt(v, x, sizeof x));
        R->has_epoch = 1;
    }
    return 0;
}

/* Parse the collected text of a per-frame element. */
static int field_end(rd *R, int f)
{
    const mvnx_field_desc *d = &fields[f];
    fld_t *F = &R->f[f];
    int comp = d->components;
    char fd[96], x[64];
    const char *bad = NULL;
    if (F->seen)
        return rd_fail(R, R->frame_line, "%s: two <%s> elements",
                       frame_desc(R, R->normal, fd, sizeof fd), d->element);
    long n = parse_values(R, R->text.p ? R->text.p : "", F, &bad);
    if (n < 0)
        return rd_fail(R, R->frame_line, "%s: <%s> holds '%s', not a number",
                       frame_desc(R, R->normal, fd, sizeof fd), d->element,
                       excerpt(bad, x, sizeof x));
    if (n == 0 && f != MVNX_ORIENTATION && f != MVNX_POSITION)
        return 0; /* an empty placeholder (<velocity/>): not exported */
    int ent = R->ent[d->entity];
    if (ent < 0) { /* no list and no count: the first motion frame tells */
        if (R->h->n_frames > 0 || n % comp != 0 || n / comp > MVNX_MAX_LIST)
            return rd_fail(R, R->frame_line,
                           "%s: <%s> has %ld values: not a whole number of "
                           "%ss (%d values each) and the file lists none",
                           frame_desc(R, R->normal, fd, sizeof fd),
                           d->element, n, ent_noun(d->entity), comp);
        ent = R->ent[d->entity] = (int)(n / comp);
        mvnx_header *h = R->h;
        if (d->entity == MVNX_SENSORS)
            h->n_sensors = ent;
        else if (d->entity == MVNX_JOINTS)
            h->n_joints = ent;
        else if (d->entity == MVNX_ERGO_JOINTS)
            h->n_ergo = ent;
        else if (d->entity == MVNX_FOOT_CONTACTS)
            h->n_contacts = ent;
    }
    if (n != (long)ent * comp)
        return rd_fail(R, R->frame_line,
                       "%s: <%s> has %ld values, expected %d (%d %ss x %d)",
                       frame_desc(R, R->normal, fd, sizeof fd), d->element, n,
                       ent * comp, ent, ent_noun(d->entity), comp);
    F->seen = 1;
    return 0;
}

static int frame_end(rd *R)
{
    mvnx_header *h = R->h;
    char d[96];
    R->in_frame = 0;
    int got_or = R->f[MVNX_ORIENTATION].seen, got_pos = R->f[MVNX_POSITION].seen;
    if (!got_or || !got_pos)
        return rd_fail(R, R->frame_line, "%s has no <%s>",
                       frame_desc(R, R->normal, d, sizeof d),
                       got_or ? "position" : "orientation");
    if (check_values(R, R->normal, R->frame_line))
        return R->e->code;
    size_t ns = (size_t)h->n_segments;
    if (!R->normal) {
        mvnx_calib *c = &h->calib[h->n_calib++];
        snprintf(c->type, sizeof c->type, "%s", R->type);
        c->orientation = bf_malloc(ns * 4 * sizeof(double));
        c->position = bf_malloc(ns * 3 * sizeof(double));
        memcpy(c->orientation, R->f[MVNX_ORIENTATION].v,
               ns * 4 * sizeof(double));
        memcpy(c->position, R->f[MVNX_POSITION].v, ns * 3 * sizeof(double));
        return 0;
    }
    mvnx_frame f;
    memset(&f, 0, sizeof f);
    f.index = R->index;
    f.has_time = R->has_time;
    f.time_ms = R->time_ms;
    f.time_packable = R->has_time && R->time_packable;
    f.time_packed = R->time_m;
    f.time_decimals = R->time_dec;
    f.has_epoch = R->has_epoch;
    f.epoch_ms = R->epoch_ms;
    f.orientation = R->f[MVNX_ORIENTATION].v;
    f.position = R->f[MVNX_POSITION].v;
    f.joint_angle = R->f[MVNX_JOINT_ANGLE].seen && h->n_joints
                        ? R->f[MVNX_JOINT_ANGLE].v
                        : NULL;
    f.line = R->frame_line;
    f.marker = R->has_marker ? (R->marker.p ? R->marker.p : "") : NULL;
    return deliver(R, &f);
}

static void collect(rd *R, int el, int depth, int field)
{
    R->coll_el = el;
    R->coll_depth = depth;
    R->coll_field = field;
    buf_clear(&R->text);
}

/* Remember an element of a frame that is not imported (once). */
static void note_ignored(rd *R, const char *name)
{
    size_t n = strlen(name), have = strlen(R->ignored);
    for (const char *p = R->ignored; (p = strstr(p, name)) != NULL; p += n)
        if ((p == R->ignored || p[-1] == ' ') && (p[n] == ' ' || !p[n]))
            return;
    if (have + n + 2 < sizeof R->ignored && n < 64)
        snprintf(R->ignored + have, sizeof R->ignored - have, "%s%s",
                 have ? " " : "", name);
}

static int element_start(rd *R, int depth, const char *name)
{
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
    int parent = R->path_el[depth - 1], el = EL_OTHER, rc = 0, field = -1;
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
    case EL_SUBJECT: {
        static const struct { const char *name; int el, ent; } lists[] = {
            {"segments", EL_SEGMENTS, MVNX_SEGMENTS},
            {"sensors", EL_SENSORS, MVNX_SENSORS},
            {"joints", EL_JOINTS, MVNX_JOINTS},
            {"ergonomicJointAngles", EL_ERGOS, MVNX_ERGO_JOINTS},
            {"footContactDefinition", EL_CONTACTS, MVNX_FOOT_CONTACTS}};
        if (!strcmp(name, "comment")) {
            el = EL_COMMENT;
        } else if (!strcmp(name, "frames")) {
            el = EL_FRAMES;
            rc = frames_start(R);
        } else {
            for (size_t i = 0; i < BF_LEN(lists); i++)
                if (!strcmp(name, lists[i].name)) {
                    el = lists[i].el;
                    if (R->frames_seen)
                        rc = rd_fail(R, cur_line(R), "<%s> after <frames>",
                                     name);
                    else if (R->list_seen[lists[i].ent])
                        rc = rd_fail(R, cur_line(R), "more than one <%s>",
                                     name);
                    R->list_seen[lists[i].ent] = 1;
                    if (lists[i].ent == MVNX_SEGMENTS)
                        R->segments_seen = 1;
                }
        }
        break;
    }
    case EL_SEGMENTS:
        if (!strcmp(name, "segment")) {
            el = EL_SEGMENT;
            rc = label_start(R, MVNX_SEGMENTS, "segment");
        }
        break;
    case EL_SEGMENT:
        if (!strcmp(name, "points"))
            el = EL_POINTS;
        break;
    case EL_POINTS:
        if (!strcmp(name, "point")) {
            el = EL_POINT;
            free(R->point_label);
            R->point_label = attr_dup(R, "label");
        }
        break;
    case EL_POINT:
        if (!strcmp(name, "pos_b") || !strcmp(name, "pos_s"))
            el = EL_POINT_POS;
        break;
    case EL_SENSORS:
        if (!strcmp(name, "sensor")) {
            el = EL_SENSOR;
            rc = label_start(R, MVNX_SENSORS, "sensor");
        }
        break;
    case EL_JOINTS:
        if (!strcmp(name, "joint")) {
            el = EL_JOINT;
            rc = label_start(R, MVNX_JOINTS, "joint");
        }
        break;
    case EL_ERGOS:
        if (!strcmp(name, "ergonomicJointAngle")) {
            el = EL_ERGO;
            rc = label_start(R, MVNX_ERGO_JOINTS, "ergonomicJointAngle");
        }
        break;
    case EL_CONTACTS:
        if (!strcmp(name, "contactDefinition")) {
            el = EL_CONTACT;
            rc = label_start(R, MVNX_FOOT_CONTACTS, "contactDefinition");
        }
        break;
    case EL_FRAMES:
        if (!strcmp(name, "frame")) {
            el = EL_FRAME;
            rc = frame_start(R);
        }
        break;
    case EL_FRAME:
        /* libxml2 interns element names: a pointer seen once is the same
         * element again (the strcmp loop runs once per name) */
        for (int f = 0; f < MVNX_NFIELD && field < 0; f++)
            if (name == R->field_name[f])
                field = f;
        for (int f = 0; f < MVNX_NFIELD && field < 0; f++)
            if (!strcmp(name, fields[f].element)) {
                field = f;
                R->field_name[f] = name;
            }
        if (field == MVNX_ORIENTATION || field == MVNX_POSITION ||
            (field >= 0 && R->normal))
            el = EL_FIELD;
        else if (R->normal && !strcmp(name, "marker"))
            el = EL_MARKER;
        else if (R->normal)
            note_ignored(R, name);
        break;
    default:
        break;
    }
    R->path_el[depth] = el;
    if (el == EL_COMMENT || el == EL_FIELD || el == EL_POINT_POS ||
        el == EL_MARKER)
        collect(R, el, depth, field);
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
        } else if (el == EL_FIELD) {
            rc = field_end(R, R->coll_field);
        } else if (el == EL_POINT_POS) {
            rc = point_end(R);
        } else if (el == EL_MARKER) {
            if (R->has_marker)
                buf_add(&R->marker, "\n", 1, MVNX_MARKER_MAX);
            R->has_marker = 1;
            size_t room = MVNX_MARKER_MAX - R->marker.n;
            buf_add(&R->marker, R->text.p ? R->text.p : "",
                    R->text.n < room ? R->text.n : room, MVNX_MARKER_MAX);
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

/* --- SAX2 callbacks ------------------------------------------------ */

static void sx_start(void *ctx, const xmlChar *local, const xmlChar *prefix,
                     const xmlChar *uri, int nns, const xmlChar **ns,
                     int nattrs, int ndefaulted, const xmlChar **attrs)
{
    rd *R = ctx;
    (void)prefix, (void)uri, (void)nns, (void)ns, (void)ndefaulted;
    if (R->rc)
        return;
    R->attrs = attrs;
    R->nattrs = nattrs;
    int rc = element_start(R, R->depth++, local ? (const char *)local : "");
    R->attrs = NULL;
    R->nattrs = 0;
    stop(R, rc);
}

static void sx_end(void *ctx, const xmlChar *local, const xmlChar *prefix,
                   const xmlChar *uri)
{
    rd *R = ctx;
    (void)local, (void)prefix, (void)uri;
    if (R->rc)
        return;
    stop(R, element_end(R, --R->depth));
}

/* Text directly inside the element being collected. */
static void sx_chars(void *ctx, const xmlChar *ch, int len)
{
    rd *R = ctx;
    if (R->rc || R->coll_el == EL_OTHER || R->depth != R->coll_depth + 1)
        return;
    size_t n = (size_t)len;
    if (R->coll_el == EL_COMMENT || R->coll_el == EL_MARKER) {
        size_t max = R->coll_el == EL_COMMENT ? COMMENT_MAX : MVNX_MARKER_MAX;
        size_t room = max - R->text.n;
        buf_add(&R->text, (const char *)ch, n < room ? n : room, max);
        return;
    }
    if (buf_add(&R->text, (const char *)ch, n, TEXT_MAX)) {
        char d[96];
        stop(R, rd_fail(R, R->frame_line, "%s: element text longer than %zu "
                                          "bytes",
                        frame_desc(R, R->normal, d, sizeof d), TEXT_MAX));
    }
}

/* A comment inside a number list separates values (as a node boundary). */
static void sx_comment(void *ctx, const xmlChar *value)
{
    rd *R = ctx;
    (void)value;
    if (R->coll_el != EL_OTHER && R->coll_el != EL_COMMENT &&
        R->depth == R->coll_depth + 1)
        sx_chars(ctx, (const xmlChar *)" ", 1);
}

static void sx_doctype(void *ctx, const xmlChar *name, const xmlChar *eid,
                       const xmlChar *sid)
{
    rd *R = ctx;
    (void)name, (void)eid, (void)sid;
    stop(R, rd_fail(R, cur_line(R),
                    "the file has a DOCTYPE: MVN never writes one, and DTDs "
                    "and entities are refused (not an MVN export)"));
}

static void sx_reference(void *ctx, const xmlChar *name)
{
    rd *R = ctx;
    (void)name;
    stop(R, rd_fail(R, cur_line(R), "entity references are refused"));
}

static void sx_error(void *ctx, xmlErrorPtr err)
{
    rd *R = ctx;
    if (!err || R->xml_err || err->level < XML_ERR_ERROR)
        return;
    R->xml_err = 1;
    R->err_in_final = R->final_chunk;
    R->xml_line = err->line;
    snprintf(R->xml_msg, sizeof R->xml_msg, "%s",
             err->message ? err->message : "error");
    size_t n = strlen(R->xml_msg);
    for (size_t i = 0; i < n; i++)
        if (R->xml_msg[i] == '\n' || R->xml_msg[i] == '\r')
            R->xml_msg[i] = ' ';
    while (n && (R->xml_msg[n - 1] == '\n' || R->xml_msg[n - 1] == ' '))
        R->xml_msg[--n] = '\0';
}

/* Report a libxml2 error in a useful way: an error at the end of the
 * input with the root still open is a truncated file. */
static int xml_fail(rd *R)
{
    char where[160] = "";
    const char *msg = R->xml_err ? R->xml_msg : "parse error";
    if (R->h->n_frames)
        snprintf(where, sizeof where, " (last complete motion frame: index "
                                      "%lld)",
                 R->prev_index);
    if (!R->root_seen)
        return rd_fail(R, R->xml_line, "no XML root element: not an MVNX "
                                       "file (%s)",
                       msg);
    if (!R->root_closed && R->err_in_final) {
        char at[128] = "";
        if (R->in_frame && R->normal && R->has_index)
            snprintf(at, sizeof at, ", at motion frame index %lld", R->index);
        return rd_fail(R, R->xml_line, "the file ends before </mvnx>: "
                                       "truncated%s%s",
                       at, where);
    }
    return rd_fail(R, R->xml_line, "not well-formed XML%s%s: %s",
                   R->root_closed ? "" : " (or truncated)", where, msg);
}

/* Feed the open file to the parser, block by block. */
static int parse_fd(rd *R, int fd)
{
    xmlSAXHandler sax;
    memset(&sax, 0, sizeof sax);
    sax.initialized = XML_SAX2_MAGIC;
    sax.startElementNs = sx_start;
    sax.endElementNs = sx_end;
    sax.characters = sx_chars;
    sax.ignorableWhitespace = sx_chars;
    sax.comment = sx_comment;
    sax.internalSubset = sx_doctype;
    sax.reference = sx_reference;
    sax.serror = sx_error;
    char *blk = bf_malloc(READ_BLOCK);
    int rc = 0;
    ssize_t k;
    do
        k = read(fd, blk, READ_BLOCK);
    while (k < 0 && errno == EINTR);
    if (k < 0) {
        rc = bf_fail(R->e, BF_EX_IOERR, "%s: read error: %s", R->path,
                     strerror(errno));
        goto done;
    }
    /* the first bytes tell the parser the encoding */
    int first = k < 4 ? (int)k : 4;
    R->px = xmlCreatePushParserCtxt(&sax, R, blk, first, R->path);
    if (!R->px) {
        rc = bf_fail(R->e, BF_EX_SOFTWARE, "%s: cannot create an XML parser",
                     R->path);
        goto done;
    }
    /* No DTD loading, no entity substitution, no network; default size
     * limits (no XML_PARSE_HUGE: an MVNX text node is a few KB). */
    xmlCtxtUseOptions(R->px, XML_PARSE_NONET | XML_PARSE_NOCDATA);
    const char *p = blk + first;
    size_t n = (size_t)k - (size_t)first;
    for (;;) {
        if (n && xmlParseChunk(R->px, p, (int)n, 0) != 0)
            break;
        if (R->rc || R->xml_err)
            break;
        do
            k = read(fd, blk, READ_BLOCK);
        while (k < 0 && errno == EINTR);
        if (k < 0) {
            rc = bf_fail(R->e, BF_EX_IOERR, "%s: read error: %s", R->path,
                         strerror(errno));
            goto done;
        }
        if (k == 0) {
            R->final_chunk = 1;
            xmlParseChunk(R->px, NULL, 0, 1);
            break;
        }
        p = blk;
        n = (size_t)k;
    }
    if (R->rc)
        rc = R->rc;
    else if (R->xml_err || !R->px->wellFormed)
        rc = xml_fail(R);
done:
    free(blk);
    return rc;
}

int mvnx_read(const char *path, const mvnx_opts *opts, mvnx_header *h,
              mvnx_frame_cb cb, void *ctx, bf_err *e)
{
    rd R;
    int fd = -1, rc = 0;
    rd_init(&R, path, opts, h, cb, ctx, e);
    h->format = "mvnx";
    rc = bf_open_regular(path, "recording", &fd, e);
    if (rc)
        goto done;
    struct stat st;
    if (fstat(fd, &st) == 0 && st.st_size == 0) {
        rc = rd_fail(&R, 0, "the file is empty (0 bytes): not an MVNX file");
        goto done;
    }
    R.c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (!R.c) {
        rc = bf_fail(e, BF_EX_SOFTWARE, "cannot create the C locale");
        goto done;
    }
    rc = parse_fd(&R, fd);
    if (rc)
        goto done;
    if (!R.root_seen) {
        rc = rd_fail(&R, 0, "no <mvnx> root element: not an MVNX file");
        goto done;
    }
    if (!R.subject_seen) {
        rc = rd_fail(&R, 0, "no <subject> element: not an MVN export");
        goto done;
    }
    rc = finish(&R);
    if (rc == 0 && R.ignored[0])
        h->ignored_elements = bf_strdup(R.ignored);
done:
    if (R.px)
        xmlFreeParserCtxt(R.px);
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

/* One number of a CSV cell into value slot i of F (decimal comma
 * optional); 0 or -1. */
static int csv_value(rd *R, char *s, fld_t *F, int i, int *packable,
                     int *kmin, int *kmax)
{
    if (R->o.csv_decimal_comma)
        for (char *p = s; *p; p++)
            if (*p == ',')
                *p = '.';
    while (is_ws(*s))
        s++;
    const char *end;
    long long m;
    int k, plain;
    if (!*s || !parse_token(s, R->c, &F->v[i], &m, &k, &plain, &end))
        return -1;
    while (is_ws(*end))
        end++;
    if (*end)
        return -1;
    F->m[i] = m;
    F->k[i] = (signed char)k;
    *packable &= plain;
    if (k < *kmin)
        *kmin = k;
    if (k > *kmax)
        *kmax = k;
    return 0;
}

static int csv_row(rd *R, char *line, char sep, long lineno)
{
    char *fld[CSV_NCOL + 8], x[64];
    size_t n = csv_trim(fld, csv_split(line, sep, fld, BF_LEN(fld)));
    if (n != CSV_NCOL)
        return rd_fail(R, lineno, "%zu columns, expected %d like the header",
                       n, CSV_NCOL);
    double fr;
    if (R->o.csv_decimal_comma)
        for (char *p = fld[0]; *p; p++)
            if (*p == ',')
                *p = '.';
    if (parse_double(fld[0], R->c, &fr) != 0 || !isfinite(fr) ||
        fr != floor(fr) || fabs(fr) > 9007199254740992.0)
        return rd_fail(R, lineno, "Frame '%s' is not a frame number",
                       excerpt(fld[0], x, sizeof x));
    R->index = (long long)fr;
    R->has_index = 1;
    fld_t *F = &R->f[MVNX_ORIENTATION];
    int packable = 1, kmin = 99, kmax = 0;
    for (int k = 0; k < 4 * SK_NXSENS; k++)
        if (csv_value(R, fld[1 + k], F, k, &packable, &kmin, &kmax) != 0)
            return rd_fail(R, lineno, "frame %lld: column '%s q%d' holds '%s', "
                                      "not a number",
                           R->index, excel_names[k / 4], k % 4,
                           excerpt(fld[1 + k], x, sizeof x));
    pack_values(F, 4 * SK_NXSENS, packable, kmin, kmax);
    F->seen = 1;
    if (check_values(R, 1, lineno))
        return R->e->code;
    mvnx_frame f;
    memset(&f, 0, sizeof f);
    f.index = R->index;
    f.orientation = F->v;
    f.line = lineno;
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
    for (int i = 0; i < MVNX_MAX_LIST; i++) {
        free(h->sensor_labels[i]);
        free(h->ergo_labels[i]);
        free(h->contact_labels[i]);
    }
    for (int i = 0; i < h->n_points; i++)
        free(h->point_labels[i]);
    free(h->point_labels);
    free(h->point_segment);
    free(h->point_pos);
    free(h->ignored_elements);
    for (int i = 0; i < h->n_calib; i++) {
        free(h->calib[i].orientation);
        free(h->calib[i].position);
    }
    memset(h, 0, sizeof *h);
}
