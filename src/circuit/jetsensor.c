/*
 * Component type "jet_sensor": the jet sensor СА of Fig. 2 as a part that sets openings
 * (parts.h). Its nozzles' exhaust areas follow the carriage position, f4(x) and f6(x)
 * (valve.nozzle1_area, valve.nozzle2_area, eqs. 14-15); port nozzleN opens a restriction by
 * fN(x)/f_nominal, f_nominal = π d²/4 of the restriction on it, at both levels. A netlist that
 * declares none gets the article's, under the name its netlist gives it (sources.c).
 */
#include "circuit/parts.h"

#define TABLE_(i) {PNEU_PF_TABLE, i, 0, PNEU_VIA_SELF}

static const pneu_part_port ports[] = {
    {"nozzle1", {TABLE_(1)}, {TABLE_(1)}, 0, "СА nozzle 1, f4(x) (eq. 14)"},
    {"nozzle2", {TABLE_(2)}, {TABLE_(2)}, 0, "СА nozzle 2, f6(x) (eq. 15)"},
};
static const size_t nports = sizeof ports / sizeof ports[0];

const pneu_part_desc pneu_jet_sensor_part = {
    PNEU_PART_JET_SENSOR, "СА jet sensor: nozzle areas f4(x), f6(x)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, 0, "jet sensor (jet_sensor)", "", NULL, ports, &nports};
