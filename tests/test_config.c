/* test_config.c - config module: accessors, located errors, unknown keys,
 * --set, emit round trip, locale independence, paths. */
#include "harness.h"
#include "bf.h"
#include "config.h"

#include <limits.h>
#include <locale.h>
#include <unistd.h>

/* Load text or fail the test (returns NULL then). */
static cfg_doc *load(th_state *t, const char *text)
{
    cfg_doc *d = NULL;
    bf_err e;
    bf_err_clear(&e);
    if (!TH_CHECK(t, cfg_load_string("c.yaml", text, &d, &e) == 0))
        fprintf(stderr, "     %s\n", e.msg);
    return d;
}

/* e holds an error with code `code` whose message contains `want`. */
static int has_err(th_state *t, const bf_err *e, int code, const char *want,
                   int line)
{
    int ok = e->code == code && strstr(e->msg, want) != NULL;
    th_report(t, ok, __FILE__, line, want);
    if (!ok)
        fprintf(stderr, "     got code %d: '%s'\n", e->code, e->msg);
    return ok;
}
#define HAS_ERR(t, e, code, want) has_err((t), (e), (code), (want), __LINE__)

/* Loading text fails with a message containing want. */
static void load_fails(th_state *t, const char *text, const char *want,
                       int line)
{
    cfg_doc *d = NULL;
    bf_err e;
    bf_err_clear(&e);
    int rc = cfg_load_string("c.yaml", text, &d, &e);
    th_report(t, rc == BF_EX_USAGE && d == NULL, __FILE__, line,
              "load fails with 64");
    has_err(t, &e, BF_EX_USAGE, want, line);
    cfg_free(d);
}
#define LOAD_FAILS(t, text, want) load_fails((t), (text), (want), __LINE__)

static void test_doubles(th_state *t)
{
    cfg_doc *d = load(t, "sim:\n  dt: 0.001\n  t_end: 1e1\n  gain: -.5\n"
                         "  big: .inf\n  neg: -.inf\n  hex: 0x10\n"
                         "  nul: ~\n  plus: +2.5\n");
    if (!d)
        return;
    cfg_sec *s = cfg_sub(cfg_root(d), "sim", "simulation");
    bf_err e;
    bf_err_clear(&e);
    double x;
    TH_CHECK(t, cfg_double_gt(s, "dt", 0.01, 0, INFINITY, "step", &x, &e) == 0);
    TH_CHECK(t, x == 0.001);
    TH_CHECK(t, cfg_double(s, "t_end", 5, 0, 100, NULL, &x, &e) == 0);
    TH_CHECK(t, x == 10);
    TH_CHECK(t, cfg_double(s, "gain", 1, -INFINITY, INFINITY, NULL, &x, &e) == 0);
    TH_CHECK(t, x == -0.5);
    TH_CHECK(t, cfg_double(s, "big", 1, 0, INFINITY, NULL, &x, &e) == 0);
    TH_CHECK(t, isinf(x) && x > 0);
    TH_CHECK(t, cfg_double(s, "neg", 1, -INFINITY, 0, NULL, &x, &e) == 0);
    TH_CHECK(t, isinf(x) && x < 0);
    TH_CHECK(t, cfg_double(s, "hex", 1, 0, INFINITY, NULL, &x, &e) == 0);
    TH_CHECK(t, x == 16);
    TH_CHECK(t, cfg_double(s, "nul", 2.5, 0, INFINITY, NULL, &x, &e) == 0);
    TH_CHECK(t, x == 2.5); /* explicit null = default */
    TH_CHECK(t, cfg_double(s, "plus", 0, 0, INFINITY, NULL, &x, &e) == 0);
    TH_CHECK(t, x == 2.5);
    TH_CHECK(t, cfg_double(s, "absent", 0.25, 0, 1, NULL, &x, &e) == 0);
    TH_CHECK(t, x == 0.25);
    TH_EQ(t, e.code, 0);
    TH_CHECK(t, cfg_finish(s, &e) == 0);
    cfg_free(d);
}

/* One bad value under sim.key: reading it with fn fails with `want`. */
typedef int (*reader)(cfg_sec *, const char *, bf_err *);
static void bad_value(th_state *t, const char *yaml, reader fn,
                      const char *want, int line)
{
    cfg_doc *d = NULL;
    bf_err e;
    bf_err_clear(&e);
    if (cfg_load_string("configs/x.yaml", yaml, &d, &e)) {
        th_report(t, 0, __FILE__, line, e.msg);
        return;
    }
    cfg_sec *s = cfg_sub(cfg_root(d), "sim", NULL);
    int rc = fn(s, "dt", &e);
    th_report(t, rc == BF_EX_USAGE, __FILE__, line, "returns 64");
    has_err(t, &e, BF_EX_USAGE, want, line);
    cfg_free(d);
}
#define BAD(t, yaml, fn, want) bad_value((t), (yaml), (fn), (want), __LINE__)

static int rd_pos(cfg_sec *s, const char *k, bf_err *e)
{
    double x;
    return cfg_double_gt(s, k, 1, 0, INFINITY, NULL, &x, e);
}
static int rd_unit(cfg_sec *s, const char *k, bf_err *e)
{
    double x;
    return cfg_double(s, k, 0.5, 0, 1, NULL, &x, e);
}
static int rd_gt_max(cfg_sec *s, const char *k, bf_err *e)
{
    double x;
    return cfg_double_gt(s, k, 0.5, 0, 2, NULL, &x, e);
}
static int rd_max(cfg_sec *s, const char *k, bf_err *e)
{
    double x;
    return cfg_double(s, k, 0, -INFINITY, 3, NULL, &x, e);
}
static int rd_any(cfg_sec *s, const char *k, bf_err *e)
{
    double x;
    return cfg_double(s, k, 0, -INFINITY, INFINITY, NULL, &x, e);
}
static int rd_int(cfg_sec *s, const char *k, bf_err *e)
{
    long x;
    return cfg_int(s, k, 3, 1, 45, NULL, &x, e);
}
static int rd_int_min(cfg_sec *s, const char *k, bf_err *e)
{
    long x;
    return cfg_int(s, k, 3, 0, LONG_MAX, NULL, &x, e);
}
static int rd_bool(cfg_sec *s, const char *k, bf_err *e)
{
    int x;
    return cfg_bool(s, k, 0, NULL, &x, e);
}
static int rd_str(cfg_sec *s, const char *k, bf_err *e)
{
    const char *x;
    return cfg_string(s, k, "a", NULL, &x, e);
}
static int rd_path(cfg_sec *s, const char *k, bf_err *e)
{
    const char *x;
    return cfg_path(s, k, NULL, NULL, &x, e);
}
static const char *const methods[] = {"rk4", "euler", "midpoint", NULL};
static int rd_enum(cfg_sec *s, const char *k, bf_err *e)
{
    int x;
    return cfg_enum(s, k, methods, 0, NULL, &x, e);
}
static int rd_enum_req(cfg_sec *s, const char *k, bf_err *e)
{
    int x;
    return cfg_enum(s, k, methods, -1, NULL, &x, e);
}
static int rd_doubles(cfg_sec *s, const char *k, bf_err *e)
{
    const double *x;
    size_t n;
    return cfg_doubles(s, k, NULL, 0, NULL, &x, &n, e);
}
static int rd_strings(cfg_sec *s, const char *k, bf_err *e)
{
    const char *const *x;
    size_t n;
    return cfg_strings(s, k, NULL, 0, NULL, &x, &n, e);
}
static int rd_seq(cfg_sec *s, const char *k, bf_err *e)
{
    return cfg_seq_size(s, k, e) < 0 ? e->code : 0;
}
static int rd_seq_entry(cfg_sec *s, const char *k, bf_err *e)
{
    cfg_sec *x;
    return cfg_seq_entry(s, k, 1, &x, e);
}
static int rd_seq_scalar(cfg_sec *s, const char *k, bf_err *e)
{
    const char *x;
    return cfg_seq_scalar(s, k, 0, &x, e);
}
static int rd_sub(cfg_sec *s, const char *k, bf_err *e)
{
    double x;
    return cfg_double(cfg_sub(s, k, NULL), "a", 0, 0, 1, NULL, &x, e);
}

static void test_bad_values(th_state *t)
{
    const char *abc = "# comment\nsim:\n  dt: abc\n";
    BAD(t, abc, rd_pos,
        "configs/x.yaml:3:7: sim.dt: expected a number > 0, got 'abc'");
    BAD(t, "sim:\n  dt: 0\n", rd_pos, "sim.dt: expected a number > 0, got '0'");
    BAD(t, "sim:\n  dt: -1e-3\n", rd_pos, "got '-1e-3'");
    BAD(t, "sim:\n  dt: 1.5\n", rd_unit,
        "2:7: sim.dt: expected a number in [0, 1], got '1.5'");
    BAD(t, "sim:\n  dt: 2.5\n", rd_gt_max, "expected a number in (0, 2]");
    BAD(t, "sim:\n  dt: 4\n", rd_max, "expected a number <= 3");
    BAD(t, "sim:\n  dt: .nan\n", rd_any, "expected a number, got '.nan'");
    BAD(t, "sim:\n  dt: \"0.5\"\n", rd_unit,
        "got the quoted string \"0.5\"");
    BAD(t, "sim:\n  dt: [1, 2]\n", rd_unit, "expected a number in [0, 1], "
                                           "got a sequence");
    BAD(t, "sim:\n  dt: {a: 1}\n", rd_unit, "got a mapping");
    BAD(t, "sim:\n  dt: 1e999\n", rd_any, "sim.dt: number 1e999 is too large");
    BAD(t, "sim:\n  dt: 1,5\n", rd_any, "got '1,5'");
    BAD(t, "sim:\n  dt: 1_000\n", rd_any, "got '1_000'");
    BAD(t, "sim:\n  dt: inf\n", rd_any, "got 'inf'");
    BAD(t, "sim:\n  dt: 46\n", rd_int, "sim.dt: expected an integer in [1, 45], "
                                      "got '46'");
    BAD(t, "sim:\n  dt: 2.0\n", rd_int, "expected an integer in [1, 45], "
                                       "got '2.0'");
    BAD(t, "sim:\n  dt: -1\n", rd_int_min, "expected an integer >= 0, got '-1'");
    BAD(t, "sim:\n  dt: 99999999999999999999\n", rd_int_min,
        "expected an integer >= 0");
    BAD(t, "sim:\n  dt: 1\n", rd_bool, "sim.dt: expected true or false, "
                                      "got '1'");
    BAD(t, "sim:\n  dt: \"true\"\n", rd_bool, "expected true or false");
    BAD(t, "sim:\n  dt: [a]\n", rd_str, "sim.dt: expected a string, got a "
                                       "sequence");
    BAD(t, "sim:\n  dt: ''\n", rd_path, "expected a non-empty file path");
    BAD(t, "sim:\n  dt: rk5\n", rd_enum,
        "2:7: sim.dt: expected one of rk4, euler, midpoint, got 'rk5'; did "
        "you mean 'rk4'?");
    BAD(t, "sim:\n  dt: zzzzzz\n", rd_enum,
        "expected one of rk4, euler, midpoint, got 'zzzzzz'");
    BAD(t, "sim:\n  x: 1\n", rd_enum_req,
        "sim: missing key 'dt' (one of rk4, euler, midpoint)");
    BAD(t, "sim:\n  dt: [1, x, 3]\n", rd_doubles,
        "2:11: sim.dt[1]: expected a number, got 'x'");
    BAD(t, "sim:\n  dt: {a: 1}\n", rd_doubles, "sim.dt: expected a list of "
                                              "numbers");
    BAD(t, "sim:\n  dt: [a, [b]]\n", rd_strings,
        "sim.dt[1]: expected a string, got a sequence");
    BAD(t, "sim:\n  dt: 3\n", rd_seq, "sim.dt: expected a sequence");
    BAD(t, "sim:\n  dt:\n    - a: 1\n    - 7\n", rd_seq_entry,
        "4:7: sim.dt[1]: expected a mapping (key: value lines), got '7'");
    BAD(t, "sim:\n  dt:\n    - {a: 1}\n", rd_seq_scalar,
        "3:7: sim.dt[0]: expected a scalar, got a mapping");
    BAD(t, "sim:\n  dt: 5\n", rd_sub,
        "2:7: sim.dt: expected a mapping (key: value lines), got '5'");
    BAD(t, "sim: 3\n", rd_any, "1:6: sim: expected a mapping");
}

static void test_int_bool_string(th_state *t)
{
    cfg_doc *d = load(t, "a: 12\nb: -0x10\nc: 0x1F\nd: 0o17\n"
                         "t1: yes\nt2: True\nt3: on\nf1: no\nf2: FALSE\n"
                         "s1: hello world\ns2: \"3\"\ns3: 'x: y'\n"
                         "e1: euler\n");
    if (!d)
        return;
    cfg_sec *r = cfg_root(d);
    bf_err e;
    bf_err_clear(&e);
    long l;
    int b;
    const char *str;
    TH_CHECK(t, cfg_int(r, "a", 0, 0, 100, NULL, &l, &e) == 0 && l == 12);
    TH_CHECK(t, cfg_int(r, "b", 0, LONG_MIN, LONG_MAX, NULL, &l, &e) != 0);
    bf_err_clear(&e);
    TH_CHECK(t, cfg_int(r, "c", 0, 0, 100, NULL, &l, &e) == 0 && l == 31);
    TH_CHECK(t, cfg_int(r, "d", 0, 0, 100, NULL, &l, &e) == 0 && l == 15);
    TH_CHECK(t, cfg_int(r, "zz", 7, 0, 100, NULL, &l, &e) == 0 && l == 7);
    TH_CHECK(t, cfg_bool(r, "t1", 0, NULL, &b, &e) == 0 && b == 1);
    TH_CHECK(t, cfg_bool(r, "t2", 0, NULL, &b, &e) == 0 && b == 1);
    TH_CHECK(t, cfg_bool(r, "t3", 0, NULL, &b, &e) == 0 && b == 1);
    TH_CHECK(t, cfg_bool(r, "f1", 1, NULL, &b, &e) == 0 && b == 0);
    TH_CHECK(t, cfg_bool(r, "f2", 1, NULL, &b, &e) == 0 && b == 0);
    TH_CHECK(t, cfg_bool(r, "zz2", 1, NULL, &b, &e) == 0 && b == 1);
    TH_CHECK(t, cfg_string(r, "s1", NULL, NULL, &str, &e) == 0 &&
                    !strcmp(str, "hello world"));
    TH_CHECK(t, cfg_string(r, "s2", NULL, NULL, &str, &e) == 0 &&
                    !strcmp(str, "3"));
    TH_CHECK(t, cfg_string(r, "s3", NULL, NULL, &str, &e) == 0 &&
                    !strcmp(str, "x: y"));
    TH_CHECK(t, cfg_string(r, "s4", "dflt", NULL, &str, &e) == 0 &&
                    !strcmp(str, "dflt"));
    TH_CHECK(t, cfg_string(r, "s5", NULL, NULL, &str, &e) == 0 && !str);
    int m;
    TH_CHECK(t, cfg_enum(r, "e1", methods, 0, NULL, &m, &e) == 0 && m == 1);
    TH_CHECK(t, cfg_enum(r, "e2", methods, 2, NULL, &m, &e) == 0 && m == 2);
    TH_CHECK(t, cfg_finish(r, &e) == 0);
    char *y = cfg_emit(r, 0);
    TH_CHECK(t, !strcmp(y, "a: 12\nb: null\nc: 31\nd: 15\nzz: 7\nt1: true\nt2: true\n"
                           "t3: true\nf1: false\nf2: false\nzz2: true\n"
                           "s1: hello world\ns2: \"3\"\ns3: \"x: y\"\n"
                           "s4: dflt\ns5: null\ne1: euler\ne2: midpoint\n"));
    free(y);
    cfg_free(d);
}

static void test_unknown_keys(th_state *t)
{
    cfg_doc *d = load(t, "sim:\n  dt: 0.1\n  dtt: 3\n");
    if (!d)
        return;
    cfg_sec *s = cfg_sub(cfg_root(d), "sim", NULL);
    bf_err e;
    bf_err_clear(&e);
    double x;
    cfg_double(s, "dt", 0.1, 0, 1, NULL, &x, &e);
    cfg_double(s, "t_end", 1, 0, 100, NULL, &x, &e);
    TH_CHECK(t, cfg_finish(s, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE,
            "c.yaml:3:3: unknown key 'dtt' in sim; did you mean 'dt'?");
    cfg_free(d);

    /* nested: sim.runs.turn.gian, no close match lists the known keys */
    d = load(t, "sim:\n  runs:\n    turn:\n      gian: 1\n      qqqqqq: 2\n");
    if (!d)
        return;
    s = cfg_sub(cfg_root(d), "sim", NULL);
    cfg_sec *runs = cfg_sub(s, "runs", NULL);
    bf_err_clear(&e);
    TH_EQ(t, cfg_map_size(runs, &e), 1);
    cfg_sec *turn;
    TH_CHECK(t, cfg_map_entry(runs, 0, &turn, &e) == 0);
    TH_CHECK(t, !strcmp(cfg_name(turn), "sim.runs.turn"));
    cfg_double(turn, "gain", 1, 0, 10, NULL, &x, &e);
    cfg_double(turn, "phase", 1, 0, 10, NULL, &x, &e);
    TH_CHECK(t, cfg_finish(s, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE,
            "c.yaml:4:7: unknown key 'gian' in sim.runs.turn; did you mean "
            "'gain'?");
    bf_err_clear(&e);
    cfg_double(turn, "gian", 1, 0, 10, NULL, &x, &e);
    TH_CHECK(t, cfg_finish(s, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "5:7: unknown key 'qqqqqq' in sim.runs.turn "
                                "(known keys: gain, phase, gian)");
    cfg_free(d);

    /* a section that takes no keys; an unread section is not checked */
    d = load(t, "a:\n  x: 1\nb:\n  y: 2\n");
    if (!d)
        return;
    bf_err_clear(&e);
    cfg_sec *a = cfg_sub(cfg_root(d), "a", NULL);
    TH_CHECK(t, cfg_finish(a, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "2:3: unknown key 'x' in a (this section "
                                "takes no keys)");
    cfg_free(d);

    /* cfg_check_keys at the top level */
    d = load(t, "sim: {}\nsimm: {}\n");
    if (!d)
        return;
    bf_err_clear(&e);
    const char *const top[] = {"sim", "pca", "name"};
    TH_CHECK(t, cfg_check_keys(cfg_root(d), top, 3, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "c.yaml:2:1: unknown key 'simm' at the top "
                                "level; did you mean 'sim'?");
    cfg_free(d);
}

static void test_closest(th_state *t)
{
    const char *const c[] = {"dt", "t_end", "method", "frequency", "gain"};
    TH_CHECK(t, !strcmp(cfg_closest("dtt", c, 5), "dt"));
    TH_CHECK(t, !strcmp(cfg_closest("t_edn", c, 5), "t_end")); /* swap */
    TH_CHECK(t, !strcmp(cfg_closest("Method", c, 5), "method"));
    TH_CHECK(t, !strcmp(cfg_closest("frequncy", c, 5), "frequency"));
    TH_CHECK(t, !strcmp(cfg_closest("gian", c, 5), "gain"));
    TH_CHECK(t, cfg_closest("xyz", c, 5) == NULL);
    TH_CHECK(t, cfg_closest("mthd", c, 5) == NULL); /* 2 edits of 4 */
    TH_CHECK(t, cfg_closest("dt", c, 0) == NULL);
}

static void test_sequences(th_state *t)
{
    cfg_doc *d = load(t, "f: [0.1, 0.2, 1e-3]\none: 5\n"
                         "names: [Neck.phi, '*Hip.*', \"a b\"]\nname1: x\n"
                         "terms:\n  - pc: 1\n    amp: 0.2\n  - {pc: 2}\n"
                         "  -\n"
                         "words:\n  - 3\n  - \"3\"\n  - w\n");
    if (!d)
        return;
    cfg_sec *r = cfg_root(d);
    bf_err e;
    bf_err_clear(&e);
    const double *v;
    size_t n;
    const double def[] = {1, 2};
    TH_CHECK(t, cfg_doubles(r, "f", def, 2, NULL, &v, &n, &e) == 0);
    TH_CHECK(t, n == 3 && v[0] == 0.1 && v[1] == 0.2 && v[2] == 1e-3);
    TH_CHECK(t, cfg_doubles(r, "one", def, 2, NULL, &v, &n, &e) == 0);
    TH_CHECK(t, n == 1 && v[0] == 5);
    TH_CHECK(t, cfg_doubles(r, "dflt", def, 2, NULL, &v, &n, &e) == 0);
    TH_CHECK(t, n == 2 && v[0] == 1 && v[1] == 2);
    TH_CHECK(t, cfg_doubles(r, "none", NULL, 0, NULL, &v, &n, &e) == 0);
    TH_CHECK(t, n == 0 && v != NULL);
    const char *const *sv;
    const char *const sdef[] = {"x y", "z"};
    TH_CHECK(t, cfg_strings(r, "names", NULL, 0, NULL, &sv, &n, &e) == 0);
    TH_CHECK(t, n == 3 && !strcmp(sv[0], "Neck.phi") &&
                    !strcmp(sv[1], "*Hip.*") && !strcmp(sv[2], "a b"));
    TH_CHECK(t, cfg_strings(r, "name1", NULL, 0, NULL, &sv, &n, &e) == 0);
    TH_CHECK(t, n == 1 && !strcmp(sv[0], "x"));
    TH_CHECK(t, cfg_strings(r, "sdflt", sdef, 2, NULL, &sv, &n, &e) == 0);
    TH_CHECK(t, n == 2 && !strcmp(sv[1], "z"));
    TH_EQ(t, cfg_seq_size(r, "terms", &e), 3);
    TH_EQ(t, cfg_seq_size(r, "absent", &e), 0);
    long pc;
    double amp;
    cfg_sec *it;
    TH_CHECK(t, cfg_seq_entry(r, "terms", 0, &it, &e) == 0);
    TH_CHECK(t, !strcmp(cfg_name(it), "terms[0]"));
    TH_CHECK(t, cfg_int(it, "pc", 0, 1, 45, NULL, &pc, &e) == 0 && pc == 1);
    TH_CHECK(t, cfg_double(it, "amp", 0, 0, 1, NULL, &amp, &e) == 0 &&
                    amp == 0.2);
    cfg_sec *again;
    TH_CHECK(t, cfg_seq_entry(r, "terms", 0, &again, &e) == 0 && again == it);
    TH_CHECK(t, cfg_seq_entry(r, "terms", 1, &it, &e) == 0);
    TH_CHECK(t, cfg_int(it, "pc", 0, 1, 45, NULL, &pc, &e) == 0 && pc == 2);
    TH_CHECK(t, cfg_double(it, "amp", 0.5, 0, 1, NULL, &amp, &e) == 0 &&
                    amp == 0.5);
    TH_CHECK(t, cfg_seq_entry(r, "terms", 2, &it, &e) == 0); /* null item */
    TH_CHECK(t, cfg_int(it, "pc", 9, 1, 45, NULL, &pc, &e) == 0 && pc == 9);
    TH_EQ(t, cfg_seq_size(r, "words", &e), 3);
    const char *w;
    TH_CHECK(t, cfg_seq_scalar(r, "words", 0, &w, &e) == 0 && !strcmp(w, "3"));
    TH_CHECK(t, cfg_seq_scalar(r, "words", 2, &w, &e) == 0 && !strcmp(w, "w"));
    TH_EQ(t, e.code, 0);
    TH_CHECK(t, cfg_seq_entry(r, "terms", 3, &it, &e) == BF_EX_SOFTWARE);
    bf_err_clear(&e);
    TH_CHECK(t, cfg_finish(r, &e) == 0);
    char *y = cfg_emit(r, 0);
    const char *want =
        "f: [0.1, 0.2, 0.001]\none: [5]\ndflt: [1, 2]\nnone: []\n"
        "names: [Neck.phi, \"*Hip.*\", a b]\nname1: [x]\nsdflt: [x y, z]\n"
        "terms:\n  - pc: 1\n    amp: 0.2\n  - pc: 2\n    amp: 0.5\n"
        "  - pc: 9\nabsent: []\nwords: [3, \"3\", w]\n";
    if (!TH_CHECK(t, !strcmp(y, want)))
        fprintf(stderr, "---\n%s---\n", y);
    free(y);
    cfg_free(d);
}

static void test_user_maps(th_state *t)
{
    cfg_doc *d = load(t, "runs:\n  zeta: {amp: 1}\n  alpha:\n    amp: 2\n"
                         "  mid:\n"
                         "pat:\n  Neck.theta: 15\n  RightHip.phi: -25\n"
                         "bad:\n  x: 3\n");
    if (!d)
        return;
    cfg_sec *r = cfg_root(d);
    bf_err e;
    bf_err_clear(&e);
    cfg_sec *runs = cfg_sub(r, "runs", "named runs");
    TH_EQ(t, cfg_map_size(runs, &e), 3);
    const char *order[] = {"zeta", "alpha", "mid"};
    const double amps[] = {1, 2, 7};
    for (size_t i = 0; i < 3; i++) {
        cfg_sec *k;
        double a;
        TH_CHECK(t, !strcmp(cfg_map_key(runs, i), order[i]));
        TH_CHECK(t, cfg_map_entry(runs, i, &k, &e) == 0);
        TH_CHECK(t, k == cfg_sub(runs, order[i], NULL));
        TH_CHECK(t, cfg_double(k, "amp", 7, 0, 10, NULL, &a, &e) == 0);
        TH_CHECK(t, a == amps[i]);
    }
    TH_CHECK(t, cfg_map_key(runs, 3) == NULL);
    cfg_sec *pat = cfg_sub(r, "pat", NULL);
    int np = cfg_map_size(pat, &e);
    TH_EQ(t, np, 2);
    double sum = 0;
    for (int i = 0; i < np; i++) {
        double v;
        cfg_double(pat, cfg_map_key(pat, (size_t)i), 0, -180, 180, NULL, &v,
                   &e);
        sum += v;
    }
    TH_CHECK(t, sum == -10);
    cfg_sec *bad = cfg_sub(r, "bad", NULL), *k;
    TH_CHECK(t, cfg_map_entry(bad, 0, &k, &e) == BF_EX_USAGE && !k);
    HAS_ERR(t, &e, BF_EX_USAGE, "c.yaml:10:6: bad.x: expected a mapping");
    bf_err_clear(&e);
    cfg_sec *sc = cfg_sub(cfg_sub(r, "pat", NULL), "Neck.theta", NULL);
    TH_EQ(t, cfg_map_size(sc, &e), -1);
    HAS_ERR(t, &e, BF_EX_USAGE, "7:15: pat.Neck.theta: expected a mapping");
    cfg_free(d);

    d = load(t, "runs:\n  b: {}\n  a: {}\n");
    if (!d)
        return;
    bf_err_clear(&e);
    runs = cfg_sub(cfg_root(d), "runs", NULL);
    for (int i = 0; i < cfg_map_size(runs, &e); i++) {
        cfg_map_entry(runs, (size_t)i, &k, &e);
        long l;
        cfg_int(k, "n", i, 0, 9, NULL, &l, &e);
    }
    char *y = cfg_emit(cfg_root(d), 0);
    TH_CHECK(t, !strcmp(y, "runs:\n  b:\n    n: 0\n  a:\n    n: 1\n"));
    free(y);
    cfg_free(d);
}

static void test_kind_where_sub(th_state *t)
{
    cfg_doc *d = load(t, "a: 1\nb: [1]\nc: {x: 1}\nd:\ne: \"null\"\n"
                         "sec:\n  inner:\n    deep: 4\n");
    if (!d)
        return;
    cfg_sec *r = cfg_root(d);
    TH_EQ(t, cfg_kind(r, "a"), CFG_SCALAR);
    TH_EQ(t, cfg_kind(r, "b"), CFG_SEQ);
    TH_EQ(t, cfg_kind(r, "c"), CFG_MAP);
    TH_EQ(t, cfg_kind(r, "d"), CFG_NULL);
    TH_EQ(t, cfg_kind(r, "e"), CFG_SCALAR);
    TH_EQ(t, cfg_kind(r, "zz"), CFG_ABSENT);
    TH_CHECK(t, !strcmp(cfg_where(r, "b"), "c.yaml:2:4"));
    TH_CHECK(t, !strcmp(cfg_where(r, "zz"), cfg_where(r, NULL)));
    /* elements of a sequence: kind and place of each */
    TH_EQ(t, cfg_item_kind(r, "b", 0), CFG_SCALAR);
    TH_EQ(t, cfg_item_kind(r, "b", 1), CFG_ABSENT);
    TH_EQ(t, cfg_item_kind(r, "a", 0), CFG_ABSENT);
    TH_CHECK(t, !strcmp(cfg_where_item(r, "b", 0), "c.yaml:2:5"));
    TH_CHECK(t, !strcmp(cfg_where_item(r, "b", 1), "c.yaml:2:4"));
    TH_CHECK(t, !cfg_was_read(r, "b"));
    cfg_sec *sec = cfg_sub(r, "sec", "a section");
    TH_CHECK(t, cfg_sub(r, "sec", NULL) == sec);
    cfg_sec *inner = cfg_sub(sec, "inner", NULL);
    TH_CHECK(t, !strcmp(cfg_name(inner), "sec.inner"));
    TH_CHECK(t, !strcmp(cfg_where(inner, "deep"), "c.yaml:8:11"));
    cfg_sec *none = cfg_sub(inner, "none", NULL);
    TH_CHECK(t, !strcmp(cfg_where(none, NULL), cfg_where(inner, NULL)));
    bf_err e;
    bf_err_clear(&e);
    long l;
    TH_CHECK(t, cfg_int(inner, "deep", 0, 0, 9, NULL, &l, &e) == 0 && l == 4);
    TH_CHECK(t, cfg_int(none, "x", 2, 0, 9, NULL, &l, &e) == 0 && l == 2);
    /* null sections read as empty ones */
    cfg_sec *dn = cfg_sub(r, "d", NULL);
    TH_CHECK(t, cfg_int(dn, "x", 3, 0, 9, NULL, &l, &e) == 0 && l == 3);
    TH_CHECK(t, cfg_finish(sec, &e) == 0);
    char *y = cfg_emit(sec, 1); /* access order: none before deep */
    TH_CHECK(t, !strcmp(y, "inner:\n  none:\n    x: 2\n  deep: 4\n"));
    free(y);
    y = cfg_emit(r, 0);
    TH_CHECK(t, !strcmp(y, "sec:\n  inner:\n    none:\n"
                           "      x: 2\n    deep: 4\nd:\n  x: 3\n"));
    free(y);
    y = cfg_emit(r, 1);
    TH_CHECK(t, !strcmp(y, "# a section\nsec:\n  inner:\n    none:\n"
                           "      x: 2\n    deep: 4\nd:\n  x: 3\n"));
    free(y);
    cfg_free(d);
}

static void test_syntax_and_structure(th_state *t)
{
    LOAD_FAILS(t, "a: 1\nb: [1, 2\nc: 3\n", "c.yaml:");
    LOAD_FAILS(t, "a: 1\nb: [1, 2\nc: 3\n", ": YAML syntax error: ");
    LOAD_FAILS(t, "a: 1\n  b: 2\n", "c.yaml:2:4: YAML syntax error: mapping "
                                    "values are not allowed");
    LOAD_FAILS(t, "a:\n\tb: 1\n", "c.yaml:2:1: YAML syntax error: found "
                                  "character that cannot start any token "
                                  "(a tab: indent with spaces)");
    LOAD_FAILS(t, "a: \"unterminated\n", "YAML syntax error");
    LOAD_FAILS(t, "a: 1\nb: 2\na: 3\n", "c.yaml:3:1: duplicate key 'a' "
                                        "(first at line 1)");
    LOAD_FAILS(t, "s:\n  x: 1\n  x: 2\n", "c.yaml:3:3: duplicate key 'x'");
    LOAD_FAILS(t, "- 1\n- 2\n", "c.yaml:1:1: the top level of a config must be "
                                "a mapping (key: value lines), got a sequence");
    LOAD_FAILS(t, "hello\n", "got 'hello'");
    LOAD_FAILS(t, "a: 1\n---\nb: 2\n", "c.yaml:2:1: only one YAML document");
    LOAD_FAILS(t, "a: *nope\n", "c.yaml:1:4: undefined alias '*nope' (to "
                                 "mean the text, quote it: \"*nope\")");
    LOAD_FAILS(t, "base: &b {x: 1}\nc:\n  <<: *b\n", "3:3: merge keys (<<) are "
                                                     "not supported");
    LOAD_FAILS(t, "a: !!float 1\n", "1:4: YAML tag 'tag:yaml.org,2002:float' "
                                    "is not supported");
    LOAD_FAILS(t, "? [a, b]\n: 1\n", "mapping keys must be plain words");
    LOAD_FAILS(t, "a: \"x\\0y\"\n", "NUL character");
    LOAD_FAILS(t, "a: \"\\xff\xff\"\n", "YAML syntax error");
    /* hostile nesting does not overflow the stack */
    char deep[400];
    memset(deep, '[', sizeof deep - 1);
    deep[0] = 'a', deep[1] = ':', deep[2] = ' ';
    deep[sizeof deep - 1] = '\0';
    LOAD_FAILS(t, deep, "nesting too deep");

    /* empty inputs are empty mappings */
    const char *empties[] = {"", "# only a comment\n", "---\n", "~\n", "{}\n"};
    for (size_t i = 0; i < BF_LEN(empties); i++) {
        cfg_doc *d = load(t, empties[i]);
        if (!d)
            continue;
        bf_err e;
        bf_err_clear(&e);
        TH_EQ(t, cfg_map_size(cfg_root(d), &e), 0);
        TH_CHECK(t, cfg_finish(cfg_root(d), &e) == 0);
        cfg_free(d);
    }
}

static void test_anchors(th_state *t)
{
    cfg_doc *d = load(t, "base: &g {amp: 0.3, freq: 2}\n"
                         "runs:\n  a: *g\n  b: *g\nv: &v 4\nw: *v\n"
                         "str: !!str 12\n");
    if (!d)
        return;
    cfg_sec *r = cfg_root(d);
    bf_err e;
    bf_err_clear(&e);
    double x;
    cfg_sec *runs = cfg_sub(r, "runs", NULL);
    cfg_sec *a = cfg_sub(runs, "a", NULL), *b = cfg_sub(runs, "b", NULL);
    TH_CHECK(t, cfg_double(a, "amp", 0, 0, 1, NULL, &x, &e) == 0 && x == 0.3);
    TH_CHECK(t, cfg_double(b, "freq", 0, 0, 9, NULL, &x, &e) == 0 && x == 2);
    TH_CHECK(t, cfg_double(r, "w", 0, 0, 9, NULL, &x, &e) == 0 && x == 4);
    /* each alias use is checked on its own: b never read amp */
    TH_CHECK(t, cfg_finish(runs, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "c.yaml:1:21: unknown key 'freq' in runs.a "
                                "(known keys: amp)");
    bf_err_clear(&e);
    const char *s;
    TH_CHECK(t, cfg_string(r, "str", NULL, NULL, &s, &e) == 0 &&
                    !strcmp(s, "12"));
    TH_CHECK(t, cfg_double(r, "str", 0, 0, 99, NULL, &x, &e) == BF_EX_USAGE);
    cfg_free(d);
    /* --set through an aliased mapping changes only that use */
    d = load(t, "base: &g {amp: 0.3}\nrun: *g\n");
    if (!d)
        return;
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "run.amp=0.9", &e) == 0);
    TH_CHECK(t, cfg_double(cfg_sub(cfg_root(d), "run", NULL), "amp", 0, 0, 1,
                           NULL, &x, &e) == 0 && x == 0.9);
    TH_CHECK(t, cfg_double(cfg_sub(cfg_root(d), "base", NULL), "amp", 0, 0, 1,
                           NULL, &x, &e) == 0 && x == 0.3);
    cfg_free(d);
}

static void test_set(th_state *t)
{
    cfg_doc *d = load(t, "sim:\n  dt: 0.1\n  name: file\nk: 1\n");
    if (!d)
        return;
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.dt=0.5", &e) == 0);
    TH_CHECK(t, cfg_set(d, "sim.dt=0.25", &e) == 0); /* later wins */
    TH_CHECK(t, cfg_set(d, "sim.runs.turn.freq=[1, 2]", &e) == 0);
    TH_CHECK(t, cfg_set(d, "sim.pattern={pc: 3, scale: -1}", &e) == 0);
    TH_CHECK(t, cfg_set(d, "sim.label=PC2 - 0.5 PC4", &e) == 0);
    TH_CHECK(t, cfg_set(d, "sim.name=", &e) == 0);  /* null: default */
    TH_CHECK(t, cfg_set(d, "sim.quoted=\"a: b\"", &e) == 0);
    TH_CHECK(t, cfg_set(d, "new.x=3", &e) == 0);
    TH_EQ(t, e.code, 0);
    cfg_sec *s = cfg_sub(cfg_root(d), "sim", NULL);
    double x;
    const char *str;
    const double *v;
    size_t n;
    long pc;
    TH_CHECK(t, cfg_double(s, "dt", 1, 0, 1, NULL, &x, &e) == 0 && x == 0.25);
    cfg_sec *turn = cfg_sub(cfg_sub(s, "runs", NULL), "turn", NULL);
    TH_CHECK(t, cfg_doubles(turn, "freq", NULL, 0, NULL, &v, &n, &e) == 0 &&
                    n == 2 && v[1] == 2);
    cfg_sec *p = cfg_sub(s, "pattern", NULL);
    TH_CHECK(t, cfg_int(p, "pc", 1, 1, 45, NULL, &pc, &e) == 0 && pc == 3);
    TH_CHECK(t, cfg_double(p, "scale", 1, -9, 9, NULL, &x, &e) == 0 &&
                    x == -1);
    TH_CHECK(t, cfg_string(s, "label", NULL, NULL, &str, &e) == 0 &&
                    !strcmp(str, "PC2 - 0.5 PC4"));
    TH_CHECK(t, cfg_string(s, "name", "dflt", NULL, &str, &e) == 0 &&
                    !strcmp(str, "dflt"));
    TH_CHECK(t, cfg_string(s, "quoted", NULL, NULL, &str, &e) == 0 &&
                    !strcmp(str, "a: b"));
    TH_CHECK(t, cfg_int(cfg_sub(cfg_root(d), "new", NULL), "x", 0, 0, 9, NULL,
                        &pc, &e) == 0 && pc == 3);
    TH_CHECK(t, cfg_set(d, "sim.dt=1", &e) == BF_EX_SOFTWARE); /* too late */
    cfg_free(d);

    /* errors */
    d = load(t, "sim:\n  dt: 0.1\nk: 1\n");
    if (!d)
        return;
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.dt", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.dt: expected KEY=VALUE");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "=3", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "expected KEY=VALUE");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim..dt=3", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim..dt=3: empty component");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "k.x=3", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set k.x=3: 'k' is '1' at c.yaml:3:4, not a "
                                "mapping");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.dt=[1, 2", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.dt=[1, 2: YAML syntax error");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.dt=a: b", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.dt=a: b: the value must be one YAML "
                                "flow value");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.mask=*Hip.*", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.mask=*Hip.*: YAML syntax error: ");
    HAS_ERR(t, &e, BF_EX_USAGE, "quote it for YAML inside shell quotes");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.mask=*Hip", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.mask=*Hip: undefined alias "
                                "'*Hip' (to mean the text, quote it");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.dt={a: 1, a: 2}", &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.dt={a: 1, a: 2}: duplicate key 'a'");
    /* a bad value set on the command line is reported as such */
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "sim.dt=abc", &e) == 0);
    TH_CHECK(t, cfg_set(d, "sim.dtt=3", &e) == 0);
    cfg_sec *s2 = cfg_sub(cfg_root(d), "sim", NULL);
    TH_CHECK(t, cfg_double_gt(s2, "dt", 1, 0, INFINITY, NULL, &x, &e) ==
                    BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.dt=abc: sim.dt: expected a number > "
                                "0, got 'abc'");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_finish(s2, &e) == BF_EX_USAGE);
    HAS_ERR(t, &e, BF_EX_USAGE, "--set sim.dtt=3: unknown key 'dtt' in sim; did "
                                "you mean 'dt'?");
    cfg_free(d);

    /* on an empty document */
    d = cfg_new();
    bf_err_clear(&e);
    TH_CHECK(t, cfg_set(d, "a.b.c=.inf", &e) == 0);
    cfg_sec *c = cfg_sub(cfg_sub(cfg_root(d), "a", NULL), "b", NULL);
    TH_CHECK(t, cfg_double(c, "c", 0, 0, INFINITY, NULL, &x, &e) == 0 &&
                    isinf(x));
    TH_CHECK(t, !strcmp(cfg_dir(d), "."));
    cfg_free(d);
}

/* Read a fixed set of settings (as a stage would). */
static int read_all(cfg_doc *d, bf_err *e)
{
    cfg_sec *s = cfg_sub(cfg_root(d), "sim", "the simulator");
    double x;
    long l;
    int b, m;
    const char *str;
    const double *v;
    size_t n;
    const char *const *sv;
    static const double fdef[] = {0.1, 1.0 / 3, 1e-300, 2e22, -0.0};
    static const char *const sdef[] = {"Neck.*", "yes", "a,b", "x y"};
    cfg_double_gt(s, "dt", 0.1, 0, INFINITY, "time step (s)", &x, e);
    cfg_double(s, "third", 1.0 / 3, -INFINITY, INFINITY, "one third", &x, e);
    cfg_double(s, "t_end", INFINITY, 0, INFINITY, "end time (s)", &x, e);
    cfg_double(s, "auto", NAN, 0, INFINITY, "NaN default: unset", &x, e);
    cfg_int(s, "steps", 100, 1, 1000000, "steps\nsecond line", &l, e);
    cfg_bool(s, "flag", 1, "a flag", &b, e);
    cfg_string(s, "label", "PC2 - k PC4", "label", &str, e);
    cfg_string(s, "empty", "", NULL, &str, e);
    cfg_string(s, "numeric", "0.5", NULL, &str, e);
    cfg_string(s, "odd", "tab\there \"q\" \\ \x01 #x", NULL, &str, e);
    cfg_string(s, "none", NULL, "no default", &str, e);
    cfg_path(s, "file", "../data/p.yaml", "a path", &str, e);
    cfg_enum(s, "method", methods, 1, "integrator", &m, e);
    cfg_doubles(s, "freqs", fdef, BF_LEN(fdef), "frequencies (Hz)", &v, &n, e);
    cfg_strings(s, "dofs", sdef, BF_LEN(sdef), "DOF globs", &sv, &n, e);
    cfg_sec *runs = cfg_sub(s, "runs", "named runs");
    for (int i = 0; i < cfg_map_size(runs, e); i++) {
        cfg_sec *k;
        if (cfg_map_entry(runs, (size_t)i, &k, e))
            break;
        cfg_double(k, "amp", 0.5, 0, 10, "amplitude (rad)", &x, e);
        cfg_sub(k, "pattern", "pattern");
        cfg_int(cfg_sub(k, "pattern", NULL), "pc", 1, 1, 45, "component",
                &l, e);
    }
    int nt = cfg_seq_size(s, "terms", e);
    for (int i = 0; i < nt; i++) {
        cfg_sec *k;
        if (cfg_seq_entry(s, "terms", (size_t)i, &k, e))
            break;
        cfg_double(k, "gain", 1, -9, 9, "gain", &x, e);
        cfg_strings(k, "mask", NULL, 0, "mask", &sv, &n, e);
    }
    cfg_seq_size(s, "raw", e);
    cfg_sub(s, "empty_sec", "nothing here");
    return e->code ? e->code : cfg_finish(s, e);
}

static void test_emit_roundtrip(th_state *t)
{
    const char *src =
        "sim:\n  dt: 0.010000000000000000208\n  steps: 0x20\n  flag: no\n"
        "  runs:\n    \"my turn\": {amp: 1.5, pattern: {pc: 3}}\n"
        "    b:\n"
        "  terms:\n    - gain: -2\n      mask: ['*Hip.*', Neck]\n    - {}\n"
        "  raw:\n    - [1, 2]\n    - {x: [a, {y: \"z\"}]}\n    - plain\n"
        "    - - nested\n      - 2\n    -\n";
    cfg_doc *d = load(t, src);
    if (!d)
        return;
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, read_all(d, &e) == 0);
    if (e.code)
        fprintf(stderr, "     %s\n", e.msg);
    cfg_sec *s = cfg_sub(cfg_root(d), "sim", NULL);
    char *y0 = cfg_emit(s, 0), *y1 = cfg_emit(s, 1);
    const char *want =
        "dt: 0.01\nthird: 0.3333333333333333\nt_end: .inf\nauto: null\n"
        "steps: 32\nflag: false\nlabel: PC2 - k PC4\nempty: \"\"\n"
        "numeric: \"0.5\"\nodd: \"tab\\there \\\"q\\\" \\\\ \\x01 #x\"\n"
        "none: null\nfile: ../data/p.yaml\nmethod: euler\n"
        "freqs: [0.1, 0.3333333333333333, 1e-300, 2e+22, -0]\n"
        "dofs: [\"Neck.*\", \"yes\", \"a,b\", x y]\n"
        "runs:\n  my turn:\n    amp: 1.5\n    pattern:\n      pc: 3\n"
        "  b:\n    amp: 0.5\n    pattern:\n      pc: 1\n"
        "terms:\n  - gain: -2\n    mask: [\"*Hip.*\", Neck]\n"
        "  - gain: 1\n    mask: []\n"
        "raw:\n  - [1, 2]\n  - x:\n      - a\n      - y: \"z\"\n  - plain\n"
        "  - [nested, 2]\n  - null\nempty_sec: {}\n";
    if (!TH_CHECK(t, !strcmp(y0, want)))
        fprintf(stderr, "---got\n%s---want\n%s---\n", y0, want);
    TH_CHECK(t, strstr(y1, "# time step (s)\ndt: 0.01\n") != NULL);
    TH_CHECK(t, strstr(y1, "# steps\n# second line\nsteps: 32\n") != NULL);
    TH_CHECK(t, strstr(y1, "  - # gain\n    gain: -2\n    # mask\n") != NULL);
    TH_CHECK(t, strstr(y1, "# named runs\nruns:\n  my turn:\n    # amplitude "
                           "(rad)\n    amp: 1.5\n") != NULL);

    /* emit -> load -> read -> emit is the identity, with and without docs */
    for (int docs = 0; docs < 2; docs++) {
        char *y = docs ? y1 : y0;
        char *wrapped = bf_malloc(strlen(y) * 2 + 16);
        strcpy(wrapped, "sim:\n");
        for (char *p = y, *q = wrapped + 5; *p;) { /* indent by 2 */
            *q++ = ' ', *q++ = ' ';
            while (*p && *p != '\n')
                *q++ = *p++;
            if (*p)
                *q++ = *p++;
            *q = '\0';
        }
        cfg_doc *d2 = load(t, wrapped);
        if (d2) {
            bf_err_clear(&e);
            TH_CHECK(t, read_all(d2, &e) == 0);
            char *y2 = cfg_emit(cfg_sub(cfg_root(d2), "sim", NULL), docs);
            if (!TH_CHECK(t, !strcmp(y2, y)))
                fprintf(stderr, "---first\n%s---second\n%s---\n", y, y2);
            free(y2);
            cfg_free(d2);
        }
        free(wrapped);
    }
    free(y0);
    free(y1);
    cfg_free(d);

    /* an untouched default tree round-trips too */
    d = cfg_new();
    bf_err_clear(&e);
    TH_CHECK(t, read_all(d, &e) == 0);
    char *a = cfg_emit(cfg_root(d), 1);
    cfg_doc *d2 = load(t, a);
    if (d2) {
        TH_CHECK(t, read_all(d2, &e) == 0);
        char *b = cfg_emit(cfg_root(d2), 1);
        TH_CHECK(t, !strcmp(a, b));
        free(b);
        cfg_free(d2);
    }
    free(a);
    cfg_free(d);
}

static void test_shortest_numbers(th_state *t)
{
    /* every emitted number reads back bit-exactly and is the shortest */
    unsigned long long seed = 0x2545F4914F6CDD1DULL;
    int exact = 1, shortest = 1;
    for (int i = 0; i < 3000; i++) {
        seed ^= seed >> 12, seed ^= seed << 25, seed ^= seed >> 27;
        unsigned long long bits = seed * 2685821657736338717ULL;
        double x;
        memcpy(&x, &bits, sizeof x);
        if (!isfinite(x))
            continue;
        if (i % 3 == 0) /* short decimal values too */
            x = (double)(long)(bits % 100000) / 1000.0;
        char text[64];
        snprintf(text, sizeof text, "v: %.17g\n", x);
        cfg_doc *d = NULL;
        bf_err e;
        bf_err_clear(&e);
        if (cfg_load_string("n", text, &d, &e))
            continue;
        double y, z;
        cfg_double(cfg_root(d), "v", 0, -INFINITY, INFINITY, NULL, &y, &e);
        char *out = cfg_emit(cfg_root(d), 0);
        z = strtod(out + 3, NULL);
        if (!(z == x && y == x))
            exact = 0;
        char b15[40];
        snprintf(b15, sizeof b15, "%.15g\n", x);
        if (strtod(b15, NULL) == x && strcmp(out + 3, b15) != 0)
            shortest = 0; /* 15 digits suffice but more were printed */
        if (strlen(out + 3) > 25) /* never more than %.17g */
            shortest = 0;
        free(out);
        cfg_free(d);
    }
    TH_CHECK(t, exact);
    TH_CHECK(t, shortest);
    cfg_doc *d = cfg_new();
    bf_err e;
    bf_err_clear(&e);
    double x;
    cfg_double(cfg_root(d), "a", 0.1, 0, 1, NULL, &x, &e);
    cfg_double(cfg_root(d), "b", 0.1 + 0.2, 0, 1, NULL, &x, &e);
    cfg_double(cfg_root(d), "c", 1e-3, 0, 1, NULL, &x, &e);
    cfg_double(cfg_root(d), "d", 100, 0, 1000, NULL, &x, &e);
    char *y = cfg_emit(cfg_root(d), 0);
    TH_CHECK(t, !strcmp(y, "a: 0.1\nb: 0.30000000000000004\nc: 0.001\n"
                           "d: 100\n"));
    free(y);
    cfg_free(d);
}

static void test_locale(th_state *t)
{
    /* a thread locale with a decimal comma (uselocale: no global change) */
    const char *names[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8",
                           "de_DE", NULL};
    locale_t comma = (locale_t)0;
    for (int i = 0; names[i] && !comma; i++)
        comma = newlocale(LC_NUMERIC_MASK, names[i], (locale_t)0);
    if (!comma) {
        printf("test_config: note: no locale with a decimal comma installed "
               "(de_DE.UTF-8); locale check skipped\n");
        return;
    }
    locale_t old = uselocale(comma);
    char probe[16];
    snprintf(probe, sizeof probe, "%.1f", 0.5);
    TH_CHECK(t, !strcmp(probe, "0,5")); /* the locale really is active */
    cfg_doc *d = load(t, "a: 0.25\nb: 1,5\n");
    if (d) {
        bf_err e;
        bf_err_clear(&e);
        double x;
        TH_CHECK(t, cfg_double(cfg_root(d), "a", 0, 0, 1, NULL, &x, &e) == 0);
        TH_CHECK(t, x == 0.25);
        TH_CHECK(t, cfg_double(cfg_root(d), "b", 0, 0, 9, NULL, &x, &e) != 0);
        HAS_ERR(t, &e, BF_EX_USAGE, "b: expected a number in [0, 9], got "
                                    "'1,5'");
        bf_err_clear(&e);
        TH_CHECK(t, cfg_double(cfg_root(d), "b", 0, 0.5, 9, NULL, &x, &e) != 0);
        HAS_ERR(t, &e, BF_EX_USAGE, "in [0.5, 9]");
        bf_err_clear(&e);
        cfg_double(cfg_root(d), "c", 0.125, 0, 9, NULL, &x, &e);
        char *y = cfg_emit(cfg_root(d), 0);
        TH_CHECK(t, !strcmp(y, "a: 0.25\nb: null\nc: 0.125\n"));
        free(y);
        cfg_free(d);
    }
    uselocale(old);
    freelocale(comma);
}

static void test_files_and_paths(th_state *t)
{
    char dir[512], sub[600], path[700], other[700];
    th_tmp(dir, sizeof dir, "config");
    mkdir(dir, 0777);
    snprintf(sub, sizeof sub, "%s/configs", dir);
    mkdir(sub, 0777);
    snprintf(path, sizeof path, "%s/session.yaml", sub);
    FILE *f = fopen(path, "w");
    if (!TH_CHECK(t, f != NULL))
        return;
    fputs("subject: subjects/a.yaml\nabs: /etc/hosts\nsim:\n  dt: x\n", f);
    fclose(f);
    cfg_doc *d = NULL;
    bf_err e;
    bf_err_clear(&e);
    TH_CHECK(t, cfg_load(path, &d, &e) == 0);
    if (!d)
        return;
    TH_CHECK(t, !strcmp(cfg_dir(d), sub));
    TH_CHECK(t, cfg_set(d, "cli=rel/x.h5", &e) == 0);
    cfg_sec *r = cfg_root(d);
    const char *p;
    char want[800];
    TH_CHECK(t, cfg_path(r, "subject", NULL, NULL, &p, &e) == 0);
    snprintf(want, sizeof want, "%s/subjects/a.yaml", sub);
    TH_CHECK(t, !strcmp(p, want));
    TH_CHECK(t, cfg_path(r, "abs", NULL, NULL, &p, &e) == 0 &&
                    !strcmp(p, "/etc/hosts"));
    TH_CHECK(t, cfg_path(r, "cli", NULL, NULL, &p, &e) == 0 &&
                    !strcmp(p, "rel/x.h5")); /* --set: current directory */
    TH_CHECK(t, cfg_path(r, "dflt", "p.yaml", NULL, &p, &e) == 0);
    snprintf(want, sizeof want, "%s/p.yaml", sub);
    TH_CHECK(t, !strcmp(p, want));
    TH_CHECK(t, cfg_path(r, "nothing", NULL, NULL, &p, &e) == 0 && !p);
    double x;
    TH_CHECK(t, cfg_double(cfg_sub(r, "sim", NULL), "dt", 1, 0, 9, NULL, &x,
                           &e) == BF_EX_USAGE);
    snprintf(want, sizeof want, "%s:4:7: sim.dt: expected a number in [0, 9], "
                                "got 'x'", path);
    HAS_ERR(t, &e, BF_EX_USAGE, want);
    char *y = cfg_emit(r, 0);
    TH_CHECK(t, strstr(y, "subject: subjects/a.yaml\n") == y);
    free(y);
    cfg_free(d);

    /* missing file, directory, file in the current directory */
    bf_err_clear(&e);
    snprintf(other, sizeof other, "%s/missing.yaml", dir);
    TH_CHECK(t, cfg_load(other, &d, &e) == BF_EX_NOINPUT && !d);
    HAS_ERR(t, &e, BF_EX_NOINPUT, "cannot open config file");
    HAS_ERR(t, &e, BF_EX_NOINPUT, "missing.yaml");
    bf_err_clear(&e);
    TH_CHECK(t, cfg_load(sub, &d, &e) == BF_EX_USAGE && !d); /* a dir */
    HAS_ERR(t, &e, BF_EX_USAGE, "is a directory, not a regular file");
    /* a FIFO with no writer: refused at once (opening it used to block) */
    snprintf(other, sizeof other, "%s/fifo.yaml", dir);
    unlink(other);
    TH_CHECK(t, mkfifo(other, 0600) == 0);
    bf_err_clear(&e);
    TH_CHECK(t, cfg_load(other, &d, &e) == BF_EX_USAGE && !d);
    HAS_ERR(t, &e, BF_EX_USAGE, "is a FIFO (named pipe), not a regular file");
    unlink(other);
    snprintf(other, sizeof other, "%s/bad.yaml", dir);
    f = fopen(other, "w");
    fputs("a: [1\n", f);
    fclose(f);
    bf_err_clear(&e);
    TH_CHECK(t, cfg_load(other, &d, &e) == BF_EX_USAGE);
    snprintf(want, sizeof want, "%s:2:1: YAML syntax error:", other);
    HAS_ERR(t, &e, BF_EX_USAGE, want);
}

/* Bounds are inclusive, as the messages say ("an integer in [1, 45]", "a
 * number in [0, 9]"), and exclusive only for cfg_double_gt ("> 0"): each
 * bound itself is accepted, the next value beyond it refused. */
static void test_bounds(th_state *t)
{
    cfg_doc *d = load(t, "i0: 1\ni1: 45\ni2: 0\ni3: 46\n"
                         "d0: 0\nd1: 9\nd2: -1e-9\nd3: 9.000001\n"
                         "g0: 0\ng1: 1e-300\n");
    if (!d)
        return;
    cfg_sec *r = cfg_root(d);
    bf_err e;
    long l;
    double x;
    static const struct { const char *key; int ok; } ints[] = {
        {"i0", 1}, {"i1", 1}, {"i2", 0}, {"i3", 0}};
    for (int i = 0; i < 4; i++) {
        bf_err_clear(&e);
        int rc = cfg_int(r, ints[i].key, 3, 1, 45, NULL, &l, &e);
        TH_EQ(t, rc, ints[i].ok ? 0 : BF_EX_USAGE);
        if (!ints[i].ok)
            TH_CHECK(t, strstr(e.msg, "an integer in [1, 45]") != NULL);
    }
    static const struct { const char *key; int ok; } dbl[] = {
        {"d0", 1}, {"d1", 1}, {"d2", 0}, {"d3", 0}};
    for (int i = 0; i < 4; i++) {
        bf_err_clear(&e);
        int rc = cfg_double(r, dbl[i].key, 1, 0, 9, NULL, &x, &e);
        TH_EQ(t, rc, dbl[i].ok ? 0 : BF_EX_USAGE);
    }
    bf_err_clear(&e);
    TH_EQ(t, cfg_double_gt(r, "g0", 1, 0, 9, NULL, &x, &e), BF_EX_USAGE);
    TH_CHECK(t, strstr(e.msg, "a number in (0, 9]") != NULL);
    bf_err_clear(&e);
    TH_EQ(t, cfg_double_gt(r, "g1", 1, 0, 9, NULL, &x, &e), 0);
    TH_NEAR(t, x, 1e-300, 0);
    cfg_free(d);
}

int main(void)
{
    th_state t = TH_INIT("test_config");
    TH_RUN(&t, test_doubles);
    TH_RUN(&t, test_bad_values);
    TH_RUN(&t, test_int_bool_string);
    TH_RUN(&t, test_bounds);
    TH_RUN(&t, test_unknown_keys);
    TH_RUN(&t, test_closest);
    TH_RUN(&t, test_sequences);
    TH_RUN(&t, test_user_maps);
    TH_RUN(&t, test_kind_where_sub);
    TH_RUN(&t, test_syntax_and_structure);
    TH_RUN(&t, test_anchors);
    TH_RUN(&t, test_set);
    TH_RUN(&t, test_emit_roundtrip);
    TH_RUN(&t, test_shortest_numbers);
    TH_RUN(&t, test_locale);
    TH_RUN(&t, test_files_and_paths);
    return th_done(&t);
}
