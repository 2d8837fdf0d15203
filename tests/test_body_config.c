/* test_body_config.c - subject files: the shipped default equals the
 * built-in default; edits take effect; bad values and unknown keys are
 * located config errors. */
#include "harness.h"
#include "bf.h"
#include "body.h"
#include "body_config.h"
#include "config.h"

static int load_text(const char *text, body_model *b, bf_err *e)
{
    cfg_doc *d = NULL;
    int rc = cfg_load_string("subject.yaml", text, &d, e);
    if (!rc)
        rc = body_from_config(cfg_root(d), b, e);
    cfg_free(d);
    return rc;
}

static void test_default_file(th_state *t)
{
    cfg_doc *d = NULL;
    bf_err e;
    static body_model a, b;
    bf_err_clear(&e);
    TH_EQ(t, cfg_load("configs/subjects/default.yaml", &d, &e), 0);
    if (!d)
        return;
    TH_EQ(t, body_from_config(cfg_root(d), &a, &e), 0);
    if (e.code)
        fprintf(stderr, "%s\n", e.msg);
    cfg_free(d);
    body_default(&b);
    TH_NEAR(t, a.total_mass, b.total_mass, 1e-12);
    TH_NEAR(t, a.S_ref, b.S_ref, 1e-12);
    TH_NEAR(t, a.rho, 1.2, 0);
    int same = 1;
    for (int s = 0; s < SK_NSEG; s++) {
        for (int i = 0; i < 9; i++)
            same &= fabs(a.seg[s].inertia[i] - b.seg[s].inertia[i]) < 1e-12;
        for (int i = 0; i < 3; i++)
            same &= fabs(a.seg[s].cg[i] - b.seg[s].cg[i]) < 1e-12 &&
                    fabs(a.seg[s].area[i] - b.seg[s].area[i]) < 1e-12;
    }
    TH_CHECK(t, same);

    /* an empty file is the default too */
    bf_err_clear(&e);
    TH_EQ(t, load_text("", &a, &e), 0);
    TH_NEAR(t, a.total_mass, b.total_mass, 1e-12);
}

static void test_edits(th_state *t)
{
    static body_model b;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, load_text("mass: 70\nbelt: 3\ncontainer: {mass: 12}\n"
                       "helmet: {mass: 0}\nair: {altitude: 4000}\n", &b, &e), 0);
    TH_NEAR(t, b.total_mass, 70 + 3 + 12, 1e-12);
    TH_NEAR(t, b.rho, body_isa_density(4000), 1e-15);
    /* no helmet: no padding of the head */
    TH_NEAR(t, b.seg[SK_HEAD].area[1], BF_PI * 0.078 * 0.115, 1e-15);
    bf_err_clear(&e);
    TH_EQ(t, load_text("stature: 1.62\n", &b, &e), 0);
    TH_NEAR(t, b.subject.container_pos[1], -(0.11 * 0.9 + 0.075), 1e-15);
    /* the helmet's default position scales with stature too */
    TH_NEAR(t, b.subject.helmet_pos[2], 0.13 * 0.9, 1e-15);
    TH_NEAR(t, b.subject.helmet_pos[0], 0, 0);
    TH_NEAR(t, b.l_ref, 1.62, 0);
    /* the momentum formulation (model.md 4): the paper's rigid unless
     * asked */
    TH_EQ(t, b.momentum, BODY_MOMENTUM_RIGID);
    bf_err_clear(&e);
    TH_EQ(t, load_text("momentum: full\n", &b, &e), 0);
    TH_EQ(t, b.momentum, BODY_MOMENTUM_FULL);
    TH_EQ(t, b.subject.momentum, BODY_MOMENTUM_FULL);
}

static void test_bad_input(th_state *t)
{
    static body_model b;
    struct { const char *text, *want; } cases[] = {
        {"mass: -80\n", "mass"},
        {"stature: -1.8\n", "stature"},
        {"jumpsuit: 1.6\n", "jumpsuit"},
        {"jumpsuit: 0.9\n", "jumpsuit"},
        {"statur: 1.8\n", "statur"},          /* unknown key */
        {"aero: {C_X: 1}\n", "C_X"},          /* unknown nested key */
        {"container: {size: [0.3, 0.1]}\n", "size"},
        {"air: {density: 1.2, altitude: 100}\n", "not both"},
        {"mass: heavy\n", "mass"},
        {"momentum: rigdi\n", "rigid"},      /* did you mean */
    };
    for (size_t i = 0; i < BF_LEN(cases); i++) {
        bf_err e;
        bf_err_clear(&e);
        int rc = load_text(cases[i].text, &b, &e);
        TH_EQ(t, rc, BF_EX_USAGE);
        TH_CHECK(t, strstr(e.msg, cases[i].want) != NULL);
        TH_CHECK(t, strstr(e.msg, "subject.yaml:") != NULL); /* located */
        if (!strstr(e.msg, cases[i].want) || !strstr(e.msg, "subject.yaml:"))
            fprintf(stderr, "  case %zu: %s\n", i, e.msg);
    }
}

int main(void)
{
    th_state t = TH_INIT("test_body_config");
    TH_RUN(&t, test_default_file);
    TH_RUN(&t, test_edits);
    TH_RUN(&t, test_bad_input);
    return th_done(&t);
}
