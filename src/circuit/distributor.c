/*
 * Component types "sensor_valve" (Р1), "main_valve" (Р2) and "brake_valve"
 * (Р3): the on/off distributors of Fig. 2 as port maps (parts.h). A port's opening follows, at
 * the program level, the PLC's command of the listing (0/1), at the circuit level the position
 * of the distributor's spool over its stroke, u = x_s/h_s (eqs. 17-20: each part declares the
 * spools it owns, which are bodies of the circuit, spools.c and circuit.c). A netlist names one
 * as a component, {"name": "V2", "type": "main_valve"}, and a restriction its port, "open": "V2.supply"; a netlist that declares
 * none gets the article's, under the names its netlist gives them (data/netlist/NAME.json,
 * sources.c).
 */
#include <stddef.h>

#include "circuit/circuit.h" /* the chambers' roles (pneu_role), the trace's spool columns */
#include "circuit/parts.h"
#include "control/plc.h"

#define PLC_(o, inv) {PNEU_PF_PLC, PNEU_PLC_OUT_##o, inv, PNEU_VIA_SELF}
#define PLC_BY_PLC_(o, inv) {PNEU_PF_PLC, PNEU_PLC_OUT_##o, inv, PNEU_VIA_PLC}
#define SPOOL_(i, inv) {PNEU_PF_SPOOL, i, inv, PNEU_VIA_SELF}
#define SPOOL_BY_SPOOL_(i, inv) {PNEU_PF_SPOOL, i, inv, PNEU_VIA_SPOOL}

/* The spools each distributor owns at the circuit level, eqs. (17)-(20): Р1 and Р2
 * electromagnet-driven by the PLC's commands; Р2's drain device (spool 4, eq. 20) driven by the
 * jet sensor's lines, its faces the chambers the part's ports a, b name (by default the
 * chambers of those roles); Р3 pilot-operated, the pilot chamber on its face + (port a, by
 * default the pilot channel's), the atmosphere on its face -. */
#define ELECTRIC_(grp, o, col, label)                                                          \
  {"spool", label, offsetof(pneu_params, control.grp), PNEU_SPOOL_ELECTRIC, PNEU_PLC_OUT_##o,    \
   {-1, -1}, {-1, -1}, PNEU_COL_##col}
static const pneu_part_spool r1_spools[] = {ELECTRIC_(spool1, SENSOR, XS1, "Р1 spool (eq. 17)"),
                                            {.name = NULL}};
static const pneu_part_spool r2_spools[] = {
    ELECTRIC_(spool2, SUPPLY, XS2, "Р2 spool (eq. 18)"),
    {"drain_spool", "spool 4, drain device (eq. 20)", offsetof(pneu_params, control.spool4),
     PNEU_SPOOL_PRESSURE, PNEU_PLC_OUT_COUNT, {0, 1}, {PNEU_ROLE_SENSOR1, PNEU_ROLE_SENSOR2},
     PNEU_COL_XS4},
    {.name = NULL}};
static const pneu_part_spool r3_spools[] = {
    {"spool", "Р3 spool (eq. 19)", offsetof(pneu_params, control.spool3), PNEU_SPOOL_PRESSURE,
     PNEU_PLC_OUT_COUNT, {0, -1}, {PNEU_ROLE_PILOT, -1}, PNEU_COL_XS3},
    {.name = NULL}};
#undef ELECTRIC_

/* Р1, eq. (17): the jet sensor's supply (spool 1); the listing's f5 opens at B, by the PLC */
static const pneu_part_port r1_ports[] = {
    {"feed", {PLC_(SENSOR, 0)}, {SPOOL_(0, 0)}, 0, "jet sensor feed f3: chamber 1 -> P3 (eq. 14)"},
    {"feed2", {PLC_BY_PLC_(FEED2, 0)}, {SPOOL_(0, 0)}, 0,
     "jet sensor feed f5: chamber 1 -> P4 (eq. 15)"},
};
static const size_t r1_nports = sizeof r1_ports / sizeof r1_ports[0];

/* Р2, eq. (18): supply and drain (spool 2); the drain bypass through Р2 and not closed by
 * spool 4, u2·(1 - u4), eq. (20) */
static const pneu_part_port r2_ports[] = {
    {"supply", {PLC_(SUPPLY, 0)}, {SPOOL_(0, 0)}, 0, "Р2 port: supply -> chamber 1, f1 (eq. 12)"},
    {"drain", {PLC_(DRAIN, 0)}, {SPOOL_(0, 0)}, 0, "ДР drain throttle (eq. 13)"},
    {"drain_fast", {PLC_(DRAIN_FAST, 0), PLC_(DRAIN, 0)}, {SPOOL_(0, 0), SPOOL_BY_SPOOL_(1, 1)}, 0,
     "Р2 drain path, open while fast (eq. 13)"},
};
static const size_t r2_nports = sizeof r2_ports / sizeof r2_ports[0];

/* Р3, eq. (19): pressure-applied brake, braking fills P5; spring-applied, braking vents it */
static const pneu_part_port r3_ports[] = {
    {"fill", {PLC_(BRAKE, 0)}, {SPOOL_(0, 0)}, 1, "Р3 port: supply -> P5 (eq. 16)"},
    {"vent", {PLC_(BRAKE, 1)}, {SPOOL_(0, 1)}, 1, "Р3 port: P5 -> atmosphere (eq. 16)"},
};
static const size_t r3_nports = sizeof r3_ports / sizeof r3_ports[0];

const pneu_part_desc pneu_sensor_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "Р1 jet sensor supply distributor (eq. 17)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, 0, "jet sensor supply distributor (sensor_valve)", "",
    r1_spools, r1_ports, &r1_nports};
const pneu_part_desc pneu_main_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "Р2 main distributor (eq. 18)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, -1, "on/off main distributor (main_valve)",
    "needs control.strategy abcde (afe and profile drive the proportional prop_valve)", r2_spools,
    r2_ports, &r2_nports};
const pneu_part_desc pneu_brake_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "Р3 pilot-operated brake distributor (eq. 19)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, 0, "brake distributor (brake_valve)", "", r3_spools,
    r3_ports, &r3_nports};
