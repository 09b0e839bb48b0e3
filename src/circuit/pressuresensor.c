/*
 * Component type "pressure_sensor": the pressure sensor ДД of Fig. 3 as a part of the netlist
 * (circuit level). It reads the two chambers its ports a and b name: its readings p_a - p_b and
 * p_b - p_amb are the PLC's inputs at the circuit level (control.dp_slow, control.dp_brake:
 * the article's P3 - P4 and P4 - p_a, drive.h pneu_circuit_dd). It sets no opening (no port to
 * a restriction). The article's is declared in data/netlist/circuit.json; a netlist that
 * declares none gets it under that name (sources.c), and a port not given reads the jet
 * sensor's line of its side (the compatibility rule of older files).
 */
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/parts.h"
#include "circuit/sources.h"
#include "circuit/types.h"

static const size_t nports = 0;

const pneu_part_desc pneu_pressure_sensor_part = {
    PNEU_PART_PRESSURE_SENSOR, "ДД pressure sensor: P3 - P4, P4 - p_a", PNEU_PART_CIRCUIT, 0,
    "pressure sensor (pressure_sensor)", "", NULL, NULL, &nports};

int pneu_pressure_sensor_inputs(const pneu_params *p, const pneu_netlist_def *d,
                                const char *in[2]) {
  pneu_part_ref parts[PNEU_NETLIST_MAX];
  const int n = pneu_parts_list(p, d, parts, PNEU_NETLIST_MAX);
  int k = -1;
  for (int i = 0; i < n && k < 0; ++i)
    if (parts[i].type->part->role == PNEU_PART_PRESSURE_SENSOR) k = i;
  const pneu_component_def *c = k >= 0 && parts[k].index >= 0 ? &d->c[parts[k].index] : NULL;
  const char *port[2] = {c ? c->a : "", c ? c->b : ""};
  static const pneu_role line[2] = {PNEU_ROLE_SENSOR1, PNEU_ROLE_SENSOR2};
  for (int s = 0; s < 2; ++s) {
    const int j = port[s][0] ? -1 : pneu_role_chamber(p, d, line[s]);
    in[s] = port[s][0] ? port[s] : j >= 0 ? d->c[j].name : "";
  }
  return k;
}
