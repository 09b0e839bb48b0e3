/* pneudrive report: a design report of one drive in one self-contained file (issue 27, item 5):
 * its parameters in datasheet units with their sources, the schematic (the graph command's
 * drawing), the cycle like Fig. 6, the five-stage table and the results of the studies given.
 * HTML: the figures inline as SVG (PLplot's svg device and Graphviz's, text as <text>), no
 * file beside it. PDF: PLplot's pdfcairo, pages of tables, the schematic (pneu_graph_drawing's
 * strokes) and the figure (pneu_plot_document). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "pneudrive/graph.h"
#include "pneudrive/netlist.h"
#include "pneudrive/output.h"

static const char report_help[] =
    "usage: pneudrive report CONFIG [--set key.path=value]... [--with STUDY.json]...\n"
    "                        -o REPORT.html|REPORT.pdf\n"
    "\n"
    "A design report of the drive CONFIG in one file, to hand to a colleague: the result of its\n"
    "cycle (where and when it stops, the error), its parameters in datasheet units (mm, bar\n"
    "absolute, l/min, ...) with the source of each value (this file, or the parameter table's:\n"
    "article, listing, corrected, identified, assumed), the schematic (as `pneudrive graph`\n"
    "draws it), the cycle like the article's Fig. 6, the five-stage table (as `run --report`),\n"
    "and the results of every study given with --with (the JSON that tune, fit, robust,\n"
    "optimal or sweep write with --json), as key and value rows.\n"
    "\n"
    "  REPORT.html  self-contained: the figures are inline SVG (their text is text), no file\n"
    "               beside it; opens in any browser and prints from it\n"
    "  REPORT.pdf   A4 landscape pages (PLplot, cairo): the result, the parameters, the\n"
    "               schematic (Graphviz's layout drawn as vector strokes, its names as text),\n"
    "               Fig. 6, the stages and the studies\n"
    "\n"
    "options:\n"
    "  -o FILE            the report (.html or .pdf), written atomically\n"
    "  --set KEY=VALUE    override a parameter (repeatable), as for run\n"
    "  --with STUDY.json  a study's results to include (repeatable, up to 8)\n"
    "  --title TEXT       the report's title (default: \"Design report: CONFIG's file name\")\n"
    "  -q, --quiet        no \"wrote ...\" line\n"
    "  -h, --help         this help\n"
    "\n"
    "exit status: 0 success, 1 input or output error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive robust examples/paper.json --disturb carriage.mass:4kg:9kg --json > rb.json\n"
    "  pneudrive report examples/paper.json --with rb.json -o paper_report.html\n";

#define REPORT_MAX_STUDIES 8

typedef struct report_opts {
  const char *with[REPORT_MAX_STUDIES];
  int nwith;
  const char *title;
} report_opts;

static int report_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  report_opts *o = c->user;
  const char *v;
  if (cli_str_opt(argc, argv, i, "--with", &v, missing)) {
    if (*missing) return CLI_OK;
    if (o->nwith >= REPORT_MAX_STUDIES) {
      cli_error("report: --with %s: at most %d studies", v, REPORT_MAX_STUDIES);
      return CLI_USAGE;
    }
    o->with[o->nwith++] = v;
    return CLI_OK;
  }
  if (cli_str_opt(argc, argv, i, "--title", &o->title, missing)) return CLI_OK;
  return CLI_NEXT;
}

/* ---- what goes into the report ------------------------------------------------------------ */

typedef struct study {
  const char *path;
  char *text; /* the file's contents */
  size_t len;
} study;

typedef struct report {
  const char *config, *title;
  const pneu_params *p, *def;
  const pneu_trace *tr;
  const pneu_result *res;
  const pneu_report *rep;
  char *fig, *schematic; /* the SVG drawings (their <svg> element on) */
  study st[REPORT_MAX_STUDIES];
  int nst;
  const char *const *sets; /* the --set texts */
  int nsets;
  char *config_text; /* the file, for the keys it gives and how it writes them */
  size_t config_len;
} report;

/* How the configuration file (or a --set) writes a parameter: its text ("40 mm"), or NULL if
 * it does not give it. */
typedef struct given_ctx {
  const char *key;
  char *out;
  size_t size;
  int found;
} given_ctx;

static void given_row(void *ctx, const char *key, const char *value) {
  given_ctx *g = ctx;
  if (!g->found && strcmp(key, g->key) == 0) {
    snprintf(g->out, g->size, "%s", value);
    g->found = 1;
  }
}

static const char *given(const report *r, const char *key, char *out, size_t size) {
  for (int i = r->nsets - 1; i >= 0; --i) { /* the last --set wins */
    const char *eq = strchr(r->sets[i], '=');
    if (eq && (size_t)(eq - r->sets[i]) == strlen(key) &&
        strncmp(r->sets[i], key, strlen(key)) == 0) {
      snprintf(out, size, "%s (--set)", eq + 1);
      return out;
    }
  }
  given_ctx g = {key, out, size, 0};
  if (r->config_text) cli_study_rows(r->config_text, r->config_len, 100000, given_row, &g);
  return g.found ? out : NULL;
}

/* The contents of a file (NUL-terminated; caller frees); NULL if unreadable. */
static char *slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, n = 0;
  char *b = malloc(cap);
  while (b) {
    if (n + 1 >= cap) {
      char *nb = realloc(b, cap *= 2);
      if (!nb) {
        free(b);
        b = NULL;
        break;
      }
      b = nb;
    }
    size_t got = fread(b + n, 1, cap - n - 1, f);
    n += got;
    if (got == 0) break;
  }
  const int bad = ferror(f);
  fclose(f);
  if (!b || bad) {
    free(b);
    return NULL;
  }
  b[n] = '\0';
  if (len) *len = n;
  return b;
}

/* The number of attribute name="..." in the root element text [s, end); NAN if none. */
static double root_attr(const char *s, const char *end, const char *name) {
  const char *a = strstr(s, name);
  return a && a < end ? strtod(a + strlen(name), NULL) : NAN;
}

/* Graphviz writes its SVG at 96 dpi as width and height in points with a viewBox in its own
 * 72-dpi units and a scale(1.33) inside: drawn inline to a box of the viewBox's proportions
 * the drawing runs past it. The root's viewBox becomes "0 0 W H" of its width and height
 * (PLplot's already is), so that the whole drawing scales to the page's width. */
static void fit_view_box(char *svg) {
  char *end = strchr(svg, '>');
  if (!end) return;
  const double w = root_attr(svg, end, "width=\""), h = root_attr(svg, end, "height=\"");
  char *vb = strstr(svg, "viewBox=\"");
  if (!vb || vb > end || !(w > 0) || !(h > 0)) return;
  char *v0 = vb + 9, *v1 = strchr(v0, '"');
  if (!v1 || v1 > end) return;
  char box[96];
  const int n = snprintf(box, sizeof box, "0 0 %.2f %.2f", w, h);
  if (n < 0 || (size_t)n > (size_t)(v1 - v0)) return; /* written in place: it must fit */
  memcpy(v0, box, (size_t)n);
  memmove(v0 + n, v1, strlen(v1) + 1);
}

/* The SVG file's <svg ...> element to its end (the XML declaration and doctype, which may not
 * stand inside HTML, dropped); NULL if there is none. */
static char *svg_element(const char *path) {
  char *b = slurp(path, NULL);
  if (!b) return NULL;
  char *svg = strstr(b, "<svg");
  if (!svg) {
    free(b);
    return NULL;
  }
  memmove(b, svg, strlen(svg) + 1);
  fit_view_box(b);
  return b;
}

/* ---- HTML --------------------------------------------------------------------------------- */

/* Text for HTML: & < > " escaped; the bytes are the parameter table's and the files' UTF-8. */
static int html_text(FILE *f, const char *s) {
  for (; *s; ++s) {
    const char *e = *s == '&' ? "&amp;" : *s == '<' ? "&lt;" : *s == '>' ? "&gt;"
                  : *s == '"' ? "&quot;" : NULL;
    if (e ? fputs(e, f) < 0 : fputc(*s, f) == EOF) return -1;
  }
  return 0;
}

/* A parameter's value in its display unit: "40", "6.5"; its unit in *unit ("mm", "bar (abs.)",
 * "-" for a pure number). */
static void param_value(const pneu_param_info *in, const pneu_params *p, char *buf, size_t size,
                        char *unit, size_t usize) {
  void *ptr = pneu_param_ptr((pneu_params *)p, in);
  unit[0] = '\0';
  if (in->kind == PNEU_PARAM_ENUM) {
    const int k = *(const int *)ptr;
    int n = 0;
    while (in->enum_names && in->enum_names[n]) ++n;
    snprintf(buf, size, "%s", k >= 0 && k < n ? in->enum_names[k] : "?");
    return;
  }
  if (in->kind == PNEU_PARAM_TABLE) {
    const pneu_table *t = ptr;
    snprintf(buf, size, "table of %d points", t->n);
    snprintf(unit, usize, "%s", strcmp(in->unit, "1") == 0 ? "-" : in->unit);
    return;
  }
  double scale = 1.0;
  const char *du = pneu_param_display_unit(in, &scale);
  const double v = *(const double *)ptr;
  snprintf(buf, size, "%.6g", du ? v / scale : v);
  snprintf(unit, usize, "%s%s", du ? du : strcmp(in->unit, "1") == 0 ? "-" : in->unit,
           in->flags & PNEU_PARAM_GAUGE_OK ? " (abs.)" : "");
}

static const char html_head[] =
    "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    "<meta name=\"generator\" content=\"pneudrive report\">\n<title>";
static const char html_style[] =
    "</title>\n<style>\n"
    "body { font-family: 'DejaVu Sans', sans-serif; margin: 2em auto; max-width: 70em; "
    "color: #111; }\n"
    "h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid "
    "#999; }\n"
    "table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }\n"
    "th, td { border: 1px solid #bbb; padding: 0.15em 0.5em; text-align: left; "
    "vertical-align: top; }\n"
    "td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }\n"
    "tr.section td { background: #eee; font-weight: bold; }\n"
    "tr.set td { background: #fff6d5; }\n"
    "figure { margin: 1em 0; } figure svg { display: block; width: 100%; height: auto; }\n"
    "figcaption { font-size: 0.85em; color: #444; }\n"
    "@media print { h2 { break-before: page; } figure { break-inside: avoid; } }\n"
    "</style>\n</head>\n<body>\n";

#define PUT(...)                                                                                 \
  do {                                                                                           \
    if (fprintf(f, __VA_ARGS__) < 0) return pneu_error_set(err, PNEU_EIO, "cannot write");       \
  } while (0)
#define TEXT(s)                                                                                  \
  do {                                                                                           \
    if (html_text(f, s)) return pneu_error_set(err, PNEU_EIO, "cannot write");                   \
  } while (0)

static pneu_status html_result(FILE *f, const report *r, pneu_error *err) {
  const pneu_result *res = r->res;
  PUT("<h2 id=\"result\">1. The cycle's result</h2>\n<table>\n");
  PUT("<tr><td>level</td><td>%s</td></tr>\n",
      r->p->control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
  if (res->stopped)
    PUT("<tr><td>at rest, braked</td><td class=\"num\">t = %.4f s, x = %.2f mm</td></tr>\n",
        res->t_stop, 1e3 * res->x_stop);
  else
    PUT("<tr><td>not at rest</td><td class=\"num\">by t = %.4f s, x = %.2f mm</td></tr>\n",
        res->t_end, 1e3 * res->x_stop);
  PUT("<tr><td>target</td><td class=\"num\">%.2f mm</td></tr>\n", 1e3 * res->x_target);
  PUT("<tr><td>error at rest</td><td class=\"num\">%+.2f mm</td></tr>\n", 1e3 * res->error);
  PUT("<tr><td>positioned (within &plusmn;%.2f mm over the dwell)</td><td>%s</td></tr>\n",
      1e3 * r->p->control.accuracy, res->positioned ? "yes" : "no");
  PUT("<tr><td>peak speed</td><td class=\"num\">%.3f m/s</td></tr>\n", res->v_max);
  PUT("<tr><td>solver</td><td class=\"num\">%ld steps, %ld RHS evaluations, %ld events"
      "</td></tr>\n</table>\n",
      res->stats.steps, res->stats.rhs_evals, res->stats.events);
  return PNEU_OK;
}

/* One table of parameters: those the file gives (given 1) or the others (given 0). */
static pneu_status html_param_table(FILE *f, const report *r, int want_given, pneu_error *err) {
  size_t n = 0;
  const pneu_param_info *tab = pneu_param_table(&n);
  PUT("<table id=\"%s\">\n<tr><th>key</th><th>value</th><th>unit</th>%s<th>symbol</th>"
      "<th>source</th><th>description</th></tr>\n",
      want_given ? "param-table" : "param-defaults", want_given ? "<th>as written</th>" : "");
  char section[64] = "";
  for (size_t i = 0; i < n; ++i) {
    const pneu_param_info *in = &tab[i];
    char as[256];
    const char *g = given(r, in->key, as, sizeof as);
    if (!g != !want_given) continue;
    const char *dot = strchr(in->key, '.');
    const size_t sl = dot ? (size_t)(dot - in->key) : strlen(in->key);
    if (strlen(section) != sl || strncmp(section, in->key, sl) != 0) {
      snprintf(section, sizeof section, "%.*s", (int)sl, in->key);
      PUT("<tr class=\"section\"><td colspan=\"%d\">", want_given ? 7 : 6);
      TEXT(section);
      PUT("</td></tr>\n");
    }
    char value[96], unit[48];
    param_value(in, r->p, value, sizeof value, unit, sizeof unit);
    PUT("<tr><td>");
    TEXT(in->key);
    PUT("</td><td class=\"num\">");
    TEXT(value);
    PUT("</td><td>");
    TEXT(unit);
    if (want_given) {
      PUT("</td><td>");
      TEXT(g);
    }
    PUT("</td><td>");
    TEXT(in->symbol);
    PUT("</td><td>");
    TEXT(g ? (strstr(g, "(--set)") ? "--set" : cli_file_name(r->config)) : in->source);
    PUT("</td><td>");
    TEXT(in->desc);
    PUT("</td></tr>\n");
  }
  PUT("</table>\n");
  return PNEU_OK;
}

static pneu_status html_params(FILE *f, const report *r, pneu_error *err) {
  PUT("<h2 id=\"parameters\">2. Parameters</h2>\n<p>In datasheet units (pressures absolute). "
      "First those <b>");
  TEXT(cli_file_name(r->config));
  PUT("</b>%s gives (as written there, and the source is the file), then the others: the "
      "parameter table's defaults, each with the origin the table gives it (article, listing, "
      "corrected, identified, assumed).</p>\n", r->nsets ? " or a --set" : "");
  pneu_status st = html_param_table(f, r, 1, err);
  if (st) return st;
  PUT("<details>\n<summary>The other parameters (the table's defaults)</summary>\n");
  if ((st = html_param_table(f, r, 0, err))) return st;
  PUT("</details>\n");
  return PNEU_OK;
}

static pneu_status html_stages(FILE *f, const report *r, pneu_error *err) {
  const pneu_report *rep = r->rep;
  PUT("<h2 id=\"stages\">5. The five stages</h2>\n<p>Settled: |a| &le; %g m/s&sup2; for %g s; "
      "pressures absolute.</p>\n<table id=\"stage-table\">\n<tr><th>stage</th><th>start [s]</th>"
      "<th>end [s]</th><th>v_mean [m/s]</th><th>v_max [m/s]</th><th>v_min [m/s]</th>"
      "<th>p1_end [bar]</th><th>p2_end [bar]</th><th>x_end [mm]</th></tr>\n",
      rep->options.a_settle, rep->options.t_settle);
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &rep->stage[s];
    PUT("<tr><td>%s</td>", pneu_stage_name(s));
    if (!st->present) {
      PUT("<td colspan=\"8\">not reached</td></tr>\n");
      continue;
    }
    PUT("<td class=\"num\">%.4f</td><td class=\"num\">%.4f</td><td class=\"num\">%.4f</td>"
        "<td class=\"num\">%.4f</td><td class=\"num\">%.4f</td><td class=\"num\">%.3f</td>"
        "<td class=\"num\">%.3f</td><td class=\"num\">%.2f</td></tr>\n",
        st->t_start, st->t_end, st->v_mean, st->v_max, st->v_min, 1e-5 * st->p1_end,
        1e-5 * st->p2_end, 1e3 * st->x_end);
  }
  PUT("</table>\n");
  return PNEU_OK;
}

typedef struct rows_ctx {
  FILE *f;
  int failed;
} rows_ctx;

static void study_row(void *ctx, const char *key, const char *value) {
  rows_ctx *c = ctx;
  if (c->failed) return;
  if (fputs("<tr><td>", c->f) < 0 || html_text(c->f, key[0] ? key : "(value)") ||
      fputs("</td><td>", c->f) < 0 || html_text(c->f, value) ||
      fputs("</td></tr>\n", c->f) < 0)
    c->failed = 1;
}

#define STUDY_MAX_ROWS 400

static pneu_status html_studies(FILE *f, const report *r, pneu_error *err) {
  PUT("<h2 id=\"studies\">6. Studies</h2>\n");
  if (r->nst == 0) PUT("<p>None given (pneudrive report --with STUDY.json).</p>\n");
  for (int k = 0; k < r->nst; ++k) {
    const study *s = &r->st[k];
    PUT("<h3>");
    TEXT(cli_file_name(s->path));
    PUT("</h3>\n<table class=\"study\">\n<tr><th>result</th><th>value</th></tr>\n");
    rows_ctx c = {f, 0};
    const int rows = cli_study_rows(s->text, s->len, STUDY_MAX_ROWS, study_row, &c);
    if (c.failed) return pneu_error_set(err, PNEU_EIO, "cannot write");
    PUT("</table>\n");
    if (rows >= STUDY_MAX_ROWS) PUT("<p>(the first %d results)</p>\n", STUDY_MAX_ROWS);
  }
  return PNEU_OK;
}

static pneu_status write_html(FILE *f, void *ctx, pneu_error *err) {
  const report *r = ctx;
  PUT("%s", html_head);
  TEXT(r->title);
  PUT("%s<h1>", html_style);
  TEXT(r->title);
  PUT("</h1>\n<p>Drive <b>");
  TEXT(r->config);
  PUT("</b>, simulated by pneudrive %s.</p>\n", PNEUDRIVE_VERSION_STRING);
  pneu_status st;
  if ((st = html_result(f, r, err)) || (st = html_params(f, r, err))) return st;
  PUT("<h2 id=\"schematic\">3. Schematic</h2>\n<figure>\n%s\n<figcaption>The circuit as "
      "pneudrive graph draws it (Graphviz).</figcaption>\n</figure>\n", r->schematic);
  PUT("<h2 id=\"cycle\">4. The cycle</h2>\n<figure>\n%s\n<figcaption>The cycle in the manner of "
      "the article's Fig. 6 (PLplot).</figcaption>\n</figure>\n", r->fig);
  if ((st = html_stages(f, r, err)) || (st = html_studies(f, r, err))) return st;
  PUT("</body>\n</html>\n");
  return PNEU_OK;
}

/* ---- PDF ---------------------------------------------------------------------------------- */

typedef struct line_list {
  char **v;
  int n, cap, failed;
} line_list;

static void add_line(line_list *l, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void add_line(line_list *l, const char *fmt, ...) {
  if (l->failed) return;
  if (l->n == l->cap) {
    const int cap = l->cap ? 2 * l->cap : 64;
    char **v = realloc(l->v, (size_t)cap * sizeof *v);
    if (!v) {
      l->failed = 1;
      return;
    }
    l->v = v;
    l->cap = cap;
  }
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (!(l->v[l->n] = strdup(buf))) {
    l->failed = 1;
    return;
  }
  ++l->n;
}

static void free_lines(line_list *l) {
  for (int i = 0; i < l->n; ++i) free(l->v[i]);
  free(l->v);
}

static void pdf_study_row(void *ctx, const char *key, const char *value) {
  add_line(ctx, "%s\t%s", key[0] ? key : "(value)", value);
}

/* The graph options of the schematic: the file's name and level as its title (gt: room). */
static void schematic_options(const report *r, pneu_graph_options *go, char *gt, size_t size) {
  pneu_graph_default_options(go);
  snprintf(gt, size, "%s (%s level)", cli_file_name(r->config),
           r->p->control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
  go->title = gt;
}

/* The schematic as strokes, for the PDF (the HTML has Graphviz's own SVG). */
static pneu_status schematic_drawing(const report *r, pneu_drawing *dr, pneu_error *err) {
  pneu_netlist *nl = NULL;
  pneu_status st = pneu_netlist_create(&nl, r->p, err);
  if (st == PNEU_OK) {
    pneu_graph_options go;
    char gt[512];
    schematic_options(r, &go, gt, sizeof gt);
    st = pneu_graph_drawing(nl, &go, dr, err);
  }
  pneu_netlist_destroy(nl);
  return st;
}

static pneu_status write_pdf(const report *r, const char *path, pneu_error *err) {
  line_list res = {0}, par = {0}, dflt = {0}, stg = {0}, stu[REPORT_MAX_STUDIES];
  memset(stu, 0, sizeof stu);
  const pneu_result *x = r->res;
  add_line(&res, "drive\t%s (pneudrive %s)", r->config, PNEUDRIVE_VERSION_STRING);
  add_line(&res, "level\t%s", r->p->control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
  if (x->stopped)
    add_line(&res, "at rest, braked\tt = %.4f s, x = %.2f mm", x->t_stop, 1e3 * x->x_stop);
  else
    add_line(&res, "not at rest\tby t = %.4f s, x = %.2f mm", x->t_end, 1e3 * x->x_stop);
  add_line(&res, "target\t%.2f mm", 1e3 * x->x_target);
  add_line(&res, "error at rest\t%+.2f mm", 1e3 * x->error);
  add_line(&res, "positioned (within ±%.2f mm over the dwell)\t%s", 1e3 * r->p->control.accuracy,
           x->positioned ? "yes" : "no");
  add_line(&res, "peak speed\t%.3f m/s", x->v_max);
  add_line(&res, "solver\t%ld steps, %ld RHS evaluations, %ld events", x->stats.steps,
           x->stats.rhs_evals, x->stats.events);

  size_t n = 0;
  const pneu_param_info *tab = pneu_param_table(&n);
  add_line(&par, "key\tvalue\tunit\tsymbol\tsource\tdescription");
  add_line(&dflt, "key\tvalue\tunit\tsymbol\tsource\tdescription");
  for (size_t i = 0; i < n; ++i) {
    char value[96], unit[48];
    param_value(&tab[i], r->p, value, sizeof value, unit, sizeof unit);
    char as[256];
    const char *g = given(r, tab[i].key, as, sizeof as);
    add_line(g ? &par : &dflt, "%s\t%s\t%s\t%s\t%s\t%s", tab[i].key, value, unit, tab[i].symbol,
             g ? (strstr(g, "(--set)") ? "--set" : cli_file_name(r->config)) : tab[i].source,
             tab[i].desc);
  }

  const pneu_report *rep = r->rep;
  add_line(&stg, "stage\tstart [s]\tend [s]\tv_mean [m/s]\tv_max [m/s]\tv_min [m/s]\tp1_end [bar]"
                 "\tp2_end [bar]\tx_end [mm]");
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &rep->stage[s];
    if (!st->present)
      add_line(&stg, "%s\tnot reached", pneu_stage_name(s));
    else
      add_line(&stg, "%s\t%.4f\t%.4f\t%.4f\t%.4f\t%.4f\t%.3f\t%.3f\t%.2f", pneu_stage_name(s),
               st->t_start, st->t_end, st->v_mean, st->v_max, st->v_min, 1e-5 * st->p1_end,
               1e-5 * st->p2_end, 1e3 * st->x_end);
  }
  add_line(&stg, " ");
  add_line(&stg, "settled: |a| <= %g m/s^2 for %g s; pressures absolute", rep->options.a_settle,
           rep->options.t_settle);

  static const double tabs2[] = {0.0, 0.40};
  static const double tabs_par[] = {0.0, 0.20, 0.29, 0.38, 0.45, 0.56};
  static const double tabs_stg[] = {0.0, 0.14, 0.24, 0.34, 0.45, 0.56, 0.67, 0.78, 0.89};
  pneu_drawing schematic;
  pneu_status st = schematic_drawing(r, &schematic, err);
  if (st) {
    free_lines(&res);
    free_lines(&par);
    free_lines(&dflt);
    free_lines(&stg);
    return st;
  }
  pneu_plot_text_page pages[5 + REPORT_MAX_STUDIES];
  char heads[REPORT_MAX_STUDIES][300];
  int np = 0;
  pages[np++] = (pneu_plot_text_page){r->title, (const char *const *)res.v, res.n, tabs2, 2, NULL};
  pages[np++] = (pneu_plot_text_page){"Parameters the file gives (datasheet units, pressures "
                                      "absolute)",
                                      (const char *const *)par.v, par.n, tabs_par, 6, NULL};
  pages[np++] = (pneu_plot_text_page){"Schematic: the circuit as pneudrive graph draws it "
                                      "(Graphviz)", NULL, 0, tabs2, 2, &schematic};
  pages[np++] = (pneu_plot_text_page){"The five stages", (const char *const *)stg.v, stg.n,
                                      tabs_stg, 9, NULL};
  pages[np++] = (pneu_plot_text_page){"The other parameters: the table's defaults",
                                      (const char *const *)dflt.v, dflt.n, tabs_par, 6, NULL};
  for (int k = 0; k < r->nst; ++k) {
    add_line(&stu[k], "result\tvalue");
    cli_study_rows(r->st[k].text, r->st[k].len, STUDY_MAX_ROWS, pdf_study_row, &stu[k]);
    snprintf(heads[k], sizeof heads[k], "Study: %s", cli_file_name(r->st[k].path));
    pages[np++] = (pneu_plot_text_page){heads[k], (const char *const *)stu[k].v, stu[k].n, tabs2,
                                        2, NULL};
  }
  int failed = res.failed || par.failed || dflt.failed || stg.failed;
  for (int k = 0; k < r->nst; ++k) failed |= stu[k].failed;
  if (failed) {
    st = pneu_error_set(err, PNEU_ENOMEM, "out of memory");
  } else {
    pneu_plot_options po;
    pneu_plot_default_options(&po);
    char title[512];
    snprintf(title, sizeof title, "pneudrive run %s", cli_file_name(r->config));
    po.title = title;
    st = pneu_plot_document(pages, np, 3, r->tr, r->rep, path, &po, err); /* Fig. 6 fourth */
  }
  free_lines(&res);
  free_lines(&par);
  free_lines(&dflt);
  free_lines(&stg);
  for (int k = 0; k < r->nst; ++k) free_lines(&stu[k]);
  pneu_drawing_free(&schematic);
  return st;
}

/* ---- the command -------------------------------------------------------------------------- */

static int is_ext(const char *path, const char *ext) {
  const size_t n = strlen(path), e = strlen(ext);
  if (n <= e) return 0;
  for (size_t i = 0; i < e; ++i)
    if ((path[n - e + i] | 0x20) != ext[i]) return 0;
  return 1;
}

/* The figures as SVG files in a scratch directory, read back. */
static int draw_figures(report *r, const pneu_params *p, pneu_error *err) {
  char dir[] = "/tmp/pneudrive-report-XXXXXX";
  const char *tmp = getenv("TMPDIR");
  char dirbuf[4096];
  snprintf(dirbuf, sizeof dirbuf, "%s/pneudrive-report-XXXXXX", tmp && *tmp ? tmp : "/tmp");
  char *d = mkdtemp(dirbuf);
  if (!d) d = mkdtemp(dir);
  if (!d) {
    cli_error("report: cannot make a scratch directory for the figures");
    return CLI_FAIL;
  }
  char fig[4200], sch[4200];
  snprintf(fig, sizeof fig, "%s/fig6.svg", d);
  snprintf(sch, sizeof sch, "%s/schematic.svg", d);
  int rc = CLI_OK;
  pneu_plot_options po;
  pneu_plot_default_options(&po);
  char title[512];
  snprintf(title, sizeof title, "pneudrive run %s", cli_file_name(r->config));
  po.title = title;
  if (pneu_plot_write(r->tr, r->rep, fig, &po, err)) {
    cli_error("%s", err->message);
    rc = CLI_FAIL;
  }
  pneu_netlist *nl = NULL;
  if (rc == CLI_OK && pneu_netlist_create(&nl, p, err)) {
    cli_error("%s: %s", r->config, err->message);
    rc = CLI_FAIL;
  }
  if (rc == CLI_OK) {
    pneu_graph_options go;
    char gt[512];
    schematic_options(r, &go, gt, sizeof gt);
    if (pneu_graph_write(nl, sch, &go, err)) {
      cli_error("%s", err->message);
      rc = CLI_FAIL;
    }
  }
  pneu_netlist_destroy(nl);
  if (rc == CLI_OK) {
    r->fig = svg_element(fig);
    r->schematic = svg_element(sch);
    if (!r->fig || !r->schematic) {
      cli_error("report: cannot read back the figures drawn in %s", d);
      rc = CLI_FAIL;
    }
  }
  remove(fig);
  remove(sch);
  rmdir(d);
  return rc;
}

int cli_report(int argc, char **argv) {
  report_opts o = {0};
  cli_args a = {.cmd = "report",
                .help = report_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET,
                .own = report_opt,
                .user = &o};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || !a.output) {
    cli_error("report: need CONFIG and -o REPORT.html|REPORT.pdf (try pneudrive report --help)");
    return CLI_USAGE;
  }
  const int pdf = is_ext(a.output, ".pdf");
  if (!pdf && !is_ext(a.output, ".html") && !is_ext(a.output, ".htm")) {
    cli_error("report: %s: the name must end in .html or .pdf", a.output);
    return CLI_USAGE;
  }
  const char *ins[1 + REPORT_MAX_STUDIES] = {a.config};
  for (int k = 0; k < o.nwith; ++k) ins[1 + k] = o.with[k];
  if ((rc = cli_check_outputs("report", ins, 1 + o.nwith, &a.output, 1))) return rc;
  static pneu_params p, def; /* large: not on the stack */
  if ((rc = cli_load_args(&p, &a))) return rc;
  pneu_params_default(&def);
  report r = {.config = a.config, .p = &p, .def = &def, .sets = a.sets, .nsets = a.nsets};
  r.config_text = slurp(a.config, &r.config_len);
  char title[512];
  snprintf(title, sizeof title, "Design report: %s", cli_file_name(a.config));
  r.title = o.title ? o.title : title;
  for (int k = 0; k < o.nwith; ++k) {
    study *s = &r.st[r.nst];
    s->path = o.with[k];
    s->text = slurp(s->path, &s->len);
    if (!s->text) {
      cli_error("report: --with %s: cannot read it", s->path);
      rc = CLI_FAIL;
      break;
    }
    ++r.nst;
    if (cli_study_rows(s->text, s->len, 0, NULL, NULL) < 0) {
      cli_error("report: --with %s: not a JSON document (the --json output of tune, fit, "
                "robust, optimal or sweep)", s->path);
      rc = CLI_FAIL;
      break;
    }
  }
  pneu_error err;
  pneu_sim *sim = NULL;
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_result res;
  pneu_report rep;
  if (rc == CLI_OK && pneu_sim_create(&sim, &p, &err)) {
    cli_error("%s: %s", a.config, err.message);
    rc = CLI_FAIL;
  }
  if (rc == CLI_OK && (pneu_sim_run(sim, &tr, &res, &err) ||
                       pneu_report_analyse(&tr, NULL, &rep, &err))) {
    cli_error("%s: %s", a.config, err.message);
    rc = CLI_FAIL;
  }
  r.tr = &tr;
  r.res = &res;
  r.rep = &rep;
  if (rc == CLI_OK && !pdf) rc = draw_figures(&r, &p, &err);
  if (rc == CLI_OK) {
    cli_out_begin();
    pneu_status st = pdf ? write_pdf(&r, a.output, &err)
                         : pneu_file_write_atomic(a.output, write_html, &r, &err);
    if (st) {
      cli_error("%s: %s", a.output, err.message);
      rc = CLI_FAIL;
    } else if (!a.quiet) {
      cli_out_note("  wrote %s (design report)", a.output);
    }
    rc = cli_out_end(rc);
  }
  for (int k = 0; k < r.nst; ++k) free(r.st[k].text);
  free(r.config_text);
  free(r.fig);
  free(r.schematic);
  pneu_trace_free(&tr);
  pneu_sim_destroy(sim);
  return rc;
}
