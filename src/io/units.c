/*
 * Unit strings: "<number> <unit>" converted to an SI unit with udunits2 (include/pneudrive/io.h).
 *
 * Accepted text:  [space] NUMBER [space] [UNIT] [space] [gauge|abs|absolute] [space]
 *   NUMBER   a decimal number in JSON/C syntax without hex, NaN or infinities ("6", "-1.5e-3")
 *   UNIT     any udunits2 unit convertible to the SI unit asked for by a positive scale and
 *            an offset ("bar", "mm", "degC", "l/min", "N.s/m", "m^2", "m²"; not a reciprocal
 *            such as "Hz" for s, which udunits2 would invert); absent, "" or "1" means
 *            dimensionless (a bare number is taken as SI, never guessed); it must not start
 *            with a number
 *   gauge    only where allowed (absolute pressures): adds p_atm; "abs"/"absolute" is accepted
 *            there as an explicit no-op. A datasheet's gauge unit means the same as "gauge":
 *            "6 barg", "6 bar(g)", "90 psig", "600 kPag" (any "<unit>(g)" and barg, mbarg, psig,
 *            kPag, MPag in any case)
 *
 * The units the examples and the parameter table use (the SI unit itself, mm, bar, g, degC,
 * mm^2, ...) are converted from a compiled table (unit_table below) by the very operation
 * udunits2's converter performs (x·scale, or x + offset, with udunits2's own constants), so a
 * file written in them never reads the XML database (~25 M instructions, a quarter of a whole
 * `run`; docs/performance.md "Fast start"); tests/test_config.c checks every entry against
 * udunits2 bit for bit. Any other unit, and every error, takes the udunits2 path below, so the
 * messages are the same.
 *
 * The udunits2 unit system is read once, when first needed (ut_read_xml(NULL), which honours
 * UDUNITS2_XML_PATH), and cached; every use of udunits (whose parser is not reentrant) holds one mutex, udunits'
 * own stderr messages are silenced while we call it (the caller's handler is restored), and
 * the cache is freed when the library is unloaded or the program exits.
 */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <udunits2.h>

#include "io/units.h"
#include "pneudrive/io.h"

static pthread_mutex_t units_lock = PTHREAD_MUTEX_INITIALIZER;
static ut_system *units_system; /* guarded by units_lock */
static int units_loaded;          /* the XML was read (pneu_units_database_loaded) */

static void units_free_cache(void) {
  pthread_mutex_lock(&units_lock);
  if (units_system) {
    ut_error_message_handler prev = ut_set_error_message_handler(ut_ignore);
    ut_free_system(units_system);
    units_system = NULL;
    ut_set_error_message_handler(prev);
  }
  pthread_mutex_unlock(&units_lock);
}

#if defined(__GNUC__)
/* Runs at exit and on dlclose, unlike atexit(), whose handler would outlive an unloaded library. */
static void units_destructor(void) __attribute__((destructor));
static void units_destructor(void) { units_free_cache(); }
#define PNEU_UNITS_REGISTER_CLEANUP() ((void)0)
#else
static int units_cleanup_registered;
#define PNEU_UNITS_REGISTER_CLEANUP()                                        \
  do {                                                                       \
    if (!units_cleanup_registered) units_cleanup_registered = !atexit(units_free_cache); \
  } while (0)
#endif

/* Caller holds units_lock with ut_ignore installed. */
static ut_system *units_get(void) {
  if (!units_system) {
    units_system = ut_read_xml(NULL);
    units_loaded = 1;
    if (units_system) PNEU_UNITS_REGISTER_CLEANUP();
  }
  return units_system;
}

/* What a quantity of an SI unit is called, for "unit "kg" is not a length". */
static const struct {
  const char *unit, *what;
} dimension_names[] = {
    {"m", "a length"},
    {"m^2", "an area"},
    {"m^3", "a volume"},
    {"s", "a time"},
    {"kg", "a mass"},
    {"K", "a temperature"},
    {"Pa", "a pressure"},
    {"N", "a force"},
    {"m/s", "a speed"},
    {"m/s^2", "an acceleration"},
    {"N/m", "a stiffness"},
    {"N.s/m", "a damping coefficient"},
    {"kg/s", "a mass flow"},
    {"m^3/s", "a volume flow"},
    {"J/(kg.K)", "a specific gas constant"},
    {"m^3/(s.Pa)", "a sonic conductance"},
    {"1", "dimensionless"},
};

static const char *dimension_of(ut_system *sys, const ut_unit *si) {
  for (size_t i = 0; i < sizeof dimension_names / sizeof dimension_names[0]; ++i) {
    ut_unit *u = ut_parse(sys, dimension_names[i].unit, UT_ASCII);
    int same = u && ut_are_convertible(u, si);
    if (u) ut_free(u);
    if (same) return dimension_names[i].what;
  }
  return NULL;
}

/*
 * 1 if `from` converts to `to` by a positive scale and an offset, x -> a x + b with a > 0, and
 * their quotient is dimensionless. udunits2 calls reciprocal units convertible too (kg^-1 to kg,
 * Hz to s, s/m to m/s, by x -> 1/x); those are refused, never inverted silently. Caller holds
 * units_lock.
 */
static int same_direction(const ut_unit *from, const ut_unit *to) {
  ut_unit *q = ut_divide(from, to);
  int dimensionless = q && ut_is_dimensionless(q);
  if (q) ut_free(q);
  if (!dimensionless) return 0;
  cv_converter *cv = ut_get_converter((ut_unit *)from, (ut_unit *)to);
  if (!cv) return 0;
  double y1 = cv_convert_double(cv, 1), y2 = cv_convert_double(cv, 2), y3 = cv_convert_double(cv, 3);
  cv_free(cv);
  double a = y2 - y1;
  return isfinite(y1) && isfinite(y3) && a > 0 && fabs((y3 - y2) - a) <= 1e-9 * a;
}

/*
 * The compiled units: text -> SI unit by x·scale (offset 0) or x + offset (scale 1). The scales
 * are udunits2's own doubles (cm^3 is 0.01³ = 1.0000000000000002e-06 there, l 1e-3 m³ as
 * 0.0010000000000000002), written in hexadecimal so that they are exact.
 */
typedef struct unit_entry {
  const char *text, *si;
  double scale, offset;
} unit_entry;

static const unit_entry unit_table[] = {
    {"mm", "m", 0x1.0624dd2f1a9fcp-10, 0},     /* 0.001 */
    {"cm", "m", 0x1.47ae147ae147bp-7, 0},      /* 0.01 */
    {"um", "m", 0x1.0c6f7a0b5ed8dp-20, 0},     /* 1e-06 */
    {"\u00b5m", "m", 0x1.0c6f7a0b5ed8dp-20, 0}, /* µm */
    {"km", "m", 1000, 0},
    {"bar", "Pa", 100000, 0},
    {"mbar", "Pa", 100, 0},
    {"hPa", "Pa", 100, 0},
    {"kPa", "Pa", 1000, 0},
    {"MPa", "Pa", 1000000, 0},
    {"g", "kg", 0x1.0624dd2f1a9fcp-10, 0},
    {"degC", "K", 1, 273.15},
    {"mm^2", "m^2", 0x1.0c6f7a0b5ed8dp-20, 0},
    {"mm\u00b2", "m^2", 0x1.0c6f7a0b5ed8dp-20, 0}, /* mm² */
    {"cm^2", "m^2", 0x1.a36e2eb1c432dp-14, 0},       /* 0.0001 */
    {"mm^3", "m^3", 0x1.12e0be826d695p-30, 0},       /* 1e-09 */
    {"cm^3", "m^3", 0x1.0c6f7a0b5ed8ep-20, 0},       /* 1.0000000000000002e-06 */
    {"l", "m^3", 0x1.0624dd2f1a9fdp-10, 0},          /* 0.0010000000000000002 */
    {"L", "m^3", 0x1.0624dd2f1a9fdp-10, 0},
    {"ms", "s", 0x1.0624dd2f1a9fcp-10, 0},
    {"min", "s", 60, 0},
    {"kN", "N", 1000, 0},
    {"N/mm", "N/m", 1000, 0},
    {"mm/s", "m/s", 0x1.0624dd2f1a9fcp-10, 0},
    {"g/s", "kg/s", 0x1.0624dd2f1a9fcp-10, 0},
    {"%", "1", 0x1.47ae147ae147bp-7, 0},
};

/* 1 and *out if `unit` converts to `si` by the compiled table (or is `si` itself). */
static int table_convert(const char *unit, const char *si, double value, double *out) {
  if (strcmp(unit, si) == 0) { /* udunits2's converter is the identity */
    *out = value;
    return 1;
  }
  for (size_t i = 0; i < sizeof unit_table / sizeof unit_table[0]; ++i)
    if (strcmp(unit_table[i].text, unit) == 0 && strcmp(unit_table[i].si, si) == 0) {
      *out = unit_table[i].offset != 0 ? value + unit_table[i].offset : value * unit_table[i].scale;
      return 1;
    }
  return 0;
}

int pneu_units_database_loaded(void) {
  pthread_mutex_lock(&units_lock);
  const int loaded = units_loaded;
  pthread_mutex_unlock(&units_lock);
  return loaded;
}

size_t pneu_units_table_size(void) { return sizeof unit_table / sizeof unit_table[0]; }

const char *pneu_units_table_entry(size_t i, const char **si) {
  if (i >= sizeof unit_table / sizeof unit_table[0]) return NULL;
  if (si) *si = unit_table[i].si;
  return unit_table[i].text;
}

int pneu_units_table_convert(const char *unit, const char *si, double value, double *out) {
  return table_convert(unit, si, value, out);
}

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

/* Length of a decimal number at s (sign, digits, fraction, exponent), 0 if none. */
static size_t number_span(const char *s) {
  size_t i = 0, digits = 0;
  if (s[i] == '+' || s[i] == '-') ++i;
  while (isdigit((unsigned char)s[i])) ++i, ++digits;
  if (s[i] == '.') {
    ++i;
    while (isdigit((unsigned char)s[i])) ++i, ++digits;
  }
  if (!digits) return 0;
  if (s[i] == 'e' || s[i] == 'E') {
    size_t j = i + 1, ed = 0;
    if (s[j] == '+' || s[j] == '-') ++j;
    while (isdigit((unsigned char)s[j])) ++j, ++ed;
    if (ed) i = j;
  }
  return i;
}

static int starts_with_word_ci(const char *s, const char *w) {
  size_t n = strlen(w);
  for (size_t i = 0; i < n; ++i)
    if (tolower((unsigned char)s[i]) != w[i]) return 0;
  return !isalpha((unsigned char)s[n]);
}

/* Strip a trailing whitespace-separated word w (case-insensitive) from [b, *e); 1 if found. */
static int strip_suffix_word(const char *b, const char **e, const char *w) {
  size_t n = strlen(w);
  const char *end = *e;
  if ((size_t)(end - b) < n) return 0;
  const char *s = end - n;
  for (size_t i = 0; i < n; ++i)
    if (tolower((unsigned char)s[i]) != w[i]) return 0;
  if (s > b && !is_space(s[-1])) return 0;
  while (s > b && is_space(s[-1])) --s;
  *e = s;
  return 1;
}

/*
 * A datasheet's gauge pressure unit: "barg", "mbarg", "psig", "kPag", "MPag" (any case) or any
 * "<unit>(g)" such as "bar(g)": 1 with *len cut to the unit without its gauge mark.
 */
static int gauge_marked(const char *unit, size_t *len) {
  static const char *const marked[] = {"barg", "mbarg", "psig", "kpag", "mpag"};
  size_t n = *len;
  if (n > 3 && strcmp(unit + n - 3, "(g)") == 0) {
    *len = n - 3;
    return 1;
  }
  for (size_t i = 0; i < sizeof marked / sizeof marked[0]; ++i) {
    if (strlen(marked[i]) != n) continue;
    size_t k = 0;
    while (k < n && tolower((unsigned char)unit[k]) == marked[i][k]) ++k;
    if (k == n) {
      *len = n - 1;
      return 1;
    }
  }
  return 0;
}

static pneu_status convert(const char *text, const char *si_unit, int gauge_ok, int as_gauge,
                           double p_atm, double *out, pneu_error *err) {
  if (!text || !out) return pneu_error_set(err, PNEU_EINVAL, "no text or no output to convert");
  if (!si_unit || !*si_unit) si_unit = "1";

  const char *s = text;
  while (is_space(*s)) ++s;
  const char *end = s + strlen(s);
  while (end > s && is_space(end[-1])) --end;
  if (s == end)
    return pneu_error_set(err, PNEU_EPARSE, "empty value; expected a number or \"<number> <unit>\"");

  /* The number. */
  {
    const char *q = s + (*s == '+' || *s == '-');
    if (starts_with_word_ci(q, "nan") || starts_with_word_ci(q, "inf") ||
        starts_with_word_ci(q, "infinity"))
      return pneu_error_set(err, PNEU_ERANGE, "\"%.*s\" is not a finite number", (int)(end - s), s);
  }
  size_t nlen = number_span(s);
  if (nlen == 0)
    return pneu_error_set(err, PNEU_EPARSE,
                          "\"%.*s\" does not start with a number; expected \"<number> <unit>\", "
                          "e.g. \"40 mm\"",
                          (int)(end - s), s);
  char numbuf[128];
  if (nlen >= sizeof numbuf)
    return pneu_error_set(err, PNEU_EPARSE, "number \"%.40s...\" is too long", s);
  memcpy(numbuf, s, nlen);
  numbuf[nlen] = '\0';
  double value = strtod(numbuf, NULL);
  if (!isfinite(value)) return pneu_error_set(err, PNEU_ERANGE, "%s overflows a double", numbuf);

  /* "gauge" / "abs" suffix. */
  const char *u = s + nlen;
  while (u < end && is_space(*u)) ++u;
  int gauge = 0, explicit_abs = 0;
  const char *uend = end;
  if (strip_suffix_word(u, &uend, "gauge")) {
    if (!gauge_ok)
      return pneu_error_set(err, PNEU_EUNIT,
                            "\"gauge\" is not allowed here (only for absolute pressures)");
    gauge = 1;
  } else if (strip_suffix_word(u, &uend, "absolute") || strip_suffix_word(u, &uend, "abs")) {
    explicit_abs = 1;
    if (!gauge_ok)
      return pneu_error_set(err, PNEU_EUNIT,
                            "\"abs\" is not allowed here (only for absolute pressures)");
  }
  if (gauge && uend == u)
    return pneu_error_set(err, PNEU_EUNIT, "\"gauge\" needs a pressure unit, e.g. \"5 bar gauge\"");

  char unitbuf[256];
  size_t ulen = (size_t)(uend - u);
  if (ulen >= sizeof unitbuf) return pneu_error_set(err, PNEU_EUNIT, "unit \"%.40s...\" is too long", u);
  memcpy(unitbuf, u, ulen);
  unitbuf[ulen] = '\0';
  if (!gauge && !explicit_abs && gauge_marked(unitbuf, &ulen)) {
    if (!gauge_ok)
      return pneu_error_set(err, PNEU_EUNIT,
                            "\"%s\" is a gauge pressure, not allowed here (only for absolute "
                            "pressures)", unitbuf);
    if (ulen < sizeof unitbuf) unitbuf[ulen] = '\0'; /* (gauge_marked only shortens it) */
    gauge = 1;
  }
  /* sim.pressure_reference = gauge: a pressure without its own gauge/absolute mark is gauge. */
  if (gauge_ok && as_gauge && !explicit_abs) gauge = 1;
  if (ulen == 0 && gauge && as_gauge) { /* a bare number in Pa gauge */
    *out = value + p_atm;
    pneu_error_clear(err);
    return PNEU_OK;
  }
  if (ulen == 0 && !gauge) {
    /* A bare number: SI, whatever the unit. */
    *out = value;
    pneu_error_clear(err);
    return PNEU_OK;
  }
  if ((isdigit((unsigned char)unitbuf[0]) || unitbuf[0] == '.' || unitbuf[0] == '+' ||
       unitbuf[0] == '-') &&
      strcmp(unitbuf, "1") != 0)
    return pneu_error_set(err, PNEU_EUNIT, "unit \"%s\" must not start with a number", unitbuf);

  /* The compiled units (not "gauge" of a non-pressure: udunits2's path says why not). */
  double fast;
  if ((!gauge || strcmp(si_unit, "Pa") == 0) && table_convert(unitbuf, si_unit, value, &fast)) {
    if (gauge) fast += p_atm;
    if (!isfinite(fast))
      return pneu_error_set(err, PNEU_ERANGE, "\"%.*s\" overflows a double in %s", (int)(end - s),
                            s, si_unit);
    *out = fast;
    pneu_error_clear(err);
    return PNEU_OK;
  }

  pneu_status st = PNEU_OK;
  pthread_mutex_lock(&units_lock);
  ut_error_message_handler prev = ut_set_error_message_handler(ut_ignore);
  ut_system *sys = units_get();
  ut_unit *from = NULL, *to = NULL;
  cv_converter *cv = NULL;
  if (!sys) {
    st = pneu_error_set(err, PNEU_EIO,
                        "cannot read the udunits2 unit database (check UDUNITS2_XML_PATH)");
    goto done;
  }
  to = ut_parse(sys, si_unit, UT_UTF8);
  if (!to) {
    st = pneu_error_set(err, PNEU_EINVAL, "internal: SI unit \"%s\" is unknown to udunits2", si_unit);
    goto done;
  }
  from = ut_parse(sys, unitbuf, UT_UTF8);
  if (!from) {
    st = pneu_error_set(err, PNEU_EUNIT, "unit \"%s\" is not a known unit; expected a unit convertible to %s",
                        unitbuf, si_unit);
    goto done;
  }
  if (!ut_are_convertible(from, to)) {
    const char *what = dimension_of(sys, to);
    if (what && strcmp(what, "dimensionless") == 0)
      st = pneu_error_set(err, PNEU_EUNIT,
                          "unit \"%s\" is not dimensionless; give a plain number or a unit "
                          "convertible to 1 (e.g. \"%%\")",
                          unitbuf);
    else if (what)
      st = pneu_error_set(err, PNEU_EUNIT, "unit \"%s\" is not %s; expected a unit convertible to %s",
                          unitbuf, what, si_unit);
    else
      st = pneu_error_set(err, PNEU_EUNIT, "unit \"%s\" is not convertible to %s", unitbuf, si_unit);
    goto done;
  }
  if (!same_direction(from, to)) {
    const char *what = dimension_of(sys, to);
    st = pneu_error_set(err, PNEU_EUNIT,
                        "unit \"%s\" is the reciprocal of %s%s%s%s; expected a unit convertible to %s",
                        unitbuf, si_unit, what ? " (" : "", what ? what : "", what ? ")" : "",
                        si_unit);
    goto done;
  }
  if (gauge) {
    ut_unit *pa = ut_parse(sys, "Pa", UT_ASCII);
    int is_pressure = pa && ut_are_convertible(to, pa);
    if (pa) ut_free(pa);
    if (!is_pressure) {
      st = pneu_error_set(err, PNEU_EUNIT, "\"gauge\" is only allowed for pressures");
      goto done;
    }
  }
  cv = ut_get_converter(from, to);
  if (!cv) {
    st = pneu_error_set(err, PNEU_EUNIT, "cannot convert unit \"%s\" to %s", unitbuf, si_unit);
    goto done;
  }
  value = cv_convert_double(cv, value);
  if (gauge) value += p_atm;
  if (!isfinite(value)) {
    st = pneu_error_set(err, PNEU_ERANGE, "\"%.*s\" overflows a double in %s", (int)(end - s), s,
                        si_unit);
    goto done;
  }
  *out = value;
done:
  if (cv) cv_free(cv);
  if (from) ut_free(from);
  if (to) ut_free(to);
  ut_set_error_message_handler(prev);
  pthread_mutex_unlock(&units_lock);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}

pneu_status pneu_units_convert(const char *text, const char *si_unit, int gauge_ok,
                               double p_atm, double *out, pneu_error *err) {
  return pneu_units_convert_as(text, si_unit, gauge_ok, 0, p_atm, out, err);
}

pneu_status pneu_units_convert_as(const char *text, const char *si_unit, int gauge_ok,
                                  int as_gauge, double p_atm, double *out, pneu_error *err) {
  pneu_status st = convert(text, si_unit, gauge_ok, as_gauge, p_atm, out, err);
  if (st != PNEU_OK && err) { /* messages quote the text: keep them one printable line */
    char quoted[PNEU_ERROR_MAX];
    pneu_text_escape(err->message, strlen(err->message), quoted, sizeof quoted);
    memcpy(err->message, quoted, sizeof quoted);
  }
  return st;
}

int pneu_units_map(const char *text, const char *si_unit, int gauge_ok, int as_gauge,
                   double p_atm, double *a, double *b, char *shown, size_t size) {
  if (!text) return 0;
  const char *s = text;
  while (is_space(*s)) ++s;
  s += number_span(s);
  while (is_space(*s)) ++s;
  size_t n = strlen(s);
  while (n > 0 && is_space(s[n - 1])) --n;
  char one[300], zero[300];
  if (n == 0 || n >= 256) return 0;
  snprintf(one, sizeof one, "1 %.*s", (int)n, s);
  snprintf(zero, sizeof zero, "0 %.*s", (int)n, s);
  double v1, v0;
  pneu_error e;
  if (convert(one, si_unit, gauge_ok, as_gauge, p_atm, &v1, &e) != PNEU_OK ||
      convert(zero, si_unit, gauge_ok, as_gauge, p_atm, &v0, &e) != PNEU_OK || !(v1 != v0))
    return 0;
  *a = v1 - v0;
  *b = v0;
  pneu_text_escape(s, n, shown, size);
  return 1;
}
