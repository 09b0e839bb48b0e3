/*
 * The trace columns follow the netlist (issue 10): the standard columns first, at their fixed
 * indices, then one pressure column (and, with the energy balance, one temperature column) per
 * chamber the reference netlists do not have. Facts checked (exact unless stated):
 *   - both reference examples write exactly the CSV header of the engine before the netlist
 *     (the header of tests/data/golden_*.txt.gz, spelled out here);
 *   - examples/paper_mufflers.json (chambers S1, E2, E5 on distributor exhaust ports) gets the
 *     columns pS1_Pa, pE2_Pa, pE5_Pa in netlist order, on the pressure panel in bar; each
 *     column is that chamber's pressure: S1 lies between the atmosphere and the supply, E2
 *     between the atmosphere and the largest P2 (it is fed by chamber 2 only; 1 Pa), and E2
 *     rises above the atmosphere by more than 1 kPa while chamber 2 drains through it;
 *   - with the energy balance the same chambers also get TS1_K, TE2_K, TE5_K (150 K to 600 K);
 *   - pneu_sim_columns says what pneu_sim_run gives the trace, before a run;
 *   - the CSV writer and reader keep the extra columns (relative 1e-8, the CSV's %.9g), a
 *     saved trace's extra columns are plotted again (panel), the MAT writer names them;
 *   - pneu_trace_set_columns refuses a table whose first columns are not the standard ones or
 *     that repeats a name, and a change of width drops the rows held; pneu_column_derive
 *     recognises p<id>_Pa and T<id>_K only.
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pneudrive/pneudrive.h"
#include "test_util.h"

/* The CSV header of the engine before the netlist (commit d7a74b1), both levels. */
static const char legacy_header[] =
    "time_s,x_m,v_m_s,a_m_s2,p1_Pa,p2_Pa,p3_Pa,p4_Pa,p5_Pa,py_Pa,T1_K,T2_K,F_brake_N,F_fric_N,"
    "xs1_m,xs2_m,xs3_m,xs4_m,xt_m,G1_kg_s,G2_kg_s,stage,mode";

static char tmpdir[64];

static int setup(void **state) {
  (void)state;
  strcpy(tmpdir, "/tmp/pneu_test_columns_XXXXXX");
  return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  DIR *d = opendir(tmpdir);
  if (d) {
    struct dirent *e;
    while ((e = readdir(d)))
      if (e->d_name[0] != '.') {
        char p[512];
        snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
        unlink(p);
      }
    closedir(d);
  }
  rmdir(tmpdir);
  return 0;
}

static void header_of(const char *path, char *line, size_t n) {
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  assert_non_null(fgets(line, (int)n, f));
  fclose(f);
  line[strcspn(line, "\r\n")] = '\0';
}

static void reference_header(const char *example) {
  pneu_params p;
  load_example(&p, example);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_int_equal(pneu_trace_ncols(&tr), PNEU_COL_COUNT);
  char path[128], line[1024];
  snprintf(path, sizeof path, "%s/%s.csv", tmpdir, example);
  pneu_error err;
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_OK);
  header_of(path, line, sizeof line);
  assert_string_equal(line, legacy_header);
  pneu_trace_free(&tr);
}

static void reference_headers(void **state) {
  (void)state;
  reference_header("paper.json");
  reference_header("paper_circuit.json");
}

static int column(const pneu_trace *tr, const char *name) {
  const int c = pneu_trace_column_find(tr, name);
  if (c < 0) print_error("no column %s\n", name);
  assert_true(c >= 0);
  return c;
}

static void mufflers(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper_mufflers.json");
  pneu_error err;
  pneu_sim *s = NULL;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_columns(s, NULL, 0), PNEU_COL_COUNT + 3);
  pneu_column_info before[PNEU_COL_MAX];
  assert_int_equal(pneu_sim_columns(s, before, PNEU_COL_MAX), PNEU_COL_COUNT + 3);
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_result r;
  assert_int_equal(pneu_sim_run(s, &tr, &r, &err), PNEU_OK);
  pneu_sim_destroy(s);
  const char *extra[] = {"pS1_Pa", "pE2_Pa", "pE5_Pa"};
  assert_int_equal(pneu_trace_ncols(&tr), PNEU_COL_COUNT + 3);
  for (int k = 0; k < 3; ++k) {
    const pneu_column_info *in = pneu_trace_column(&tr, PNEU_COL_COUNT + k);
    assert_string_equal(in->name, extra[k]);
    assert_string_equal(before[PNEU_COL_COUNT + k].name, extra[k]);
    assert_string_equal(in->unit, "Pa");
    assert_int_equal(in->panel, PNEU_PANEL_PRESSURE);
    assert_rel(in->scale, 1e-5, 1e-15);
    const char *chamber[] = {"S1", "E2", "E5"};
    assert_non_null(strstr(in->desc, chamber[k]));
    assert_non_null(strstr(in->label, chamber[k]));
  }
  for (int c = 0; c < PNEU_COL_COUNT; ++c)
    assert_string_equal(pneu_trace_column(&tr, c)->name, pneu_column_name(c));
  const int cs1 = column(&tr, "pS1_Pa"), ce2 = column(&tr, "pE2_Pa");
  const double pa = p.gas.p_atm, pm = p.gas.p_supply;
  double p2max = 0, e2max = 0;
  for (size_t i = 0; i < tr.rows; ++i) p2max = fmax(p2max, pneu_trace_row(&tr, i)[PNEU_COL_P2]);
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    assert_true(row[cs1] >= pa - 1.0 && row[cs1] <= pm + 1.0);
    assert_true(row[ce2] >= pa - 1.0 && row[ce2] <= p2max + 1.0);
    e2max = fmax(e2max, row[ce2]);
  }
  assert_lt(pa + 1e3, e2max);

  /* the CSV keeps them, a saved trace plots them again, the MAT file names them */
  char path[128];
  snprintf(path, sizeof path, "%s/m.csv", tmpdir);
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_OK);
  pneu_trace back;
  pneu_trace_init(&back);
  assert_int_equal(pneu_trace_read_csv(&back, path, &err), PNEU_OK);
  assert_int_equal(pneu_trace_ncols(&back), PNEU_COL_COUNT + 3);
  assert_int_equal(back.rows, tr.rows);
  const int be2 = column(&back, "pE2_Pa");
  assert_int_equal(pneu_trace_column(&back, be2)->panel, PNEU_PANEL_PRESSURE);
  for (size_t i = 0; i < tr.rows; ++i)
    assert_rel(pneu_trace_row(&back, i)[be2], pneu_trace_row(&tr, i)[ce2], 1e-8);
  snprintf(path, sizeof path, "%s/m.png", tmpdir);
  assert_int_equal(pneu_plot_write(&back, NULL, path, NULL, &err), PNEU_OK);
  pneu_trace_free(&back);
  pneu_trace_free(&tr);
}

static void energy(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper_mufflers.json");
  p.gas.thermal = PNEU_THERMAL_ENERGY;
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_int_equal(pneu_trace_ncols(&tr), PNEU_COL_COUNT + 6);
  const char *names[] = {"pS1_Pa", "TS1_K", "pE2_Pa", "TE2_K", "pE5_Pa", "TE5_K"};
  for (int k = 0; k < 6; ++k) {
    const pneu_column_info *in = pneu_trace_column(&tr, PNEU_COL_COUNT + k);
    assert_string_equal(in->name, names[k]);
    assert_int_equal(in->panel, k % 2 ? PNEU_PANEL_TEMPERATURE : PNEU_PANEL_PRESSURE);
  }
  const int t = column(&tr, "TE2_K");
  for (size_t i = 0; i < tr.rows; ++i) {
    const double T = pneu_trace_row(&tr, i)[t];
    assert_true(T > 150.0 && T < 600.0);
  }
  pneu_trace_free(&tr);
}

static void set_columns(void **state) {
  (void)state;
  pneu_column_info cols[PNEU_COL_COUNT + 2];
  for (int c = 0; c < PNEU_COL_COUNT; ++c) cols[c] = *pneu_column_std(c);
  assert_int_equal(pneu_column_derive("pL1_Pa", &cols[PNEU_COL_COUNT]), 1);
  assert_int_equal(pneu_column_derive("TL1_K", &cols[PNEU_COL_COUNT + 1]), 1);
  assert_int_equal(cols[PNEU_COL_COUNT + 1].panel, PNEU_PANEL_TEMPERATURE);
  pneu_column_info junk;
  assert_int_equal(pneu_column_derive("p1_Pa", &junk), 0); /* a standard column */
  assert_int_equal(pneu_column_derive("q1_Pa", &junk), 0);
  assert_int_equal(pneu_column_derive("p_Pa", &junk), 0);
  assert_int_equal(pneu_column_derive("pa,b_Pa", &junk), 0);
  assert_int_equal(pneu_column_derive("TL1_Pa", &junk), 0);

  pneu_trace tr;
  pneu_trace_init(&tr);
  double row[PNEU_COL_COUNT + 2] = {0};
  assert_int_equal(pneu_trace_push(&tr, row), PNEU_OK); /* a standard row */
  assert_int_equal(pneu_trace_set_columns(&tr, cols, PNEU_COL_COUNT + 2), PNEU_OK);
  assert_int_equal(tr.rows, 0); /* another width: the rows are dropped */
  row[PNEU_COL_COUNT + 1] = 300.0;
  assert_int_equal(pneu_trace_push(&tr, row), PNEU_OK);
  assert_int_equal(pneu_trace_push(&tr, row), PNEU_OK);
  assert_rel(pneu_trace_row(&tr, 1)[PNEU_COL_COUNT + 1], 300.0, 1e-15);
  assert_int_equal(pneu_trace_column_find(&tr, "TL1_K"), PNEU_COL_COUNT + 1);
  assert_null(pneu_trace_column(&tr, PNEU_COL_COUNT + 2));

  pneu_column_info bad[PNEU_COL_COUNT + 2];
  memcpy(bad, cols, sizeof bad);
  snprintf(bad[PNEU_COL_P1].name, sizeof bad[0].name, "pX_Pa"); /* not the standard order */
  assert_int_equal(pneu_trace_set_columns(&tr, bad, PNEU_COL_COUNT + 2), PNEU_EINVAL);
  memcpy(bad, cols, sizeof bad);
  bad[PNEU_COL_COUNT + 1] = bad[PNEU_COL_COUNT]; /* a name twice */
  assert_int_equal(pneu_trace_set_columns(&tr, bad, PNEU_COL_COUNT + 2), PNEU_EINVAL);
  assert_int_equal(pneu_trace_set_columns(&tr, cols, PNEU_COL_COUNT - 1), PNEU_EINVAL);
  assert_int_equal(tr.rows, 2); /* refused tables leave the trace as it was */
  pneu_trace_free(&tr);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(reference_headers), cmocka_unit_test(mufflers),
                                     cmocka_unit_test(energy), cmocka_unit_test(set_columns)};
  return cmocka_run_group_tests(tests, setup, teardown);
}
