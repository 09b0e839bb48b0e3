/*
 * The circuit drawing (pneudrive/graph.h) of both reference examples and of paper_mufflers.json
 * (check valves, mufflers) against the netlist description it draws (pneudrive/netlist.h).
 * Facts checked (exact):
 *   - the DOT text has one node "c<i>" per component i, each once, showing the component's
 *     name and the symbol of its type ()( restriction, )(◇ check valve, ≋ muffler), plus one
 *     legend node (none with legend = 0);
 *   - it has one edge per link, joining the link's two components (as a multiset of
 *     unordered pairs), drawn in the style of the link's port kind (gas, mech, signal);
 *   - positive flow runs along the edges: the component on a restriction's port "a" is the
 *     tail of its edge into the restriction, the one on "b" the head of the edge out of it;
 *   - values are shown in datasheet units: the ПЦ1 chamber area π D²/4 in cm² and the supply
 *     port's diameter in mm, with 4 significant digits;
 *   - formats follow the extension; an unknown one is refused and writes nothing; an SVG is
 *     an XML document naming every component;
 *   - the drawing as strokes (pneu_graph_drawing, the PDF report's schematic): every
 *     component's name is one of its texts, every point lies inside its box [0, w] x [0, h]
 *     (to 1e-9 pt), it has lines, fills (the filled node shapes) and texts, and each polygon a
 *     fill has at least 3 points.
 */
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { MAX_LINES = 512 };

/* The DOT text of nl (heap string). */
static char *dot_of(const pneu_netlist *nl, const pneu_graph_options *opt) {
  char *buf = NULL;
  size_t n = 0;
  FILE *f = open_memstream(&buf, &n);
  assert_non_null(f);
  pneu_error err;
  assert_int_equal(pneu_graph_write_dot(nl, opt, f, &err), PNEU_OK);
  assert_int_equal(fclose(f), 0);
  return buf;
}

/* The line of node c<i>, or NULL; *count gets how many node lines name c<i>. */
static const char *node_line(const char *dot, int i, int *count) {
  const char *found = NULL;
  *count = 0;
  for (const char *s = dot; (s = strchr(s, '\n')) != NULL;) {
    ++s;
    int k, len = 0;
    if (sscanf(s, "  c%d [%n", &k, &len) == 1 && len > 0 && k == i) {
      found = s;
      ++*count;
    }
  }
  return found;
}

static const char *kind_class(pneu_netlist_port_kind k) {
  return k == PNEU_NETLIST_PORT_MECH ? "class=mech" : k == PNEU_NETLIST_PORT_SIGNAL ? "class=signal"
                                                                                      : "class=gas";
}

static void check(const char *example) {
  pneu_params p;
  load_example(&p, example);
  pneu_netlist *nl = NULL;
  pneu_error err;
  assert_int_equal(pneu_netlist_create(&nl, &p, &err), PNEU_OK);
  char *dot = dot_of(nl, NULL);
  const int n = pneu_netlist_count(nl), nlinks = pneu_netlist_link_count(nl);
  assert_true(n > 10 && nlinks > n);

  /* nodes: each component once, with its name in bold; nothing else but the legend */
  int nodes = 0;
  for (const char *s = dot; (s = strstr(s, "\n  c")) != NULL; ++s) {
    int i, len = 0;
    if (sscanf(s + 1, "  c%d [%n", &i, &len) == 1 && len > 0) ++nodes;
  }
  assert_int_equal(nodes, n);
  for (int i = 0; i < n; ++i) {
    int count;
    const char *line = node_line(dot, i, &count);
    assert_int_equal(count, 1);
    char bold[64];
    snprintf(bold, sizeof bold, "<B>%s</B>", pneu_netlist_name(nl, i));
    const char *end = strchr(line, '\n');
    const char *at = strstr(line, bold);
    assert_true(at && at < end);
    /* the symbol of its type */
    const char *type = pneu_netlist_type(nl, i);
    const char *glyph = strcmp(type, "check_throttle") == 0 ? ")(◇"
                        : strcmp(type, "muffler") == 0      ? "≋"
                        : strcmp(type, "restriction") == 0  ? ")("
                                                            : NULL;
    if (glyph) {
      at = strstr(line, glyph);
      assert_true(at && at < end);
    }
  }
  int legends = 0;
  for (const char *s = dot; (s = strstr(s, "legend [shape=plain")) != NULL; ++s) ++legends;
  assert_int_equal(legends, 1);

  /* edges: the links as unordered pairs, each used once, in its kind's style */
  int ea[MAX_LINES], eb[MAX_LINES], used[MAX_LINES] = {0}, nedges = 0;
  char eclass[MAX_LINES][16];
  for (const char *s = dot; (s = strstr(s, "\n  c")) != NULL; ++s) {
    int a, b, len = 0;
    if (sscanf(s + 1, "  c%d -> c%d [%n", &a, &b, &len) != 2 || len == 0) continue;
    assert_true(nedges < MAX_LINES);
    ea[nedges] = a;
    eb[nedges] = b;
    assert_int_equal(sscanf(s + 1 + len, "%15[a-z=]", eclass[nedges]), 1);
    ++nedges;
  }
  assert_int_equal(nedges, nlinks);
  for (int k = 0; k < nlinks; ++k) {
    pneu_netlist_link l;
    assert_int_equal(pneu_netlist_get_link(nl, k, &l), PNEU_OK);
    pneu_netlist_port pa;
    assert_int_equal(pneu_netlist_get_port(nl, l.a, l.a_port, &pa), PNEU_OK);
    int match = -1;
    for (int e = 0; e < nedges && match < 0; ++e)
      if (!used[e] && ((ea[e] == l.a && eb[e] == l.b) || (ea[e] == l.b && eb[e] == l.a)) &&
          strcmp(eclass[e], kind_class(pa.kind)) == 0)
        match = e;
    if (match < 0) {
      print_error("link %d (%s.%s) has no edge\n", k, pneu_netlist_name(nl, l.a), pa.name);
      fail();
    }
    used[match] = 1;
    /* positive flow along the edge */
    if (strcmp(pa.name, "a") == 0) assert_int_equal(eb[match], l.a);
    if (strcmp(pa.name, "b") == 0) assert_int_equal(ea[match], l.a);
  }

  /* datasheet units */
  char want[96];
  const int P1 = pneu_netlist_find(nl, "P1"), supply = pneu_netlist_find(nl, "supply");
  assert_true(P1 >= 0 && supply >= 0);
  int count;
  const char *line = node_line(dot, P1, &count);
  snprintf(want, sizeof want, "area = %.4g cm²",
           3.14159265358979323846 * p.cylinder.bore * p.cylinder.bore / 4 * 1e4);
  assert_true(strstr(line, want) && strstr(line, want) < strchr(line, '\n'));
  line = node_line(dot, supply, &count);
  snprintf(want, sizeof want, "d = %.4g mm", p.valve.supply.d * 1e3);
  assert_true(strstr(line, want) && strstr(line, want) < strchr(line, '\n'));
  free(dot);

  /* without the legend: no legend node */
  pneu_graph_options opt;
  pneu_graph_default_options(&opt);
  opt.legend = 0;
  dot = dot_of(nl, &opt);
  assert_null(strstr(dot, "legend ["));
  free(dot);
  pneu_netlist_destroy(nl);
}

static void program(void **state) {
  (void)state;
  check("paper.json");
}

static void circuit(void **state) {
  (void)state;
  check("paper_circuit.json");
}

static void mufflers(void **state) {
  (void)state;
  check("paper_mufflers.json");
}

static void formats(void **state) {
  (void)state;
  assert_int_equal(pneu_graph_format_of("a.dot"), PNEU_GRAPH_DOT);
  assert_int_equal(pneu_graph_format_of("dir.x/a.GV"), PNEU_GRAPH_DOT);
  assert_int_equal(pneu_graph_format_of("a.Svg"), PNEU_GRAPH_SVG);
  assert_int_equal(pneu_graph_format_of("a.png"), PNEU_GRAPH_PNG);
  assert_int_equal(pneu_graph_format_of("a.pdf"), PNEU_GRAPH_NONE);
  assert_int_equal(pneu_graph_format_of("svg"), PNEU_GRAPH_NONE);
  assert_int_equal(pneu_graph_format_of(".svg"), PNEU_GRAPH_NONE);
  assert_int_equal(pneu_graph_format_of(NULL), PNEU_GRAPH_NONE);
}

static void write_files(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper_circuit.json");
  pneu_netlist *nl = NULL;
  pneu_error err;
  assert_int_equal(pneu_netlist_create(&nl, &p, &err), PNEU_OK);
  char dir[] = "/tmp/pneu_graph_XXXXXX", path[128];
  assert_non_null(mkdtemp(dir));
  /* an unknown format or dpi: refused, nothing written */
  snprintf(path, sizeof path, "%s/c.pdf", dir);
  assert_int_equal(pneu_graph_write(nl, path, NULL, &err), PNEU_EINVAL);
  assert_non_null(strstr(err.message, ".svg, .png or .dot"));
  assert_int_equal(access(path, F_OK), -1);
  pneu_graph_options opt;
  pneu_graph_default_options(&opt);
  opt.dpi = 20;
  snprintf(path, sizeof path, "%s/c.png", dir);
  assert_int_equal(pneu_graph_write(nl, path, &opt, &err), PNEU_EINVAL);
  assert_int_equal(access(path, F_OK), -1);
  /* an SVG: an XML document with every component's name as a text */
  snprintf(path, sizeof path, "%s/c.svg", dir);
  assert_int_equal(pneu_graph_write(nl, path, NULL, &err), PNEU_OK);
  FILE *f = fopen(path, "rb");
  assert_non_null(f);
  static char svg[1 << 20];
  const size_t len = fread(svg, 1, sizeof svg - 1, f);
  fclose(f);
  svg[len] = '\0';
  assert_true(len > 1000 && len < sizeof svg - 1);
  assert_int_equal(strncmp(svg, "<?xml", 5), 0);
  assert_non_null(strstr(svg, "</svg>"));
  for (int i = 0; i < pneu_netlist_count(nl); ++i) {
    char text[64];
    snprintf(text, sizeof text, ">%s</text>", pneu_netlist_name(nl, i));
    if (!strstr(svg, text)) {
      print_error("%s not in the SVG\n", text);
      fail();
    }
  }
  assert_int_equal(unlink(path), 0);
  assert_int_equal(rmdir(dir), 0); /* nothing else was left in it */
  pneu_netlist_destroy(nl);
}

static void drawing(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_netlist *nl = NULL;
  pneu_error err;
  assert_int_equal(pneu_netlist_create(&nl, &p, &err), PNEU_OK);
  pneu_drawing d;
  assert_int_equal(pneu_graph_drawing(nl, NULL, &d, &err), PNEU_OK);
  assert_true(d.width > 100 && d.height > 100); /* points: a drawing of 23 components */
  int count[3] = {0, 0, 0};
  for (int i = 0; i < d.nops; ++i) {
    const pneu_draw_op *op = &d.ops[i];
    assert_true(op->kind >= PNEU_DRAW_LINE && op->kind <= PNEU_DRAW_TEXT);
    ++count[op->kind];
    if (op->kind == PNEU_DRAW_FILL) assert_true(op->n >= 3);
    if (op->kind == PNEU_DRAW_TEXT) assert_true(op->text && op->size > 0);
    for (int k = 0; k < op->n; ++k)
      if (!(op->x[k] >= -1e-9 && op->x[k] <= d.width + 1e-9 && op->y[k] >= -1e-9 &&
            op->y[k] <= d.height + 1e-9)) {
        print_error("stroke %d (kind %d, %d points, \"%s\"): (%g, %g) outside %g x %g\n", i,
                    op->kind, op->n, op->text ? op->text : "", op->x[k], op->y[k], d.width,
                    d.height);
        fail();
      }
  }
  assert_true(count[PNEU_DRAW_LINE] > pneu_netlist_count(nl)); /* the links and the outlines */
  assert_true(count[PNEU_DRAW_FILL] > 0);
  for (int i = 0; i < pneu_netlist_count(nl); ++i) {
    int found = 0;
    for (int k = 0; k < d.nops && !found; ++k)
      found = d.ops[k].kind == PNEU_DRAW_TEXT && strcmp(d.ops[k].text, pneu_netlist_name(nl, i)) == 0;
    if (!found) {
      print_error("%s is no text of the drawing\n", pneu_netlist_name(nl, i));
      fail();
    }
  }
  pneu_drawing_free(&d);
  assert_int_equal(d.nops, 0);
  pneu_drawing_free(&d); /* twice is fine */
  pneu_netlist_destroy(nl);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(program), cmocka_unit_test(circuit),
                                     cmocka_unit_test(mufflers),
                                     cmocka_unit_test(formats), cmocka_unit_test(write_files),
                                     cmocka_unit_test(drawing)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
