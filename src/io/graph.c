/*
 * The circuit as a picture (pneudrive/graph.h): the public netlist description drawn with
 * Graphviz. The DOT text is built first, from the netlist alone (no physics here: the values
 * are only converted to datasheet units for display); a .dot file is that text, an .svg or .png
 * is that text parsed by cgraph (agmemread), laid out by dot (gvLayout) and rendered to memory
 * (gvRenderData), then written through pneu_file_write_atomic like every other output, so a
 * failed render leaves nothing behind and an output transaction commits it with the rest.
 *
 * Graphviz reports through agerr, which prints on stderr unless a handler is installed: while
 * drawing, agseterrf collects every message (warnings too) into a buffer, which becomes part
 * of the one-line error if the drawing fails and is dropped if it succeeds.
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>

#include "io/graph_drawing.h"
#include "pneudrive/graph.h"
#include "pneudrive/output.h"

/* ---- formats and options ------------------------------------------------------------------ */

static int ends_with(const char *s, const char *ext) {
  const size_t n = strlen(s), m = strlen(ext);
  if (n <= m) return 0;
  for (size_t i = 0; i < m; ++i)
    if (tolower((unsigned char)s[n - m + i]) != ext[i]) return 0;
  return 1;
}

pneu_graph_format pneu_graph_format_of(const char *path) {
  if (!path) return PNEU_GRAPH_NONE;
  if (ends_with(path, ".dot") || ends_with(path, ".gv")) return PNEU_GRAPH_DOT;
  if (ends_with(path, ".svg")) return PNEU_GRAPH_SVG;
  if (ends_with(path, ".png")) return PNEU_GRAPH_PNG;
  return PNEU_GRAPH_NONE;
}

void pneu_graph_default_options(pneu_graph_options *opt) {
  if (!opt) return;
  opt->title = NULL;
  opt->dpi = 96;
  opt->legend = 1;
}

/* ---- what each component looks like: its type's look (the engine's type registry) ------- */

typedef pneu_netlist_look look;

static const look unknown_look = {"box", "dashed", "", "", "⬚", "component of another type", 0};

static const look *look_of(const pneu_netlist *nl, int i) {
  const look *lk = pneu_netlist_get_look(nl, i);
  return lk ? lk : &unknown_look;
}

/* ---- values in datasheet units ------------------------------------------------------------ */

typedef struct shown_unit {
  const char *si;   /* the netlist's unit (udunits2 string) */
  const char *unit; /* shown as */
  double factor;    /* shown = factor * SI */
} shown_unit;

static const shown_unit shown_units[] = {
    {"m", "mm", 1e3},          {"m^2", "cm²", 1e4},          {"m^3", "cm³", 1e6},
    {"Pa", "bar", 1e-5},       {"N/m", "N/mm", 1e-3},        {"N.s/m", "N·s/m", 1.0},
    {"m^3/(s.Pa)", "l/(s·bar)", 1e8}, {"N", "N", 1.0},       {"K", "K", 1.0},
    {"kg", "kg", 1.0},         {"1", "", 1.0},
};

/* "12.57 cm²": value v of unit `unit` in its datasheet unit (grams below 1 kg). */
static void format_value(char *buf, size_t size, double v, const char *unit) {
  const char *u = unit ? unit : "";
  double f = 1.0;
  for (size_t k = 0; k < sizeof shown_units / sizeof shown_units[0]; ++k)
    if (strcmp(shown_units[k].si, u) == 0) {
      u = shown_units[k].unit;
      f = shown_units[k].factor;
      break;
    }
  if (strcmp(u, "kg") == 0 && fabs(v) < 1.0 && v != 0.0) {
    u = "g";
    f = 1e3;
  }
  snprintf(buf, size, "%.4g%s%s", v * f, *u ? " " : "", u);
}

/* ---- DOT text ----------------------------------------------------------------------------- */

/* s as HTML-label text: &, <, >, " escaped; control characters dropped. */
static void put_html(FILE *f, const char *s) {
  for (; s && *s; ++s) {
    const unsigned char c = (unsigned char)*s;
    if (c == '&') fputs("&amp;", f);
    else if (c == '<') fputs("&lt;", f);
    else if (c == '>') fputs("&gt;", f);
    else if (c == '"') fputs("&quot;", f);
    else if (c >= 0x20 && c != 0x7f) fputc(c, f);
  }
}

static const char *const FONT = "DejaVu Sans";

/* s inside a DOT "..." string: " and \\ escaped, control characters dropped. */
static void put_quoted(FILE *f, const char *s) {
  fputc('"', f);
  for (; s && *s; ++s) {
    const unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') fputc('\\', f);
    if (c >= 0x20 && c != 0x7f) fputc(c, f);
  }
  fputc('"', f);
}

/* The distributor's symbol: two squares side by side, one position open, one closed. */
static void put_valve_symbol(FILE *f) {
  fputs("<TR><TD><TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"3\" "
        "BGCOLOR=\"#ffffff\"><TR><TD WIDTH=\"26\" HEIGHT=\"26\"><FONT POINT-SIZE=\"14\">↑↓"
        "</FONT></TD><TD WIDTH=\"26\" HEIGHT=\"26\"><FONT POINT-SIZE=\"14\">⊥⊤</FONT></TD>"
        "</TR></TABLE></TD></TR>",
        f);
}

static void put_node(FILE *f, const pneu_netlist *nl, int i) {
  const look *lk = look_of(nl, i);
  const char *type = pneu_netlist_type(nl, i);
  const char *name = pneu_netlist_name(nl, i), *label = pneu_netlist_label(nl, i);
  fprintf(f, "  c%d [shape=%s", i, lk->shape);
  if (*lk->style) fprintf(f, ", style=\"%s\"", lk->style);
  if (*lk->fill) fprintf(f, ", fillcolor=\"%s\"", lk->fill);
  if (lk->flip) fputs(", orientation=180", f); /* pointing down: to atmosphere */
  if (strcmp(lk->shape, "box3d") == 0) fputs(", margin=\"0.1,0.1\"", f); /* clear of the 3-d rim */
  fputs(", label=<<TABLE BORDER=\"0\" CELLBORDER=\"0\" CELLSPACING=\"0\" CELLPADDING=\"1\">", f);
  if (strcmp(lk->shape, "plain") == 0) put_valve_symbol(f);
  if (*lk->symbol)
    fprintf(f, "<TR><TD><FONT POINT-SIZE=\"20\"><B>%s</B></FONT></TD></TR>", lk->symbol);
  fputs("<TR><TD><B>", f);
  put_html(f, name ? name : "?");
  fputs("</B></TD></TR>", f);
  if (lk == &unknown_look) {
    fputs("<TR><TD><FONT POINT-SIZE=\"9\"><I>", f);
    put_html(f, type ? type : "?");
    fputs("</I></FONT></TD></TR>", f);
  }
  if (label && name && strcmp(label, name) != 0) {
    fputs("<TR><TD><FONT POINT-SIZE=\"9\">", f);
    put_html(f, label);
    fputs("</FONT></TD></TR>", f);
  }
  for (int k = 0; k < pneu_netlist_value_count(nl, i); ++k) {
    pneu_netlist_value v;
    if (pneu_netlist_get_value(nl, i, k, &v) != PNEU_OK) continue;
    char text[64];
    format_value(text, sizeof text, v.value, v.unit);
    fputs("<TR><TD><FONT POINT-SIZE=\"9\">", f);
    put_html(f, v.key);
    fputs(" = ", f);
    put_html(f, text);
    fputs("</FONT></TD></TR>", f);
  }
  fputs("</TABLE>>];\n", f);
}

/* Ports that take a signal in: a signal link is drawn towards them. */
static int is_input(const char *port) {
  static const char *const inputs[] = {"open", "in", "drive", "command"};
  for (size_t k = 0; k < sizeof inputs / sizeof inputs[0]; ++k)
    if (strcmp(port, inputs[k]) == 0) return 1;
  return 0;
}

static void put_edge(FILE *f, const pneu_netlist *nl, const pneu_netlist_link *l) {
  pneu_netlist_port pa = {"?", PNEU_NETLIST_PORT_GAS}, pb = {"?", PNEU_NETLIST_PORT_GAS};
  (void)pneu_netlist_get_port(nl, l->a, l->a_port, &pa);
  (void)pneu_netlist_get_port(nl, l->b, l->b_port, &pb);
  /* tail -> head: flow into a restriction's inlet "a", out of its outlet "b"; signals into
   * their input; otherwise as listed */
  int tail = l->a, head = l->b, arrow = 0;
  const char *tport = pa.name, *hport = pb.name;
  const int swap = strcmp(pa.name, "a") == 0 || strcmp(pb.name, "b") == 0 ||
                   (pa.kind == PNEU_NETLIST_PORT_SIGNAL && is_input(pa.name) && !is_input(pb.name));
  if (swap) {
    tail = l->b;
    head = l->a;
    tport = pb.name;
    hport = pa.name;
  }
  const pneu_netlist_port_kind kind = pa.kind;
  if (kind == PNEU_NETLIST_PORT_SIGNAL) arrow = is_input(hport);
  fprintf(f, "  c%d -> c%d [", tail, head);
  switch (kind) {
    case PNEU_NETLIST_PORT_MECH:
      fputs("class=mech, color=\"#333333:invis:#333333\", penwidth=1.4", f);
      break;
    case PNEU_NETLIST_PORT_SIGNAL:
      fputs("class=signal, constraint=false, style=dashed, color=\"#b03a2e\", penwidth=1.1", f);
      break;
    case PNEU_NETLIST_PORT_GAS:
    default:
      fputs("class=gas, color=\"#1f4e9a\", penwidth=1.8", f);
      break;
  }
  fprintf(f, ", dir=%s", arrow ? "forward" : "none");
  /* the port names that say more than "gas"; of a signal only its input (the sources'
   * "out" and "ports" would pile up where many signals leave one component) */
  if (strcmp(tport, "gas") != 0 && kind != PNEU_NETLIST_PORT_SIGNAL) {
    fputs(", taillabel=", f);
    put_quoted(f, tport);
  }
  if (strcmp(hport, "gas") != 0) {
    fputs(", headlabel=", f);
    put_quoted(f, hport);
  }
  fputs("];\n", f);
}

static void put_legend(FILE *f, const pneu_netlist *nl) {
  const int n = pneu_netlist_count(nl);
  fputs("  { rank=sink; legend [shape=plain, label=<<TABLE BORDER=\"1\" CELLBORDER=\"0\" "
        "CELLSPACING=\"2\" CELLPADDING=\"2\" BGCOLOR=\"#ffffff\">"
        "<TR><TD COLSPAN=\"2\"><B>legend</B></TD></TR>",
        f);
  /* one row per look in use, in the netlist's order of first use */
  const look *seen[64];
  int nseen = 0;
  for (int i = 0; i < n; ++i) {
    const look *lk = look_of(nl, i);
    int dup = 0;
    for (int k = 0; k < nseen; ++k) dup |= seen[k] == lk;
    if (dup || nseen >= 64) continue;
    seen[nseen++] = lk;
    const char *glyph = lk->glyph[0] ? lk->glyph : "▢";
    fprintf(f, "<TR><TD ALIGN=\"CENTER\" BGCOLOR=\"%s\">%s</TD><TD ALIGN=\"LEFT\">",
            *lk->fill ? lk->fill : "#ffffff", glyph);
    put_html(f, lk->legend);
    fputs("</TD></TR>", f);
  }
  fputs("<TR><TD><FONT COLOR=\"#1f4e9a\">━━━</FONT></TD><TD ALIGN=\"LEFT\">gas (pressure, flow; "
        "a restriction's a → b is positive flow)</TD></TR>"
        "<TR><TD><FONT COLOR=\"#333333\">═══</FONT></TD><TD ALIGN=\"LEFT\">mechanical "
        "(position, force)</TD></TR>"
        "<TR><TD><FONT COLOR=\"#b03a2e\">╍╍▶</FONT></TD><TD ALIGN=\"LEFT\">signal (command, "
        "opening, measurement)</TD></TR>"
        "<TR><TD COLSPAN=\"2\" ALIGN=\"LEFT\"><FONT POINT-SIZE=\"9\">values in mm, cm², cm³, "
        "bar (absolute; dp: differences), g or kg, N, N/mm, l/(s·bar)</FONT></TD></TR>"
        "</TABLE>>]; }\n",
        f);
}

static void put_dot(FILE *f, const pneu_netlist *nl, const pneu_graph_options *opt) {
  fputs("digraph circuit {\n", f);
  fprintf(f,
          "  graph [rankdir=TB, nodesep=0.35, ranksep=0.6, fontname=\"%s\", fontsize=18, "
          "labelloc=t, dpi=%d, bgcolor=\"#ffffff\", pad=0.3, newrank=true",
          FONT, opt->dpi);
  if (opt->title && *opt->title) {
    fputs(", label=<<B>", f);
    put_html(f, opt->title);
    fputs("</B>>", f);
  }
  fputs("];\n", f);
  fprintf(f, "  node [fontname=\"%s\", fontsize=11, margin=\"0.08,0.04\", penwidth=1.2];\n", FONT);
  fprintf(f, "  edge [fontname=\"%s\", fontsize=8, fontcolor=\"#666666\", arrowsize=0.7];\n", FONT);
  const int n = pneu_netlist_count(nl);
  for (int i = 0; i < n; ++i) put_node(f, nl, i);
  const int nlinks = pneu_netlist_link_count(nl);
  for (int k = 0; k < nlinks; ++k) {
    pneu_netlist_link l;
    if (pneu_netlist_get_link(nl, k, &l) == PNEU_OK) put_edge(f, nl, &l);
  }
  if (opt->legend) put_legend(f, nl);
  fputs("}\n", f);
}

/* The DOT text in memory (malloc'ed, NUL-terminated). */
static pneu_status dot_text(const pneu_netlist *nl, const pneu_graph_options *opt, char **text,
                            size_t *len, pneu_error *err) {
  char *buf = NULL;
  size_t n = 0;
  FILE *f = open_memstream(&buf, &n);
  if (!f) return pneu_error_set(err, PNEU_ENOMEM, "graph: out of memory");
  put_dot(f, nl, opt);
  if (ferror(f) | fclose(f)) {
    free(buf);
    return pneu_error_set(err, PNEU_ENOMEM, "graph: out of memory");
  }
  *text = buf;
  *len = n;
  return PNEU_OK;
}

static pneu_status check_args(const pneu_netlist *nl, const pneu_graph_options *opt,
                              pneu_error *err) {
  if (!nl) return pneu_error_set(err, PNEU_EINVAL, "graph: NULL netlist");
  if (opt->dpi < 36 || opt->dpi > 600)
    return pneu_error_set(err, PNEU_EINVAL, "graph: dpi %d is out of range [36, 600]", opt->dpi);
  return PNEU_OK;
}

pneu_status pneu_graph_write_dot(const pneu_netlist *nl, const pneu_graph_options *opt, FILE *f,
                                 pneu_error *err) {
  pneu_graph_options o;
  pneu_graph_default_options(&o);
  if (opt) o = *opt;
  pneu_status st = check_args(nl, &o, err);
  if (st != PNEU_OK) return st;
  if (!f) return pneu_error_set(err, PNEU_EINVAL, "graph: NULL stream");
  char *text;
  size_t len;
  if ((st = dot_text(nl, &o, &text, &len, err)) != PNEU_OK) return st;
  const int bad = fwrite(text, 1, len, f) != len;
  free(text);
  return bad ? pneu_error_set(err, PNEU_EIO, "graph: cannot write the DOT text") : PNEU_OK;
}

/* ---- Graphviz's messages ------------------------------------------------------------------- */

/* agerr hands the handler a message in pieces ("Error", ": ", text): collected here, one line. */
static char gv_msg[600];
static size_t gv_len;

static int collect(char *piece) {
  for (const char *s = piece; s && *s; ++s) {
    char c = *s;
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
    if ((unsigned char)c < 0x20) continue;
    if (c == ' ' && (gv_len == 0 || gv_msg[gv_len - 1] == ' ')) continue; /* squeeze */
    if (gv_len + 1 < sizeof gv_msg) gv_msg[gv_len++] = c;
  }
  gv_msg[gv_len] = '\0';
  return 0;
}

/* The collected messages, or a fallback, without trailing blanks, colons and an empty
 * "Use one of:" list (Graphviz names the plugins it has, none when it found none). */
static const char *gv_message(const char *fallback) {
  static const char empty_list[] = "Use one of:";
  for (;;) {
    while (gv_len > 0 && (gv_msg[gv_len - 1] == ' ' || gv_msg[gv_len - 1] == ':'))
      gv_msg[--gv_len] = '\0';
    const size_t m = sizeof empty_list - 2; /* without its colon, stripped above */
    if (gv_len >= m && strncmp(gv_msg + gv_len - m, empty_list, m) == 0) {
      gv_len -= m;
      gv_msg[gv_len] = '\0';
      continue;
    }
    break;
  }
  return gv_len ? gv_msg : fallback;
}

/* ---- rendering ----------------------------------------------------------------------------- */

typedef struct blob {
  const char *data;
  size_t len;
} blob;

static pneu_status write_blob(FILE *f, void *ctx, pneu_error *err) {
  const blob *b = ctx;
  if (fwrite(b->data, 1, b->len, f) != b->len)
    return pneu_error_set(err, PNEU_EIO, "write error");
  return PNEU_OK;
}

/* Lay out and render text to format ("svg", "png") into *out (gvFreeRenderData). */
static pneu_status render(const char *path, const char *text, const char *format, char **out,
                          unsigned *outlen, pneu_error *err) {
  gv_len = 0;
  gv_msg[0] = '\0';
  const agusererrf old_f = agseterrf(collect);
  const agerrlevel_t old_level = agseterr(AGWARN);
  agreseterrors();
  pneu_status st = PNEU_OK;
  /* One context for the process, never freed: Graphviz 2.42's pango plugin keeps a pointer to
   * the last font name, which lives in the context's font dictionary; a second context's layout
   * compared it after the first context had freed it (AddressSanitizer: heap-use-after-free in
   * textspan_size when one process draws twice, as test_graph does). Not thread-safe, as
   * Graphviz is not. */
  static GVC_t *gvc;
  if (!gvc) gvc = gvContext();
  Agraph_t *g = NULL;
  int laid = 0;
  *out = NULL;
  if (!gvc) {
    st = pneu_error_set(err, PNEU_EIO, "%s: cannot draw the circuit: graphviz: %s", path,
                        gv_message("no context"));
    goto done;
  }
  g = agmemread(text);
  if (!g) {
    st = pneu_error_set(err, PNEU_EIO, "%s: cannot draw the circuit: graphviz: %s", path,
                        gv_message("the DOT text was not read"));
    goto done;
  }
  if (gvLayout(gvc, g, "dot") != 0) {
    st = pneu_error_set(err, PNEU_EIO, "%s: cannot draw the circuit: graphviz: %s", path,
                        gv_message("layout failed"));
    goto done;
  }
  laid = 1;
  if (gvRenderData(gvc, g, format, out, outlen) != 0 || !*out || *outlen == 0) {
    st = pneu_error_set(err, PNEU_EIO, "%s: cannot draw the circuit: graphviz: %s", path,
                        gv_message("rendering failed"));
    if (*out) gvFreeRenderData(*out);
    *out = NULL;
    goto done;
  }
done:
  if (laid) gvFreeLayout(gvc, g);
  if (g) agclose(g);
  agseterr(old_level);
  agseterrf(old_f);
  return st;
}

pneu_status pneu_graph_write(const pneu_netlist *nl, const char *path,
                             const pneu_graph_options *opt, pneu_error *err) {
  pneu_graph_options o;
  pneu_graph_default_options(&o);
  if (opt) o = *opt;
  if (!path || !*path) return pneu_error_set(err, PNEU_EINVAL, "graph: no file name");
  const pneu_graph_format fmt = pneu_graph_format_of(path);
  if (fmt == PNEU_GRAPH_NONE)
    return pneu_error_set(err, PNEU_EINVAL,
                          "%s: unknown drawing format; the name must end in .svg, .png or .dot",
                          path);
  pneu_status st = check_args(nl, &o, err);
  if (st != PNEU_OK) return st;
  char *text;
  size_t len;
  if ((st = dot_text(nl, &o, &text, &len, err)) != PNEU_OK) return st;
  if (fmt == PNEU_GRAPH_DOT) {
    blob b = {text, len};
    st = pneu_file_write_atomic(path, write_blob, &b, err);
    free(text);
    return st;
  }
  char *data = NULL;
  unsigned dlen = 0;
  st = render(path, text, fmt == PNEU_GRAPH_SVG ? "svg" : "png", &data, &dlen, err);
  free(text);
  if (st != PNEU_OK) return st;
  blob b = {data, dlen};
  st = pneu_file_write_atomic(path, write_blob, &b, err);
  gvFreeRenderData(data);
  return st;
}

/* ---- the drawing as strokes (src/io/graph_drawing.c) ------------------------------------- */

/* Graphviz's drawing attributes of one object, back to front: its shape, then the labels and
 * the arrow heads. */
static int object_ops(pneu_drawing *d, void *obj) {
  static const char *const attrs[] = {"_draw_", "_ldraw_", "_hdraw_", "_tdraw_", "_hldraw_",
                                      "_tldraw_"};
  for (size_t k = 0; k < sizeof attrs / sizeof attrs[0]; ++k) {
    const char *v = agget(obj, (char *)attrs[k]);
    if (v && *v && pneu_drawing_add_xdot(d, v) != 0) return -1;
  }
  return 0;
}

static int graph_ops(pneu_drawing *d, Agraph_t *g) {
  if (object_ops(d, g)) return -1;
  for (Agraph_t *s = agfstsubg(g); s; s = agnxtsubg(s))
    if (graph_ops(d, s)) return -1;
  return 0;
}

pneu_status pneu_graph_drawing(const pneu_netlist *nl, const pneu_graph_options *opt,
                               pneu_drawing *d, pneu_error *err) {
  if (!d) return pneu_error_set(err, PNEU_EINVAL, "graph: no drawing");
  memset(d, 0, sizeof *d);
  pneu_graph_options o;
  pneu_graph_default_options(&o);
  if (opt) o = *opt;
  pneu_status st = check_args(nl, &o, err);
  if (st != PNEU_OK) return st;
  char *text;
  size_t len;
  if ((st = dot_text(nl, &o, &text, &len, err)) != PNEU_OK) return st;
  char *xd = NULL;
  unsigned xlen = 0;
  st = render("drawing", text, "xdot", &xd, &xlen, err);
  free(text);
  if (st != PNEU_OK) return st;
  /* the laid-out graph with its drawing operations as attributes, read back */
  const agusererrf old_f = agseterrf(collect);
  gv_len = 0;
  Agraph_t *g = agmemread(xd);
  gvFreeRenderData(xd);
  int bad = !g || graph_ops(d, g);
  for (Agnode_t *n = g && !bad ? agfstnode(g) : NULL; n && !bad; n = agnxtnode(g, n)) {
    bad = object_ops(d, n) != 0;
    for (Agedge_t *e = agfstout(g, n); e && !bad; e = agnxtout(g, e)) bad = object_ops(d, e) != 0;
  }
  if (g) agclose(g);
  agseterrf(old_f);
  if (bad) {
    pneu_drawing_free(d);
    return pneu_error_set(err, PNEU_EIO, "cannot draw the circuit: graphviz: %s",
                          gv_message("its drawing operations were not read"));
  }
  /* the box of every point (the graph's bb and its pad: the background), its corner at 0 */
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (int i = 0; i < d->nops; ++i)
    for (int k = 0; k < d->ops[i].n; ++k) {
      x0 = fmin(x0, d->ops[i].x[k]), x1 = fmax(x1, d->ops[i].x[k]);
      y0 = fmin(y0, d->ops[i].y[k]), y1 = fmax(y1, d->ops[i].y[k]);
    }
  if (!(x1 > x0 && y1 > y0)) {
    pneu_drawing_free(d);
    return pneu_error_set(err, PNEU_EIO, "cannot draw the circuit: graphviz drew nothing");
  }
  for (int i = 0; i < d->nops; ++i)
    for (int k = 0; k < d->ops[i].n; ++k) d->ops[i].x[k] -= x0, d->ops[i].y[k] -= y0;
  d->width = x1 - x0;
  d->height = y1 - y0;
  return PNEU_OK;
}
