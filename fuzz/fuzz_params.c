/*
 * Fuzz target: the parameter loader (src/io/config_*.c), unit strings (src/io/units.c) and
 * --set overrides.
 *
 * Input: a JSON parameter file, optionally followed by a line "--set" and then one override
 * "key.path=value" per line (at most MAX_SETS), e.g.
 *     {"cylinder": {"bore": "40 mm"}}
 *     --set
 *     control.x_slow=300 mm
 *     valve.nozzle1_area=[[0, 1e-6], [0.3, 2e-8]]
 * Each override's value text is also converted on its own with pneu_units_convert into an SI
 * unit picked from the line.
 *
 * Properties checked (beyond "no crash, no sanitizer report"):
 *   - every failure has a non-empty one-line message (no control characters) that fits its
 *     buffer, starts with the file name (file) or "--set" (override), and err.code == status;
 *   - a failed load or override leaves the parameters exactly as they were (all-or-nothing);
 *   - a successful load returns parameters that pass pneu_params_validate;
 *   - a successful conversion gives a finite number;
 *   - valid parameters survive the round trips pneu_params_write_json -> load and
 *     pneu_params_write_example (unit strings, comment keys) -> load unchanged (every real
 *     exactly, every enum and table point).
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <string.h>

#include "fuzz.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"
#include "pneudrive/params.h"

#define NAME "fuzz.json"
#define SEPARATOR "\n--set\n"
#define MAX_SETS 32

static void check_message(pneu_status st, const pneu_error *err, const char *prefix) {
  if (st == PNEU_OK) return;
  size_t n = strnlen(err->message, sizeof err->message);
  FUZZ_CHECK(n < sizeof err->message, "message not terminated");
  FUZZ_CHECK(n > 0, "empty message for status %d", (int)st);
  FUZZ_CHECK(err->code == st, "err.code %d != status %d: %s", (int)err->code, (int)st,
             err->message);
  for (size_t i = 0; i < n; ++i)
    FUZZ_CHECK((unsigned char)err->message[i] >= 0x20 && err->message[i] != 0x7f,
               "control character 0x%02x at %zu in: %s", (unsigned char)err->message[i], i,
               err->message);
  if (prefix)
    FUZZ_CHECK(strncmp(err->message, prefix, strlen(prefix)) == 0, "message lacks \"%s\": %s",
               prefix, err->message);
}

static void check_equal(const pneu_params *a, const pneu_params *b, const char *what) {
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i) {
    const void *fa = (const char *)a + tab[i].offset, *fb = (const char *)b + tab[i].offset;
    if (tab[i].kind == PNEU_PARAM_REAL) {
      double x = *(const double *)fa, y = *(const double *)fb;
      FUZZ_CHECK(x == y, "%s: %s: %.17g != %.17g", what, tab[i].key, x, y);
    } else if (tab[i].kind == PNEU_PARAM_ENUM) {
      FUZZ_CHECK(*(const int *)fa == *(const int *)fb, "%s: %s: %d != %d", what, tab[i].key,
                 *(const int *)fa, *(const int *)fb);
    } else {
      const pneu_table *ta = fa, *tb = fb;
      FUZZ_CHECK(ta->n == tb->n, "%s: %s: %d != %d points", what, tab[i].key, ta->n, tb->n);
      for (int k = 0; k < ta->n && k < PNEU_TABLE_MAX; ++k)
        FUZZ_CHECK(ta->x[k] == tb->x[k] && ta->y[k] == tb->y[k], "%s: %s: point %d differs",
                   what, tab[i].key, k + 1);
    }
  }
}

/* Write valid parameters (as plain JSON, or as the documented example file with "<number>
 * <unit>" strings) and load them back over the defaults: nothing may change. */
static void round_trip(const pneu_params *p, int example) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return;
  pneu_error err;
  pneu_status st = example ? pneu_params_write_example(p, f, &err)
                           : pneu_params_write_json(p, f, &err);
  fclose(f);
  const char *what = example ? "write_example" : "write_json";
  FUZZ_CHECK(st == PNEU_OK, "%s of valid parameters failed: %s", what, err.message);
  pneu_params q;
  pneu_params_default(&q);
  st = pneu_params_load_string(&q, text, len, "roundtrip.json", &err);
  FUZZ_CHECK(st == PNEU_OK, "%s: written parameters do not load back: %s\n%s", what, err.message,
             text);
  check_equal(p, &q, what);
  free(text);
}

/* Convert the value part of an override on its own, into an SI unit chosen by the line. */
static void convert_alone(const char *line) {
  static const char *const si[] = {"m", "Pa", "kg", "K", "s", "N.s/m", "m^2", "m^3/(s.Pa)",
                                   "1", "J/(kg.K)", "N/m", "m^3"};
  const char *eq = strchr(line, '=');
  const char *value = eq ? eq + 1 : line;
  size_t h = strlen(line);
  double out = 0;
  pneu_error err;
  pneu_status st = pneu_units_convert(value, si[h % (sizeof si / sizeof si[0])], (int)(h & 1),
                                      101325.0, &out, &err);
  check_message(st, &err, NULL);
  if (st == PNEU_OK) FUZZ_CHECK(isfinite(out), "converted \"%s\" to %g", value, out);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *text = (const char *)data;
  size_t json_len = size;
  const char *sets = NULL;
  size_t sets_len = 0;
  const size_t sep_len = strlen(SEPARATOR);
  for (size_t i = 0; i + sep_len <= size; ++i) {
    if (memcmp(text + i, SEPARATOR, sep_len) == 0) {
      json_len = i;
      sets = text + i + sep_len;
      sets_len = size - i - sep_len;
      break;
    }
  }

  pneu_params p, before;
  pneu_error err;
  pneu_params_default(&p);
  before = p;
  pneu_status st = pneu_params_load_string(&p, size ? text : NULL, json_len, NAME, &err);
  check_message(st, &err, NAME);
  if (st != PNEU_OK) {
    FUZZ_CHECK(memcmp(&p, &before, sizeof p) == 0, "failed load changed the parameters: %s",
               err.message);
    pneu_params_default(&p); /* go on with the overrides over the defaults */
  } else {
    pneu_error verr;
    FUZZ_CHECK(pneu_params_validate(&p, &verr) == PNEU_OK,
               "loaded parameters do not validate: %s", verr.message);
  }

  int nsets = 0;
  while (sets && sets_len > 0 && nsets < MAX_SETS) {
    const char *nl = memchr(sets, '\n', sets_len);
    size_t l = nl ? (size_t)(nl - sets) : sets_len;
    char *line = malloc(l + 1);
    if (!line) break;
    memcpy(line, sets, l);
    line[l] = '\0';
    before = p;
    st = pneu_params_set(&p, line, &err);
    check_message(st, &err, "--set");
    if (st != PNEU_OK)
      FUZZ_CHECK(memcmp(&p, &before, sizeof p) == 0, "failed --set changed the parameters: %s",
                 err.message);
    convert_alone(line);
    free(line);
    ++nsets;
    if (!nl) break;
    sets_len -= l + 1;
    sets = nl + 1;
  }

  st = pneu_params_validate(&p, &err);
  check_message(st, &err, NULL);
  if (st == PNEU_OK) {
    round_trip(&p, 0);
    /* The example file costs ~150 unit conversions: one input in 8 (by content, so that a
     * failure reproduces), and always in the replay of the committed corpus. */
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
    if (h % 8 == 0 || !PNEU_FUZZING) round_trip(&p, 1);
  }
  return 0;
}
