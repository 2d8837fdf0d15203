/*
 * config.h - YAML configuration on libyaml (prefix cfg_).
 *
 * A config file is parsed into a tree that remembers file:line:column of
 * every node.  Stages read it through typed accessors on a cfg_sec (a
 * mapping being read).  Each accessor
 *   - returns the value from the file, or the default when the key is
 *     absent,
 *   - checks type and range; a wrong value is an error
 *     "FILE:LINE:COL: sim.dt: expected a number > 0, got 'abc'",
 *   - records the key, the value actually used and its doc string in the
 *     section's *effective* tree.
 * cfg_finish() then rejects every key of the file that no accessor asked
 * for ("unknown key 'dtt' in sim; did you mean 'dt'?"), and cfg_emit()
 * prints the effective tree: the canonical, fully defaulted YAML used for
 * --print-config (with doc comments) and for provenance hashes (without).
 *
 * Value rules shared by all accessors: an explicit null (`key:`, `key: ~`,
 * `key: null`) reads as the default; numbers and booleans must be plain
 * (unquoted) scalars, parsed in the C locale whatever the process locale
 * (YAML 1.2 core forms: 1, -2.5, 1e-3, .5, .inf, -.inf; integers also 0x1F,
 * 0o17); booleans are true/false, yes/no, on/off (any of lower, Title or
 * UPPER case) and nothing else ("1" is not a boolean).  Anchors and aliases
 * are resolved; merge keys (<<), tags other than !!str and duplicate keys
 * are errors.
 *
 * Ownership: everything (sections, strings returned by accessors) belongs
 * to the cfg_doc and lives until cfg_free().  No global state.
 */
#ifndef BF_CONFIG_H
#define BF_CONFIG_H

#include <stddef.h>

#include "bf.h"

typedef struct cfg_doc cfg_doc;
typedef struct cfg_sec cfg_sec;

/* Parse a YAML file (one document whose root is a mapping; an empty file
 * is an empty mapping).  Syntax errors carry file:line:column. */
int cfg_load(const char *path, cfg_doc **out, bf_err *e);
/* Parse YAML text; `name` is used in messages in place of a file name. */
int cfg_load_string(const char *name, const char *text, cfg_doc **out,
                    bf_err *e);
/* An empty document (no file). */
cfg_doc *cfg_new(void);
void cfg_free(cfg_doc *d);

/* Apply a command-line override "a.b.c=value": value is parsed as a YAML
 * flow node ("0.5", "[1, 2]", "{pc: 1}"; empty = null), intermediate
 * mappings are created, and messages about it say "--set a.b.c=value".
 * It replaces what the file said.  Relative paths it sets resolve against
 * the current directory.  Call before reading any section (else
 * BF_EX_SOFTWARE).  Returns 0 or BF_EX_USAGE. */
int cfg_set(cfg_doc *d, const char *assignment, bf_err *e);

/* Directory of the file the document came from ("." for strings); used to
 * resolve relative paths. */
const char *cfg_dir(const cfg_doc *d);

/* The root mapping as a section, and a named section under it (a missing
 * key reads as an empty mapping).  Sections are created once per key:
 * asking twice returns the same cfg_sec. */
cfg_sec *cfg_root(cfg_doc *d);
cfg_sec *cfg_sub(cfg_sec *s, const char *key, const char *doc);

/* Dotted name of a section ("sim.runs.turn") for messages. */
const char *cfg_name(const cfg_sec *s);

/* Kind of the value under key. */
enum cfg_kind { CFG_ABSENT, CFG_SCALAR, CFG_SEQ, CFG_MAP, CFG_NULL };
enum cfg_kind cfg_kind(cfg_sec *s, const char *key);
/* "FILE:LINE:COL" of the value under key (or of the section when key is
 * NULL or absent); for messages. */
const char *cfg_where(cfg_sec *s, const char *key);

/* Kind and "FILE:LINE:COL" of the i-th element of the sequence under key
 * (CFG_ABSENT, and the location of key, when key is not a sequence or i
 * is past its end); for checking a list element by element and naming
 * the element in messages.  Neither marks anything as read. */
enum cfg_kind cfg_item_kind(cfg_sec *s, const char *key, size_t i);
const char *cfg_where_item(cfg_sec *s, const char *key, size_t i);

/* Typed scalar accessors.  min/max are inclusive bounds (use -INFINITY /
 * INFINITY for none).  `doc` is a one-line description for
 * --print-config.  Return 0 or BF_EX_USAGE with a located message. */
int cfg_double(cfg_sec *s, const char *key, double def, double min,
               double max, const char *doc, double *out, bf_err *e);
/* Like cfg_double but min is exclusive (strictly positive steps etc.). */
int cfg_double_gt(cfg_sec *s, const char *key, double def, double min_excl,
                  double max, const char *doc, double *out, bf_err *e);
int cfg_int(cfg_sec *s, const char *key, long def, long min, long max,
            const char *doc, long *out, bf_err *e);
int cfg_bool(cfg_sec *s, const char *key, int def, const char *doc,
             int *out, bf_err *e);
/* def may be NULL: then an absent key yields *out = NULL and is emitted as
 * null. */
int cfg_string(cfg_sec *s, const char *key, const char *def,
               const char *doc, const char **out, bf_err *e);
/* A path: relative paths are resolved against the directory of the file
 * that set them (".": left as written; a default resolves against
 * cfg_dir); the effective tree keeps what the user wrote.  An empty path
 * is an error. */
int cfg_path(cfg_sec *s, const char *key, const char *def, const char *doc,
             const char **out, bf_err *e);
/* One of `choices` (NULL-terminated); *out = its index.  Wrong value:
 * error listing the choices, with a did-you-mean.  def < 0: the key is
 * required (absent = error). */
int cfg_enum(cfg_sec *s, const char *key, const char *const *choices,
             int def, const char *doc, int *out, bf_err *e);
/* A sequence of numbers (a single scalar reads as a 1-element list).
 * *out is owned by the doc. */
int cfg_doubles(cfg_sec *s, const char *key, const double *def, size_t ndef,
                const char *doc, const double **out, size_t *n, bf_err *e);
int cfg_strings(cfg_sec *s, const char *key, const char *const *def,
                size_t ndef, const char *doc, const char *const **out,
                size_t *n, bf_err *e);

/* Mappings with user-chosen keys (e.g. sim.runs.<name>): number of
 * entries (-1 with e set when s is not a mapping), i-th key (NULL past the
 * end), and the i-th value as a section (must be a mapping or null, else
 * error; same cfg_sec as cfg_sub(s, key)).  Entries keep file order.
 * Keys count as read only through an accessor or cfg_map_entry. */
int cfg_map_size(cfg_sec *s, bf_err *e);
const char *cfg_map_key(cfg_sec *s, size_t i);
int cfg_map_entry(cfg_sec *s, size_t i, cfg_sec **out, bf_err *e);

/* The i-th key of a mapping of user-named entries (sim.runs, track.cases,
 * freqresp.plants, ...), checked against the name rule of bf.h
 * (bf_name_ok) and against `reserved` (NULL-terminated names the entry may
 * not take, e.g. datasets of the same group; NULL = none).  A bad name is
 * BF_EX_USAGE with the key's location, `what` ("run", "plant") and the
 * rule.  *out points into the doc. */
int cfg_map_name(cfg_sec *s, size_t i, const char *what,
                 const char *const *reserved, const char **out, bf_err *e);

/* Sequences of mappings or scalars under key: length (0 when absent or
 * null, -1 with e set when not a sequence); i-th element as a section
 * (a mapping; a null element reads as an empty one), or the i-th scalar
 * text.  Elements never asked for are emitted as written. */
int cfg_seq_size(cfg_sec *s, const char *key, bf_err *e);
int cfg_seq_entry(cfg_sec *s, const char *key, size_t i, cfg_sec **out,
                  bf_err *e);
int cfg_seq_scalar(cfg_sec *s, const char *key, size_t i, const char **out,
                   bf_err *e);

/* Reject keys of s (recursively, through every sub-section asked for) that
 * no accessor read: error with file:line:col and a did-you-mean drawn
 * from the keys that were asked for.  Sections never asked for are not
 * checked here (the caller decides). */
int cfg_finish(cfg_sec *s, bf_err *e);

/* Reject keys of s that are not in `allowed` (n names), with location and
 * did-you-mean; marks nothing as read (used for the root of a session
 * config, whose sections belong to different stages). */
int cfg_check_keys(cfg_sec *s, const char *const *allowed, size_t n,
                   bf_err *e);

/* 1 if an accessor (or cfg_sub / cfg_seq_size) asked s for key, else 0. */
int cfg_was_read(const cfg_sec *s, const char *key);

/* Canonical YAML of the effective tree of s, malloc'd (caller frees).
 * with_docs = 1 adds "# doc" comments (for --print-config); 0 gives the
 * text hashed for provenance.  Block style, keys in access order, numbers
 * in the shortest of %.15g/%.16g/%.17g that reads back exactly, lists of
 * numbers and strings in flow style ([1, 2]), strings quoted when they
 * would otherwise read as something else.  Loading the text and reading
 * it with the same accessors emits the same text. */
char *cfg_emit(cfg_sec *s, int with_docs);

/* Closest of `word` among `cands` (n) by edit distance (Levenshtein with
 * adjacent transpositions, case-insensitive), or NULL if none is within
 * about a third of its length ((len + 1) / 3 edits); ties go to the first
 * candidate.  For did-you-mean messages elsewhere. */
const char *cfg_closest(const char *word, const char *const *cands,
                        size_t n);

#endif
