/* The JSON of tune --json and fit --json (cli.h): numbers named by their unit in the output's
 * unit set (cli/units.c), and the block of the free parameters both print. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/fit.h"

void cli_json_num(FILE *f, const cli_units *cu, double v) {
  if (!isfinite(v)) fputs("null", f);
  else fprintf(f, cu->set == PNEU_UNITS_SI ? "%.10g" : "%.15g", v); /* converted: more digits */
}

void cli_json_key(FILE *f, const cli_units *cu, const char *si_key, double si, const char *tail) {
  char key[96];
  const double v = cli_shown_key(cu, si_key, si, key, sizeof key);
  fprintf(f, "\"%s\": ", key);
  cli_json_num(f, cu, v);
  fputs(tail, f);
}

void cli_json_str(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
    else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
    else fputc(*s, f);
  }
  fputc('"', f);
}

void cli_json_free(FILE *f, const cli_units *cu, const pneu_fit_free *fr, int n, const double *x0,
                   const double *x, const double *sigma, const double *sensitivity) {
  fputs("  \"free\": [", f);
  for (int j = 0; j < n; ++j) {
    const char *ru = cli_range_unit(&fr[j]), *u;
    const double zero = cli_shown(cu, ru, 0, &u), scale = cli_shown(cu, ru, 1, NULL) - zero;
    const double w = fr[j].hi - fr[j].lo;
    const int lo = x[j] - fr[j].lo < 1e-3 * w, hi = fr[j].hi - x[j] < 1e-3 * w; /* cli_at_bound's */
    fprintf(f, "%s\n    {\"key\": ", j ? "," : "");
    cli_json_str(f, fr[j].key);
    fprintf(f, ", \"unit\": \"%s\", \"lo\": ", u);
    cli_json_num(f, cu, cli_shown(cu, ru, fr[j].lo, NULL));
    fputs(", \"hi\": ", f);
    cli_json_num(f, cu, cli_shown(cu, ru, fr[j].hi, NULL));
    fputs(", \"given\": ", f);
    cli_json_num(f, cu, cli_shown(cu, ru, x0[j], NULL));
    fputs(", \"value\": ", f);
    cli_json_num(f, cu, cli_shown(cu, ru, x[j], NULL));
    if (sigma) { /* a width: scaled only */
      fputs(", \"sigma\": ", f);
      cli_json_num(f, cu, scale * sigma[j]);
    }
    if (sensitivity) { /* a pure number */
      fputs(", \"sensitivity\": ", f);
      cli_json_num(f, cu, sensitivity[j]);
    }
    fprintf(f, ", \"on_bound\": %s}", lo ? "\"lower\"" : hi ? "\"upper\"" : "null");
  }
  fputs("\n  ],\n", f);
}
