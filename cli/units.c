/* The unit set of a command's outputs (`--units si|engineering`, issue 27 item 2; cli.h): the
 * option, shared by run and the studies, and a value shown in it through the one table of
 * output units (pneu_unit_out_of, src/io/engunits.c). */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/io.h"

int cli_units_opt(int argc, char **argv, int *i, int *missing, int *units) {
  const char *v;
  if (!cli_opt(argc, argv, i, "--units", NULL, &v, missing)) return CLI_NEXT;
  if (*missing) return CLI_OK;
  if (strcmp(v, "si") != 0 && strcmp(v, "engineering") != 0) {
    cli_error("--units: \"%s\" is not one of si|engineering", v);
    return CLI_USAGE;
  }
  *units = strcmp(v, "engineering") == 0 ? PNEU_UNITS_ENGINEERING : PNEU_UNITS_SI;
  return CLI_OK;
}

cli_units cli_units_of(int set, const pneu_params *p) {
  const cli_units cu = {set, set == PNEU_UNITS_ENGINEERING && p->sim.pressure_reference == 1,
                        p->gas.p_atm};
  return cu;
}

double cli_shown(const cli_units *cu, const char *si_unit, double si, const char **name) {
  pneu_unit_out u;
  pneu_unit_out_of(si_unit, cu->set, cu->gauge, cu->p_atm, &u);
  if (name) *name = u.name;
  return pneu_unit_out_value(&u, si);
}

const char *cli_units_text(const cli_units *cu) {
  if (cu->set != PNEU_UNITS_ENGINEERING) return "SI (m, Pa absolute, K, kg/s)";
  return cu->gauge ? "engineering (mm, bar gauge, degC, l/min ANR)"
                   : "engineering (mm, bar absolute, degC, l/min ANR)";
}

int cli_units_set(int given, const pneu_params *p) {
  return given >= 0 ? given : p->sim.units;
}

double cli_shown_key(const cli_units *cu, const char *si_key, double si, char *key,
                     size_t size) {
  pneu_unit_out u;
  if (pneu_unit_out_named(si_key, cu->set, cu->gauge, cu->p_atm, key, size, &u)) {
    snprintf(key, size, "%s", si_key);
    return si;
  }
  return pneu_unit_out_value(&u, si);
}

void cli_units_json(FILE *f, const cli_units *cu, const char *tail) {
  const char *len, *pa;
  cli_shown(cu, "m", 0, &len);
  cli_shown(cu, "Pa", 0, &pa);
  const int eng = cu->set == PNEU_UNITS_ENGINEERING;
  fprintf(f, "\"units\": {\"set\": \"%s\", \"pressure_reference\": \"%s\", \"length\": \"%s\", "
             "\"pressure\": \"%s\", \"temperature\": \"%s\", \"mass_flow\": \"%s\", \"time\": "
             "\"s\", \"speed\": \"m/s\", \"mass\": \"kg\", \"p_atm\": %.10g, \"p_atm_unit\": "
             "\"%s\"}%s",
          eng ? "engineering" : "si", cu->gauge ? "gauge" : "absolute", len, pa,
          eng ? "degC" : "K", eng ? "l/min ANR" : "kg/s", eng ? 1e-5 * cu->p_atm : cu->p_atm,
          eng ? "bar" : "Pa", tail);
}
