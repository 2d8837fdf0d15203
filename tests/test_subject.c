/* test_subject.c - subj_load: the config's `subject` key, relative to the
 * config file; default when absent; the file's canonical YAML in the
 * config hash; unknown keys, bad values and missing files rejected with
 * the file named. */
#include "harness.h"
#include "bf.h"
#include "cli.h"
#include "subject.h"

#include <sys/stat.h>

static const cli_spec spec = {"demo_subj", "demo_subj [options] SESSION.h5",
                              "load a subject", 1, 0, NULL};
static char dir[512];

static void write_file(const char *name, const char *text)
{
    char p[700];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* cli_start with --config DIR/cfg.yaml (cfg text) and subj_load. */
static int load(cli_stage *st, const char *cfg, body_model *b)
{
    char cp[700];
    write_file("cfg.yaml", cfg);
    snprintf(cp, sizeof cp, "%s/cfg.yaml", dir);
    char *argv[] = {"demo_subj", "--config", cp, "x.h5", NULL};
    if (cli_start(st, 4, argv, &spec))
        return -1;
    return subj_load(st, b);
}

static void test_default(th_state *t)
{
    cli_stage st;
    body_model b, d;
    body_default(&d);
    TH_EQ(t, load(&st, "name: a\n", &b), 0);
    TH_NEAR(t, b.total_mass, d.total_mass, 0);
    TH_NEAR(t, b.stature, 1.80, 0);
    TH_CHECK(t, st.extra_hash_text == NULL); /* nothing added to the hash */
    TH_EQ(t, cli_end(&st), 0);
}

static void test_file(th_state *t)
{
    cli_stage st;
    body_model b;
    write_file("subjects/heavy.yaml", "mass: 95\nbelt: 4\n");
    /* the path is relative to the config's directory, not the cwd */
    TH_EQ(t, load(&st, "subject: subjects/heavy.yaml\n", &b), 0);
    TH_NEAR(t, b.mass_nominal, 95, 0);
    body_model d;
    body_default(&d);
    /* model.md 3: equipment adds on top of the body mass */
    TH_NEAR(t, b.total_mass - d.total_mass, 95 - 80 + 4, 1e-9);
    TH_CHECK(t, st.extra_hash_text != NULL &&
                    strstr(st.extra_hash_text, "mass: 95") &&
                    strstr(st.extra_hash_text, "belt: 4"));
    /* the hash text is canonical: defaults are spelt out too */
    TH_CHECK(t, st.extra_hash_text && strstr(st.extra_hash_text, "stature:"));
    TH_CHECK(t, cli_settings_done(&st) == 0);
    TH_CHECK(t, strstr(st.config_yaml, "---\n") != NULL &&
                    strstr(st.config_yaml, "mass: 95") != NULL);
    TH_EQ(t, cli_end(&st), 0);
}

static void test_errors(th_state *t)
{
    cli_stage st;
    body_model b;
    write_file("subjects/typo.yaml", "mass: 70\nstatue: 1.7\n");
    TH_EQ(t, load(&st, "subject: subjects/typo.yaml\n", &b), 64);
    TH_CHECK(t, strstr(st.err.msg, "subject: ") == st.err.msg);
    TH_CHECK(t, strstr(st.err.msg, "statue") != NULL);
    TH_CHECK(t, strstr(st.err.msg, "typo.yaml") != NULL);
    cli_end(&st);

    write_file("subjects/light.yaml", "mass: 5\n");
    TH_EQ(t, load(&st, "subject: subjects/light.yaml\n", &b), 64);
    TH_CHECK(t, strstr(st.err.msg, "light.yaml") != NULL &&
                    strstr(st.err.msg, "mass") != NULL);
    cli_end(&st);

    TH_EQ(t, load(&st, "subject: subjects/none.yaml\n", &b), 66);
    TH_CHECK(t, strstr(st.err.msg, "subjects/none.yaml") != NULL);
    cli_end(&st);

    TH_EQ(t, load(&st, "subject: [1, 2]\n", &b), 64);
    TH_CHECK(t, strstr(st.err.msg, "subject") != NULL);
    cli_end(&st);
}

int main(void)
{
    th_state t = TH_INIT("test_subject");
    th_tmp(dir, sizeof dir, "subject");
    mkdir(dir, 0777);
    char sd[700];
    snprintf(sd, sizeof sd, "%s/subjects", dir);
    mkdir(sd, 0777);
    TH_RUN(&t, test_default);
    TH_RUN(&t, test_file);
    TH_RUN(&t, test_errors);
    return th_done(&t);
}
