/*
 * pneudrive fmu: the drive as a Functional Mock-up Unit (FMI 3.0 or 2.0; Model Exchange,
 * Co-Simulation or both). The FMU is a zip (libzip) of
 *   modelDescription.xml               the variables of the model (pneudrive/model.h): value
 *                                      references, causality, variability, units in
 *                                      UnitDefinitions, descriptions from the parameter table
 *   binaries/<platform>/<id>.so        the FMU module (pneudrive_fmu.so, built beside this
 *                                      program, or installed in LIBDIR/pneudrive/); the
 *                                      platform folder is the version's: FMI 3.0 x86_64-linux
 *                                      (section 2.5.1.1), FMI 2.0 linux64 (section 2.3)
 *   resources/params.json              the parameter set in SI numbers (the FMU reads it
 *                                      through the resource location: no unit database needed)
 *   resources/<CONFIG's name>          the file it was made from, for reference
 *   documentation/index.html           the variables, generated
 * See docs/fmu.md. The zip is built in memory and written atomically.
 */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zip.h>

#include "cli.h"
#include "pneudrive/model.h"
#include "pneudrive/output.h"

#ifndef PNEU_FMU_INSTALL_DIR
#define PNEU_FMU_INSTALL_DIR "/usr/local/lib/pneudrive"
#endif
#define FMU_MODULE "pneudrive_fmu.so"

static const char fmu_help[] =
    "usage: pneudrive fmu CONFIG -o DRIVE.fmu [--fmi 3|2] [--interface me|cs|both]\n"
    "                     [--name IDENTIFIER] [--set KEY=VALUE]... [-q]\n"
    "\n"
    "Export the drive CONFIG describes as a Functional Mock-up Unit for Simulink, Dymola,\n"
    "OpenModelica, FMPy and other FMI importers: modelDescription.xml, the binary for\n"
    "64-bit Linux (binaries/x86_64-linux/ in FMI 3.0, binaries/linux64/ in FMI 2.0), the\n"
    "parameters in SI in resources/params.json (and CONFIG itself) and documentation/index.html.\n"
    "Model Exchange exposes the continuous states, their derivatives and one event indicator\n"
    "per switch; Co-Simulation integrates with CVODE inside doStep.\n"
    "Parameters are variables (tunable where the model allows), the external force and the\n"
    "valve commands are inputs, the trace columns are outputs (docs/fmu.md).\n"
    "\n"
    "options:\n"
    "  -o, --output FILE    the FMU (required)\n"
    "  --fmi 3|2            FMI version (default 3)\n"
    "  --interface me|cs|both  interfaces declared (default both)\n"
    "  --name IDENTIFIER    model identifier, the binary's name (default: from FILE)\n"
    "  --set KEY=VALUE      override a parameter of CONFIG first (repeatable)\n"
    "  -q, --quiet          no \"wrote ...\" line\n"
    "  -h, --help           this help\n"
    "\n"
    "exit status: 0 success, 1 input or output error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive fmu examples/paper.json -o paper.fmu\n";

typedef struct fmu_opts {
  const char *fmi, *iface, *name;
} fmu_opts;

static int fmu_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  fmu_opts *o = c->user;
  if (cli_str_opt(argc, argv, i, "--fmi", &o->fmi, missing) ||
      cli_str_opt(argc, argv, i, "--interface", &o->iface, missing) ||
      cli_str_opt(argc, argv, i, "--name", &o->name, missing))
    return CLI_OK;
  return CLI_NEXT;
}

/* ---- a growing text buffer ----------------------------------------------------------------- */

typedef struct buf {
  char *s;
  size_t n, cap;
  int oom;
} buf;

static void bput(buf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
#include <stdarg.h>
static void bput(buf *b, const char *fmt, ...) {
  if (b->oom) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    const int k = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? b->cap - b->n : 0, fmt, ap);
    va_end(ap);
    if (k < 0) {
      b->oom = 1;
      return;
    }
    if (b->s && b->n + (size_t)k < b->cap) {
      b->n += (size_t)k;
      return;
    }
    size_t cap = b->cap ? b->cap * 2 : 65536;
    while (cap < b->n + (size_t)k + 1) cap *= 2;
    char *s = realloc(b->s, cap);
    if (!s) {
      b->oom = 1;
      return;
    }
    b->s = s;
    b->cap = cap;
  }
}

/* XML text with &, <, >, " escaped and control characters dropped. */
static void bxml(buf *b, const char *s) {
  for (const unsigned char *c = (const unsigned char *)s; c && *c; ++c) {
    switch (*c) {
      case '&': bput(b, "&amp;"); break;
      case '<': bput(b, "&lt;"); break;
      case '>': bput(b, "&gt;"); break;
      case '"': bput(b, "&quot;"); break;
      default:
        if (*c >= 0x20) bput(b, "%c", *c);
    }
  }
}

/* ---- units: SI base exponents (kg m s A K mol cd) of the table's unit strings --------------- */

enum { B_KG, B_M, B_S, B_A, B_K, B_MOL, B_CD, NBASE };

static int symbol_dims(const char *sym, size_t len, int e[NBASE]) {
  static const struct {
    const char *sym;
    int e[NBASE];
  } syms[] = {
      {"kg", {1, 0, 0, 0, 0, 0, 0}},  {"m", {0, 1, 0, 0, 0, 0, 0}},
      {"s", {0, 0, 1, 0, 0, 0, 0}},   {"A", {0, 0, 0, 1, 0, 0, 0}},
      {"K", {0, 0, 0, 0, 1, 0, 0}},   {"mol", {0, 0, 0, 0, 0, 1, 0}},
      {"N", {1, 1, -2, 0, 0, 0, 0}},  {"Pa", {1, -1, -2, 0, 0, 0, 0}},
      {"J", {1, 2, -2, 0, 0, 0, 0}},  {"W", {1, 2, -3, 0, 0, 0, 0}},
      {"Hz", {0, 0, -1, 0, 0, 0, 0}},
  };
  for (size_t i = 0; i < sizeof syms / sizeof syms[0]; ++i)
    if (strlen(syms[i].sym) == len && strncmp(syms[i].sym, sym, len) == 0) {
      memcpy(e, syms[i].e, sizeof syms[i].e);
      return 0;
    }
  return -1;
}

/* "N.s/m", "m^3/(s.Pa)", "J/(kg.K)", "m/s^2": products ('.'), one quotient ('/'), a
 * parenthesised denominator, integer powers. */
static int unit_dims(const char *u, int e[NBASE]) {
  memset(e, 0, sizeof(int) * NBASE);
  int sign = 1, depth = 0;
  for (const char *p = u; *p;) {
    if (*p == '.' || *p == ' ') {
      ++p;
      continue;
    }
    if (*p == '/') {
      sign = -1;
      ++p;
      continue;
    }
    if (*p == '(') {
      ++depth;
      ++p;
      continue;
    }
    if (*p == ')') {
      if (--depth < 0) return -1;
      ++p;
      if (!depth) sign = -1; /* still in the denominator until the end */
      continue;
    }
    const char *s = p;
    while (isalpha((unsigned char)*p)) ++p;
    if (p == s) return -1;
    int d[NBASE], pw = 1;
    if (symbol_dims(s, (size_t)(p - s), d)) return -1;
    if (*p == '^') {
      char *end;
      pw = (int)strtol(p + 1, &end, 10);
      if (end == p + 1) return -1;
      p = end;
    }
    for (int i = 0; i < NBASE; ++i) e[i] += sign * pw * d[i];
  }
  return depth ? -1 : 0;
}

/* ---- modelDescription.xml ----------------------------------------------------------------- */

typedef struct export_ctx {
  const pneu_model *m;
  const pneu_params *p;
  int fmi; /* 2 or 3 */
  int me, cs;
  char id[64];
  char token[64];
  const char *config_name;
} export_ctx;

static const char *causality_name(pneu_var_causality c) {
  static const char *n[] = {"parameter", "input", "output", "local", "independent"};
  return n[c];
}
static const char *variability_name(pneu_var_variability v) {
  static const char *n[] = {"constant", "fixed", "tunable", "discrete", "continuous"};
  return n[v];
}

/* initial: exact for what has a start value, calculated for the rest (none for independent) */
static const char *initial_of(const pneu_model_var *v) {
  if (v->causality == PNEU_CAUS_INDEPENDENT || v->causality == PNEU_CAUS_INPUT) return NULL;
  return v->has_start ? "exact" : "calculated";
}

static void num(buf *b, double x) {
  char s[40];
  snprintf(s, sizeof s, "%.17g", x);
  if (strtod(s, NULL) == x) snprintf(s, sizeof s, "%.15g", x);
  if (strtod(s, NULL) != x) snprintf(s, sizeof s, "%.17g", x);
  bput(b, "%s", s);
}

/* min and max of a parameter or of the input F_ext: the parameter table's range (inclusive in
 * FMI; an open end of the table's range, such as cylinder.bore's (0, 1] m, is refused by the
 * FMU's set as by the parser, with the range in the message). */
static void range_attr(buf *b, const pneu_model *m, const pneu_model_var *v) {
  const pneu_param_info *in = NULL;
  if (v->type != PNEU_VAR_FLOAT64) return;
  if (v->kind == PNEU_VARK_PARAM) {
    in = pneu_model_var_param(m, v);
  } else if (v->kind == PNEU_VARK_INPUT && v->index == PNEU_INPUT_F_EXT) {
    in = pneu_param_find("carriage.F_ext");
  }
  if (!in || in->kind != PNEU_PARAM_REAL) return;
  bput(b, " min=\"");
  num(b, in->min);
  bput(b, "\" max=\"");
  num(b, in->max);
  bput(b, "\"");
}

static void start_attr(buf *b, const pneu_model_var *v) {
  if (!v->has_start) return;
  bput(b, " start=\"");
  if (v->type == PNEU_VAR_BOOLEAN)
    bput(b, "%s", v->start != 0 ? "true" : "false");
  else if (v->type == PNEU_VAR_INT32)
    bput(b, "%d", (int)v->start);
  else
    num(b, v->start);
  bput(b, "\"");
}

static int in_fmi(const export_ctx *x, const pneu_model_var *v) {
  return x->fmi == 3 || v->kind != PNEU_VARK_INDICATOR; /* FMI 2: indicators are no variables */
}

static void units_section(buf *b, const export_ctx *x) {
  const char *seen[128];
  int nseen = 0;
  bput(b, "  <UnitDefinitions>\n");
  for (int i = 0; i < pneu_model_var_count(x->m); ++i) {
    const pneu_model_var *v = pneu_model_var_at(x->m, i);
    if (!in_fmi(x, v) || v->type != PNEU_VAR_FLOAT64 || !*v->unit) continue;
    int dup = 0;
    for (int k = 0; k < nseen && !dup; ++k) dup = strcmp(seen[k], v->unit) == 0;
    if (dup || nseen >= 128) continue;
    seen[nseen++] = v->unit;
    int e[NBASE];
    static const char *base[NBASE] = {"kg", "m", "s", "A", "K", "mol", "cd"};
    bput(b, "    <Unit name=\"");
    bxml(b, v->unit);
    bput(b, "\">");
    if (unit_dims(v->unit, e) == 0) {
      bput(b, "<BaseUnit");
      for (int k = 0; k < NBASE; ++k)
        if (e[k]) bput(b, " %s=\"%d\"", base[k], e[k]);
      bput(b, "/>");
    }
    bput(b, "</Unit>\n");
  }
  bput(b, "  </UnitDefinitions>\n");
}

static void common_head(buf *b, const export_ctx *x) {
  bput(b, "  <LogCategories>\n"
          "    <Category name=\"logEvents\" description=\"every mode switch of an event update: "
          "PLC commands, stick/slip, end stops, brake, spools, check valves\"/>\n"
          "    <Category name=\"logStatusError\" description=\"errors: misuse of the API, "
          "refused parameters, solver failures\"/>\n"
          "    <Category name=\"logCalls\" description=\"instantiation and termination\"/>\n"
          "  </LogCategories>\n");
  bput(b, "  <DefaultExperiment startTime=\"0\" stopTime=\"");
  num(b, x->p->sim.t_end);
  bput(b, "\" tolerance=\"");
  num(b, x->p->sim.rtol);
  bput(b, "\" stepSize=\"0.001\"/>\n");
}

/* The root element's attributes both versions have: fmiVersion, the name, the token (token_attr:
 * FMI 3.0 instantiationToken, FMI 2.0 guid), the description, the tool, the naming. The caller
 * closes the tag. */
static void model_head(buf *b, const export_ctx *x, const char *token_attr) {
  bput(b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<fmiModelDescription fmiVersion=\"%s\" modelName=\"", x->fmi == 3 ? "3.0" : "2.0");
  bxml(b, x->id);
  bput(b, "\" %s=\"%s\" description=\"pneudrive: pneumatic positioning drive (%s level) from ",
       token_attr, x->token, x->p->control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
  bxml(b, x->config_name);
  bput(b, "\" generationTool=\"pneudrive %s\" variableNamingConvention=\"flat\"",
       PNEUDRIVE_VERSION_STRING);
}

/* A variable's first attributes, the same in both versions: name, value reference, causality,
 * variability and initial (where it has one). */
static void var_head(buf *b, const pneu_model_var *v) {
  bput(b, " name=\"");
  bxml(b, v->name);
  bput(b, "\" valueReference=\"%u\" causality=\"%s\" variability=\"%s\"", v->vr,
       causality_name(v->causality), variability_name(v->variability));
  if (initial_of(v)) bput(b, " initial=\"%s\"", initial_of(v));
}

/* The unit attribute of a Float64 (FMI 2.0: Real) variable that has a unit. */
static void unit_attr(buf *b, const pneu_model_var *v) {
  if (v->type != PNEU_VAR_FLOAT64 || !*v->unit) return;
  bput(b, " unit=\"");
  bxml(b, v->unit);
  bput(b, "\"");
}

static void description3(buf *b, const export_ctx *x) {
  model_head(b, x, "instantiationToken");
  bput(b, ">\n");
  if (x->me)
    bput(b, "  <ModelExchange modelIdentifier=\"%s\" canGetAndSetFMUState=\"true\" "
            "canSerializeFMUState=\"false\" needsCompletedIntegratorStep=\"false\" "
            "providesDirectionalDerivatives=\"true\"/>\n", x->id);
  if (x->cs)
    bput(b, "  <CoSimulation modelIdentifier=\"%s\" canHandleVariableCommunicationStepSize="
            "\"true\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"false\" "
            "providesDirectionalDerivatives=\"false\" hasEventMode=\"false\" "
            "canReturnEarlyAfterIntermediateUpdate=\"false\"/>\n", x->id);
  units_section(b, x);
  common_head(b, x);
  bput(b, "  <ModelVariables>\n");
  static const char *types[] = {"Float64", "Int32", "Boolean"};
  for (int i = 0; i < pneu_model_var_count(x->m); ++i) {
    const pneu_model_var *v = pneu_model_var_at(x->m, i);
    bput(b, "    <%s", types[v->type]);
    var_head(b, v);
    unit_attr(b, v);
    if (v->derivative_of >= 0) bput(b, " derivative=\"%u\"", pneu_model_var_at(x->m, v->derivative_of)->vr);
    range_attr(b, x->m, v);
    start_attr(b, v);
    bput(b, " description=\"");
    bxml(b, v->desc);
    bput(b, "\"/>\n");
  }
  bput(b, "  </ModelVariables>\n  <ModelStructure>\n");
  for (int pass = 0; pass < 4; ++pass)
    for (int i = 0; i < pneu_model_var_count(x->m); ++i) {
      const pneu_model_var *v = pneu_model_var_at(x->m, i);
      const char *el = NULL;
      if (pass == 0 && v->causality == PNEU_CAUS_OUTPUT) el = "Output";
      if (pass == 1 && v->kind == PNEU_VARK_DERIVATIVE) el = "ContinuousStateDerivative";
      if (pass == 2 && (v->causality == PNEU_CAUS_OUTPUT || v->kind == PNEU_VARK_DERIVATIVE ||
                        v->kind == PNEU_VARK_STATE))
        el = "InitialUnknown";
      if (pass == 3 && v->kind == PNEU_VARK_INDICATOR && x->me) el = "EventIndicator";
      if (el) bput(b, "    <%s valueReference=\"%u\"/>\n", el, v->vr);
    }
  bput(b, "  </ModelStructure>\n</fmiModelDescription>\n");
}

static void description2(buf *b, const export_ctx *x) {
  /* FMI 2.0 refers to variables by their 1-based index in ModelVariables */
  int index[2048] = {0}, k = 0; /* the model's most variables (model.c, MAX_VARS) */
  const int nv = pneu_model_var_count(x->m);
  for (int i = 0; i < nv && i < 2048; ++i)
    index[i] = in_fmi(x, pneu_model_var_at(x->m, i)) ? ++k : 0;
  model_head(b, x, "guid");
  bput(b, " numberOfEventIndicators=\"%d\">\n", x->me ? pneu_model_indicator_count(x->m) : 0);
  if (x->me)
    bput(b, "  <ModelExchange modelIdentifier=\"%s\" canGetAndSetFMUstate=\"true\" "
            "canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"true\" "
            "completedIntegratorStepNotNeeded=\"true\"/>\n", x->id);
  if (x->cs)
    bput(b, "  <CoSimulation modelIdentifier=\"%s\" canHandleVariableCommunicationStepSize="
            "\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"false\" "
            "providesDirectionalDerivative=\"false\"/>\n", x->id);
  units_section(b, x);
  common_head(b, x);
  bput(b, "  <ModelVariables>\n");
  static const char *types[] = {"Real", "Integer", "Boolean"};
  for (int i = 0; i < nv; ++i) {
    const pneu_model_var *v = pneu_model_var_at(x->m, i);
    if (!index[i]) continue;
    bput(b, "    <!-- index %d -->\n    <ScalarVariable", index[i]);
    var_head(b, v);
    bput(b, " description=\"");
    bxml(b, v->desc);
    bput(b, "\">\n      <%s", types[v->type]);
    unit_attr(b, v);
    if (v->derivative_of >= 0) bput(b, " derivative=\"%d\"", index[v->derivative_of]);
    range_attr(b, x->m, v);
    start_attr(b, v);
    bput(b, "/>\n    </ScalarVariable>\n");
  }
  bput(b, "  </ModelVariables>\n  <ModelStructure>\n");
  static const char *sections[] = {"Outputs", "Derivatives", "InitialUnknowns"};
  for (int pass = 0; pass < 3; ++pass) {
    bput(b, "    <%s>\n", sections[pass]);
    for (int i = 0; i < nv; ++i) {
      const pneu_model_var *v = pneu_model_var_at(x->m, i);
      if (!index[i]) continue;
      int in = 0;
      if (pass == 0) in = v->causality == PNEU_CAUS_OUTPUT;
      if (pass == 1) in = v->kind == PNEU_VARK_DERIVATIVE;
      if (pass == 2)
        in = v->causality == PNEU_CAUS_OUTPUT || v->kind == PNEU_VARK_DERIVATIVE ||
             v->kind == PNEU_VARK_STATE;
      if (in) bput(b, "      <Unknown index=\"%d\"/>\n", index[i]);
    }
    bput(b, "    </%s>\n", sections[pass]);
  }
  bput(b, "  </ModelStructure>\n</fmiModelDescription>\n");
}

static void documentation(buf *b, const export_ctx *x) {
  bput(b, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>");
  bxml(b, x->id);
  bput(b, "</title></head><body>\n<h1>");
  bxml(b, x->id);
  bput(b, ": a pneudrive FMU (FMI %s)</h1>\n<p>The pneumatic positioning drive of ", x->fmi == 3 ? "3.0" : "2.0");
  bxml(b, x->config_name);
  bput(b, " (the article's long-stroke drive, eqs. 1-20; see pneudrive's docs/model.md and "
          "docs/fmu.md). Parameters in SI, pressures absolute. The parameter set is "
          "resources/params.json; the file it was made from is in resources/ too. "
          "The binary needs the C library only (SUNDIALS' CVODE and jansson are linked into it).</p>\n"
          "<table border=\"1\"><tr><th>name</th><th>value reference</th><th>causality</th>"
          "<th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n");
  for (int i = 0; i < pneu_model_var_count(x->m); ++i) {
    const pneu_model_var *v = pneu_model_var_at(x->m, i);
    if (!in_fmi(x, v)) continue;
    bput(b, "<tr><td>");
    bxml(b, v->name);
    bput(b, "</td><td>%u</td><td>%s</td><td>%s</td><td>", v->vr, causality_name(v->causality),
         variability_name(v->variability));
    bxml(b, v->unit);
    bput(b, "</td><td>");
    if (v->has_start) num(b, v->start);
    bput(b, "</td><td>");
    bxml(b, v->desc);
    bput(b, "</td></tr>\n");
  }
  bput(b, "</table>\n</body></html>\n");
}

/* ---- the files ----------------------------------------------------------------------------- */

static int read_file(const char *path, buf *b) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  char chunk[65536];
  size_t k;
  while ((k = fread(chunk, 1, sizeof chunk, f)) > 0) {
    if (b->n + k + 1 > b->cap) {
      size_t cap = b->cap ? b->cap : 65536;
      while (cap < b->n + k + 1) cap *= 2;
      char *s = realloc(b->s, cap);
      if (!s) {
        fclose(f);
        return -1;
      }
      b->s = s;
      b->cap = cap;
    }
    memcpy(b->s + b->n, chunk, k);
    b->n += k;
  }
  const int bad = ferror(f);
  fclose(f);
  return bad ? -1 : 0;
}

/* The FMU module: beside this program (the build tree), then where it is installed relative to
 * the program (a relocated install), then the configured install directory (cli/lazy.c). */
static int find_module(char *path, size_t size) { return cli_find_module(FMU_MODULE, path, size); }

/* The binary's platform folder: FMI 3.0's <arch>-<os> tuple (section 2.5.1.1), FMI 2.0's
 * <os><bits> (section 2.3); an importer looks only there. */
static const char *pneu_fmu_platform(int fmi) { return fmi == 3 ? "x86_64-linux" : "linux64"; }

static unsigned long long fnv1a(const char *s, size_t n) {
  unsigned long long h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ (unsigned char)s[i]) * 1099511628211ull;
  return h;
}

typedef struct zip_out {
  const char *names[8];
  buf *data[8];
  int n;
} zip_out;

/* The zip in memory, then its bytes into f (pneu_file_write_atomic's writer). */
static pneu_status write_zip(FILE *f, void *ctx, pneu_error *err) {
  zip_out *z = ctx;
  zip_error_t ze;
  zip_error_init(&ze);
  zip_source_t *src = zip_source_buffer_create(NULL, 0, 0, &ze);
  zip_t *za = src ? zip_open_from_source(src, ZIP_TRUNCATE, &ze) : NULL;
  if (!za) {
    pneu_status st = pneu_error_set(err, PNEU_ENOMEM, "fmu: zip: %s", zip_error_strerror(&ze));
    if (src) zip_source_free(src);
    zip_error_fini(&ze);
    return st;
  }
  zip_source_keep(src);
  for (int i = 0; i < z->n; ++i) {
    zip_source_t *fs = zip_source_buffer(za, z->data[i]->s, z->data[i]->n, 0);
    if (!fs || zip_file_add(za, z->names[i], fs, ZIP_FL_ENC_UTF_8) < 0) {
      if (fs) zip_source_free(fs);
      pneu_status st = pneu_error_set(err, PNEU_EIO, "fmu: zip: %s", zip_strerror(za));
      zip_discard(za);
      zip_source_free(src);
      return st;
    }
  }
  if (zip_close(za) < 0) {
    pneu_status st = pneu_error_set(err, PNEU_EIO, "fmu: zip: %s", zip_strerror(za));
    zip_discard(za);
    zip_source_free(src);
    return st;
  }
  pneu_status st = PNEU_OK;
  zip_stat_t zs;
  if (zip_source_open(src) < 0 || zip_source_stat(src, &zs) < 0) {
    st = pneu_error_set(err, PNEU_EIO, "fmu: zip: cannot read the archive back");
  } else {
    char chunk[65536];
    zip_int64_t k;
    while ((k = zip_source_read(src, chunk, sizeof chunk)) > 0)
      if (fwrite(chunk, 1, (size_t)k, f) != (size_t)k) {
        st = pneu_error_set(err, PNEU_EIO, "fmu: write error: %s", strerror(errno));
        break;
      }
    if (k < 0 && st == PNEU_OK) st = pneu_error_set(err, PNEU_EIO, "fmu: zip: read back failed");
    zip_source_close(src);
  }
  zip_source_free(src);
  return st;
}

static void identifier_of(const char *output, const char *given, char *id, size_t size) {
  const char *base = given ? given : output;
  if (!given) {
    const char *s = strrchr(output, '/');
    base = s ? s + 1 : output;
  }
  size_t k = 0;
  if (!isalpha((unsigned char)base[0]) && base[0] != '_' && k + 1 < size) id[k++] = '_';
  for (const char *c = base; *c && k + 1 < size; ++c) {
    if (!given && strcmp(c, ".fmu") == 0) break;
    id[k++] = isalnum((unsigned char)*c) ? *c : '_';
  }
  id[k] = '\0';
  if (!id[0]) snprintf(id, size, "pneudrive");
}

int cli_fmu(int argc, char **argv) {
  fmu_opts o = {NULL, NULL, NULL};
  cli_args a = {.cmd = "fmu", .help = fmu_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET, .own = fmu_opt,
                .user = &o};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || !a.output) {
    cli_error("fmu: need CONFIG and -o DRIVE.fmu (try pneudrive fmu --help)");
    return CLI_USAGE;
  }
  export_ctx x = {.fmi = 3, .me = 1, .cs = 1};
  if (o.fmi && strcmp(o.fmi, "3") != 0 && strcmp(o.fmi, "3.0") != 0) {
    if (strcmp(o.fmi, "2") != 0 && strcmp(o.fmi, "2.0") != 0) {
      cli_error("fmu: --fmi \"%s\": the FMI version is 3 or 2", o.fmi);
      return CLI_USAGE;
    }
    x.fmi = 2;
  }
  if (o.iface) {
    if (strcmp(o.iface, "me") == 0)
      x.cs = 0;
    else if (strcmp(o.iface, "cs") == 0)
      x.me = 0;
    else if (strcmp(o.iface, "both") != 0) {
      cli_error("fmu: --interface \"%s\": the interface is me, cs or both", o.iface);
      return CLI_USAGE;
    }
  }
  if (o.name) {
    int ok = (isalpha((unsigned char)o.name[0]) || o.name[0] == '_') && strlen(o.name) < 60;
    for (const char *c = o.name; *c && ok; ++c) ok = isalnum((unsigned char)*c) || *c == '_';
    if (!ok) {
      cli_error("fmu: --name \"%s\": the model identifier must be a C identifier of at most 59 "
                "characters",
                o.name);
      return CLI_USAGE;
    }
  }
  identifier_of(a.output, o.name, x.id, sizeof x.id);
  if ((rc = cli_check_outputs("fmu", &a.config, 1, &a.output, 1))) return rc;
  char module[4096];
  if (find_module(module, sizeof module) != 0) {
    cli_error("fmu: the FMU binary %s is neither beside this program nor in %s (build the "
              "pneudrive_fmu target, or install)",
              FMU_MODULE, PNEU_FMU_INSTALL_DIR);
    return CLI_FAIL;
  }
  pneu_params p;
  if ((rc = cli_load(&p, a.config, a.sets, a.nsets))) return rc;
  pneu_error err;
  pneu_model *m = NULL;
  if (pneu_model_create(&m, &p, &err) != PNEU_OK) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  x.m = m;
  x.p = &p;
  const char *slash = strrchr(a.config, '/');
  x.config_name = slash ? slash + 1 : a.config;
  buf params = {0}, desc = {0}, doc = {0}, bin = {0}, orig = {0};
  rc = CLI_FAIL;
  /* the parameters in SI: the FMU reads them without a unit database */
  FILE *mem = open_memstream(&params.s, &params.n);
  if (!mem || pneu_params_write_json(&p, mem, &err) != PNEU_OK) {
    if (mem) fclose(mem);
    cli_error("fmu: %s", mem ? err.message : "out of memory");
    goto out;
  }
  if (fclose(mem) != 0) {
    cli_error("fmu: out of memory");
    goto out;
  }
  params.cap = params.n + 1;
  snprintf(x.token, sizeof x.token, "{pneudrive-%016llx}", fnv1a(params.s, params.n));
  if (x.fmi == 3)
    description3(&desc, &x);
  else
    description2(&desc, &x);
  documentation(&doc, &x);
  if (read_file(module, &bin) != 0) {
    cli_error("fmu: cannot read %s: %s", module, strerror(errno));
    goto out;
  }
  if (read_file(a.config, &orig) != 0) {
    cli_error("fmu: cannot read %s: %s", a.config, strerror(errno));
    goto out;
  }
  if (desc.oom || doc.oom) {
    cli_error("fmu: out of memory");
    goto out;
  }
  char bin_name[128], orig_name[300];
  snprintf(bin_name, sizeof bin_name, "binaries/%s/%s.so", pneu_fmu_platform(x.fmi), x.id);
  snprintf(orig_name, sizeof orig_name, "resources/%s%s",
           strcmp(x.config_name, "params.json") == 0 ? "source-" : "", x.config_name);
  zip_out z = {.names = {"modelDescription.xml", bin_name, "resources/params.json", orig_name,
                         "documentation/index.html"},
               .data = {&desc, &bin, &params, &orig, &doc},
               .n = 5};
  cli_out_begin();
  int wrc = CLI_OK;
  if (pneu_file_write_atomic(a.output, write_zip, &z, &err) != PNEU_OK) {
    cli_error("%s", err.message);
    wrc = CLI_FAIL;
  } else if (!a.quiet) {
    cli_out_note("wrote %s (FMI %s, %s, model identifier %s, %d states, %d event indicators, "
                 "%d variables)",
                 a.output, x.fmi == 3 ? "3.0" : "2.0",
                 x.me && x.cs ? "Model Exchange and Co-Simulation" : x.me ? "Model Exchange"
                                                                         : "Co-Simulation",
                 x.id, pneu_model_state_count(m), pneu_model_indicator_count(m),
                 pneu_model_var_count(m));
  }
  rc = cli_out_end(wrc);
out:
  free(params.s);
  free(desc.s);
  free(doc.s);
  free(bin.s);
  free(orig.s);
  pneu_model_destroy(m);
  return rc;
}
