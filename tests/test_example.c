/*
 * The documented example parameter file (pneu_params_write_example, `pneudrive params
 * --example`): it must load (the "_key" comments are ignored by the loader), it must set every
 * parameter (it is loaded over a struct whose every value is poisoned), and what it sets must be
 * the defaults exactly (tolerance 0: the "<number> <unit>" strings use the SI unit itself).
 * Each value's comment carries its description, unit, range and source.
 */
#define _POSIX_C_SOURCE 200809L
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pneudrive/pneudrive.h"

static char *example_text(size_t *len) {
  pneu_params d;
  pneu_params_default(&d);
  FILE *f = tmpfile();
  assert_non_null(f);
  pneu_error err;
  assert_int_equal(pneu_params_write_example(&d, f, &err), PNEU_OK);
  long n = ftell(f);
  assert_true(n > 0);
  rewind(f);
  char *buf = malloc((size_t)n + 1);
  assert_non_null(buf);
  assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
  buf[n] = '\0';
  fclose(f);
  *len = (size_t)n;
  return buf;
}

static void test_loads_to_defaults(void **state) {
  (void)state;
  size_t len, count;
  char *text = example_text(&len);
  const pneu_param_info *tab = pneu_param_table(&count);
  pneu_params d, p;
  pneu_params_default(&d);
  /* Poison every value (reals to mid-range, enums to another name, tables moved): a parameter
   * the file does not set keeps its poison and fails the comparison (or the validation). */
  p = d;
  for (size_t i = 0; i < count; ++i) {
    void *f = pneu_param_ptr(&p, &tab[i]);
    if (tab[i].kind == PNEU_PARAM_REAL) {
      *(double *)f = 0.5 * (tab[i].min + tab[i].max) + 1e-3;
    } else if (tab[i].kind == PNEU_PARAM_ENUM) {
      int n = 0;
      while (tab[i].enum_names[n]) ++n;
      *(int *)f = (*(int *)f + 1) % n;
    } else {
      ((pneu_table *)f)->y[0] *= 0.5;
    }
  }
  pneu_error err;
  if (pneu_params_load_string(&p, text, len, "example.json", &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  for (size_t i = 0; i < count; ++i) {
    const void *a = pneu_param_ptr(&p, &tab[i]), *b = pneu_param_ptr(&d, &tab[i]);
    if (tab[i].kind == PNEU_PARAM_REAL) {
      if (*(const double *)a != *(const double *)b) {
        print_error("%s: example %.17g, default %.17g\n", tab[i].key, *(const double *)a,
                    *(const double *)b);
        fail();
      }
    } else if (tab[i].kind == PNEU_PARAM_ENUM) {
      assert_int_equal(*(const int *)a, *(const int *)b);
    } else {
      const pneu_table *ta = a, *tb = b;
      assert_int_equal(ta->n, tb->n);
      for (int k = 0; k < ta->n; ++k) {
        assert_close(ta->x[k], tb->x[k], 0.0);
        assert_close(ta->y[k], tb->y[k], 0.0);
      }
    }
  }
  free(text);
}

/* Every parameter has its comment sibling with description, unit, range and source. */
static void test_documented(void **state) {
  (void)state;
  size_t len, count;
  char *text = example_text(&len);
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i) {
    const char *leaf = strrchr(tab[i].key, '.');
    leaf = leaf ? leaf + 1 : tab[i].key;
    char want[512];
    snprintf(want, sizeof want, "\"_%s\": \"%s |", leaf, tab[i].desc);
    const char *at = strstr(text, want);
    if (!at) {
      print_error("%s: no comment starting %s\n", tab[i].key, want);
      fail();
    }
    const char *eol = strchr(at, '\n');
    assert_non_null(eol);
    char line[2048];
    size_t n = (size_t)(eol - at) < sizeof line - 1 ? (size_t)(eol - at) : sizeof line - 1;
    memcpy(line, at, n);
    line[n] = '\0';
    char src[128];
    snprintf(src, sizeof src, "from: %s", tab[i].source);
    assert_non_null(strstr(line, src));
    if (tab[i].kind == PNEU_PARAM_REAL) {
      assert_non_null(strstr(line, "| unit "));
      assert_non_null(strstr(line, "| range "));
    }
    /* and the value itself right after it */
    snprintf(want, sizeof want, "\"%s\": ", leaf);
    assert_non_null(strstr(eol, want));
  }
  free(text);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_loads_to_defaults),
      cmocka_unit_test(test_documented),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
