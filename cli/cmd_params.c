/* pneudrive params: list every parameter from the one parameter table. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char params_help[] =
    "usage: pneudrive params [--json | --markdown | --example [FILE]]\n"
    "\n"
    "List every parameter: key path, default, SI unit, allowed range, the article's symbol and\n"
    "equation, where the default comes from, and a description. Values in files may be given\n"
    "with units (\"40 mm\", \"6 bar\", \"20 degC\"); pressures are absolute unless written\n"
    "\"... gauge\" (adds gas.p_atm).\n"
    "\n"
    "options:\n"
    "  --json            the listing as JSON\n"
    "  --markdown        the listing as a Markdown table (docs/parameters.md)\n"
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
  if (!file) {
    /* a failed write to standard output is reported with its cause at exit (main.c) */
    errno = 0;
    pneu_status st = pneu_params_write_example(&d, stdout, &err);
    if (st && ferror(stdout)) cli_stdout_cause(errno); /* the writer stopped at the failure */
    if (st && !ferror(stdout)) {
      cli_error("%s", err.message);
      return CLI_FAIL;
    }
    return CLI_OK;
  }
  if (!cli_output_writable(file)) return CLI_FAIL;
  size_t n;
  pneu_param_table(&n);
  cli_out_begin();
  int rc = CLI_OK;
  if (pneu_file_write_atomic(file, write_example, &d, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  }
  cli_out_note("wrote %s (%zu parameters with their defaults)", file, n);
  return cli_out_end(rc);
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

/* A fragment entry's default (from its def: its offset is in the type's struct). */
static void frag_default_text(const pneu_param_info *in, char *buf, size_t n) {
  if (in->kind == PNEU_PARAM_ENUM)
    snprintf(buf, n, "%s", in->enum_names[(int)in->def]);
  else
    snprintf(buf, n, "%g", in->def);
}

/* "netlist.<muffler>.law": a key of every instance of the type. */
static void frag_key(const char *type, const pneu_param_info *in, char *buf, size_t n) {
  snprintf(buf, n, "netlist.<%s>.%s", type, in->key);
}

static void md_cell(const char *s) {
  fputs("| ", stdout);
  for (; *s; ++s) {
    if (*s == '|') fputs("\\|", stdout);
    else putchar(*s);
  }
  putchar(' ');
}

static void md_head(void) {
  printf("| key | default | unit | range | symbol | equation | source | description |\n");
  printf("|---|---|---|---|---|---|---|---|\n");
}

/* One row of parameter in, shown under key. */
static void md_row(const char *key, const char *def, const char *range,
                   const pneu_param_info *in) {
  const char *cells[] = {key, def, in->kind == PNEU_PARAM_ENUM ? "" : in->unit, range,
                         in->symbol, in->equation, in->source, in->desc};
  for (size_t c = 0; c < sizeof cells / sizeof cells[0]; ++c) md_cell(cells[c]);
  puts("|");
}

/* The listing's row of parameter in, shown under key. */
static void text_row(const char *key, const char *def, const char *range,
                     const pneu_param_info *in) {
  printf("%-28s %-12s %-10s %-28s %-12s %-10s %-10s %s\n", key, def,
         in->kind == PNEU_PARAM_ENUM ? "" : in->unit, range, in->symbol, in->equation,
         in->source, in->desc);
}

/* A --json entry's members after its name: default (v for a real, else def), unit, range,
 * min and max (a real), symbol, equation, source, description. */
static void json_rest(const pneu_param_info *in, double v, const char *def, const char *range) {
  printf(",\"default\":");
  if (in->kind == PNEU_PARAM_REAL)
    printf("%.17g", v);
  else
    pneu_json_put_string(stdout, def);
  printf(",\"unit\":");
  pneu_json_put_string(stdout, in->unit);
  printf(",\"range\":");
  pneu_json_put_string(stdout, range);
  if (in->kind == PNEU_PARAM_REAL) printf(",\"min\":%.17g,\"max\":%.17g", in->min, in->max);
  const char *const names[] = {"symbol", "equation", "source", "description"};
  const char *const vals[] = {in->symbol, in->equation, in->source, in->desc};
  for (size_t k = 0; k < 4; ++k) {
    printf(",\"%s\":", names[k]);
    pneu_json_put_string(stdout, vals[k]);
  }
}

/* The ports of the parts that set openings (the registry's descriptors): in text, --json
 * members of "sources", or Markdown rows. */
static void sources(int json, int md) {
  pneu_netlist_source src;
  for (int i = 0; pneu_netlist_source_info(i, &src); ++i) {
    if (json) {
      printf("%s  {\"type\":", i ? ",\n" : "");
      pneu_json_put_string(stdout, src.type);
      const char *const names[] = {"port", "article", "part", "description"};
      const char *const vals[] = {src.port, src.article, src.part, src.label};
      for (size_t k = 0; k < 4; ++k) {
        printf(",\"%s\":", names[k]);
        pneu_json_put_string(stdout, vals[k] ? vals[k] : "");
      }
      printf("}");
    } else if (md) {
      char port[64];
      snprintf(port, sizeof port, "<%s>.%s", src.type, src.port);
      const char *cells[] = {port, src.article, src.part, src.label};
      for (size_t c = 0; c < sizeof cells / sizeof cells[0]; ++c) md_cell(cells[c]);
      puts("|");
    } else {
      char port[64];
      snprintf(port, sizeof port, "<%s>.%s", src.type, src.port);
      printf("%-28s %-4s %s: %s\n", port, src.article, src.part, src.label);
    }
  }
}

/* docs/parameters.md: the same table as Markdown (tests/cli/params_doc.sh keeps them equal). */
static int markdown(void) {
  size_t n;
  const pneu_param_info *t = pneu_param_table(&n);
  pneu_params d;
  pneu_params_default(&d);
  char def[64], range[160];
  printf("# Parameters\n\nGenerated by `pneudrive params --markdown` from the parameter table "
         "(`src/circuit/params.c`).\nSI units; pressures absolute. Source of the default: "
         "article, listing (Fig. 5), corrected (a\nmisprint, see docs/model.md), identified "
         "(docs/validation.md), assumed.\n\n");
  md_head();
  for (size_t i = 0; i < n; ++i) {
    default_text(&d, &t[i], def, sizeof def);
    pneu_param_range_text(&t[i], range, sizeof range);
    md_row(t[i].key, def, range, &t[i]);
  }
  printf("\n## Parameters a netlist component carries\n\nA restriction, muffler, "
         "check_throttle, relief, line, body, brake or reservoir may carry its own parameters, inline in\nthe "
         "netlist (`\"params\": {...}`, keys relative to it, values in any unit of the key's) "
         "or by\n`--set netlist.NAME.KEY=VALUE`; keys not given take these defaults "
         "(docs/extending.md). `<muffler>`\nstands for the name of a component of that type. "
         "The signal sources (signal_step, pressure_switch,\nlimit_switch) carry theirs the "
         "same way; a sequence's step program (steps, actions, transitions)\nis written in "
         "its component, not in the table (docs/parts.md).\n\n"
         "**Named groups.** Parameters several components share are written once, in a "
         "top-level\n`\"groups\"` object of named groups, and a component names its group:\n\n"
         "```json\n\"groups\": {\"exhaust\": {\"d\": \"6 mm\", \"xi\": 25}},\n"
         "\"netlist\": [ ...\n  {\"name\": \"muffler1\", \"type\": \"muffler\", "
         "\"a\": \"E2\", \"b\": \"Pa\", \"params\": \"exhaust\"},\n"
         "  {\"name\": \"muffler2\", \"type\": \"muffler\", \"a\": \"E5\", \"b\": \"Pa\", "
         "\"params\": {\"group\": \"exhaust\", \"xi\": 30}}]\n```\n\n"
         "Each component gets its own copy: the defaults below, then its group's keys, then "
         "its own inline keys\n(muffler2's `xi`); `--set netlist.muffler1.xi=40` changes "
         "muffler1 alone. A group's keys are checked\nagainst the type of each component that "
         "uses it (`groups.exhaust.p_crack: unknown key of a muffler\n(netlist.muffler1 uses "
         "the group; ...)`, located at the key); a group's name is a word without `.`\nthat "
         "is no section of the table (`carriage`, `valve` ...); a name that is neither a group "
         "of the file\nnor of the table is a located error. The written file (`-o` of "
         "`fit`, `pneu_params_write_json`)\nholds each component's parameters inline. "
         "`tests/test_own_params.c`, `named_groups`.\n`netlist.NAME.KEY` is also a key of `fit`/`tune` "
         "`--free`, `sweep --vary` and `robust`/`tune` `--disturb`, and\na parameter of the FMU "
         "when the component carries its own (pneu_param_lookup).\n\n");
  md_head();
  const char *type;
  size_t nf;
  char key[96];
  for (int k = 0; (t = pneu_param_fragment(k, &type, &nf)) != NULL; ++k)
    for (size_t i = 0; i < nf; ++i) {
      frag_default_text(&t[i], def, sizeof def);
      pneu_param_range_text(&t[i], range, sizeof range);
      frag_key(type, &t[i], key, sizeof key);
      md_row(key, def, range, &t[i]);
    }
  printf("\n## Opening sources: the ports of the parts\n\nA restriction's `\"open\"` is "
         "`\"open\"`, `\"shut\"` or `\"PART.PORT\"`: the port of a part the\nnetlist declares "
         "(`{\"name\": \"V2\", \"type\": \"main_valve\"}`), `<main_valve>` standing for its "
         "name. A netlist\nthat declares no part of a type has it under the article's name "
         "(docs/extending.md).\n\n");
  printf("| port | article's part | part | what a restriction on it is |\n|---|---|---|---|\n");
  sources(0, 1);
  return CLI_OK;
}

int cli_params(int argc, char **argv) {
  int json = 0, ex = 0;
  const char *ex_file = NULL;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--json") == 0)
      json = 1;
    else if (strcmp(argv[i], "--markdown") == 0)
      return markdown();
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
      pneu_json_put_string(stdout, t[i].key);
      json_rest(&t[i], t[i].kind == PNEU_PARAM_REAL
                           ? *(const double *)((const char *)&d + t[i].offset) : 0, def, range);
      printf("}%s\n", i + 1 < n ? "," : "");
    } else {
      text_row(t[i].key, def, range, &t[i]);
    }
  }
  /* the fragments: in JSON an array of their own ("name" relative to the instance, no "key":
   * they are no keys of the table) */
  if (json) printf("],\"instances\":[\n");
  else
    printf("\nParameters a netlist component carries (inline \"params\": {...}, --set "
           "netlist.NAME.KEY=VALUE):\n");
  const char *type;
  size_t nf;
  char key[96];
  int first = 1;
  for (int k = 0; (t = pneu_param_fragment(k, &type, &nf)) != NULL; ++k)
    for (size_t i = 0; i < nf; ++i) {
      frag_default_text(&t[i], def, sizeof def);
      pneu_param_range_text(&t[i], range, sizeof range);
      if (json) {
        printf("%s  {\"type\":", first ? "" : ",\n");
        first = 0;
        pneu_json_put_string(stdout, type);
        printf(",\"name\":");
        pneu_json_put_string(stdout, t[i].key);
        json_rest(&t[i], t[i].def, def, range);
        printf("}");
      } else {
        frag_key(type, &t[i], key, sizeof key);
        text_row(key, def, range, &t[i]);
      }
    }
  if (json)
    printf("\n],\"sources\":[\n");
  else
    printf("\nOpening sources, the ports of the parts (a restriction's \"open\": "
           "\"PART.PORT\"; the article's part name):\n");
  sources(json, 0);
  if (json) printf("\n]}\n");
  return CLI_OK;
}
