/*
 * Tests of the figure writer (src/io/plot.c).
 *
 * A PNG of the paper cycle is checked without an image library: the file is a well-formed PNG
 * (signature; every chunk's CRC-32 verifies; IHDR first, IEND last), IHDR says 1600×1200 (the
 * default) and the compressed image data (the IDAT chunks) is much larger than that of a blank
 * page of the same size drawn by the same device (background_only): deflate squeezes uniform
 * rows to almost nothing, so the size ratio measures how much is drawn. The blank page of
 * 1600×1200 compresses to a few kB; the figure must be at least 8 times larger (it is ~30×).
 * SVG and PDF are checked by their signatures and the PDF page size (A4 landscape,
 * 842×595 pt). Failures leave no file and no temporary file, and never clobber an existing file.
 *
 * Sweep charts (pneu_plot_sweep) are checked the same way on small real sweeps of the paper
 * drive: a 1-axis chart (4 points, one of them an invalid combination) and a 2-axis map (4×3
 * points, some not at rest) are well-formed PNGs of the asked size whose image data are at
 * least 5 times those of a blank page of the same size (measured: 9-13×; a chart has less ink
 * than the four-panel Fig. 6); a bad directory, 3 axes or a bad accuracy give an error and no
 * file.
 *
 * Fig. 1 (pneu_plot_phase) of the paper cycle and the bang-bang cycle of examples/afe.json (the
 * AFE trace read back from its CSV, so the marks come from the stage column) is a well-formed
 * PNG of the asked size with at least 5 times a blank page's image data, an SVG; no
 * trajectories, more than PNEU_PLOT_MAX_TRAJECTORIES or a one-row trace give an error and no
 * file.
 *
 * Fig. 6 of a netlist with long pneumatic lines: every column of a panel's kind is drawn, a
 * line's cells too, however many (the plot used to draw the first 12 curves of a panel and drop
 * the rest without a word). The drive is examples/long_stroke.json with its drain line in 24
 * segments (the feed line has 4): the pressure panel holds P1-P5 and 4 + 24 cells, 33 curves.
 * The layout the writer reports (pneu_plot_write_layout, src/io/plot.h) counts the curves as
 * they are drawn. Asserted, exactly (they are counts and names): every pressure column of the
 * trace is a curve of the pressure panel and is drawn; each line's cells are one family (two
 * families, the feed's and the drain's); the legend has one row per chamber and two per line,
 * its near end (cell 1) and its far end (cell N); the same from the CSV read back (there '.' is
 * '_' in the cells' names). A trace with 20 extra chambers (no line) draws all 25 pressure
 * curves and its legend says in its last (ninth) row that 17 of them are not listed. The paper
 * cycle's figure has no family and a legend row per curve, as before (its PNG's bytes are
 * unchanged: `make run`'s out/paper.png).
 */
#define _POSIX_C_SOURCE 200809L
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/plot.h"
#include "pneudrive/pneudrive.h"

static pneu_trace paper_trace;
static pneu_params paper;
static char dir[] = "/tmp/pneu_plot_XXXXXX";

static int setup(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/examples/paper.json", PNEU_SOURCE_DIR);
  pneu_params_default(&p);
  pneu_sim *s;
  pneu_result res;
  pneu_trace_init(&paper_trace);
  if (pneu_params_load_file(&p, path, &err) || pneu_sim_create(&s, &p, &err) ||
      pneu_sim_run(s, &paper_trace, &res, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return -1;
  }
  pneu_sim_destroy(s);
  paper = p;
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  pneu_trace_free(&paper_trace);
  DIR *d = opendir(dir);
  if (d) {
    struct dirent *e;
    char path[600];
    while ((e = readdir(d)))
      if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        unlink(path);
      }
    closedir(d);
  }
  rmdir(dir);
  return 0;
}

static unsigned char *slurp(const char *path, size_t *n) {
  *n = 0;
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, len = 0;
  unsigned char *buf = malloc(cap);
  for (;;) {
    if (len == cap) buf = realloc(buf, cap *= 2);
    size_t got = fread(buf + len, 1, cap - len, f);
    if (got == 0) break;
    len += got;
  }
  fclose(f);
  *n = len;
  return buf;
}

static unsigned long crc32_of(const unsigned char *p, size_t n) {
  unsigned long c = 0xffffffffUL;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320UL & (0UL - (c & 1)));
  }
  return c ^ 0xffffffffUL;
}

static unsigned long be32(const unsigned char *p) {
  return ((unsigned long)p[0] << 24) | ((unsigned long)p[1] << 16) | ((unsigned long)p[2] << 8) |
         p[3];
}

typedef struct png_info {
  unsigned long width, height, idat;
} png_info;

/* Walk the chunks of a PNG; fails the test if it is malformed. */
static png_info png_check(const char *path) {
  size_t n = 0;
  unsigned char *b = slurp(path, &n);
  assert_non_null(b);
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  assert_true(n > 8 + 25 + 12);
  assert_memory_equal(b, sig, 8);
  png_info info = {0, 0, 0};
  size_t off = 8;
  int chunks = 0, iend = 0;
  while (off + 12 <= n) {
    unsigned long len = be32(b + off);
    assert_true(off + 12 + len <= n);
    const unsigned char *type = b + off + 4;
    assert_int_equal(crc32_of(type, len + 4), be32(b + off + 8 + len));
    if (chunks == 0) {
      assert_memory_equal(type, "IHDR", 4);
      info.width = be32(b + off + 8);
      info.height = be32(b + off + 12);
    }
    if (memcmp(type, "IDAT", 4) == 0) info.idat += len;
    if (memcmp(type, "IEND", 4) == 0) {
      iend = 1;
      off += 12 + len;
      break;
    }
    off += 12 + len;
    ++chunks;
  }
  assert_true(iend);
  assert_int_equal(off, n); /* nothing after IEND */
  free(b);
  return info;
}

static void path_in_dir(char *buf, size_t size, const char *name) {
  snprintf(buf, size, "%s/%s", dir, name);
}

/* Number of entries of dir whose name starts with prefix. */
static int count_prefix(const char *prefix) {
  DIR *d = opendir(dir);
  assert_non_null(d);
  int n = 0;
  struct dirent *e;
  while ((e = readdir(d)))
    if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) ++n;
  closedir(d);
  return n;
}

static void write_ok(const pneu_trace *tr, const char *path, const pneu_plot_options *o) {
  pneu_error err;
  if (pneu_plot_write(tr, NULL, path, o, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

static void test_png_not_blank(void **state) {
  (void)state;
  char fig[600], blank[600];
  path_in_dir(fig, sizeof fig, "paper.png");
  path_in_dir(blank, sizeof blank, "blank.png");
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  o.title = "paper cycle";
  write_ok(&paper_trace, fig, &o);
  o.background_only = 1;
  write_ok(&paper_trace, blank, &o);
  png_info a = png_check(fig), b = png_check(blank);
  assert_int_equal(a.width, 1600);
  assert_int_equal(a.height, 1200);
  assert_int_equal(b.width, 1600);
  assert_int_equal(b.height, 1200);
  print_message("IDAT: figure %lu bytes, blank page %lu bytes (ratio %.1f)\n", a.idat, b.idat,
                (double)a.idat / (double)b.idat);
  assert_true(b.idat > 0);
  assert_true(a.idat > 8 * b.idat);
  assert_int_equal(count_prefix(".paper.png."), 0); /* no temporary file left */
}

static void test_png_size_option(void **state) {
  (void)state;
  char fig[600];
  path_in_dir(fig, sizeof fig, "small.PNG"); /* extension case-insensitive */
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  o.width = 800;
  o.height = 500;
  write_ok(&paper_trace, fig, &o);
  png_info a = png_check(fig);
  assert_int_equal(a.width, 800);
  assert_int_equal(a.height, 500);
}

/* An SVG file of more than min bytes whose <svg> element has the width and height given (the
 * attributes as PLplot's svg device writes them, one a line), with its text as <text>
 * elements (editable), not glyph outlines (<symbol>/<use>, as cairo writes them). */
static void assert_svg(const char *path, size_t min, const char *width, const char *height) {
  size_t n = 0;
  unsigned char *b = slurp(path, &n);
  assert_non_null(b);
  assert_true(n > min);
  b = realloc(b, n + 1);
  b[n] = '\0';
  const char *svg = strstr((char *)b, "<svg");
  assert_non_null(svg);
  assert_non_null(strstr(svg, width));
  assert_non_null(strstr(svg, height));
  assert_non_null(strstr(svg, "<text"));
  assert_null(strstr(svg, "<symbol"));
  free(b);
}

/* A PDF file of more than min bytes: its contents (caller frees), *n bytes. */
static unsigned char *pdf_head(const char *path, size_t min, size_t *n) {
  unsigned char *b = slurp(path, n);
  assert_non_null(b);
  assert_true(*n > min);
  assert_memory_equal(b, "%PDF-", 5);
  return b;
}

static void test_svg_pdf(void **state) {
  (void)state;
  char svg[600], pdf[600];
  path_in_dir(svg, sizeof svg, "paper.svg");
  path_in_dir(pdf, sizeof pdf, "paper.pdf");
  write_ok(&paper_trace, svg, NULL);
  write_ok(&paper_trace, pdf, NULL);
  assert_svg(svg, 10000, "width=\"1600pt\"", "height=\"1200pt\"");
  size_t n = 0;
  unsigned char *b = pdf_head(pdf, 10000, &n);
  int eof = 0, mediabox = 0;
  for (size_t i = 0; i + 5 <= n; ++i) {
    if (memcmp(b + i, "%%EOF", 5) == 0) eof = 1;
    if (i + 24 <= n && memcmp(b + i, "/MediaBox [ 0 0 842 595 ]", 24) == 0) mediabox = 1;
  }
  assert_true(eof);
  assert_true(mediabox); /* A4 landscape, printable */
  free(b);
}

/* A trace holding only time, x and v (as from a sparse CSV): drawn, the rest left out. */
static void test_sparse_trace(void **state) {
  (void)state;
  pneu_trace tr;
  pneu_trace_init(&tr);
  for (size_t i = 0; i < paper_trace.rows; ++i) {
    double row[PNEU_COL_COUNT];
    for (int c = 0; c < PNEU_COL_COUNT; ++c) row[c] = NAN;
    const double *r = pneu_trace_row(&paper_trace, i);
    row[PNEU_COL_TIME] = r[PNEU_COL_TIME];
    row[PNEU_COL_X] = r[PNEU_COL_X];
    row[PNEU_COL_V] = r[PNEU_COL_V];
    assert_int_equal(pneu_trace_push(&tr, row), PNEU_OK);
  }
  char fig[600];
  path_in_dir(fig, sizeof fig, "sparse.png");
  write_ok(&tr, fig, NULL);
  png_info a = png_check(fig);
  assert_int_equal(a.width, 1600);
  pneu_trace_free(&tr);
}

static void test_failures(void **state) {
  (void)state;
  pneu_error err;
  char path[600];
  /* unknown extension */
  path_in_dir(path, sizeof path, "paper.jpg");
  assert_int_equal(pneu_plot_write(&paper_trace, NULL, path, NULL, &err), PNEU_EINVAL);
  assert_non_null(strstr(err.message, path));
  assert_non_null(strstr(err.message, ".png"));
  assert_int_equal(access(path, F_OK), -1);
  /* directory that does not exist: nothing written, the message names the file */
  snprintf(path, sizeof path, "%s/no/such/dir/paper.png", dir);
  assert_int_equal(pneu_plot_write(&paper_trace, NULL, path, NULL, &err), PNEU_EIO);
  assert_non_null(strstr(err.message, path));
  assert_null(strchr(err.message, '\n'));
  /* the target is a directory */
  path_in_dir(path, sizeof path, "adir.png");
  assert_int_equal(mkdir(path, 0700), 0);
  assert_int_not_equal(pneu_plot_write(&paper_trace, NULL, path, NULL, &err), PNEU_OK);
  assert_non_null(strstr(err.message, "directory"));
  rmdir(path);
  /* a failing write leaves an existing file alone */
  path_in_dir(path, sizeof path, "keep.png");
  FILE *f = fopen(path, "w");
  fputs("old", f);
  fclose(f);
  pneu_trace one;
  pneu_trace_init(&one);
  assert_int_equal(pneu_trace_push(&one, pneu_trace_row(&paper_trace, 0)), PNEU_OK);
  assert_int_equal(pneu_plot_write(&one, NULL, path, NULL, &err), PNEU_EINVAL);
  size_t n = 0;
  unsigned char *b = slurp(path, &n);
  assert_int_equal(n, 3);
  assert_memory_equal(b, "old", 3);
  free(b);
  pneu_trace_free(&one);
  /* bad size */
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  o.width = 10;
  o.height = 10;
  assert_int_equal(pneu_plot_write(&paper_trace, NULL, path, &o, &err), PNEU_EINVAL);
  assert_int_equal(count_prefix(".keep.png."), 0);
  /* replacing it works */
  write_ok(&paper_trace, path, NULL);
  assert_int_equal(png_check(path).width, 1600);
}

/* ---- sweep charts ------------------------------------------------------------------------ */

static pneu_sweep_axis axis(const char *key, double lo, double hi, int n) {
  pneu_sweep_axis a;
  memset(&a, 0, sizeof a);
  snprintf(a.range.key, sizeof a.range.key, "%s", key);
  a.range.lo = lo;
  a.range.hi = hi;
  a.n = n;
  return a;
}

/* Run the sweep of the paper drive over the axes; returns the points (caller frees). */
static pneu_sweep_point *sweep(const pneu_sweep_axis *axes, int naxes, size_t *n) {
  *n = pneu_sweep_size(axes, naxes);
  assert_true(*n > 0);
  pneu_sweep_point *pt = calloc(*n, sizeof *pt);
  assert_non_null(pt);
  pneu_sweep_options o = pneu_sweep_default_options();
  o.jobs = 2;
  pneu_error err;
  if (pneu_sweep_run(&paper, axes, naxes, &o, pt, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return pt;
}

/* The chart of pt over the axes with the summary at `accuracy` (n from the axes; 1 if invalid). */
static pneu_status plot_sweep(const pneu_sweep_point *pt, const pneu_sweep_axis *axes, int naxes,
                              double accuracy, const char *path, const pneu_plot_options *o,
                              pneu_error *err) {
  size_t n = naxes >= 1 && naxes <= 2 ? pneu_sweep_size(axes, naxes) : 1;
  const pneu_sweep_summary sm = pneu_sweep_summarise(pt, n ? n : 1, accuracy);
  return pneu_plot_sweep(pt, axes, naxes, &sm, path, o, err);
}

static void sweep_plot_ok(const pneu_sweep_point *pt, const pneu_sweep_axis *axes, int naxes,
                          double accuracy, const char *path, const pneu_plot_options *o) {
  pneu_error err;
  if (plot_sweep(pt, axes, naxes, accuracy, path, o, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

/* The chart at `name` is a PNG of w×h whose image data are > 5 times a blank page's. */
static void assert_chart_png(const pneu_sweep_point *pt, const pneu_sweep_axis *axes, int naxes,
                             double accuracy, const char *name, int w, int h) {
  char fig[600], blank[600];
  path_in_dir(fig, sizeof fig, name);
  snprintf(blank, sizeof blank, "%s/blank-%s", dir, name);
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  o.width = w;
  o.height = h;
  o.title = "pneudrive sweep examples/paper.json";
  sweep_plot_ok(pt, axes, naxes, accuracy, fig, &o);
  o.background_only = 1;
  sweep_plot_ok(pt, axes, naxes, accuracy, blank, &o);
  png_info a = png_check(fig), b = png_check(blank);
  assert_int_equal(a.width, w);
  assert_int_equal(a.height, h);
  assert_int_equal(b.width, w);
  assert_int_equal(b.height, h);
  print_message("%s: IDAT chart %lu bytes, blank page %lu bytes (ratio %.1f)\n", name, a.idat,
                b.idat, (double)a.idat / (double)b.idat);
  assert_true(b.idat > 0);
  assert_true(a.idat > 5 * b.idat);
  char prefix[600];
  snprintf(prefix, sizeof prefix, ".%s.", name);
  assert_int_equal(count_prefix(prefix), 0); /* no temporary file left */
}

/* One axis: x_slow from 300 to 370 mm; at 370 mm it lies past x_brake (363 mm): failed. */
static void test_sweep_1d(void **state) {
  (void)state;
  pneu_sweep_axis ax[1] = {axis("control.x_slow", 0.300, 0.370, 4)};
  size_t n;
  pneu_sweep_point *pt = sweep(ax, 1, &n);
  assert_int_equal(n, 4);
  for (size_t i = 0; i < 3; ++i) {
    assert_int_equal(pt[i].status, PNEU_OK);
    assert_true(pt[i].res.stopped);
  }
  assert_int_not_equal(pt[3].status, PNEU_OK);
  assert_chart_png(pt, ax, 1, 0.5e-3, "sweep1.png", 1600, 1200);
  /* a point not at rest and no accuracy: drawn too */
  pt[1].res.stopped = 0;
  pt[1].res.t_stop = NAN;
  assert_chart_png(pt, ax, 1, INFINITY, "sweep1-moving.png", 1600, 1200);
  free(pt);
}

/* Two axes, 4×3: the slow-down point on x, the brake point on y; early slow-down with a late
 * brake point does not come to rest by t_end. Also as SVG and PDF. */
static void test_sweep_2d(void **state) {
  (void)state;
  pneu_sweep_axis ax[2] = {axis("control.x_slow", 0.280, 0.345, 4),
                           axis("control.x_brake", 0.346, 0.366, 3)};
  size_t n, rest = 0;
  pneu_sweep_point *pt = sweep(ax, 2, &n);
  assert_int_equal(n, 12);
  for (size_t i = 0; i < n; ++i) rest += pt[i].status == PNEU_OK && pt[i].res.stopped;
  print_message("2-axis sweep: %zu of %zu points at rest\n", rest, n);
  assert_true(rest >= 6 && rest < n); /* both kinds of cells are drawn */
  assert_chart_png(pt, ax, 2, 0.5e-3, "sweep2.png", 1000, 750);
  char svg[600], pdf[600];
  path_in_dir(svg, sizeof svg, "sweep2.svg");
  path_in_dir(pdf, sizeof pdf, "sweep2.pdf");
  sweep_plot_ok(pt, ax, 2, INFINITY, svg, NULL);
  sweep_plot_ok(pt, ax, 2, 0.5e-3, pdf, NULL);
  assert_svg(svg, 10000, "width=\"1600pt\"", "height=\"1200pt\"");
  size_t len = 0;
  free(pdf_head(pdf, 5000, &len));
  free(pt);
}

static void test_sweep_failures(void **state) {
  (void)state;
  pneu_sweep_axis ax[3] = {axis("control.x_slow", 0.300, 0.340, 2),
                           axis("control.x_brake", 0.350, 0.363, 2),
                           axis("valve.supply.d", 0.005, 0.008, 2)};
  pneu_sweep_point pt[8];
  memset(pt, 0, sizeof pt);
  for (int i = 0; i < 8; ++i) pt[i].status = PNEU_EINVAL; /* contents do not matter here */
  pneu_error err;
  char path[600];
  /* a directory that does not exist: an error naming the file, nothing written */
  snprintf(path, sizeof path, "%s/no/such/dir/sweep.png", dir);
  assert_int_equal(plot_sweep(pt, ax, 2, 0.5e-3, path, NULL, &err), PNEU_EIO);
  assert_non_null(strstr(err.message, path));
  assert_null(strchr(err.message, '\n'));
  assert_int_equal(access(path, F_OK), -1);
  /* the target is a directory: an error, no temporary file left */
  path_in_dir(path, sizeof path, "sdir.png");
  assert_int_equal(mkdir(path, 0700), 0);
  assert_int_not_equal(plot_sweep(pt, ax, 1, INFINITY, path, NULL, &err), PNEU_OK);
  rmdir(path);
  assert_int_equal(count_prefix(".sdir.png."), 0);
  /* 3 axes: refused, an existing file is left alone */
  path_in_dir(path, sizeof path, "keep3.png");
  FILE *f = fopen(path, "w");
  fputs("old", f);
  fclose(f);
  assert_int_equal(plot_sweep(pt, ax, 3, 0.5e-3, path, NULL, &err), PNEU_EINVAL);
  assert_non_null(strstr(err.message, "3 axes"));
  assert_non_null(strstr(err.message, path));
  size_t n = 0;
  unsigned char *b = slurp(path, &n);
  assert_int_equal(n, 3);
  assert_memory_equal(b, "old", 3);
  free(b);
  assert_int_equal(count_prefix(".keep3.png."), 0);
  /* nor 0 axes, a bad accuracy, an unknown format or an unknown key */
  path_in_dir(path, sizeof path, "bad.png");
  assert_int_equal(plot_sweep(pt, ax, 0, 0.5e-3, path, NULL, &err), PNEU_EINVAL);
  assert_int_equal(plot_sweep(pt, ax, 1, 0.0, path, NULL, &err), PNEU_EINVAL);
  assert_int_equal(plot_sweep(pt, ax, 1, NAN, path, NULL, &err), PNEU_EINVAL);
  /* a summary of other points than the grid's: refused */
  pneu_sweep_summary other = pneu_sweep_summarise(pt, 3, 0.5e-3);
  assert_int_equal(pneu_plot_sweep(pt, ax, 2, &other, path, NULL, &err), PNEU_EINVAL);
  assert_non_null(strstr(err.message, "the summary counts 3 points, the grid has 4"));
  assert_int_equal(pneu_plot_sweep(pt, ax, 2, NULL, path, NULL, &err), PNEU_EINVAL);
  pneu_sweep_axis unknown = axis("control.nothing", 0.0, 1.0, 2);
  assert_int_equal(plot_sweep(pt, &unknown, 1, INFINITY, path, NULL, &err), PNEU_EINVAL);
  assert_int_equal(access(path, F_OK), -1);
  path_in_dir(path, sizeof path, "bad.jpg");
  assert_int_equal(plot_sweep(pt, ax, 1, 0.5e-3, path, NULL, &err), PNEU_EINVAL);
  assert_int_equal(access(path, F_OK), -1);
  /* all points failed: still a chart (all grey) */
  path_in_dir(path, sizeof path, "allfailed.png");
  sweep_plot_ok(pt, ax, 2, 0.5e-3, path, NULL);
  assert_int_equal(png_check(path).width, 1600);
}

static void test_format_of(void **state) {
  (void)state;
  assert_int_equal(pneu_plot_format_of("a.png"), PNEU_PLOT_PNG);
  assert_int_equal(pneu_plot_format_of("dir.d/a.Svg"), PNEU_PLOT_SVG);
  assert_int_equal(pneu_plot_format_of("a.PDF"), PNEU_PLOT_PDF);
  assert_int_equal(pneu_plot_format_of("a.pngx"), PNEU_PLOT_NONE);
  assert_int_equal(pneu_plot_format_of("png"), PNEU_PLOT_NONE);
  assert_int_equal(pneu_plot_format_of(".png"), PNEU_PLOT_NONE);
  assert_int_equal(pneu_plot_format_of("dir.png/file"), PNEU_PLOT_NONE);
}

/* fig is a 1600x1200 PNG with more than 5 times the image data of the blank page. */
static void assert_drawn_1600x1200(const char *fig, const char *blank, const char *what) {
  png_info a = png_check(fig), b = png_check(blank);
  assert_int_equal(a.width, 1600);
  assert_int_equal(a.height, 1200);
  print_message("%s: IDAT %lu bytes, blank page %lu bytes (ratio %.1f)\n", what, a.idat, b.idat,
                (double)a.idat / (double)b.idat);
  assert_true(a.idat > 5 * b.idat);
}

/* The cycle time against the valve delay (pneu_plot_delays): a PNG of its size with more
 * than 5 times a blank page's image data, an SVG; no point or none feasible: EINVAL, no file. */
static void test_delays(void **state) {
  (void)state;
  pneu_delay_point pt[3];
  for (int k = 0; k < 3; ++k) {
    pt[k].delay = 0.005 * k;
    for (int s = 0; s < PNEU_DELAY_SCHEMES; ++s) {
      pt[k].t[s] = 0.45 + 0.01 * s + 0.5 * pt[k].delay * (s == PNEU_DELAY_ABCDE ? 2 : 1);
      pt[k].feasible[s] = !(k == 1 && s == PNEU_DELAY_AFE); /* a gap in one curve */
    }
  }
  char fig[600], blank[600], svg[600], bad[600];
  path_in_dir(fig, sizeof fig, "delays.png");
  path_in_dir(blank, sizeof blank, "delays-blank.png");
  path_in_dir(svg, sizeof svg, "delays.svg");
  path_in_dir(bad, sizeof bad, "delays-bad.png");
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  o.title = "valve delays";
  pneu_error err;
  if (pneu_plot_delays(pt, 3, 1, fig, &o, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  o.background_only = 1;
  assert_int_equal(pneu_plot_delays(pt, 3, 1, blank, &o, &err), PNEU_OK);
  assert_drawn_1600x1200(fig, blank, "delays");
  o.background_only = 0;
  assert_int_equal(pneu_plot_delays(pt, 3, 0, svg, &o, &err), PNEU_OK);
  assert_svg(svg, 10000, "width=\"1600pt\"", "height=\"1200pt\"");
  assert_int_equal(pneu_plot_delays(pt, 0, 1, bad, &o, &err), PNEU_EINVAL);
  for (int k = 0; k < 3; ++k)
    for (int s = 0; s < PNEU_DELAY_SCHEMES; ++s) pt[k].feasible[s] = 0;
  assert_int_equal(pneu_plot_delays(pt, 3, 1, bad, &o, &err), PNEU_EINVAL);
  assert_int_equal(access(bad, F_OK), -1);
  assert_int_equal(count_prefix(".delays"), 0);
}

static void test_phase(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_trace afe, back;
  pneu_result r;
  run_cycle(&p, &afe, &r);
  char csv[600], fig[600], blank[600], svg[600];
  path_in_dir(csv, sizeof csv, "afe.csv");
  path_in_dir(fig, sizeof fig, "fig1.png");
  path_in_dir(blank, sizeof blank, "fig1-blank.png");
  path_in_dir(svg, sizeof svg, "fig1.svg");
  pneu_error err;
  assert_int_equal(pneu_trace_write_csv(&afe, csv, &err), PNEU_OK);
  pneu_trace_init(&back);
  assert_int_equal(pneu_trace_read_csv(&back, csv, &err), PNEU_OK);
  pneu_plot_trajectory tj[2] = {{&paper_trace, "1 ABCDE"}, {&back, "2 AFE #1"}};
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  o.title = "Fig. 1";
  if (pneu_plot_phase(tj, 2, 0.363, 5e-4, fig, &o, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  o.background_only = 1;
  assert_int_equal(pneu_plot_phase(tj, 2, 0.363, 5e-4, blank, &o, &err), PNEU_OK);
  assert_drawn_1600x1200(fig, blank, "Fig. 1");
  o.background_only = 0;
  assert_int_equal(pneu_plot_phase(tj, 1, NAN, NAN, svg, &o, &err), PNEU_OK);
  assert_svg(svg, 20000, "width=\"1600pt\"", "height=\"1200pt\"");
  /* failures: no file */
  char bad[600];
  path_in_dir(bad, sizeof bad, "bad.png");
  pneu_plot_trajectory five[5] = {tj[0], tj[0], tj[0], tj[0], tj[0]};
  assert_int_equal(pneu_plot_phase(tj, 0, NAN, NAN, bad, &o, &err), PNEU_EINVAL);
  assert_int_equal(pneu_plot_phase(five, 5, NAN, NAN, bad, &o, &err), PNEU_EINVAL);
  pneu_trace one;
  pneu_trace_init(&one);
  one.rows = 1;
  pneu_plot_trajectory short_tj = {&one, "short"};
  assert_int_equal(pneu_plot_phase(&short_tj, 1, NAN, NAN, bad, &o, &err), PNEU_EINVAL);
  assert_int_equal(access(bad, F_OK), -1);
  assert_int_equal(count_prefix(".fig1"), 0);
  pneu_trace_free(&afe);
  pneu_trace_free(&back);
}

/* ---- Fig. 6 with long lines: every curve drawn (src/io/plot.h's layout) ------------------ */

/* Plot tr to dir/name (a PNG) and return the layout drawn. */
static pneu_plot_layout plot_layout(const pneu_trace *tr, const char *name) {
  char path[600];
  path_in_dir(path, sizeof path, name);
  pneu_plot_layout lay;
  pneu_error err;
  if (pneu_plot_write_layout(tr, NULL, path, NULL, &lay, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_int_equal(png_check(path).width, 1600); /* a well-formed PNG of the default size */
  return lay;
}

static const pneu_plot_panel_layout *panel_of(const pneu_plot_layout *lay, int kind) {
  for (int i = 0; i < lay->npanels; ++i)
    if (lay->panel[i].kind == kind) return &lay->panel[i];
  fail_msg("no panel of kind %d", kind);
  return NULL;
}

static int has_row(const pneu_plot_panel_layout *p, const char *text) {
  for (int r = 0; r < p->nlegend; ++r)
    if (strcmp(p->legend[r], text) == 0) return 1;
  return 0;
}

/* Every pressure column of tr is a curve of the pressure panel, drawn; the line `stem`'s n
 * cells (columns p<stem><sep>k) share one family. */
static void assert_all_drawn(const pneu_trace *tr, const pneu_plot_panel_layout *p) {
  int want = 0;
  for (int c = 0; c < pneu_trace_ncols(tr); ++c) {
    if (pneu_trace_column(tr, c)->panel != PNEU_PANEL_PRESSURE) continue;
    ++want;
    int found = 0;
    for (int k = 0; k < p->ncurves; ++k) found |= p->col[k] == c;
    if (!found) fail_msg("column %s is not drawn", pneu_trace_column(tr, c)->name);
  }
  assert_int_equal(p->ncurves, want);
  assert_int_equal(p->drawn, want);
}

static int family_of(const pneu_trace *tr, const pneu_plot_panel_layout *p, const char *name) {
  const int c = pneu_trace_column_find(tr, name);
  assert_true(c >= 0);
  for (int k = 0; k < p->ncurves; ++k)
    if (p->col[k] == c) return p->family[k];
  fail_msg("%s is not a curve", name);
  return -2;
}

static void assert_lines(const pneu_trace *tr, const pneu_plot_panel_layout *p, char sep) {
  assert_all_drawn(tr, p);
  assert_int_equal(p->ncurves, 5 + 4 + 24); /* P1-P5, the feed's 4 cells, the drain's 24 */
  assert_int_equal(p->nfamilies, 2);
  char name[64];
  const int feed = family_of(tr, p, "pfeed_1_Pa"), drain = family_of(tr, p, "pdrain_1_Pa");
  assert_true(feed >= 0 && drain >= 0 && feed != drain);
  for (int k = 1; k <= 24; ++k) {
    snprintf(name, sizeof name, "pdrain_%d_Pa", k);
    assert_int_equal(family_of(tr, p, name), drain);
  }
  for (int k = 1; k <= 4; ++k) {
    snprintf(name, sizeof name, "pfeed_%d_Pa", k);
    assert_int_equal(family_of(tr, p, name), feed);
  }
  assert_int_equal(family_of(tr, p, "p1_Pa"), -1);
  assert_int_equal(p->nlegend, 5 + 2 + 2);
  char row[64];
  snprintf(row, sizeof row, "feed%c1 near end", sep);
  assert_true(has_row(p, row));
  snprintf(row, sizeof row, "feed%c4 far end", sep);
  assert_true(has_row(p, row));
  snprintf(row, sizeof row, "drain%c1 near end", sep);
  assert_true(has_row(p, row));
  snprintf(row, sizeof row, "drain%c24 far end", sep);
  assert_true(has_row(p, row));
}

/* A line of 24 cells and one of 4 (examples/long_stroke.json, 1 s of its cycle: the run to rest
 * is not needed to draw them), live and from the CSV read back. */
static void test_line_cells(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "long_stroke.json");
  pneu_error err;
  assert_int_equal(pneu_params_set(&p, "line.drain.segments=24", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&p, "sim.t_end=1 s", &err), PNEU_OK);
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_OK);
  pneu_trace tr, back;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  pneu_plot_layout lay = plot_layout(&tr, "lines.png");
  assert_int_equal(lay.npanels, 4);
  assert_lines(&tr, panel_of(&lay, PNEU_PANEL_PRESSURE), '.');

  char csv[600];
  path_in_dir(csv, sizeof csv, "lines.csv");
  pneu_trace_init(&back);
  assert_int_equal(pneu_trace_write_csv(&tr, csv, &err), PNEU_OK);
  assert_int_equal(pneu_trace_read_csv(&back, csv, &err), PNEU_OK);
  lay = plot_layout(&back, "lines_csv.png");
  assert_lines(&back, panel_of(&lay, PNEU_PANEL_PRESSURE), '_');
  pneu_trace_free(&back);
  pneu_trace_free(&tr);
}

/* The paper trace with 20 more chambers (pX1..pX20, each P1 scaled): not a line, 25 curves. */
static void test_many_chambers_noted(void **state) {
  (void)state;
  const int extra = 20, n = pneu_trace_ncols(&paper_trace) + extra;
  pneu_column_info *cols = calloc((size_t)n, sizeof *cols);
  assert_non_null(cols);
  const int n0 = pneu_trace_ncols(&paper_trace);
  for (int c = 0; c < n0; ++c) cols[c] = *pneu_trace_column(&paper_trace, c);
  for (int k = 0; k < extra; ++k) {
    char name[32];
    snprintf(name, sizeof name, "pX%d_Pa", k + 1);
    assert_true(pneu_column_derive(name, &cols[n0 + k]));
  }
  pneu_trace tr;
  pneu_trace_init(&tr);
  assert_int_equal(pneu_trace_set_columns(&tr, cols, n), PNEU_OK);
  double *row = calloc((size_t)n, sizeof *row);
  assert_non_null(row);
  for (size_t i = 0; i < paper_trace.rows; ++i) {
    memcpy(row, pneu_trace_row(&paper_trace, i), (size_t)n0 * sizeof *row);
    for (int k = 0; k < extra; ++k) row[n0 + k] = (1.0 + 0.01 * k) * row[PNEU_COL_P1];
    assert_int_equal(pneu_trace_push(&tr, row), PNEU_OK);
  }
  const pneu_plot_layout lay = plot_layout(&tr, "chambers.png");
  const pneu_plot_panel_layout *p = panel_of(&lay, PNEU_PANEL_PRESSURE);
  assert_all_drawn(&tr, p);
  assert_int_equal(p->ncurves, 5 + extra);
  assert_int_equal(p->nfamilies, 0);
  assert_int_equal(p->nlegend, PNEU_PLOT_LEGEND_ROWS);
  /* 8 rows list 8 curves; the last one says the other 17 are drawn but not listed */
  assert_string_equal(p->legend[PNEU_PLOT_LEGEND_ROWS - 1], "+ 17 not listed");
  free(row);
  free(cols);
  pneu_trace_free(&tr);
}

/* The reference figure: its four panels, a legend row per curve drawn, no family. */
static void test_paper_layout(void **state) {
  (void)state;
  const pneu_plot_layout lay = plot_layout(&paper_trace, "paper.png");
  assert_int_equal(lay.npanels, 4);
  for (int i = 0; i < lay.npanels; ++i) {
    assert_int_equal(lay.panel[i].nfamilies, 0);
    assert_int_equal(lay.panel[i].nlegend, lay.panel[i].drawn);
  }
  const pneu_plot_panel_layout *p = panel_of(&lay, PNEU_PANEL_PRESSURE);
  assert_all_drawn(&paper_trace, p);
  assert_int_equal(p->ncurves, 5);
  /* panel (d) at the program level: its four spools are zero throughout (no spools at this
   * level), so the braking force is drawn alone, on one axis (no "(right)" in its legend) */
  const pneu_plot_panel_layout *d = panel_of(&lay, PNEU_PANEL_SPOOL);
  assert_int_equal(d->ncurves, 5);
  assert_int_equal(d->drawn, 1);
  assert_int_equal(d->nlegend, 1);
  assert_string_equal(d->legend[0], "F brake");
}

/* Fig. 6's axes in the engineering unit set (pneu_plot_options.units, --units engineering):
 * the pressure axis in bar gauge relative to p_atm, the temperature axis in degC, each title
 * naming its unit; the values as plotted are the default figure's (bar absolute, K) shifted by
 * exactly p_atm and 273.15 (1e-12), and the position axis stays in mm. */
static void test_engineering_axes(void **state) {
  (void)state;
  char path[600];
  path_in_dir(path, sizeof path, "eng.png");
  pneu_plot_options opt;
  pneu_plot_default_options(&opt);
  opt.units = PNEU_UNITS_ENGINEERING;
  opt.gauge = 1;
  opt.p_atm = 0.98e5;
  pneu_plot_layout eng, dflt;
  pneu_error err;
  if (pneu_plot_write_layout(&paper_trace, NULL, path, &opt, &eng, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  dflt = plot_layout(&paper_trace, "dflt.png");
  const pneu_plot_panel_layout *pe = panel_of(&eng, PNEU_PANEL_PRESSURE),
                               *pd = panel_of(&dflt, PNEU_PANEL_PRESSURE),
                               *te = panel_of(&eng, PNEU_PANEL_TEMPERATURE),
                               *td = panel_of(&dflt, PNEU_PANEL_TEMPERATURE),
                               *xe = panel_of(&eng, PNEU_PANEL_MOTION),
                               *xd = panel_of(&dflt, PNEU_PANEL_MOTION);
  assert_string_equal(pe->axis, "pressure [bar, gauge]");
  assert_string_equal(pd->axis, "pressure [bar, absolute]");
  assert_string_equal(te->axis, "temperature [°C]");
  assert_string_equal(td->axis, "temperature [K]");
  assert_string_equal(xe->axis, "position x [mm]");
  assert_string_equal(xd->axis, "position x [mm]");
  assert_close(pe->lo, pd->lo - 0.98, 1e-12);
  assert_close(pe->hi, pd->hi - 0.98, 1e-12);
  assert_true(pd->hi > 5.5 && pd->hi < 6.5); /* the supply, 6 bar absolute */
  assert_close(te->lo, td->lo - 273.15, 1e-12);
  assert_close(te->hi, td->hi - 273.15, 1e-12);
  assert_close(xe->hi, xd->hi, 0.0);
  assert_true(xd->hi > 300 && xd->hi < 400); /* mm */
  /* gauge needs its reference */
  opt.p_atm = 0;
  assert_int_equal(pneu_plot_write_layout(&paper_trace, NULL, path, &opt, &eng, &err),
                   PNEU_EINVAL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_png_not_blank), cmocka_unit_test(test_png_size_option),
      cmocka_unit_test(test_svg_pdf),       cmocka_unit_test(test_sparse_trace),
      cmocka_unit_test(test_failures),      cmocka_unit_test(test_format_of),
      cmocka_unit_test(test_sweep_1d),      cmocka_unit_test(test_sweep_2d),
      cmocka_unit_test(test_sweep_failures), cmocka_unit_test(test_phase), cmocka_unit_test(test_delays),
      cmocka_unit_test(test_line_cells),    cmocka_unit_test(test_many_chambers_noted),
      cmocka_unit_test(test_paper_layout),
      cmocka_unit_test(test_engineering_axes),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
