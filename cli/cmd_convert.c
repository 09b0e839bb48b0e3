/* pneudrive convert: rewrite a parameter file in the current form (its netlist written out). */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char convert_help[] =
    "usage: pneudrive convert OLD.json -o NEW.json\n"
    "\n"
    "Rewrite a parameter file in the current form: a file without a \"netlist\" section (the\n"
    "components of the gas network and how their ports are joined, docs/extending.md) gets the\n"
    "reference netlist of its control.level written out, which is what the engine builds for\n"
    "it; a netlist without the parts that set openings (distributors, jet sensor, PLC) gets the\n"
    "article's R1, R2, R3, SA, PLC it had implicitly written out as components. Values, units,\n"
    "comments and their order are kept. OLD.json is loaded and validated\n"
    "first; NEW.json is written atomically (temporary file + rename) and may not be OLD.json.\n"
    "Old files keep working as they are: converting makes their netlist explicit, to edit it.\n"
    "\n"
    "options:\n"
    "  -o, --output FILE  the converted file (required)\n"
    "  -q, --quiet        no message\n"
    "  -h, --help         this help\n"
    "\n"
    "example:\n"
    "  pneudrive convert my_drive.json -o my_drive_netlist.json\n";

typedef struct convert_ctx {
  const char *path;
  int converted;
} convert_ctx;

static pneu_status write_converted(FILE *f, void *ctx, pneu_error *err) {
  convert_ctx *c = ctx;
  return pneu_params_convert(c->path, f, &c->converted, err);
}

int cli_convert(int argc, char **argv) {
  cli_args a = {.cmd = "convert", .help = convert_help, .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.output) {
    cli_error("convert: missing -o NEW.json (try pneudrive convert --help)");
    return CLI_USAGE;
  }
  const char *outs[] = {a.output};
  if ((rc = cli_check_outputs("convert", &a.config, 1, outs, 1))) return rc;
  convert_ctx ctx = {a.config, 0};
  pneu_error err;
  if (pneu_file_write_atomic(a.output, write_converted, &ctx, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (!a.quiet)
    printf("wrote %s (%s%s%s)\n", a.output,
           ctx.converted == 1   ? "the reference netlist of its level written out"
           : ctx.converted & 2 ? "its netlist with the reservoirs Pm, Pa it joins declared"
           : ctx.converted & 12 ? "it had a netlist section already"
                                : "it had a netlist section already; rewritten as it was",
           ctx.converted != 1 && (ctx.converted & 8) ? "; the parts it had implicitly written out"
                                                     : "",
           ctx.converted != 1 && (ctx.converted & 4)
               ? "; its netlist's components carry their parameters inline"
               : "");
  return CLI_OK;
}
