/*
 * Tests of the MAT writer (src/io/matfile.c): the paper cycle is written as a MATLAB v5 file and
 * read back with matio (Mat_Open, Mat_VarRead). Doubles must come back bit for bit (tolerance
 * 0): every column under its CSV name, the units struct (one char field per column), the events
 * struct array, and the params struct nested by key path (SI doubles, enum names, n×2 tables).
 * Writing into a missing directory fails with a one-line message and leaves nothing behind.
 * The engineering unit set (pneu_trace_write_mat_units, gauge): read by matio as a MATLAB user
 * would, every variable's unit is in units (units.x_mm = 'mm', units.p1_barg = 'bar gauge') and
 * unit_set (the set, the reference p_atm), and each value reads back to the trace's SI value
 * within 1e-12 (relative, or 1e-9 Pa for a pressure near p_atm); so do the parameters (params in
 * the set, param_units naming each one's unit: an absolute pressure in bar gauge, a difference
 * in bar, lengths in mm).
 */
#define _POSIX_C_SOURCE 200809L
#include "test_util.h"

#include <math.h>
#include <matio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pneudrive/pneudrive.h"

static pneu_params params;
static pneu_trace trace;
static char dir[] = "/tmp/pneu_mat_XXXXXX";
static char path[600];

static int setup(void **state) {
  (void)state;
  pneu_error err;
  char cfg[512];
  snprintf(cfg, sizeof cfg, "%s/examples/paper.json", PNEU_SOURCE_DIR);
  pneu_params_default(&params);
  pneu_sim *s;
  pneu_result res;
  pneu_trace_init(&trace);
  if (pneu_params_load_file(&params, cfg, &err) || pneu_sim_create(&s, &params, &err) ||
      pneu_sim_run(s, &trace, &res, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return -1;
  }
  pneu_sim_destroy(s);
  if (!mkdtemp(dir)) return -1;
  snprintf(path, sizeof path, "%s/paper.mat", dir);
  if (pneu_trace_write_mat(&trace, &params, path, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return -1;
  }
  return 0;
}

static int teardown(void **state) {
  (void)state;
  unlink(path);
  rmdir(dir);
  pneu_trace_free(&trace);
  return 0;
}

/* Text of a char variable (8- or 16-bit storage). */
static void char_text(const matvar_t *v, char *buf, size_t size) {
  assert_non_null(v);
  assert_int_equal(v->class_type, MAT_C_CHAR);
  size_t n = v->rank == 2 ? v->dims[0] * v->dims[1] : 0;
  if (n >= size) n = size - 1;
  for (size_t i = 0; i < n; ++i) {
    if (v->data_type == MAT_T_UINT16 || v->data_type == MAT_T_UTF16)
      buf[i] = (char)((const unsigned short *)v->data)[i];
    else
      buf[i] = ((const char *)v->data)[i];
  }
  buf[n] = '\0';
}

static void test_columns(void **state) {
  (void)state;
  mat_t *mat = Mat_Open(path, MAT_ACC_RDONLY);
  assert_non_null(mat);
  assert_int_equal(Mat_GetVersion(mat), MAT_FT_MAT5);
  for (int c = 0; c < PNEU_COL_COUNT; ++c) {
    matvar_t *v = Mat_VarRead(mat, pneu_column_name(c));
    if (!v) {
      print_error("variable %s missing\n", pneu_column_name(c));
      fail();
    }
    assert_int_equal(v->class_type, MAT_C_DOUBLE);
    assert_int_equal(v->rank, 2);
    assert_int_equal(v->dims[0], trace.rows); /* a column vector */
    assert_int_equal(v->dims[1], 1);
    const double *d = v->data;
    for (size_t r = 0; r < trace.rows; ++r) {
      double want = pneu_trace_row(&trace, r)[c];
      if (!(d[r] == want || (isnan(d[r]) && isnan(want)))) {
        print_error("%s[%zu] = %.17g, trace %.17g\n", pneu_column_name(c), r, d[r], want);
        fail();
      }
    }
    Mat_VarFree(v);
  }
  Mat_Close(mat);
}

static void test_units_and_events(void **state) {
  (void)state;
  mat_t *mat = Mat_Open(path, MAT_ACC_RDONLY);
  assert_non_null(mat);
  matvar_t *u = Mat_VarRead(mat, "units");
  assert_non_null(u);
  assert_int_equal(u->class_type, MAT_C_STRUCT);
  assert_int_equal(Mat_VarGetNumberOfFields(u), PNEU_COL_COUNT);
  char text[128];
  for (int c = 0; c < PNEU_COL_COUNT; ++c) {
    char_text(Mat_VarGetStructFieldByName(u, pneu_column_name(c), 0), text, sizeof text);
    assert_string_equal(text, pneu_column_unit(c));
  }
  char_text(Mat_VarGetStructFieldByName(u, "p1_Pa", 0), text, sizeof text);
  assert_string_equal(text, "Pa");
  Mat_VarFree(u);

  matvar_t *e = Mat_VarRead(mat, "events");
  assert_non_null(e);
  assert_int_equal(e->class_type, MAT_C_STRUCT);
  assert_int_equal(e->dims[0] * e->dims[1], trace.nevents);
  for (size_t i = 0; i < trace.nevents; ++i) {
    matvar_t *t = Mat_VarGetStructFieldByName(e, "t", i);
    assert_non_null(t);
    assert_close(*(const double *)t->data, trace.events[i].t, 0.0);
    char_text(Mat_VarGetStructFieldByName(e, "kind", i), text, sizeof text);
    assert_string_equal(text, pneu_event_kind_name(trace.events[i].kind));
    char_text(Mat_VarGetStructFieldByName(e, "what", i), text, sizeof text);
    assert_string_equal(text, trace.events[i].what);
  }
  Mat_VarFree(e);
  Mat_Close(mat);
}

/* Every event kind has its MAT name; a check valve's events are "valve" (they were "?"). */
static void test_event_kinds(void **state) {
  (void)state;
  for (int k = 0; k < PNEU_EVENT_KIND_COUNT; ++k) assert_string_not_equal(pneu_event_kind_name(k), "?");
  assert_string_equal(pneu_event_kind_name(PNEU_EVENT_VALVE), "valve");
  assert_string_equal(pneu_event_kind_name(PNEU_EVENT_KIND_COUNT), "?");
}

/* The field of struct s at key path "a.b.c" (params.a.b.c); fails the test if it is missing. */
static matvar_t *field_at(matvar_t *s, const char *name, const char *keys) {
  char key[256];
  snprintf(key, sizeof key, "%s", keys);
  matvar_t *v = s;
  for (char *part = strtok(key, "."); part && v; part = strtok(NULL, "."))
    v = Mat_VarGetStructFieldByName(v, part, 0);
  if (!v) {
    print_error("%s.%s missing\n", name, keys);
    fail();
  }
  return v;
}

static void test_params(void **state) {
  (void)state;
  mat_t *mat = Mat_Open(path, MAT_ACC_RDONLY);
  assert_non_null(mat);
  matvar_t *p = Mat_VarRead(mat, "params");
  assert_non_null(p);
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  char text[128];
  for (size_t i = 0; i < count; ++i) {
    const matvar_t *v = field_at(p, "params", tab[i].key);
    const void *field = (const char *)&params + tab[i].offset;
    if (tab[i].kind == PNEU_PARAM_REAL) {
      assert_int_equal(v->class_type, MAT_C_DOUBLE);
      assert_close(*(const double *)v->data, *(const double *)field, 0.0);
    } else if (tab[i].kind == PNEU_PARAM_ENUM) {
      char_text(v, text, sizeof text);
      assert_string_equal(text, tab[i].enum_names[*(const int *)field]);
    } else {
      const pneu_table *t = field;
      assert_int_equal(v->dims[0], t->n);
      assert_int_equal(v->dims[1], 2);
      const double *d = v->data;
      for (int k = 0; k < t->n; ++k) {
        assert_close(d[k], t->x[k], 0.0);
        assert_close(d[t->n + k], t->y[k], 0.0);
      }
    }
  }
  /* spot checks in the article's terms */
  matvar_t *bore = Mat_VarGetStructFieldByName(Mat_VarGetStructFieldByName(p, "cylinder", 0),
                                               "bore", 0);
  assert_close(*(const double *)bore->data, 0.04, 0.0); /* D = 40 mm, in m */
  char_text(Mat_VarGetStructFieldByName(Mat_VarGetStructFieldByName(p, "control", 0), "level", 0),
            text, sizeof text);
  assert_string_equal(text, "program");
  /* each parameter's unit beside it, in SI: param_units.cylinder.bore = 'm' */
  matvar_t *pu = Mat_VarRead(mat, "param_units");
  assert_non_null(pu);
  char_text(Mat_VarGetStructFieldByName(Mat_VarGetStructFieldByName(pu, "cylinder", 0), "bore", 0),
            text, sizeof text);
  assert_string_equal(text, "m");
  Mat_VarFree(pu);
  Mat_VarFree(p);
  Mat_Close(mat);
}

static void test_failure_leaves_nothing(void **state) {
  (void)state;
  char bad[700];
  snprintf(bad, sizeof bad, "%s/missing/x.mat", dir);
  pneu_error err;
  assert_int_equal(pneu_trace_write_mat(&trace, &params, bad, &err), PNEU_EIO);
  assert_non_null(strstr(err.message, bad));
  assert_null(strchr(err.message, '\n'));
  assert_int_equal(access(bad, F_OK), -1);
  /* rewriting the same file atomically keeps it readable */
  assert_int_equal(pneu_trace_write_mat(&trace, NULL, path, &err), PNEU_OK);
  mat_t *mat = Mat_Open(path, MAT_ACC_RDONLY);
  assert_non_null(mat);
  matvar_t *v = Mat_VarRead(mat, "params"); /* written without parameters this time */
  assert_null(v);
  Mat_Close(mat);
  assert_int_equal(pneu_trace_write_mat(&trace, &params, path, &err), PNEU_OK);
}

/* A value shown in unit `unit` back to SI, as a MATLAB user converts it: *known 0 if the unit is
 * not one of the engineering set's (then it is to be the SI unit itself). */
static double unit_back(const char *unit, double v, double p_atm, int *known) {
  *known = 1;
  if (strcmp(unit, "mm") == 0) return 1e-3 * v;
  if (strcmp(unit, "bar") == 0) return 1e5 * v;
  if (strcmp(unit, "bar gauge") == 0) return 1e5 * v + p_atm;
  if (strcmp(unit, "degC") == 0) return v + 273.15;
  if (strcmp(unit, "l/min ANR") == 0) return v * PNEU_RHO_ANR / 6e4;
  *known = 0;
  return v;
}

/* The parameters of an engineering file (params in the set, param_units naming each one's
 * unit) read back to the SI parameters: within 1e-12 relative (1e-9 Pa near p_atm); counts of
 * the values converted from mm, bar gauge and bar (differences: no gauge) into n[3]. */
static void params_back(mat_t *mat, double p_atm, int n[3]) {
  matvar_t *pv = Mat_VarRead(mat, "params"), *pu = Mat_VarRead(mat, "param_units");
  assert_non_null(pv);
  assert_non_null(pu);
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  char text[128];
  for (size_t i = 0; i < count; ++i) {
    const matvar_t *v = field_at(pv, "params", tab[i].key), *u = field_at(pu, "param_units", tab[i].key);
    char_text(u, text, sizeof text);
    const void *field = (const char *)&params + tab[i].offset;
    int known;
    if (tab[i].kind == PNEU_PARAM_REAL) {
      const double si = *(const double *)field,
                   back = unit_back(text, *(const double *)v->data, p_atm, &known);
      if (!known) assert_string_equal(text, tab[i].unit); /* shown in SI: named so */
      assert_close(back, si, 1e-12 * fabs(si) + (strcmp(text, "bar gauge") == 0 ? 1e-9 : 0));
      n[0] += strcmp(text, "mm") == 0, n[1] += strcmp(text, "bar gauge") == 0;
      n[2] += strcmp(text, "bar") == 0;
      /* a pressure that may be typed gauge is gauge, a difference only scaled */
      if (strcmp(tab[i].unit, "Pa") == 0)
        assert_string_equal(text, tab[i].flags & PNEU_PARAM_GAUGE_OK ? "bar gauge" : "bar");
    } else if (tab[i].kind == PNEU_PARAM_ENUM) {
      assert_string_equal(text, "");
    } else { /* "[x unit, y unit]" */
      char ux[64], uy[64];
      assert_int_equal(sscanf(text, "[%63[^,], %63[^]]]", ux, uy), 2);
      const pneu_table *t = field;
      const double *d = v->data;
      for (int k = 0; k < t->n; ++k) {
        assert_close(unit_back(ux, d[k], p_atm, &known), t->x[k], 1e-12 * fabs(t->x[k]));
        assert_close(unit_back(uy, d[t->n + k], p_atm, &known), t->y[k],
                     1e-12 * fabs(t->y[k]) + 1e-9);
      }
    }
  }
  Mat_VarFree(pv);
  Mat_VarFree(pu);
}

/* The engineering set, gauge pressures relative to p_atm = 0.98 bar (not the default). */
static void test_engineering(void **state) {
  (void)state;
  char epath[700];
  snprintf(epath, sizeof epath, "%s/paper_eng.mat", dir);
  const double p_atm = 0.98e5;
  pneu_error err;
  assert_int_equal(pneu_trace_write_mat_units(&trace, &params, epath, PNEU_UNITS_ENGINEERING, 1,
                                              p_atm, &err),
                   PNEU_OK);
  mat_t *mat = Mat_Open(epath, MAT_ACC_RDONLY);
  assert_non_null(mat);
  matvar_t *u = Mat_VarRead(mat, "units"), *set = Mat_VarRead(mat, "unit_set");
  assert_non_null(u);
  assert_non_null(set);
  assert_null(Mat_VarRead(mat, "x_m")); /* renamed, not written twice */
  char text[128];
  char_text(Mat_VarGetStructFieldByName(set, "name", 0), text, sizeof text);
  assert_string_equal(text, "engineering");
  char_text(Mat_VarGetStructFieldByName(set, "pressure", 0), text, sizeof text);
  assert_string_equal(text, "gauge");
  char_text(Mat_VarGetStructFieldByName(set, "p_atm_unit", 0), text, sizeof text);
  assert_string_equal(text, "bar");
  assert_close(*(const double *)Mat_VarGetStructFieldByName(set, "p_atm", 0)->data, 0.98, 1e-15);
  /* each column as named, with its unit, read back to SI */
  static const struct {
    int col;
    const char *name, *unit;
    double scale, zero, offset; /* shown = (si - zero) scale + offset */
  } want[] = {
      {PNEU_COL_X, "x_mm", "mm", 1e3, 0, 0},
      {PNEU_COL_P1, "p1_barg", "bar gauge", 1e-5, 0.98e5, 0},
      {PNEU_COL_T1, "T1_degC", "degC", 1, 0, -273.15},
      {PNEU_COL_V, "v_m_s", "m/s", 1, 0, 0},
      {PNEU_COL_TIME, "time_s", "s", 1, 0, 0},
  };
  for (size_t k = 0; k < sizeof want / sizeof want[0]; ++k) {
    char_text(Mat_VarGetStructFieldByName(u, want[k].name, 0), text, sizeof text);
    assert_string_equal(text, want[k].unit);
    matvar_t *v = Mat_VarRead(mat, want[k].name);
    if (!v) {
      print_error("variable %s missing\n", want[k].name);
      fail();
    }
    assert_int_equal(v->dims[0], trace.rows);
    const double *d = v->data;
    for (size_t r = 0; r < trace.rows; ++r) {
      const double si = pneu_trace_row(&trace, r)[want[k].col];
      const double back = (d[r] - want[k].offset) / want[k].scale + want[k].zero;
      assert_close(back, si, 1e-12 * fabs(si) + (want[k].zero ? 1e-9 : 0));
    }
    assert_true(want[k].scale == 1 || fabs(d[trace.rows - 1]) > 0); /* not all zero */
    /* the library's own inverse (pneu_unit_out_si) agrees with the reader's */
    pneu_unit_out uo;
    pneu_unit_out_of(pneu_column_unit(want[k].col), PNEU_UNITS_ENGINEERING, 1, p_atm, &uo);
    assert_string_equal(uo.name, want[k].unit);
    const double si = pneu_trace_row(&trace, trace.rows - 1)[want[k].col];
    assert_close(pneu_unit_out_si(&uo, d[trace.rows - 1]), si, 1e-12 * fabs(si) + 1e-9);
    Mat_VarFree(v);
  }
  /* the events' x is in mm like the column */
  matvar_t *e = Mat_VarRead(mat, "events");
  assert_non_null(e);
  for (size_t i = 0; i < trace.nevents; ++i)
    assert_close(*(const double *)Mat_VarGetStructFieldByName(e, "x", i)->data,
                 1e3 * trace.events[i].x, 1e-12 * fabs(1e3 * trace.events[i].x));
  char_text(Mat_VarGetStructFieldByName(set, "events", 0), text, sizeof text);
  assert_string_equal(text, "t [s], x [mm], v [m/s]");
  Mat_VarFree(e);
  /* the parameters in the set too, each one's unit stated in param_units */
  char_text(Mat_VarGetStructFieldByName(set, "params", 0), text, sizeof text);
  assert_string_equal(text, "the set's: each one's unit in param_units");
  int n[3] = {0, 0, 0};
  params_back(mat, p_atm, n);
  print_message("params read back: %d from mm, %d from bar gauge, %d from bar\n", n[0], n[1], n[2]);
  assert_true(n[0] > 10 && n[1] > 3);
  Mat_VarFree(u);
  Mat_VarFree(set);
  Mat_Close(mat);
  unlink(epath);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_columns),
      cmocka_unit_test(test_units_and_events),
      cmocka_unit_test(test_event_kinds),
      cmocka_unit_test(test_params),
      cmocka_unit_test(test_failure_leaves_nothing),
      cmocka_unit_test(test_engineering),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
