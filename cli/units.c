/* The unit set of a command's outputs (`--units si|engineering`, issue 27 item 2; cli.h): the
 * option, shared by run and the studies, and a value shown in it through the one table of
 * output units (pneu_unit_out_of, src/io/engunits.c). */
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
