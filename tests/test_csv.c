/* Trace storage, trace columns and the atomic CSV writer (src/trace/trace.c, src/io/csv.c). */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/numfmt.h"
#include "pneudrive/io.h"
#include "pneudrive/pneudrive.h"
#include "pneudrive/sim.h"
#include "test_util.h"

static char tmpdir[64];

static int setup(void **state) {
  (void)state;
  strcpy(tmpdir, "/tmp/pneu_test_csv_XXXXXX");
  return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  DIR *d = opendir(tmpdir);
  if (d) {
    struct dirent *e;
    char p[512];
    while ((e = readdir(d))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
      if (remove(p) != 0) {
        /* a directory made by a test */
        rmdir(p);
      }
    }
    closedir(d);
  }
  return rmdir(tmpdir);
}

/* Number of entries in dir other than . and .. */
static int count_entries(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return -1;
  int n = 0;
  struct dirent *e;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) ++n;
  closedir(d);
  return n;
}

static void fill_trace(pneu_trace *tr, size_t rows) {
  double row[PNEU_COL_COUNT];
  for (size_t r = 0; r < rows; ++r) {
    for (int c = 0; c < PNEU_COL_COUNT; ++c) row[c] = (double)r * 0.001 + c * 1.25e-3 - 0.01;
    row[PNEU_COL_P1] = 101325.0 + 1234.5678 * (double)r;
    assert_int_equal(pneu_trace_push(tr, row), PNEU_OK);
  }
}

static char *read_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, len = 0;
  char *buf = malloc(cap);
  size_t got;
  while (buf && (got = fread(buf + len, 1, cap - len - 1, f)) > 0) {
    len += got;
    if (len + 1 == cap) {
      char *nb = realloc(buf, cap *= 2);
      if (!nb) free(buf);
      buf = nb;
    }
  }
  fclose(f);
  if (buf) buf[len] = '\0';
  return buf;
}

static void test_columns(void **state) {
  (void)state;
  assert_string_equal(pneu_column_name(PNEU_COL_TIME), "time_s");
  assert_string_equal(pneu_column_name(PNEU_COL_P1), "p1_Pa");
  assert_string_equal(pneu_column_unit(PNEU_COL_V), "m/s");
  assert_non_null(strstr(pneu_column_desc(PNEU_COL_P5), "P5"));
  assert_string_equal(pneu_column_name(PNEU_COL_COUNT - 1), "mode");
  assert_null(pneu_column_name(-1));
  assert_null(pneu_column_name(PNEU_COL_COUNT));
  assert_null(pneu_column_unit(PNEU_COL_COUNT));
  assert_null(pneu_column_desc(-3));
  for (int c = 0; c < PNEU_COL_COUNT; ++c) assert_int_equal(pneu_column_find(pneu_column_name(c)), c);
  assert_int_equal(pneu_column_find("nope"), -1);
  assert_int_equal(pneu_column_find(NULL), -1);
}

static void test_trace_growth(void **state) {
  (void)state;
  pneu_trace tr;
  pneu_trace_init(&tr);
  assert_int_equal(tr.rows, 0);
  fill_trace(&tr, 3000);
  assert_int_equal(tr.rows, 3000);
  assert_true(tr.cap >= 3000);
  assert_rel(pneu_trace_row(&tr, 2999)[PNEU_COL_TIME], 2.999 - 0.01, 1e-12);
  pneu_event ev = {0.5, PNEU_EVENT_COMMAND, PNEU_PHASE_SLOW, 0.31, 0.4, "B"};
  for (int i = 0; i < 100; ++i) {
    ev.t = i;
    assert_int_equal(pneu_trace_push_event(&tr, &ev), PNEU_OK);
  }
  assert_int_equal(tr.nevents, 100);
  assert_rel(tr.events[99].t, 99, 0);
  assert_string_equal(tr.events[42].what, "B");
  size_t cap = tr.cap;
  pneu_trace_clear(&tr);
  assert_int_equal(tr.rows, 0);
  assert_int_equal(tr.nevents, 0);
  assert_int_equal(tr.cap, cap);
  assert_int_equal(pneu_trace_push(&tr, NULL), PNEU_EINVAL);
  assert_int_equal(pneu_trace_push_event(&tr, NULL), PNEU_EINVAL);
  pneu_trace_free(&tr);
  assert_null(tr.data);
  assert_null(tr.events);
  assert_int_equal(tr.cap, 0);
  pneu_trace_free(&tr); /* twice is fine */
}

static void test_write_and_read_back(void **state) {
  (void)state;
  pneu_trace tr;
  pneu_error err;
  pneu_trace_init(&tr);
  fill_trace(&tr, 5);
  char path[128];
  snprintf(path, sizeof path, "%s/out.csv", tmpdir);
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_OK);
  assert_int_equal(count_entries(tmpdir), 1); /* no temporary left behind */

  char *text = read_file(path);
  assert_non_null(text);
  char header[2048] = "";
  for (int c = 0; c < PNEU_COL_COUNT; ++c) {
    if (c) strcat(header, ",");
    strcat(header, pneu_column_name(c));
  }
  strcat(header, "\n");
  assert_memory_equal(text, header, strlen(header));

  const char *s = text + strlen(header);
  for (size_t r = 0; r < tr.rows; ++r) {
    for (int c = 0; c < PNEU_COL_COUNT; ++c) {
      char *end;
      double v = strtod(s, &end);
      assert_true(end != s);
      assert_true(v == pneu_trace_row(&tr, r)[c]); /* reads back to the same double */
      assert_int_equal(*end, c + 1 < PNEU_COL_COUNT ? ',' : '\n');
      s = end + 1;
    }
  }
  assert_int_equal(*s, '\0');
  free(text);

  /* Rewrite in place with fewer rows: replaced atomically, same single file. */
  struct stat st0;
  assert_int_equal(chmod(path, 0640), 0);
  assert_int_equal(stat(path, &st0), 0);
  pneu_trace_clear(&tr);
  fill_trace(&tr, 1);
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_OK);
  struct stat st1;
  assert_int_equal(stat(path, &st1), 0);
  assert_int_equal(st1.st_mode & 0777, 0640); /* the replaced file's mode is kept */
  text = read_file(path);
  assert_non_null(text);
  int lines = 0;
  for (const char *c = text; c && *c; ++c) lines += *c == '\n';
  assert_int_equal(lines, 2);
  free(text);

  /* An empty trace gives the header only. */
  pneu_trace_clear(&tr);
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_OK);
  text = read_file(path);
  assert_string_equal(text, header);
  free(text);
  assert_int_equal(count_entries(tmpdir), 1);
  pneu_trace_free(&tr);
}


/* The significant digits of a number's text (leading and trailing zeros of the mantissa are
 * not significant: "0.00120" and "12000" have two). */
static int significant(const char *s) {
  int n = 0, last = 0, started = 0;
  for (; *s && *s != 'e'; ++s) {
    if (*s >= '1' && *s <= '9') started = 1;
    if (started && *s >= '0' && *s <= '9') {
      ++n;
      if (*s != '0') last = n;
    }
  }
  return last;
}

/* The fewest digits N of %.Ng that read back to v, and that text (correctly rounded). */
static int shortest_printf(double v, char *buf, size_t size) {
  for (int prec = 1; prec <= 17; ++prec) {
    snprintf(buf, size, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return prec;
  }
  return 17;
}

/* pneu_fmt_double against strtod and printf: every text reads back to the same double bit for
 * bit, has the fewest significant digits that do (the shortest %.Ng that reads back), and is
 * the same number as that %.Ng (the nearest of the shortest); over special values, a trace's
 * typical values and 200 000 random doubles (random bit patterns, and random mantissas with
 * exponents around 1, where a trace's numbers are). */
static void test_shortest_round_trip(void **state) {
  (void)state;
  const double special[] = {0.0, -0.0, 1.0, -1.0, 101325.0, 0.001, 4.91369586e-08, 176.267404,
                            -29.4, 0.1, 0.3, 2.0 / 3.0, 1e-5, 1e-15, 9.999999999999999e-16,
                            1e15, 1e15 + 0.5, 9007199254740993.0, 1e16, 1e17, 1.2345678901234568e17,
                            5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 0.00631159387,
                            0.5, 0.25, 1.0 / 1024.0, 4503599627370496.5, 123456.789e-20};
  uint64_t x = 88172645463325252ull;
  long n = 0;
  for (long i = 0; i < 200000 + (long)(sizeof special / sizeof special[0]); ++i) {
    double v;
    if (i < (long)(sizeof special / sizeof special[0])) {
      v = special[i];
    } else {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      uint64_t b = x;
      if (i % 2) b = (b & 0x800FFFFFFFFFFFFFull) | ((uint64_t)(1023 - 60 + (x >> 40) % 90) << 52);
      memcpy(&v, &b, sizeof v);
      if (!isfinite(v)) continue;
    }
    char s[PNEU_FMT_DOUBLE_MAX + 8], ref[64];
    const size_t len = pneu_fmt_double(v, s);
    assert_int_equal(len, strlen(s));
    assert_true(len <= PNEU_FMT_DOUBLE_MAX);
    char *end;
    const double back = strtod(s, &end);
    assert_int_equal(*end, '\0');
    if (memcmp(&back, &v, sizeof v) != 0) fail_msg("%s reads back as %.17g, not %.17g", s, back, v);
    const int want = shortest_printf(v, ref, sizeof ref);
    if (significant(s) != (v == 0 ? 0 : want) || strtod(ref, NULL) != back)
      fail_msg("%.17g: \"%s\" (%d digits), printf's shortest \"%s\" (%d)", v, s, significant(s),
               ref, want);
    ++n;
  }
  assert_true(n > 190000);
  char s[PNEU_FMT_DOUBLE_MAX + 1];
  pneu_fmt_double(NAN, s);
  assert_string_equal(s, "nan");
  pneu_fmt_double(-INFINITY, s);
  assert_string_equal(s, "-inf");
  pneu_fmt_double(-0.0, s);
  assert_string_equal(s, "-0");
  pneu_fmt_double(1e-5, s);
  assert_string_equal(s, "1e-05"); /* printf's exponent layout */
  pneu_fmt_double(-29.4, s);
  assert_string_equal(s, "-29.4");
}

static void test_missing_directory(void **state) {
  (void)state;
  pneu_trace tr;
  pneu_error err;
  pneu_trace_init(&tr);
  fill_trace(&tr, 3);
  char path[256], dir[128];
  snprintf(dir, sizeof dir, "%s/no_such_dir", tmpdir);
  snprintf(path, sizeof path, "%s/out.csv", dir);
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_EIO);
  assert_int_equal(err.code, PNEU_EIO);
  assert_non_null(strstr(err.message, path));
  assert_non_null(strstr(err.message, "No such file or directory"));
  assert_null(strchr(err.message, '\n'));
  struct stat sb;
  assert_int_equal(stat(dir, &sb), -1);
  assert_int_equal(count_entries(tmpdir), 0);

  assert_int_equal(pneu_trace_write_csv(NULL, path, &err), PNEU_EINVAL);
  assert_int_equal(pneu_trace_write_csv(&tr, "", &err), PNEU_EINVAL);
  assert_int_equal(pneu_trace_write_csv(&tr, NULL, &err), PNEU_EINVAL);
  pneu_trace_free(&tr);
}

static void test_failure_keeps_existing_file(void **state) {
  (void)state;
  pneu_trace tr;
  pneu_error err;
  pneu_trace_init(&tr);
  fill_trace(&tr, 2000); /* far more than the file size limit below */
  char path[128];
  snprintf(path, sizeof path, "%s/keep.csv", tmpdir);
  const char *old = "previous results\n";
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs(old, f);
  assert_int_equal(fclose(f), 0);

  /* Writing fails half-way: a file size limit (works as root too); EFBIG instead of SIGXFSZ. */
  struct rlimit saved, small;
  assert_int_equal(getrlimit(RLIMIT_FSIZE, &saved), 0);
  void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
  small = saved;
  small.rlim_cur = 4096;
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
  pneu_status st = pneu_trace_write_csv(&tr, path, &err);
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &saved), 0);
  signal(SIGXFSZ, prev);

  assert_int_equal(st, PNEU_EIO);
  assert_non_null(strstr(err.message, path));
  assert_non_null(strstr(err.message, "File too large"));
  char *text = read_file(path);
  assert_non_null(text);
  assert_string_equal(text, old);
  free(text);
  assert_int_equal(count_entries(tmpdir), 1); /* the temporary file was removed */

  /* The target is a directory: refused before writing, the directory and its content stay. */
  char dpath[128], inner[256];
  snprintf(dpath, sizeof dpath, "%s/adir", tmpdir);
  assert_int_equal(mkdir(dpath, 0755), 0);
  snprintf(inner, sizeof inner, "%s/inner", dpath);
  f = fopen(inner, "w");
  assert_non_null(f);
  fclose(f);
  pneu_trace_clear(&tr);
  fill_trace(&tr, 2);
  assert_int_equal(pneu_trace_write_csv(&tr, dpath, &err), PNEU_EINVAL);
  assert_non_null(strstr(err.message, dpath));
  assert_int_equal(count_entries(dpath), 1);
  assert_int_equal(count_entries(tmpdir), 2);
  remove(inner);
  pneu_trace_free(&tr);
}

/* --units engineering (issue 27): a real cycle's trace written in the engineering set (mm,
 * bar absolute, bar gauge with p_atm_bar, degC, l/min ANR) reads back with pneu_trace_read_csv to
 * the SI trace: every value within 1e-12 of max(|v|, the column's typical size: p_atm for
 * pressures, 273.15 K, 1) -- the printed digits are the shortest round-trip of the converted
 * value, so what is left is the conversion's own rounding; the names are the SI ones again,
 * the netlist's extra columns included; the header states the units. */
static void test_engineering_read_back(void **state) {
  (void)state;
  static const char *const examples[] = {"paper.json", "long_stroke.json"};
  for (size_t ex = 0; ex < sizeof examples / sizeof examples[0]; ++ex) {
    pneu_params p;
    pneu_trace tr, back;
    pneu_result r;
    pneu_error err;
    load_example(&p, examples[ex]);
    p.gas.p_atm = 99000; /* not the standard atmosphere: the gauge reference must travel */
    run_cycle(&p, &tr, &r);
    for (int gauge = 0; gauge <= 1; ++gauge) {
      char path[160];
      snprintf(path, sizeof path, "%s/eng%d.csv", tmpdir, gauge);
      assert_int_equal(pneu_trace_write_csv_units(&tr, path, PNEU_UNITS_ENGINEERING, gauge,
                                                  p.gas.p_atm, &err), PNEU_OK);
      char *text = read_file(path);
      assert_non_null(text);
      assert_non_null(strstr(text, gauge ? "p1_barg" : "p1_bar,"));
      assert_non_null(strstr(text, "x_mm,"));
      assert_non_null(strstr(text, "T1_degC,"));
      assert_non_null(strstr(text, "G1_l_min_ANR,"));
      assert_true((strstr(text, "p_atm_bar") != NULL) == gauge);
      assert_null(strstr(text, "x_m,"));
      free(text);
      pneu_trace_init(&back);
      if (pneu_trace_read_csv(&back, path, &err)) print_error("%s\n", err.message);
      assert_int_equal(back.rows, tr.rows);
      assert_int_equal(pneu_trace_ncols(&back), pneu_trace_ncols(&tr));
      double worst = 0;
      for (int c = 0; c < pneu_trace_ncols(&tr); ++c) {
        const pneu_column_info *ci = pneu_trace_column(&tr, c);
        assert_string_equal(pneu_trace_column(&back, c)->name, ci->name);
        const double size = strcmp(ci->unit, "Pa") == 0 ? p.gas.p_atm
                            : strcmp(ci->unit, "K") == 0 ? 273.15 : 1.0;
        for (size_t k = 0; k < tr.rows; ++k) {
          const double a = pneu_trace_row(&tr, k)[c], b = pneu_trace_row(&back, k)[c];
          const double rel = fabs(a - b) / fmax(fabs(a), size);
          if (rel > worst) worst = rel;
          if (!(rel <= 1e-12))
            print_error("%s %s row %zu: %.17g read back as %.17g\n", examples[ex], ci->name, k, a,
                        b);
          assert_true(rel <= 1e-12);
        }
      }
      print_message("%s, engineering%s: %zu rows x %d columns back to SI, worst relative %.2g\n",
                    examples[ex], gauge ? " gauge" : "", tr.rows, pneu_trace_ncols(&tr), worst);
      pneu_trace_free(&back);
      remove(path);
    }
    pneu_trace_free(&tr);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_columns),
      cmocka_unit_test(test_trace_growth),
      cmocka_unit_test(test_shortest_round_trip),
      cmocka_unit_test_setup_teardown(test_write_and_read_back, setup, teardown),
      cmocka_unit_test_setup_teardown(test_engineering_read_back, setup, teardown),
      cmocka_unit_test_setup_teardown(test_missing_directory, setup, teardown),
      cmocka_unit_test_setup_teardown(test_failure_keeps_existing_file, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
