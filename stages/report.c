/*
 * report - static HTML pages of a session and of a cohort (no server, no
 * external URL: the pages open from a USB stick or an archive).
 *
 *   report session SESSION.h5 DIR [NAME]   writes DIR/index.html: the
 *       figures found in DIR with their captions (README "Reading the
 *       figures"), key numbers, the validation table, margins, tracking,
 *       /fit coefficients, warnings read from the session (a trim that
 *       did not settle, a delay that could not be estimated, an
 *       incomplete group),
 *       provenance of every group (program, version, config hash, inputs,
 *       canonical config) and links to the session file and DIR/log/.
 *   report cohort COHORT.h5 DIR            writes DIR/index.html: the key
 *       numbers of /cohort in a sortable table linking to each session's
 *       page DIR/<name>/index.html (when it exists), differences from the
 *       reference, PC cosines, every plant's margins, the cohort figures
 *       beside COHORT.h5, provenance.
 *
 * Every value read from a file is data: text is HTML-escaped, link
 * targets are percent-encoded, and no value reaches a script.  Each number
 * taken directly from a dataset or attribute carries its source
 * (data-src = the object, data-i = the index in the flattened dataset, or
 * data-attr = the attribute) so that a test can compare the page with the
 * file; numbers show 4 significant digits.  The page is written to a
 * temporary file and renamed into place.
 */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bf.h"
#include "session.h"
#include "summary.h"

/* Captions of the figures, from README "Reading the figures" (prefix of
 * the file name, then the text). */
static const struct { const char *prefix, *title, *text; } captions[] = {
    {"pca.", "PCA (paper Fig. 3)",
     "Eigenvalues (fraction of posture variance) of the first 15 components "
     "and the control signals of the first six: a component whose control "
     "signal has the yaw rate's fundamental is the turning pattern."},
    {"similarity.", "Similarity (Fig. 4 top)",
     "The yaw rate flown with the first n components against the full "
     "recording, and Sim_n: how much of the manoeuvre n components "
     "reproduce."},
    {"dofrank_", "DOF ranking (Fig. 4 bottom)",
     "The same for one component with only its m largest DOFs engaged, and "
     "named subsets."},
    {"validation_", "Simulator validation",
     "Measured and simulated yaw rate of the replayed recording, with their "
     "difference."},
    {"trajectory.", "Trajectories (Fig. 5)",
     "Horizontal position of each sim run seen from above (orbiting, and "
     "its cancellation by a synergy, Eq. 10)."},
    {"bode_overlay.", "Plants of several sessions (Fig. 6)",
     "Gain and phase of the selected plants of every session on one Bode "
     "plot, with the margins of each in the legend: high gain at low "
     "frequency means efficient turning, a roll-off of about -20 dB/decade "
     "above the bandwidth means disturbance attenuation, the phase margin "
     "says how hard a simple proportional controller can push."},
    {"bode.", "Bode plot (Figs. 6, 7, 9, 10, 15)",
     "Gain (dB) and phase (deg) of each plant against frequency (rad/s, "
     "logarithmic), with gain and phase crossovers and the margins of the "
     "proportional loop marked. High gain at low frequency means efficient "
     "turning; a roll-off of about -20 dB/decade above the bandwidth means "
     "disturbance attenuation; the phase margin says how hard a simple "
     "proportional controller can push. \"rigid (paper)\" marks a plant "
     "flown in the paper's rigid-body formulation; \"trim not settled\" "
     "means the neutral pose kept turning after the trim, and the response "
     "is measured around that slow turn."},
    {"neutral_", "Modified neutral pose (Fig. 8)",
     "For a plant flown around a modified neutral pose, that pose (dark) "
     "over the recorded one (light), from above and from the side, with the "
     "DOFs that changed."},
    {"step.", "Step responses (Figs. 11, 12)",
     "The yaw rate after a step of the pattern angle; an initial move the "
     "wrong way is a non-minimum-phase plant."},
    {"track_", "Tracking (Figs. 13, 14)",
     "Reference and flown yaw rate, and each pattern angle under its "
     "limits."},
    {"stickfig_pc", "Animated component (Eq. 4)",
     "Components 1-3 animated by Eq. 4: amplitude two standard deviations "
     "of the component's control signal, one period of its dominant "
     "frequency."},
    {"reference.", "Patterns against the reference",
     "For each PC of each session, the |cosine| with the reference "
     "session's best-matching PC (1 = the same pattern up to sign): how "
     "close a student's patterns are to the instructor's."},
    {"progress.", "Before and after",
     "Key numbers of the same skydiver against the session date: do the "
     "margins improve with coaching?"},
};

static const char *const stage_order[] = {
    "xsens", "euler", "fit", "pca", "sim", "similarity", "dofrank",
    "freqresp", "track", "cohort"};

/* --- output helpers -------------------------------------------------- */

static void esc(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default:
            if ((unsigned char)*s < 0x20 && *s != '\n' && *s != '\t')
                fputc(' ', f);
            else
                fputc(*s, f);
        }
    }
}

/* A relative link target, percent-encoded (unreserved characters and '/'
 * kept). */
static void href(FILE *f, const char *s)
{
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
            (c >= '0' && c <= '9') || strchr("-._~/", c))
            fputc(c, f);
        else
            fprintf(f, "%%%02X", c);
    }
}

/* A number cell: 4 significant digits; its source when it is read
 * directly from the file (src = object, i >= 0 = flattened index, or attr
 * = attribute name). */
static void num(FILE *f, double v, const char *unit, const char *src,
                long i, const char *attr)
{
    if (!isfinite(v)) {
        fprintf(f, "<td class=\"na\" data-sort=\"\">%s</td>",
                isinf(v) ? (v > 0 ? "&infin;" : "-&infin;") : "&ndash;");
        return;
    }
    fprintf(f, "<td data-sort=\"%.17g\"", v);
    if (src) {
        fputs(" data-src=\"", f);
        esc(f, src);
        fputc('"', f);
        if (attr) {
            fputs(" data-attr=\"", f);
            esc(f, attr);
            fputc('"', f);
        } else {
            fprintf(f, " data-i=\"%ld\"", i);
        }
    }
    fprintf(f, "><span class=\"v\">%.4g</span>", v);
    if (unit && *unit) {
        fputs(" <span class=\"u\">", f);
        esc(f, unit);
        fputs("</span>", f);
    }
    fputs("</td>", f);
}

static void text_cell(FILE *f, const char *s)
{
    fputs("<td data-sort=\"", f);
    esc(f, s);
    fputs("\">", f);
    esc(f, s);
    fputs("</td>", f);
}

static const char *style =
    "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:1.5em auto;"
    "max-width:1100px;color:#222;line-height:1.4}"
    "h1{font-size:1.6em}h2{font-size:1.25em;margin-top:1.8em;border-bottom:"
    "1px solid #ccc}table{border-collapse:collapse;margin:.6em 0}"
    "th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}"
    "th{background:#eef2f7}td:first-child,th:first-child{text-align:left}"
    ".scroll{overflow-x:auto;max-width:100%}"
    "td.na{color:#999}.u{color:#777;font-size:.85em}"
    "th.sort{cursor:pointer}th.sort:after{content:' \\2195';color:#999}"
    "figure{margin:1.2em 0}figure img{max-width:100%;border:1px solid #ddd}"
    "figcaption{font-size:.92em;color:#333;margin-top:.3em}"
    ".warn{background:#fff4e0;border-left:4px solid #e69f00;padding:.4em "
    ".8em}pre{background:#f6f6f6;padding:.5em;overflow:auto;font-size:"
    ".85em}details{margin:.3em 0}.small{font-size:.9em;color:#555}";

/* Sorting by a click on a column head: numbers by data-sort, text
 * otherwise; no value of the page is code. */
static const char *sort_js =
    "document.querySelectorAll('table.sortable').forEach(function(t){"
    "t.querySelectorAll('th').forEach(function(th,c){th.classList.add('sort');"
    "th.addEventListener('click',function(){var b=t.tBodies[0],"
    "r=Array.prototype.slice.call(b.rows),asc=th.dataset.dir!=='a';"
    "th.dataset.dir=asc?'a':'d';r.sort(function(x,y){"
    "var p=x.cells[c].dataset.sort,q=y.cells[c].dataset.sort,"
    "u=parseFloat(p),v=parseFloat(q),k;if(p===''&&q!=='')return 1;"
    "if(q===''&&p!=='')return -1;"
    "k=(!isNaN(u)&&!isNaN(v))?u-v:p.localeCompare(q);return asc?k:-k;});"
    "r.forEach(function(x){b.appendChild(x);});});});});";

static void page_head(FILE *f, const char *title)
{
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
          "<meta name=\"viewport\" content=\"width=device-width\">"
          "<title>", f);
    esc(f, title);
    fprintf(f, "</title><style>%s</style></head>\n<body>\n", style);
}

static void page_end(FILE *f, int sortable)
{
    fprintf(f, "<p class=\"small\">Written by %s %s report.</p>\n",
            BF_NAME, BF_VERSION);
    if (sortable)
        fprintf(f, "<script>%s</script>\n", sort_js);
    fputs("</body></html>\n", f);
}

/* --- reading helpers ------------------------------------------------- */

static char *attr_s(ss_file *s, const char *obj, const char *name)
{
    bf_err e;
    char *v = NULL;
    bf_err_clear(&e);
    if (ss_read_attr_string(s, obj, name, &v, &e))
        return NULL;
    return v;
}

static double attr_d(ss_file *s, const char *obj, const char *name)
{
    bf_err e;
    double v = NAN;
    bf_err_clear(&e);
    if (ss_read_attr_double(s, obj, name, &v, &e))
        return NAN;
    return v;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Files in dir whose names end with ext (".png", ".log"), sorted; names
 * that are not safe (bf_name_ok) are left out. */
static char **list_files(const char *dir, const char *ext, size_t *n)
{
    DIR *d = opendir(dir);
    char **v = NULL;
    size_t cap = 0;
    struct dirent *de;
    *n = 0;
    if (!d)
        return NULL;
    size_t le = strlen(ext);
    while ((de = readdir(d))) {
        size_t l = strlen(de->d_name);
        if (l <= le || strcmp(de->d_name + l - le, ext) ||
            !bf_name_ok(de->d_name))
            continue;
        if (*n == cap)
            v = bf_realloc(v, (cap = cap ? 2 * cap : 16) * sizeof *v);
        v[(*n)++] = bf_strdup(de->d_name);
    }
    closedir(d);
    if (*n)
        qsort(v, *n, sizeof *v, by_name);
    return v;
}

static void free_list(char **v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(v[i]);
    free(v);
}

static int exists_in(const char *dir, const char *name)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = bf_malloc(n);
    snprintf(p, n, "%s/%s", dir, name);
    int r = access(p, R_OK) == 0;
    free(p);
    return r;
}

/* target relative to dir when it lies inside it, else NULL (malloc'd). */
static char *relative_to(const char *dir, const char *target)
{
    char *a = realpath(dir, NULL), *b = realpath(target, NULL), *r = NULL;
    if (a && b) {
        size_t n = strlen(a);
        if (strncmp(a, b, n) == 0 && b[n] == '/')
            r = bf_strdup(b + n + 1);
    }
    free(a);
    free(b);
    return r;
}

/* 1 when target is dir itself or lies inside it. */
static int inside(const char *dir, const char *target)
{
    char *a = realpath(dir, NULL), *b = realpath(target, NULL);
    int in = 0;
    if (a && b) {
        size_t n = strlen(a);
        in = strncmp(a, b, n) == 0 && (b[n] == '/' || b[n] == '\0');
    }
    free(a);
    free(b);
    return in;
}

/* --- figures ------------------------------------------------------- */

static void figures(FILE *f, const char *dir, const char *prefix_dir)
{
    size_t npng, ngif;
    char **png = list_files(dir, ".png", &npng);
    char **gif = list_files(dir, ".gif", &ngif);
    fputs("<h2 id=\"figures\">Figures</h2>\n", f);
    if (!npng && !ngif)
        fputs("<p>No figures were drawn.</p>\n", f);
    for (size_t c = 0; c < BF_LEN(captions); c++)
        for (int k = 0; k < 2; k++) {
            char **v = k ? gif : png;
            size_t nv = k ? ngif : npng;
            for (size_t i = 0; i < nv; i++) {
                /* the first caption whose prefix matches (bode_overlay
                 * before bode) */
                size_t c2 = 0;
                while (c2 < BF_LEN(captions) &&
                       strncmp(v[i], captions[c2].prefix,
                               strlen(captions[c2].prefix)))
                    c2++;
                if (c2 != c)
                    continue;
                char pdf[300];
                snprintf(pdf, sizeof pdf, "%.*s.pdf",
                         (int)(strlen(v[i]) - 4), v[i]);
                fputs("<figure><a href=\"", f);
                href(f, prefix_dir);
                href(f, exists_in(dir, pdf) ? pdf : v[i]);
                fputs("\"><img src=\"", f);
                href(f, prefix_dir);
                href(f, v[i]);
                fputs("\" alt=\"", f);
                esc(f, v[i]);
                fputs("\"></a><figcaption><b>", f);
                esc(f, captions[c].title);
                fputs("</b> (<code>", f);
                esc(f, v[i]);
                fputs("</code>). ", f);
                esc(f, captions[c].text);
                fputs("</figcaption></figure>\n", f);
            }
        }
    free_list(png, npng);
    free_list(gif, ngif);
}

/* --- provenance ------------------------------------------------------- */

static void provenance(FILE *f, ss_file *s, char **groups, size_t ng)
{
    char *sw = attr_s(s, "/", "software"), *cr = attr_s(s, "/", "created"),
         *hist = attr_s(s, "/", "history");
    fputs("<h2 id=\"provenance\">Provenance</h2>\n<p>File written by <code>",
          f);
    esc(f, sw ? sw : "?");
    fputs("</code>, created <code>", f);
    esc(f, cr ? cr : "?");
    fputs("</code>.</p>\n<div class=\"scroll\"><table><thead><tr><th>group</th>"
          "<th>program</th>"
          "<th>version</th><th>config hash</th><th>complete</th></tr></thead>"
          "<tbody>\n", f);
    for (int pass = 0; pass < 2; pass++)
        for (size_t o = 0; o < (pass ? ng : BF_LEN(stage_order)); o++) {
            const char *g = NULL;
            if (!pass) {
                for (size_t i = 0; i < ng; i++)
                    if (!strcmp(groups[i], stage_order[o]))
                        g = groups[i];
            } else {
                size_t k = 0;
                while (k < BF_LEN(stage_order) && strcmp(groups[o], stage_order[k]))
                    k++;
                if (k == BF_LEN(stage_order))
                    g = groups[o];
            }
            if (!g)
                continue;
            char obj[256];
            snprintf(obj, sizeof obj, "/%s", g);
            char *prog = attr_s(s, obj, "program"), *ver = attr_s(s, obj, "version"),
                 *hash = attr_s(s, obj, "config_hash"), *cfg = attr_s(s, obj, "config"),
                 *inputs = attr_s(s, obj, "inputs");
            double complete = attr_d(s, obj, "complete");
            fputs("<tr><td>/", f);
            esc(f, g);
            fputs("</td><td>", f);
            esc(f, prog ? prog : "?");
            fputs("</td><td>", f);
            esc(f, ver ? ver : "?");
            fputs("</td><td><code>", f);
            esc(f, hash ? hash : "?");
            fprintf(f, "</code></td><td>%s</td></tr>\n",
                    complete == 1 ? "yes" : "<b>no</b>");
            fputs("<tr><td colspan=\"5\"><details><summary>config and inputs "
                  "of /", f);
            esc(f, g);
            fputs("</summary><pre>", f);
            esc(f, cfg && *cfg ? cfg : "{}\n");
            fputs("</pre><pre>", f);
            esc(f, inputs ? inputs : "");
            fputs("</pre></details></td></tr>\n", f);
            free(prog);
            free(ver);
            free(hash);
            free(cfg);
            free(inputs);
        }
    fputs("</tbody></table></div>\n<details><summary>history (one line per stage "
          "run)</summary><pre>", f);
    esc(f, hist ? hist : "");
    fputs("</pre></details>\n", f);
    free(sw);
    free(cr);
    free(hist);
}

/* --- the session page -------------------------------------------------- */

static int session_page(FILE *f, ss_file *s, const sm_session *m,
                        const char *name, const char *dir, const char *spath)
{
    char src[600];
    page_head(f, name);
    fputs("<h1>Session ", f);
    esc(f, name);
    fputs("</h1>\n", f);
    char *rel = relative_to(dir, spath);
    fputs("<main data-h5=\"", f);
    href(f, rel ? rel : "session.h5"); /* main() checked it is inside */
    fputs("\"><p>Session file: <a href=\"", f);
    href(f, rel ? rel : "session.h5");
    fputs("\">", f);
    esc(f, rel ? rel : spath);
    fputs("</a>", f);
    free(rel);
    if (m->subject_label) {
        fputs(" &middot; subject: ", f);
        esc(f, m->subject_label);
    }
    fputs(" &middot; <a href=\"#figures\">figures</a> &middot; <a "
          "href=\"#provenance\">provenance</a>", f);
    if (access(dir, F_OK) == 0 && exists_in(dir, "../index.html"))
        fputs(" &middot; <a href=\"../index.html\">cohort</a>", f);
    fputs("</p>\n", f);

    /* warnings */
    fputs("<h2 id=\"warnings\">Warnings</h2>\n<ul class=\"warn\">\n", f);
    int nw = 0;
    for (size_t i = 0; i < m->n_plants; i++)
        if (m->plants[i].trim_settled == 0) {
            fputs("<li>plant <b>", f);
            esc(f, m->plants[i].name);
            fputs("</b>: trim not settled (the neutral pose kept turning "
                  "after the trim; the response is measured around that "
                  "slow turn)</li>\n", f);
            nw++;
        }
    for (size_t i = 0; i < m->n_runs; i++)
        if (m->runs[i].trim_settled == 0) {
            fputs("<li>sim run <b>", f);
            esc(f, m->runs[i].name);
            fputs("</b>: trim not settled</li>\n", f);
            nw++;
        }
    if (m->n_unsafe) {
        fprintf(f, "<li>%zu runs, plants or cases left out: their names are "
                "not safe names (letters, digits and _ . - +; a file not "
                "written by bodyflight)</li>\n", m->n_unsafe);
        nw++;
    }
    if (m->similarity_unsettled) {
        fprintf(f, "<li>similarity: %d flights whose trim did not settle</li>\n",
                m->similarity_unsettled);
        nw++;
    }
    for (size_t i = 0; i < m->n_cases; i++)
        if (m->cases[i].note && *m->cases[i].note) {
            fputs("<li>track case <b>", f);
            esc(f, m->cases[i].name);
            fputs("</b>: ", f);
            esc(f, m->cases[i].note);
            fputs("</li>\n", f);
            nw++;
        }
    for (size_t i = 0; i < m->n_groups; i++) {
        char obj[256];
        snprintf(obj, sizeof obj, "/%s", m->groups[i]);
        if (attr_d(s, obj, "complete") != 1) {
            fputs("<li>group /", f);
            esc(f, m->groups[i]);
            fputs(" is not complete</li>\n", f);
            nw++;
        }
    }
    if (!nw)
        fputs("<li>none</li>\n", f);
    fputs("</ul>\n", f);

    /* key numbers */
    fputs("<h2 id=\"key\">Key numbers</h2>\n<div class=\"scroll\">"
          "<table id=\"keys\"><thead><tr>"
          "<th>quantity</th><th>value</th></tr></thead><tbody>\n", f);
    fputs("<tr><td>Sim_1, the first component's similarity (Eq. 7)</td>", f);
    num(f, m->sim_1, "", m->sim_1_index >= 0 ? "/similarity/sim" : NULL,
        m->sim_1_index, NULL);
    fputs("</tr>\n<tr><td>components needed for Sim_n &ge; 0.75</td>", f);
    if (isfinite(m->n_needed))
        fprintf(f, "<td>%.0f</td>", m->n_needed);
    else if (isfinite(m->n_max))
        fprintf(f, "<td>more than %.0f (%.2f at n = %.0f)</td>", m->n_max,
                m->sim_at_max, m->n_max);
    else
        fputs("<td class=\"na\">&ndash;</td>", f);
    fputs("</tr>\n<tr><td>variance explained by PC1</td>", f);
    num(f, m->pc1_explained, "", "/pca/explained", 0, NULL);
    fputs("</tr>\n<tr><td>dominant frequency of PC1's control signal</td>", f);
    num(f, m->pc1_frequency, "Hz", "/pca/dominant_frequency", 0, NULL);
    fputs("</tr>\n<tr><td>dominant frequency of the yaw rate</td>", f);
    num(f, m->yaw_rate_frequency, "Hz", "/pca/yaw_rate_frequency", 0, NULL);
    const sm_run *vr = sm_validation(m);
    fputs("</tr>\n<tr><td>validation: RMS of simulated - measured yaw rate", f);
    if (vr) {
        fputs(" (run ", f);
        esc(f, vr->name);
        fputs(")</td>", f);
        snprintf(src, sizeof src, "/sim/%s/yaw_rate_rms", vr->name);
        num(f, vr->rms, "rad/s", src, 0, NULL);
    } else {
        fputs("</td><td class=\"na\">&ndash;</td>", f);
    }
    const sm_case *tc = sm_first_case(m);
    fputs("</tr>\n<tr><td>tracking RMS error", f);
    if (tc) {
        fputs(" (case ", f);
        esc(f, tc->name);
        fputs(")</td>", f);
        snprintf(src, sizeof src, "/track/%s/metrics/rms_error", tc->name);
        num(f, tc->rms_error, "rad/s", src, 0, NULL);
        fputs("</tr>\n<tr><td>tracking delay (case ", f);
        esc(f, tc->name);
        fputs(")</td>", f);
        snprintf(src, sizeof src, "/track/%s/metrics/delay", tc->name);
        num(f, tc->delay, "s", src, 0, NULL);
    } else {
        fputs("</td><td class=\"na\">&ndash;</td>", f);
    }
    fputs("</tr>\n</tbody></table></div>\n", f);

    /* validation */
    fputs("<h2 id=\"validation\">Validation</h2>\n", f);
    if (!m->n_runs) {
        fputs("<p>No sim run compares with the measured yaw rate (a run "
              "with <code>recorded: true</code>).</p>\n", f);
    } else {
        fputs("<div class=\"scroll\"><table id=\"validation-table\"><thead>"
              "<tr><th>run</th><th>RMS "
              "simulated - measured</th><th>RMS of the measured yaw rate</th>"
              "<th>trim settled</th></tr></thead><tbody>\n", f);
        for (size_t i = 0; i < m->n_runs; i++) {
            fputs("<tr>", f);
            text_cell(f, m->runs[i].name);
            snprintf(src, sizeof src, "/sim/%s/yaw_rate_rms", m->runs[i].name);
            num(f, m->runs[i].rms, "rad/s", src, 0, NULL);
            snprintf(src, sizeof src, "/sim/%s", m->runs[i].name);
            num(f, m->runs[i].rms_measured, "rad/s", src, -1,
                "yaw_rate_rms_measured");
            fprintf(f, "<td>%s</td></tr>\n",
                    m->runs[i].trim_settled < 0 ? "?" : m->runs[i].trim_settled ? "yes" : "no");
        }
        fputs("</tbody></table></div>\n", f);
    }

    /* plants */
    if (m->n_plants) {
        fputs("<h2 id=\"margins\">Plants and margins</h2>\n"
              "<div class=\"scroll\"><table id=\"plants\" "
              "class=\"sortable\"><thead><tr><th>plant</th><th>PC</th>"
              "<th>momentum</th><th>GM</th><th>at &omega;</th><th>PM</th>"
              "<th>at &omega;</th><th>trim settled</th></tr></thead><tbody>\n", f);
        for (size_t i = 0; i < m->n_plants; i++) {
            const sm_plant *p = &m->plants[i];
            char b[16];
            fputs("<tr>", f);
            text_cell(f, p->name);
            snprintf(b, sizeof b, "%d", p->pc);
            text_cell(f, p->pc ? b : "");
            text_cell(f, p->momentum);
#define MC(v, unit, ds)                                                      \
    snprintf(src, sizeof src, "/freqresp/%s/margins/" ds, p->name);          \
    num(f, v, unit, src, 0, NULL)
            MC(p->gm_db, "dB", "gain_margin_db");
            MC(p->w_pc, "rad/s", "w_phase_crossover");
            MC(p->pm_deg, "deg", "phase_margin_deg");
            MC(p->w_gc, "rad/s", "w_gain_crossover");
#undef MC
            fprintf(f, "<td>%s</td></tr>\n",
                    p->trim_settled < 0 ? "?" : p->trim_settled ? "yes" : "no");
        }
        fputs("</tbody></table></div>\n<p class=\"small\">Margins of the first "
              "amplitude; GM &infin; or &ndash;: the phase never reaches "
              "-180&deg; on the grid.</p>\n", f);
    }
    /* tracking */
    if (m->n_cases) {
        fputs("<h2 id=\"tracking\">Tracking</h2>\n<div class=\"scroll\">"
              "<table id=\"cases\"><thead>"
              "<tr><th>case</th><th>RMS error</th><th>delay</th></tr></thead>"
              "<tbody>\n", f);
        for (size_t i = 0; i < m->n_cases; i++) {
            fputs("<tr>", f);
            text_cell(f, m->cases[i].name);
            snprintf(src, sizeof src, "/track/%s/metrics/rms_error", m->cases[i].name);
            num(f, m->cases[i].rms_error, "rad/s", src, 0, NULL);
            snprintf(src, sizeof src, "/track/%s/metrics/delay", m->cases[i].name);
            num(f, m->cases[i].delay, "s", src, 0, NULL);
            fputs("</tr>\n", f);
        }
        fputs("</tbody></table></div>\n", f);
    }
    /* fit */
    if (m->n_fit) {
        fputs("<h2 id=\"fit\">Fitted coefficients (/fit)</h2>\n"
              "<div class=\"scroll\"><table id=\"fit\">"
              "<thead><tr><th>coefficient</th><th>value</th></tr></thead>"
              "<tbody>\n", f);
        for (size_t i = 0; i < m->n_fit; i++) {
            fputs("<tr>", f);
            text_cell(f, m->fit_names[i]);
            num(f, m->fit_values[i], m->fit_units ? m->fit_units[i] : "",
                "/fit/coefficients", (long)i, NULL);
            fputs("</tr>\n", f);
        }
        fputs("</tbody></table></div>\n", f);
    }
    figures(f, dir, "");
    provenance(f, s, m->groups, m->n_groups);
    /* logs */
    char logdir[PATH_MAX];
    size_t nl;
    snprintf(logdir, sizeof logdir, "%s/log", dir);
    char **logs = list_files(logdir, ".log", &nl);
    fputs("<h2 id=\"logs\">Logs</h2>\n<ul>\n", f);
    for (size_t i = 0; i < nl; i++) {
        fputs("<li><a href=\"log/", f);
        href(f, logs[i]);
        fputs("\">", f);
        esc(f, logs[i]);
        fputs("</a></li>\n", f);
    }
    if (!nl)
        fputs("<li>none</li>\n", f);
    fputs("</ul>\n", f);
    free_list(logs, nl);
    fputs("</main>\n", f);
    page_end(f, m->n_plants > 0);
    return 0;
}

/* --- the cohort page ---------------------------------------------------- */

static int rd_all(ss_file *s, const char *ds, size_t *n, double **v,
                  bf_err *e)
{
    int rank;
    size_t d[3];
    *v = NULL;
    *n = 0;
    if (ss_read(s, ds, &rank, d, v, e))
        return e->code;
    *n = d[0] * d[1] * d[2];
    return 0;
}

static int cohort_page(FILE *f, ss_file *s, const char *dir,
                       const char *cpath, bf_err *e)
{
    char **names = NULL, **sky = NULL, **date = NULL, **kn = NULL, **ku = NULL,
         **kp = NULL, **pp = NULL, **pm = NULL, *rel_dir = NULL, *cdir = NULL;
    size_t S = 0, K = 0, n, ns, nd, nu, nkp, P = 0, np;
    double *key = NULL, *diff = NULL, *cosv = NULL, *match = NULL,
           *psess = NULL, *pgm = NULL, *pwpc = NULL, *ppm = NULL, *pwgc = NULL;
    int rc;
    if ((rc = ss_read_strings(s, "/cohort/sessions", &S, &names, e)) ||
        (rc = ss_read_strings(s, "/cohort/skydiver", &ns, &sky, e)) ||
        (rc = ss_read_strings(s, "/cohort/date", &nd, &date, e)) ||
        (rc = ss_read_strings(s, "/cohort/key_names", &K, &kn, e)) ||
        (rc = ss_read_strings(s, "/cohort/key_units", &nu, &ku, e)) ||
        (rc = ss_read_strings(s, "/cohort/key_plant", &nkp, &kp, e)) ||
        (rc = rd_all(s, "/cohort/key_numbers", &n, &key, e)) ||
        (rc = rd_all(s, "/cohort/difference", &n, &diff, e)))
        goto done;
    if (ns != S || nd != S || nu != K || nkp != S || n != S * K) {
        rc = bf_fail(e, BF_EX_DATAERR, "%s: /cohort: the session and key "
                     "datasets disagree in size", cpath);
        goto done;
    }
    size_t C = 0, nm;
    if ((rc = rd_all(s, "/cohort/pc_cosine", &n, &cosv, e)) ||
        (rc = rd_all(s, "/cohort/pc_match", &nm, &match, e)))
        goto done;
    C = S ? n / S : 0;
    char *ref = attr_s(s, "/cohort", "reference");
    /* the cohort file's folder relative to the page */
    cdir = bf_strdup(cpath);
    char *sl = strrchr(cdir, '/');
    if (sl)
        *sl = '\0';
    else
        strcpy(cdir, ".");
    rel_dir = relative_to(dir, cdir);
    char *prefix = bf_malloc((rel_dir ? strlen(rel_dir) : 0) + 2);
    sprintf(prefix, "%s%s", rel_dir ? rel_dir : "", rel_dir ? "/" : "");

    page_head(f, "cohort");
    fprintf(f, "<h1>Cohort of %zu sessions</h1>\n<p>Reference session: <b>", S);
    esc(f, ref ? ref : "?");
    fputs("</b> &middot; summary file <a href=\"", f);
    href(f, prefix);
    fputs("cohort.h5\">cohort.h5</a> (CSV: ", f);
    const char *csv[] = {"cohort.csv", "cohort_plants.csv", "cohort_reference.csv"};
    for (size_t i = 0; i < BF_LEN(csv); i++) {
        if (!exists_in(cdir, csv[i]))
            continue;
        fputs(" <a href=\"", f);
        href(f, prefix);
        href(f, csv[i]);
        fputs("\">", f);
        esc(f, csv[i]);
        fputs("</a>", f);
    }
    fputs(")</p>\n", f);
    /* key numbers, sortable */
    fputs("<h2 id=\"key\">Key numbers</h2>\n<p class=\"small\">Click a column "
          "head to sort. GM, PM and their frequencies are those of each "
          "session's key plant (the first overlay plant it has).</p>\n"
          "<div class=\"scroll\"><table id=\"keys\" class=\"sortable\" data-h5=\"", f);
    href(f, prefix);
    fputs("cohort.h5\"><thead><tr><th>session</th><th>skydiver</th><th>date"
          "</th><th>key plant</th>", f);
    for (size_t k = 0; k < K; k++) {
        fputs("<th>", f);
        esc(f, kn[k]);
        if (*ku[k]) {
            fputs(" <span class=\"u\">(", f);
            esc(f, ku[k]);
            fputs(")</span>", f);
        }
        fputs("</th>", f);
    }
    fputs("</tr></thead><tbody>\n", f);
    for (size_t i = 0; i < S; i++) {
        char page[300];
        snprintf(page, sizeof page, "%s/index.html", names[i]);
        fputs("<tr><td data-sort=\"", f);
        esc(f, names[i]);
        fputs("\">", f);
        int link = bf_name_ok(names[i]) && exists_in(dir, page);
        if (link) {
            fputs("<a href=\"", f);
            href(f, page);
            fputs("\">", f);
        }
        esc(f, names[i]);
        fputs(link ? "</a></td>" : "</td>", f);
        text_cell(f, sky[i]);
        text_cell(f, date[i]);
        text_cell(f, kp[i]);
        for (size_t k = 0; k < K; k++)
            num(f, key[i * K + k], "", "/cohort/key_numbers", (long)(i * K + k),
                NULL);
        fputs("</tr>\n", f);
    }
    fputs("</tbody></table></div>\n", f);
    /* against the reference */
    fputs("<h2 id=\"reference\">Against the reference</h2>\n<p>Each key "
          "number minus the reference's, and for each PC the |cosine| with "
          "the reference's best-matching PC (its number in brackets).</p>\n"
          "<div class=\"scroll\"><table id=\"diff\" class=\"sortable\" data-h5=\"", f);
    href(f, prefix);
    fputs("cohort.h5\"><thead><tr><th>session</th>", f);
    for (size_t c = 0; c < C; c++)
        fprintf(f, "<th>PC%zu</th>", c + 1);
    for (size_t k = 0; k < K; k++) {
        fputs("<th>&Delta; ", f);
        esc(f, kn[k]);
        fputs("</th>", f);
    }
    fputs("</tr></thead><tbody>\n", f);
    for (size_t i = 0; i < S; i++) {
        fputs("<tr>", f);
        text_cell(f, names[i]);
        for (size_t c = 0; c < C; c++) {
            double m = nm == S * C ? match[i * C + c] : 0;
            char u[32] = "";
            if (m > 0)
                snprintf(u, sizeof u, "(PC%.0f)", m);
            num(f, cosv[i * C + c], u, "/cohort/pc_cosine", (long)(i * C + c), NULL);
        }
        for (size_t k = 0; k < K; k++)
            num(f, diff[i * K + k], "", "/cohort/difference", (long)(i * K + k), NULL);
        fputs("</tr>\n", f);
    }
    fputs("</tbody></table></div>\n", f);
    /* every plant */
    bf_err e2;
    bf_err_clear(&e2);
    if (ss_exists(s, "/cohort/plants/plant") &&
        !ss_read_strings(s, "/cohort/plants/plant", &P, &pp, &e2) &&
        !ss_read_strings(s, "/cohort/plants/momentum", &np, &pm, &e2) &&
        !rd_all(s, "/cohort/plants/session", &n, &psess, &e2) &&
        !rd_all(s, "/cohort/plants/gain_margin_db", &n, &pgm, &e2) &&
        !rd_all(s, "/cohort/plants/w_phase_crossover", &n, &pwpc, &e2) &&
        !rd_all(s, "/cohort/plants/phase_margin_deg", &n, &ppm, &e2) &&
        !rd_all(s, "/cohort/plants/w_gain_crossover", &n, &pwgc, &e2) &&
        n == P && np == P) {
        fputs("<h2 id=\"plants\">Every plant's margins</h2>\n"
              "<div class=\"scroll\"><table id=\"plants\" "
              "class=\"sortable\" data-h5=\"", f);
        href(f, prefix);
        fputs("cohort.h5\"><thead><tr><th>session</th><th>plant</th><th>momentum"
              "</th><th>GM</th><th>at &omega;</th><th>PM</th><th>at &omega;</th>"
              "</tr></thead><tbody>\n", f);
        for (size_t j = 0; j < P; j++) {
            size_t si = (size_t)psess[j];
            fputs("<tr>", f);
            text_cell(f, si < S ? names[si] : "?");
            text_cell(f, pp[j]);
            text_cell(f, pm[j]);
            num(f, pgm[j], "dB", "/cohort/plants/gain_margin_db", (long)j, NULL);
            num(f, pwpc[j], "rad/s", "/cohort/plants/w_phase_crossover", (long)j, NULL);
            num(f, ppm[j], "deg", "/cohort/plants/phase_margin_deg", (long)j, NULL);
            num(f, pwgc[j], "rad/s", "/cohort/plants/w_gain_crossover", (long)j, NULL);
            fputs("</tr>\n", f);
        }
        fputs("</tbody></table></div>\n", f);
    }
    figures(f, cdir, prefix);
    char **groups = NULL;
    size_t ng = 0;
    if (!ss_list_groups(s, &ng, &groups, &e2)) {
        provenance(f, s, groups, ng);
        ss_free_strings(groups, ng);
    }
    page_end(f, 1);
    free(ref);
    free(prefix);
done:
    ss_free_strings(names, S);
    ss_free_strings(sky, ns);
    ss_free_strings(date, nd);
    ss_free_strings(kn, K);
    ss_free_strings(ku, nu);
    ss_free_strings(kp, nkp);
    ss_free_strings(pp, P);
    ss_free_strings(pm, P);
    free(key);
    free(diff);
    free(cosv);
    free(match);
    free(psess);
    free(pgm);
    free(pwpc);
    free(ppm);
    free(pwgc);
    free(rel_dir);
    free(cdir);
    return rc;
}

static int usage(void)
{
    fputs("usage: report session SESSION.h5 DIR [NAME]\n"
          "       report cohort COHORT.h5 DIR\n"
          "writes DIR/index.html (static HTML: figures, key numbers, "
          "provenance)\n", stderr);
    return BF_EX_USAGE;
}

int main(int argc, char **argv)
{
    bf_err e;
    ss_file *s = NULL;
    sm_session m;
    FILE *f = NULL;
    char *tmp = NULL, *dst = NULL, *name = NULL;
    int rc = 0, is_session;
    memset(&m, 0, sizeof m);
    bf_err_clear(&e);
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        usage();
        return 0;
    }
    if (argc >= 2 && !strcmp(argv[1], "--version")) {
        printf("report (%s %s)\n", BF_NAME, BF_VERSION);
        return 0;
    }
    if (argc < 4 || (strcmp(argv[1], "session") && strcmp(argv[1], "cohort")) ||
        (!strcmp(argv[1], "cohort") && argc != 4) || argc > 5)
        return usage();
    is_session = !strcmp(argv[1], "session");
    const char *path = argv[2], *dir = argv[3];
    struct stat sb;
    if (stat(dir, &sb) || !S_ISDIR(sb.st_mode)) {
        fprintf(stderr, "report: %s: not a folder\n", dir);
        return BF_EX_CANTCREAT;
    }
    if ((rc = ss_open_read(path, &s, &e)))
        goto done;
    if (is_session) {
        if (argc == 5) {
            name = bf_strdup(argv[4]);
        } else {
            const char *b = strrchr(path, '/');
            name = bf_strdup(b ? b + 1 : path);
        }
        if ((rc = sm_read(s, 0.75, &m, &e)))
            goto done;
    } else if (!ss_exists(s, "/cohort/key_numbers")) {
        rc = bf_fail(&e, BF_EX_DATAERR, "%s: no /cohort group: not a cohort "
                     "file (write one with the cohort stage)", path);
        goto done;
    }
    /* the page links the file (and the cohort's figures beside it): they
     * must lie in the page's tree, which opens from any copy of it */
    char *fdir = bf_strdup(path), *sl = strrchr(fdir, '/');
    if (sl)
        *sl = '\0';
    else
        strcpy(fdir, ".");
    char *r = is_session ? relative_to(dir, path) : NULL;
    int in = is_session ? r != NULL : inside(dir, fdir);
    free(r);
    free(fdir);
    if (!in) {
        rc = bf_fail(&e, BF_EX_USAGE, "%s: the %s file must lie %s %s (the "
                     "page links to it, and the folder must open from any "
                     "copy)", path, is_session ? "session" : "cohort",
                     is_session ? "inside" : "in or below", dir);
        goto done;
    }
    size_t n = strlen(dir) + 32;
    tmp = bf_malloc(n);
    dst = bf_malloc(n);
    snprintf(tmp, n, "%s/.index.html.tmp", dir);
    snprintf(dst, n, "%s/index.html", dir);
    if (!(f = fopen(tmp, "w"))) {
        rc = bf_fail(&e, BF_EX_CANTCREAT, "%s: cannot create: %s", tmp,
                     strerror(errno));
        goto done;
    }
    rc = is_session ? session_page(f, s, &m, name, dir, path)
                    : cohort_page(f, s, dir, path, &e);
    if (rc)
        goto done;
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    f = NULL;
    if (bad || rename(tmp, dst)) {
        rc = bf_fail(&e, BF_EX_IOERR, "%s: cannot write: %s", dst,
                     strerror(errno));
        goto done;
    }
done:
    if (f)
        fclose(f);
    if (rc && tmp)
        unlink(tmp);
    ss_close(s);
    sm_free(&m);
    free(tmp);
    free(dst);
    free(name);
    if (rc)
        fprintf(stderr, "report: %s\n", e.msg);
    return rc;
}
