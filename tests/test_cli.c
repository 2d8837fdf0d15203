/* test_cli.c - the stage runner: command line, config checks, exit codes,
 * --print-config, and the session transaction (up to date, --force,
 * staleness after an upstream rerun).  Stages are run in-process with
 * stdout and stderr captured. */
#include "harness.h"
#include "bf.h"
#include "cli.h"

#include <fcntl.h>
#include <stdarg.h>
#include <sys/wait.h>
#include <unistd.h>

/* A producer (creates the session, reads a file) and a consumer (reads the
 * producer's dataset), each as small as a real stage. */
static const cli_spec make_spec = {"demo_make", "demo_make [options] RECORDING SESSION.h5",
                                   "make a demo group from a recording", 2, 1, NULL};
static const cli_spec use_spec = {"demo_use", "demo_use [options] SESSION.h5",
                                  "use the demo group", 1, 0, NULL};

static int stage_main(const cli_spec *spec, int argc, char **argv)
{
    cli_stage st;
    if (cli_start(&st, argc, argv, spec))
        return cli_end(&st);
    cfg_sec *sec = cli_section(&st);
    double dt, t0;
    long n;
    if (cfg_double_gt(sec, "dt", 0.01, 0, INFINITY, "time step (s)", &dt,
                      &st.err) ||
        cfg_int(sec, "n", 3, 1, 45, "number of components", &n, &st.err) ||
        cfg_double(cfg_sub(sec, "window", "analysis window"), "t0", 0, 0,
                   INFINITY, "start (s)", &t0, &st.err))
        return cli_end(&st);
    if (cli_settings_done(&st))
        return cli_end(&st);
    printf("settings dt=%g n=%ld t0=%g\n", dt, n, t0);
    if (!st.session_path) /* never reached: print-config stops earlier */
        return 99;
    char input[600];
    if (spec == &make_spec)
        snprintf(input, sizeof input, "file:%s", st.positional[0]);
    else
        snprintf(input, sizeof input, "/demo_make/v");
    const char *inputs[] = {input};
    if (cli_open(&st, inputs, 1))
        return cli_end(&st);
    double v[3] = {dt, (double)n, t0};
    if (spec == &use_spec) {
        size_t r, c;
        double *in = NULL;
        if (ss_read_matrix(st.session, "/demo_make/v", 0, 0, &r, &c, &in,
                           &st.err))
            return cli_end(&st);
        v[0] += in[0];
        free(in);
    }
    char dset[64];
    snprintf(dset, sizeof dset, "/%s/v", spec->stage);
    if (ss_write_vector(st.session, dset, 3, v, "1", &st.err))
        return cli_end(&st);
    for (size_t i = 0; i <= 50; i++)
        cli_progress(&st, "steps", i, 50);
    cli_commit(&st);
    return cli_end(&st);
}

typedef struct run_out {
    int code;
    char out[16384], err[16384];
} run_out;

static void slurp(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    size_t got = f ? fread(buf, 1, n - 1, f) : 0;
    buf[got] = '\0';
    if (f)
        fclose(f);
}

/* Run a stage with the given arguments (NULL-terminated), capturing
 * stdout and stderr. */
static run_out *run(const cli_spec *spec, ...)
{
    static run_out r;
    char *argv[64];
    int argc = 0;
    va_list ap;
    argv[argc++] = (char *)spec->stage;
    va_start(ap, spec);
    for (char *a; (a = va_arg(ap, char *)) && argc < 63;)
        argv[argc++] = a;
    va_end(ap);
    argv[argc] = NULL;
    char po[512], pe[512];
    th_tmp(po, sizeof po, "cli_stdout.txt");
    th_tmp(pe, sizeof pe, "cli_stderr.txt");
    fflush(stdout);
    fflush(stderr);
    int so = dup(1), se = dup(2);
    int fo = open(po, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    int fe = open(pe, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    dup2(fo, 1), dup2(fe, 2);
    close(fo), close(fe);
    r.code = stage_main(spec, argc, argv);
    fflush(stdout);
    fflush(stderr);
    dup2(so, 1), dup2(se, 2);
    close(so), close(se);
    slurp(po, r.out, sizeof r.out);
    slurp(pe, r.err, sizeof r.err);
    return &r;
}

static int has(th_state *t, const char *text, const char *want, int line)
{
    int ok = strstr(text, want) != NULL;
    th_report(t, ok, __FILE__, line, want);
    if (!ok)
        fprintf(stderr, "     in: '%s'\n", text);
    return ok;
}
#define HAS(t, text, want) has((t), (text), (want), __LINE__)

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static char dir[512];

static const char *tmp(const char *name)
{
    static char bufs[8][700];
    static int k;
    char *b = bufs[k++ % 8];
    snprintf(b, sizeof bufs[0], "%s/%s", dir, name);
    return b;
}

static void test_usage(th_state *t)
{
    run_out *r = run(&use_spec, "--help", NULL);
    TH_EQ(t, r->code, 0);
    HAS(t, r->out, "usage: demo_use [options] SESSION.h5\nuse the demo group\n");
    HAS(t, r->out, "--print-config");
    HAS(t, r->out, "--set KEY=VALUE");
    TH_CHECK(t, r->err[0] == '\0');
    r = run(&use_spec, "--bogus", "-h", NULL); /* help wins */
    TH_EQ(t, r->code, 0);
    HAS(t, r->out, "usage:");
    r = run(&use_spec, "--version", NULL);
    TH_EQ(t, r->code, 0);
    TH_CHECK(t, !strcmp(r->out, "demo_use (bodyflight 0.3.0)\n"));

    r = run(&use_spec, "--forse", "s.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "demo_use: unknown option '--forse'; did you mean '--force'?\n"
                   "usage: demo_use [options] SESSION.h5\n");
    r = run(&use_spec, "-x", "s.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "unknown option '-x'");
    r = run(&use_spec, NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "demo_use: missing argument: expected SESSION.h5\nusage: ");
    r = run(&make_spec, "rec.mvnx", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "expected RECORDING SESSION.h5");
    r = run(&use_spec, "a.h5", "b.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "unexpected argument 'b.h5'");
    r = run(&use_spec, "a.h5", "--config", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "option --config needs a FILE");
    r = run(&use_spec, "a.h5", "--set", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "option --set needs KEY=VALUE");
    r = run(&use_spec, "a.h5", "--config", tmp("nope.yaml"), NULL);
    TH_EQ(t, r->code, 66);
    HAS(t, r->err, "demo_use: cannot open config file");
    r = run(&use_spec, "a.h5", "--set", "demo_use.dt", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "demo_use: --set demo_use.dt: expected KEY=VALUE");
}

static void test_settings(th_state *t)
{
    const char *cfg = tmp("session.yaml");
    write_file(cfg, "name: demo\nrecording: rec.mvnx\nsim:\n  whatever: 1\n"
                    "demo_use:\n  dt: 0.5\n  window:\n    t0: 2\n");
    /* --print-config needs no session; values come from file and --set */
    run_out *r = run(&use_spec, "--print-config", NULL);
    TH_EQ(t, r->code, 0);
    const char *want_default =
        "# demo_use (bodyflight 0.3.0): use the demo group\n"
        "demo_use:\n  # time step (s)\n  dt: 0.01\n"
        "  # number of components\n  n: 3\n"
        "  # analysis window\n  window:\n    # start (s)\n    t0: 0\n";
    if (!TH_CHECK(t, !strcmp(r->out, want_default)))
        fprintf(stderr, "---\n%s---\n", r->out);
    r = run(&use_spec, "--config", cfg, "--print-config", "--set",
            "demo_use.n=7", "--set=demo_use.dt=0.25", "--set",
            "demo_use.dt=0.125", NULL);
    TH_EQ(t, r->code, 0);
    HAS(t, r->out, "  dt: 0.125\n  # number of components\n  n: 7\n");
    HAS(t, r->out, "    t0: 2\n");
    TH_CHECK(t, strstr(r->out, "settings") == NULL); /* stopped */

    /* the printed section, used as a config, prints itself again */
    const char *pc = tmp("printed.yaml");
    write_file(pc, r->out);
    char first[sizeof r->out];
    strcpy(first, r->out);
    r = run(&use_spec, "--config", pc, "--print-config", NULL);
    TH_EQ(t, r->code, 0);
    TH_CHECK(t, !strcmp(r->out, first));

    /* --set beats the file; settings reach the stage */
    r = run(&use_spec, "--config", cfg, "--set", "demo_use.dt=2e-3",
            "--print-config", "-q", NULL);
    HAS(t, r->out, "dt: 0.002\n");

    /* unknown keys: in the section, at the top level, the --set form */
    write_file(cfg, "demo_use:\n  dtt: 0.5\n");
    r = run(&use_spec, "--config", cfg, "x.h5", NULL);
    TH_EQ(t, r->code, 64);
    char want[900];
    snprintf(want, sizeof want,
             "demo_use: %s:2:3: unknown key 'dtt' in demo_use; did you mean "
             "'dt'?",
             cfg);
    HAS(t, r->err, want);
    write_file(cfg, "simm:\n  dt: 1\n");
    r = run(&use_spec, "--config", cfg, "--print-config", NULL);
    TH_EQ(t, r->code, 64);
    snprintf(want, sizeof want,
             "%s:1:1: unknown key 'simm' at the top level; did you mean "
             "'sim'?",
             cfg);
    HAS(t, r->err, want);
    r = run(&use_spec, "--set", "dt=0.1", "x.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "--set dt=0.1: unknown key 'dt' at the top level; did you "
                   "mean 'demo_use.dt'?");
    r = run(&use_spec, "--set", "demo_use.window.t00=1", "x.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "--set demo_use.window.t00=1: unknown key 't00' in "
                   "demo_use.window; did you mean 't0'?");
    r = run(&use_spec, "--set", "demo_use.dt=-1", "x.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "demo_use: --set demo_use.dt=-1: demo_use.dt: expected a "
                   "number > 0, got '-1'");
    write_file(cfg, "demo_use:\n  n: [1\n");
    r = run(&use_spec, "--config", cfg, "x.h5", NULL);
    TH_EQ(t, r->code, 64);
    HAS(t, r->err, "YAML syntax error");
    /* every other stage's section and the shared keys are accepted */
    write_file(cfg, "name: a\nrecording: r\nsubject: s\nsession: x\n"
                    "xsens2h5: {}\neuler: {}\npca: {}\nsim: {}\n"
                    "similarity: {}\ndofrank: {}\nfreqresp: {}\ntrack: {}\n"
                    "synth: {}\nplots: {}\npipeline: {}\n");
    r = run(&use_spec, "--config", cfg, "--print-config", NULL);
    TH_EQ(t, r->code, 0);
}

static void test_session_flow(th_state *t)
{
    const char *rec = tmp("rec.txt"), *ses = tmp("s.h5");
    unlink(ses);
    write_file(rec, "recording 1\n");
    run_out *r = run(&use_spec, ses, NULL);
    TH_EQ(t, r->code, 66); /* consumer does not create the session */
    HAS(t, r->err, "demo_use: ");
    TH_CHECK(t, access(ses, F_OK) != 0);

    r = run(&make_spec, rec, ses, NULL);
    TH_EQ(t, r->code, 0);
    char want[900];
    snprintf(want, sizeof want, "demo_make: wrote /demo_make to %s\n", ses);
    HAS(t, r->err, want);
    /* not a terminal: progress in at most 10 lines */
    size_t lines = 0;
    for (const char *p = r->err; (p = strstr(p, "demo_make: steps ")); p++)
        lines++;
    TH_EQ(t, lines, 10);
    HAS(t, r->err, "demo_make: steps 50/50 (100%)\n");

    r = run(&make_spec, rec, ses, NULL);
    TH_EQ(t, r->code, 0);
    snprintf(want, sizeof want, "demo_make: %s: up to date\n", ses);
    TH_CHECK(t, !strcmp(r->err, want));
    r = run(&make_spec, rec, ses, "-q", NULL);
    TH_EQ(t, r->code, 0);
    TH_CHECK(t, r->err[0] == '\0');
    r = run(&make_spec, "--force", "-q", rec, ses, NULL);
    TH_EQ(t, r->code, 0);
    TH_CHECK(t, r->err[0] == '\0'); /* ran, but quietly */
    r = run(&make_spec, "--force", rec, ses, NULL);
    HAS(t, r->err, "wrote /demo_make");

    /* downstream: runs, then up to date, stale after an upstream change */
    r = run(&use_spec, ses, NULL);
    TH_EQ(t, r->code, 0);
    HAS(t, r->err, "wrote /demo_use");
    r = run(&use_spec, ses, NULL);
    HAS(t, r->err, "up to date");
    r = run(&make_spec, rec, ses, "--set", "demo_make.dt=0.02", NULL);
    HAS(t, r->err, "wrote /demo_make"); /* config changed */
    r = run(&make_spec, rec, ses, "--set", "demo_make.dt=0.02", NULL);
    HAS(t, r->err, "up to date");
    r = run(&use_spec, ses, NULL);
    HAS(t, r->err, "wrote /demo_use"); /* its input changed */
    write_file(rec, "recording 2\n");
    r = run(&make_spec, rec, ses, "--set", "demo_make.dt=0.02", NULL);
    HAS(t, r->err, "wrote /demo_make"); /* the recording changed */
    r = run(&make_spec, rec, ses, "--set", "demo_make.dt=0.02", "-v", NULL);
    HAS(t, r->err, "demo_make: input file:");
    HAS(t, r->err, "up to date");
    /* the file records what ran */
    ss_file *s = NULL;
    bf_err e;
    bf_err_clear(&e);
    if (TH_CHECK(t, ss_open_read(ses, &s, &e) == 0)) {
        char *cfgtext = NULL;
        TH_CHECK(t, ss_read_attr_string(s, "/demo_make", "config", &cfgtext,
                                        &e) == 0);
        if (cfgtext) {
            HAS(t, cfgtext, "dt: 0.02\nn: 3\nwindow:\n  t0: 0\n");
            TH_CHECK(t, strchr(cfgtext, '#') == NULL);
        }
        free(cfgtext);
        ss_close(s);
    }
    /* a consumer whose input dataset is missing */
    const char *ses2 = tmp("s2.h5");
    unlink(ses2);
    bf_err_clear(&e);
    if (TH_CHECK(t, ss_begin(ses2, "other", SS_CREATE_YES, 0, &s, &e) == 0)) {
        double one = 1;
        TH_CHECK(t, ss_write_vector(s, "/other/x", 1, &one, "1", &e) == 0);
        TH_CHECK(t, ss_commit(s, "test", &e) == 0);
        ss_close(s);
    }
    r = run(&use_spec, ses2, NULL);
    TH_EQ(t, r->code, 66);
    HAS(t, r->err, "/demo_make/v");
}

static void test_progress(th_state *t)
{
    cli_stage st;
    char *argv[] = {"demo_use", "x.h5", NULL};
    char pe[512];
    TH_CHECK(t, cli_start(&st, 2, argv, &use_spec) == 0);
    th_tmp(pe, sizeof pe, "cli_progress.txt");
    fflush(stderr);
    int se = dup(2), fe = open(pe, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    dup2(fe, 2);
    close(fe);
    st.stderr_tty = 1; /* as on a terminal */
    for (size_t i = 0; i <= 100000; i++)
        cli_progress(&st, "sweep", i, 100000);
    st.stderr_tty = 0;
    for (size_t i = 0; i <= 7; i++) /* few units: one line per unit */
        cli_progress(&st, "few", i, 7);
    st.quiet = 1;
    cli_progress(&st, "quiet", 10, 10);
    cli_info(&st, "hidden");
    st.quiet = 0;
    cli_verbose(&st, "hidden too");
    cli_info(&st, "shown %d", 42);
    fflush(stderr);
    dup2(se, 2);
    close(se);
    static char buf[65536];
    slurp(pe, buf, sizeof buf);
    size_t cr = 0, nl = 0;
    for (const char *p = buf; *p; p++)
        cr += *p == '\r', nl += *p == '\n';
    TH_EQ(t, cr, 101); /* one rewrite per percent, 0..100 */
    HAS(t, buf, "\rdemo_use: sweep 100000/100000 (100%)\n");
    HAS(t, buf, "\rdemo_use: sweep 1000/100000 (1%)\r");
    HAS(t, buf, "demo_use: few 1/7 (14%)\n");
    HAS(t, buf, "demo_use: few 7/7 (100%)\n");
    TH_EQ(t, nl, 1 + 7 + 1);
    TH_CHECK(t, strstr(buf, "hidden") == NULL && strstr(buf, "quiet") == NULL);
    HAS(t, buf, "demo_use: shown 42\n");
    TH_EQ(t, cli_end(&st), 0);
}

/* Inputs declared inside the transaction (cli_begin / cli_has / cli_need
 * / cli_check): the stage looks at the session under the lock, so a
 * writer cannot slip in between looking and hashing.  A writer holds the
 * lock while a stage (a child process) starts: the stage waits in
 * cli_begin and then sees the writer's committed dataset; while the
 * stage holds its transaction, a second writer cannot begin. */
static const cli_spec probe_spec = {"demo_probe", "demo_probe [options] SESSION.h5",
                                    "look, then declare inputs", 1, 0, NULL};

static int probe_child(const char *ses, int locked_fd, int ready_fd,
                       int held_fd, int go_fd)
{
    cli_stage st;
    char *argv[] = {"demo_probe", "-q", (char *)ses, NULL};
    char c = 'r';
    if (cli_start(&st, 3, argv, &probe_spec) || cli_settings_done(&st))
        return 90 + cli_end(&st) * 0;
    /* the writer holds the lock; then: about to lock */
    if (read(locked_fd, &c, 1) != 1 || write(ready_fd, &c, 1) != 1)
        return 91;
    if (cli_begin(&st))
        return cli_end(&st) ? 92 : 93;
    int seen = cli_has(&st, "/late/x");
    static const char *const both[] = {"/late/x", "/late/missing"};
    int want_both = cli_want(&st, both, 2); /* declares neither */
    if (seen)
        cli_need(&st, "/late/x");
    cli_need(&st, "/late/x"); /* a repeat is listed once */
    if (write(held_fd, &c, 1) != 1 || read(go_fd, &c, 1) != 1)
        return 94;
    if (cli_check(&st))
        return 95;
    double one = 1;
    if (ss_write_vector(st.session, "/demo_probe/v", 1, &one, "1",
                        &st.err) ||
        cli_commit(&st))
        return 96 + cli_end(&st) * 0;
    int n_in = (int)st.n_inputs;
    cli_end(&st);
    /* 10: saw the writer's data, declared it once, not the pair */
    return seen && !want_both && n_in == 1 ? 10 : 20;
}

static void test_declared_inputs(th_state *t)
{
    const char *ses = tmp("probe.h5");
    ss_file *w = NULL, *w2 = NULL;
    bf_err e;
    bf_err_clear(&e);
    unlink(ses);
    if (!TH_CHECK(t, ss_begin(ses, "base", SS_CREATE_YES, 0, &w, &e) == 0))
        return;
    double one = 1;
    TH_CHECK(t, ss_write_vector(w, "/base/v", 1, &one, "1", &e) == 0);
    TH_CHECK(t, ss_commit(w, "test", &e) == 0);
    ss_close(w);
    w = NULL;
    /* the child forks first (a lock is held by an open file description,
     * which a child would inherit) */
    int locked[2], ready[2], held[2], go[2];
    if (!TH_CHECK(t, pipe(locked) == 0 && pipe(ready) == 0 &&
                         pipe(held) == 0 && pipe(go) == 0))
        return;
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0)
        _exit(probe_child(ses, locked[0], ready[1], held[1], go[0]));
    if (!TH_CHECK(t, pid > 0))
        return;
    /* the writer: holds the lock with /late/x not yet committed */
    char c = 'w';
    TH_CHECK(t, ss_begin(ses, "late", SS_CREATE_NO, 0, &w, &e) == 0);
    TH_CHECK(t, ss_write_vector(w, "/late/x", 1, &one, "1", &e) == 0);
    TH_CHECK(t, write(locked[1], &c, 1) == 1);
    TH_CHECK(t, read(ready[0], &c, 1) == 1);
    usleep(300000); /* the child is waiting for the lock in cli_begin */
    TH_CHECK(t, ss_commit(w, "test", &e) == 0);
    ss_close(w);
    /* the child now holds its transaction: no writer can begin */
    TH_CHECK(t, read(held[0], &c, 1) == 1);
    bf_err e2;
    bf_err_clear(&e2);
    TH_CHECK(t, ss_begin(ses, "other", SS_CREATE_NO, 0, &w2, &e2) != 0);
    ss_close(w2);
    TH_CHECK(t, write(go[1], &c, 1) == 1);
    int status = 0;
    TH_CHECK(t, waitpid(pid, &status, 0) == pid);
    TH_EQ(t, WIFEXITED(status) ? WEXITSTATUS(status) : -1, 10);
    for (int k = 0; k < 2; k++)
        close(locked[k]), close(ready[k]), close(held[k]), close(go[k]);
    /* the stage's provenance: up to date with the same inputs */
    cli_stage st;
    char *argv[] = {"demo_probe", "-q", (char *)ses, NULL};
    TH_CHECK(t, cli_start(&st, 3, argv, &probe_spec) == 0 &&
                    cli_settings_done(&st) == 0);
    TH_CHECK(t, cli_begin(&st) == 0);
    cli_need(&st, "/late/x");
    TH_CHECK(t, cli_check(&st) == 1 && st.up_to_date);
    TH_EQ(t, cli_end(&st), 0);
    /* a declared dataset that is missing fails in cli_check, naming it */
    TH_CHECK(t, cli_start(&st, 3, argv, &probe_spec) == 0 &&
                    cli_settings_done(&st) == 0 && cli_begin(&st) == 0);
    cli_need(&st, "/late/absent");
    TH_EQ(t, cli_check(&st), 66);
    TH_CHECK(t, strstr(st.err.msg, "/late/absent") != NULL);
    cli_end(&st);
    /* cli_begin twice, or cli_check without it, is a misuse */
    TH_CHECK(t, cli_start(&st, 3, argv, &probe_spec) == 0 &&
                    cli_settings_done(&st) == 0);
    TH_EQ(t, cli_check(&st), BF_EX_SOFTWARE);
    cli_end(&st);
    TH_CHECK(t, cli_start(&st, 3, argv, &probe_spec) == 0 &&
                    cli_settings_done(&st) == 0 && cli_begin(&st) == 0);
    TH_EQ(t, cli_begin(&st), BF_EX_SOFTWARE);
    cli_end(&st);
}

static void test_command_line(th_state *t)
{
    cli_stage st;
    char *argv[] = {"demo_use", "--set", "demo_use.label=it's a b", "x y.h5",
                    NULL};
    TH_CHECK(t, cli_start(&st, 4, argv, &use_spec) == 0);
    TH_CHECK(t, !strcmp(st.command_line,
                        "demo_use --set 'demo_use.label=it'\\''s a b' 'x y.h5'"));
    TH_CHECK(t, !strcmp(st.session_path, "x y.h5"));
    const char *label;
    TH_CHECK(t, cfg_string(cli_section(&st), "label", NULL, NULL, &label,
                           &st.err) == 0);
    TH_CHECK(t, label && !strcmp(label, "it's a b"));
    cli_hash_text(&st, "mass: 80");
    TH_CHECK(t, cli_settings_done(&st) == 0);
    TH_CHECK(t, !strcmp(st.config_yaml, "label: \"it's a b\"\n---\nmass: 80\n"));
    cli_hash_text(&st, "x: 1\n");
    TH_CHECK(t, !strcmp(st.config_yaml,
                        "label: \"it's a b\"\n---\nmass: 80\n---\nx: 1\n"));
    TH_EQ(t, cli_end(&st), 0);
    /* "--" ends the options */
    char *argv2[] = {"demo_use", "--", "-odd.h5", NULL};
    TH_CHECK(t, cli_start(&st, 3, argv2, &use_spec) == 0);
    TH_CHECK(t, !strcmp(st.session_path, "-odd.h5"));
    TH_EQ(t, cli_end(&st), 0);
}

int main(void)
{
    th_state t = TH_INIT("test_cli");
    th_tmp(dir, sizeof dir, "cli");
    mkdir(dir, 0777);
    TH_RUN(&t, test_usage);
    TH_RUN(&t, test_settings);
    TH_RUN(&t, test_session_flow);
    TH_RUN(&t, test_progress);
    TH_RUN(&t, test_declared_inputs);
    TH_RUN(&t, test_command_line);
    return th_done(&t);
}
