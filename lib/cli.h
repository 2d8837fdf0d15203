/*
 * cli.h - what every stage executable shares (prefix cli_): the command
 * line of design.md ("STAGE [options] SESSION.h5" with --config FILE,
 * --set k=v, --force, --print-config, -q, -v, --help, --version), loading
 * the config, messages, progress lines, and the stage transaction
 * (lock, up-to-date check, provenance, atomic commit).
 *
 * A stage's main() is:
 *
 *     cli_stage st;
 *     if (cli_start(&st, argc, argv, &spec)) return cli_end(&st);
 *     cfg_sec *sec = cli_section(&st);           // the stage's section
 *     ... read settings with cfg_* ...
 *     if (cli_settings_done(&st)) return cli_end(&st);  // unknown keys,
 *                                                 // --print-config
 *     if (cli_open(&st, inputs, n_inputs)) return cli_end(&st);
 *                         // (or cli_begin / cli_need / cli_check, below)
 *     if (st.up_to_date) return cli_end(&st);     // says "up to date"
 *     ... read inputs from st.session, compute, write ...
 *     cli_commit(&st);
 *     return cli_end(&st);                        // prints error, frees
 *
 * cli_start, cli_settings_done and cli_open return 0 when the stage
 * should go on and nonzero when it must stop: on an error, and also after
 * --help, --version, --print-config and "up to date" (st.done = 1, exit
 * status 0).  In every case `return cli_end(&st)` gives the exit status.
 * Errors go to st.err; cli_end prints "STAGE: message" on stderr and
 * returns the exit code (0, 64 usage, 65 data, 66 missing input, 70
 * internal, 73 cannot create, 74 I/O).
 *
 * Command line: options and positionals in any order ("--" ends options);
 * --config FILE / --config=FILE; --set KEY=VALUE (repeatable, applied in
 * order after the file, so the last one wins) where KEY is the full dotted
 * key from the top of the session config, e.g. --set pca.n_components=5.
 * --print-config needs no positional argument.
 */
#ifndef BF_CLI_H
#define BF_CLI_H

#include <stddef.h>
#include <stdint.h>

#include "bf.h"
#include "config.h"
#include "session.h"

/* An option of one stage that takes a value ("--format bids" or
 * "--format=bids"); the value is kept as given (st->option_values[i], NULL
 * when absent; the last one wins), never parsed as YAML: paths stay
 * literal. */
typedef struct cli_option {
    const char *name;      /* "--format" */
    const char *arg;       /* "FORMAT", for --help */
    const char *help;      /* one line for --help */
} cli_option;

enum { CLI_MAX_OPTIONS = 8 };

typedef struct cli_spec {
    const char *stage;     /* "pca"; the config section, and the session
                              group unless `group` is set */
    const char *usage;     /* "pca [options] SESSION.h5" */
    const char *summary;   /* one line for --help */
    int n_positional;      /* 1 (SESSION) or 2 (RECORDING SESSION) */
    int creates_session;   /* 1: a missing session file is created */
    const char *group;     /* session group when it is not the stage name
                              ("xsens" for xsens2h5); NULL = stage */
} cli_spec;

/* n_positional = CLI_MANY_SESSIONS: "STAGE [options] SESSION.h5... -o DIR",
 * one or more sessions to read (st->sessions) and -o DIR / --output DIR
 * (st->output_dir); the stage sets st->session_path, the file it writes,
 * before cli_open or cli_open_hashed. */
#define CLI_MANY_SESSIONS (-1)

/* What a stage adds to the common command line (cli_start_ext). */
typedef struct cli_ext {
    const cli_option *options;  /* options with a value (at most
                                   CLI_MAX_OPTIONS) */
    int n_options;
    const char *force_help;     /* --help text of --force; NULL = "run
                                   even when ... is up to date" */
} cli_ext;

typedef struct cli_stage {
    const cli_spec *spec;
    const cli_ext *ext;             /* NULL for cli_start */
    bf_err err;
    int done;              /* 1: nothing more to do (help, version,
                              print-config, up to date) */
    int up_to_date;
    int force, quiet, verbose, print_config;
    int stderr_tty;                 /* progress lines rewrite in place */
    const char *config_path;        /* --config, or NULL */
    const char *positional[2];      /* RECORDING and/or SESSION */
    const char *session_path;       /* last positional */
    const char **sessions;          /* CLI_MANY_SESSIONS: SESSION.h5 */
    size_t n_sessions;              /*   arguments, in order */
    const char *output_dir;         /*   and -o DIR */
    const char *option_values[CLI_MAX_OPTIONS]; /* spec->options' values */
    char *command_line;             /* for the history attribute */
    cfg_doc *config;                /* the loaded config (or empty) */
    ss_file *session;               /* open transaction after cli_open */
    char *config_yaml;              /* canonical YAML of the section */
    char *extra_hash_text;          /* cli_hash_text() additions */
    /* inputs recorded for provenance (cli_need; owned) */
    size_t n_inputs;
    char **input_names;
    uint64_t *input_hashes;
    int inputs_hashed;              /* cli_check (or cli_open) ran */
} cli_stage;

/* Parse the command line and load the config (--config file or empty,
 * then --set overrides).  --help / --version print on stdout and set
 * st->done.  Usage errors are 64 with the usage line in the message. */
int cli_start(cli_stage *st, int argc, char **argv, const cli_spec *spec);
/* The same with stage options (ext->options: values in
 * st->option_values) and a --force text of the stage's own. */
int cli_start_ext(cli_stage *st, int argc, char **argv, const cli_spec *spec,
                  const cli_ext *ext);

/* The stage's own config section (cfg_sub of the root by stage name).
 * Always valid after cli_start, even when it returned nonzero. */
cfg_sec *cli_section(cli_stage *st);

/* Add text (e.g. a subject file's canonical YAML) to what the config hash
 * covers: config_yaml becomes the section's YAML followed by one
 * "---"-separated YAML document per text, in call order. */
void cli_hash_text(cli_stage *st, const char *text);

/* After all settings were read: check unknown keys in the root (top-level
 * keys must be the config sections of the stage registry (stages.h:
 * every stage but the cohort) or its shared keys: name, recording,
 * subject, session, plots, pipeline) and in the stage section; build the canonical YAML;
 * handle --print-config (prints the section with docs on stdout under a
 * top-level "STAGE:" key, ready to paste into a session config; sets
 * done). */
int cli_settings_done(cli_stage *st);

/* The session's name (the output folder OUT/<name> of pipeline.sh): the
 * config's top-level `name`, else the config file's base name without
 * ".yaml" / ".yml"; either must obey bf_name_ok (bf.h), else BF_EX_USAGE
 * naming the key's location or the file.  *out is malloc'd (caller
 * frees).  cli_settings_done checks an explicit `name` this way. */
int cli_session_name(cfg_doc *d, const char *config_path, char **out,
                     bf_err *e);

/* Begin the session transaction (lock wait 30 s; the session is created
 * when spec->creates_session) and hash the named inputs (datasets such
 * as "/euler/angles", or "file:PATH" for files outside the session); sets
 * st->up_to_date and done (never with --force) and says "up to date".
 * The same as cli_begin, cli_need for each input (a repeated name is
 * listed once) and cli_check. */
int cli_open(cli_stage *st, const char *const *inputs, size_t n_inputs);

/* Inputs declared inside the transaction, for a stage whose inputs
 * depend on what the session holds.  The session is opened once, under
 * the lock, so nothing can change between looking and hashing:
 *
 *     if (cli_begin(&st)) goto done;              // lock, open once
 *     int pca = cli_has(&st, "/pca/pc");          // look, under the lock
 *     cli_need(&st, "/euler/angles");             // an input it reads
 *     cli_want(&st, pair, 2);                     // inputs, if present
 *     if (cli_check(&st) || st.up_to_date) goto done;  // hash, up to date
 *
 * cli_begin returns 0 when the stage should go on (the transaction is
 * open: st->session), else as cli_open (error, or st->done already set);
 * it is an error (BF_EX_SOFTWARE) before cli_settings_done or twice. */
int cli_begin(cli_stage *st);
/* 1 when the open transaction's session holds dataset (a path like
 * "/pca/pc"), else 0 (also before cli_begin). */
int cli_has(const cli_stage *st, const char *dataset);
/* 1 when it holds every one of the n datasets, else 0. */
int cli_has_all(const cli_stage *st, const char *const *datasets, size_t n);
/* Declare an input: a dataset the stage reads ("/euler/angles"; one that
 * is missing fails in cli_check naming it, BF_EX_NOINPUT) or "file:PATH"
 * for a file outside the session.  A repeated name is listed once, in
 * the order of first declaration (the order provenance records); name is
 * copied. */
void cli_need(cli_stage *st, const char *name);
/* Declare the n datasets when every one of them exists (cli_has), and
 * return 1; else declare none and return 0. */
int cli_want(cli_stage *st, const char *const *datasets, size_t n);
/* Declare each of the n datasets that exists; returns how many did. */
size_t cli_want_each(cli_stage *st, const char *const *datasets, size_t n);
/* Hash the declared inputs and check whether the stage's output is up to
 * date (cli_open's second half): returns 0 when the stage should compute,
 * nonzero on an error or when up to date (st->up_to_date, st->done; never
 * with --force).  Needs cli_begin; cli_commit needs it (or cli_open). */
int cli_check(cli_stage *st);

/* cli_open for inputs outside the transaction's file whose hashes the
 * stage computed itself (the sessions a cohort summary read: name
 * "file:PATH", hash of everything read from it).  names are copied. */
int cli_open_hashed(cli_stage *st, const char *const *names,
                    const uint64_t *hashes, size_t n_inputs);

/* Write provenance and commit atomically; says what was written. */
int cli_commit(cli_stage *st);

/* Print the error if any, release everything, return the exit code. */
int cli_end(cli_stage *st);

/* Messages on stderr: info unless -q, verbose only with -v. */
void cli_info(const cli_stage *st, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
void cli_verbose(const cli_stage *st, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Progress line "STAGE: label done/total (P%)" rewritten in place when
 * stderr is a terminal (only when the percentage changes; a newline at
 * done == total); otherwise one line each time done crosses a multiple of
 * 10 % of total (at most 10 lines per task when called for every unit
 * done).  Nothing with -q.  Thread-safe when called under the caller's
 * own lock. */
void cli_progress(const cli_stage *st, const char *label, size_t done,
                  size_t total);

#endif
