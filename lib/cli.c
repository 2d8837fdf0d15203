/* cli.c - what every stage executable shares (see cli.h). */
#include "cli.h"

#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "stages.h"

#define LOCK_WAIT_S 30.0

static const char *const long_opts[] = {
    "--config", "--set",  "--force",   "--print-config",
    "--quiet",  "--verbose", "--help", "--version"};

/* argv joined with spaces, arguments that need it in single quotes (a
 * shell can paste it back). */
static char *join_command_line(int argc, char **argv)
{
    size_t n = 1;
    for (int i = 0; i < argc; i++)
        n += 4 * strlen(argv[i]) + 3;
    char *r = bf_malloc(n), *q = r;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int plain = *a != '\0';
        for (const char *p = a; *p; p++)
            if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                        "0123456789_./=:,+-@%",
                        *p))
                plain = 0;
        if (i)
            *q++ = ' ';
        if (plain) {
            q = stpcpy(q, a);
            continue;
        }
        *q++ = '\'';
        for (const char *p = a; *p; p++) {
            if (*p == '\'')
                q = stpcpy(q, "'\\''");
            else
                *q++ = *p;
        }
        *q++ = '\'';
    }
    *q = '\0';
    return r;
}

static const char *positional_names(const cli_spec *spec)
{
    if (spec->n_positional == CLI_MANY_SESSIONS)
        return "SESSION.h5... -o DIR";
    return spec->n_positional >= 2 ? "RECORDING SESSION.h5" : "SESSION.h5";
}

/* A usage error: message, then the usage line. */
static int usage_error(cli_stage *st, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static int usage_error(cli_stage *st, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return bf_fail(&st->err, BF_EX_USAGE,
                   "%s\nusage: %s\nTry '%s --help' for more information.",
                   msg, st->spec->usage, st->spec->stage);
}

static void print_help(const cli_spec *spec, const cli_ext *ext)
{
    const char *s = spec->stage;
    printf("usage: %s\n%s\n\n", spec->usage, spec->summary);
    printf("Options:\n");
    printf("  --config FILE     read settings from the YAML session config "
           "FILE\n                    (this stage's section is '%s:')\n", s);
    printf("  --set KEY=VALUE   override one setting after the file; KEY is "
           "the full\n                    dotted key, e.g. --set %s.KEY=VALUE "
           "(repeatable, last wins)\n", s);
    if (ext && ext->force_help)
        printf("  --force           %s\n", ext->force_help);
    else
        printf("  --force           run even when the session's /%s is up "
               "to date\n", s);
    for (int i = 0; ext && i < ext->n_options; i++) {
        char lead[64];
        snprintf(lead, sizeof lead, "%s %s", ext->options[i].name,
                 ext->options[i].arg);
        printf("  %-17s %s\n", lead, ext->options[i].help);
    }
    printf("  --print-config    print the fully defaulted '%s' section with "
           "comments\n                    (paste it into a session config) "
           "and exit\n", s);
    if (spec->n_positional == CLI_MANY_SESSIONS)
        printf("  -o, --output DIR  the folder to write into (created if "
               "missing)\n");
    printf("  -q, --quiet       print errors only\n");
    printf("  -v, --verbose     print more detail\n");
    printf("  -h, --help        print this help and exit\n");
    printf("  --version         print the version and exit\n");
    printf("\nArguments: %s%s\n", positional_names(spec),
           spec->creates_session ? " (the session file is created if "
                                   "missing)"
                                 : "");
    printf("Exit status: 0 done or up to date, 64 usage or config error, 65 "
           "bad input data,\n66 missing input, 70 internal error, 73 cannot "
           "create output, 74 I/O error.\n");
}

/* Value of an option given as "--opt VALUE" or "--opt=VALUE"; NULL if
 * arg is not that option.  *missing = 1 when the value is absent. */
static const char *opt_value(const char *arg, const char *opt, int argc,
                             char **argv, int *i, int *missing)
{
    size_t n = strlen(opt);
    if (strncmp(arg, opt, n))
        return NULL;
    if (arg[n] == '=')
        return arg + n + 1;
    if (arg[n])
        return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return "";
    }
    return argv[++*i];
}

/* One of spec->options ("--name VALUE" / "--name=VALUE"): stores the
 * value and returns 1 (a missing value is a usage error); else 0. */
static int stage_option(cli_stage *st, const char *a, int argc, char **argv,
                        int *i)
{
    const cli_ext *x = st->ext;
    for (int k = 0; x && k < x->n_options && k < CLI_MAX_OPTIONS; k++) {
        int missing = 0;
        const char *v = opt_value(a, x->options[k].name, argc, argv, i,
                                  &missing);
        if (!v)
            continue;
        if (missing || !*v)
            usage_error(st, "option %s needs %s", x->options[k].name,
                        x->options[k].arg);
        st->option_values[k] = v;
        return 1;
    }
    return 0;
}

int cli_start(cli_stage *st, int argc, char **argv, const cli_spec *spec)
{
    return cli_start_ext(st, argc, argv, spec, NULL);
}

int cli_start_ext(cli_stage *st, int argc, char **argv, const cli_spec *spec,
                  const cli_ext *ext)
{
    const char **sets = NULL;
    size_t nsets = 0;
    int npos = 0, help = 0, version = 0, opts_done = 0;
    memset(st, 0, sizeof *st);
    st->spec = spec;
    st->ext = ext;
    bf_err_clear(&st->err);
    /* Past the file size limit (ulimit -f) a write fails with EFBIG, which
     * the stage reports like a full disk, instead of SIGXFSZ killing it. */
    signal(SIGXFSZ, SIG_IGN);
    st->stderr_tty = isatty(STDERR_FILENO);
    st->command_line = join_command_line(argc, argv);
    sets = bf_calloc((size_t)argc + 1, sizeof *sets);
    if (spec->n_positional == CLI_MANY_SESSIONS)
        st->sessions = bf_calloc((size_t)argc + 1, sizeof *st->sessions);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        int missing = 0;
        if ((spec->n_positional == CLI_MANY_SESSIONS) && (opts_done || a[0] != '-' || !a[1])) {
            st->sessions[st->n_sessions++] = a;
        } else if ((spec->n_positional == CLI_MANY_SESSIONS) &&
                   ((v = opt_value(a, "--output", argc, argv, &i, &missing)) ||
                    (v = opt_value(a, "-o", argc, argv, &i, &missing)))) {
            if (missing || !*v)
                usage_error(st, "option -o needs a DIR");
            st->output_dir = v;
        } else if (opts_done || a[0] != '-' || !a[1]) {
            if (npos >= spec->n_positional) {
                usage_error(st, "unexpected argument '%s' (expected %s)", a,
                            positional_names(spec));
                continue;
            }
            st->positional[npos++] = a;
        } else if (!strcmp(a, "--")) {
            opts_done = 1;
        } else if ((v = opt_value(a, "--config", argc, argv, &i, &missing))) {
            if (missing || !*v)
                usage_error(st, "option --config needs a FILE");
            st->config_path = v;
        } else if ((v = opt_value(a, "--set", argc, argv, &i, &missing))) {
            if (missing)
                usage_error(st, "option --set needs KEY=VALUE");
            sets[nsets++] = v;
        } else if (stage_option(st, a, argc, argv, &i)) {
            continue;
        } else if (!strcmp(a, "--force")) {
            st->force = 1;
        } else if (!strcmp(a, "--print-config")) {
            st->print_config = 1;
        } else if (!strcmp(a, "--quiet")) {
            st->quiet = 1;
        } else if (!strcmp(a, "--verbose")) {
            st->verbose = 1;
        } else if (!strcmp(a, "--help")) {
            help = 1;
        } else if (!strcmp(a, "--version")) {
            version = 1;
        } else if (a[1] != '-') { /* short options, may be grouped: -qv */
            for (const char *p = a + 1; *p; p++) {
                if (*p == 'q')
                    st->quiet = 1;
                else if (*p == 'v')
                    st->verbose = 1;
                else if (*p == 'h')
                    help = 1;
                else {
                    usage_error(st, "unknown option '-%c'", *p);
                    break;
                }
            }
        } else {
            char name[64];
            snprintf(name, sizeof name, "%.*s", (int)strcspn(a, "="), a);
            const char *cands[BF_LEN(long_opts) + CLI_MAX_OPTIONS];
            size_t nc = BF_LEN(long_opts);
            memcpy(cands, long_opts, sizeof long_opts);
            for (int k = 0; ext && k < ext->n_options && k < CLI_MAX_OPTIONS;
                 k++)
                cands[nc++] = ext->options[k].name;
            const char *near = cfg_closest(name, cands, nc);
            if (near)
                usage_error(st, "unknown option '%s'; did you mean '%s'?",
                            name, near);
            else
                usage_error(st, "unknown option '%s'", name);
        }
    }
    if (help || version) { /* they win over any other problem */
        bf_err_clear(&st->err);
        if (help)
            print_help(spec, ext);
        else
            printf("%s (%s %s)\n", spec->stage, BF_NAME, BF_VERSION);
        fflush(stdout);
        st->done = 1;
        st->config = cfg_new();
        goto done;
    }
    if (st->err.code)
        goto done;
    if ((spec->n_positional == CLI_MANY_SESSIONS) && !st->print_config &&
        (st->n_sessions == 0 || !st->output_dir)) {
        usage_error(st, "missing argument: expected %s",
                    positional_names(spec));
        goto done;
    }
    if (!(spec->n_positional == CLI_MANY_SESSIONS) && npos < spec->n_positional &&
        !st->print_config) {
        usage_error(st, "missing argument: expected %s",
                    positional_names(spec));
        goto done;
    }
    if (!(spec->n_positional == CLI_MANY_SESSIONS) && npos == spec->n_positional)
        st->session_path = st->positional[npos - 1];
    if (st->config_path) {
        if (cfg_load(st->config_path, &st->config, &st->err))
            goto done;
    } else {
        st->config = cfg_new();
    }
    for (size_t k = 0; k < nsets; k++)
        if (cfg_set(st->config, sets[k], &st->err))
            goto done;
done:
    free(sets);
    if (!st->config)
        st->config = cfg_new(); /* cli_section stays valid */
    return st->err.code ? st->err.code : st->done;
}

cfg_sec *cli_section(cli_stage *st)
{
    if (!st->config)
        st->config = cfg_new();
    return cfg_sub(cfg_root(st->config), st->spec->stage, st->spec->summary);
}

/* Append text as one more YAML document ("---" first) to *dst. */
static void append_doc(char **dst, const char *text)
{
    size_t a = *dst ? strlen(*dst) : 0, b = strlen(text);
    int nl = b && text[b - 1] != '\n';
    *dst = bf_realloc(*dst, a + 4 + b + 2);
    memcpy(*dst + a, "---\n", 4);
    memcpy(*dst + a + 4, text, b);
    strcpy(*dst + a + 4 + b, nl ? "\n" : "");
}

void cli_hash_text(cli_stage *st, const char *text)
{
    append_doc(&st->extra_hash_text, text);
    if (st->config_yaml) /* already built: keep it complete */
        append_doc(&st->config_yaml, text);
}

/* Top-level keys: known names (and this stage's own) only; a key that is
 * one of the section's own settings gets the full form suggested. */
static int check_root(cli_stage *st, cfg_sec *sec)
{
    cfg_sec *root = cfg_root(st->config);
    size_t ns, nk;
    const stg_stage *stages = stg_all(&ns);
    const char *const *shared = stg_shared_keys(&nk);
    const char *allowed[64];
    size_t na = 0;
    if (nk + ns + 1 > BF_LEN(allowed))
        return bf_fail(&st->err, BF_EX_SOFTWARE,
                       "cli: the stage registry has more top-level keys "
                       "than check_root holds (%zu)", BF_LEN(allowed));
    for (size_t i = 0; i < nk; i++)
        allowed[na++] = shared[i];
    /* every stage section of a session config (the cohort's config is
     * its own file), and this stage's own */
    for (size_t i = 0; i < ns; i++)
        if (stages[i].kind != STG_COHORT)
            allowed[na++] = stages[i].section;
    allowed[na++] = st->spec->stage;
    int n = cfg_map_size(root, &st->err);
    for (int i = 0; i < n; i++) {
        const char *k = cfg_map_key(root, (size_t)i);
        size_t j = 0;
        while (j < na && strcmp(allowed[j], k))
            j++;
        if (j == na && cfg_was_read(sec, k))
            return bf_fail(&st->err, BF_EX_USAGE,
                           "%s: unknown key '%s' at the top level; did you "
                           "mean '%s.%s'? (settings of this stage go under "
                           "'%s:'; --set takes the full key)",
                           cfg_where(root, k), k, st->spec->stage, k,
                           st->spec->stage);
    }
    return cfg_check_keys(root, allowed, na, &st->err);
}

int cli_session_name(cfg_doc *d, const char *config_path, char **out,
                     bf_err *e)
{
    cfg_sec *root = cfg_root(d);
    const char *name = NULL;
    char *base = NULL;
    *out = NULL;
    if (cfg_kind(root, "name") != CFG_ABSENT &&
        cfg_string(root, "name", NULL, "session name", &name, e))
        return e->code;
    if (name) { /* an explicit null reads as absent: the file's name */
        if (!bf_name_ok(name))
            return bf_fail(e, BF_EX_USAGE,
                           "%s: name: the session name '%s' is not allowed "
                           "(it names the output folder OUT/<name>); a name "
                           "is %s", cfg_where(root, "name"), name,
                           BF_NAME_RULE);
        *out = bf_strdup(name);
        return 0;
    }
    const char *slash = config_path ? strrchr(config_path, '/') : NULL;
    base = bf_strdup(slash ? slash + 1 : config_path ? config_path : "");
    size_t n = strlen(base);
    if (n > 5 && strcmp(base + n - 5, ".yaml") == 0)
        base[n - 5] = '\0';
    else if (n > 4 && strcmp(base + n - 4, ".yml") == 0)
        base[n - 4] = '\0';
    if (!bf_name_ok(base)) {
        free(base);
        return bf_fail(e, BF_EX_USAGE,
                       "%s: the config has no 'name', and its file name does "
                       "not make a session name; add a top-level `name:` (%s)",
                       config_path ? config_path : "(no config)",
                       BF_NAME_RULE);
    }
    *out = base;
    return 0;
}

int cli_settings_done(cli_stage *st)
{
    char *yaml = NULL, *name = NULL;
    if (st->err.code || st->done)
        return st->err.code ? st->err.code : 1;
    cfg_sec *sec = cli_section(st);
    if (cfg_kind(cfg_root(st->config), "name") != CFG_ABSENT &&
        cli_session_name(st->config, st->config_path, &name, &st->err))
        return st->err.code;
    free(name);
    if (check_root(st, sec) || cfg_finish(sec, &st->err))
        return st->err.code;
    free(st->config_yaml);
    st->config_yaml = cfg_emit(sec, 0);
    if (st->extra_hash_text) {
        size_t a = strlen(st->config_yaml), b = strlen(st->extra_hash_text);
        st->config_yaml = bf_realloc(st->config_yaml, a + b + 1);
        memcpy(st->config_yaml + a, st->extra_hash_text, b + 1);
    }
    if (!st->print_config)
        return 0;
    yaml = cfg_emit(sec, 1);
    printf("# %s (%s %s): %s\n", st->spec->stage, BF_NAME, BF_VERSION,
           st->spec->summary);
    if (!*yaml) {
        printf("%s: {}\n", st->spec->stage);
    } else {
        printf("%s:\n", st->spec->stage);
        for (const char *p = yaml; *p;) { /* indent every line by two */
            size_t n = strcspn(p, "\n");
            printf("  %.*s\n", (int)n, p);
            p += n + (p[n] == '\n');
        }
    }
    fflush(stdout);
    free(yaml);
    st->done = 1;
    return 1;
}

static ss_prov make_prov(const cli_stage *st)
{
    ss_prov p = {.program = st->spec->stage,
                 .version = BF_VERSION,
                 .config_yaml = st->config_yaml ? st->config_yaml : "",
                 .n_inputs = st->n_inputs,
                 .inputs = (const char *const *)st->input_names,
                 .input_hashes = st->input_hashes};
    return p;
}

/* Begin the transaction (cli_begin without the state checks). */
static int open_transaction(cli_stage *st)
{
    if (!st->session_path)
        return bf_fail(&st->err, BF_EX_SOFTWARE,
                       "cli_open without a session argument");
    if (!st->config_yaml)
        return bf_fail(&st->err, BF_EX_SOFTWARE,
                       "cli_open before cli_settings_done");
    if (st->session)
        return bf_fail(&st->err, BF_EX_SOFTWARE,
                       "cli_begin: the transaction is already open");
    return ss_begin(st->session_path,
                    st->spec->group ? st->spec->group : st->spec->stage,
                    st->spec->creates_session ? SS_CREATE_YES : SS_CREATE_NO,
                    LOCK_WAIT_S, &st->session, &st->err);
}

/* The up-to-date check (cli_check's second half). */
static int check_up_to_date(cli_stage *st)
{
    ss_prov p = make_prov(st);
    if (!st->force && ss_up_to_date(st->session, &p)) {
        st->up_to_date = 1;
        st->done = 1;
        cli_info(st, "%s: up to date", st->session_path);
        return 1;
    }
    return 0;
}

int cli_open_hashed(cli_stage *st, const char *const *names,
                    const uint64_t *hashes, size_t n_inputs)
{
    if (st->err.code || st->done)
        return st->err.code ? st->err.code : 1;
    if (open_transaction(st))
        return st->err.code;
    for (size_t i = 0; i < n_inputs; i++)
        cli_need(st, names[i]);
    for (size_t i = 0; i < st->n_inputs; i++)
        for (size_t j = 0; j < n_inputs; j++)
            if (!strcmp(st->input_names[i], names[j]))
                st->input_hashes[i] = hashes[j];
    st->inputs_hashed = 1;
    return check_up_to_date(st);
}

int cli_begin(cli_stage *st)
{
    if (st->err.code || st->done)
        return st->err.code ? st->err.code : 1;
    return open_transaction(st);
}

int cli_has(const cli_stage *st, const char *dataset)
{
    return st->session && ss_exists(st->session, dataset);
}

void cli_need(cli_stage *st, const char *name)
{
    for (size_t i = 0; i < st->n_inputs; i++)
        if (strcmp(st->input_names[i], name) == 0)
            return;
    st->input_names = bf_realloc(st->input_names,
                                 (st->n_inputs + 1) * sizeof *st->input_names);
    st->input_hashes = bf_realloc(st->input_hashes, (st->n_inputs + 1) *
                                                        sizeof *st->input_hashes);
    st->input_names[st->n_inputs] = bf_strdup(name);
    st->input_hashes[st->n_inputs++] = 0;
}

int cli_has_all(const cli_stage *st, const char *const *datasets, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!cli_has(st, datasets[i]))
            return 0;
    return 1;
}

int cli_want(cli_stage *st, const char *const *datasets, size_t n)
{
    if (!cli_has_all(st, datasets, n))
        return 0;
    for (size_t i = 0; i < n; i++)
        cli_need(st, datasets[i]);
    return 1;
}

size_t cli_want_each(cli_stage *st, const char *const *datasets, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        k += cli_want(st, &datasets[i], 1);
    return k;
}

int cli_check(cli_stage *st)
{
    if (st->err.code || st->done)
        return st->err.code ? st->err.code : 1;
    if (!st->session)
        return bf_fail(&st->err, BF_EX_SOFTWARE,
                       "cli_check without cli_begin");
    for (size_t i = 0; i < st->n_inputs; i++) {
        const char *in = st->input_names[i];
        int rc = strncmp(in, "file:", 5)
                     ? ss_hash_dataset(st->session, in, &st->input_hashes[i],
                                       &st->err)
                     : ss_hash_file(in + 5, &st->input_hashes[i], &st->err);
        if (rc)
            return st->err.code;
        cli_verbose(st, "input %s: %016llx", in,
                    (unsigned long long)st->input_hashes[i]);
    }
    st->inputs_hashed = 1;
    return check_up_to_date(st);
}

int cli_open(cli_stage *st, const char *const *inputs, size_t n_inputs)
{
    if (cli_begin(st))
        return st->err.code ? st->err.code : 1;
    for (size_t i = 0; i < n_inputs; i++)
        cli_need(st, inputs[i]);
    return cli_check(st);
}

int cli_commit(cli_stage *st)
{
    if (st->err.code)
        return st->err.code;
    if (!st->session || !st->inputs_hashed)
        return bf_fail(&st->err, BF_EX_SOFTWARE,
                       "cli_commit without cli_open (or cli_begin and "
                       "cli_check)");
    ss_prov p = make_prov(st);
    if (ss_provenance(st->session, &p, &st->err) ||
        ss_commit(st->session, st->command_line, &st->err))
        return st->err.code;
    cli_info(st, "wrote /%s to %s",
             st->spec->group ? st->spec->group : st->spec->stage,
             st->session_path);
    /* damaged groups left out: said even with -q (data was dropped) */
    for (const char *n = ss_notes(st->session); *n;) {
        size_t k = strcspn(n, "\n");
        fprintf(stderr, "%s: %s: %.*s\n", st->spec->stage, st->session_path,
                (int)k, n);
        n += k + (n[k] == '\n');
    }
    return 0;
}

int cli_end(cli_stage *st)
{
    int code = st->err.code;
    if (code)
        fprintf(stderr, "%s: %s\n", st->spec ? st->spec->stage : "bodyflight",
                st->err.msg);
    ss_close(st->session);
    cfg_free(st->config);
    free(st->command_line);
    free(st->config_yaml);
    free(st->extra_hash_text);
    for (size_t i = 0; i < st->n_inputs; i++)
        free(st->input_names[i]);
    free(st->input_names);
    free(st->input_hashes);
    free(st->sessions);
    st->sessions = NULL;
    st->n_sessions = 0;
    st->session = NULL;
    st->config = NULL;
    st->command_line = st->config_yaml = st->extra_hash_text = NULL;
    st->input_names = NULL;
    st->input_hashes = NULL;
    st->n_inputs = 0;
    st->inputs_hashed = 0;
    return code;
}

static void vmessage(const cli_stage *st, const char *fmt, va_list ap)
{
    char buf[2048];
    vsnprintf(buf, sizeof buf, fmt, ap);
    fprintf(stderr, "%s: %s\n", st->spec->stage, buf);
}

void cli_info(const cli_stage *st, const char *fmt, ...)
{
    va_list ap;
    if (st->quiet)
        return;
    va_start(ap, fmt);
    vmessage(st, fmt, ap);
    va_end(ap);
}

void cli_verbose(const cli_stage *st, const char *fmt, ...)
{
    va_list ap;
    if (!st->verbose || st->quiet)
        return;
    va_start(ap, fmt);
    vmessage(st, fmt, ap);
    va_end(ap);
}

/* floor(done * scale / total) without overflow (done <= total). */
static size_t percent(size_t done, size_t total, size_t scale)
{
    return total > SIZE_MAX / scale ? done / (total / scale)
                                    : done * scale / total;
}

void cli_progress(const cli_stage *st, const char *label, size_t done,
                  size_t total)
{
    if (st->quiet || total == 0)
        return;
    if (done > total)
        done = total;
    /* integer percentages (exact, so each is printed once) and tenths */
    size_t pct = percent(done, total, 100);
    if (st->stderr_tty) {
        if (done > 0 && done < total && pct == percent(done - 1, total, 100))
            return;
        fprintf(stderr, "\r%s: %s %zu/%zu (%zu%%)%s", st->spec->stage, label,
                done, total, pct, done == total ? "\n" : "");
        fflush(stderr);
        return;
    }
    if (done == 0 || percent(done, total, 10) == percent(done - 1, total, 10))
        return;
    fprintf(stderr, "%s: %s %zu/%zu (%zu%%)\n", st->spec->stage, label, done,
            total, pct);
}
