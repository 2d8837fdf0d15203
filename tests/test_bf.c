/* test_bf.c - what every module shares (lib/bf.c): the first error wins,
 * context prefixes, the one name rule, opening only regular files. */
#include "harness.h"
#include "bf.h"

#include <fcntl.h>
#include <unistd.h>

static void test_first_error_wins(th_state *t)
{
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, e.code, 0);
    TH_EQ(t, bf_fail(&e, BF_EX_NOINPUT, "a.h5: no /pca (%d)", 1),
          BF_EX_NOINPUT);
    /* a second failure keeps the first code and message, returns it */
    TH_EQ(t, bf_fail(&e, BF_EX_IOERR, "later"), BF_EX_NOINPUT);
    TH_CHECK(t, strcmp(e.msg, "a.h5: no /pca (1)") == 0);
    TH_EQ(t, bf_context(&e, "%s: ", "pca"), BF_EX_NOINPUT);
    TH_CHECK(t, strcmp(e.msg, "pca: a.h5: no /pca (1)") == 0);
    /* context without an error does nothing; code 0 becomes internal */
    bf_err_clear(&e);
    TH_EQ(t, bf_context(&e, "x: "), 0);
    TH_CHECK(t, e.msg[0] == '\0');
    TH_EQ(t, bf_fail(&e, 0, "no code"), BF_EX_SOFTWARE);
    /* long messages and prefixes are cut, always terminated */
    char big[4000];
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    bf_err_clear(&e);
    bf_fail(&e, BF_EX_DATAERR, "%s", big);
    TH_EQ(t, strlen(e.msg), sizeof e.msg - 1);
    bf_context(&e, "%s", "pre: ");
    TH_EQ(t, strlen(e.msg), sizeof e.msg - 1);
    TH_CHECK(t, strncmp(e.msg, "pre: xxx", 8) == 0);
}

static void test_name_rule(th_state *t)
{
    char longest[BF_NAME_MAX + 2];
    memset(longest, 'a', BF_NAME_MAX);
    longest[BF_NAME_MAX] = '\0';
    TH_CHECK(t, bf_name_ok(longest));           /* 64 characters */
    longest[BF_NAME_MAX] = 'a';
    longest[BF_NAME_MAX + 1] = '\0';
    TH_CHECK(t, !bf_name_ok(longest));          /* 65 */
    static const char *const good[] = {"a", "9", "pc1_rigid", "A.b+c-d",
                                       "x..y"};
    static const char *const bad[] = {"", ".", "..", "-x", "_a", ".x",
                                      "a/b", "a b", "a\n", "é", "+1"};
    for (size_t i = 0; i < BF_LEN(good); i++)
        TH_CHECK(t, bf_name_ok(good[i]));
    for (size_t i = 0; i < BF_LEN(bad); i++)
        TH_CHECK(t, !bf_name_ok(bad[i]));
    TH_CHECK(t, !bf_name_ok(NULL));
}

static void test_open_regular(th_state *t)
{
    char dir[512], reg[600], fifo[600], missing[600];
    th_tmp(dir, sizeof dir, "bf");
    mkdir(dir, 0777);
    snprintf(reg, sizeof reg, "%s/file.yaml", dir);
    snprintf(fifo, sizeof fifo, "%s/fifo.yaml", dir);
    snprintf(missing, sizeof missing, "%s/none.yaml", dir);
    FILE *f = fopen(reg, "w");
    fputs("x: 1\n", f);
    fclose(f);
    unlink(fifo);
    TH_CHECK(t, mkfifo(fifo, 0600) == 0);
    int fd;
    bf_err e;
    bf_err_clear(&e);
    TH_EQ(t, bf_open_regular(reg, "config file", &fd, &e), 0);
    TH_CHECK(t, fd >= 0 && !(fcntl(fd, F_GETFL) & O_NONBLOCK));
    char c[8] = {0};
    TH_EQ(t, read(fd, c, 4), 4);
    TH_CHECK(t, strcmp(c, "x: 1") == 0);
    close(fd);
    static const struct { const char *what; int code; } cases[] = {
        {"a FIFO", BF_EX_USAGE}, {"a directory", BF_EX_USAGE},
        {"cannot open", BF_EX_NOINPUT}};
    const char *paths[3] = {fifo, dir, missing};
    for (int i = 0; i < 3; i++) {
        bf_err_clear(&e);
        fd = 7;
        TH_EQ(t, bf_open_regular(paths[i], "recording", &fd, &e),
              cases[i].code);
        TH_EQ(t, fd, -1);
        TH_CHECK(t, strstr(e.msg, paths[i]) != NULL);
        TH_CHECK(t, strstr(e.msg, "recording") != NULL);
        TH_CHECK(t, strstr(e.msg, cases[i].what) != NULL);
    }
    FILE *s = NULL;
    bf_err_clear(&e);
    TH_EQ(t, bf_fopen_regular(reg, "config file", &s, &e), 0);
    TH_CHECK(t, s && fgetc(s) == 'x');
    if (s)
        fclose(s);
    bf_err_clear(&e);
    TH_EQ(t, bf_fopen_regular(fifo, "config file", &s, &e), BF_EX_USAGE);
    TH_CHECK(t, s == NULL);
    unlink(fifo);
    char *dup = bf_strdup("abc");
    TH_CHECK(t, strcmp(dup, "abc") == 0);
    free(dup);
}

int main(void)
{
    th_state t = TH_INIT("test_bf");
    TH_RUN(&t, test_first_error_wins);
    TH_RUN(&t, test_name_rule);
    TH_RUN(&t, test_open_regular);
    return th_done(&t);
}
