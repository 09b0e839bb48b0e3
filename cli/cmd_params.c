/* pneudrive params: list every parameter from the one parameter table. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char params_help[] =
    "usage: pneudrive params [--json | --example [FILE]]\n"
    "\n"
    "List every parameter: key path, default, SI unit, allowed range, the article's symbol and\n"
    "equation, where the default comes from, and a description. Values in files may be given\n"
    "with units (\"40 mm\", \"6 bar\", \"20 degC\"); pressures are absolute unless written\n"
    "\"... gauge\" (adds gas.p_atm).\n"
    "\n"
    "options:\n"
    "  --json            the listing as JSON\n"
    "  --example [FILE]  write a complete parameter file holding every default, each value with\n"
    "                    a \"_name\" comment key (description, unit, range, symbol, source) that\n"
    "                    the loader ignores; to FILE (atomically) or to standard output\n"
    "  -h, --help        this help\n"
    "\n"
    "examples:\n"
    "  pneudrive params | grep cylinder\n"
    "  pneudrive params --example my_drive.json && pneudrive check my_drive.json\n";

static pneu_status write_example(FILE *f, void *ctx, pneu_error *err) {
  return pneu_params_write_example((const pneu_params *)ctx, f, err);
}

static int example(const char *file) {
  pneu_params d;
  pneu_params_default(&d);
  pneu_error err;
  pneu_status st = file ? pneu_file_write_atomic(file, write_example, &d, &err)
                        : pneu_params_write_example(&d, stdout, &err);
  if (st) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (file) {
    size_t n;
    pneu_param_table(&n);
    printf("wrote %s (%zu parameters with their defaults)\n", file, n);
  }
  return CLI_OK;
}

static void json_string(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\')
      fprintf(f, "\\%c", *s);
    else if ((unsigned char)*s < 0x20)
      fprintf(f, "\\u%04x", *s);
    else
      fputc(*s, f);
  }
  fputc('"', f);
}

static void default_text(const pneu_params *d, const pneu_param_info *in, char *buf, size_t n) {
  const void *f = (const char *)d + in->offset;
  if (in->kind == PNEU_PARAM_REAL)
    snprintf(buf, n, "%g", *(const double *)f);
  else if (in->kind == PNEU_PARAM_ENUM)
    snprintf(buf, n, "%s", in->enum_names[*(const int *)f]);
  else
    snprintf(buf, n, "(%d points)", ((const pneu_table *)f)->n);
}

int cli_params(int argc, char **argv) {
  int json = 0, ex = 0;
  const char *ex_file = NULL;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--json") == 0)
      json = 1;
    else if (strcmp(argv[i], "--example") == 0) {
      ex = 1;
      if (i + 1 < argc && argv[i + 1][0] != '-') ex_file = argv[++i];
    } else if (strncmp(argv[i], "--example=", 10) == 0) {
      ex = 1;
      ex_file = argv[i] + 10;
    } else if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      fputs(params_help, stdout);
      return CLI_OK;
    } else {
      cli_error("params: unexpected argument \"%s\" (try pneudrive params --help)", argv[i]);
      return CLI_USAGE;
    }
  }
  if (ex && json) {
    cli_error("params: --json and --example exclude each other");
    return CLI_USAGE;
  }
  if (ex) return example(ex_file);
  size_t n;
  const pneu_param_info *t = pneu_param_table(&n);
  pneu_params d;
  pneu_params_default(&d);
  char def[64], range[160];
  if (json) printf("{\"parameters\":[\n");
  for (size_t i = 0; i < n; ++i) {
    default_text(&d, &t[i], def, sizeof def);
    pneu_param_range_text(&t[i], range, sizeof range);
    if (json) {
      printf("  {\"key\":");
      json_string(stdout, t[i].key);
      printf(",\"default\":");
      if (t[i].kind == PNEU_PARAM_REAL)
        printf("%.17g", *(const double *)((const char *)&d + t[i].offset));
      else
        json_string(stdout, def);
      printf(",\"unit\":");
      json_string(stdout, t[i].unit);
      printf(",\"range\":");
      json_string(stdout, range);
      if (t[i].kind == PNEU_PARAM_REAL) printf(",\"min\":%.17g,\"max\":%.17g", t[i].min, t[i].max);
      printf(",\"symbol\":");
      json_string(stdout, t[i].symbol);
      printf(",\"equation\":");
      json_string(stdout, t[i].equation);
      printf(",\"source\":");
      json_string(stdout, t[i].source);
      printf(",\"description\":");
      json_string(stdout, t[i].desc);
      printf("}%s\n", i + 1 < n ? "," : "");
    } else {
      printf("%-28s %-12s %-10s %-28s %-12s %-10s %-10s %s\n", t[i].key, def,
             t[i].kind == PNEU_PARAM_ENUM ? "" : t[i].unit, range, t[i].symbol, t[i].equation,
             t[i].source, t[i].desc);
    }
  }
  if (json) printf("]}\n");
  return CLI_OK;
}
